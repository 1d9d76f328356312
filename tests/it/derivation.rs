//! The equations of motion against independent derivations: the closed forms
//! against automatic differentiation of the energies, and the printed
//! equations of the dissertation (with their typos corrected) against both.

use drillsim::model::params::{TABLE_3_2, TABLE_3_3};
use drillsim::rom::ad;
use drillsim::rom::models::{Cartesian, TwoSection, TwoSectionVariant};
use drillsim::rom::{Eom, Lagrangian};

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64) / ((1u64 << 53) as f64)
}

fn damped(mut p: drillsim::model::params::RomParams) -> drillsim::model::params::RomParams {
    p.c_r = 0.3;
    p.c_t = 0.2;
    p.c_tor = 0.01;
    p
}

fn close(a: &Eom<4>, b: &Eom<4>, scale_m: f64, scale_f: f64) {
    for i in 0..4 {
        for j in 0..4 {
            assert!(
                (a.mass[i][j] - b.mass[i][j]).abs() <= 1e-12 * scale_m,
                "M[{i}][{j}] {} vs {}",
                a.mass[i][j],
                b.mass[i][j]
            );
        }
        assert!(
            (a.force[i] - b.force[i]).abs() <= 1e-10 * scale_f,
            "f[{i}] {} vs {}",
            a.force[i],
            b.force[i]
        );
    }
}

fn random_state(seed: &mut u64, rho_scale: f64) -> ([f64; 4], [f64; 4]) {
    let mut r = |a: f64| (lcg(seed) - 0.5) * 2.0 * a;
    (
        [rho_scale * (1.0 + r(0.9)), r(10.0), r(3.0), r(10.0)],
        [r(0.5), r(20.0), r(20.0), r(30.0)],
    )
}

#[test]
fn closed_forms_match_automatic_differentiation() {
    let mut seed = 11;
    for table in [TABLE_3_2, TABLE_3_3] {
        let p = damped(table.params);
        for variant in [TwoSectionVariant::Liao, TwoSectionVariant::Melakhessou] {
            let m = TwoSection { p, variant };
            for _ in 0..2000 {
                let (q, v) = random_state(&mut seed, p.rho0);
                let fast = m.equations_of_motion(&q, &v);
                let auto = ad::equations_of_motion(&m, &q, &v);
                let sf = auto.force.iter().fold(1e-3, |a: f64, x| a.max(x.abs()));
                close(&fast, &auto, p.i1 + p.m, sf);
                let g1 = m.contact_geometry(&q, &v);
                let g2 = ad::contact_geometry(&m, &q, &v);
                assert!(
                    (g1.slip - g2.slip).abs() < 1e-12
                        && (g1.slip_bias - g2.slip_bias).abs() < 1e-10
                );
            }
        }
        let m = Cartesian { p };
        for _ in 0..2000 {
            let (mut q, v) = random_state(&mut seed, p.rho0);
            q[1] = q[0] * (lcg(&mut seed) - 0.5);
            let fast = m.equations_of_motion(&q, &v);
            let auto = ad::equations_of_motion(&m, &q, &v);
            let sf = auto.force.iter().fold(1e-3, |a: f64, x| a.max(x.abs()));
            close(&fast, &auto, p.i1 + p.m, sf);
            geometry_close(
                &m.contact_geometry(&q, &v),
                &ad::contact_geometry(&m, &q, &v),
            );
        }
    }
}

/// Closed-form contact geometry against the automatic derivation, relative to
/// the size of each quantity.
fn geometry_close(a: &drillsim::rom::ContactGeometry<4>, b: &drillsim::rom::ContactGeometry<4>) {
    let near = |x: f64, y: f64, what: &str| {
        assert!(
            (x - y).abs() <= 1e-12 * (1.0 + y.abs()),
            "{what}: closed form {x} vs automatic {y}"
        );
    };
    near(a.rho, b.rho, "rho");
    near(a.rho_dot, b.rho_dot, "rho_dot");
    near(a.slip, b.slip, "slip");
    near(a.slip_bias, b.slip_bias, "slip_bias");
    for i in 0..4 {
        near(a.grad_rho[i], b.grad_rho[i], "grad_rho");
        near(a.slip_jacobian[i], b.slip_jacobian[i], "slip_jacobian");
    }
}

/// The printed modified model, eqs. 3.12-3.15 and the matrix 3.18, with the
/// typos corrected (`K_t rho phi^2` in 3.12, `K_t rho phi` in 3.14), written
/// out here independently of the crate's energies.
fn printed_residual(
    p: &drillsim::model::params::RomParams,
    q: &[f64; 4],
    v: &[f64; 4],
    a: &[f64; 4],
) -> [f64; 4] {
    let (mt, mb, e) = (p.m + p.m_b, p.m_b, p.e);
    let [rho, th, ph, al] = *q;
    let [rd, thd, phd, ald] = *v;
    let [rdd, thdd, phdd, aldd] = *a;
    let b = al - (th + ph);
    let w = thd + phd;
    let wd = thdd + phdd;
    [
        mt * rdd - mt * rho * w * w + p.k_r * (rho - p.rho0) + p.k_t * rho * ph * ph
            - e * mb * (aldd * b.sin() + ald * ald * b.cos()),
        p.i1 * thdd + mt * rho * rho * wd + 2.0 * mt * rho * rd * w
            - p.k_tor * (al - th)
            - e * mb * rho * (ald * ald * b.sin() - aldd * b.cos()),
        mt * rho * wd + 2.0 * mt * rd * w + p.k_t * rho * ph
            - e * mb * (ald * ald * b.sin() - aldd * b.cos()),
        (p.i2 + mb * e * e) * aldd
            + p.k_tor * (al - th)
            + e * mb
                * (-rdd * b.sin()
                    + rho * wd * b.cos()
                    + rho * w * w * b.sin()
                    + 2.0 * rd * w * b.cos()),
    ]
}

#[test]
fn derived_modified_model_satisfies_the_printed_equations() {
    let p = TABLE_3_3.params;
    let m = TwoSection {
        p,
        variant: TwoSectionVariant::Liao,
    };
    let mut seed = 5;
    for _ in 0..1000 {
        let (q, v) = random_state(&mut seed, p.rho0);
        let eom = ad::equations_of_motion(&m, &q, &v);
        // Solve M a = f for the derived accelerations.
        let a = drillsim::rom::dense::Lu::new(eom.mass).solve(&eom.force);
        let r = printed_residual(&p, &q, &v, &a);
        // The printed phi equation (3.14) is the Lagrange equation divided by rho.
        let scale = eom.force.iter().fold(1.0f64, |s, x| s.max(x.abs()));
        for (i, ri) in r.iter().enumerate() {
            let ri = if i == 2 { ri * q[0] } else { *ri };
            assert!(ri.abs() < 1e-9 * scale, "eq. {} residual {ri}", 12 + i);
        }
        // Matrix 3.18: row 3 printed divided by rho.
        let mm = eom.mass;
        let b = q[3] - q[1] - q[2];
        assert!((mm[2][3] / q[0] - p.m_b * p.e * b.cos()).abs() < 1e-12);
        assert!((mm[0][3] + p.m_b * p.e * b.sin()).abs() < 1e-12);
        assert!((mm[3][3] - (p.i2 + p.m_b * p.e * p.e)).abs() < 1e-15);
    }
}

#[test]
fn printed_radial_equation_as_printed_is_wrong() {
    // 3.12 prints K_t rho phidot^2 where the potential 1/2 K_t (rho phi)^2 gives K_t rho phi^2:
    // with phi' = 0 and phi != 0 the derived radial force contains -K_t rho phi^2.
    let p = TABLE_3_3.params;
    let m = TwoSection {
        p,
        variant: TwoSectionVariant::Liao,
    };
    let q = [p.rho0, 0.0, 0.5, 0.0];
    let v = [0.0; 4];
    let f = ad::equations_of_motion(&m, &q, &v).force;
    assert!((f[0] + p.k_t * p.rho0 * 0.25).abs() < 1e-12);
}

#[test]
fn exact_potential_agrees_with_the_dissertation_to_second_order() {
    let mut p = TABLE_3_3.params;
    p.k_t = p.k_r;
    let liao = TwoSection {
        p,
        variant: TwoSectionVariant::Liao,
    };
    let exact = Cartesian { p };
    // U_exact - U_liao must vanish faster than eps^2 (it is O(eps^3)).
    let diff = |eps: f64| {
        let (dr, phi) = (eps * p.rho0, eps);
        let polar = drillsim::rom::PolarState {
            rho: p.rho0 + dr,
            theta: 0.3,
            phi,
            ..Default::default()
        };
        let (ql, _) = liao.from_polar(&polar);
        let (qe, _) = exact.from_polar(&polar);
        (exact.potential_energy(&qe) - liao.potential_energy(&ql)).abs()
    };
    let ratio = diff(1e-3) / diff(1e-2);
    // third order: factor 1e-3 per decade
    assert!(ratio < 2e-3, "ratio {ratio}");
    let u2 = 0.5 * p.k_r * (1e-3 * p.rho0).powi(2);
    assert!(diff(1e-3) < 1e-2 * u2);
}
