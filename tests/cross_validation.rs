//! The reduced-order models against the multibody rig, on a case where both
//! should agree: sustained backward whirl (rolling on the wall), with the
//! ROM's parameters identified from the rig (`drillsim reduce`).

use drillsim::rig::urdf::chain_of;
use drillsim::rig::Rig;

#[test]
fn backward_whirl_of_the_exact_rom_matches_the_rig() {
    let rig = Rig::lab();
    let chain = chain_of(&rig);
    let id = drillsim::reduce::identify(&chain);
    let (rig_m, rom_m) = drillsim::validate::cross::backward_whirl(&chain, &id, 73.8, 3.0);
    let (r_rig, d_rig, f_rig, c_rig) = (
        rig_m.over_spin,
        rig_m.over_drive,
        rig_m.normal_force,
        rig_m.contact,
    );
    let (r_rom, d_rom, f_rom, c_rom) = (
        rom_m.over_spin,
        rom_m.over_drive,
        rom_m.normal_force,
        rom_m.contact,
    );
    let d = rig.bottom_disc.diameter;
    let rolling = -d / (rig.shell.inner_diameter - d);
    eprintln!(
        "backward whirl at 73.8 rpm, rubber-rubber: rig whirl/spin {r_rig:.4}, whirl/drive {d_rig:.3}, mean F_n {f_rig:.3} N, contact {c_rig:.2}; \
         exact3 whirl/spin {r_rom:.4}, whirl/drive {d_rom:.3}, mean F_n {f_rom:.3} N, contact {c_rom:.2}; rolling -d/(D-d) = {rolling:.4}"
    );
    assert!(c_rig > 0.99 && c_rom > 0.99, "not in sustained contact");
    // Both roll: the ratio is kinematic, within 1 % of -d/(D-d).
    assert!((r_rig / rolling - 1.0).abs() < 0.01 && (r_rom / rolling - 1.0).abs() < 0.01);
    // Issue 7: within 5 %.
    assert!((r_rom / r_rig - 1.0).abs() < 0.05, "whirl ratio");
    assert!((f_rom / f_rig - 1.0).abs() < 0.05, "mean normal force");
}
