//! The command line's definitions: what each subcommand takes (clap
//! derives the parser and `--help` from them), each subcommand and option
//! said in one line; the notes and examples after the options are in
//! `help.rs`. Parsing only parses: `main.rs` hands the values to
//! [`drillsim::cli`].

use clap::{Parser, Subcommand};
use drillsim::sink::rerun::target::RerunTarget;
use std::path::PathBuf;

const ALLOW_LARGE: &str = "Accept a scenario above the output limits (check, run, sweep)";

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
const QUIET: &str = "No progress on stderr (by default: a bar, or plain lines in a log)";

#[derive(Subcommand)]
pub enum Command {
    /// Run scenarios (none: the embedded default) into out/<name>
    Run {
        /// Scenario files (TOML) [default: the embedded default]
        scenarios: Vec<PathBuf>,
        /// Output folder [default: out/<name>; several scenarios: DIR/<name> each]
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Print each run's summary.json on one line (JSON Lines), no table
        #[arg(long)]
        json: bool,
        /// Also draw orbit.png, rho.png, phase-portrait.png and spectra.png
        #[arg(long)]
        plots: bool,
        /// Record for Rerun: save[=FILE], spawn, connect[=URL] or off (below)
        #[arg(long, value_name = "MODE")]
        rerun: Option<RerunTarget>,
        /// 3-D frames per simulated second in the recording [default: 60]
        #[arg(long, value_name = "HZ")]
        frame_rate: Option<f64>,
    },
    /// Run the grid of a scenario's [sweep] table (parallel, resumable)
    Sweep {
        /// Scenario file (TOML) with a [sweep] table
        scenario: PathBuf,
        /// Output folder [default: out/<scenario name>]
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Worker threads [default: one per core]
        #[arg(long, value_name = "N", default_value_t = 0, hide_default_value = true)]
        threads: usize,
        /// Run only slice I of N of the grid (1-based); join the shards with `merge`
        #[arg(long, value_name = "I/N")]
        shard: Option<String>,
    },
    /// Join the folders of a sharded sweep and write its outputs
    Merge {
        /// Shard folders of one sweep
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output folder [default: the first DIR]
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
    /// Check a scenario or a grid without running it; print the output estimate
    Check {
        /// Scenario file (TOML)
        scenario: PathBuf,
        /// No progress on stderr (a grid's points, checked one by one)
        #[arg(long)]
        quiet: bool,
    },
    /// Print the static equilibrium (eq. 3.53) and the Jacobian's eigenvalues
    Eigen {
        /// Scenario file (TOML): its model and rig (its drive is ignored)
        scenario: PathBuf,
        /// Include the contact spring (lambda = 1) even off the shell, as Sec. 3.2.2
        #[arg(long)]
        contact: bool,
        /// Print JSON
        #[arg(long)]
        json: bool,
    },
    /// Write a rig as URDF from its physical parameters (none: the lab rig)
    Model {
        /// Rig file (TOML) [default: the lab rig, 8 rod segments]
        rig: Option<PathBuf>,
        /// Write the URDF to FILE (atomically) instead of stdout
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
        /// Print where each of the rig's values comes from instead (Markdown)
        #[arg(long)]
        provenance: bool,
    },
    /// Run the validation suite (theory, ROM against rig, experiments)
    Validate {
        /// Suite: all, theory, cross, experiments or dissertation
        #[arg(default_value = "all", hide_possible_values = true, value_parser = ["all", "theory", "cross", "experiments", "dissertation"])]
        suite: String,
        /// Output folder
        #[arg(long, value_name = "DIR", default_value = "out/validation")]
        out: PathBuf,
        /// Only the fast subset (the one `cargo test --release` runs)
        #[arg(long)]
        fast: bool,
    },
    /// Identify a reduced-order model of a URDF rig and write its scenario
    Reduce {
        /// The rig (URDF)
        urdf: PathBuf,
        /// Write the ROM scenario to FILE (atomically) [default: stdout]
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
        /// The ROM: rom.exact3 or rom.liao3
        #[arg(long, default_value = "rom.exact3", hide_possible_values = true, value_parser = ["rom.exact3", "rom.liao3"])]
        model: String,
        /// Drive speed of the scenario [rpm]
        #[arg(long, value_name = "RPM", default_value_t = 73.8)]
        speed_rpm: f64,
        /// Friction pair of the scenario
        #[arg(long, default_value = "rubber-aluminium")]
        pair: String,
    },
    /// Time the engines (as `cargo bench`), or the Figs. 4.6-4.8 sweep
    Bench {
        /// Repetitions of each single-run benchmark
        #[arg(long, default_value_t = 7)]
        reps: usize,
        /// Engine: rom (the ROMs), rapier (the rig) or all
        #[arg(long, default_value = "rom", hide_possible_values = true, value_parser = ["rom", "rapier", "all"])]
        engine: String,
        /// Time the Figs. 4.6-4.8 grid (351 runs of 60 s) on MODEL: exact3 or liao3
        #[arg(long, value_name = "MODEL")]
        grid: Option<String>,
        /// Worker threads of the grid benchmark [default: one per core]
        #[arg(long, value_name = "N", default_value_t = 0, hide_default_value = true)]
        threads: usize,
        /// With --engine rapier: the rig beside another engine (mujoco)
        #[arg(long, value_name = "ENGINE", hide_possible_values = true, value_parser = ["mujoco"])]
        against: Option<String>,
    },
    /// Follow the steady states of a speed-driven ROM or rig through one of its keys
    Continue {
        /// Scenario file (TOML) of rom.exact3, rom.liao3 or rapier with a speed drive
        scenario: PathBuf,
        /// The parameter: a numeric scenario key
        #[arg(long, value_name = "KEY", default_value = "drive.speed_rpm")]
        param: String,
        /// The parameter's other end (the branch runs from the scenario's value)
        #[arg(long, value_name = "VALUE", allow_negative_numbers = true)]
        to: f64,
        /// Output folder [default: out/continue/<scenario name>]
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// At most N points on the branch
        #[arg(long, value_name = "N", default_value_t = 200)]
        max_points: usize,
        /// Largest step, in scaled arclength (below)
        #[arg(long, value_name = "DS", default_value_t = 0.1)]
        ds_max: f64,
        /// A sweep folder over the same key: its runs as grey dots behind the branches
        #[arg(long, value_name = "DIR")]
        sweep: Option<PathBuf>,
        /// A second key: each grazing of an equilibrium branch followed in both keys
        #[arg(long, value_name = "KEY", requires = "to2")]
        param2: Option<String>,
        /// The second key's other end
        #[arg(
            long,
            value_name = "VALUE",
            allow_negative_numbers = true,
            requires = "param2"
        )]
        to2: Option<f64>,
    },
    /// Calibrate a rig's free parameters on declared observations (resumable)
    Calibrate {
        /// Calibration spec (TOML)
        spec: PathBuf,
        /// Output folder [default: out/calibrate/<spec name>]
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Worker threads [default: one per core]
        #[arg(long, value_name = "N", default_value_t = 0, hide_default_value = true)]
        threads: usize,
    },
    /// Judge a sweep against the experiment's observations
    Judge(crate::judge_args::Judge),
}
