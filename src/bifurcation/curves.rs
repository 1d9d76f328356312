//! Two-parameter curves of the grazings found on a branch: each `GR` point
//! of an equilibrium branch (the synchronous whirl that just touches the
//! shell, or just leaves it) continued in the branch's parameter and a
//! second key ([`crate::continuation::two_parameter`]), so the boundary of
//! contact is a curve in that plane.

use super::problem::{param_value, Request, Study};
use crate::continuation::rom::Rotating;
use crate::continuation::system::Hybrid;
use crate::continuation::two_parameter::{continue_tangency, CurveSettings};
use crate::model::drive::{rpm, Drive};
use crate::rom::hybrid::RomSystem;
use crate::rom::models::{Cartesian, TwoSection, TwoSectionVariant};
use crate::rom::Lagrangian;
use crate::scenario::{ModelKind, Scenario, SPEED_KEY};
use crate::sweep::grid::scenario_with;

/// A grazing continued in two parameters.
#[derive(Debug, Clone, serde::Serialize)]
pub struct TangencyCurve {
    /// The special point it starts from (`GR1`, ...).
    pub from: String,
    /// The guard that is tangent.
    pub guard: String,
    /// `(parameter, second parameter)` along the curve.
    pub points: Vec<(f64, f64)>,
    /// Why it ended.
    pub end: String,
}

/// Continues every equilibrium `GR` point of `study` in the request's key
/// and `key2` from the scenario's value of `key2` to `to2`.
pub fn tangency_curves(
    req: &Request,
    study: &Study,
    key2: &str,
    to2: f64,
) -> Result<Vec<TangencyCurve>, String> {
    match req.scenario.model {
        ModelKind::Exact3 => curves(req, study, key2, to2, |sc| Cartesian { p: sc.params }),
        ModelKind::Liao3 => curves(req, study, key2, to2, |sc| TwoSection {
            p: sc.params,
            variant: TwoSectionVariant::Liao,
        }),
        _ => Err("two-parameter curves need rom.exact3 or rom.liao3".into()),
    }
}

/// The scenario at `(key = a, key2 = b)` under a constant speed.
fn at_values(held: &Scenario, key: &str, a: f64, key2: &str, b: f64) -> Result<Scenario, String> {
    let mut sc = held.clone();
    for (k, v) in [(key2, b), (key, a)] {
        if k != SPEED_KEY {
            sc = scenario_with(&sc, k, v).map_err(|e| e.to_string())?;
        }
    }
    Ok(sc)
}

fn curves<L: Lagrangian<N> + Copy, const N: usize>(
    req: &Request,
    study: &Study,
    key2: &str,
    to2: f64,
    model: impl Fn(&Scenario) -> L + Copy,
) -> Result<Vec<TangencyCurve>, String> {
    let base = &req.scenario;
    let key = req.key.as_str();
    if key2 == key {
        return Err(format!(
            "--param2 {key2}: the second parameter must differ from --param"
        ));
    }
    let q0 = param_value(base, key2)?;
    let held =
        scenario_with(base, SPEED_KEY, param_value(base, SPEED_KEY)?).map_err(|e| e.to_string())?;
    scenario_with(&held, key2, to2).map_err(|e| format!("--to2 {to2}: {e}"))?;
    let make = move |a: f64, b: f64| -> Rotating<L, N> {
        let sc =
            at_values(&held, key, a, key2, b).expect("values between two valid ends are valid");
        let mut sys: RomSystem<L, N> = crate::run::system(&sc, model(&sc));
        if key == SPEED_KEY {
            sys.drive = Drive::constant_speed(rpm(a));
        } else {
            sys.drive = held.drive;
        }
        Rotating::new(sys).expect("a constant speed")
    };
    let scale1 = if key == SPEED_KEY {
        10.0
    } else {
        param_value(base, key)?.abs().max(1e-3)
    };
    let mut out = Vec::new();
    for gr in study
        .special
        .iter()
        .filter(|s| s.kind == "GR" && s.period == 0.0)
    {
        let sys = make(gr.param, q0);
        let mode = sys.mode_of(0.0, &gr.state);
        let name = gr.detail.trim_start_matches("tangency of ");
        let mut values = Vec::new();
        sys.guards(mode, 0.0, &gr.state, &mut values);
        let Some(guard) = (0..values.len()).find(|&i| sys.guard_name(mode, i) == name) else {
            continue;
        };
        let curve = continue_tangency(
            &make,
            mode,
            guard,
            &gr.state,
            (gr.param, q0),
            to2 > q0,
            &CurveSettings {
                ds: 0.05,
                max_points: 400,
                p2_range: (q0.min(to2), q0.max(to2)),
                tol: 1e-10,
                scales: (scale1, q0.abs().max(1e-3)),
            },
        );
        out.push(TangencyCurve {
            from: gr.label.clone(),
            guard: name.to_string(),
            points: curve.points.iter().map(|p| (p.p1, p.p2)).collect(),
            end: curve.end,
        });
    }
    Ok(out)
}
