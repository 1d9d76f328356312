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
    /// Where the scenario conserves energy (no drive work, no damping, no
    /// friction or contact damping at work): the largest `|E(t) - E(0)|`
    /// over the whole run divided by the energy scale `max_t |E(t)|`, else
    /// `None` (`null`) with the reason in `energy_drift_note`.
    pub energy_drift: Option<f64>,
    /// Why `energy_drift` is `null` (absent when it is reported).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy_drift_note: Option<String>,
}

/// Energies below this \[J\] are no scale for a relative drift.
pub const ENERGY_FLOOR: f64 = 1e-12;

/// The energy drift of a run: `max |E - E0| / max |E|` where `not_conserved`
/// is `None`, else `None` with the reason; `None` with a note also when the
/// energy scale is below [`ENERGY_FLOOR`].
pub fn energy_drift(
    not_conserved: Option<&str>,
    max_dev: f64,
    scale: f64,
) -> (Option<f64>, Option<String>) {
    match not_conserved {
        Some(why) => (None, Some(format!("energy is not conserved: {why}"))),
        None if scale.is_nan() || scale < ENERGY_FLOOR => (
            None,
            Some(format!(
                "the energy stays below {ENERGY_FLOOR:e} J: no scale"
            )),
        ),
        None => (Some(max_dev / scale), None),
    }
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
    max_dev: f64,
    scale: f64,
    not_conserved: Option<String>,
    contact_dissipates: bool,
    touched: bool,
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
            max_dev: 0.0,
            scale: 0.0,
            not_conserved: None,
            contact_dissipates: false,
            touched: false,
            outcome: None,
        }
    }

    /// States why the scenario does not conserve energy (`None`: it does),
    /// and whether contact dissipates (friction or contact damping), which
    /// counts only if the run touches the shell.
    pub fn conservation(mut self, not_conserved: Option<String>, contact_dissipates: bool) -> Self {
        self.not_conserved = not_conserved;
        self.contact_dissipates = contact_dissipates;
        self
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
        let why = self.not_conserved.clone().or_else(|| {
            (self.touched && self.contact_dissipates)
                .then(|| "friction or contact damping in contact with the shell".to_string())
        });
        let (energy_drift, energy_drift_note) =
            energy_drift(why.as_deref(), self.max_dev, self.scale);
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
            energy_drift,
            energy_drift_note,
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
        self.max_dev = self.max_dev.max((s.energy - e0).abs());
        self.scale = self.scale.max(s.energy.abs());
        self.touched |= s.state != ContactState::Free;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drift_only_where_energy_is_conserved_and_has_a_scale() {
        assert_eq!(energy_drift(None, 1e-9, 1e-3), (Some(1e-6), None));
        let (d, note) = energy_drift(Some("a speed drive does work"), 1e-9, 1e-3);
        assert!(d.is_none() && note.unwrap().contains("speed drive"));
        let (d, note) = energy_drift(None, 1e-16, 1e-15);
        assert!(d.is_none() && note.unwrap().contains("below"));
    }
}
