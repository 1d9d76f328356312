//! Event location on the integrator's dense output: the [`Solout`] that
//! streams samples at the output times, evaluates the guards at the end of
//! each step, locates their zero crossings (Illinois root finding) and
//! restarts the integration in the new mode at the event.

use super::hybrid::{nearest_turn, GuardInputs, Guards, Mode, RomSystem, WhirlTrack, WHIRL_DEPTH};
use super::phase::Phase;
use super::Lagrangian;
use crate::record::{RunStats, Schedule, Sink};
use differential_equations::interpolate::Interpolation;
use differential_equations::ode::ODE;
use differential_equations::prelude::{ControlFlag, Solout, Solution};
use std::cell::Cell;

/// First step after a (re)start \[s\]; the controller grows it by up to 10x per step.
pub(crate) const RESTART_STEP: f64 = 1e-6;

/// The last evaluation of the vector field: time, state, mode and what the guards need.
pub(crate) type LastEvaluation<const N: usize> = Cell<Option<(f64, Phase<N>, Mode, GuardInputs)>>;

/// Counts evaluations through the ODE wrapper and keeps the last one, so
/// that the guards at the end of a step reuse the integrator's evaluation there.
pub(crate) struct Field<'a, L, const N: usize> {
    pub(crate) sys: &'a RomSystem<L, N>,
    pub(crate) mode: &'a Cell<Mode>,
    pub(crate) evals: &'a Cell<u64>,
    pub(crate) last: &'a LastEvaluation<N>,
}

impl<L: Lagrangian<N>, const N: usize> ODE<f64, Phase<N>> for Field<'_, L, N> {
    fn diff(&self, t: f64, y: &Phase<N>, dydt: &mut Phase<N>) {
        self.evals.set(self.evals.get() + 1);
        let mode = self.mode.get();
        let e = self.sys.evaluate(t, y, mode);
        self.last.set(Some((t, *y, mode, GuardInputs::of(&e))));
        dydt.q = y.v;
        dydt.v = e.qdd;
    }
}

pub(crate) struct Output<'a, L, const N: usize> {
    pub(crate) sys: &'a RomSystem<L, N>,
    pub(crate) mode: &'a Cell<Mode>,
    pub(crate) evals: &'a Cell<u64>,
    pub(crate) last: &'a LastEvaluation<N>,
    pub(crate) sink: &'a mut dyn Sink,
    pub(crate) schedule: Schedule,
    pub(crate) locate: bool,
    pub(crate) next_sample: u64,
    pub(crate) last_sample: u64,
    pub(crate) guards: Guards,
    pub(crate) armed: [bool; 3],
    /// Guards that were at or below zero at the last (re)start: if one is
    /// still there after the first step, the state violates the mode (a
    /// grazing contact, an initial state on the boundary) and the mode
    /// changes at the restart time.
    pub(crate) pending: [bool; 3],
    pub(crate) whirl: WhirlTrack,
    pub(crate) stats: RunStats,
    pub(crate) last_good: (f64, Phase<N>),
    pub(crate) failure: Option<String>,
    pub(crate) io_error: Option<std::io::Error>,
    /// The time of the sample after which a stop was requested
    /// ([`crate::interrupt`]): no sample follows, the run ends there.
    pub(crate) interrupted: Option<f64>,
    pub(crate) events_at_same_time: u32,
    pub(crate) last_event_t: f64,
}

impl<L: Lagrangian<N>, const N: usize> Output<'_, L, N> {
    pub(crate) fn sample_time(&self, k: u64) -> f64 {
        (k as f64 / self.schedule.sample_rate).min(self.schedule.duration)
    }

    pub(crate) fn emit(&mut self, t: f64, y: &Phase<N>, whirl: Option<f64>) {
        let s = self.sys.sample(t, y, self.mode.get(), whirl);
        self.evals.set(self.evals.get() + 1);
        self.stats.samples += 1;
        if let Err(e) = self.sink.sample(&s) {
            self.io_error.get_or_insert(e);
        }
        if self.interrupted.is_none() && crate::interrupt::requested() {
            self.interrupted = Some(t);
        }
    }

    /// The wrapped whirl angle of a state, if the model has no `phi` coordinate.
    pub(crate) fn raw_whirl(&self, y: &Phase<N>) -> Option<f64> {
        let k = self.sys.model.kinematics(&y.q, &y.v);
        k.phi.is_none().then_some(k.whirl)
    }

    /// Carries the continuous whirl angle on from the last tracked time to
    /// `(t, y)`, inside the step the dense output `interp` covers (see
    /// [`WhirlTrack`]); `None` for models with a `phi` coordinate.
    pub(crate) fn track_whirl<I: Interpolation<f64, Phase<N>> + ?Sized>(
        &mut self,
        t: f64,
        y: &Phase<N>,
        interp: &mut I,
    ) -> Option<f64> {
        let raw = self.raw_whirl(y)?;
        let w = match self.whirl.last {
            None => raw,
            Some(from) => self.continue_whirl(from, (t, raw), interp, 0),
        };
        self.whirl.last = Some((t, w));
        Some(w)
    }

    fn continue_whirl<I: Interpolation<f64, Phase<N>> + ?Sized>(
        &self,
        (t0, w0): (f64, f64),
        (t1, raw1): (f64, f64),
        interp: &mut I,
        depth: u32,
    ) -> f64 {
        let w1 = nearest_turn(raw1, w0);
        if (w1 - w0).abs() <= std::f64::consts::FRAC_PI_2 || depth >= WHIRL_DEPTH || t1 <= t0 {
            return w1;
        }
        let tm = 0.5 * (t0 + t1);
        let Some(raw_m) = interp
            .interpolate(tm)
            .ok()
            .and_then(|ym| self.raw_whirl(&ym))
        else {
            return w1;
        };
        let wm = self.continue_whirl((t0, w0), (tm, raw_m), interp, depth + 1);
        self.continue_whirl((tm, wm), (t1, raw1), interp, depth + 1)
    }

    pub(crate) fn emit_until<I: Interpolation<f64, Phase<N>> + ?Sized>(
        &mut self,
        t_end: f64,
        y_end: &Phase<N>,
        interp: &mut I,
    ) {
        while self.next_sample <= self.last_sample && self.interrupted.is_none() {
            let ts = self.sample_time(self.next_sample);
            if ts > t_end + 1e-12 * t_end.abs().max(1.0) {
                break;
            }
            let y = if (ts - t_end).abs() <= 1e-12 * t_end.abs().max(1.0) {
                *y_end
            } else {
                interp.interpolate(ts).unwrap_or(*y_end)
            };
            let whirl = self.track_whirl(ts, &y, interp);
            self.emit(ts, &y, whirl);
            self.next_sample += 1;
        }
    }

    /// Guards at `(t, y)` in the current mode, reusing the last evaluation if it was there.
    pub(crate) fn guards_at(&mut self, t: f64, y: &Phase<N>) -> Guards {
        let mode = self.mode.get();
        let known = match self.last.get() {
            Some((tl, yl, ml, e)) if tl == t && yl == *y && ml == mode => Some(e),
            _ => None,
        };
        let (gs, evaluated) = self.sys.guards(t, y, mode, known);
        if evaluated {
            self.evals.set(self.evals.get() + 1);
        }
        gs
    }

    pub(crate) fn reset_guards(&mut self, t: f64, y: &Phase<N>) {
        self.guards = self.guards_at(t, y);
        for i in 0..self.guards.n {
            self.armed[i] = self.guards.value[i] > 0.0;
            self.pending[i] = !self.armed[i];
        }
    }

    /// Locates the zero of guard `i` on `(ta, tb]` by the Illinois method.
    pub(crate) fn locate<I: Interpolation<f64, Phase<N>> + ?Sized>(
        &mut self,
        i: usize,
        a: (f64, f64),
        b: (f64, f64),
        interp: &mut I,
    ) -> f64 {
        let mode = self.mode.get();
        illinois(a, b, 80, |tm| {
            let ym = interp.interpolate(tm).ok()?;
            let (gs, evaluated) = self.sys.guards(tm, &ym, mode, None);
            if evaluated {
                self.evals.set(self.evals.get() + 1);
            }
            Some(gs.value[i])
        })
    }
}

/// The zero of `g` on `(ta, tb]`, `g(ta) = ga > 0 >= gb = g(tb)`, by the
/// Illinois variant of regula falsi (bisection where the secant leaves the
/// bracket), in at most `max_iter` evaluations or until the bracket is a
/// few ulps wide; stops early where `g` cannot be evaluated (`None`).
/// Returns the bracket's right end, where the guard has crossed.
pub(crate) fn illinois(
    (mut ta, mut ga): (f64, f64),
    (mut tb, mut gb): (f64, f64),
    max_iter: usize,
    mut g: impl FnMut(f64) -> Option<f64>,
) -> f64 {
    let mut side = 0i8;
    for _ in 0..max_iter {
        if (tb - ta).abs() <= 4.0 * f64::EPSILON * tb.abs().max(1.0) {
            break;
        }
        let tm = (ta * gb - tb * ga) / (gb - ga);
        let tm = if tm.is_finite() && tm > ta && tm < tb {
            tm
        } else {
            0.5 * (ta + tb)
        };
        let Some(gm) = g(tm) else {
            break;
        };
        if gm > 0.0 {
            ta = tm;
            ga = gm;
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        } else {
            tb = tm;
            gb = gm;
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        }
    }
    tb
}

impl<L: Lagrangian<N>, const N: usize> Solout<f64, Phase<N>> for Output<'_, L, N> {
    fn solout<I>(
        &mut self,
        t_curr: f64,
        t_prev: f64,
        y_curr: &Phase<N>,
        _y_prev: &Phase<N>,
        interp: &mut I,
        _solution: &mut Solution<f64, Phase<N>>,
    ) -> ControlFlag<f64, Phase<N>>
    where
        I: Interpolation<f64, Phase<N>> + ?Sized,
    {
        if t_curr == t_prev {
            // Start (or restart after an event): guards of the current mode.
            if self.stats.steps == 0 && self.stats.samples == 0 {
                self.emit_until(t_curr, y_curr, interp);
                if self.interrupted.is_some() {
                    return ControlFlag::Terminate;
                }
            }
            self.reset_guards(t_curr, y_curr);
            return ControlFlag::Continue;
        }
        self.stats.steps += 1;
        if !y_curr.is_finite() {
            self.failure = Some("the state became non-finite".into());
            return ControlFlag::Terminate;
        }
        // Guards at the end of the step.
        let mode = self.mode.get();
        let new = self.guards_at(t_curr, y_curr);
        let mut event: Option<(f64, usize)> = None;
        for i in 0..new.n {
            if self.pending[i] && new.value[i] <= 0.0 && event.is_none() {
                // Still violated after the first step: change mode at its start.
                event = Some((t_prev, i));
            }
        }
        self.pending = [false; 3];
        for i in 0..new.n {
            if self.armed[i] && new.value[i] <= 0.0 {
                let te = if self.locate {
                    self.locate(
                        i,
                        (t_prev, self.guards.value[i]),
                        (t_curr, new.value[i]),
                        interp,
                    )
                } else {
                    t_curr
                };
                if event.is_none_or(|(t0, _)| te < t0) {
                    event = Some((te, i));
                }
            }
        }
        match event {
            None => {
                // The runaway check applies to a state the run keeps: a free
                // step that ends deep in the shell has crossed the contact
                // guard and is cut back to the contact onset (the event below),
                // so checking before event location flagged free flight
                // through the shell as a runaway.
                let pen = self.sys.model.rho(&y_curr.q) - self.sys.clearance;
                if pen > self.sys.clearance {
                    self.failure = Some(format!(
                        "runaway: the rotor penetrates the shell by {:.4e} m, more than the clearance {:.4e} m",
                        pen, self.sys.clearance
                    ));
                    return ControlFlag::Terminate;
                }
                self.emit_until(t_curr, y_curr, interp);
                if self.interrupted.is_some() {
                    return ControlFlag::Terminate;
                }
                self.track_whirl(t_curr, y_curr, interp);
                for i in 0..new.n {
                    self.armed[i] |= new.value[i] > 0.0;
                }
                self.guards = new;
                self.last_good = (t_curr, *y_curr);
                ControlFlag::Continue
            }
            Some((te, i)) => {
                let ye = if te >= t_curr {
                    *y_curr
                } else {
                    interp.interpolate(te).unwrap_or(*y_curr)
                };
                self.emit_until(te, &ye, interp);
                if self.interrupted.is_some() {
                    return ControlFlag::Terminate;
                }
                self.track_whirl(te, &ye, interp);
                let kind = self.guards.kind[i].expect("guard kind");
                let (next, ye) = self.sys.transition(te, &ye, mode, kind);
                self.stats.events += 1;
                if (te - self.last_event_t).abs() <= 1e-12 * te.abs().max(1.0) {
                    self.events_at_same_time += 1;
                    if self.events_at_same_time > 100 {
                        self.failure = Some(format!(
                            "mode chattering: more than 100 mode changes at t = {te}"
                        ));
                        return ControlFlag::Terminate;
                    }
                } else {
                    self.events_at_same_time = 0;
                }
                self.last_event_t = te;
                self.mode.set(next);
                self.reset_guards(te, &ye);
                self.last_good = (te, ye);
                if self.schedule.duration - te <= 2.0 * RESTART_STEP {
                    // Too close to the end for a restart: finish the last sliver in the new mode's
                    // guards but without re-integrating (at most a few microseconds).
                    return ControlFlag::Continue;
                }
                ControlFlag::ModifyState(te, ye)
            }
        }
    }
}
