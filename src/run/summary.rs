//! What a run reports and its `summary.json`: the report, the settings the
//! run used, the conservation checks its statistics make, and the file's
//! text.

use crate::record::{Outcome, RunStats};
use crate::scenario::{ModelKind, Scenario};
use crate::sink::summary::{Statistics, SummaryAccumulator};
use serde::Serialize;

/// drillsim's version, as `summary.json` gives it (`drillsim_version`).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// What a run did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunReport {
    /// How it ended.
    pub outcome: Outcome,
    /// Integrator statistics.
    pub stats: RunStats,
    /// Wall-clock time of the integration \[s\].
    pub wall_time: f64,
    /// The multibody's final state (rig runs that completed), from which a
    /// quasi-static sweep goes on.
    #[serde(skip)]
    pub final_rig: Option<crate::multibody::RigState>,
}

/// The content of `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary<'a> {
    /// Scenario name.
    pub scenario: &'a str,
    /// Scenario source file.
    pub source: &'a str,
    /// FNV-1a hash of the scenario text.
    pub scenario_hash: String,
    /// Model name.
    pub model: &'static str,
    /// drillsim version.
    pub drillsim_version: &'static str,
    /// How the run went.
    pub run: &'a RunReport,
    /// Statistics after the transient.
    pub statistics: Option<Statistics>,
    /// The settings the run used.
    pub settings: Settings,
}

/// The settings echoed into the summary.
#[derive(Debug, Clone, Serialize)]
pub struct Settings {
    /// Lumped parameters.
    pub params: crate::model::params::RomParams,
    /// Contact law.
    pub contact: crate::model::contact::ContactLaw,
    /// Drive: `{"kind": "torque", "torque": N m}` or `{"kind": "speed",
    /// "omega0": rad/s, "omega1": rad/s, "ramp_time": s}`.
    pub drive: serde_json::Value,
    /// Integrator: `{"engine": "rom", "method": "dop853", "rtol", "atol",
    /// "max_step": s, "locate_events"}` (`"rk4"` with `"dt"`), or the rig's
    /// `{"engine": "rapier", "dt": s, ...RapierSettings, "rig": source}`.
    pub integrator: serde_json::Value,
    /// Simulated time \[s\].
    pub duration: f64,
    /// Samples per second.
    pub sample_rate: f64,
    /// Start of the statistics window \[s\].
    pub transient: f64,
}

impl Settings {
    /// The settings of a scenario.
    pub fn of(sc: &Scenario) -> Self {
        Settings {
            params: sc.params,
            contact: sc.law,
            drive: drive_json(&sc.drive),
            integrator: integrator_json(sc),
            duration: sc.duration,
            sample_rate: sc.sample_rate,
            transient: sc.transient,
        }
    }
}

/// The drive as JSON (see [`Settings::drive`]).
pub fn drive_json(d: &crate::model::drive::Drive) -> serde_json::Value {
    use crate::model::drive::Drive;
    match *d {
        Drive::Torque(t) => serde_json::json!({"kind": "torque", "torque": t}),
        Drive::Motor {
            stall_torque,
            no_load_speed,
        } => {
            serde_json::json!({"kind": "motor", "stall_torque": stall_torque, "no_load_speed": no_load_speed})
        }
        Drive::Speed {
            omega0,
            omega1,
            ramp_time,
        } => {
            serde_json::json!({"kind": "speed", "omega0": omega0, "omega1": omega1, "ramp_time": ramp_time})
        }
    }
}

/// The integrator as JSON (see [`Settings::integrator`]).
pub fn integrator_json(sc: &Scenario) -> serde_json::Value {
    use crate::rom::simulate::Method;
    match &sc.rig {
        Some(r) => {
            let mut v = serde_json::to_value(r.settings).unwrap_or_default();
            if let Some(o) = v.as_object_mut() {
                o.insert("engine".into(), "rapier".into());
                o.insert("rig".into(), r.source.clone().into());
            }
            v
        }
        None => {
            let le = sc.integrator.locate_events;
            match sc.integrator.method {
                Method::Dop853 {
                    rtol,
                    atol,
                    max_step,
                } => {
                    serde_json::json!({"engine": "rom", "method": "dop853", "rtol": rtol, "atol": atol, "max_step": max_step, "locate_events": le})
                }
                Method::Rk4 { dt } => {
                    serde_json::json!({"engine": "rom", "method": "rk4", "dt": dt, "locate_events": le})
                }
            }
        }
    }
}

/// Why a scenario does not conserve mechanical energy (`None`: it does,
/// unless its contact dissipates and the run touches the shell, see
/// [`contact_dissipates`]).
pub fn energy_not_conserved(sc: &Scenario) -> Option<String> {
    use crate::model::drive::Drive;
    let p = &sc.params;
    if sc.model == ModelKind::Rapier {
        return Some("the multibody engine (Rapier's implicit solver) dissipates by design".into());
    }
    match sc.drive {
        Drive::Speed { .. } => return Some("a speed drive does work on the stator".into()),
        Drive::Torque(t) if t != 0.0 => return Some("the drive torque does work".into()),
        Drive::Motor { .. } => return Some("the motor does work".into()),
        Drive::Torque(_) => {}
    }
    if p.c_r != 0.0 || p.c_t != 0.0 || p.c_tor != 0.0 {
        return Some("viscous damping (rig.c_r, c_t, c_tor)".into());
    }
    None
}

/// Whether contact with the shell dissipates (friction or contact damping).
pub fn contact_dissipates(sc: &Scenario) -> bool {
    sc.law.c_p != 0.0 || sc.law.friction.max_coefficient() != 0.0
}

/// The accumulator of a run's `summary.json` statistics, with the
/// scenario's conservation checks.
pub fn summary_accumulator(sc: &Scenario) -> SummaryAccumulator {
    SummaryAccumulator::new(sc.transient)
        .conservation(energy_not_conserved(sc), contact_dissipates(sc))
}

/// The text of `summary.json` for a finished run of `sc`.
pub fn summary_json(
    sc: &Scenario,
    report: &RunReport,
    stats: Option<Statistics>,
) -> serde_json::Result<String> {
    serde_json::to_string_pretty(&Summary {
        scenario: &sc.name,
        source: &sc.source,
        scenario_hash: sc.hash(),
        model: sc.model.name(),
        drillsim_version: VERSION,
        run: report,
        statistics: stats,
        settings: Settings::of(sc),
    })
}
