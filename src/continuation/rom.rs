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

/// The stick mode's slip decay rate over the drive speed (see
/// [`RomSystem::evaluate_with`]): a slip perturbation decays by `exp(-10)`
/// per radian the drive turns, so a sticking orbit's multiplier of that
/// direction is `exp(-10 omega T)`, not the spurious 1 of a stick mode that
/// keeps any slip it is given (which would make every sticking orbit look
/// like a fold and its corrector singular).
pub const STICK_DECAY: f64 = 10.0;

/// A start state whose slip speed is below this share of the clearance
/// times the drive speed is taken as sticking (where the stick holds): the
/// corrector's tolerance, not a physical threshold.
pub const STICK_TOL: f64 = 1e-6;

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
        let e = self
            .sys
            .evaluate_with(0.0, &y, mode, STICK_DECAY * self.omega.abs());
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
        let y = self.phase(z);
        let mode = self.sys.initial_mode(0.0, &y, true);
        // A corrected sticking orbit starts off the stick manifold by the
        // corrector's tolerance (the simulator's threshold is 1e-12 m/s):
        // within STICK_TOL of it, it sticks if the stick holds.
        if let Mode::Slip(_) = mode {
            let slip = self.sys.model.contact_geometry(&y.q, &y.v).slip;
            if slip.abs() <= STICK_TOL * self.sys.clearance * self.omega.abs() {
                let e = self.sys.evaluate(0.0, &y, Mode::Stick);
                if self.sys.law.stick_holds(e.f_t, e.f_n) {
                    return Mode::Stick;
                }
            }
        }
        mode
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

/// What a steady state of a ROM looks like in the lab frame, over one period.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct OrbitStats {
    /// Largest distance of the rotor centre from the axis \[m\].
    pub rho_max: f64,
    /// Its time mean \[m\].
    pub rho_mean: f64,
    /// Smallest \[m\].
    pub rho_min: f64,
    /// Mean whirl rate over the drive speed (1: synchronous forward whirl;
    /// rolling backward whirl: about `-d/(D-d)`).
    pub whirl_ratio: f64,
    /// Share of the period in contact.
    pub contact_fraction: f64,
    /// Share of the period in stick.
    pub stick_fraction: f64,
}

impl OrbitStats {
    /// The phase label of the sweeps' maps (`crate::analysis::phase`) for
    /// this steady state: `centred` without contact, `forward-whirl` /
    /// `backward-whirl` in sustained contact by the whirl's direction,
    /// `bumping` in between.
    pub fn label(&self) -> &'static str {
        use crate::analysis::phase::SUSTAINED;
        if self.contact_fraction <= 0.0 {
            "centred"
        } else if self.contact_fraction >= SUSTAINED && self.whirl_ratio > 0.0 {
            "forward-whirl"
        } else if self.contact_fraction >= SUSTAINED && self.whirl_ratio < 0.0 {
            "backward-whirl"
        } else {
            "bumping"
        }
    }
}

impl<L: Lagrangian<N>, const N: usize> Rotating<L, N> {
    /// The lab-frame statistics of a steady state (an equilibrium's are
    /// those of its one state; an orbit's sampled at 512 instants).
    pub fn statistics(
        &self,
        st: &super::orbit::Steady<Mode>,
        flow_settings: &super::flow::FlowSettings,
    ) -> Option<OrbitStats> {
        let mut rho = Vec::new();
        let mut whirl = 0.0;
        let (mut contact, mut stick) = (0.0, 0.0);
        let mut count = 0.0;
        let mut add = |z: &[f64], mode: Mode| {
            let y = self.phase(z);
            let k = self.sys.model.kinematics(&y.q, &y.v);
            rho.push(k.rho);
            whirl += k.whirl_rate;
            count += 1.0;
            if !matches!(mode, Mode::Free) {
                contact += 1.0;
            }
            if mode == Mode::Stick {
                stick += 1.0;
            }
        };
        if st.period == 0.0 {
            add(&st.x, st.mode);
        } else {
            let k = 512;
            let times: Vec<f64> = (0..k).map(|i| st.period * i as f64 / k as f64).collect();
            let mode0 = self.mode_of(0.0, &st.x);
            let mut samples = vec![(st.x.clone(), mode0)];
            let mut obs = |t: f64, z: &[f64], m: Mode| {
                if samples.len() < times.len() && t == times[samples.len()] {
                    samples.push((z.to_vec(), m));
                }
            };
            super::flow::flow(
                self,
                mode0,
                0.0,
                &st.x,
                st.period,
                false,
                flow_settings,
                &times[1..],
                &mut obs,
            )
            .ok()?;
            for (z, m) in &samples {
                add(z, *m);
            }
        }
        let n = rho.len() as f64;
        Some(OrbitStats {
            rho_max: rho.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            rho_mean: rho.iter().sum::<f64>() / n,
            rho_min: rho.iter().copied().fold(f64::INFINITY, f64::min),
            whirl_ratio: whirl / count / self.omega,
            contact_fraction: contact / count,
            stick_fraction: stick / count,
        })
    }
}
