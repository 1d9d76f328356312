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
