//! A rig scenario as a continuation problem: the multibody rig under the
//! drive held at its final speed, seen from the drive
//! ([`crate::continuation::rig`]), one numeric key of the scenario as the
//! parameter (every value checked by the scenario rules), and the start
//! from the scenario's own run: its end state, taken as a synchronous whirl
//! (an equilibrium seen from the drive) when it whirls forward or not at
//! all, and as a periodic orbit whose period is that of the whirl seen from
//! the drive when it whirls backward.

use super::problem::{held_start, BranchRow, Request, SpecialRow, Study};
use crate::continuation::rig::{
    continue_rig, DriveFrame, RigBranch, RigKind, RigModel, RigSettings, RigSteady,
};
use crate::model::drive::Drive;
use crate::record::{Memory, Outcome};
use crate::scenario::Scenario;
use crate::sweep::grid::scenario_with;
use std::sync::Mutex;

/// Steps of an equilibrium's map: 0.05 s at the default dt of 1e-4 (long
/// enough that the multipliers' moduli resolve a decay of 1e-3 per second,
/// short enough that a Jacobian costs 55 x 500 steps).
const EQUILIBRIUM_STEPS: usize = 500;

/// The rig model of a rig scenario under a constant speed.
fn model_of(sc: &Scenario) -> Result<RigModel, String> {
    let setup = sc
        .rig
        .as_ref()
        .ok_or_else(|| format!("{}: not a rig scenario", sc.source))?;
    let omega = match sc.drive {
        Drive::Speed { omega1, .. } => omega1,
        _ => return Err(format!("{}: continuation needs a speed drive", sc.source)),
    };
    Ok(RigModel {
        chain: setup.chain.clone(),
        law: sc.law,
        omega,
        settings: setup.settings,
    })
}

/// The rig at each parameter value, the last few kept (a Jacobian's
/// columns but one share their parameter: the URDF is read once).
struct Family<'a> {
    held: &'a Scenario,
    key: &'a str,
    cache: Mutex<Vec<(u64, RigModel)>>,
}

impl Family<'_> {
    fn at(&self, p: f64) -> Result<RigModel, String> {
        if let Some((_, m)) = self
            .cache
            .lock()
            .expect("cache")
            .iter()
            .find(|(b, _)| *b == p.to_bits())
        {
            return Ok(m.clone());
        }
        let sc = scenario_with(self.held, self.key, p).map_err(|e| e.to_string())?;
        let m = model_of(&sc)?;
        let mut c = self.cache.lock().expect("cache");
        if c.len() >= 4 {
            c.remove(0);
        }
        c.push((p.to_bits(), m.clone()));
        Ok(m)
    }
}

/// Continues the rig scenario's steady state (see the module docs).
pub(crate) fn rig_study(
    req: &Request,
    progress: &mut dyn FnMut(f64, &str),
) -> Result<Study, String> {
    let base = &req.scenario;
    let key = req.key.as_str();
    let (held, p0) = held_start(req)?;
    let fam = Family {
        held: &held,
        key,
        cache: Mutex::new(Vec::new()),
    };
    let family = |p: f64| fam.at(p);
    progress(0.0, "the starting run");
    let mut mem = Memory::default();
    let report = crate::run::run_into(base, &mut mem).map_err(|e| e.to_string())?;
    if report.outcome != Outcome::Completed {
        return Err(format!(
            "{}: the starting run did not complete ({:?})",
            base.source, report.outcome
        ));
    }
    let state = report
        .final_rig
        .ok_or("the starting run gave no rig state")?;
    let model = family(p0)?;
    let frame = DriveFrame::new(state.clone(), model.sim(model.settings.dt).drive_dof());
    let z0 = frame.reduce(&state);
    // The whirl seen from the drive over the run's last tenth.
    let n = mem.samples.len();
    let tail = &mem.samples[n - (n / 10).max(1)..];
    let w = tail.iter().map(|s| s.whirl_rate).sum::<f64>() / tail.len() as f64;
    let (kind, t0) = if w < 0.0 {
        // The held drive's speed: the scenario's final one.
        let t = std::f64::consts::TAU / (model.omega - w).abs();
        let steps = (t / model.settings.dt).round().max(8.0) as usize;
        (RigKind::Orbit { steps }, t)
    } else {
        (
            RigKind::Equilibrium {
                steps: EQUILIBRIUM_STEPS,
            },
            0.0,
        )
    };
    let lo = p0.min(req.to);
    let hi = p0.max(req.to);
    let set = RigSettings {
        p_range: (lo, hi),
        direction: (req.to - p0).signum(),
        max_points: req.settings.max_points,
        ds_max: req.settings.ds_max.max(RigSettings::default().ds_min),
        ..RigSettings::default()
    };
    let span = (hi - lo).max(f64::MIN_POSITIVE);
    let branch = continue_rig(&family, frame, kind, &z0, t0, p0, &set, &mut |p, what| {
        progress(
            ((p - p0).abs() / span).min(1.0),
            &format!("{key} {p:.6}: {what}"),
        )
    })?;
    let rows = rows_of(&branch, &set);
    let special = special_rows(&branch, &set);
    Ok(Study {
        key: req.key.clone(),
        rows,
        special,
        ends: vec![branch.end.clone()],
    })
}

fn multipliers_text(mu: &[(f64, f64)]) -> String {
    mu.iter()
        .map(|(re, im)| format!("{re:.6e}{im:+.6e}j"))
        .collect::<Vec<_>>()
        .join(" ")
}

fn rows_of(b: &RigBranch, set: &RigSettings) -> Vec<BranchRow> {
    b.points
        .iter()
        .enumerate()
        .map(|(i, pt)| BranchRow {
            branch: 0,
            point: i,
            param: pt.p,
            kind: b.kind.name(),
            period: pt.period,
            stats: pt.observed.stats,
            stable: pt.stable(b.kind, set.stability_tol),
            label: pt.observed.stats.label(),
            max_multiplier: pt.max_multiplier(b.kind),
            multipliers: multipliers_text(&pt.multipliers),
            signature: pt.observed.stats.label().to_string(),
        })
        .collect()
}

/// The multiplier of largest modulus (the trivial one of an orbit aside).
fn critical(pt: &RigSteady, kind: RigKind) -> (f64, f64) {
    let m = pt.max_multiplier(kind);
    pt.multipliers
        .iter()
        .copied()
        .filter(|z| (z.0.hypot(z.1) - m).abs() <= 1e-12 * m.max(1.0))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or((m, 0.0))
}

/// The special points between consecutive points, each placed where its
/// test function's linear interpolation crosses zero (no bisection: each
/// trial would be a corrected rig orbit); its state is the nearer point's.
fn special_rows(b: &RigBranch, set: &RigSettings) -> Vec<SpecialRow> {
    let mut counts = std::collections::BTreeMap::<&str, usize>::new();
    let mut label = |kind: &'static str| {
        let c = counts.entry(kind).or_insert(0);
        *c += 1;
        format!("{kind}{c}")
    };
    let row = |pt: &RigSteady, param: f64, kind: &'static str, label: String, detail: String| {
        SpecialRow {
            branch: 0,
            label,
            kind,
            param,
            period: pt.period,
            rho_max: pt.observed.stats.rho_max,
            stable: pt.stable(b.kind, set.stability_tol),
            detail,
            state: pt.z.clone(),
        }
    };
    let mut out = Vec::new();
    let Some(first) = b.points.first() else {
        return out;
    };
    out.push(row(first, first.p, "EP", label("EP"), "start".into()));
    let k = first.tangent.len() - 1;
    for w in b.points.windows(2) {
        let (a, c) = (&w[0], &w[1]);
        let near = |fa: f64, fc: f64| -> (f64, &RigSteady) {
            let s = fa / (fa - fc);
            (a.p + s * (c.p - a.p), if s < 0.5 { a } else { c })
        };
        if a.tangent[k] * c.tangent[k] < 0.0 {
            let (p, pt) = near(a.tangent[k], c.tangent[k]);
            out.push(row(
                pt,
                p,
                "FP",
                label("FP"),
                "fold: the branch turns back".into(),
            ));
        }
        let (ma, mc) = (a.max_multiplier(b.kind), c.max_multiplier(b.kind));
        let (fa, fc) = (ma - 1.0 - set.stability_tol, mc - 1.0 - set.stability_tol);
        if fa * fc < 0.0 {
            let (p, pt) = near(fa, fc);
            let z = critical(if fa > 0.0 { a } else { c }, b.kind);
            let (kind, what) = if z.1.abs() > 1e-9 {
                match b.kind {
                    RigKind::Equilibrium { .. } => ("HB", "a complex pair of multipliers"),
                    RigKind::Orbit { .. } => ("NS", "a complex pair of multipliers"),
                }
            } else if z.0 < 0.0 {
                ("PD", "a real multiplier through -1")
            } else {
                ("BP", "a real multiplier through +1")
            };
            let detail = format!(
                "{what} crosses the unit circle ({:.6}{:+.6}j); {}",
                z.0,
                z.1,
                if fa < 0.0 {
                    "stability lost"
                } else {
                    "stability gained"
                }
            );
            out.push(row(pt, p, kind, label(kind), detail));
        }
        let (la, lc) = (a.observed.stats.label(), c.observed.stats.label());
        if la != lc {
            // Contact appears or vanishes: the gap's (off the wall) or the
            // smallest normal force's (on it) zero, by the one that changes sign.
            let (fa, fc) = (a.observed.gap_min, c.observed.gap_min);
            let (p, pt) = if fa * fc < 0.0 {
                near(fa, fc)
            } else {
                (0.5 * (a.p + c.p), c)
            };
            out.push(row(pt, p, "GR", label("GR"), format!("{la} -> {lc}")));
        }
    }
    let last = b.points.last().expect("a point");
    out.push(row(last, last.p, "EP", label("EP"), b.end.clone()));
    out
}
