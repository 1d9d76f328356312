//! The reduced-order models, each stated by its energies (see `docs/equations.md`).
//!
//! | model | coordinates | drive torque works on | source |
//! |---|---|---|---|
//! | `rom.melakhessou4` | rho, theta, phi, alpha | theta | App. B: B.8, B.14, B.15 |
//! | `rom.liao4` | rho, theta, phi, alpha | alpha | Sec. 3.1.2: 3.3, 3.5, 3.6 |
//! | `rom.liao3` | `rom.liao4` with theta prescribed | (speed drive) | Sec. 4.2: theta = omega t |
//! | `rom.liao5` | rho, theta, phi, alpha, psi | alpha | Sec. 3.1.4: 3.39-3.43 |
//! | `rom.exact4` | x, y, theta, alpha | theta | a bending energy that cannot wind up |
//! | `rom.exact3` | `rom.exact4` with theta prescribed | (speed drive) | |
//! | `rom.tilt6` | x, y, a, b (tilts), theta, alpha | theta | the tilting disc on the rod's 2 x 2 stiffness ([`super::tilt`]) |
//! | `rom.tilt5` | `rom.tilt6` with theta prescribed | (speed drive) | |

use super::{ContactGeometry, Eom, Kinematics, Lagrangian, PolarState, Scalar};
use crate::model::params::RomParams;

/// `|x|` of a scalar or dual number (derivative `sign(x)`, taken as +1 at 0).
fn abs<D: Scalar>(x: D) -> D {
    if x < 0.0 {
        -x
    } else {
        x
    }
}

/// Which variant of the two-section model of Sec. 3.1.2 / App. B.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TwoSectionVariant {
    /// Melakhessou et al. (2003), App. B: lateral mass `m` (`m + m_b ~ m`, B.7),
    /// friction and drive torque as in B.15 (`M_ext delta theta`).
    Melakhessou,
    /// The dissertation's modified model, Sec. 3.1.2: lateral mass `m + m_b`,
    /// drive torque on the rotor (`M_ext delta alpha`, eq. 3.6).
    Liao,
}

/// The 4-DOF two-section model: coordinates `[rho, theta, phi, alpha]`.
///
/// `T = 1/2 I1 theta'^2 + 1/2 M_l (rho'^2 + rho^2 w^2) + 1/2 (I2 + m_b e^2) alpha'^2
///      + m_b e alpha' (rho w cos b - rho' sin b)`, `w = theta' + phi'`, `b = alpha - theta - phi`;
/// `U = 1/2 K_r (rho - rho0)^2 + 1/2 K_t (rho phi)^2 + 1/2 K_tor (alpha - theta)^2`;
/// `R = 1/2 c_r rho'^2 + 1/2 c_t (rho phi')^2 + 1/2 c_tor (alpha' - theta')^2`;
/// `V_rel = |rho| (theta' + phi') + R alpha'`.
///
/// `rho` is signed: a radial pass through the axis goes on to `rho < 0`, the
/// rotor centre then at `|rho|` on the far side (whirl angle `theta + phi + pi`);
/// the contact uses `|rho|` (gap `|rho| - delta`, normal `sign(rho)`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoSection {
    /// Lumped parameters.
    pub p: RomParams,
    /// Which variant.
    pub variant: TwoSectionVariant,
}

impl TwoSection {
    /// Lateral mass of the variant (`m` or `m + m_b`).
    pub fn lateral_mass(&self) -> f64 {
        match self.variant {
            TwoSectionVariant::Melakhessou => self.p.m,
            TwoSectionVariant::Liao => self.p.m + self.p.m_b,
        }
    }
}

impl Lagrangian<4> for TwoSection {
    fn name(&self) -> &'static str {
        match self.variant {
            TwoSectionVariant::Melakhessou => "rom.melakhessou4",
            TwoSectionVariant::Liao => "rom.liao4",
        }
    }

    fn coordinate_names(&self) -> [&'static str; 4] {
        ["rho", "theta", "phi", "alpha"]
    }

    fn kinetic_energy<D: Scalar>(&self, q: &[D; 4], v: &[D; 4]) -> D {
        let p = &self.p;
        let [rho, theta, phi, alpha] = *q;
        let [rho_d, theta_d, phi_d, alpha_d] = *v;
        let w = theta_d + phi_d;
        let b = alpha - theta - phi;
        let ml = self.lateral_mass();
        theta_d * theta_d * (0.5 * p.i1)
            + (rho_d * rho_d + rho * rho * w * w) * (0.5 * ml)
            + alpha_d * alpha_d * (0.5 * p.rotor_inertia())
            + alpha_d * (rho * w * b.cos() - rho_d * b.sin()) * (p.m_b * p.e)
    }

    fn potential_energy<D: Scalar>(&self, q: &[D; 4]) -> D {
        let p = &self.p;
        let [rho, theta, phi, alpha] = *q;
        let dr = rho - p.rho0;
        let twist = alpha - theta;
        dr * dr * (0.5 * p.k_r)
            + rho * rho * phi * phi * (0.5 * p.k_t)
            + twist * twist * (0.5 * p.k_tor)
    }

    fn dissipation<D: Scalar>(&self, q: &[D; 4], v: &[D; 4]) -> D {
        let p = &self.p;
        let rho = q[0];
        let [rho_d, theta_d, phi_d, alpha_d] = *v;
        let tw = alpha_d - theta_d;
        rho_d * rho_d * (0.5 * p.c_r)
            + rho * rho * phi_d * phi_d * (0.5 * p.c_t)
            + tw * tw * (0.5 * p.c_tor)
    }

    fn rho<D: Scalar>(&self, q: &[D; 4]) -> D {
        abs(q[0])
    }

    fn slip_velocity<D: Scalar>(&self, q: &[D; 4], v: &[D; 4]) -> D {
        abs(q[0]) * (v[1] + v[2]) + v[3] * self.p.rotor_radius()
    }

    fn stator_index(&self) -> usize {
        1
    }

    fn torque_index(&self) -> usize {
        match self.variant {
            TwoSectionVariant::Melakhessou => 1,
            TwoSectionVariant::Liao => 3,
        }
    }

    fn rotor_index(&self) -> usize {
        3
    }

    fn kinematics(&self, q: &[f64; 4], v: &[f64; 4]) -> Kinematics {
        let whirl = q[1] + q[2];
        Kinematics {
            x: q[0] * whirl.cos(),
            y: q[0] * whirl.sin(),
            rho: q[0],
            rho_dot: v[0],
            whirl,
            whirl_rate: v[1] + v[2],
            phi: Some(q[2]),
            theta: q[1],
            theta_dot: v[1],
            alpha: q[3],
            alpha_dot: v[3],
            psi: 0.0,
            psi_dot: 0.0,
        }
    }

    fn from_polar(&self, s: &PolarState) -> ([f64; 4], [f64; 4]) {
        (
            [s.rho, s.theta, s.phi, s.alpha],
            [s.rho_dot, s.theta_dot, s.phi_dot, s.alpha_dot],
        )
    }

    /// Closed form of Lagrange's equations (hand-derived; `tests/derivation.rs`
    /// checks it against the automatic derivation).
    fn equations_of_motion(&self, q: &[f64; 4], v: &[f64; 4]) -> Eom<4> {
        let p = &self.p;
        let [rho, theta, phi, alpha] = *q;
        let [rho_d, theta_d, phi_d, alpha_d] = *v;
        let ml = self.lateral_mass();
        let a = p.m_b * p.e;
        let (sb, cb) = (alpha - theta - phi).sin_cos();
        let w = theta_d + phi_d;
        let r2 = rho * rho;
        let mass = [
            [ml, 0.0, 0.0, -a * sb],
            [0.0, p.i1 + ml * r2, ml * r2, a * rho * cb],
            [0.0, ml * r2, ml * r2, a * rho * cb],
            [-a * sb, a * rho * cb, a * rho * cb, p.rotor_inertia()],
        ];
        let twist = alpha - theta;
        let twist_d = alpha_d - theta_d;
        let ad2 = alpha_d * alpha_d;
        let gyro_phi = 2.0 * ml * rho * rho_d * w - a * rho * ad2 * sb;
        let force = [
            ml * rho * w * w + a * ad2 * cb
                - p.k_r * (rho - p.rho0)
                - p.k_t * rho * phi * phi
                - p.c_r * rho_d,
            -gyro_phi + p.k_tor * twist + p.c_tor * twist_d,
            -gyro_phi - p.k_t * r2 * phi - p.c_t * r2 * phi_d,
            -a * (2.0 * rho_d * w * cb + rho * w * w * sb) - p.k_tor * twist - p.c_tor * twist_d,
        ];
        Eom { mass, force }
    }

    fn contact_geometry(&self, q: &[f64; 4], v: &[f64; 4]) -> ContactGeometry<4> {
        let r = self.p.rotor_radius();
        // The contact is on the side of the centre: |rho|, normal sign(rho).
        let s = if q[0] < 0.0 { -1.0 } else { 1.0 };
        let rho = s * q[0];
        ContactGeometry {
            rho,
            rho_dot: s * v[0],
            grad_rho: [s, 0.0, 0.0, 0.0],
            slip: rho * (v[1] + v[2]) + r * v[3],
            slip_jacobian: [0.0, rho, rho, r],
            slip_bias: s * v[0] * (v[1] + v[2]),
        }
    }
}

/// The 5-DOF model of Sec. 3.1.4: coordinates `[rho, theta, phi, alpha, psi]`.
///
/// The kinetic energy of the unbalanced mass comes from the geometry of
/// eq. 3.39: its position `(X, Y cos psi, -Y sin psi)` with
/// `X = rho cos(theta+phi) + e cos alpha`, `Y = rho sin(theta+phi) + e sin alpha`,
/// so `T_b = 1/2 m_b (X'^2 + Y'^2 + Y^2 psi'^2)`. The rest is the modified 4-DOF
/// model plus `1/2 I3 psi'^2`; the potential is eq. 3.42 (no restoring moment on
/// the tilt). From the virtual work 3.43 the friction works on
/// `V_rel = R (alpha' + psi') + rho (theta' + phi' + psi')` (with `|rho|`, as
/// in [`TwoSection`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tilt5 {
    /// Lumped parameters.
    pub p: RomParams,
}

impl Tilt5 {
    fn base(&self) -> TwoSection {
        TwoSection {
            p: self.p,
            variant: TwoSectionVariant::Liao,
        }
    }
}

impl Lagrangian<5> for Tilt5 {
    fn name(&self) -> &'static str {
        "rom.liao5"
    }

    fn coordinate_names(&self) -> [&'static str; 5] {
        ["rho", "theta", "phi", "alpha", "psi"]
    }

    fn kinetic_energy<D: Scalar>(&self, q: &[D; 5], v: &[D; 5]) -> D {
        let p = &self.p;
        let q4 = [q[0], q[1], q[2], q[3]];
        let v4 = [v[0], v[1], v[2], v[3]];
        let y = q[0] * (q[1] + q[2]).sin() + q[3].sin() * p.e;
        let psi_d = v[4];
        self.base().kinetic_energy(&q4, &v4)
            + psi_d * psi_d * (0.5 * p.i3)
            + y * y * psi_d * psi_d * (0.5 * p.m_b)
    }

    fn potential_energy<D: Scalar>(&self, q: &[D; 5]) -> D {
        self.base().potential_energy(&[q[0], q[1], q[2], q[3]])
    }

    fn dissipation<D: Scalar>(&self, q: &[D; 5], v: &[D; 5]) -> D {
        self.base()
            .dissipation(&[q[0], q[1], q[2], q[3]], &[v[0], v[1], v[2], v[3]])
    }

    fn rho<D: Scalar>(&self, q: &[D; 5]) -> D {
        abs(q[0])
    }

    fn slip_velocity<D: Scalar>(&self, q: &[D; 5], v: &[D; 5]) -> D {
        (v[3] + v[4]) * self.p.rotor_radius() + abs(q[0]) * (v[1] + v[2] + v[4])
    }

    fn stator_index(&self) -> usize {
        1
    }

    fn torque_index(&self) -> usize {
        3
    }

    fn rotor_index(&self) -> usize {
        3
    }

    fn kinematics(&self, q: &[f64; 5], v: &[f64; 5]) -> Kinematics {
        let mut k = self
            .base()
            .kinematics(&[q[0], q[1], q[2], q[3]], &[v[0], v[1], v[2], v[3]]);
        k.psi = q[4];
        k.psi_dot = v[4];
        k
    }

    fn from_polar(&self, s: &PolarState) -> ([f64; 5], [f64; 5]) {
        (
            [s.rho, s.theta, s.phi, s.alpha, s.psi],
            [s.rho_dot, s.theta_dot, s.phi_dot, s.alpha_dot, s.psi_dot],
        )
    }
}

/// A 4-DOF model whose bending energy cannot wind up: coordinates `[x, y, theta, alpha]`,
/// the rotor centre in Cartesian coordinates of the shell frame.
///
/// The bent rod's free end rests at `r0(theta) = rho0 (cos theta, sin theta)`;
/// the lateral elastic energy is written in the stator frame, where the
/// deflection from rest has the components `a = x cos theta + y sin theta - rho0`
/// (radial) and `b = -x sin theta + y cos theta` (tangential):
/// `U = 1/2 K_r a^2 + 1/2 K_t b^2 + 1/2 K_tor (alpha - theta)^2`. With `K_r = K_t`
/// this is `1/2 K_r |r - r0(theta)|^2`. To second order in `phi` and `rho - rho0`
/// it equals the dissertation's `1/2 K_r (rho - rho0)^2 + 1/2 K_t (rho phi)^2`.
/// Dissipation acts on the same stator-frame rates. The kinetic energy is the
/// modified model's (lateral mass `m + m_b`); the drive torque works on theta.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cartesian {
    /// Lumped parameters.
    pub p: RomParams,
}

impl Cartesian {
    fn deflection<D: Scalar>(&self, q: &[D; 4]) -> (D, D) {
        let [x, y, theta, _] = *q;
        let (s, c) = (theta.sin(), theta.cos());
        (x * c + y * s - self.p.rho0, y * c - x * s)
    }
}

impl Lagrangian<4> for Cartesian {
    fn name(&self) -> &'static str {
        "rom.exact4"
    }

    fn coordinate_names(&self) -> [&'static str; 4] {
        ["x", "y", "theta", "alpha"]
    }

    fn kinetic_energy<D: Scalar>(&self, q: &[D; 4], v: &[D; 4]) -> D {
        let p = &self.p;
        let alpha = q[3];
        let [x_d, y_d, theta_d, alpha_d] = *v;
        theta_d * theta_d * (0.5 * p.i1)
            + (x_d * x_d + y_d * y_d) * (0.5 * p.lateral_mass())
            + alpha_d * alpha_d * (0.5 * p.rotor_inertia())
            + alpha_d * (y_d * alpha.cos() - x_d * alpha.sin()) * (p.m_b * p.e)
    }

    fn potential_energy<D: Scalar>(&self, q: &[D; 4]) -> D {
        let p = &self.p;
        let (a, b) = self.deflection(q);
        let twist = q[3] - q[2];
        a * a * (0.5 * p.k_r) + b * b * (0.5 * p.k_t) + twist * twist * (0.5 * p.k_tor)
    }

    fn dissipation<D: Scalar>(&self, q: &[D; 4], v: &[D; 4]) -> D {
        let p = &self.p;
        let [x, y, theta, _] = *q;
        let [x_d, y_d, theta_d, alpha_d] = *v;
        let (s, c) = (theta.sin(), theta.cos());
        // Rates of the stator-frame deflection components.
        let a_d = x_d * c + y_d * s + (y * c - x * s) * theta_d;
        let b_d = y_d * c - x_d * s - (x * c + y * s) * theta_d;
        let tw = alpha_d - theta_d;
        a_d * a_d * (0.5 * p.c_r) + b_d * b_d * (0.5 * p.c_t) + tw * tw * (0.5 * p.c_tor)
    }

    fn rho<D: Scalar>(&self, q: &[D; 4]) -> D {
        (q[0] * q[0] + q[1] * q[1]).sqrt()
    }

    fn slip_velocity<D: Scalar>(&self, q: &[D; 4], v: &[D; 4]) -> D {
        let rho = self.rho(q);
        (q[0] * v[1] - q[1] * v[0]) / rho + v[3] * self.p.rotor_radius()
    }

    fn stator_index(&self) -> usize {
        2
    }

    fn torque_index(&self) -> usize {
        2
    }

    fn rotor_index(&self) -> usize {
        3
    }

    fn kinematics(&self, q: &[f64; 4], v: &[f64; 4]) -> Kinematics {
        let [x, y, theta, alpha] = *q;
        let [x_d, y_d, theta_d, alpha_d] = *v;
        let rho = x.hypot(y);
        let (rho_dot, whirl_rate) = if rho > 0.0 {
            ((x * x_d + y * y_d) / rho, (x * y_d - y * x_d) / (rho * rho))
        } else {
            (0.0, 0.0)
        };
        Kinematics {
            x,
            y,
            rho,
            rho_dot,
            whirl: y.atan2(x),
            whirl_rate,
            phi: None,
            theta,
            theta_dot: theta_d,
            alpha,
            alpha_dot: alpha_d,
            psi: 0.0,
            psi_dot: 0.0,
        }
    }

    fn from_polar(&self, s: &PolarState) -> ([f64; 4], [f64; 4]) {
        let g = s.theta + s.phi;
        let g_d = s.theta_dot + s.phi_dot;
        let (sg, cg) = g.sin_cos();
        (
            [s.rho * cg, s.rho * sg, s.theta, s.alpha],
            [
                s.rho_dot * cg - s.rho * g_d * sg,
                s.rho_dot * sg + s.rho * g_d * cg,
                s.theta_dot,
                s.alpha_dot,
            ],
        )
    }

    /// Closed form (checked against the automatic derivation in `tests/derivation.rs`).
    fn equations_of_motion(&self, q: &[f64; 4], v: &[f64; 4]) -> Eom<4> {
        let p = &self.p;
        let [x, y, theta, alpha] = *q;
        let [x_d, y_d, theta_d, alpha_d] = *v;
        let mt = p.lateral_mass();
        let a = p.m_b * p.e;
        let (sa, ca) = alpha.sin_cos();
        let (st, ct) = theta.sin_cos();
        let mass = [
            [mt, 0.0, 0.0, -a * sa],
            [0.0, mt, 0.0, a * ca],
            [0.0, 0.0, p.i1, 0.0],
            [-a * sa, a * ca, 0.0, p.rotor_inertia()],
        ];
        // Deflection in the stator frame and its rates.
        let da = x * ct + y * st - p.rho0;
        let db = y * ct - x * st;
        let da_d = x_d * ct + y_d * st + db * theta_d;
        let db_d = y_d * ct - x_d * st - (da + p.rho0) * theta_d;
        // Elastic force components: U = 1/2 K_r a^2 + 1/2 K_t b^2.
        let (fa, fb) = (p.k_r * da + p.c_r * da_d, p.k_t * db + p.c_t * db_d);
        // d a/dx = ct, d a/dy = st, d b/dx = -st, d b/dy = ct (same for the rate
        // Jacobians with respect to the velocities).
        let fx = fa * ct - fb * st;
        let fy = fa * st + fb * ct;
        // Elastic torque on theta: dU/dtheta = K_r a b - K_t b (a + rho0); the
        // damping part: dR/dtheta' = c_r a' b - c_t b' (a + rho0).
        let el_theta = p.k_r * da * db - p.k_t * db * (da + p.rho0);
        let dm_theta = p.c_r * da_d * db - p.c_t * db_d * (da + p.rho0);
        let twist = alpha - theta;
        let twist_d = alpha_d - theta_d;
        let ad2 = alpha_d * alpha_d;
        let force = [
            a * ad2 * ca - fx,
            a * ad2 * sa - fy,
            p.k_tor * twist + p.c_tor * twist_d - el_theta - dm_theta,
            -p.k_tor * twist - p.c_tor * twist_d,
        ];
        Eom { mass, force }
    }

    /// Closed form (checked against the automatic derivation in `tests/derivation.rs`):
    /// with `rho = |r|` and the tangential velocity `w = (x y' - y x') / rho`,
    /// `V_rel = w + R alpha'`, its Jacobian `(-y/rho, x/rho, 0, R)` and
    /// `(d/dt Jacobian) q' = -rho' w / rho`.
    fn contact_geometry(&self, q: &[f64; 4], v: &[f64; 4]) -> ContactGeometry<4> {
        let [x, y, _, _] = *q;
        let [x_d, y_d, _, alpha_d] = *v;
        let rho = (x * x + y * y).sqrt();
        let (ux, uy) = (x / rho, y / rho);
        let rho_dot = ux * x_d + uy * y_d;
        let w = ux * y_d - uy * x_d;
        let r = self.p.rotor_radius();
        ContactGeometry {
            rho,
            rho_dot,
            grad_rho: [ux, uy, 0.0, 0.0],
            slip: w + r * alpha_d,
            slip_jacobian: [-uy, ux, 0.0, r],
            slip_bias: -rho_dot * w / rho,
        }
    }
}
