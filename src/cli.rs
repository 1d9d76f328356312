//! The work of each `drillsim` subcommand, as `src/bin/drillsim/main.rs` dispatches it
//! (main holds only the clap definitions): load and check the input, call
//! the library, print what the command prints. Every handler returns a
//! [`Failure`] (the message and the class of exit code, [`Exit`]), which
//! `main` reports once.

pub use crate::exit::Exit;
use crate::scenario::Scenario;
use crate::sink::guard;
use crate::sink::rerun::target::{plan, RerunTarget};
use crate::sink::rerun::Recording;
use crate::sweep::{grid::Shard, SweepError};
use crate::{bench, eigen, reduce, rig, run, sink, sweep, validate};
use std::fmt::Display;
use std::path::{Path, PathBuf};

/// Why a command stopped: the message after `error: ` and the class of
/// its exit code.
pub struct Failure {
    /// What to print after `error: ` (empty: already reported).
    pub msg: String,
    /// The class (the exit code).
    pub exit: Exit,
}

impl Failure {
    /// A failure of class `exit`.
    pub fn new(exit: Exit, msg: impl Display) -> Failure {
        Failure {
            msg: msg.to_string(),
            exit,
        }
    }
}

/// Refused input (a scenario, an option, a destination): [`Exit::BadInput`].
pub fn refused(msg: impl Display) -> Failure {
    Failure::new(Exit::BadInput, msg)
}

/// A run diverged or a check failed: [`Exit::Failed`].
pub fn failed(msg: impl Display) -> Failure {
    Failure::new(Exit::Failed, msg)
}

/// An I/O failure on the way (the message names the path): [`Exit::Io`].
pub fn io_failed(msg: impl Display) -> Failure {
    Failure::new(Exit::Io, msg)
}

impl From<SweepError> for Failure {
    fn from(e: SweepError) -> Self {
        Failure::new(e.exit(), e)
    }
}

/// Handles SIGINT and SIGTERM ([`crate::interrupt::install`]).
fn stop_on_signals(stop: crate::interrupt::Stop) -> Result<(), Failure> {
    crate::interrupt::install(stop)
        .map_err(|e| io_failed(format!("cannot handle SIGINT and SIGTERM: {e}")))
}

/// Loads a scenario file; a refusal carries the hint to `drillsim check`.
pub fn load(path: &Path) -> Result<Scenario, Failure> {
    run::load(path).map_err(|e| {
        refused(format!(
            "{e}\nhint: `drillsim check FILE` validates a scenario; see docs/scenarios.md for the schema"
        ))
    })
}

/// Writes `text` to `path` atomically (an error names the path: exit 3).
pub fn write(path: &Path, text: &str) -> Result<(), Failure> {
    sink::write_atomic(path, text.as_bytes()).map_err(io_failed)
}

/// `drillsim check`: validates a scenario (a sweep: every grid point, one
/// at a time, with progress unless `quiet`) and prints its output estimate,
/// refused above the limits unless `allow_large`.
pub fn check(scenario: &Path, allow_large: bool, quiet: bool) -> Result<(), Failure> {
    let sc = load(scenario)?;
    if sc.sweep.is_some() {
        let points = sweep::grid::points(&sc).map_err(refused)?;
        let total = points.total;
        let mode = crate::progress::Mode::detect(quiet);
        let bar = crate::progress::Progress::new(mode, &sc.name, total as f64, "points");
        let mut tally = sweep::budget::GridTally::default();
        for (n, p) in points.enumerate() {
            let p = p.map_err(refused)?;
            tally.add(p.index, &p.scenario);
            bar.set((n + 1) as f64);
        }
        bar.finish();
        println!("sweep: {total} grid points, all valid");
        if let Some(e) = tally.estimate() {
            println!("estimate: {}", sweep::budget::describe_grid(&e, total));
            if !allow_large {
                tally.check(&sc).map_err(refused)?;
            }
        }
    } else {
        let recorded = sc.rerun.as_ref().is_some_and(|t| *t != RerunTarget::Off);
        estimate(&sc, sc.frame_rate, (recorded, false), allow_large, true)?;
    }
    println!(
        "{}: ok ({}, {} s, hash {})",
        scenario.display(),
        sc.model.name(),
        sc.duration,
        sc.hash()
    );
    Ok(())
}

/// `drillsim run`: everything is checked and every recording opened before
/// the first run starts; the recordings go to the runner as sinks.
pub fn run(
    scenarios: &[PathBuf],
    out: Option<&Path>,
    rerun: Option<&RerunTarget>,
    opts: run::RunOptions,
) -> Result<(), Failure> {
    let mut scs = Vec::new();
    if scenarios.is_empty() {
        scs.push(run::default_scenario());
    }
    for p in scenarios {
        scs.push(load(p)?);
    }
    run::distinct_names(&scs).map_err(refused)?;
    if let Some(f) = opts.frame_rate {
        use crate::scenario::{check, output};
        check::option(
            "--frame-rate",
            "output.frame_rate",
            f,
            output::FRAME_RATE_RULE,
        )
        .map_err(refused)?;
    }
    let (root, dirs) = run::output_dirs(&scs, out);
    // The command line's recording takes every run; without it, each
    // scenario's own [output] rerun applies to its run.
    let targets: Vec<_> = scs.iter().map(|sc| sc.rerun.clone()).collect();
    let plans = plan(rerun, &targets, &dirs, &root);
    for (i, sc) in scs.iter().enumerate() {
        let recorded = plans.iter().any(|p| p.runs.contains(&i));
        let rate = opts.frame_rate.unwrap_or(sc.frame_rate);
        estimate(sc, rate, (recorded, opts.plots), opts.allow_large, false)?;
        if dirs[i] != root {
            // A run's folder under the root (`out/NAME`) is drillsim's to
            // name: never a link.
            guard::check_subfolder(&root, Path::new(&sc.name)).map_err(refused)?;
        }
        guard::check_folder(&dirs[i], &guard::RUN_FILES).map_err(refused)?;
    }
    let mut lock_dirs: Vec<&Path> = dirs.iter().map(PathBuf::as_path).collect();
    if dirs.len() > 1 && rerun.is_some() {
        lock_dirs.push(&root);
    }
    let locks = guard::lock_all(&lock_dirs).map_err(locked)?;
    stop_on_signals(crate::interrupt::Stop::Graceful)?;
    let recordings = match open_recordings(plans, &scs) {
        Ok(r) => r,
        Err(f) => {
            locks.into_iter().for_each(guard::FolderLock::undo);
            return Err(f);
        }
    };
    match run::run_many(&scs, &dirs, recordings, opts) {
        Exit::Ok => Ok(()),
        e => Err(Failure::new(e, "")),
    }
}

/// Opens the recordings of `plans` (each run's folder made first).
fn open_recordings(
    plans: Vec<crate::sink::rerun::target::Plan>,
    scs: &[Scenario],
) -> Result<Vec<(Vec<usize>, Recording)>, Failure> {
    let mut recordings = Vec::new();
    for p in plans {
        if let Some(folder) = p.folder_to_create() {
            guard::create_folder(folder).map_err(io_failed)?;
        }
        let labels: Vec<String> = p.runs.iter().map(|&i| scs[i].name.clone()).collect();
        let name = labels.join(" vs ");
        let (rec, note) =
            Recording::open(&p.destination, &p.fallback, &labels, &name).map_err(refused)?;
        if let Some(n) = note {
            eprintln!("warning: {n}");
        }
        eprintln!("recording {} to {}", name, rec.destination());
        recordings.push((p.runs, rec));
    }
    Ok(recordings)
}

/// `drillsim sweep`: runs (or resumes) the grid of a scenario's `[sweep]` table.
pub fn sweep(
    scenario: &Path,
    out: Option<PathBuf>,
    threads: usize,
    shard: Option<String>,
    quiet: bool,
    allow_large: bool,
) -> Result<(), Failure> {
    let sc = load(scenario)?;
    let shard = match shard.as_deref().map(Shard::parse) {
        None => Shard::ALL,
        Some(s) => s.map_err(|e| refused(format!("--shard: {e}")))?,
    };
    let dir = out.unwrap_or_else(|| PathBuf::from("out").join(&sc.name));
    let threads = sweep::limits::cap_threads(threads, |m| eprintln!("warning: {m}"));
    let opts = sweep::Options {
        out: dir.clone(),
        threads,
        shard,
        progress: crate::progress::Mode::detect(quiet),
    };
    stop_on_signals(crate::interrupt::Stop::Graceful)?;
    let r = sweep::sweep_large(&sc, &opts, allow_large)?;
    r.warnings.iter().for_each(|w| eprintln!("warning: {w}"));
    print!("{}", r.text(&dir));
    if r.interrupted {
        return Err(Failure::new(
            Exit::Interrupted,
            format!(
                "interrupted: {} of {} points kept in {}; run the same command again to resume",
                r.kept(),
                r.points,
                dir.display()
            ),
        ));
    }
    Ok(())
}

/// `drillsim merge`: joins the shard folders of one sweep into `out`.
pub fn merge(dirs: &[PathBuf], out: Option<PathBuf>) -> Result<(), Failure> {
    stop_on_signals(crate::interrupt::Stop::Immediate)?;
    let out = out.unwrap_or_else(|| dirs[0].clone());
    let (r, missing) = sweep::merge(dirs, &out)?;
    if let Some(first) = missing.points.first() {
        let which = if missing.shards.is_empty() {
            "run the missing shards".to_string()
        } else {
            format!(
                "they belong to shard {}: run it (`drillsim sweep SCENARIO --shard I/N`) and merge again",
                missing.shards.join(", ")
            )
        };
        return Err(failed(format!(
            "{} of {} grid points are in none of the folders (first: {first}); {which}",
            missing.points.len(),
            r.points
        )));
    }
    print!("{}", r.text(&out));
    Ok(())
}

/// `drillsim eigen`: the static equilibrium and the Jacobian's eigenvalues.
pub fn eigen(scenario: &Path, contact: bool, json: bool) -> Result<(), Failure> {
    let r = eigen::eigen(&load(scenario)?, contact);
    if json {
        println!("{}", serde_json::to_string_pretty(&r).unwrap_or_default());
    } else {
        print!("{}", r.text());
    }
    Ok(())
}

/// `drillsim model`: writes a rig (default: the lab rig) as URDF, or with
/// `provenance` the table of where its parameters come from.
pub fn model(rig_file: Option<&Path>, out: Option<&Path>, provenance: bool) -> Result<(), Failure> {
    stop_on_signals(crate::interrupt::Stop::Immediate)?;
    let out = out
        .map(guard::check_user_target)
        .transpose()
        .map_err(refused)?;
    let out = out.as_deref();
    let rig = match rig_file {
        None => rig::Rig::lab(),
        Some(path) => rig::load(path).map_err(refused)?,
    };
    let text = if provenance {
        rig::provenance::table(&rig)
    } else {
        rig::urdf::write(&rig)
    };
    match out {
        None => print!("{text}"),
        Some(path) => write(path, &text)?,
    }
    Ok(())
}

/// `drillsim validate`: runs a suite and writes its reports into `out`.
pub fn validate(suite: &str, out: &Path, fast: bool, quiet: bool) -> Result<(), Failure> {
    // Every file the suite will write, checked before it runs.
    guard::check_folder(out, &validate::OUTPUT_FILES).map_err(refused)?;
    stop_on_signals(crate::interrupt::Stop::Immediate)?;
    guard::create_folder(out).map_err(io_failed)?;
    let _lock = guard::FolderLock::acquire(out).map_err(locked)?;
    let start = std::time::Instant::now();
    let groups = validate::groups(suite, fast) as f64;
    let mode = crate::progress::Mode::detect(quiet);
    let bar = crate::progress::Progress::new(mode, "validate", groups, "check groups");
    let mut begun = 0.0;
    let checks = validate::run(suite, fast, Some(out), &mut |msg| {
        bar.set(begun);
        bar.note(msg);
        begun += 1.0;
    });
    bar.set(groups);
    bar.finish();
    let command = format!(
        "drillsim validate {suite}{}",
        if fast { " --fast" } else { "" }
    );
    validate::write_reports(out, &checks, &command).map_err(io_failed)?;
    let report = out.join("validation.md");
    print!(
        "{}",
        validate::table(&checks, start.elapsed().as_secs_f64(), &report)
    );
    // Expected failures (a known discrepancy, its reason in the report)
    // and unexpected passes do not fail the command; a failure does.
    match validate::counts(&checks).2 {
        0 => Ok(()),
        _ => Err(failed("")),
    }
}

/// `drillsim reduce`: identifies a ROM of a URDF rig and writes its scenario.
pub fn reduce(
    urdf: &Path,
    out: Option<&Path>,
    model: &str,
    speed_rpm: f64,
    pair: &str,
    quiet: bool,
) -> Result<(), Failure> {
    let out = out
        .map(guard::check_user_target)
        .transpose()
        .map_err(refused)?;
    let out = out.as_deref();
    stop_on_signals(crate::interrupt::Stop::Immediate)?;
    // The options first, by the rules of the scenario keys they write.
    {
        use crate::scenario::{check, drive};
        check::option(
            "--speed-rpm",
            "drive.speed_rpm",
            speed_rpm,
            drive::SPEED_RULE,
        )
        .map_err(refused)?;
    }
    if crate::model::contact::friction_pair(pair).is_none() {
        return Err(refused(format!("--pair {pair}: unknown friction pair (aluminium-aluminium, rubber-aluminium, rubber-rubber)")));
    }
    let chain = rig::urdf::read(urdf).map_err(refused)?;
    let mode = crate::progress::Mode::detect(quiet);
    if mode != crate::progress::Mode::Off {
        eprintln!(
            "identifying {} (static tests on the multibody model, 5-10 s)",
            urdf.display()
        );
    }
    let bar = crate::progress::Progress::new(mode, "reduce", reduce::TESTS as f64, "tests");
    let id = reduce::identify_reporting(&chain, true, &mut |n| bar.set(n as f64));
    bar.finish();
    eprint!("{}", reduce::table(&id));
    let text = reduce::rom_scenario(&id, &urdf.display().to_string(), model, speed_rpm, pair);
    reduce::check::writable(&id, &text).map_err(|e| refused(format!("{}: {e}", urdf.display())))?;
    match out {
        None => print!("{text}"),
        Some(path) => {
            write(path, &text)?;
            eprintln!("wrote {}", path.display());
        }
    }
    Ok(())
}

/// `drillsim bench`: the engine timings, or with `grid` the Figs. 4.6-4.8 sweep.
pub fn bench(
    reps: usize,
    engine: &str,
    grid: Option<&str>,
    threads: usize,
    against_mujoco: bool,
    quiet: bool,
) -> Result<(), Failure> {
    let mode = crate::progress::Mode::detect(quiet);
    if against_mujoco {
        let text = bench::mujoco::against_mujoco(reps.clamp(1, 3)).map_err(failed)?;
        print!("{text}");
        return Ok(());
    }
    if let Some(model) = grid {
        let (b, r) = bench::figs_grid(model, threads, mode).map_err(refused)?;
        print!("{}", bench::grid_line(&b, &r));
        return Ok(());
    }
    if engine != "rom" {
        let (costs, impacts) = bench::rapier::suite_reporting(reps.clamp(1, 3), mode);
        print!("{}", bench::rapier::report(&costs, &impacts));
        print!(
            "{}",
            bench::rapier::accuracy_report(&bench::rapier::accuracy_suite())
        );
        let c = bench::continuation::rig_continuation_suite(reps.clamp(1, 3), 20);
        print!("{}", bench::continuation::rig_line(&c));
    }
    if engine != "rapier" {
        print!(
            "{}",
            bench::rom_table(&bench::rom_suite_reporting(reps.max(1), mode))
        );
        let c = bench::continuation::continuation_suite(reps.clamp(1, 3), 200);
        print!("{}", bench::continuation::line(&c));
    }
    Ok(())
}

/// The output estimate of one run (printed by `check` if `print`): refused
/// (exit 2) above the limits of [`crate::scenario::budget`] unless
/// `allow_large`. `held`: whether the run is recorded and whether its
/// samples are kept for plots.
fn estimate(
    sc: &Scenario,
    frame_rate: f64,
    held: (bool, bool),
    allow_large: bool,
    print: bool,
) -> Result<(), Failure> {
    use crate::scenario::budget;
    let e = budget::estimate(sc, frame_rate, held.0, held.1);
    if print {
        println!("estimate: {}", budget::describe(&e));
    }
    match budget::check(sc, &e, "the run") {
        Err(err) if !allow_large => Err(refused(err)),
        _ => Ok(()),
    }
}

/// Another process writes the output folder (exit code 4), or its lock
/// cannot be made (3).
fn locked(e: guard::LockError) -> Failure {
    Failure::new(e.exit(), e)
}

/// `drillsim calibrate`: the spec's grid of candidate rigs, each run on
/// every observation; the report and the calibrated rig in `out`.
pub fn calibrate(
    spec: &Path,
    out: Option<PathBuf>,
    threads: usize,
    quiet: bool,
) -> Result<(), Failure> {
    use crate::calibrate;
    let fail = |e: calibrate::Error| Failure::new(e.exit, e.msg);
    let (s, text) = calibrate::load(spec).map_err(fail)?;
    let out = out.unwrap_or_else(|| PathBuf::from("out/calibrate").join(&s.name));
    let opts = calibrate::Options {
        out: out.clone(),
        threads: sweep::limits::cap_threads(threads, |m| eprintln!("warning: {m}")),
        progress: crate::progress::Mode::detect(quiet),
    };
    stop_on_signals(crate::interrupt::Stop::Graceful)?;
    let cal = calibrate::calibrate(&s, &text, &opts).map_err(fail)?;
    let best = &cal.evaluations[cal.best];
    println!(
        "calibration {}: {} candidates ({} evaluated now, {} kept from an earlier call), best chi^2 = {:.4}",
        cal.name,
        cal.evaluations.len(),
        cal.evaluations.len() - cal.resumed,
        cal.resumed,
        best.chi2
    );
    for ((p, v), (lo, hi)) in s.parameters.iter().zip(&best.values).zip(&cal.intervals) {
        println!(
            "  {} = {v:.6} (chi^2 <= min + 1: {lo:.6} .. {hi:.6})",
            p.key
        );
    }
    println!(
        "wrote {}: calibration.md, calibration.json, {n}.toml, {n}.urdf",
        out.display(),
        n = cal.rig.name
    );
    Ok(())
}

/// `drillsim continue`: the branch of steady states through the end state
/// of a ROM scenario's run, continued in `param` up to `to`.
#[allow(clippy::too_many_arguments)]
pub fn continuation(
    scenario: &Path,
    param: &str,
    to: f64,
    out: Option<PathBuf>,
    max_points: usize,
    ds_max: f64,
    sweep_dir: Option<&Path>,
    second: Option<(&str, f64)>,
    quiet: bool,
) -> Result<(), Failure> {
    use crate::bifurcation::{self, outputs};
    let sc = load(scenario)?;
    if !to.is_finite() {
        return Err(refused(format!("--to {to}: must be a finite number")));
    }
    if max_points < 2 {
        return Err(refused(format!(
            "--max-points {max_points}: must be at least 2"
        )));
    }
    if !(ds_max > 0.0 && ds_max.is_finite()) {
        return Err(refused(format!("--ds-max {ds_max}: must be positive")));
    }
    if second.is_some() && sc.model == crate::scenario::ModelKind::Rapier {
        return Err(refused(format!(
            "{}: --param2: two-parameter curves need rom.exact3 or rom.liao3 (the rig's branches are continued in one parameter)",
            sc.source
        )));
    }
    let from = bifurcation::problem::param_value(&sc, param).map_err(refused)?;
    if from == to {
        return Err(refused(format!(
            "--to {to}: the scenario's {param} is already {from}; give the branch's other end"
        )));
    }
    let dir = out.unwrap_or_else(|| PathBuf::from("out/continue").join(&sc.name));
    let settings = crate::continuation::branch::Settings::limited(max_points, ds_max);
    let req = bifurcation::Request {
        scenario: sc,
        key: param.to_string(),
        to,
        settings,
    };
    bifurcation::problem::check(&req).map_err(refused)?;
    let dots = match sweep_dir {
        Some(d) => outputs::sweep_dots(d, param).map_err(refused)?,
        None => Vec::new(),
    };
    let _lock = outputs::take_folder(&dir).map_err(|e| match e {
        outputs::TakeError::Target(e) => refused(e),
        outputs::TakeError::Io(e) => io_failed(e),
        outputs::TakeError::Locked(e) => locked(e),
    })?;
    stop_on_signals(crate::interrupt::Stop::Immediate)?;
    let mode = crate::progress::Mode::detect(quiet);
    let bar = crate::progress::Progress::new(mode, "continue", 100.0, "% of the range");
    let mut last = String::new();
    let study = bifurcation::continue_scenario(&req, &mut |done, what| {
        if what != last {
            bar.note(what);
            last = what.to_string();
        }
        bar.set(100.0 * done);
    })
    .map_err(failed)?;
    bar.finish();
    outputs::write(&dir, &req, &study, dots).map_err(io_failed)?;
    print!("{}", bifurcation::summary(&study, &dir));
    if let Some((key2, to2)) = second {
        let curves =
            bifurcation::curves::tangency_curves(&req, &study, key2, to2).map_err(refused)?;
        outputs::write_curves(&dir, &req, key2, &curves).map_err(io_failed)?;
        for c in &curves {
            println!(
                "{} ({}) in {} and {key2}: {} points, {}",
                c.from,
                c.guard,
                req.key,
                c.points.len(),
                c.end
            );
        }
        println!("wrote {}: curves.csv, two-parameter.png", dir.display());
    }
    Ok(())
}

/// `drillsim judge`: a finished sweep's verdicts on the observations file;
/// `judge.md` and `judge.json` in `out` (default `out/judge/<sweep name>`).
/// Nothing is written unless the sweep and the file are read and judged.
pub fn judge(
    sweep_dir: &Path,
    observations: &Path,
    out: Option<PathBuf>,
    opts: &crate::judge::Options,
) -> Result<(), Failure> {
    use crate::judge::{self, table};
    let j = judge::judge(sweep_dir, observations, opts).map_err(|e| Failure::new(e.exit, e.msg))?;
    let dir = out.unwrap_or_else(|| PathBuf::from("out/judge").join(&j.sweep));
    table::write(&dir, &j).map_err(|e| match e {
        table::WriteError::Target(e) => refused(e),
        table::WriteError::Locked(e) => locked(e),
        table::WriteError::Io(e) => io_failed(e),
    })?;
    for s in table::scores(&j) {
        let case = if s.case.is_empty() {
            String::new()
        } else {
            format!(" [{}]", s.case.join(", "))
        };
        println!(
            "{}{case}: training fit {} of {} agree ({} partly); held out {} of {} agree ({} partly, {} disagree)",
            j.sweep,
            s.training.agree,
            s.training.judged(),
            s.training.partly,
            s.held_out.agree,
            s.held_out.judged(),
            s.held_out.partly,
            s.held_out.disagree
        );
    }
    if !j.not_covered.is_empty() {
        println!(
            "{} observations not covered by the sweep",
            j.not_covered.len()
        );
    }
    println!("wrote {}: judge.md, judge.json", dir.display());
    Ok(())
}
