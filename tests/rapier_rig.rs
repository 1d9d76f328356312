//! The multibody rig against independent results: beam theory, the
//! tensioned cantilever, torsion, contact stiffness and impact duration,
//! Coulomb stick and slip, rolling, energy, determinism.

use drillsim::contact::{ContactLaw, ContactState, FrictionLaw};
use drillsim::rapier::{RapierSettings, RigSim};
use drillsim::rig::urdf::chain_of;
use drillsim::rig::Rig;
use drillsim::rom::engine::Drive;
use rapier3d_f64::prelude::Vector;

fn law(rig: &Rig, mu_s: f64, mu_k: f64) -> ContactLaw {
    ContactLaw {
        k_p: rig.shell.contact_stiffness,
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
    rig.imbalance.mass = 0.0;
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
    sim.rotor_mut()
        .add_force_at_point(Vector::new(f, 0.0, 0.0), p, true);
    for _ in 0..20000 {
        sim.step();
    }
    let c = sim.rotor_centre();
    f / (c.x - c0.x)
}

#[test]
fn static_lateral_stiffness_matches_beam_theory() {
    let rig = Rig::lab();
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
