//! Streaming summary statistics of a run (`summary.json`).

use crate::model::contact::ContactState;
use crate::record::{Outcome, Sample, Sink};
use serde::Serialize;

/// Whirl direction relative to the drive.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum WhirlDirection {
    /// The rotor centre orbits with the drive.
    Forward,
    /// The rotor centre orbits against the drive.
    Backward,
    /// No net orbit (or no drive rotation).
    None,
}

/// The statistics of a run after its transient.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Statistics {
    /// Start of the statistics window \[s\].
    pub window_start: f64,
    /// End of the statistics window \[s\].
    pub window_end: f64,
    /// Samples in the window.
    pub samples: u64,
    /// Largest radial position \[m\].
    pub rho_max: f64,
    /// Smallest radial position \[m\].
    pub rho_min: f64,
    /// Fraction of samples in contact.
    pub contact_fraction: f64,
    /// Fraction of the contact samples in stick.
    pub stick_fraction: f64,
    /// Mean whirl rate over mean drive (stator) rate.
    pub whirl_over_drive: f64,
    /// Mean whirl rate over mean rotor spin rate.
    pub whirl_over_spin: f64,
    /// Whirl direction relative to the drive.
    pub whirl_direction: WhirlDirection,
    /// Largest normal force \[N\].
    pub f_n_max: f64,
    /// Largest |E(t) - E(0)| / |E(0)| over the whole run (meaningful without drive work and friction).
    pub energy_drift: f64,
}

/// Accumulates [`Statistics`] as samples arrive.
#[derive(Debug, Clone)]
pub struct SummaryAccumulator {
    transient: f64,
    first: Option<Sample>,
    window_first: Option<Sample>,
    last: Option<Sample>,
    n: u64,
    contact: u64,
    stick: u64,
    rho_max: f64,
    rho_min: f64,
    f_n_max: f64,
    e0: Option<f64>,
    drift: f64,
    /// The outcome, once finished.
    pub outcome: Option<Outcome>,
}

impl SummaryAccumulator {
    /// Statistics over `t >= transient`.
    pub fn new(transient: f64) -> Self {
        Self {
            transient,
            first: None,
            window_first: None,
            last: None,
            n: 0,
            contact: 0,
            stick: 0,
            rho_max: f64::NEG_INFINITY,
            rho_min: f64::INFINITY,
            f_n_max: 0.0,
            e0: None,
            drift: 0.0,
            outcome: None,
        }
    }

    /// The statistics so far (`None` before the first sample after the transient).
    pub fn statistics(&self) -> Option<Statistics> {
        let (a, b) = (self.window_first?, self.last?);
        let dw = b.whirl - a.whirl;
        let dth = b.theta - a.theta;
        let dal = b.alpha - a.alpha;
        let ratio = |x: f64, y: f64| if y.abs() > 1e-12 { x / y } else { 0.0 };
        let whirl_over_drive = ratio(dw, dth);
        let direction = if dth.abs() <= 1e-12 || dw.abs() < 1e-3 * dth.abs() {
            WhirlDirection::None
        } else if dw * dth > 0.0 {
            WhirlDirection::Forward
        } else {
            WhirlDirection::Backward
        };
        Some(Statistics {
            window_start: a.t,
            window_end: b.t,
            samples: self.n,
            rho_max: self.rho_max,
            rho_min: self.rho_min,
            contact_fraction: self.contact as f64 / self.n as f64,
            stick_fraction: if self.contact > 0 {
                self.stick as f64 / self.contact as f64
            } else {
                0.0
            },
            whirl_over_drive,
            whirl_over_spin: ratio(dw, dal),
            whirl_direction: direction,
            f_n_max: self.f_n_max,
            energy_drift: self.drift,
        })
    }

    /// The first sample of the run.
    pub fn first(&self) -> Option<&Sample> {
        self.first.as_ref()
    }
}

impl Sink for SummaryAccumulator {
    fn sample(&mut self, s: &Sample) -> std::io::Result<()> {
        if self.first.is_none() {
            self.first = Some(*s);
        }
        let e0 = *self.e0.get_or_insert(s.energy);
        if e0 != 0.0 {
            self.drift = self.drift.max(((s.energy - e0) / e0).abs());
        }
        self.last = Some(*s);
        if s.t + 1e-12 < self.transient {
            return Ok(());
        }
        if self.window_first.is_none() {
            self.window_first = Some(*s);
        }
        self.n += 1;
        if s.state != ContactState::Free {
            self.contact += 1;
            if s.state == ContactState::Stick {
                self.stick += 1;
            }
        }
        self.rho_max = self.rho_max.max(s.rho);
        self.rho_min = self.rho_min.min(s.rho);
        self.f_n_max = self.f_n_max.max(s.f_n);
        Ok(())
    }

    fn finish(&mut self, outcome: &Outcome) -> std::io::Result<()> {
        self.outcome = Some(outcome.clone());
        Ok(())
    }
}
