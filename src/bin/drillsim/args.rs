//! The command line's definitions: what each subcommand takes (clap
//! derives the parser and `--help` from them). Parsing only parses:
//! `main.rs` hands the values to [`drillsim::cli`].

use clap::{Parser, Subcommand};
use drillsim::sink::rerun::target::RerunTarget;
use std::path::PathBuf;

const ALLOW_LARGE: &str = "check, run, sweep: accept a scenario above the output limits (README)";

/// Drill-string dynamics: reduced-order models of a lab-scale drill string
/// whose bottom disc bumps, rolls and sticks against a borehole shell.
#[derive(Parser)]
#[command(name = "drillsim", version, about, long_about = None, after_help = drillsim::exit::HELP)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    #[arg(long, global = true, help = ALLOW_LARGE)]
    pub allow_large: bool,
    #[arg(long, global = true, help = QUIET)]
    pub quiet: bool,
}
const QUIET: &str = "run, sweep, validate, reduce, bench: no progress on stderr (by default a bar on a terminal, else a plain line at each tenth of the work or every 30 s)";

#[derive(Subcommand)]
pub enum Command {
    /// Run scenarios and write samples.csv and summary.json for each.
    ///
    /// Without SCENARIO, runs the embedded default: the lab rig (Sec. 2.1,
    /// Table 3.3) as a multibody in Rapier, 28 g at e = 0.0635 m,
    /// rubber-aluminium, run up from 50 to 73.8 rpm, 20 s. With several
    /// scenarios each run goes to DIR/<name> and one recording (--rerun)
    /// holds them all under their names, on one timeline.
    /// Exit codes (`drillsim --help`): 1 diverged (samples kept), 130 interrupted.
    Run {
        /// Scenario files (TOML). Omit for the embedded default.
        scenarios: Vec<PathBuf>,
        /// Output folder [default: out/<scenario name>; with several
        /// scenarios: DIR/<name> each, default out/<name>].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Print each run's summary.json object on one line (JSON Lines)
        /// instead of a table.
        #[arg(long)]
        json: bool,
        /// Also draw orbit.png, rho.png, phase-portrait.png and spectra.png.
        #[arg(long)]
        plots: bool,
        /// Rerun recording: save[=FILE] (default recording.rrd in the run's
        /// folder; compare.rrd beside the runs' folders for several
        /// scenarios), spawn (start a viewer; falls back to save), connect[=URL]
        /// (a running viewer, default rerun+http://127.0.0.1:9876/proxy;
        /// falls back to save), off. Overrides the scenario's [output] rerun.
        #[arg(long, value_name = "MODE")]
        rerun: Option<RerunTarget>,
        /// 3-D frames per simulated second in the recording [default: the
        /// scenario's [output] frame_rate, 60].
        #[arg(long, value_name = "HZ")]
        frame_rate: Option<f64>,
    },
    /// Run the grid of a scenario's [sweep] table: runs.csv, poincare.csv,
    /// sweep.json and the figures in the output folder.
    ///
    /// Resumable: run the same command again after an interruption and the
    /// points already done are kept. Exit 0 also with failed points; 130 interrupted.
    Sweep {
        /// Scenario file (TOML) with a [sweep] table.
        scenario: PathBuf,
        /// Output folder [default: out/<scenario name>].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Worker threads [default: one per core].
        #[arg(long, value_name = "N", default_value_t = 0)]
        threads: usize,
        /// Run only slice I of N of the grid (1-based; chains are dealt
        /// round-robin); join the shard folders with `drillsim merge`.
        #[arg(long, value_name = "I/N")]
        shard: Option<String>,
    },
    /// Join the folders of a sharded sweep and write its outputs.
    Merge {
        /// Shard folders of one sweep.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output folder [default: the first DIR].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
    /// Validate a scenario file without running it (exit code 2 if refused).
    Check {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// No progress on stderr (a grid's points, checked one by one).
        #[arg(long)]
        quiet: bool,
    },
    /// Print the static equilibrium (eq. 3.53) and the Jacobian's eigenvalues there.
    Eigen {
        /// Scenario file (TOML); its model and rig are used, its drive is ignored.
        scenario: PathBuf,
        /// Include the contact spring (lambda = 1) even where the equilibrium
        /// does not touch the shell, as Sec. 3.2.2 does.
        #[arg(long)]
        contact: bool,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Write a rig as URDF (stdout, or --out FILE) from its physical parameters.
    ///
    /// RIG is a TOML file with the tables top_disc, rod, bottom_disc,
    /// imbalance and shell (see models/lab-rig-nominal.toml); without it, the lab rig
    /// of Sec. 2.1 / Table 3.3 with 8 rod segments. Exit code 2 if refused.
    Model {
        /// Rig file (TOML). Omit for the lab rig.
        rig: Option<PathBuf>,
        /// Write the URDF to this file (atomically) instead of stdout.
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
        /// Print where each parameter's value comes from instead (Markdown).
        #[arg(long)]
        provenance: bool,
    },
    /// Run the validation suite: checks against theory, ROM against the rig,
    /// the rig against the experiments. Prints a table, writes
    /// validation.md and validation.json. Exit code 0: no check failed
    /// (expected failures, a known discrepancy with its reason in the
    /// report, and unexpected passes do not count); 1: a check failed.
    Validate {
        /// Suite: all, theory, cross, experiments, dissertation.
        #[arg(default_value = "all", value_parser = ["all", "theory", "cross", "experiments", "dissertation"])]
        suite: String,
        /// Output folder.
        #[arg(long, value_name = "DIR", default_value = "out/validation")]
        out: PathBuf,
        /// Only the fast subset (the one `cargo test --release` runs).
        #[arg(long)]
        fast: bool,
    },
    /// Identify a reduced-order model of a URDF rig from static tests on the
    /// multibody model, print its parameters beside beam theory, and write a
    /// ROM scenario that uses them.
    Reduce {
        /// The rig (URDF).
        urdf: PathBuf,
        /// Write the ROM scenario here (atomically) [default: stdout]. The
        /// table goes to stderr either way, so `drillsim reduce X > s.toml`
        /// gives a scenario file (as `model` writes its URDF to stdout).
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
        /// The ROM of the scenario.
        #[arg(long, default_value = "rom.exact3", value_parser = ["rom.exact3", "rom.liao3"])]
        model: String,
        /// Drive speed of the scenario [rpm].
        #[arg(long, default_value_t = 73.8)]
        speed_rpm: f64,
        /// Friction pair of the scenario.
        #[arg(long, default_value = "rubber-aluminium")]
        pair: String,
    },
    /// Time the engines (the same suite as `cargo bench`), or with --grid
    /// the Figs. 4.6-4.8 sweep (351 runs of 60 s).
    Bench {
        /// Repetitions of each single-run benchmark.
        #[arg(long, default_value_t = 7)]
        reps: usize,
        /// Which engine: rom (the reduced-order models), rapier (the
        /// multibody rig's cost per step and impact accuracy), or all.
        #[arg(long, default_value = "rom", value_parser = ["rom", "rapier", "all"])]
        engine: String,
        /// Time the Figs. 4.6-4.8 grid on this model instead (exact3 or liao3).
        #[arg(long, value_name = "MODEL")]
        grid: Option<String>,
        /// Worker threads of the grid benchmark [default: one per core].
        #[arg(long, value_name = "N", default_value_t = 0)]
        threads: usize,
        /// With --engine rapier: the rig side by side with another engine
        /// (mujoco: benches/mujoco_rig.py in its own venv, pinned MuJoCo).
        #[arg(long, value_name = "ENGINE", value_parser = ["mujoco"])]
        against: Option<String>,
    },
    /// Follow the steady states of a speed-driven scenario (rom.exact3,
    /// rom.liao3, or the multibody rig) in one of its keys: the branch through the state the
    /// scenario's own run ends in, with its stability (Floquet multipliers)
    /// and special points (folds, period doublings, tori, grazings, stick
    /// onsets); writes branches.csv, points.csv, continuation.json and
    /// bifurcation.png.
    ///
    /// Example: drillsim continue scenarios/continue-exact3-backward-whirl.toml --to 40
    Continue {
        /// Scenario file (TOML) of rom.exact3, rom.liao3 or rapier with a speed drive.
        scenario: PathBuf,
        /// The parameter: a numeric scenario key (e.g. drive.speed_rpm,
        /// rig.m_b, contact.mu).
        #[arg(long, value_name = "KEY", default_value = "drive.speed_rpm")]
        param: String,
        /// The parameter's other end (the branch runs from the scenario's
        /// value towards it).
        #[arg(long, value_name = "VALUE", allow_negative_numbers = true)]
        to: f64,
        /// Output folder [default: out/continue/<scenario name>].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// At most this many points on the branch.
        #[arg(long, value_name = "N", default_value_t = 200)]
        max_points: usize,
        /// Largest step (scaled arclength: the parameter in units of 10 rpm
        /// for the speed, of its own start value otherwise).
        #[arg(long, value_name = "DS", default_value_t = 0.1)]
        ds_max: f64,
        /// A sweep folder over the same key: its runs as grey dots behind
        /// the branches (each run's rho_max).
        #[arg(long, value_name = "DIR")]
        sweep: Option<PathBuf>,
        /// A second key: each grazing of an equilibrium branch is continued
        /// in --param and this key, from the scenario's value to --to2
        /// (curves.csv, two-parameter.png).
        #[arg(long, value_name = "KEY", requires = "to2")]
        param2: Option<String>,
        /// The second key's other end.
        #[arg(
            long,
            value_name = "VALUE",
            allow_negative_numbers = true,
            requires = "param2"
        )]
        to2: Option<f64>,
    },
    /// Calibrate a rig's free parameters on declared observations: every
    /// candidate of the spec's grid runs each observation's scenario;
    /// writes calibration.md/.json and the calibrated rig (TOML + URDF).
    ///
    /// Resumable: run the same command again after an interruption and the
    /// candidates already evaluated are kept. Exit 2 if the spec is refused.
    Calibrate {
        /// Calibration spec (TOML; see docs/calibration.md).
        spec: PathBuf,
        /// Output folder [default: out/calibrate/<spec name>].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Worker threads [default: one per core].
        #[arg(long, value_name = "N", default_value_t = 0)]
        threads: usize,
    },
    /// Judge a sweep against the experiment's observations: judge.md, judge.json.
    #[command(long_about = drillsim::judge::HELP)]
    Judge(crate::judge_args::Judge),
}
