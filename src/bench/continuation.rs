//! The cost of continuation (`drillsim bench`): a branch of the rolling
//! backward whirl of `rom.exact3` (`scenarios/continue-exact3-backward-whirl.toml`,
//! embedded), 150 rpm down, its time per point with the multipliers; and
//! a branch of the multibody rig's forward slide (`scenarios/continue-rig-forward-slide.toml`).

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

/// The embedded starting scenario of the rig's continuation bench.
pub const RIG_SCENARIO: &str = include_str!("../../scenarios/continue-rig-forward-slide.toml");

/// One timing of a branch of the multibody rig's forward slide.
#[derive(Debug, Clone, serde::Serialize)]
pub struct RigContinuationBench {
    /// Points on the branch (the first included).
    pub points: usize,
    /// Median wall time to the first converged point with its multipliers
    /// (the 20 s starting run, the seed's corrector and its Jacobian) \[s\].
    pub first: f64,
    /// Median wall time per further point \[s\].
    pub per_point: f64,
    /// Repetitions.
    pub reps: usize,
}

/// Times `reps` continuations of `points` points of the calibrated rig's
/// forward slide (`scenarios/continue-rig-forward-slide.toml`, embedded),
/// from 64.82 rpm up, all threads of the pool.
pub fn rig_continuation_suite(reps: usize, points: usize) -> RigContinuationBench {
    let sc = crate::run::load_text(
        RIG_SCENARIO,
        "<embedded rig continuation bench>",
        "rig-bench",
    )
    .expect("the embedded rig continuation scenario is valid");
    let time = |max_points: usize| {
        let req = Request {
            scenario: sc.clone(),
            key: crate::scenario::SPEED_KEY.into(),
            to: 150.0,
            settings: Settings {
                max_points,
                ds_max: 0.5,
                ..Settings::default()
            },
        };
        let t = Instant::now();
        let study = continue_scenario(&req, &mut |_, _| {}).expect("the rig's branch continues");
        (t.elapsed().as_secs_f64(), study.rows.len())
    };
    let (mut firsts, mut rests) = (Vec::new(), Vec::new());
    let mut n = 0;
    for _ in 0..reps.max(1) {
        let (t1, _) = time(1);
        let (tn, k) = time(points.max(2));
        n = k;
        firsts.push(t1);
        rests.push((tn - t1).max(0.0) / (k.max(2) - 1) as f64);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    RigContinuationBench {
        points: n,
        first: median(&mut firsts),
        per_point: median(&mut rests),
        reps: firsts.len(),
    }
}

/// The line `drillsim bench --engine rapier` prints.
pub fn rig_line(b: &RigContinuationBench) -> String {
    format!(
        "continuation: the calibrated rig's forward slide from 64.82 rpm, {} points with multipliers: first point {:.1} s (its 20 s run included), then {:.2} s a point ({} reps, {} threads)\n",
        b.points,
        b.first,
        b.per_point,
        b.reps,
        rayon::current_num_threads()
    )
}
