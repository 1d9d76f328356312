//! The observations file (`docs/observations.toml`): the experiment's
//! observations with their roles, and the judging rule's two numbers.
//! Parsed and checked here; an error names the file, the observation, the
//! key, the value and the rule, as a calibration spec's do
//! ([`crate::calibrate::spec`]).

use serde::Deserialize;
use std::path::Path;

/// The schema this drillsim reads.
pub const SCHEMA: u32 = 1;

/// The phases an observation may name in `observed`.
pub const PHASES: [&str; 5] = [
    "centred",
    "contact",
    "bumping",
    "forward-whirl",
    "backward-whirl",
];

/// The roles an observation may have.
pub const ROLES: [&str; 2] = ["training", "held-out"];

/// How far two speeds may differ and still be the same grid speed \[rpm\].
pub const RPM_TOLERANCE: f64 = 1e-9;

/// The judging rule's numbers (`[rule]`).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Rule {
    /// A run is in contact when its `contact_fraction` is above this.
    pub in_contact_above: f64,
    /// A speed agrees when the share of its members showing the
    /// observation is above this (strictly).
    pub agree_above: f64,
}

/// One observation of the experiment.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Observation {
    /// Unique id (a-z, 0-9, `.`, `-`).
    pub id: String,
    /// The row's words (the table's first column).
    pub text: String,
    /// Figure(s) or section(s) of the dissertation.
    pub source: String,
    /// The friction pair judged (`contact.pair`).
    pub pair: String,
    /// The other reading of the pair where text and captions disagree.
    #[serde(default)]
    pub pair_alternative: Option<String>,
    /// Why there are two readings.
    #[serde(default)]
    pub pair_note: Option<String>,
    /// The unbalanced mass \[g\].
    pub imbalance_g: f64,
    /// The speeds the dissertation gives \[rpm\].
    pub lab_rpm: Vec<f64>,
    /// The grid speed each maps to \[rpm\].
    pub rpm: Vec<f64>,
    /// The phases seen, in order (judged on the last).
    #[serde(default)]
    pub observed: Vec<String>,
    /// Or a metric: a column of `runs.csv`.
    #[serde(default)]
    pub metric: Option<String>,
    /// The metric's observed value.
    #[serde(default)]
    pub target: Option<f64>,
    /// Its uncertainty: a run shows it when `|value - target| <= sigma`.
    #[serde(default)]
    pub sigma: Option<f64>,
    /// `training` or `held-out`.
    pub role: String,
    /// What the row rests on.
    #[serde(default)]
    pub note: Option<String>,
}

/// What a run must show for an observation.
#[derive(Debug, Clone, PartialEq)]
pub enum Criterion {
    /// Not in contact (`contact_fraction <= in_contact_above`).
    Centred,
    /// In contact (`contact_fraction > in_contact_above`).
    Contact,
    /// The phase (`bumping`, `forward-whirl`, `backward-whirl`) in the label.
    Phase(String),
    /// A metric within `sigma` of `target`.
    Metric {
        /// The `runs.csv` column.
        column: String,
        /// The observed value.
        target: f64,
        /// Its uncertainty.
        sigma: f64,
    },
}

impl Observation {
    /// What a run must show (the last phase of `observed`, or the metric);
    /// valid on a checked file.
    pub fn criterion(&self) -> Criterion {
        if let Some(column) = &self.metric {
            return Criterion::Metric {
                column: column.clone(),
                target: self.target.unwrap_or(f64::NAN),
                sigma: self.sigma.unwrap_or(f64::NAN),
            };
        }
        match self.observed.last().map(String::as_str) {
            Some("centred") => Criterion::Centred,
            Some("contact") => Criterion::Contact,
            Some(p) => Criterion::Phase(p.to_string()),
            None => Criterion::Centred,
        }
    }
}

/// An observations file, checked.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Observations {
    /// The file's schema ([`SCHEMA`]).
    pub schema: u32,
    /// The experiment's speeds \[rpm\]: every `rpm` is one of them.
    pub grid_rpm: Vec<f64>,
    /// The judging rule's numbers.
    pub rule: Rule,
    /// The observations, in the table's order.
    #[serde(rename = "observation")]
    pub observations: Vec<Observation>,
}

/// The metrics an observation may name (numeric columns of `runs.csv`).
pub use crate::calibrate::spec::METRICS;

fn is_pair(name: &str) -> bool {
    crate::model::contact::friction_pair(name).is_some()
}

fn pair_names() -> String {
    crate::model::contact::FRICTION_PAIRS
        .iter()
        .map(|p| p.name)
        .collect::<Vec<_>>()
        .join(", ")
}

fn list(v: &[f64]) -> String {
    let s: Vec<String> = v.iter().map(|x| x.to_string()).collect();
    format!("[{}]", s.join(", "))
}

impl Observations {
    /// Parses and checks the text of the file at `path`. Errors name the
    /// file and, for a rule broken, the observation, the key, the value and
    /// the rule.
    pub fn from_text(text: &str, path: &Path) -> Result<Observations, String> {
        let file = path.display();
        let obs: Observations = toml::from_str(text).map_err(|e| {
            let at = e
                .span()
                .map(|s| format!(" (line {})", text[..s.start].lines().count().max(1)))
                .unwrap_or_default();
            format!("{file}{at}: {}", e.message().trim())
        })?;
        obs.check().map_err(|e| format!("{file}: {e}"))?;
        Ok(obs)
    }

    /// The grid speed equal to `rpm`, if any.
    pub fn on_grid(&self, rpm: f64) -> Option<f64> {
        self.grid_rpm
            .iter()
            .copied()
            .find(|g| (g - rpm).abs() <= RPM_TOLERANCE)
    }

    /// The rules a file follows.
    pub fn check(&self) -> Result<(), String> {
        if self.schema != SCHEMA {
            return Err(format!(
                "`schema` = {}: this drillsim reads schema {SCHEMA}",
                self.schema
            ));
        }
        let g = &self.grid_rpm;
        if g.is_empty()
            || !g.iter().all(|x| x.is_finite() && *x > 0.0)
            || !g.windows(2).all(|w| w[0] < w[1])
        {
            return Err(format!(
                "`grid_rpm` = {}: the experiment's speeds, at least one, positive, finite and increasing",
                list(g)
            ));
        }
        let r = &self.rule;
        for (key, v) in [
            ("rule.in_contact_above", r.in_contact_above),
            ("rule.agree_above", r.agree_above),
        ] {
            if !(0.0..1.0).contains(&v) {
                return Err(format!("`{key}` = {v}: a fraction, 0 <= value < 1"));
            }
        }
        if self.observations.is_empty() {
            return Err("no [[observation]]: the file needs at least one".into());
        }
        for (n, o) in self.observations.iter().enumerate() {
            let at = format!(
                "observation {} (`{}`)",
                n + 1,
                crate::scenario::name::for_display(&o.id)
            );
            self.check_one(o).map_err(|e| format!("{at}: {e}"))?;
            if let Some(first) = self.observations[..n].iter().position(|p| p.id == o.id) {
                return Err(format!(
                    "{at}: `id` = \"{}\": ids are unique, and observation {} has it too",
                    o.id,
                    first + 1
                ));
            }
        }
        Ok(())
    }

    fn check_one(&self, o: &Observation) -> Result<(), String> {
        let shown = crate::scenario::name::for_display;
        let id_ok = |c: char| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '.' || c == '-';
        if o.id.is_empty() || o.id.len() > 64 || !o.id.chars().all(id_ok) {
            return Err(format!(
                "`id` = \"{}\": 1 to 64 of a-z, 0-9, `.` and `-`",
                shown(&o.id)
            ));
        }
        for (key, v) in [("text", &o.text), ("source", &o.source)] {
            if v.trim().is_empty() {
                return Err(format!("`{key}` is empty: say what and where"));
            }
        }
        if !is_pair(&o.pair) {
            return Err(format!(
                "`pair` = \"{}\": unknown friction pair (known: {})",
                shown(&o.pair),
                pair_names()
            ));
        }
        match (&o.pair_alternative, &o.pair_note) {
            (Some(a), Some(_)) if is_pair(a) && *a != o.pair => {}
            (Some(a), Some(_)) => {
                return Err(format!(
                    "`pair_alternative` = \"{}\": a friction pair other than `pair` (known: {})",
                    shown(a),
                    pair_names()
                ))
            }
            (Some(_), None) => {
                return Err(
                    "`pair_alternative` without `pair_note`: say why there are two readings".into(),
                )
            }
            (None, Some(_)) => {
                return Err("`pair_note` without `pair_alternative`: give the other reading".into())
            }
            (None, None) => {}
        }
        if !(o.imbalance_g.is_finite() && o.imbalance_g > 0.0) {
            return Err(format!(
                "`imbalance_g` = {}: the unbalanced mass in grams, positive",
                o.imbalance_g
            ));
        }
        self.check_speeds(o)?;
        self.check_observed(o)?;
        if !ROLES.contains(&o.role.as_str()) {
            return Err(format!(
                "`role` = \"{}\": one of {}",
                shown(&o.role),
                ROLES.join(", ")
            ));
        }
        Ok(())
    }

    fn check_speeds(&self, o: &Observation) -> Result<(), String> {
        if o.rpm.is_empty() || o.rpm.len() != o.lab_rpm.len() {
            return Err(format!(
                "`rpm` = {} and `lab_rpm` = {}: one grid speed per lab speed, at least one",
                list(&o.rpm),
                list(&o.lab_rpm)
            ));
        }
        for (k, (&rpm, &lab)) in o.rpm.iter().zip(&o.lab_rpm).enumerate() {
            if self.on_grid(rpm).is_none() {
                return Err(format!(
                    "`rpm` = {rpm}: not a speed of `grid_rpm` = {}",
                    list(&self.grid_rpm)
                ));
            }
            if !lab.is_finite() {
                return Err(format!("`lab_rpm` = {lab}: a finite speed"));
            }
            let nearest = self
                .grid_rpm
                .iter()
                .copied()
                .min_by(|a, b| (a - lab).abs().total_cmp(&(b - lab).abs()))
                .unwrap_or(rpm);
            if (nearest - rpm).abs() > RPM_TOLERANCE {
                return Err(format!(
                    "`rpm` = {rpm}: the grid speed of `lab_rpm` = {lab} is the nearest one, {nearest}"
                ));
            }
            if o.rpm[..k].iter().any(|&x| (x - rpm).abs() <= RPM_TOLERANCE) {
                return Err(format!("`rpm` = {rpm}: listed twice"));
            }
        }
        Ok(())
    }

    fn check_observed(&self, o: &Observation) -> Result<(), String> {
        let shown = crate::scenario::name::for_display;
        match (&o.metric, o.observed.is_empty()) {
            (None, true) => Err("neither `observed` (phases) nor `metric`: give one".into()),
            (Some(_), false) => Err("both `observed` and `metric`: give one".into()),
            (None, false) => {
                if let Some(p) = o.observed.iter().find(|p| !PHASES.contains(&p.as_str())) {
                    return Err(format!(
                        "`observed` = \"{}\": unknown phase (known: {})",
                        shown(p),
                        PHASES.join(", ")
                    ));
                }
                if o.target.is_some() || o.sigma.is_some() {
                    return Err("`target` and `sigma` belong to a `metric`".into());
                }
                Ok(())
            }
            (Some(m), true) => {
                if !METRICS.contains(&m.as_str()) {
                    return Err(format!(
                        "`metric` = \"{}\": unknown metric (known: {})",
                        shown(m),
                        METRICS.join(", ")
                    ));
                }
                match (o.target, o.sigma) {
                    (Some(t), Some(s)) if t.is_finite() && s.is_finite() && s > 0.0 => Ok(()),
                    (t, s) => Err(format!(
                        "`target` = {}, `sigma` = {}: a metric needs a finite target and sigma > 0",
                        t.map_or("(none)".into(), |x| x.to_string()),
                        s.map_or("(none)".into(), |x| x.to_string())
                    )),
                }
            }
        }
    }
}
