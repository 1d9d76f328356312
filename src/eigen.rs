//! Static equilibrium (eq. 3.53) and the eigenvalues of the linearized equations there.
//!
//! At a static equilibrium (`q' = 0`, no drive torque) the velocity-dependent
//! inertia terms are quadratic in `q'` and drop out of the linearization, so
//! the Jacobian of the first-order system is exactly
//! `[[0, I], [-M^-1 K, -M^-1 C]]` with `K` the Hessian of the potential
//! (elastic plus contact) and `C` the Hessian of the dissipation function;
//! both come from automatic differentiation of the model's energies. Under a
//! speed drive the stator angle is prescribed and drops out.

use crate::rom::models::{Cartesian, Tilt5, TwoSection, TwoSectionVariant};
use crate::rom::tilt::TiltingDisc;
use crate::rom::{Lagrangian, PolarState};
use crate::scenario::{ModelKind, Scenario};
use nalgebra::DMatrix;
use num_dual::HyperDual64;
use serde::Serialize;

/// The equilibrium and the eigenvalues of the Jacobian there.
#[derive(Debug, Clone, Serialize)]
pub struct EigenReport {
    /// The scenario's model.
    pub model: &'static str,
    /// What was linearized: the equations and which coordinates were dropped.
    pub linearized: String,
    /// Whether the contact spring is included (`lambda = 1`).
    pub contact: bool,
    /// Equilibrium radial position (eq. 3.53) \[m\].
    pub rho: f64,
    /// Names of the coordinates kept in the linearization.
    pub coordinates: Vec<&'static str>,
    /// Largest |dU/dq| at the equilibrium (should be ~0).
    pub residual: f64,
    /// Eigenvalues (real, imaginary) \[1/s\] (imaginary part in rad/s),
    /// sorted by imaginary part, descending.
    pub eigenvalues: Vec<(f64, f64)>,
    /// The mode each eigenvalue belongs to: the coordinate that dominates
    /// (by kinetic-energy weight) the undamped mode `K phi = w^2 M phi`
    /// whose `w` is nearest `|lambda|`.
    pub modes: Vec<String>,
}

/// A coordinate's name with what it is, for the modes.
pub fn describe(coordinate: &str) -> String {
    let what = match coordinate {
        "rho" => "radial bending",
        "phi" => "tangential bending (whirl)",
        "theta" => "stator rotation",
        "alpha" => "rotor rotation (torsion)",
        "psi" => "rotor tilt",
        "x" | "y" => "lateral bending",
        "a" | "b" => "disc tilt",
        _ => "",
    };
    format!("{coordinate} ({what})")
}

/// Assigns each eigenvalue to the nearest undamped frequency in `omegas`,
/// each used at most twice (a conjugate pair or two real roots).
pub fn assign_modes(eigenvalues: &[(f64, f64)], omegas: &[f64]) -> Vec<usize> {
    let mut used = vec![0usize; omegas.len()];
    eigenvalues
        .iter()
        .map(|&(re, im)| {
            let mag = re.hypot(im);
            let j = (0..omegas.len())
                .filter(|&j| used[j] < 2)
                .min_by(|&a, &b| (omegas[a] - mag).abs().total_cmp(&(omegas[b] - mag).abs()))
                .unwrap_or(0);
            if let Some(u) = used.get_mut(j) {
                *u += 1;
            }
            j
        })
        .collect()
}

impl EigenReport {
    /// The text `drillsim eigen` prints.
    pub fn text(&self) -> String {
        use std::fmt::Write;
        let mut s = format!(
            "scenario model {}; linearized: {}\ncontact (lambda=1): {}  coordinates: {}\n",
            self.model,
            self.linearized,
            self.contact,
            self.coordinates.join(", ")
        );
        let _ = writeln!(s, "equilibrium rho = {:.6e} m (eq. 3.53), theta = alpha, phi = 0; residual |dU/dq| = {:.2e}", self.rho, self.residual);
        let _ = writeln!(s, "eigenvalues [1/s]              |lambda|/2pi [Hz]  mode");
        for ((re, im), mode) in self.eigenvalues.iter().zip(&self.modes) {
            let f = re.hypot(*im) / std::f64::consts::TAU;
            let _ = writeln!(s, "  {re:+.6e} {im:+.6e}i  {f:>12.4}  {mode}");
        }
        s
    }
}

fn potential_hessian<L: Lagrangian<N>, const N: usize>(
    model: &L,
    q: &[f64; N],
    k_p: f64,
    delta: f64,
    contact: bool,
) -> ([[f64; N]; N], [f64; N]) {
    let total = |qq: &[HyperDual64; N]| -> HyperDual64 {
        let u = model.potential_energy(qq);
        if contact {
            let pen = model.rho(qq) - delta;
            u + pen * pen * (0.5 * k_p)
        } else {
            u
        }
    };
    let mut h = [[0.0; N]; N];
    let mut g = [0.0; N];
    for i in 0..N {
        for j in i..N {
            let mut qq: [HyperDual64; N] = q.map(HyperDual64::from);
            qq[i].eps1 = 1.0;
            qq[j].eps2 = 1.0;
            let r = total(&qq);
            h[i][j] = r.eps1eps2;
            h[j][i] = r.eps1eps2;
            if i == j {
                g[i] = r.eps1;
            }
        }
    }
    (h, g)
}

fn damping_matrix<L: Lagrangian<N>, const N: usize>(model: &L, q: &[f64; N]) -> [[f64; N]; N] {
    let mut c = [[0.0; N]; N];
    let qq: [HyperDual64; N] = q.map(HyperDual64::from);
    for i in 0..N {
        for j in i..N {
            let mut vv = [HyperDual64::from(0.0); N];
            vv[i].eps1 = 1.0;
            vv[j].eps2 = 1.0;
            let r = model.dissipation(&qq, &vv).eps1eps2;
            c[i][j] = r;
            c[j][i] = r;
        }
    }
    c
}

/// Linearizes `model` at its static equilibrium.
pub fn linearize<L: Lagrangian<N>, const N: usize>(
    model: &L,
    k_p: f64,
    c_p: f64,
    delta: f64,
    rho: f64,
    contact: bool,
    prescribed_stator: bool,
) -> EigenReport {
    let (q, v) = model.from_polar(&PolarState {
        rho,
        ..Default::default()
    });
    let mass = model.equations_of_motion(&q, &v).mass;
    let (k, grad) = potential_hessian(model, &q, k_p, delta, contact);
    let mut c = damping_matrix(model, &q);
    if contact && c_p > 0.0 {
        let g = model.contact_geometry(&q, &v).grad_rho;
        for i in 0..N {
            for j in 0..N {
                c[i][j] += c_p * g[i] * g[j];
            }
        }
    }
    let keep: Vec<usize> = (0..N)
        .filter(|&i| !(prescribed_stator && i == model.stator_index()))
        .collect();
    let n = keep.len();
    let m = DMatrix::from_fn(n, n, |i, j| mass[keep[i]][keep[j]]);
    let kk = DMatrix::from_fn(n, n, |i, j| k[keep[i]][keep[j]]);
    let cc = DMatrix::from_fn(n, n, |i, j| c[keep[i]][keep[j]]);
    let minv = m
        .clone()
        .try_inverse()
        .expect("the mass matrix is invertible");
    let mut a = DMatrix::<f64>::zeros(2 * n, 2 * n);
    for i in 0..n {
        a[(i, n + i)] = 1.0;
    }
    let mk = -&minv * &kk;
    let mc = -&minv * cc;
    for i in 0..n {
        for j in 0..n {
            a[(n + i, j)] = mk[(i, j)];
            a[(n + i, n + j)] = mc[(i, j)];
        }
    }
    let ev = a.complex_eigenvalues();
    let mut eigenvalues: Vec<(f64, f64)> = ev.iter().map(|z| (z.re, z.im)).collect();
    eigenvalues.sort_by(|x, y| y.1.total_cmp(&x.1).then(y.0.total_cmp(&x.0)));
    let names = model.coordinate_names();
    // Undamped modes: with M = L L^T, L^-1 K L^-T y = w^2 y, phi = L^-T y.
    let (omegas, dominant): (Vec<f64>, Vec<usize>) = match m.clone().cholesky() {
        Some(ch) => {
            let linv = ch
                .l()
                .try_inverse()
                .expect("a Cholesky factor is invertible");
            let sym = &linv * &kk * linv.transpose();
            let se = nalgebra::SymmetricEigen::new((&sym + sym.transpose()) * 0.5);
            (0..n)
                .map(|j| {
                    let phi = linv.transpose() * se.eigenvectors.column(j);
                    let dom = (0..n)
                        .max_by(|&a, &b| {
                            let w = |i: usize| phi[i].abs() * m[(i, i)].sqrt();
                            w(a).total_cmp(&w(b))
                        })
                        .unwrap_or(0);
                    (se.eigenvalues[j].max(0.0).sqrt(), dom)
                })
                .unzip()
        }
        None => (vec![0.0], vec![0]),
    };
    let modes = assign_modes(&eigenvalues, &omegas)
        .into_iter()
        .map(|j| describe(names[keep[dominant[j]]]))
        .collect();
    EigenReport {
        model: model.name(),
        linearized: String::new(),
        modes,
        contact,
        rho,
        coordinates: keep.iter().map(|&i| names[i]).collect(),
        residual: keep.iter().map(|&i| grad[i].abs()).fold(0.0, f64::max),
        eigenvalues,
    }
}

/// Equilibrium radial position, eq. 3.53: `(K_r rho0 + lambda K_p delta) / (K_r + lambda K_p)`.
pub fn equilibrium_rho(k_r: f64, rho0: f64, k_p: f64, delta: f64, contact: bool) -> f64 {
    let l = if contact { 1.0 } else { 0.0 };
    (k_r * rho0 + l * k_p * delta) / (k_r + l * k_p)
}

/// Linearizes a scenario's model; `force_contact` includes the contact spring
/// even if the equilibrium does not touch the shell (as Sec. 3.2.2 does).
pub fn eigen(sc: &Scenario, force_contact: bool) -> EigenReport {
    let p = sc.params;
    let delta = p.clearance();
    let contact = force_contact || p.rho0 > delta;
    let tilting = match sc.model {
        ModelKind::Tilt6 | ModelKind::Tilt5 => {
            Some(TiltingDisc::new(p).expect("a tilt scenario's rod is checked"))
        }
        _ => None,
    };
    // The tilting disc rests where gravity and the bend balance (found by
    // Newton's method on its potential); in contact, eq. 3.53's radius.
    let rho = match &tilting {
        Some(m) if !contact => {
            let q = m.static_equilibrium(0.0, 0.0);
            q[0].hypot(q[1])
        }
        _ => equilibrium_rho(p.k_r, p.rho0, p.k_p, delta, contact),
    };
    let pres = sc.model.speed_driven();
    let (k_p, c_p) = (sc.law.k_p, sc.law.c_p);
    let stator = if pres {
        "stator angle prescribed by the speed drive (dropped)"
    } else {
        "stator free"
    };
    let linearized = match sc.model {
        ModelKind::Melakhessou4 => format!("the Melakhessou two-section ROM, {stator}"),
        ModelKind::Liao4 | ModelKind::Liao3 => format!("the Liao two-section ROM, {stator}"),
        ModelKind::Liao5 => format!("the Liao ROM with rotor tilt, {stator}"),
        ModelKind::Exact4 | ModelKind::Exact3 => format!("the Cartesian (exact) ROM, {stator}"),
        ModelKind::Tilt6 | ModelKind::Tilt5 => format!("the tilting-disc ROM, {stator}"),
        ModelKind::Rapier => format!(
            "the multibody rig has no closed-form Jacobian: the Cartesian ROM (rom.exact4) with the rig's lumped parameters, {stator}"
        ),
    };
    let mut r = match sc.model {
        ModelKind::Melakhessou4 => linearize(
            &TwoSection {
                p,
                variant: TwoSectionVariant::Melakhessou,
            },
            k_p,
            c_p,
            delta,
            rho,
            contact,
            pres,
        ),
        ModelKind::Liao4 | ModelKind::Liao3 => linearize(
            &TwoSection {
                p,
                variant: TwoSectionVariant::Liao,
            },
            k_p,
            c_p,
            delta,
            rho,
            contact,
            pres,
        ),
        ModelKind::Liao5 => linearize(&Tilt5 { p }, k_p, c_p, delta, rho, contact, pres),
        // The rig has no closed-form Jacobian: linearize the Cartesian ROM
        // with the rig's lumped parameters (stiffnesses from its springs).
        ModelKind::Exact4 | ModelKind::Exact3 | ModelKind::Rapier => {
            linearize(&Cartesian { p }, k_p, c_p, delta, rho, contact, pres)
        }
        ModelKind::Tilt6 | ModelKind::Tilt5 => {
            let m = tilting.expect("built above");
            linearize(&m, k_p, c_p, delta, rho, contact, pres)
        }
    };
    r.model = sc.model.name();
    r.linearized = linearized;
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_mode_takes_a_conjugate_pair_of_the_nearest_frequency() {
        // Two modes at 6 and 48 rad/s, lightly damped: +-48i go to mode 1,
        // +-6i to mode 0, whatever the order of the frequencies.
        let ev = [(-0.1, 48.0), (-0.01, 6.0), (-0.01, -6.0), (-0.1, -48.0)];
        assert_eq!(assign_modes(&ev, &[48.0, 6.0]), vec![0, 1, 1, 0]);
        // Two equal frequencies: each takes one pair.
        let ev = [(0.0, 6.0), (0.0, 6.0), (0.0, -6.0), (0.0, -6.0)];
        let a = assign_modes(&ev, &[6.0, 6.0]);
        assert_eq!(a.iter().filter(|&&j| j == 0).count(), 2);
    }
}
