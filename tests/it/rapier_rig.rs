//! The multibody rig against independent results: beam theory, the
//! tensioned cantilever, torsion, contact stiffness and impact duration,
//! Coulomb stick and slip, rolling, energy, determinism.

use drillsim::model::contact::{ContactLaw, ContactState, FrictionLaw};
use drillsim::model::drive::Drive;
use drillsim::multibody::{RapierSettings, RigSim};
use drillsim::rig::urdf::chain_of;
use drillsim::rig::Rig;
use rapier3d_f64::prelude::Vector;

fn law(rig: &Rig, mu_s: f64, mu_k: f64) -> ContactLaw {
    ContactLaw {
        k_p: rig.shell.k_p,
        c_p: rig.shell.contact_damping,
        friction: FrictionLaw::Switch { mu_s, mu_k },
    }
}

fn held() -> Drive {
    Drive::constant_speed(0.0)
}

/// Static tip stiffness: a lateral force at the disc centre, damped rod,
/// settle, deflection.
fn lateral_stiffness(rig: &Rig, gravity: bool) -> f64 {
    let mut rig = rig.clone();
    rig.rod.bending_damping = 2.0;
    rig.rod.torsion_damping = 0.1;
    let settings = RapierSettings {
        dt: 1e-3,
        gravity,
        ..RapierSettings::default()
    };
    let mut sim = RigSim::new(&chain_of(&rig), law(&rig, 0.0, 0.0), held(), settings);
    let f = 0.1;
    let c0 = sim.rotor_centre();
    let p = c0;
    sim.add_rotor_force(Vector::new(f, 0.0, 0.0), p);
    // Settle: until the stiffness changes by less than 1e-5 over 5 s (long
    // rods ring longer; N = 32 needs about 70 s).
    let mut last = f64::INFINITY;
    for _ in 0..40 {
        for _ in 0..5000 {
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

#[test]
fn static_lateral_stiffness_matches_beam_theory() {
    let rig = quiet_rig();
    let want = rig.lateral_stiffness();
    for n in [1usize, 2, 4, 8] {
        let mut r = rig.clone();
        r.rod.segments = n;
        let k = lateral_stiffness(&r, false);
        eprintln!(
            "N = {n}: K = {k:.4} N/m, 3EI/L^3 = {want:.4}, error {:+.3} %",
            100.0 * (k / want - 1.0)
        );
    }
    let k = lateral_stiffness(&rig, false);
    assert!((k / want - 1.0).abs() < 0.01, "{k} vs {want}");
    let kg = lateral_stiffness(&rig, true);
    let wg = rig.gravity_stiffened_lateral_stiffness();
    eprintln!(
        "gravity: K = {kg:.4} N/m, tensioned cantilever {wg:.4}, error {:+.3} %",
        100.0 * (kg / wg - 1.0)
    );
    assert!((kg / wg - 1.0).abs() < 0.03, "{kg} vs {wg}");
}

fn settings(dt: f64, gravity: bool) -> RapierSettings {
    RapierSettings {
        dt,
        gravity,
        ..RapierSettings::default()
    }
}

fn quiet_rig() -> Rig {
    let mut rig = Rig::lab();
    rig.imbalance.mass = 0.0;
    rig
}

#[test]
fn static_torsional_stiffness_is_gj_over_l() {
    let mut rig = quiet_rig();
    rig.rod.torsion_damping = 1.0;
    rig.rod.bending_damping = 1.0;
    let mut sim = RigSim::new(
        &chain_of(&rig),
        law(&rig, 0.0, 0.0),
        held(),
        settings(1e-3, false),
    );
    let tq = 0.05;
    sim.add_rotor_torque(Vector::new(0.0, 0.0, tq));
    for _ in 0..3000 {
        sim.step();
    }
    let s = sim.sample();
    let k = tq / s.alpha;
    let want = rig.torsional_stiffness();
    eprintln!(
        "torsion: K = {k:.5} N m/rad, GJ/L = {want:.5}, error {:+.4} %",
        100.0 * (k / want - 1.0)
    );
    assert!((k / want - 1.0).abs() < 0.005, "{k} vs {want}");
}

/// Period from the upward zero crossings of a signal (linear interpolation).
fn period(t: &[f64], x: &[f64]) -> f64 {
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let mut crossings = Vec::new();
    for i in 1..x.len() {
        let (a, b) = (x[i - 1] - mean, x[i] - mean);
        if a < 0.0 && b >= 0.0 {
            crossings.push(t[i - 1] + (t[i] - t[i - 1]) * (-a) / (b - a));
        }
    }
    assert!(crossings.len() >= 2, "fewer than two periods");
    (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64
}

#[test]
fn torsional_frequency_matches_theory() {
    let mut rig = Rig::lab();
    let mut sim = RigSim::new(
        &chain_of(&rig),
        law(&rig, 0.0, 0.0),
        held(),
        settings(1e-4, true),
    );
    // Twist statically, release.
    sim.add_rotor_torque(Vector::new(0.0, 0.0, 0.02));
    rig.rod.torsion_damping = 0.0;
    let (mut t, mut a) = (Vec::new(), Vec::new());
    for k in 0..4000 {
        if k == 1 {
            sim.clear_rotor_loads();
        }
        sim.step();
        let s = sim.sample();
        t.push(s.t);
        a.push(s.alpha);
    }
    let p = period(&t, &a);
    let i = rig.bottom_disc.inertia + rig.imbalance.mass * rig.imbalance.radius.powi(2);
    let want = 2.0 * std::f64::consts::PI / (rig.torsional_stiffness() / i).sqrt();
    eprintln!(
        "torsion period {p:.6} s, theory {want:.6} s, error {:+.3} %",
        100.0 * (p / want - 1.0)
    );
    assert!((p / want - 1.0).abs() < 0.01);
}

#[test]
fn lateral_frequency_matches_the_gravity_stiffened_cantilever() {
    let rig = quiet_rig();
    let l = rig.rod.length;
    // Rayleigh: tip mass, a third of... the cantilever's 33/140 of the rod,
    // and the disc's tilt inertia through the tip slope 3/(2L).
    let i_t = 0.5 * rig.bottom_disc.inertia
        + rig.bottom_disc.mass * rig.bottom_disc.thickness.powi(2) / 12.0;
    let m_eff = rig.hanging_mass() + 33.0 / 140.0 * rig.rod_mass() + i_t * (1.5 / l).powi(2);
    let want =
        2.0 * std::f64::consts::PI / (rig.gravity_stiffened_lateral_stiffness() / m_eff).sqrt();
    let want_dissertation = 2.0 * std::f64::consts::PI / (27.2f64 / rig.hanging_mass()).sqrt();
    for n in [2usize, 4, 8] {
        let mut r = rig.clone();
        r.rod.segments = n;
        let mut sim = RigSim::new(
            &chain_of(&r),
            law(&r, 0.0, 0.0),
            Drive::Torque(0.0),
            settings(2e-4, true),
        );
        sim.displace_rotor(0.005, 0.0);
        let (mut t, mut x) = (Vec::new(), Vec::new());
        for _ in 0..12000 {
            sim.step();
            let c = sim.rotor_centre();
            t.push(sim.t);
            x.push(c.x);
        }
        let p = period(&t, &x);
        eprintln!(
            "N = {n}: lateral period {p:.5} s ({:.2} rpm), cantilever+gravity {want:.5} s ({:.2} rpm), error {:+.2} %; dissertation sqrt(K_r/m) {:.2} rpm",
            60.0 / p,
            60.0 / want,
            100.0 * (p / want - 1.0),
            60.0 / want_dissertation
        );
        if n == 8 {
            assert!((p / want - 1.0).abs() < 0.02, "{p} vs {want}");
        }
    }
}

/// Presses the rotor on the wall along +x with `push` N (no gravity, top
/// held, damped rod); returns the sim once settled.
fn pressed(mu_s: f64, mu_k: f64, push: f64, dt: f64) -> RigSim {
    pressed_with(mu_s, mu_k, push, settings(dt, false))
}

fn pressed_with(mu_s: f64, mu_k: f64, push: f64, settings: RapierSettings) -> RigSim {
    let mut rig = quiet_rig();
    rig.rod.bending_damping = 2.0;
    rig.rod.torsion_damping = 0.5;
    let mut sim = RigSim::new(&chain_of(&rig), law(&rig, mu_s, mu_k), held(), settings);
    sim.displace_rotor(rig.clearance() - 1e-4, 0.0);
    let c = sim.rotor_centre();
    sim.add_rotor_force(Vector::new(push, 0.0, 0.0), c);
    for _ in 0..((3.0 / settings.dt) as usize) {
        sim.step();
    }
    sim
}

#[test]
fn the_friction_read_is_the_force_that_holds_a_tangential_load_with_substeps_too() {
    // A tangential load at the rim point inside the cone, held by stick: in
    // statics the friction carries it whole (the load has no moment about
    // the contact point), whatever the substeps (Rapier keeps the last
    // substep's friction impulse, the step's normal impulse).
    let (mu_s, mu_k) = (0.36, 0.3);
    for substeps in [1, 2] {
        let base = RapierSettings {
            substeps,
            ..settings(5e-4, false)
        };
        let mut sim = pressed_with(mu_s, mu_k, 10.0, base);
        let load = 0.5 * mu_s * sim.contact_forces().normal;
        for _ in 0..((0.5 / base.dt) as usize) {
            let k = sim.rim();
            let c = sim.rotor_centre();
            sim.clear_rotor_loads();
            sim.add_rotor_force(Vector::new(10.0, 0.0, 0.0), c);
            sim.add_rotor_force(Vector::new(0.0, load, 0.0), k.point);
            sim.step();
        }
        let f = sim.contact_forces();
        eprintln!(
            "substeps {substeps}: load {load:.4} N, friction {:.4} N, normal {:.4} N, {:?}",
            f.friction.y, f.normal, f.state
        );
        assert_eq!(f.state, ContactState::Stick);
        assert!(
            (f.friction.y.abs() / load - 1.0).abs() < 0.02,
            "{}",
            f.friction.y
        );
    }
}

#[test]
fn static_contact_stiffness_is_kp() {
    let rig = quiet_rig();
    let push = 10.0;
    let mut sim = pressed(0.0, 0.0, push, 5e-4);
    let chain = chain_of(&rig);
    let s = sim.sample();
    let pen = -sim.rim().gap;
    // Force balance: the push is carried by the rod and the wall.
    let rod = chain.lateral_stiffness() * s.x;
    let k = (push - rod) / pen;
    let kp = rig.shell.k_p;
    eprintln!(
        "contact: penetration {pen:.4e} m, wall force {:.4} N (solver {:.4} N), K = {k:.5e} N/m vs K_p = {kp:e}, error {:+.3} %",
        push - rod,
        s.f_n,
        100.0 * (k / kp - 1.0)
    );
    assert!((k / kp - 1.0).abs() < 0.01, "{k}");
    assert!((s.f_n / (push - rod) - 1.0).abs() < 0.01);
}

#[test]
fn elastic_impact_lasts_half_a_contact_period() {
    let rig = quiet_rig();
    for dt in [2.5e-5, 1e-4] {
        let i = drillsim::reduce::impact(dt, 0.2);
        // Half the period of the contact spring on the effective mass.
        let want = std::f64::consts::PI * (i.effective_mass / rig.shell.k_p).sqrt();
        eprintln!(
            "impact at dt {dt:e}: {:.4} ms, pi sqrt(m_eff/K_p) = {:.4} ms (m_eff {:.4} kg), error {:+.2} %, COR {:.3}",
            i.duration * 1e3,
            want * 1e3,
            i.effective_mass,
            100.0 * (i.duration / want - 1.0),
            i.restitution
        );
        assert!((i.duration / want - 1.0).abs() < 0.02);
        // Elastic: what the impact loses goes into the rod's own vibration.
        assert!(
            i.restitution > 0.9 && i.restitution <= 1.0,
            "{}",
            i.restitution
        );
    }
}

#[test]
fn stick_holds_inside_the_cone_then_breaks_away_at_mu_s_and_slides_at_mu_k() {
    let (mu_s, mu_k) = (0.36, 0.3);
    let dt = 5e-4;
    let mut sim = pressed(mu_s, mu_k, 10.0, dt);
    let n0 = sim.contact_forces().normal;
    // A tangential load at the rim point (no torque about the contact).
    let apply = |sim: &mut RigSim, ft: f64| {
        let k = sim.rim();
        let c = sim.rotor_centre();
        sim.clear_rotor_loads();
        sim.add_rotor_force(Vector::new(10.0, 0.0, 0.0), c);
        sim.add_rotor_force(Vector::new(0.0, ft, 0.0), k.point);
    };
    // 90 % of mu_s N for 0.5 s: no creep.
    let mut creep: f64 = 0.0;
    for _ in 0..((0.5 / dt) as usize) {
        let n = sim.contact_forces().normal.max(n0 * 0.5);
        apply(&mut sim, 0.9 * mu_s * n);
        sim.step();
        creep = creep.max(sim.sample().v_rel.abs());
    }
    eprintln!(
        "stick at 0.9 mu_s N: max slip speed {creep:.3e} m/s, state {:?}",
        sim.contact_forces().state
    );
    assert!(creep < 1e-6, "{creep}");
    assert_eq!(sim.contact_forces().state, ContactState::Stick);
    // Ramp the load: break-away at mu_s N.
    // The largest friction the contact held before it slipped.
    let mut ratio_at_break = None;
    let mut held_ratio: f64 = 0.0;
    let mut ft = 0.9 * mu_s * sim.contact_forces().normal;
    for _ in 0..4000 {
        ft += 2e-4;
        apply(&mut sim, ft);
        sim.step();
        let f = sim.contact_forces();
        if sim.sample().v_rel.abs() > 1e-4 {
            ratio_at_break = Some(held_ratio);
            break;
        }
        held_ratio = held_ratio.max(f.friction.length() / f.normal);
    }
    let r = ratio_at_break.expect("never broke away");
    eprintln!("break-away: the largest friction held was {r:.5} N_n (mu_s = {mu_s}); applied load then {ft:.4} N");
    assert!((r / mu_s - 1.0).abs() < 0.01, "{r}");
    // Sliding: while the rim point slips faster than the stick threshold,
    // the friction is mu_k N (the disc re-sticks once the rod's torsion and
    // bending take up the load).
    let mut kinetic = Vec::new();
    let ft = 1.3 * mu_s * sim.contact_forces().normal;
    let mut slipping_before = false;
    for _ in 0..400 {
        apply(&mut sim, ft);
        sim.step();
        let f = sim.contact_forces();
        // The coefficient is chosen from the slip speed at the step's start.
        if slipping_before && f.state == ContactState::Slip {
            kinetic.push(f.friction.length() / f.normal);
        }
        slipping_before = sim.sample().v_rel.abs() > 2e-3;
    }
    let worst = kinetic
        .iter()
        .map(|r| (r / mu_k - 1.0).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "sliding: {} slipping steps, friction / N from {:.5} to {:.5} (mu_k = {mu_k})",
        kinetic.len(),
        kinetic.iter().cloned().fold(f64::INFINITY, f64::min),
        kinetic.iter().cloned().fold(0.0, f64::max)
    );
    assert!(kinetic.len() >= 5, "too few slipping steps");
    assert!(worst < 0.01, "{worst}");
}

#[test]
fn rolling_on_the_wall_whirls_backward_at_d_over_d_minus_d() {
    let rig = quiet_rig();
    let dt = 1e-4;
    let chain = chain_of(&rig);
    let mut sim = RigSim::new(
        &chain,
        law(&rig, 1.5, 1.5),
        Drive::constant_speed(3.0),
        settings(dt, false),
    );
    sim.displace_rotor(rig.clearance() - 1e-4, 0.0);
    let push = 20.0;
    let (mut w0, mut a0) = (0.0, 0.0);
    let mut max_slip: f64 = 0.0;
    for k in 0..15000 {
        let c = sim.rotor_centre();
        let radial = Vector::new(c.x, c.y, 0.0).normalize();
        sim.clear_rotor_loads();
        sim.add_rotor_force(radial * push, c);
        sim.step();
        let s = sim.sample();
        if k == 5000 {
            w0 = s.whirl;
            a0 = s.alpha;
        }
        if k > 5000 {
            max_slip = max_slip.max(s.v_rel.abs());
        }
    }
    let s = sim.sample();
    let ratio = (s.whirl - w0) / (s.alpha - a0);
    let want = -rig.bottom_disc.diameter / (rig.shell.inner_diameter - rig.bottom_disc.diameter);
    eprintln!("rolling: whirl/spin {ratio:.4}, -d/(D-d) = {want:.4}, error {:+.3} %, max slip {max_slip:.2e} m/s, spin turned {:.2} rad", 100.0 * (ratio / want - 1.0), s.alpha - a0);
    assert!((ratio / want - 1.0).abs() < 0.01);
}

/// The rolling ratio's offset from the rigid `-d/(D-d)` (-0.50 % on the
/// lab rig) is the contact's compliance, not slip: the stick holds the rim
/// point `delta = F_n / K_p` beyond the wall, which rolls the whirl
/// `d/(D-d+2 delta)` times the spin. Against that reference the rig is within
/// 0.1 %, and with a ten times stiffer wall (delta / 10) against the rigid one
/// too (limit case).
#[test]
fn the_rolling_ratios_offset_is_the_contacts_compliance() {
    use drillsim::bench::rapier::rolling_on;
    let settings = RapierSettings::default();
    let lab = rolling_on(&quiet_rig(), settings);
    let mut stiff_rig = quiet_rig();
    stiff_rig.shell.k_p *= 10.0;
    let stiff = rolling_on(&stiff_rig, settings);
    eprintln!(
        "rolling at dt {:e}: K_p: rigid {:+.3} %, compliant {:+.3} %, delta {:.2e} m; 10 K_p: rigid {:+.3} %, compliant {:+.3} %, delta {:.2e} m",
        settings.dt,
        100.0 * lab.rigid,
        100.0 * lab.compliant,
        lab.penetration,
        100.0 * stiff.rigid,
        100.0 * stiff.compliant,
        stiff.penetration
    );
    assert!(lab.compliant.abs() < 1e-3, "{lab:?}");
    assert!(stiff.rigid.abs() < 1e-3, "{stiff:?}");
    assert!(stiff.compliant.abs() < 1e-3, "{stiff:?}");
    let ratio = stiff.penetration / lab.penetration;
    assert!((ratio - 0.1).abs() < 0.02, "penetration ratio {ratio}");
}

/// Relative energy loss of a free lateral swing over `t` seconds.
fn swing_energy_loss(dt: f64, t: f64, implicitness: f64) -> (f64, f64) {
    let rig = quiet_rig();
    let settings = RapierSettings {
        spring_implicitness: implicitness,
        ..settings(dt, true)
    };
    let mut sim = RigSim::new(
        &chain_of(&rig),
        law(&rig, 0.0, 0.0),
        Drive::Torque(0.0),
        settings,
    );
    sim.displace_rotor(0.01, 0.0);
    let e_rest = {
        let r = RigSim::new(
            &chain_of(&rig),
            law(&rig, 0.0, 0.0),
            Drive::Torque(0.0),
            settings,
        );
        r.energy()
    };
    let e0 = sim.energy() - e_rest;
    for _ in 0..((t / dt).round() as usize) {
        sim.step();
    }
    let e1 = sim.energy() - e_rest;
    let omega2 = rig.gravity_stiffened_lateral_stiffness() / rig.hanging_mass();
    ((e0 - e1) / e0, omega2 * dt * t)
}

#[test]
fn implicit_springs_lose_energy_as_backward_euler_predicts() {
    let (loss1, est1) = swing_energy_loss(1e-4, 2.0, 1.0);
    let (loss2, est2) = swing_energy_loss(2e-4, 2.0, 1.0);
    // The default: twice the step with the springs half implicit, the same
    // beta dt and so the same numerical damping as backward Euler at 1e-4.
    let (loss_default, est_default) = swing_energy_loss(2e-4, 2.0, 0.5);
    eprintln!(
        "swing energy loss over 2 s: dt 1e-4: {:.3} % (estimate omega^2 dt t = {:.3} %), dt 2e-4: {:.3} % (estimate {:.3} %), ratio {:.3}",
        100.0 * loss1,
        100.0 * est1,
        100.0 * loss2,
        100.0 * est2,
        loss2 / loss1
    );
    eprintln!(
        "dt 2e-4 with beta 0.5 (the default): {:.3} % (estimate beta omega^2 dt t = {:.3} %)",
        100.0 * loss_default,
        50.0 * est_default
    );
    assert!(loss1 > 0.0 && loss1 < 0.02);
    assert!((loss2 / loss1 - 2.0).abs() < 0.3);
    assert!((loss1 / est1 - 1.0).abs() < 0.3);
    assert!((loss_default / (0.5 * est_default) - 1.0).abs() < 0.3);
    assert!((loss_default / loss1 - 1.0).abs() < 0.2);
}

#[test]
fn two_runs_give_bitwise_identical_samples() {
    let text = std::fs::read_to_string("scenarios/default.toml").unwrap();
    let text = text
        .replace("duration = 20.0", "duration = 0.5")
        .replace("transient = 5.0", "transient = 0.1");
    let sc = drillsim::run::load_text(&text, "default.toml", "default").unwrap();
    let run = || {
        let mut m = drillsim::record::Memory::default();
        drillsim::run::run_into(&sc, &mut m).unwrap();
        m.samples
    };
    let (a, b) = (run(), run());
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.values().map(f64::to_bits), y.values().map(f64::to_bits));
    }
}

#[test]
fn coning_does_not_twist_the_rod() {
    // A rotating lateral force makes the rod cone (10 turns) with no torque
    // about the axis: the true twist stays at the O(tilt^2) level. Rapier's own
    // joint coordinates drift by 2 pi n (1 - cos tilt) per joint here; the
    // springs are re-anchored on the true rotation every step.
    let rig = quiet_rig();
    let dt = 5e-4;
    let mut sim = RigSim::new(
        &chain_of(&rig),
        law(&rig, 0.0, 0.0),
        held(),
        settings(dt, false),
    );
    let w = 3.0; // rad/s, below the lateral mode
    let f = 0.3;
    let turns = 10.0;
    let steps = (turns * std::f64::consts::TAU / w / dt) as usize;
    let mut worst: f64 = 0.0;
    for k in 0..steps {
        let t = k as f64 * dt;
        let c = sim.rotor_centre();
        sim.clear_rotor_loads();
        sim.add_rotor_force(Vector::new(f * (w * t).cos(), f * (w * t).sin(), 0.0), c);
        sim.step();
        worst = worst.max(sim.sample().twist().abs());
    }
    let s = sim.sample();
    let tilt = (s.rho / rig.rod.length * 1.5).atan();
    let spurious = turns * std::f64::consts::TAU * (1.0 - tilt.cos());
    eprintln!(
        "coning: rho {:.4} m, whirl {:.2} rad, max |twist| {worst:.3e} rad (Rapier's coordinate drift would be ~{spurious:.2e} rad per joint)",
        s.rho, s.whirl
    );
    assert!(s.whirl > 0.8 * turns * std::f64::consts::TAU);
    // Without the re-anchoring this reaches 2.8e-3 rad.
    assert!(worst < 1e-4, "{worst}");
}

/// The convergence table of the note (slow at N = 32: `cargo test --release
/// --test rapier_rig convergence -- --ignored --nocapture`).
#[test]
#[ignore]
fn convergence_with_the_number_of_segments() {
    let rig = quiet_rig();
    for n in [1usize, 2, 4, 8, 16, 32] {
        let mut r = rig.clone();
        r.rod.segments = n;
        let k = lateral_stiffness(&r, false);
        let kg = lateral_stiffness(&r, true);
        let chain = chain_of(&r);
        eprintln!(
            "N = {n:>2}: K = {k:.4} N/m ({:+.3} % of 3EI/L^3; discrete theory {:+.3} %), with gravity {kg:.4} N/m ({:+.3} % of the tensioned cantilever), torsion {:.5} N m/rad",
            100.0 * (k / r.lateral_stiffness() - 1.0),
            100.0 * (chain.lateral_stiffness() / r.lateral_stiffness() - 1.0),
            100.0 * (kg / r.gravity_stiffened_lateral_stiffness() - 1.0),
            chain.torsional_stiffness()
        );
    }
}

/// A rig restored from a snapshot goes on as the rig it was taken from:
/// the snapshot holds the whole multibody state, not only the rotor's.
fn restored_run_deviation(push: f64, mu: f64) -> (f64, f64) {
    let rig = Rig::lab();
    let chain = chain_of(&rig);
    let drive = Drive::constant_speed(drillsim::model::drive::rpm(60.0));
    let settings = RapierSettings::default();
    let mut a = RigSim::new(&chain, law(&rig, mu, mu), drive, settings);
    a.displace_rotor(push, 0.0);
    a.give_rotor_velocity(0.0, 0.05);
    for _ in 0..3000 {
        a.step();
    }
    let state = a.state();
    let mut b = RigSim::new(&chain, law(&rig, mu, mu), drive, settings);
    b.set_state(&state).unwrap();
    let (mut dev, mut amp) = (0.0f64, 0.0f64);
    for _ in 0..3000 {
        a.step();
        b.step();
        let (sa, sb) = (a.sample(), b.sample());
        dev = dev.max((sa.x - sb.x).hypot(sa.y - sb.y));
        dev = dev.max((sa.alpha - sb.alpha).abs() * chain.rotor.radius);
        amp = amp.max(sa.rho);
    }
    println!("push {push} m: max rho {amp:.6} m, deviation after the restore {dev:.3e} m");
    (dev, amp)
}

#[test]
fn a_restored_snapshot_goes_on_as_the_original_run() {
    // Free whirl: the restored run repeats the original to rounding (the
    // ball joints' rotations pass through their rotation vectors).
    let (dev, amp) = restored_run_deviation(0.005, 0.3);
    assert!(amp > 0.004, "the rotor whirls: max rho {amp}");
    assert!(dev < 1e-9 * amp.max(1.0), "free: deviation {dev} m");
    // In contact: the only difference is the contact solver's warm start
    // on the first step after the restore.
    let (dev, amp) = restored_run_deviation(0.0205, 0.3);
    assert!(amp > 0.0196, "the rotor touches: max rho {amp}");
    assert!(dev < 1e-9, "in contact: deviation {dev} m");
}

#[test]
fn a_state_of_another_rig_is_refused() {
    let rig = Rig::lab();
    let mut other = rig.clone();
    other.rod.segments = 4;
    let s = RigSim::new(
        &chain_of(&other),
        law(&rig, 0.3, 0.3),
        held(),
        settings(1e-4, true),
    )
    .state();
    let mut sim = RigSim::new(
        &chain_of(&rig),
        law(&rig, 0.3, 0.3),
        held(),
        settings(1e-4, true),
    );
    let err = sim.set_state(&s).unwrap_err();
    assert!(err.contains("joints"), "{err}");
}

/// The joint springs' numerical damping follows backward Euler's
/// zeta = beta omega h / 2 (the amplification of one step is
/// 1 / sqrt(1 + beta (omega h)^2)): doubling dt doubles it, and half-implicit
/// springs (beta = 0.5) at 2e-4 damp the first lateral and torsional modes
/// as backward Euler does at 1e-4. Measured on free decays of the undamped
/// rod, each mode against the same mode at the other settings.
#[test]
fn spring_implicitness_scales_the_numerical_damping_as_backward_euler_predicts() {
    use drillsim::bench::rapier::{lateral_damping, stepping, torsional_damping};
    for (mode, zeta) in [
        ("lateral", lateral_damping as fn(RapierSettings) -> f64),
        ("torsional", torsional_damping),
    ] {
        let base = zeta(stepping(1e-4, 1.0));
        let doubled = zeta(stepping(2e-4, 1.0)) / base;
        let half_implicit = zeta(stepping(2e-4, 0.5)) / base;
        eprintln!("{mode}: zeta {base:.3e} at 1e-4; x {doubled:.3} at 2e-4; x {half_implicit:.3} at 2e-4, beta 0.5");
        assert!(base > 0.0 && base < 1e-2, "{mode}: {base}");
        assert!((doubled - 2.0).abs() < 0.05, "{mode}: {doubled}");
        assert!(
            (half_implicit - 1.0).abs() < 0.03,
            "{mode}: {half_implicit}"
        );
    }
}
