//! The files of `drillsim continue` in its output folder, each written
//! whole or not at all:
//!
//! - `branches.csv`: one row per point of every branch (the parameter, the
//!   kind, the period, the lab-frame statistics, stability, the phase label,
//!   the multipliers and the event signature): plot a branch in one line,
//!   e.g. `rho_max` against `param` coloured by `stable`;
//! - `points.csv`: the special points, labelled as COCO and AUTO label them
//!   (`EP` the ends, `FP` folds, `PD` period doublings, `NS` tori, `HB`
//!   Hopf points, `BP` branch points, `GR` grazings, `SC` signature
//!   changes), each with what happens there;
//! - `continuation.json`: what was asked (the scenario, its hash, the key,
//!   the range, the settings) and how each branch ended;
//! - with `--param2 KEY2 --to2 VALUE`, `curves.csv` (each grazing of an
//!   equilibrium branch continued in the two parameters: `curve, from,
//!   guard, param, param2`) and `two-parameter.png`;
//! - `bifurcation.png`: the diagram ([`crate::plot::bifurcation`]), with a
//!   sweep's runs as grey dots behind when `--sweep DIR` names one.

use super::problem::{Request, Study};
use crate::plot::bifurcation::{draw, pieces, BifurcationPlan};
use crate::sink::atomic::write_atomic;
use crate::sink::csv::{csv_field, csv_fields};
use crate::sink::guard::{self, FolderLock, LockError, TargetError};
use std::fmt::Write as _;
use std::path::Path;

/// The files `drillsim continue` writes in its output folder (the first
/// four always; the last two with `--param2`).
pub const FILES: [&str; 6] = [
    "branches.csv",
    "points.csv",
    "continuation.json",
    "bifurcation.png",
    "curves.csv",
    "two-parameter.png",
];

/// The header of `branches.csv`.
pub const BRANCH_HEADER: &str = "branch,point,param,kind,period,rho_max,rho_mean,rho_min,whirl_ratio,contact_fraction,stick_fraction,stable,label,max_multiplier,signature,multipliers";

/// The header of `points.csv`.
pub const POINT_HEADER: &str = "branch,label,kind,param,period,rho_max,stable,detail";

/// Checks every file the continuation will write in `dir` (before any
/// work), creates the folder and locks it.
pub fn take_folder(dir: &Path) -> Result<FolderLock, TakeError> {
    guard::check_folder(dir, &FILES).map_err(TakeError::Target)?;
    guard::create_folder(dir).map_err(TakeError::Io)?;
    FolderLock::acquire(dir).map_err(TakeError::Locked)
}

/// Why the output folder cannot be used.
#[derive(Debug)]
pub enum TakeError {
    /// A file there is not one drillsim may write (a link, a FIFO, ...).
    Target(TargetError),
    /// The folder cannot be created.
    Io(std::io::Error),
    /// Another process writes there.
    Locked(LockError),
}

impl std::fmt::Display for TakeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TakeError::Target(e) => write!(f, "{e}"),
            TakeError::Io(e) => write!(f, "{e}"),
            TakeError::Locked(e) => write!(f, "{e}"),
        }
    }
}

/// `branches.csv`'s text.
pub fn branches_csv(study: &Study) -> String {
    let mut s = String::from(BRANCH_HEADER);
    s.push('\n');
    for r in &study.rows {
        let st = &r.stats;
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.branch,
            r.point,
            r.param,
            r.kind,
            r.period,
            st.rho_max,
            st.rho_mean,
            st.rho_min,
            st.whirl_ratio,
            st.contact_fraction,
            st.stick_fraction,
            r.stable,
            r.label,
            r.max_multiplier,
            csv_field(&r.signature),
            csv_field(&r.multipliers),
        );
    }
    s
}

/// `points.csv`'s text.
pub fn points_csv(study: &Study) -> String {
    let mut s = String::from(POINT_HEADER);
    s.push('\n');
    for p in &study.special {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{}",
            p.branch,
            csv_field(&p.label),
            p.kind,
            p.param,
            p.period,
            p.rho_max,
            p.stable,
            csv_field(&p.detail),
        );
    }
    s
}

/// `continuation.json`'s value.
pub fn manifest(req: &Request, study: &Study) -> serde_json::Value {
    let s = &req.settings;
    serde_json::json!({
        "scenario": req.scenario.source,
        "scenario_hash": req.scenario.hash(),
        "model": req.scenario.model.name(),
        "key": study.key,
        "from": study.rows.first().map(|r| r.param),
        "to": req.to,
        "settings": {
            "ds": s.ds,
            "ds_min": s.ds_min,
            "ds_max": s.ds_max,
            "max_points": s.max_points,
            "newton_tol": s.newton.tol,
            "newton_max_iter": s.newton.max_iter,
        },
        "branches": study.ends.iter().enumerate().map(|(i, end)| serde_json::json!({
            "branch": i,
            "points": study.rows.iter().filter(|r| r.branch == i).count(),
            "end": end,
        })).collect::<Vec<_>>(),
        "special": study.special,
    })
}

/// The dots of a sweep folder's `runs.csv` behind the branches: each
/// completed run's `(key, rho_max [mm])`. The sweep must have the key as a
/// column (a sweep over it).
pub fn sweep_dots(dir: &Path, key: &str) -> Result<Vec<(f64, f64)>, String> {
    let path = dir.join("runs.csv");
    let text = crate::fsio::read_bounded(&path, "a sweep's runs.csv")
        .map_err(|e| format!("--sweep {}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header = csv_fields(lines.next().unwrap_or(""));
    let col = |name: &str| {
        header.iter().position(|h| h == name).ok_or_else(|| {
            format!(
                "--sweep {}: no column `{name}` (columns: {}); give a sweep over {key}",
                path.display(),
                header.join(", ")
            )
        })
    };
    let (ik, ir, is) = (col(key)?, col("rho_max")?, col("status")?);
    let mut dots = Vec::new();
    for line in lines.filter(|l| !l.is_empty()) {
        let f = csv_fields(line);
        let get = |i: usize| f.get(i).map(String::as_str).unwrap_or("");
        if get(is) != "completed" {
            continue;
        }
        if let (Ok(x), Ok(r)) = (get(ik).parse::<f64>(), get(ir).parse::<f64>()) {
            dots.push((x, 1e3 * r));
        }
    }
    Ok(dots)
}

/// The figure's plan: `rho_max` in mm against the parameter.
pub fn plan(req: &Request, study: &Study) -> BifurcationPlan {
    let branches: std::collections::BTreeSet<usize> = study.rows.iter().map(|r| r.branch).collect();
    let mut all = Vec::new();
    for b in branches {
        let pts: Vec<(f64, f64, bool, String)> = study
            .rows
            .iter()
            .filter(|r| r.branch == b)
            .map(|r| {
                (
                    r.param,
                    1e3 * r.stats.rho_max,
                    r.stable,
                    r.label.to_string(),
                )
            })
            .collect();
        all.extend(pieces(&pts));
    }
    BifurcationPlan {
        title: format!(
            "{}: steady states in {} ({})",
            req.scenario.name,
            study.key,
            req.scenario.model.name()
        ),
        x_label: study.key.clone(),
        pieces: all,
        special: study
            .special
            .iter()
            .filter(|p| p.rho_max.is_finite())
            .map(|p| (p.param, 1e3 * p.rho_max, p.label.clone()))
            .collect(),
        dots: Vec::new(),
        clearance: 1e3 * req.scenario.params.clearance(),
    }
}

/// Writes the four files into `dir` (which [`take_folder`] prepared), the
/// sweep's `dots` (from [`sweep_dots`]) behind the branches.
pub fn write(
    dir: &Path,
    req: &Request,
    study: &Study,
    dots: Vec<(f64, f64)>,
) -> std::io::Result<()> {
    write_atomic(&dir.join("branches.csv"), branches_csv(study).as_bytes())?;
    write_atomic(&dir.join("points.csv"), points_csv(study).as_bytes())?;
    let json = serde_json::to_vec_pretty(&manifest(req, study)).map_err(std::io::Error::other)?;
    write_atomic(&dir.join("continuation.json"), &json)?;
    draw(
        dir,
        &BifurcationPlan {
            dots,
            ..plan(req, study)
        },
    )
}

/// `curves.csv`'s text.
pub fn curves_csv(curves: &[super::curves::TangencyCurve]) -> String {
    let mut s = String::from("curve,from,guard,param,param2\n");
    for (i, c) in curves.iter().enumerate() {
        for (a, b) in &c.points {
            let _ = writeln!(
                s,
                "{i},{},{},{a},{b}",
                csv_field(&c.from),
                csv_field(&c.guard)
            );
        }
    }
    s
}

/// Writes `curves.csv` and `two-parameter.png` into `dir`.
pub fn write_curves(
    dir: &Path,
    req: &Request,
    key2: &str,
    curves: &[super::curves::TangencyCurve],
) -> std::io::Result<()> {
    write_atomic(&dir.join("curves.csv"), curves_csv(curves).as_bytes())?;
    let drawn: Vec<(String, Vec<(f64, f64)>)> = curves
        .iter()
        .filter(|c| c.points.len() >= 2)
        .map(|c| (format!("{} ({})", c.from, c.guard), c.points.clone()))
        .collect();
    if drawn.is_empty() {
        return Ok(());
    }
    crate::plot::bifurcation::draw_curves(
        dir,
        &format!("{}: grazings in {} and {key2}", req.scenario.name, req.key),
        (req.key.as_str(), key2),
        &drawn,
    )
}
