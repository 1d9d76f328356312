//! A finished sweep folder as `drillsim judge` reads it: the scenario of its
//! `manifest.json` (the base pair, imbalance and speed, the ensemble axes),
//! every row of `runs.csv`, and `shares.csv`'s ensemble sizes as a check.
//! Every file goes through the bounded reader of files read back
//! ([`crate::fsio::read_back`]).

use super::Error;
use crate::exit::Exit;
use std::collections::BTreeMap;
use std::path::Path;

use crate::sink::csv::csv_fields;

/// The sweep key of the friction pair.
pub const PAIR_KEY: &str = "contact.pair";
/// The sweep key of the unbalanced mass \[kg\].
pub const IMBALANCE_KEY: &str = "rig.m_b";
/// The keys that replace a scenario's named pair at each grid point.
const FRICTION_KEYS: [&str; 3] = ["contact.mu", "contact.mu_s", "contact.mu_k"];

/// One row of `runs.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Line in `runs.csv` (1-based).
    pub line: usize,
    /// `up`, `down` or empty.
    pub branch: String,
    /// The axis values as written, in axis order.
    pub values: Vec<String>,
    /// Whether the run completed (a diverged or failed run shows nothing).
    pub completed: bool,
    /// The phase label.
    pub label: String,
    /// The numeric metrics of a completed run, by column.
    pub metrics: BTreeMap<String, f64>,
}

/// What a sweep folder holds, as judged.
#[derive(Debug, Clone)]
pub struct SweepData {
    /// The scenario's name.
    pub name: String,
    /// The axis keys, in `runs.csv`'s order.
    pub axes: Vec<String>,
    /// The ensemble axes.
    pub ensemble: Vec<String>,
    /// The pair of every run when no axis sets it.
    pub base_pair: Option<String>,
    /// The unbalanced mass \[kg\] of every run when no axis sets it.
    pub base_m_b: Option<f64>,
    /// The drive speed \[rpm\] when no axis sets it.
    pub base_speed: Option<f64>,
    /// Every run, in grid order.
    pub runs: Vec<Run>,
}

/// Reads a file of the sweep folder back (never through a link, bounded):
/// `None` if it is absent.
fn read_opt(path: &Path) -> Result<Option<String>, Error> {
    let bytes = crate::fsio::read_back(path, crate::fsio::READ_BACK_MAX).map_err(|e| Error {
        exit: if e.kind() == std::io::ErrorKind::InvalidInput {
            Exit::BadInput
        } else {
            Exit::Io
        },
        msg: e.to_string(),
    })?;
    bytes
        .map(|b| {
            String::from_utf8(b)
                .map_err(|e| Error::input(format!("{}: not UTF-8 text ({e})", path.display())))
        })
        .transpose()
}

/// Reads a file the sweep folder must have.
fn read(path: &Path, what: &str) -> Result<String, Error> {
    read_opt(path)?.ok_or_else(|| {
        Error::input(format!(
            "{}: no such file ({what}; `drillsim sweep` writes it once every point is done)",
            path.display()
        ))
    })
}

fn table_value<'a>(doc: &'a toml::Table, key: &str) -> Option<&'a toml::Value> {
    let (t, k) = key.split_once('.')?;
    doc.get(t)?.as_table()?.get(k)
}

/// Reads the sweep folder `dir`.
pub fn read_sweep(dir: &Path) -> Result<SweepData, Error> {
    let mpath = dir.join("manifest.json");
    let text = read(&mpath, "a sweep folder's manifest")?;
    let m: crate::sweep::Manifest = crate::fsio::json::from_slice(text.as_bytes())
        .map_err(|e| Error::input(format!("{}: unreadable manifest: {e}", mpath.display())))?;
    let doc: toml::Table = toml::from_str(&m.text).map_err(|e| {
        Error::input(format!(
            "{}: the scenario it holds is no TOML: {}",
            mpath.display(),
            e.message()
        ))
    })?;
    let name = doc
        .get("name")
        .and_then(|v| v.as_str())
        .map(str::to_string)
        .unwrap_or_else(|| {
            Path::new(&m.source)
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default()
        });
    // The name becomes the default output folder: the scenario's naming rule.
    crate::scenario::name::check(&name).map_err(|rule| {
        Error::input(format!(
            "{}: the scenario's `name` = \"{}\": {rule}",
            mpath.display(),
            crate::scenario::name::for_display(&name)
        ))
    })?;
    let ensemble: Vec<String> = table_value(&doc, "sweep.ensemble")
        .and_then(|v| v.as_array())
        .map(|a| {
            a.iter()
                .filter_map(|v| v.as_str().map(str::to_string))
                .collect()
        })
        .unwrap_or_default();
    let rpath = dir.join("runs.csv");
    let runs_text = read(&rpath, "a finished sweep's runs")?;
    let (axes, runs) = parse_runs(&runs_text, &rpath)?;
    let mut data = SweepData {
        name,
        base_pair: table_value(&doc, PAIR_KEY)
            .and_then(|v| v.as_str())
            .map(str::to_string),
        base_m_b: table_value(&doc, IMBALANCE_KEY).and_then(|v| v.as_float()),
        base_speed: table_value(&doc, crate::scenario::SPEED_KEY).and_then(|v| v.as_float()),
        axes,
        ensemble,
        runs,
    };
    // A friction-coefficient axis replaces the named pair at every point.
    if data
        .axes
        .iter()
        .any(|a| FRICTION_KEYS.contains(&a.as_str()))
    {
        data.base_pair = None;
    }
    if data.runs.len() != m.points {
        return Err(Error::input(format!(
            "{}: {} runs, but the manifest's grid has {} points (a runs.csv of another sweep?)",
            rpath.display(),
            data.runs.len(),
            m.points
        )));
    }
    let spath = dir.join("shares.csv");
    if let Some(text) = read_opt(&spath)? {
        check_shares(&data, &text, &spath)?;
    }
    Ok(data)
}

/// The columns a judged `runs.csv` must have.
const NEEDED: [&str; 5] = ["index", "chain", "branch", "status", "label"];

fn parse_runs(text: &str, path: &Path) -> Result<(Vec<String>, Vec<Run>), Error> {
    let file = path.display();
    let mut lines = text.lines();
    let header = csv_fields(lines.next().unwrap_or(""));
    for n in NEEDED.iter().chain(["contact_fraction"].iter()) {
        if !header.iter().any(|h| h == n) {
            return Err(Error::input(format!(
                "{file}: no column `{n}` (columns: {}): not a sweep's runs.csv",
                header.join(", ")
            )));
        }
    }
    let col = |n: &str| header.iter().position(|h| h == n).unwrap_or(0);
    let (ib, is, il) = (col("branch"), col("status"), col("label"));
    if !(ib < is && is < il) {
        return Err(Error::input(format!(
            "{file}: the columns `branch`, `status` and `label` out of order (columns: {}): a sweep's runs.csv has `index, chain, branch`, the axes, `status, started_from, label`, the metrics",
            header.join(", ")
        )));
    }
    let axes: Vec<String> = header[ib + 1..is].to_vec();
    let metric_cols: Vec<(usize, &String)> = header
        .iter()
        .enumerate()
        .filter(|(i, _)| *i > il)
        .filter(|(_, h)| super::observations::METRICS.contains(&h.as_str()))
        .collect();
    let mut runs = Vec::new();
    for (k, line) in lines.enumerate() {
        let n = k + 2;
        if line.is_empty() {
            continue;
        }
        let f = csv_fields(line);
        if f.len() != header.len() {
            return Err(Error::input(format!(
                "{file} (line {n}): {} fields, the header has {}",
                f.len(),
                header.len()
            )));
        }
        let completed = f[is] == "completed";
        let mut metrics = BTreeMap::new();
        if completed {
            for &(i, h) in &metric_cols {
                let v: f64 = f[i].parse().map_err(|_| {
                    Error::input(format!(
                        "{file} (line {n}): column `{h}` = \"{}\": not a number",
                        crate::scenario::name::for_display(&f[i])
                    ))
                })?;
                metrics.insert(h.clone(), v);
            }
        }
        runs.push(Run {
            line: n,
            branch: f[ib].clone(),
            values: f[ib + 1..is].to_vec(),
            completed,
            label: f[il].clone(),
            metrics,
        });
    }
    Ok((axes, runs))
}

/// `shares.csv`'s ensemble sizes must be `runs.csv`'s: the runs grouped by
/// the non-ensemble axes and the branch.
fn check_shares(data: &SweepData, text: &str, path: &Path) -> Result<(), Error> {
    let kept: Vec<usize> = (0..data.axes.len())
        .filter(|&i| !data.ensemble.contains(&data.axes[i]))
        .collect();
    let mut runs: BTreeMap<Vec<String>, usize> = BTreeMap::new();
    for r in &data.runs {
        let mut key: Vec<String> = kept.iter().map(|&i| r.values[i].clone()).collect();
        key.push(r.branch.clone());
        *runs.entry(key).or_insert(0) += 1;
    }
    let mut shares: BTreeMap<Vec<String>, usize> = BTreeMap::new();
    let mut lines = text.lines();
    let header = csv_fields(lines.next().unwrap_or(""));
    let Some(ic) = header.iter().position(|h| h == "count") else {
        return Err(Error::input(format!(
            "{}: no column `count`: not a sweep's shares.csv",
            path.display()
        )));
    };
    for line in lines.filter(|l| !l.is_empty()) {
        let f = csv_fields(line);
        let key: Vec<String> = f.iter().take(kept.len() + 1).cloned().collect();
        let count: usize = f.get(ic).and_then(|c| c.parse().ok()).unwrap_or(0);
        *shares.entry(key).or_insert(0) += count;
    }
    if shares != runs {
        return Err(Error::input(format!(
            "{}: its ensembles are not those of runs.csv (grouped by the non-ensemble axes {:?} and the branch): a folder mixing two sweeps?",
            path.display(),
            kept.iter().map(|&i| &data.axes[i]).collect::<Vec<_>>()
        )));
    }
    Ok(())
}
