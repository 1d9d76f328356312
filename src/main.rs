//! The `drillsim` command line: a thin layer over the library.

use clap::{Parser, Subcommand};
use drillsim::record::Outcome;
use drillsim::scenario::{self, Scenario};
use drillsim::sink::rerun::target::{plan, RerunTarget};
use drillsim::sink::rerun::{record_run, Recording};
use drillsim::sink::summary::Statistics;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Drill-string dynamics: reduced-order models of a lab-scale drill string
/// whose bottom disc bumps, rolls and sticks against a borehole shell.
#[derive(Parser)]
#[command(name = "drillsim", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run scenarios and write samples.csv and summary.json for each.
    ///
    /// Without SCENARIO, runs the embedded default: the lab rig of Table 3.3
    /// with 28 g at e = 0.0635 m, 55.6 rpm, mu = 0.3, 60 s. With several
    /// scenarios each run goes to DIR/<name> and one recording (--rerun)
    /// holds them all under their names, on one timeline.
    /// Exit code 0: completed; 1: a simulation diverged (the samples up to
    /// then are kept); 2: a scenario or the recording destination was refused.
    Run {
        /// Scenario files (TOML). Omit for the embedded default.
        scenarios: Vec<PathBuf>,
        /// Output folder [default: out/<scenario name>; with several
        /// scenarios: DIR/<name> each, default out/<name>].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Print the summary as JSON instead of a table.
        #[arg(long)]
        json: bool,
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
    /// Validate a scenario file without running it (exit code 2 if refused).
    Check {
        /// Scenario file (TOML).
        scenario: PathBuf,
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
    /// Time the engines (the same suite as `cargo bench`).
    Bench {
        /// Repetitions of each single-run benchmark.
        #[arg(long, default_value_t = 7)]
        reps: usize,
    },
}

fn load(path: Option<&Path>) -> Result<Scenario, ExitCode> {
    match path {
        None => Ok(scenario::default_scenario()),
        Some(p) => scenario::load(p).map_err(|e| {
            eprintln!("error: {e}");
            eprintln!(
                "hint: `drillsim check FILE` validates a scenario; see README.md for the schema"
            );
            ExitCode::from(2)
        }),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Check { scenario } => match load(Some(&scenario)) {
            Ok(sc) => {
                println!(
                    "{}: ok ({}, {} s, hash {})",
                    scenario.display(),
                    sc.model.name(),
                    sc.duration,
                    sc.hash()
                );
                ExitCode::SUCCESS
            }
            Err(code) => code,
        },
        Command::Run {
            scenarios,
            out,
            json,
            rerun,
            frame_rate,
        } => run(scenarios, out, json, rerun, frame_rate),
        Command::Eigen {
            scenario,
            contact,
            json,
        } => {
            let sc = match load(Some(&scenario)) {
                Ok(sc) => sc,
                Err(code) => return code,
            };
            let r = drillsim::eigen::eigen(&sc, contact);
            if json {
                println!("{}", serde_json::to_string_pretty(&r).unwrap_or_default());
            } else {
                println!(
                    "model {}  contact (lambda=1): {}  coordinates: {}",
                    r.model,
                    r.contact,
                    r.coordinates.join(", ")
                );
                println!("equilibrium rho = {:.6e} m (eq. 3.53), theta = alpha, phi = 0; residual |dU/dq| = {:.2e}", r.rho, r.residual);
                for (re, im) in &r.eigenvalues {
                    println!("  {re:+.6e} {im:+.6e}i");
                }
            }
            ExitCode::SUCCESS
        }
        Command::Bench { reps } => {
            for r in drillsim::bench::rom_suite(reps.max(1)) {
                println!(
                    "{:<62} median {:>9.3} ms  min {:>9.3} ms  ({} steps, {} evaluations)",
                    r.name,
                    r.median * 1e3,
                    r.min * 1e3,
                    r.steps,
                    r.evaluations
                );
            }
            ExitCode::SUCCESS
        }
    }
}

fn print_report(
    sc: &Scenario,
    dir: &Path,
    report: &drillsim::run::RunReport,
    stats: &Option<Statistics>,
    json: bool,
) {
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&(report, stats)).unwrap_or_default()
        );
        return;
    }
    println!("{:<22} {}", "model", sc.model.name());
    println!(
        "{:<22} {:.3} s wall, {} steps, {} events",
        "integration", report.wall_time, report.stats.steps, report.stats.events
    );
    if let Some(s) = stats {
        println!(
            "{:<22} {:.3} .. {:.3} s",
            "statistics window", s.window_start, s.window_end
        );
        println!(
            "{:<22} {:.5} / {:.5} m (clearance {:.5} m)",
            "rho max / min",
            s.rho_max,
            s.rho_min,
            sc.params.clearance()
        );
        println!("{:<22} {:.3}", "contact fraction", s.contact_fraction);
        println!("{:<22} {:.3}", "stick fraction", s.stick_fraction);
        println!(
            "{:<22} {:.3} ({:?})",
            "whirl / drive", s.whirl_over_drive, s.whirl_direction
        );
        println!(
            "{:<22} {:.3} (rolling: {:.3})",
            "whirl / spin",
            s.whirl_over_spin,
            -sc.params.backward_whirl_ratio()
        );
    }
    println!("{:<22} {}", "outputs", dir.display());
}

/// One run's outputs, or a recording's destination: refused before any run.
fn refuse(msg: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(2)
}

fn run(
    paths: Vec<PathBuf>,
    out: Option<PathBuf>,
    json: bool,
    rerun: Option<RerunTarget>,
    frame_rate: Option<f64>,
) -> ExitCode {
    // Everything is checked before the first run starts.
    let mut scs = Vec::new();
    if paths.is_empty() {
        scs.push(scenario::default_scenario());
    }
    for p in &paths {
        match load(Some(p)) {
            Ok(sc) => scs.push(sc),
            Err(code) => return code,
        }
    }
    for (i, a) in scs.iter().enumerate() {
        if let Some(b) = scs[..i].iter().find(|b| b.name == a.name) {
            return refuse(format!(
                "{} and {} are both named `{}`: runs of one command need distinct names (set `name` in one)",
                b.source, a.source, a.name
            ));
        }
    }
    if let Some(f) = frame_rate {
        if !(f.is_finite() && f > 0.0) {
            return refuse(format!("--frame-rate {f}: must be > 0"));
        }
    }
    let several = scs.len() > 1;
    let root = out.clone().unwrap_or_else(|| PathBuf::from("out"));
    let dirs: Vec<PathBuf> = scs
        .iter()
        .map(|sc| match (&out, several) {
            (Some(d), false) => d.clone(),
            _ => root.join(&sc.name),
        })
        .collect();
    // Recordings: the command line's goes to one recording for every run;
    // without it, each scenario's own [output] rerun applies to its run.
    let targets: Vec<_> = scs.iter().map(|sc| sc.rerun.clone()).collect();
    let plans = plan(rerun.as_ref(), &targets, &dirs, &root);
    let mut recordings = Vec::new();
    for p in &plans {
        if let Some(folder) = p.folder_to_create() {
            if let Err(e) = std::fs::create_dir_all(folder) {
                return refuse(format!("cannot create {}: {e}", folder.display()));
            }
        }
        let labels: Vec<String> = p.runs.iter().map(|&i| scs[i].name.clone()).collect();
        let name = labels.join(" vs ");
        match Recording::open(&p.destination, &p.fallback, &labels, &name) {
            Ok((rec, note)) => {
                if let Some(n) = note {
                    eprintln!("warning: {n}");
                }
                eprintln!("recording {} to {}", name, rec.destination());
                recordings.push((p.runs.clone(), rec));
            }
            Err(e) => return refuse(e),
        }
    }

    let mut code = ExitCode::SUCCESS;
    for (i, sc) in scs.iter().enumerate() {
        let dir = &dirs[i];
        eprintln!(
            "running {} ({}, {} s) into {}",
            sc.name,
            sc.model.name(),
            sc.duration,
            dir.display()
        );
        let rate = frame_rate.unwrap_or(sc.frame_rate);
        let result = match recordings.iter().find(|(runs, _)| runs.contains(&i)) {
            Some((runs, rec)) => {
                let k = runs.iter().position(|&r| r == i).unwrap_or(0);
                record_run(rec, k, sc, dir, rate)
            }
            None => drillsim::run::run_to_dir(sc, dir, None),
        };
        match result {
            Err(e) => {
                eprintln!("error: writing the output in {}: {e}", dir.display());
                code = ExitCode::from(1);
            }
            Ok((report, stats)) => {
                print_report(sc, dir, &report, &stats, json);
                if let Outcome::Diverged { t, reason } = &report.outcome {
                    eprintln!(
                        "error: the simulation diverged at t = {t} s: {reason}; the samples up to then are in {}",
                        dir.join("samples.csv").display()
                    );
                    code = ExitCode::from(1);
                }
            }
        }
    }
    for (_, rec) in recordings {
        let dest = rec.destination().clone();
        match rec.close() {
            Ok(None) => eprintln!("recording written to {dest}"),
            Ok(Some(w)) => eprintln!("warning: {w}"),
            Err(e) => {
                eprintln!("error: finishing the recording {dest}: {e}");
                code = ExitCode::from(1);
            }
        }
    }
    code
}
