//! (b) The no-tension spring-dashpot under a steady load: its closed form,
//! and the engines pressed on the flat wall or whirling on the curved one.

use super::*;

// ---------------------------------------------------------------------------
// A no-tension spring-dashpot wall under a steady load: the closed form.

/// The normal motion of a mass pressed on a no-tension linear spring-dashpot
/// wall by a constant load: penetration `x`, `x'' = g - f(x, x')` with the
/// contact force per mass `f = w^2 x + 2 z w x'` while `x > 0` and `f > 0`,
/// else 0 (the contact re-engages inside the wall once `f` turns positive).
#[derive(Clone, Copy, Debug)]
struct LoadedWall {
    w: f64,
    z: f64,
    g: f64,
}

/// What a contact phase does.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase1 {
    /// The force reaches zero at time t with (x, x').
    Ends(f64, f64, f64),
    /// The force stays positive: the contact is sustained.
    Sustained,
}

impl LoadedWall {
    fn wd(&self) -> f64 {
        self.w * (1.0 - self.z * self.z).sqrt()
    }

    /// The contact phase from (x0, v0) (force >= 0): in closed form,
    /// `x = g/w^2 + e^(-z w t) (A cos wd t + B sin wd t)`.
    fn contact(&self, x0: f64, v0: f64) -> Phase1 {
        let (w, z, g, wd) = (self.w, self.z, self.g, self.wd());
        let a = x0 - g / (w * w);
        let b = (v0 + z * w * a) / wd;
        let state = |t: f64| {
            let (s, c) = (wd * t).sin_cos();
            let ex = (-z * w * t).exp();
            let u = ex * (a * c + b * s);
            let ud = ex * ((-z * w * a + wd * b) * c + (-z * w * b - wd * a) * s);
            (g / (w * w) + u, ud)
        };
        let force = |t: f64| {
            let (x, xd) = state(t);
            w * w * x + 2.0 * z * w * xd
        };
        // The force oscillates about g with an envelope decaying as e^(-z w t).
        let amp = (a * a + b * b).sqrt() * w * w * (1.0 + 2.0 * z) * 1.0001;
        let h = PI / (64.0 * wd);
        let mut t = 0.0;
        // At an onset from outside f(0) = 2 z w v0 > 0; at a re-engagement
        // f(0) = 0 and rising: start just after.
        let mut f_prev = force(h * 1e-6).max(0.0);
        loop {
            let t1 = t + h;
            let f1 = force(t1);
            if f1 < 0.0 && f_prev >= 0.0 {
                let (mut lo, mut hi) = (t, t1);
                for _ in 0..200 {
                    let m = 0.5 * (lo + hi);
                    if force(m) >= 0.0 {
                        lo = m;
                    } else {
                        hi = m;
                    }
                }
                let (x, xd) = state(hi);
                return Phase1::Ends(hi, x, xd);
            }
            if g > 0.0 && amp * (-z * w * t1).exp() < g {
                return Phase1::Sustained;
            }
            if g == 0.0 && t1 * wd > 4.0 * PI {
                panic!("an unloaded contact must end within a period");
            }
            f_prev = f1;
            t = t1;
        }
    }

    /// The motion from an impact at speed `v` at time `t0` on: the times at
    /// which the disc leaves and re-enters the wall, the impact speeds, and
    /// the time from which the contact is sustained (None: it leaves for good,
    /// unloaded).
    fn bounces(&self, t0: f64, v: f64) -> Bounces {
        let mut out = Bounces {
            impacts: vec![(t0, v)],
            exits: vec![],
            sustained_from: None,
        };
        let (mut t, mut x, mut xd) = (t0, 0.0, v);
        for _ in 0..10_000 {
            match self.contact(x, xd) {
                Phase1::Sustained => {
                    out.sustained_from = Some(out.impacts.last().unwrap().0);
                    return out;
                }
                Phase1::Ends(dt, xs, vs) => {
                    t += dt;
                    let g = self.g;
                    // Free: x = xs + vs s + g s^2 / 2; the force per mass
                    // w^2 x + 2 z w x' returns to zero at s*.
                    let s_star = if g > 0.0 {
                        -2.0 * (vs + 2.0 * self.z * g / self.w) / g
                    } else {
                        f64::INFINITY
                    };
                    let disc = vs * vs - 2.0 * g * xs;
                    let s_exit = if g > 0.0 {
                        if disc > 0.0 {
                            (-vs - disc.sqrt()) / g
                        } else {
                            f64::INFINITY
                        }
                    } else {
                        -xs / vs
                    };
                    if s_exit < s_star {
                        let u = if g > 0.0 { disc.sqrt() } else { -vs };
                        out.exits.push((t + s_exit, u));
                        if g == 0.0 {
                            return out;
                        }
                        t += s_exit + 2.0 * u / g;
                        out.impacts.push((t, u));
                        x = 0.0;
                        xd = u;
                    } else {
                        t += s_star;
                        x = xs + vs * s_star + 0.5 * g * s_star * s_star;
                        xd = vs + g * s_star;
                    }
                }
            }
        }
        panic!("no end to the bounces");
    }

    /// The smallest impact speed from which the contact separates (below it,
    /// the first contact is sustained), by bisection on the closed form.
    fn separation_threshold(&self) -> f64 {
        let (mut lo, mut hi) = (0.0, 100.0 * self.g / self.w);
        for _ in 0..100 {
            let m = 0.5 * (lo + hi);
            if self.contact(0.0, m) == Phase1::Sustained {
                lo = m;
            } else {
                hi = m;
            }
        }
        hi
    }
}

#[derive(Debug)]
struct Bounces {
    impacts: Vec<(f64, f64)>,
    exits: Vec<(f64, f64)>,
    sustained_from: Option<f64>,
}

#[test]
fn the_loaded_wall_closed_form_has_the_unloaded_restitution_and_a_finite_settling() {
    // Self-checks of the closed form (no engine): without load it rebounds
    // with restitution_for_zeta's restitution (Schwager and Poeschel), and
    // under load it settles after finitely many bounces.
    for e in [0.5, 0.9] {
        let z = zeta_for_restitution(e);
        let wall = LoadedWall {
            w: 600.0,
            z,
            g: 0.0,
        };
        let b = wall.bounces(0.0, 0.1);
        let cor = b.exits[0].1 / 0.1;
        assert!((cor - restitution_for_zeta(z)).abs() < 1e-9, "{cor} vs {e}");
        let loaded = LoadedWall { g: 1.0, ..wall };
        let b = loaded.bounces(0.0, 0.1);
        assert!(b.sustained_from.is_some());
        eprintln!(
            "e {e}: {} bounces, sustained from {:.4} s, threshold {:.4e} m/s (g/w {:.3e})",
            b.exits.len(),
            b.sustained_from.unwrap(),
            loaded.separation_threshold(),
            loaded.g / loaded.w
        );
    }
}

// ---------------------------------------------------------------------------
// (b) Engines under a steady load.

/// When an engine's disc left the wall (gap turned positive) and came back
/// (gap turned non-positive), and the contact forces after `settled`.
#[derive(Debug, Default)]
pub(super) struct Record {
    exits: Vec<f64>,
    impacts: Vec<f64>,
    /// (t, N) in contact after the settling.
    late_normal: Vec<(f64, f64)>,
}

impl Record {
    fn push(&mut self, t: f64, was_out: bool, out: bool) {
        if out && !was_out {
            self.exits.push(t);
        } else if !out && was_out {
            self.impacts.push(t);
        }
    }
}

/// The disc pressed on the flat wall by a constant force `f` from rest at
/// `gap0`, sliding along it with the rim slip `slip` (spin, no centre
/// motion along the wall).
fn rig_pressed(
    f: f64,
    gap0: f64,
    e: f64,
    friction: FrictionLaw,
    slip: f64,
    dt: f64,
    t_end: f64,
) -> Record {
    let x0 = FLAT - R - gap0;
    let chain = disc_chain([x0, 0.0, 0.0], FLAT, e, Rotor::default());
    let mut sim = rig(&chain, friction, 0.0, rig_settings(dt));
    set_motion(&mut sim, Vector::ZERO, slip / R);
    let c = sim.rotor_centre();
    sim.add_rotor_force(Vector::new(f, 0.0, 0.0), c);
    let mut rec = Record::default();
    let mut out = true;
    for k in 0..((t_end / dt) as usize) {
        sim.step();
        let now_out = sim.rim().gap > 0.0;
        rec.push(sim.t, out, now_out);
        out = now_out;
        if k as f64 * dt > 0.5 * t_end {
            rec.late_normal.push((sim.t, sim.contact_forces().normal));
        }
    }
    rec
}

/// The disc on the lab shell's wall (frictionless), moving along it at
/// `v_t` and outward at `v_n`: its centripetal load `v_t^2 / rho` presses it
/// on the wall.
pub(super) fn rig_whirl(
    v_n: f64,
    v_t: f64,
    e: f64,
    friction: FrictionLaw,
    dt: f64,
    t_end: f64,
) -> (Record, Vec<Sample>) {
    let chain = disc_chain([0.0; 3], R_SHELL, e, Rotor::default());
    let mut sim = rig(&chain, friction, 0.0, rig_settings(dt));
    let rho = R_SHELL - R - 1e-9;
    set_bend(&mut sim, [0.0, -(rho / ARM).asin(), 0.0]);
    set_motion(&mut sim, Vector::new(v_n, v_t, 0.0), 0.0);
    let mut rec = Record::default();
    let mut samples = Vec::new();
    let mut out = true;
    let every = ((1e-3 / dt).round() as usize).max(1);
    for k in 0..((t_end / dt) as usize) {
        sim.step();
        let now_out = sim.rim().gap > 0.0;
        rec.push(sim.t, out, now_out);
        out = now_out;
        if k as f64 * dt > 0.5 * t_end {
            rec.late_normal.push((sim.t, sim.contact_forces().normal));
        }
        if k % every == 0 {
            samples.push(sim.sample());
        }
    }
    (rec, samples)
}

pub(super) fn rom_whirl(
    v_n: f64,
    v_t: f64,
    e: f64,
    friction: FrictionLaw,
    t_end: f64,
) -> (Record, Vec<Sample>) {
    let p = rom_params(R_SHELL, Rotor::default());
    let sys = rom_system(p, e, friction, 0.0);
    let rho = p.clearance() - 1e-9;
    let y0 = Phase {
        q: [rho, 0.0, 0.0, 0.0],
        v: [v_n, v_t, 0.0, 0.0],
    };
    let s = rom_run(&sys, y0, t_end, 1e5);
    let mut rec = Record::default();
    let mut out = true;
    for x in &s {
        let now_out = x.rho < p.clearance();
        rec.push(x.t, out, now_out);
        out = now_out;
        if x.t > 0.5 * t_end {
            rec.late_normal.push((x.t, x.f_n));
        }
    }
    (rec, s)
}

/// The engine's exits against the closed form's: the largest error of an
/// exit time \[s\] (None when the counts differ).
fn exit_error(rec: &Record, want: &Bounces) -> Option<f64> {
    if rec.exits.len() != want.exits.len() {
        return None;
    }
    Some(
        rec.exits
            .iter()
            .zip(&want.exits)
            .map(|(a, b)| (a - b.0).abs())
            .fold(0.0, f64::max),
    )
}

fn late_stats(rec: &Record) -> (f64, f64) {
    let n = rec.late_normal.len() as f64;
    let mean = rec.late_normal.iter().map(|x| x.1).sum::<f64>() / n;
    let min = rec
        .late_normal
        .iter()
        .map(|x| x.1)
        .fold(f64::INFINITY, f64::min);
    (mean, min)
}

#[test]
fn a_disc_pressed_on_the_wall_settles_in_finite_time_without_chatter() {
    // Constant force f from rest at gap0: first impact at t1 = sqrt(2 gap0 m / f)
    // with v1 = sqrt(2 f gap0 / m); then the closed form of the loaded wall.
    for (f, e, slip, mu) in [
        (2.0, 0.5, 0.0, 0.3),
        (2.0, 0.9, 0.0, 0.3),
        (0.5, 0.7, 0.5, 0.3),
    ] {
        let gap0 = 1e-3;
        let g = f / M;
        let (t1, v1) = ((2.0 * gap0 / g).sqrt(), (2.0 * g * gap0).sqrt());
        let wall = LoadedWall {
            w: (K_P / M).sqrt(),
            z: zeta_for_restitution(e),
            g,
        };
        let want = wall.bounces(t1, v1);
        let rigid_t_inf = t1 + 2.0 * v1 * e / (g * (1.0 - e));
        let ts = want.sustained_from.expect("settles");
        eprintln!(
            "F {f} N, e {e}, slip {slip} m/s: closed form {} bounces, sustained from {:.5} s (rigid-ball limit t_inf {:.5} s); threshold speed {:.4e} m/s, V1 = v1 w / g = {:.2}",
            want.exits.len(),
            ts,
            rigid_t_inf,
            wall.separation_threshold(),
            v1 * wall.w / g
        );
        let t_end = 2.0 * ts + 0.4;
        for dt in [5e-5, 1e-4, 2e-4] {
            let rec = rig_pressed(f, gap0, e, switch(1.2 * mu, mu), slip, dt, t_end);
            let (mean, min) = late_stats(&rec);
            let err = exit_error(&rec, &want);
            let last = rec.impacts.last().copied().unwrap_or(f64::NAN);
            eprintln!(
                "  rapier dt {dt:e}: {} bounces, exit-time error {}, sustained from {:.5} s ({:+.2} ms), later N mean {:.5} N ({:+.2e}), min {:.4} N",
                rec.exits.len(),
                err.map(|x| format!("{:.3} ms", 1e3 * x)).unwrap_or("-".into()),
                last,
                1e3 * (last - ts),
                mean,
                rel(mean, f),
                min
            );
            // A fixed step's impulse error dt / T_c (the impact test) moves
            // each rebound speed, so each flight time, by (1 + e) / e of it;
            // the start and end are found to a step each.
            // Asserted at dt = 5e-5; at 1e-4 and 2e-4 Rapier loses the last
            // bounce of the e = 0.9 press (its impact speed 26 % above the
            // threshold: the loaded low-speed restitution is too low there,
            // an open defect that docs/contact-closed-forms.md tabulates).
            let tol = dt / (PI * (M / K_P).sqrt());
            let agree = bounces_agree(&rec, &want, wall.separation_threshold(), e, tol);
            if dt <= 5e-5 {
                assert!(agree, "{:?}", rec.exits);
                let bound = tol * (1.0 + e) / e * (ts - t1) + 2.0 * dt;
                assert!((last - ts).abs() < bound, "{last} vs {ts} (bound {bound})");
            }
            // The contact is sustained (no chatter): the force stays near F.
            // Its mean is off F by 1e-3 to 2e-3 (the sign changing with dt,
            // not explained; tabulated), inside 5e-3.
            assert!(rel(mean, f).abs() < 5e-3 && min > 0.5 * f, "{mean} {min}");
            assert!(
                rec.exits.len() < want.exits.len() + 2,
                "a chatter: {:?}",
                rec.exits
            );
        }
    }
}

#[test]
fn a_whirling_disc_settles_on_the_curved_wall_in_finite_time() {
    // The centripetal load of a slide along the wall at v_t, g = v_t^2 / rho,
    // on the loaded-wall closed form (frictionless: v_t stays); its
    // variation with the penetration, -3 g / rho per metre, softens the
    // contact spring.
    let rho = R_SHELL - R;
    for (v_n, v_t, e) in [
        (0.1, 0.2, 0.7),
        (0.1, 0.5, 0.7),
        (0.05, 0.5, 0.9),
        (0.02, 1.0, 0.5),
    ] {
        let g = v_t * v_t / rho;
        let w = (K_P / M - 3.0 * g / rho).sqrt();
        let wall = LoadedWall {
            w,
            z: zeta_for_restitution(e) * (K_P / M).sqrt() / w,
            g,
        };
        let want = wall.bounces(0.0, v_n);
        let ts = want.sustained_from.expect("settles");
        let threshold = wall.separation_threshold();
        let rigid = 2.0 * v_n * e / (g * (1.0 - e));
        eprintln!(
            "v_n {v_n}, v_t {v_t}, e {e}: g {g:.3} m/s^2, V = v_n w / g = {:.3}; closed form {} bounces, sustained from {:.5} s (rigid limit {:.5} s), threshold {:.4e} m/s",
            v_n * w / g,
            want.exits.len(),
            ts,
            rigid,
            wall.separation_threshold()
        );
        let t_end = 2.0 * ts + 0.1;
        let (rec, _) = rom_whirl(v_n, v_t, e, switch(0.0, 0.0), t_end);
        let last = rec.impacts.last().copied().unwrap_or(0.0);
        let (mean, _) = late_stats(&rec);
        eprintln!(
            "  rom.exact3: {} bounces, exit-time error {}, sustained from {:.5} s ({:+.3} ms), later N {:.4} N (m v_t^2/rho {:.4} N)",
            rec.exits.len(),
            exit_error(&rec, &want).map(|x| format!("{:.3} ms", 1e3 * x)).unwrap_or("-".into()),
            last,
            1e3 * (last - ts),
            mean,
            M * g
        );
        assert!(
            bounces_agree(&rec, &want, threshold, e, 1e-3),
            "{:?}",
            rec.exits
        );
        for dt in [5e-5, 1e-4, 2e-4] {
            let (rec, _) = rig_whirl(v_n, v_t, e, switch(0.0, 0.0), dt, t_end);
            let last = rec.impacts.last().copied().unwrap_or(0.0);
            let (mean, min) = late_stats(&rec);
            eprintln!(
                "  rapier dt {dt:e}: {} bounces, exit-time error {}, sustained from {:.5} s ({:+.3} ms), later N {:.4} N, min {:.4} N",
                rec.exits.len(),
                exit_error(&rec, &want).map(|x| format!("{:.3} ms", 1e3 * x)).unwrap_or("-".into()),
                last,
                1e3 * (last - ts),
                mean,
                min
            );
            // The impulse error of a fixed step, dt / T_c (the impact test).
            // Asserted at dt = 5e-5; at 1e-4 Rapier loses the last bounce of
            // the e = 0.9 case (as in the press on the flat wall; tabulated).
            let tol = dt / (PI * (M / K_P).sqrt());
            let agree = bounces_agree(&rec, &want, threshold, e, tol);
            if dt <= 5e-5 {
                assert!(agree, "{:?}", rec.exits);
            }
            assert!(min > 0.5 * M * g, "the contact is sustained: {min}");
        }
    }
}

/// The engine's bounce count against the closed form's: equal, but for
/// the closed form's impacts whose speed is within the engine's restitution
/// error of the separation threshold (an impulse error `tol` moves the
/// rebound speed by `tol (1 + e) / e` of itself): each of those may go
/// either way.
fn bounces_agree(rec: &Record, want: &Bounces, threshold: f64, e: f64, tol: f64) -> bool {
    let band = tol * (1.0 + e) / e;
    let ambiguous = want
        .impacts
        .iter()
        .filter(|(_, u)| (u / threshold - 1.0).abs() < band)
        .count();
    let margin = want
        .impacts
        .iter()
        .map(|(_, u)| (u / threshold - 1.0).abs())
        .fold(f64::INFINITY, f64::min);
    let diff = (rec.exits.len() as i64 - want.exits.len() as i64).unsigned_abs() as usize;
    eprintln!(
        "    bounces {} vs {}; closest impact to the threshold {margin:.2e} of it, band {band:.2e}",
        rec.exits.len(),
        want.exits.len()
    );
    diff <= ambiguous
}
