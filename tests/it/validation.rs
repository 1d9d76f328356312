//! The fast subset of `drillsim validate` (the full suite is the documented
//! command; its last report is `docs/validation.md`).
//!
//! The theory and cross checks are physics the code must get right: a
//! failure there fails the tests. The dissertation's statements about its
//! own model's results are findings (that model is chaotic, see README): they
//! must be computed, and their verdicts are reported, not asserted.

use drillsim::validate::Verdict;

#[test]
fn fast_validation_subset_passes() {
    let checks = drillsim::validate::run("all", true, None, &mut |_| {});
    assert!(checks.len() >= 14, "{} checks", checks.len());
    for c in &checks {
        eprintln!(
            "{}/{}: {} measured {:.6} reference {:.6} {:?}",
            c.suite, c.name, c.metric, c.measured, c.reference, c.verdict
        );
    }
    let failed: Vec<_> = checks
        .iter()
        .filter(|c| c.verdict == Verdict::Fail && (c.suite == "theory" || c.suite == "cross"))
        .map(|c| format!("{}/{}", c.suite, c.name))
        .collect();
    assert!(failed.is_empty(), "failing checks: {failed:?}");
    assert!(checks
        .iter()
        .filter(|c| c.suite == "dissertation")
        .all(|c| c.measured.is_finite()));
}
