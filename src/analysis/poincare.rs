//! Once-per-drive-revolution samples of the radial position: the dots of the
//! characteristic diagram ("diagram of qualitative changes", Fig. 4.1a, where
//! the experiment re-sampled rho with the motor's rotation as the clock).
//!
//! The clock is the stator angle `theta`: a dot is taken each time `theta`
//! has advanced by a further whole turn (2 pi) from its value at the start of
//! the window, with rho interpolated linearly between the two samples that
//! bracket that instant. A periodic motion synchronous with the drive gives a
//! tight group of dots; a spread shows aperiodic motion.

use crate::record::Sample;

/// One dot: time \[s\] and rho \[m\] at a whole drive revolution.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Dot {
    /// Time \[s\].
    pub t: f64,
    /// Radial position \[m\].
    pub rho: f64,
}

/// The once-per-revolution dots of `window` (drive in either direction).
pub fn poincare(window: &[Sample]) -> Vec<Dot> {
    let Some(first) = window.first() else {
        return Vec::new();
    };
    let th0 = first.theta;
    let sign = match window.last() {
        Some(l) if l.theta < th0 => -1.0,
        _ => 1.0,
    };
    let tau = std::f64::consts::TAU;
    let mut out = Vec::new();
    let mut k = 1.0;
    for pair in window.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        let (ua, ub) = (sign * (a.theta - th0), sign * (b.theta - th0));
        while ub >= k * tau && ub > ua {
            let f = ((k * tau - ua) / (ub - ua)).clamp(0.0, 1.0);
            out.push(Dot {
                t: a.t + f * (b.t - a.t),
                rho: a.rho + f * (b.rho - a.rho),
            });
            k += 1.0;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::synth::record;
    use crate::model::contact::ContactState;
    use std::f64::consts::TAU;

    #[test]
    fn dots_of_a_motion_synchronous_with_the_drive_coincide() {
        // Drive 1 rev/s; rho = 0.01 + 0.002 sin(3 theta) + 0.001 cos(theta) is
        // 2 pi periodic in theta: every dot is rho(theta = 2 pi k) = 0.011.
        // Sampled at 97 Hz so the crossings fall between samples: the linear
        // interpolation errs by at most (h^2/8) max|rho''| ~ 1e-6 m.
        let r = record(
            20.0,
            97.0,
            TAU,
            TAU,
            TAU,
            |t| 0.01 + 0.002 * (3.0 * TAU * t).sin() + 0.001 * (TAU * t).cos(),
            |_| ContactState::Free,
        );
        let d = poincare(&r);
        assert_eq!(d.len(), 20);
        for (k, dot) in d.iter().enumerate() {
            assert!((dot.t - (k + 1) as f64).abs() < 1e-9);
            assert!((dot.rho - 0.011).abs() < 2e-6, "{dot:?}");
        }
    }

    #[test]
    fn a_motion_at_half_the_drive_frequency_alternates() {
        // rho = 0.01 + 0.002 cos(theta / 2): dots alternate 0.008, 0.012 (period doubling).
        let r = record(
            10.0,
            100.0,
            TAU,
            TAU,
            TAU,
            |t| 0.01 + 0.002 * (0.5 * TAU * t).cos(),
            |_| ContactState::Free,
        );
        let d = poincare(&r);
        assert_eq!(d.len(), 10);
        for (k, dot) in d.iter().enumerate() {
            let want = if k % 2 == 0 { 0.008 } else { 0.012 };
            assert!((dot.rho - want).abs() < 1e-9, "{k}: {dot:?}");
        }
    }
}
