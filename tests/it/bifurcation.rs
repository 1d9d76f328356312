//! `drillsim continue` on `rom.exact3` against an independent closed form
//! (the synchronous whirl of the bent rod with its imbalance, off the
//! shell: the algebra of the steady rotation derived by hand here, not the
//! code's) and against brute force (the scenario's own runs end on the
//! branch where it is stable).

use drillsim::bifurcation::{continue_scenario, Request, Study};
use drillsim::continuation::branch::Settings;
use drillsim::run::load_text;
use drillsim::scenario::Scenario;
use std::path::Path;

fn shipped(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name);
    drillsim::run::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn with_speed(sc: &Scenario, rpm: f64) -> Scenario {
    let text = sc
        .text
        .replace("speed_rpm = 5.0", &format!("speed_rpm = {rpm:?}"));
    load_text(&text, "<with speed>", &sc.name).unwrap()
}

fn go(sc: Scenario, to: f64, max_points: usize) -> Study {
    let req = Request {
        scenario: sc,
        key: "drive.speed_rpm".into(),
        to,
        settings: Settings {
            max_points,
            ..Settings::default()
        },
    };
    drillsim::bifurcation::problem::check(&req).unwrap();
    continue_scenario(&req, &mut |_, _| {}).unwrap()
}

/// The steady rotation at drive speed `omega` of the disc on the bent rod
/// (rest point at `rho0` turning with the stator, stiffnesses `k_r`, `k_t`
/// along and across it), the imbalance `m_b e` at the twist angle `tau`
/// from the rest direction, torsion `k_tor`, no damping. In the frame
/// turning with the drive the disc sits at `P = (rho0 + a, b)`:
/// `(k_r a, k_t b) = omega^2 (m_t P + m_b e u(tau))` (the spring holds the
/// centripetal load of both masses) and
/// `k_tor tau = -m_b e omega^2 (P_x sin tau - P_y cos tau)` (the
/// imbalance's centripetal force has no moment about the disc's centre
/// but what the twist holds). Newton from the imbalance pointing out.
/// Returns `|P|`.
fn synchronous_rho(p: &drillsim::model::params::RomParams, omega: f64) -> f64 {
    let m_t = p.m + p.m_b;
    let w2 = omega * omega;
    let me = p.m_b * p.e;
    let mut z = [0.0f64, 0.0, 0.0];
    for _ in 0..50 {
        let [a, b, tau] = z;
        let (px, py) = (p.rho0 + a, b);
        let (s, c) = tau.sin_cos();
        let r = [
            p.k_r * a - w2 * (m_t * px + me * c),
            p.k_t * b - w2 * (m_t * py + me * s),
            p.k_tor * tau + me * w2 * (px * s - py * c),
        ];
        let j = nalgebra::Matrix3::new(
            p.k_r - w2 * m_t,
            0.0,
            w2 * me * s,
            0.0,
            p.k_t - w2 * m_t,
            -w2 * me * c,
            me * w2 * s,
            -me * w2 * c,
            p.k_tor + me * w2 * (px * c + py * s),
        );
        let dz = j.lu().solve(&nalgebra::Vector3::from(r)).unwrap();
        z = [z[0] - dz[0], z[1] - dz[1], z[2] - dz[2]];
        if dz.norm() < 1e-16 {
            break;
        }
    }
    (p.rho0 + z[0]).hypot(z[1])
}

/// The speed [rpm] at which the synchronous rotation touches the shell
/// (its `rho` equals the clearance), by bisection of the closed form.
fn grazing_rpm(p: &drillsim::model::params::RomParams, lo: f64, hi: f64) -> f64 {
    let f = |rpm: f64| synchronous_rho(p, rpm * std::f64::consts::TAU / 60.0) - p.clearance();
    let (mut lo, mut hi) = (lo, hi);
    assert!(f(lo) < 0.0 && f(hi) > 0.0, "no grazing in {lo}..{hi} rpm");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn the_off_wall_whirl_grazes_the_shell_where_the_closed_form_says() {
    let sc = shipped("continue-exact3-centred.toml");
    let p = sc.params;
    let study = go(sc, 30.0, 200);
    // Every point of the branch off the wall lies on the closed form.
    let off: Vec<_> = study.rows.iter().filter(|r| r.label == "centred").collect();
    assert!(off.len() >= 5, "{} points off the wall", off.len());
    for r in &off {
        let want = synchronous_rho(&p, r.param * std::f64::consts::TAU / 60.0);
        let err = (r.stats.rho_max - want).abs() / want;
        assert!(
            err < 1e-7,
            "rho at {} rpm: {} vs closed form {want} ({err:.1e})",
            r.param,
            r.stats.rho_max
        );
        assert_eq!(r.kind, "equilibrium");
    }
    let gr = study
        .special
        .iter()
        .find(|s| s.kind == "GR")
        .unwrap_or_else(|| panic!("no grazing found: {:?}", study.special));
    let want = grazing_rpm(&p, 5.0, gr.param + 5.0);
    assert!(
        (gr.param - want).abs() < 1e-6 * want,
        "grazing at {} rpm, closed form {want} rpm",
        gr.param
    );
}

#[test]
fn the_off_wall_branch_is_where_the_scenarios_own_runs_end() {
    let sc = shipped("continue-exact3-centred.toml");
    let study = go(sc.clone(), 30.0, 200);
    let gr = study.special.iter().find(|s| s.kind == "GR").unwrap().param;
    // Brute force at three speeds between the start and the grazing: the
    // run from the shipped start ends on the branch, and the branch says
    // it is stable there.
    for frac in [0.3, 0.6, 0.9] {
        let rpm = 5.0 + frac * (gr - 5.0);
        let near = study
            .rows
            .iter()
            .filter(|r| r.label == "centred")
            .min_by(|a, b| {
                (a.param - rpm)
                    .abs()
                    .partial_cmp(&(b.param - rpm).abs())
                    .unwrap()
            })
            .unwrap();
        let run = with_speed(&sc, near.param);
        let mut last = drillsim::record::Memory::default();
        drillsim::run::run_into(&run, &mut last).unwrap();
        let end = last.samples.last().unwrap();
        assert!(near.stable, "{} rpm: the branch is unstable", near.param);
        assert!(
            (end.rho - near.stats.rho_max).abs() < 1e-6,
            "{} rpm: the run ends at rho {} m, the branch says {} m",
            near.param,
            end.rho,
            near.stats.rho_max
        );
    }
}
