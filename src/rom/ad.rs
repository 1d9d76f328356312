//! Equations of motion by automatic differentiation of a [`Lagrangian`].
//!
//! With `p = dT/dq'`, Lagrange's equations `d/dt p - dT/dq + dU/dq + dR/dq' = Q`
//! read `M q'' = -(dp/dq) q' + dT/dq - dU/dq - dR/dq' + Q`, `M = d2T/dq'2`.
//! Every derivative is exact (hyper-dual and dual numbers), so the only thing a
//! model states is its energies.

use super::{ContactGeometry, Eom, Lagrangian, Scalar};
use num_dual::{Dual64, HyperDual64};

fn lift<D: Scalar, const N: usize>(x: &[f64; N]) -> [D; N] {
    x.map(D::from)
}

/// `M`, and `f` such that `M q'' = f` without contact and drive.
pub fn equations_of_motion<L: Lagrangian<N>, const N: usize>(
    model: &L,
    q: &[f64; N],
    v: &[f64; N],
) -> Eom<N> {
    let qh: [HyperDual64; N] = lift(q);
    let mut mass = [[0.0; N]; N];
    for i in 0..N {
        for j in i..N {
            let mut vh: [HyperDual64; N] = lift(v);
            vh[i].eps1 = 1.0;
            vh[j].eps2 = 1.0;
            let mij = model.kinetic_energy(&qh, &vh).eps1eps2;
            mass[i][j] = mij;
            mass[j][i] = mij;
        }
    }
    Eom {
        mass,
        force: generalized_force(model, q, v),
    }
}

/// `f` of [`equations_of_motion`] alone (for a model that states its mass
/// matrix in closed form).
pub fn generalized_force<L: Lagrangian<N>, const N: usize>(
    model: &L,
    q: &[f64; N],
    v: &[f64; N],
) -> [f64; N] {
    let mut force = [0.0; N];
    // (dp_i/dq) q' from T(q + eps1 q', q' + eps2 e_i).
    let q_dir: [HyperDual64; N] = core::array::from_fn(|k| HyperDual64::new(q[k], v[k], 0.0, 0.0));
    for (i, fi) in force.iter_mut().enumerate() {
        let mut vh: [HyperDual64; N] = lift(v);
        vh[i].eps2 = 1.0;
        *fi = -model.kinetic_energy(&q_dir, &vh).eps1eps2;
    }
    // + d(T - U)/dq - dR/dq'
    let vd: [Dual64; N] = lift(v);
    let qd: [Dual64; N] = lift(q);
    for (i, fi) in force.iter_mut().enumerate() {
        let mut qi = qd;
        qi[i].eps = 1.0;
        let l = model.kinetic_energy(&qi, &vd) - model.potential_energy(&qi);
        let mut vi = vd;
        vi[i].eps = 1.0;
        *fi += l.eps - model.dissipation(&qd, &vi).eps;
    }
    force
}

/// Contact geometry by differentiation of `rho(q)` and `V_rel(q, q')`.
pub fn contact_geometry<L: Lagrangian<N>, const N: usize>(
    model: &L,
    q: &[f64; N],
    v: &[f64; N],
) -> ContactGeometry<N> {
    let qd: [Dual64; N] = lift(q);
    let vd: [Dual64; N] = lift(v);
    let mut grad_rho = [0.0; N];
    let mut slip_jacobian = [0.0; N];
    for i in 0..N {
        let mut qi = qd;
        qi[i].eps = 1.0;
        grad_rho[i] = model.rho(&qi).eps;
        let mut vi = vd;
        vi[i].eps = 1.0;
        slip_jacobian[i] = model.slip_velocity(&qd, &vi).eps;
    }
    let q_dir: [Dual64; N] = core::array::from_fn(|k| Dual64::new(q[k], v[k]));
    let slip = model.slip_velocity(&q_dir, &vd);
    let rho = model.rho(q);
    let rho_dot = grad_rho.iter().zip(v).map(|(g, w)| g * w).sum();
    ContactGeometry {
        rho,
        rho_dot,
        grad_rho,
        slip: slip.re,
        slip_jacobian,
        slip_bias: slip.eps,
    }
}
