//! The `[drive]` table: exactly one of a constant speed, a constant torque,
//! a DC motor or a speed ramp, as the model allows, and beside a prescribed stator
//! speed a motor torque on the rotor (`rotor_torque`, eq. 4.3's `M_ext`).

use super::check::{Checker, ScenarioError};
use super::ModelKind;
use crate::model::drive::{rpm, Drive};
use serde::Deserialize;

/// The rule of `drive.speed_rpm` (and of `reduce --speed-rpm`, which
/// writes it).
pub const SPEED_RULE: super::check::Rule = super::check::Rule::Finite;

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawDrive {
    pub(super) speed_rpm: Option<f64>,
    pub(super) torque: Option<f64>,
    pub(super) ramp: Option<RawRamp>,
    pub(super) motor: Option<RawMotor>,
    pub(super) rotor_torque: Option<f64>,
}

/// `[drive] motor = { stall_torque = ..., no_load_rpm = ... }`: a DC motor's
/// torque-speed line at its voltage.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawMotor {
    pub(super) stall_torque: f64,
    pub(super) no_load_rpm: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRamp {
    pub(super) from_rpm: f64,
    pub(super) to_rpm: f64,
    pub(super) duration: f64,
}

/// Checks the `[drive]` table of a scenario of `model`: the drive, and the
/// motor torque on the rotor \[N m\] (0 when not given).
pub(super) fn parse(
    c: &Checker<'_>,
    d: &RawDrive,
    model: ModelKind,
) -> Result<(Drive, f64), ScenarioError> {
    let given: Vec<&str> = [
        ("speed_rpm", d.speed_rpm.is_some()),
        ("torque", d.torque.is_some()),
        ("ramp", d.ramp.is_some()),
        ("motor", d.motor.is_some()),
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
                "set exactly one of speed_rpm, torque, ramp, motor (given: {})",
                if given.is_empty() {
                    "none".into()
                } else {
                    given.join(", ")
                }
            ),
        ));
    }
    let drive = if let Some(s) = d.speed_rpm {
        Drive::constant_speed(rpm(c.number("drive.speed_rpm", s, SPEED_RULE)?))
    } else if let Some(tq) = d.torque {
        Drive::Torque(c.finite("drive.torque", tq)?)
    } else if let Some(m) = &d.motor {
        Drive::Motor {
            stall_torque: c.positive("drive.motor.stall_torque", m.stall_torque)?,
            no_load_speed: rpm(c.positive("drive.motor.no_load_rpm", m.no_load_rpm)?),
        }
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
            (format!("drive.{}", given[0]), format!("`{}` is torque driven: use `torque` or `motor` (or the speed-driven variant rom.liao3 / rom.exact3 / rom.tilt5)", model.name()))
        };
        return Err(c.err(&key, "", rule));
    }
    let rotor_torque = match d.rotor_torque {
        None => 0.0,
        Some(x) => rotor_torque(c, x, model)?,
    };
    Ok((drive, rotor_torque))
}

/// Checks `[drive] rotor_torque = x`: finite, and only beside the prescribed
/// stator speed of `rom.liao3` / `rom.exact3` / `rom.tilt5` (the other models are refused
/// with the reason).
fn rotor_torque(c: &Checker<'_>, x: f64, model: ModelKind) -> Result<f64, ScenarioError> {
    let x = c.finite("drive.rotor_torque", x)?;
    let why = match model {
        ModelKind::Liao3 | ModelKind::Exact3 | ModelKind::Tilt5 => None,
        ModelKind::Liao4 | ModelKind::Liao5 => {
            Some("its drive `torque` already works on the rotor (alpha)")
        }
        ModelKind::Melakhessou4 | ModelKind::Exact4 | ModelKind::Tilt6 => {
            Some("it is driven by `torque` on the stator and takes no second torque")
        }
        ModelKind::Rapier => Some("the rig takes no rotor torque from a scenario"),
    };
    if let Some(why) = why {
        return Err(c.err(
            "drive.rotor_torque",
            x,
            format!(
                "a motor torque on the rotor goes with a prescribed stator speed (rom.liao3, rom.exact3, rom.tilt5); `{}`: {why}",
                model.name()
            ),
        ));
    }
    Ok(x)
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

    #[test]
    fn a_rotor_torque_goes_with_a_prescribed_stator_speed() {
        let sc = on_table_3_3(&rom("")).unwrap();
        assert_eq!(sc.rotor_torque, 0.0, "none when not given");
        let liao3 = rom("")
            .replace("rom.liao4", "rom.liao3")
            .replace("torque = 0.02", "speed_rpm = 30.0");
        for model in ["rom.liao3", "rom.exact3"] {
            let text = format!("{liao3}rotor_torque = 0.0205\n").replace("rom.liao3", model);
            let sc = on_table_3_3(&text).unwrap();
            assert_eq!(sc.rotor_torque, 0.0205, "{model}");
            assert_eq!(sc.drive, Drive::constant_speed(rpm(30.0)), "{model}");
        }
        let e = refused(&format!("{liao3}rotor_torque = nan\n"));
        assert_eq!((e.key.as_str(), e.line), ("drive.rotor_torque", Some(9)));
        assert!(e.rule.contains("finite"), "{e}");
        for (model, why) in [
            ("rom.liao4", "already works on the rotor"),
            ("rom.liao5", "already works on the rotor"),
            ("rom.melakhessou4", "on the stator"),
            ("rom.exact4", "on the stator"),
        ] {
            let text = format!(
                "{}rotor_torque = 0.0205\n",
                rom("").replace("rom.liao4", model)
            );
            let e = refused(&text);
            assert_eq!(
                (e.key.as_str(), e.value.as_str(), e.line),
                ("drive.rotor_torque", "0.0205", Some(9)),
                "{model}"
            );
            assert!(
                e.rule.contains("prescribed stator speed") && e.rule.contains(model),
                "{e}"
            );
            assert!(e.rule.contains(why), "{e}");
        }
    }
}
