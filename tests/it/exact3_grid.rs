//! Issue 7's checks of `rom.exact3` against the dissertation's model on the
//! Figs. 4.6-4.8 grid: no runaway on a representative subset of the grid
//! (backward-whirl cases included), and agreement with `rom.liao3` in small
//! motion without contact.

use drillsim::model::contact::ContactState;
use drillsim::record::{Memory, Outcome};
use drillsim::run::load_text as parse;
use drillsim::run::run_into;
use drillsim::scenario::Scenario;

fn scenario(text: &str) -> Scenario {
    parse(text, "<test>", "test").unwrap_or_else(|e| panic!("{e}"))
}

/// 9 panels (m_b = 0.01/0.03/0.08 kg x mu = 0.1/0.3/0.7) x 4 speeds, 60 s
/// each: 90, 130 and 150 rpm are in the band where the runs are bumping and
/// whirling hardest (and where a runaway check before event location used to
/// stop runs), 200 rpm is backward whirl in most panels.
#[test]
fn exact3_never_runs_away_on_a_subset_of_the_figs_4_6_to_4_8_grid() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/sweep-figs-4.6-4.8-exact3.toml"
    );
    let full = std::fs::read_to_string(path).unwrap();
    let range = "drive.speed_rpm = { from = 10.0, to = 200.0, step = 5.0 }";
    assert!(
        full.contains(range),
        "the shipped grid changed; update this test"
    );
    let text = full.replace(range, "drive.speed_rpm = [90.0, 130.0, 150.0, 200.0]");
    let sc = parse(&text, path, "subset").unwrap_or_else(|e| panic!("{e}"));
    let out = std::env::temp_dir().join(format!("drillsim-exact3-grid-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let opts = drillsim::sweep::Options {
        out: out.clone(),
        threads: 0,
        shard: drillsim::sweep::grid::Shard::ALL,
        progress: drillsim::progress::Mode::Off,
    };
    let r = drillsim::sweep::sweep(&sc, &opts).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(r.points, 36);
    let runs = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    assert_eq!(
        (r.diverged, r.failed),
        (0, 0),
        "rom.exact3 ran away:\n{}",
        runs.lines()
            .filter(|l| !l.contains(",completed,"))
            .collect::<Vec<_>>()
            .join("\n")
    );
    let backward = runs
        .lines()
        .filter(|l| l.contains("backward-whirl"))
        .count();
    assert!(
        backward >= 9,
        "the subset must hold backward whirl: {backward} runs"
    );
}

/// Small motion without contact about the no-contact equilibrium (rho0,
/// phi = 0), K_t = K_r (Table 3.3 has both 27.2 N/m), no imbalance, the
/// stator held (0 rpm, as in the linearization test: under a turning drive
/// the equilibrium moves out by m rho0 w^2 / K_r and there the two models'
/// tangential stiffnesses differ at first order, K_t rho^2 vs K_r rho rho0).
/// Start 0.1 mm out and at phi = 0.002 rad. The potentials agree to second
/// order, so the records agree to within 1%, measured as the largest
/// |rho_exact - rho_liao| over 20 s relative to the peak-to-peak oscillation
/// of rho_liao, and the same for phi.
#[test]
fn exact3_and_liao3_agree_in_small_motion_without_contact() {
    let text = |model: &str| {
        format!(
            "schema = 1\nmodel = \"{model}\"\nduration = 20.0\n[rig]\ntable = \"table-3.3\"\nm_b = 0.0\n[contact]\nmu_s = 0.3\nmu_k = 0.3\n[drive]\nspeed_rpm = 0.0\n[initial]\nrho = 0.0191\nphi = 0.002\n[output]\nsample_rate = 200.0\n"
        )
    };
    let run = |m: &str| {
        let mut mem = Memory::default();
        let r = run_into(&scenario(&text(m)), &mut mem).unwrap();
        assert_eq!(r.outcome, Outcome::Completed);
        mem.samples
    };
    let (l, e) = (run("rom.liao3"), run("rom.exact3"));
    assert_eq!(l.len(), e.len());
    for s in l.iter().chain(&e) {
        assert!(
            s.phi.abs() < 0.01,
            "small motion: phi = {} at {}",
            s.phi,
            s.t
        );
        assert!(
            (s.rho - 0.019).abs() < 1e-3,
            "small motion: rho = {}",
            s.rho
        );
        assert_eq!(s.state, ContactState::Free);
    }
    let p2p = |f: &dyn Fn(&drillsim::record::Sample) -> f64| {
        let (lo, hi) = l
            .iter()
            .map(f)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            });
        hi - lo
    };
    let rho_amp = p2p(&|s| s.rho);
    let phi_amp = p2p(&|s| s.phi);
    assert!(
        rho_amp > 1e-4 && phi_amp > 1e-3,
        "the motion must oscillate"
    );
    let drho = l
        .iter()
        .zip(&e)
        .map(|(a, b)| (a.rho - b.rho).abs())
        .fold(0.0, f64::max);
    let dphi = l
        .iter()
        .zip(&e)
        .map(|(a, b)| (a.phi - b.phi).abs())
        .fold(0.0, f64::max);
    eprintln!("rho: max diff {drho:e} m of p2p {rho_amp:e} m; phi: {dphi:e} of {phi_amp:e} rad");
    assert!(drho <= 0.01 * rho_amp, "rho: {drho:e} vs 1% of {rho_amp:e}");
    assert!(dphi <= 0.01 * phi_amp, "phi: {dphi:e} vs 1% of {phi_amp:e}");
}
