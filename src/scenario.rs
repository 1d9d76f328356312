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
//! ```

use crate::contact::{friction_pair, ContactLaw, FrictionLaw, FRICTION_PAIRS};
use crate::params::{table, RomParams, TABLES};
use crate::rom::engine::{Drive, Integrator, Method};
use crate::rom::PolarState;
use crate::sink::rerun::target::RerunTarget;
use serde::Deserialize;
use std::fmt;
use std::path::Path;

/// The schema version this build reads.
pub const SCHEMA: u32 = 1;

/// The embedded default scenario (`drillsim run` without a file).
pub const DEFAULT_SCENARIO: &str = include_str!("../scenarios/default.toml");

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
}

impl ModelKind {
    /// All models with their scenario names.
    pub const ALL: [(&'static str, ModelKind); 6] = [
        ("rom.melakhessou4", ModelKind::Melakhessou4),
        ("rom.liao4", ModelKind::Liao4),
        ("rom.liao3", ModelKind::Liao3),
        ("rom.liao5", ModelKind::Liao5),
        ("rom.exact4", ModelKind::Exact4),
        ("rom.exact3", ModelKind::Exact3),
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
    /// The recording this scenario asks for by default (`[output] rerun`;
    /// `None` when not set); a file name is relative to the run's folder.
    pub rerun: Option<RerunTarget>,
    /// 3-D frames per simulated second in a recording (`[output] frame_rate`).
    pub frame_rate: f64,
}

impl Scenario {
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
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRig {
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
    let base = match &r.table {
        Some(name) => table(name).map(|t| t.params).ok_or_else(|| {
            let names: Vec<_> = TABLES.iter().map(|t| t.name).collect();
            c.err(
                "rig.table",
                format!("\"{name}\""),
                format!("unknown table; shipped: {}", names.join(", ")),
            )
        })?,
        None => crate::params::TABLE_3_3.params,
    };
    let mut p = base;
    let set =
        |slot: &mut f64, key: &str, v: Option<f64>, strict: bool| -> Result<(), ScenarioError> {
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

    // Contact.
    let k = &raw.contact;
    let law_name = k.law.as_deref().unwrap_or("switch");
    let damping = match k.damping {
        Some(x) => c.non_negative("contact.damping", x)?,
        None => 0.0,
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
    if model.speed_driven() != speed_drive {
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

    // Initial state.
    let i = &raw.initial;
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
        rerun,
        frame_rate,
    })
}
