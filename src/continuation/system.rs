//! The piecewise-smooth (hybrid) systems continuation works on: a vector
//! field per mode, guard functions whose zeros end a mode, and the jump (mode
//! change and state reset) at each guard.
//!
//! Everything a shooting method needs beyond that is derived here: the
//! Jacobian of the field, the gradient of a guard and the Jacobian of a
//! reset, by central differences unless a system states them in closed form.

use nalgebra::{DMatrix, DVector};

/// A hybrid dynamical system `x' = f_m(t, x)` in mode `m`, valid while every
/// guard `g_{m,i}(t, x) > 0`; when guard `i` reaches zero the system jumps to
/// the mode and state [`Hybrid::jump`] gives.
pub trait Hybrid {
    /// The discrete mode.
    type Mode: Copy + PartialEq + std::fmt::Debug;

    /// Dimension of the state.
    fn dim(&self) -> usize;

    /// The vector field of `mode` at `(t, x)`, written into `dx`.
    fn field(&self, mode: Self::Mode, t: f64, x: &[f64], dx: &mut [f64]);

    /// The guards of `mode` at `(t, x)` (cleared and refilled): the mode holds
    /// while each is positive.
    fn guards(&self, mode: Self::Mode, t: f64, x: &[f64], out: &mut Vec<f64>);

    /// What guard `guard` of `mode` reaching zero at `(t, x)` leads to: the
    /// next mode and the state after the reset (the identity for a switch
    /// without a jump).
    fn jump(&self, mode: Self::Mode, guard: usize, t: f64, x: &[f64]) -> (Self::Mode, Vec<f64>);

    /// The mode a state starts in.
    fn mode_of(&self, t: f64, x: &[f64]) -> Self::Mode;

    /// A short name of guard `guard` of `mode` (`onset`, `separation`, ...).
    fn guard_name(&self, mode: Self::Mode, guard: usize) -> &'static str;

    /// The typical size of state component `i` (the scale of finite-difference
    /// steps and of the integrator's absolute tolerance).
    fn scale(&self, _i: usize) -> f64 {
        1.0
    }

    /// `df/dx` of `mode` at `(t, x)`; by default central differences.
    fn jacobian(&self, mode: Self::Mode, t: f64, x: &[f64]) -> DMatrix<f64> {
        let n = self.dim();
        let mut jac = DMatrix::zeros(n, n);
        let mut xp = x.to_vec();
        let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
        for j in 0..n {
            let h = fd_step(x[j], self.scale(j));
            xp[j] = x[j] + h;
            self.field(mode, t, &xp, &mut fp);
            xp[j] = x[j] - h;
            self.field(mode, t, &xp, &mut fm);
            xp[j] = x[j];
            for i in 0..n {
                jac[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
            }
        }
        jac
    }

    /// `(dg/dx, dg/dt)` of guard `guard` of `mode`; by default central differences.
    fn guard_gradient(
        &self,
        mode: Self::Mode,
        guard: usize,
        t: f64,
        x: &[f64],
    ) -> (DVector<f64>, f64) {
        let n = self.dim();
        let mut grad = DVector::zeros(n);
        let mut xp = x.to_vec();
        let mut g = Vec::new();
        let value = |t: f64, x: &[f64], g: &mut Vec<f64>| {
            self.guards(mode, t, x, g);
            g[guard]
        };
        for j in 0..n {
            let h = fd_step(x[j], self.scale(j));
            xp[j] = x[j] + h;
            let gp = value(t, &xp, &mut g);
            xp[j] = x[j] - h;
            let gm = value(t, &xp, &mut g);
            xp[j] = x[j];
            grad[j] = (gp - gm) / (2.0 * h);
        }
        let ht = fd_step(t, 1.0);
        let dt = (value(t + ht, x, &mut g) - value(t - ht, x, &mut g)) / (2.0 * ht);
        (grad, dt)
    }

    /// `dR/dx` of the reset of guard `guard` of `mode` (the next mode held
    /// fixed); by default central differences.
    fn jump_jacobian(&self, mode: Self::Mode, guard: usize, t: f64, x: &[f64]) -> DMatrix<f64> {
        let n = self.dim();
        let mut jac = DMatrix::zeros(n, n);
        let mut xp = x.to_vec();
        for j in 0..n {
            let h = fd_step(x[j], self.scale(j));
            xp[j] = x[j] + h;
            let (_, rp) = self.jump(mode, guard, t, &xp);
            xp[j] = x[j] - h;
            let (_, rm) = self.jump(mode, guard, t, &xp);
            xp[j] = x[j];
            for i in 0..n {
                jac[(i, j)] = (rp[i] - rm[i]) / (2.0 * h);
            }
        }
        jac
    }
}

/// A central-difference step for a component of value `x` and scale `s`:
/// the cube root of the machine epsilon times the larger of the two.
pub(crate) fn fd_step(x: f64, s: f64) -> f64 {
    6e-6 * x.abs().max(s.abs()).max(f64::MIN_POSITIVE)
}

/// The saltation matrix of a jump at `(t, x)`: the linearised map of
/// perturbations across the event,
/// `S = R_x + (f+ - R_x f- - ...)(g_x^T) / (g_x f- + g_t)`, with `f-` the field
/// before the event at `x`, `f+` the field after it at the reset state `R(x)`,
/// `g` the guard and `R` the reset (Leine and Nijmeijer 2004, Sec. 7.1; the
/// time derivative of a time-dependent guard in the denominator).
pub fn saltation<H: Hybrid>(
    sys: &H,
    mode: H::Mode,
    guard: usize,
    t: f64,
    x: &[f64],
) -> DMatrix<f64> {
    let n = sys.dim();
    let (next, xr) = sys.jump(mode, guard, t, x);
    let rx = sys.jump_jacobian(mode, guard, t, x);
    let (gx, gt) = sys.guard_gradient(mode, guard, t, x);
    let mut fm = vec![0.0; n];
    let mut fp = vec![0.0; n];
    sys.field(mode, t, x, &mut fm);
    sys.field(next, t, &xr, &mut fp);
    let fm = DVector::from_vec(fm);
    let fp = DVector::from_vec(fp);
    let denom = gx.dot(&fm) + gt;
    // R_t = 0: resets here do not depend on time.
    let num = &fp - &rx * &fm;
    &rx + num * gx.transpose() / denom
}
