//! Pseudo-arclength continuation of a branch of steady states in one
//! parameter, with step control, and the detection and location of its
//! special points (see [`super::special`]).

use super::corrector::{correct_arclength, correct_chord, point_vector, scales, tangent};
pub use super::corrector::{Point, Settings};
use super::margin::margin;
use super::orbit::{linearise, unknowns, Family, Kind, Steady};
use super::special::{classify, locate, Special, SpecialKind};
use super::system::Hybrid;
use nalgebra::DMatrix;

/// A branch: its points in order and its special points.
#[derive(Debug, Clone)]
pub struct Branch<M> {
    /// The points.
    pub points: Vec<Point<M>>,
    /// The special points, located, each after the point of index `after`.
    pub special: Vec<Special<M>>,
    /// Why the run stopped.
    pub end: String,
}

/// Continues the branch through `start` (a corrected steady state).
#[allow(clippy::type_complexity)]
pub fn continue_branch<F: Family>(
    fam: &F,
    start: &Steady<<F::System as Hybrid>::Mode>,
    settings: &Settings,
    progress: &mut dyn FnMut(&Point<<F::System as Hybrid>::Mode>),
) -> Branch<<F::System as Hybrid>::Mode> {
    let n = start.x.len();
    let kind = fam.kind(start.p);
    let k = unknowns(kind, n);
    let mut w: Vec<f64> = start.x.clone();
    if kind == Kind::Autonomous {
        w.push(start.period);
    }
    w.push(start.p);
    let sc = scales(fam, start.p, &w);
    // The first tangent: previous = e_p in the direction asked for.
    let mut e_p = vec![0.0; k + 1];
    e_p[k] = settings.direction.signum();
    let first = linearise(fam, &w[..k], start.p, &start.x, &settings.newton.flow);
    let mut points = Vec::new();
    let mut special = Vec::new();
    let Ok(first) = first else {
        return Branch {
            points,
            special,
            end: "the start could not be linearised".into(),
        };
    };
    let mut a = DMatrix::zeros(k + 1, k + 1);
    a.view_mut((0, 0), (k, k)).copy_from(&first.ju);
    a.view_mut((0, k), (k, 1)).copy_from(&first.jp);
    let Some(mut tau) = tangent(&a, &sc, &e_p) else {
        return Branch {
            points,
            special,
            end: "no tangent at the start".into(),
        };
    };
    let point_of = |st: Steady<_>, tau: &[f64]| {
        let sys = fam.at(st.p);
        let stable = super::orbit::is_stable(&st, fam.kind(st.p), settings.stability_tol);
        let margin = margin(&sys, &st, fam.kind(st.p), &settings.newton.flow);
        Point {
            steady: st,
            stable,
            tangent: tau.to_vec(),
            margin,
        }
    };
    let p0 = point_of(start.clone(), &tau);
    progress(&p0);
    points.push(p0);
    let mut ds = settings.ds;
    // The last point's extended Jacobian, the chord corrector's matrix.
    let mut a_last: Option<DMatrix<f64>> = None;
    let end = loop {
        if points.len() >= settings.max_points {
            break format!("{} points", settings.max_points);
        }
        let last = points.last().expect("a point");
        let w_last = point_vector(&last.steady, kind);
        let pred: Vec<f64> = (0..=k).map(|j| w_last[j] + ds * tau[j] * sc[j]).collect();
        let chord = match &a_last {
            Some(a0) if kind != Kind::Equilibrium => {
                correct_chord(fam, &pred, &tau, &last.steady.x, &sc, &settings.newton, a0)
            }
            _ => None,
        };
        let by_chord = chord.is_some();
        let corrected = match chord {
            Some(c) => Ok(c),
            None => correct_arclength(fam, &pred, &tau, &last.steady.x, &sc, &settings.newton),
        };
        match corrected {
            Ok((w_new, iters, a_new, st)) => {
                let Some(tau_new) = tangent(&a_new, &sc, &tau) else {
                    break "no tangent".to_string();
                };
                let p = w_new[k];
                a_last = Some(a_new);
                let pt = point_of(st, &tau_new);
                if let Some(kind_sp) = classify(last, &pt, kind) {
                    for sp in kind_sp {
                        if let Some(s) = locate(fam, last, &pt, sp, &sc, settings) {
                            special.push(Special {
                                after: points.len() - 1,
                                ..s
                            });
                        }
                    }
                }
                let ds_used = ds;
                progress(&pt);
                points.push(pt);
                tau = tau_new;
                // The corrector stops when both the residual and its last
                // step are below the tolerance: from a good prediction
                // Newton takes 3-4 iterations (quadratic convergence from
                // about 1e-3), the chord a few more (linear convergence):
                // each has its own counts for a good and a poor step.
                let (good, poor) = if by_chord { (7, 10) } else { (5, 8) };
                if iters <= good {
                    ds = (ds * 1.5).min(settings.ds_max);
                } else if iters >= poor {
                    ds = (ds * 0.5).max(settings.ds_min);
                }
                // Approach a tangency geometrically: at most 0.9 of the way
                // to the zero of the margin, extrapolated from the last two points.
                if let Some(cap) = tangency_cap(&points, ds_used) {
                    if cap < settings.ds_min {
                        if let Some(sp) = tangency_end(&points, true) {
                            special.push(sp);
                        }
                        match switch(fam, &points, &tau, &sc, settings) {
                            Some((pt, t)) => {
                                progress(&pt);
                                points.push(pt);
                                tau = t;
                                ds = settings.ds;
                                continue;
                            }
                            None => break "a tangency, and no branch beyond it".to_string(),
                        }
                    }
                    ds = ds.min(cap);
                }
                if p < settings.p_range.0 || p > settings.p_range.1 {
                    break format!("left the parameter range at {p}");
                }
            }
            Err(why) => {
                ds *= 0.5;
                if ds < settings.ds_min {
                    // Steps that fail however short, with a guard's margin
                    // near zero: the branch of this event sequence ends at a
                    // tangency (grazing, lift-off, stick onset).
                    if let Some(sp) = tangency_end(&points, false) {
                        special.push(sp);
                    }
                    break format!("step below {:e}: {why}", settings.ds_min);
                }
            }
        }
    };
    Branch {
        points,
        special,
        end,
    }
}

/// A branch that ends where a guard's margin tends to zero: the last point
/// as the tangency, if its margin is below a thousandth of the first
/// point's and (unless `capped`: the approach was held to the margin) the
/// last three margins decrease.
fn tangency_end<M: Clone>(points: &[Point<M>], capped: bool) -> Option<Special<M>> {
    let m: Vec<&super::margin::Margin> = points
        .iter()
        .rev()
        .take(3)
        .map(|p| p.margin.as_ref())
        .collect::<Option<Vec<_>>>()?;
    let first = points.first()?.margin.as_ref()?.value;
    let decreasing = m.len() == 3 && m[0].value < m[1].value && m[1].value < m[2].value;
    ((capped || decreasing) && m[0].value >= 0.0 && m[0].value < 1e-3 * first.abs()).then(|| {
        let last = points.last().expect("a point");
        Special {
            kind: SpecialKind::Tangency(m[0].guard),
            after: points.len() - 1,
            point: last.clone(),
            residual: m[0].value,
        }
    })
}

/// The largest next step that goes at most nine tenths of the way to the
/// zero of the margin (the same guard's at the last two points,
/// decreasing), if any: the margin falls tenfold a step near a tangency.
fn tangency_cap<M>(points: &[Point<M>], ds_used: f64) -> Option<f64> {
    let [.., a, b] = points else { return None };
    let (ma, mb) = (a.margin.as_ref()?, b.margin.as_ref()?);
    if ma.guard != mb.guard || mb.value <= 0.0 || mb.value >= ma.value {
        return None;
    }
    let slope = (ma.value - mb.value) / ds_used;
    Some(0.9 * mb.value / slope)
}

/// Past a tangency: the first point beyond it, on the tangent, whose event
/// sequence differs (the orbit with the new event: a small impact, a short
/// contact, a brief stick), and its tangent.
#[allow(clippy::type_complexity)]
fn switch<F: Family>(
    fam: &F,
    points: &[Point<<F::System as Hybrid>::Mode>],
    tau: &[f64],
    sc: &[f64],
    settings: &Settings,
) -> Option<(Point<<F::System as Hybrid>::Mode>, Vec<f64>)> {
    let last = points.last()?;
    let kind = fam.kind(last.steady.p);
    let w = point_vector(&last.steady, kind);
    let before = super::special::signature(last);
    for step in [1e-6, 1e-5, 1e-4, 1e-3, 1e-2] {
        let ds = step * settings.ds_max.max(settings.ds);
        let pred: Vec<f64> = (0..w.len()).map(|j| w[j] + ds * tau[j] * sc[j]).collect();
        let Ok((_, _, a, st)) =
            correct_arclength(fam, &pred, tau, &last.steady.x, sc, &settings.newton)
        else {
            continue;
        };
        let Some(t) = tangent(&a, sc, tau) else {
            continue;
        };
        let sys = fam.at(st.p);
        let stable = super::orbit::is_stable(&st, kind, settings.stability_tol);
        let margin = margin(&sys, &st, kind, &settings.newton.flow);
        let pt = Point {
            steady: st,
            stable,
            tangent: t.clone(),
            margin,
        };
        if super::special::signature(&pt) != before {
            return Some((pt, t));
        }
    }
    None
}
