//! Scenario files: the TOML schema, parsing and validation.
//!
//! A scenario is parsed and checked once; everything downstream takes the
//! typed, valid [`Scenario`]. Every refusal names the file, the key, the value,
//! the rule broken and, where TOML gives one, the line.
//!
//! ```toml
//! schema = 1
//! model = "rom.liao3"          # rom.melakhessou4 | rom.liao4 | rom.liao3 | rom.liao5 | rom.exact4 | rom.exact3
//! duration = 60.0              # s
//! [rig]                        # a shipped table and/or any parameter by its key
//! table = "table-3.3"
//! m_b = 0.028
//! [contact]
//! law = "switch"               # switch (default) | paper | regularized
//! pair = "rubber-aluminium"    # or mu_s / mu_k (switch), mu (paper, regularized)
//! [drive]
//! speed_rpm = 55.6             # or torque = 0.0205 (N m), or ramp = { from_rpm, to_rpm, duration }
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
//! mode = "independent"         # or "quasi-static"
//! drive.speed_rpm = { from = 10.0, to = 200.0, step = 5.0 }   # or count = 39, or a list
//! rig.m_b = [0.01, 0.03, 0.08] # any scenario key by its dotted path
//! contact.mu = [0.1, 0.3, 0.7] # switch law: mu_s = mu_k = mu
//! ```
//!
//! ## The `[sweep]` table
//!
//! Every key other than `mode` is a dotted path to a scenario key in one of the
//! tables `rig`, `contact`, `drive`, `initial`, `integrator`, `output` (for
//! example `rig.k_r`, `initial.rho`, `contact.pair`), and its value is the
//! list of values to take (`[0.01, 0.03]`, `["rubber-rubber", ...]`) or a range
//! `{ from, to, step }` / `{ from, to, count }` (both ends included; `step`
//! non-zero and heading from `from` to `to`; `count >= 1`). Two keys have a
//! meaning beyond their path: `contact.mu` under the `switch` law sets
//! `mu_s = mu_k = mu`, and `contact.pair` replaces any `mu`, `mu_s`, `mu_k`;
//! `drive.speed_rpm` replaces any `torque` or `ramp`. The grid is the
//! Cartesian product of the axes. `mode = "quasi-static"` needs a
//! `drive.speed_rpm` axis: for each combination of the other axes the speeds
//! run up and then down, each run starting from the final state of the one
//! before. This module checks the table's shape; every grid point is then
//! checked as a whole scenario by [`crate::sweep::grid`].

use crate::contact::{friction_pair, ContactLaw, FrictionLaw, FRICTION_PAIRS};
use crate::params::{table, RomParams, TABLES};
use crate::rapier::RapierSettings;
use crate::rig::chain::Chain;
use crate::rig::Rig;
use crate::rom::engine::{Drive, Integrator, Method};
use crate::rom::PolarState;
use crate::sink::rerun::target::RerunTarget;
use serde::Deserialize;
use std::fmt;
use std::path::Path;

/// The schema version this build reads.
pub const SCHEMA: u32 = 1;

/// The embedded default scenario (`drillsim run` without a file): the lab
/// rig in Rapier.
pub const DEFAULT_SCENARIO: &str = include_str!("../scenarios/default.toml");

/// The reduced-order default (the ROM benchmark): the lab rig of Table 3.3 on
/// the 3-DOF model of Sec. 4.2.
pub const ROM_DEFAULT_SCENARIO: &str = include_str!("../scenarios/rom-default.toml");

/// The embedded lab-rig URDF (`models/lab-rig.urdf`), used when a scenario
/// names that file and it is not on disk (an installed binary).
pub const LAB_RIG_URDF: &str = include_str!("../models/lab-rig.urdf");

/// A refused scenario: where, what, and which rule.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioError {
    /// The file (or `<embedded default>`).
    pub file: String,
    /// The key, as a dotted path (`rig.m_b`).
    pub key: String,
    /// The offending value as written (empty when the key is missing).
    pub value: String,
    /// The rule broken, in words.
    pub rule: String,
    /// The 1-based line, where known.
    pub line: Option<usize>,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(l) => write!(f, "{}:{}: ", self.file, l)?,
            None => write!(f, "{}: ", self.file)?,
        }
        if self.key.is_empty() {
            write!(f, "{}", self.rule)
        } else if self.value.is_empty() {
            write!(f, "key `{}`: {}", self.key, self.rule)
        } else {
            write!(f, "key `{}` = {}: {}", self.key, self.value, self.rule)
        }
    }
}

impl std::error::Error for ScenarioError {}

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
    /// The multibody rig (URDF) in Rapier.
    Rapier,
}

impl ModelKind {
    /// All models with their scenario names.
    pub const ALL: [(&'static str, ModelKind); 7] = [
        ("rom.melakhessou4", ModelKind::Melakhessou4),
        ("rom.liao4", ModelKind::Liao4),
        ("rom.liao3", ModelKind::Liao3),
        ("rom.liao5", ModelKind::Liao5),
        ("rom.exact4", ModelKind::Exact4),
        ("rom.exact3", ModelKind::Exact3),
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
        matches!(self, ModelKind::Liao3 | ModelKind::Exact3)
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
    pub start: Option<Box<crate::rapier::RigState>>,
}

/// How the runs of a sweep start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SweepMode {
    /// Every grid point starts from the scenario's initial state.
    Independent,
    /// Run-up then run-down in drive speed, each run starting from the final
    /// state of the previous one (hysteresis shows).
    QuasiStatic,
}

/// One value of a sweep axis.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(untagged)]
pub enum AxisValue {
    /// A number.
    Number(f64),
    /// A name (friction pair, law, method, ...).
    Text(String),
}

impl fmt::Display for AxisValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AxisValue::Number(x) => write!(f, "{x}"),
            AxisValue::Text(t) => write!(f, "{t}"),
        }
    }
}

/// One axis of a sweep grid.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Axis {
    /// Dotted scenario key (`rig.m_b`, `drive.speed_rpm`).
    pub key: String,
    /// The values, in order.
    pub values: Vec<AxisValue>,
    /// 1-based line of the axis in the scenario file, where known.
    pub line: Option<usize>,
}

/// The `[sweep]` table: mode and axes (the speed axis, if any, last).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SweepSpec {
    /// Independent runs or a quasi-static run-up/run-down.
    pub mode: SweepMode,
    /// The axes; the grid is their Cartesian product, the last varying fastest.
    pub axes: Vec<Axis>,
}

/// The sweep key of the drive speed.
pub const SPEED_KEY: &str = "drive.speed_rpm";

/// The scenario tables whose keys a sweep may vary.
pub const SWEEP_TABLES: [&str; 6] = ["rig", "contact", "drive", "initial", "integrator", "output"];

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
    /// [`crate::rapier::RigSim::set_state`]). `None` for a ROM scenario.
    pub fn starting_from_rig(&self, state: crate::rapier::RigState) -> Option<Scenario> {
        let mut sc = self.clone();
        sc.rig.as_mut()?.start = Some(Box::new(state));
        Some(sc)
    }

    /// FNV-1a 64-bit hash of the scenario text, as 16 hex digits.
    pub fn hash(&self) -> String {
        format!("{:016x}", fnv1a(self.text.as_bytes()))
    }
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
    rig: RawRig,
    #[serde(default)]
    contact: RawContact,
    drive: RawDrive,
    #[serde(default)]
    initial: RawInitial,
    #[serde(default)]
    integrator: RawIntegrator,
    #[serde(default)]
    output: RawOutput,
    rapier: Option<RawRapier>,
    sweep: Option<toml::Table>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRapier {
    dt: Option<f64>,
    substeps: Option<usize>,
    pgs_iterations: Option<usize>,
    stick_speed: Option<f64>,
    gravity: Option<bool>,
    contact_numerical_damping: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRig {
    urdf: Option<String>,
    segments: Option<usize>,
    table: Option<String>,
    m: Option<f64>,
    m_b: Option<f64>,
    e: Option<f64>,
    i1: Option<f64>,
    i2: Option<f64>,
    i3: Option<f64>,
    k_r: Option<f64>,
    k_t: Option<f64>,
    k_tor: Option<f64>,
    k_p: Option<f64>,
    shell_diameter: Option<f64>,
    rotor_diameter: Option<f64>,
    rho0: Option<f64>,
    c_r: Option<f64>,
    c_t: Option<f64>,
    c_tor: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawContact {
    law: Option<String>,
    pair: Option<String>,
    mu: Option<f64>,
    mu_s: Option<f64>,
    mu_k: Option<f64>,
    v_eps: Option<f64>,
    v_zero: Option<f64>,
    damping: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDrive {
    speed_rpm: Option<f64>,
    torque: Option<f64>,
    ramp: Option<RawRamp>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRamp {
    from_rpm: f64,
    to_rpm: f64,
    duration: f64,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawInitial {
    rho: Option<f64>,
    theta: Option<f64>,
    phi: Option<f64>,
    alpha: Option<f64>,
    psi: Option<f64>,
    rho_dot: Option<f64>,
    theta_dot: Option<f64>,
    phi_dot: Option<f64>,
    alpha_dot: Option<f64>,
    psi_dot: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawIntegrator {
    method: Option<String>,
    rtol: Option<f64>,
    atol: Option<f64>,
    max_step: Option<f64>,
    dt: Option<f64>,
    locate_events: Option<bool>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOutput {
    sample_rate: Option<f64>,
    transient: Option<f64>,
    rerun: Option<String>,
    frame_rate: Option<f64>,
}

/// Revolutions per minute to rad/s.
pub fn rpm(x: f64) -> f64 {
    x * std::f64::consts::TAU / 60.0
}

struct Checker<'a> {
    file: &'a str,
    text: &'a str,
    doc: Option<toml::Spanned<toml::de::DeTable<'a>>>,
}

impl<'a> Checker<'a> {
    fn line_of(&self, key: &str) -> Option<usize> {
        let doc = self.doc.as_ref()?;
        let mut parts = key.split('.');
        let first = parts.next()?;
        let mut span = None;
        let mut cur: Option<&toml::de::DeValue<'a>> = None;
        for (k, v) in doc.get_ref().iter() {
            if k.get_ref().as_ref() == first {
                span = Some(v.span());
                cur = Some(v.get_ref());
            }
        }
        for p in parts {
            let v = cur?.get(p)?;
            span = Some(v.span());
            cur = Some(v.get_ref());
        }
        span.map(|s| {
            self.text[..s.start.min(self.text.len())]
                .matches('\n')
                .count()
                + 1
        })
    }

    fn err(&self, key: &str, value: impl fmt::Display, rule: impl Into<String>) -> ScenarioError {
        ScenarioError {
            file: self.file.to_string(),
            key: key.to_string(),
            value: value.to_string(),
            rule: rule.into(),
            line: self.line_of(key),
        }
    }

    fn positive(&self, key: &str, x: f64) -> Result<f64, ScenarioError> {
        if x.is_finite() && x > 0.0 {
            Ok(x)
        } else {
            Err(self.err(key, x, "must be a finite number > 0"))
        }
    }

    fn non_negative(&self, key: &str, x: f64) -> Result<f64, ScenarioError> {
        if x.is_finite() && x >= 0.0 {
            Ok(x)
        } else {
            Err(self.err(key, x, "must be a finite number >= 0"))
        }
    }

    fn finite(&self, key: &str, x: f64) -> Result<f64, ScenarioError> {
        if x.is_finite() {
            Ok(x)
        } else {
            Err(self.err(key, x, "must be a finite number"))
        }
    }
}

/// The dotted key whose value spans byte `pos` of the document.
fn key_at(text: &str, pos: usize) -> Option<String> {
    fn walk(prefix: &str, table: &toml::de::DeTable<'_>, pos: usize) -> Option<String> {
        for (k, v) in table.iter() {
            let key = if prefix.is_empty() {
                k.get_ref().to_string()
            } else {
                format!("{prefix}.{}", k.get_ref())
            };
            let span = v.span();
            if let toml::de::DeValue::Table(t) = v.get_ref() {
                if let Some(found) = walk(&key, t, pos) {
                    return Some(found);
                }
            } else if span.start <= pos && pos < span.end.max(span.start + 1) {
                return Some(key);
            }
        }
        None
    }
    let doc = toml::de::DeTable::parse(text).ok()?;
    walk("", doc.get_ref(), pos)
}

/// Reads and validates a scenario file.
pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
        file: file.clone(),
        key: String::new(),
        value: String::new(),
        rule: format!("cannot read the file: {e}"),
        line: None,
    })?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scenario".into());
    parse(&text, &file, &stem)
}

/// The embedded default scenario.
pub fn default_scenario() -> Scenario {
    parse(DEFAULT_SCENARIO, "<embedded default>", "default")
        .expect("the embedded default scenario is valid")
}

/// The embedded reduced-order default scenario.
pub fn rom_default_scenario() -> Scenario {
    parse(
        ROM_DEFAULT_SCENARIO,
        "<embedded rom default>",
        "rom-default",
    )
    .expect("the embedded rom default scenario is valid")
}

/// Parses and validates scenario text; `file` names it in errors, `stem` is the default name.
pub fn parse(text: &str, file: &str, stem: &str) -> Result<Scenario, ScenarioError> {
    let raw: RawScenario = toml::from_str(text).map_err(|e| {
        let line = e
            .span()
            .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
        let msg = e.message().trim().to_string();
        let key = msg
            .split('`')
            .nth(1)
            .filter(|_| msg.starts_with("unknown field") || msg.starts_with("missing field"))
            .unwrap_or("")
            .to_string();
        let key = if key.is_empty() {
            e.span()
                .and_then(|sp| key_at(text, sp.start))
                .unwrap_or_default()
        } else {
            key
        };
        let value = e
            .span()
            .map(|sp| {
                text[sp.start.min(text.len())..sp.end.min(text.len())]
                    .trim()
                    .to_string()
            })
            .unwrap_or_default();
        let value = if value.contains('\n') || value.len() > 60 {
            String::new()
        } else {
            value
        };
        ScenarioError {
            file: file.to_string(),
            key,
            value,
            rule: msg,
            line,
        }
    })?;
    let c = Checker {
        file,
        text,
        doc: toml::de::DeTable::parse(text).ok(),
    };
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

    // Rig.
    let r = &raw.rig;
    let mut rig_setup = None;
    let p = if model == ModelKind::Rapier {
        let (setup, p) = rapier_rig(&c, &raw, file)?;
        rig_setup = Some(setup);
        p
    } else {
        // A ROM of a URDF rig: its parameters identified from the
        // multibody model (`drillsim reduce`), then the overrides below.
        let from_urdf = match &r.urdf {
            Some(u) => {
                if r.table.is_some() {
                    return Err(c.err(
                        "rig.table",
                        "",
                        "give either `urdf` (parameters identified from the rig) or `table`, not both",
                    ));
                }
                let (_, chain) = read_urdf(&c, u, file)?;
                Some(crate::reduce::identify(&chain).params)
            }
            None => None,
        };
        if let Some(n) = r.segments {
            return Err(c.err(
                "rig.segments",
                n,
                "rod segments are a setting of model = \"rapier\"",
            ));
        }
        if raw.rapier.is_some() {
            return Err(c.err("rapier", "", "the [rapier] table is for model = \"rapier\""));
        }
        let base = match (&r.table, from_urdf) {
            (_, Some(p)) => p,
            (Some(name), None) => table(name).map(|t| t.params).ok_or_else(|| {
                let names: Vec<_> = TABLES.iter().map(|t| t.name).collect();
                c.err(
                    "rig.table",
                    format!("\"{name}\""),
                    format!("unknown table; shipped: {}", names.join(", ")),
                )
            })?,
            (None, None) => crate::params::TABLE_3_3.params,
        };
        let mut p = base;
        let set = |slot: &mut f64,
                   key: &str,
                   v: Option<f64>,
                   strict: bool|
         -> Result<(), ScenarioError> {
            if let Some(x) = v {
                *slot = if strict {
                    c.positive(key, x)?
                } else {
                    c.non_negative(key, x)?
                };
            }
            Ok(())
        };
        set(&mut p.m, "rig.m", r.m, true)?;
        set(&mut p.m_b, "rig.m_b", r.m_b, false)?;
        set(&mut p.e, "rig.e", r.e, false)?;
        set(&mut p.i1, "rig.i1", r.i1, true)?;
        set(&mut p.i2, "rig.i2", r.i2, true)?;
        set(&mut p.i3, "rig.i3", r.i3, true)?;
        set(&mut p.k_r, "rig.k_r", r.k_r, true)?;
        set(&mut p.k_t, "rig.k_t", r.k_t, true)?;
        set(&mut p.k_tor, "rig.k_tor", r.k_tor, true)?;
        set(&mut p.k_p, "rig.k_p", r.k_p, true)?;
        set(
            &mut p.shell_diameter,
            "rig.shell_diameter",
            r.shell_diameter,
            true,
        )?;
        set(
            &mut p.rotor_diameter,
            "rig.rotor_diameter",
            r.rotor_diameter,
            true,
        )?;
        set(&mut p.rho0, "rig.rho0", r.rho0, false)?;
        set(&mut p.c_r, "rig.c_r", r.c_r, false)?;
        set(&mut p.c_t, "rig.c_t", r.c_t, false)?;
        set(&mut p.c_tor, "rig.c_tor", r.c_tor, false)?;
        if p.rotor_diameter >= p.shell_diameter {
            let key = if r.rotor_diameter.is_some() {
                "rig.rotor_diameter"
            } else {
                "rig.shell_diameter"
            };
            return Err(c.err(
                key,
                if key == "rig.rotor_diameter" {
                    p.rotor_diameter
                } else {
                    p.shell_diameter
                },
                format!(
                "the rotor (d = {} m) must be smaller than the shell's inner diameter (D = {} m)",
                p.rotor_diameter, p.shell_diameter
            ),
            ));
        }
        if p.e > p.rotor_radius() {
            return Err(c.err(
                "rig.e",
                p.e,
                format!(
                    "the unbalanced mass must sit on the rotor: e <= d/2 = {} m",
                    p.rotor_radius()
                ),
            ));
        }
        if p.rho0 >= 0.5 * p.shell_diameter {
            return Err(c.err(
                "rig.rho0",
                p.rho0,
                format!(
                    "the rest position must be inside the shell: rho0 < D/2 = {} m",
                    0.5 * p.shell_diameter
                ),
            ));
        }

        p
    };

    // Contact.
    let k = &raw.contact;
    let law_name = k.law.as_deref().unwrap_or("switch");
    let damping = match k.damping {
        Some(x) => c.non_negative("contact.damping", x)?,
        None => rig_setup
            .as_ref()
            .map(|s| s.chain.shell.damping)
            .unwrap_or(0.0),
    };
    let pair = match &k.pair {
        Some(name) => Some(friction_pair(name).ok_or_else(|| {
            let names: Vec<_> = FRICTION_PAIRS.iter().map(|p| p.name).collect();
            c.err(
                "contact.pair",
                format!("\"{name}\""),
                format!("unknown friction pair; known: {}", names.join(", ")),
            )
        })?),
        None => None,
    };
    let only = |allowed: &[&str]| -> Result<(), ScenarioError> {
        for (key, given) in [
            ("mu", k.mu.is_some()),
            ("mu_s", k.mu_s.is_some()),
            ("mu_k", k.mu_k.is_some()),
            ("v_eps", k.v_eps.is_some()),
            ("v_zero", k.v_zero.is_some()),
        ] {
            if given && !allowed.contains(&key) {
                return Err(c.err(
                    &format!("contact.{key}"),
                    "",
                    format!(
                        "not a parameter of the `{law_name}` law (it takes {})",
                        allowed.join(", ")
                    ),
                ));
            }
        }
        Ok(())
    };
    let mu_or_pair = |key: &str| -> Result<f64, ScenarioError> {
        match (k.mu, pair) {
            (Some(_), Some(_)) => Err(c.err(
                "contact.mu",
                k.mu.unwrap(),
                "give either `mu` or `pair`, not both",
            )),
            (Some(mu), None) => c.non_negative(key, mu),
            (None, Some(p)) => Ok(p.mu_k),
            (None, None) => Err(c.err(key, "", "missing: give `mu` or a friction `pair`")),
        }
    };
    let friction = match law_name {
        "switch" => {
            only(&["mu_s", "mu_k"])?;
            let (mu_s, mu_k) = match (k.mu_s, k.mu_k, pair) {
                (Some(s), Some(kk), None) => (
                    c.non_negative("contact.mu_s", s)?,
                    c.non_negative("contact.mu_k", kk)?,
                ),
                (None, None, Some(p)) => (p.mu_s, p.mu_k),
                (_, _, Some(_)) => {
                    return Err(c.err(
                        "contact.pair",
                        "",
                        "give either `pair` or `mu_s` and `mu_k`, not both",
                    ))
                }
                _ => {
                    return Err(c.err(
                        "contact.mu_s",
                        "",
                        "the switch law needs `mu_s` and `mu_k` (or a `pair`)",
                    ))
                }
            };
            if mu_s < mu_k {
                return Err(c.err(
                    "contact.mu_s",
                    mu_s,
                    format!(
                        "the static coefficient must be at least the kinetic one (mu_k = {mu_k})"
                    ),
                ));
            }
            FrictionLaw::Switch { mu_s, mu_k }
        }
        "paper" => {
            only(&["mu", "v_zero"])?;
            let mu = mu_or_pair("contact.mu")?;
            let v_zero = match k.v_zero {
                Some(x) => c.non_negative("contact.v_zero", x)?,
                None => 0.0,
            };
            FrictionLaw::Paper { mu, v_zero }
        }
        "regularized" => {
            only(&["mu", "v_eps"])?;
            let mu = mu_or_pair("contact.mu")?;
            let v_eps = c.positive("contact.v_eps", k.v_eps.unwrap_or(1e-3))?;
            FrictionLaw::Regularized { mu, v_eps }
        }
        other => {
            return Err(c.err(
                "contact.law",
                format!("\"{other}\""),
                "unknown law; known: switch, paper, regularized",
            ))
        }
    };
    let law = ContactLaw {
        k_p: p.k_p,
        c_p: damping,
        friction,
    };

    // Drive.
    let d = &raw.drive;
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

    if model == ModelKind::Rapier && matches!(friction, FrictionLaw::Paper { .. }) {
        return Err(c.err(
            "contact.law",
            "\"paper\"",
            "the paper law is the reduced-order models' printed law; the rig takes switch or regularized",
        ));
    }

    // Initial state.
    let i = &raw.initial;
    if model == ModelKind::Rapier {
        for (key, given) in [
            ("theta", i.theta.is_some()),
            ("alpha", i.alpha.is_some()),
            ("psi", i.psi.is_some()),
            ("rho_dot", i.rho_dot.is_some()),
            ("theta_dot", i.theta_dot.is_some()),
            ("phi_dot", i.phi_dot.is_some()),
            ("alpha_dot", i.alpha_dot.is_some()),
            ("psi_dot", i.psi_dot.is_some()),
        ] {
            if given {
                return Err(c.err(
                    &format!("initial.{key}"),
                    "",
                    "the rig starts at rest in a bent shape: give only `rho` and `phi` (the rotor centre's polar position)",
                ));
            }
        }
    }
    let g = |key: &str, v: Option<f64>, default: f64| -> Result<f64, ScenarioError> {
        match v {
            Some(x) => c.finite(key, x),
            None => Ok(default),
        }
    };
    let rho = match i.rho {
        Some(x) => c.non_negative("initial.rho", x)?,
        None => p.rho0,
    };
    if rho - p.clearance() > p.clearance() {
        return Err(c.err(
            "initial.rho",
            rho,
            format!(
                "starts deeper in the shell than the clearance (delta = {} m)",
                p.clearance()
            ),
        ));
    }
    if (model == ModelKind::Exact3 || model == ModelKind::Exact4) && rho == 0.0 {
        return Err(c.err(
            "initial.rho",
            rho,
            "the Cartesian models need rho > 0 to define the whirl angle at t = 0",
        ));
    }
    let omega0 = drive.speed(0.0);
    if let (Some(w), Some(td)) = (omega0, i.theta_dot) {
        if (td - w).abs() > 1e-12 * w.abs().max(1.0) {
            return Err(c.err(
                "initial.theta_dot",
                td,
                format!("the speed drive prescribes theta_dot(0) = {w} rad/s; leave it out"),
            ));
        }
    }
    if (i.psi.is_some_and(|x| x != 0.0) || i.psi_dot.is_some_and(|x| x != 0.0))
        && model != ModelKind::Liao5
    {
        return Err(c.err(
            "initial.psi",
            i.psi.unwrap_or(0.0),
            format!("`{}` has no tilt coordinate", model.name()),
        ));
    }
    let theta_dot = omega0.unwrap_or(g("initial.theta_dot", i.theta_dot, 0.0)?);
    let initial = PolarState {
        rho,
        theta: g("initial.theta", i.theta, 0.0)?,
        phi: g("initial.phi", i.phi, 0.0)?,
        alpha: g("initial.alpha", i.alpha, 0.0)?,
        psi: g("initial.psi", i.psi, 0.0)?,
        rho_dot: g("initial.rho_dot", i.rho_dot, 0.0)?,
        theta_dot,
        phi_dot: g("initial.phi_dot", i.phi_dot, 0.0)?,
        alpha_dot: g("initial.alpha_dot", i.alpha_dot, theta_dot)?,
        psi_dot: g("initial.psi_dot", i.psi_dot, 0.0)?,
    };

    // Integrator and output.
    let it = &raw.integrator;
    if model == ModelKind::Rapier
        && (it.method.is_some()
            || it.rtol.is_some()
            || it.atol.is_some()
            || it.max_step.is_some()
            || it.dt.is_some()
            || it.locate_events.is_some())
    {
        return Err(c.err(
            "integrator",
            "",
            "the rig's fixed-step settings are in the [rapier] table (dt, substeps, pgs_iterations)",
        ));
    }
    let method_name = it.method.as_deref().unwrap_or("dop853");
    let method = match method_name {
        "dop853" => {
            if let Some(dt) = it.dt {
                return Err(c.err(
                    "integrator.dt",
                    dt,
                    "`dt` is for method = \"rk4\"; dop853 takes rtol, atol, max_step",
                ));
            }
            Method::Dop853 {
                rtol: c.positive("integrator.rtol", it.rtol.unwrap_or(1e-8))?,
                atol: c.positive("integrator.atol", it.atol.unwrap_or(1e-10))?,
                max_step: c.non_negative("integrator.max_step", it.max_step.unwrap_or(0.0))?,
            }
        }
        "rk4" => {
            for (key, v) in [
                ("rtol", it.rtol),
                ("atol", it.atol),
                ("max_step", it.max_step),
            ] {
                if let Some(x) = v {
                    return Err(c.err(
                        &format!("integrator.{key}"),
                        x,
                        "not a setting of the fixed-step rk4 method (it takes dt)",
                    ));
                }
            }
            let dt = c.positive("integrator.dt", it.dt.unwrap_or(1e-4))?;
            if dt >= duration {
                return Err(c.err(
                    "integrator.dt",
                    dt,
                    format!("must be shorter than the duration ({duration} s)"),
                ));
            }
            Method::Rk4 { dt }
        }
        other => {
            return Err(c.err(
                "integrator.method",
                format!("\"{other}\""),
                "unknown method; known: dop853, rk4",
            ))
        }
    };
    let integrator = Integrator {
        method,
        locate_events: it.locate_events.unwrap_or(true),
    };
    let o = &raw.output;
    let sample_rate = c.positive("output.sample_rate", o.sample_rate.unwrap_or(200.0))?;
    if let Some(rs) = &rig_setup {
        let dt = rs.settings.dt;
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
    let sweep = match &raw.sweep {
        Some(t) => Some(sweep_spec(&c, t)?),
        None => None,
    };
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
    Ok(Scenario {
        source: file.to_string(),
        text: text.to_string(),
        name: raw.name.unwrap_or_else(|| stem.to_string()),
        model,
        params: p,
        law,
        drive,
        initial,
        integrator,
        duration,
        sample_rate,
        transient,
        rig: rig_setup,
        sweep,
        rerun,
        frame_rate,
    })
}

/// Reads the URDF a scenario names: the path as given (relative to the
/// current folder), else beside the scenario; `models/lab-rig.urdf` is also
/// built in. Returns where it came from and the chain.
fn read_urdf(c: &Checker<'_>, u: &str, file: &str) -> Result<(String, Chain), ScenarioError> {
    let refused = |e: crate::rig::urdf::UrdfError| {
        c.err("rig.urdf", format!("\"{u}\""), format!("refused: {e}"))
    };
    let given = Path::new(u);
    let beside = Path::new(file).parent().map(|d| d.join(u));
    let path = if given.is_absolute() || given.exists() {
        given.to_path_buf()
    } else {
        match beside {
            Some(b) if b.exists() => b,
            _ if u == "models/lab-rig.urdf" => {
                let name = "<embedded models/lab-rig.urdf>";
                let chain = crate::rig::urdf::read_str(LAB_RIG_URDF, name).map_err(refused)?;
                return Ok((name.into(), chain));
            }
            _ => {
                return Err(c.err(
                    "rig.urdf",
                    format!("\"{u}\""),
                    "no such file (looked in the current folder and beside the scenario)",
                ))
            }
        }
    };
    let chain = crate::rig::urdf::read(&path).map_err(refused)?;
    Ok((path.display().to_string(), chain))
}

/// The multibody rig of a `rapier` scenario and its lumped parameters.
fn rapier_rig(
    c: &Checker<'_>,
    raw: &RawScenario,
    file: &str,
) -> Result<(RigSetup, RomParams), ScenarioError> {
    let r = &raw.rig;
    for (key, given) in [
        ("table", r.table.is_some()),
        ("m", r.m.is_some()),
        ("i1", r.i1.is_some()),
        ("i2", r.i2.is_some()),
        ("i3", r.i3.is_some()),
        ("k_r", r.k_r.is_some()),
        ("k_t", r.k_t.is_some()),
        ("k_tor", r.k_tor.is_some()),
        ("shell_diameter", r.shell_diameter.is_some()),
        ("rotor_diameter", r.rotor_diameter.is_some()),
        ("c_r", r.c_r.is_some()),
        ("c_t", r.c_t.is_some()),
        ("c_tor", r.c_tor.is_some()),
    ] {
        if given {
            return Err(c.err(
                &format!("rig.{key}"),
                "",
                "not a parameter of the multibody rig: it comes from the URDF (write one with `drillsim model RIG.toml`); the rig takes urdf, segments, m_b, e, rho0, k_p",
            ));
        }
    }
    let (source, chain) = match &r.urdf {
        Some(u) => {
            if r.segments.is_some() || r.rho0.is_some() {
                return Err(c.err(
                    if r.segments.is_some() { "rig.segments" } else { "rig.rho0" },
                    "",
                    "the URDF fixes the rod's discretization and shape; write a new one with `drillsim model`",
                ));
            }
            read_urdf(c, u, file)?
        }
        None => {
            let mut rig = Rig::lab();
            if let Some(n) = r.segments {
                rig.rod.segments = n;
            }
            if let Some(x) = r.rho0 {
                rig.rod.rho0 = c.non_negative("rig.rho0", x)?;
            }
            if let Err((key, value, rule)) = rig.validate() {
                let key = match key.as_str() {
                    "rod.segments" => "rig.segments".to_string(),
                    "rod.rho0" => "rig.rho0".to_string(),
                    k => format!("rig.{k}"),
                };
                return Err(c.err(&key, value, rule));
            }
            (
                "built-in lab rig".to_string(),
                crate::rig::urdf::chain_of(&rig),
            )
        }
    };
    finish_rapier(c, raw, source, chain)
}

/// Overrides and settings of a rapier scenario, once its chain is read.
fn finish_rapier(
    c: &Checker<'_>,
    raw: &RawScenario,
    source: String,
    mut chain: Chain,
) -> Result<(RigSetup, RomParams), ScenarioError> {
    let r = &raw.rig;
    if r.m_b.is_some() || r.e.is_some() {
        let (m0, e0) = {
            let p = chain.rom_params();
            (p.m_b, p.e)
        };
        let m_b = match r.m_b {
            Some(x) => c.non_negative("rig.m_b", x)?,
            None => m0,
        };
        let e = match r.e {
            Some(x) => c.non_negative("rig.e", x)?,
            None => e0,
        };
        if e > chain.rotor.radius {
            return Err(c.err(
                "rig.e",
                e,
                format!(
                    "the unbalanced mass must sit on the rotor: e <= d/2 = {} m",
                    chain.rotor.radius
                ),
            ));
        }
        chain
            .set_imbalance(m_b, e)
            .ok_or_else(|| c.err("rig.m_b", m_b, "the URDF has no `imbalance` link to change"))?;
    }
    if let Some(k) = r.k_p {
        chain.shell.stiffness = c.positive("rig.k_p", k)?;
    }
    let d = RapierSettings::default();
    let rr = raw.rapier.as_ref();
    let get = |f: fn(&RawRapier) -> Option<f64>| rr.and_then(f);
    let settings = RapierSettings {
        dt: c.positive("rapier.dt", get(|x| x.dt).unwrap_or(d.dt))?,
        substeps: rr.and_then(|x| x.substeps).unwrap_or(d.substeps),
        pgs_iterations: rr
            .and_then(|x| x.pgs_iterations)
            .unwrap_or(d.pgs_iterations),
        stick_speed: c.positive(
            "rapier.stick_speed",
            get(|x| x.stick_speed).unwrap_or(d.stick_speed),
        )?,
        gravity: rr.and_then(|x| x.gravity).unwrap_or(d.gravity),
        frame_rate: d.frame_rate,
        contact_numerical_damping: get(|x| x.contact_numerical_damping)
            .unwrap_or(d.contact_numerical_damping),
    };
    let x = settings.contact_numerical_damping;
    if !(x > 0.0 && x <= 1.0) {
        return Err(c.err(
            "rapier.contact_numerical_damping",
            x,
            "must be in (0, 1]: the fraction of backward Euler's contact damping kept",
        ));
    }
    for (key, n) in [
        ("rapier.substeps", settings.substeps),
        ("rapier.pgs_iterations", settings.pgs_iterations),
    ] {
        if n == 0 || n > 64 {
            return Err(c.err(key, n, "must be an integer from 1 to 64"));
        }
    }
    if settings.dt > 1e-3 {
        return Err(c.err(
            "rapier.dt",
            settings.dt,
            "too long for the contact: an impact lasts about 5 ms; use dt <= 1e-3 s (1e-4 s recommended)",
        ));
    }
    let p = chain.rom_params();
    Ok((
        RigSetup {
            source,
            chain,
            settings,
            start: None,
        },
        p,
    ))
}

fn sweep_spec(c: &Checker<'_>, t: &toml::Table) -> Result<SweepSpec, ScenarioError> {
    let mut mode = SweepMode::Independent;
    let mut axes = Vec::new();
    for (k, v) in t {
        let key = format!("sweep.{k}");
        if k == "mode" {
            mode = match v.as_str() {
                Some("independent") => SweepMode::Independent,
                Some("quasi-static") => SweepMode::QuasiStatic,
                _ => {
                    return Err(c.err(
                        &key,
                        v,
                        "unknown sweep mode; known: independent, quasi-static",
                    ))
                }
            };
            continue;
        }
        let Some(table) = v.as_table().filter(|_| SWEEP_TABLES.contains(&k.as_str())) else {
            return Err(c.err(
                &key,
                "",
                format!(
                    "names no parameter: sweep keys are `mode` or dotted scenario keys in {}",
                    SWEEP_TABLES.join(", ")
                ),
            ));
        };
        for (sub, val) in table {
            let key = format!("sweep.{k}.{sub}");
            let values = axis_values(c, &key, val)?;
            axes.push(Axis {
                key: format!("{k}.{sub}"),
                values,
                line: c.line_of(&key),
            });
        }
    }
    if axes.is_empty() {
        return Err(c.err("sweep", "", "the sweep has no axis"));
    }
    // The speed axis varies fastest (it is the chain of a quasi-static sweep).
    axes.sort_by_key(|a| a.key == SPEED_KEY);
    if mode == SweepMode::QuasiStatic && !axes.iter().any(|a| a.key == SPEED_KEY) {
        return Err(c.err(
            "sweep.mode",
            "\"quasi-static\"",
            format!("a quasi-static sweep needs a `{SPEED_KEY}` axis"),
        ));
    }
    Ok(SweepSpec { mode, axes })
}

fn axis_values(
    c: &Checker<'_>,
    key: &str,
    v: &toml::Value,
) -> Result<Vec<AxisValue>, ScenarioError> {
    let num = |x: &toml::Value| -> Option<f64> {
        x.as_float().or_else(|| x.as_integer().map(|i| i as f64))
    };
    match v {
        toml::Value::Array(a) => {
            if a.is_empty() {
                return Err(c.err(key, "[]", "empty list: give at least one value"));
            }
            a.iter()
                .map(|x| match (num(x), x.as_str()) {
                    (Some(f), _) if f.is_finite() => Ok(AxisValue::Number(f)),
                    (_, Some(s)) => Ok(AxisValue::Text(s.to_string())),
                    _ => Err(c.err(key, x, "list values must be finite numbers or strings")),
                })
                .collect()
        }
        toml::Value::Table(t) => {
            for k in t.keys() {
                if !["from", "to", "step", "count"].contains(&k.as_str()) {
                    return Err(c.err(
                        &format!("{key}.{k}"),
                        "",
                        "unknown range key; a range is { from, to, step } or { from, to, count }",
                    ));
                }
            }
            let get = |name: &str| -> Result<Option<f64>, ScenarioError> {
                match t.get(name) {
                    None => Ok(None),
                    Some(x) => match num(x) {
                        Some(f) if f.is_finite() => Ok(Some(f)),
                        _ => Err(c.err(&format!("{key}.{name}"), x, "must be a finite number")),
                    },
                }
            };
            let (Some(from), Some(to)) = (get("from")?, get("to")?) else {
                return Err(c.err(key, "", "a range needs `from` and `to`"));
            };
            match (get("step")?, get("count")?) {
                (Some(step), None) => {
                    if step == 0.0 {
                        return Err(c.err(
                            &format!("{key}.step"),
                            step,
                            "the step must not be zero",
                        ));
                    }
                    if (to - from) * step < 0.0 {
                        return Err(c.err(
                            key,
                            "",
                            format!("empty range: a step of {step} never goes from {from} to {to}"),
                        ));
                    }
                    let n = ((to - from) / step + 1e-9).floor() as usize + 1;
                    if n > 1_000_000 {
                        return Err(c.err(&format!("{key}.step"), step, "more than 10^6 values"));
                    }
                    Ok((0..n)
                        .map(|i| AxisValue::Number(from + i as f64 * step))
                        .collect())
                }
                (None, Some(count)) => {
                    if count < 1.0 || count.fract() != 0.0 || count > 1e6 {
                        return Err(c.err(
                            &format!("{key}.count"),
                            count,
                            "must be a whole number from 1 to 10^6",
                        ));
                    }
                    let n = count as usize;
                    if n == 1 && from != to {
                        return Err(c.err(
                            &format!("{key}.count"),
                            count,
                            "count = 1 needs from = to",
                        ));
                    }
                    Ok((0..n)
                        .map(|i| {
                            AxisValue::Number(if n == 1 {
                                from
                            } else {
                                from + (to - from) * i as f64 / (n - 1) as f64
                            })
                        })
                        .collect())
                }
                _ => Err(c.err(key, "", "a range needs exactly one of `step` or `count`")),
            }
        }
        other => Err(c.err(
            key,
            other,
            "an axis is a list of values or a range { from, to, step | count }",
        )),
    }
}
