//! The calibration spec file: the rig file whose parameters are free, each
//! free parameter with its physical bounds and grid, and the training
//! observations (a scenario, a metric of its run, the target and its
//! uncertainty).
//!
//! ```toml
//! name = "lab-rig-clamp"
//! rig = "../models/lab-rig-nominal.toml"          # relative to the spec file
//! [[parameter]]
//! key = "support.bending_stiffness"       # a rig-file key
//! min = 20.0
//! max = 400.0
//! count = 7
//! scale = "log"                           # or "linear" (the default)
//! [[observation]]
//! name = "orbit at 37.5 rpm without contact (Fig. 2.9b)"
//! scenario = "calib-37.5rpm.toml"         # a rapier scenario; its rig is replaced
//! metric = "rho_mean"                     # a column of runs.csv
//! target = 0.010
//! sigma = 0.002
//! side = "equal"                          # or "below", "above" (a bound)
//! ```

use serde::Deserialize;
use std::path::{Path, PathBuf};

/// What the calibrated rig's name adds to the spec's name.
pub const RIG_SUFFIX: &str = "-calibrated";

/// The largest grid a spec may ask for (points = product of the counts).
pub const MAX_POINTS: usize = 4096;

/// A free parameter of the rig.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Parameter {
    /// The rig-file key (`table.field`, e.g. `support.bending_stiffness`).
    pub key: String,
    /// Lower bound (physical).
    pub min: f64,
    /// Upper bound (physical).
    pub max: f64,
    /// Grid points from `min` to `max` (at least 2).
    pub count: usize,
    /// `linear` (the default) or `log` spacing.
    #[serde(default)]
    pub scale: Scale,
}

/// The spacing of a parameter's grid.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scale {
    /// Evenly spaced values.
    #[default]
    Linear,
    /// Evenly spaced logarithms (bounds > 0).
    Log,
}

impl Parameter {
    /// The grid values, `min` to `max`.
    pub fn values(&self) -> Vec<f64> {
        (0..self.count)
            .map(|i| {
                let f = i as f64 / (self.count - 1) as f64;
                match self.scale {
                    Scale::Linear => self.min + f * (self.max - self.min),
                    Scale::Log => (self.min.ln() + f * (self.max.ln() - self.min.ln())).exp(),
                }
            })
            .collect()
    }
}

/// A training observation.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Observation {
    /// What was observed (and where: the figure or section).
    pub name: String,
    /// The scenario that reproduces the observation's protocol, relative to
    /// the spec file (a `rapier` scenario: its rig is replaced by each
    /// candidate's).
    pub scenario: PathBuf,
    /// The metric of its run (a column of `runs.csv`: `rho_mean`,
    /// `rho_max`, `contact_fraction`, ...).
    pub metric: String,
    /// The observed value.
    pub target: f64,
    /// Its uncertainty (one standard deviation), > 0.
    pub sigma: f64,
    /// `equal` (the default: the metric should equal `target`), `below`
    /// (an upper bound: only a metric above `target` counts) or `above` (a
    /// lower bound), for observations that bracket a value.
    #[serde(default)]
    pub side: Side,
}

/// Which side of an observation's target counts against a candidate.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// Both: `(metric - target) / sigma`.
    #[default]
    Equal,
    /// An upper bound: `max(0, metric - target) / sigma`.
    Below,
    /// A lower bound: `max(0, target - metric) / sigma`.
    Above,
}

impl Observation {
    /// The residual of `metric` in units of sigma (NaN if the metric is).
    pub fn residual(&self, metric: f64) -> f64 {
        let r = (metric - self.target) / self.sigma;
        match self.side {
            _ if r.is_nan() => r,
            Side::Equal => r,
            Side::Below => r.max(0.0),
            Side::Above => r.min(0.0),
        }
    }
}

/// A calibration spec, checked.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// Name (the output folder's default).
    pub name: String,
    /// The rig file (TOML) whose parameters are free, relative to the spec.
    pub rig: PathBuf,
    /// The free parameters.
    #[serde(rename = "parameter")]
    pub parameters: Vec<Parameter>,
    /// The training observations.
    #[serde(rename = "observation")]
    pub observations: Vec<Observation>,
}

/// The metrics an observation may name (the numeric columns of `runs.csv`).
pub const METRICS: [&str; 11] = [
    "rho_max",
    "rho_min",
    "rho_mean",
    "contact_fraction",
    "stick_fraction",
    "whirl_over_drive",
    "whirl_over_spin",
    "normal_peak_hz",
    "tangential_peak_hz",
    "drive_hz",
    "spin_hz",
];

impl Spec {
    /// Parses and checks the text of the spec file at `path`; paths in it
    /// become relative to the working folder. Errors name the file, the
    /// entry and the rule.
    pub fn from_text(text: &str, path: &Path) -> Result<Spec, String> {
        let file = path.display();
        let mut spec: Spec = toml::from_str(text).map_err(|e| {
            let at = e
                .span()
                .map(|s| format!(" (line {})", text[..s.start].lines().count().max(1)))
                .unwrap_or_default();
            format!("{file}{at}: {}", e.message().trim())
        })?;
        let dir = path.parent().unwrap_or(Path::new(""));
        spec.rig = dir.join(&spec.rig);
        for o in &mut spec.observations {
            o.scenario = dir.join(&o.scenario);
        }
        spec.check().map_err(|e| format!("{file}: {e}"))?;
        Ok(spec)
    }

    /// The rules a spec follows.
    pub fn check(&self) -> Result<(), String> {
        // The name becomes the default folder (`out/calibrate/NAME`) and the
        // calibrated rig's files (`NAME-calibrated.toml`, `.urdf`): one
        // path component, as every name that becomes a path.
        crate::scenario::name::check(&self.name).map_err(|rule| {
            format!(
                "`name` = {}: {rule}",
                crate::scenario::name::shown(&self.name)
            )
        })?;
        // With the suffix `-calibrated` the rig's name must still be a name.
        let rig = format!("{}{RIG_SUFFIX}", self.name);
        crate::scenario::name::check(&rig).map_err(|rule| {
            format!(
                "`name` = {}: the calibrated rig `{rig}` is no name ({rule}); shorten `name` to at most {} characters",
                crate::scenario::name::shown(&self.name),
                crate::scenario::name::MAX_LEN - RIG_SUFFIX.len()
            )
        })?;
        if self.parameters.is_empty() || self.observations.is_empty() {
            return Err("a spec needs at least one [[parameter]] and one [[observation]]".into());
        }
        let mut points = 1usize;
        let shown = crate::scenario::name::for_display;
        for (n, p) in self.parameters.iter().enumerate() {
            let k = &shown(&p.key);
            if let Some(first) = self.parameters[..n].iter().position(|q| q.key == p.key) {
                return Err(format!(
                    "parameter `{k}` is free twice ([[parameter]] {} and {}): each rig-file key may be one free parameter only; remove one",
                    first + 1,
                    n + 1
                ));
            }
            let parts: Vec<&str> = p.key.split('.').collect();
            let word = |s: &&str| {
                !s.is_empty()
                    && s.len() <= 64
                    && s.chars()
                        .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
            };
            if parts.len() != 2 || !parts.iter().all(word) {
                return Err(format!(
                    "parameter `{k}`: a rig-file key is `table.field`, each 1 to 64 of a-z, 0-9 and `_` (e.g. `support.bending_stiffness`)"
                ));
            }
            if !(p.min.is_finite() && p.max.is_finite() && p.min < p.max) {
                return Err(format!(
                    "parameter `{k}`: min < max, both finite (min = {}, max = {})",
                    p.min, p.max
                ));
            }
            if p.scale == Scale::Log && p.min <= 0.0 {
                return Err(format!(
                    "parameter `{k}`: a log scale needs min > 0 (min = {})",
                    p.min
                ));
            }
            if p.count < 2 {
                return Err(format!(
                    "parameter `{k}`: count = {} must be at least 2",
                    p.count
                ));
            }
            points = points.saturating_mul(p.count);
        }
        if points > MAX_POINTS {
            return Err(format!(
                "the grid has {points} points; at most {MAX_POINTS}"
            ));
        }
        for o in &self.observations {
            let name = shown(&o.name);
            if !METRICS.contains(&o.metric.as_str()) {
                return Err(format!(
                    "observation \"{name}\": unknown metric `{}` (known: {})",
                    shown(&o.metric),
                    METRICS.join(", ")
                ));
            }
            if !(o.target.is_finite() && o.sigma.is_finite() && o.sigma > 0.0) {
                return Err(format!(
                    "observation \"{name}\": target finite and sigma > 0 (target = {}, sigma = {})",
                    o.target, o.sigma
                ));
            }
        }
        Ok(())
    }

    /// Every grid point: one value per parameter, the first parameter
    /// varying slowest.
    pub fn points(&self) -> Vec<Vec<f64>> {
        let mut out = vec![Vec::new()];
        for p in &self.parameters {
            let vals = p.values();
            out = out
                .into_iter()
                .flat_map(|pt| {
                    vals.iter().map(move |v| {
                        let mut q = pt.clone();
                        q.push(*v);
                        q
                    })
                })
                .collect();
        }
        out
    }
}
