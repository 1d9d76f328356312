//! The flow map of a [`Hybrid`] system with its sensitivity: the state and,
//! on request, the fundamental matrix `Phi = dx(t)/dx(t0)` integrated
//! together (the variational equations `Phi' = f_x Phi`) by Dormand-Prince
//! 8(5,3), every guard crossing located on the dense output and `Phi`
//! carried across it by the event's saltation matrix
//! ([`super::system::saltation`]). The sequence of events is whatever the
//! trajectory meets: no segment signature is fixed beforehand.

// Stage loops index the tableau and the stages by the same numbers.
#![allow(clippy::needless_range_loop)]

use super::system::{saltation, Hybrid};
use crate::rom::dop853::{tableau, Tableau};
use nalgebra::DMatrix;

/// Tolerances and limits of a flow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlowSettings {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance (times each component's [`Hybrid::scale`]).
    pub atol: f64,
    /// Largest step \[s\] (`inf`: none).
    pub h_max: f64,
    /// At most this many events (a chattering trajectory fails).
    pub max_events: usize,
}

impl Default for FlowSettings {
    fn default() -> Self {
        FlowSettings {
            rtol: 1e-10,
            atol: 1e-12,
            h_max: f64::INFINITY,
            max_events: 1_000,
        }
    }
}

/// One event met along a flow.
#[derive(Debug, Clone, PartialEq)]
pub struct EventRecord<M> {
    /// Time \[s\].
    pub t: f64,
    /// The mode that ended.
    pub from: M,
    /// Which of its guards reached zero.
    pub guard: usize,
    /// Its name.
    pub name: &'static str,
    /// The mode after the event.
    pub to: M,
}

/// Where a flow ended.
#[derive(Debug, Clone)]
pub struct FlowEnd<M> {
    /// Final state.
    pub x: Vec<f64>,
    /// Final mode.
    pub mode: M,
    /// `dx(t1)/dx(t0)`, if requested.
    pub phi: Option<DMatrix<f64>>,
    /// The events in order.
    pub events: Vec<EventRecord<M>>,
    /// Accepted steps.
    pub steps: usize,
}

/// What a flow reports along the way: each accepted step's end and each
/// event (`observe(t, x, mode)`), and the states at requested times.
pub trait Observer<M> {
    /// A state on the trajectory (step ends, events, requested times).
    fn state(&mut self, t: f64, x: &[f64], mode: M);
}

impl<M, F: FnMut(f64, &[f64], M)> Observer<M> for F {
    fn state(&mut self, t: f64, x: &[f64], mode: M) {
        self(t, x, mode)
    }
}

/// Why a flow failed.
#[derive(Debug, Clone, PartialEq)]
pub struct FlowError {
    /// Time reached.
    pub t: f64,
    /// What went wrong.
    pub reason: String,
}

impl std::fmt::Display for FlowError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "flow failed at t = {}: {}", self.t, self.reason)
    }
}

/// Integrates `sys` from `(t0, x0)` in `mode0` to `t1`, with the fundamental
/// matrix if `variational`; `samples` (increasing, inside `[t0, t1]`) are
/// reported to `observer` as well as every step end and event.
#[allow(clippy::too_many_arguments)]
pub fn flow<H: Hybrid>(
    sys: &H,
    mode0: H::Mode,
    t0: f64,
    x0: &[f64],
    t1: f64,
    variational: bool,
    settings: &FlowSettings,
    samples: &[f64],
    observer: &mut dyn Observer<H::Mode>,
) -> Result<FlowEnd<H::Mode>, FlowError> {
    let n = sys.dim();
    let mut st = Stepper::new(sys, variational, settings);
    let mut mode = mode0;
    let mut phi = variational.then(|| DMatrix::<f64>::identity(n, n));
    let mut events = Vec::new();
    let mut t = t0;
    let mut x = x0.to_vec();
    let mut next_sample = samples
        .iter()
        .position(|&s| s >= t0)
        .unwrap_or(samples.len());
    let mut g0 = Vec::new();
    let mut g1 = Vec::new();
    let mut restarts_here = 0usize;
    observer.state(t, &x, mode);
    while next_sample < samples.len() && samples[next_sample] <= t0 {
        next_sample += 1;
    }
    'segments: loop {
        // (Re)start: the guards of the mode must be positive, or the mode
        // changes now (a state on a boundary, a grazing start).
        sys.guards(mode, t, &x, &mut g0);
        if let Some(i) = g0.iter().position(|&g| g < -1e-14) {
            restarts_here += 1;
            if restarts_here > 20 {
                return Err(FlowError {
                    t,
                    reason: format!("mode chattering in {mode:?} at its start"),
                });
            }
            let (next, xr) = apply_event(sys, mode, i, t, &x, phi.as_mut());
            events.push(EventRecord {
                t,
                from: mode,
                guard: i,
                name: sys.guard_name(mode, i),
                to: next,
            });
            mode = next;
            x = xr;
            continue;
        }
        let mut armed: Vec<bool> = g0.iter().map(|&g| g > 0.0).collect();
        st.restart(mode, t, &x, phi.as_ref());
        loop {
            if t >= t1 {
                if let Some(p) = phi.as_mut() {
                    copy_phi(&st.y[n..], p);
                }
                break 'segments;
            }
            let h = st.h.min(t1 - t);
            let accepted = st
                .step(mode, t, h)
                .map_err(|reason| FlowError { t, reason })?;
            if !accepted {
                continue;
            }
            let t_new = t + h;
            sys.guards(mode, t_new, &st.y_new[..n], &mut g1);
            // The earliest armed guard crossing in (t, t_new].
            let mut event: Option<(f64, usize)> = None;
            for i in 0..g1.len() {
                if armed[i] && g1[i] <= 0.0 {
                    let te = st.locate(sys, mode, i, (t, g0[i]), (t_new, g1[i]));
                    if event.is_none_or(|(t_e, _)| te < t_e) {
                        event = Some((te, i));
                    }
                }
            }
            let t_end = event.map_or(t_new, |(te, _)| te);
            while next_sample < samples.len() && samples[next_sample] <= t_end {
                let ts = samples[next_sample];
                let ys = st.dense(ts);
                observer.state(ts, &ys[..n], mode);
                next_sample += 1;
            }
            match event {
                None => {
                    st.accept(mode, t_new);
                    t = t_new;
                    x.copy_from_slice(&st.y[..n]);
                    for (a, &g) in armed.iter_mut().zip(&g1) {
                        *a |= g > 0.0;
                    }
                    std::mem::swap(&mut g0, &mut g1);
                    observer.state(t, &x, mode);
                    restarts_here = 0;
                }
                Some((te, i)) => {
                    let ye = st.dense(te);
                    x.copy_from_slice(&ye[..n]);
                    if let Some(p) = phi.as_mut() {
                        copy_phi(&ye[n..], p);
                    }
                    observer.state(te, &x, mode);
                    let (next, xr) = apply_event(sys, mode, i, te, &x, phi.as_mut());
                    events.push(EventRecord {
                        t: te,
                        from: mode,
                        guard: i,
                        name: sys.guard_name(mode, i),
                        to: next,
                    });
                    if events.len() > settings.max_events {
                        return Err(FlowError {
                            t: te,
                            reason: format!("more than {} events", settings.max_events),
                        });
                    }
                    restarts_here = if te == t { restarts_here + 1 } else { 0 };
                    if restarts_here > 20 {
                        return Err(FlowError {
                            t: te,
                            reason: "mode chattering: 20 events at one time".into(),
                        });
                    }
                    mode = next;
                    x = xr;
                    t = te;
                    observer.state(t, &x, mode);
                    continue 'segments;
                }
            }
        }
    }
    Ok(FlowEnd {
        x,
        mode,
        phi,
        events,
        steps: st.steps,
    })
}

/// The jump of guard `i` at `(t, x)`, `phi` carried across by the saltation matrix.
fn apply_event<H: Hybrid>(
    sys: &H,
    mode: H::Mode,
    i: usize,
    t: f64,
    x: &[f64],
    phi: Option<&mut DMatrix<f64>>,
) -> (H::Mode, Vec<f64>) {
    if let Some(p) = phi {
        let s = saltation(sys, mode, i, t, x);
        *p = s * &*p;
    }
    sys.jump(mode, i, t, x)
}

fn copy_phi(src: &[f64], phi: &mut DMatrix<f64>) {
    phi.as_mut_slice().copy_from_slice(src);
}

/// DOP853 on the state with (optionally) its fundamental matrix, column-major
/// after it.
struct Stepper<'a, H: Hybrid> {
    sys: &'a H,
    tab: Tableau,
    n: usize,
    variational: bool,
    rtol: f64,
    atol: f64,
    h_max: f64,
    h: f64,
    t_prev: f64,
    h_prev: f64,
    /// Current augmented state, its derivative, and the step's result.
    y: Vec<f64>,
    f: Vec<f64>,
    y_new: Vec<f64>,
    f_new: Vec<f64>,
    y_prev: Vec<f64>,
    k: Vec<Vec<f64>>,
    cont: Vec<Vec<f64>>,
    dense_ready: bool,
    last_rejected: bool,
    steps: usize,
    mode_of_k: Option<H::Mode>,
}

impl<'a, H: Hybrid> Stepper<'a, H> {
    fn new(sys: &'a H, variational: bool, s: &FlowSettings) -> Self {
        let n = sys.dim();
        let m = if variational { n + n * n } else { n };
        Stepper {
            sys,
            tab: tableau(),
            n,
            variational,
            rtol: s.rtol,
            atol: s.atol,
            h_max: s.h_max,
            h: 0.0,
            t_prev: 0.0,
            h_prev: 0.0,
            y: vec![0.0; m],
            f: vec![0.0; m],
            y_new: vec![0.0; m],
            f_new: vec![0.0; m],
            y_prev: vec![0.0; m],
            k: vec![vec![0.0; m]; 16],
            cont: vec![vec![0.0; m]; 8],
            dense_ready: false,
            last_rejected: false,
            steps: 0,
            mode_of_k: None,
        }
    }

    /// The augmented field: `f(x)` and `f_x Phi`.
    fn rhs(&self, mode: H::Mode, t: f64, y: &[f64], out: &mut [f64]) {
        let n = self.n;
        self.sys.field(mode, t, &y[..n], &mut out[..n]);
        if self.variational {
            let a = self.sys.jacobian(mode, t, &y[..n]);
            let phi = nalgebra::DMatrixView::from_slice(&y[n..], n, n);
            let prod = a * phi;
            out[n..].copy_from_slice(prod.as_slice());
        }
    }

    fn restart(&mut self, mode: H::Mode, t: f64, x: &[f64], phi: Option<&DMatrix<f64>>) {
        let n = self.n;
        self.y[..n].copy_from_slice(x);
        if let Some(p) = phi {
            self.y[n..].copy_from_slice(p.as_slice());
        }
        let y = self.y.clone();
        let mut f = vec![0.0; y.len()];
        self.rhs(mode, t, &y, &mut f);
        self.f = f;
        // Hairer's initial step guess from the field's size, kept small.
        let mut d0: f64 = 0.0;
        let mut d1: f64 = 0.0;
        for i in 0..n {
            let sk = self.atol * self.sys.scale(i) + self.rtol * x[i].abs();
            d0 = d0.max((x[i] / sk).abs());
            d1 = d1.max((self.f[i] / sk).abs());
        }
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        self.h = h0.min(self.h_max).max(1e-12);
        self.t_prev = t;
        self.dense_ready = false;
        self.last_rejected = false;
        self.mode_of_k = Some(mode);
    }

    /// One attempt of length `h` from `t`; the result in `y_new`.
    fn step(&mut self, mode: H::Mode, t: f64, h: f64) -> Result<bool, String> {
        if h < 1e-15 * t.abs().max(1e-3) {
            return Err(format!("step size {h:e} too small"));
        }
        self.steps += 1;
        let m = self.y.len();
        self.k[0].copy_from_slice(&self.f);
        let mut ys = vec![0.0; m];
        for i in 1..12 {
            ys.copy_from_slice(&self.y);
            for j in 0..i {
                let a = self.tab.a[i][j];
                if a != 0.0 {
                    axpy(&mut ys, a * h, &self.k[j]);
                }
            }
            let mut ki = std::mem::take(&mut self.k[i]);
            self.rhs(mode, t + self.tab.c[i] * h, &ys, &mut ki);
            self.k[i] = ki;
        }
        let mut yseg = vec![0.0; m];
        let mut e5 = vec![0.0; m];
        for j in 0..12 {
            if self.tab.b[j] != 0.0 {
                axpy(&mut yseg, self.tab.b[j], &self.k[j]);
            }
            if self.tab.er[j] != 0.0 {
                axpy(&mut e5, self.tab.er[j], &self.k[j]);
            }
        }
        let mut e3 = yseg.clone();
        for j in 0..12 {
            if self.tab.bh[j] != 0.0 {
                axpy(&mut e3, -self.tab.bh[j], &self.k[j]);
            }
        }
        self.y_new.copy_from_slice(&self.y);
        axpy(&mut self.y_new, h, &yseg);
        let (mut err5, mut err3) = (0.0, 0.0);
        for i in 0..m {
            let scale = if i < self.n { self.sys.scale(i) } else { 1.0 };
            let sk = self.atol * scale + self.rtol * self.y[i].abs().max(self.y_new[i].abs());
            err5 += (e5[i] / sk).powi(2);
            err3 += (e3[i] / sk).powi(2);
        }
        let mut deno = err5 + 0.01 * err3;
        if deno <= 0.0 {
            deno = 1.0;
        }
        let err = h * err5 * (1.0 / (deno * m as f64)).sqrt();
        let mut fac = (0.9 * err.powf(-1.0 / 8.0)).clamp(0.2, 10.0);
        if !fac.is_finite() {
            fac = 0.2;
        }
        let accepted = err <= 1.0 && self.y_new.iter().all(|v| v.is_finite());
        if accepted {
            let y_new = self.y_new.clone();
            let mut f_new = std::mem::take(&mut self.f_new);
            self.rhs(mode, t + h, &y_new, &mut f_new);
            self.f_new = f_new;
            self.k[12].copy_from_slice(&self.f_new);
            self.dense_ready = false;
            self.h_prev = h;
            self.t_prev = t;
            if self.last_rejected {
                fac = fac.min(1.0);
            }
            self.last_rejected = false;
        } else {
            self.last_rejected = true;
        }
        self.h = (h * fac).min(self.h_max);
        Ok(accepted)
    }

    /// Takes the attempted step.
    fn accept(&mut self, _mode: H::Mode, _t_new: f64) {
        std::mem::swap(&mut self.y_prev, &mut self.y);
        self.y.copy_from_slice(&self.y_new);
        self.f.copy_from_slice(&self.f_new);
    }

    /// The dense output of the last accepted attempt at `t` (inside it).
    fn dense(&mut self, t: f64) -> Vec<f64> {
        if !self.dense_ready {
            self.prepare_dense();
        }
        let s = ((t - self.t_prev) / self.h_prev).clamp(0.0, 1.0);
        let s1 = 1.0 - s;
        let c = &self.cont;
        let mut acc = c[7].clone();
        for (i, fct) in [(6, s), (5, s1), (4, s), (3, s1), (2, s), (1, s1)] {
            for (a, ci) in acc.iter_mut().zip(&c[i]) {
                *a = *a * fct + ci;
            }
        }
        c[0].iter().zip(&acc).map(|(c0, a)| c0 + s * a).collect()
    }

    /// Hairer's CONTD8 coefficients of the attempted step (which starts at
    /// `self.y` when not yet accepted).
    fn prepare_dense(&mut self) {
        let m = self.y.len();
        let h = self.h_prev;
        let t0 = self.t_prev;
        let mode = self.mode_of_k.expect("a started stepper");
        let y0 = self.y.clone();
        let y1 = self.y_new.clone();
        let mut ys = vec![0.0; m];
        for i in 13..16 {
            ys.copy_from_slice(&y0);
            for j in 0..i {
                let a = self.tab.a[i][j];
                if a != 0.0 {
                    axpy(&mut ys, a * h, &self.k[j]);
                }
            }
            let mut ki = std::mem::take(&mut self.k[i]);
            self.rhs(mode, t0 + self.tab.c[i] * h, &ys, &mut ki);
            self.k[i] = ki;
        }
        let ydiff: Vec<f64> = y1.iter().zip(&y0).map(|(a, b)| a - b).collect();
        let bspl: Vec<f64> = (0..m).map(|i| h * self.k[0][i] - ydiff[i]).collect();
        let c3: Vec<f64> = (0..m)
            .map(|i| ydiff[i] - h * self.k[12][i] - bspl[i])
            .collect();
        self.cont[0] = y0;
        self.cont[1] = ydiff;
        self.cont[2] = bspl;
        self.cont[3] = c3;
        for i in 4..8 {
            let mut ci = vec![0.0; m];
            for j in 0..16 {
                let b = self.tab.bi7[i][j];
                if b != 0.0 {
                    axpy(&mut ci, b * h, &self.k[j]);
                }
            }
            self.cont[i] = ci;
        }
        self.dense_ready = true;
    }

    /// The zero of guard `i` on `(ta, tb]` on the dense output (Illinois).
    fn locate(&mut self, sys: &H, mode: H::Mode, i: usize, a: (f64, f64), b: (f64, f64)) -> f64 {
        let n = self.n;
        let mut g = Vec::new();
        crate::rom::events::illinois(a, b, 100, |tm| {
            let ym = self.dense(tm);
            sys.guards(mode, tm, &ym[..n], &mut g);
            Some(g[i])
        })
    }
}

#[inline(always)]
fn axpy(y: &mut [f64], a: f64, x: &[f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += a * xi;
    }
}
