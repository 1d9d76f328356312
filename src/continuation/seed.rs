//! Starting guesses for the corrector from a state on (or near) an
//! attractor, e.g. a run's end state: an equilibrium if the field is small
//! there, else a periodic orbit whose period is the first close return of
//! the flow to that state through the section normal to the field.

use super::flow::{flow, FlowSettings};
use super::orbit::Kind;
use super::system::Hybrid;

/// A guess: the kind, the state and (orbits) the period.
#[derive(Debug, Clone, PartialEq)]
pub struct Seed {
    /// Equilibrium or autonomous orbit.
    pub kind: Kind,
    /// The state.
    pub x: Vec<f64>,
    /// The period guess \[s\] (0 for an equilibrium).
    pub period: f64,
    /// How closely the flow returned (scaled distance; 0 for an equilibrium).
    pub return_distance: f64,
}

/// The scaled size of a vector (the largest component over its scale).
fn scaled_norm<H: Hybrid>(sys: &H, v: &[f64]) -> f64 {
    (0..v.len())
        .map(|i| v[i].abs() / sys.scale(i))
        .fold(0.0, f64::max)
}

/// Classifies the state `x` of an autonomous system: an equilibrium when the
/// scaled field is below `still` (per unit time), else an orbit, its
/// period the time of the closest return to `x` through the section
/// `f(x) . (y - x) = 0` (crossed in the field's direction) within `horizon`.
/// `None` if the flow fails or never returns.
pub fn seed<H: Hybrid>(sys: &H, x: &[f64], horizon: f64, still: f64) -> Option<Seed> {
    let n = sys.dim();
    let mode = sys.mode_of(0.0, x);
    let mut f0 = vec![0.0; n];
    sys.field(mode, 0.0, x, &mut f0);
    if scaled_norm(sys, &f0) < still {
        return Some(Seed {
            kind: Kind::Equilibrium,
            x: x.to_vec(),
            period: 0.0,
            return_distance: 0.0,
        });
    }
    // Section function and the state along the flow, sampled finely.
    let section = |y: &[f64]| -> f64 { (0..n).map(|i| f0[i] * (y[i] - x[i])).sum() };
    let samples: Vec<f64> = (1..=4000).map(|k| horizon * k as f64 / 4000.0).collect();
    let mut prev: Option<(f64, Vec<f64>, f64)> = None;
    let mut crossings: Vec<(f64, f64)> = Vec::new();
    let mut obs = |t: f64, y: &[f64], _m: H::Mode| {
        let s = section(y);
        if let Some((tp, yp, sp)) = &prev {
            if *sp < 0.0 && s >= 0.0 && t > *tp {
                // Linear interpolation to the crossing.
                let a = sp / (sp - s);
                let yc: Vec<f64> = (0..n).map(|i| yp[i] + a * (y[i] - yp[i])).collect();
                let d: Vec<f64> = (0..n).map(|i| yc[i] - x[i]).collect();
                let dist = scaled_norm(sys, &d);
                let tc = tp + a * (t - tp);
                if tc > 1e-6 * horizon {
                    crossings.push((tc, dist));
                }
            }
        }
        prev = Some((t, y.to_vec(), s));
    };
    let settings = FlowSettings::default();
    flow(
        sys, mode, 0.0, x, horizon, false, &settings, &samples, &mut obs,
    )
    .ok()?;
    // The first return nearly as close as the closest (a multiple of the
    // period returns as closely as the period itself).
    let closest = crossings.iter().map(|c| c.1).fold(f64::INFINITY, f64::min);
    let &(period, dist) = crossings
        .iter()
        .find(|c| c.1 <= (2.0 * closest).max(1e-3))?;
    Some(Seed {
        kind: Kind::Autonomous,
        x: x.to_vec(),
        period,
        return_distance: dist,
    })
}
