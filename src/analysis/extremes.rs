//! Extreme values of the radial position after the transient (Fig. 4.2a):
//! the band between `rho_min` and `rho_max` against a control parameter.

use crate::record::Sample;

/// Max, min and mean of rho.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extremes {
    /// Largest rho \[m\].
    pub rho_max: f64,
    /// Smallest rho \[m\].
    pub rho_min: f64,
    /// Mean rho \[m\].
    pub rho_mean: f64,
}

/// Extremes of rho over `window` (NaN for an empty window).
pub fn extremes(window: &[Sample]) -> Extremes {
    if window.is_empty() {
        return Extremes {
            rho_max: f64::NAN,
            rho_min: f64::NAN,
            rho_mean: f64::NAN,
        };
    }
    let (mut lo, mut hi, mut sum) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
    for s in window {
        lo = lo.min(s.rho);
        hi = hi.max(s.rho);
        sum += s.rho;
    }
    Extremes {
        rho_max: hi,
        rho_min: lo,
        rho_mean: sum / window.len() as f64,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::synth::record;
    use crate::model::contact::ContactState;

    #[test]
    fn extremes_of_a_known_oscillation() {
        // rho = 0.01 + 0.002 sin(2 pi t), sampled at 100 Hz over whole periods:
        // max 0.012 at t = 0.25, min 0.008 at t = 0.75, mean 0.01.
        let r = record(
            10.0,
            100.0,
            1.0,
            1.0,
            1.0,
            |t| 0.01 + 0.002 * (std::f64::consts::TAU * t).sin(),
            |_| ContactState::Free,
        );
        let e = extremes(&r[..1000]);
        assert!((e.rho_max - 0.012).abs() < 1e-15);
        assert!((e.rho_min - 0.008).abs() < 1e-15);
        assert!((e.rho_mean - 0.01).abs() < 1e-12);
    }
}
