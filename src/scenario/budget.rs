//! How much a scenario will produce, estimated before it runs, and the
//! limits above which `check`, `run` and `sweep` refuse it unless
//! `--allow-large` is given.
//!
//! # The estimate
//! From the duration, `output.sample_rate`, the frame rate, the number of
//! bodies and the model (no integration):
//!
//! - samples: `duration * sample_rate + 1` rows of `samples.csv`;
//! - frames (the rig only): `duration * frame_rate + 1` rows of `frames.csv`;
//! - fixed steps: `duration / dt` for `rapier` and `rk4` (`dop853` is
//!   adaptive: at least `duration / max_step` when `max_step` is set);
//! - bytes: `samples.csv`, `frames.csv` and, when recording, the `.rrd`
//!   file, at the measured bytes per row ([`CSV_ROW_BYTES`],
//!   [`FRAME_BODY_BYTES`], [`RECORDING_SAMPLE_BYTES`],
//!   [`RECORDING_FRAME_BODY_BYTES`]); memory: every sample held by
//!   `--plots`, a recording's columns and each running sweep point.
//!
//! # The limits
//! One run may take at most [`MAX_SAMPLES`] samples, [`MAX_STEPS`] fixed
//! steps, [`MAX_BYTES`] bytes of output (all its files together) and
//! [`MAX_BYTES`] bytes of samples held in memory; a sweep's point the same,
//! and the whole grid at most [`MAX_GRID_SAMPLES`] samples (the grid's
//! estimate: `crate::sweep::budget`). Above a limit
//! the scenario is refused (exit code 2) naming the file, the key that
//! drives the size, the estimate and the limit; `--allow-large` lifts the
//! limits (the estimate is still printed by `check`).

use super::{ModelKind, Scenario, ScenarioError};
use crate::rom::simulate::Method;

/// Samples in one run.
pub const MAX_SAMPLES: f64 = 1e8;
/// Fixed integration steps in one run.
pub const MAX_STEPS: f64 = 1e9;
/// Bytes of output written by one run, or held in memory by it.
pub const MAX_BYTES: f64 = 2e9;
/// Samples over all points of a sweep.
pub const MAX_GRID_SAMPLES: f64 = 1e10;

/// Bytes of one `samples.csv` row (21 numbers in `{:e}` and commas;
/// measured: 346 on `rom-default`, 398 on the default rig run).
pub const CSV_ROW_BYTES: f64 = 400.0;
/// Bytes per body of one `frames.csv` row (7 numbers; measured: 147 on
/// the default rig run).
pub const FRAME_BODY_BYTES: f64 = 160.0;
/// Bytes of a recording per sample (the plotted series, as columns; fitted
/// to 20 s recordings of `rom-default` and the default rig: 430).
pub const RECORDING_SAMPLE_BYTES: f64 = 450.0;
/// Bytes of a recording per frame and body (a pose; fitted as above: 19).
pub const RECORDING_FRAME_BODY_BYTES: f64 = 20.0;
/// Bytes of one sample held in memory.
pub const SAMPLE_MEMORY_BYTES: f64 = std::mem::size_of::<crate::record::Sample>() as f64;

/// What one run will produce.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Rows of `samples.csv`.
    pub samples: f64,
    /// 3-D frames (rows of `frames.csv`; 0 for a ROM).
    pub frames: f64,
    /// Bodies in a frame.
    pub bodies: usize,
    /// Fixed integration steps (a lower bound for an adaptive method with
    /// `max_step`), if known.
    pub steps: Option<f64>,
    /// Bytes of `samples.csv`.
    pub samples_bytes: f64,
    /// Bytes of `frames.csv`.
    pub frames_bytes: f64,
    /// Bytes of the recording, if one is made.
    pub recording_bytes: f64,
    /// Bytes of samples held in memory.
    pub memory_bytes: f64,
}

impl Estimate {
    /// Everything written.
    pub fn written_bytes(&self) -> f64 {
        self.samples_bytes + self.frames_bytes + self.recording_bytes
    }
}

/// The estimate of one run of `sc` at `frame_rate` 3-D frames per second,
/// recorded or not, its samples held in memory or not (`--plots`, a sweep).
pub fn estimate(sc: &Scenario, frame_rate: f64, recording: bool, in_memory: bool) -> Estimate {
    let samples = (sc.duration * sc.sample_rate).floor() + 1.0;
    let (frames, bodies, steps) = match (&sc.rig, sc.model) {
        (Some(r), ModelKind::Rapier) => (
            (sc.duration * frame_rate).floor() + 1.0,
            r.chain.bodies.len() + 1,
            Some(sc.duration / r.settings.dt),
        ),
        _ => (
            0.0,
            0,
            match sc.integrator.method {
                Method::Rk4 { dt } => Some(sc.duration / dt),
                Method::Dop853 { max_step, .. } if max_step > 0.0 => Some(sc.duration / max_step),
                Method::Dop853 { .. } => None,
            },
        ),
    };
    // A recording of a ROM shows its rig at the frame rate too.
    let rec_frames = if sc.rig.is_some() {
        frames
    } else {
        (sc.duration * frame_rate).floor() + 1.0
    };
    let rec_bodies = bodies.max(3) as f64;
    let recording_bytes = if recording {
        samples * RECORDING_SAMPLE_BYTES + rec_frames * rec_bodies * RECORDING_FRAME_BODY_BYTES
    } else {
        0.0
    };
    let held = if in_memory { samples } else { 0.0 } + if recording { samples } else { 0.0 };
    Estimate {
        samples,
        frames,
        bodies,
        steps,
        samples_bytes: samples * CSV_ROW_BYTES,
        frames_bytes: frames * bodies as f64 * FRAME_BODY_BYTES,
        recording_bytes,
        memory_bytes: held * SAMPLE_MEMORY_BYTES,
    }
}

/// A size for people: `1.2 GB`, `340 kB`.
pub fn bytes(b: f64) -> String {
    let (v, u) = if b >= 1e9 {
        (b / 1e9, "GB")
    } else if b >= 1e6 {
        (b / 1e6, "MB")
    } else if b >= 1e3 {
        (b / 1e3, "kB")
    } else {
        (b, "B")
    };
    format!("{v:.1} {u}")
}

/// A count for people: `1.2e8`, `12001`.
pub fn count(n: f64) -> String {
    if n < 1e7 {
        format!("{n:.0}")
    } else {
        format!("{n:.2e}")
    }
}

/// A limit for people: `10^8`.
pub fn limit(x: f64) -> String {
    let k = x.log10().round();
    if 10f64.powf(k) == x {
        format!("10^{k}")
    } else {
        count(x)
    }
}

/// One line of `check` output for one run.
pub fn describe(e: &Estimate) -> String {
    let mut s = format!(
        "{} samples (samples.csv ~{})",
        count(e.samples),
        bytes(e.samples_bytes)
    );
    if e.frames > 0.0 {
        s += &format!(
            ", {} frames of {} bodies (frames.csv ~{})",
            count(e.frames),
            e.bodies,
            bytes(e.frames_bytes)
        );
    }
    if let Some(n) = e.steps {
        s += &format!(", {} fixed steps", count(n));
    }
    if e.recording_bytes > 0.0 {
        s += &format!(", recording ~{}", bytes(e.recording_bytes));
    }
    s
}

/// A refusal of `sc` at `key` with the hint to `--allow-large`.
pub fn refuse(sc: &Scenario, key: &str, value: String, rule: String) -> ScenarioError {
    ScenarioError {
        file: sc.source.clone(),
        key: key.into(),
        value,
        rule: format!("{rule}; pass --allow-large to run it anyway"),
        line: None,
    }
}

/// The key that sets the step of the scenario's fixed-step integrator.
fn step_key(sc: &Scenario) -> &'static str {
    match (sc.model, sc.integrator.method) {
        (ModelKind::Rapier, _) => "rapier.dt",
        (_, Method::Rk4 { .. }) => "integrator.dt",
        _ => "integrator.max_step",
    }
}

/// Refuses a run above the limits (see the module docs); `what` says which
/// run ("the run", "grid point 7").
pub fn check(sc: &Scenario, e: &Estimate, what: &str) -> Result<(), ScenarioError> {
    let rate = format!("{}", sc.sample_rate);
    if e.samples > MAX_SAMPLES {
        return Err(refuse(
            sc,
            "output.sample_rate",
            rate,
            format!(
                "{what} would take {} samples ({} s at {} samples/s), above the limit of {}",
                count(e.samples),
                sc.duration,
                sc.sample_rate,
                limit(MAX_SAMPLES)
            ),
        ));
    }
    if let Some(n) = e.steps.filter(|n| *n > MAX_STEPS) {
        return Err(refuse(
            sc,
            step_key(sc),
            String::new(),
            format!(
                "{what} would take {} fixed steps over {} s, above the limit of {}",
                count(n),
                sc.duration,
                limit(MAX_STEPS)
            ),
        ));
    }
    if e.written_bytes() > MAX_BYTES {
        return Err(refuse(
            sc,
            "output.sample_rate",
            rate,
            format!(
                "{what} would write about {} (samples.csv {}, frames.csv {}, recording {}), above the limit of {}",
                bytes(e.written_bytes()),
                bytes(e.samples_bytes),
                bytes(e.frames_bytes),
                bytes(e.recording_bytes),
                bytes(MAX_BYTES)
            ),
        ));
    }
    if e.memory_bytes > MAX_BYTES {
        return Err(refuse(
            sc,
            "output.sample_rate",
            rate,
            format!(
                "{what} would hold about {} of samples in memory, above the limit of {}",
                bytes(e.memory_bytes),
                bytes(MAX_BYTES)
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::tests::{on_table_3_3, rom};
    use super::*;

    #[test]
    fn a_rom_default_is_far_below_the_limits() {
        let sc = on_table_3_3(&rom("[output]\nsample_rate = 200.0")).unwrap();
        let e = estimate(&sc, sc.frame_rate, true, true);
        assert!(check(&sc, &e, "the run").is_ok(), "{e:?}");
        assert_eq!(e.samples, 401.0);
        assert_eq!((e.frames, e.steps), (0.0, None));
    }

    #[test]
    fn a_huge_sample_rate_is_refused_naming_the_key() {
        let sc = on_table_3_3(&rom("[output]\nsample_rate = 1e9")).unwrap();
        let e = estimate(&sc, sc.frame_rate, false, false);
        let msg = check(&sc, &e, "the run").unwrap_err().to_string();
        assert!(
            msg.contains("t.toml") && msg.contains("output.sample_rate") && msg.contains("10^8"),
            "{msg}"
        );
        assert!(msg.contains("--allow-large"), "{msg}");
    }

    #[test]
    fn sizes_print_for_people() {
        assert_eq!(bytes(2e9), "2.0 GB");
        assert_eq!(bytes(1.5e6), "1.5 MB");
        assert_eq!(count(12001.0), "12001");
        assert_eq!(count(1e8), "1.00e8");
        assert_eq!(limit(1e8), "10^8");
    }
}
