//! The fuzz targets' bodies, shared by the `cargo fuzz` targets
//! (`fuzz/fuzz_targets/*.rs`, nightly, libFuzzer) and the seeded structured
//! fuzz tests that every `cargo test` runs (`tests/it/fuzz_inputs.rs`, stable).
//!
//! Each takes arbitrary bytes and asserts: no panic, and either `Ok` or a
//! well-formed error (it names the file, says a rule, and stays short).

#![allow(dead_code)]

use drillsim::scenario::{self, ScenarioError};
use drillsim::sweep::budget as grid_budget;
use drillsim::sweep::grid::{self, Grid};
use std::sync::OnceLock;

/// The file name the targets give their input.
pub const FILE: &str = "fuzz.toml";

fn well_formed_scenario_error(e: &ScenarioError, file: &str) {
    assert_eq!(e.file, file, "the error names the file: {e:?}");
    assert!(!e.rule.is_empty(), "the error says a rule: {e:?}");
    let shown = e.to_string();
    assert!(shown.starts_with(file), "{shown}");
    assert!(
        shown.len() < 4096,
        "a refusal stays short: {} bytes",
        shown.len()
    );
}

/// The scenario parser, `[sweep]` included: parse, and for a sweep expand
/// a grid of up to 64 points and estimate its output.
pub fn scenario(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match drillsim::run::load_text(text, FILE, "fuzz") {
        Err(e) => well_formed_scenario_error(&e, FILE),
        Ok(sc) => {
            let _ = sc.hash();
            let e = scenario::budget::estimate(&sc, sc.frame_rate, true, true);
            let _ = scenario::budget::check(&sc, &e, "the run");
            if let Some(spec) = &sc.sweep {
                let points: f64 = spec.axes.iter().map(|a| a.values.len() as f64).product();
                if points <= 64.0 {
                    match grid::expand(&sc) {
                        Err(e) => well_formed_scenario_error(&e, FILE),
                        Ok(g) => {
                            if let Some(ge) = grid_budget::estimate_grid(&g) {
                                let _ = grid_budget::check_grid(&sc, &g, &ge);
                            }
                        }
                    }
                }
            }
        }
    }
}

/// The URDF reader.
pub fn urdf(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match drillsim::rig::urdf::read_str(text, "fuzz.urdf") {
        Err(e) => {
            assert_eq!(e.file, "fuzz.urdf");
            assert!(!e.problem.is_empty(), "{e:?}");
            assert!(e.to_string().len() < 8192, "a refusal stays short");
        }
        Ok(chain) => {
            // What a scenario then derives from it.
            let p = chain.rom_params();
            let _ = p.clearance();
        }
    }
}

/// A small grid (rom.exact3, 2 speeds x 2 mu) and one of its point files, as
/// a sweep writes them.
pub fn small_grid() -> &'static (Grid, Vec<u8>) {
    static G: OnceLock<(Grid, Vec<u8>)> = OnceLock::new();
    G.get_or_init(|| {
        let text = "schema = 1\nname = \"fuzz\"\nmodel = \"rom.exact3\"\nduration = 2.0\n\
                    [rig]\ntable = \"table-3.3\"\n[contact]\nmu_s = 0.3\nmu_k = 0.3\n\
                    [drive]\nspeed_rpm = 50.0\n[initial]\nrho = 0.019\n[output]\ntransient = 0.5\n\
                    [sweep]\ndrive.speed_rpm = [40.0, 120.0]\ncontact.mu = [0.1, 0.5]\n";
        let sc =
            drillsim::run::load_text(text, "fuzz-grid.toml", "fuzz").expect("the fuzz grid parses");
        let g = grid::expand(&sc).expect("the fuzz grid expands");
        let r = drillsim::sweep::run_point(&g.points[0], None);
        let bytes = serde_json::to_vec(&r).expect("a point result serializes");
        (g, bytes)
    })
}

/// `merge`'s point-file reader, then the CSV outputs built from what it
/// accepts (with the other points as computed).
pub fn point_file(data: &[u8]) {
    let (g, good) = small_grid();
    let p = &g.points[0];
    let Some(r) = drillsim::sweep::point_from_bytes(data, p) else {
        return;
    };
    let good = drillsim::sweep::point_from_bytes(good, p).expect("the good point file reads");
    let mut results = vec![r];
    for q in &g.points[1..] {
        let mut other = good.clone();
        other.index = q.index;
        other.values = q.values.clone();
        other.chain = q.chain;
        results.push(other);
    }
    let base = base_of(g);
    let csv = drillsim::sweep::outputs::runs_csv(&base, g, &results);
    assert_eq!(csv.lines().count(), g.points.len() + 1, "one row per point");
    let _ = drillsim::sweep::outputs::poincare_csv(g, &results);
}

fn base_of(g: &Grid) -> scenario::Scenario {
    let mut sc = g.points[0].scenario.clone();
    sc.sweep = Some(g.spec.clone());
    sc
}

/// The nominal lab rig's file (the rig a spec's candidates are built on).
const LAB_RIG_TOML: &str = include_str!("../models/lab-rig-nominal.toml");

/// The calibration spec reader (`drillsim calibrate SPEC`): parse and check
/// a spec, then build its first and last candidate rigs on the nominal lab
/// rig (what a calibration does before any run).
pub fn calibration_spec(data: &[u8]) {
    use drillsim::calibrate::{candidate, spec::Spec};
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let file = std::path::Path::new("fuzz-spec.toml");
    match Spec::from_text(text, file) {
        Err(e) => {
            assert!(
                e.starts_with("fuzz-spec.toml"),
                "the error names the file: {e}"
            );
            assert!(e.len() < 4096, "a refusal stays short: {} bytes", e.len());
        }
        Ok(spec) => {
            // The name is a path component (it names the output folder and
            // the calibrated rig's files).
            assert!(drillsim::scenario::name::check(&spec.name).is_ok());
            let points = spec.points();
            assert!(!points.is_empty() && points.len() <= drillsim::calibrate::spec::MAX_POINTS);
            let base: toml::Value = toml::from_str(LAB_RIG_TOML).expect("the lab rig parses");
            for values in [points.first(), points.last()].into_iter().flatten() {
                if let Err(e) = candidate(&base, &spec, values) {
                    assert!(e.len() < 4096, "a refusal stays short: {} bytes", e.len());
                }
            }
        }
    }
}
