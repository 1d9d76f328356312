//! `drillsim continue`: branches of steady states of a scenario's ROM in one
//! of its keys, with their stability and special points, written as tables
//! and a bifurcation diagram.
//!
//! - [`problem`]: the scenario as a continuation problem (the ROM seen from
//!   the stator, the key as the parameter) and its starting points;
//! - [`rig`]: a rig scenario as such a problem (the multibody rig seen
//!   from the drive, by shooting on its step map);
//! - [`curves`]: the grazings of a branch continued in a second key;
//! - [`outputs`]: `branches.csv`, `points.csv`, `continuation.json` and the
//!   figure.

pub mod curves;
pub mod outputs;
pub mod problem;
pub mod rig;

pub use problem::{BranchRow, Request, SpecialRow, Study};

/// Continues the branch through the scenario's end state: a ROM's
/// ([`problem`]) or the multibody rig's ([`rig`]).
///
/// # Errors
/// A model without continuation, a start that does not converge, a value
/// the scenario's rules refuse.
pub fn continue_scenario(
    req: &Request,
    progress: &mut dyn FnMut(f64, &str),
) -> Result<Study, String> {
    match req.scenario.model {
        crate::scenario::ModelKind::Rapier => rig::rig_study(req, progress),
        _ => problem::continue_rom(req, progress),
    }
}

/// What `drillsim continue` prints: the branch's size, its special points
/// and where the files are.
pub fn summary(study: &Study, dir: &std::path::Path) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let stable = study.rows.iter().filter(|r| r.stable).count();
    let _ = writeln!(
        s,
        "{} points in {} ({} stable), {} special points:",
        study.rows.len(),
        study.key,
        stable,
        study.special.len()
    );
    let _ = writeln!(
        s,
        "  {:<6} {:>14} {:>11} {:>9} {:>7}  detail",
        "label", "param", "rho_max mm", "period s", "stable"
    );
    for p in &study.special {
        let _ = writeln!(
            s,
            "  {:<6} {:>14.6} {:>11.4} {:>9.5} {:>7}  {}",
            p.label,
            p.param,
            1e3 * p.rho_max,
            p.period,
            if p.stable { "yes" } else { "no" },
            p.detail
        );
    }
    let _ = writeln!(
        s,
        "wrote {}: {}",
        dir.display(),
        outputs::FILES[..4].join(", ")
    );
    s
}
