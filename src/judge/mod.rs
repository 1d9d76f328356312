//! `drillsim judge SWEEP_DIR OBSERVATIONS`: a finished sweep judged against
//! the experiment's observations (`docs/observations.toml`), by the rule the
//! file states (see `docs/experiment.md`, "Judging").
//!
//! - [`observations`]: the file, parsed and checked;
//! - [`sweep_data`]: the sweep folder (manifest, `runs.csv`, `shares.csv`);
//! - [`table`]: the verdicts as `judge.md` and `judge.json`.
//!
//! A sweep's runs fall into **cases**: the runs that share the values of
//! every axis that is neither an ensemble axis nor the speed (on the
//! prediction sweeps: one case per friction pair). Each case has a pair and
//! an imbalance (from its `contact.pair` / `rig.m_b` axis, else from the
//! scenario, else from `--pair` / `--imbalance-g`). An observation is judged
//! on every case of its pair and imbalance that has all its speeds (and on
//! the cases of its `pair_alternative`, not scored); the members at a speed
//! are the case's runs at that speed off the run-down branch.

pub mod observations;
pub mod sweep_data;
pub mod table;

use crate::exit::Exit;
use observations::{Criterion, Observation, Observations};
use serde::Serialize;
use std::path::Path;
use sweep_data::{Run, SweepData, IMBALANCE_KEY, PAIR_KEY};

/// How two imbalances may differ and be the same \[g\] (the lab's masses
/// are given to 0.1 g).
pub const IMBALANCE_TOLERANCE_G: f64 = 0.05;

/// Why `judge` stopped: the message and the exit code's class.
#[derive(Debug, Clone)]
pub struct Error {
    /// The exit code's class.
    pub exit: Exit,
    /// What went wrong, naming the file, the key, the value and the rule.
    pub msg: String,
}

impl Error {
    /// Refused input ([`Exit::BadInput`]).
    pub fn input(msg: impl std::fmt::Display) -> Error {
        Error {
            exit: Exit::BadInput,
            msg: msg.to_string(),
        }
    }
}

/// What the sweep does not say itself.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// The friction pair of a sweep whose scenario names none.
    pub pair: Option<String>,
    /// The imbalance \[g\] of a sweep whose scenario gives no `rig.m_b`.
    pub imbalance_g: Option<f64>,
}

/// One speed of a judged observation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpeedVerdict {
    /// The grid speed \[rpm\].
    pub rpm: f64,
    /// The lab's speed \[rpm\].
    pub lab_rpm: f64,
    /// Runs at this speed (the ensemble).
    pub members: usize,
    /// Of them, those that show the observation.
    pub showing: usize,
    /// `showing / members`.
    pub share: f64,
    /// Whether most show it (`share > agree_above`).
    pub agrees: bool,
    /// A metric's smallest and largest value over the completed members,
    /// if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub range: Option<(f64, f64)>,
}

/// An observation's verdict on one case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// The observation's id.
    pub id: String,
    /// `training` or `held-out`.
    pub role: String,
    /// The pair judged (the observation's, or its alternative).
    pub pair: String,
    /// Whether it counts in the scores (the primary reading).
    pub scored: bool,
    /// The case's other axes (`key = value`), when the sweep has them.
    pub case: Vec<String>,
    /// Per speed.
    pub speeds: Vec<SpeedVerdict>,
    /// `agrees`, `disagrees` or `partly`.
    pub verdict: String,
    /// How many speeds agree.
    pub agreeing: usize,
}

/// An observation the sweep does not cover, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NotCovered {
    /// The observation's id.
    pub id: String,
    /// What the sweep lacks.
    pub why: String,
}

/// The verdicts of one sweep against one observations file.
#[derive(Debug, Clone)]
pub struct Judgement {
    /// The sweep's scenario name.
    pub sweep: String,
    /// Runs in the sweep.
    pub runs: usize,
    /// The observations file's name (no folder: the output does not depend
    /// on where it is called from).
    pub observations_file: String,
    /// The file, as read.
    pub observations: Observations,
    /// The rows, in the file's order.
    pub rows: Vec<Row>,
    /// The observations not covered.
    pub not_covered: Vec<NotCovered>,
}

/// A case: its axis values (the non-ensemble, non-speed axes), its pair and
/// imbalance \[kg\], its runs.
struct Case<'a> {
    key: Vec<(String, String)>,
    pair: Option<String>,
    m_b: Option<f64>,
    runs: Vec<&'a Run>,
}

impl Case<'_> {
    /// The case's axes other than its pair and imbalance (`key = value`).
    fn extra(&self) -> Vec<String> {
        self.key
            .iter()
            .filter(|(k, _)| k != PAIR_KEY && k != IMBALANCE_KEY)
            .map(|(k, v)| format!("{k} = {v}"))
            .collect()
    }
}

fn speed_of(data: &SweepData, r: &Run) -> Option<f64> {
    match data
        .axes
        .iter()
        .position(|a| a == crate::scenario::SPEED_KEY)
    {
        Some(i) => r.values[i].parse().ok(),
        None => data.base_speed,
    }
}

/// The sweep's cases, in grid order of their first run.
fn cases<'a>(data: &'a SweepData, opts: &Options) -> Result<Vec<Case<'a>>, Error> {
    let kept: Vec<usize> = (0..data.axes.len())
        .filter(|&i| {
            !data.ensemble.contains(&data.axes[i]) && data.axes[i] != crate::scenario::SPEED_KEY
        })
        .collect();
    let mut out: Vec<Case<'a>> = Vec::new();
    for r in data.runs.iter().filter(|r| r.branch != "down") {
        let key: Vec<(String, String)> = kept
            .iter()
            .map(|&i| (data.axes[i].clone(), r.values[i].clone()))
            .collect();
        if let Some(c) = out.iter_mut().find(|c| c.key == key) {
            c.runs.push(r);
            continue;
        }
        let axis = |k: &str| key.iter().find(|(a, _)| a == k).map(|(_, v)| v.clone());
        let pair = axis(PAIR_KEY)
            .or_else(|| data.base_pair.clone())
            .or_else(|| opts.pair.clone());
        let m_b = match axis(IMBALANCE_KEY) {
            Some(v) => Some(v.parse::<f64>().map_err(|_| {
                Error::input(format!(
                    "runs.csv: `{IMBALANCE_KEY}` = \"{v}\": not a number"
                ))
            })?),
            None => data.base_m_b.or(opts.imbalance_g.map(|g| g / 1000.0)),
        };
        out.push(Case {
            key,
            pair,
            m_b,
            runs: vec![r],
        });
    }
    Ok(out)
}

/// Whether run `r` shows what criterion `c` asks (rule 2 of the file).
pub fn shows(c: &Criterion, rule: &observations::Rule, r: &Run) -> bool {
    if !r.completed {
        return false;
    }
    let contact = r
        .metrics
        .get("contact_fraction")
        .copied()
        .unwrap_or(f64::NAN);
    match c {
        Criterion::Centred => contact <= rule.in_contact_above,
        Criterion::Contact => contact > rule.in_contact_above,
        Criterion::Phase(p) => r.label.split('+').any(|q| q == p),
        Criterion::Metric {
            column,
            target,
            sigma,
        } => r
            .metrics
            .get(column)
            .is_some_and(|v| (v - target).abs() <= *sigma),
    }
}

fn judge_case(
    o: &Observation,
    obs: &Observations,
    data: &SweepData,
    case: &Case<'_>,
) -> Result<Vec<SpeedVerdict>, String> {
    let crit = o.criterion();
    let mut speeds = Vec::new();
    for (&rpm, &lab_rpm) in o.rpm.iter().zip(&o.lab_rpm) {
        let members: Vec<&Run> = case
            .runs
            .iter()
            .copied()
            .filter(|r| {
                speed_of(data, r).is_some_and(|s| (s - rpm).abs() <= observations::RPM_TOLERANCE)
            })
            .collect();
        if members.is_empty() {
            return Err(format!("no run at {rpm} rpm"));
        }
        let showing = members
            .iter()
            .filter(|r| shows(&crit, &obs.rule, r))
            .count();
        let share = showing as f64 / members.len() as f64;
        let range = match &crit {
            Criterion::Metric { column, .. } => {
                let v = members
                    .iter()
                    .filter(|r| r.completed)
                    .filter_map(|r| r.metrics.get(column).copied())
                    .filter(|x| x.is_finite());
                v.fold(None, |acc: Option<(f64, f64)>, x| match acc {
                    None => Some((x, x)),
                    Some((lo, hi)) => Some((lo.min(x), hi.max(x))),
                })
            }
            _ => None,
        };
        speeds.push(SpeedVerdict {
            rpm,
            lab_rpm,
            members: members.len(),
            showing,
            share,
            agrees: share > obs.rule.agree_above,
            range,
        });
    }
    Ok(speeds)
}

/// `agrees` (every speed), `disagrees` (none) or `partly`.
fn verdict(speeds: &[SpeedVerdict]) -> (String, usize) {
    let k = speeds.iter().filter(|s| s.agrees).count();
    let v = if k == speeds.len() {
        "agrees"
    } else if k == 0 {
        "disagrees"
    } else {
        "partly"
    };
    (v.to_string(), k)
}

fn same_imbalance(m_b: Option<f64>, grams: f64) -> bool {
    m_b.is_some_and(|m| (m * 1000.0 - grams).abs() <= IMBALANCE_TOLERANCE_G)
}

/// Judges the sweep folder `dir` against the observations file `obs_path`.
/// Reads only; an error names the file, the key, the value and the rule.
pub fn judge(dir: &Path, obs_path: &Path, opts: &Options) -> Result<Judgement, Error> {
    let text = crate::fsio::read_bounded(obs_path, "an observations")
        .map_err(|e| Error::input(format!("{}: {e}", obs_path.display())))?;
    let obs = Observations::from_text(&text, obs_path).map_err(Error::input)?;
    if let Some(p) = &opts.pair {
        if crate::model::contact::friction_pair(p).is_none() {
            return Err(Error::input(format!(
                "--pair {}: unknown friction pair (known: aluminium-aluminium, rubber-aluminium, rubber-rubber)",
                crate::scenario::name::for_display(p)
            )));
        }
    }
    if let Some(g) = opts.imbalance_g {
        if !(g.is_finite() && g > 0.0) {
            return Err(Error::input(format!(
                "--imbalance-g {g}: the unbalanced mass in grams, positive"
            )));
        }
    }
    let data = sweep_data::read_sweep(dir)?;
    check_options(&data, opts, dir)?;
    let cases = cases(&data, opts)?;
    let mut rows = Vec::new();
    let mut not_covered = Vec::new();
    for o in &obs.observations {
        let mut why = None;
        let readings =
            std::iter::once((&o.pair, true)).chain(o.pair_alternative.iter().map(|p| (p, false)));
        let mut covered = false;
        for (pair, scored) in readings {
            for c in cases
                .iter()
                .filter(|c| c.pair.as_ref() == Some(pair) && same_imbalance(c.m_b, o.imbalance_g))
            {
                match judge_case(o, &obs, &data, c) {
                    Ok(speeds) => {
                        let (verdict, agreeing) = verdict(&speeds);
                        covered |= scored;
                        rows.push(Row {
                            id: o.id.clone(),
                            role: o.role.clone(),
                            pair: pair.clone(),
                            scored,
                            case: c.extra(),
                            speeds,
                            verdict,
                            agreeing,
                        });
                    }
                    Err(e) if scored => why = Some(e),
                    Err(_) => {}
                }
            }
        }
        if !covered {
            let why = why.unwrap_or_else(|| format!("no run with {}, {} g", o.pair, o.imbalance_g));
            not_covered.push(NotCovered {
                id: o.id.clone(),
                why,
            });
        }
    }
    if !rows.iter().any(|r| r.scored) {
        return Err(Error::input(format!(
            "{}: the sweep `{}` covers none of the observations of {} (its cases: {}): judge a sweep of the experiment's pairs, imbalances and speeds",
            dir.display(),
            data.name,
            obs_path.display(),
            describe_cases(&cases)
        )));
    }
    Ok(Judgement {
        sweep: data.name.clone(),
        runs: data.runs.len(),
        observations_file: obs_path
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default(),
        observations: obs,
        rows,
        not_covered,
    })
}

fn describe_cases(cases: &[Case<'_>]) -> String {
    let d: Vec<String> = cases
        .iter()
        .map(|c| {
            format!(
                "{}, {}",
                c.pair.as_deref().unwrap_or("pair unknown"),
                c.m_b.map_or("imbalance unknown".into(), |m| {
                    format!("{} g", (m * 1e4).round() / 10.0)
                })
            )
        })
        .collect();
    d.join("; ")
}

/// `--pair` and `--imbalance-g` only where the sweep does not say it.
fn check_options(data: &SweepData, opts: &Options, dir: &Path) -> Result<(), Error> {
    let m = dir.join("manifest.json");
    let says_pair = data.axes.iter().any(|a| a == PAIR_KEY) || data.base_pair.is_some();
    match (&opts.pair, says_pair) {
        (Some(p), true) => {
            return Err(Error::input(format!(
                "--pair {p}: the sweep names its pair itself ({}: `{PAIR_KEY}`); drop --pair",
                m.display()
            )))
        }
        (None, false) => {
            return Err(Error::input(format!(
                "{}: the sweep's scenario names no friction pair (no `{PAIR_KEY}` axis, no [contact] pair, or a friction-coefficient axis replaces it): give --pair",
                m.display()
            )))
        }
        _ => {}
    }
    let says_m_b = data.axes.iter().any(|a| a == IMBALANCE_KEY) || data.base_m_b.is_some();
    match (opts.imbalance_g, says_m_b) {
        (Some(g), true) => Err(Error::input(format!(
            "--imbalance-g {g}: the sweep gives its imbalance itself ({}: `{IMBALANCE_KEY}`); drop --imbalance-g",
            m.display()
        ))),
        (None, false) => Err(Error::input(format!(
            "{}: the sweep's scenario gives no `{IMBALANCE_KEY}` (the rig's own imbalance): give --imbalance-g",
            m.display()
        ))),
        _ => Ok(()),
    }
}
