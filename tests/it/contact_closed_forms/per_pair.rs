//! Issue #27, item 4: the contact's restitution per friction pair
//! (`[contact] restitution_<pair>`, the pair's name with `_` for `-`): each
//! pair's key gives that pair's impacts the rebound ratio it names, against
//! the closed form of the no-tension spring-dashpot (the rebound speed is
//! `e` times the impact speed), in the reduced-order model (the normal
//! contact of a rotor without springs) and in the rig (its own loss at an
//! impact, from the rod's higher modes, times `e`); a pair without a key
//! keeps the rig's own loss.

/// Every pair's key, the aluminium pair's left out.
const KEYS: &str = "restitution_rubber_aluminium = 0.6\nrestitution_rubber_rubber = 0.45\n";

/// A rotor without springs of `pair` (with [`KEYS`]) thrown radially at
/// the wall at 0.2 m/s: the rebound over the impact speed.
fn rom_rebound(pair: &str) -> f64 {
    crate::mechanisms::thrown_rotor_rebound(&format!("law = \"switch\"\npair = \"{pair}\"\n{KEYS}"))
}

#[test]
fn each_pairs_restitution_gives_its_rebound_in_the_rom() {
    // Table 3.3's contact has no damper: the pair without a key rebounds
    // elastically.
    for (pair, e) in [
        ("rubber-aluminium", 0.6),
        ("rubber-rubber", 0.45),
        ("aluminium-aluminium", 1.0),
    ] {
        let r = rom_rebound(pair);
        eprintln!("{pair}: rebound ratio {r:.5} (closed form {e})");
        assert!((r - e).abs() < 2e-3, "{pair}: {r} against {e}");
    }
}

/// The calibrated rig's chain as the scenario with `pair` and [`KEYS`]
/// builds it.
fn rig_chain(pair: &str) -> drillsim::rig::chain::Chain {
    let urdf =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/lab-rig-calibrated.urdf");
    let text = format!(
        "schema = 1\nmodel = \"rapier\"\nduration = 1.0\n[rig]\nurdf = \"{}\"\n[contact]\nlaw = \"switch\"\npair = \"{pair}\"\n{KEYS}[drive]\nspeed_rpm = 0.0\n[rapier]\ndt = 1e-4\n",
        urdf.display()
    );
    let sc = drillsim::run::load_text(&text, "<test>", "test").unwrap_or_else(|e| panic!("{e}"));
    sc.rig.expect("a rig scenario").chain
}

#[test]
fn each_pairs_restitution_gives_its_rebound_on_the_rig() {
    let impact = |pair: &str| drillsim::reduce::impact_on(&rig_chain(pair), 1e-4, 0.2).restitution;
    // The pair without a key: the rig's own loss (no contact damper).
    let own = impact("aluminium-aluminium");
    let mut plain = rig_chain("aluminium-aluminium");
    plain.shell.restitution = None;
    plain.shell.damping = 0.0;
    assert_eq!(
        own,
        drillsim::reduce::impact_on(&plain, 1e-4, 0.2).restitution
    );
    for (pair, e) in [("rubber-aluminium", 0.6), ("rubber-rubber", 0.45)] {
        let r = impact(pair);
        eprintln!(
            "rig {pair}: {r:.4} = {:.4} x its own {own:.4} (e = {e})",
            r / own
        );
        assert!(
            (r / own - e).abs() < 0.02,
            "{pair}: {r} / {own} against {e}"
        );
    }
}
