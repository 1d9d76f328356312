//! The rig's steady states by shooting on the engine's step map, against
//! brute force, the Jeffcott rotor's closed forms and a limit case. The two
//! ignored functions at the end are measurements, not tests: they print the
//! numbers of docs/continuation.md's dt-convergence table
//! (`probe_e_threshold`) and the rolling orbit's residual
//! (`probe_orbit_seed`); run them with `--ignored --nocapture`.

use drillsim::continuation::rig::{continue_rig, DriveFrame, RigKind, RigModel, RigSettings};
use drillsim::model::drive::{rpm, Drive};
use drillsim::record::Memory;
use drillsim::scenario::Scenario;
use std::f64::consts::PI;

fn try_scenario(rpm_: f64, extra: &str) -> Result<Scenario, String> {
    let text = format!(
        "schema = 1\nname = \"probe\"\nmodel = \"rapier\"\nduration = 30.0\n\
         [rig]\nurdf = \"models/lab-rig-calibrated.urdf\"\nm_b = 0.028\n\
         [contact]\nlaw = \"switch\"\npair = \"rubber-aluminium\"\n{extra}\n\
         [drive]\nspeed_rpm = {rpm_}\n\
         [rapier]\ndt = 1e-4\nspring_implicitness = 1.0\n\
         [output]\nsample_rate = 100.0\n"
    );
    drillsim::run::load_text(&text, "<probe>", "probe").map_err(|e| e.to_string())
}

fn scenario(rpm_: f64, extra: &str) -> Scenario {
    try_scenario(rpm_, extra).expect("scenario")
}

fn model_of(sc: &Scenario) -> RigModel {
    let setup = sc.rig.as_ref().unwrap();
    let omega = match sc.drive {
        Drive::Speed { omega1, .. } => omega1,
        _ => unreachable!(),
    };
    RigModel {
        chain: setup.chain.clone(),
        law: sc.law,
        omega,
        settings: setup.settings,
    }
}

/// The calibrated rig.
const CALIBRATED: &str = "models/lab-rig-calibrated.urdf";

/// Steps of the equilibria's map in the tests: 0.01 s at dt 1e-4.
const STEPS: usize = 100;

/// A rig scenario's end state as the seed of its steady state: the model
/// under the final speed, the drive frame and the reduced state.
fn seed(
    sc: &Scenario,
    held: &Scenario,
) -> (
    RigModel,
    DriveFrame,
    Vec<f64>,
    Vec<drillsim::record::Sample>,
) {
    let mut m = Memory::default();
    let rep = drillsim::run::run_into(sc, &mut m).expect("run");
    let state = rep.final_rig.expect("a rig state");
    let model = model_of(held);
    let frame = DriveFrame::new(state.clone(), model.sim(model.settings.dt).drive_dof());
    let z0 = frame.reduce(&state);
    (model, frame, z0, m.samples)
}

/// The steady state at the seed's parameter alone (one corrected point).
fn one_point(
    model: &RigModel,
    frame: DriveFrame,
    z0: &[f64],
    steps: usize,
) -> drillsim::continuation::rig::RigSteady {
    let m = model.clone();
    let fam = move |_: f64| -> Result<RigModel, String> { Ok(m.clone()) };
    let set = RigSettings {
        max_points: 1,
        ..RigSettings::default()
    };
    let br = continue_rig(
        &fam,
        frame,
        RigKind::Equilibrium { steps },
        z0,
        0.0,
        1.0,
        &set,
        &mut |_, _| {},
    )
    .expect("the steady state");
    br.points.into_iter().next().expect("a point")
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    s / n as f64
}

/// The synchronous whirl of the rig with non-rotating damping, found by
/// shooting on the step map from a run that has not settled, is where a
/// long damped run from rest ends (brute force), and it decays as a
/// Jeffcott rotor with stationary damping: seen from the drive both whirl
/// modes decay at `c / (2 m_eff)` (the shift by the drive speed moves only
/// their frequencies), `m_eff` the disc, the imbalance and the rod's
/// Rayleigh share (33/140 of its mass) of a cantilever with a tip mass.
#[test]
fn rig_synchronous_whirl_is_the_damped_runs_end_and_decays_at_c_over_2m() {
    let urdf = "models/variants/lab-rig-calibrated-stationary-damping-2pc.urdf";
    let mk = |duration: f64| {
        let text = format!(
            "schema = 1\nname = \"damped\"\nmodel = \"rapier\"\nduration = {duration}\n\
             [rig]\nurdf = \"{urdf}\"\nm_b = 0.028\n\
             [contact]\nlaw = \"switch\"\npair = \"rubber-aluminium\"\n\
             [drive]\nspeed_rpm = 37.5\n\
             [rapier]\ndt = 1e-4\nspring_implicitness = 1.0\n\
             [output]\nsample_rate = 100.0\n"
        );
        drillsim::run::load_text(&text, "<damped>", "damped").expect("scenario")
    };
    // Brute force: 60 s from rest, about 8 decay times.
    let long = mk(60.0);
    let mut m = Memory::default();
    drillsim::run::run_into(&long, &mut m).expect("run");
    let tail = &m.samples[m.samples.len() - 100..];
    let rho_run = mean(tail.iter().map(|s| s.rho));
    // The seed: 4 s from rest, still far from settled.
    let (model, frame, z0, short) = seed(&mk(4.0), &long);
    let rho_seed = short.last().unwrap().rho;
    let pt = one_point(&model, frame, &z0, STEPS);
    let rho = pt.observed.stats.rho_mean;
    assert!(
        (rho_seed - rho_run).abs() > 0.05 * rho_run,
        "the seed is not settled: {rho_seed} vs {rho_run}"
    );
    assert!(
        (rho - rho_run).abs() < 2e-3 * rho_run,
        "rho {rho} vs the damped run's {rho_run}"
    );
    assert!(
        (pt.observed.stats.whirl_ratio - 1.0).abs() < 1e-3,
        "{:?}",
        pt.observed.stats
    );
    assert_eq!(pt.observed.stats.contact_fraction, 0.0);
    assert!(pt.stable(RigKind::Equilibrium { steps: STEPS }, 1e-6));
    // The modes seen from the drive, by frequency: the two whirl modes
    // (omega_n -+ Omega, about 2.7 and 10.5 rad/s), then the torsion's
    // (about 48 rad/s); each pair once, from the upper half-plane.
    // (The rod's second bending mode, near 130 rad/s, is below the map's
    // Nyquist frequency pi / (STEPS dt) = 314 rad/s, so it does not alias
    // into the whirl's band.)
    let t_map = STEPS as f64 * 1e-4;
    let pairs = upper_pairs(&pt.multipliers, t_map);
    let c = 0.197;
    let m_rod = 2700.0 * PI / 4.0 * 0.00635f64.powi(2) * 0.885;
    let decay = c / (2.0 * (0.708 + 0.028 + 33.0 / 140.0 * m_rod));
    assert!(
        pairs[1].0 < 20.0 && pairs[2].0 > 20.0,
        "two whirl modes below 20 rad/s: {pairs:?}"
    );
    for (freq, rate) in &pairs[..2] {
        assert!(
            (rate - decay).abs() < 0.03 * decay,
            "whirl mode at {freq} rad/s: decay {rate} vs c/2m {decay}: {pairs:?}"
        );
    }
    // The torsion is not damped by the rig: its decay is the implicit
    // spring's numerical damping, ln(1 + w^2 dt^2) / (2 dt), which the
    // multipliers must show (they report the engine, numerics included).
    let (w_t, rate_t) = pairs[2];
    let dt = 1e-4;
    let euler = (1.0 + w_t * w_t * dt * dt).ln() / (2.0 * dt);
    assert!(w_t > 30.0 && w_t < 60.0, "{pairs:?}");
    assert!(
        (rate_t - euler).abs() < 0.05 * euler,
        "torsion at {w_t} rad/s: decay {rate_t} vs implicit Euler's {euler}"
    );
}

/// The complex multipliers of the upper half-plane as (frequency, decay
/// rate) over a map of `t_map`, by increasing frequency.
fn upper_pairs(mu: &[(f64, f64)], t_map: f64) -> Vec<(f64, f64)> {
    let mut v: Vec<(f64, f64)> = mu
        .iter()
        .filter(|m| m.1 > 1e-9 && m.0.hypot(m.1) > 0.9)
        .map(|m| (m.1.atan2(m.0) / t_map, -m.0.hypot(m.1).ln() / t_map))
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v
}

/// The forward slide on the wall at 64.82 rpm: a lossy (restitution 0.5)
/// run-up lands on it and its end is the continuation's equilibrium (brute
/// force), and it is the same state for an elastic contact: a steady slide
/// does not move along the wall's normal, so the contact's damper, the only
/// thing the restitution sets, does no work there (a limit case the map
/// must honour to the corrector's tolerance).
#[test]
fn rig_forward_slide_is_the_lossy_runs_end_and_the_same_for_every_restitution() {
    let ramp = "ramp = { from_rpm = 46.57, to_rpm = 64.82, duration = 8.0 }";
    let sc = rig_text(ramp, 0.5, 1e-4, 1.0, CALIBRATED);
    let held = rig_text("speed_rpm = 64.82", 0.5, 1e-4, 1.0, CALIBRATED);
    let (model, frame, z0, samples) = seed(&sc, &held);
    let tail = &samples[samples.len() - 200..];
    let rho_run = mean(tail.iter().map(|s| s.rho));
    let f_run = mean(tail.iter().map(|s| s.f_n));
    assert!(
        tail.iter().all(|s| s.f_n > 0.0),
        "the run-up slides on the wall"
    );
    let lossy = one_point(&model, frame.clone(), &z0, STEPS);
    let elastic = one_point(
        &model_of(&rig_text("speed_rpm = 64.82", 1.0, 1e-4, 1.0, CALIBRATED)),
        frame,
        &lossy.z,
        STEPS,
    );
    let st = lossy.observed.stats;
    assert_eq!(st.contact_fraction, 1.0);
    assert_eq!(st.stick_fraction, 0.0, "sliding");
    assert!((st.whirl_ratio - 1.0).abs() < 1e-3, "synchronous: {st:?}");
    assert!(
        (st.rho_mean - rho_run).abs() < 1e-5,
        "rho {} vs the run's {rho_run}",
        st.rho_mean
    );
    let f = 0.5 * (lossy.observed.normal_min + lossy.observed.normal_max);
    assert!(
        (f - f_run).abs() < 0.01 * f_run,
        "normal force {f} vs the run's {f_run}"
    );
    // The same state: the positions (the joints' angles) to 1e-5 of their
    // size, rho to 1e-9 m; the rates (zero in a continuous relative
    // equilibrium, a few 1e-6 rad/s in the step map's fixed point) within
    // 1e-4 rad/s; the normal force within 0.5 %.
    let na = frame_angles(&model);
    let size = lossy.z[..na].iter().map(|a| a.abs()).fold(0.0, f64::max);
    for (i, (a, b)) in lossy.z.iter().zip(&elastic.z).enumerate() {
        let tol = if i < na { 1e-5 * size } else { 1e-4 };
        assert!(
            (a - b).abs() < tol,
            "component {i}: {a} (e = 0.5) vs {b} (e = 1)"
        );
    }
    assert!((lossy.observed.stats.rho_mean - elastic.observed.stats.rho_mean).abs() < 1e-9);
    let fe = 0.5 * (elastic.observed.normal_min + elastic.observed.normal_max);
    assert!(
        (fe - f).abs() < 5e-3 * f,
        "normal force {fe} (e = 1) vs {f} (e = 0.5)"
    );
}

/// The number of joint-angle components of the rig's drive-frame state.
fn frame_angles(model: &RigModel) -> usize {
    let sim = model.sim(model.settings.dt);
    DriveFrame::new(sim.state(), sim.drive_dof()).angles()
}

/// The lateral mode seen from the drive: the undamped rig's synchronous
/// whirl at 37.5 rpm has multipliers `exp(+-i (omega_n -+ Omega) T)`, with
/// `omega_n` the frequency of the rig's own free vibration at rest (a
/// kicked rotor, its zero crossings counted over 20 s).
#[test]
fn rig_whirl_multipliers_turn_at_the_free_vibration_shifted_by_the_drive() {
    // Free vibration at rest.
    let held0 = scenario(0.0, "");
    let model0 = model_of(&held0);
    let mut sim = model0.sim(1e-4);
    let x_rest = sim.rotor_centre().x;
    sim.give_rotor_velocity(0.01, 0.0);
    let mut crossings = Vec::new();
    let mut prev = 0.0;
    for i in 0..200_000 {
        sim.step();
        let x = sim.rotor_centre().x - x_rest;
        if i > 0 && prev < 0.0 && x >= 0.0 {
            crossings.push(i as f64 * 1e-4 - x / (x - prev) * 1e-4);
        }
        prev = x;
    }
    let n = crossings.len() - 1;
    let omega_n = 2.0 * PI * n as f64 / (crossings[n] - crossings[0]);
    // The whirl at 37.5 rpm, seeded from a run that has not settled.
    let mut sc = scenario(37.5, "");
    sc.duration = 5.0;
    let held = scenario(37.5, "");
    let (model, frame, z0, _) = seed(&sc, &held);
    let pt = one_point(&model, frame, &z0, STEPS);
    let omega = rpm(37.5);
    let t_map = STEPS as f64 * 1e-4;
    // The two slowest pairs seen from the drive are the whirl modes.
    let pairs = upper_pairs(&pt.multipliers, t_map);
    assert!(
        pairs[1].0 < 20.0 && pairs[2].0 > 20.0,
        "two whirl modes below 20 rad/s: {pairs:?}"
    );
    let args = [pairs[0].0, pairs[1].0];
    let (slow, fast) = (omega_n - omega, omega_n + omega);
    assert!(
        (args[0] - slow).abs() < 0.03 * slow,
        "backward-seen {} vs {slow} (omega_n {omega_n})",
        args[0]
    );
    assert!(
        (args[1] - fast).abs() < 0.03 * fast,
        "forward-seen {} vs {fast} (omega_n {omega_n})",
        args[1]
    );
    // Undamped: the whirl modes on the unit circle to the engine's
    // numerical damping (below 1e-2 per second).
    assert!(
        pairs[0].1.abs() < 1e-2 && pairs[1].1.abs() < 1e-2,
        "{pairs:?}"
    );
}

fn probe_text(drive: &str, e: f64, dt: f64, imp: f64) -> Scenario {
    let urdf = std::env::var("PROBE_URDF").unwrap_or("models/lab-rig-calibrated.urdf".into());
    rig_text(drive, e, dt, imp, &urdf)
}

/// The calibrated rig (28 g, rubber-aluminium) of `urdf` under `drive`
/// with restitution `e`, 20 s.
fn rig_text(drive: &str, e: f64, dt: f64, imp: f64, urdf: &str) -> Scenario {
    let text = format!(
        "schema = 1\nname = \"probe\"\nmodel = \"rapier\"\nduration = 20.0\n\
         [rig]\nurdf = \"{urdf}\"\nm_b = 0.028\n\
         [contact]\nlaw = \"switch\"\npair = \"rubber-aluminium\"\nrestitution = {e}\n\
         [drive]\n{drive}\n\
         [rapier]\ndt = {dt}\nspring_implicitness = {imp}\n\
         [output]\nsample_rate = 100.0\n"
    );
    drillsim::run::load_text(&text, "<probe>", "probe").unwrap()
}

/// Measurement (docs/continuation.md's table): the slide's multipliers
/// over the restitutions PROBE_ES (default 0.9,0.98,0.99,0.995,1.0) at
/// PROBE_RPM, PROBE_DT, PROBE_IMPL, PROBE_URDF (the seed: a run-up at
/// restitution 0.5).
#[test]
#[ignore]
fn probe_e_threshold() {
    let env = |k: &str, d: f64| {
        std::env::var(k)
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(d)
    };
    let rpm0 = env("PROBE_RPM", 64.82);
    let dt = env("PROBE_DT", 1e-4);
    let imp = env("PROBE_IMPL", 1.0);
    let es: Vec<f64> = std::env::var("PROBE_ES")
        .unwrap_or("0.9,0.98,0.99,0.995,1.0".into())
        .split(',')
        .map(|s| s.parse().unwrap())
        .collect();
    let sc = probe_text(
        &format!("ramp = {{ from_rpm = 46.57, to_rpm = {rpm0}, duration = 8.0 }}"),
        0.5,
        dt,
        imp,
    );
    let mut m = Memory::default();
    let rep = drillsim::run::run_into(&sc, &mut m).unwrap();
    let state = rep.final_rig.unwrap();
    let steps = (0.05 / dt).round() as usize;
    let held = probe_text(&format!("speed_rpm = {rpm0}"), 0.5, dt, imp);
    let model = model_of(&held);
    let frame = DriveFrame::new(state.clone(), model.sim(dt).drive_dof());
    let mut z = frame.reduce(&state);
    for e in es {
        let model = model_of(&probe_text(&format!("speed_rpm = {rpm0}"), e, dt, imp));
        let fam = move |_: f64| -> Result<RigModel, String> { Ok(model.clone()) };
        let set = RigSettings {
            max_points: 1,
            ..RigSettings::default()
        };
        let br = continue_rig(
            &fam,
            frame.clone(),
            RigKind::Equilibrium { steps },
            &z,
            0.0,
            1.0,
            &set,
            &mut |_, _| {},
        )
        .unwrap_or_else(|err| panic!("e {e}: {err}"));
        let pt = &br.points[0];
        let mu = pt
            .multipliers
            .iter()
            .map(|m| (m.0.hypot(m.1), m.1.atan2(m.0) / 0.05))
            .take(4)
            .collect::<Vec<_>>();
        eprintln!("rpm {rpm0} dt {dt} impl {imp} e {e}: rho {:.4} mm N {:.4} stable {} max|mu| {:.6} top {:?}", pt.observed.stats.rho_mean * 1e3, pt.observed.normal_max, pt.stable(RigKind::Equilibrium { steps }, 1e-6), pt.max_multiplier(RigKind::Equilibrium { steps }), mu);
        z = pt.z.clone();
    }
}

/// The rolling orbit's seed: the residual of the drive-frame map over
/// periods near 2 pi / |Omega - w|.
#[test]
#[ignore]
fn probe_orbit_seed() {
    let env = |k: &str, d: f64| {
        std::env::var(k)
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(d)
    };
    let rpm0 = env("PROBE_RPM", 130.0);
    let dur = env("PROBE_DUR", 20.0);
    let mut sc = probe_text(&format!("speed_rpm = {rpm0}"), 0.5, 1e-4, 1.0);
    sc.duration = dur;
    let mut m = Memory::default();
    let rep = drillsim::run::run_into(&sc, &mut m).unwrap();
    let state = rep.final_rig.unwrap();
    let model = model_of(&sc);
    let frame = DriveFrame::new(state.clone(), model.sim(1e-4).drive_dof());
    let z0 = frame.reduce(&state);
    let n = m.samples.len();
    let tail = &m.samples[n - n / 10..];
    let w = tail.iter().map(|s| s.whirl_rate).sum::<f64>() / tail.len() as f64;
    let om = rpm(rpm0);
    let t0 = 2.0 * PI / (om - w).abs();
    let na = frame.angles();
    eprintln!(
        "w/Omega {:.4} T0 {t0:.5} dim {} angles {na}",
        w / om,
        frame.dim()
    );
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    eprintln!(
        "|angles| {:.4e} |rates| {:.4e}",
        norm(&z0[..na]),
        norm(&z0[na..])
    );
    for f in [0.9, 0.95, 0.98, 1.0, 1.02, 1.05, 1.1, 2.0] {
        let t = t0 * f;
        let steps = (t / 1e-4).round() as usize;
        let (z1, _) =
            drillsim::continuation::rig::flow(&model, &frame, &z0, steps, t / steps as f64, false)
                .unwrap();
        let d: Vec<f64> = z1.iter().zip(&z0).map(|(a, b)| a - b).collect();
        // The largest components.
        let mut idx: Vec<usize> = (0..d.len()).collect();
        idx.sort_by(|&a, &b| d[b].abs().total_cmp(&d[a].abs()));
        eprintln!(
            "T x {f}: |d angles| {:.4e} |d rates| {:.4e} worst {:?}",
            norm(&d[..na]),
            norm(&d[na..]),
            idx[..4]
                .iter()
                .map(|&i| (i, d[i], z0[i]))
                .collect::<Vec<_>>()
        );
    }
}
