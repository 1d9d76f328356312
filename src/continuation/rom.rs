//! A reduced-order model under a constant speed drive as a [`Hybrid`]
//! system in the frame turning with the drive.
//!
//! The shell is axisymmetric, so the equations are equivariant under a
//! rotation of the whole rig about the axis (the lateral position and
//! velocity turned, every absolute angle - the stator's, the rotor's -
//! advanced). With the stator angle prescribed as `omega t`, the state
//! seen from the stator, `z = g(-omega t) x`, obeys the autonomous field
//! `z' = f(z) - omega xi(z)`, `xi` the rotation's generator: synchronous
//! whirl (free or sliding on the wall) is an equilibrium of it, rolling
//! backward whirl and bumping are its periodic orbits. The reduced state is
//! the lab state at stator angle 0 with the stator's angle and speed left
//! out (they are `0` and `omega`).

use super::orbit::{Family, Kind};
use super::system::Hybrid;
use crate::rom::hybrid::{GuardKind, Mode, RomSystem};
use crate::rom::phase::Phase;
use crate::rom::Lagrangian;

/// How a coordinate moves under the rotation of the rig.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    /// Invariant (a radius, a relative angle, a tilt).
    Fixed,
    /// An absolute angle: advanced by the rotation.
    Angle,
    /// The Cartesian lateral position's x (its partner y follows it).
    X,
    /// The Cartesian lateral position's y.
    Y,
}

fn role(name: &str) -> Role {
    match name {
        "theta" | "alpha" => Role::Angle,
        "x" => Role::X,
        "y" => Role::Y,
        _ => Role::Fixed,
    }
}

/// A ROM under a constant speed drive, seen from the stator.
#[derive(Debug, Clone, Copy)]
pub struct Rotating<L, const N: usize> {
    /// The model with its contact law and drive (a constant speed).
    pub sys: RomSystem<L, N>,
    /// The drive speed \[rad/s\].
    pub omega: f64,
}

impl<L: Lagrangian<N>, const N: usize> Rotating<L, N> {
    /// The ROM `sys` seen from its stator; `None` unless its drive is a
    /// constant speed.
    pub fn new(sys: RomSystem<L, N>) -> Option<Self> {
        let omega = sys.drive.speed(0.0)?;
        (sys.drive.ramp_end().is_none()).then_some(Rotating { sys, omega })
    }

    fn stator(&self) -> usize {
        self.sys.model.stator_index()
    }

    /// The coordinates kept in the reduced state, in order.
    fn kept(&self) -> impl Iterator<Item = usize> + '_ {
        (0..N).filter(move |&i| i != self.stator())
    }

    /// The lab state (stator at angle 0, speed omega) of a reduced state.
    pub fn phase(&self, z: &[f64]) -> Phase<N> {
        let mut q = [0.0; N];
        let mut v = [0.0; N];
        v[self.stator()] = self.omega;
        let m = N - 1;
        for (k, i) in self.kept().enumerate() {
            q[i] = z[k];
            v[i] = z[m + k];
        }
        Phase { q, v }
    }

    /// The reduced state of a lab state, seen from its stator (rotated back
    /// by the stator's angle).
    pub fn reduce(&self, y: &Phase<N>) -> Vec<f64> {
        let y = self.rotate(y, -y.q[self.stator()]);
        let mut z: Vec<f64> = self.kept().map(|i| y.q[i]).collect();
        z.extend(self.kept().map(|i| y.v[i]));
        z
    }

    /// The lab state turned about the axis by `angle`.
    pub fn rotate(&self, y: &Phase<N>, angle: f64) -> Phase<N> {
        let names = self.sys.model.coordinate_names();
        let (s, c) = angle.sin_cos();
        let mut out = *y;
        let ix = names.iter().position(|n| role(n) == Role::X);
        let iy = names.iter().position(|n| role(n) == Role::Y);
        if let (Some(ix), Some(iy)) = (ix, iy) {
            out.q[ix] = c * y.q[ix] - s * y.q[iy];
            out.q[iy] = s * y.q[ix] + c * y.q[iy];
            out.v[ix] = c * y.v[ix] - s * y.v[iy];
            out.v[iy] = s * y.v[ix] + c * y.v[iy];
        }
        for (i, n) in names.iter().enumerate() {
            if role(n) == Role::Angle {
                out.q[i] += angle;
            }
        }
        out
    }

    /// The rotation's generator on the reduced state.
    fn generator(&self, z: &[f64]) -> Vec<f64> {
        let names = self.sys.model.coordinate_names();
        let m = N - 1;
        let mut xi = vec![0.0; 2 * m];
        let kept: Vec<usize> = self.kept().collect();
        let pos = |r: Role| kept.iter().position(|&i| role(names[i]) == r);
        if let (Some(kx), Some(ky)) = (pos(Role::X), pos(Role::Y)) {
            xi[kx] = -z[ky];
            xi[ky] = z[kx];
            xi[m + kx] = -z[m + ky];
            xi[m + ky] = z[m + kx];
        }
        for (k, &i) in kept.iter().enumerate() {
            if role(names[i]) == Role::Angle {
                xi[k] = 1.0;
            }
        }
        xi
    }

    fn kinds(&self, mode: Mode, z: &[f64]) -> crate::rom::hybrid::Guards {
        self.sys.guards(0.0, &self.phase(z), mode, None).0
    }
}

fn guard_name(kind: GuardKind) -> &'static str {
    match kind {
        GuardKind::Onset => "contact onset",
        GuardKind::Separation => "lift-off",
        GuardKind::SlipReversal => "slip reversal",
        GuardKind::BreakAway => "break-away",
        GuardKind::RampEnd => "ramp end",
    }
}

impl<L: Lagrangian<N>, const N: usize> Hybrid for Rotating<L, N> {
    type Mode = Mode;

    fn dim(&self) -> usize {
        2 * (N - 1)
    }

    fn field(&self, mode: Mode, _t: f64, z: &[f64], dz: &mut [f64]) {
        let y = self.phase(z);
        let e = self.sys.evaluate(0.0, &y, mode);
        let m = N - 1;
        let xi = self.generator(z);
        for (k, i) in self.kept().enumerate() {
            dz[k] = y.v[i] - self.omega * xi[k];
            dz[m + k] = e.qdd[i] - self.omega * xi[m + k];
        }
    }

    fn guards(&self, mode: Mode, _t: f64, z: &[f64], out: &mut Vec<f64>) {
        let g = self.kinds(mode, z);
        out.clear();
        out.extend((0..g.n).map(|i| g.value[i]));
    }

    fn jump(&self, mode: Mode, guard: usize, _t: f64, z: &[f64]) -> (Mode, Vec<f64>) {
        let g = self.kinds(mode, z);
        let kind = g.kind[guard].expect("a guard of this mode");
        let (next, y) = self.sys.transition(0.0, &self.phase(z), mode, kind);
        (next, self.reduce(&y))
    }

    fn mode_of(&self, _t: f64, z: &[f64]) -> Mode {
        self.sys.initial_mode(0.0, &self.phase(z), true)
    }

    fn guard_name(&self, mode: Mode, guard: usize) -> &'static str {
        // The guard kinds of a mode do not depend on the state.
        let z = vec![0.0; self.dim()];
        self.kinds(mode, &z).kind[guard].map_or("?", guard_name)
    }

    fn scale(&self, i: usize) -> f64 {
        let m = N - 1;
        let names = self.sys.model.coordinate_names();
        let kept: Vec<usize> = self.kept().collect();
        let lateral = matches!(names[kept[i % m]], "x" | "y" | "rho");
        let s = if lateral { self.sys.clearance } else { 1.0 };
        if i < m {
            s
        } else {
            s * self.omega.abs().max(1.0)
        }
    }
}

/// A family of ROMs seen from the stator, `p -> Rotating`, with the kind
/// of steady state sought.
pub struct RomFamily<L, const N: usize, G: Fn(f64) -> RomSystem<L, N>> {
    /// The system at a parameter value.
    pub make: G,
    /// Equilibrium (synchronous whirl) or periodic orbit (autonomous).
    pub kind: Kind,
    /// The parameter's typical size.
    pub scale: f64,
}

impl<L: Lagrangian<N>, const N: usize, G: Fn(f64) -> RomSystem<L, N>> Family
    for RomFamily<L, N, G>
{
    type System = Rotating<L, N>;
    fn at(&self, p: f64) -> Rotating<L, N> {
        Rotating::new((self.make)(p)).expect("a constant speed drive")
    }
    fn kind(&self, _p: f64) -> Kind {
        self.kind
    }
    /// One drive revolution: an equilibrium's multipliers are those of the
    /// lab frame's periodic orbit over one turn of the stator.
    fn reference_time(&self, p: f64) -> f64 {
        std::f64::consts::TAU / self.at(p).omega.abs()
    }
    fn parameter_scale(&self) -> f64 {
        self.scale
    }
}
