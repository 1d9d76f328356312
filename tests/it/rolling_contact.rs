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
    // own first-order error (1.7 % at 1e-4).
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
