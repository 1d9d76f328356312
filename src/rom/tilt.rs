//! The tilting-disc model `rom.tilt6` (and `rom.tilt5`, the same model with
//! the stator speed prescribed): the disc's lateral position and its two tilt
//! angles on the rod's 2 x 2 stiffness per plane, derived from its energies
//! (`docs/equations.md`, "rom.tilt6 / rom.tilt5").
//!
//! Coordinates `q = [x, y, a, b, theta, alpha]`: the disc's centre (the rod's
//! tip) in the shell frame, its tilt as Cardan angles (about the shell's x,
//! then the turned y: the tilt rotation `R_t = R_x(a) R_y(b)`, the disc's axis
//! `n = R_t e_z = (sin b, -sin a cos b, cos a cos b)`), the stator angle and the
//! disc's spin angle about its own axis (the disc's rotation `R_t R_z(alpha)`).
//! The rod's slope at the tip, `w' = -(n_x, n_y)` (the rod leaves the disc
//! along its axis, downwards), and the tip's offset, written in the stator
//! frame and taken from the bent rod's rest (offset `rho0`, slope `2 rho0/L`,
//! the uniform pre-curvature of the rig), are the cantilever's deflection
//! `u` in each plane ([`super::cantilever`]):
//!
//! `U = 1/2 u_r^T K_r u_r + 1/2 u_t^T K_t u_t + 1/2 K_tor (alpha - theta)^2 + V_g`,
//! `V_g = g ((m + m_b) z_c + mu Z_rod + m_b (R_t r_b)_z)`,
//!
//! with `z_c` the tip's rise as the rod bends, `Z_rod` the rod's own (its
//! weight per length `mu g`), `r_b = (e cos alpha, e sin alpha, h_b)` the
//! imbalance on the disc. The kinetic energy is the rigid disc's (mass `m`,
//! polar inertia `I_p = I2`, diametral `I_d = I3`) and the point mass's, exact:
//!
//! `T = 1/2 I1 theta'^2 + 1/2 m |v_c|^2 + 1/2 I_d ((a' cos b)^2 + b'^2)
//!      + 1/2 I_p (alpha' + a' sin b)^2 + 1/2 m_b |v_c + omega x R_t r_b|^2`,
//!
//! `v_c = (x', y', z_c')`, `omega = a' e_x + b' R_x(a) e_y + alpha' n`. The rod is
//! massless but for its weight. The contact is at the rim edge point
//! farthest from the axis ([`super::rim`]); the friction works on that
//! material point's tangential velocity.

use super::cantilever::{Cantilever, Shortening};
use super::rim::{farthest_edge, farthest_rim_point, point_at, RimPoint};
use super::{ContactGeometry, Eom, Kinematics, Lagrangian, PolarState, Scalar};
use crate::model::params::RomParams;
use num_dual::Dual64;
use num_dual::HyperDual64;

/// One bending plane of the rod, in the stator frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// The cantilever.
    pub rod: Cantilever,
    /// Its tip stiffness `K` per plane.
    pub stiffness: [[f64; 2]; 2],
    /// The tip's rise as the rod bends (weight 1).
    pub rise: Shortening,
    /// The rise of the rod's weight (weight `L - s`).
    pub rod_rise: Shortening,
}

impl Plane {
    fn new(k: f64, p: &RomParams, what: &str) -> Result<Self, String> {
        let t = &p.tilt;
        let rod = Cantilever::from_tip_stiffness(k, t.rod_length, t.clamp_compliance).ok_or_else(
            || {
                format!(
                "{what} = {k} N/m: the tilting-disc models need a rod of length rod_length = {} m \
                 stiffer than its clamp alone (1/{what} > rod_length^2 clamp_compliance = {})",
                t.rod_length,
                t.rod_length * t.rod_length * t.clamp_compliance
            )
            },
        )?;
        Ok(Plane {
            rod,
            stiffness: rod.stiffness(),
            rise: rod.shortening(|_| 1.0),
            rod_rise: rod.shortening(|s| t.rod_length - s),
        })
    }

    fn energy<D: Scalar>(&self, u: [D; 2]) -> D {
        let k = &self.stiffness;
        let [a, b] = u;
        (a * a * k[0][0] + a * b * (2.0 * k[0][1]) + b * b * k[1][1]) * 0.5
    }
}

/// The tilting-disc model (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TiltingDisc {
    /// Lumped parameters (with their [`crate::model::params::TiltParams`]).
    pub p: RomParams,
    /// The radial plane of the stator frame (the bend's): from `K_r`.
    pub radial: Plane,
    /// The tangential plane: from `K_t`.
    pub tangential: Plane,
}

/// The components `(radial, tangential)` of a shell-frame vector `(x, y)` in
/// the stator frame (turned by `theta`; `c, s` its cosine and sine).
fn stator<D: Scalar>(x: D, y: D, c: D, s: D) -> (D, D) {
    (x * c + y * s, y * c - x * s)
}

impl TiltingDisc {
    /// The model of `p`; refused if a plane's rod would be softer than its
    /// clamp (`1/K <= L^2 c_s`).
    pub fn new(p: RomParams) -> Result<Self, String> {
        Ok(TiltingDisc {
            p,
            radial: Plane::new(p.k_r, &p, "k_r")?,
            tangential: Plane::new(p.k_t, &p, "k_t")?,
        })
    }

    /// The bent rod's rest curvature `2 rho0 / L^2` (the rig's uniform bow).
    pub fn rest_curvature(&self) -> f64 {
        2.0 * self.p.rho0 / (self.p.tilt.rod_length * self.p.tilt.rod_length)
    }

    /// The disc's axes in the shell frame, `[u1, u2, n] = R_x(a) R_y(b)`'s columns.
    pub fn frame<D: Scalar>(a: D, b: D) -> [[D; 3]; 3] {
        let (sa, ca) = (a.sin(), a.cos());
        let (sb, cb) = (b.sin(), b.cos());
        let zero = D::from(0.0);
        [
            [cb, sa * sb, -ca * sb],
            [zero, ca, sa],
            [sb, -sa * cb, ca * cb],
        ]
    }

    /// The tip's deflections from the rest in the stator frame, radial and
    /// tangential plane, each `(offset, slope)`.
    pub fn deflections<D: Scalar>(&self, q: &[D; 6]) -> ([D; 2], [D; 2]) {
        let [x, y, a, b, theta, _] = *q;
        let (st, ct) = (theta.sin(), theta.cos());
        let (sx, sy) = (-b.sin(), a.sin() * b.cos());
        let (dr, dt) = stator(x, y, ct, st);
        let (wr, wt) = stator(sx, sy, ct, st);
        let rest_slope = self.rest_curvature() * self.p.tilt.rod_length;
        ([dr - self.p.rho0, wr - rest_slope], [dt, wt])
    }

    /// The rates of [`TiltingDisc::deflections`].
    pub fn deflection_rates<D: Scalar>(&self, q: &[D; 6], v: &[D; 6]) -> ([D; 2], [D; 2]) {
        let [x, y, a, b, theta, _] = *q;
        let [x_d, y_d, a_d, b_d, theta_d, _] = *v;
        let (st, ct) = (theta.sin(), theta.cos());
        let (sa, ca, sb, cb) = (a.sin(), a.cos(), b.sin(), b.cos());
        let (sx, sy) = (-sb, sa * cb);
        let (sx_d, sy_d) = (-cb * b_d, ca * cb * a_d - sa * sb * b_d);
        // d/dt of the turned components: the rates turned, plus theta' times
        // (the tangential, minus the radial) component.
        let (dr, dt) = stator(x, y, ct, st);
        let (wr, wt) = stator(sx, sy, ct, st);
        let (dr_d, dt_d) = stator(x_d, y_d, ct, st);
        let (wr_d, wt_d) = stator(sx_d, sy_d, ct, st);
        (
            [dr_d + dt * theta_d, wr_d + wt * theta_d],
            [dt_d - dr * theta_d, wt_d - wr * theta_d],
        )
    }

    /// The tip's rise `z_c` as the rod bends and its rate.
    fn rise<D: Scalar>(&self, ur: [D; 2], ut: [D; 2], rates: Option<([D; 2], [D; 2])>) -> (D, D) {
        let kappa = self.rest_curvature();
        let z = self.radial.rise.at(ur, kappa) + self.tangential.rise.at(ut, 0.0);
        let z_d = match rates {
            None => D::from(0.0),
            Some((vr, vt)) => {
                let grad = |s: &Shortening, u: [D; 2], k: f64| -> [D; 2] {
                    [
                        u[0] * s.g[0][0] + u[1] * s.g[0][1] + k * s.h[0],
                        u[0] * s.g[1][0] + u[1] * s.g[1][1] + k * s.h[1],
                    ]
                };
                let gr = grad(&self.radial.rise, ur, kappa);
                let gt = grad(&self.tangential.rise, ut, 0.0);
                gr[0] * vr[0] + gr[1] * vr[1] + gt[0] * vt[0] + gt[1] * vt[1]
            }
        };
        (z, z_d)
    }

    /// The disc's angular velocity in the shell frame.
    fn angular_velocity<D: Scalar>(q: &[D; 6], v: &[D; 6], n: &[D; 3]) -> [D; 3] {
        let a = q[2];
        let [_, _, a_d, b_d, _, alpha_d] = *v;
        [
            a_d + alpha_d * n[0],
            b_d * a.cos() + alpha_d * n[1],
            b_d * a.sin() + alpha_d * n[2],
        ]
    }

    /// The contact point: the rim edge point farthest from the axis.
    pub fn rim_point<D: Scalar>(&self, q: &[D; 6]) -> RimPoint<D> {
        farthest_rim_point(
            [q[0], q[1]],
            &Self::frame(q[2], q[3]),
            self.p.rotor_radius(),
            0.5 * self.p.tilt.disc_thickness,
        )
    }

    /// The disc's tilt from the vertical `acos(n_z)` \[rad\] and its rate.
    pub fn tilt_angle(q: &[f64; 6], v: &[f64; 6]) -> (f64, f64) {
        let (sa, ca, sb, cb) = (q[2].sin(), q[2].cos(), q[3].sin(), q[3].cos());
        let nz = ca * cb;
        let sin_psi = (sb * sb + sa * sa * cb * cb).sqrt();
        let psi = sin_psi.atan2(nz);
        let nz_d = -(sa * cb * v[2] + ca * sb * v[3]);
        let psi_d = if sin_psi > 1e-12 {
            -nz_d / sin_psi
        } else {
            0.0
        };
        (psi, psi_d)
    }

    /// Newton's method on the potential over the coordinates `free`, the
    /// others held: the static equilibrium of those coordinates.
    pub fn minimize(&self, mut q: [f64; 6], free: &[usize]) -> [f64; 6] {
        let n = free.len();
        for _ in 0..50 {
            let mut h = nalgebra::DMatrix::<f64>::zeros(n, n);
            let mut g = nalgebra::DVector::<f64>::zeros(n);
            for i in 0..n {
                for j in i..n {
                    let mut qq: [HyperDual64; 6] = q.map(HyperDual64::from);
                    qq[free[i]].eps1 = 1.0;
                    qq[free[j]].eps2 = 1.0;
                    let u = self.potential_energy(&qq);
                    h[(i, j)] = u.eps1eps2;
                    h[(j, i)] = u.eps1eps2;
                    if i == j {
                        g[i] = u.eps1;
                    }
                }
            }
            let Some(step) = h.lu().solve(&g) else {
                break;
            };
            for (k, &i) in free.iter().enumerate() {
                q[i] -= step[k];
            }
            if step.amax() < 1e-15 {
                break;
            }
        }
        q
    }

    /// The static equilibrium of the disc (offset and tilt) at the stator
    /// angle `theta` and spin angle `alpha` (twist free of load: the torsion
    /// held at `alpha - theta`).
    pub fn static_equilibrium(&self, theta: f64, alpha: f64) -> [f64; 6] {
        let (s, c) = theta.sin_cos();
        let rho0 = self.p.rho0;
        self.minimize([rho0 * c, rho0 * s, 0.0, 0.0, theta, alpha], &[0, 1, 2, 3])
    }
}

impl Lagrangian<6> for TiltingDisc {
    fn name(&self) -> &'static str {
        "rom.tilt6"
    }

    fn coordinate_names(&self) -> [&'static str; 6] {
        ["x", "y", "a", "b", "theta", "alpha"]
    }

    fn kinetic_energy<D: Scalar>(&self, q: &[D; 6], v: &[D; 6]) -> D {
        let p = &self.p;
        let t = &p.tilt;
        let [_, _, _, b, _, alpha] = *q;
        let [x_d, y_d, a_d, b_d, theta_d, alpha_d] = *v;
        let (ur, ut) = self.deflections(q);
        let (_, z_d) = self.rise(ur, ut, Some(self.deflection_rates(q, v)));
        let [u1, u2, n] = Self::frame(q[2], b);
        let w = Self::angular_velocity(q, v, &n);
        let (sa, ca) = (alpha.sin(), alpha.cos());
        let r: [D; 3] = core::array::from_fn(|k| {
            u1[k] * ca * p.e + u2[k] * sa * p.e + n[k] * t.imbalance_height
        });
        let vc = [x_d, y_d, z_d];
        let wxr = [
            w[1] * r[2] - w[2] * r[1],
            w[2] * r[0] - w[0] * r[2],
            w[0] * r[1] - w[1] * r[0],
        ];
        let vb: [D; 3] = core::array::from_fn(|k| vc[k] + wxr[k]);
        let spin = alpha_d + a_d * b.sin();
        let ab = a_d * b.cos();
        theta_d * theta_d * (0.5 * p.i1)
            + (x_d * x_d + y_d * y_d + z_d * z_d) * (0.5 * p.m)
            + (ab * ab + b_d * b_d) * (0.5 * p.i3)
            + spin * spin * (0.5 * p.i2)
            + (vb[0] * vb[0] + vb[1] * vb[1] + vb[2] * vb[2]) * (0.5 * p.m_b)
    }

    fn potential_energy<D: Scalar>(&self, q: &[D; 6]) -> D {
        let p = &self.p;
        let t = &p.tilt;
        let (ur, ut) = self.deflections(q);
        let (z, _) = self.rise(ur, ut, None);
        let kappa = self.rest_curvature();
        let rod_z = self.radial.rod_rise.at(ur, kappa) + self.tangential.rod_rise.at(ut, 0.0);
        let [u1, u2, n] = Self::frame(q[2], q[3]);
        let (sa, ca) = (q[5].sin(), q[5].cos());
        let imbalance_z = u1[2] * ca * p.e + u2[2] * sa * p.e + n[2] * t.imbalance_height;
        let twist = q[5] - q[4];
        self.radial.energy(ur)
            + self.tangential.energy(ut)
            + twist * twist * (0.5 * p.k_tor)
            + (z * p.lateral_mass() + rod_z * (t.rod_mass / t.rod_length) + imbalance_z * p.m_b)
                * t.gravity
    }

    fn dissipation<D: Scalar>(&self, q: &[D; 6], v: &[D; 6]) -> D {
        let p = &self.p;
        let (vr, vt) = self.deflection_rates(q, v);
        let tw = v[5] - v[4];
        vr[0] * vr[0] * (0.5 * p.c_r) + vt[0] * vt[0] * (0.5 * p.c_t) + tw * tw * (0.5 * p.c_tor)
    }

    /// The rim's farthest point's distance from the axis less the disc's
    /// radius: the gap `rho - delta` is the rim's to the wall.
    fn rho<D: Scalar>(&self, q: &[D; 6]) -> D {
        self.rim_point(q).radius - self.p.rotor_radius()
    }

    /// The contact's material point's velocity along the wall's tangent
    /// `e_t = e_z x e_r` (its horizontal part; the axial slip is not
    /// resisted).
    fn slip_velocity<D: Scalar>(&self, q: &[D; 6], v: &[D; 6]) -> D {
        let rim = self.rim_point(q);
        let n = Self::frame(q[2], q[3])[2];
        let w = Self::angular_velocity(q, v, &n);
        let r = rim.offset;
        let vx = v[0] + w[1] * r[2] - w[2] * r[1];
        let vy = v[1] + w[2] * r[0] - w[0] * r[2];
        let [px, py] = rim.horizontal;
        (px * vy - py * vx) / rim.radius
    }

    fn stator_index(&self) -> usize {
        4
    }

    fn torque_index(&self) -> usize {
        4
    }

    fn rotor_index(&self) -> usize {
        5
    }

    fn kinematics(&self, q: &[f64; 6], v: &[f64; 6]) -> Kinematics {
        let [x, y, _, _, theta, alpha] = *q;
        let [x_d, y_d, _, _, theta_d, alpha_d] = *v;
        let rho = x.hypot(y);
        let (rho_dot, whirl_rate) = if rho > 0.0 {
            ((x * x_d + y * y_d) / rho, (x * y_d - y * x_d) / (rho * rho))
        } else {
            (0.0, 0.0)
        };
        let (psi, psi_dot) = Self::tilt_angle(q, v);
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
            psi,
            psi_dot,
        }
    }

    /// The disc's centre from the polar state; its tilt the static one for
    /// that centre (the potential's minimum over the tilts), at rest.
    /// The mass matrix in closed form, `M = sum J^T m J` over the disc's
    /// centre (`J_c`: `e_x`, `e_y` and the rise's gradient), its rotation (the
    /// tilt-frame rates `(a' cos b, b', a' sin b + alpha')` with `I_d, I_d, I_p`),
    /// the stator and the point mass (`J_c - [r_b]x J_omega`); the forces by
    /// automatic differentiation. `tests/it/tilt.rs` checks it against the
    /// automatic derivation.
    fn equations_of_motion(&self, q: &[f64; 6], v: &[f64; 6]) -> Eom<6> {
        let p = &self.p;
        let (ur, ut) = self.deflections(q);
        let kappa = self.rest_curvature();
        let grad = |s: &Shortening, u: [f64; 2], k: f64| -> [f64; 2] {
            [
                u[0] * s.g[0][0] + u[1] * s.g[0][1] + k * s.h[0],
                u[0] * s.g[1][0] + u[1] * s.g[1][1] + k * s.h[1],
            ]
        };
        let (gr, gt) = (
            grad(&self.radial.rise, ur, kappa),
            grad(&self.tangential.rise, ut, 0.0),
        );
        // Columns k of the Jacobians: centre (3), angular velocity (3).
        let [u1, u2, n] = Self::frame(q[2], q[3]);
        let (sa, ca) = q[5].sin_cos();
        let rb: [f64; 3] = core::array::from_fn(|k| {
            u1[k] * ca * p.e + u2[k] * sa * p.e + n[k] * p.tilt.imbalance_height
        });
        let jw: [[f64; 3]; 6] = [
            [0.0; 3],
            [0.0; 3],
            [1.0, 0.0, 0.0],
            [0.0, q[2].cos(), q[2].sin()],
            [0.0; 3],
            n,
        ];
        let jc: [[f64; 3]; 6] = core::array::from_fn(|k| {
            let e: [f64; 6] = core::array::from_fn(|i| if i == k { 1.0 } else { 0.0 });
            let (vr, vt) = self.deflection_rates(q, &e);
            let z = gr[0] * vr[0] + gr[1] * vr[1] + gt[0] * vt[0] + gt[1] * vt[1];
            [e[0], e[1], z]
        });
        let jb: [[f64; 3]; 6] = core::array::from_fn(|k| {
            let w = jw[k];
            [
                jc[k][0] + w[1] * rb[2] - w[2] * rb[1],
                jc[k][1] + w[2] * rb[0] - w[0] * rb[2],
                jc[k][2] + w[0] * rb[1] - w[1] * rb[0],
            ]
        });
        // Tilt-frame rates per coordinate: (a' cos b, b', a' sin b + alpha').
        let (sb, cb) = q[3].sin_cos();
        let jr: [[f64; 3]; 6] = [
            [0.0; 3],
            [0.0; 3],
            [cb, 0.0, sb],
            [0.0, 1.0, 0.0],
            [0.0; 3],
            [0.0, 0.0, 1.0],
        ];
        let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let mut mass = [[0.0; 6]; 6];
        for i in 0..6 {
            for j in i..6 {
                let rot =
                    p.i3 * (jr[i][0] * jr[j][0] + jr[i][1] * jr[j][1]) + p.i2 * jr[i][2] * jr[j][2];
                let mij = p.m * dot(jc[i], jc[j]) + p.m_b * dot(jb[i], jb[j]) + rot;
                mass[i][j] = mij;
                mass[j][i] = mij;
            }
        }
        mass[4][4] += p.i1;
        Eom {
            mass,
            force: super::ad::generalized_force(self, q, v),
        }
    }

    /// Closed form (by the envelope theorem; `tests/it/tilt.rs` checks it
    /// against the automatic derivation): with the contact point `P = c + r`
    /// held on the disc, `d rho/dq_k = e_r . dP/dq_k` and the slip's Jacobian
    /// `e_t . dP/dq_k`, where `dP/dq = (e_x, e_y, e_x x r, R_x(a) e_y x r, 0, n x r)`
    /// (the spin moves the point along the rim: no change of `rho`); the
    /// Jacobian's rate along `q'` by one dual evaluation of the slip.
    fn contact_geometry(&self, q: &[f64; 6], v: &[f64; 6]) -> ContactGeometry<6> {
        let frame = Self::frame(q[2], q[3]);
        let radius = self.p.rotor_radius();
        let c = [q[0], q[1]];
        let (zeta, s) = farthest_edge(c, &frame, radius, 0.5 * self.p.tilt.disc_thickness);
        let rim = point_at(c, &frame, radius, zeta, s);
        let [px, py] = rim.horizontal;
        let er = [px / rim.radius, py / rim.radius, 0.0];
        let et = [-er[1], er[0], 0.0];
        let r = rim.offset;
        let cross = |u: [f64; 3], w: [f64; 3]| {
            [
                u[1] * w[2] - u[2] * w[1],
                u[2] * w[0] - u[0] * w[2],
                u[0] * w[1] - u[1] * w[0],
            ]
        };
        let dot = |u: [f64; 3], w: [f64; 3]| u[0] * w[0] + u[1] * w[1] + u[2] * w[2];
        let (rxer, rxet) = (cross(r, er), cross(r, et));
        let ja = [1.0, 0.0, 0.0];
        let jb = [0.0, q[2].cos(), q[2].sin()];
        let n = frame[2];
        let grad_rho = [er[0], er[1], dot(ja, rxer), dot(jb, rxer), 0.0, 0.0];
        let slip_jacobian = [
            et[0],
            et[1],
            dot(ja, rxet),
            dot(jb, rxet),
            0.0,
            dot(n, rxet),
        ];
        let q_dir: [Dual64; 6] = core::array::from_fn(|k| Dual64::new(q[k], v[k]));
        let vd = v.map(Dual64::from);
        let along = |j: &[f64; 6]| j.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
        ContactGeometry {
            rho: rim.radius - radius,
            rho_dot: along(&grad_rho),
            grad_rho,
            slip: along(&slip_jacobian),
            slip_jacobian,
            slip_bias: self.slip_velocity(&q_dir, &vd).eps,
        }
    }

    fn from_polar(&self, s: &PolarState) -> ([f64; 6], [f64; 6]) {
        let g = s.theta + s.phi;
        let g_d = s.theta_dot + s.phi_dot;
        let (sg, cg) = g.sin_cos();
        let q = self.minimize(
            [s.rho * cg, s.rho * sg, 0.0, 0.0, s.theta, s.alpha],
            &[2, 3],
        );
        (
            q,
            [
                s.rho_dot * cg - s.rho * g_d * sg,
                s.rho_dot * sg + s.rho * g_d * cg,
                0.0,
                0.0,
                s.theta_dot,
                s.alpha_dot,
            ],
        )
    }
}
