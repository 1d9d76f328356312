//! Benchmarks and accuracy probes of the multibody rig (`drillsim bench
//! --engine rapier`, `cargo bench --bench rapier`): the cost per step and the
//! real-time factor against the rod's discretization, with and without
//! sustained contact, and the impact's duration and restitution against dt.

use crate::model::contact::ContactState;
use crate::model::contact::{ContactLaw, FrictionLaw};
use crate::model::drive::Drive;
use crate::multibody::{RapierSettings, RigSim};
use crate::reduce::{impact, Impact};
use crate::rig::urdf::chain_of;
use crate::rig::Rig;
use rapier3d_f64::prelude::{MassMatrixAssembly, Vector};
use std::time::Instant;

/// The cost of stepping one rig.
#[derive(Debug, Clone, serde::Serialize)]
pub struct StepCost {
    /// Rod segments.
    pub segments: usize,
    /// Whether the rotor was held in contact with the shell.
    pub contact: bool,
    /// Time step \[s\].
    pub dt: f64,
    /// Median wall time per step over the repetitions \[s\].
    pub per_step: f64,
    /// Simulated time over wall time.
    pub real_time_factor: f64,
    /// Share of the timed steps with a contact force (1 in sustained contact).
    pub contact_share: f64,
    /// The same with Rapier's original dense mass-matrix assembly
    /// (`MassMatrixAssembly::Dense`) \[s\].
    pub per_step_dense: f64,
}

/// Median wall time per step of the lab rig with `segments` segments at
/// 73.8 rpm; with `contact` the rotor is pushed outward (a radial 5 N at
/// its centre) and settled onto the wall (see [`step_cost_with`]) so that it
/// rolls on it throughout the timed steps.
pub fn step_cost(segments: usize, contact: bool, dt: f64, steps: usize, reps: usize) -> StepCost {
    let [timed, dense] = [MassMatrixAssembly::Articulated, MassMatrixAssembly::Dense]
        .map(|assembly| step_cost_with(segments, contact, dt, steps, reps, assembly));
    StepCost {
        segments,
        contact,
        dt,
        per_step: timed.per_step,
        real_time_factor: dt / timed.per_step,
        contact_share: timed.contact_share,
        per_step_dense: dense.per_step,
    }
}

/// How long the pushed rotor is stepped, untimed, before the timed steps:
/// released at the wall it bounces (the contact's restitution is 0.97) and
/// rolls on it without leaving from about 0.6 s on (N = 8, dt = 1e-4) \[s\].
pub const CONTACT_SETTLING: f64 = 1.0;

/// What [`step_cost_with`] measured.
#[derive(Debug, Clone, Copy)]
pub struct Timed {
    /// Median wall time per step over the repetitions \[s\].
    pub per_step: f64,
    /// Share of the timed steps of the median repetition with a contact force.
    pub contact_share: f64,
}

/// Median wall time per step of [`step_cost`] with the given assembly of the
/// mass matrices, and the share of its timed steps in contact. With
/// `contact`, the rotor is first stepped for [`CONTACT_SETTLING`] with the
/// push (with the articulated factorization, whichever assembly is timed), so
/// that the timed steps are in sustained contact.
pub fn step_cost_with(
    segments: usize,
    contact: bool,
    dt: f64,
    steps: usize,
    reps: usize,
    assembly: MassMatrixAssembly,
) -> Timed {
    let mut rig = Rig::lab();
    rig.rod.segments = segments;
    let law = ContactLaw {
        k_p: rig.shell.k_p,
        c_p: 0.0,
        friction: FrictionLaw::Switch {
            mu_s: 0.36,
            mu_k: 0.3,
        },
    };
    let settings = RapierSettings {
        dt,
        ..RapierSettings::default()
    };
    let chain = chain_of(&rig);
    let push = |sim: &mut RigSim| {
        let c = sim.rotor_centre();
        let radial = Vector::new(c.x, c.y, 0.0).normalize_or_zero();
        sim.clear_rotor_loads();
        sim.add_rotor_force(radial * 5.0, c);
    };
    let mut runs = Vec::new();
    for _ in 0..reps.max(1) {
        let mut sim = RigSim::new(
            &chain,
            law,
            Drive::constant_speed(crate::model::drive::rpm(73.8)),
            settings,
        );
        if contact {
            sim.displace_rotor(rig.clearance(), 0.0);
            for _ in 0..(CONTACT_SETTLING / dt).round() as usize {
                push(&mut sim);
                sim.step();
            }
        }
        sim.set_mass_matrix_assembly(assembly);
        let mut in_contact = 0;
        let start = Instant::now();
        for _ in 0..steps {
            if contact {
                push(&mut sim);
            }
            sim.step();
            in_contact += usize::from(sim.contact_forces().normal > 0.0);
        }
        let per_step = start.elapsed().as_secs_f64() / steps as f64;
        runs.push((per_step, in_contact as f64 / steps as f64));
        std::hint::black_box(sim.sample());
    }
    runs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (per_step, contact_share) = runs[runs.len() / 2];
    Timed {
        per_step,
        contact_share,
    }
}

/// The rig's benchmark suite: step costs for N = 4, 8, 16, 32 without and
/// with contact at the default dt (2e-4), at N = 8 in contact at 1e-4 and
/// 5e-4 too, and the impact against dt.
pub fn suite(reps: usize) -> (Vec<StepCost>, Vec<Impact>) {
    suite_reporting(reps, crate::progress::Mode::Off)
}

/// [`suite`] with its progress (over its 15 benchmarks) shown as `mode` says.
pub fn suite_reporting(reps: usize, mode: crate::progress::Mode) -> (Vec<StepCost>, Vec<Impact>) {
    let bar = crate::progress::Progress::new(mode, "bench rapier", 15.0, "benchmarks");
    let mut costs = Vec::new();
    let dt = RapierSettings::default().dt;
    for n in [4, 8, 16, 32] {
        let steps = if n >= 32 { 500 } else { 2000 };
        for contact in [false, true] {
            costs.push(step_cost(n, contact, dt, steps, reps));
            bar.set(costs.len() as f64);
        }
    }
    for dt in [1e-4, 5e-4] {
        costs.push(step_cost(8, true, dt, 2000, reps));
        bar.set(costs.len() as f64);
    }
    let mut impacts = Vec::new();
    for dt in [2.5e-5, 1e-4, 2e-4, 5e-4, 1e-3] {
        impacts.push(impact(dt, 0.2));
        bar.set((costs.len() + impacts.len()) as f64);
    }
    bar.finish();
    (costs, impacts)
}

/// The suite's results as a text table.
pub fn report(costs: &[StepCost], impacts: &[Impact]) -> String {
    let mut s = format!("rig step cost (lab rig, 73.8 rpm; contact: pushed on the wall, settled for {CONTACT_SETTLING} s, share of the timed steps in contact; dense: Rapier's original mass-matrix assembly)\n  N  contact  share  dt [s]   per step [ms]  real-time factor  dense [ms]  dense RTF  speed-up\n");
    for c in costs {
        s += &format!(
            "{:>3}  {:<7}  {:>5.2}  {:<7.1e}  {:>13.4}  {:>16.2}  {:>10.4}  {:>9.2}  {:>8.2}\n",
            c.segments,
            if c.contact { "yes" } else { "no" },
            c.contact_share,
            c.dt,
            c.per_step * 1e3,
            c.real_time_factor,
            c.per_step_dense * 1e3,
            c.dt / c.per_step_dense,
            c.per_step_dense / c.per_step
        );
    }
    s += "impact at 0.2 m/s (N = 8): duration vs pi sqrt(m_eff/K_p)\n  dt [s]    duration [ms]  expected [ms]  error [%]  restitution\n";
    for i in impacts {
        s += &format!(
            "  {:<8.1e}  {:>13.4}  {:>13.4}  {:>9.2}  {:>11.3}\n",
            i.dt,
            i.duration * 1e3,
            i.expected * 1e3,
            100.0 * (i.duration / i.expected - 1.0),
            i.restitution
        );
    }
    s
}

/// The rig's accuracy at one time step (the lab rig, N = 8, the other
/// settings at their defaults): the figures the speed target is held to,
/// each against its own reference.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Accuracy {
    /// Time step \[s\].
    pub dt: f64,
    /// The joint springs' implicitness (`RapierSettings::spring_implicitness`).
    pub spring_implicitness: f64,
    /// Static lateral stiffness at the disc over the cantilever's 3EI/L^3,
    /// minus one (settled at dt = 1e-3: a static figure).
    pub lateral_stiffness_error: f64,
    /// Static stiffness of the contact (rotor pressed on the wall) over K_p, minus one.
    pub contact_stiffness_error: f64,
    /// Impact duration over pi sqrt(m_eff / K_p), minus one.
    pub impact_duration_error: f64,
    /// Coefficient of restitution of the impact.
    pub restitution: f64,
    /// The same at dt = 2.5e-5.
    pub restitution_small_dt: f64,
    /// Whirl over spin while rolling on the wall, over -d/(D-d), minus one.
    pub rolling_ratio_error: f64,
    /// The same over the compliant contact's `-d/(D-d+2 delta)`, `delta`
    /// the rim's penetration ([`Rolling::compliant`]).
    pub rolling_ratio_error_compliant: f64,
    /// Largest slip speed under a tangential load of 0.9 mu_s N \[m/s\].
    pub stick_creep: f64,
    /// Share of the contact samples in the slip state while the lab rig
    /// rolls on the wall ([`rolling_slip_share`]).
    pub rolling_slip_share: f64,
    /// The same at dt = 5e-5 (set by [`accuracy_suite`]; NaN from [`accuracy`]).
    pub rolling_slip_share_small_dt: f64,
    /// Numerical damping ratio of the first lateral mode (no physical damping).
    pub lateral_damping: f64,
    /// Numerical damping ratio of the first torsional mode (no physical damping).
    pub torsional_damping: f64,
}

fn quiet_rig() -> Rig {
    let mut rig = Rig::lab();
    rig.imbalance.mass = 0.0;
    rig
}

fn law_of(rig: &Rig, mu_s: f64, mu_k: f64) -> ContactLaw {
    ContactLaw {
        k_p: rig.shell.k_p,
        c_p: rig.shell.contact_damping,
        friction: FrictionLaw::Switch { mu_s, mu_k },
    }
}

/// The settings an accuracy figure is taken at: the time step and the
/// springs' implicitness (everything else default).
pub fn stepping(dt: f64, spring_implicitness: f64) -> RapierSettings {
    RapierSettings {
        dt,
        spring_implicitness,
        ..RapierSettings::default()
    }
}

fn settings_of(base: RapierSettings, gravity: bool) -> RapierSettings {
    RapierSettings { gravity, ..base }
}

/// Lateral tip stiffness of the damped rod under 0.1 N at the disc centre,
/// settled (no gravity) \[N/m\].
fn settled_lateral_stiffness(base: RapierSettings) -> f64 {
    let dt = base.dt;
    let mut rig = quiet_rig();
    rig.rod.bending_damping = 2.0;
    rig.rod.torsion_damping = 0.1;
    let mut sim = RigSim::new(
        &chain_of(&rig),
        law_of(&rig, 0.0, 0.0),
        Drive::constant_speed(0.0),
        settings_of(base, false),
    );
    let f = 0.1;
    let c0 = sim.rotor_centre();
    sim.add_rotor_force(Vector::new(f, 0.0, 0.0), c0);
    let mut last = f64::INFINITY;
    for _ in 0..40 {
        for _ in 0..((5.0 / dt) as usize) {
            sim.step();
        }
        let k = f / (sim.rotor_centre().x - c0.x);
        if (k / last - 1.0).abs() < 1e-5 {
            return k;
        }
        last = k;
    }
    last
}

/// The rotor pressed on the wall along +x with 10 N (no gravity, top held,
/// damped rod), settled for 3 s.
fn pressed(mu_s: f64, mu_k: f64, base: RapierSettings) -> RigSim {
    let dt = base.dt;
    let mut rig = quiet_rig();
    rig.rod.bending_damping = 2.0;
    rig.rod.torsion_damping = 0.5;
    let mut sim = RigSim::new(
        &chain_of(&rig),
        law_of(&rig, mu_s, mu_k),
        Drive::constant_speed(0.0),
        settings_of(base, false),
    );
    sim.displace_rotor(rig.clearance() - 1e-4, 0.0);
    let c = sim.rotor_centre();
    sim.add_rotor_force(Vector::new(10.0, 0.0, 0.0), c);
    for _ in 0..((3.0 / dt) as usize) {
        sim.step();
    }
    sim
}

/// Wall stiffness of the pressed rotor over K_p, minus one.
fn contact_stiffness_error(base: RapierSettings) -> f64 {
    let rig = quiet_rig();
    let mut sim = pressed(0.0, 0.0, base);
    let s = sim.sample();
    let pen = -sim.rim().gap;
    let rod = chain_of(&rig).lateral_stiffness() * s.x;
    (10.0 - rod) / pen / rig.shell.k_p - 1.0
}

/// Largest slip speed of the pressed rotor under 0.9 mu_s N at the rim for 0.5 s.
pub fn stick_creep(base: RapierSettings) -> f64 {
    let dt = base.dt;
    let (mu_s, mu_k) = (0.36, 0.3);
    let mut sim = pressed(mu_s, mu_k, base);
    let n0 = sim.contact_forces().normal;
    let mut creep: f64 = 0.0;
    for _ in 0..((0.5 / dt) as usize) {
        let n = sim.contact_forces().normal.max(n0 * 0.5);
        let k = sim.rim();
        let c = sim.rotor_centre();
        sim.clear_rotor_loads();
        sim.add_rotor_force(Vector::new(10.0, 0.0, 0.0), c);
        sim.add_rotor_force(Vector::new(0.0, 0.9 * mu_s * n, 0.0), k.point);
        sim.step();
        creep = creep.max(sim.sample().v_rel.abs());
        if sim.contact_forces().state != ContactState::Stick {
            return f64::INFINITY;
        }
    }
    creep
}

/// The rotor rolling on the wall: whirl over spin against two references.
#[derive(Debug, Clone, Copy)]
pub struct Rolling {
    /// Whirl over spin over the rigid contact's `-d/(D-d)`, minus one.
    pub rigid: f64,
    /// Whirl over spin over `-d/(D-d+2 delta)`, minus one: the rim point
    /// the stick holds is `delta` (the mean penetration, `F_n / K_p`) beyond
    /// the wall, so rolling without slip turns the whirl `d/(D-d+2 delta)`
    /// times the spin.
    pub compliant: f64,
    /// The mean penetration `delta` over the measured second \[m\].
    pub penetration: f64,
}

/// Whirl over spin of the lab rig's rotor (no imbalance) rolling on the
/// wall ([`rolling_on`]).
pub fn rolling(base: RapierSettings) -> Rolling {
    rolling_on(&quiet_rig(), base)
}

/// Whirl over spin of `rig`'s rotor rolling on the wall (pushed out with
/// 20 N, top at 3 rad/s, mu 1.5), over 1 s after 0.5 s of settling.
pub fn rolling_on(rig: &Rig, base: RapierSettings) -> Rolling {
    let dt = base.dt;
    let mut sim = RigSim::new(
        &chain_of(rig),
        law_of(rig, 1.5, 1.5),
        Drive::constant_speed(3.0),
        settings_of(base, false),
    );
    sim.displace_rotor(rig.clearance() - 1e-4, 0.0);
    let (settle, total) = ((0.5 / dt) as usize, (1.5 / dt) as usize);
    let (mut w0, mut a0, mut depth) = (0.0, 0.0, 0.0);
    for k in 0..total {
        let c = sim.rotor_centre();
        let radial = Vector::new(c.x, c.y, 0.0).normalize();
        sim.clear_rotor_loads();
        sim.add_rotor_force(radial * 20.0, c);
        sim.step();
        if k == settle {
            let s = sim.sample();
            w0 = s.whirl;
            a0 = s.alpha;
        }
        if k > settle {
            depth -= sim.rim().gap.min(0.0);
        }
    }
    let s = sim.sample();
    let ratio = (s.whirl - w0) / (s.alpha - a0);
    let penetration = depth / (total - settle - 1) as f64;
    let (d, dd) = (rig.bottom_disc.diameter, rig.shell.inner_diameter);
    Rolling {
        rigid: ratio / (-d / (dd - d)) - 1.0,
        compliant: ratio / (-d / (dd - d + 2.0 * penetration)) - 1.0,
        penetration,
    }
}

/// Whirl over spin of the rotor rolling on the wall (pushed out with 20 N,
/// top at 3 rad/s), over -d/(D-d), minus one ([`rolling`]).
pub fn rolling_ratio_error(base: RapierSettings) -> f64 {
    rolling(base).rigid
}

/// Share of the contact samples in the slip state (the friction at its
/// Coulomb limit) while the lab rig rolls on the wall in backward whirl: the
/// embedded default scenario (the calibrated rig, gravity, 28 g, rubber-Al,
/// run up to 73.8 rpm in 8 s), 12 s at these settings' dt and spring
/// implicitness (the scenario's own for the rest), the samples after
/// 6 s. The rolling rim sticks; the share falls to 0 as dt does.
pub fn rolling_slip_share(base: RapierSettings) -> f64 {
    let mut sc = crate::run::default_scenario();
    sc.duration = 12.0;
    sc.transient = 6.0;
    let after = sc.transient;
    let setup = sc.rig.as_mut().expect("a rig scenario");
    setup.settings.dt = base.dt;
    setup.settings.spring_implicitness = base.spring_implicitness;
    let mut m = crate::record::Memory::default();
    crate::run::run_into(&sc, &mut m).expect("a run into memory");
    let contact: Vec<_> = m
        .samples
        .iter()
        .filter(|s| s.t > after && s.state != ContactState::Free)
        .collect();
    let slip = contact
        .iter()
        .filter(|s| s.state == ContactState::Slip)
        .count();
    slip as f64 / contact.len().max(1) as f64
}

/// Damping ratio of a free oscillation from its period (upward mean
/// crossings) and the decay of its amplitude from the second period to the
/// last.
fn damping_ratio(t: &[f64], x: &[f64]) -> f64 {
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let mut crossings = Vec::new();
    for i in 1..x.len() {
        let (a, b) = (x[i - 1] - mean, x[i] - mean);
        if a < 0.0 && b >= 0.0 {
            crossings.push(t[i - 1] + (t[i] - t[i - 1]) * (-a) / (b - a));
        }
    }
    if crossings.len() < 4 {
        return f64::NAN;
    }
    let m = crossings.len();
    let period = (crossings[m - 1] - crossings[0]) / (m - 1) as f64;
    let amplitude = |from: f64, to: f64| {
        t.iter()
            .zip(x)
            .filter(|(s, _)| **s >= from && **s < to)
            .map(|(_, v)| (v - mean).abs())
            .fold(0.0, f64::max)
    };
    let a1 = amplitude(crossings[1], crossings[2]);
    let a2 = amplitude(crossings[m - 2], crossings[m - 1]);
    let elapsed = crossings[m - 2] - crossings[1];
    (a1 / a2).ln() / (std::f64::consts::TAU / period * elapsed)
}

/// Numerical damping ratio of the first lateral mode: the undamped rod
/// swinging freely under gravity for 4 s from a 5 mm deflection.
pub fn lateral_damping(base: RapierSettings) -> f64 {
    let dt = base.dt;
    let rig = quiet_rig();
    let mut sim = RigSim::new(
        &chain_of(&rig),
        law_of(&rig, 0.0, 0.0),
        Drive::Torque(0.0),
        settings_of(base, true),
    );
    sim.displace_rotor(0.005, 0.0);
    let (mut t, mut x) = (Vec::new(), Vec::new());
    for _ in 0..((4.0 / dt) as usize) {
        sim.step();
        t.push(sim.t);
        x.push(sim.rotor_centre().x);
    }
    damping_ratio(&t, &x)
}

/// Numerical damping ratio of the first torsional mode: the undamped rod,
/// top held, twisted by a one-step torque impulse and left for 1.5 s.
pub fn torsional_damping(base: RapierSettings) -> f64 {
    let dt = base.dt;
    let rig = quiet_rig();
    let mut sim = RigSim::new(
        &chain_of(&rig),
        law_of(&rig, 0.0, 0.0),
        Drive::constant_speed(0.0),
        settings_of(base, true),
    );
    sim.add_rotor_torque(Vector::new(0.0, 0.0, 0.02 * 1e-4 / dt));
    let (mut t, mut a) = (Vec::new(), Vec::new());
    for k in 0..((1.5 / dt) as usize) {
        if k == 1 {
            sim.clear_rotor_loads();
        }
        sim.step();
        t.push(sim.t);
        a.push(sim.sample().alpha);
    }
    damping_ratio(&t, &a)
}

/// The accuracy figures at time step `dt` and the springs' implicitness
/// `spring_implicitness` (1: Rapier's backward Euler, the default).
pub fn accuracy(dt: f64, spring_implicitness: f64) -> Accuracy {
    let rig = quiet_rig();
    let base = stepping(dt, spring_implicitness);
    let i = crate::reduce::impact_at(&chain_of(&rig), base, 0.2);
    let roll = rolling(base);
    Accuracy {
        dt,
        spring_implicitness,
        lateral_stiffness_error: settled_lateral_stiffness(stepping(1e-3, spring_implicitness))
            / rig.lateral_stiffness()
            - 1.0,
        contact_stiffness_error: contact_stiffness_error(base),
        impact_duration_error: i.duration / i.expected - 1.0,
        restitution: i.restitution,
        restitution_small_dt: impact(2.5e-5, 0.2).restitution,
        rolling_ratio_error: roll.rigid,
        rolling_ratio_error_compliant: roll.compliant,
        stick_creep: stick_creep(base),
        rolling_slip_share: rolling_slip_share(base),
        // Set by `accuracy_suite` (one run at 5e-5 for all its rows).
        rolling_slip_share_small_dt: f64::NAN,
        lateral_damping: lateral_damping(base),
        torsional_damping: torsional_damping(base),
    }
}

/// The accuracy figures of the benchmark: at dt = 1e-4 and 2e-4 with
/// Rapier's backward-Euler springs, and at 2e-4 with the springs half
/// implicit (their numerical damping that of 1e-4).
pub fn accuracy_suite() -> Vec<Accuracy> {
    let slip_small_dt = rolling_slip_share(stepping(5e-5, 1.0));
    [(1e-4, 1.0), (2e-4, 1.0), (2e-4, 0.5)]
        .iter()
        .map(|&(dt, beta)| Accuracy {
            rolling_slip_share_small_dt: slip_small_dt,
            ..accuracy(dt, beta)
        })
        .collect()
}

/// The accuracy figures as a text table, with the targets.
pub fn accuracy_report(acc: &[Accuracy]) -> String {
    let mut s = String::from(
        "accuracy (lab rig, N = 8; target at dt = 1e-4: stiffness as before, impact within 2 %, \
         restitution within 0.01 of dt = 2.5e-5, rolling within 0.5 % of -d/(D-d), creep < 1e-6 m/s; \
         rolling K_p: against -d/(D-d+2 delta), delta the rim's penetration F_n/K_p; slip: share of the rolling contact in the slip state, against dt = 5e-5)\n  \
         dt [s]   beta  lateral K [%]  contact K [%]  impact [%]  COR    COR(2.5e-5)  rolling [%]  rolling K_p [%]  creep [m/s]  slip [%]  slip(5e-5)  zeta lateral  zeta torsion\n",
    );
    let default = RapierSettings::default();
    for a in acc {
        let is_default = a.dt == default.dt && a.spring_implicitness == default.spring_implicitness;
        s += &format!(
            "  {:<7.1e}  {:>4.2}  {:>13.3}  {:>13.3}  {:>10.2}  {:>5.3}  {:>11.3}  {:>11.3}  {:>15.3}  {:>11.1e}  {:>8.1}  {:>10.1}  {:>12.2e}  {:>12.2e}{}\n",
            a.dt,
            a.spring_implicitness,
            100.0 * a.lateral_stiffness_error,
            100.0 * a.contact_stiffness_error,
            100.0 * a.impact_duration_error,
            a.restitution,
            a.restitution_small_dt,
            100.0 * a.rolling_ratio_error,
            100.0 * a.rolling_ratio_error_compliant,
            a.stick_creep,
            100.0 * a.rolling_slip_share,
            100.0 * a.rolling_slip_share_small_dt,
            a.lateral_damping,
            a.torsional_damping,
            if is_default { "  (default)" } else { "" }
        );
    }
    s
}
