//! Special points between two consecutive points of a branch, detected by
//! the sign change of a test function and located by the Illinois method
//! on the arclength from the first point (each trial point a corrected
//! solution):
//!
//! | label | what | test function |
//! |---|---|---|
//! | `FP` | fold (a real multiplier through +1, the branch turns back) | the tangent's parameter component |
//! | `PD` | period doubling (a real multiplier through -1) | modulus of the critical multiplier minus 1 |
//! | `NS` | Neimark-Sacker (a complex pair through the unit circle) | the same |
//! | `HB` | Hopf (an equilibrium's complex pair through the imaginary axis) | its real part |
//! | `BP` | a real multiplier through +1 without a fold (branch point) | modulus minus 1 |
//! | `GR` | tangency of a guard: grazing, lift-off, stick or slip onset | the [`super::margin`] |
//! | `SC` | the orbit's event sequence (or an equilibrium's mode) changes | sequence equal to the first point's |

use super::corrector::{correct_arclength, point_vector, tangent, Point, Settings};
use super::margin::margin;
use super::orbit::{is_stable, nontrivial_index, Family, Kind};
use super::system::Hybrid;

/// What a special point is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SpecialKind {
    /// Fold.
    Fold,
    /// Period doubling.
    PeriodDoubling,
    /// Neimark-Sacker (torus).
    NeimarkSacker,
    /// Hopf (of an equilibrium).
    Hopf,
    /// Branch point.
    BranchPoint,
    /// A guard tangent to the orbit (its name).
    Tangency(&'static str),
    /// The event sequence changes.
    SignatureChange,
}

impl SpecialKind {
    /// The two-letter label (as COCO and AUTO print them).
    pub fn label(&self) -> &'static str {
        match self {
            SpecialKind::Fold => "FP",
            SpecialKind::PeriodDoubling => "PD",
            SpecialKind::NeimarkSacker => "NS",
            SpecialKind::Hopf => "HB",
            SpecialKind::BranchPoint => "BP",
            SpecialKind::Tangency(_) => "GR",
            SpecialKind::SignatureChange => "SC",
        }
    }
}

/// A located special point.
#[derive(Debug, Clone)]
pub struct Special<M> {
    /// What it is.
    pub kind: SpecialKind,
    /// The branch point it follows (index).
    pub after: usize,
    /// The point itself.
    pub point: Point<M>,
    /// The test function's value there (0 when located exactly).
    pub residual: f64,
}

/// The number of unstable multipliers (eigenvalues) of a point, the
/// autonomous orbit's trivial one aside.
fn unstable_count<M>(pt: &Point<M>, kind: Kind, tol: f64) -> usize {
    let st = &pt.steady;
    match kind {
        Kind::Equilibrium => st.eigenvalues.iter().filter(|e| e.0 > tol).count(),
        _ => {
            let skip = (kind == Kind::Autonomous)
                .then(|| nontrivial_index(&st.multipliers))
                .flatten();
            st.multipliers
                .iter()
                .enumerate()
                .filter(|&(i, m)| Some(i) != skip && m.0.hypot(m.1) > 1.0 + tol)
                .count()
        }
    }
}

/// The multiplier (eigenvalue) nearest the stability boundary, the trivial one aside.
fn critical<M>(pt: &Point<M>, kind: Kind) -> Option<(f64, f64)> {
    let st = &pt.steady;
    match kind {
        Kind::Equilibrium => st
            .eigenvalues
            .iter()
            .copied()
            .min_by(|a, b| a.0.abs().total_cmp(&b.0.abs())),
        _ => {
            let skip = (kind == Kind::Autonomous)
                .then(|| nontrivial_index(&st.multipliers))
                .flatten();
            st.multipliers
                .iter()
                .enumerate()
                .filter(|&(i, _)| Some(i) != skip)
                .map(|(_, &m)| m)
                .min_by(|a, b| {
                    (a.0.hypot(a.1) - 1.0)
                        .abs()
                        .total_cmp(&(b.0.hypot(b.1) - 1.0).abs())
                })
        }
    }
}

/// The event sequence of a point as text (the modes and guards in order;
/// an equilibrium: its mode).
pub fn signature<M: std::fmt::Debug>(pt: &Point<M>) -> String {
    let st = &pt.steady;
    if st.events.is_empty() {
        return format!("{:?}", st.mode);
    }
    st.events
        .iter()
        .map(|e| format!("{:?}:{}", e.from, e.name))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The special points whose test functions change sign from `a` to `b`.
pub(crate) fn classify<M: std::fmt::Debug>(
    a: &Point<M>,
    b: &Point<M>,
    kind: Kind,
) -> Option<Vec<SpecialKind>> {
    let mut out = Vec::new();
    let k = a.tangent.len() - 1;
    let fold = a.tangent[k] * b.tangent[k] < 0.0;
    if fold {
        out.push(SpecialKind::Fold);
    }
    let tol = 1e-6;
    if unstable_count(a, kind, tol) != unstable_count(b, kind, tol) {
        let more = if unstable_count(a, kind, tol) > unstable_count(b, kind, tol) {
            a
        } else {
            b
        };
        if let Some((re, im)) = critical(more, kind) {
            let complex = im.abs() > 1e-7 * re.hypot(im).max(1e-12);
            let sk = match (kind, complex) {
                (Kind::Equilibrium, true) => Some(SpecialKind::Hopf),
                (Kind::Equilibrium, false) => (!fold).then_some(SpecialKind::BranchPoint),
                (_, true) => Some(SpecialKind::NeimarkSacker),
                (_, false) if re < 0.0 => Some(SpecialKind::PeriodDoubling),
                (_, false) => (!fold).then_some(SpecialKind::BranchPoint),
            };
            out.extend(sk);
        }
    }
    let tangency = match (&a.margin, &b.margin) {
        (Some(ma), Some(mb)) if (ma.value > 0.0) != (mb.value > 0.0) => Some(ma.guard),
        _ => None,
    };
    if let Some(g) = tangency {
        out.push(SpecialKind::Tangency(g));
    } else if signature(a) != signature(b) {
        out.push(SpecialKind::SignatureChange);
    }
    (!out.is_empty()).then_some(out)
}

/// The test function of `sk` at a point (see the module docs).
fn test_value<M: std::fmt::Debug>(sk: &SpecialKind, pt: &Point<M>, kind: Kind, first: &str) -> f64 {
    match sk {
        SpecialKind::Fold => pt.tangent[pt.tangent.len() - 1],
        SpecialKind::Hopf => critical(pt, kind).map_or(0.0, |c| c.0),
        SpecialKind::PeriodDoubling | SpecialKind::NeimarkSacker | SpecialKind::BranchPoint => {
            critical(pt, kind).map_or(0.0, |c| c.0.hypot(c.1) - 1.0)
        }
        SpecialKind::Tangency(_) => pt.margin.as_ref().map_or(f64::NAN, |m| m.value),
        SpecialKind::SignatureChange => {
            if signature(pt) == first {
                1.0
            } else {
                -1.0
            }
        }
    }
}

/// Locates the zero of `sk`'s test function between `a` and `b`.
pub(crate) fn locate<F: Family>(
    fam: &F,
    a: &Point<<F::System as Hybrid>::Mode>,
    b: &Point<<F::System as Hybrid>::Mode>,
    sk: SpecialKind,
    sc: &[f64],
    settings: &Settings,
) -> Option<Special<<F::System as Hybrid>::Mode>> {
    let kind = fam.kind(a.steady.p);
    let first = signature(a);
    let wa = point_vector(&a.steady, kind);
    let wb = point_vector(&b.steady, kind);
    let tau = &a.tangent;
    let sigma_b: f64 = (0..wa.len())
        .map(|j| tau[j] * (wb[j] - wa[j]) / sc[j])
        .sum();
    let (mut lo, mut hi) = (0.0, sigma_b);
    let (mut f_lo, mut f_hi) = (
        test_value(&sk, a, kind, &first),
        test_value(&sk, b, kind, &first),
    );
    let bisect_only = matches!(sk, SpecialKind::SignatureChange);
    let mut best = b.clone();
    let mut side = 0i8;
    for _ in 0..60 {
        if (hi - lo).abs() <= 1e-10 * sigma_b.abs().max(1e-12) {
            break;
        }
        let mut s = if bisect_only {
            0.5 * (lo + hi)
        } else {
            (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
        };
        if !s.is_finite() || (s - lo) * (s - hi) >= 0.0 {
            s = 0.5 * (lo + hi);
        }
        let pred: Vec<f64> = (0..wa.len()).map(|j| wa[j] + s * tau[j] * sc[j]).collect();
        let (_, _, am, st) =
            correct_arclength(fam, &pred, tau, &a.steady.x, sc, &settings.newton).ok()?;
        let t_m = tangent(&am, sc, tau)?;
        let sys = fam.at(st.p);
        let stable = is_stable(&st, kind, settings.stability_tol);
        let mg = margin(&sys, &st, kind, &settings.newton.flow);
        let pt = Point {
            steady: st,
            stable,
            tangent: t_m,
            margin: mg,
        };
        let f = test_value(&sk, &pt, kind, &first);
        if !f.is_finite() {
            return None;
        }
        best = pt;
        if (f > 0.0) == (f_lo > 0.0) {
            lo = s;
            f_lo = f;
            if side == -1 {
                f_hi *= 0.5;
            }
            side = -1;
        } else {
            hi = s;
            f_hi = f;
            if side == 1 {
                f_lo *= 0.5;
            }
            side = 1;
        }
        if !bisect_only && f.abs() < 1e-12 {
            break;
        }
    }
    let residual = test_value(&sk, &best, kind, &first);
    Some(Special {
        kind: sk,
        after: 0,
        point: best,
        residual,
    })
}
