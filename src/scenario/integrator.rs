//! The `[integrator]` table of a reduced-order model: the method (adaptive
//! DOP853 with its tolerances, or fixed-step RK4) and event location.

use super::check::{Checker, ScenarioError};
use super::ModelKind;
use crate::rom::simulate::{Integrator, Method};
use serde::Deserialize;

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawIntegrator {
    pub(super) method: Option<String>,
    pub(super) rtol: Option<f64>,
    pub(super) atol: Option<f64>,
    pub(super) max_step: Option<f64>,
    pub(super) dt: Option<f64>,
    pub(super) locate_events: Option<bool>,
}

/// Checks the `[integrator]` table of a scenario of `model` running `duration` \[s\].
pub(super) fn parse(
    c: &Checker<'_>,
    it: &RawIntegrator,
    model: ModelKind,
    duration: f64,
) -> Result<Integrator, ScenarioError> {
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
    Ok(integrator)
}

#[cfg(test)]
mod tests {
    use super::super::tests::{on_table_3_3, refused, rom};
    use crate::rom::simulate::Method;

    #[test]
    fn integrator_keys() {
        let sc = on_table_3_3(&rom("")).unwrap();
        assert_eq!(
            sc.integrator.method,
            Method::Dop853 {
                rtol: 1e-8,
                atol: 1e-10,
                max_step: 0.0
            }
        );
        assert!(sc.integrator.locate_events);
        let sc = on_table_3_3(&rom("[integrator]\nmethod = \"rk4\"\ndt = 1e-3")).unwrap();
        assert_eq!(sc.integrator.method, Method::Rk4 { dt: 1e-3 });
        let e = refused(&rom("[integrator]\ndt = 1e-3"));
        assert_eq!(e.key, "integrator.dt");
        let e = refused(&rom("[integrator]\nmethod = \"rk4\"\nrtol = 1e-6"));
        assert_eq!(e.key, "integrator.rtol");
        let e = refused(&rom("[integrator]\nmethod = \"rk4\"\ndt = 5.0"));
        assert!(e.rule.contains("shorter than the duration"), "{e}");
        let e = refused(&rom("[integrator]\nmethod = \"euler\""));
        assert_eq!(e.key, "integrator.method");
        let rig = "schema = 1\nmodel = \"rapier\"\nduration = 1.0\n[integrator]\nrtol = 1e-6\n[contact]\npair = \"rubber-aluminium\"\n[drive]\nspeed_rpm = 50.0\n";
        assert_eq!(refused(rig).key, "integrator");
    }
}
