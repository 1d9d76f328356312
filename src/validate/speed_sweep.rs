//! The cross suite's speed sweep: the rig and the ROM identified from it at
//! each drive speed through the contact band, each engine from an ensemble
//! of starts (the rotor displaced by a fraction of a millimetre at rest).
//!
//! Near the band's edges which branch a run takes (bumping, rolling
//! backward whirl, back to the centre) depends on the phase of the orbit
//! when it first reaches the wall: a single run per speed is a sample, and a
//! change of 0.02 % in the identified stiffness flipped one. The checks
//! compare the ensembles: each speed's most common label and its mean
//! contact fraction.

use super::{Check, Tolerance};
use crate::reduce::Identified;
use crate::sweep::PointResult;

const SUITE: &str = "cross";

/// The ensemble's starts: the rotor displaced by `k` x 0.25 mm, `k` = 1..8
/// (up to a tenth of the clearance), at rest \[m\].
pub const STARTS: [f64; 8] = [
    0.00025, 0.0005, 0.00075, 0.001, 0.00125, 0.0015, 0.00175, 0.002,
];

/// One drive speed of [`speed_sweep`]: what each engine did from each start.
#[derive(Debug, Clone)]
pub struct SpeedPair {
    /// Drive speed \[rpm\].
    pub rpm: f64,
    /// The rig's runs, one per start.
    pub rig: Vec<PointResult>,
    /// The identified ROM's runs, one per start.
    pub rom: Vec<PointResult>,
}

/// How a ROM-vs-rig speed sweep runs: the lab rig and the ROM identified
/// from it, rubber-aluminium, `m_b` of the identification, both from each of
/// `starts` at each speed (independent runs).
#[derive(Debug, Clone, Copy)]
pub struct SpeedSweep<'a> {
    /// Drive speeds \[rpm\].
    pub speeds: &'a [f64],
    /// The rotor's initial offsets \[m\] (both engines start at rest there).
    pub starts: &'a [f64],
    /// Simulated time per run \[s\].
    pub duration: f64,
    /// Start of the statistics window \[s\].
    pub transient: f64,
    /// Gravity on the rig (identify the ROM with the same setting).
    pub gravity: bool,
    /// The ROM's contact damping \[N s/m\] (the rig's is zero).
    pub rom_damping: f64,
}

/// The scenario texts (rig, ROM) of a [`SpeedSweep`] from the start `rho`
/// \[m\].
pub fn speed_sweep_texts(id: &Identified, sw: &SpeedSweep, rho: f64) -> (String, String) {
    let tail = format!(
        "[output]\nsample_rate = 200.0\ntransient = {:?}\n\n[sweep]\nmode = \"independent\"\ndrive.speed_rpm = {:?}\ninitial.rho = [{rho:?}]\n",
        sw.transient, sw.speeds
    );
    let rig = format!(
        "schema = 1\nname = \"cross-sweep-rig\"\nmodel = \"rapier\"\nduration = {:?}\n\n\
         [rig]\nm_b = {:?}\n\n[contact]\nlaw = \"switch\"\npair = \"rubber-aluminium\"\n\n\
         [drive]\nspeed_rpm = 60.0\n\n[rapier]\ngravity = {}\n\n{tail}",
        sw.duration, id.params.m_b, sw.gravity
    );
    let contact = format!(
        "law = \"switch\"\npair = \"rubber-aluminium\"\ndamping = {:?}",
        sw.rom_damping
    );
    let rom = crate::reduce::rom_scenario_with_contact(id, "lab rig", "rom.exact3", 60.0, &contact)
        .replace("duration = 60.0", &format!("duration = {:?}", sw.duration))
        + "\n"
        + &tail;
    (rig, rom)
}

/// Runs every point of a sweep scenario's grid from its initial state, in
/// parallel; results in grid order.
fn run_grid(text: &str, name: &str) -> Vec<PointResult> {
    let sc = crate::run::load_text(text, name, name).expect("a valid sweep scenario");
    crate::sweep::run_in_memory(&crate::sweep::grid::expand(&sc).expect("a valid grid"))
}

/// One engine's runs at every speed from every start: `[speed][start]`.
fn runs(id: &Identified, sw: &SpeedSweep, rig: bool) -> Vec<Vec<PointResult>> {
    let mut by_speed: Vec<Vec<PointResult>> = sw.speeds.iter().map(|_| Vec::new()).collect();
    for &rho in sw.starts {
        let (rig_text, rom_text) = speed_sweep_texts(id, sw, rho);
        let grid = if rig {
            run_grid(&rig_text, "cross-sweep-rig")
        } else {
            run_grid(&rom_text, "cross-sweep-rom")
        };
        for (at_speed, r) in by_speed.iter_mut().zip(grid) {
            at_speed.push(r);
        }
    }
    by_speed
}

/// Both engines at each drive speed of a [`SpeedSweep`], from each start
/// (the runs of a start in parallel; results in speed order).
pub fn speed_sweep(id: &Identified, sw: &SpeedSweep) -> Vec<SpeedPair> {
    let (rig, rom) = rayon::join(|| runs(id, sw, true), || runs(id, sw, false));
    pair_up(sw.speeds, rig, rom)
}

/// The ROM's runs of `sw` again (its `rom_damping`, say), beside the rig's
/// runs of `pairs` (made with the same speeds and starts).
pub fn rom_again(pairs: &[SpeedPair], id: &Identified, sw: &SpeedSweep) -> Vec<SpeedPair> {
    pair_up(
        sw.speeds,
        pairs.iter().map(|p| p.rig.clone()).collect(),
        runs(id, sw, false),
    )
}

fn pair_up(
    speeds: &[f64],
    rig: Vec<Vec<PointResult>>,
    rom: Vec<Vec<PointResult>>,
) -> Vec<SpeedPair> {
    speeds
        .iter()
        .zip(rig.into_iter().zip(rom))
        .map(|(&rpm, (rig, rom))| SpeedPair { rpm, rig, rom })
        .collect()
}

/// A run's label (its status where it has no metrics).
fn label(r: &PointResult) -> String {
    r.metrics
        .as_ref()
        .map_or_else(|| r.status.name().to_string(), |m| m.label.clone())
}

/// The most common label of an ensemble and how many runs have it (ties:
/// the one met first, in start order).
pub fn modal_label(runs: &[PointResult]) -> (String, usize) {
    let labels: Vec<String> = runs.iter().map(label).collect();
    let mut best = (String::new(), 0);
    for l in &labels {
        let n = labels.iter().filter(|x| *x == l).count();
        if n > best.1 {
            best = (l.clone(), n);
        }
    }
    best
}

/// The mean of a metric over an ensemble (NaN if a run has no metrics).
fn mean(runs: &[PointResult], f: fn(&crate::analysis::Metrics) -> f64) -> f64 {
    runs.iter()
        .map(|r| r.metrics.as_ref().map_or(f64::NAN, f))
        .sum::<f64>()
        / runs.len().max(1) as f64
}

/// The speed-sweep checks: contact onset and top of the contact band, label
/// and contact-fraction agreement, with the per-speed table as detail.
pub fn speed_sweep_checks(pairs: &[SpeedPair], step: f64, tag: &str, setting: &str) -> Vec<Check> {
    let contact = |r: &[PointResult]| mean(r, |m| m.contact_fraction);
    let band = |f: &dyn Fn(&SpeedPair) -> &[PointResult]| {
        let touching: Vec<f64> = pairs
            .iter()
            .filter(|p| contact(f(p)) > 0.01)
            .map(|p| p.rpm)
            .collect();
        (
            touching.first().copied().unwrap_or(f64::NAN),
            touching.last().copied().unwrap_or(f64::NAN),
        )
    };
    let (rig_on, rig_top) = band(&|p| &p.rig);
    let (rom_on, rom_top) = band(&|p| &p.rom);
    let agree = pairs
        .iter()
        .filter(|p| modal_label(&p.rig).0 == modal_label(&p.rom).0)
        .count() as f64
        / pairs.len().max(1) as f64;
    let dc = pairs
        .iter()
        .map(|p| (contact(&p.rig) - contact(&p.rom)).abs())
        .sum::<f64>()
        / pairs.len().max(1) as f64;
    let starts = pairs.first().map_or(0, |p| p.rig.len());
    let mut table = format!(
        "Both engines at each speed from {starts} starts at rest (the rotor displaced by 0.25-2 mm; lab rig, 28 g, rubber-aluminium, {setting}; the ROM is `rom.exact3` identified from the rig). Labels: the most common of the ensemble (how many of the {starts}); the numbers are ensemble means.\n\n\
         | drive [rpm] | rig label | ROM label | rig contact | ROM contact | rig stick | ROM stick | rig whirl/drive | ROM whirl/drive | rig rho max [mm] | ROM rho max [mm] |\n\
         |---|---|---|---|---|---|---|---|---|---|---|\n"
    );
    for p in pairs {
        let (rig_label, rig_n) = modal_label(&p.rig);
        let (rom_label, rom_n) = modal_label(&p.rom);
        table += &format!(
            "| {:.0} | {rig_label} ({rig_n}) | {rom_label} ({rom_n}) | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.2} | {:.2} |\n",
            p.rpm,
            contact(&p.rig),
            contact(&p.rom),
            mean(&p.rig, |m| m.stick_fraction),
            mean(&p.rom, |m| m.stick_fraction),
            mean(&p.rig, |m| m.whirl_over_drive),
            mean(&p.rom, |m| m.whirl_over_drive),
            1e3 * mean(&p.rig, |m| m.rho_max),
            1e3 * mean(&p.rom, |m| m.rho_max),
        );
    }
    let speeds = format!(
        "{:.0}-{:.0} rpm in steps of {step:.0}, {starts} starts each",
        pairs.first().map_or(0.0, |p| p.rpm),
        pairs.last().map_or(0.0, |p| p.rpm)
    );
    let edge = "the ROM's lateral mode is identified from the rig's (frequency within 0.3 %), so its band edges should fall on the rig's to within one grid step";
    vec![
        Check::new(
            SUITE,
            format!("sweep-contact-onset-{tag}"),
            "lowest drive speed where the ROM's ensemble is in contact (> 1 % of the time, on average) [rpm]",
            rom_on,
            rig_on,
            format!("the rig's, {speeds}, {setting}"),
            Tolerance::Absolute { value: step },
            edge,
        ),
        Check::new(
            SUITE,
            format!("sweep-contact-top-{tag}"),
            "highest drive speed where the ROM's ensemble is in contact [rpm]",
            rom_top,
            rig_top,
            format!("the rig's, {speeds}"),
            Tolerance::Absolute { value: step },
            edge,
        ),
        Check::new(
            SUITE,
            format!("sweep-label-agreement-{tag}"),
            "fraction of the speeds where both engines' most common labels agree",
            agree,
            0.8,
            format!("every speed alike, {speeds}"),
            Tolerance::AtLeast,
            "the label at a band edge may flip with a percent in critical speed (8 of 10)",
        )
        .with_detail(table),
        Check::new(
            SUITE,
            format!("sweep-contact-fraction-{tag}"),
            "mean |difference| of the ensembles' mean contact fraction over the speeds",
            dc,
            0.1,
            "the rig's ensemble-mean contact fraction at each speed",
            Tolerance::AtMost,
            "one speed of the band flipping costs 1/N of the mean; 0.1 is one in ten",
        ),
    ]
}
