//! The hybrid (piecewise smooth) system of a reduced-order model with the
//! contact law: its modes (free, in contact, stick, slip), the vector field
//! in each mode, the guard functions whose zero crossings change the mode, and
//! the transitions at those events.

use super::dense::{dot, Cholesky};
use super::phase::Phase;
use super::{ContactGeometry, Kinematics, Lagrangian};
use crate::model::contact::{ContactLaw, ContactState, FrictionLaw};
use crate::model::drive::Drive;
use crate::record::Sample;
use std::marker::PhantomData;

/// A model with everything it needs to run: contact law, drive, clearance.
#[derive(Debug, Clone, Copy)]
pub struct RomSystem<L, const N: usize> {
    /// The model.
    pub model: L,
    /// The contact law.
    pub law: ContactLaw,
    /// The drive.
    pub drive: Drive,
    /// A motor torque on the rotor \[N m\] beside a prescribed stator speed
    /// (eq. 4.3's `M_ext`, virtual work `M_ext delta alpha` on the model's
    /// [`Lagrangian::rotor_index`]); 0 without one.
    pub rotor_torque: f64,
    /// Radial clearance `delta = (D - d)/2` \[m\].
    pub clearance: f64,
    /// Parameters the `paper` law's equilibrium force needs: `(I2, m, d, K_t, K_tor)`.
    pub paper_params: (f64, f64, f64, f64, f64),
    /// The model's number of coordinates.
    pub dof: PhantomData<[f64; N]>,
}

/// The hybrid mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mode {
    /// No contact.
    Free,
    /// In contact, friction a function of the slip velocity (`paper`, `regularized`).
    Contact,
    /// In contact, slip held at zero (switch law).
    Stick,
    /// In contact, sliding with `sign(V_rel) = s` (switch law).
    Slip(f64),
    /// Contact decided in every evaluation by `rho > delta` (events not located).
    PerEvaluation,
}

/// Everything one evaluation of the vector field knows.
#[derive(Debug, Clone, Copy)]
pub struct Evaluation<const N: usize> {
    /// Accelerations.
    pub qdd: [f64; N],
    /// Contact geometry.
    pub geometry: ContactGeometry<N>,
    /// Normal force \[N\] (smooth extension inside a contact mode).
    pub f_n: f64,
    /// Friction force \[N\].
    pub f_t: f64,
    /// Contact state.
    pub state: ContactState,
    /// Drive torque \[N m\] (applied or, under a speed drive, the reaction).
    pub drive_torque: f64,
}

impl<L: Lagrangian<N>, const N: usize> RomSystem<L, N> {
    /// The `paper` law's "equilibrium" (pure rolling) friction force, eq. 3.27
    /// (4.4 under a speed drive), as the physical force on the rotor, the sign
    /// its sliding branch 3.26 has: for the modified model without imbalance it
    /// is the force that holds `V_rel' = 0` (at rest for 3.27; at `rho' = 0`
    /// for 4.4, whose printed denominator `d/2 - gamma` is a typo for 3.27's
    /// `d/2 + gamma`, see `docs/equations.md`).
    /// `tau` is the drive's torque now (a torque or motor drive).
    pub(crate) fn paper_equilibrium(&self, kin: &Kinematics, tau: Option<f64>) -> f64 {
        let (i2, m, d, k_t, k_tor) = self.paper_params;
        let gamma = 2.0 * i2 / (m * d);
        match tau {
            // Eq. 3.27.
            Some(tau) => -tau / (gamma + 0.5 * d),
            // Eq. 4.4, with omega t the prescribed stator angle, and the rotor
            // torque as in 3.27 (the rolling force from the energies).
            None => {
                // A bending angle derived from a wrapped whirl angle: the
                // periodic one, in (-pi, pi].
                let phi = kin.phi.unwrap_or_else(|| {
                    let d = kin.whirl - kin.theta;
                    d - std::f64::consts::TAU * (d / std::f64::consts::TAU).round()
                });
                (gamma * k_t * kin.rho.abs() * phi
                    - k_tor * (kin.theta - kin.alpha)
                    - self.rotor_torque)
                    / (0.5 * d + gamma)
            }
        }
    }

    /// Under a speed drive, replaces the stator row and column of the mass matrix
    /// by those of the identity, so that the system says `theta'' = a(t)` and stays
    /// symmetric positive definite (the column's terms `M_is a(t)` move to the
    /// right-hand side `b`), and takes the stator out of the friction's Jacobian.
    pub(crate) fn constrain_stator(
        &self,
        t: f64,
        mut mass: [[f64; N]; N],
        mut jac: [f64; N],
        b: &mut [f64; N],
    ) -> ([[f64; N]; N], [f64; N]) {
        if self.drive.speed(t).is_some() {
            let si = self.model.stator_index();
            let acc = self.drive.acceleration(t);
            for (i, (row, bi)) in mass.iter_mut().zip(b.iter_mut()).enumerate() {
                if i != si {
                    *bi -= row[si] * acc;
                    row[si] = 0.0;
                }
            }
            mass[si] = core::array::from_fn(|j| if j == si { 1.0 } else { 0.0 });
            b[si] = acc;
            jac[si] = 0.0;
        }
        (mass, jac)
    }

    /// Evaluates the vector field in a mode.
    #[inline(always)]
    pub fn evaluate(&self, t: f64, y: &Phase<N>, mode: Mode) -> Evaluation<N> {
        self.evaluate_with(t, y, mode, 0.0)
    }

    /// [`RomSystem::evaluate`], with the stick mode's constraint force
    /// chosen so that the slip speed decays at the rate `beta` \[1/s\]
    /// (`d slip/dt = -beta slip`) instead of staying what it is. On the
    /// stick manifold (slip 0) both are the same; off it (a state perturbed
    /// for a Jacobian) the slip's direction then has a multiplier
    /// `exp(-beta T)` over a period `T` instead of exactly 1, as the real
    /// sticking contact, which removes any slip, has.
    pub(crate) fn evaluate_with(
        &self,
        t: f64,
        y: &Phase<N>,
        mode: Mode,
        beta: f64,
    ) -> Evaluation<N> {
        let eom = self.model.equations_of_motion(&y.q, &y.v);
        let g = self.model.contact_geometry(&y.q, &y.v);
        let pen = g.rho - self.clearance;
        let f_n = match mode {
            Mode::Free => 0.0,
            Mode::PerEvaluation => self.law.normal_force(pen, g.rho_dot),
            _ => self.law.normal_force_unclamped(pen, g.rho_dot),
        };
        let mut force = eom.force;
        for (fi, gi) in force.iter_mut().zip(g.grad_rho.iter()) {
            *fi -= f_n * gi;
        }
        let ti = self.model.torque_index();
        let si = self.model.stator_index();
        let tau = self.drive.torque_at(y.v[ti]);
        if let Some(tau) = tau {
            force[ti] += tau;
        }
        force[self.model.rotor_index()] += self.rotor_torque;
        // The linear system, with theta'' = a(t) under a speed drive.
        let mut b = force;
        let (a, jac) = self.constrain_stator(t, eom.mass, g.slip_jacobian, &mut b);
        let lu = Cholesky::new(&a);
        let with_friction =
            |f_t: f64| -> [f64; N] { lu.solve(&core::array::from_fn(|i| b[i] + jac[i] * f_t)) };
        let (f_t, state, qdd) = match mode {
            Mode::Free => (0.0, ContactState::Free, lu.solve(&b)),
            Mode::Stick => {
                let x1 = lu.solve(&b);
                let x2 = lu.solve(&jac);
                let lambda = -(dot(&g.slip_jacobian, &x1) + g.slip_bias + beta * g.slip)
                    / dot(&g.slip_jacobian, &x2);
                (
                    lambda,
                    ContactState::Stick,
                    core::array::from_fn(|i| x1[i] + x2[i] * lambda),
                )
            }
            Mode::Slip(s) => {
                let f_t = self.law.sliding_force(s, f_n);
                (f_t, ContactState::Slip, with_friction(f_t))
            }
            Mode::Contact | Mode::PerEvaluation => {
                if f_n == 0.0 && mode == Mode::PerEvaluation {
                    (0.0, ContactState::Free, lu.solve(&b))
                } else {
                    let kin = self.model.kinematics(&y.q, &y.v);
                    let f_eq = self.paper_equilibrium(&kin, tau);
                    let (f_t, state) = self.law.friction_of_velocity(g.slip, f_n, f_eq);
                    (f_t, state, with_friction(f_t))
                }
            }
        };
        let drive_torque = match tau {
            Some(tau) => tau,
            None => {
                let mq: f64 = (0..N).map(|j| eom.mass[si][j] * qdd[j]).sum();
                mq - (force[si] + f_t * g.slip_jacobian[si])
            }
        };
        Evaluation {
            qdd,
            geometry: g,
            f_n,
            f_t,
            state,
            drive_torque,
        }
    }

    /// Mechanical energy `T + U + U_contact`.
    pub fn energy(&self, y: &Phase<N>, in_contact: bool) -> f64 {
        let pen = self.model.rho(&y.q) - self.clearance;
        let contact = if in_contact {
            0.5 * self.law.k_p * pen * pen
        } else {
            0.0
        };
        self.model.kinetic_energy(&y.q, &y.v) + self.model.potential_energy(&y.q) + contact
    }

    /// The mode a state starts in.
    pub fn initial_mode(&self, t: f64, y: &Phase<N>, locate: bool) -> Mode {
        if !locate && !self.law.friction.has_stick_mode() {
            return Mode::PerEvaluation;
        }
        let g = self.model.contact_geometry(&y.q, &y.v);
        if g.rho <= self.clearance
            || self
                .law
                .normal_force_unclamped(g.rho - self.clearance, g.rho_dot)
                <= 0.0
        {
            return Mode::Free;
        }
        self.contact_mode(t, y, g.slip)
    }

    pub(crate) fn contact_mode(&self, t: f64, y: &Phase<N>, slip: f64) -> Mode {
        match self.law.friction {
            // Frictionless: no stick phase to enter (with mu_s = 0 the stick
            // test and the break-away guard would trade modes forever at zero
            // slip); the tangential motion is free.
            FrictionLaw::Switch { mu_s, mu_k } if mu_s == 0.0 && mu_k == 0.0 => Mode::Contact,
            FrictionLaw::Switch { .. } => {
                if slip.abs() <= STICK_SPEED {
                    let e = self.evaluate(t, y, Mode::Stick);
                    if self.law.stick_holds(e.f_t, e.f_n) {
                        return Mode::Stick;
                    }
                    // Slip starts the way the unbalanced constraint force pushes.
                    return Mode::Slip(-e.f_t.signum());
                }
                Mode::Slip(slip.signum())
            }
            _ => Mode::Contact,
        }
    }

    /// Guard functions of a mode: the mode is valid while each is positive.
    /// `known` is what the evaluation at `(t, y)` in `mode` gave, if the caller has it.
    /// Returns the guards and whether the vector field had to be evaluated.
    pub(crate) fn guards(
        &self,
        t: f64,
        y: &Phase<N>,
        mode: Mode,
        known: Option<GuardInputs>,
    ) -> (Guards, bool) {
        let mut gs = Guards::default();
        let mut evaluated = false;
        let mut eval = || {
            known.unwrap_or_else(|| {
                evaluated = true;
                GuardInputs::of(&self.evaluate(t, y, mode))
            })
        };
        match mode {
            // Free while short of the wall, or (with contact damping) inside
            // it but receding faster than the damper lets the force turn
            // positive: max(delta - rho, -F_n,unclamped / K_p).
            Mode::Free => {
                let gap = if self.law.c_p > 0.0 {
                    let k = self.model.contact_geometry(&y.q, &y.v);
                    let g = self.clearance - k.rho;
                    g.max(g - self.law.c_p / self.law.k_p * k.rho_dot)
                } else {
                    self.clearance - self.model.rho(&y.q)
                };
                gs.push(GuardKind::Onset, gap)
            }
            Mode::PerEvaluation => {}
            Mode::Contact => gs.push(GuardKind::Separation, eval().f_n),
            Mode::Slip(s) => {
                let e = eval();
                gs.push(GuardKind::Separation, e.f_n);
                gs.push(GuardKind::SlipReversal, s * e.slip);
            }
            Mode::Stick => {
                let e = eval();
                gs.push(GuardKind::Separation, e.f_n);
                gs.push(GuardKind::BreakAway, self.law.stick_margin(e.f_t, e.f_n));
            }
        }
        if let Some(te) = self.drive.ramp_end() {
            gs.push(GuardKind::RampEnd, te - t);
        }
        (gs, evaluated)
    }

    /// The mode after a guard of `mode` reached zero at state `y`, and the state
    /// to restart from (velocities projected onto the stick constraint on entering stick).
    pub(crate) fn transition(
        &self,
        t: f64,
        y: &Phase<N>,
        mode: Mode,
        kind: GuardKind,
    ) -> (Mode, Phase<N>) {
        let next = match kind {
            GuardKind::RampEnd => mode,
            GuardKind::Onset => {
                let g = self.model.contact_geometry(&y.q, &y.v);
                self.contact_mode(t, y, g.slip)
            }
            GuardKind::Separation => Mode::Free,
            GuardKind::SlipReversal => {
                let e = self.evaluate(t, y, Mode::Stick);
                match mode {
                    Mode::Slip(s) if !self.law.stick_holds(e.f_t, e.f_n) => Mode::Slip(-s),
                    _ => Mode::Stick,
                }
            }
            GuardKind::BreakAway => {
                let e = self.evaluate(t, y, Mode::Stick);
                Mode::Slip(-e.f_t.signum())
            }
        };
        let y = if next == Mode::Stick && mode != Mode::Stick {
            self.project_on_stick(t, y)
        } else {
            *y
        };
        (next, y)
    }

    /// Removes the residual slip velocity with the impulse that conserves momentum
    /// (minimal kinetic-energy change), leaving a prescribed stator speed untouched.
    pub(crate) fn project_on_stick(&self, t: f64, y: &Phase<N>) -> Phase<N> {
        let eom = self.model.equations_of_motion(&y.q, &y.v);
        let g = self.model.contact_geometry(&y.q, &y.v);
        let mut unused = [0.0; N];
        let (a, jac) = self.constrain_stator(t, eom.mass, g.slip_jacobian, &mut unused);
        let x = Cholesky::new(&a).solve(&jac);
        let denom = dot(&g.slip_jacobian, &x);
        if !denom.is_finite() || denom.abs() < f64::MIN_POSITIVE {
            return *y;
        }
        let scale = g.slip / denom;
        let mut out = *y;
        for (vi, xi) in out.v.iter_mut().zip(x.iter()) {
            *vi -= xi * scale;
        }
        out
    }

    /// The record's sample of a state.
    /// The angles are the state's where it has them (`phi` a coordinate);
    /// `whirl` is the continuous whirl angle of a model that gives it only
    /// modulo 2 pi (see [`WhirlTrack`]).
    pub(crate) fn sample(&self, t: f64, y: &Phase<N>, mode: Mode, whirl: Option<f64>) -> Sample {
        let e = self.evaluate(t, y, mode);
        let k = self.model.kinematics(&y.q, &y.v);
        let (whirl, phi) = match (k.phi, whirl) {
            (Some(phi), _) => (k.whirl, phi),
            (None, Some(w)) => (w, w - k.theta),
            (None, None) => (k.whirl, k.whirl - k.theta),
        };
        let in_contact = e.state != ContactState::Free;
        Sample {
            t,
            x: k.x,
            y: k.y,
            rho: k.rho,
            rho_dot: k.rho_dot,
            whirl,
            whirl_rate: k.whirl_rate,
            theta: k.theta,
            theta_dot: k.theta_dot,
            phi,
            phi_dot: k.whirl_rate - k.theta_dot,
            alpha: k.alpha,
            alpha_dot: k.alpha_dot,
            psi: k.psi,
            psi_dot: k.psi_dot,
            f_n: if in_contact { e.f_n.max(0.0) } else { 0.0 },
            f_t: e.f_t,
            v_rel: e.geometry.slip,
            state: e.state,
            drive_torque: e.drive_torque,
            energy: self.energy(y, in_contact),
        }
    }
}

/// Below this slip speed \[m/s\] a contact that starts is taken as sticking (if the cone allows).
pub(crate) const STICK_SPEED: f64 = 1e-12;

/// Continues a whirl angle given modulo 2 pi (the Cartesian models' `atan2`)
/// into a continuous history along the integrated path, not from sample to
/// sample: near the axis the angle moves by many radians between samples
/// (issue 14, item 15). From the last tracked time the angle is carried
/// forward to every sample, event and accepted step end; where the chord's
/// angle change exceeds pi/2 the interval is halved on the dense output until
/// it does not (at most [`WHIRL_DEPTH`] times). That is sound while the path's
/// direction turns by less than pi/2 over one such interval (any accurate
/// step): the angle a path sweeps about a point is then less than
/// pi + pi/2, so a chord change within pi/2 is the sweep itself. A chord
/// sampled at the ends alone is not: a step whose arc passes just inside
/// the axis sweeps pi plus the arc's turning.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct WhirlTrack {
    /// Time and continuous angle last tracked.
    pub(crate) last: Option<(f64, f64)>,
}

/// Halvings of an interval at most when continuing the whirl angle (a pass
/// within `2^-WHIRL_DEPTH` of a step's length from the axis).
pub(crate) const WHIRL_DEPTH: u32 = 48;

/// The angle equal to `raw` modulo 2 pi nearest `near`.
pub(crate) fn nearest_turn(raw: f64, near: f64) -> f64 {
    raw + std::f64::consts::TAU * ((near - raw) / std::f64::consts::TAU).round()
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum GuardKind {
    Onset,
    Separation,
    SlipReversal,
    BreakAway,
    RampEnd,
}

#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Guards {
    pub(crate) n: usize,
    pub(crate) kind: [Option<GuardKind>; 3],
    pub(crate) value: [f64; 3],
}

impl Guards {
    pub(crate) fn push(&mut self, kind: GuardKind, value: f64) {
        self.kind[self.n] = Some(kind);
        self.value[self.n] = value;
        self.n += 1;
    }
}

/// What the guards need from an evaluation.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GuardInputs {
    pub(crate) f_n: f64,
    pub(crate) f_t: f64,
    pub(crate) slip: f64,
}

impl GuardInputs {
    pub(crate) fn of<const N: usize>(e: &Evaluation<N>) -> Self {
        GuardInputs {
            f_n: e.f_n,
            f_t: e.f_t,
            slip: e.geometry.slip,
        }
    }
}
