//! Scenario files: the TOML schema, parsing and validation.
//!
//! A scenario is parsed and checked once; everything downstream takes the
//! typed, valid [`Scenario`]. Every refusal names the file, the key, the value,
//! the rule broken and, where TOML gives one, the line ([`check`]).
//!
//! Two steps: [`parse`] only parses (TOML to typed values, every rule that
//! does not need the rig: a [`Parsed`] scenario, which names its rig in a
//! [`rig::RigRequest`]); the prepare step ([`crate::run::prepare`]) reads the
//! URDF, identifies a reduced-order model from it where asked, and calls
//! [`Parsed::finish`], which checks what depends on the rig and gives the
//! [`Scenario`]. One module per table: [`rig`] (with `[rapier]`),
//! [`contact`], [`drive`], [`initial`], [`integrator`], [`output`],
//! [`sweep`], each with the tests of its own keys and errors.
//!
//! ```toml
//! schema = 1
//! model = "rom.liao3"          # rom.melakhessou4 | rom.liao4 | rom.liao3 | rom.liao5 | rom.exact4 | rom.exact3 | rom.tilt6 | rom.tilt5
//! duration = 60.0              # s
//! [rig]                        # a shipped table and/or any parameter by its key
//! table = "table-3.3"
//! m_b = 0.028
//! [contact]
//! law = "switch"               # switch (default) | paper | regularized
//! pair = "rubber-aluminium"    # or mu_s / mu_k (switch), mu (paper, regularized)
//! [drive]
//! speed_rpm = 55.6             # or torque = 0.0205 (N m), or ramp = { from_rpm, to_rpm, duration }
//! rotor_torque = 0.0205        # N m on the rotor beside the stator speed (rom.liao3, rom.exact3; eq. 4.3)
//! [initial]
//! rho = 0.019                  # and theta, phi, alpha, psi and their rates *_dot
//! [integrator]
//! method = "dop853"            # dop853 (rtol, atol, max_step) | rk4 (dt)
//! [output]
//! sample_rate = 200.0          # Hz
//! transient = 10.0             # s ignored by the summary statistics
//! rerun = "save"               # record by default: off | save | save=FILE | spawn | connect | connect=URL
//! frame_rate = 60.0            # 3-D frames per simulated second in a recording
//! [sweep]                      # optional: a grid for `drillsim sweep` (see below)
//! mode = "independent"         # or "quasi-static" (run-up + run-down), "run-up"
//! drive.speed_rpm = { from = 10.0, to = 200.0, step = 5.0 }   # or count = 39, or a list
//! rig.m_b = [0.01, 0.03, 0.08] # any scenario key by its dotted path
//! contact.mu = [0.1, 0.3, 0.7] # switch law: mu_s = mu_k = mu
//! ```
//!
//!

pub mod budget;
pub mod check;
pub mod contact;
pub mod drive;
pub mod initial;
pub mod integrator;
pub mod name;
pub mod output;
pub mod rig;
pub mod sweep;

pub use check::ScenarioError;
pub use sweep::{Axis, AxisValue, SweepMode, SweepSpec, SPEED_KEY, SWEEP_TABLES};

use crate::model::contact::{ContactLaw, FrictionLaw};
use crate::model::drive::Drive;
use crate::model::params::RomParams;
use crate::multibody::RapierSettings;
use crate::rig::chain::Chain;
use crate::rom::simulate::Integrator;
use crate::rom::PolarState;
use crate::sink::rerun::target::RerunTarget;
use check::Checker;
use rig::{ResolvedRig, RigRequest};
use serde::Deserialize;
use std::path::Path;

/// The schema version this build reads.
pub const SCHEMA: u32 = 1;

/// The embedded default scenario (`drillsim run` without a file): the lab
/// rig in Rapier.
pub const DEFAULT_SCENARIO: &str = include_str!("../../scenarios/default.toml");

/// The reduced-order default (the ROM benchmark): the lab rig of Table 3.3 on
/// the 3-DOF model of Sec. 4.2.
pub const ROM_DEFAULT_SCENARIO: &str = include_str!("../../scenarios/rom-default.toml");

/// The reduced-order model a scenario runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelKind {
    /// Melakhessou et al.'s 4-DOF model (App. B).
    Melakhessou4,
    /// The dissertation's modified 4-DOF model (Sec. 3.1.2), torque drive.
    Liao4,
    /// The modified model with the stator speed prescribed (Sec. 4.2).
    Liao3,
    /// The 5-DOF model with tilt (Sec. 3.1.4).
    Liao5,
    /// The Cartesian model that cannot wind up, torque drive.
    Exact4,
    /// The Cartesian model with the stator speed prescribed.
    Exact3,
    /// The tilting-disc model (lateral position, two tilts, torsion), torque drive.
    Tilt6,
    /// The tilting-disc model with the stator speed prescribed.
    Tilt5,
    /// The multibody rig (URDF) in Rapier.
    Rapier,
}

impl ModelKind {
    /// All models with their scenario names.
    pub const ALL: [(&'static str, ModelKind); 9] = [
        ("rom.melakhessou4", ModelKind::Melakhessou4),
        ("rom.liao4", ModelKind::Liao4),
        ("rom.liao3", ModelKind::Liao3),
        ("rom.liao5", ModelKind::Liao5),
        ("rom.exact4", ModelKind::Exact4),
        ("rom.exact3", ModelKind::Exact3),
        ("rom.tilt6", ModelKind::Tilt6),
        ("rom.tilt5", ModelKind::Tilt5),
        ("rapier", ModelKind::Rapier),
    ];

    /// Scenario name.
    pub fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(_, k)| *k == self)
            .map(|(n, _)| *n)
            .unwrap_or("?")
    }

    /// Whether the model prescribes the stator speed (needs a speed drive).
    pub fn speed_driven(self) -> bool {
        matches!(
            self,
            ModelKind::Liao3 | ModelKind::Exact3 | ModelKind::Tilt5
        )
    }
}

/// A validated scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Where it came from.
    pub source: String,
    /// The scenario text as read.
    pub text: String,
    /// Name (from the file, or the file stem).
    pub name: String,
    /// The model.
    pub model: ModelKind,
    /// Lumped parameters.
    pub params: RomParams,
    /// The contact law.
    pub law: ContactLaw,
    /// The drive.
    pub drive: Drive,
    /// Motor torque on the rotor \[N m\] beside the prescribed stator speed of
    /// `rom.liao3` / `rom.exact3` (`[drive] rotor_torque`, eq. 4.3's `M_ext`);
    /// 0 when not given.
    pub rotor_torque: f64,
    /// Initial state in polar terms.
    pub initial: PolarState,
    /// Integrator settings.
    pub integrator: Integrator,
    /// Simulated time \[s\].
    pub duration: f64,
    /// Output samples per second.
    pub sample_rate: f64,
    /// Start of the statistics window \[s\].
    pub transient: f64,
    /// The multibody rig (`model = "rapier"` only).
    pub rig: Option<RigSetup>,
    /// The sweep grid, if the file has a `[sweep]` table.
    pub sweep: Option<SweepSpec>,
    /// The recording this scenario asks for by default (`[output] rerun`;
    /// `None` when not set); a file name is relative to the run's folder.
    pub rerun: Option<RerunTarget>,
    /// 3-D frames per simulated second in a recording (`[output] frame_rate`).
    pub frame_rate: f64,
}

/// The multibody rig of a `rapier` scenario: the discretized chain (from a
/// URDF file or the built-in lab rig), the integration settings, and the
/// initial displacement of the rotor.
#[derive(Debug, Clone, PartialEq)]
pub struct RigSetup {
    /// Where the rig came from (a URDF path, or `built-in lab rig`).
    pub source: String,
    /// The chain.
    pub chain: Chain,
    /// Fixed-step settings.
    pub settings: RapierSettings,
    /// Where the run starts instead of `[initial]`: the final state of a
    /// previous run of the same rig (a quasi-static sweep), if any.
    pub start: Option<Box<crate::multibody::RigState>>,
}

impl Scenario {
    /// The same scenario started from `state` instead of its `[initial]`
    /// table (a quasi-static sweep's next speed). Under a speed drive the
    /// stator rate is the drive's at t = 0; every other coordinate and rate,
    /// the rotor spin rate included, is taken from `state`.
    pub fn starting_from(&self, state: PolarState) -> Scenario {
        let mut sc = self.clone();
        sc.initial = state;
        if let Some(w) = sc.drive.speed(0.0) {
            sc.initial.theta_dot = w;
        }
        sc
    }

    /// The same rig scenario started from the multibody state `state` (a
    /// quasi-static sweep's next speed on the rig; see
    /// [`crate::multibody::RigSim::set_state`]). `None` for a ROM scenario.
    pub fn starting_from_rig(&self, state: crate::multibody::RigState) -> Option<Scenario> {
        let mut sc = self.clone();
        sc.rig.as_mut()?.start = Some(Box::new(state));
        Some(sc)
    }

    /// FNV-1a 64-bit hash of the scenario text, as 16 hex digits (the
    /// provenance of an output: which bytes it was run from).
    pub fn hash(&self) -> String {
        format!("{:016x}", fnv1a(self.text.as_bytes()))
    }

    /// FNV-1a 64-bit hash of the parsed scenario ([`parsed_hash`] of its
    /// text): the same for texts that differ only in comments, whitespace,
    /// key order or the spelling of a number (a sweep folder's identity).
    pub fn parsed_hash(&self) -> String {
        parsed_hash(&self.text)
    }

    /// The same scenario with `hz` 3-D frames per simulated second in a
    /// recording (`--frame-rate`), checked as `[output] frame_rate` is.
    pub fn with_frame_rate(&self, hz: f64) -> Result<Scenario, String> {
        if !(hz.is_finite() && hz > 0.0) {
            return Err(format!("frame rate {hz}: must be > 0"));
        }
        Ok(Scenario {
            frame_rate: hz,
            ..self.clone()
        })
    }

    /// The same scenario under another name (a sweep's grid point keeps the
    /// sweep's name).
    pub fn renamed(self, name: &str) -> Scenario {
        Scenario {
            name: name.to_string(),
            ..self
        }
    }

    /// What a sink may know of this scenario's run.
    pub fn info(&self) -> crate::record::RunInfo {
        crate::record::RunInfo {
            name: self.name.clone(),
            model: self.model.name(),
            source: self.source.clone(),
            hash: self.hash(),
            text: self.text.clone(),
            params: self.params,
            duration: self.duration,
        }
    }
}

/// FNV-1a 64-bit hash of a scenario text's canonical form (the TOML
/// document parsed and written back: tables sorted by key, no comments, one
/// spelling per value), as 16 hex digits; of the text itself if it does not
/// parse.
pub fn parsed_hash(text: &str) -> String {
    let canonical = toml::from_str::<toml::Table>(text)
        .ok()
        .and_then(|t| toml::to_string(&t).ok())
        .unwrap_or_else(|| text.to_string());
    format!("{:016x}", fnv1a(canonical.as_bytes()))
}

/// FNV-1a, 64 bit.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf29ce484222325u64, |h, b| {
        (h ^ *b as u64).wrapping_mul(0x100000001b3)
    })
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    schema: u32,
    name: Option<String>,
    model: String,
    duration: f64,
    #[serde(default)]
    rig: rig::RawRig,
    #[serde(default)]
    contact: contact::RawContact,
    drive: drive::RawDrive,
    #[serde(default)]
    initial: initial::RawInitial,
    #[serde(default)]
    integrator: integrator::RawIntegrator,
    #[serde(default)]
    output: output::RawOutput,
    rapier: Option<rig::RawRapier>,
    sweep: Option<toml::Table>,
}

/// A parsed scenario: every key read and checked that does not need the
/// rig; [`Parsed::finish`] completes it with the rig as read.
#[derive(Debug, Clone, PartialEq)]
pub struct Parsed {
    source: String,
    text: String,
    name: String,
    model: ModelKind,
    duration: f64,
    rig: RigRequest,
    friction: FrictionLaw,
    damping: Option<contact::ContactLoss>,
    drive: Drive,
    rotor_torque: f64,
    initial: initial::Initial,
    integrator: Integrator,
    sample_rate: f64,
    transient: f64,
    sweep: Option<SweepSpec>,
    rerun: Option<RerunTarget>,
    frame_rate: f64,
}

impl Parsed {
    /// The rig the scenario asks for.
    pub fn rig(&self) -> &RigRequest {
        &self.rig
    }

    /// The model the scenario runs.
    pub fn model(&self) -> ModelKind {
        self.model
    }

    /// Where the scenario came from (the file, or `<embedded default>`).
    pub fn source(&self) -> &str {
        &self.source
    }

    /// A refusal of `key` = `value` by `rule`, with the key's line.
    pub fn error(
        &self,
        key: &str,
        value: impl std::fmt::Display,
        rule: impl Into<String>,
    ) -> ScenarioError {
        Checker::new(&self.source, &self.text).err(key, value, rule)
    }

    /// The validated scenario on the rig as read (`rig`: the lumped
    /// parameters of a reduced-order model or the multibody's chain, before
    /// the `[rig]` overrides): applies the overrides and checks what depends
    /// on the rig.
    pub fn finish(self, rig: ResolvedRig) -> Result<Scenario, ScenarioError> {
        let c = Checker::new(&self.source, &self.text);
        let (params, mut rig) = rig::finish(&c, self.rig, rig)?;
        if matches!(self.model, ModelKind::Tilt6 | ModelKind::Tilt5) {
            crate::rom::tilt::TiltingDisc::new(params).map_err(|rule| {
                c.err("rig.clamp_compliance", params.tilt.clamp_compliance, rule)
            })?;
        }
        let damping = match self.damping {
            Some(contact::ContactLoss::Damping(x)) => {
                if let Some(r) = rig.as_mut() {
                    r.chain.shell.restitution = None;
                }
                x
            }
            // The rig sets the damping ratio from the restitution at each
            // step; the damper reported is the one-mode rotor's.
            Some(contact::ContactLoss::Restitution(e)) => {
                if let Some(r) = rig.as_mut() {
                    r.chain.shell.restitution = Some(e);
                }
                crate::model::contact::damping_for_restitution(e, params.k_p, params.lateral_mass())
            }
            None => rig.as_ref().map(|s| s.chain.shell.damping).unwrap_or(0.0),
        };
        let law = ContactLaw {
            k_p: params.k_p,
            c_p: damping,
            friction: self.friction,
        };
        let initial = initial::finish(&c, self.initial, &params, self.model)?;
        Ok(Scenario {
            source: self.source,
            text: self.text,
            name: self.name,
            model: self.model,
            params,
            law,
            drive: self.drive,
            rotor_torque: self.rotor_torque,
            initial,
            integrator: self.integrator,
            duration: self.duration,
            sample_rate: self.sample_rate,
            transient: self.transient,
            rig,
            sweep: self.sweep,
            rerun: self.rerun,
            frame_rate: self.frame_rate,
        })
    }
}

/// Reads and parses a scenario file (see [`parse`]).
pub fn read(path: &Path) -> Result<Parsed, ScenarioError> {
    let file = path.display().to_string();
    let text = crate::fsio::read_bounded(path, "a scenario").map_err(|rule| ScenarioError {
        file: file.clone(),
        key: String::new(),
        value: String::new(),
        rule,
        line: None,
    })?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scenario".into());
    parse(&text, &file, &stem)
}

/// Parses scenario text and checks every rule that does not need the rig;
/// `file` names it in errors, `stem` is the default name.
pub fn parse(text: &str, file: &str, stem: &str) -> Result<Parsed, ScenarioError> {
    let raw: RawScenario = toml::from_str(text).map_err(|e| check::toml_error(text, file, &e))?;
    let c = Checker::new(file, text);
    if raw.schema != SCHEMA {
        return Err(c.err(
            "schema",
            raw.schema,
            format!("this drillsim reads schema {SCHEMA}"),
        ));
    }
    let model = ModelKind::ALL
        .iter()
        .find(|(n, _)| *n == raw.model)
        .map(|(_, k)| *k)
        .ok_or_else(|| {
            let names: Vec<_> = ModelKind::ALL.iter().map(|(n, _)| *n).collect();
            c.err(
                "model",
                format!("\"{}\"", raw.model),
                format!("unknown model; known: {}", names.join(", ")),
            )
        })?;
    let duration = c.positive("duration", raw.duration)?;
    name::check_name(&c, raw.name.as_deref(), stem)?;
    let rig = rig::parse(&c, &raw.rig, raw.rapier.as_ref(), model)?;
    let (friction, damping) = contact::parse(&c, &raw.contact)?;
    let (drive, rotor_torque) = drive::parse(&c, &raw.drive, model)?;
    if model == ModelKind::Rapier && matches!(friction, FrictionLaw::Paper { .. }) {
        return Err(c.err(
            "contact.law",
            "\"paper\"",
            "the paper law is the reduced-order models' printed law; the rig takes switch or regularized",
        ));
    }
    let initial = initial::parse(&c, &raw.initial, model, &drive)?;
    let integrator = integrator::parse(&c, &raw.integrator, model, duration)?;
    let rig_dt = rig.settings().map(|s| s.dt);
    let (sample_rate, transient) =
        output::parse(&c, &raw.output, duration, rig_dt, integrator.method)?;
    let sweep = match &raw.sweep {
        Some(t) => Some(sweep::parse(&c, t)?),
        None => None,
    };
    let (rerun, frame_rate) = output::recording(&c, &raw.output)?;
    name::check_rerun_file(&c, rerun.as_ref(), raw.output.rerun.as_deref())?;
    Ok(Parsed {
        source: file.to_string(),
        text: text.to_string(),
        name: raw.name.unwrap_or_else(|| stem.to_string()),
        model,
        duration,
        rig,
        friction,
        damping,
        drive,
        rotor_torque,
        initial,
        integrator,
        sample_rate,
        transient,
        sweep,
        rerun,
        frame_rate,
    })
}

#[cfg(test)]
mod tests {
    //! Helpers for the tests of the table modules, and the two-step flow.
    use super::*;

    /// A valid torque-driven ROM scenario with `extra` appended (TOML tables
    /// after the top-level keys; `[drive]` and `[contact]` are given).
    pub(crate) fn rom(extra: &str) -> String {
        format!(
            "schema = 1\nmodel = \"rom.liao4\"\nduration = 2.0\n{extra}\n[contact]\npair = \"rubber-aluminium\"\n[drive]\ntorque = 0.02\n"
        )
    }

    /// The error of parsing `text` (it must be refused).
    pub(crate) fn refused(text: &str) -> ScenarioError {
        parse(text, "t.toml", "t").expect_err("refused")
    }

    /// A parsed ROM scenario finished on Table 3.3 (no file read).
    pub(crate) fn on_table_3_3(text: &str) -> Result<Scenario, ScenarioError> {
        let p = parse(text, "t.toml", "t")?;
        p.finish(ResolvedRig::Params(crate::model::params::TABLE_3_3.params))
    }

    #[test]
    fn parse_only_parses_and_finish_completes_on_the_rig_as_read() {
        let p = parse(&rom("[rig]\nurdf = \"no/such/file.urdf\""), "t.toml", "t").unwrap();
        // No file was read: the request names it.
        assert_eq!(
            p.rig(),
            &RigRequest::Rom {
                base: rig::RomBase::Urdf("no/such/file.urdf".into()),
                overrides: vec![]
            }
        );
        let mut params = crate::model::params::TABLE_3_2.params;
        params.k_p = 1.5e5;
        let sc = p.finish(ResolvedRig::Params(params)).unwrap();
        assert_eq!(sc.params, params);
        assert_eq!(sc.law.k_p, 1.5e5, "the law takes the rig's K_p");
        assert_eq!(
            sc.initial.rho, params.rho0,
            "rho defaults to the rig's rest position"
        );
    }

    #[test]
    fn top_level_keys_are_checked() {
        let e = refused(&rom("").replace("schema = 1", "schema = 2"));
        assert_eq!((e.key.as_str(), e.line), ("schema", Some(1)));
        let e = refused(&rom("").replace("rom.liao4", "rom.nope"));
        assert_eq!(e.key, "model");
        assert!(e.rule.contains("rom.exact3"), "{e}");
        let e = refused(&rom("").replace("duration = 2.0", "duration = 0.0"));
        assert_eq!(e.key, "duration");
        let e = refused(&rom("colour = 3"));
        assert!(e.rule.contains("unknown field"), "{e}");
    }
}
