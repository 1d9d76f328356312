//! `drillsim validate`: named checks of the engines against theory, against
//! each other and against the experiments, with a tolerance set from the
//! physics and written next to each check.
//!
//! A [`Check`] holds what was measured, the reference it is held against,
//! the tolerance and why that tolerance, and the verdict. Suites:
//!
//! - [`theory`]: the Jeffcott unbalance response (amplitude and phase) on
//!   both engines, natural frequencies, the equilibrium of eq. 3.53, the
//!   rolling backward-whirl ratio;
//! - [`cross`]: the exact ROM (parameters identified from the rig) against
//!   the rig, without contact, in sustained backward whirl, and per drive
//!   speed of a sweep (contact band, labels; [`speed_sweep`]: an ensemble
//!   of starts at each speed), with and without gravity;
//! - [`experiments`]: the rig against the observations of Ch. 2 and Fig. 4.1;
//! - [`dissertation`]: the dissertation's statements about its own ROM
//!   results (Sec. 3.4.2, Fig. 3.12).
//!
//! `fast` runs the subset that `cargo test --release` uses (the cheap ROM
//! checks and the short rig runs); the full suite is the documented command,
//! its last output in `docs/validation.md`.

pub mod cross;
pub mod dissertation;
pub mod experiments;
pub mod speed_sweep;
pub mod theory;

use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// How a measured value is held against its reference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Tolerance {
    /// |measured / reference - 1| <= value.
    Relative {
        /// The bound.
        value: f64,
    },
    /// |measured - reference| <= value.
    Absolute {
        /// The bound.
        value: f64,
    },
    /// measured <= reference (an upper bound).
    AtMost,
    /// measured >= reference (a lower bound).
    AtLeast,
}

/// The outcome of a check.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// Within the tolerance.
    Pass,
    /// Within twice the tolerance (reported, does not fail the suite).
    Marginal,
    /// Outside.
    Fail,
    /// Outside, as known and explained ([`Check::expected`]): reported with
    /// its reason, does not fail the suite.
    ExpectedFailure,
    /// A check expected to fail that passed (or was marginal): reported so
    /// that the expectation is reviewed; does not fail the suite.
    UnexpectedPass,
}

impl Verdict {
    /// The verdict as the reports write it.
    pub fn label(self) -> &'static str {
        match self {
            Verdict::Pass => "Pass",
            Verdict::Marginal => "Marginal",
            Verdict::Fail => "Fail",
            Verdict::ExpectedFailure => "Expected failure",
            Verdict::UnexpectedPass => "Unexpectedly passed",
        }
    }
}

/// One named check.
#[derive(Debug, Clone, Serialize)]
pub struct Check {
    /// Suite.
    pub suite: &'static str,
    /// Name (unique within the suite).
    pub name: String,
    /// What is measured, with its unit.
    pub metric: String,
    /// The measured value.
    pub measured: f64,
    /// The reference value.
    pub reference: f64,
    /// Where the reference comes from.
    pub source: String,
    /// The tolerance.
    pub tolerance: Tolerance,
    /// Why this tolerance (the physics or numerics that bound the error).
    pub reason: String,
    /// The verdict.
    pub verdict: Verdict,
    /// Why this check is expected to fail (a known discrepancy with the
    /// reference: a typo or limitation of the source, a statement a single
    /// run cannot settle), if it is.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub expected: Option<String>,
    /// What lies behind the number, where one line is not enough (a
    /// per-speed table, as Markdown).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub detail: Option<String>,
}

impl Check {
    /// A check with its verdict computed.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        suite: &'static str,
        name: impl Into<String>,
        metric: impl Into<String>,
        measured: f64,
        reference: f64,
        source: impl Into<String>,
        tolerance: Tolerance,
        reason: impl Into<String>,
    ) -> Self {
        let verdict = verdict(measured, reference, tolerance);
        Self {
            suite,
            name: name.into(),
            metric: metric.into(),
            measured,
            reference,
            source: source.into(),
            tolerance,
            reason: reason.into(),
            verdict,
            expected: None,
            detail: None,
        }
    }

    /// The check marked as expected to fail, for `reason`: a failure
    /// becomes [`Verdict::ExpectedFailure`], a pass or marginal result
    /// [`Verdict::UnexpectedPass`].
    pub fn expected_failure(mut self, reason: impl Into<String>) -> Self {
        self.verdict = match self.verdict {
            Verdict::Fail | Verdict::ExpectedFailure => Verdict::ExpectedFailure,
            _ => Verdict::UnexpectedPass,
        };
        self.expected = Some(reason.into());
        self
    }

    /// The check with a detail (Markdown) for the report.
    pub fn with_detail(mut self, detail: impl Into<String>) -> Self {
        self.detail = Some(detail.into());
        self
    }
}

/// The verdict of a measured value against its reference.
pub fn verdict(measured: f64, reference: f64, tol: Tolerance) -> Verdict {
    if !measured.is_finite() {
        return Verdict::Fail;
    }
    let (err, bound) = match tol {
        Tolerance::Relative { value } => ((measured / reference - 1.0).abs(), value),
        Tolerance::Absolute { value } => ((measured - reference).abs(), value),
        Tolerance::AtMost => {
            return if measured <= reference {
                Verdict::Pass
            } else {
                Verdict::Fail
            }
        }
        Tolerance::AtLeast => {
            return if measured >= reference {
                Verdict::Pass
            } else {
                Verdict::Fail
            }
        }
    };
    if err <= bound {
        Verdict::Pass
    } else if err <= 2.0 * bound {
        Verdict::Marginal
    } else {
        Verdict::Fail
    }
}

/// The suites by name.
pub const SUITES: [&str; 4] = ["theory", "cross", "experiments", "dissertation"];

/// Runs a suite (`all`, or one of [`SUITES`]); `fast` keeps the cheap checks.
/// Figures and the comparison's Rerun recording go to `outputs` when given.
/// Progress goes to `progress` (one line per check group).
pub fn run(
    suite: &str,
    fast: bool,
    outputs: Option<&std::path::Path>,
    progress: &mut dyn FnMut(&str),
) -> Vec<Check> {
    let mut out = Vec::new();
    let all = suite == "all";
    if all || suite == "theory" {
        out.extend(theory::checks(fast, progress));
    }
    if all || suite == "cross" {
        out.extend(cross::checks(fast, outputs, progress));
    }
    if all || suite == "experiments" {
        out.extend(experiments::checks(fast, progress));
    }
    if all || suite == "dissertation" {
        out.extend(dissertation::checks(progress));
        if !fast {
            out.extend(dissertation::return_to_centre_checks(progress));
        }
    }
    out
}

/// The check groups [`run`] announces through its `progress` (what the
/// progress of `drillsim validate` counts): per suite, fast and full.
pub fn groups(suite: &str, fast: bool) -> usize {
    let per: [(&str, usize, usize); 4] = [
        ("theory", 2, 5),
        ("cross", 2, 7),
        ("experiments", 0, 1),
        ("dissertation", 1, 2),
    ];
    per.iter()
        .filter(|(name, _, _)| suite == "all" || suite == *name)
        .map(|(_, f, full)| if fast { *f } else { *full })
        .sum()
}

fn tol_text(t: Tolerance) -> String {
    match t {
        Tolerance::Relative { value } => format!("±{:.3} %", value * 100.0),
        Tolerance::Absolute { value } => format!("±{value:.4}"),
        Tolerance::AtMost => "≤ reference".into(),
        Tolerance::AtLeast => "≥ reference".into(),
    }
}

/// The report as Markdown: a table, then the reasons.
pub fn markdown(checks: &[Check], command: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# drillsim validation\n");
    let _ = writeln!(
        s,
        "Command: `{command}` (drillsim {}).\n",
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(s, "{}.\n", count_line(checks));
    let _ = writeln!(
        s,
        "| suite | check | metric | measured | reference | tolerance | verdict |\n|---|---|---|---|---|---|---|"
    );
    for c in checks {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.6} | {:.6} | {} | **{:?}** |",
            c.suite,
            c.name,
            c.metric,
            c.measured,
            c.reference,
            tol_text(c.tolerance),
            c.verdict.label()
        );
    }
    let expected: Vec<&Check> = checks.iter().filter(|c| c.expected.is_some()).collect();
    if !expected.is_empty() {
        let _ = writeln!(s, "\n## Expected failures\n");
        for c in expected {
            let _ = writeln!(
                s,
                "- **{}/{}** ({}): {}",
                c.suite,
                c.name,
                c.verdict.label(),
                c.expected.as_deref().unwrap_or("")
            );
        }
    }
    let _ = writeln!(s, "\n## Sources and tolerances\n");
    for c in checks {
        let _ = writeln!(
            s,
            "- **{}/{}** ({}): reference: {}. Tolerance: {}",
            c.suite,
            c.name,
            c.verdict.label(),
            c.source,
            c.reason
        );
    }
    let details: Vec<&Check> = checks.iter().filter(|c| c.detail.is_some()).collect();
    if !details.is_empty() {
        let _ = writeln!(s, "\n## Details");
        for c in details {
            let _ = writeln!(
                s,
                "\n### {}/{}\n\n{}",
                c.suite,
                c.name,
                c.detail.as_deref().unwrap_or("")
            );
        }
    }
    s
}

/// (pass, marginal, fail) counts; a failure here is an unexpected one, the
/// only verdict that fails `drillsim validate` (exit code 1).
pub fn counts(checks: &[Check]) -> (usize, usize, usize) {
    let n = |v| checks.iter().filter(|c| c.verdict == v).count();
    (n(Verdict::Pass), n(Verdict::Marginal), n(Verdict::Fail))
}

/// "N checks: p pass, m marginal, f fail" and, where there are any, the
/// expected failures and unexpected passes.
pub fn count_line(checks: &[Check]) -> String {
    let (p, m, f) = counts(checks);
    let n = |v| checks.iter().filter(|c| c.verdict == v).count();
    let mut s = format!("{} checks: {p} pass, {m} marginal, {f} fail", checks.len());
    for (v, what) in [
        (Verdict::ExpectedFailure, "expected failure"),
        (
            Verdict::UnexpectedPass,
            "unexpectedly passed (review the expectation)",
        ),
    ] {
        if n(v) > 0 {
            let _ = write!(s, ", {} {what}", n(v));
        }
    }
    s
}

/// Every file `drillsim validate` writes into its output folder: the
/// reports, the figures and the recording of the cross suite. Each is
/// checked before the suite runs ([`crate::sink::guard::check_folder`]).
pub const OUTPUT_FILES: [&str; 6] = [
    "validation.md",
    "validation.json",
    "backward-whirl-rho.png",
    "backward-whirl-normal-force.png",
    "backward-whirl-whirl.png",
    "validation.rrd",
];

/// Writes `validation.md` and `validation.json` of `checks` into `out`
/// (atomically); the error names the file.
pub fn write_reports(out: &Path, checks: &[Check], command: &str) -> Result<(), String> {
    let md = markdown(checks, command);
    let json = serde_json::to_vec_pretty(checks).unwrap_or_default();
    for (name, bytes) in [
        ("validation.md", md.as_bytes()),
        ("validation.json", &json[..]),
    ] {
        crate::sink::write_atomic(&out.join(name), bytes).map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// The table `drillsim validate` prints: one line per check, then the counts
/// (`seconds` of wall time, the report in `report`).
pub fn table(checks: &[Check], seconds: f64, report: &Path) -> String {
    let mut s = String::new();
    for c in checks {
        let _ = writeln!(
            s,
            "{:<12} {:<44} {:>14.6} {:>14.6}  {}",
            c.suite,
            c.name,
            c.measured,
            c.reference,
            c.verdict.label()
        );
    }
    for c in checks.iter().filter(|c| c.expected.is_some()) {
        let _ = writeln!(
            s,
            "{} {}/{}: {}",
            c.verdict.label(),
            c.suite,
            c.name,
            c.expected.as_deref().unwrap_or("")
        );
    }
    let _ = writeln!(
        s,
        "{} ({seconds:.0} s); report in {}",
        count_line(checks),
        report.display()
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verdicts_follow_the_tolerance() {
        let r = Tolerance::Relative { value: 0.01 };
        assert_eq!(verdict(1.005, 1.0, r), Verdict::Pass);
        assert_eq!(verdict(1.015, 1.0, r), Verdict::Marginal);
        assert_eq!(verdict(1.03, 1.0, r), Verdict::Fail);
        assert_eq!(verdict(f64::NAN, 1.0, r), Verdict::Fail);
        assert_eq!(verdict(0.5, 1.0, Tolerance::AtMost), Verdict::Pass);
        assert_eq!(verdict(1.5, 1.0, Tolerance::AtMost), Verdict::Fail);
        assert_eq!(verdict(0.5, 1.0, Tolerance::AtLeast), Verdict::Fail);
    }

    #[test]
    fn an_expected_failure_that_passes_is_reported_for_review() {
        let c = |measured| {
            Check::new("t", "c", "m", measured, 1.0, "s", Tolerance::AtLeast, "r")
                .expected_failure("known")
        };
        assert_eq!(c(0.5).verdict, Verdict::ExpectedFailure);
        assert_eq!(c(1.5).verdict, Verdict::UnexpectedPass);
        assert_eq!(
            counts(&[c(0.5), c(1.5)]),
            (0, 0, 0),
            "neither fails the suite"
        );
    }
}
