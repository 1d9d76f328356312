//! The distance of a steady state from its nearest discontinuity-induced
//! bifurcation: the smallest interior minimum, over the orbit, of a guard
//! of the mode the orbit is in (an equilibrium: the smallest guard of its
//! mode). It reaches zero where a guard becomes tangent to the orbit:
//! grazing of the wall (contact appears), a normal force touching zero
//! inside a contact phase (lift-off appears), a slip speed touching zero
//! (stick appears). A guard that fires at a segment's end is not a
//! tangency, and neither is a guard rising from zero right after an event:
//! only interior minima count, each refined by golden-section search on
//! short flows from the sample before it.

use super::flow::{flow, FlowSettings};
use super::orbit::{Kind, Steady};
use super::system::Hybrid;

/// The tangency nearest zero on a steady state.
#[derive(Debug, Clone, PartialEq)]
pub struct Margin {
    /// The smallest interior minimum of a guard (its units).
    pub value: f64,
    /// Which guard.
    pub guard: &'static str,
    /// Where along the orbit \[s\].
    pub t: f64,
}

/// Samples per period when looking for interior minima.
const SAMPLES: usize = 256;

/// The margin of `steady` (see the module docs); `None` if no guard has an
/// interior minimum.
pub fn margin<H: Hybrid>(
    sys: &H,
    steady: &Steady<H::Mode>,
    kind: Kind,
    s: &FlowSettings,
) -> Option<Margin> {
    if kind == Kind::Equilibrium {
        let mut g = Vec::new();
        sys.guards(steady.mode, 0.0, &steady.x, &mut g);
        return g
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .map(|(i, &v)| Margin {
                value: v,
                guard: sys.guard_name(steady.mode, i),
                t: 0.0,
            });
    }
    // A quarter period more than one, so that a minimum at the orbit's
    // start is interior too.
    let horizon = 1.25 * steady.period;
    let times: Vec<f64> = (1..SAMPLES)
        .map(|k| horizon * k as f64 / SAMPLES as f64)
        .collect();
    // The states met, split into segments at mode changes.
    let mut segs: Vec<Vec<(f64, Vec<f64>)>> = vec![Vec::new()];
    let mut modes = vec![steady.mode];
    let mut last_t = f64::NEG_INFINITY;
    let mut obs = |t: f64, x: &[f64], m: H::Mode| {
        // A new segment at a mode change and after an event's jump (the
        // same time twice: the state before the jump, then after it).
        if m != *modes.last().expect("a mode") || t == last_t {
            segs.push(Vec::new());
            modes.push(m);
        }
        segs.last_mut().expect("a segment").push((t, x.to_vec()));
        last_t = t;
    };
    let mode0 = sys.mode_of(0.0, &steady.x);
    flow(
        sys, mode0, 0.0, &steady.x, horizon, false, s, &times, &mut obs,
    )
    .ok()?;
    let mut best: Option<Margin> = None;
    let mut g = Vec::new();
    for (seg, &mode) in segs.iter().zip(&modes) {
        let mut series: Vec<Vec<f64>> = Vec::new();
        for (t, x) in seg {
            sys.guards(mode, *t, x, &mut g);
            series.push(g.clone());
        }
        let n_guards = series.first().map_or(0, |v| v.len());
        // Guard i at three consecutive samples: indices read clearer here.
        #[allow(clippy::needless_range_loop)]
        for i in 0..n_guards {
            for k in 1..seg.len().saturating_sub(1) {
                let (a, b, c) = (series[k - 1][i], series[k][i], series[k + 1][i]);
                if b <= a && b <= c && (b < a || b < c) {
                    let (t, v) = refine(sys, mode, i, &seg[k - 1], seg[k + 1].0, s);
                    if best.as_ref().is_none_or(|m| v < m.value) {
                        best = Some(Margin {
                            value: v,
                            guard: sys.guard_name(mode, i),
                            t,
                        });
                    }
                }
            }
        }
    }
    best
}

/// Golden-section search for the minimum of guard `i` over `[t_a, t_b]`,
/// each trial state a flow from `(t_a, x_a)` in `mode`.
fn refine<H: Hybrid>(
    sys: &H,
    mode: H::Mode,
    i: usize,
    (ta, xa): &(f64, Vec<f64>),
    tb: f64,
    s: &FlowSettings,
) -> (f64, f64) {
    let mut g = Vec::new();
    let mut at = |t: f64| -> f64 {
        let x = if t <= *ta {
            xa.clone()
        } else {
            match flow(
                sys,
                mode,
                *ta,
                xa,
                t,
                false,
                s,
                &[],
                &mut |_: f64, _: &[f64], _| {},
            ) {
                Ok(end) if end.events.is_empty() => end.x,
                _ => return f64::INFINITY,
            }
        };
        sys.guards(mode, t, &x, &mut g);
        g.get(i).copied().unwrap_or(f64::INFINITY)
    };
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (*ta, tb);
    let mut c = b - phi * (b - a);
    let mut d = a + phi * (b - a);
    let (mut fc, mut fd) = (at(c), at(d));
    for _ in 0..60 {
        if (b - a).abs() <= 1e-13 * b.abs().max(1.0) {
            break;
        }
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - phi * (b - a);
            fc = at(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + phi * (b - a);
            fd = at(d);
        }
    }
    if fc < fd {
        (c, fc)
    } else {
        (d, fd)
    }
}
