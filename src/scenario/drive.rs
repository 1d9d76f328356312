//! The `[drive]` table: exactly one of a constant speed, a constant torque
//! or a speed ramp, as the model allows.

use super::check::{Checker, ScenarioError};
use super::ModelKind;
use crate::model::drive::{rpm, Drive};
use serde::Deserialize;

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawDrive {
    pub(super) speed_rpm: Option<f64>,
    pub(super) torque: Option<f64>,
    pub(super) ramp: Option<RawRamp>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRamp {
    pub(super) from_rpm: f64,
    pub(super) to_rpm: f64,
    pub(super) duration: f64,
}

/// Checks the `[drive]` table of a scenario of `model`.
pub(super) fn parse(
    c: &Checker<'_>,
    d: &RawDrive,
    model: ModelKind,
) -> Result<Drive, ScenarioError> {
    let given: Vec<&str> = [
        ("speed_rpm", d.speed_rpm.is_some()),
        ("torque", d.torque.is_some()),
        ("ramp", d.ramp.is_some()),
    ]
    .iter()
    .filter(|(_, g)| *g)
    .map(|(n, _)| *n)
    .collect();
    if given.len() != 1 {
        let key = given
            .get(1)
            .map(|k| format!("drive.{k}"))
            .unwrap_or_else(|| "drive".into());
        return Err(c.err(
            &key,
            "",
            format!(
                "set exactly one of speed_rpm, torque, ramp (given: {})",
                if given.is_empty() {
                    "none".into()
                } else {
                    given.join(", ")
                }
            ),
        ));
    }
    let drive = if let Some(s) = d.speed_rpm {
        Drive::constant_speed(rpm(c.finite("drive.speed_rpm", s)?))
    } else if let Some(tq) = d.torque {
        Drive::Torque(c.finite("drive.torque", tq)?)
    } else {
        let rr = d.ramp.as_ref().expect("ramp given");
        Drive::Speed {
            omega0: rpm(c.finite("drive.ramp.from_rpm", rr.from_rpm)?),
            omega1: rpm(c.finite("drive.ramp.to_rpm", rr.to_rpm)?),
            ramp_time: c.positive("drive.ramp.duration", rr.duration)?,
        }
    };
    let speed_drive = matches!(drive, Drive::Speed { .. });
    if model != ModelKind::Rapier && model.speed_driven() != speed_drive {
        let (key, rule) = if model.speed_driven() {
            (
                format!("drive.{}", given[0]),
                format!(
                    "`{}` prescribes the stator speed: use `speed_rpm` or `ramp`",
                    model.name()
                ),
            )
        } else {
            (format!("drive.{}", given[0]), format!("`{}` is torque driven: use `torque` (or the speed-driven variant rom.liao3 / rom.exact3)", model.name()))
        };
        return Err(c.err(&key, "", rule));
    }
    Ok(drive)
}

#[cfg(test)]
mod tests {
    use super::super::tests::{on_table_3_3, refused, rom};
    use crate::model::drive::{rpm, Drive};

    #[test]
    fn exactly_one_drive_as_the_model_allows() {
        let e = refused(&rom("").replace("torque = 0.02", "torque = 0.02\nspeed_rpm = 50.0"));
        assert!(
            e.rule.contains("exactly one of speed_rpm, torque, ramp"),
            "{e}"
        );
        let e = refused(&rom("").replace("torque = 0.02", ""));
        assert!(e.rule.contains("given: none"), "{e}");
        let e = refused(&rom("").replace("torque = 0.02", "speed_rpm = 50.0"));
        assert!(e.rule.contains("torque driven"), "{e}");
        let liao3 = rom("").replace("rom.liao4", "rom.liao3");
        let e = refused(&liao3);
        assert!(e.rule.contains("prescribes the stator speed"), "{e}");
        let ramp = liao3.replace(
            "torque = 0.02",
            "ramp = { from_rpm = 30.0, to_rpm = 60.0, duration = 1.0 }",
        );
        let sc = on_table_3_3(&ramp).unwrap();
        assert_eq!(
            sc.drive,
            Drive::Speed {
                omega0: rpm(30.0),
                omega1: rpm(60.0),
                ramp_time: 1.0
            }
        );
        assert_eq!(
            sc.initial.theta_dot,
            rpm(30.0),
            "the drive's speed at t = 0"
        );
        let e = refused(&ramp.replace("duration = 1.0 }", "duration = 0.0 }"));
        assert_eq!(e.key, "drive.ramp.duration");
    }
}
