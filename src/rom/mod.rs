//! Reduced-order models (ROMs): Lagrangians and the equations of motion derived from them.
//!
//! Every model is defined by its energies, not by transcribed equations of motion:
//! the kinetic energy `T(q, q')`, the elastic potential `U(q)`, a Rayleigh
//! dissipation function `R(q, q')`, the radial position of the rotor centre
//! `rho(q)` (the contact gap is `rho - delta`) and the slip velocity of the
//! contact point `V_rel(q, q')` (the velocity conjugate to the friction force in
//! the virtual work). [`ad::equations_of_motion`] differentiates them
//! automatically (dual numbers) into
//!
//! `M(q) q'' = f(q, q')`, with `f = -(dM/dt q' - dT/dq) - dU/dq - dR/dq'`,
//!
//! and the contact geometry (gradient of `rho`, Jacobian of `V_rel` and its
//! time derivative). Models may override [`Lagrangian::equations_of_motion`]
//! and [`Lagrangian::contact_geometry`] with closed forms for speed; tests check
//! every override against the automatic derivation.
//!
//! See `docs/equations.md` for the energies of each model and the typos found
//! in the printed equations.

pub mod ad;
pub mod cantilever;
pub mod dense;
pub mod dop853;
pub mod events;
pub mod hybrid;
pub mod models;
pub mod phase;
pub mod rim;
pub mod simulate;
pub mod tilt;

use num_dual::DualNum;

/// A scalar the model energies can be evaluated on: `f64` or a dual number.
pub trait Scalar: DualNum<Primitive = f64> + Copy {}
impl<D: DualNum<Primitive = f64> + Copy> Scalar for D {}

/// Equations of motion at one state: `mass * q'' = force`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Eom<const N: usize> {
    /// Mass matrix `M(q)` (symmetric positive definite).
    pub mass: [[f64; N]; N],
    /// Generalized force without contact and drive: velocity-dependent inertia
    /// terms, elastic and dissipative forces.
    pub force: [f64; N],
}

/// Where the rotor touches the shell, as seen from the generalized coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactGeometry<const N: usize> {
    /// Distance of the rotor centre from the axis `|rho|` (the gap is `rho - delta`).
    pub rho: f64,
    /// Its rate.
    pub rho_dot: f64,
    /// `d rho / d q`: the normal force `F_n` acts as `-F_n grad_rho`.
    pub grad_rho: [f64; N],
    /// Slip velocity of the contact point `V_rel`.
    pub slip: f64,
    /// `d V_rel / d q'`: the friction force `F_t` acts as `F_t slip_jacobian`.
    pub slip_jacobian: [f64; N],
    /// `(d/dt slip_jacobian) q'`, so that `V_rel' = slip_jacobian q'' + slip_bias`.
    pub slip_bias: f64,
}

/// What a model's coordinates say about the rotor, in the common record's terms.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Kinematics {
    /// Rotor centre in the shell frame \[m\].
    pub x: f64,
    /// Rotor centre in the shell frame \[m\].
    pub y: f64,
    /// Radial position `rho` \[m\]: the polar models' signed coordinate
    /// (negative after a pass through the axis, the centre then at `|rho|` on
    /// the far side; the contact uses [`ContactGeometry::rho`]).
    pub rho: f64,
    /// Radial velocity \[m/s\].
    pub rho_dot: f64,
    /// Whirl (orbit) angle of the rotor centre `theta + phi` \[rad\], continuous
    /// from the state where `phi` is a coordinate; wrapped to (-pi, pi] by
    /// models in Cartesian coordinates (the engine continues it step by step).
    pub whirl: f64,
    /// Whirl rate \[rad/s\].
    pub whirl_rate: f64,
    /// Bending angle `phi` \[rad\] where it is a coordinate of the model (the
    /// integrated angle, recorded as it is); `None` where it is derived from a
    /// wrapped whirl angle.
    pub phi: Option<f64>,
    /// Stator (top disc) angle `theta` \[rad\].
    pub theta: f64,
    /// Stator rate \[rad/s\].
    pub theta_dot: f64,
    /// Rotor spin angle `alpha` \[rad\].
    pub alpha: f64,
    /// Rotor spin rate \[rad/s\].
    pub alpha_dot: f64,
    /// Tilt angle `psi` \[rad\] (5-DOF model; the tilting-disc models: the
    /// disc axis's angle from the vertical; 0 otherwise).
    pub psi: f64,
    /// Tilt rate \[rad/s\].
    pub psi_dot: f64,
}

impl PolarState {
    /// The state a sample records (a run's end state, to start from).
    pub fn of_sample(s: &crate::record::Sample) -> PolarState {
        PolarState {
            rho: s.rho,
            theta: s.theta,
            phi: s.phi,
            alpha: s.alpha,
            psi: s.psi,
            rho_dot: s.rho_dot,
            theta_dot: s.theta_dot,
            phi_dot: s.phi_dot,
            alpha_dot: s.alpha_dot,
            psi_dot: s.psi_dot,
        }
    }
}

/// A reduced-order model with `N` generalized coordinates, defined by its energies.
pub trait Lagrangian<const N: usize> {
    /// Short name (`rom.liao4`, ...).
    fn name(&self) -> &'static str;

    /// Names of the coordinates, in order.
    fn coordinate_names(&self) -> [&'static str; N];

    /// Kinetic energy `T(q, q')`, quadratic in `q'`.
    fn kinetic_energy<D: Scalar>(&self, q: &[D; N], v: &[D; N]) -> D;

    /// Elastic potential energy `U(q)` (the contact potential is the contact law's).
    fn potential_energy<D: Scalar>(&self, q: &[D; N]) -> D;

    /// Rayleigh dissipation function `R(q, q')`, quadratic in `q'`.
    fn dissipation<D: Scalar>(&self, q: &[D; N], v: &[D; N]) -> D;

    /// Distance of the rotor centre from the axis (`|rho|`; the contact gap is `rho - delta`).
    fn rho<D: Scalar>(&self, q: &[D; N]) -> D;

    /// Slip velocity of the rotor's contact point on the shell, linear in `q'`.
    fn slip_velocity<D: Scalar>(&self, q: &[D; N], v: &[D; N]) -> D;

    /// Index of the stator angle `theta` (prescribed under a speed drive).
    fn stator_index(&self) -> usize;

    /// Index of the coordinate the drive torque `M_ext` works on (its virtual work `M_ext delta q_i`).
    fn torque_index(&self) -> usize;

    /// Index of the rotor angle `alpha` (a motor torque on the rotor beside a
    /// prescribed stator speed works on it, eq. 4.3).
    fn rotor_index(&self) -> usize;

    /// The record's view of a state.
    fn kinematics(&self, q: &[f64; N], v: &[f64; N]) -> Kinematics;

    /// Coordinates of a state given in the dissertation's polar terms
    /// (`rho`, `theta`, `phi`, `alpha`, `psi` and their rates).
    #[allow(clippy::wrong_self_convention)]
    fn from_polar(&self, polar: &PolarState) -> ([f64; N], [f64; N]);

    /// Mass matrix and generalized forces; defaults to automatic differentiation.
    fn equations_of_motion(&self, q: &[f64; N], v: &[f64; N]) -> Eom<N>
    where
        Self: Sized,
    {
        ad::equations_of_motion(self, q, v)
    }

    /// Contact geometry; defaults to automatic differentiation.
    fn contact_geometry(&self, q: &[f64; N], v: &[f64; N]) -> ContactGeometry<N>
    where
        Self: Sized,
    {
        ad::contact_geometry(self, q, v)
    }
}

/// A state in the dissertation's polar coordinates, used for initial conditions.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PolarState {
    /// Radial position \[m\].
    pub rho: f64,
    /// Stator angle \[rad\].
    pub theta: f64,
    /// Bending angle: whirl angle minus stator angle \[rad\].
    pub phi: f64,
    /// Rotor angle \[rad\].
    pub alpha: f64,
    /// Tilt \[rad\].
    pub psi: f64,
    /// Radial velocity \[m/s\].
    pub rho_dot: f64,
    /// Stator rate \[rad/s\].
    pub theta_dot: f64,
    /// Bending rate \[rad/s\].
    pub phi_dot: f64,
    /// Rotor rate \[rad/s\].
    pub alpha_dot: f64,
    /// Tilt rate \[rad/s\].
    pub psi_dot: f64,
}
