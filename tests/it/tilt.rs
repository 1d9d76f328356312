//! The tilting-disc model (`rom.tilt6` / `rom.tilt5`, issue #28 item 1)
//! against independent results: the Campbell diagram of a rigid disc at a
//! massless cantilever's tip (closed form), the tensioned cantilever's tip
//! under a moment (the exact beam-column solution), the multibody rig's
//! static tilt and offset under gravity, the edge contact point of a tilted
//! disc in a cylinder (brute force over the rim, and the small-tilt closed
//! form), the contact point's slip velocity (a finite difference of the
//! rigid disc's motion), and energy conservation.

use drillsim::model::drive::Drive;
use drillsim::model::params::{RomParams, TABLE_3_3};
use drillsim::multibody::{RapierSettings, RigSim};
use drillsim::record::{Memory, Outcome};
use drillsim::rig::urdf::chain_of;
use drillsim::rig::{Rig, Support};
use drillsim::rom::rim::farthest_rim_point;
use drillsim::rom::tilt::TiltingDisc;
use drillsim::rom::Lagrangian;
use nalgebra::{Complex, Matrix2, Matrix4};
use rapier3d_f64::prelude::Vector;

/// The lab rig's lumped parameters (beam theory: `K_r = 3 EI / L^3` on its
/// rigid clamp), optionally without imbalance, bend and gravity.
fn lab(plain: bool) -> RomParams {
    let mut p = Rig::lab().rom_params();
    if plain {
        p.m_b = 0.0;
        p.rho0 = 0.0;
        p.tilt.gravity = 0.0;
    }
    p
}

/// The model's linearization about `q` with velocity `v` (an equilibrium
/// of the coordinates `0..4`): `M`, `C = -df/dv`, `K = -df/dq` of the
/// lateral and tilt coordinates, by central differences of the forces
/// (step 1e-7 of the coordinate's scale: truncation error ~1e-14 relative).
fn linearize(m: &TiltingDisc, q: [f64; 6], v: [f64; 6]) -> [Matrix4<f64>; 3] {
    let eom = m.equations_of_motion(&q, &v);
    let mass = Matrix4::from_fn(|i, j| eom.mass[i][j]);
    let mut c = Matrix4::zeros();
    let mut k = Matrix4::zeros();
    for j in 0..4 {
        let h = 1e-7;
        let f = |dq: f64, dv: f64| {
            let (mut qq, mut vv) = (q, v);
            qq[j] += dq;
            vv[j] += dv;
            m.equations_of_motion(&qq, &vv).force
        };
        let (qp, qm) = (f(h, 0.0), f(-h, 0.0));
        let (vp, vm) = (f(0.0, h), f(0.0, -h));
        for i in 0..4 {
            k[(i, j)] = -(qp[i] - qm[i]) / (2.0 * h);
            c[(i, j)] = -(vp[i] - vm[i]) / (2.0 * h);
        }
    }
    [mass, c, k]
}

/// The forward-whirl projection of the model's dynamic stiffness at the
/// whirl frequency `w` (`x + i y ~ e^{i w t}`, the tilt alike): its
/// determinant vanishes at the model's natural frequencies, forward for
/// `w > 0`, backward for `w < 0`.
fn forward_determinant(lin: &[Matrix4<f64>; 3], w: f64) -> f64 {
    let [m, c, k] = lin;
    let i = Complex::new(0.0, 1.0);
    let d = (m * (-w * w) + k).map(|x| Complex::new(x, 0.0)) + c.map(|x| i * w * x);
    // Forward circular motion: y = -i x; the slopes (-b, a) likewise: a = i b.
    let e1 = [
        Complex::new(1.0, 0.0),
        -i,
        Complex::new(0.0, 0.0),
        Complex::new(0.0, 0.0),
    ];
    let e2 = [
        Complex::new(0.0, 0.0),
        Complex::new(0.0, 0.0),
        i,
        Complex::new(1.0, 0.0),
    ];
    let e = [e1, e2];
    let df = Matrix2::from_fn(|r, s| {
        let mut acc = Complex::new(0.0, 0.0);
        for a in 0..4 {
            for b in 0..4 {
                acc += e[r][a].conj() * d[(a, b)] * e[s][b];
            }
        }
        acc
    });
    let det = df.determinant();
    assert!(
        det.im.abs() <= 1e-9 * det.norm().max(1e-300),
        "Hermitian: {det}"
    );
    det.re
}

/// The real roots of `f` in `(-w_max, w_max)`: sign changes on a grid,
/// then bisection to 1e-13 relative.
fn roots(f: impl Fn(f64) -> f64, w_max: f64) -> Vec<f64> {
    let n = 200_000;
    let mut out = Vec::new();
    let mut a = -w_max;
    let mut fa = f(a);
    for k in 1..=n {
        let b = -w_max + 2.0 * w_max * k as f64 / n as f64;
        let fb = f(b);
        if fa == 0.0 || fa.signum() != fb.signum() {
            let (mut lo, mut hi, mut flo) = (a, b, fa);
            while hi - lo > 1e-13 * hi.abs().max(lo.abs()) {
                let mid = 0.5 * (lo + hi);
                let fm = f(mid);
                if fm.signum() == flo.signum() {
                    lo = mid;
                    flo = fm;
                } else {
                    hi = mid;
                }
            }
            out.push(0.5 * (lo + hi));
        }
        a = b;
        fa = fb;
    }
    out
}

/// Closed form: a rigid disc (mass m, polar I_p, diametral I_d) spinning at
/// `spin` at the tip of a massless cantilever (per plane stiffness
/// `EI/L^3 [[12, -6L], [-6L, 4L^2]]`, the inverse of its flexibility
/// `[[L^3/3, L^2/2], [L^2/2, L]]/EI`): the whirl `x + i y ~ e^{i w t}`,
/// slope likewise, has `(k11 - m w^2)(k22 - I_d w^2 + I_p spin w) = k12^2`.
fn campbell_polynomial(p: &RomParams, spin: f64, w: f64) -> f64 {
    let l = p.tilt.rod_length;
    let ei = p.k_r * l.powi(3) / 3.0;
    let (k11, k12, k22) = (12.0 * ei / l.powi(3), -6.0 * ei / (l * l), 4.0 * ei / l);
    (k11 - p.m * w * w) * (k22 - p.i3 * w * w + p.i2 * spin * w) - k12 * k12
}

/// Issue #28: the tilting rotor's natural frequencies and their split with
/// speed. The model (its energies differentiated, linearized about the
/// spinning disc) against the closed form; at zero speed also against the
/// explicit roots of the 2 x 2 problem. The only errors are the central
/// differences (~1e-9 relative after the division by the step) and the
/// bisection (1e-13): we assert 1e-6, far inside the issue's 0.5 %.
#[test]
fn the_campbell_diagram_of_the_disc_at_a_cantilevers_tip_is_the_closed_forms() {
    let p = lab(true);
    let m = TiltingDisc::new(p).unwrap();
    let mut worst: f64 = 0.0;
    for spin in [0.0, 20.0, 60.0, 150.0, 400.0] {
        let lin = linearize(&m, [0.0; 6], [0.0, 0.0, 0.0, 0.0, 0.0, spin]);
        let model = roots(|w| forward_determinant(&lin, w), 2000.0);
        let closed = roots(|w| campbell_polynomial(&p, spin, w), 2000.0);
        eprintln!("spin {spin} rad/s: model {model:?}, closed form {closed:?}");
        assert_eq!(
            model.len(),
            4,
            "two forward and two backward modes: {model:?}"
        );
        assert_eq!(closed.len(), 4, "{closed:?}");
        for (a, b) in model.iter().zip(&closed) {
            let e = (a / b - 1.0).abs();
            worst = worst.max(e);
            assert!(e < 1e-6, "spin {spin}: {a} vs {b}");
        }
        // Backward below zero, forward above: two each.
        assert!(model[1] < 0.0 && model[2] > 0.0, "{model:?}");
        if spin == 0.0 {
            let l = p.tilt.rod_length;
            let ei = p.k_r * l.powi(3) / 3.0;
            let (k11, k12, k22) = (12.0 * ei / l.powi(3), -6.0 * ei / (l * l), 4.0 * ei / l);
            let s = k11 * p.i3 + k22 * p.m;
            let d = (s * s - 4.0 * p.m * p.i3 * (k11 * k22 - k12 * k12)).sqrt();
            let w1 = ((s - d) / (2.0 * p.m * p.i3)).sqrt();
            let w2 = ((s + d) / (2.0 * p.m * p.i3)).sqrt();
            for (got, want) in [
                (model[2], w1),
                (model[3], w2),
                (-model[1], w1),
                (-model[0], w2),
            ] {
                assert!((got / want - 1.0).abs() < 1e-6, "{got} vs {want}");
            }
        } else {
            // The gyroscopic split: the forward tilt mode stiffens, the
            // backward one softens.
            let still = roots(|w| campbell_polynomial(&p, 0.0, w), 2000.0);
            assert!(
                model[3] > still[3] && -model[0] < -still[0],
                "{model:?} vs {still:?}"
            );
        }
    }
    eprintln!("largest relative error of the natural frequencies: {worst:e}");
}

/// With gravity (the disc hanging, no imbalance, massless rod) the natural
/// frequencies at rest are those of the 2 x 2 problem with the textbook
/// consistent geometric stiffness of a beam element under the tension
/// `T = m g`, clamped-free: `K + T/(30 L) [[36, -3L], [-3L, 4L^2]]`
/// (Przemieniecki), 1e-6 relative (the finite differences).
#[test]
fn the_hanging_discs_frequencies_have_the_consistent_geometric_stiffness() {
    let mut p = lab(true);
    p.tilt.gravity = 9.81;
    p.tilt.rod_mass = 0.0;
    let m = TiltingDisc::new(p).unwrap();
    let lin = linearize(&m, [0.0; 6], [0.0; 6]);
    let model = roots(|w| forward_determinant(&lin, w), 2000.0);
    let l = p.tilt.rod_length;
    let ei = p.k_r * l.powi(3) / 3.0;
    let t = p.m * 9.81;
    let k11 = 12.0 * ei / l.powi(3) + 36.0 * t / (30.0 * l);
    let k12 = -6.0 * ei / (l * l) - 3.0 * t / 30.0;
    let k22 = 4.0 * ei / l + 4.0 * l * t / 30.0;
    let s = k11 * p.i3 + k22 * p.m;
    let d = (s * s - 4.0 * p.m * p.i3 * (k11 * k22 - k12 * k12)).sqrt();
    let w1 = ((s - d) / (2.0 * p.m * p.i3)).sqrt();
    let w2 = ((s + d) / (2.0 * p.m * p.i3)).sqrt();
    eprintln!("hanging disc: model {model:?}, closed form {w1}, {w2}");
    assert_eq!(model.len(), 4);
    for (got, want) in [
        (model[2], w1),
        (model[3], w2),
        (-model[1], w1),
        (-model[0], w2),
    ] {
        assert!((got / want - 1.0).abs() < 1e-6, "{got} vs {want}");
    }
    // Gravity stiffens the lateral mode: above the no-gravity 5.79 rad/s.
    assert!(w1 > 6.0, "{w1}");
}

/// The exact beam-column: a cantilever tensioned by the hanging weight `T`
/// (dead, vertical), a moment `M` at its tip and no lateral force
/// (`EI w'''' = T w''`, `w(0) = w'(0) = 0`, `EI w''(L) = M`,
/// `EI w'''(L) = T w'(L)`): `w = M/T (cosh(ks) - 1)/cosh(kL)`, `k^2 = T/EI`:
/// tip offset `M/T (1 - 1/cosh kL)`, slope `M k/T tanh kL`.
fn beam_column(m: f64, t: f64, ei: f64, l: f64) -> (f64, f64) {
    let k = (t / ei).sqrt();
    (
        m / t * (1.0 - 1.0 / (k * l).cosh()),
        m * k / t * (k * l).tanh(),
    )
}

/// The model's static offset and slope (along x) of the disc under the
/// imbalance's weight at the mid-plane, massless rod, gravity `g`.
fn static_tip(g: f64) -> ((f64, f64), (f64, f64)) {
    let mut p = lab(false);
    p.rho0 = 0.0;
    p.tilt.gravity = g;
    p.tilt.rod_mass = 0.0;
    p.tilt.imbalance_height = 0.0;
    let m = TiltingDisc::new(p).unwrap();
    let q = m.static_equilibrium(0.0, 0.0);
    let slope = -q[3].sin();
    let l = p.tilt.rod_length;
    let ei = p.k_r * l.powi(3) / 3.0;
    // The imbalance's weight at the lever e from the tip: the moment
    // conjugate to the slope -sin b is -m_b g e exactly.
    let moment = -p.m_b * g * p.e;
    let exact = beam_column(moment, p.lateral_mass() * g, ei, l);
    assert!(
        q[1].abs() < 1e-12 && q[2].abs() < 1e-12,
        "in the xz plane: {q:?}"
    );
    ((q[0], slope), exact)
}

/// Issue #28: the static tilt and offset under gravity with the imbalance's
/// moment, against the exact tensioned cantilever. The model's rod keeps
/// the shape of the tip loads without tension (the consistent geometric
/// stiffness), exact to first order in the tension, so its error is of
/// order `(kL)^4`: at the lab rig's `kL = 1.01` it must be below 1 % and it
/// must fall by more than 10 (16 for fourth order) when `kL` halves
/// (gravity / 4).
#[test]
fn the_static_tilt_and_offset_under_gravity_are_the_beam_columns() {
    let ((x1, s1), (xe1, se1)) = static_tip(9.81);
    let ((x2, s2), (xe2, se2)) = static_tip(9.81 / 4.0);
    let err = |a: f64, b: f64| (a / b - 1.0).abs();
    eprintln!(
        "kL = 1.01: offset {x1:e} vs {xe1:e} ({:.3e}), slope {s1:e} vs {se1:e} ({:.3e}); \
         kL = 0.51: offset {:.3e}, slope {:.3e}",
        err(x1, xe1),
        err(s1, se1),
        err(x2, xe2),
        err(s2, se2)
    );
    // The imbalance at +x tips the disc down on its side: the rod's tip
    // swings to -x.
    assert!(x1 < 0.0 && s1 < 0.0);
    for (e1, e2) in [(err(x1, xe1), err(x2, xe2)), (err(s1, se1), err(s2, se2))] {
        assert!(e1 < 0.01, "{e1}");
        assert!(e2 < e1 / 10.0, "fourth order in kL: {e1} -> {e2}");
    }
}

/// Issue #28: the bent rod's static tilt and offset under gravity, with the
/// imbalance on the disc's upper face, against the multibody rig (16
/// segments, settled at rest). The ROM takes the chain's own lumped
/// parameters. The rig's discretization (hinges at the segment mid-points)
/// errs by about 1/(4 N^2) = 0.1 % in its compliances, the ROM's rod by
/// its `(kL)^4` shape error (0.3 % at the lab rig, the test above), the
/// rig's rotor body carries a half segment as disc (a mass of 2 % of the
/// rotor, at its centre), and the settling stops within 1e-9 m: we
/// assert 2 % on the offset's deflection from the bend and on the tilt.
/// On a rigid clamp and on a compliant one (a clamp as soft in bending as
/// the rod, `k_s = 3 EI / L`: the ROM's 2 x 2 matrix with its compliance).
#[test]
fn the_bent_rods_static_tilt_and_offset_are_the_rigs() {
    let ei = Rig::lab().ei();
    let soft = Support {
        bending_stiffness: 3.0 * ei / Rig::lab().rod.length,
        torsion_stiffness: None,
    };
    for support in [None, Some(soft)] {
        rig_statics(support);
    }
}

fn rig_statics(support: Option<Support>) {
    let mut rig = Rig::lab();
    rig.rod.segments = 16;
    rig.rod.rho0 = 0.005;
    rig.support = support;
    let chain = chain_of(&rig);
    let settings = RapierSettings {
        dt: 1e-3,
        gravity: true,
        ..RapierSettings::default()
    };
    let law = chain.contact_law(
        0.0,
        drillsim::model::contact::FrictionLaw::Switch {
            mu_s: 0.0,
            mu_k: 0.0,
        },
    );
    let mut sim = RigSim::new(&chain, law, Drive::constant_speed(0.0), settings);
    assert!(sim.settle_at_rest(1e-9).is_some(), "the rig settles");
    let c = sim.rotor_centre();
    let n = sim.rotor().position().rotation * Vector::Z;
    let p = chain.rom_params();
    // The chain tells the ROM its clamp.
    match support {
        None => assert_eq!(p.tilt.clamp_compliance, 0.0),
        Some(s) => assert!((p.tilt.clamp_compliance * s.bending_stiffness - 1.0).abs() < 1e-12),
    }
    let m = TiltingDisc::new(p).unwrap();
    let q = m.static_equilibrium(0.0, 0.0);
    let axis = TiltingDisc::frame(q[2], q[3])[2];
    let rho0 = p.rho0;
    eprintln!(
        "clamp compliance {}: rig: centre ({:.6e}, {:.3e}), axis ({:.6e}, {:.3e}); ROM: centre ({:.6e}, {:.3e}), axis ({:.6e}, {:.3e}); rest offset {rho0:e}",
        p.tilt.clamp_compliance, c.x, c.y, n.x, n.y, q[0], q[1], axis[0], axis[1]
    );
    // Gravity and the imbalance move the centre in from the bend.
    let (rig_dx, rom_dx) = (c.x - rho0, q[0] - rho0);
    assert!(rig_dx < 0.0 && rom_dx < 0.0);
    assert!(
        (rom_dx / rig_dx - 1.0).abs() < 0.02,
        "offset from the bend: ROM {rom_dx} vs rig {rig_dx}"
    );
    assert!(
        (axis[0] / n.x - 1.0).abs() < 0.02,
        "tilt: ROM {} vs rig {}",
        axis[0],
        n.x
    );
    assert!(c.y.abs() < 1e-9 && q[1].abs() < 1e-12 && n.y.abs() < 1e-9);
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
