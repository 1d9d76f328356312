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

/// The rule of `output.frame_rate` (and of `run --frame-rate`).
pub const FRAME_RATE_RULE: super::check::Rule = super::check::Rule::Positive;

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
    let frame_rate = c.number(
        "output.frame_rate",
        o.frame_rate
            .unwrap_or(crate::sink::rerun::DEFAULT_FRAME_RATE),
        FRAME_RATE_RULE,
    )?;
    Ok((rerun, frame_rate))
}

#[cfg(test)]
mod tests {
    use super::super::tests::{on_table_3_3, refused, rom};
    use crate::sink::rerun::target::RerunTarget;

    #[test]
    fn output_keys() {
        let sc = on_table_3_3(&rom("")).unwrap();
        assert_eq!(
            (sc.sample_rate, sc.transient, sc.frame_rate),
            (200.0, 1.0, 60.0)
        );
        assert_eq!(sc.rerun, None);
        let sc = on_table_3_3(&rom(
            "[output]\nsample_rate = 50.0\ntransient = 0.5\nrerun = \"save\"\nframe_rate = 30.0",
        ))
        .unwrap();
        assert_eq!(
            (sc.sample_rate, sc.transient, sc.frame_rate),
            (50.0, 0.5, 30.0)
        );
        assert!(
            matches!(sc.rerun, Some(RerunTarget::Save(None))),
            "{:?}",
            sc.rerun
        );
        let e = refused(&rom("[output]\ntransient = 2.0"));
        assert_eq!(e.key, "output.transient");
        let e = refused(&rom("[output]\nsample_rate = 0.1"));
        assert!(e.rule.contains("less than one sample"), "{e}");
        let e = refused(&rom(
            "[output]\nsample_rate = 2000.0\n[integrator]\nmethod = \"rk4\"\ndt = 1e-3",
        ));
        assert!(e.rule.contains("rk4 with dt = 0.001"), "{e}");
        let e = refused(&rom("[output]\nrerun = \"tape\""));
        assert_eq!(e.key, "output.rerun");
        let e = refused(&rom("[output]\nframe_rate = 0.0"));
        assert_eq!(e.key, "output.frame_rate");
    }
}
