//! The dissertation's own statements about its reduced-order model's
//! results (Sec. 3.3.3, Fig. 3.12: the modified 4-DOF model, Table 3.3,
//! starting near the shell), checked on the shipped `fig-3.12-liao-*` runs.

use super::{Check, Tolerance};
use crate::analysis::{self, RigInfo};
use crate::contact::ContactState;
use crate::record::{Memory, Sample};
use std::path::Path;

const SUITE: &str = "dissertation";

fn run(file: &str) -> Option<(crate::scenario::Scenario, Vec<Sample>)> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(file);
    let sc = crate::scenario::load(&path).ok()?;
    let mut m = Memory::default();
    crate::run::run_into(&sc, &mut m).ok()?;
    Some((sc, m.samples))
}

/// Fraction of the samples with the rotor within half the clearance of the centre.
fn near_centre(samples: &[Sample], clearance: f64) -> f64 {
    samples.iter().filter(|s| s.rho < 0.5 * clearance).count() as f64 / samples.len().max(1) as f64
}

/// Fraction of the samples in sliding contact.
fn sliding(samples: &[Sample]) -> f64 {
    samples
        .iter()
        .filter(|s| s.state == ContactState::Slip)
        .count() as f64
        / samples.len().max(1) as f64
}

/// The dissertation checks (cheap: three ROM runs).
pub fn checks(progress: &mut dyn FnMut(&str)) -> Vec<Check> {
    progress("dissertation: Fig. 3.12, the modified model at mu = 0.1, 0.3, 0.9");
    let runs: Vec<_> = ["0.1", "0.3", "0.9"]
        .iter()
        .map(|mu| run(&format!("fig-3.12-liao-mu{mu}.toml")))
        .collect();
    let mut out = Vec::new();
    let Some(((sc1, s1), (sc3, s3), (sc9, s9))) =
        (|| Some((runs[0].clone()?, runs[1].clone()?, runs[2].clone()?)))()
    else {
        out.push(Check::new(
            SUITE,
            "fig-3.12-runs",
            "the three runs",
            f64::NAN,
            0.0,
            "scenarios/fig-3.12-liao-*.toml",
            Tolerance::AtMost,
            "they must run",
        ));
        return out;
    };
    let clearance = sc1.params.clearance();
    let w =
        |sc: &crate::scenario::Scenario, s: &[Sample]| analysis::after(s, sc.transient).to_vec();
    let (w1, w3, w9) = (w(&sc1, &s1), w(&sc3, &s3), w(&sc9, &s9));
    let m1 = analysis::metrics(&s1, RigInfo::of(&sc1.params), sc1.transient);
    out.push(Check::new(
        SUITE,
        "fig-3.12-mu0.1-bouncing",
        "impacts in the statistics window at mu = 0.1",
        m1.impacts as f64,
        3.0,
        format!("Sec. 3.3.3: at mu = 0.1 the motions are dominated by bouncing contact (label here: {})", m1.label),
        Tolerance::AtLeast,
        "repeated impacts: at least three",
    ));
    let (n1, n3, n9) = (
        near_centre(&w1, clearance),
        near_centre(&w3, clearance),
        near_centre(&w9, clearance),
    );
    out.push(Check::new(
        SUITE,
        "fig-3.12-mu0.3-near-centre",
        "time within delta/2 of the centre at mu = 0.3, less the larger of mu = 0.1 and 0.9",
        n3 - n1.max(n9),
        0.0,
        format!("Sec. 3.3.3: at mu = 0.3 the rotor spends a considerable time close to the centre (fractions {n1:.3} / {n3:.3} / {n9:.3} at mu 0.1 / 0.3 / 0.9)"),
        Tolerance::AtLeast,
        "the ordering the text states",
    ));
    out.push(Check::new(
        SUITE,
        "fig-3.12-mu0.9-sliding",
        "fraction of the time in sliding contact at mu = 0.9",
        sliding(&w9),
        0.01,
        "Sec. 3.3.3: at mu = 0.9 there are sliding motions as well",
        Tolerance::AtLeast,
        "some sliding: at least 1 % of the time",
    ));
    out
}
