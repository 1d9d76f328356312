//! Benchmarks of the engines (`drillsim bench`, `cargo bench`): wall-clock
//! medians of repeated runs with the record discarded, so only the engine is timed;
//! [`continuation`]: the cost of a branch per point.

pub mod continuation;
pub mod mujoco;
pub mod rapier;

use crate::record::Discard;
use crate::run::run_into;
use crate::run::{load_text, rom_default_scenario};
use crate::scenario::Scenario;
use crate::scenario::ROM_DEFAULT_SCENARIO;
use std::time::Instant;

/// One benchmark's result.
#[derive(Debug, Clone, serde::Serialize)]
pub struct BenchResult {
    /// What was run.
    pub name: String,
    /// Median wall time \[s\].
    pub median: f64,
    /// Fastest wall time \[s\].
    pub min: f64,
    /// Repetitions.
    pub reps: usize,
    /// Accepted steps of one run (of the batch: summed).
    pub steps: u64,
    /// Vector-field evaluations of one run (of the batch: summed).
    pub evaluations: u64,
}

fn time_it(name: &str, reps: usize, mut f: impl FnMut() -> (u64, u64)) -> BenchResult {
    let mut times = Vec::with_capacity(reps);
    let mut work = (0, 0);
    for _ in 0..reps {
        let t = Instant::now();
        work = f();
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    BenchResult {
        name: name.into(),
        median: times[reps / 2],
        min: times[0],
        reps,
        steps: work.0,
        evaluations: work.1,
    }
}

fn run_once(sc: &Scenario) -> (u64, u64) {
    let r = run_into(sc, &mut Discard::default()).expect("a discarding sink cannot fail");
    (r.stats.steps, r.stats.evaluations)
}

/// The benchmark suite of the reduced-order models.
pub fn rom_suite(reps: usize) -> Vec<BenchResult> {
    rom_suite_reporting(reps, crate::progress::Mode::Off)
}

/// [`rom_suite`] with its progress (over its runs, the batch's included)
/// shown as `mode` says.
pub fn rom_suite_reporting(reps: usize, mode: crate::progress::Mode) -> Vec<BenchResult> {
    let total = 2 * reps + reps.min(3) + 100;
    let bar = crate::progress::Progress::new(mode, "bench rom", total as f64, "runs");
    let done = std::cell::Cell::new(0usize);
    let run_once = |sc: &Scenario| {
        let work = run_once(sc);
        done.set(done.get() + 1);
        bar.set(done.get() as f64);
        work
    };
    // Variants of the ROM default built from its text, so that each is
    // checked as a scenario file is.
    let variant = |from: &str, to: &str| {
        let text = ROM_DEFAULT_SCENARIO.replace(from, to);
        assert_ne!(text, ROM_DEFAULT_SCENARIO, "`{from}` is in the ROM default");
        load_text(&text, "<embedded rom default>", "rom-default").expect("a valid variant")
    };
    let base = rom_default_scenario();
    let rk4 = variant(
        "method = \"dop853\"\nrtol = 1e-8\natol = 1e-10",
        "method = \"rk4\"\ndt = 1e-4",
    );
    let mut out = vec![time_it(
        "default scenario, 60 s, dop853 rtol 1e-8",
        reps,
        || run_once(&base),
    )];
    out.push(time_it(
        "default scenario, 60 s, rk4 dt 1e-4",
        reps.min(3),
        || run_once(&rk4),
    ));
    let batch: Vec<Scenario> = (0..100)
        .map(|i| {
            let speed = 10.0 + 190.0 * i as f64 / 99.0;
            variant("speed_rpm = 55.6", &format!("speed_rpm = {speed:?}"))
        })
        .collect();
    out.push(time_it(
        "batch of 100 runs, 10-200 rpm, 60 s each, dop853, one core",
        1,
        || {
            batch
                .iter()
                .map(&run_once)
                .fold((0, 0), |a, b| (a.0 + b.0, a.1 + b.1))
        },
    ));
    let exact = variant("model = \"rom.liao3\"", "model = \"rom.exact3\"");
    out.push(time_it(
        "default scenario on rom.exact3, 60 s, dop853",
        reps,
        || run_once(&exact),
    ));
    bar.finish();
    out
}

/// The Figs. 4.6-4.8 grid files (`scenarios/sweep-figs-4.6-4.8*.toml`).
pub const FIGS_GRID: [(&str, &str); 2] = [
    (
        "exact3",
        include_str!("../../scenarios/sweep-figs-4.6-4.8-exact3.toml"),
    ),
    (
        "liao3",
        include_str!("../../scenarios/sweep-figs-4.6-4.8.toml"),
    ),
];

/// Times one sweep of the Figs. 4.6-4.8 grid (9 panels x 39 speeds, 60 s
/// each) on `model` (`exact3` or `liao3`) with `threads` workers (0: one
/// per core), analyses and figures included, into a temporary folder that is
/// removed afterwards. Also returns the sweep's report (diverged runs).
pub fn figs_grid(
    model: &str,
    threads: usize,
    progress: crate::progress::Mode,
) -> Result<(BenchResult, crate::sweep::SweepReport), String> {
    let (_, text) = FIGS_GRID
        .iter()
        .find(|(m, _)| *m == model)
        .ok_or_else(|| format!("unknown grid model `{model}`; known: exact3, liao3"))?;
    let sc = crate::run::load_text(text, "<embedded figs grid>", "figs-grid")
        .map_err(|e| e.to_string())?;
    let out = std::env::temp_dir().join(format!("drillsim-bench-grid-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let opts = crate::sweep::Options {
        out: out.clone(),
        threads,
        shard: crate::sweep::grid::Shard::ALL,
        progress,
    };
    let t = Instant::now();
    let r = crate::sweep::sweep(&sc, &opts).map_err(|e| e.to_string());
    let wall = t.elapsed().as_secs_f64();
    let steps = crate::fsio::read_back(&out.join("sweep.json"), crate::fsio::READ_BACK_MAX)
        .ok()
        .flatten()
        .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
        .and_then(|v| v["steps"].as_u64())
        .unwrap_or(0);
    let _ = std::fs::remove_dir_all(&out);
    let r = r?;
    Ok((
        BenchResult {
            name: format!(
                "Figs. 4.6-4.8 grid on rom.{model}: {} runs x 60 s, {} threads",
                r.points,
                if threads == 0 {
                    rayon::current_num_threads()
                } else {
                    threads
                }
            ),
            median: wall,
            min: wall,
            reps: 1,
            steps,
            evaluations: 0,
        },
        r,
    ))
}

/// The lines `drillsim bench` prints for the single-run benchmarks.
pub fn rom_table(results: &[BenchResult]) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    for r in results {
        let _ = writeln!(
            s,
            "{:<62} median {:>9.3} ms  min {:>9.3} ms  ({} steps, {} evaluations)",
            r.name,
            r.median * 1e3,
            r.min * 1e3,
            r.steps,
            r.evaluations
        );
    }
    s
}

/// The line `drillsim bench --grid` prints.
pub fn grid_line(b: &BenchResult, r: &crate::sweep::SweepReport) -> String {
    format!(
        "{:<62} {:>9.2} s  ({} steps; {} completed, {} diverged, {} failed)\n",
        b.name, b.median, b.steps, r.completed, r.diverged, r.failed
    )
}
