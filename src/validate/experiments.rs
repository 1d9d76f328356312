//! The rig against the experiments of Ch. 2 and Fig. 4.1: the shipped
//! `scenarios/exp-*.toml` (run up to speed in 8 s and held, 20 s), judged by
//! what the text reports at each speed.

use super::{Check, Tolerance};
use crate::sink::summary::{Statistics, SummaryAccumulator};
use std::path::Path;

const SUITE: &str = "experiments";

/// Runs a shipped scenario and returns its statistics after the transient.
fn stats(file: &str) -> Option<Statistics> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(file);
    let sc = crate::run::load(&path).ok()?;
    let mut acc = SummaryAccumulator::new(sc.transient);
    crate::run::run_into(&sc, &mut acc).ok()?;
    acc.statistics()
}

/// What the experiment showed at one scenario.
enum Expect {
    /// No contact.
    Centred,
    /// Some contact.
    Contact,
    /// Contact with the orbit against the drive.
    BackwardWhirl,
}

/// The experiment checks (none in the fast subset: each is a 20 s rig run).
pub fn checks(fast: bool, progress: &mut dyn FnMut(&str)) -> Vec<Check> {
    let mut out = Vec::new();
    if fast {
        return out;
    }
    let cases = [
        ("exp-fig-2.8a-37.5rpm.toml", Expect::Centred, "Fig. 2.8a: rotation about the centre at 37.5 rpm (28 g, rubber-Al)"),
        ("exp-fig-2.9-al-al-37.5rpm.toml", Expect::Centred, "Fig. 2.9: no contact at 37.5 rpm (Al-Al)"),
        ("exp-fig-4.1b-61.7g-28.3rpm.toml", Expect::Centred, "Fig. 4.1b: rotation about the centre at 28.3 rpm (61.7 g)"),
        ("exp-fig-2.8b-55.4rpm.toml", Expect::Contact, "Fig. 2.8b / Sec. 4.1: contact from about 55 rpm (bumping)"),
        ("exp-fig-2.8c-73.8rpm.toml", Expect::Contact, "Fig. 2.8c: whirl along the shell at 73.8 rpm (the 28 g band is 55-82 rpm)"),
        ("exp-fig-2.8d-81.6rpm.toml", Expect::BackwardWhirl, "Fig. 2.8d: bumping, then backward whirl at 81.6 rpm"),
        ("exp-fig-2.8e-92.5rpm.toml", Expect::Centred, "Fig. 2.8e: back to the centre at 92.5 rpm (28 g)"),
        ("exp-fig-2.8f-148.2rpm.toml", Expect::Centred, "Fig. 2.8f: rotation about the centre at 148.2 rpm"),
        ("exp-fig-2.10-al-al-83.1rpm.toml", Expect::Contact, "Fig. 2.10: bumping, then forward whirl at 83.1 rpm (Al-Al)"),
        ("exp-fig-2.11-2.14-rubber-rubber-55.6rpm.toml", Expect::BackwardWhirl, "Figs. 2.13-2.14: high friction turns the contact into backward whirl (55.6 rpm, rubber-rubber)"),
        ("exp-fig-4.1c-61.7g-74rpm.toml", Expect::Contact, "Fig. 4.1c: forward whirl at 74 rpm (61.7 g)"),
        ("exp-fig-4.1d-61.7g-92.5rpm.toml", Expect::Contact, "Fig. 4.1d: bumping at 92.5 rpm (61.7 g keeps contact beyond 82 rpm)"),
        ("exp-fig-4.1e-61.7g-130rpm.toml", Expect::Contact, "Fig. 4.1e / 4.3b: 61.7 g keeps contact up to about 130 rpm"),
    ];
    let mut backward_ratio = None;
    progress(&format!(
        "experiments: {} rig runs of 20 s (scenarios/exp-*.toml), in parallel",
        cases.len()
    ));
    use rayon::prelude::*;
    let results: Vec<Option<Statistics>> = cases.par_iter().map(|c| stats(c.0)).collect();
    for ((file, expect, source), result) in cases.into_iter().zip(results) {
        let Some(s) = result else {
            out.push(Check::new(
                SUITE,
                file,
                "the run",
                f64::NAN,
                0.0,
                source,
                Tolerance::AtMost,
                "the scenario must run",
            ));
            continue;
        };
        let name = file.trim_end_matches(".toml").trim_start_matches("exp-");
        match expect {
            Expect::Centred => out.push(Check::new(
                SUITE,
                name,
                "contact fraction after the transient",
                s.contact_fraction,
                0.0,
                source,
                Tolerance::AtMost,
                "the experiment saw no contact",
            )),
            Expect::Contact => out.push(Check::new(
                SUITE,
                name,
                "contact fraction after the transient",
                s.contact_fraction,
                0.01,
                source,
                Tolerance::AtLeast,
                "the experiment saw contact (bumping or whirl along the shell)",
            )),
            Expect::BackwardWhirl => {
                out.push(Check::new(
                    SUITE,
                    name,
                    "whirl over drive in contact (negative: backward)",
                    if s.contact_fraction > 0.01 {
                        s.whirl_over_drive
                    } else {
                        f64::INFINITY
                    },
                    0.0,
                    source,
                    Tolerance::AtMost,
                    "the experiment saw the rotor orbit against the drive while in contact",
                ));
                if s.contact_fraction > 0.5 && s.whirl_over_drive < 0.0 {
                    backward_ratio = Some(s.whirl_over_spin.abs());
                }
            }
        }
    }
    out.push(Check::new(
        SUITE,
        "backward-whirl-frequency-ratio",
        "magnitude of whirl / spin in the rig's backward whirl",
        backward_ratio.unwrap_or(f64::NAN),
        4.05,
        "Sec. 2.3.4: the experiment's backward-whirl frequency ratio 4.05 (theory d/(D-d) = 3.90)",
        Tolerance::Relative { value: 0.05 },
        "the experiment's ratio is read off video frames and spectra, and exceeds the rolling theory by 3.9 %; 5 %",
    ));
    out
}
