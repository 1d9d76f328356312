//! Parametric sweeps (`drillsim sweep`, `drillsim merge`): a grid of runs of
//! one scenario, in parallel, resumable, shardable, with the analyses of
//! [`crate::analysis`] and the figures of [`crate::plot`].
//!
//! The sweep folder holds:
//!
//! - `manifest.json`: the scenario text and hash the folder belongs to (a
//!   folder of another scenario is refused, never mixed; "another" is judged
//!   on the parsed scenario, [`crate::scenario::parsed_hash`], so a comment
//!   or whitespace edited in the file does not disown the folder);
//! - `points/NNNNNN.json`: one result per grid point, written atomically
//!   (temporary file + rename) as soon as the point is done. A killed sweep
//!   leaves whole files only; run again, it skips the points already there
//!   and redoes the rest. This is also how shards are merged;
//! - once every point is there: `runs.csv`, `poincare.csv`, `sweep.json` and
//!   the PNG figures (see [`outputs`]).
//!
//! Runs go through [`crate::run::run_into`], so any engine the scenario names
//! runs. In a quasi-static chain each point starts from the previous point's
//! final state, read back from its point file: the polar coordinates and
//! rates on a ROM, the whole multibody state ([`crate::multibody::RigState`],
//! `final_rig`) on the rig. Results do not depend on the number of threads: each point (or
//! quasi-static chain) is computed alone, and the outputs are written in grid
//! order from the point files.

pub mod budget;
pub mod error;
pub mod figures;
pub mod grid;
pub mod limits;
pub mod outputs;
pub mod phase_map;
pub mod shares;

use crate::analysis::{self, poincare::Dot, Metrics, RigInfo};
use crate::record::{Memory, Outcome, Sample};
use crate::rom::PolarState;
use crate::scenario::{AxisValue, Scenario};
use crate::sink::write_atomic;
pub use error::SweepError;
use grid::{Branch, Grid, Point, Shard};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// How a grid point's run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Reached its end time.
    Completed,
    /// Ran away (penetration deeper than the clearance, non-finite state) or the integrator gave up.
    Diverged,
    /// The run failed (an I/O error or a panic in the engine).
    Failed,
}

impl Status {
    /// `completed`, `diverged`, `failed`.
    pub fn name(self) -> &'static str {
        match self {
            Status::Completed => "completed",
            Status::Diverged => "diverged",
            Status::Failed => "failed",
        }
    }
}

/// The result of one grid point (`points/NNNNNN.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointResult {
    /// Grid index.
    pub index: usize,
    /// Axis values.
    pub values: Vec<AxisValue>,
    /// Quasi-static branch.
    pub branch: Branch,
    /// Chain.
    pub chain: usize,
    /// Hash of the point's scenario text (a stale file is redone).
    pub scenario_hash: String,
    /// How the run ended.
    pub status: Status,
    /// Divergence time \[s\] (diverged runs).
    pub diverged_at: Option<f64>,
    /// The error or divergence reason.
    pub error: String,
    /// `initial` (the scenario's initial state) or `previous` (a quasi-static
    /// run started from the previous speed's final state).
    pub started_from: String,
    /// Metrics (completed runs).
    pub metrics: Option<Metrics>,
    /// Once-per-revolution dots (completed runs).
    pub dots: Vec<Dot>,
    /// Final state `[rho, theta, phi, alpha, psi, rho_dot, theta_dot,
    /// phi_dot, alpha_dot, psi_dot]` (completed runs; a quasi-static chain
    /// goes on from it).
    pub final_state: Option<[f64; 10]>,
    /// The multibody's final state (completed rig runs; a quasi-static chain
    /// on the rig goes on from it, joints, rates and all).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub final_rig: Option<crate::multibody::RigState>,
    /// Accepted integrator steps.
    pub steps: u64,
    /// Wall time of the run \[s\] (not in `runs.csv`: it differs between machines).
    pub wall_time: f64,
}

impl PointResult {
    /// The final state as a polar state.
    pub fn final_polar(&self) -> Option<PolarState> {
        self.final_state.map(|a| PolarState {
            rho: a[0],
            theta: a[1],
            phi: a[2],
            alpha: a[3],
            psi: a[4],
            rho_dot: a[5],
            theta_dot: a[6],
            phi_dot: a[7],
            alpha_dot: a[8],
            psi_dot: a[9],
        })
    }
}

fn state_of(s: &Sample) -> [f64; 10] {
    [
        s.rho,
        s.theta,
        s.phi,
        s.alpha,
        s.psi,
        s.rho_dot,
        s.theta_dot,
        s.phi_dot,
        s.alpha_dot,
        s.psi_dot,
    ]
}

/// The point's scenario continued from the final state of `prev` (a
/// quasi-static chain): the whole multibody state on the rig, the polar
/// state on a ROM. `None` if `prev` did not complete.
fn continued(p: &Point, prev: &PointResult) -> Option<Scenario> {
    match &prev.final_rig {
        Some(state) if p.scenario.rig.is_some() => p.scenario.starting_from_rig(state.clone()),
        _ if p.scenario.rig.is_some() => None,
        _ => prev.final_polar().map(|s| p.scenario.starting_from(s)),
    }
}

/// Runs one grid point, from the final state of `prev` if given
/// (quasi-static), and analyses it. A run stopped on request
/// ([`crate::interrupt`]) is recorded as failed; a sweep does not keep it
/// ([`try_run_point`]).
pub fn run_point(p: &Point, prev: Option<&PointResult>) -> PointResult {
    try_run_point(p, prev).unwrap_or_else(|r| {
        let mut r = *r;
        r.status = Status::Failed;
        r.error = "interrupted".into();
        r
    })
}

/// [`run_point`], or `Err` with the partial result if the run was stopped
/// on request ([`crate::interrupt`]): not a finished point.
pub fn try_run_point(
    p: &Point,
    prev: Option<&PointResult>,
) -> Result<PointResult, Box<PointResult>> {
    let from = prev.and_then(|q| continued(p, q));
    let start = from.is_some();
    let sc = from.unwrap_or_else(|| p.scenario.clone());
    let mut r = PointResult {
        index: p.index,
        values: p.values.clone(),
        branch: p.branch,
        chain: p.chain,
        scenario_hash: p.scenario.hash(),
        status: Status::Failed,
        diverged_at: None,
        error: String::new(),
        started_from: if start { "previous" } else { "initial" }.into(),
        metrics: None,
        dots: Vec::new(),
        final_state: None,
        final_rig: None,
        steps: 0,
        wall_time: 0.0,
    };
    let res = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let mut mem = Memory::default();
        crate::run::run_into(&sc, &mut mem).map(|rep| (rep, mem))
    }));
    match res {
        Err(panic) => {
            r.error = format!(
                "the engine panicked: {}",
                panic
                    .downcast_ref::<String>()
                    .map(String::as_str)
                    .or_else(|| panic.downcast_ref::<&str>().copied())
                    .unwrap_or("?")
            );
        }
        Ok(Err(e)) => r.error = format!("run failed: {e}"),
        Ok(Ok((rep, mem))) => {
            r.steps = rep.stats.steps;
            r.wall_time = rep.wall_time;
            r.final_rig = rep.final_rig;
            match rep.outcome {
                Outcome::Interrupted { interrupted_at } => {
                    r.error = format!("interrupted at t = {interrupted_at} s");
                    return Err(Box::new(r));
                }
                Outcome::Diverged { t, reason } => {
                    r.status = Status::Diverged;
                    r.diverged_at = Some(t);
                    r.error = reason;
                }
                Outcome::Completed => {
                    r.status = Status::Completed;
                    let rig = RigInfo::of(&sc.params);
                    r.metrics = Some(analysis::metrics(&mem.samples, rig, sc.transient));
                    r.dots =
                        analysis::poincare::poincare(analysis::after(&mem.samples, sc.transient));
                    r.final_state = mem.samples.last().map(state_of);
                }
            }
        }
    }
    Ok(r)
}

/// Runs every point of `grid` in memory, the chains in parallel; in a
/// chained grid (quasi-static, run-up) each point starts from the previous
/// one's final state, as in a sweep. Results in grid order. For checks that
/// want a grid's results without a sweep folder.
pub fn run_in_memory(grid: &Grid) -> Vec<PointResult> {
    let chained = grid.spec.mode.is_chained();
    // The points of a chain are consecutive and in run order.
    let chains: Vec<&[grid::Point]> = grid.points.chunk_by(|a, b| a.chain == b.chain).collect();
    chains
        .par_iter()
        .flat_map_iter(|chain| {
            let mut out: Vec<PointResult> = Vec::with_capacity(chain.len());
            for p in chain.iter() {
                let from = if chained { out.last() } else { None };
                let r = run_point(p, from);
                out.push(r);
            }
            out
        })
        .collect()
}

/// Options of a sweep.
#[derive(Debug, Clone)]
pub struct Options {
    /// The sweep folder.
    pub out: PathBuf,
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// Which slice of the grid to run.
    pub shard: Shard,
    /// How to show progress on stderr (a bar, plain lines, nothing).
    pub progress: crate::progress::Mode,
}

/// What a sweep (or merge) did.
#[derive(Debug, Clone, Serialize)]
pub struct SweepReport {
    /// Points in the grid.
    pub points: usize,
    /// Points this invocation ran.
    pub ran: usize,
    /// Points found done and skipped (resume).
    pub skipped: usize,
    /// Completed runs (of the points present).
    pub completed: usize,
    /// Runs that diverged (ran away).
    pub diverged: usize,
    /// Runs that failed.
    pub failed: usize,
    /// Wall time of this invocation \[s\].
    pub wall_time: f64,
    /// Whether all points are present and the outputs were written.
    pub complete: bool,
    /// Whether the sweep was stopped on request (SIGINT, SIGTERM): the
    /// points finished are kept, the outputs not written.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub interrupted: bool,
    /// What the user should know (an empty shard).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

impl SweepReport {
    /// The points the folder holds (finished: completed, diverged or failed).
    pub fn kept(&self) -> usize {
        self.completed + self.diverged + self.failed
    }

    /// The lines `drillsim sweep` and `drillsim merge` print for the folder `dir`.
    pub fn text(&self, dir: &Path) -> String {
        let r = self;
        let head = format!(
            "{} points: {} completed, {} diverged, {} failed ({} run now, {} already done, {:.1} s)\n",
            r.points, r.completed, r.diverged, r.failed, r.ran, r.skipped, r.wall_time
        );
        if r.complete {
            format!("{head}outputs in {}\n", dir.display())
        } else if r.interrupted {
            head
        } else {
            format!(
                "{head}{} of {} points in {}; the rest belong to other shards: join them with `drillsim merge`\n",
                r.completed + r.diverged + r.failed,
                r.points,
                dir.display()
            )
        }
    }
}

/// The folder's manifest.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Manifest {
    /// Scenario source file.
    pub source: String,
    /// Scenario text.
    pub text: String,
    /// FNV-1a hash of the text (provenance: the bytes the folder was
    /// first swept from).
    pub scenario_hash: String,
    /// FNV-1a hash of the parsed scenario ([`crate::scenario::parsed_hash`]):
    /// what "the same scenario" means for a resume or a merge. Absent in
    /// folders of older versions, where it is computed from `text`.
    #[serde(default)]
    pub parsed_hash: String,
    /// Grid points.
    pub points: usize,
    /// How many shards the sweep in this folder is one of (`--shard I/N`:
    /// N); absent when it is not sharded. Lets `merge` name the shards whose
    /// points are missing.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shards: Option<usize>,
}

impl Manifest {
    /// The parsed scenario's hash (from `text` in a manifest without one).
    pub fn parsed(&self) -> String {
        if self.parsed_hash.is_empty() {
            crate::scenario::parsed_hash(&self.text)
        } else {
            self.parsed_hash.clone()
        }
    }

    /// Whether two manifests are of the same parsed scenario (comments,
    /// whitespace and key order aside).
    pub fn same_scenario(&self, other: &Manifest) -> bool {
        self.parsed() == other.parsed()
    }
}

fn point_name(index: usize) -> String {
    format!("{index:06}.json")
}

fn point_path(dir: &Path, index: usize) -> PathBuf {
    dir.join("points").join(point_name(index))
}

/// Reads a point file; `None` if absent, unreadable, not a regular file,
/// or not this point's.
pub fn read_point(dir: &Path, p: &Point) -> Option<PointResult> {
    read_point_checked(dir, p).ok().flatten()
}

/// Reads a point file through the bounded reader of files read back
/// ([`crate::fsio::read_back`]: a regular file only, never a link or a FIFO,
/// size-capped): `Ok(None)` if absent or not this point's, `Err` (naming the
/// file) if it is there but not a regular file or too large.
pub fn read_point_checked(dir: &Path, p: &Point) -> std::io::Result<Option<PointResult>> {
    let path = point_path(dir, p.index);
    let bytes = crate::fsio::read_back(&path, crate::fsio::READ_BACK_MAX)?;
    Ok(bytes.and_then(|b| point_from_bytes(&b, p)))
}

/// A point file's bytes as the result of point `p`; `None` if they do not
/// parse or are not this point's (the reader of sweeps, resumes and merges).
/// Numbers are read exactly ([`crate::fsio::json`]): a resumed or merged
/// sweep carries every value of its point files to the bit.
pub fn point_from_bytes(bytes: &[u8], p: &Point) -> Option<PointResult> {
    let r: PointResult = crate::fsio::json::from_slice(bytes).ok()?;
    (r.index == p.index && r.scenario_hash == p.scenario.hash() && r.values == p.values)
        .then_some(r)
}

/// Reads a sweep folder's `manifest.json` (bounded, a regular file only):
/// `Ok(None)` if absent.
fn read_manifest(path: &Path) -> Result<Option<Manifest>, SweepError> {
    let bytes = crate::fsio::read_back(path, crate::fsio::READ_BACK_MAX)
        .map_err(|e| SweepError::Refused(e.to_string()))?;
    bytes
        .map(|b| {
            serde_json::from_slice(&b).map_err(|e| {
                SweepError::Refused(format!("{}: unreadable manifest: {e}", path.display()))
            })
        })
        .transpose()
}

fn write_point(dir: &Path, r: &PointResult) -> std::io::Result<()> {
    let json = serde_json::to_vec(r).map_err(std::io::Error::other)?;
    write_atomic(&point_path(dir, r.index), &json)
}

/// Checks every file a sweep of `grid` writes in `dir` (the outputs, the
/// folder `points/` and each point file, with their temporaries) before any
/// work, and locks the folder (see [`crate::sink::guard`]).
fn take_folder(dir: &Path, grid: &Grid) -> Result<crate::sink::guard::FolderLock, SweepError> {
    use crate::sink::guard;
    guard::check_folder(dir, &guard::SWEEP_FILES).map_err(SweepError::Target)?;
    let names: Vec<String> = grid.points.iter().map(|p| point_name(p.index)).collect();
    guard::check_files_below(dir, Path::new("points"), &names).map_err(SweepError::Target)?;
    guard::FolderLock::acquire(dir).map_err(SweepError::Locked)
}

fn prepare(
    dir: &Path,
    base: &Scenario,
    grid: &Grid,
    shards: Option<usize>,
) -> Result<(), SweepError> {
    crate::sink::guard::create_subfolder(dir, Path::new("points"))?;
    let m = Manifest {
        source: base.source.clone(),
        text: base.text.clone(),
        scenario_hash: base.hash(),
        parsed_hash: base.parsed_hash(),
        points: grid.points.len(),
        shards,
    };
    let path = dir.join("manifest.json");
    if let Some(old) = read_manifest(&path)? {
        if !old.same_scenario(&m) {
            return Err(SweepError::Refused(format!(
                "{} holds a sweep of another scenario ({}, hash {}); use another --out or remove it",
                dir.display(),
                old.source,
                old.scenario_hash
            )));
        }
        return Ok(());
    }
    let json = serde_json::to_vec_pretty(&m).map_err(std::io::Error::other)?;
    write_atomic(&path, &json)?;
    Ok(())
}

/// Runs (the shard of) a sweep into `opts.out`, resuming what is there; writes
/// the outputs when the folder then holds every point. A grid above the
/// limits of [`budget`] is refused.
pub fn sweep(base: &Scenario, opts: &Options) -> Result<SweepReport, SweepError> {
    sweep_large(base, opts, false)
}

/// [`sweep`], above the limits of [`budget`] too if `allow_large`
/// (`--allow-large`).
pub fn sweep_large(
    base: &Scenario,
    opts: &Options,
    allow_large: bool,
) -> Result<SweepReport, SweepError> {
    let start = std::time::Instant::now();
    let grid = grid::expand(base).map_err(SweepError::Input)?;
    if !allow_large {
        if let Some(g) = budget::estimate_grid(&grid) {
            budget::check_grid(base, &grid, &g).map_err(SweepError::Input)?;
        }
    }
    let _lock = take_folder(&opts.out, &grid)?;
    let shards = (opts.shard.count > 1).then_some(opts.shard.count);
    prepare(&opts.out, base, &grid, shards)?;
    let chains: Vec<&[Point]> = grid
        .points
        .chunk_by(|a, b| a.chain == b.chain)
        .filter(|c| opts.shard.holds(c[0].chain))
        .collect();
    let mine: usize = chains.iter().map(|c| c.len()).sum();
    let bar = crate::progress::Progress::new(opts.progress, &base.name, mine as f64, "runs");
    let done = std::sync::atomic::AtomicUsize::new(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.min(limits::max_threads()))
        .build()
        .map_err(|e| {
            SweepError::Io(std::io::Error::other(format!(
                "cannot start the thread pool: {e}"
            )))
        })?;
    let quasi = grid.spec.mode.is_chained();
    let dir = &opts.out;
    let counts: Vec<std::io::Result<(usize, usize)>> = pool.install(|| {
        chains
            .par_iter()
            .map(|chain| {
                let (mut ran, mut skipped) = (0, 0);
                let mut prev: Option<PointResult> = None;
                for p in chain.iter() {
                    if crate::interrupt::requested() {
                        break;
                    }
                    let r = match read_point(dir, p) {
                        Some(r) => {
                            skipped += 1;
                            r
                        }
                        None => {
                            let from = if quasi { prev.as_ref() } else { None };
                            // A point stopped on request is not finished:
                            // no file, so that a resumed sweep runs it.
                            let Ok(r) = try_run_point(p, from) else {
                                break;
                            };
                            write_point(dir, &r)?;
                            ran += 1;
                            // Go on from the point as its file holds it (read
                            // exactly: the same bits), as a resumed chain
                            // does.
                            read_point(dir, p).unwrap_or(r)
                        }
                    };
                    let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                    bar.set(n as f64);
                    prev = Some(r);
                }
                Ok((ran, skipped))
            })
            .collect()
    });
    bar.finish();
    let (mut ran, mut skipped) = (0, 0);
    for c in counts {
        let (r, s) = c?;
        ran += r;
        skipped += s;
    }
    let stopped = crate::interrupt::requested().then(|| count(dir, &grid, true));
    let mut report = match stopped {
        Some(r) if r.kept() < r.points => r,
        _ => finish(dir, base, &grid)?,
    };
    report.warnings.extend(limits::empty_shard(
        opts.shard,
        grid.chains(),
        grid.points.len(),
    ));
    report.ran = ran;
    report.skipped = skipped;
    report.wall_time = start.elapsed().as_secs_f64();
    Ok(report)
}

/// Counts what the folder holds and, if every point is there, writes the outputs.
fn finish(dir: &Path, base: &Scenario, grid: &Grid) -> Result<SweepReport, SweepError> {
    let found: Vec<Option<PointResult>> = grid.points.iter().map(|p| read_point(dir, p)).collect();
    let have: Vec<PointResult> = found.into_iter().flatten().collect();
    let complete = have.len() == grid.points.len();
    if complete {
        outputs::write(dir, base, grid, &have)?;
    }
    Ok(report_of(grid, &have, complete, false))
}

/// Counts what the folder holds, writing nothing (`interrupted`: the
/// sweep was stopped on request).
fn count(dir: &Path, grid: &Grid, interrupted: bool) -> SweepReport {
    let have: Vec<PointResult> = grid
        .points
        .iter()
        .filter_map(|p| read_point(dir, p))
        .collect();
    report_of(grid, &have, false, interrupted)
}

fn report_of(grid: &Grid, have: &[PointResult], complete: bool, interrupted: bool) -> SweepReport {
    let count = |s: Status| have.iter().filter(|r| r.status == s).count();
    SweepReport {
        points: grid.points.len(),
        ran: 0,
        skipped: 0,
        completed: count(Status::Completed),
        diverged: count(Status::Diverged),
        failed: count(Status::Failed),
        wall_time: 0.0,
        complete,
        interrupted,
        warnings: Vec::new(),
    }
}

/// What a merge could not find: the grid points in none of the folders and,
/// where the folders say how many shards the sweep was split into, the
/// shards those points belong to (`I/N`).
#[derive(Debug, Clone, Default)]
pub struct Missing {
    /// Indices of the missing grid points.
    pub points: Vec<usize>,
    /// The shards (`I/N`) that hold them, if the shard count is known.
    pub shards: Vec<String>,
}

/// Joins the point files of shard folders into `out` (which may be one of
/// them) and writes the outputs. All folders must hold the same scenario.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<(SweepReport, Missing), SweepError> {
    let start = std::time::Instant::now();
    let mut manifest: Option<Manifest> = None;
    let mut counts = std::collections::BTreeSet::new();
    for d in dirs {
        let path = d.join("manifest.json");
        let m = read_manifest(&path)?.ok_or_else(|| {
            SweepError::Refused(format!(
                "{}: no such file (not a sweep folder?)",
                path.display()
            ))
        })?;
        counts.extend(m.shards);
        if let Some(first) = &manifest {
            if !first.same_scenario(&m) {
                return Err(SweepError::Refused(format!(
                    "{} holds another scenario ({}) than {} ({})",
                    d.display(),
                    m.source,
                    dirs[0].display(),
                    first.source
                )));
            }
        }
        manifest.get_or_insert(m);
    }
    let m = manifest.ok_or_else(|| SweepError::Refused("merge: no folder given".into()))?;
    let stem = Path::new(&m.source)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scenario".into());
    let base = crate::run::load_text(&m.text, &m.source, &stem).map_err(SweepError::Input)?;
    let grid = grid::expand(&base).map_err(SweepError::Input)?;
    let _lock = take_folder(out, &grid)?;
    prepare(out, &base, &grid, None)?;
    for p in &grid.points {
        if read_point(out, p).is_some() {
            continue;
        }
        for d in dirs {
            // A point file of a folder merged that is not a regular file
            // (a FIFO, a link) is refused, never waited on or followed.
            if let Some(r) =
                read_point_checked(d, p).map_err(|e| SweepError::Refused(e.to_string()))?
            {
                write_point(out, &r)?;
                break;
            }
        }
    }
    let mut report = finish(out, &base, &grid)?;
    let lost: Vec<&Point> = grid
        .points
        .iter()
        .filter(|p| read_point(out, p).is_none())
        .collect();
    let mut shards = Vec::new();
    if let (1, Some(&count)) = (counts.len(), counts.first()) {
        for index in 1..=count {
            if lost.iter().any(|p| Shard { index, count }.holds(p.chain)) {
                shards.push(format!("{index}/{count}"));
            }
        }
    }
    let missing = Missing {
        points: lost.iter().map(|p| p.index).collect(),
        shards,
    };
    report.wall_time = start.elapsed().as_secs_f64();
    Ok((report, missing))
}
