//! The `drillsim` command line: a thin layer over the library.

use clap::{Parser, Subcommand};
use drillsim::record::Outcome;
use drillsim::scenario::{self, Scenario};
use drillsim::sweep::{grid::Shard, SweepError};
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
    /// Run a scenario and write samples.csv and summary.json.
    ///
    /// Without SCENARIO, runs the embedded default: the lab rig of Table 3.3
    /// with 28 g at e = 0.0635 m, 55.6 rpm, mu = 0.3, 60 s.
    /// Exit code 0: completed; 1: the simulation diverged (the samples up to
    /// then are kept); 2: the scenario was refused.
    Run {
        /// Scenario file (TOML). Omit for the embedded default.
        scenario: Option<PathBuf>,
        /// Output folder [default: out/<scenario name>].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Print the summary as JSON instead of a table.
        #[arg(long)]
        json: bool,
        /// Also draw orbit.png, rho.png, phase-portrait.png and spectra.png.
        #[arg(long)]
        plots: bool,
    },
    /// Run the grid of a scenario's [sweep] table: runs.csv, poincare.csv,
    /// sweep.json and the figures in the output folder.
    ///
    /// Resumable: run the same command again after an interruption and the
    /// points already done are kept. Exit code 0: the sweep ran (failed or
    /// diverged points are recorded in runs.csv and counted); 1: I/O error or a
    /// folder of another sweep; 2: the scenario or its grid was refused.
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
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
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
    /// Time the engines (the same suite as `cargo bench`), or with --grid
    /// the Figs. 4.6-4.8 sweep (351 runs of 60 s).
    Bench {
        /// Repetitions of each single-run benchmark.
        #[arg(long, default_value_t = 7)]
        reps: usize,
        /// Time the Figs. 4.6-4.8 grid on this model instead (exact3 or liao3).
        #[arg(long, value_name = "MODEL")]
        grid: Option<String>,
        /// Worker threads of the grid benchmark [default: one per core].
        #[arg(long, value_name = "N", default_value_t = 0)]
        threads: usize,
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

fn report_sweep(r: &drillsim::sweep::SweepReport, dir: &Path) -> ExitCode {
    println!(
        "{} points: {} completed, {} diverged, {} failed ({} run now, {} already done, {:.1} s)",
        r.points, r.completed, r.diverged, r.failed, r.ran, r.skipped, r.wall_time
    );
    if r.complete {
        println!("outputs in {}", dir.display());
    } else {
        println!(
            "{} of {} points in {}; the rest belong to other shards: join them with `drillsim merge`",
            r.completed + r.diverged + r.failed,
            r.points,
            dir.display()
        );
    }
    ExitCode::SUCCESS
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Check { scenario } => match load(Some(&scenario)) {
            Ok(sc) => {
                if sc.sweep.is_some() {
                    match drillsim::sweep::grid::expand(&sc) {
                        Ok(g) => println!("sweep: {} grid points, all valid", g.points.len()),
                        Err(e) => {
                            eprintln!("error: {e}");
                            return ExitCode::from(2);
                        }
                    }
                }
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
            scenario,
            out,
            json,
            plots,
        } => {
            let sc = match load(scenario.as_deref()) {
                Ok(sc) => sc,
                Err(code) => return code,
            };
            let dir = out.unwrap_or_else(|| PathBuf::from("out").join(&sc.name));
            eprintln!(
                "running {} ({}, {} s) into {}",
                sc.name,
                sc.model.name(),
                sc.duration,
                dir.display()
            );
            let mut mem = drillsim::record::Memory::default();
            let extra: Option<&mut dyn drillsim::record::Sink> =
                if plots { Some(&mut mem) } else { None };
            let result = drillsim::run::run_to_dir(&sc, &dir, extra);
            if plots && result.is_ok() {
                if let Err(e) = drillsim::plot::run::all(&dir, &sc, &mem.samples) {
                    eprintln!("error: drawing the plots in {}: {e}", dir.display());
                    return ExitCode::from(1);
                }
            }
            match result {
                Err(e) => {
                    eprintln!("error: writing the output in {}: {e}", dir.display());
                    ExitCode::from(1)
                }
                Ok((report, stats)) => {
                    if json {
                        println!(
                            "{}",
                            serde_json::to_string_pretty(&(&report, &stats)).unwrap_or_default()
                        );
                    } else {
                        println!("{:<22} {}", "model", sc.model.name());
                        println!(
                            "{:<22} {:.3} s wall, {} steps, {} events",
                            "integration",
                            report.wall_time,
                            report.stats.steps,
                            report.stats.events
                        );
                        if let Some(s) = &stats {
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
                    match report.outcome {
                        Outcome::Completed => ExitCode::SUCCESS,
                        Outcome::Diverged { t, reason } => {
                            eprintln!("error: the simulation diverged at t = {t} s: {reason}; the samples up to then are in {}", dir.join("samples.csv").display());
                            ExitCode::from(1)
                        }
                    }
                }
            }
        }
        Command::Sweep {
            scenario,
            out,
            threads,
            shard,
            quiet,
        } => {
            let sc = match load(Some(&scenario)) {
                Ok(sc) => sc,
                Err(code) => return code,
            };
            let shard = match shard.as_deref().map(Shard::parse) {
                None => Shard::ALL,
                Some(Ok(s)) => s,
                Some(Err(e)) => {
                    eprintln!("error: --shard: {e}");
                    return ExitCode::from(2);
                }
            };
            let dir = out.unwrap_or_else(|| PathBuf::from("out").join(&sc.name));
            let opts = drillsim::sweep::Options {
                out: dir.clone(),
                threads,
                shard,
                progress: !quiet,
            };
            match drillsim::sweep::sweep(&sc, &opts) {
                Err(SweepError::Input(e)) => {
                    eprintln!("error: {e}");
                    ExitCode::from(2)
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::from(1)
                }
                Ok(r) => report_sweep(&r, &dir),
            }
        }
        Command::Merge { dirs, out } => {
            let out = out.unwrap_or_else(|| dirs[0].clone());
            match drillsim::sweep::merge(&dirs, &out) {
                Err(SweepError::Input(e)) => {
                    eprintln!("error: {e}");
                    ExitCode::from(2)
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::from(1)
                }
                Ok((r, missing)) => {
                    if !missing.is_empty() {
                        eprintln!(
                            "error: {} of {} grid points are in none of the folders (first: {}); run the missing shards",
                            missing.len(),
                            r.points,
                            missing[0]
                        );
                        return ExitCode::from(1);
                    }
                    report_sweep(&r, &out)
                }
            }
        }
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
        Command::Bench {
            grid: Some(model),
            threads,
            ..
        } => match drillsim::bench::figs_grid(&model, threads) {
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
            Ok((b, r)) => {
                println!(
                    "{:<62} {:>9.2} s  ({} steps; {} completed, {} diverged, {} failed)",
                    b.name, b.median, b.steps, r.completed, r.diverged, r.failed
                );
                ExitCode::SUCCESS
            }
        },
        Command::Bench { reps, .. } => {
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
