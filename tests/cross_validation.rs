//! The reduced-order models against the multibody rig, on cases where both
//! should agree: sustained backward whirl (rolling on the wall).

use drillsim::contact::{ContactLaw, ContactState, FrictionLaw};
use drillsim::rapier::{RapierSettings, RigSim};
use drillsim::record::{Memory, Sample};
use drillsim::rig::urdf::chain_of;
use drillsim::rig::Rig;
use drillsim::rom::engine::Drive;

/// Whirl over spin and mean normal force over a window of samples, and
/// the fraction of it in contact.
fn whirl_metrics(s: &[Sample]) -> (f64, f64, f64, f64) {
    let (a, b) = (s.first().unwrap(), s.last().unwrap());
    let ratio = (b.whirl - a.whirl) / (b.alpha - a.alpha);
    let drive = (b.whirl - a.whirl) / (b.theta - a.theta);
    let f_n = s.iter().map(|x| x.f_n).sum::<f64>() / s.len() as f64;
    let contact =
        s.iter().filter(|x| x.state != ContactState::Free).count() as f64 / s.len() as f64;
    (ratio, drive, f_n, contact)
}

#[test]
fn backward_whirl_of_the_exact_rom_matches_the_rig() {
    let rig = Rig::lab();
    let chain = chain_of(&rig);
    let rpm = 73.8;
    let omega = drillsim::scenario::rpm(rpm);
    let (d, dd) = (rig.bottom_disc.diameter, rig.shell.inner_diameter);
    let w_whirl = -omega * d / (dd - d);
    // Just inside the clearance: the centrifugal force takes it to the wall.
    let rho = rig.clearance() - 1e-4;
    let (mu_s, mu_k) = (1.08, 0.9);
    let duration = 3.0;
    // Contact damping (zeta about 0.05 on the rotor's mass) in both, so the
    // first impact's bounce dies out: the undamped ROM would bounce on its
    // contact spring forever; the rig loses a little to its rod.
    let c_p = 40.0;

    // The rig, started rolling backward on the wall.
    let law = ContactLaw {
        k_p: rig.shell.contact_stiffness,
        c_p,
        friction: FrictionLaw::Switch { mu_s, mu_k },
    };
    let mut sim = RigSim::new(
        &chain,
        law,
        Drive::constant_speed(omega),
        RapierSettings::default(),
    );
    sim.displace_rotor(rho, 0.0);
    sim.give_rotor_velocity(0.0, w_whirl * rho);
    let mut samples = Vec::new();
    let steps = (duration / sim.settings.dt) as usize;
    for k in 0..steps {
        sim.step();
        if k % 50 == 49 {
            samples.push(sim.sample());
        }
    }
    let window = &samples[samples.len() / 3..];
    let (r_rig, d_rig, f_rig, c_rig) = whirl_metrics(window);

    // The exact 3-DOF ROM with parameters identified from the rig.
    let id = drillsim::reduce::identify(&chain);
    let text = drillsim::reduce::rom_scenario(&id, "lab rig", "rom.exact3", rpm, "rubber-rubber")
        .replace("duration = 60.0", &format!("duration = {duration:?}"))
        .replace(
            "pair = \"rubber-rubber\"",
            &format!("mu_s = {mu_s}\nmu_k = {mu_k}\ndamping = {c_p:?}"),
        );
    let text = text.split("[initial]").next().unwrap().to_string()
        + &format!(
            "[initial]\nrho = {}\nphi_dot = {}\nalpha_dot = {omega}\n[output]\nsample_rate = 200.0\ntransient = 1.0\n",
            rho,
            w_whirl - omega
        );
    let sc = drillsim::scenario::parse(&text, "reduced.toml", "reduced").unwrap();
    let mut m = Memory::default();
    drillsim::run::run_into(&sc, &mut m).unwrap();
    let window = &m.samples[m.samples.len() / 3..];
    let (r_rom, d_rom, f_rom, c_rom) = whirl_metrics(window);
    eprintln!(
        "backward whirl at {rpm} rpm, rubber-rubber: rig whirl/spin {r_rig:.4}, whirl/drive {d_rig:.3}, mean F_n {f_rig:.3} N, contact {c_rig:.2}; \
         exact3 whirl/spin {r_rom:.4}, whirl/drive {d_rom:.3}, mean F_n {f_rom:.3} N, contact {c_rom:.2}; rolling -d/(D-d) = {:.4}",
        -d / (dd - d)
    );
    assert!(c_rig > 0.99 && c_rom > 0.99, "not in sustained contact");
    assert!((r_rom / r_rig - 1.0).abs() < 0.05, "whirl ratio");
    assert!((f_rom / f_rig - 1.0).abs() < 0.05, "mean normal force");
}
