//! Analyses of a run's record: pure functions of the samples (and of the few
//! rig quantities they need), one concept per module, shared by `drillsim
//! sweep`, the plots and the tests.
//!
//! All of them look at the record after a transient (`t >= transient`):
//!
//! - [`poincare`]: the radial position once per drive revolution (the dots of
//!   the characteristic diagram, Fig. 4.1a);
//! - [`extremes`]: max and min of rho (Fig. 4.2a);
//! - [`contact`]: contact and stick fractions, impact count;
//! - [`whirl`]: whirl direction and whirl/drive, whirl/spin ratios;
//! - [`spectrum`]: amplitude spectra and dominant peaks of the normal and
//!   tangential displacement;
//! - [`phase`]: the phase label (`centred`, `bumping`, `forward-whirl`,
//!   `backward-whirl` and their mixes) after Sec. 2.3.4.
//!
//! [`Metrics`] bundles them for one run. The rules and thresholds are in each
//! module's docs and in `docs/analysis.md`.

pub mod contact;
pub mod extremes;
pub mod phase;
pub mod poincare;
pub mod spectrum;
pub mod whirl;

use crate::record::Sample;
use serde::{Deserialize, Serialize};

/// The rig quantities the analyses need.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigInfo {
    /// Radial clearance `delta = (D - d)/2` \[m\].
    pub clearance: f64,
    /// Rolling (backward whirl) ratio `d/(D - d)`.
    pub rolling_ratio: f64,
}

impl RigInfo {
    /// From the lumped parameters.
    pub fn of(p: &crate::model::params::RomParams) -> Self {
        Self {
            clearance: p.clearance(),
            rolling_ratio: p.backward_whirl_ratio(),
        }
    }
}

/// The samples at and after `transient`.
pub fn after(samples: &[Sample], transient: f64) -> &[Sample] {
    let i = samples.partition_point(|s| s.t + 1e-12 < transient);
    &samples[i..]
}

/// Every per-run metric of a sweep (`runs.csv` columns).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Largest rho after the transient \[m\].
    pub rho_max: f64,
    /// Smallest rho after the transient \[m\].
    pub rho_min: f64,
    /// Mean rho after the transient \[m\].
    pub rho_mean: f64,
    /// Fraction of the samples in contact.
    pub contact_fraction: f64,
    /// Fraction of the contact samples in stick.
    pub stick_fraction: f64,
    /// Number of impacts (free-to-contact transitions).
    pub impacts: u64,
    /// Whirl direction: `forward`, `backward` or `none`.
    pub whirl_direction: String,
    /// Mean whirl rate over mean drive rate.
    pub whirl_over_drive: f64,
    /// Mean whirl rate over mean rotor spin rate.
    pub whirl_over_spin: f64,
    /// Dominant frequency of the normal displacement \[Hz\].
    pub normal_peak_hz: f64,
    /// Dominant frequency of the tangential displacement \[Hz\].
    pub tangential_peak_hz: f64,
    /// Second peak of the normal displacement \[Hz\] (0 if none).
    pub normal_peak2_hz: f64,
    /// Mean drive frequency \[Hz\].
    pub drive_hz: f64,
    /// Mean rotor spin frequency \[Hz\].
    pub spin_hz: f64,
    /// The phase label.
    pub label: String,
}

/// All metrics of one run's record (`samples` in time order).
pub fn metrics(samples: &[Sample], rig: RigInfo, transient: f64) -> Metrics {
    let w = after(samples, transient);
    let ex = extremes::extremes(w);
    let ct = contact::contact(w);
    let wh = whirl::whirl(w);
    let (n, t) = spectrum::normal_tangential(w);
    let dt = spectrum::sample_step(w);
    let pn = spectrum::peaks(&spectrum::amplitude_spectrum(&n, dt), 2);
    let pt = spectrum::peaks(&spectrum::amplitude_spectrum(&t, dt), 1);
    let span = w.last().map(|l| l.t - w[0].t).unwrap_or(0.0);
    let mean_rate = |f: fn(&Sample) -> f64| {
        if span > 0.0 {
            (f(w.last().unwrap()) - f(&w[0])) / span / std::f64::consts::TAU
        } else {
            0.0
        }
    };
    Metrics {
        rho_max: ex.rho_max,
        rho_min: ex.rho_min,
        rho_mean: ex.rho_mean,
        contact_fraction: ct.contact_fraction,
        stick_fraction: ct.stick_fraction,
        impacts: ct.impacts,
        whirl_direction: wh.direction.name().to_string(),
        whirl_over_drive: wh.whirl_over_drive,
        whirl_over_spin: wh.whirl_over_spin,
        normal_peak_hz: pn.first().map_or(0.0, |p| p.0),
        normal_peak2_hz: pn.get(1).map_or(0.0, |p| p.0),
        tangential_peak_hz: pt.first().map_or(0.0, |p| p.0),
        drive_hz: mean_rate(|s| s.theta),
        spin_hz: mean_rate(|s| s.alpha),
        label: phase::label(w, rig).to_string(),
    }
}

#[cfg(test)]
pub(crate) mod synth {
    //! Synthetic records whose answers are known by construction.
    use crate::model::contact::ContactState;
    use crate::record::Sample;

    /// A blank sample at time `t`.
    pub fn blank(t: f64) -> Sample {
        Sample {
            t,
            ..Sample::default()
        }
    }

    /// A record sampled at `rate` Hz for `duration` s: drive at `omega` rad/s,
    /// spin at `spin` rad/s, orbit radius `rho(t)`, whirl rate `whirl_rate`,
    /// contact state `state(t)`.
    pub fn record(
        duration: f64,
        rate: f64,
        omega: f64,
        spin: f64,
        whirl_rate: f64,
        rho: impl Fn(f64) -> f64,
        state: impl Fn(f64) -> ContactState,
    ) -> Vec<Sample> {
        record_with(duration, rate, omega, spin, |t| whirl_rate * t, rho, state)
    }

    /// As [`record`], with the whirl angle a function of time.
    pub fn record_with(
        duration: f64,
        rate: f64,
        omega: f64,
        spin: f64,
        whirl: impl Fn(f64) -> f64,
        rho: impl Fn(f64) -> f64,
        state: impl Fn(f64) -> ContactState,
    ) -> Vec<Sample> {
        let n = (duration * rate).round() as usize;
        (0..=n)
            .map(|i| {
                let t = i as f64 / rate;
                let r = rho(t);
                let h = 1e-6;
                let w = whirl(t);
                let whirl_rate = (whirl(t + h) - whirl(t - h)) / (2.0 * h);
                Sample {
                    x: r * w.cos(),
                    y: r * w.sin(),
                    rho: r,
                    rho_dot: (rho(t + h) - rho(t - h)) / (2.0 * h),
                    whirl: w,
                    whirl_rate,
                    theta: omega * t,
                    theta_dot: omega,
                    phi: w - omega * t,
                    phi_dot: whirl_rate - omega,
                    alpha: spin * t,
                    alpha_dot: spin,
                    state: state(t),
                    ..blank(t)
                }
            })
            .collect()
    }
}
