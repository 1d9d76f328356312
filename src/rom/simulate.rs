//! Time integration of a reduced-order model with the contact law: a hybrid
//! (piecewise smooth) system whose modes are *free*, *in contact* (laws that
//! are functions of the slip velocity), *stick* and *slip* (switch law).
//!
//! Inside a mode the vector field is smooth (the contact force uses its smooth
//! extension), so the integrator's error control sees no kink. Mode changes are
//! located as zero crossings of guard functions on the integrator's dense
//! output (Illinois root finding), and the integration restarts at the event:
//! contact onset (`rho = delta`), separation (`F_n = 0`), slip reversal
//! (`V_rel = 0`), stick break-away (`|F_stick| = mu_s F_n`) and the end of a
//! speed ramp. The adaptive method is Dormand-Prince 8(5) ([`super::dop853`]:
//! the `differential-equations` crate's DOP853 with the dense output computed
//! only for the steps that need it), the fixed-step one the crate's classic
//! RK4, both driven through a [`Solout`] that streams samples.

use super::dense::{dot, Cholesky};
use super::dop853::{Dop853, StepError};
use super::{ContactGeometry, Kinematics, Lagrangian};
use crate::contact::{ContactLaw, ContactState, FrictionLaw};
use crate::record::{Outcome, Sample, Sink};
use differential_equations::interpolate::Interpolation;
use differential_equations::ode::{solve_ode, OrdinaryNumericalMethod, ODE};
use differential_equations::prelude::{ControlFlag, ExplicitRungeKutta, Solout, Solution};
use differential_equations::traits::State;
use std::cell::Cell;
use std::marker::PhantomData;

/// What drives the stator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Drive {
    /// A constant torque \[N m\] on the model's torque coordinate.
    Torque(f64),
    /// The stator angle is prescribed: `theta' = omega(t)`, a ramp from
    /// `omega0` to `omega1` over `ramp_time`, then constant (`ramp_time = 0`:
    /// constant speed `omega1`).
    Speed {
        /// Speed at t = 0 \[rad/s\].
        omega0: f64,
        /// Final speed \[rad/s\].
        omega1: f64,
        /// Duration of the ramp \[s\].
        ramp_time: f64,
    },
}

impl Drive {
    /// A constant speed drive.
    pub fn constant_speed(omega: f64) -> Self {
        Drive::Speed {
            omega0: omega,
            omega1: omega,
            ramp_time: 0.0,
        }
    }

    /// Prescribed stator speed at time `t`, if the drive prescribes one.
    pub fn speed(&self, t: f64) -> Option<f64> {
        match *self {
            Drive::Torque(_) => None,
            Drive::Speed {
                omega0,
                omega1,
                ramp_time,
            } => Some(if t < ramp_time {
                omega0 + (omega1 - omega0) * t / ramp_time
            } else {
                omega1
            }),
        }
    }

    fn acceleration(&self, t: f64) -> f64 {
        match *self {
            Drive::Speed {
                omega0,
                omega1,
                ramp_time,
            } if t < ramp_time => (omega1 - omega0) / ramp_time,
            _ => 0.0,
        }
    }

    fn ramp_end(&self) -> Option<f64> {
        match *self {
            Drive::Speed { ramp_time, .. } if ramp_time > 0.0 => Some(ramp_time),
            _ => None,
        }
    }
}

/// The integration method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Adaptive Dormand-Prince 8(5) with dense output.
    Dop853 {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
        /// Largest step \[s\] (0: no limit).
        max_step: f64,
    },
    /// Classic fixed-step fourth-order Runge-Kutta (the dissertation's choice).
    Rk4 {
        /// Step \[s\].
        dt: f64,
    },
}

/// Integrator settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Integrator {
    /// The method.
    pub method: Method,
    /// Locate mode changes on the dense output (true) or switch at the end of the
    /// step that crossed (false; with `paper` and `regularized` laws contact is
    /// then decided in every evaluation, as in App. C's Matlab code).
    pub locate_events: bool,
}

/// A model with everything it needs to run: contact law, drive, clearance.
#[derive(Debug, Clone, Copy)]
pub struct RomSystem<L, const N: usize> {
    /// The model.
    pub model: L,
    /// The contact law.
    pub law: ContactLaw,
    /// The drive.
    pub drive: Drive,
    /// Radial clearance `delta = (D - d)/2` \[m\].
    pub clearance: f64,
    /// The printed "equilibrium" friction force of the `paper` law (eq. 3.27 /
    /// 4.4) is written for the dissertation's sign convention; +1 for
    /// Melakhessou's virtual work (B.15), -1 for the modified model's (3.6).
    pub paper_sign: f64,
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

/// Position and velocity of an `N`-coordinate model: the integrator's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Phase<const N: usize> {
    /// Generalized coordinates.
    pub q: [f64; N],
    /// Generalized velocities.
    pub v: [f64; N],
}

impl<const N: usize> State<f64> for Phase<N> {
    fn len(&self) -> usize {
        2 * N
    }
    fn get_component(&self, i: usize) -> f64 {
        if i < N {
            self.q[i]
        } else {
            self.v[i - N]
        }
    }
    fn set_component(&mut self, i: usize, value: f64) {
        if i < N {
            self.q[i] = value
        } else {
            self.v[i - N] = value
        }
    }
    fn map_components_mut<F: FnMut(usize, &mut f64)>(&mut self, mut f: F) {
        for (i, x) in self.q.iter_mut().enumerate() {
            f(i, x)
        }
        for (i, x) in self.v.iter_mut().enumerate() {
            f(i + N, x)
        }
    }
    fn zeros_like(&self) -> Self {
        Self::zeros()
    }
    fn zeros() -> Self {
        Phase {
            q: [0.0; N],
            v: [0.0; N],
        }
    }
    fn mul_add_assign(&mut self, alpha: f64, other: &Self) {
        for i in 0..N {
            self.q[i] += alpha * other.q[i];
            self.v[i] += alpha * other.v[i];
        }
    }
    fn scale_mut(&mut self, alpha: f64) {
        for i in 0..N {
            self.q[i] *= alpha;
            self.v[i] *= alpha;
        }
    }
}

impl<const N: usize> Phase<N> {
    fn is_finite(&self) -> bool {
        self.q.iter().chain(self.v.iter()).all(|x| x.is_finite())
    }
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
    fn paper_equilibrium(&self, kin: &Kinematics) -> f64 {
        let (i2, m, d, k_t, k_tor) = self.paper_params;
        let gamma = 2.0 * i2 / (m * d);
        let printed = match self.drive {
            // Eq. 3.27.
            Drive::Torque(tau) => -tau / (gamma + 0.5 * d),
            // Eq. 4.4, with omega t the prescribed stator angle.
            Drive::Speed { .. } => {
                let phi = kin.whirl - kin.theta;
                (gamma * k_t * kin.rho * phi - k_tor * (kin.theta - kin.alpha)) / (0.5 * d - gamma)
            }
        };
        self.paper_sign * printed
    }

    /// Under a speed drive, replaces the stator row and column of the mass matrix
    /// by those of the identity, so that the system says `theta'' = a(t)` and stays
    /// symmetric positive definite (the column's terms `M_is a(t)` move to the
    /// right-hand side `b`), and takes the stator out of the friction's Jacobian.
    fn constrain_stator(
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
        if let Drive::Torque(tau) = self.drive {
            force[ti] += tau;
        }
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
                let lambda =
                    -(dot(&g.slip_jacobian, &x1) + g.slip_bias) / dot(&g.slip_jacobian, &x2);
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
                    let f_eq = self.paper_equilibrium(&kin);
                    let (f_t, state) = self.law.friction_of_velocity(g.slip, f_n, f_eq);
                    (f_t, state, with_friction(f_t))
                }
            }
        };
        let drive_torque = match self.drive {
            Drive::Torque(tau) => tau,
            Drive::Speed { .. } => {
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
        let k = self.model.kinematics(&y.q, &y.v);
        if g.rho <= self.clearance
            || self
                .law
                .normal_force_unclamped(g.rho - self.clearance, k.rho_dot)
                <= 0.0
        {
            return Mode::Free;
        }
        self.contact_mode(t, y, g.slip)
    }

    fn contact_mode(&self, t: f64, y: &Phase<N>, slip: f64) -> Mode {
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
    fn guards(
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
                    let k = self.model.kinematics(&y.q, &y.v);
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
    fn transition(&self, t: f64, y: &Phase<N>, mode: Mode, kind: GuardKind) -> (Mode, Phase<N>) {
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
    fn project_on_stick(&self, t: f64, y: &Phase<N>) -> Phase<N> {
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
    fn sample(&self, t: f64, y: &Phase<N>, mode: Mode, unwrap: &mut WhirlUnwrap) -> Sample {
        let e = self.evaluate(t, y, mode);
        let k = self.model.kinematics(&y.q, &y.v);
        let whirl = unwrap.unwrap(k.whirl);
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
            phi: whirl - k.theta,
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

/// First step after a (re)start \[s\]; the controller grows it by up to 10x per step.
const RESTART_STEP: f64 = 1e-6;

/// Below this slip speed \[m/s\] a contact that starts is taken as sticking (if the cone allows).
const STICK_SPEED: f64 = 1e-12;

/// Unwraps an angle given modulo 2 pi into a continuous history.
#[derive(Debug, Clone, Copy, Default)]
struct WhirlUnwrap {
    last: Option<f64>,
}

impl WhirlUnwrap {
    fn unwrap(&mut self, raw: f64) -> f64 {
        let out = match self.last {
            None => raw,
            Some(last) => {
                raw + std::f64::consts::TAU * ((last - raw) / std::f64::consts::TAU).round()
            }
        };
        self.last = Some(out);
        out
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum GuardKind {
    Onset,
    Separation,
    SlipReversal,
    BreakAway,
    RampEnd,
}

#[derive(Debug, Clone, Copy, Default)]
struct Guards {
    n: usize,
    kind: [Option<GuardKind>; 3],
    value: [f64; 3],
}

impl Guards {
    fn push(&mut self, kind: GuardKind, value: f64) {
        self.kind[self.n] = Some(kind);
        self.value[self.n] = value;
        self.n += 1;
    }
}

/// Statistics of a finished integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct RunStats {
    /// Accepted integrator steps.
    pub steps: u64,
    /// Evaluations of the vector field (including event location and samples).
    pub evaluations: u64,
    /// Mode changes located.
    pub events: u64,
    /// Samples emitted.
    pub samples: u64,
}

/// Why an integration stopped early.
#[derive(Debug, Clone, PartialEq)]
pub struct Divergence {
    /// Time of the last good state \[s\].
    pub t: f64,
    /// The last good state (coordinates, velocities).
    pub q: Vec<f64>,
    /// The last good velocities.
    pub v: Vec<f64>,
    /// What happened.
    pub reason: String,
}

/// Output schedule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Schedule {
    /// End time \[s\].
    pub duration: f64,
    /// Samples per second.
    pub sample_rate: f64,
}

/// What the guards need from an evaluation.
#[derive(Debug, Clone, Copy)]
struct GuardInputs {
    f_n: f64,
    f_t: f64,
    slip: f64,
}

impl GuardInputs {
    fn of<const N: usize>(e: &Evaluation<N>) -> Self {
        GuardInputs {
            f_n: e.f_n,
            f_t: e.f_t,
            slip: e.geometry.slip,
        }
    }
}

/// The last evaluation of the vector field: time, state, mode and what the guards need.
type LastEvaluation<const N: usize> = Cell<Option<(f64, Phase<N>, Mode, GuardInputs)>>;

/// Counts evaluations through the ODE wrapper and keeps the last one, so
/// that the guards at the end of a step reuse the integrator's evaluation there.
struct Field<'a, L, const N: usize> {
    sys: &'a RomSystem<L, N>,
    mode: &'a Cell<Mode>,
    evals: &'a Cell<u64>,
    last: &'a LastEvaluation<N>,
}

impl<L: Lagrangian<N>, const N: usize> ODE<f64, Phase<N>> for Field<'_, L, N> {
    fn diff(&self, t: f64, y: &Phase<N>, dydt: &mut Phase<N>) {
        self.evals.set(self.evals.get() + 1);
        let mode = self.mode.get();
        let e = self.sys.evaluate(t, y, mode);
        self.last.set(Some((t, *y, mode, GuardInputs::of(&e))));
        dydt.q = y.v;
        dydt.v = e.qdd;
    }
}

struct Output<'a, L, const N: usize> {
    sys: &'a RomSystem<L, N>,
    mode: &'a Cell<Mode>,
    evals: &'a Cell<u64>,
    last: &'a LastEvaluation<N>,
    sink: &'a mut dyn Sink,
    schedule: Schedule,
    locate: bool,
    next_sample: u64,
    last_sample: u64,
    guards: Guards,
    armed: [bool; 3],
    /// Guards that were at or below zero at the last (re)start: if one is
    /// still there after the first step, the state violates the mode (a
    /// grazing contact, an initial state on the boundary) and the mode
    /// changes at the restart time.
    pending: [bool; 3],
    unwrap: WhirlUnwrap,
    stats: RunStats,
    last_good: (f64, Phase<N>),
    failure: Option<String>,
    io_error: Option<std::io::Error>,
    events_at_same_time: u32,
    last_event_t: f64,
}

impl<L: Lagrangian<N>, const N: usize> Output<'_, L, N> {
    fn sample_time(&self, k: u64) -> f64 {
        (k as f64 / self.schedule.sample_rate).min(self.schedule.duration)
    }

    fn emit(&mut self, t: f64, y: &Phase<N>) {
        let s = self.sys.sample(t, y, self.mode.get(), &mut self.unwrap);
        self.evals.set(self.evals.get() + 1);
        self.stats.samples += 1;
        if let Err(e) = self.sink.sample(&s) {
            self.io_error.get_or_insert(e);
        }
    }

    fn emit_until<I: Interpolation<f64, Phase<N>> + ?Sized>(
        &mut self,
        t_end: f64,
        y_end: &Phase<N>,
        interp: &mut I,
    ) {
        while self.next_sample <= self.last_sample {
            let ts = self.sample_time(self.next_sample);
            if ts > t_end + 1e-12 * t_end.abs().max(1.0) {
                break;
            }
            let y = if (ts - t_end).abs() <= 1e-12 * t_end.abs().max(1.0) {
                *y_end
            } else {
                interp.interpolate(ts).unwrap_or(*y_end)
            };
            self.emit(ts, &y);
            self.next_sample += 1;
        }
    }

    /// Guards at `(t, y)` in the current mode, reusing the last evaluation if it was there.
    fn guards_at(&mut self, t: f64, y: &Phase<N>) -> Guards {
        let mode = self.mode.get();
        let known = match self.last.get() {
            Some((tl, yl, ml, e)) if tl == t && yl == *y && ml == mode => Some(e),
            _ => None,
        };
        let (gs, evaluated) = self.sys.guards(t, y, mode, known);
        if evaluated {
            self.evals.set(self.evals.get() + 1);
        }
        gs
    }

    fn reset_guards(&mut self, t: f64, y: &Phase<N>) {
        self.guards = self.guards_at(t, y);
        for i in 0..self.guards.n {
            self.armed[i] = self.guards.value[i] > 0.0;
            self.pending[i] = !self.armed[i];
        }
    }

    /// Locates the zero of guard `i` on `(ta, tb]` by the Illinois method.
    fn locate<I: Interpolation<f64, Phase<N>> + ?Sized>(
        &mut self,
        i: usize,
        (mut ta, mut ga): (f64, f64),
        (mut tb, mut gb): (f64, f64),
        interp: &mut I,
    ) -> f64 {
        let mode = self.mode.get();
        let mut side = 0i8;
        for _ in 0..80 {
            if (tb - ta).abs() <= 4.0 * f64::EPSILON * tb.abs().max(1.0) {
                break;
            }
            let tm = (ta * gb - tb * ga) / (gb - ga);
            let tm = if tm.is_finite() && tm > ta && tm < tb {
                tm
            } else {
                0.5 * (ta + tb)
            };
            let Ok(ym) = interp.interpolate(tm) else {
                break;
            };
            let (gs, evaluated) = self.sys.guards(tm, &ym, mode, None);
            let gm = gs.value[i];
            if evaluated {
                self.evals.set(self.evals.get() + 1);
            }
            if gm > 0.0 {
                ta = tm;
                ga = gm;
                if side == -1 {
                    gb *= 0.5;
                }
                side = -1;
            } else {
                tb = tm;
                gb = gm;
                if side == 1 {
                    ga *= 0.5;
                }
                side = 1;
            }
        }
        tb
    }
}

impl<L: Lagrangian<N>, const N: usize> Solout<f64, Phase<N>> for Output<'_, L, N> {
    fn solout<I>(
        &mut self,
        t_curr: f64,
        t_prev: f64,
        y_curr: &Phase<N>,
        _y_prev: &Phase<N>,
        interp: &mut I,
        _solution: &mut Solution<f64, Phase<N>>,
    ) -> ControlFlag<f64, Phase<N>>
    where
        I: Interpolation<f64, Phase<N>> + ?Sized,
    {
        if t_curr == t_prev {
            // Start (or restart after an event): guards of the current mode.
            if self.stats.steps == 0 && self.stats.samples == 0 {
                self.emit_until(t_curr, y_curr, interp);
            }
            self.reset_guards(t_curr, y_curr);
            return ControlFlag::Continue;
        }
        self.stats.steps += 1;
        if !y_curr.is_finite() {
            self.failure = Some("the state became non-finite".into());
            return ControlFlag::Terminate;
        }
        // Guards at the end of the step.
        let mode = self.mode.get();
        let new = self.guards_at(t_curr, y_curr);
        let mut event: Option<(f64, usize)> = None;
        for i in 0..new.n {
            if self.pending[i] && new.value[i] <= 0.0 && event.is_none() {
                // Still violated after the first step: change mode at its start.
                event = Some((t_prev, i));
            }
        }
        self.pending = [false; 3];
        for i in 0..new.n {
            if self.armed[i] && new.value[i] <= 0.0 {
                let te = if self.locate {
                    self.locate(
                        i,
                        (t_prev, self.guards.value[i]),
                        (t_curr, new.value[i]),
                        interp,
                    )
                } else {
                    t_curr
                };
                if event.is_none_or(|(t0, _)| te < t0) {
                    event = Some((te, i));
                }
            }
        }
        match event {
            None => {
                // The runaway check applies to a state the run keeps: a free
                // step that ends deep in the shell has crossed the contact
                // guard and is cut back to the contact onset (the event below),
                // so checking before event location flagged free flight
                // through the shell as a runaway.
                let pen = self.sys.model.rho(&y_curr.q) - self.sys.clearance;
                if pen > self.sys.clearance {
                    self.failure = Some(format!(
                        "runaway: the rotor penetrates the shell by {:.4e} m, more than the clearance {:.4e} m",
                        pen, self.sys.clearance
                    ));
                    return ControlFlag::Terminate;
                }
                self.emit_until(t_curr, y_curr, interp);
                for i in 0..new.n {
                    self.armed[i] |= new.value[i] > 0.0;
                }
                self.guards = new;
                self.last_good = (t_curr, *y_curr);
                ControlFlag::Continue
            }
            Some((te, i)) => {
                let ye = if te >= t_curr {
                    *y_curr
                } else {
                    interp.interpolate(te).unwrap_or(*y_curr)
                };
                self.emit_until(te, &ye, interp);
                let kind = self.guards.kind[i].expect("guard kind");
                let (next, ye) = self.sys.transition(te, &ye, mode, kind);
                self.stats.events += 1;
                if (te - self.last_event_t).abs() <= 1e-12 * te.abs().max(1.0) {
                    self.events_at_same_time += 1;
                    if self.events_at_same_time > 100 {
                        self.failure = Some(format!(
                            "mode chattering: more than 100 mode changes at t = {te}"
                        ));
                        return ControlFlag::Terminate;
                    }
                } else {
                    self.events_at_same_time = 0;
                }
                self.last_event_t = te;
                self.mode.set(next);
                self.reset_guards(te, &ye);
                self.last_good = (te, ye);
                if self.schedule.duration - te <= 2.0 * RESTART_STEP {
                    // Too close to the end for a restart: finish the last sliver in the new mode's
                    // guards but without re-integrating (at most a few microseconds).
                    return ControlFlag::Continue;
                }
                ControlFlag::ModifyState(te, ye)
            }
        }
    }
}

/// Integrates `sys` from `y0` and streams samples into `sink`.
///
/// Returns the statistics, or where and why the run diverged (the samples
/// up to then have been delivered). The sink's `finish` is called either way.
pub fn simulate<L: Lagrangian<N>, const N: usize>(
    sys: &RomSystem<L, N>,
    y0: Phase<N>,
    integrator: &Integrator,
    schedule: Schedule,
    sink: &mut dyn Sink,
) -> Result<(RunStats, Outcome), std::io::Error> {
    let locate = integrator.locate_events;
    let mode = Cell::new(sys.initial_mode(0.0, &y0, locate));
    let evals = Cell::new(0u64);
    let last = Cell::new(None);
    let last_sample = (schedule.duration * schedule.sample_rate + 1e-9).floor() as u64;
    let field = Field {
        sys,
        mode: &mode,
        evals: &evals,
        last: &last,
    };
    let mut out = Output {
        sys,
        mode: &mode,
        evals: &evals,
        last: &last,
        sink,
        schedule,
        locate,
        next_sample: 0,
        last_sample,
        guards: Guards::default(),
        armed: [false; 3],
        pending: [false; 3],
        unwrap: WhirlUnwrap::default(),
        stats: RunStats::default(),
        last_good: (0.0, y0),
        failure: None,
        io_error: None,
        events_at_same_time: 0,
        last_event_t: f64::NAN,
    };
    let result = match integrator.method {
        Method::Dop853 {
            rtol,
            atol,
            max_step,
        } => {
            let h_max = if max_step > 0.0 {
                max_step
            } else {
                f64::INFINITY
            };
            let mut m = Dop853::new(&field, rtol, atol, h_max);
            run_dop853(&mut m, schedule.duration, &y0, &mut out)
        }
        Method::Rk4 { dt } => {
            let mut m = ExplicitRungeKutta::rk4(dt).max_steps(usize::MAX);
            run_method(&mut m, &field, schedule.duration, &y0, &mut out)
        }
    };
    let mut stats = out.stats;
    stats.evaluations = evals.get();
    let outcome = match (result, out.failure.take()) {
        (_, Some(reason)) => Outcome::Diverged {
            t: out.last_good.0,
            reason,
        },
        (Err(reason), None) => Outcome::Diverged {
            t: out.last_good.0,
            reason,
        },
        (Ok(()), None) => {
            // Make sure the final sample is out.
            let (t, y) = out.last_good;
            if out.next_sample <= out.last_sample && (t - schedule.duration).abs() < 1e-9 {
                out.emit(schedule.duration, &y);
            }
            Outcome::Completed
        }
    };
    if let Some(e) = out.io_error.take() {
        return Err(e);
    }
    out.sink.finish(&outcome)?;
    Ok((stats, outcome))
}

fn run_method<S, L, const N: usize>(
    method: &mut S,
    field: &Field<'_, L, N>,
    duration: f64,
    y0: &Phase<N>,
    out: &mut Output<'_, L, N>,
) -> Result<(), String>
where
    S: OrdinaryNumericalMethod<f64, Phase<N>> + Interpolation<f64, Phase<N>>,
    L: Lagrangian<N>,
{
    match solve_ode(method, field, 0.0, duration, y0, out) {
        Ok(_) => Ok(()),
        Err(e) => Err(format!("integrator failure: {e:?}")),
    }
}

/// The loop of `differential-equations`' `solve_ode` around our DOP853.
fn run_dop853<L: Lagrangian<N>, const N: usize>(
    m: &mut Dop853<'_, Field<'_, L, N>, N>,
    tf: f64,
    y0: &Phase<N>,
    out: &mut Output<'_, L, N>,
) -> Result<(), String> {
    let mut solution = Solution::new();
    let tiny = 10.0 * f64::EPSILON;
    m.restart(0.0, y0, RESTART_STEP);
    let y = *m.y();
    match out.solout(0.0, 0.0, &y, &y, m, &mut solution) {
        ControlFlag::Continue => {}
        ControlFlag::ModifyState(tm, ym) => m.restart(tm, &ym, RESTART_STEP),
        ControlFlag::Terminate => return Ok(()),
    }
    loop {
        if m.t() + m.h() - tf > 0.0 {
            let h = tf - m.t();
            if h.abs() < tiny {
                return Ok(());
            }
            m.set_h(h);
        }
        match m.step() {
            Ok(true) => {}
            Ok(false) => continue,
            Err(StepError::StepSize(t)) => {
                return Err(format!(
                    "integrator failure: step size too small at t = {t}"
                ))
            }
            Err(StepError::Stiffness(t)) => {
                return Err(format!("integrator failure: stiffness detected at t = {t}"))
            }
        }
        let (t, tp, y, yp) = (m.t(), m.t_prev(), *m.y(), *m.y_prev());
        match out.solout(t, tp, &y, &yp, m, &mut solution) {
            ControlFlag::Continue => {}
            ControlFlag::ModifyState(tm, ym) => m.restart(tm, &ym, RESTART_STEP),
            ControlFlag::Terminate => return Ok(()),
        }
        if (tf - m.t()).abs() <= tiny {
            return Ok(());
        }
    }
}
