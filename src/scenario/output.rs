//! The `[output]` table: the sample rate, the statistics' transient, and
//! the recording a scenario asks for by default with its 3-D frame rate.

use super::check::{Checker, ScenarioError};
use crate::rom::simulate::Method;
use crate::sink::rerun::target::RerunTarget;
use serde::Deserialize;

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawOutput {
    pub(super) sample_rate: Option<f64>,
    pub(super) transient: Option<f64>,
    pub(super) rerun: Option<String>,
    pub(super) frame_rate: Option<f64>,
}

/// Checks the sample rate and the transient of the `[output]` table of a
/// run of `duration` \[s\] on the rig with step `rig_dt` or a ROM with `method`.
pub(super) fn parse(
    c: &Checker<'_>,
    o: &RawOutput,
    duration: f64,
    rig_dt: Option<f64>,
    method: Method,
) -> Result<(f64, f64), ScenarioError> {
    let sample_rate = c.positive("output.sample_rate", o.sample_rate.unwrap_or(200.0))?;
    if let Some(dt) = rig_dt {
        if sample_rate * dt > 1.0 + 1e-12 {
            return Err(c.err("output.sample_rate", sample_rate, format!("above what the integrator gives: the rig with dt = {dt} s yields at most {} samples/s", 1.0 / dt)));
        }
        if dt >= duration {
            return Err(c.err(
                "rapier.dt",
                dt,
                format!("must be shorter than the duration ({duration} s)"),
            ));
        }
    }
    if let Method::Rk4 { dt } = method {
        if sample_rate * dt > 1.0 + 1e-12 {
            return Err(c.err("output.sample_rate", sample_rate, format!("above what the integrator gives: rk4 with dt = {dt} s yields at most {} samples/s", 1.0 / dt)));
        }
    }
    if sample_rate * duration < 1.0 {
        return Err(c.err(
            "output.sample_rate",
            sample_rate,
            format!("gives less than one sample over the duration ({duration} s)"),
        ));
    }
    let transient = c.non_negative(
        "output.transient",
        o.transient.unwrap_or((0.5 * duration).min(10.0)),
    )?;
    if transient >= duration {
        return Err(c.err(
            "output.transient",
            transient,
            format!("must be shorter than the duration ({duration} s)"),
        ));
    }
    Ok((sample_rate, transient))
}

/// Checks the recording keys of the `[output]` table: the default
/// recording (`None`: not set) and the 3-D frames per simulated second.
pub(super) fn recording(
    c: &Checker<'_>,
    o: &RawOutput,
) -> Result<(Option<RerunTarget>, f64), ScenarioError> {
    let rerun = match &o.rerun {
        None => None,
        Some(v) => Some(
            v.parse::<RerunTarget>()
                .map_err(|rule| c.err("output.rerun", format!("\"{v}\""), rule))?,
        ),
    };
    let frame_rate = c.positive(
        "output.frame_rate",
        o.frame_rate
            .unwrap_or(crate::sink::rerun::DEFAULT_FRAME_RATE),
    )?;
    Ok((rerun, frame_rate))
}
