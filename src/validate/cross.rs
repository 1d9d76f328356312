//! The exact reduced-order model, with parameters identified from the rig,
//! against the rig: sustained backward whirl, free whirl without contact, and
//! a sweep over the drive speed through the contact band (both engines from
//! an ensemble of starts at each speed, [`super::speed_sweep`], with and
//! without gravity: with it, the imbalance's weight tilts the rig's hanging
//! disc, a moment the planar ROM lacks).

use super::speed_sweep::{rom_again, speed_sweep, speed_sweep_checks, SpeedSweep, STARTS};
use super::{Check, Tolerance};
use crate::model::contact::{ContactLaw, ContactState, FrictionLaw};
use crate::model::drive::Drive;
use crate::multibody::{RapierSettings, RigSim};
use crate::record::{Memory, Sample};
use crate::reduce::Identified;
use crate::rig::chain::Chain;
use std::path::Path;

const SUITE: &str = "cross";

/// What a window of samples says about a whirl.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WhirlMetrics {
    /// Whirl angle over spin angle travelled.
    pub over_spin: f64,
    /// Whirl angle over drive angle travelled.
    pub over_drive: f64,
    /// Mean normal force \[N\].
    pub normal_force: f64,
    /// Fraction of the samples in contact.
    pub contact: f64,
}

/// Whirl over spin, whirl over drive, mean normal force and contact fraction
/// over a window of samples.
pub fn whirl_metrics(s: &[Sample]) -> WhirlMetrics {
    let (a, b) = (s.first().expect("samples"), s.last().expect("samples"));
    let ratio = (b.whirl - a.whirl) / (b.alpha - a.alpha);
    let drive = (b.whirl - a.whirl) / (b.theta - a.theta);
    let f_n = s.iter().map(|x| x.f_n).sum::<f64>() / s.len() as f64;
    let contact =
        s.iter().filter(|x| x.state != ContactState::Free).count() as f64 / s.len() as f64;
    WhirlMetrics {
        over_spin: ratio,
        over_drive: drive,
        normal_force: f_n,
        contact,
    }
}

/// The rig's step in the time-domain checks ([`run_rig`]): the settings the
/// cross-validation's tolerances were set at (dt = 1e-4, backward-Euler
/// springs), not the faster default (the speed sweeps, which compare phase
/// labels, run the rig at the default step, which keeps the maps' labels).
/// These checks compare the ROM with the rig's dt -> 0 behaviour, and
/// the 3 s rolling start of the backward-whirl check converges as O(dt): its
/// mean normal force is about 1 % above the dt -> 0 limit at 1e-4 and 2.4 %
/// above at the default 2e-4 (the disc's tilt during the start grows with
/// dt), which would spend half of the check's 5 % on the step alone.
fn reference_settings(gravity: bool) -> RapierSettings {
    RapierSettings {
        gravity,
        dt: 1e-4,
        spring_implicitness: 1.0,
        ..RapierSettings::default()
    }
}

/// Runs the rig from its rest state (optionally displaced and moving) and
/// samples every 5 ms.
fn run_rig(
    chain: &Chain,
    law: ContactLaw,
    omega: f64,
    duration: f64,
    gravity: bool,
    start: impl FnOnce(&mut RigSim),
) -> Vec<Sample> {
    let settings = reference_settings(gravity);
    let mut sim = RigSim::new(chain, law, Drive::constant_speed(omega), settings);
    start(&mut sim);
    let every = (0.005 / sim.settings.dt).round() as usize;
    let mut out = vec![sim.sample()];
    for k in 0..((duration / sim.settings.dt) as usize) {
        sim.step();
        if k % every == every - 1 {
            out.push(sim.sample());
        }
    }
    out
}

fn run_rom(text: &str) -> Vec<Sample> {
    let sc = crate::run::load_text(text, "<identified rom>", "rom").expect("a valid ROM scenario");
    let mut m = Memory::default();
    crate::run::run_into(&sc, &mut m).expect("memory sink");
    m.samples
}

/// The identified ROM's scenario at `rpm`, with the friction and contact
/// damping given, for `duration`, starting from `initial` (a TOML table body).
fn rom_text(
    id: &Identified,
    rpm: f64,
    mu: (f64, f64),
    c_p: f64,
    duration: f64,
    initial: &str,
) -> String {
    let contact = format!(
        "law = \"switch\"\nmu_s = {:?}\nmu_k = {:?}\ndamping = {c_p:?}",
        mu.0, mu.1
    );
    let base = crate::reduce::rom_scenario_with_contact(id, "lab rig", "rom.exact3", rpm, &contact)
        .replace("duration = 60.0", &format!("duration = {duration:?}"));
    let head = base.split("[initial]").next().unwrap_or("").to_string();
    format!("{head}[initial]\n{initial}\n[output]\nsample_rate = 200.0\ntransient = 0.5\n[integrator]\nrtol = 1e-10\natol = 1e-12\n")
}

/// Normalized RMS difference of two series sampled at the same times.
pub fn nrms(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let d: f64 = (0..n).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>() / n as f64;
    let r: f64 = (0..n).map(|i| b[i].powi(2)).sum::<f64>() / n as f64;
    (d / r).sqrt()
}

/// The backward-whirl comparison: both engines started rolling backward on
/// the wall at `rpm` with rubber-rubber friction and a little contact damping.
/// Returns the metrics after the first third of the run, (rig, ROM).
pub fn backward_whirl(
    chain: &Chain,
    id: &Identified,
    rpm: f64,
    duration: f64,
) -> (WhirlMetrics, WhirlMetrics) {
    let (rig, rom, _) = backward_whirl_runs(chain, id, rpm, duration);
    let third = |s: &[Sample]| s.len() / 3;
    (
        whirl_metrics(&rig[third(&rig)..]),
        whirl_metrics(&rom[third(&rom)..]),
    )
}

/// The two records of [`backward_whirl`] (rig, ROM) and the ROM's scenario text.
pub fn backward_whirl_runs(
    chain: &Chain,
    id: &Identified,
    rpm: f64,
    duration: f64,
) -> (Vec<Sample>, Vec<Sample>, String) {
    let omega = crate::model::drive::rpm(rpm);
    let d = 2.0 * chain.rotor.radius;
    let dd = 2.0 * chain.shell.inner_radius;
    let w_whirl = -omega * d / (dd - d);
    // Just inside the clearance: the centrifugal force takes it to the wall.
    let rho = 0.5 * (dd - d) - 1e-4;
    let (mu_s, mu_k) = (1.08, 0.9);
    // Contact damping (zeta about 0.05 on the rotor) in both, so that the
    // first impact's bounce dies out: undamped, the ROM bounces on its contact
    // spring for good, while the rig loses a little to its rod.
    let c_p = 40.0;
    let law = chain.contact_law(c_p, FrictionLaw::Switch { mu_s, mu_k });
    let rig = run_rig(chain, law, omega, duration, true, |sim| {
        sim.displace_rotor(rho, 0.0);
        sim.give_rotor_velocity(0.0, w_whirl * rho);
    });
    let text = rom_text(
        id,
        rpm,
        (mu_s, mu_k),
        c_p,
        duration,
        &format!(
            "rho = {rho:?}\nphi_dot = {:?}\nalpha_dot = {omega:?}",
            w_whirl - omega
        ),
    );
    let rom = run_rom(&text);
    (rig, rom, text)
}

/// The slowest drive speed at which rolling backward whirl can last:
/// rolling on the wall at `omega_w = -Omega d/(D-d)`, the normal force is
/// `m_eff delta (omega_w^2 - omega_n^2)` (the centrifugal force of the whirl
/// less the rod's spring), so the whirl needs `Omega > omega_n (D-d)/d`
/// \[rad/s\]. Below, the rotor leaves the wall (and only grazes it at the
/// far point of its free orbit).
pub fn rolling_limit(chain: &Chain, omega_n: f64) -> f64 {
    let d = 2.0 * chain.rotor.radius;
    let dd = 2.0 * chain.shell.inner_radius;
    omega_n * (dd - d) / d
}

/// Rolling backward whirl started at 1.2 and 0.8 times [`rolling_limit`] on
/// both engines: it lasts above, the rotor leaves the wall below.
fn rolling_existence_checks(
    chain: &Chain,
    id: &Identified,
    progress: &mut dyn FnMut(&str),
) -> Vec<Check> {
    let limit = rolling_limit(chain, id.lateral_frequency);
    let rpm = crate::model::drive::to_rpm(limit);
    progress(&format!(
        "cross: rolling backward whirl just above and below its lowest drive speed {rpm:.2} rpm"
    ));
    let mut out = Vec::new();
    for (factor, above) in [(1.2, true), (0.8, false)] {
        // 8 s, judged on the second half: the rig's start (the static
        // cantilever shape, first-mode rates) is not its rolling equilibrium,
        // and at 1.2 x the limit it bounces on the wall for up to 1.5 s
        // (measured: in contact every sample after 1.54 s).
        let (rig, rom, _) = backward_whirl_runs(chain, id, factor * rpm, 8.0);
        for (engine, s) in [("rig", &rig), ("rom", &rom)] {
            let c = whirl_metrics(&s[s.len() / 2..]).contact;
            let (name, reference, tol, reason) = if above {
                (
                    "above",
                    0.99,
                    Tolerance::AtLeast,
                    "20 % above the limit the normal force is 44 % of m_eff delta omega_n^2 (0.28 N), far above the imbalance's and its weight's oscillating forces (under 0.05 N): sustained contact once the start's bouncing is over (second half of 8 s)",
                )
            } else {
                (
                    "below",
                    0.5,
                    Tolerance::AtMost,
                    "20 % below the limit the rotor leaves the wall at once and orbits freely between 0.8 delta and delta, touching only at the far point: mostly free",
                )
            };
            out.push(Check::new(
                SUITE,
                format!("rolling-limit-{name}-{engine}"),
                format!(
                    "contact fraction of rolling backward whirl started at {factor} x the lowest rolling speed ({:.2} rpm)",
                    factor * rpm
                ),
                c,
                reference,
                format!(
                    "rolling lasts only above Omega = omega_n (D-d)/d = {rpm:.2} rpm (omega_n = {:.3} rad/s, the rig's first lateral mode with gravity)",
                    id.lateral_frequency
                ),
                tol,
                reason,
            ));
        }
    }
    out
}

/// Writes the comparison's figures and one Rerun recording (`validation.rrd`)
/// with the ROM under `/rom/...` and the rig under `/rapier/...` on one timeline.
fn write_outputs(
    dir: &Path,
    rig: &[Sample],
    rom: &[Sample],
    rom_text: &str,
) -> std::io::Result<()> {
    use crate::plot::overlay::overlay;
    use crate::record::Sink;
    let runs: [(&str, &[Sample]); 2] = [("rom.exact3 (identified)", rom), ("rig (Rapier)", rig)];
    let title = "backward whirl at 73.8 rpm";
    overlay(
        dir,
        "backward-whirl-rho",
        &format!("{title}: rho"),
        "rho [m]",
        &runs,
        |s| s.rho,
    )?;
    overlay(
        dir,
        "backward-whirl-normal-force",
        &format!("{title}: normal force"),
        "F_n [N]",
        &runs,
        |s| s.f_n,
    )?;
    overlay(
        dir,
        "backward-whirl-whirl",
        &format!("{title}: whirl angle"),
        "whirl [rad]",
        &runs,
        |s| s.whirl,
    )?;
    let file = dir.join("validation.rrd");
    let dest = crate::sink::rerun::target::Destination::File(file.clone());
    let labels = ["rom".to_string(), "rapier".to_string()];
    let (rec, _) = crate::sink::rerun::Recording::open(&dest, &file, &labels, "validation")
        .map_err(|e| std::io::Error::other(e.to_string()))?;
    let rom_sc = crate::run::load_text(rom_text, "<identified rom>", "rom")
        .map_err(|e| std::io::Error::other(e.to_string()))?;
    let rig_sc = crate::run::default_scenario();
    for (k, (sc, samples)) in [(&rom_sc, rom), (&rig_sc, rig)].into_iter().enumerate() {
        let mut sink = rec.sink(k, &sc.info(), sc.frame_rate)?;
        for s in samples {
            sink.sample(s)?;
        }
        sink.finish(&crate::record::Outcome::Completed)?;
    }
    rec.close()?;
    Ok(())
}

/// The cross checks; with `outputs`, the figures and the recording of the
/// backward-whirl comparison go there.
pub fn checks(fast: bool, outputs: Option<&Path>, progress: &mut dyn FnMut(&str)) -> Vec<Check> {
    let mut out = Vec::new();
    let chain = crate::rig::urdf::chain_of(&crate::rig::Rig::lab());
    progress("cross: identifying the ROM from the rig (static tests)");
    let id = crate::reduce::identify(&chain);
    progress("cross: sustained backward whirl, rig and rom.exact3");
    let (rig_s, rom_s, rom_scenario) =
        backward_whirl_runs(&chain, &id, 73.8, if fast { 2.0 } else { 3.0 });
    if let Some(dir) = outputs {
        if let Err(e) = write_outputs(dir, &rig_s, &rom_s, &rom_scenario) {
            progress(&format!(
                "cross: could not write the figures or the recording: {e}"
            ));
        }
    }
    let third = |s: &[Sample]| s.len() / 3;
    let (rig, rom) = (
        whirl_metrics(&rig_s[third(&rig_s)..]),
        whirl_metrics(&rom_s[third(&rom_s)..]),
    );
    out.push(Check::new(
        SUITE,
        "backward-whirl-ratio",
        "whirl / spin in sustained backward whirl, ROM over rig",
        rom.over_spin / rig.over_spin,
        1.0,
        "the rig's whirl/spin (rolling, rubber-rubber, 73.8 rpm)",
        Tolerance::Relative { value: 0.05 },
        "issue 7: 5 %; both roll, so the ratio is near-kinematic",
    ));
    out.push(Check::new(
        SUITE,
        "backward-whirl-normal-force",
        "mean normal force in sustained backward whirl, ROM over rig",
        rom.normal_force / rig.normal_force,
        1.0,
        format!("the rig's mean normal force {:.3} N (ROM {:.3} N)", rig.normal_force, rom.normal_force),
        Tolerance::Relative { value: 0.05 },
        "issue 7: 5 %; the ROM has no disc tilt (the rig touches with the rim's edge, and the disc's gyroscopic moment in a -30 rad/s whirl) and one lateral mode",
    ));
    out.push(Check::new(
        SUITE,
        "backward-whirl-contact",
        "contact fraction of the ROM in the rig's sustained backward whirl",
        rom.contact.min(rig.contact),
        0.99,
        "both engines stay on the wall",
        Tolerance::AtLeast,
        "sustained rolling contact",
    ));
    if !fast {
        out.extend(rolling_existence_checks(&chain, &id, progress));
        let (from, step) = (48.0, 4.0);
        let speeds: Vec<f64> = (0..10).map(|k| from + step * k as f64).collect();
        progress("cross: both engines at 10 drive speeds, 48-84 rpm, 30 s each from 8 starts (rig: about 4 min on 2 cores)");
        let sw = SpeedSweep {
            speeds: &speeds,
            starts: &STARTS,
            duration: 30.0,
            transient: 10.0,
            gravity: true,
            rom_damping: 0.0,
        };
        let gravity = speed_sweep(&id, &sw);
        let g = "gravity on; the ROM identified with gravity";
        out.extend(speed_sweep_checks(&gravity, step, "gravity", g));
        progress("cross: the same without gravity (the ROM identified without gravity)");
        let id0 = crate::reduce::identify_with(&chain, false);
        let sw0 = SpeedSweep {
            gravity: false,
            ..sw
        };
        let plain = speed_sweep(&id0, &sw0);
        let n = "no gravity; the ROM identified without";
        out.extend(speed_sweep_checks(&plain, step, "no-gravity", n));
        // The rig loses a few per cent of the rotor's speed at each impact
        // (into the rod's higher modes and the disc's tilt); the one-mode ROM
        // bounces elastically. Give the ROM a contact damper with the rig's
        // measured restitution and compare again.
        let (cor, c_p) = (id.impact_restitution, id.contact_damping);
        progress(&format!(
            "cross: the ROM again with the rig's impact restitution {cor:.4} (contact damping {c_p:.2} N s/m)"
        ));
        let matched = format!(
            "the ROM's contact damping {c_p:.2} N s/m gives it the rig's measured coefficient of restitution {cor:.4}"
        );
        let gm = rom_again(
            &gravity,
            &id,
            &SpeedSweep {
                rom_damping: c_p,
                ..sw
            },
        );
        out.extend(speed_sweep_checks(
            &gm,
            step,
            "gravity-matched-restitution",
            &format!("{g}; {matched}"),
        ));
        let nm = rom_again(
            &plain,
            &id0,
            &SpeedSweep {
                rom_damping: c_p,
                ..sw0
            },
        );
        out.extend(speed_sweep_checks(
            &nm,
            step,
            "no-gravity-matched-restitution",
            &format!("{n}; {matched}"),
        ));
        out.extend(no_contact_checks(&chain, &id0, progress));
    }
    out
}

/// The engines without contact, 20 s at 40 rpm without gravity: rho(t) and
/// the twist of the rig and of the ROM identified without gravity (`id0`).
fn no_contact_checks(
    chain: &crate::rig::chain::Chain,
    id0: &crate::reduce::Identified,
    progress: &mut dyn FnMut(&str),
) -> Vec<Check> {
    let mut out = Vec::new();
    // Without gravity: with it, the imbalance's weight tilts the hanging
    // disc (a moment m_b g e, rotating with the rotor) and moves its
    // centre about 1 mm away from the imbalance, which cancels most of
    // the centrifugal response at 40 rpm; the ROMs have no such term.
    progress("cross: no contact, 20 s at 40 rpm, no gravity, rig and rom.exact3 (identified without gravity)");
    let omega = crate::model::drive::rpm(40.0);
    let law = chain.contact_law(
        0.0,
        FrictionLaw::Switch {
            mu_s: 0.36,
            mu_k: 0.3,
        },
    );
    // The rig starts turning rigidly with the drive (its joint rates are
    // relative), so the ROM starts with the rotor spinning at the drive speed.
    let rig = run_rig(chain, law, omega, 20.0, false, |_| {});
    let rom = run_rom(&rom_text(id0, 40.0, (0.36, 0.3), 0.0, 20.0, "rho = 1e-9"));
    let n = rig.len().min(rom.len());
    let pick = |s: &[Sample], f: fn(&Sample) -> f64| s[..n].iter().map(f).collect::<Vec<_>>();
    let e_rho = nrms(&pick(&rom, |s| s.rho), &pick(&rig, |s| s.rho));
    let e_tw = nrms(&pick(&rom, |s| s.twist()), &pick(&rig, |s| s.twist()));
    out.push(Check::new(
        SUITE,
        "no-contact-rho-nrms",
        "NRMS difference of rho(t) over 20 s, 40 rpm, no gravity",
        e_rho,
        0.1,
        "the rig's rho(t)",
        Tolerance::AtMost,
        "the ROM's lateral mode is identified from the rig's (same stiffness and frequency within 0.3 %); the undamped starting transient of both beats against the synchronous response, so a frequency error of e drifts the phase by e omega t (0.13 rad over 20 s at 0.1 %)",
    ));
    out.push(Check::new(
        SUITE,
        "no-contact-twist-nrms",
        "NRMS difference of the twist alpha - theta over 20 s, 40 rpm, no gravity",
        e_tw,
        0.1,
        "the rig's twist",
        Tolerance::AtMost,
        "both start turning rigidly with the drive, so the twist is excited only through the imbalance, which couples the whirl to the spin; the ROM's torsion is one spring on a rigid disc, the rig's a chain of 8 with the disc's tilt: 10 % is what the identified parameters (0.3 %) and one mode should give",
    ));
    out
}
