//! The rolling rim contact's discretization, against its small-step limit:
//! the embedded default scenario (the calibrated lab rig in backward whirl,
//! its disc rolling on the wall).

use drillsim::bench::rapier::{rolling_slip_share, stepping};

#[test]
fn the_rolling_rim_keeps_sticking_at_twice_the_shipped_step() {
    // The rolling rim sticks (no slip at dt = 5e-5). After a stuck step the
    // start-of-step slip speed is not zero but O(dt) (the new rim point in
    // the new configuration moves at about dt x its acceleration, ~8 m/s^2),
    // and from dt ~ 1.2e-4 on it crossed the stick speed (1e-3 m/s): the
    // sticking contact got mu_k, a cone 17 % smaller, and 21-24 % of the
    // contact samples slipped at dt = 2e-4. Stick is now a state that only
    // the static limit ends; what slip is left at 2e-4 is the contact's
    // own step-size error (0.6 % at 1e-4).
    let fine = rolling_slip_share(stepping(5e-5, 1.0));
    let shipped = rolling_slip_share(stepping(1e-4, 1.0));
    eprintln!("slip share {fine:.4} at dt 5e-5, {shipped:.4} at 1e-4");
    assert!(fine < 0.005, "{fine}");
    for beta in [1.0, 0.5] {
        let share = rolling_slip_share(stepping(2e-4, beta));
        eprintln!("slip share {share:.4} at dt 2e-4, beta {beta}");
        assert!(share < 0.1, "{share} at beta {beta}");
    }
}

/// The highest rho of Fig. 4.3a's rig from rest at 150 rpm (28 g,
/// rubber-Al, no contact: the free whirl's beat against the synchronous
/// response) over 20 s, statistics after 5 s, at `dt` with `extra` in the
/// `[rapier]` table \[m\].
fn free_whirl_reach(dt: f64, extra: &str) -> f64 {
    let text = format!(
        "schema = 1\nname = \"whirl\"\nmodel = \"rapier\"\nduration = 20.0\n\
         [rig]\nurdf = \"{}/models/lab-rig-nominal.urdf\"\n\
         [contact]\nlaw = \"switch\"\npair = \"rubber-aluminium\"\n\
         [drive]\nspeed_rpm = 150.0\n[rapier]\ndt = {dt:e}\n{extra}\n\
         [output]\nsample_rate = 200.0\ntransient = 5.0\n",
        env!("CARGO_MANIFEST_DIR")
    );
    let sc = drillsim::run::load_text(&text, "<whirl>", "whirl").expect("the scenario");
    let mut m = drillsim::record::Memory::default();
    drillsim::run::run_into(&sc, &mut m).expect("the run");
    m.samples
        .iter()
        .filter(|s| s.t > 5.0)
        .map(|s| s.rho)
        .fold(0.0, f64::max)
}

#[test]
fn the_free_whirl_above_the_critical_speed_converges_with_the_step() {
    // The spinning rod's gyroscopic and Coriolis forces by Rapier's
    // linearized backward Euler fed the free whirl above the critical
    // speed, the more the larger the step (over 60 s: 9.2 / 11.4 / 19.3 mm
    // at dt = 5e-5 / 1e-4 / 2e-4), which moved the maps' band edges with
    // the step; by the midpoint rule (`coriolis_implicitness` 0.5, the
    // default) a gyroscopic force does no work over a step.
    let fine = free_whirl_reach(5e-5, "");
    for (dt, extra) in [(1e-4, ""), (2e-4, "spring_implicitness = 0.5")] {
        let reach = free_whirl_reach(dt, extra);
        eprintln!(
            "free whirl reach {:.3} mm at dt {dt:e} ({extra}), {:.3} mm at 5e-5",
            reach * 1e3,
            fine * 1e3
        );
        assert!((reach / fine - 1.0).abs() < 0.03, "{reach} vs {fine}");
    }
}
