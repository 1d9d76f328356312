//! The corrector of pseudo-arclength continuation (Newton's method and the
//! chord method on the steady-state problem with the arclength condition),
//! the branch's tangent, and the settings and points the continuation and
//! the location of special points share.

use super::margin::Margin;
use super::orbit::{
    linearise, residual, steady_of, unknowns, Family, Kind, NewtonSettings, Steady,
};
use super::system::Hybrid;
use nalgebra::{DMatrix, DVector};

/// Settings of a continuation run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// First step (scaled arclength).
    pub ds: f64,
    /// Smallest step before the run stops.
    pub ds_min: f64,
    /// Largest step.
    pub ds_max: f64,
    /// At most this many points.
    pub max_points: usize,
    /// The parameter's range: the run stops on leaving it.
    pub p_range: (f64, f64),
    /// Start towards increasing (`+1`) or decreasing (`-1`) parameter.
    pub direction: f64,
    /// The corrector.
    pub newton: NewtonSettings,
    /// Stability margin on the multipliers' moduli.
    pub stability_tol: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            ds: 0.02,
            ds_min: 1e-9,
            ds_max: 0.1,
            max_points: 200,
            p_range: (f64::NEG_INFINITY, f64::INFINITY),
            direction: 1.0,
            newton: NewtonSettings::default(),
            stability_tol: 1e-6,
        }
    }
}

impl Settings {
    /// The defaults within a user's limits (`drillsim continue
    /// --max-points --ds-max`): the first step no larger than the largest.
    pub fn limited(max_points: usize, ds_max: f64) -> Self {
        let d = Settings::default();
        Settings {
            max_points,
            ds_max,
            ds: ds_max.min(d.ds),
            ..d
        }
    }
}

/// One point of a branch.
#[derive(Debug, Clone)]
pub struct Point<M> {
    /// The steady state.
    pub steady: Steady<M>,
    /// Stable?
    pub stable: bool,
    /// The unit tangent (scaled variables), the parameter's component last.
    pub tangent: Vec<f64>,
    /// Distance from the nearest tangency (grazing, lift-off, stick onset).
    pub margin: Option<Margin>,
}

/// The unknowns' scales: the state's, the period's, the parameter's.
pub(crate) fn scales<F: Family>(fam: &F, p: f64, w: &[f64]) -> Vec<f64> {
    let sys = fam.at(p);
    let n = sys.dim();
    let k = unknowns(fam.kind(p), n);
    (0..=k)
        .map(|i| {
            if i < n {
                sys.scale(i)
            } else if i < k {
                w[i].abs().max(1e-9)
            } else {
                fam.parameter_scale()
            }
        })
        .collect()
}

/// The corrector of pseudo-arclength: Newton on `G(u, p) = 0` and
/// `tau . (w - w_pred) = 0` (scaled), from `w_pred`; the phase condition
/// against `x_ref`. Returns the point, the number of iterations and the
/// extended Jacobian at the solution (for the next tangent).
#[allow(clippy::type_complexity)]
pub(crate) fn correct_arclength<F: Family>(
    fam: &F,
    w_pred: &[f64],
    tau: &[f64],
    x_ref: &[f64],
    sc: &[f64],
    newton: &NewtonSettings,
) -> Result<
    (
        Vec<f64>,
        usize,
        DMatrix<f64>,
        Steady<<F::System as Hybrid>::Mode>,
    ),
    String,
> {
    let k = w_pred.len() - 1;
    let mut w = w_pred.to_vec();
    for it in 0..newton.max_iter {
        let p = w[k];
        let lin = linearise(fam, &w[..k], p, x_ref, &newton.flow).map_err(|e| e.to_string())?;
        let mut a = DMatrix::zeros(k + 1, k + 1);
        a.view_mut((0, 0), (k, k)).copy_from(&lin.ju);
        a.view_mut((0, k), (k, 1)).copy_from(&lin.jp);
        let mut rhs = DVector::zeros(k + 1);
        rhs.rows_mut(0, k).copy_from(&(-&lin.r));
        let mut arc = 0.0;
        for j in 0..=k {
            a[(k, j)] = tau[j] / sc[j];
            arc += tau[j] * (w[j] - w_pred[j]) / sc[j];
        }
        rhs[k] = -arc;
        let dw = a
            .clone()
            .lu()
            .solve(&rhs)
            .ok_or("singular extended Jacobian")?;
        let rn = (0..k).map(|i| lin.r[i].abs() / sc[i]).fold(0.0, f64::max);
        let dn = (0..=k).map(|i| dw[i].abs() / sc[i]).fold(0.0, f64::max);
        if !rn.is_finite() || !dn.is_finite() {
            return Err("the corrector diverged".into());
        }
        for (wi, d) in w.iter_mut().zip(dw.iter()) {
            *wi += d;
        }
        if rn < newton.tol && dn < newton.tol {
            // The linearisation a step of size below tol away: its
            // multipliers are the solution's to that order.
            let st = steady_of(fam, &w[..k], w[k], lin);
            return Ok((w, it + 1, a, st));
        }
    }
    Err(format!("no convergence in {} iterations", newton.max_iter))
}

/// At most this many chord iterations before the corrector falls back to
/// Newton's method.
const CHORD_MAX: usize = 10;

/// The corrector with a frozen Jacobian (the chord method): the extended
/// Jacobian `a0` of the previous point (its last row replaced by `tau`),
/// factorised once; each iteration flows the state alone. At convergence
/// the point is linearised once (its multipliers and the next tangent are
/// the solution's own). `None` if it does not converge in [`CHORD_MAX`]
/// iterations (the caller then uses Newton's method). Per point this costs
/// one variational flow instead of one per Newton iteration.
#[allow(clippy::type_complexity)]
pub(crate) fn correct_chord<F: Family>(
    fam: &F,
    w_pred: &[f64],
    tau: &[f64],
    x_ref: &[f64],
    sc: &[f64],
    newton: &NewtonSettings,
    a0: &DMatrix<f64>,
) -> Option<(
    Vec<f64>,
    usize,
    DMatrix<f64>,
    Steady<<F::System as Hybrid>::Mode>,
)> {
    let k = w_pred.len() - 1;
    let mut a = a0.clone();
    for j in 0..=k {
        a[(k, j)] = tau[j] / sc[j];
    }
    let lu = a.lu();
    let mut w = w_pred.to_vec();
    for it in 0..CHORD_MAX {
        let r = residual(fam, &w[..k], w[k], x_ref, &newton.flow).ok()?;
        let mut rhs = DVector::zeros(k + 1);
        rhs.rows_mut(0, k).copy_from(&(-&r));
        rhs[k] = -(0..=k)
            .map(|j| tau[j] * (w[j] - w_pred[j]) / sc[j])
            .sum::<f64>();
        let dw = lu.solve(&rhs)?;
        let rn = (0..k).map(|i| r[i].abs() / sc[i]).fold(0.0, f64::max);
        let dn = (0..=k).map(|i| dw[i].abs() / sc[i]).fold(0.0, f64::max);
        if !rn.is_finite() || !dn.is_finite() {
            return None;
        }
        for (wi, d) in w.iter_mut().zip(dw.iter()) {
            *wi += d;
        }
        if rn < newton.tol && dn < newton.tol {
            let lin = linearise(fam, &w[..k], w[k], x_ref, &newton.flow).ok()?;
            let mut a_new = DMatrix::zeros(k + 1, k + 1);
            a_new.view_mut((0, 0), (k, k)).copy_from(&lin.ju);
            a_new.view_mut((0, k), (k, 1)).copy_from(&lin.jp);
            for j in 0..=k {
                a_new[(k, j)] = tau[j] / sc[j];
            }
            let st = steady_of(fam, &w[..k], w[k], lin);
            return Some((w, it + 1, a_new, st));
        }
    }
    None
}

/// The unit tangent of the branch at a solution from its extended Jacobian
/// `a` (whose last row is the previous tangent, or `e_p` at the start).
pub(crate) fn tangent(a: &DMatrix<f64>, sc: &[f64], previous: &[f64]) -> Option<Vec<f64>> {
    let k = a.nrows() - 1;
    // The Jacobian is in unscaled variables; its rows act on dw = sc * dz.
    let mut b = a.clone();
    for j in 0..=k {
        for i in 0..k {
            b[(i, j)] *= sc[j];
        }
        b[(k, j)] = previous[j];
    }
    let mut rhs = DVector::zeros(k + 1);
    rhs[k] = 1.0;
    let t = b.lu().solve(&rhs)?;
    let norm = t.norm();
    let mut t: Vec<f64> = t.iter().map(|v| v / norm).collect();
    let dot: f64 = t.iter().zip(previous).map(|(a, b)| a * b).sum();
    if dot < 0.0 {
        t.iter_mut().for_each(|v| *v = -*v);
    }
    Some(t)
}

/// The unknowns `(x, [T], p)` of a steady state.
pub(crate) fn point_vector<M>(st: &Steady<M>, kind: Kind) -> Vec<f64> {
    let mut w = st.x.clone();
    if kind == Kind::Autonomous {
        w.push(st.period);
    }
    w.push(st.p);
    w
}
