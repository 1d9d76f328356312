//! The `[sweep]` table: the grid of a sweep, its mode and axes.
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

use super::check::{Checker, ScenarioError};
use std::fmt;

/// How the runs of a sweep start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SweepMode {
    /// Every grid point starts from the scenario's initial state.
    Independent,
    /// Run-up then run-down in drive speed, each run starting from the final
    /// state of the previous one (hysteresis shows).
    QuasiStatic,
    /// The run-up alone, each run starting from the final state of the
    /// previous one: the experiment's protocol (Sec. 2.3.1 raised the motor
    /// voltage step by step), at half the cost of the run-up and run-down.
    RunUp,
}

impl SweepSpec {
    /// The positions of the axes that are not ensemble axes, in axis order
    /// (the speed axis, last, among them).
    pub fn non_ensemble_axes(&self) -> Vec<usize> {
        (0..self.axes.len())
            .filter(|&i| !self.ensemble.contains(&self.axes[i].key))
            .collect()
    }
}

impl SweepMode {
    /// The mode as the `[sweep]` table names it.
    pub fn name(self) -> &'static str {
        match self {
            SweepMode::Independent => "independent",
            SweepMode::QuasiStatic => "quasi-static",
            SweepMode::RunUp => "run-up",
        }
    }

    /// Whether each speed starts from the previous one's final state (a
    /// chain over the speed axis).
    pub fn is_chained(self) -> bool {
        matches!(self, SweepMode::QuasiStatic | SweepMode::RunUp)
    }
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
    /// The axes that perturb a run rather than change the rig (`ensemble =
    /// ["rig.imbalance_angle", "rapier.dt"]`): the runs that differ only in them
    /// are one ensemble, and `shares.csv` gives the share of each phase in
    /// it (a verdict near a band edge is a statement about an ensemble).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub ensemble: Vec<String>,
}

/// The sweep key of the drive speed.
pub const SPEED_KEY: &str = "drive.speed_rpm";

/// The scenario tables whose keys a sweep may vary.
pub const SWEEP_TABLES: [&str; 7] = [
    "rig",
    "contact",
    "drive",
    "initial",
    "integrator",
    "rapier",
    "output",
];

/// Checks the shape of the `[sweep]` table (every grid point is checked as a
/// whole scenario by [`crate::sweep::grid`]).
pub(super) fn parse(c: &Checker<'_>, t: &toml::Table) -> Result<SweepSpec, ScenarioError> {
    let mut mode = SweepMode::Independent;
    let mut axes = Vec::new();
    let mut ensemble = Vec::new();
    for (k, v) in t {
        let key = format!("sweep.{k}");
        if k == "ensemble" {
            ensemble = ensemble_keys(c, v)?;
            continue;
        }
        if k == "mode" {
            mode = match v.as_str() {
                Some("independent") => SweepMode::Independent,
                Some("quasi-static") => SweepMode::QuasiStatic,
                Some("run-up") => SweepMode::RunUp,
                _ => {
                    return Err(c.err(
                        &key,
                        v,
                        "unknown sweep mode; known: independent, quasi-static, run-up",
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
    if mode.is_chained() && !axes.iter().any(|a| a.key == SPEED_KEY) {
        let name = mode.name();
        return Err(c.err(
            "sweep.mode",
            format!("\"{name}\""),
            format!("a {name} sweep needs a `{SPEED_KEY}` axis"),
        ));
    }
    for k in &ensemble {
        if k == SPEED_KEY || !axes.iter().any(|a| &a.key == k) {
            return Err(c.err(
                "sweep.ensemble",
                format!("\"{k}\""),
                "an ensemble key must be one of this sweep's axes other than the drive speed",
            ));
        }
    }
    Ok(SweepSpec {
        mode,
        axes,
        ensemble,
    })
}

/// The `ensemble` list: axis keys, each named once.
fn ensemble_keys(c: &Checker<'_>, v: &toml::Value) -> Result<Vec<String>, ScenarioError> {
    let rule = "must be a list of axis keys, e.g. [\"rig.imbalance_angle\", \"rapier.dt\"]";
    let list = v
        .as_array()
        .ok_or_else(|| c.err("sweep.ensemble", v, rule))?;
    let mut keys: Vec<String> = Vec::new();
    for x in list {
        let k = x.as_str().ok_or_else(|| c.err("sweep.ensemble", x, rule))?;
        if keys.iter().any(|have| have == k) {
            return Err(c.err("sweep.ensemble", x, "names an axis twice"));
        }
        keys.push(k.to_string());
    }
    Ok(keys)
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
                    // Counted in f64: a range of more values than usize holds
                    // must not wrap around to an empty axis.
                    let nf = ((to - from) / step + 1e-9).floor() + 1.0;
                    if nf > 1e6 {
                        return Err(c.err(&format!("{key}.step"), step, "more than 10^6 values"));
                    }
                    let n = nf as usize;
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

#[cfg(test)]
mod tests {
    use super::super::tests::{refused, rom};
    use super::*;

    fn spec(table: &str) -> SweepSpec {
        let p = super::super::parse(&rom(&format!("[sweep]\n{table}")), "t.toml", "t").unwrap();
        p.sweep.expect("a sweep")
    }

    #[test]
    fn axes_lists_and_ranges() {
        let s = spec(
            "drive.speed_rpm = { from = 10.0, to = 20.0, step = 5.0 }\nrig.m_b = [0.01, 0.03]",
        );
        assert_eq!(s.mode, SweepMode::Independent);
        assert_eq!(s.axes[0].key, "rig.m_b", "the speed axis goes last");
        assert_eq!(s.axes[1].key, SPEED_KEY);
        let v: Vec<String> = s.axes[1].values.iter().map(|v| v.to_string()).collect();
        assert_eq!(v, ["10", "15", "20"]);
        let s = spec("contact.pair = [\"rubber-rubber\"]\ninitial.rho = { from = 0.0, to = 0.01, count = 3 }");
        assert_eq!(s.axes[1].values[1], AxisValue::Number(0.005));
        assert_eq!(s.axes[0].values[0], AxisValue::Text("rubber-rubber".into()));
    }

    #[test]
    fn refused_shapes() {
        for (table, key, rule) in [
            ("rig.m_b = []", "sweep.rig.m_b", "empty list"),
            (
                "rig.m_b = { from = 0.0, to = 1.0, step = 0.0 }",
                "sweep.rig.m_b.step",
                "not be zero",
            ),
            (
                "rig.m_b = { from = 1.0, to = 0.0, step = 0.5 }",
                "sweep.rig.m_b",
                "empty range",
            ),
            (
                "rig.m_b = { from = 0.0, to = 1.0, count = 1 }",
                "sweep.rig.m_b.count",
                "from = to",
            ),
            (
                "rig.m_b = { from = 0.0, to = 1.0 }",
                "sweep.rig.m_b",
                "exactly one of `step` or `count`",
            ),
            (
                "rig.m_b = { from = 0.0, to = 1.0, by = 2.0 }",
                "sweep.rig.m_b.by",
                "unknown range key",
            ),
            ("colour = [1.0]", "sweep.colour", "names no parameter"),
            (
                "mode = \"sideways\"\nrig.m_b = [0.1]",
                "sweep.mode",
                "unknown sweep mode",
            ),
            (
                "mode = \"quasi-static\"\nrig.m_b = [0.1]",
                "sweep.mode",
                "needs a `drive.speed_rpm` axis",
            ),
            ("mode = \"independent\"", "sweep", "no axis"),
        ] {
            let e = refused(&rom(&format!("[sweep]\n{table}")));
            assert_eq!(e.key, key, "{table}: {e}");
            assert!(e.rule.contains(rule), "{table}: {e}");
        }
    }
}
