//! The fast subset of `drillsim validate` (the full suite is the documented
//! command; its last report is `docs/validation.md`).

#[test]
fn fast_validation_subset_passes() {
    let checks = drillsim::validate::run("all", true, None, &mut |_| {});
    assert!(checks.len() >= 10, "{} checks", checks.len());
    for c in &checks {
        eprintln!(
            "{}/{}: {} measured {:.6} reference {:.6} {:?}",
            c.suite, c.name, c.metric, c.measured, c.reference, c.verdict
        );
    }
    let failed: Vec<_> = checks
        .iter()
        .filter(|c| c.verdict == drillsim::validate::Verdict::Fail)
        .map(|c| format!("{}/{}", c.suite, c.name))
        .collect();
    assert!(failed.is_empty(), "failing checks: {failed:?}");
}
