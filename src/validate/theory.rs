//! Checks against closed-form theory.

use super::{Check, Tolerance};
use crate::model::contact::{ContactLaw, FrictionLaw};
use crate::model::drive::Drive;
use crate::model::params::RomParams;
use crate::multibody::{RapierSettings, RigSim};
use crate::record::{Memory, Sample};
use crate::rig::urdf::chain_of;
use crate::rig::Rig;
use rapier3d_f64::prelude::Vector;
use std::f64::consts::{PI, TAU};

const SUITE: &str = "theory";

/// Amplitude and phase of the component of the rotor centre's motion that
/// whirls with the drive at `omega`: the Hann-windowed mean of
/// `(x + i y) e^{-i omega t}` over `t >= t0` (the free transient, at another
/// frequency, leaks in only at second order in 1 / (T |omega - omega_n|)).
pub fn synchronous(samples: &[Sample], omega: f64, t0: f64) -> (f64, f64) {
    let w: Vec<&Sample> = samples.iter().filter(|s| s.t >= t0).collect();
    let n = w.len().max(2);
    let (mut re, mut im, mut sw) = (0.0, 0.0, 0.0);
    for (k, s) in w.iter().enumerate() {
        let h = 0.5 - 0.5 * (TAU * k as f64 / (n - 1) as f64).cos();
        let (sn, cs) = (omega * s.t).sin_cos();
        // (x + i y)(cos - i sin)
        re += h * (s.x * cs + s.y * sn);
        im += h * (s.y * cs - s.x * sn);
        sw += h;
    }
    ((re * re + im * im).sqrt() / sw, im.atan2(re))
}

/// The undamped Jeffcott rotor: whirl amplitude of the centre for an
/// imbalance `m_b e` on a total whirling mass `m_t` at `r = Omega/omega_n`.
pub fn jeffcott_amplitude(m_b: f64, e: f64, m_t: f64, r: f64) -> f64 {
    m_b * e * r * r / (1.0 - r * r).abs() / m_t
}

fn rom_jeffcott(p: &RomParams, r: f64, duration: f64) -> Vec<Sample> {
    let omega_n = (p.k_r / (p.m + p.m_b)).sqrt();
    let rpm = crate::model::drive::to_rpm(r * omega_n);
    let text = format!(
        "schema = 1\nmodel = \"rom.exact3\"\nduration = {duration:?}\n[rig]\n\
         m = {:?}\nm_b = {:?}\ne = {:?}\ni1 = {:?}\ni2 = {:?}\ni3 = {:?}\nk_r = {:?}\nk_t = {:?}\nk_tor = {:?}\n\
         k_p = {:?}\nshell_diameter = {:?}\nrotor_diameter = {:?}\nrho0 = 0.0\n\
         [contact]\nmu_s = 0.3\nmu_k = 0.3\n[drive]\nspeed_rpm = {rpm:?}\n[initial]\nrho = 1e-9\n\
         [integrator]\nrtol = 1e-10\natol = 1e-12\n[output]\nsample_rate = 100.0\ntransient = 1.0\n",
        p.m, p.m_b, p.e, p.i1, p.i2, p.i3, p.k_r, p.k_t, p.k_tor, p.k_p, p.shell_diameter, p.rotor_diameter
    );
    let sc =
        crate::run::load_text(&text, "<jeffcott>", "jeffcott").expect("a valid Jeffcott scenario");
    let mut m = Memory::default();
    crate::run::run_into(&sc, &mut m).expect("memory sink");
    m.samples
}

/// The equilibrium checks of eq. 3.53: the modified 4-DOF model with light
/// damping, no drive torque, released off its rest position, settles at
/// `rho = (K_r rho0 + lambda K_p delta) / (K_r + lambda K_p)`, without
/// contact (rho0 inside the clearance) and pressed into the wall (rho0
/// beyond it).
fn equilibrium_checks() -> Vec<Check> {
    let mut out = Vec::new();
    for (rho0, contact) in [(0.010, false), (0.0205, true)] {
        let text = format!(
            "schema = 1\nmodel = \"rom.liao4\"\nduration = 60.0\n[rig]\ntable = \"table-3.3\"\n\
             rho0 = {rho0:?}\nc_r = 2.0\nc_t = 2.0\nc_tor = 0.05\n[contact]\npair = \"rubber-aluminium\"\n\
             damping = 20.0\n[drive]\ntorque = 0.0\n[initial]\nrho = 0.005\nphi = 0.2\nalpha = 0.3\n"
        );
        let sc = crate::run::load_text(&text, "<equilibrium>", "equilibrium")
            .expect("a valid equilibrium scenario");
        let mut m = Memory::default();
        crate::run::run_into(&sc, &mut m).expect("memory sink");
        let p = sc.params;
        let last = m.samples.last().map_or(f64::NAN, |s| s.rho);
        let expected = crate::eigen::equilibrium_rho(p.k_r, p.rho0, p.k_p, p.clearance(), contact);
        out.push(Check::new(
            SUITE,
            if contact {
                "equilibrium-eq-3.53-contact"
            } else {
                "equilibrium-eq-3.53-free"
            },
            "rho after 60 s, damped, no drive torque [m]",
            last,
            expected,
            format!(
                "eq. 3.53 (rho0 = {rho0} m, {}; rom.liao4, Table 3.3)",
                if contact { "pressed into the wall, lambda = 1" } else { "no contact, lambda = 0" }
            ),
            Tolerance::Absolute { value: 1e-7 },
            "the slowest mode decays as exp(-c t / 2 m) (about e^-80 after 60 s); what remains is the integrator's tolerance",
        ));
    }
    out
}

fn rig_jeffcott(rig: &Rig, omega: f64, duration: f64) -> Vec<Sample> {
    let law = ContactLaw {
        k_p: rig.shell.k_p,
        c_p: 0.0,
        friction: FrictionLaw::Switch {
            mu_s: 0.3,
            mu_k: 0.3,
        },
    };
    let settings = RapierSettings {
        gravity: false,
        ..RapierSettings::default()
    };
    let mut sim = RigSim::new(&chain_of(rig), law, Drive::constant_speed(omega), settings);
    let every = (0.01 / settings.dt).round() as usize;
    let mut out = Vec::new();
    for k in 0..((duration / settings.dt) as usize) {
        sim.step();
        if k % every == every - 1 {
            out.push(sim.sample());
        }
    }
    out
}

/// Phase error against the Jeffcott phase (0 below, pi above the critical speed).
fn phase_error(phase: f64, r: f64) -> f64 {
    let want = if r < 1.0 { 0.0 } else { PI };
    let d = (phase - want).rem_euclid(TAU);
    d.min(TAU - d)
}

/// The theory checks.
pub fn checks(fast: bool, progress: &mut dyn FnMut(&str)) -> Vec<Check> {
    let mut out = Vec::new();
    let rig = Rig::lab();
    progress("theory: Jeffcott response of rom.exact3");
    let p = RomParams {
        rho0: 0.0,
        ..rig.rom_params()
    };
    let m_t = p.m + p.m_b;
    for r in [0.5, 0.8, 1.5, 2.0] {
        let s = rom_jeffcott(&p, r, 40.0);
        let omega = r * (p.k_r / m_t).sqrt();
        let (a, ph) = synchronous(&s, omega, 10.0);
        out.push(Check::new(
            SUITE,
            format!("jeffcott-rom-r{r}"),
            "synchronous whirl amplitude [m]",
            a,
            jeffcott_amplitude(p.m_b, p.e, m_t, r),
            "undamped Jeffcott rotor m_b e r^2 / |1 - r^2| / m_t (the exact ROM, no contact, rho0 = 0)",
            Tolerance::Relative { value: 0.005 },
            "the ROM is a Jeffcott rotor exactly; the windowed demodulation leaks the free transient in at (1/(T |Omega - omega_n|))^2 < 1e-3",
        ));
        out.push(Check::new(
            SUITE,
            format!("jeffcott-rom-phase-r{r}"),
            "phase error of the whirl against the imbalance [rad]",
            phase_error(ph, r),
            0.0,
            "in phase below the critical speed, opposite above",
            Tolerance::Absolute { value: 0.02 },
            "no damping: the phase jumps from 0 to pi; 0.02 rad bounds the demodulation error",
        ));
    }
    progress("theory: equilibrium of eq. 3.53 (rom.liao4)");
    out.extend(equilibrium_checks());
    if !fast {
        progress("theory: Jeffcott response of the rig (4 runs of 30 s, no gravity)");
        let chain = chain_of(&rig);
        let k = crate::reduce::static_lateral_stiffness(&chain, false);
        let omega_n = crate::reduce::lateral_frequency(&chain, false);
        let m_t = k / (omega_n * omega_n);
        use rayon::prelude::*;
        let ratios = [0.5, 0.8, 1.5, 2.0];
        let runs: Vec<Vec<Sample>> = ratios
            .par_iter()
            .map(|r| rig_jeffcott(&rig, r * omega_n, 30.0))
            .collect();
        for (r, s) in ratios.into_iter().zip(&runs) {
            let omega = r * omega_n;
            let (a, ph) = synchronous(s, omega, 5.0);
            out.push(Check::new(
                SUITE,
                format!("jeffcott-rig-r{r}"),
                "synchronous whirl amplitude [m]",
                a,
                jeffcott_amplitude(rig.imbalance.mass, rig.imbalance.radius, m_t, r),
                format!(
                    "Jeffcott with the rig's own static stiffness {k:.3} N/m and first lateral mode {omega_n:.4} rad/s (modal mass {m_t:.4} kg), no gravity"
                ),
                Tolerance::Relative { value: 0.03 },
                "the rod's higher modes and the disc's tilt and gyroscopic moment (forward synchronous whirl stiffens by about (I_p - I_t) Omega^2 psi) are outside Jeffcott; each is below 1-2 %",
            ));
            out.push(Check::new(
                SUITE,
                format!("jeffcott-rig-phase-r{r}"),
                "phase error of the whirl against the imbalance [rad]",
                phase_error(ph, r),
                0.0,
                "in phase below the critical speed, opposite above",
                Tolerance::Absolute { value: 0.1 },
                "the disc lags the drive by the rod's torsional windup and the starting transient",
            ));
        }
        progress("theory: natural frequencies of the rig");
        let wt = crate::reduce::torsional_frequency(&chain);
        let i = rig.bottom_disc.inertia + rig.imbalance.mass * rig.imbalance.radius.powi(2);
        out.push(Check::new(
            SUITE,
            "torsional-frequency-rig",
            "first torsional frequency, top held [rad/s]",
            wt,
            (rig.torsional_stiffness() / i).sqrt(),
            "sqrt(GJ/L / (I2 + m_b e^2))",
            Tolerance::Relative { value: 0.01 },
            "the rod's own polar inertia (4e-4 of I2) and backward Euler's frequency error (omega dt)^2 are far below 1 %",
        ));
        let mut quiet = rig.clone();
        quiet.imbalance.mass = 0.0;
        let qc = chain_of(&quiet);
        let wl = crate::reduce::lateral_frequency(&qc, true);
        let l = rig.rod.length;
        let i_t = 0.5 * rig.bottom_disc.inertia
            + rig.bottom_disc.mass * rig.bottom_disc.thickness.powi(2) / 12.0;
        let m_eff =
            quiet.hanging_mass() + 33.0 / 140.0 * quiet.rod_mass() + i_t * (1.5 / l).powi(2);
        out.push(Check::new(
            SUITE,
            "lateral-frequency-rig",
            "first lateral frequency, top held, gravity [rad/s]",
            wl,
            (quiet.gravity_stiffened_lateral_stiffness() / m_eff).sqrt(),
            "Rayleigh: tensioned-cantilever stiffness on the disc, 33/140 of the rod and the disc's tilt inertia",
            Tolerance::Relative { value: 0.02 },
            "Rayleigh's static mode shape and the neglected rod weight in the tension (10 % of the disc's) each move the frequency by under 1 %",
        ));
        out.push(Check::new(
            SUITE,
            "lateral-critical-speed-vs-dissertation",
            "rig's lateral critical speed over the dissertation's sqrt(K_r/m) (Table 3.3)",
            wl / (27.2f64 / 0.708).sqrt(),
            1.0,
            "the dissertation's K_r = 27.2 N/m on m = 0.708 kg (58.6 rpm)",
            Tolerance::Relative { value: 0.05 },
            "reported for comparison: the rig is stiffened by gravity (33.7 N/m), Table 3.3's K_r lies between 3EI/L^3 and that",
        ));
        progress("theory: rolling on the wall (rig)");
        out.push(rolling_check(&rig));
    }
    out
}

/// Backward whirl by rolling without slip: the rig's rotor pushed onto the
/// wall, driven; whirl over spin against -d/(D-d) and the experiment's 4.05.
fn rolling_check(rig: &Rig) -> Check {
    let mut quiet = rig.clone();
    quiet.imbalance.mass = 0.0;
    let law = ContactLaw {
        k_p: quiet.shell.k_p,
        c_p: 0.0,
        friction: FrictionLaw::Switch {
            mu_s: 1.5,
            mu_k: 1.5,
        },
    };
    let settings = RapierSettings {
        gravity: false,
        ..RapierSettings::default()
    };
    let mut sim = RigSim::new(&chain_of(&quiet), law, Drive::constant_speed(3.0), settings);
    sim.displace_rotor(quiet.clearance() - 1e-4, 0.0);
    let (mut w0, mut a0) = (0.0, 0.0);
    for k in 0..15000 {
        let c = sim.rotor_centre();
        let radial = Vector::new(c.x, c.y, 0.0).normalize();
        sim.clear_rotor_loads();
        sim.add_rotor_force(radial * 20.0, c);
        sim.step();
        if k == 5000 {
            let s = sim.sample();
            w0 = s.whirl;
            a0 = s.alpha;
        }
    }
    let s = sim.sample();
    let d = quiet.bottom_disc.diameter;
    let dd = quiet.shell.inner_diameter;
    Check::new(
        SUITE,
        "rolling-ratio-rig",
        "whirl / spin while rolling on the wall",
        (s.whirl - w0) / (s.alpha - a0),
        -d / (dd - d),
        "-d/(D-d) = -3.897 (no slip at the contact); the experiment measured 4.05 (Sec. 2.3.4)",
        Tolerance::Relative { value: 0.01 },
        "rolling is kinematic; the residual slip of the solver's stick (below 3e-4 m/s) and the disc's tilt (the rim's edge touches) stay below 1 %",
    )
}
