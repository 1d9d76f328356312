//! Benchmarks of the engines (`drillsim bench`, `cargo bench`): wall-clock
//! medians of repeated runs with the record discarded, so only the engine is timed.

use crate::record::Discard;
use crate::rom::engine::Drive;
use crate::rom::engine::Method;
use crate::run::run_into;
use crate::scenario::{rom_default_scenario, rpm, Scenario};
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
    let base = rom_default_scenario();
    let mut rk4 = base.clone();
    rk4.integrator.method = Method::Rk4 { dt: 1e-4 };
    rk4.sample_rate = 200.0;
    let mut out = vec![
        time_it("default scenario, 60 s, dop853 rtol 1e-8", reps, || {
            run_once(&base)
        }),
        time_it("default scenario, 60 s, rk4 dt 1e-4", reps.min(3), || {
            run_once(&rk4)
        }),
    ];
    let batch: Vec<Scenario> = (0..100)
        .map(|i| {
            let mut sc = base.clone();
            sc.drive = Drive::constant_speed(rpm(10.0 + 190.0 * i as f64 / 99.0));
            sc.initial.theta_dot = sc.drive.speed(0.0).unwrap();
            sc.initial.alpha_dot = sc.initial.theta_dot;
            sc
        })
        .collect();
    out.push(time_it(
        "batch of 100 runs, 10-200 rpm, 60 s each, dop853, one core",
        1,
        || {
            batch
                .iter()
                .map(run_once)
                .fold((0, 0), |a, b| (a.0 + b.0, a.1 + b.1))
        },
    ));
    let mut exact = base.clone();
    exact.model = crate::scenario::ModelKind::Exact3;
    out.push(time_it(
        "default scenario on rom.exact3, 60 s, dop853",
        reps,
        || run_once(&exact),
    ));
    out
}
