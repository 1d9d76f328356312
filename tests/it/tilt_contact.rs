//! The tilting-disc model's contact (`rom.tilt6` / `rom.tilt5`, issue #28
//! item 1) against independent results: the edge contact point of a tilted
//! disc in a cylinder (brute force over the rim, and the small-tilt closed
//! form), the contact point's slip velocity (a finite difference of the
//! rigid disc's motion), the closed forms of the contact geometry and the
//! mass matrix against the automatic derivation, a run from a scenario,
//! stick and rolling, and energy conservation through impacts
//! (`tests/it/tilt.rs` has the dynamics and statics).

use drillsim::model::params::TABLE_3_3;
use drillsim::record::{Memory, Outcome};
use drillsim::rig::Rig;
use drillsim::rom::rim::farthest_rim_point;
use drillsim::rom::tilt::TiltingDisc;
use drillsim::rom::Lagrangian;

/// The lab rig's lumped parameters (`tests/it/tilt.rs`).
use crate::tilt::lab;

/// Issue #28: the rim's edge contact point against the geometry of a
/// tilted disc in a cylinder, over 200 random discs (centre up to 25 mm off
/// the axis, tilts up to 0.05 rad about x and y). The model's point (Newton
/// on the rim angle) is the brute-force maximum to 1e-12 m in distance and
/// 1e-7 m in position (the maximum is flat: a 1e-13 rad bracket leaves
/// ~1e-8 m); the small-tilt closed form (the centre's radial direction
/// projected into the disc plane, `|d| + R sqrt(1 - (e_r . n)^2)`, `d = c +
/// zeta n`) is within twice its leading error `R^2 psi^4 / (8 |d|)` of it
/// (`docs/equations.md`; the expansion needs `|d| >> R psi^2`: centres at
/// least 1 mm off the axis).
#[test]
fn the_edge_contact_point_is_the_tilted_discs_farthest_rim_point() {
    let mut st = 7u64;
    let (r, half) = (0.076, 0.5 * 0.01445);
    let (mut worst_newton, mut worst_closed_ratio): (f64, f64) = (0.0, 0.0);
    for _ in 0..200 {
        let rho = 0.001 + 0.012 * (1.0 + next(&mut st));
        let gamma = std::f64::consts::PI * next(&mut st);
        let (a, b) = (0.05 * next(&mut st), 0.05 * next(&mut st));
        let c = [rho * gamma.cos(), rho * gamma.sin()];
        let frame = TiltingDisc::frame(a, b);
        let rim = farthest_rim_point(c, &frame, r, half);
        let (want, p) = brute_force(c, &frame, r, half);
        worst_newton = worst_newton.max((rim.radius - want).abs());
        assert!(
            (rim.radius - want).abs() < 1e-12,
            "{} vs {want}",
            rim.radius
        );
        for k in 0..3 {
            assert!(
                (rim.offset[k] - p[k]).abs() < 1e-7,
                "{:?} vs {p:?}",
                rim.offset
            );
        }
        // The small-tilt closed form.
        let n = frame[2];
        let (closed, dn) = [-half, half]
            .iter()
            .map(|z| {
                let d = [c[0] + z * n[0], c[1] + z * n[1]];
                let dn = d[0].hypot(d[1]);
                let en = (d[0] * n[0] + d[1] * n[1]) / dn;
                (dn + r * (1.0 - en * en).sqrt(), dn)
            })
            .fold(
                (f64::NEG_INFINITY, 0.0),
                |a, b| if b.0 > a.0 { b } else { a },
            );
        let psi = (n[2]).acos();
        let ratio = (closed - want).abs() / (2.0 * r * r * psi.powi(4) / (8.0 * dn));
        worst_closed_ratio = worst_closed_ratio.max(ratio);
        assert!(ratio < 1.0, "closed form {closed} vs {want} (tilt {psi})");
    }
    eprintln!(
        "edge contact: Newton vs brute force {worst_newton:e} m; closed form within {worst_closed_ratio:.3} of its bound"
    );
}

/// The model's contact (its `rho`) is the farthest rim point's, and its
/// slip velocity is that material point's velocity along the wall's
/// tangent: a central difference of the rigid disc's motion (centre plus
/// `R_x(a) R_y(b) R_z(alpha)` of the point's body coordinates), 1e-8 relative.
#[test]
fn the_contact_slips_with_the_rim_points_material_velocity() {
    let p = lab(false);
    let m = TiltingDisc::new(p).unwrap();
    let mut st = 11u64;
    for _ in 0..20 {
        let q: [f64; 6] = [
            0.02 * next(&mut st),
            0.02 * next(&mut st),
            0.03 * next(&mut st),
            0.03 * next(&mut st),
            next(&mut st),
            3.0 * next(&mut st),
        ];
        let v: [f64; 6] = [
            0.1 * next(&mut st),
            0.1 * next(&mut st),
            next(&mut st),
            next(&mut st),
            5.0 * next(&mut st),
            20.0 * next(&mut st),
        ];
        let frame = TiltingDisc::frame(q[2], q[3]);
        let (want_r, pt) = brute_force(
            [q[0], q[1]],
            &frame,
            p.rotor_radius(),
            0.5 * p.tilt.disc_thickness,
        );
        assert!((m.rho(&q) + p.rotor_radius() - want_r).abs() < 1e-12);
        // The material point: body coordinates of the contact point.
        let rot = |a: f64, b: f64, al: f64| {
            let f = TiltingDisc::frame(a, b);
            let (s, c) = al.sin_cos();
            // Columns of R_t R_z(alpha).
            [
                std::array::from_fn::<f64, 3, _>(|k| f[0][k] * c + f[1][k] * s),
                std::array::from_fn::<f64, 3, _>(|k| -f[0][k] * s + f[1][k] * c),
                f[2],
            ]
        };
        let r0 = rot(q[2], q[3], q[5]);
        let body: [f64; 3] = std::array::from_fn(|i| (0..3).map(|k| r0[i][k] * pt[k]).sum());
        let at = |h: f64| -> [f64; 2] {
            let rr = rot(q[2] + h * v[2], q[3] + h * v[3], q[5] + h * v[5]);
            let w: [f64; 3] = std::array::from_fn(|k| (0..3).map(|i| rr[i][k] * body[i]).sum());
            [q[0] + h * v[0] + w[0], q[1] + h * v[1] + w[1]]
        };
        let h = 1e-6;
        let (a, b) = (at(h), at(-h));
        let vel = [(a[0] - b[0]) / (2.0 * h), (a[1] - b[1]) / (2.0 * h)];
        let px = [q[0] + pt[0], q[1] + pt[1]];
        let want = (px[0] * vel[1] - px[1] * vel[0]) / px[0].hypot(px[1]);
        let got = m.slip_velocity(&q, &v);
        assert!(
            (got - want).abs() < 1e-8 * want.abs().max(1.0),
            "{got} vs {want}"
        );
    }
}

/// The model's closed-form contact geometry (envelope theorem) is the
/// automatic derivation's (dual numbers through the rim's Newton
/// iteration), at random states, 1e-9 relative (the derivation's Newton
/// steps converge to rounding).
#[test]
fn the_contact_geometrys_closed_form_is_the_automatic_derivation() {
    let p = lab(false);
    let m = TiltingDisc::new(p).unwrap();
    let mut st = 5u64;
    for _ in 0..200 {
        let q: [f64; 6] = [
            0.02 * next(&mut st),
            0.02 * next(&mut st),
            0.03 * next(&mut st),
            0.03 * next(&mut st),
            3.0 * next(&mut st),
            3.0 * next(&mut st),
        ];
        let v: [f64; 6] =
            std::array::from_fn(|k| [0.1, 0.1, 1.0, 1.0, 5.0, 20.0][k] * next(&mut st));
        let a = m.contact_geometry(&q, &v);
        let b = drillsim::rom::ad::contact_geometry(&m, &q, &v);
        let close = |x: f64, y: f64, scale: f64| (x - y).abs() <= 1e-9 * scale;
        assert!(
            close(a.rho, b.rho, 1e-2) && close(a.rho_dot, b.rho_dot, 1.0),
            "{a:?}\n{b:?}"
        );
        assert!(
            close(a.slip, b.slip, 1.0) && close(a.slip_bias, b.slip_bias, 10.0),
            "{a:?}\n{b:?}"
        );
        for k in 0..6 {
            assert!(close(a.grad_rho[k], b.grad_rho[k], 1.0), "{a:?}\n{b:?}");
            assert!(
                close(a.slip_jacobian[k], b.slip_jacobian[k], 1.0),
                "{a:?}\n{b:?}"
            );
        }
    }
}

/// The model's closed-form mass matrix is the automatic derivation's (the
/// Hessian of its kinetic energy in the rates), at random states, 1e-12 of
/// the largest entry.
#[test]
fn the_mass_matrixs_closed_form_is_the_automatic_derivation() {
    let mut p = lab(false);
    p.rho0 = 0.019;
    let m = TiltingDisc::new(p).unwrap();
    let mut st = 3u64;
    for _ in 0..200 {
        let q: [f64; 6] =
            std::array::from_fn(|k| [0.02, 0.02, 0.1, 0.1, 3.0, 3.0][k] * next(&mut st));
        let v: [f64; 6] =
            std::array::from_fn(|k| [0.1, 0.1, 1.0, 1.0, 5.0, 20.0][k] * next(&mut st));
        let a = m.equations_of_motion(&q, &v);
        let b = drillsim::rom::ad::equations_of_motion(&m, &q, &v);
        let scale = b.mass.iter().flatten().fold(0.0f64, |x, y| x.max(y.abs()));
        for i in 0..6 {
            for j in 0..6 {
                assert!(
                    (a.mass[i][j] - b.mass[i][j]).abs() <= 1e-12 * scale,
                    "{i} {j}: {:?} vs {:?}",
                    a.mass,
                    b.mass
                );
            }
            assert_eq!(a.force[i], b.force[i]);
        }
    }
}

/// `rom.tilt5` / `rom.tilt6` run from a scenario as the other models do:
/// the tilt keys land in the parameters, the multibody rig refuses them, a
/// clamp softer than the rod's stiffness is refused, and a URDF gives the
/// chain's own parameters (gravity is the model's).
#[test]
fn the_tilting_disc_runs_from_a_scenario_with_its_keys() {
    let base = "schema = 1\nmodel = \"rom.tilt5\"\nduration = 0.5\n[rig]\ntable = \"table-3.3\"\nrod_length = 0.8\nclamp_compliance = 0.01\ndisc_thickness = 0.01\nimbalance_height = 0.002\nrod_mass = 0.05\ngravity = 9.0\n[contact]\npair = \"rubber-aluminium\"\n[drive]\nspeed_rpm = 55.6\n";
    let sc = drillsim::run::load_text(base, "<test>", "test").unwrap_or_else(|e| panic!("{e}"));
    let t = sc.params.tilt;
    assert_eq!(
        [
            t.rod_length,
            t.clamp_compliance,
            t.disc_thickness,
            t.imbalance_height,
            t.rod_mass,
            t.gravity
        ],
        [0.8, 0.01, 0.01, 0.002, 0.05, 9.0]
    );
    let m = run(base);
    assert!(m.samples.len() > 10 && m.samples.iter().all(|s| s.psi.is_finite()));
    // Torque-driven rom.tilt6 on the same rig.
    let six = base
        .replace("rom.tilt5", "rom.tilt6")
        .replace("speed_rpm = 55.6", "torque = 0.0");
    run(&six);
    // The rig takes none of them.
    let rapier = "schema = 1\nmodel = \"rapier\"\nduration = 0.5\n[rig]\ngravity = 9.0\n[contact]\npair = \"rubber-aluminium\"\n[drive]\nspeed_rpm = 50.0\n";
    let e = drillsim::run::load_text(rapier, "<test>", "test").unwrap_err();
    assert_eq!(e.key, "rig.gravity", "{e}");
    // A clamp softer than K_r = 27.2 N/m allows (1/K_r < L^2 c_s).
    let soft = base.replace("clamp_compliance = 0.01", "clamp_compliance = 1.0");
    let e = drillsim::run::load_text(&soft, "<test>", "test").unwrap_err();
    assert_eq!(e.key, "rig.clamp_compliance", "{e}");
    // From a URDF: the chain's own parameters.
    let urdf = format!(
        "schema = 1\nmodel = \"rom.tilt6\"\nduration = 0.5\n[rig]\nurdf = \"{}/models/lab-rig-nominal.urdf\"\n[contact]\npair = \"rubber-aluminium\"\n[drive]\ntorque = 0.0\n[initial]\nrho = 0.01\n",
        env!("CARGO_MANIFEST_DIR")
    );
    let sc = drillsim::run::load_text(&urdf, "<test>", "test").unwrap_or_else(|e| panic!("{e}"));
    let chain = drillsim::rig::urdf::read(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/models/lab-rig-nominal.urdf"
    )))
    .unwrap();
    assert_eq!(sc.params, chain.rom_params());
}

fn run(text: &str) -> Memory {
    let sc = drillsim::run::load_text(text, "<test>", "test").unwrap_or_else(|e| panic!("{e}"));
    let mut m = Memory::default();
    let r = drillsim::run::run_into(&sc, &mut m).expect("run");
    assert_eq!(r.outcome, Outcome::Completed);
    m
}

/// The stick-slip law and its events on the tilted disc's edge contact: on
/// `scenarios/rom-default.toml` (55.6 rpm, 28 g, rubber-aluminium) on
/// `rom.tilt5` the disc rolls on the shell in backward whirl, the stuck
/// contact point's slip velocity held at zero (to the integrator's 1e-8,
/// the constraint's `V_rel' = J q'' + bias = 0` integrated over a stick
/// phase), and the whirl near the rolling ratio `-d/(D - d)`.
#[test]
fn the_edge_contact_sticks_and_rolls() {
    let text = include_str!("../../scenarios/rom-default.toml")
        .replace("model = \"rom.liao3\"", "model = \"rom.tilt5\"")
        .replace("duration = 60.0", "duration = 15.0")
        .replace("transient = 10.0", "transient = 5.0");
    let m = run(&text);
    let stick: Vec<f64> = m
        .samples
        .iter()
        .filter(|s| s.state == drillsim::model::contact::ContactState::Stick)
        .map(|s| s.v_rel.abs())
        .collect();
    let worst = stick.iter().fold(0.0f64, |a, &b| a.max(b));
    eprintln!(
        "tilt5 rolling: {} stick samples of {}, max |V_rel| in stick {worst:e}",
        stick.len(),
        m.samples.len()
    );
    // It sticks (about 40 % of the first 15 s; 75 % over 60 s).
    assert!(
        stick.len() > m.samples.len() / 5,
        "{} of {}",
        stick.len(),
        m.samples.len()
    );
    assert!(worst < 1e-6, "{worst}");
    let late: Vec<_> = m.samples.iter().filter(|s| s.t > 5.0).collect();
    let turns =
        (late.last().unwrap().whirl - late[0].whirl) / (late.last().unwrap().theta - late[0].theta);
    let rolling = -0.152 / (0.191 - 0.152);
    eprintln!("whirl / drive {turns} (rolling {rolling})");
    assert!(
        turns < 0.0 && (turns / rolling - 1.0).abs() < 0.1,
        "{turns}"
    );
}

/// The conservative model (no friction, drive, damping) conserves its
/// energy through impacts on the shell, to the integrator's tolerance: the
/// spinning, unbalanced, bent and hanging disc thrown at the wall.
#[test]
fn the_tilting_disc_conserves_energy_through_impacts() {
    let m = run(r#"schema = 1
model = "rom.tilt6"
duration = 8.0
[rig]
table = "table-3.3"
m_b = 0.028
[contact]
law = "switch"
mu_s = 0.0
mu_k = 0.0
[drive]
torque = 0.0
[initial]
rho = 0.0195
theta_dot = 3.0
alpha_dot = 3.0
rho_dot = 0.3
[integrator]
rtol = 1e-11
atol = 1e-13
[output]
sample_rate = 100.0
"#);
    let contacts = m
        .samples
        .iter()
        .filter(|s| s.state != drillsim::model::contact::ContactState::Free)
        .count();
    assert!(
        contacts > 10,
        "the test must exercise the contact ({contacts})"
    );
    let e0 = m.samples[0].energy;
    let drift = m
        .samples
        .iter()
        .map(|s| ((s.energy - e0) / e0).abs())
        .fold(0.0, f64::max);
    eprintln!("tilt6: {contacts} samples in contact, relative energy drift {drift:e}");
    assert!(drift < 1e-6, "relative energy drift {drift:e}");
    // The table's tilt parameters are the lab rig's.
    let (a, b) = (TABLE_3_3.params.tilt, Rig::lab().tilt_params());
    for (x, y) in [
        (a.rod_length, b.rod_length),
        (a.clamp_compliance, b.clamp_compliance),
        (a.disc_thickness, b.disc_thickness),
        (a.imbalance_height, b.imbalance_height),
        (a.rod_mass, b.rod_mass),
        (a.gravity, b.gravity),
    ] {
        assert!((x - y).abs() <= 1e-12 * y.abs(), "{a:?} vs {b:?}");
    }
}

/// A deterministic pseudo-random number in [-1, 1).
fn next(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6_364_136_223_846_793_005)
        .wrapping_add(1_442_695_040_888_963_407);
    ((*state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

/// The farthest point of a tilted disc's rim edges from the axis by brute
/// force: 20 000 samples per edge, then golden-section refinement of the
/// best bracket (to 1e-13 rad).
fn brute_force(c: [f64; 2], frame: &[[f64; 3]; 3], r: f64, half: f64) -> (f64, [f64; 3]) {
    let point = |s: f64, z: f64| -> [f64; 3] {
        let (sn, cs) = s.sin_cos();
        std::array::from_fn(|k| frame[0][k] * r * cs + frame[1][k] * r * sn + frame[2][k] * z)
    };
    let dist = |s: f64, z: f64| {
        let p = point(s, z);
        (c[0] + p[0]).hypot(c[1] + p[1])
    };
    let n = 20_000;
    let mut best = (f64::NEG_INFINITY, [0.0; 3]);
    for z in [-half, half] {
        let h = std::f64::consts::TAU / n as f64;
        let k = (0..n)
            .max_by(|&i, &j| dist(i as f64 * h, z).total_cmp(&dist(j as f64 * h, z)))
            .unwrap();
        let (mut a, mut b) = ((k as f64 - 1.0) * h, (k as f64 + 1.0) * h);
        let g = 0.5 * (5f64.sqrt() - 1.0);
        while b - a > 1e-13 {
            let (x1, x2) = (b - g * (b - a), a + g * (b - a));
            if dist(x1, z) < dist(x2, z) {
                a = x1;
            } else {
                b = x2;
            }
        }
        let s = 0.5 * (a + b);
        if dist(s, z) > best.0 {
            best = (dist(s, z), point(s, z));
        }
    }
    best
}
