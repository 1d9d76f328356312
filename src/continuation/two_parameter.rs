//! Two-parameter continuation of a tangency of an equilibrium (a grazing of
//! the synchronous whirl: the whirl that just touches the shell), as a
//! curve in the plane of two parameters: the unknowns `(x, p1, p2)` solve
//! `f(x; p1, p2) = 0` and `g(x) = 0` (the guard at zero), one equation
//! fewer than unknowns, continued by pseudo-arclength. The Jacobian of the
//! whole system is by central differences (equilibria: a field evaluation a
//! column).

use super::system::Hybrid;
use nalgebra::{DMatrix, DVector};

/// A point of a two-parameter curve.
#[derive(Debug, Clone, PartialEq)]
pub struct CurvePoint {
    /// The first parameter.
    pub p1: f64,
    /// The second parameter.
    pub p2: f64,
    /// The equilibrium there.
    pub x: Vec<f64>,
}

/// A two-parameter curve and why it ended.
#[derive(Debug, Clone)]
pub struct Curve {
    /// The points in order.
    pub points: Vec<CurvePoint>,
    /// Why the run stopped.
    pub end: String,
}

/// Settings of a two-parameter run.
#[derive(Debug, Clone, Copy)]
pub struct CurveSettings {
    /// Step (scaled arclength).
    pub ds: f64,
    /// At most this many points.
    pub max_points: usize,
    /// The second parameter's range: the run stops on leaving it.
    pub p2_range: (f64, f64),
    /// Newton's tolerance (scaled).
    pub tol: f64,
    /// The parameters' scales.
    pub scales: (f64, f64),
}

/// The residual `(f, g)` at `w = (x, p1, p2)`.
fn residual<H: Hybrid>(
    at: &impl Fn(f64, f64) -> H,
    mode: H::Mode,
    guard: usize,
    w: &[f64],
) -> DVector<f64> {
    let n = w.len() - 2;
    let sys = at(w[n], w[n + 1]);
    let mut f = vec![0.0; n];
    sys.field(mode, 0.0, &w[..n], &mut f);
    let mut g = Vec::new();
    sys.guards(mode, 0.0, &w[..n], &mut g);
    let mut r = DVector::zeros(n + 1);
    for i in 0..n {
        r[i] = f[i];
    }
    r[n] = g[guard];
    r
}

/// The Jacobian of [`residual`] by central differences, step `1e-7` of each
/// unknown's scale.
fn jacobian<H: Hybrid>(
    at: &impl Fn(f64, f64) -> H,
    mode: H::Mode,
    guard: usize,
    w: &[f64],
    sc: &[f64],
) -> DMatrix<f64> {
    let n = w.len() - 2;
    let mut j = DMatrix::zeros(n + 1, n + 2);
    for c in 0..n + 2 {
        let h = 1e-7 * sc[c];
        let mut wp = w.to_vec();
        let mut wm = w.to_vec();
        wp[c] += h;
        wm[c] -= h;
        let d = (residual(at, mode, guard, &wp) - residual(at, mode, guard, &wm)) / (2.0 * h);
        j.set_column(c, &d);
    }
    j
}

/// The unit tangent (scaled) of the curve at `w`, oriented along `previous`.
fn tangent(j: &DMatrix<f64>, sc: &[f64], previous: &[f64]) -> Option<Vec<f64>> {
    let k = j.ncols();
    let mut b = DMatrix::zeros(k, k);
    for r in 0..k - 1 {
        for c in 0..k {
            b[(r, c)] = j[(r, c)] * sc[c];
        }
    }
    for c in 0..k {
        b[(k - 1, c)] = previous[c];
    }
    let mut rhs = DVector::zeros(k);
    rhs[k - 1] = 1.0;
    let t = b.lu().solve(&rhs)?;
    let norm = t.norm();
    let mut t: Vec<f64> = t.iter().map(|v| v / norm).collect();
    if t.iter().zip(previous).map(|(a, b)| a * b).sum::<f64>() < 0.0 {
        t.iter_mut().for_each(|v| *v = -*v);
    }
    Some(t)
}

/// Continues the tangency of guard `guard` of `mode` from the equilibrium
/// `x0` at `(p1, p2)` (a located tangency of a one-parameter branch), in the
/// direction of increasing `p2` if `up`.
pub fn continue_tangency<H: Hybrid>(
    at: impl Fn(f64, f64) -> H,
    mode: H::Mode,
    guard: usize,
    x0: &[f64],
    (p1, p2): (f64, f64),
    up: bool,
    settings: &CurveSettings,
) -> Curve {
    let n = x0.len();
    let sys0 = at(p1, p2);
    let mut sc: Vec<f64> = (0..n).map(|i| sys0.scale(i)).collect();
    sc.push(settings.scales.0);
    sc.push(settings.scales.1);
    let mut w: Vec<f64> = x0.to_vec();
    w.push(p1);
    w.push(p2);
    let mut points = Vec::new();
    // Correct the start with p2 held (the tangency point of the branch is
    // located to a tolerance, not exactly).
    let mut e2 = vec![0.0; n + 2];
    e2[n + 1] = if up { 1.0 } else { -1.0 };
    let mut tau = e2.clone();
    let end = 'run: loop {
        if points.len() >= settings.max_points {
            break format!("{} points", settings.max_points);
        }
        let pred: Vec<f64> = if points.is_empty() {
            w.clone()
        } else {
            (0..n + 2)
                .map(|c| w[c] + settings.ds * tau[c] * sc[c])
                .collect()
        };
        // Newton on (F, arclength) = 0; at the start the arclength row
        // holds p2.
        let mut v = pred.clone();
        let mut converged = false;
        for _ in 0..20 {
            let r = residual(&at, mode, guard, &v);
            let j = jacobian(&at, mode, guard, &v, &sc);
            let mut a = DMatrix::zeros(n + 2, n + 2);
            a.view_mut((0, 0), (n + 1, n + 2)).copy_from(&j);
            let mut rhs = DVector::zeros(n + 2);
            rhs.rows_mut(0, n + 1).copy_from(&(-&r));
            let mut arc = 0.0;
            for c in 0..n + 2 {
                a[(n + 1, c)] = tau[c] / sc[c];
                arc += tau[c] * (v[c] - pred[c]) / sc[c];
            }
            rhs[n + 1] = -arc;
            let Some(dv) = a.lu().solve(&rhs) else {
                break 'run "singular Jacobian".to_string();
            };
            let rn = (0..n)
                .map(|i| r[i].abs() / sc[i])
                .fold(r[n].abs() / sc[0], f64::max);
            let dn = (0..n + 2).map(|c| dv[c].abs() / sc[c]).fold(0.0, f64::max);
            for c in 0..n + 2 {
                v[c] += dv[c];
            }
            if !dn.is_finite() {
                break;
            }
            if rn < settings.tol && dn < settings.tol {
                converged = true;
                break;
            }
        }
        if !converged {
            break format!("no convergence after {} points", points.len());
        }
        let j = jacobian(&at, mode, guard, &v, &sc);
        let Some(t) = tangent(&j, &sc, &tau) else {
            break "no tangent".to_string();
        };
        tau = t;
        w = v;
        points.push(CurvePoint {
            p1: w[n],
            p2: w[n + 1],
            x: w[..n].to_vec(),
        });
        if w[n + 1] < settings.p2_range.0 || w[n + 1] > settings.p2_range.1 {
            break format!("left the range of the second parameter at {}", w[n + 1]);
        }
    };
    Curve { points, end }
}
