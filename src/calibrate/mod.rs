//! `drillsim calibrate SPEC.toml`: the rig's unmeasured parameters from
//! declared training observations, on a grid over their physical bounds.
//!
//! Every grid point is a candidate rig (the spec's rig file with the free
//! parameters set); each observation's scenario runs on it, and the
//! objective is `chi^2 = sum ((metric - target) / sigma)^2`. The best
//! candidate is written as a rig file (its free parameters marked
//! `identified` in its provenance) and its URDF, with a report of every
//! evaluation. Each parameter's uncertainty is the range of the grid points
//! with `chi^2 <= chi^2_min + 1` (the profile's one-sigma interval),
//! widened by one grid step on either side (the grid's resolution).
//!
//! Candidates run in parallel (one rig run per thread, so the result does
//! not depend on the thread count) and each evaluation is kept as it is
//! made (`points/NNNNN.json` in the output folder): an interrupted
//! calibration resumes where it stopped, and a folder made from another
//! spec, rig file or scenario is refused.
//!
//! - [`spec`]: the spec file.
//! - [`report`]: the report (`calibration.md`, `calibration.json`).
//! - [`store`]: the output folder (identity, kept evaluations).

pub mod report;
pub mod spec;
pub mod store;

use crate::analysis::{metrics, RigInfo};
use crate::exit::Exit;
use crate::record::{Memory, Outcome};
use crate::rig::provenance::{Kind, Provenance};
use crate::rig::Rig;
use crate::scenario::rig::{ResolvedRig, RigRequest};
use crate::scenario::Parsed;
use rayon::prelude::*;
use spec::Spec;
use std::path::{Path, PathBuf};

/// Why a calibration stopped without a result.
#[derive(Debug)]
pub struct Error {
    /// The class (the exit code).
    pub exit: Exit,
    /// What happened, naming the file, entry or folder.
    pub msg: String,
}

impl Error {
    /// A refused input (exit 2).
    pub fn input(msg: impl std::fmt::Display) -> Error {
        Error {
            exit: Exit::BadInput,
            msg: msg.to_string(),
        }
    }

    fn io(e: impl std::fmt::Display) -> Error {
        Error {
            exit: Exit::Io,
            msg: e.to_string(),
        }
    }
}

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.msg)
    }
}

/// How a calibration runs.
#[derive(Debug, Clone)]
pub struct Options {
    /// The output folder.
    pub out: PathBuf,
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// Progress on stderr.
    pub progress: crate::progress::Mode,
}

/// One candidate's evaluation.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Evaluation {
    /// The free parameters' values, in the spec's order.
    pub values: Vec<f64>,
    /// Each observation's metric on this candidate (NaN: the run diverged).
    pub metrics: Vec<f64>,
    /// `sum ((metric - target) / sigma)^2` (infinite if a run diverged).
    pub chi2: f64,
}

/// The result of a calibration.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Calibration {
    /// The spec's name.
    pub name: String,
    /// Every evaluation, in grid order.
    pub evaluations: Vec<Evaluation>,
    /// The index of the best one.
    pub best: usize,
    /// Per parameter: the range of the grid values with chi^2 <= min + 1,
    /// widened by a grid step on either side (clamped to the bounds).
    pub intervals: Vec<(f64, f64)>,
    /// The calibrated rig.
    #[serde(skip)]
    pub rig: Rig,
    /// How many evaluations an earlier call had kept in the folder.
    #[serde(skip)]
    pub resumed: usize,
}

/// Sets a rig-file key (`table.field`) of a rig given as a TOML value.
fn set_key(doc: &mut toml::Value, key: &str, x: f64) -> Result<(), String> {
    let (table, field) = key
        .split_once('.')
        .ok_or_else(|| format!("parameter `{key}`: a rig-file key is `table.field`"))?;
    let root = doc.as_table_mut().ok_or("the rig file is not a table")?;
    let t = root
        .entry(table.to_string())
        .or_insert_with(|| toml::Value::Table(Default::default()));
    let t = t
        .as_table_mut()
        .ok_or_else(|| format!("parameter `{key}`: `{table}` is not a table"))?;
    // Integer fields (rod.segments) take the nearest integer.
    let v = match t.get(field) {
        Some(toml::Value::Integer(_)) => toml::Value::Integer(x.round() as i64),
        _ => toml::Value::Float(x),
    };
    t.insert(field.to_string(), v);
    Ok(())
}

/// The candidate rig at `values` (the spec's parameters set on `base`).
pub fn candidate(base: &toml::Value, spec: &Spec, values: &[f64]) -> Result<Rig, String> {
    let mut doc = base.clone();
    for (p, x) in spec.parameters.iter().zip(values) {
        set_key(&mut doc, &p.key, *x)?;
    }
    let rig: Rig = doc
        .try_into()
        .map_err(|e: toml::de::Error| format!("the candidate rig: {}", e.message().trim()))?;
    rig.validate()
        .map_err(|(k, v, rule)| format!("the candidate rig: `{k}` = {v}: {rule}"))?;
    Ok(rig)
}

/// Checks that each free parameter sets a value of its own: the candidate
/// `rig` (at `values`), written back as a rig file, holds each parameter's
/// value under the parameter's key. A key that another key aliases (two
/// spellings of one field) or that the rig does not read from its file is
/// refused before any run.
fn check_keys(spec: &Spec, rig: &Rig, values: &[f64]) -> Result<(), String> {
    let doc = toml::Value::try_from(rig).map_err(|e| format!("the candidate rig: {e}"))?;
    for (p, x) in spec.parameters.iter().zip(values) {
        let (table, field) = p.key.split_once('.').unwrap_or((&p.key, ""));
        let held = doc.get(table).and_then(|t| t.get(field));
        let same = match held {
            Some(toml::Value::Float(v)) => v.to_bits() == x.to_bits(),
            Some(toml::Value::Integer(v)) => *v == x.round() as i64,
            _ => false,
        };
        if !same {
            return Err(format!(
                "parameter `{}` = {x}: the candidate rig does not hold this value under `{}` (it holds {}): the key aliases another parameter's value or is not a value of the rig file; give each physical value once, under its own key",
                p.key,
                p.key,
                held.map(|v| v.to_string()).unwrap_or_else(|| "nothing".into())
            ));
        }
    }
    Ok(())
}

/// The observations' metrics on `rig` (NaN where a run diverged); `None`
/// if a run was interrupted (nothing is kept of the candidate).
fn evaluate(
    rig: &Rig,
    spec: &Spec,
    scenarios: &[Parsed],
    ran: &dyn Fn(),
) -> Result<Option<Vec<f64>>, String> {
    let chain = crate::rig::urdf::chain_of(rig);
    let mut out = Vec::new();
    for (o, parsed) in spec.observations.iter().zip(scenarios) {
        let sc = parsed
            .clone()
            .finish(ResolvedRig::Chain {
                source: format!("calibration candidate of {}", rig.name),
                chain: chain.clone(),
            })
            .map_err(|e| e.to_string())?;
        let mut mem = Memory::default();
        let report = crate::run::run_into(&sc, &mut mem).map_err(|e| e.to_string())?;
        let value = match report.outcome {
            Outcome::Completed => {
                let m = metrics(&mem.samples, RigInfo::of(&sc.params), sc.transient);
                serde_json::to_value(&m)
                    .ok()
                    .and_then(|v| v[o.metric.as_str()].as_f64())
                    .unwrap_or(f64::NAN)
            }
            Outcome::Interrupted { .. } => return Ok(None),
            Outcome::Diverged { .. } => f64::NAN,
        };
        ran();
        out.push(value);
    }
    Ok(Some(out))
}

/// The spec's inputs, read (bounded, as every input file) and checked: the
/// rig file's text and its TOML, and each observation's scenario text and
/// its parse.
struct Inputs {
    rig_text: String,
    base: toml::Value,
    scenarios: Vec<(String, Parsed)>,
}

fn inputs(spec: &Spec) -> Result<Inputs, Error> {
    let read = |path: &Path, what: &str| {
        crate::fsio::read_bounded(path, what)
            .map_err(|e| Error::input(format!("{}: {e}", path.display())))
    };
    let rig_text = read(&spec.rig, "a rig")?;
    let base: toml::Value = toml::from_str(&rig_text)
        .map_err(|e| Error::input(format!("{}: {}", spec.rig.display(), e.message().trim())))?;
    let mut scenarios = Vec::new();
    for o in &spec.observations {
        let path = &o.scenario;
        let text = read(path, "a scenario")?;
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("scenario");
        let parsed = crate::scenario::parse(&text, &path.display().to_string(), stem)
            .map_err(Error::input)?;
        if !matches!(parsed.rig(), RigRequest::Multibody { .. }) {
            return Err(Error::input(format!(
                "{}: observation \"{}\" needs a `rapier` scenario (its rig is each candidate's)",
                path.display(),
                o.name
            )));
        }
        scenarios.push((text, parsed));
    }
    Ok(Inputs {
        rig_text,
        base,
        scenarios,
    })
}

/// The observations' metrics of the candidate at `values` (NaN where a run
/// diverged): what a calibration compares with the targets, for one point.
pub fn observe(spec: &Spec, values: &[f64]) -> Result<Vec<f64>, Error> {
    let inputs = inputs(spec)?;
    let rig = candidate(&inputs.base, spec, values).map_err(Error::input)?;
    let parsed: Vec<Parsed> = inputs.scenarios.into_iter().map(|(_, p)| p).collect();
    evaluate(&rig, spec, &parsed, &|| ())
        .map_err(Error::input)?
        .ok_or_else(|| Error {
            exit: Exit::Interrupted,
            msg: "interrupted".into(),
        })
}

/// `chi^2` of `metrics` (infinite if a run diverged).
fn chi2(spec: &Spec, metrics: &[f64]) -> f64 {
    metrics
        .iter()
        .zip(&spec.observations)
        .map(|(m, o)| o.residual(*m).powi(2))
        .map(|x| if x.is_nan() { f64::INFINITY } else { x })
        .sum()
}

/// Runs the calibration of `spec` into `opts.out` (resuming what a
/// previous call kept there), then writes its outputs.
pub fn calibrate(spec: &Spec, spec_text: &str, opts: &Options) -> Result<Calibration, Error> {
    let Inputs {
        rig_text,
        base,
        scenarios,
    } = inputs(spec)?;
    let points = spec.points();
    // Every candidate must be a valid rig before any run starts.
    let rigs: Vec<Rig> = points
        .iter()
        .map(|v| candidate(&base, spec, v))
        .collect::<Result<_, _>>()
        .map_err(|e| Error::input(format!("{}: {e}", spec.rig.display())))?;
    let texts: Vec<&str> = scenarios.iter().map(|(t, _)| t.as_str()).collect();
    let identity = store::Identity::of(spec_text, &rig_text, &texts);
    check_keys(spec, &rigs[0], &points[0])
        .map_err(|e| Error::input(format!("{}: {e}", spec.rig.display())))?;
    let rig_name = format!("{}{}", spec.name, spec::RIG_SUFFIX);
    let folder = store::Folder::open(&opts.out, &identity, &rig_name, points.len())?;
    let kept = folder.kept(&points)?;
    let parsed: Vec<Parsed> = scenarios.into_iter().map(|(_, p)| p).collect();
    // Progress in runs (one per observation and candidate) of the
    // candidates still to evaluate, so that rate and ETA are this call's.
    let resumed = kept.iter().flatten().count();
    let label = match resumed {
        0 => spec.name.clone(),
        n => format!("{} ({n} candidates kept)", spec.name),
    };
    let runs = (points.len() - resumed) * spec.observations.len();
    let bar = crate::progress::Progress::new(opts.progress, &label, runs as f64, "runs");
    let done = std::sync::atomic::AtomicUsize::new(0);
    let ran = || {
        let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        bar.set(n as f64);
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.min(crate::sweep::limits::max_threads()))
        .build()
        .map_err(|e| Error::io(format!("cannot start the thread pool: {e}")))?;
    let metrics: Vec<Option<Vec<f64>>> = pool.install(|| {
        (0..points.len())
            .into_par_iter()
            .map(|i| -> Result<Option<Vec<f64>>, Error> {
                if let Some(m) = &kept[i] {
                    return Ok(Some(m.clone()));
                }
                if crate::interrupt::requested() {
                    return Ok(None);
                }
                let Some(m) = evaluate(&rigs[i], spec, &parsed, &ran).map_err(Error::input)? else {
                    return Ok(None);
                };
                folder.keep(i, &points[i], &m, chi2(spec, &m))?;
                Ok(Some(m))
            })
            .collect::<Result<_, Error>>()
    })?;
    bar.finish();
    let missing = metrics.iter().filter(|m| m.is_none()).count();
    if missing > 0 {
        return Err(Error {
            exit: Exit::Interrupted,
            msg: format!(
                "interrupted: {} of {} candidates kept in {}; run the same command again to resume",
                points.len() - missing,
                points.len(),
                opts.out.display()
            ),
        });
    }
    let evaluations: Vec<Evaluation> = points
        .into_iter()
        .zip(metrics.into_iter().flatten())
        .map(|(values, metrics)| Evaluation {
            chi2: chi2(spec, &metrics),
            values,
            metrics,
        })
        .collect();
    let mut cal = result(spec, evaluations, &rigs);
    cal.resumed = resumed;
    report::write(&opts.out, spec, &cal).map_err(Error::io)?;
    Ok(cal)
}

/// The best candidate, the intervals and the calibrated rig of `evaluations`.
pub fn result(spec: &Spec, evaluations: Vec<Evaluation>, rigs: &[Rig]) -> Calibration {
    let best = (0..evaluations.len())
        .min_by(|&a, &b| evaluations[a].chi2.total_cmp(&evaluations[b].chi2))
        .unwrap_or(0);
    let floor = evaluations[best].chi2 + 1.0;
    let intervals = spec
        .parameters
        .iter()
        .enumerate()
        .map(|(i, p)| {
            // The grid indices inside chi^2 <= min + 1, widened by one grid
            // step on either side: the true value may lie between the last
            // point inside and the first outside (the grid's resolution).
            let grid = p.values();
            let index = |v: f64| grid.iter().position(|g| *g == v).unwrap_or(0);
            let inside = evaluations.iter().filter(|e| e.chi2 <= floor);
            let (lo, hi) = inside.fold((usize::MAX, 0), |(lo, hi), e| {
                let k = index(e.values[i]);
                (lo.min(k), hi.max(k))
            });
            (
                grid[lo.saturating_sub(1)],
                grid[(hi + 1).min(grid.len() - 1)],
            )
        })
        .collect();
    let mut rig = rigs[best].clone();
    let trained: Vec<&str> = spec.observations.iter().map(|o| o.name.as_str()).collect();
    for p in &spec.parameters {
        rig.provenance.insert(
            p.key.clone(),
            Provenance {
                kind: Kind::Identified,
                source: format!(
                    "drillsim calibrate ({}), grid {}..{} in {} steps, from: {}",
                    spec.name,
                    p.min,
                    p.max,
                    p.count,
                    trained.join("; ")
                ),
            },
        );
    }
    rig.name = format!("{}{}", spec.name, spec::RIG_SUFFIX);
    Calibration {
        name: spec.name.clone(),
        evaluations,
        best,
        intervals,
        rig,
        resumed: 0,
    }
}

/// Reads the spec at `path` (for `drillsim calibrate`); its text is the
/// output folder's identity.
pub fn load(path: &Path) -> Result<(Spec, String), Error> {
    let text = crate::fsio::read_bounded(path, "a calibration spec")
        .map_err(|e| Error::input(format!("{}: {e}", path.display())))?;
    let spec = Spec::from_text(&text, path).map_err(Error::input)?;
    Ok((spec, text))
}
