//! The grid of a sweep: its points, each a whole scenario checked before any run.
//!
//! A point is the base scenario's TOML document with the `[sweep]` table
//! removed and one value of every axis written into its key, parsed again by
//! [`crate::run::load_text`]: every rule of a scenario file holds at every
//! grid point, and a value that breaks one is refused naming the sweep key.
//! The engine does not matter here: any model the scenario schema knows runs.

use crate::run::load_text as parse;
use crate::scenario::{AxisValue, Scenario, ScenarioError, SweepMode, SweepSpec, SPEED_KEY};

/// Which way a quasi-static chain is going.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Branch {
    /// An independent run.
    None,
    /// Run-up (speed increasing through the axis' order).
    Up,
    /// Run-down (back through the axis in reverse).
    Down,
}

impl Branch {
    /// `""`, `up`, `down` (the `runs.csv` column).
    pub fn name(self) -> &'static str {
        match self {
            Branch::None => "",
            Branch::Up => "up",
            Branch::Down => "down",
        }
    }
}

/// One grid point.
#[derive(Debug, Clone)]
pub struct Point {
    /// Position in the grid (the `runs.csv` row order).
    pub index: usize,
    /// The value of every axis, in the spec's axis order.
    pub values: Vec<AxisValue>,
    /// Quasi-static branch.
    pub branch: Branch,
    /// Chain this point belongs to (quasi-static: one chain per combination
    /// of the non-speed axes; independent: every point is its own chain).
    pub chain: usize,
    /// The point's scenario.
    pub scenario: Scenario,
}

/// The expanded grid.
#[derive(Debug, Clone)]
pub struct Grid {
    /// The spec.
    pub spec: SweepSpec,
    /// All points, in index order; the points of a chain are consecutive and in run order.
    pub points: Vec<Point>,
}

impl Grid {
    /// Number of chains.
    pub fn chains(&self) -> usize {
        self.points.last().map_or(0, |p| p.chain + 1)
    }
}

fn set(doc: &mut toml::Table, key: &str, v: &AxisValue) {
    let (table, leaf) = key.split_once('.').expect("axis keys are dotted");
    let t = doc
        .entry(table.to_string())
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    let Some(t) = t.as_table_mut() else { return };
    let val = match v {
        AxisValue::Number(x) => toml::Value::Float(*x),
        AxisValue::Text(s) => toml::Value::String(s.clone()),
    };
    match key {
        "contact.mu" => {
            let law = t
                .get("law")
                .and_then(|l| l.as_str())
                .unwrap_or("switch")
                .to_string();
            t.remove("pair");
            if law == "switch" {
                t.remove("mu");
                t.insert("mu_s".into(), val.clone());
                t.insert("mu_k".into(), val);
                return;
            }
        }
        "contact.pair" => {
            for k in ["mu", "mu_s", "mu_k"] {
                t.remove(k);
            }
        }
        k if k == SPEED_KEY => {
            t.remove("torque");
            t.remove("ramp");
        }
        _ => {}
    }
    t.insert(leaf.to_string(), val);
}

/// The scenario of one combination of axis values.
pub fn point_scenario(base: &Scenario, values: &[AxisValue]) -> Result<Scenario, ScenarioError> {
    let spec = base.sweep.as_ref().expect("a sweep scenario");
    scenario_at(base, spec, &base_doc(base)?, values)
}

/// The scenario `base` with the number `value` written into `key` (and its
/// `[sweep]` table dropped), parsed and checked again as a grid point is:
/// what continuation varies.
pub fn scenario_with(base: &Scenario, key: &str, value: f64) -> Result<Scenario, ScenarioError> {
    let mut doc = base_doc(base)?;
    if !key.contains('.') {
        return Err(ScenarioError {
            file: base.source.clone(),
            key: key.into(),
            value: String::new(),
            rule:
                "a parameter key is a dotted TABLE.KEY (e.g. drive.speed_rpm, rig.m_b, contact.mu)"
                    .into(),
            line: None,
        });
    }
    set(&mut doc, key, &AxisValue::Number(value));
    let text = toml::to_string(&doc).map_err(|e| ScenarioError {
        file: base.source.clone(),
        key: key.into(),
        value: value.to_string(),
        rule: e.to_string(),
        line: None,
    })?;
    let sc = parse(&text, &base.source, &base.name).map_err(|e| ScenarioError {
        key: key.into(),
        value: value.to_string(),
        rule: format!("the scenario with {key} = {value} is invalid: {e}"),
        ..e
    })?;
    Ok(sc.renamed(&base.name))
}

/// The base scenario's TOML document without its `[sweep]` table (parsed
/// once per grid: each point is a copy with its values set).
fn base_doc(base: &Scenario) -> Result<toml::Table, ScenarioError> {
    let mut doc: toml::Table = toml::from_str(&base.text).map_err(|e| ScenarioError {
        file: base.source.clone(),
        key: String::new(),
        value: String::new(),
        rule: e.to_string(),
        line: None,
    })?;
    doc.remove("sweep");
    Ok(doc)
}

fn scenario_at(
    base: &Scenario,
    spec: &SweepSpec,
    doc: &toml::Table,
    values: &[AxisValue],
) -> Result<Scenario, ScenarioError> {
    let mut doc = doc.clone();
    for (a, v) in spec.axes.iter().zip(values) {
        set(&mut doc, &a.key, v);
    }
    let text = toml::to_string(&doc).map_err(|e| ScenarioError {
        file: base.source.clone(),
        key: "sweep".into(),
        value: String::new(),
        rule: e.to_string(),
        line: None,
    })?;
    let stem = base.name.clone();
    let sc = parse(&text, &base.source, &stem).map_err(|e| refusal(base, spec, values, e))?;
    Ok(sc.renamed(&base.name))
}

/// A point's refusal, naming the sweep axis that set the offending key,
/// with its line in the file.
fn refusal(
    base: &Scenario,
    spec: &SweepSpec,
    values: &[AxisValue],
    e: ScenarioError,
) -> ScenarioError {
    let axis = spec.axes.iter().zip(values).find(|(a, _)| {
        e.key == a.key
            || a.key.ends_with(&format!(".{}", e.key))
            || (a.key.starts_with("contact.") && e.key.starts_with("contact."))
            || (a.key == SPEED_KEY && e.key.starts_with("drive"))
    });
    let at: Vec<String> = spec
        .axes
        .iter()
        .zip(values)
        .map(|(a, v)| format!("{} = {v}", a.key))
        .collect();
    match axis {
        Some((a, v)) => ScenarioError {
            file: base.source.clone(),
            key: format!("sweep.{}", a.key),
            value: v.to_string(),
            rule: format!("invalid inside the grid (at {}): {}", at.join(", "), e.rule),
            line: a.line,
        },
        None => ScenarioError {
            file: base.source.clone(),
            key: format!("sweep ({})", e.key),
            value: e.value.clone(),
            rule: format!("invalid grid point {}: {}", at.join(", "), e.rule),
            line: None,
        },
    }
}

/// The points of a grid in run order: (flat index of the combination of
/// axis values, branch, chain).
type Order = Box<dyn Iterator<Item = (usize, Branch, usize)>>;

/// The most grid points a sweep may have.
pub const MAX_POINTS: usize = 1_000_000;

/// The points of a grid, made and checked one at a time in index order
/// ([`points`]): `drillsim check` goes through a grid of 10^6 points
/// without holding them.
pub struct Points<'a> {
    /// The spec.
    pub spec: SweepSpec,
    /// Number of points (a quasi-static chain of n speeds has 2n - 1, a run-up n).
    pub total: usize,
    iter: Box<dyn Iterator<Item = Result<Point, ScenarioError>> + 'a>,
}

impl Iterator for Points<'_> {
    type Item = Result<Point, ScenarioError>;
    fn next(&mut self) -> Option<Self::Item> {
        self.iter.next()
    }
}

/// The points of the grid of a scenario with a `[sweep]` table, lazily:
/// the grid's shape and size are checked here (fast), each point's
/// scenario when it is made.
pub fn points(base: &Scenario) -> Result<Points<'_>, ScenarioError> {
    let spec = base.sweep.clone().ok_or_else(|| ScenarioError {
        file: base.source.clone(),
        key: "sweep".into(),
        value: String::new(),
        rule: "the scenario has no [sweep] table".into(),
        line: None,
    })?;
    let dims: Vec<usize> = spec.axes.iter().map(|a| a.values.len()).collect();
    let total: usize = dims.iter().product();
    if total > MAX_POINTS {
        return Err(ScenarioError {
            file: base.source.clone(),
            key: "sweep".into(),
            value: total.to_string(),
            rule: "more than 10^6 grid points".into(),
            line: None,
        });
    }
    let doc = base_doc(base)?;
    // (flat index of the combination, branch, chain), in run order.
    let (count, order): (usize, Order) = match spec.mode {
        SweepMode::Independent => (total, Box::new((0..total).map(|i| (i, Branch::None, i)))),
        SweepMode::QuasiStatic | SweepMode::RunUp => {
            // The speed axis is last (the spec puts it there).
            let ns = *dims.last().expect("a speed axis");
            let chains = total.checked_div(ns).unwrap_or(0);
            // The run-down repeats every speed but the top one.
            let down = if spec.mode == SweepMode::RunUp {
                0
            } else {
                ns.saturating_sub(1)
            };
            let count = chains * (ns + down);
            (
                count,
                Box::new((0..chains).flat_map(move |c| {
                    (0..ns)
                        .map(|k| (k, Branch::Up))
                        .chain((0..down).rev().map(|k| (k, Branch::Down)))
                        .map(move |(k, b)| (c * ns + k, b, c))
                })),
            )
        }
    };
    let s = spec.clone();
    let iter = order
        .enumerate()
        .map(move |(index, (flat, branch, chain))| {
            let mut idx = vec![0; dims.len()];
            let mut i = flat;
            for d in (0..dims.len()).rev() {
                idx[d] = i % dims[d];
                i /= dims[d];
            }
            let values: Vec<AxisValue> = s
                .axes
                .iter()
                .zip(&idx)
                .map(|(a, &k)| a.values[k].clone())
                .collect();
            Ok(Point {
                index,
                scenario: scenario_at(base, &s, &doc, &values)?,
                values,
                branch,
                chain,
            })
        });
    Ok(Points {
        spec,
        total: count,
        iter: Box::new(iter),
    })
}

/// Expands and checks the grid of a scenario with a `[sweep]` table; the
/// first invalid point refuses the whole sweep.
pub fn expand(base: &Scenario) -> Result<Grid, ScenarioError> {
    let p = points(base)?;
    let spec = p.spec.clone();
    let points = p.collect::<Result<Vec<Point>, ScenarioError>>()?;
    Ok(Grid { spec, points })
}

/// A shard `I/N` (1-based `I`): which chains of the grid one job runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1-based index.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// The whole grid.
    pub const ALL: Shard = Shard { index: 1, count: 1 };

    /// Parses `I/N` with `1 <= I <= N`.
    pub fn parse(s: &str) -> Result<Shard, String> {
        let (a, b) = s
            .split_once('/')
            .ok_or_else(|| format!("shard `{s}`: expected I/N, e.g. 2/8"))?;
        let (i, n): (usize, usize) = (
            a.trim()
                .parse()
                .map_err(|_| format!("shard `{s}`: I is not a whole number"))?,
            b.trim()
                .parse()
                .map_err(|_| format!("shard `{s}`: N is not a whole number"))?,
        );
        if n == 0 || i == 0 || i > n {
            return Err(format!("shard `{s}`: needs 1 <= I <= N"));
        }
        Ok(Shard { index: i, count: n })
    }

    /// Whether chain `c` belongs to this shard (chains dealt round-robin).
    pub fn holds(&self, chain: usize) -> bool {
        chain % self.count == self.index - 1
    }
}
