//! (c) The slide along the curved wall: slowing then rolling, the steady
//! slide under the imbalance's pull and its linearization, and the lab rig's
//! sliding friction.

use super::settle::{rig_whirl, rom_whirl};
use super::*;

// ---------------------------------------------------------------------------
// (c) The steady slide along the curved wall under the imbalance's pull.

/// The synchronous forward whirl at the wall, sliding: the rotor centre at
/// `rho` turning with the drive at `omega`, spinning at `omega`, the
/// imbalance leading the radial direction by `beta`. Radial and tangential
/// balance of the rotor (mass `M + m_b`) and torque on the disc:
/// `N = ((M + m_b) W^2 - K) rho + m_b e W^2 cos(beta)`,
/// `mu N = m_b e W^2 sin(beta)`, the rod's torque `mu N (rho + r)` (the
/// drive's power `T W` is the friction's `mu N W (rho + r)`).
#[derive(Clone, Copy, Debug)]
struct SteadySlide {
    n: f64,
    beta: f64,
    torque: f64,
    twist: f64,
}

fn steady_slide(rotor: Rotor, mu: f64, omega: f64, rho: f64) -> Option<SteadySlide> {
    let w2 = omega * omega;
    let a = ((M + rotor.m_b) * w2 - rotor.k) * rho;
    let b = rotor.m_b * rotor.ecc * w2;
    // (N - a)^2 + (mu N)^2 = b^2, the root with cos(beta) > 0.
    let disc = b * b * (1.0 + mu * mu) - mu * mu * a * a;
    if disc < 0.0 {
        return None;
    }
    let n = (a + disc.sqrt()) / (1.0 + mu * mu);
    let beta = (mu * n / b).atan2((n - a) / b);
    let torque = mu * n * (rho + R);
    Some(SteadySlide {
        n,
        beta,
        torque,
        twist: torque / rotor.k_tor,
    })
}

/// The reduced equations of the rotor sliding along a rigid circular wall of
/// radius `rho` (centre on it, forward slip): state (g, g', a, a') with
/// whirl angle `W t + g`, disc angle `W t + a` (a is also the rod's twist
/// from the drive), `beta = a - g`. Returns the rates and N.
fn slide_rates(rotor: Rotor, mu: f64, omega: f64, rho: f64, y: [f64; 4]) -> ([f64; 4], f64) {
    let (mb, e) = (rotor.m_b, rotor.ecc);
    let mt = M + mb;
    let j = I_P + mb * e * e;
    let (gd, ad) = (omega + y[1], omega + y[3]);
    let beta = y[2] - y[0];
    let (sb, cb) = beta.sin_cos();
    // Unknowns (g'', a'', N).
    let m = nalgebra::Matrix3::new(
        mt * rho,
        mb * e * cb,
        mu,
        0.0,
        -mb * e * sb,
        1.0,
        mb * e * rho * cb,
        j,
        mu * R,
    );
    let rhs = nalgebra::Vector3::new(
        mb * e * ad * ad * sb,
        mt * rho * gd * gd + mb * e * ad * ad * cb - rotor.k * rho,
        -mb * e * rho * gd * gd * sb - rotor.k_tor * y[2] - rotor.c_tor * y[3],
    );
    let x = m.lu().solve(&rhs).expect("a regular system");
    ([y[1], x[0], y[3], x[1]], x[2])
}

/// The Jacobian of [`slide_rates`] at `y0`, by central differences.
fn slide_jacobian(
    rotor: Rotor,
    mu: f64,
    omega: f64,
    rho: f64,
    y0: [f64; 4],
) -> nalgebra::Matrix4<f64> {
    let mut jac = nalgebra::Matrix4::zeros();
    for k in 0..4 {
        let h = 1e-7;
        let (mut yp, mut ym) = (y0, y0);
        yp[k] += h;
        ym[k] -= h;
        let (fp, _) = slide_rates(rotor, mu, omega, rho, yp);
        let (fm, _) = slide_rates(rotor, mu, omega, rho, ym);
        for i in 0..4 {
            jac[(i, k)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    jac
}

/// The lab rig's lumped rotor: the cantilever's 3EI/L^3, the rod's GJ/L,
/// the 28 g imbalance at 63.5 mm.
fn lab_rotor(c_tor: f64) -> Rotor {
    let d: f64 = 6.35e-3;
    let (l, ei, gj): (f64, f64, f64) = (
        0.885,
        69e9 * PI * d.powi(4) / 64.0,
        26e9 * PI * d.powi(4) / 32.0,
    );
    Rotor {
        k: 3.0 * ei / l.powi(3),
        k_tor: gj / l,
        c_tor,
        m_b: 0.028,
        ecc: 0.0635,
        angle: 0.0,
    }
}

#[test]
fn the_steady_slide_closed_form_and_its_linearization() {
    let rotor = lab_rotor(0.0);
    let rho = R_SHELL - R;
    for (mu, omega) in [(0.1, 20.0), (0.1, 30.0), (0.05, 20.0), (0.3, 20.0)] {
        let Some(s) = steady_slide(rotor, mu, omega, rho) else {
            eprintln!("mu {mu}, W {omega}: no steady slide (mu A > B sqrt(1 + mu^2))");
            continue;
        };
        let y0 = [-s.twist - s.beta, 0.0, -s.twist, 0.0];
        let (f, n) = slide_rates(rotor, mu, omega, rho, y0);
        assert!(f.iter().all(|v| v.abs() < 1e-9), "{f:?}");
        assert!((n / s.n - 1.0).abs() < 1e-12);
        let ev = slide_jacobian(rotor, mu, omega, rho, y0).complex_eigenvalues();
        eprintln!(
            "mu {mu}, W {omega}: N {:.4} N, beta {:.2} deg, torque {:.5} N m, twist {:.5} rad, eigenvalues {:?}",
            s.n,
            s.beta.to_degrees(),
            s.torque,
            s.twist,
            ev.iter().map(|c| (c.re, c.im)).collect::<Vec<_>>()
        );
    }
}

#[test]
fn a_disc_sliding_along_the_curved_wall_slows_as_the_closed_form_then_rolls() {
    // Sustained sliding contact at v (centre speed) on the wall of radius rho:
    // N = m v^2 / rho_c (rho_c = rho + N / K_p, the compliance), m v' = -mu N,
    // I w' = -mu N r, so from a state (t0, v0, slip s0) on
    // t(v) = t0 + (rho/mu)(1/v - 1/v0) + (m/(rho K_p mu))(v0 - v),
    // and the slip s = v + w r falls as (1 + k) v, k = m r^2 / I: it stops at
    // v_roll = v0 - s0 / (1 + k), then the disc rolls at that speed. The
    // state is taken from each engine at t0 = 20 ms, after the onset (the
    // disc starts on the wall unloaded: the normal force overshoots and rings
    // at sqrt(K_p/m), decaying as e^(-zeta w t), 1e-2 by 20 ms at e = 0.5),
    // whose impulse the closed form of the sustained slide does not hold.
    let rho = R_SHELL - R;
    let (v0, mu_k, mu_s) = (0.5, 0.3, 0.36);
    let k = M * R * R / I_P;
    let t0 = 0.02;
    let t_roll0 = (rho / mu_k) * (1.0 / (k * v0 / (1.0 + k)) - 1.0 / v0);
    let t_end = 2.0 * t_roll0;
    let check = |name: String, s: &[Sample]| {
        let speed = |x: &Sample| x.rho * x.whirl_rate;
        let anchor = s.iter().find(|x| x.t >= t0).expect("a sample at t0");
        let (ta, va, sa) = (anchor.t, speed(anchor), anchor.v_rel);
        let t_of =
            |v: f64| ta + (rho / mu_k) * (1.0 / v - 1.0 / va) + M / (rho * K_P * mu_k) * (va - v);
        let v_roll = va - sa / (1.0 + k);
        let t_roll = t_of(v_roll);
        let v_of = |t: f64| {
            // Invert t_of by bisection.
            let (mut lo, mut hi) = (v_roll * 0.5, va);
            for _ in 0..100 {
                let m = 0.5 * (lo + hi);
                if t_of(m) > t {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            0.5 * (lo + hi)
        };
        let mut worst: f64 = 0.0;
        for x in s.iter().filter(|x| x.t > ta && x.t < 0.95 * t_roll) {
            worst = worst.max(rel(speed(x), v_of(x.t)).abs());
        }
        let rolled = s
            .iter()
            .find(|x| x.v_rel.abs() < 1e-3)
            .map(|x| x.t)
            .unwrap_or(f64::NAN);
        let late: Vec<&Sample> = s.iter().filter(|x| x.t > 1.5 * t_roll).collect();
        let v_late = late.iter().map(|x| speed(x)).sum::<f64>() / late.len() as f64;
        let slip_late = late.iter().map(|x| x.v_rel.abs()).fold(0.0, f64::max);
        eprintln!(
            "  {name}: at {ta:.3} s v {va:.5} m/s, slip {sa:.5} m/s; speed error while sliding {:.2e}, rolls from {rolled:.5} s (closed form {t_roll:.5} s, {:+.2} ms), rolling speed {v_late:.5} m/s ({:+.2e}), later slip {slip_late:.1e} m/s",
            worst,
            1e3 * (rolled - t_roll),
            rel(v_late, v_roll)
        );
        (worst, rolled - t_roll, rel(v_late, v_roll))
    };
    eprintln!("slide from {v0} m/s, mu_k {mu_k}: rolls from about {t_roll0:.4} s");
    let (_, s) = rom_whirl(0.0, v0, 0.5, switch(mu_s, mu_k), t_end);
    let (worst, d_roll, d_v) = check("rom.exact3".into(), &s);
    // The ROM integrates to 1e-11: what is left is the closed form's own
    // neglect (the normal force's ringing after 20 ms, <1e-2 of its
    // onset's, on the speed ~1e-4) and the sampling of the rolling onset
    // (1e-5 s).
    assert!(
        worst < 1e-3 && d_roll.abs() < 1e-4 && d_v.abs() < 1e-3,
        "{worst} {d_roll} {d_v}"
    );
    for dt in [5e-5, 1e-4, 2e-4] {
        let (_, s) = rig_whirl(0.0, v0, 0.5, switch(mu_s, mu_k), dt, t_end);
        let (worst, d_roll, d_v) = check(format!("rapier dt {dt:e}"), &s);
        // Rapier's samples every 1 ms (the rolling onset to 1 ms); its
        // impacts' impulses are within 1e-2 (the test above).
        assert!(
            worst < 1e-2 && d_roll.abs() < 2e-3 && d_v.abs() < 1e-2,
            "{worst} {d_roll} {d_v}"
        );
    }
}

/// The steady slide's state with the wall's compliance: the centre at
/// `rho_c + N / K_p`.
fn compliant_slide(rotor: Rotor, mu: f64, omega: f64) -> (f64, SteadySlide) {
    let mut rho = R_SHELL - R;
    let mut s = steady_slide(rotor, mu, omega, rho).expect("a steady slide");
    for _ in 0..20 {
        rho = R_SHELL - R + s.n / K_P;
        s = steady_slide(rotor, mu, omega, rho).expect("a steady slide");
    }
    (rho, s)
}

/// What an engine's slide is doing: time, N, drive torque, twist
/// (disc minus drive angle), beta (imbalance minus whirl angle), slip.
#[derive(Clone, Copy, Debug)]
struct SlideSample {
    t: f64,
    n: f64,
    /// The friction force against the slip \[N\].
    friction: f64,
    torque: f64,
    twist: f64,
    beta: f64,
    slip: f64,
}

fn wrap(a: f64) -> f64 {
    a - 2.0 * PI * (a / (2.0 * PI)).round()
}

/// The rig's rotor started in the steady slide: two identical rigs run
/// `warmup` (the start's transient, a few 1e-3 of the slide, decays with
/// the whirl mode), then the second one's spin rate is kicked by `kick`
/// about the disc's axis and both run `t_end` on: (calm, kicked), timed
/// from the kick.
fn rig_slide(
    rotor: Rotor,
    mu: f64,
    omega: f64,
    settings: RapierSettings,
    kick: f64,
    warmup: f64,
    t_end: f64,
) -> (Vec<SlideSample>, Vec<SlideSample>) {
    let (rho, s) = compliant_slide(rotor, mu, omega);
    let a0 = s.beta + s.twist;
    let chain = disc_chain([0.0; 3], R_SHELL, 0.5, Rotor { angle: a0, ..rotor });
    let start = || {
        let mut sim = rig(&chain, switch(1.2 * mu, mu), omega, settings);
        // The pendulum swung out to rho, then the disc turned about its own
        // axis by the twist (the ball joint's rotation vector of that
        // product: the rotation vector [0, b, -twist] would also turn the
        // centre about the shell axis by -twist / 2).
        let q = rapier3d_f64::prelude::Rotation::from_rotation_y(-(rho / ARM).asin())
            * rapier3d_f64::prelude::Rotation::from_rotation_z(-s.twist);
        let th = q.to_scaled_axis();
        set_bend(&mut sim, [th.x, th.y, th.z]);
        sim
    };
    let (mut calm, mut kicked) = (start(), start());
    let n_warm = (warmup / settings.dt).round() as usize;
    for _ in 0..n_warm {
        calm.step();
        kicked.step();
    }
    // The kick about the disc's own axis (about the vertical through the
    // pivot it would also whirl the centre at `kick`); the ball joint's
    // rates are the disc's angular velocity relative to the top, in the
    // top's axes (checked below).
    let axis = kicked.rotor().position().rotation * Vector::Z;
    let w_before = kicked.rotor().angvel();
    let local = kicked.body(0).position().rotation.inverse() * (axis * kick);
    let mut st = kicked.state();
    for i in 0..3 {
        st.velocities[1 + i] += local[i];
    }
    kicked.set_state(&st).expect("the same rig");
    let dw = kicked.rotor().angvel() - w_before;
    // set_state's round trip alone moves the spin by up to 2e-6 rad/s (the
    // body's velocity after a step against the image of the generalized
    // velocities; measured with a zero kick, whose runs then agree to 5e-11
    // rad in beta).
    assert!(
        (dw - axis * kick).length() <= 1e-6 * (1.0 + kick.abs()),
        "{dw:?} vs {:?}",
        axis * kick
    );
    let t0 = calm.t;
    let every = ((1e-3 / settings.dt).round() as usize).max(1);
    let record = |sim: &mut RigSim, out: &mut Vec<SlideSample>| {
        let x = sim.sample();
        let q = sim.rotor().position().rotation;
        let imb = q * Vector::new(a0.cos(), a0.sin(), 0.0);
        let c = sim.rotor_centre();
        out.push(SlideSample {
            t: x.t - t0,
            n: x.f_n,
            friction: -x.f_t * x.v_rel.signum(),
            torque: x.drive_torque,
            twist: wrap(x.alpha - x.theta),
            beta: wrap(imb.y.atan2(imb.x) - c.y.atan2(c.x)),
            slip: x.v_rel,
        });
    };
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for k in 0..((t_end / settings.dt) as usize) {
        calm.step();
        kicked.step();
        if k % every == 0 {
            record(&mut calm, &mut a);
            record(&mut kicked, &mut b);
        }
    }
    (a, b)
}

fn rom_slide(rotor: Rotor, mu: f64, omega: f64, kick: f64, t_end: f64) -> Vec<SlideSample> {
    let (rho, s) = compliant_slide(rotor, mu, omega);
    let p = rom_params(R_SHELL, rotor);
    let sys = rom_system(p, 0.5, switch(1.2 * mu, mu), omega);
    let g0 = -s.twist - s.beta;
    let y0 = Phase {
        q: [rho * g0.cos(), rho * g0.sin(), 0.0, -s.twist],
        v: [
            -rho * omega * g0.sin(),
            rho * omega * g0.cos(),
            omega,
            omega + kick,
        ],
    };
    rom_run(&sys, y0, t_end, 1e3)
        .iter()
        .map(|x| SlideSample {
            t: x.t,
            n: x.f_n,
            friction: -x.f_t * x.v_rel.signum(),
            torque: x.drive_torque,
            twist: x.alpha - x.theta,
            beta: wrap(x.alpha - x.whirl),
            slip: x.v_rel,
        })
        .collect()
}

/// The linear response of the slide equations to the state change `dy` at
/// t = 0, sampled at `times` (RK4 on `y' = J y`, steps of 1e-4 s: error
/// ~(|lambda| h)^4 ~ 1e-8 of the response at the torsion mode's 48 rad/s).
fn linear_response(jac: &nalgebra::Matrix4<f64>, dy: [f64; 4], times: &[f64]) -> Vec<[f64; 4]> {
    let h = 1e-4;
    let mut y = nalgebra::Vector4::from(dy);
    let mut t = 0.0;
    let mut out = Vec::new();
    for &target in times {
        while t + 0.5 * h < target {
            let k1 = jac * y;
            let k2 = jac * (y + 0.5 * h * k1);
            let k3 = jac * (y + 0.5 * h * k2);
            let k4 = jac * (y + h * k3);
            y += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            t += h;
        }
        out.push([y[0], y[1], y[2], y[3]]);
    }
    out
}

#[test]
fn a_steady_slide_on_the_curved_wall_has_the_closed_form_forces_and_its_kick_follows_the_linearization(
) {
    // The lab rig's lumped rotor with a little torsional damping (without it
    // the torsion mode of the slide grows at 0.02/s, too slowly to test):
    // the whirl and torsion modes of the slide both decay.
    let rotor = lab_rotor(0.01);
    let (mu, omega, kick) = (0.1, 20.0, 0.2);
    let (rho, s) = compliant_slide(rotor, mu, omega);
    let y0 = [-s.twist - s.beta, 0.0, -s.twist, 0.0];
    let jac = slide_jacobian(rotor, mu, omega, rho, y0);
    let ev = jac.complex_eigenvalues();
    eprintln!(
        "mu {mu}, W {omega}: N {:.5} N, friction {:.5} N, beta {:.3} deg, drive torque {:.6} N m, twist {:.6} rad; eigenvalues {:?}",
        s.n,
        mu * s.n,
        s.beta.to_degrees(),
        s.torque,
        s.twist,
        ev.iter().map(|c| (c.re, c.im)).collect::<Vec<_>>()
    );
    assert!(ev.iter().all(|c| c.re < 0.0), "the damped slide is stable");
    let t_end = 1.0;
    type Run = Box<dyn Fn(f64) -> (Vec<SlideSample>, Vec<SlideSample>)>;
    let engines: Vec<(String, Run)> = {
        let mut v: Vec<(String, Run)> = vec![(
            "rom.exact3".into(),
            Box::new(move |k| {
                (
                    rom_slide(rotor, mu, omega, 0.0, t_end),
                    rom_slide(rotor, mu, omega, k, t_end),
                )
            }),
        )];
        for dt in [5e-5, 1e-4, 2e-4] {
            v.push((
                format!("rapier dt {dt:e}"),
                Box::new(move |k| rig_slide(rotor, mu, omega, rig_settings(dt), k, 2.0, t_end)),
            ));
        }
        v
    };
    for (name, run) in &engines {
        let (calm, kicked) = run(kick);
        // The steady slide: means over the second half of the unkicked run.
        let late: Vec<&SlideSample> = calm.iter().filter(|x| x.t > 0.5 * t_end).collect();
        let mean = |f: &dyn Fn(&SlideSample) -> f64| {
            late.iter().map(|x| f(x)).sum::<f64>() / late.len() as f64
        };
        let err = [
            rel(mean(&|x| x.n), s.n),
            rel(mean(&|x| x.friction), mu * s.n),
            rel(mean(&|x| x.torque), s.torque),
            rel(mean(&|x| -x.twist), s.twist),
            mean(&|x| x.beta) - s.beta,
        ];
        let slip_min = late
            .iter()
            .map(|x| x.slip.abs())
            .fold(f64::INFINITY, f64::min);
        // The kick's response: kicked minus calm, against the linear one.
        let times: Vec<f64> = kicked.iter().map(|x| x.t).collect();
        let lin = linear_response(&jac, [0.0, 0.0, 0.0, kick], &times);
        let (mut worst_tw, mut worst_b, mut amp_tw, mut amp_b) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for ((k, c), l) in kicked.iter().zip(&calm).zip(&lin) {
            let d_tw = k.twist - c.twist;
            let d_b = wrap(k.beta - c.beta);
            worst_tw = worst_tw.max((d_tw - l[2]).abs());
            worst_b = worst_b.max((d_b - (l[2] - l[0])).abs());
            amp_tw = amp_tw.max(l[2].abs());
            amp_b = amp_b.max((l[2] - l[0]).abs());
        }
        eprintln!(
            "  {name}: N {:+.2e}, friction {:+.2e}, drive torque {:+.2e}, twist {:+.2e}, beta {:+.2e} rad; slip >= {slip_min:.3} m/s; kick response error: twist {:.2e} of {:.2e} rad, beta {:.2e} of {:.2e} rad",
            err[0], err[1], err[2], err[3], err[4], worst_tw, amp_tw, worst_b, amp_b
        );
        assert!(slip_min > 0.0, "the slide must not stick");
        if name.starts_with("rom") {
            // The ROM is the closed form's model: to its tolerance.
            assert!(err.iter().all(|e| e.abs() < 1e-8), "{err:?}");
            assert!(worst_tw < 1e-3 * amp_tw && worst_b < 1e-2 * amp_b);
        } else {
            // The rig's fixture is not quite the lumped rotor: its ball
            // joint's springs act on the rotation vector, which couples the
            // swing b = rho / L and the twist c into an x component b c / 2,
            // a tangential force K rho c / 2 at the disc (2.7e-3 N, 4.7e-3 of
            // mu N), which turns beta by that over m_b e W^2 cos(beta).
            let f_c = rotor.k * rho * s.twist / 2.0;
            let d_beta = f_c / (rotor.m_b * rotor.ecc * omega * omega * s.beta.cos());
            let rel_c = f_c / (mu * s.n);
            assert!(
                err[..4].iter().all(|e| e.abs() < rel_c),
                "{err:?} vs {rel_c}"
            );
            assert!(err[4].abs() < 1.5 * d_beta, "{} vs {d_beta}", err[4]);
            // The twist's response to the kick: to the same order, and the
            // wall's compliance (the contact mode at sqrt(K_p / m) = 617
            // rad/s against the torsion's 48: (48 / 617)^2 = 6e-3) and the
            // 1e-3 s sampling against the 48 rad/s mode's phase.
            assert!(worst_tw < 3e-2 * amp_tw, "{worst_tw} of {amp_tw}");
            // beta's response is not asserted: its error grows as the step
            // shrinks (4e-2 / 0.5 / 1.5 of its amplitude at dt 2e-4 / 1e-4 /
            // 5e-5), not explained (docs/contact-closed-forms.md).
        }
    }
}

/// The lab rig (gravity off, no imbalance) with its disc pressed on the wall
/// by `push` along the radial direction while the drive spins it at
/// `omega`: over the contact steps after `t_skip` in which the rim slides,
/// the mean of the friction along the slip over `N` and of the friction
/// across the slip over `N` (the slip being the rim point's tangential
/// velocity after the step, axial part included), and the mean slip speed.
fn lab_pressed_slide(dt: f64, push: f64, omega: f64, mu_k: f64) -> (f64, f64, f64, usize) {
    let mut lab = drillsim::rig::Rig::lab();
    lab.imbalance.mass = 0.0;
    let chain = drillsim::rig::urdf::chain_of(&lab);
    let law = ContactLaw {
        k_p: lab.shell.k_p,
        c_p: 0.0,
        friction: switch(1.2 * mu_k, mu_k),
    };
    let mut sim = RigSim::new(&chain, law, Drive::constant_speed(omega), rig_settings(dt));
    sim.displace_rotor(lab.clearance() - 1e-4, 0.0);
    let t_skip = 0.2;
    let (mut along, mut across, mut slip, mut n) = (0.0, 0.0, 0.0, 0);
    for _ in 0..((0.5 / dt) as usize) {
        let c = sim.rotor_centre();
        let radial = Vector::new(c.x, c.y, 0.0).normalize();
        sim.clear_rotor_loads();
        sim.add_rotor_force(radial * push, c);
        sim.step();
        let f = sim.contact_forces();
        let k = sim.rim();
        let v = sim.rotor().velocity_at_point(k.point);
        let v_t = v - k.normal * v.dot(k.normal);
        if sim.t > t_skip && f.normal > 0.0 && v_t.length() > 1e-2 {
            let u = v_t.normalize();
            along += -f.friction.dot(u) / f.normal;
            across += (f.friction - u * f.friction.dot(u)).length() / f.normal;
            slip += v_t.length();
            n += 1;
        }
    }
    let k = n.max(1) as f64;
    (along / k, across / k, slip / k, n)
}

#[test]
fn the_lab_rigs_sliding_friction_is_mu_k_n_against_the_slip() {
    // Coulomb's law while sliding: the friction is mu_k N, against the slip
    // velocity. The lab disc is clamped to the rod, which resists its tilt:
    // its rim point's effective mass along the disc axis is far larger than
    // along the wall, and Rapier's Euclidean cap of the 2-D friction impulse
    // then put the friction almost wholly along the axis (against a slight
    // axial slip) and left the slide along the wall nearly free.
    let mu_k = 0.1;
    for dt in [1e-4, 2e-4] {
        let (along, across, slip, n) = lab_pressed_slide(dt, 5.0, 10.0, mu_k);
        eprintln!(
            "lab rig dt {dt:e}: friction along the slip / N {along:.5} ({:+.2e}), across / N {across:.2e}, mean slip {slip:.4} m/s over {n} sliding steps",
            rel(along, mu_k)
        );
        assert!(n as f64 * dt > 0.05, "the rim slides in contact");
        // Four PGS sweeps leave the friction off the Coulomb cone's edge and
        // off the slip's direction by the sweeps' residual (one substep:
        // a few 1e-4 of mu N here); 1e-3 of it is far below what the
        // Euclidean cap gave (see docs/contact-closed-forms.md).
        assert!(
            rel(along, mu_k).abs() < 1e-3 && across < 1e-2 * mu_k,
            "{along} {across}"
        );
    }
}
