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
    let mut doc: toml::Table = toml::from_str(&base.text).map_err(|e| ScenarioError {
        file: base.source.clone(),
        key: String::new(),
        value: String::new(),
        rule: e.to_string(),
        line: None,
    })?;
    doc.remove("sweep");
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
    let sc = parse(&text, &base.source, &stem).map_err(|e| {
        // Name the sweep axis that set the offending key, with its line in the file.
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
    })?;
    Ok(sc.renamed(&base.name))
}

/// Expands and checks the grid of a scenario with a `[sweep]` table; the
/// first invalid point refuses the whole sweep.
pub fn expand(base: &Scenario) -> Result<Grid, ScenarioError> {
    let spec = base.sweep.clone().ok_or_else(|| ScenarioError {
        file: base.source.clone(),
        key: "sweep".into(),
        value: String::new(),
        rule: "the scenario has no [sweep] table".into(),
        line: None,
    })?;
    let dims: Vec<usize> = spec.axes.iter().map(|a| a.values.len()).collect();
    let total: usize = dims.iter().product();
    if total > 1_000_000 {
        return Err(ScenarioError {
            file: base.source.clone(),
            key: "sweep".into(),
            value: total.to_string(),
            rule: "more than 10^6 grid points".into(),
            line: None,
        });
    }
    let combo = |mut i: usize| -> Vec<usize> {
        let mut idx = vec![0; dims.len()];
        for d in (0..dims.len()).rev() {
            idx[d] = i % dims[d];
            i /= dims[d];
        }
        idx
    };
    let values_of = |idx: &[usize]| -> Vec<AxisValue> {
        spec.axes
            .iter()
            .zip(idx)
            .map(|(a, &k)| a.values[k].clone())
            .collect()
    };
    let mut points = Vec::new();
    match spec.mode {
        SweepMode::Independent => {
            for i in 0..total {
                let values = values_of(&combo(i));
                points.push(Point {
                    index: i,
                    scenario: point_scenario(base, &values)?,
                    values,
                    branch: Branch::None,
                    chain: i,
                });
            }
        }
        SweepMode::QuasiStatic => {
            // The speed axis is last (the spec puts it there).
            let ns = *dims.last().expect("a speed axis");
            let chains = total / ns;
            for c in 0..chains {
                let order = (0..ns)
                    .map(|k| (k, Branch::Up))
                    .chain((0..ns.saturating_sub(1)).rev().map(|k| (k, Branch::Down)));
                for (k, branch) in order {
                    let values = values_of(&combo(c * ns + k));
                    points.push(Point {
                        index: points.len(),
                        scenario: point_scenario(base, &values)?,
                        values,
                        branch,
                        chain: c,
                    });
                }
            }
        }
    }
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
