//! The cost of continuation (`drillsim bench`): a branch of the rolling
//! backward whirl of `rom.exact3` (`scenarios/continue-exact3-backward-whirl.toml`,
//! embedded), 150 rpm down, its time per point with the multipliers.

use crate::bifurcation::{continue_scenario, Request};
use crate::continuation::branch::Settings;
use std::time::Instant;

/// The embedded starting scenario.
pub const SCENARIO: &str = include_str!("../../scenarios/continue-exact3-backward-whirl.toml");

/// One timing of a branch.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ContinuationBench {
    /// Points on the branch.
    pub points: usize,
    /// Median wall time of the whole continuation (the starting run and the
    /// seed included) \[s\].
    pub median: f64,
    /// Median wall time per point \[s\].
    pub per_point: f64,
    /// Repetitions.
    pub reps: usize,
}

/// Times `reps` continuations of `points` points of the rolling branch.
pub fn continuation_suite(reps: usize, points: usize) -> ContinuationBench {
    let sc = crate::run::load_text(SCENARIO, "<embedded continuation bench>", "continue-bench")
        .expect("the embedded continuation scenario is valid");
    let req = Request {
        scenario: sc,
        key: crate::scenario::SPEED_KEY.into(),
        to: 10.0,
        settings: Settings {
            max_points: points,
            ..Settings::default()
        },
    };
    let mut times = Vec::new();
    let mut n = 0;
    for _ in 0..reps.max(1) {
        let t = Instant::now();
        let study = continue_scenario(&req, &mut |_, _| {}).expect("the bench's branch continues");
        times.push(t.elapsed().as_secs_f64());
        n = study.rows.len();
    }
    times.sort_by(f64::total_cmp);
    let median = times[times.len() / 2];
    ContinuationBench {
        points: n,
        median,
        per_point: median / n.max(1) as f64,
        reps: times.len(),
    }
}

/// The line `drillsim bench` prints.
pub fn line(b: &ContinuationBench) -> String {
    format!(
        "continuation: rolling branch of rom.exact3 from 150 rpm, {} points with multipliers: median {:.2} s, {:.1} ms a point ({} reps, one core)\n",
        b.points,
        b.median,
        1e3 * b.per_point,
        b.reps
    )
}
