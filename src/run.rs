//! Running a scenario: build the model the scenario names, integrate it, and
//! feed the record to the sinks.

use crate::rapier::{self, RigSim};
use crate::record::{Outcome, Sink, Tee};
use crate::rom::engine::{simulate, Phase, RomSystem, RunStats, Schedule};
use crate::rom::models::{Cartesian, Tilt5, TwoSection, TwoSectionVariant};
use crate::rom::Lagrangian;
use crate::scenario::{ModelKind, Scenario};
use crate::sink::csv::CsvSink;
use crate::sink::frames::FramesCsvSink;
use crate::sink::summary::{Statistics, SummaryAccumulator};
use crate::sink::write_atomic;
use serde::Serialize;
use std::marker::PhantomData;
use std::path::Path;

/// What a run did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunReport {
    /// How it ended.
    pub outcome: Outcome,
    /// Integrator statistics.
    pub stats: RunStats,
    /// Wall-clock time of the integration \[s\].
    pub wall_time: f64,
    /// The multibody's final state (rig runs that completed), from which a
    /// quasi-static sweep goes on.
    #[serde(skip)]
    pub final_rig: Option<crate::rapier::RigState>,
}

fn system<L: Lagrangian<N>, const N: usize>(
    sc: &Scenario,
    model: L,
    paper_sign: f64,
) -> RomSystem<L, N> {
    let p = &sc.params;
    RomSystem {
        model,
        law: sc.law,
        drive: sc.drive,
        clearance: p.clearance(),
        paper_sign,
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
                1.0,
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
                -1.0,
            ),
            sc,
            sink,
        )?,
        ModelKind::Liao5 => go(&system(sc, Tilt5 { p }, -1.0), sc, sink)?,
        ModelKind::Exact4 | ModelKind::Exact3 => go(&system(sc, Cartesian { p }, -1.0), sc, sink)?,
        ModelKind::Rapier => {
            let setup = sc.rig.as_ref().expect("a rapier scenario carries its rig");
            let settings = crate::rapier::RapierSettings {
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
                let (r, phi) = (sc.initial.rho, sc.initial.phi);
                let rest = setup.chain.rom_params().rho0;
                if (r - rest).abs() > 0.0 || phi != 0.0 {
                    sim.displace_rotor(r * phi.cos() - rest, r * phi.sin());
                }
            }
            let (stats, outcome) = rapier::simulate(&mut sim, sc.duration, sc.sample_rate, sink)?;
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

/// The content of `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary<'a> {
    /// Scenario name.
    pub scenario: &'a str,
    /// Scenario source file.
    pub source: &'a str,
    /// FNV-1a hash of the scenario text.
    pub scenario_hash: String,
    /// Model name.
    pub model: &'static str,
    /// drillsim version.
    pub drillsim_version: &'static str,
    /// How the run went.
    pub run: &'a RunReport,
    /// Statistics after the transient.
    pub statistics: Option<Statistics>,
    /// The settings the run used.
    pub settings: Settings,
}

/// The settings echoed into the summary.
#[derive(Debug, Clone, Serialize)]
pub struct Settings {
    /// Lumped parameters.
    pub params: crate::params::RomParams,
    /// Contact law.
    pub contact: crate::contact::ContactLaw,
    /// Drive, in words.
    pub drive: String,
    /// Integrator, in words.
    pub integrator: String,
    /// Simulated time \[s\].
    pub duration: f64,
    /// Samples per second.
    pub sample_rate: f64,
    /// Start of the statistics window \[s\].
    pub transient: f64,
}

impl Settings {
    /// The settings of a scenario.
    pub fn of(sc: &Scenario) -> Self {
        Settings {
            params: sc.params,
            contact: sc.law,
            drive: format!("{:?}", sc.drive),
            integrator: match &sc.rig {
                Some(r) => format!("{:?} (rig from {})", r.settings, r.source),
                None => format!("{:?}", sc.integrator),
            },
            duration: sc.duration,
            sample_rate: sc.sample_rate,
            transient: sc.transient,
        }
    }
}

/// Runs a scenario and writes `samples.csv` and `summary.json` into `dir`.
pub fn run_to_dir(
    sc: &Scenario,
    dir: &Path,
    extra: Option<&mut dyn Sink>,
) -> std::io::Result<(RunReport, Option<Statistics>)> {
    std::fs::create_dir_all(dir)?;
    let mut csv = CsvSink::create(&dir.join("samples.csv"))?;
    let mut frames = FramesCsvSink::new(&dir.join("frames.csv"));
    let mut acc = SummaryAccumulator::new(sc.transient);
    let report = {
        let mut tee = Tee::new();
        tee.push(&mut csv);
        tee.push(&mut frames);
        tee.push(&mut acc);
        if let Some(e) = extra {
            tee.push(e);
        }
        run_into(sc, &mut tee)?
    };
    let stats = acc.statistics();
    let summary = Summary {
        scenario: &sc.name,
        source: &sc.source,
        scenario_hash: sc.hash(),
        model: sc.model.name(),
        drillsim_version: env!("CARGO_PKG_VERSION"),
        run: &report,
        statistics: stats.clone(),
        settings: Settings::of(sc),
    };
    let json = serde_json::to_vec_pretty(&summary).map_err(std::io::Error::other)?;
    write_atomic(&dir.join("summary.json"), &json)?;
    Ok((report, stats))
}
