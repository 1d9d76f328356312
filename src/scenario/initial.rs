//! The `[initial]` table: the initial state in polar terms (the rig takes
//! only the rotor centre's position `rho`, `phi`). `rho` defaults to the
//! rig's rest position `rho0`, so it is completed once the rig is read.

use super::check::{Checker, ScenarioError};
use super::ModelKind;
use crate::model::drive::Drive;
use crate::model::params::RomParams;
use crate::rom::PolarState;
use serde::Deserialize;

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawInitial {
    pub(super) rho: Option<f64>,
    pub(super) theta: Option<f64>,
    pub(super) phi: Option<f64>,
    pub(super) alpha: Option<f64>,
    pub(super) psi: Option<f64>,
    pub(super) rho_dot: Option<f64>,
    pub(super) theta_dot: Option<f64>,
    pub(super) phi_dot: Option<f64>,
    pub(super) alpha_dot: Option<f64>,
    pub(super) psi_dot: Option<f64>,
}

/// The checked `[initial]` table: `state` with `rho` still to be set from
/// `rho` (given) or the rig's rest position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Initial {
    /// `initial.rho` \[m\], if given.
    pub rho: Option<f64>,
    /// Every other coordinate and rate (its `rho` is 0 until [`finish`]).
    pub state: PolarState,
}

/// Checks the `[initial]` table of a scenario of `model` under `drive`.
pub(super) fn parse(
    c: &Checker<'_>,
    i: &RawInitial,
    model: ModelKind,
    drive: &Drive,
) -> Result<Initial, ScenarioError> {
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
    let rho = i
        .rho
        .map(|x| c.non_negative("initial.rho", x))
        .transpose()?;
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
    let state = PolarState {
        rho: 0.0,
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
    Ok(Initial { rho, state })
}

/// The initial state on the rig with parameters `p`: `rho` (default `rho0`)
/// must lie within the clearance (and, on the Cartesian models, off the axis).
pub(super) fn finish(
    c: &Checker<'_>,
    initial: Initial,
    p: &RomParams,
    model: ModelKind,
) -> Result<PolarState, ScenarioError> {
    let rho = initial.rho.unwrap_or(p.rho0);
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
    if matches!(
        model,
        ModelKind::Exact3 | ModelKind::Exact4 | ModelKind::Tilt6 | ModelKind::Tilt5
    ) && rho == 0.0
    {
        return Err(c.err(
            "initial.rho",
            rho,
            "the Cartesian models need rho > 0 to define the whirl angle at t = 0",
        ));
    }
    Ok(PolarState {
        rho,
        ..initial.state
    })
}

#[cfg(test)]
mod tests {
    use super::super::tests::{on_table_3_3, refused, rom};

    #[test]
    fn initial_keys() {
        let sc = on_table_3_3(&rom("[initial]\nrho = 0.01\ntheta_dot = 2.0")).unwrap();
        assert_eq!((sc.initial.rho, sc.initial.theta_dot), (0.01, 2.0));
        assert_eq!(sc.initial.alpha_dot, 2.0, "alpha_dot defaults to theta_dot");
        let e = refused(&rom("[initial]\nrho = -0.01"));
        assert_eq!(e.key, "initial.rho");
        let e = refused(&rom("[initial]\npsi = 0.1"));
        assert!(e.rule.contains("no tilt coordinate"), "{e}");
        let speed = rom("[initial]\ntheta_dot = 1.0")
            .replace("rom.liao4", "rom.liao3")
            .replace("torque = 0.02", "speed_rpm = 60.0");
        let e = refused(&speed);
        assert_eq!(e.key, "initial.theta_dot");
        let rig = "schema = 1\nmodel = \"rapier\"\nduration = 1.0\n[initial]\ntheta = 0.5\n[contact]\npair = \"rubber-aluminium\"\n[drive]\nspeed_rpm = 50.0\n";
        let e = refused(rig);
        assert_eq!(e.key, "initial.theta");
    }

    #[test]
    fn rho_is_checked_against_the_rig() {
        // Table 3.3: clearance 19.5 mm.
        let e = on_table_3_3(&rom("[initial]\nrho = 0.05")).unwrap_err();
        assert!(
            e.rule.contains("deeper in the shell than the clearance"),
            "{e}"
        );
        let exact = rom("[initial]\nrho = 0.0").replace("rom.liao4", "rom.exact4");
        let e = on_table_3_3(&exact).unwrap_err();
        assert!(e.rule.contains("rho > 0"), "{e}");
    }
}
