//! The settings of the fixed-step multibody integration.

/// Settings of the fixed-step multibody integration.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RapierSettings {
    /// Time step \[s\]. The default, 2e-4, with the springs half implicit
    /// (`spring_implicitness` 0.5), damps the rod's modes numerically as
    /// backward Euler at 1e-4 does and keeps the shipped maps' labels
    /// (`docs/rig-maps.md`); the rig runs about 11x real time at N = 8 in sustained contact.
    pub dt: f64,
    /// Substeps per step (Rapier's `num_solver_iterations`).
    pub substeps: usize,
    /// Projected Gauss-Seidel sweeps per substep.
    pub pgs_iterations: usize,
    /// Below this slip speed the static friction coefficient applies \[m/s\].
    pub stick_speed: f64,
    /// Gravity on (along -z).
    pub gravity: bool,
    /// 3-D frames per simulated second sent to sinks.
    pub frame_rate: f64,
    /// Fraction of the backward-Euler numerical damping of the contact
    /// spring that is kept (0 < x <= 1; 1 is Rapier's plain soft contact).
    pub contact_numerical_damping: f64,
    /// How implicit the joint springs are, beta in [0.5, 1]: the spring force
    /// is taken at `q + beta h v+` (h the substep). Rapier's backward Euler is
    /// 1, which damps a mode of frequency omega by a ratio of about
    /// `beta omega h / 2`; beta < 1 is a joint damping of `-(1 - beta) k h` on
    /// each spring (stable for every stiffness from beta > 1/3 on). The
    /// default 0.5 at the default dt = 2e-4 is the numerical damping of
    /// backward Euler at 1e-4.
    pub spring_implicitness: f64,
    /// Tolerance of the iteration that solves the free accelerations with
    /// Rapier's linearized (implicit) gyroscopic and Coriolis terms, relative
    /// to the largest free acceleration (Rapier's own, 1e-13, solves them to
    /// rounding). Those terms weigh `rho` ~ dt x the links' angular speed
    /// against the mass matrix (1.5e-3 in the rig's whirl at dt = 1e-4) and
    /// linearize the step to an error of order `rho^2` (2e-6): the default
    /// 1e-6 solves them to that order, two iterations instead of four.
    pub coriolis_tolerance: f64,
    /// How implicit the gyroscopic and Coriolis forces are, theta in
    /// [0.5, 1]: the free accelerations are solved with them linearized at
    /// `v + theta h a`. Rapier's 1 (backward Euler) is first order in them
    /// and, on the spinning rod, feeds the free whirl above the critical
    /// speed by an amount that grows with the step (4.3a from rest at
    /// 150 rpm: the whirl reaches 9.2 / 11.4 / 19.3 mm at dt = 5e-5 / 1e-4
    /// / 2e-4); 0.5, the midpoint rule, is second order and a gyroscopic
    /// force does no work over the step (8.9 / 9.0 / 9.3 mm).
    pub coriolis_implicitness: f64,
}

impl RapierSettings {
    /// The substep Rapier integrates with: `dt / substeps` \[s\].
    pub fn substep(&self) -> f64 {
        self.dt / self.substeps.max(1) as f64
    }
}

impl Default for RapierSettings {
    fn default() -> Self {
        Self {
            dt: 2e-4,
            substeps: 1,
            pgs_iterations: 4,
            stick_speed: 1e-3,
            gravity: true,
            frame_rate: 60.0,
            contact_numerical_damping: 0.02,
            spring_implicitness: 0.5,
            coriolis_tolerance: 1e-6,
            coriolis_implicitness: 0.5,
        }
    }
}
