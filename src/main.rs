//! The `drillsim` command line: a thin layer over the library.

use clap::{Parser, Subcommand};
use drillsim::record::Outcome;
use drillsim::scenario::{self, Scenario};
use drillsim::sink::rerun::target::{plan, RerunTarget};
use drillsim::sink::rerun::{record_run, Recording};
use drillsim::sink::summary::Statistics;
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
    /// Run scenarios and write samples.csv and summary.json for each.
    ///
    /// Without SCENARIO, runs the embedded default: the lab rig (Sec. 2.1,
    /// Table 3.3) as a multibody in Rapier, 28 g at e = 0.0635 m,
    /// rubber-aluminium, run up from 50 to 73.8 rpm, 20 s. With several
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
    /// Write a rig as URDF (stdout, or --out FILE) from its physical parameters.
    ///
    /// RIG is a TOML file with the tables top_disc, rod, bottom_disc,
    /// imbalance and shell (see models/lab-rig.toml); without it, the lab rig
    /// of Sec. 2.1 / Table 3.3 with 8 rod segments. Exit code 2 if refused.
    Model {
        /// Rig file (TOML). Omit for the lab rig.
        rig: Option<PathBuf>,
        /// Write the URDF to this file (atomically) instead of stdout.
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
    },
    /// Run the validation suite: checks against theory, ROM against the rig,
    /// the rig against the experiments. Prints a table, writes
    /// validation.md and validation.json; exit code 1 if a check fails.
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
        /// Write the ROM scenario here (atomically) [default: stdout after the table].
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
            scenarios,
            out,
            json,
            plots,
            rerun,
            frame_rate,
        } => run(scenarios, out, json, plots, rerun, frame_rate),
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
        Command::Model { rig, out } => {
            let rig = match rig {
                None => drillsim::rig::Rig::lab(),
                Some(path) => match drillsim::rig::load(&path) {
                    Ok(r) => r,
                    Err(e) => {
                        eprintln!("error: {e}");
                        return ExitCode::from(2);
                    }
                },
            };
            let text = drillsim::rig::urdf::write(&rig);
            match out {
                None => {
                    print!("{text}");
                    ExitCode::SUCCESS
                }
                Some(path) => match drillsim::sink::write_atomic(&path, text.as_bytes()) {
                    Ok(()) => ExitCode::SUCCESS,
                    Err(e) => {
                        eprintln!("error: writing {}: {e}", path.display());
                        ExitCode::from(1)
                    }
                },
            }
        }
        Command::Validate { suite, out, fast } => {
            if let Err(e) = std::fs::create_dir_all(&out) {
                eprintln!("error: cannot create {}: {e}", out.display());
                return ExitCode::from(2);
            }
            let start = std::time::Instant::now();
            let checks = drillsim::validate::run(&suite, fast, Some(&out), &mut |msg| {
                eprintln!("[{:>6.1} s] {msg}", start.elapsed().as_secs_f64())
            });
            let command = format!(
                "drillsim validate {suite}{}",
                if fast { " --fast" } else { "" }
            );
            let md = drillsim::validate::markdown(&checks, &command);
            let json = serde_json::to_vec_pretty(&checks).unwrap_or_default();
            for (name, bytes) in [
                ("validation.md", md.as_bytes()),
                ("validation.json", &json[..]),
            ] {
                if let Err(e) = drillsim::sink::write_atomic(&out.join(name), bytes) {
                    eprintln!("error: writing {}: {e}", out.join(name).display());
                    return ExitCode::from(1);
                }
            }
            for c in &checks {
                println!(
                    "{:<12} {:<44} {:>14.6} {:>14.6}  {:?}",
                    c.suite, c.name, c.measured, c.reference, c.verdict
                );
            }
            let (p, m, f) = drillsim::validate::counts(&checks);
            println!(
                "{} checks: {p} pass, {m} marginal, {f} fail ({:.0} s); report in {}",
                checks.len(),
                start.elapsed().as_secs_f64(),
                out.join("validation.md").display()
            );
            if f > 0 {
                ExitCode::from(1)
            } else {
                ExitCode::SUCCESS
            }
        }
        Command::Reduce {
            urdf,
            out,
            model,
            speed_rpm,
            pair,
        } => {
            let chain = match drillsim::rig::urdf::read(&urdf) {
                Ok(c) => c,
                Err(e) => {
                    eprintln!("error: {e}");
                    return ExitCode::from(2);
                }
            };
            if drillsim::contact::friction_pair(&pair).is_none() {
                eprintln!("error: --pair {pair}: unknown friction pair (aluminium-aluminium, rubber-aluminium, rubber-rubber)");
                return ExitCode::from(2);
            }
            eprintln!(
                "identifying {} (static tests on the multibody model, a few seconds)",
                urdf.display()
            );
            let id = drillsim::reduce::identify(&chain);
            let p = &id.params;
            println!(
                "{:<28} {:>14} {:>14}  reference",
                "parameter", "identified", "beam theory"
            );
            println!("{:<28} {:>14.5} {:>14.5}  tensioned cantilever T k / (k L - tanh k L), T = rotor weight", "K_r = K_t, gravity [N/m]", p.k_r, id.tensioned_cantilever);
            println!(
                "{:<28} {:>14.5} {:>14.5}  3 EI / L^3 (springs in series: {:.5})",
                "lateral, no gravity [N/m]",
                id.lateral_no_gravity,
                id.cantilever,
                id.lateral_springs
            );
            println!(
                "{:<28} {:>14.5} {:>14.5}  GJ / L (springs in series: {:.5})",
                "K_tor [N m/rad]", p.k_tor, id.torsion_beam, id.torsion_springs
            );
            println!("{:<28} {:>14.5}  modal: K_r / omega^2 - m_b, omega = {:.4} rad/s ({:.2} rpm); the rotor body alone: {:.5}", "m [kg]", p.m, id.lateral_frequency, id.lateral_frequency * 60.0 / std::f64::consts::TAU, id.rotor_body_mass);
            println!("{:<28} {:>14.5}", "m_b [kg]", p.m_b);
            println!("{:<28} {:>14.5}", "e [m]", p.e);
            println!("{:<28} {:>14.6}", "I1 [kg m^2]", p.i1);
            println!("{:<28} {:>14.6}", "I2 [kg m^2]", p.i2);
            println!("{:<28} {:>14.5}", "D [m]", p.shell_diameter);
            println!("{:<28} {:>14.5}", "d [m]", p.rotor_diameter);
            println!("{:<28} {:>14.1}", "K_p [N/m]", p.k_p);
            println!("{:<28} {:>14.5}", "rho0 [m]", p.rho0);
            println!("{:<28} {:>14.4}  the rig's rotor thrown at the wall at 0.2 m/s (no gravity, friction, imbalance)", "impact restitution", id.impact_restitution);
            println!("{:<28} {:>14.4}  gives the one-mode ROM that restitution (c = 2 zeta sqrt(K_p (m + m_b)))", "contact damping [N s/m]", id.contact_damping);
            let text = drillsim::reduce::rom_scenario(
                &id,
                &urdf.display().to_string(),
                &model,
                speed_rpm,
                &pair,
            );
            match out {
                None => {
                    println!();
                    print!("{text}");
                    ExitCode::SUCCESS
                }
                Some(path) => match drillsim::sink::write_atomic(&path, text.as_bytes()) {
                    Ok(()) => {
                        eprintln!("wrote {}", path.display());
                        ExitCode::SUCCESS
                    }
                    Err(e) => {
                        eprintln!("error: writing {}: {e}", path.display());
                        ExitCode::from(1)
                    }
                },
            }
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
        Command::Bench {
            reps,
            against: Some(_),
            ..
        } => match drillsim::rapier::bench::against_mujoco(reps.clamp(1, 3)) {
            Ok(text) => {
                print!("{text}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::FAILURE
            }
        },
        Command::Bench { reps, engine, .. } => {
            if engine != "rom" {
                let (costs, impacts) = drillsim::rapier::bench::suite(reps.clamp(1, 3));
                print!("{}", drillsim::rapier::bench::report(&costs, &impacts));
                let acc: Vec<_> = [1e-4, 2e-4]
                    .iter()
                    .map(|&dt| drillsim::rapier::bench::accuracy(dt))
                    .collect();
                print!("{}", drillsim::rapier::bench::accuracy_report(&acc));
                if engine == "rapier" {
                    return ExitCode::SUCCESS;
                }
            }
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
    plots: bool,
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
        let sc = &Scenario {
            frame_rate: rate,
            ..sc.clone()
        };
        let mut mem = drillsim::record::Memory::default();
        let extra: Option<&mut dyn drillsim::record::Sink> =
            if plots { Some(&mut mem) } else { None };
        let result = match recordings.iter().find(|(runs, _)| runs.contains(&i)) {
            Some((runs, rec)) => {
                let k = runs.iter().position(|&r| r == i).unwrap_or(0);
                record_run(rec, k, sc, dir, rate, extra)
            }
            None => drillsim::run::run_to_dir(sc, dir, extra),
        };
        if plots && result.is_ok() {
            if let Err(e) = drillsim::plot::run::all(dir, sc, &mem.samples) {
                eprintln!("error: drawing the plots in {}: {e}", dir.display());
                code = ExitCode::from(1);
            }
        }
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
