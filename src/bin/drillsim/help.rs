//! What each subcommand's `--help` says after its options: notes (what it
//! writes, its exit codes, where the docs explain it) and, last, examples
//! (as cargo's and rg's help end), added to the definitions of
//! [`crate::args`] before parsing. `tests/it/docs/` builds the same
//! [`command`]: every subcommand must have a page here, and every example
//! must parse.

use crate::args::Cli;
use clap::{CommandFactory, FromArgMatches};

/// One subcommand's text after its options.
pub struct Page {
    /// The subcommand.
    pub name: &'static str,
    /// Notes, wrapped at 78 columns.
    pub notes: &'static str,
    /// Examples: (command line, what it does).
    pub examples: &'static [(&'static str, &'static str)],
}

/// Every subcommand's page.
pub const PAGES: &[Page] = &[
    Page {
        name: "run",
        notes: "\
Without SCENARIO, runs the embedded default: the lab rig (Sec. 2.1, Table 3.3)
as a multibody in Rapier, 28 g at e = 0.0635 m, rubber-aluminium, run up from
50 to 73.8 rpm, 20 s. Each run writes samples.csv and summary.json into its
folder; with several scenarios one recording holds them all, on one timeline.

--rerun MODE: save[=FILE] (default recording.rrd in the run's folder;
compare.rrd beside the runs' folders for several scenarios), spawn (start a
viewer; falls back to save), connect[=URL] (a running viewer, default
rerun+http://127.0.0.1:9876/proxy; falls back to save), off. Overrides the
scenario's [output] rerun.

Exit codes: 1 diverged (samples kept), 2 refused, 130 interrupted.
Outputs: docs/outputs.md; scenario files: docs/scenarios.md.",
        examples: &[
            ("drillsim run", "the embedded default (the rig, 20 s)"),
            ("drillsim run --rerun save --plots", "the same, recorded, with the figures"),
            (
                "drillsim run scenarios/fig-3.7.toml scenarios/fig-3.8.toml --rerun save=compare.rrd",
                "two runs in one recording, to compare",
            ),
            ("drillsim run scenarios/rom-default.toml --json", "the summary as JSON on stdout"),
        ],
    },
    Page {
        name: "sweep",
        notes: "\
Writes runs.csv, poincare.csv, sweep.json and the figures (characteristic.png,
extremes.png, phase-map.png) into the output folder. Resumable: run the same
command again after an interruption and the points already done are kept.
Exit 0 also with failed points (listed in runs.csv); 2 refused; 130
interrupted. Grids and their outputs: docs/sweeps.md.",
        examples: &[
            (
                "drillsim sweep scenarios/sweep-fig-4.7-exact3.toml --threads 2",
                "Fig. 4.7 (117 runs) on 2 threads",
            ),
            (
                "drillsim sweep scenarios/sweep-figs-4.6-4.8-exact3.toml --shard 1/2 --out out/shard-1",
                "the first half of a grid (then `merge`)",
            ),
        ],
    },
    Page {
        name: "merge",
        notes: "\
Exit 1 if points are missing (naming the shards that lack them). Sharded
sweeps and Slurm: docs/sweeps.md.",
        examples: &[(
            "drillsim merge out/shard-1 out/shard-2 --out out/figs",
            "join two shards and write the sweep's outputs",
        )],
    },
    Page {
        name: "check",
        notes: "\
Every grid point of a sweep is checked too. Exit 2 if refused, naming the
file, the key, the value and the rule. The schema: docs/scenarios.md; the
output limits (--allow-large): docs/safety.md.",
        examples: &[(
            "drillsim check scenarios/sweep-figs-4.6-4.8-exact3.toml",
            "every grid point checked, the output estimated",
        )],
    },
    Page {
        name: "eigen",
        notes: "The models: docs/models.md and docs/equations.md.",
        examples: &[(
            "drillsim eigen scenarios/rom-default.toml --contact",
            "the equilibrium's eigenvalues with the contact spring",
        )],
    },
    Page {
        name: "model",
        notes: "\
RIG has the tables top_disc, rod, bottom_disc, imbalance and shell (see
models/lab-rig-nominal.toml). Exit 2 if refused. The drillsim: elements of the
URDF: docs/urdf-extension.md.",
        examples: &[
            ("drillsim model --out lab-rig.urdf", "the lab rig as URDF"),
            ("drillsim model models/lab-rig-nominal.toml", "a rig file as URDF, on stdout"),
            ("drillsim model --provenance", "where each of the lab rig's values comes from"),
        ],
    },
    Page {
        name: "validate",
        notes: "\
Prints a table and writes validation.md, validation.json, the ROM-rig overlays
and validation.rrd. Exit 0: no check failed (expected failures, known
discrepancies with their reason in the report, and unexpected passes do not
count); 1: a check failed. The checks: docs/checks.md.",
        examples: &[
            ("drillsim validate --fast", "the subset `cargo test --release` runs"),
            ("drillsim validate theory --out out/theory", "the checks against theory only"),
        ],
    },
    Page {
        name: "reduce",
        notes: "\
Identifies the ROM from static tests on the multibody model (5-10 s) and
prints its parameters beside beam theory. The table goes to stderr either
way, so `drillsim reduce X > s.toml` gives a scenario file. docs/rig.md.",
        examples: &[(
            "drillsim reduce models/lab-rig-nominal.urdf --out rom.toml",
            "a rom.exact3 scenario with the rig's parameters",
        )],
    },
    Page {
        name: "bench",
        notes: "\
--against mujoco runs benches/mujoco_rig.py in its own venv (pinned MuJoCo,
made on first use). The figures and how to reproduce them:
docs/performance.md.",
        examples: &[
            ("drillsim bench --engine rapier --reps 5", "the rig's cost per step and accuracy"),
            ("drillsim bench --grid exact3 --threads 2", "time the Figs. 4.6-4.8 sweep (351 runs)"),
            ("drillsim bench --engine rapier --against mujoco", "the rig in drillsim and in MuJoCo"),
        ],
    },
    Page {
        name: "continue",
        notes: "\
Follows the branch through the state the scenario's own run ends in, with its
stability (Floquet multipliers) and special points (folds, period doublings,
tori, grazings, stick onsets); writes branches.csv, points.csv,
continuation.json and bifurcation.png (with --param2 also curves.csv and
two-parameter.png). --ds-max is in scaled arclength: the parameter in units
of 10 rpm for the speed, of its own start value otherwise (the rig's: of its
start value always). On a rapier scenario the steady states are those of the
engine's own step map (a point costs about a second; no --param2).
docs/continuation.md.",
        examples: &[
            (
                "drillsim continue scenarios/continue-rig-forward-slide.toml --to 150 --ds-max 0.5",
                "the rig's forward slide on the wall, up to its fold",
            ),
            (
                "drillsim continue scenarios/continue-exact3-backward-whirl.toml --to 40",
                "the rolling whirl from 150 down to 40 rpm",
            ),
            (
                "drillsim continue scenarios/continue-exact3-centred.toml --to 30 --param2 rig.m_b --to2 0.08",
                "its grazings against the imbalance too",
            ),
        ],
    },
    Page {
        name: "judge",
        notes: "\
Judges a finished sweep against the observations file: the share of each
ensemble showing each observation at each speed, the verdicts and the scores
(training fit; held out: agree / partly / disagree); writes judge.md (the
table of docs/experiment.md) and judge.json. Reads SWEEP_DIR/manifest.json,
runs.csv and, if present, shares.csv (checked against runs.csv); never
through a link. The rule is the observations file's [rule]. Nothing is
written unless everything was read and judged. Exit 2 a file, folder or
option refused, 3 an I/O failure, 4 the output folder locked.
docs/experiment.md, \"Judging\".",
        examples: &[(
            "drillsim judge docs/experiment/sweep-predict-28g-run-up-rom docs/observations.toml --out out/judge-rom",
            "the ROM's prediction sweep judged (the table of docs/experiment.md)",
        )],
    },
    Page {
        name: "calibrate",
        notes: "\
Every candidate of the spec's grid runs each observation's scenario; writes
calibration.md, calibration.json and the calibrated rig (TOML and URDF).
Resumable: run the same command again after an interruption and the
candidates already evaluated are kept. Exit 2 if the spec is refused. The
spec: docs/calibration.md.",
        examples: &[(
            "drillsim calibrate scenarios/calibration/lab-rig.toml --threads 2",
            "the lab rig's calibration (about 3 min on 2 cores)",
        )],
    },
];

/// Column of the examples' descriptions.
const WHAT_AT: usize = 48;

/// A page's text after the options: its notes, then its examples.
fn after_help(page: &Page) -> String {
    let mut text = format!("{}\n\nExamples:\n", page.notes);
    for (line, what) in page.examples {
        if line.len() + 4 <= WHAT_AT {
            text.push_str(&format!("  {line:<w$}{what}\n", w = WHAT_AT - 2));
        } else {
            text.push_str(&format!("  {line}\n{:w$}{what}\n", "", w = WHAT_AT));
        }
    }
    text.trim_end().to_string()
}

/// The command line's parser with every page after its subcommand's options
/// (panics on a page whose subcommand does not exist).
pub fn command() -> clap::Command {
    let mut cmd = Cli::command();
    for page in PAGES {
        cmd = cmd.mut_subcommand(page.name, |c| c.after_help(after_help(page)));
    }
    cmd
}

/// Parses the command line (exits with clap's message on an error).
pub fn parse() -> Cli {
    Cli::from_arg_matches(&command().get_matches()).unwrap_or_else(|e| e.exit())
}
