//! The tilting-disc model (`rom.tilt6` / `rom.tilt5`, issue #28 item 1)
//! against independent results: the Campbell diagram of a rigid disc at a
//! massless cantilever's tip (closed form), the tensioned cantilever's tip
//! under a moment (the exact beam-column solution), the multibody rig's
//! static tilt and offset under gravity, the edge contact point of a tilted
//! disc in a cylinder (brute force over the rim, and the small-tilt closed
//! form), the contact point's slip velocity (a finite difference of the
//! rigid disc's motion), and energy conservation.

use drillsim::model::drive::Drive;
use drillsim::model::params::RomParams;
use drillsim::multibody::{RapierSettings, RigSim};
use drillsim::rig::urdf::chain_of;
use drillsim::rig::{Rig, Support};
use drillsim::rom::tilt::TiltingDisc;
use drillsim::rom::Lagrangian;
use nalgebra::{Complex, Matrix2, Matrix4};
use rapier3d_f64::prelude::Vector;

/// The lab rig's lumped parameters (beam theory: `K_r = 3 EI / L^3` on its
/// rigid clamp), optionally without imbalance, bend and gravity.
pub(crate) fn lab(plain: bool) -> RomParams {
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
/// bisection (1e-13): we assert 1e-6, far inside the 0.5 %.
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
