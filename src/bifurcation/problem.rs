//! A scenario as a continuation problem: its ROM seen from the stator
//! ([`crate::continuation::rom::Rotating`]) under the drive held at its
//! final speed, one numeric key of the scenario as the parameter (every
//! value checked by the scenario rules, as a sweep's grid points are), and
//! the starting point from the scenario's own run: its end state, taken as
//! an equilibrium when the field is still there, else as a periodic orbit
//! whose period is the flow's first close return.

use crate::continuation::branch::{continue_branch, Point, Settings};
use crate::continuation::orbit::{correct, Kind};
use crate::continuation::rom::{OrbitStats, RomFamily, Rotating};
use crate::continuation::seed::seed;
use crate::model::drive::{rpm, to_rpm, Drive};
use crate::record::{Outcome, Sample, Sink};
use crate::rom::hybrid::{Mode, RomSystem};
use crate::rom::models::{Cartesian, TwoSection, TwoSectionVariant};
use crate::rom::phase::Phase;
use crate::rom::{Lagrangian, PolarState};
use crate::scenario::{ModelKind, Scenario, SPEED_KEY};
use crate::sweep::grid::scenario_with;

/// What to continue.
#[derive(Debug, Clone)]
pub struct Request {
    /// The scenario (a speed-driven ROM); its run gives the starting point.
    pub scenario: Scenario,
    /// The parameter: a numeric scenario key (`drive.speed_rpm`, `rig.m_b`, `contact.mu`, ...).
    pub key: String,
    /// The parameter's other end (the branch runs from the scenario's value towards it).
    pub to: f64,
    /// Continuation settings (the range and direction are set from `to`).
    pub settings: Settings,
}

/// One point of a branch, as `branches.csv` writes it.
#[derive(Debug, Clone, serde::Serialize)]
pub struct BranchRow {
    /// Branch number.
    pub branch: usize,
    /// Point number along it.
    pub point: usize,
    /// The parameter's value.
    pub param: f64,
    /// `equilibrium` (steady whirl seen from the stator) or `orbit`.
    pub kind: &'static str,
    /// Period seen from the stator \[s\] (0 for an equilibrium).
    pub period: f64,
    /// Lab-frame statistics over one period.
    pub stats: OrbitStats,
    /// Stable?
    pub stable: bool,
    /// The sweeps' phase label.
    pub label: &'static str,
    /// Largest modulus of a multiplier (the trivial one of an orbit aside).
    pub max_multiplier: f64,
    /// The multipliers, `re+imj` separated by spaces, largest first.
    pub multipliers: String,
    /// The event sequence over one period (equilibria: the mode).
    pub signature: String,
}

/// A special point, as `points.csv` writes it.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SpecialRow {
    /// Branch number.
    pub branch: usize,
    /// Its label (`GR1`, `FP2`, ...: the type and a running number).
    pub label: String,
    /// The type (`FP`, `PD`, `NS`, `HB`, `BP`, `GR`, `SC`, `EP`).
    pub kind: &'static str,
    /// The parameter's value.
    pub param: f64,
    /// Period \[s\].
    pub period: f64,
    /// Largest distance from the axis \[m\].
    pub rho_max: f64,
    /// Stable there?
    pub stable: bool,
    /// What happens (the guard of a tangency, the end's reason, ...).
    pub detail: String,
    /// The state there, seen from the stator (with the period: a restart's
    /// or a two-parameter run's start).
    pub state: Vec<f64>,
}

/// A finished continuation.
#[derive(Debug, Clone)]
pub struct Study {
    /// The parameter key.
    pub key: String,
    /// The branches' points.
    pub rows: Vec<BranchRow>,
    /// The special points.
    pub special: Vec<SpecialRow>,
    /// How each branch ended.
    pub ends: Vec<String>,
}

/// Keeps the last sample of a run.
struct Last(Option<Sample>);

impl Sink for Last {
    fn sample(&mut self, s: &Sample) -> std::io::Result<()> {
        self.0 = Some(*s);
        Ok(())
    }
    fn finish(&mut self, _: &Outcome) -> std::io::Result<()> {
        Ok(())
    }
}

/// The scenario's value of a numeric key (the speed key: the drive's final speed).
pub fn param_value(sc: &Scenario, key: &str) -> Result<f64, String> {
    if key == SPEED_KEY {
        return match sc.drive {
            Drive::Speed { omega1, .. } => Ok(to_rpm(omega1)),
            _ => Err(format!(
                "{}: continuation in {SPEED_KEY} needs a speed drive ([drive] speed_rpm or ramp)",
                sc.source
            )),
        };
    }
    let doc: toml::Table = toml::from_str(&sc.text).map_err(|e| e.to_string())?;
    let (table, leaf) = key
        .split_once('.')
        .ok_or_else(|| format!("--param {key}: a parameter key is TABLE.KEY (e.g. rig.m_b)"))?;
    let v = doc.get(table).and_then(|t| t.get(leaf)).ok_or_else(|| {
        format!(
            "{}: --param {key}: the scenario does not set {key}; set it in [{table}] so the branch has a start",
            sc.source
        )
    })?;
    v.as_float()
        .or_else(|| v.as_integer().map(|i| i as f64))
        .ok_or_else(|| format!("{}: --param {key}: {v} is not a number", sc.source))
}

/// Checks a request before any work: a speed-driven model the
/// continuation supports, a numeric key the scenario sets, and both ends
/// valid values of that key (by the scenario rules).
pub fn check(req: &Request) -> Result<(), String> {
    let sc = &req.scenario;
    if !matches!(
        sc.model,
        ModelKind::Exact3 | ModelKind::Liao3 | ModelKind::Rapier
    ) {
        return Err(unsupported(sc));
    }
    param_value(sc, SPEED_KEY)?;
    param_value(sc, &req.key)?;
    scenario_with(sc, &req.key, req.to)
        .map(|_| ())
        .map_err(|e| format!("--to {}: {e}", req.to))
}

fn unsupported(sc: &Scenario) -> String {
    format!(
        "{}: model {}: continuation follows the steady states of rom.exact3, rom.liao3 or the rig (rapier) under a speed drive, in the frame turning with it (the other ROMs and the torque-driven models are not supported yet); use one of those models",
        sc.source,
        sc.model.name()
    )
}

/// Runs the scenario as it is and returns the model's state at its end.
fn end_state<L: Lagrangian<N>, const N: usize>(
    sc: &Scenario,
    sys: &RomSystem<L, N>,
) -> Result<Phase<N>, String> {
    let mut last = Last(None);
    let report = crate::run::run_into(sc, &mut last).map_err(|e| e.to_string())?;
    if report.outcome != Outcome::Completed {
        return Err(format!(
            "{}: the starting run did not complete ({:?})",
            sc.source, report.outcome
        ));
    }
    let s = last.0.ok_or("the starting run gave no sample")?;
    let (q, v) = sys.model.from_polar(&PolarState::of_sample(&s));
    Ok(Phase { q, v })
}

/// Continues the branch of a ROM scenario through its end state (see the
/// module docs); the rig's is [`super::rig`]'s.
pub(crate) fn continue_rom(
    req: &Request,
    progress: &mut dyn FnMut(f64, &str),
) -> Result<Study, String> {
    match req.scenario.model {
        ModelKind::Exact3 => study(req, |sc| Cartesian { p: sc.params }, progress),
        ModelKind::Liao3 => study(
            req,
            |sc| TwoSection {
                p: sc.params,
                variant: TwoSectionVariant::Liao,
            },
            progress,
        ),
        _ => Err(unsupported(&req.scenario)),
    }
}

/// The start of a request: the scenario held at its final speed (what
/// every branch point varies) and the parameter's value in the scenario.
pub(crate) fn held_start(req: &Request) -> Result<(Scenario, f64), String> {
    let base = &req.scenario;
    let rpm_end = param_value(base, SPEED_KEY)?;
    let p0 = param_value(base, &req.key)?;
    let held = scenario_with(base, SPEED_KEY, rpm_end).map_err(|e| e.to_string())?;
    Ok((held, p0))
}

fn study<L: Lagrangian<N> + Copy, const N: usize>(
    req: &Request,
    model: impl Fn(&Scenario) -> L + Copy,
    progress: &mut dyn FnMut(f64, &str),
) -> Result<Study, String> {
    let base = &req.scenario;
    let key = req.key.as_str();
    let (held, p0) = held_start(req)?;
    for p in [p0, req.to] {
        if key != SPEED_KEY {
            scenario_with(&held, key, p).map_err(|e| format!("--to: {e}"))?;
        }
    }
    let held_sys = crate::run::system(&held, model(&held));
    let make = move |p: f64| -> RomSystem<L, N> {
        if key == SPEED_KEY {
            RomSystem {
                drive: Drive::constant_speed(rpm(p)),
                ..held_sys
            }
        } else {
            let sc = scenario_with(&held, key, p).expect("values between two valid ends are valid");
            crate::run::system(&sc, model(&sc))
        }
    };
    progress(0.0, "the starting run");
    let y_end = end_state(base, &make(p0))?;
    let sys0 = Rotating::new(make(p0)).expect("a constant speed");
    let z = sys0.reduce(&y_end);
    let turn = std::f64::consts::TAU / sys0.omega.abs();
    let sd = seed(&sys0, &z, 40.0 * turn, 1e-4 * sys0.omega.abs())
        .ok_or("the starting state's flow never returned near itself: no steady state to start from (run the scenario longer?)")?;
    let fam = RomFamily {
        make,
        kind: sd.kind,
        scale: if key == SPEED_KEY {
            10.0
        } else {
            p0.abs().max(1e-3)
        },
    };
    let mut u0 = sd.x.clone();
    if sd.kind == Kind::Autonomous {
        u0.push(sd.period);
    }
    let start = correct(&fam, &u0, p0, &req.settings.newton).map_err(|e| {
        format!(
            "the starting state did not converge to a steady state ({e}); its flow returned within {:.2e} (scaled) after {:.4} s",
            sd.return_distance, sd.period
        )
    })?;
    let lo = p0.min(req.to);
    let hi = p0.max(req.to);
    let settings = Settings {
        p_range: (lo, hi),
        direction: (req.to - p0).signum(),
        ..req.settings
    };
    let span = (hi - lo).max(f64::MIN_POSITIVE);
    let branch = continue_branch(&fam, &start, &settings, &mut |pt: &Point<Mode>| {
        let done = ((pt.steady.p - p0).abs() / span).min(1.0);
        progress(done, "continuing");
    });
    let rows = rows_of(&fam, 0, &branch.points, &settings);
    let special = special_rows(&fam, 0, &branch, &settings);
    Ok(Study {
        key: req.key.clone(),
        rows,
        special,
        ends: vec![branch.end],
    })
}

fn multipliers_text(mu: &[(f64, f64)]) -> String {
    mu.iter()
        .map(|(re, im)| format!("{re:.6e}{im:+.6e}j"))
        .collect::<Vec<_>>()
        .join(" ")
}

fn max_multiplier(st: &crate::continuation::orbit::Steady<Mode>, kind: Kind) -> f64 {
    let skip = (kind == Kind::Autonomous)
        .then(|| crate::continuation::orbit::nontrivial_index(&st.multipliers))
        .flatten();
    st.multipliers
        .iter()
        .enumerate()
        .filter(|&(i, _)| Some(i) != skip)
        .map(|(_, m)| m.0.hypot(m.1))
        .fold(0.0, f64::max)
}

fn rows_of<
    F: crate::continuation::orbit::Family<System = Rotating<L, N>>,
    L: Lagrangian<N>,
    const N: usize,
>(
    fam: &F,
    branch: usize,
    points: &[Point<Mode>],
    settings: &Settings,
) -> Vec<BranchRow> {
    points
        .iter()
        .enumerate()
        .filter_map(|(i, pt)| {
            let sys = fam.at(pt.steady.p);
            let kind = fam.kind(pt.steady.p);
            let stats = sys.statistics(&pt.steady, &settings.newton.flow)?;
            Some(BranchRow {
                branch,
                point: i,
                param: pt.steady.p,
                kind: if kind == Kind::Equilibrium {
                    "equilibrium"
                } else {
                    "orbit"
                },
                period: pt.steady.period,
                stats,
                stable: pt.stable,
                label: stats.label(),
                max_multiplier: max_multiplier(&pt.steady, kind),
                multipliers: multipliers_text(&pt.steady.multipliers),
                signature: crate::continuation::special::signature(pt),
            })
        })
        .collect()
}

fn special_rows<
    F: crate::continuation::orbit::Family<System = Rotating<L, N>>,
    L: Lagrangian<N>,
    const N: usize,
>(
    fam: &F,
    branch: usize,
    b: &crate::continuation::branch::Branch<Mode>,
    settings: &Settings,
) -> Vec<SpecialRow> {
    let mut counts = std::collections::BTreeMap::<&str, usize>::new();
    let mut label = |kind: &'static str| {
        let c = counts.entry(kind).or_insert(0);
        *c += 1;
        format!("{kind}{c}")
    };
    let mut out = Vec::new();
    let row = |pt: &Point<Mode>, kind: &'static str, label: String, detail: String| {
        let sys = fam.at(pt.steady.p);
        let rho_max = sys
            .statistics(&pt.steady, &settings.newton.flow)
            .map_or(f64::NAN, |s| s.rho_max);
        SpecialRow {
            branch,
            label,
            kind,
            param: pt.steady.p,
            period: pt.steady.period,
            rho_max,
            stable: pt.stable,
            detail,
            state: pt.steady.x.clone(),
        }
    };
    if let Some(first) = b.points.first() {
        out.push(row(first, "EP", label("EP"), "start".into()));
    }
    for s in &b.special {
        let kind = s.kind.label();
        let detail = match &s.kind {
            crate::continuation::special::SpecialKind::Tangency(g) => format!("tangency of {g}"),
            crate::continuation::special::SpecialKind::SignatureChange => format!(
                "{} -> {}",
                crate::continuation::special::signature(&b.points[s.after]),
                crate::continuation::special::signature(&s.point)
            ),
            other => format!("{other:?}"),
        };
        out.push(row(&s.point, kind, label(kind), detail));
    }
    if let Some(last) = b.points.last() {
        out.push(row(last, "EP", label("EP"), b.end.clone()));
    }
    out
}
