//! (a) Oblique impacts on the flat wall against Routh's rigid-body impact.

use super::*;

/// The rigid-body (Routh) impact of the free disc on the wall: the normal
/// through the centre of mass decouples the normal impulse from friction,
/// `P_n = m (1 + e) v_n`; the tangential impulse is `mu P_n` against the
/// slip unless the slip stops first (`m_t |s| < mu P_n`), then `m_t |s|`.
/// Returns the motion after the impact and (P_n, P_t) (impulses on the
/// disc, P_n towards the axis, P_t along the tangent).
fn routh(pre: Motion, e: f64, mu_k: f64) -> (Motion, f64, f64, bool) {
    let p_n = M * (1.0 + e) * pre.v_n;
    let s = pre.slip();
    let sliding = mu_k * p_n < m_t() * s.abs();
    let p_t = -s.signum() * (mu_k * p_n).min(m_t() * s.abs());
    (
        Motion {
            v_n: -e * pre.v_n,
            v_t: pre.v_t + p_t / M,
            spin: pre.spin + p_t * R / I_P,
        },
        p_n,
        p_t,
        sliding,
    )
}

/// One oblique impact on the flat wall in the rig: the disc starts 0.1 mm
/// short of the wall with `pre`; returns the motion just before and just
/// after the impact (the first free step after it).
fn rig_flat_impact(pre: Motion, e: f64, friction: FrictionLaw, dt: f64) -> (Motion, Motion) {
    let gap0 = 1e-4;
    let x0 = FLAT - R - gap0;
    let chain = disc_chain([x0, 0.0, 0.0], FLAT, e, Rotor::default());
    let mut sim = rig(&chain, friction, 0.0, rig_settings(dt));
    let n = Vector::X;
    set_motion(&mut sim, Vector::new(pre.v_n, pre.v_t, 0.0), pre.spin);
    let mut before = rig_motion(&sim, n);
    let mut touched = false;
    for _ in 0..((0.2 / dt) as usize) {
        let m = rig_motion(&sim, n);
        sim.step();
        let f = sim.contact_forces();
        if !touched && f.normal > 0.0 {
            touched = true;
            before = m;
        }
        if touched && f.normal == 0.0 && sim.rim().gap > 0.0 {
            return (before, rig_motion(&sim, n));
        }
    }
    panic!("no rebound");
}

/// The same impact in the reduced-order model.
fn rom_flat_impact(pre: Motion, e: f64, friction: FrictionLaw) -> (Motion, Motion) {
    let p = rom_params(FLAT, Rotor::default());
    let sys = rom_system(p, e, friction, 0.0);
    let x0 = p.clearance() - 1e-4;
    let y0 = Phase {
        q: [x0, 0.0, 0.0, 0.0],
        v: [pre.v_n, pre.v_t, 0.0, pre.spin],
    };
    let s = rom_run(&sys, y0, 0.03, 2e5);
    let first = s.iter().position(|s| s.f_n > 0.0).expect("contact");
    let last = first
        + s[first..]
            .iter()
            .position(|s| s.state == ContactState::Free)
            .unwrap();
    (rom_motion(&s[first - 1]), rom_motion(&s[last]))
}

struct ImpactCase {
    name: &'static str,
    pre: Motion,
    e: f64,
    mu_s: f64,
    mu_k: f64,
}

fn impact_cases() -> Vec<ImpactCase> {
    vec![
        ImpactCase {
            name: "grazing slide, e 0.5, mu 0.1",
            pre: Motion {
                v_n: 0.02,
                v_t: 1.0,
                spin: 0.0,
            },
            e: 0.5,
            mu_s: 0.12,
            mu_k: 0.1,
        },
        ImpactCase {
            name: "steep slide, e 0.9, mu 0.3",
            pre: Motion {
                v_n: 0.1,
                v_t: 0.2,
                spin: 0.0,
            },
            e: 0.9,
            mu_s: 0.36,
            mu_k: 0.3,
        },
        ImpactCase {
            name: "back-spin slide, e 0.5, mu 0.3",
            pre: Motion {
                v_n: 0.05,
                v_t: 0.5,
                spin: -10.0,
            },
            e: 0.5,
            mu_s: 0.36,
            mu_k: 0.3,
        },
        ImpactCase {
            name: "stick during impact, e 0.5, mu 0.9",
            pre: Motion {
                v_n: 0.1,
                v_t: 0.5,
                spin: -4.0,
            },
            e: 0.5,
            mu_s: 1.08,
            mu_k: 0.9,
        },
        ImpactCase {
            name: "stick, rolling in, e 0.7, mu 0.3",
            pre: Motion {
                v_n: 0.05,
                v_t: 0.3,
                spin: -0.3 / R,
            },
            e: 0.7,
            mu_s: 0.36,
            mu_k: 0.3,
        },
    ]
}

/// The errors of one impact against Routh's: normal impulse (relative),
/// tangential impulse and spin change relative to their scales in sliding
/// (`mu P_n` and `mu P_n R / I_p`: the rolling-in case has none to be
/// relative to), rebound angle (deg).
fn impact_errors(pre: Motion, post: Motion, e: f64, mu_k: f64) -> [f64; 4] {
    let (want, p_n, p_t, _) = routh(pre, e, mu_k);
    let got_pn = M * (pre.v_n - post.v_n);
    let got_pt = M * (post.v_t - pre.v_t);
    let angle = |m: Motion| (m.v_t / -m.v_n).atan().to_degrees();
    let scale = mu_k * p_n;
    [
        rel(got_pn, p_n),
        (got_pt - p_t) / scale,
        angle(post) - angle(want),
        ((post.spin - pre.spin) - (want.spin - pre.spin)) / (scale * R / I_P),
    ]
}

/// The largest change of Routh's rebound angle (deg) when the normal
/// impulse moves by `tol` of itself and the tangential one by `tol` of
/// `mu P_n`.
fn angle_bound(pre: Motion, e: f64, mu_k: f64, tol: f64) -> f64 {
    let (want, p_n, _, _) = routh(pre, e, mu_k);
    let angle = |v_n: f64, v_t: f64| (v_t / -v_n).atan().to_degrees();
    let a0 = angle(want.v_n, want.v_t);
    let mut worst: f64 = 0.0;
    for (sn, st) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
        let v_n = want.v_n - sn * tol * p_n / M;
        let v_t = want.v_t + st * tol * mu_k * p_n / M;
        worst = worst.max((angle(v_n, v_t) - a0).abs());
    }
    worst
}

#[test]
fn an_oblique_impact_on_a_flat_wall_gives_routhss_impulses() {
    for c in impact_cases() {
        let (_, p_n, p_t, sliding) = routh(c.pre, c.e, c.mu_k);
        eprintln!(
            "{}: Routh P_n {:.5e} N s, P_t {:.5e} N s ({})",
            c.name,
            p_n,
            p_t,
            if sliding {
                "slides throughout"
            } else {
                "sticks"
            }
        );
        let (pre, post) = rom_flat_impact(c.pre, c.e, switch(c.mu_s, c.mu_k));
        let err = impact_errors(pre, post, c.e, c.mu_k);
        eprintln!(
            "  rom.exact3: P_n {:+.3e}, P_t {:+.3e}, rebound angle {:+.4} deg, spin change {:+.3e}",
            err[0], err[1], err[2], err[3]
        );
        // The ROM locates the contact's start and end and integrates to
        // 1e-11; the flat wall's curvature (2e-4 on the slowest impact) is
        // what is left, well inside 1e-3.
        assert!(
            err[0].abs() < 1e-3 && err[1].abs() < 1e-3 && err[3].abs() < 1e-3,
            "{err:?}"
        );
        assert!(
            err[2].abs() < angle_bound(c.pre, c.e, c.mu_k, 1e-3),
            "{err:?}"
        );
        for dt in [5e-5, 1e-4, 2e-4] {
            let (pre, post) = rig_flat_impact(c.pre, c.e, switch(c.mu_s, c.mu_k), dt);
            let err = impact_errors(pre, post, c.e, c.mu_k);
            // A fixed step resolves the contact's start and end to a step:
            // an impulse error of order dt / T_c, T_c = pi sqrt(m / K_p) =
            // 5.1 ms the contact's duration (1e-2 / 2e-2 / 4e-2 at 5e-5 /
            // 1e-4 / 2e-4); the angle's bound is what that moves it by.
            let tol = dt / (PI * (M / K_P).sqrt());
            let bound = angle_bound(c.pre, c.e, c.mu_k, tol);
            eprintln!(
                "  rapier dt {dt:e}: P_n {:+.3e}, P_t {:+.3e}, rebound angle {:+.4} deg (bound {bound:.3}), spin change {:+.3e}",
                err[0], err[1], err[2], err[3]
            );
            assert!(
                err[0].abs() < tol && err[1].abs() < tol && err[3].abs() < tol,
                "{err:?}"
            );
            assert!(err[2].abs() < bound, "{err:?}");
        }
    }
}
