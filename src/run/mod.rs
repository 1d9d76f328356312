//! Running a scenario: prepare it (read its rig), build the model it names,
//! integrate it, and feed the record to the sinks; `drillsim run`'s loop over
//! several scenarios ([`run_many`]).
//!
//! [`prepare`] is the step between parsing and running: it reads the URDF a
//! scenario names (or builds the lab rig's chain), identifies a
//! reduced-order model from it where the scenario asks ([`crate::reduce`]),
//! and finishes the scenario's checks. [`load`] and [`load_text`] parse and
//! prepare in one go.

use crate::exit::Exit;
use crate::multibody::{self, RigSim};
use crate::progress::{Mode, RunProgress};
use crate::record::{Memory, Outcome, Sink, Tee};
use crate::record::{RunStats, Schedule};
use crate::rig::chain::Chain;
use crate::rom::hybrid::RomSystem;
use crate::rom::models::{Cartesian, Tilt5, TwoSection, TwoSectionVariant};
use crate::rom::phase::Phase;
use crate::rom::simulate::simulate;
use crate::rom::tilt::TiltingDisc;
use crate::rom::Lagrangian;
use crate::scenario::rig::{ChainSource, ResolvedRig, RigRequest, RomBase};
use crate::scenario::{self, ModelKind, Parsed, Scenario, ScenarioError};
use crate::sink::csv::CsvSink;
use crate::sink::frames::FramesCsvSink;
use crate::sink::rerun::Recording;
use crate::sink::summary::Statistics;
use crate::sink::write_atomic;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};

mod summary;

pub use summary::{
    contact_dissipates, drive_json, energy_not_conserved, integrator_json, summary_accumulator,
    summary_json, RunReport, Settings, Summary, VERSION,
};

/// How still the rig's rotor must be at its start at rest: it moves less
/// than this over 0.2 s of relaxation \[m\] ([`RigSim::settle_at_rest`]).
const SETTLED: f64 = 1e-7;

/// The embedded lab-rig URDF (`models/lab-rig-nominal.urdf`), used when a scenario
/// names that file and it is not on disk (an installed binary).
pub const LAB_RIG_URDF: &str = include_str!("../../models/lab-rig-nominal.urdf");

/// The embedded calibrated lab rig (`models/lab-rig-calibrated.urdf`, the
/// rig of the default and the experiment scenarios), likewise.
pub const LAB_RIG_CALIBRATED_URDF: &str = include_str!("../../models/lab-rig-calibrated.urdf");

/// The URDF files built in, by the path scenarios name them with.
const EMBEDDED_URDF: [(&str, &str); 2] = [
    ("models/lab-rig-nominal.urdf", LAB_RIG_URDF),
    ("models/lab-rig-calibrated.urdf", LAB_RIG_CALIBRATED_URDF),
];

/// Reads the URDF a scenario names: the path as given (relative to the
/// current folder), else beside the scenario; `models/lab-rig-nominal.urdf` and
/// `models/lab-rig-calibrated.urdf` are also built in. Returns where it came
/// from and the chain.
fn read_urdf(parsed: &Parsed, u: &str) -> Result<(String, Chain), ScenarioError> {
    let refused = |e: crate::rig::urdf::UrdfError| {
        parsed.error("rig.urdf", format!("\"{u}\""), format!("refused: {e}"))
    };
    let given = Path::new(u);
    let beside = Path::new(parsed.source()).parent().map(|d| d.join(u));
    let path = if given.is_absolute() || given.exists() {
        given.to_path_buf()
    } else {
        match beside {
            Some(b) if b.exists() => b,
            _ => {
                if let Some((path, text)) = EMBEDDED_URDF.iter().find(|(path, _)| *path == u) {
                    let name = format!("<embedded {path}>");
                    let chain = crate::rig::urdf::read_str(text, &name).map_err(refused)?;
                    return Ok((name, chain));
                }
                return Err(parsed.error(
                    "rig.urdf",
                    format!("\"{u}\""),
                    "no such file (looked in the current folder and beside the scenario)",
                ));
            }
        }
    };
    let chain = crate::rig::urdf::read(&path).map_err(refused)?;
    Ok((path.display().to_string(), chain))
}

/// The prepare step: reads the rig a parsed scenario names (a URDF, the
/// built-in lab rig's chain; for a reduced-order model of a URDF, its
/// parameters identified from the multibody model, a few seconds; for the
/// tilting-disc models, which carry gravity themselves, the chain's own
/// parameters without gravity, [`crate::rig::chain::Chain::rom_params`]) and
/// finishes the scenario's checks.
pub fn prepare(parsed: Parsed) -> Result<Scenario, ScenarioError> {
    let rig = match parsed.rig() {
        RigRequest::Rom {
            base: RomBase::Table(p),
            ..
        } => ResolvedRig::Params(*p),
        RigRequest::Rom {
            base: RomBase::Urdf(u),
            ..
        } => {
            let (_, chain) = read_urdf(&parsed, u)?;
            if matches!(parsed.model(), ModelKind::Tilt6 | ModelKind::Tilt5) {
                ResolvedRig::Params(chain.rom_params())
            } else {
                ResolvedRig::Params(crate::reduce::identify(&chain).params)
            }
        }
        RigRequest::Multibody {
            chain: ChainSource::Urdf(u),
            ..
        } => {
            let (source, chain) = read_urdf(&parsed, u)?;
            ResolvedRig::Chain { source, chain }
        }
        RigRequest::Multibody {
            chain: ChainSource::Lab(rig),
            ..
        } => ResolvedRig::Chain {
            source: "built-in lab rig".to_string(),
            chain: crate::rig::urdf::chain_of(rig),
        },
    };
    parsed.finish(rig)
}

/// Reads, parses and prepares a scenario file.
pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
    prepare(scenario::read(path)?)
}

/// Parses and prepares scenario text; `file` names it in errors, `stem` is
/// the default name.
pub fn load_text(text: &str, file: &str, stem: &str) -> Result<Scenario, ScenarioError> {
    prepare(scenario::parse(text, file, stem)?)
}

/// The embedded default scenario (`drillsim run` without a file).
pub fn default_scenario() -> Scenario {
    load_text(scenario::DEFAULT_SCENARIO, "<embedded default>", "default")
        .expect("the embedded default scenario is valid")
}

/// The embedded reduced-order default scenario.
pub fn rom_default_scenario() -> Scenario {
    load_text(
        scenario::ROM_DEFAULT_SCENARIO,
        "<embedded rom default>",
        "rom-default",
    )
    .expect("the embedded rom default scenario is valid")
}

/// The hybrid system of a ROM scenario: `model` under the scenario's
/// contact law, drive and torque, with its clearance.
pub fn system<L: Lagrangian<N>, const N: usize>(sc: &Scenario, model: L) -> RomSystem<L, N> {
    let p = &sc.params;
    RomSystem {
        model,
        law: sc.law,
        drive: sc.drive,
        rotor_torque: sc.rotor_torque,
        clearance: p.clearance(),
        paper_params: (p.i2, p.m, p.rotor_diameter, p.k_t, p.k_tor),
        dof: PhantomData,
    }
}

fn go<L: Lagrangian<N>, const N: usize>(
    sys: &RomSystem<L, N>,
    sc: &Scenario,
    sink: &mut dyn Sink,
) -> std::io::Result<(RunStats, Outcome)> {
    let (q, v) = sys.model.from_polar(&sc.initial);
    let schedule = Schedule {
        duration: sc.duration,
        sample_rate: sc.sample_rate,
    };
    simulate(sys, Phase { q, v }, &sc.integrator, schedule, sink)
}

/// Runs a scenario into a sink.
pub fn run_into(sc: &Scenario, sink: &mut dyn Sink) -> std::io::Result<RunReport> {
    let start = std::time::Instant::now();
    let p = sc.params;
    let mut final_rig = None;
    let (stats, outcome) = match sc.model {
        ModelKind::Melakhessou4 => go(
            &system(
                sc,
                TwoSection {
                    p,
                    variant: TwoSectionVariant::Melakhessou,
                },
            ),
            sc,
            sink,
        )?,
        ModelKind::Liao4 | ModelKind::Liao3 => go(
            &system(
                sc,
                TwoSection {
                    p,
                    variant: TwoSectionVariant::Liao,
                },
            ),
            sc,
            sink,
        )?,
        ModelKind::Liao5 => go(&system(sc, Tilt5 { p }), sc, sink)?,
        ModelKind::Exact4 | ModelKind::Exact3 => go(&system(sc, Cartesian { p }), sc, sink)?,
        ModelKind::Tilt6 | ModelKind::Tilt5 => {
            let model = TiltingDisc::new(p)
                .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidInput, e))?;
            go(&system(sc, model), sc, sink)?
        }
        ModelKind::Rapier => {
            let setup = sc.rig.as_ref().expect("a rapier scenario carries its rig");
            let settings = crate::multibody::RapierSettings {
                frame_rate: sc.frame_rate,
                ..setup.settings
            };
            let mut sim = RigSim::new(&setup.chain, sc.law, sc.drive, settings);
            if let Some(state) = &setup.start {
                sim.set_state(state).map_err(|e| {
                    std::io::Error::new(
                        std::io::ErrorKind::InvalidInput,
                        format!("cannot start the rig from the given state: {e}"),
                    )
                })?;
            } else {
                // A bent rod starts in its equilibrium, not straight (a
                // straight rod's start is its rest shape already).
                if setup.chain.rest_offset() > 0.0 && sim.settle_at_rest(SETTLED).is_none() {
                    return Err(std::io::Error::other(
                        "the rig did not settle at rest before the run",
                    ));
                }
                let (r, phi) = (sc.initial.rho, sc.initial.phi);
                let rest = setup.chain.rom_params().rho0;
                if (r - rest).abs() > 0.0 || phi != 0.0 {
                    // From where the rotor rests to (r, phi).
                    let c = sim.rotor_centre();
                    sim.displace_rotor(r * phi.cos() - c.x, r * phi.sin() - c.y);
                }
            }
            let (stats, outcome) =
                multibody::simulate(&mut sim, sc.duration, sc.sample_rate, sink)?;
            if outcome == Outcome::Completed {
                final_rig = Some(sim.state());
            }
            (stats, outcome)
        }
    };
    Ok(RunReport {
        outcome,
        stats,
        wall_time: start.elapsed().as_secs_f64(),
        final_rig,
    })
}

/// Runs a scenario and writes `samples.csv` and `summary.json` into `dir`.
pub fn run_to_dir(
    sc: &Scenario,
    dir: &Path,
    extra: Option<&mut dyn Sink>,
) -> std::io::Result<(RunReport, Option<Statistics>)> {
    let mut extra = extra;
    crate::sink::guard::create_folder(dir)?;
    let mut csv = CsvSink::create(&dir.join("samples.csv"))?;
    let mut frames = FramesCsvSink::new(&dir.join("frames.csv"));
    let mut acc = summary_accumulator(sc);
    let report = {
        let mut tee = Tee::new();
        tee.push(&mut csv);
        tee.push(&mut frames);
        tee.push(&mut acc);
        if let Some(e) = extra.as_deref_mut() {
            tee.push(e);
        }
        run_into(sc, &mut tee)?
    };
    let stats = acc.statistics();
    let json = summary_json(sc, &report, stats.clone()).map_err(std::io::Error::other)?;
    write_atomic(&dir.join("summary.json"), json.as_bytes())?;
    if let Some(e) = extra {
        e.summary(&json)?;
    }
    Ok((report, stats))
}

/// The output folder of each run of `drillsim run`: `out` for a single run
/// (default `out/<name>`), `out/<name>` each for several (default `out`).
/// Returns the root folder and the folders.
pub fn output_dirs(scs: &[Scenario], out: Option<&Path>) -> (PathBuf, Vec<PathBuf>) {
    let several = scs.len() > 1;
    let root = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("out"));
    let dirs = scs
        .iter()
        .map(|sc| match (out, several) {
            (Some(d), false) => d.to_path_buf(),
            _ => root.join(&sc.name),
        })
        .collect();
    (root, dirs)
}

/// Refuses runs of one command that share a name (their folders and
/// recording paths would collide).
pub fn distinct_names(scs: &[Scenario]) -> Result<(), String> {
    for (i, a) in scs.iter().enumerate() {
        if let Some(b) = scs[..i].iter().find(|b| b.name == a.name) {
            return Err(format!(
                "{} and {} are both named `{}`: runs of one command need distinct names (set `name` in one)",
                b.source, a.source, a.name
            ));
        }
    }
    Ok(())
}

/// What `drillsim run --json` prints for one run: its `summary.json` object
/// on one line (JSON Lines: one line per run).
pub fn summary_line(dir: &Path) -> std::io::Result<String> {
    let path = dir.join("summary.json");
    let text = crate::fsio::read_back(&path, crate::fsio::READ_BACK_MAX)?
        .ok_or_else(|| crate::exit::io_at("read", &path, std::io::ErrorKind::NotFound.into()))?;
    let v: serde_json::Value = serde_json::from_slice(&text).map_err(std::io::Error::other)?;
    Ok(format!("{v}\n"))
}

/// What `drillsim run` prints for one run: a table.
pub fn report_text(
    sc: &Scenario,
    dir: &Path,
    report: &RunReport,
    stats: &Option<Statistics>,
) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(s, "{:<22} {}", "model", sc.model.name());
    let _ = writeln!(
        s,
        "{:<22} {:.3} s wall, {} steps, {} events",
        "integration", report.wall_time, report.stats.steps, report.stats.events
    );
    if let Some(st) = stats {
        let _ = writeln!(
            s,
            "{:<22} {:.3} .. {:.3} s",
            "statistics window", st.window_start, st.window_end
        );
        let _ = writeln!(
            s,
            "{:<22} {:.5} / {:.5} m (clearance {:.5} m)",
            "rho max / min",
            st.rho_max,
            st.rho_min,
            sc.params.clearance()
        );
        let _ = writeln!(s, "{:<22} {:.3}", "contact fraction", st.contact_fraction);
        let _ = writeln!(s, "{:<22} {:.3}", "stick fraction", st.stick_fraction);
        let _ = writeln!(
            s,
            "{:<22} {:.3} ({:?})",
            "whirl / drive", st.whirl_over_drive, st.whirl_direction
        );
        let _ = writeln!(
            s,
            "{:<22} {:.3} (rolling: {:.3})",
            "whirl / spin",
            st.whirl_over_spin,
            -sc.params.backward_whirl_ratio()
        );
    }
    let _ = writeln!(s, "{:<22} {}", "outputs", dir.display());
    s
}

/// Options of [`run_many`].
#[derive(Debug, Clone, Copy, Default)]
pub struct RunOptions {
    /// Also draw the run's PNG figures.
    pub plots: bool,
    /// 3-D frames per simulated second in a recording, instead of each
    /// scenario's `[output] frame_rate` (checked > 0 by the caller).
    pub frame_rate: Option<f64>,
    /// Print each run's `summary.json` object as one line (JSON Lines)
    /// instead of a table.
    pub json: bool,
    /// No progress on stderr.
    pub quiet: bool,
    /// Run above the output limits of [`crate::scenario::budget`] (checked
    /// by the caller before the runs).
    pub allow_large: bool,
}

/// `drillsim run`: runs each scenario into its folder (`dirs`, see
/// [`output_dirs`]) in turn, logging run `i` into the recording whose run
/// list holds `i` (opened by the caller, closed here at the end), printing
/// each report and what went wrong. Returns the class of the exit code:
/// [`Exit::Ok`] if every run completed and every output and recording was
/// written, else the worst of [`Exit::Failed`] (a run diverged),
/// [`Exit::Io`] (an output or recording not written) and
/// [`Exit::Interrupted`] (stopped on request: the run's outputs hold it up
/// to there, the runs after it are not started).
pub fn run_many(
    scs: &[Scenario],
    dirs: &[PathBuf],
    recordings: Vec<(Vec<usize>, Recording)>,
    opts: RunOptions,
) -> Exit {
    let mut exit = Exit::Ok;
    // The worse of two classes (later in Exit::ALL).
    let worse = |a: Exit, b: Exit| {
        let rank = |e: Exit| Exit::ALL.iter().position(|x| *x == e).unwrap_or(0);
        if rank(b) > rank(a) {
            b
        } else {
            a
        }
    };
    for (i, sc) in scs.iter().enumerate() {
        if exit == Exit::Interrupted {
            break;
        }
        if sc.sweep.is_some() {
            eprintln!(
                "note: {} has a [sweep] table, which `drillsim run` ignores (it runs the base scenario once); `drillsim sweep {}` runs the grid",
                sc.source, sc.source
            );
        }
        let dir = &dirs[i];
        eprintln!(
            "running {} ({}, {} s) into {}",
            sc.name,
            sc.model.name(),
            sc.duration,
            dir.display()
        );
        let rate = opts.frame_rate.unwrap_or(sc.frame_rate);
        let Ok(sc) = &sc.with_frame_rate(rate) else {
            eprintln!("error: --frame-rate {rate}: must be > 0");
            exit = worse(exit, Exit::BadInput);
            continue;
        };
        let mut mem = Memory::default();
        let result = (|| {
            let mut recording = match recordings.iter().find(|(runs, _)| runs.contains(&i)) {
                Some((runs, rec)) => {
                    let k = runs.iter().position(|&r| r == i).unwrap_or(0);
                    Some(rec.sink(k, &sc.info(), rate)?)
                }
                None => None,
            };
            let mut tee = Tee::new();
            if let Some(r) = recording.as_mut() {
                tee.push(r);
            }
            if opts.plots {
                tee.push(&mut mem);
            }
            let mut progress = RunProgress::new(Mode::detect(opts.quiet), &sc.name, sc.duration);
            tee.push(&mut progress);
            run_to_dir(sc, dir, Some(&mut tee))
        })();
        if opts.plots && result.is_ok() {
            if let Err(e) = crate::plot::run::all(dir, sc, &mem.samples) {
                eprintln!("error: drawing the plots in {}: {e}", dir.display());
                exit = worse(exit, Exit::Io);
            }
        } else if !opts.plots {
            let gone = crate::plot::run::remove_stale(dir);
            if !gone.is_empty() {
                eprintln!(
                    "removed the figures of an earlier run in {} (this run has no --plots): {}",
                    dir.display(),
                    gone.join(", ")
                );
            }
        }
        match result {
            Err(e) => {
                eprintln!("error: writing the output in {}: {e}", dir.display());
                exit = worse(exit, Exit::Io);
            }
            Ok((report, stats)) => {
                if opts.json {
                    match summary_line(dir) {
                        Ok(l) => print!("{l}"),
                        Err(e) => {
                            eprintln!("error: {e}");
                            exit = worse(exit, Exit::Io);
                        }
                    }
                } else {
                    print!("{}", report_text(sc, dir, &report, &stats));
                }
                match &report.outcome {
                    Outcome::Diverged { t, reason } => {
                        eprintln!(
                            "error: the simulation diverged at t = {t} s: {reason}; the samples up to then are in {}",
                            dir.join("samples.csv").display()
                        );
                        exit = worse(exit, Exit::Failed);
                    }
                    Outcome::Interrupted { interrupted_at } => {
                        eprintln!(
                            "interrupted at t = {interrupted_at} s; the outputs in {} hold the run up to there (marked interrupted in summary.json)",
                            dir.display()
                        );
                        exit = worse(exit, Exit::Interrupted);
                    }
                    Outcome::Completed => {}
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
                exit = worse(exit, Exit::Io);
            }
        }
    }
    exit
}
