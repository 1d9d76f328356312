//! Steady states of a [`Hybrid`] system as zeros of a residual: equilibria
//! (`f(x) = 0`), periodic orbits of a forced system (`Phi_T(x) = x`, `T` the
//! forcing period) and of an autonomous one (`Phi_T(x) = x` with `T`
//! unknown and the phase condition `f(x_ref) . (x - x_ref) = 0`), solved by
//! single shooting over whatever events the trajectory meets; their
//! stability from the eigenvalues of `f_x` or the Floquet multipliers (the
//! eigenvalues of the monodromy matrix, saltations included).

use super::flow::{flow, EventRecord, FlowError, FlowSettings};
use super::system::{fd_step, Hybrid};
use nalgebra::{DMatrix, DVector};

/// What kind of steady state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// An equilibrium of the field (in a rotating frame: a relative
    /// equilibrium, e.g. synchronous whirl).
    Equilibrium,
    /// A periodic orbit of a system forced with this period \[s\].
    Forced(f64),
    /// A periodic orbit of an autonomous system, its period unknown.
    Autonomous,
}

/// A steady state with its stability.
#[derive(Debug, Clone)]
pub struct Steady<M> {
    /// The state (on the orbit: its start).
    pub x: Vec<f64>,
    /// The mode it starts in.
    pub mode: M,
    /// Period \[s\] (`0` for an equilibrium).
    pub period: f64,
    /// The parameter.
    pub p: f64,
    /// Floquet multipliers (equilibria: `exp(lambda tau)` over the
    /// reference time `tau` the problem gives), as `(re, im)`, largest modulus first.
    pub multipliers: Vec<(f64, f64)>,
    /// Eigenvalues of `f_x` for an equilibrium, as `(re, im)`.
    pub eigenvalues: Vec<(f64, f64)>,
    /// The events along one period, in order.
    pub events: Vec<EventRecord<M>>,
    /// The monodromy matrix (equilibria: `f_x`).
    pub jacobian: DMatrix<f64>,
}

/// Settings of the Newton corrector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonSettings {
    /// Converged when the scaled residual and step fall below this.
    pub tol: f64,
    /// At most this many iterations.
    pub max_iter: usize,
    /// The flow's tolerances.
    pub flow: FlowSettings,
}

impl Default for NewtonSettings {
    fn default() -> Self {
        NewtonSettings {
            tol: 1e-9,
            max_iter: 12,
            flow: FlowSettings::default(),
        }
    }
}

/// The residual of the steady-state problem and its Jacobian at
/// `u = (x, [T])`, parameter `p`, with the derivative with respect to `p`.
pub(crate) struct Linearised<M> {
    pub(crate) r: DVector<f64>,
    pub(crate) ju: DMatrix<f64>,
    pub(crate) jp: DVector<f64>,
    pub(crate) mode: M,
    pub(crate) jac: DMatrix<f64>,
    pub(crate) events: Vec<EventRecord<M>>,
}

/// A parameterised family of systems `p -> H`.
pub trait Family {
    /// The system.
    type System: Hybrid;
    /// The system at parameter `p`.
    fn at(&self, p: f64) -> Self::System;
    /// The kind of steady state at `p` (a forced period may depend on it).
    fn kind(&self, p: f64) -> Kind;
    /// The reference time of an equilibrium's multipliers at `p` (e.g. one
    /// drive revolution); 1 by default.
    fn reference_time(&self, _p: f64) -> f64 {
        1.0
    }
    /// The typical size of the parameter (its finite-difference step).
    fn parameter_scale(&self) -> f64 {
        1.0
    }
}

/// The number of unknowns besides `p`.
pub(crate) fn unknowns(kind: Kind, n: usize) -> usize {
    match kind {
        Kind::Autonomous => n + 1,
        _ => n,
    }
}

/// The end state of the period map `x -> Phi_T(x)` (no sensitivity).
fn period_map<H: Hybrid>(
    sys: &H,
    x: &[f64],
    period: f64,
    s: &FlowSettings,
) -> Result<Vec<f64>, FlowError> {
    let mode = sys.mode_of(0.0, x);
    Ok(flow(
        sys,
        mode,
        0.0,
        x,
        period,
        false,
        s,
        &[],
        &mut |_: f64, _: &[f64], _| {},
    )?
    .x)
}

fn field_at<H: Hybrid>(sys: &H, x: &[f64]) -> (H::Mode, DVector<f64>) {
    let mode = sys.mode_of(0.0, x);
    let mut f = vec![0.0; sys.dim()];
    sys.field(mode, 0.0, x, &mut f);
    (mode, DVector::from_vec(f))
}

/// The residual (without the phase condition: the caller adds it with
/// `x_ref`) and its Jacobian at `u`, `p`.
pub(crate) fn linearise<F: Family>(
    fam: &F,
    u: &[f64],
    p: f64,
    x_ref: &[f64],
    s: &FlowSettings,
) -> Result<Linearised<<F::System as Hybrid>::Mode>, FlowError> {
    let sys = fam.at(p);
    let n = sys.dim();
    let kind = fam.kind(p);
    let x = &u[..n];
    let hp = fd_step(p, fam.parameter_scale());
    match kind {
        Kind::Equilibrium => {
            let (mode, f) = field_at(&sys, x);
            let jac = sys.jacobian(mode, 0.0, x);
            let mut fp = vec![0.0; n];
            let mut fm = vec![0.0; n];
            fam.at(p + hp).field(mode, 0.0, x, &mut fp);
            fam.at(p - hp).field(mode, 0.0, x, &mut fm);
            let jp = DVector::from_fn(n, |i, _| (fp[i] - fm[i]) / (2.0 * hp));
            Ok(Linearised {
                r: f,
                ju: jac.clone(),
                jp,
                mode,
                jac,
                events: Vec::new(),
            })
        }
        Kind::Forced(_) | Kind::Autonomous => {
            let period = match kind {
                Kind::Forced(t) => t,
                _ => u[n],
            };
            let mode = sys.mode_of(0.0, x);
            let end = flow(
                &sys,
                mode,
                0.0,
                x,
                period,
                true,
                s,
                &[],
                &mut |_: f64, _: &[f64], _| {},
            )?;
            let m = end.phi.expect("a variational flow");
            let r = DVector::from_fn(n, |i, _| end.x[i] - x[i]);
            // d/dp by central differences of the period map (a forced period
            // moves with p too: the family's kind at p +- h).
            let per = |q: f64| match fam.kind(q) {
                Kind::Forced(t) => t,
                _ => period,
            };
            let xp = period_map(&fam.at(p + hp), x, per(p + hp), s)?;
            let xm = period_map(&fam.at(p - hp), x, per(p - hp), s)?;
            let jp = DVector::from_fn(n, |i, _| (xp[i] - xm[i]) / (2.0 * hp));
            let k = unknowns(kind, n);
            let mut ju = DMatrix::zeros(n + (k - n), k);
            ju.view_mut((0, 0), (n, n))
                .copy_from(&(&m - DMatrix::identity(n, n)));
            let mut jp_full = DVector::zeros(n + (k - n));
            jp_full.rows_mut(0, n).copy_from(&jp);
            let mut r_full = DVector::zeros(n + (k - n));
            r_full.rows_mut(0, n).copy_from(&r);
            if kind == Kind::Autonomous {
                let mut fe = vec![0.0; n];
                sys.field(end.mode, period, &end.x, &mut fe);
                for i in 0..n {
                    ju[(i, n)] = fe[i];
                }
                let (_, fref) = field_at(&sys, x_ref);
                for j in 0..n {
                    ju[(n, j)] = fref[j];
                }
                r_full[n] = (0..n).map(|j| fref[j] * (x[j] - x_ref[j])).sum();
            }
            Ok(Linearised {
                r: r_full,
                ju,
                jp: jp_full,
                mode,
                jac: m,
                events: end.events,
            })
        }
    }
}

/// The residual of the steady-state problem at `u = (x, [T])`, parameter
/// `p`, without its Jacobian: one flow of the state alone (no variational
/// equations), for the chord iterations of the corrector.
pub(crate) fn residual<F: Family>(
    fam: &F,
    u: &[f64],
    p: f64,
    x_ref: &[f64],
    s: &FlowSettings,
) -> Result<DVector<f64>, FlowError> {
    let sys = fam.at(p);
    let n = sys.dim();
    let kind = fam.kind(p);
    let x = &u[..n];
    match kind {
        Kind::Equilibrium => Ok(field_at(&sys, x).1),
        Kind::Forced(_) | Kind::Autonomous => {
            let period = match kind {
                Kind::Forced(t) => t,
                _ => u[n],
            };
            let end = period_map(&sys, x, period, s)?;
            let k = unknowns(kind, n);
            let mut r = DVector::zeros(k);
            for i in 0..n {
                r[i] = end[i] - x[i];
            }
            if kind == Kind::Autonomous {
                let (_, fref) = field_at(&sys, x_ref);
                r[n] = (0..n).map(|j| fref[j] * (x[j] - x_ref[j])).sum();
            }
            Ok(r)
        }
    }
}

/// Eigenvalues of a square matrix as `(re, im)`, largest modulus first.
pub fn eigenvalues(a: &DMatrix<f64>) -> Vec<(f64, f64)> {
    let mut ev: Vec<(f64, f64)> = a
        .clone()
        .complex_eigenvalues()
        .iter()
        .map(|z| (z.re, z.im))
        .collect();
    ev.sort_by(|a, b| {
        b.0.hypot(b.1)
            .total_cmp(&a.0.hypot(a.1))
            .then(b.1.total_cmp(&a.1))
    });
    ev
}

/// The steady state at `u`, `p` with its stability (from a converged linearisation).
pub(crate) fn steady_of<F: Family>(
    fam: &F,
    u: &[f64],
    p: f64,
    lin: Linearised<<F::System as Hybrid>::Mode>,
) -> Steady<<F::System as Hybrid>::Mode> {
    let n = fam.at(p).dim();
    let kind = fam.kind(p);
    let (period, multipliers, eigen) = match kind {
        Kind::Equilibrium => {
            let ev = eigenvalues(&lin.jac);
            let tau = fam.reference_time(p);
            let mu = ev
                .iter()
                .map(|&(re, im)| {
                    let r = (re * tau).exp();
                    (r * (im * tau).cos(), r * (im * tau).sin())
                })
                .collect();
            (0.0, mu, ev)
        }
        Kind::Forced(t) => (t, eigenvalues(&lin.jac), Vec::new()),
        Kind::Autonomous => (u[n], eigenvalues(&lin.jac), Vec::new()),
    };
    let mut multipliers: Vec<(f64, f64)> = multipliers;
    multipliers.sort_by(|a, b| {
        b.0.hypot(b.1)
            .total_cmp(&a.0.hypot(a.1))
            .then(b.1.total_cmp(&a.1))
    });
    Steady {
        x: u[..n].to_vec(),
        mode: lin.mode,
        period,
        p,
        multipliers,
        eigenvalues: eigen,
        events: lin.events,
        jacobian: lin.jac,
    }
}

/// Whether a steady state is stable: every multiplier inside the unit circle
/// (an autonomous orbit's trivial multiplier at 1 aside; equilibria: every
/// eigenvalue in the left half plane), with a margin `tol`.
pub fn is_stable<M>(s: &Steady<M>, kind: Kind, tol: f64) -> bool {
    match kind {
        Kind::Equilibrium => s.eigenvalues.iter().all(|&(re, _)| re < tol),
        Kind::Forced(_) => s.multipliers.iter().all(|&(a, b)| a.hypot(b) < 1.0 + tol),
        Kind::Autonomous => {
            // Drop the multiplier nearest +1 (the orbit's time shift).
            let trivial = nontrivial_index(&s.multipliers);
            s.multipliers
                .iter()
                .enumerate()
                .filter(|&(i, _)| Some(i) != trivial)
                .all(|(_, &(a, b))| a.hypot(b) < 1.0 + tol)
        }
    }
}

/// The index of the multiplier nearest `+1` (an autonomous orbit's trivial one).
pub fn nontrivial_index(mu: &[(f64, f64)]) -> Option<usize> {
    mu.iter()
        .enumerate()
        .min_by(|a, b| {
            let da = (a.1 .0 - 1.0).hypot(a.1 .1);
            let db = (b.1 .0 - 1.0).hypot(b.1 .1);
            da.total_cmp(&db)
        })
        .map(|(i, _)| i)
}

/// Solves `G(u) = 0` at fixed `p` by Newton from the guess `u0` (for an
/// autonomous orbit, `u0 = (x, T)` and the phase condition against `x_ref`).
pub fn correct<F: Family>(
    fam: &F,
    u0: &[f64],
    p: f64,
    settings: &NewtonSettings,
) -> Result<Steady<<F::System as Hybrid>::Mode>, String> {
    let n = fam.at(p).dim();
    let x_ref = u0[..n].to_vec();
    let mut u = u0.to_vec();
    for _ in 0..settings.max_iter {
        let lin = linearise(fam, &u, p, &x_ref, &settings.flow).map_err(|e| e.to_string())?;
        let du = lin
            .ju
            .clone()
            .lu()
            .solve(&(-&lin.r))
            .ok_or("singular Jacobian in the corrector")?;
        let sys = fam.at(p);
        let scaled = |v: &DVector<f64>| {
            (0..v.len())
                .map(|i| v[i].abs() / if i < n { sys.scale(i) } else { 1.0 })
                .fold(0.0, f64::max)
        };
        let (rn, dn) = (scaled(&lin.r), scaled(&du));
        for (ui, d) in u.iter_mut().zip(du.iter()) {
            *ui += d;
        }
        if rn < settings.tol && dn < settings.tol {
            let lin = linearise(fam, &u, p, &u[..n], &settings.flow).map_err(|e| e.to_string())?;
            return Ok(steady_of(fam, &u, p, lin));
        }
        if !rn.is_finite() {
            return Err("the residual became non-finite".into());
        }
    }
    Err(format!(
        "Newton did not converge in {} iterations",
        settings.max_iter
    ))
}
