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

/// The branch's first grazing is at the closed form's speed (1e-6).
fn assert_grazes_where_the_closed_form_says(study: &Study, p: &drillsim::model::params::RomParams) {
    let gr = study
        .special
        .iter()
        .find(|s| s.kind == "GR")
        .unwrap_or_else(|| panic!("no grazing found: {:?}", study.special));
    let want = grazing_rpm(p, 5.0, gr.param + 5.0);
    assert!(
        (gr.param - want).abs() < 1e-6 * want,
        "grazing at {} rpm, closed form {want} rpm",
        gr.param
    );
}

/// The row of `rows` nearest in speed to `rpm`.
fn nearest<'a>(
    rows: impl Iterator<Item = &'a drillsim::bifurcation::BranchRow>,
    rpm: f64,
) -> &'a drillsim::bifurcation::BranchRow {
    rows.min_by(|a, b| (a.param - rpm).abs().total_cmp(&(b.param - rpm).abs()))
        .expect("a branch with points")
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
    assert_grazes_where_the_closed_form_says(&study, &p);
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
        let near = nearest(study.rows.iter().filter(|r| r.label == "centred"), rpm);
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

/// The rolling backward whirl (`scenarios/continue-exact3-backward-whirl.toml`,
/// the run at 150 rpm ends on it), continued down in speed: on every
/// sticking point the mean whirl rate is the rolling one, `-R / rho` of the
/// spin (kinematics, independent of the dynamics), and brute force agrees
/// with the multipliers: runs started on the orbit, kicked, return to it
/// where the branch says it is stable.
#[test]
fn the_rolling_branch_rolls_and_attracts_where_its_multipliers_say() {
    let sc = shipped("continue-exact3-backward-whirl.toml");
    let radius = sc.params.rotor_radius();
    let study = go(sc.clone(), 40.0, 400);
    let rolling: Vec<_> = study
        .rows
        .iter()
        .filter(|r| r.stats.stick_fraction == 1.0)
        .collect();
    assert!(
        rolling.len() > study.rows.len() / 2,
        "{} of {} points stick throughout",
        rolling.len(),
        study.rows.len()
    );
    for r in &rolling {
        let want = -radius / r.stats.rho_mean;
        // rho varies along the orbit by a few micrometres in 19.6 mm: the
        // mean of 1/rho and 1/(mean rho) differ by less than 1e-6.
        assert!(
            (r.stats.whirl_ratio - want).abs() < 1e-4 * want.abs(),
            "{} rpm: whirl ratio {} vs rolling {want}",
            r.param,
            r.stats.whirl_ratio
        );
        assert_eq!(r.label, "backward-whirl");
    }
    // Brute force at three speeds along the branch: a run-down from the
    // 150 rpm start in steps, each run started where the last ended (as a
    // sweep's chain does), ends on the branch (rho_max and the whirl ratio
    // over its last quarter within 1 %).
    let targets = [130.0, 90.0, 50.0];
    let mut state = sc.initial;
    for rpm in targets {
        let row = nearest(study.rows.iter(), rpm);
        let text = sc
            .text
            .replace("speed_rpm = 150.0", &format!("speed_rpm = {:?}", row.param));
        let run = load_text(&text, "<run-down>", "run-down")
            .unwrap()
            .starting_from(state);
        let mut mem = drillsim::record::Memory::default();
        drillsim::run::run_into(&run, &mut mem).unwrap();
        let tail = &mem.samples[mem.samples.len() * 3 / 4..];
        let rho_max = tail.iter().map(|s| s.rho).fold(0.0, f64::max);
        let turns = |s: &drillsim::record::Sample| s.whirl;
        let whirl = (turns(tail.last().unwrap()) - turns(&tail[0]))
            / (tail.last().unwrap().t - tail[0].t)
            / (row.param * std::f64::consts::TAU / 60.0);
        assert!(row.stable, "{} rpm: the branch is unstable", row.param);
        assert!(
            (rho_max - row.stats.rho_max).abs() < 0.01 * row.stats.rho_max,
            "{} rpm: the run's rho_max {rho_max} vs the branch's {}",
            row.param,
            row.stats.rho_max
        );
        assert!(
            (whirl - row.stats.whirl_ratio).abs() < 0.01 * row.stats.whirl_ratio.abs(),
            "{} rpm: the run's whirl ratio {whirl} vs the branch's {}",
            row.param,
            row.stats.whirl_ratio
        );
        state = drillsim::rom::PolarState::of_sample(mem.samples.last().unwrap());
    }
}

/// Brute force over a sweep: every run of
/// `scenarios/sweep-continue-exact3-backward-whirl.toml` (40-150 rpm, each
/// from the same start near the shell) ends on the stable rolling branch
/// continued from 150 rpm: its rho_max within 1 % of the branch's (linear
/// interpolation between the two nearest points) and its whirl ratio within
/// 1 %; so every stable state the continuation found there is reached by a
/// member, and no member is elsewhere.
#[test]
fn every_run_of_the_sweep_ends_on_the_stable_rolling_branch() {
    use drillsim::sweep::grid;
    let study = go(shipped("continue-exact3-backward-whirl.toml"), 40.0, 400);
    let base = shipped("sweep-continue-exact3-backward-whirl.toml");
    let g = grid::expand(&base).unwrap();
    let results = drillsim::sweep::run_in_memory(&g);
    assert_eq!(results.len(), 23);
    let mut rows: Vec<_> = study.rows.iter().collect();
    rows.sort_by(|a, b| a.param.total_cmp(&b.param));
    let at = |rpm: f64, f: &dyn Fn(&drillsim::bifurcation::BranchRow) -> f64| {
        let i = rows
            .partition_point(|r| r.param < rpm)
            .clamp(1, rows.len() - 1);
        let (a, b) = (rows[i - 1], rows[i]);
        let s = (rpm - a.param) / (b.param - a.param);
        assert!(
            a.stable && b.stable,
            "{rpm} rpm: the branch is unstable there"
        );
        f(a) + s * (f(b) - f(a))
    };
    for r in &results {
        let rpm = match r.values[0] {
            drillsim::scenario::AxisValue::Number(x) => x,
            _ => unreachable!(),
        };
        let m = r.metrics.as_ref().expect("a completed run");
        let rho = at(rpm, &|b| b.stats.rho_max);
        let whirl = at(rpm, &|b| b.stats.whirl_ratio);
        assert!(
            (m.rho_max - rho).abs() < 0.01 * rho,
            "{rpm} rpm: the run's rho_max {} vs the branch's {rho}",
            m.rho_max
        );
        assert!(
            (m.whirl_over_drive - whirl).abs() < 0.01 * whirl.abs(),
            "{rpm} rpm: the run's whirl ratio {} vs the branch's {whirl}",
            m.whirl_over_drive
        );
    }
}

/// The same off-wall branch on the dissertation's polar model `rom.liao3`
/// (another set of coordinates, its own energies): the same grazing speed,
/// the closed form's, to 1e-6.
#[test]
fn the_polar_model_grazes_where_the_closed_form_says_too() {
    let sc = shipped("continue-exact3-centred.toml");
    let text = sc
        .text
        .replace("model = \"rom.exact3\"", "model = \"rom.liao3\"");
    assert_ne!(text, sc.text);
    let polar = load_text(&text, "<liao3>", "continue-liao3-centred").unwrap();
    let p = polar.params;
    let study = go(polar, 30.0, 200);
    assert_grazes_where_the_closed_form_says(&study, &p);
}

/// Two-parameter continuation of the grazing point GR1 of the off-wall
/// branch in (drive speed, imbalance mass): every point of the curve is at
/// the speed where the closed form's steady rotation with that imbalance
/// touches the shell (1e-6), over 30 g down to 10 g and up to 60 g.
#[test]
fn the_grazing_point_continued_in_speed_and_imbalance_is_the_closed_forms_curve() {
    use drillsim::continuation::rom::Rotating;
    use drillsim::continuation::system::Hybrid;
    use drillsim::continuation::two_parameter::{continue_tangency, CurveSettings};
    use drillsim::model::drive::{rpm, Drive};
    use drillsim::rom::hybrid::Mode;
    use drillsim::rom::models::Cartesian;
    let sc = shipped("continue-exact3-centred.toml");
    let study = go(sc.clone(), 30.0, 200);
    let gr = study.special.iter().find(|s| s.kind == "GR").unwrap();
    let at = |speed: f64, m_b: f64| {
        let s = drillsim::sweep::grid::scenario_with(&sc, "rig.m_b", m_b).unwrap();
        let mut sys = drillsim::run::system(&s, Cartesian { p: s.params });
        sys.drive = Drive::constant_speed(rpm(speed));
        Rotating::new(sys).unwrap()
    };
    let probe = at(gr.param, 0.03);
    let guard = (0..8)
        .find(|&i| probe.guard_name(Mode::Free, i) == "contact onset")
        .expect("the free mode's contact guard");
    for (up, lo, hi) in [(false, 0.01, 0.03), (true, 0.03, 0.06)] {
        let curve = continue_tangency(
            at,
            Mode::Free,
            guard,
            &gr.state,
            (gr.param, 0.03),
            up,
            &CurveSettings {
                ds: 0.05,
                max_points: 100,
                p2_range: (lo, hi),
                tol: 1e-10,
                scales: (10.0, 0.03),
            },
        );
        assert!(
            curve.points.len() >= 5,
            "{} points: {}",
            curve.points.len(),
            curve.end
        );
        let last = curve.points.last().unwrap().p2;
        assert!(
            last <= lo || last >= hi,
            "stopped at m_b = {last}: {}",
            curve.end
        );
        for pt in &curve.points {
            let mut p = sc.params;
            p.m_b = pt.p2;
            let want = grazing_rpm(&p, 1.0, 60.0);
            assert!(
                (pt.p1 - want).abs() < 1e-6 * want,
                "m_b {}: grazing at {} rpm, closed form {want}",
                pt.p2,
                pt.p1
            );
        }
    }
}

/// `drillsim continue --param2` on the same scenario: the curve it writes
/// from GR1 in (drive speed, imbalance) up to 80 g is the closed form's.
#[test]
fn the_commands_two_parameter_curve_is_the_closed_forms() {
    let sc = shipped("continue-exact3-centred.toml");
    let req = Request {
        scenario: sc.clone(),
        key: "drive.speed_rpm".into(),
        to: 30.0,
        settings: Settings::default(),
    };
    let study = continue_scenario(&req, &mut |_, _| {}).unwrap();
    let curves =
        drillsim::bifurcation::curves::tangency_curves(&req, &study, "rig.m_b", 0.08).unwrap();
    assert_eq!(curves.len(), 1, "one grazing on the branch");
    let c = &curves[0];
    assert_eq!(c.guard, "contact onset");
    assert!(c.points.last().unwrap().1 >= 0.08, "{}", c.end);
    for &(speed, m_b) in &c.points {
        let mut p = sc.params;
        p.m_b = m_b;
        let want = grazing_rpm(&p, 1.0, 60.0);
        assert!(
            (speed - want).abs() < 1e-6 * want,
            "m_b {m_b}: {speed} rpm, closed form {want}"
        );
    }
}
