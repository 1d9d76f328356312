//! The physics options the experiment needs (issue 16), each against an
//! analytic result: the compliant clamp (a cantilever on a rotational
//! spring), stationary against rotating damping (the Jeffcott rotor's
//! stability threshold), the DC motor (its torque-speed line and the
//! spin-up time constant), the contact restitution, the imbalance's angle
//! (a rotation of a straight rotor), and the bent rod's start at rest in its
//! equilibrium (the springs' rest shape without gravity).

use drillsim::model::contact::{ContactLaw, FrictionLaw};
use drillsim::model::drive::Drive;
use drillsim::multibody::{RapierSettings, RigSim};
use drillsim::record::{Memory, Outcome};
use drillsim::rig::chain::JointKind;
use drillsim::rig::urdf::chain_of;
use drillsim::rig::{Rig, Support};
use rapier3d_f64::prelude::Vector;

fn frictionless(rig: &Rig) -> ContactLaw {
    ContactLaw {
        k_p: rig.shell.k_p,
        c_p: 0.0,
        friction: FrictionLaw::Switch {
            mu_s: 0.0,
            mu_k: 0.0,
        },
    }
}

fn no_gravity(dt: f64) -> RapierSettings {
    RapierSettings {
        dt,
        gravity: false,
        ..RapierSettings::default()
    }
}

/// The lab rig without its imbalance, in `n` segments.
fn quiet(n: usize) -> Rig {
    let mut rig = Rig::lab();
    rig.imbalance.mass = 0.0;
    rig.rod.segments = n;
    rig
}

/// Static deflection under a load: a lateral force `f` at the disc centre
/// (or a torque about the axis), damped rod, top held, no gravity, settled.
fn settled<F: Fn(&RigSim) -> f64>(rig: &Rig, load: impl Fn(&mut RigSim), read: F) -> f64 {
    let mut rig = rig.clone();
    rig.rod.bending_damping = 2.0;
    rig.rod.torsion_damping = 0.1;
    let mut sim = RigSim::new(
        &chain_of(&rig),
        frictionless(&rig),
        Drive::constant_speed(0.0),
        no_gravity(1e-3),
    );
    load(&mut sim);
    let mut last = f64::INFINITY;
    for _ in 0..40 {
        for _ in 0..5000 {
            sim.step();
        }
        let x = read(&sim);
        if (x / last - 1.0).abs() < 1e-6 {
            return x;
        }
        last = x;
    }
    last
}

#[test]
fn a_compliant_clamp_adds_its_compliance_in_series_with_the_rod() {
    let rig = quiet(8);
    let (l, n) = (rig.rod.length, rig.rod.segments as f64);
    let ei = rig.rod.youngs_modulus * std::f64::consts::PI * rig.rod.diameter.powi(4) / 64.0;
    let gj = rig.rod.shear_modulus * std::f64::consts::PI * rig.rod.diameter.powi(4) / 32.0;
    // A clamp as compliant in bending as the rod, and in torsion too.
    let k_s = 3.0 * ei / l;
    let k_c = gj / l;
    let mut soft = rig.clone();
    soft.support = Some(Support {
        bending_stiffness: k_s,
        torsion_stiffness: Some(k_c),
    });
    // Beam theory: a cantilever on a rotational spring, tip deflection
    // P (L^3 / 3EI + L^2 / k_s); the discrete rod (joints at the segment
    // mid-points) has 1 - 1/(4 N^2) of the beam's compliance.
    let beam = l.powi(3) / (3.0 * ei) * (1.0 - 0.25 / (n * n));
    let f = 0.1;
    let dx = |r: &Rig| {
        settled(
            r,
            |s| {
                let c = s.rotor_centre();
                s.add_rotor_force(Vector::new(f, 0.0, 0.0), c);
            },
            |s| s.rotor_centre().x,
        )
    };
    let (rigid, compliant) = (dx(&rig) / f, dx(&soft) / f);
    let want = beam + l * l / k_s;
    eprintln!(
        "tip compliance: rigid clamp {rigid:.5} m/N (beam {beam:.5}), compliant {compliant:.5} (theory {want:.5}, error {:+.3} %)",
        100.0 * (compliant / want - 1.0)
    );
    assert!((rigid / beam - 1.0).abs() < 5e-3, "{rigid} vs {beam}");
    assert!(
        (compliant / want - 1.0).abs() < 5e-3,
        "{compliant} vs {want}"
    );
    // What the rig says of itself agrees (the ROM's K_r comes from it).
    assert!(
        (1.0 / soft.lateral_stiffness() / (l.powi(3) / (3.0 * ei) + l * l / k_s) - 1.0).abs()
            < 1e-12
    );

    // Torsion: springs in series, L/GJ + 1/k_c.
    let tq = 0.02;
    let twist = |r: &Rig| {
        settled(
            r,
            |s| s.add_rotor_torque(Vector::new(0.0, 0.0, tq)),
            |s| {
                let q = s.rotor().position().rotation;
                2.0 * q.z.atan2(q.w)
            },
        )
    };
    let (rigid, compliant) = (twist(&rig) / tq, twist(&soft) / tq);
    let want = l / gj + 1.0 / k_c;
    eprintln!("torsional compliance: rigid {rigid:.5} rad/(N m) (L/GJ {:.5}), compliant {compliant:.5} (theory {want:.5})", l / gj);
    assert!((rigid * gj / l - 1.0).abs() < 1e-3, "{rigid}");
    assert!(
        (compliant / want - 1.0).abs() < 1e-3,
        "{compliant} vs {want}"
    );

    // The URDF says it as a ball joint at the clamp with those springs.
    let chain = chain_of(&soft);
    assert_eq!(chain.joints.len(), chain_of(&rig).joints.len() + 1);
    match chain.joints[1].kind {
        JointKind::Ball { stiffness, .. } => {
            assert!((stiffness[0] / k_s - 1.0).abs() < 1e-12);
            assert!((stiffness[2] / k_c - 1.0).abs() < 1e-12);
        }
        other => panic!("the clamp is not a ball joint: {other:?}"),
    }
    assert_eq!(chain.joints[1].origin, [0.0, 0.0, 0.0], "at the clamp");
}

/// The rotor's lateral motion from a start in forward whirl: displaced by
/// 0.5 mm along x and moving at `omega x0` along y, under the drive (it
/// stays clear of the shell: 19.5 mm away); returns
/// (time, radial distance) after every 10 steps.
fn whirl_run(rig: &Rig, drive: Drive, omega: f64, duration: f64) -> (Vec<f64>, Vec<f64>) {
    let dt = 2e-4;
    let mut sim = RigSim::new(&chain_of(rig), frictionless(rig), drive, no_gravity(dt));
    let x0 = 5e-4;
    sim.displace_rotor(x0, 0.0);
    sim.give_rotor_velocity(0.0, omega * x0);
    let (mut t, mut r) = (Vec::new(), Vec::new());
    while sim.t < duration {
        for _ in 0..10 {
            sim.step();
        }
        let c = sim.rotor_centre();
        t.push(sim.t);
        r.push(c.x.hypot(c.y));
    }
    (t, r)
}

/// Least-squares slope of ln r over t in [t0, t1] \[1/s\] (the whirl's growth rate).
fn growth_rate(t: &[f64], r: &[f64], t0: f64, t1: f64) -> f64 {
    let pts: Vec<(f64, f64)> = t
        .iter()
        .zip(r)
        .filter(|(t, _)| (t0..=t1).contains(*t))
        .map(|(t, r)| (*t, r.ln()))
        .collect();
    let n = pts.len() as f64;
    let (mt, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - mt) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mt).powi(2)).sum();
    sxy / sxx
}

/// Decay rate \[1/s\] of the envelope of a free (non-rotating) lateral
/// oscillation, and its angular frequency \[rad/s\], from its peaks.
fn free_decay(rig: &Rig) -> (f64, f64) {
    let dt = 2e-4;
    let mut sim = RigSim::new(
        &chain_of(rig),
        frictionless(rig),
        Drive::constant_speed(0.0),
        no_gravity(dt),
    );
    sim.displace_rotor(0.004, 0.0);
    let mut x = Vec::new();
    while sim.t < 12.0 {
        sim.step();
        x.push((sim.t, sim.rotor_centre().x));
    }
    let peaks: Vec<(f64, f64)> = x
        .windows(3)
        .filter(|w| w[1].1 > w[0].1 && w[1].1 >= w[2].1 && w[1].1 > 0.0)
        .map(|w| w[1])
        .collect();
    let (first, last) = (peaks[1], peaks[peaks.len() - 1]);
    let periods = (peaks.len() - 2) as f64;
    let omega = std::f64::consts::TAU * periods / (last.0 - first.0);
    let sigma = (first.1 / last.1).ln() / (last.0 - first.0);
    (sigma, omega)
}

#[test]
fn stationary_damping_stabilises_whirl_up_to_the_jeffcott_threshold() {
    // The Jeffcott rotor with rotating (internal) damping c_i and
    // stationary (external) damping c_e: the forward whirl grows at
    // sigma_i (Omega / omega_n - 1) - sigma_e, sigma = c / (2 m), so it is
    // unstable above Omega = omega_n (1 + c_e / c_i). The rig's rotating
    // damping is its hinge damping (plus the implicit springs' numerical
    // damping, which also turns with the rod); the stationary one acts on
    // the disc centre's world velocity.
    let base = quiet(4);
    let mut rotating = base.clone();
    rotating.rod.bending_damping = 0.5;
    rotating.rod.torsion_damping = 0.05;
    let mut stationary = base.clone();
    stationary.bottom_disc.stationary_damping = 0.25;
    stationary.rod.torsion_damping = 0.05;
    let mut both = rotating.clone();
    both.bottom_disc.stationary_damping = 0.25;
    // The decay rates of each kind, measured on the rig at rest.
    let (sigma_num, _) = free_decay(&base);
    let (sigma_i, omega_n) = free_decay(&rotating);
    let (sigma_e_num, _) = free_decay(&stationary);
    let sigma_e = sigma_e_num - sigma_num;
    let threshold = omega_n * (1.0 + sigma_e / sigma_i);
    eprintln!(
        "omega_n {omega_n:.4} rad/s; decay rates: rotating {sigma_i:.4} 1/s (numerical {sigma_num:.5}), stationary {sigma_e:.4}; threshold {threshold:.3} rad/s"
    );
    assert!(sigma_e > 5.0 * sigma_num && sigma_i > 5.0 * sigma_num);
    // The stationary damper's rate is c / (2 m_eff): m_eff between the
    // hanging mass and the whole rotor plus rod.
    let m_eff = 0.25 / (2.0 * sigma_e);
    assert!((0.7..0.9).contains(&m_eff), "m_eff {m_eff}");
    for (ratio, grows) in [(0.75, false), (1.35, true)] {
        let spin = ratio * threshold;
        // Spin up over 2 s, then watch the forward whirl.
        let drive = Drive::Speed {
            omega0: 0.0,
            omega1: spin,
            ramp_time: 2.0,
        };
        let (t, r) = whirl_run(&both, drive, omega_n, 16.0);
        let rate = growth_rate(&t, &r, 6.0, 16.0);
        let want = sigma_i * (spin / omega_n - 1.0) - sigma_e;
        eprintln!(
            "Omega = {ratio} x threshold = {spin:.3} rad/s: growth rate {rate:+.4} 1/s, Jeffcott {want:+.4} 1/s"
        );
        assert_eq!(rate > 0.0, grows, "Omega = {ratio} x threshold");
        assert!((rate - want).abs() < 0.25 * want.abs(), "{rate} vs {want}");
    }
}

#[test]
fn a_dc_motor_spins_up_to_its_torque_speed_line() {
    // The whole rig turns as one body at the slow time scale: J w' = T_s (1
    // - w / w_0) - T_L, so w -> w_0 (1 - T_L / T_s) with the time constant
    // J w_0 / T_s, J the rig's inertia about the axis.
    let mut rig = quiet(4);
    rig.rod.torsion_damping = 0.05;
    rig.rod.bending_damping = 0.05;
    let (t_s, w_0) = (0.1, 8.0);
    let drive = Drive::Motor {
        stall_torque: t_s,
        no_load_speed: w_0,
    };
    let r_rod: f64 = 0.5 * rig.rod.diameter;
    let j = rig.top_disc.inertia + rig.bottom_disc.inertia + 0.5 * rig.rod_mass() * r_rod * r_rod;
    let tau = j * w_0 / t_s;
    for load in [0.0, 0.04] {
        let mut sim = RigSim::new(&chain_of(&rig), frictionless(&rig), drive, no_gravity(1e-4));
        sim.add_rotor_torque(Vector::new(0.0, 0.0, -load));
        let w_inf = w_0 * (1.0 - load / t_s);
        let mut t63 = None;
        while sim.t < 8.0 * tau {
            sim.step();
            if t63.is_none() && sim.drive_speed() >= (1.0 - (-1.0f64).exp()) * w_inf {
                t63 = Some(sim.t);
            }
        }
        let t63 = t63.expect("reaches 63 %");
        let w = sim.drive_speed();
        eprintln!(
            "load {load} N m: final speed {w:.5} rad/s (line {w_inf:.5}), 63 % at {t63:.4} s (J w_0 / T_s = {tau:.4} s)"
        );
        assert!((w / w_inf - 1.0).abs() < 2e-3, "{w} vs {w_inf}");
        assert!((t63 / tau - 1.0).abs() < 0.03, "{t63} vs {tau}");
    }
}

#[test]
fn a_dc_motor_drives_the_reduced_order_models_the_same_way() {
    // rom.exact4 centred without imbalance is the torsion pair alone:
    // I1 theta'' = T_s (1 - theta' / w_0) - k (theta - alpha) - c (theta' - alpha'),
    // I2 alpha'' = k (theta - alpha) + c (theta' - alpha'), integrated here
    // by a plain RK4 as the reference; both end on the line's no-load speed.
    let text = r#"schema = 1
model = "rom.exact4"
duration = 6.0
[rig]
table = "table-3.3"
m_b = 0.0
rho0 = 0.0
c_tor = 0.01
[contact]
law = "switch"
mu_s = 0.0
mu_k = 0.0
[drive]
motor = { stall_torque = 0.1, no_load_rpm = 76.39437268410976 }
[initial]
rho = 1e-9
[integrator]
rtol = 1e-10
atol = 1e-12
[output]
sample_rate = 100.0
"#;
    let sc = drillsim::run::load_text(text, "<test>", "test").unwrap_or_else(|e| panic!("{e}"));
    let mut m = Memory::default();
    let r = drillsim::run::run_into(&sc, &mut m).expect("run");
    assert_eq!(r.outcome, Outcome::Completed);
    let p = &sc.params;
    let (i1, i2, k, c) = (p.i1, p.i2, p.k_tor, p.c_tor);
    let (t_s, w_0) = (0.1, 8.0);
    let f = |y: [f64; 4]| {
        let tw = k * (y[0] - y[1]) + c * (y[2] - y[3]);
        [y[2], y[3], (t_s * (1.0 - y[2] / w_0) - tw) / i1, tw / i2]
    };
    let mut y = [0.0; 4];
    let mut t = 0.0;
    for s in &m.samples {
        let steps = ((s.t - t) / 1e-5).ceil() as usize;
        let h = (s.t - t) / steps.max(1) as f64;
        for _ in 0..steps {
            let k1 = f(y);
            let k2 = f(std::array::from_fn(|i| y[i] + 0.5 * h * k1[i]));
            let k3 = f(std::array::from_fn(|i| y[i] + 0.5 * h * k2[i]));
            let k4 = f(std::array::from_fn(|i| y[i] + h * k3[i]));
            y = std::array::from_fn(|i| {
                y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
        }
        t = s.t;
        assert!(
            (s.theta_dot - y[2]).abs() < 1e-6 * w_0 && (s.alpha_dot - y[3]).abs() < 1e-6 * w_0,
            "t = {}: theta' {} alpha' {} vs {} {}",
            s.t,
            s.theta_dot,
            s.alpha_dot,
            y[2],
            y[3]
        );
    }
    let last = m.samples.last().expect("samples");
    let tau = (i1 + i2) * w_0 / t_s;
    let want = w_0 * (1.0 - (-last.t / tau).exp());
    assert!(
        (last.theta_dot / want - 1.0).abs() < 0.01,
        "{} vs {want}",
        last.theta_dot
    );
}

/// A rotor without springs (K_r, K_t -> 0, no imbalance, no drive) with
/// the `[contact]` table `contact`, thrown radially at the wall at
/// 0.2 m/s: its rebound speed over the impact speed (it must touch).
pub(crate) fn thrown_rotor_rebound(contact: &str) -> f64 {
    let text = format!(
        r#"schema = 1
model = "rom.exact4"
duration = 0.03
[rig]
table = "table-3.3"
m_b = 0.0
rho0 = 0.0
k_r = 1e-9
k_t = 1e-9
[contact]
{contact}
[drive]
torque = 0.0
[initial]
rho = 0.0185
rho_dot = 0.2
[integrator]
rtol = 1e-10
atol = 1e-13
[output]
sample_rate = 10000.0
"#
    );
    let sc = drillsim::run::load_text(&text, "<test>", "test").unwrap_or_else(|e| panic!("{e}"));
    let mut m = Memory::default();
    drillsim::run::run_into(&sc, &mut m).expect("run");
    assert!(
        m.samples.iter().any(|s| s.f_n > 0.0),
        "{contact}: no impact"
    );
    -m.samples.last().expect("samples").rho_dot / 0.2
}

#[test]
fn a_contact_restitution_gives_that_rebound() {
    // A rotor without springs thrown at the wall: the linear spring-dashpot
    // contact returns e times the impact speed.
    for e in [0.6, 0.87] {
        let r = thrown_rotor_rebound(&format!(
            "law = \"switch\"\nmu_s = 0.0\nmu_k = 0.0\nrestitution = {e}"
        ));
        eprintln!("restitution {e}: rebound ratio {r:.5}");
        assert!((r - e).abs() < 2e-3, "{r}");
    }
    // The rig: the contact's restitution on top of what the rod's higher
    // modes take from the rotor at an impact.
    let mut chain = chain_of(&quiet(8));
    let own = drillsim::reduce::impact_on(&chain, 1e-4, 0.2).restitution;
    chain.shell.restitution = Some(0.7);
    let lossy = drillsim::reduce::impact_on(&chain, 1e-4, 0.2).restitution;
    eprintln!(
        "rig: restitution {own:.4} without loss, {lossy:.4} with e = 0.7 ({:.4})",
        lossy / own
    );
    assert!((lossy / own - 0.7).abs() < 0.02, "{lossy} / {own}");
}

/// The record of a scenario given as text.
fn run_text(text: &str) -> Memory {
    let sc = drillsim::run::load_text(text, "mechanisms.toml", "mechanisms").unwrap();
    let mut m = Memory::default();
    drillsim::run::run_into(&sc, &mut m).unwrap();
    m
}

/// The rotor's orbit radius on the rig, run up slowly from rest to `rpm` and
/// held (no contact), averaged over the last second, with 28 g at `angle`
/// from the pre-bend's direction (`rig.imbalance_angle`).
fn orbit(urdf: &str, angle: f64, rpm: f64) -> (f64, Vec<drillsim::record::Sample>) {
    orbit_with(urdf, 0.028, angle, rpm)
}

/// [`orbit`] with an imbalance of `m_b` \[kg\].
fn orbit_with(urdf: &str, m_b: f64, angle: f64, rpm: f64) -> (f64, Vec<drillsim::record::Sample>) {
    let text = format!(
        "schema = 1\nmodel = \"rapier\"\nduration = 10.0\n[rig]\nurdf = \"{}/{urdf}\"\nm_b = {m_b:?}\nimbalance_angle = {angle:?}\n[contact]\npair = \"rubber-aluminium\"\n[drive]\nramp = {{ from_rpm = 0.0, to_rpm = {rpm:?}, duration = 8.0 }}\n[rapier]\ndt = 2e-4\n[output]\nsample_rate = 200.0\ntransient = 9.0\n",
        env!("CARGO_MANIFEST_DIR")
    );
    let m = run_text(&text);
    assert_eq!(m.outcome, Some(Outcome::Completed));
    let tail: Vec<f64> = m
        .samples
        .iter()
        .filter(|s| s.t >= 9.0)
        .map(|s| s.rho)
        .collect();
    (tail.iter().sum::<f64>() / tail.len() as f64, m.samples)
}

/// The imbalance's angle about the axis (`rig.imbalance_angle`): on a
/// straight rod (the nominal rig) it is a rotation of the whole problem
/// (gravity is along the axis, the shell round), so the orbit radius is the
/// same and the whirl angle turns by the angle.
#[test]
fn the_imbalance_angle_rotates_a_straight_rotor() {
    let nominal = "models/lab-rig-nominal.urdf";
    let (r0, s0) = orbit(nominal, 0.0, 40.0);
    let (r1, s1) = orbit(nominal, 1.0, 40.0);
    assert!(r0 > 1e-4, "the imbalance moves the rotor: {r0}");
    // Equal up to the step's truncation error, which depends on the
    // direction the joints bend in (3.5e-4 at dt = 2e-4).
    assert!((r1 / r0 - 1.0).abs() < 2e-3, "{r1} vs {r0}");
    let turn = s1.last().unwrap().whirl - s0.last().unwrap().whirl;
    assert!(
        (turn - 1.0).abs() < 2e-3,
        "the whirl angle turned by {turn}"
    );
}

/// The rotor's centre over `secs` of the calibrated (bent) rig held at
/// 0 rpm, started at rest (`drillsim run`'s start), with or without gravity.
fn at_rest(gravity: bool, secs: f64) -> Vec<f64> {
    let text = format!(
        "schema = 1\nmodel = \"rapier\"\nduration = {secs:?}\n[rig]\nurdf = \"{}/models/lab-rig-calibrated.urdf\"\n[contact]\npair = \"rubber-aluminium\"\n[drive]\nspeed_rpm = 0.0\n[rapier]\ngravity = {gravity}\n[output]\nsample_rate = 100.0\n",
        env!("CARGO_MANIFEST_DIR")
    );
    run_text(&text).samples.iter().map(|s| s.rho).collect()
}

/// A rig with a pre-bent rod starts at rest in its equilibrium, not
/// straight: held at 0 rpm it stays where it starts (released from
/// straight it swung between 0 and 7.9 mm and never stopped). Without
/// gravity that equilibrium is the springs' rest shape, whose offset is
/// the chain's rest offset (small angles); gravity pulls the hanging rotor
/// towards the axis.
#[test]
fn a_bent_rig_starts_at_rest_in_its_equilibrium() {
    let rest = drillsim::rig::urdf::read(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/models/lab-rig-calibrated.urdf"
    )))
    .unwrap()
    .rest_offset();
    for gravity in [false, true] {
        let rho = at_rest(gravity, 2.0);
        let (lo, hi) = rho
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &r| (a.min(r), b.max(r)));
        eprintln!("gravity {gravity}: rho {lo:e} .. {hi:e} (rest offset {rest:e})");
        assert!(hi - lo < 0.01 * hi, "it moves: rho {lo} .. {hi}");
        if gravity {
            assert!(hi < 0.9 * rest, "gravity pulls it in: {hi} vs {rest}");
        } else {
            assert!(
                (hi / rest - 1.0).abs() < 0.02,
                "{hi} vs the rest offset {rest}"
            );
        }
    }
}

/// On the calibrated rig's bent rod the linear responses to the bend and to
/// the imbalance add as vectors turning with the rotor (both along the
/// bend's line below the critical speed), so the orbit radii with the
/// imbalance at 0, pi/2 and pi from the bend obey the parallelogram law
/// R(pi/2)^2 = (R(0)^2 + R(pi)^2) / 2, whatever the two responses are. (At
/// 30 rpm the imbalance's weight, tilting the hanging disc, outweighs its
/// centrifugal pull: R(0) < R(pi).)
#[test]
fn the_imbalance_adds_to_the_bend_as_a_vector() {
    let bent = "models/lab-rig-calibrated.urdf";
    let (a, _) = orbit(bent, 0.0, 30.0);
    let (b, _) = orbit(bent, std::f64::consts::FRAC_PI_2, 30.0);
    let (c, _) = orbit(bent, std::f64::consts::PI, 30.0);
    let law = ((a * a + c * c) / 2.0).sqrt();
    eprintln!("R(0) {a}, R(pi/2) {b}, R(pi) {c}, parallelogram {law}");
    assert!((a - c).abs() > 0.1 * b, "the imbalance matters: {a} vs {c}");
    assert!(
        (b / law - 1.0).abs() < 0.02,
        "R(pi/2) = {b}, parallelogram {law} (R(0) {a}, R(pi) {c})"
    );
}

/// `drillsim reduce` gives the ROM the rig's rest offset under gravity as
/// its `rho0` (the unloaded bow less what the hanging rotor's weight pulls
/// in), so that the one-mode ROM answers the bow as the rig does: without
/// gravity that offset is the springs' rest shape (the chain's rest offset);
/// with gravity the rig's slow orbit without imbalance, run up to 20 rpm,
/// is the Jeffcott rotor's bow response rho0 / (1 - (omega/omega_n)^2)
/// with the identified omega_n.
#[test]
fn the_roms_pre_bend_is_the_rigs_rest_offset_under_gravity() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/models/lab-rig-calibrated.urdf"
    );
    let chain = drillsim::rig::urdf::read(std::path::Path::new(path)).unwrap();
    let unloaded = chain.rest_offset();
    let free = drillsim::reduce::static_rest_offset(&chain, false);
    assert!((free / unloaded - 1.0).abs() < 0.01, "{free} vs {unloaded}");
    let id = drillsim::reduce::identify(&chain);
    let rho0 = id.params.rho0;
    assert!(
        rho0 > 0.3 * unloaded && rho0 < 0.95 * unloaded,
        "{rho0} vs {unloaded}"
    );
    let rpm = 20.0;
    let (orbit, _) = orbit_with("models/lab-rig-calibrated.urdf", 0.0, 0.0, rpm);
    let r = drillsim::model::drive::rpm(rpm) / id.lateral_frequency;
    let jeffcott = rho0 / (1.0 - r * r);
    eprintln!("rest offset: unloaded {unloaded}, free {free}, gravity {rho0}; orbit at {rpm} rpm {orbit} vs {jeffcott}");
    assert!(
        (orbit / jeffcott - 1.0).abs() < 0.02,
        "{orbit} vs {jeffcott}"
    );
}
