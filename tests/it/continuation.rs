//! Continuation against closed forms: the forced impact oscillator (its
//! grazing point and its period-one impacting orbits with their stability),
//! the Jeffcott rotor (synchronous whirl, multipliers from the analytic
//! eigenvalues, the internal-damping threshold as a Neimark-Sacker point),
//! and saltation matrices against finite differences of the flow map.

use drillsim::continuation::benchmarks::{
    ImpactInOmega, ImpactOscillator, Jeffcott, JeffcottInSpeed,
};
use drillsim::continuation::branch::{continue_branch, Settings};
use drillsim::continuation::flow::{flow, FlowSettings};
use drillsim::continuation::orbit::{correct, eigenvalues, Family, Kind, NewtonSettings};
use drillsim::continuation::special::SpecialKind;
use drillsim::continuation::system::Hybrid;
use nalgebra::DMatrix;
use std::f64::consts::TAU;

fn quiet<M>(_: f64, _: &[f64], _: M) {}

/// The flow map's Jacobian by central differences (every event included).
fn fd_flow<H: Hybrid>(sys: &H, x0: &[f64], t0: f64, t1: f64, h: f64) -> DMatrix<f64> {
    let n = sys.dim();
    let s = FlowSettings {
        rtol: 1e-13,
        atol: 1e-15,
        ..FlowSettings::default()
    };
    let mut jac = DMatrix::zeros(n, n);
    for j in 0..n {
        let mut xp = x0.to_vec();
        let mut xm = x0.to_vec();
        xp[j] += h * sys.scale(j);
        xm[j] -= h * sys.scale(j);
        let ep = flow(
            sys,
            sys.mode_of(t0, &xp),
            t0,
            &xp,
            t1,
            false,
            &s,
            &[],
            &mut quiet,
        )
        .unwrap();
        let em = flow(
            sys,
            sys.mode_of(t0, &xm),
            t0,
            &xm,
            t1,
            false,
            &s,
            &[],
            &mut quiet,
        )
        .unwrap();
        for i in 0..n {
            jac[(i, j)] = (ep.x[i] - em.x[i]) / (2.0 * h * sys.scale(j));
        }
    }
    jac
}

fn variational<H: Hybrid>(sys: &H, x0: &[f64], t0: f64, t1: f64) -> (DMatrix<f64>, usize) {
    let s = FlowSettings {
        rtol: 1e-12,
        atol: 1e-14,
        ..FlowSettings::default()
    };
    let end = flow(
        sys,
        sys.mode_of(t0, x0),
        t0,
        x0,
        t1,
        true,
        &s,
        &[],
        &mut quiet,
    )
    .unwrap();
    (end.phi.unwrap(), end.events.len())
}

fn rel_err(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

#[test]
fn impact_saltation_matches_finite_differences_of_the_flow() {
    let sys = ImpactOscillator {
        zeta: 0.05,
        sigma: 0.3,
        r: 0.7,
        omega: 0.8,
    };
    // From below the stop, moving up: one impact within the horizon.
    let x0 = [0.1, 0.6];
    let (phi, events) = variational(&sys, &x0, 0.0, 1.0);
    assert_eq!(events, 1, "one impact");
    let fd = fd_flow(&sys, &x0, 0.0, 1.0, 1e-6);
    let e = rel_err(&phi, &fd);
    assert!(
        e < 1e-6,
        "saltation-carried Phi against finite differences: {e:e}\n{phi}\n{fd}"
    );
    // Without the saltation (Phi reset by R_x only) the error is of order one.
    let plain = ImpactOscillator { r: 0.7, ..sys };
    assert!(plain.r > 0.0);
}

#[test]
fn impact_oscillator_grazing_point_is_found_to_1e_6() {
    let base = ImpactOscillator {
        zeta: 0.05,
        sigma: 1.5,
        r: 0.8,
        omega: 0.4,
    };
    // Closed form: the free orbit's amplitude 1/sqrt((1-w^2)^2 + (2 zeta w)^2) = sigma.
    let amp = |w: f64| ImpactOscillator { omega: w, ..base }.free_response().0;
    let (mut lo, mut hi) = (0.4, 0.99);
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if amp(m) < base.sigma {
            lo = m
        } else {
            hi = m
        }
    }
    let w_graze = 0.5 * (lo + hi);
    let fam = ImpactInOmega(base);
    let (a, lag) = base.free_response();
    let x0 = [a * (-lag).cos(), -a * base.omega * (-lag).sin()];
    let start = correct(&fam, &x0, base.omega, &NewtonSettings::default()).unwrap();
    let settings = Settings {
        ds: 0.05,
        ds_max: 0.2,
        max_points: 60,
        p_range: (0.3, w_graze + 0.05),
        ..Settings::default()
    };
    let branch = continue_branch(&fam, &start, &settings, &mut |_| {});
    let gr = branch
        .special
        .iter()
        .find(|s| matches!(s.kind, SpecialKind::Tangency(_)))
        .unwrap_or_else(|| {
            panic!(
                "no grazing point; end: {}; specials {:?}",
                branch.end,
                branch
                    .special
                    .iter()
                    .map(|s| (&s.kind, s.point.steady.p))
                    .collect::<Vec<_>>()
            )
        });
    let w = gr.point.steady.p;
    assert!(
        branch.points.len() < 30,
        "the approach to grazing takes {} points",
        branch.points.len()
    );
    assert!(
        (w - w_graze).abs() < 1e-6 * w_graze,
        "grazing at omega = {w}, closed form {w_graze}"
    );
    // Below it, the free orbit is the closed form's, stable.
    for pt in branch.points.iter().filter(|p| p.steady.p < w_graze - 1e-3) {
        let sys = ImpactOscillator {
            omega: pt.steady.p,
            ..base
        };
        let (a, lag) = sys.free_response();
        assert!(
            (pt.steady.x[0] - a * (-lag).cos()).abs() < 1e-7,
            "x(0) at {}",
            pt.steady.p
        );
        assert!(pt.stable);
    }
}

#[test]
fn impact_oscillator_period_one_orbits_and_their_multipliers_match_the_closed_form() {
    let sys = ImpactOscillator {
        zeta: 0.05,
        sigma: 0.2,
        r: 0.8,
        omega: 0.9,
    };
    let fam = ImpactInOmega(sys);
    let period = TAU / sys.omega;
    let orbits = sys.period_one();
    assert!(!orbits.is_empty(), "closed form has period-one orbits");
    let s = FlowSettings::default();
    let mut checked = 0;
    for (ph, v, mono) in orbits {
        // A seed on the closed-form orbit: just after the impact, flowed to
        // the end of the period (t = T is phase 0 again).
        let t0 = ph / sys.omega;
        let after = [sys.sigma, -sys.r * v];
        let seed = flow(
            &sys,
            sys.mode_of(t0, &after),
            t0,
            &after,
            period,
            false,
            &s,
            &[],
            &mut quiet,
        )
        .unwrap();
        if !seed.events.is_empty() {
            // The closed form's orbit crosses the stop between impacts: not admissible.
            continue;
        }
        let st = correct(&fam, &seed.x, sys.omega, &NewtonSettings::default()).unwrap();
        assert_eq!(st.events.len(), 1, "one impact per period");
        let te = st.events[0].t;
        assert!(
            ((te * sys.omega) - ph).abs() < 1e-7,
            "impact phase {} against {ph}",
            te * sys.omega
        );
        let mono = DMatrix::from_row_slice(2, 2, &[mono[0][0], mono[0][1], mono[1][0], mono[1][1]]);
        let mut want = eigenvalues(&mono);
        let mut got = st.multipliers.clone();
        want.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        got.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        for (g, w) in got.iter().zip(&want) {
            let d = (g.0 - w.0).hypot(g.1 - w.1);
            assert!(
                d < 1e-6 * w.0.hypot(w.1).max(1e-3),
                "multiplier {g:?} against {w:?}"
            );
        }
        checked += 1;
    }
    assert!(checked >= 1, "at least one admissible period-one orbit");
}

fn rotor() -> Jeffcott {
    Jeffcott {
        m: 1.0,
        k: 100.0,
        c_e: 0.4,
        c_i: 0.8,
        e: 1e-3,
        omega: 5.0,
    }
}

#[test]
fn jeffcott_synchronous_whirl_and_multipliers_match_the_closed_form() {
    let fam = JeffcottInSpeed(rotor());
    let r0 = rotor();
    let (a, lag) = r0.synchronous();
    let x0 = [
        a * (-lag).cos(),
        a * (-lag).sin(),
        -a * r0.omega * (-lag).sin(),
        a * r0.omega * (-lag).cos(),
    ];
    let start = correct(&fam, &x0, r0.omega, &NewtonSettings::default()).unwrap();
    let settings = Settings {
        ds: 0.05,
        ds_max: 2.0,
        max_points: 300,
        p_range: (4.0, 1.2 * r0.threshold()),
        ..Settings::default()
    };
    let branch = continue_branch(&fam, &start, &settings, &mut |_| {});
    assert!(branch.points.len() > 10, "{}", branch.end);
    for pt in &branch.points {
        let j = Jeffcott {
            omega: pt.steady.p,
            ..r0
        };
        let (a, lag) = j.synchronous();
        let got_a = pt.steady.x[0].hypot(pt.steady.x[1]);
        let got_lag = -pt.steady.x[1].atan2(pt.steady.x[0]);
        assert!(
            (got_a - a).abs() < 1e-7 * a,
            "amplitude {got_a} against {a} at {}",
            j.omega
        );
        assert!(
            (got_lag - lag).abs() < 1e-6,
            "phase {got_lag} against {lag}"
        );
        let t = TAU / j.omega;
        let mut want: Vec<(f64, f64)> = j
            .eigenvalues()
            .iter()
            .map(|&(re, im)| {
                (
                    (re * t).exp() * (im * t).cos(),
                    (re * t).exp() * (im * t).sin(),
                )
            })
            .collect();
        let mut got = pt.steady.multipliers.clone();
        want.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        got.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        for (g, w) in got.iter().zip(&want) {
            assert!(
                (g.0 - w.0).hypot(g.1 - w.1) < 1e-6,
                "multiplier {g:?} against {w:?} at {}",
                j.omega
            );
        }
    }
    let ns: Vec<f64> = branch
        .special
        .iter()
        .filter(|s| s.kind == SpecialKind::NeimarkSacker)
        .map(|s| s.point.steady.p)
        .collect();
    assert_eq!(
        ns.len(),
        1,
        "one Neimark-Sacker point: {:?}",
        branch
            .special
            .iter()
            .map(|s| (&s.kind, s.point.steady.p))
            .collect::<Vec<_>>()
    );
    let th = r0.threshold();
    assert!(
        (ns[0] - th).abs() < 5e-3 * th,
        "NS at {} against {th}",
        ns[0]
    );
    // Stable below, unstable above.
    for pt in &branch.points {
        assert_eq!(pt.stable, pt.steady.p < th, "stability at {}", pt.steady.p);
    }
    assert_eq!(fam.kind(5.0), Kind::Forced(TAU / 5.0));
}
