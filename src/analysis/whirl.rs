//! Whirl of the rotor centre: direction relative to the drive and the mean
//! rate ratios over the window, from the unwrapped angles of the record
//! (`whirl`, `theta`, `alpha`): `whirl/drive = Δwhirl / Δtheta` and
//! `whirl/spin = Δwhirl / Δalpha`. Sustained rolling without slip against the
//! shell gives `whirl/spin = -d/(D - d)` (backward whirl).
//!
//! Direction: `forward` if the whirl angle advances with the drive, `backward`
//! if against it, `none` if its net change is below 1e-3 of the drive angle's
//! (or the drive does not turn).

use crate::record::Sample;

/// Whirl direction relative to the drive.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// With the drive.
    Forward,
    /// Against the drive.
    Backward,
    /// No net whirl.
    None,
}

impl Direction {
    /// `forward`, `backward`, `none`.
    pub fn name(self) -> &'static str {
        match self {
            Direction::Forward => "forward",
            Direction::Backward => "backward",
            Direction::None => "none",
        }
    }
}

/// Whirl statistics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Whirl {
    /// Direction.
    pub direction: Direction,
    /// Mean whirl rate over mean drive rate.
    pub whirl_over_drive: f64,
    /// Mean whirl rate over mean spin rate.
    pub whirl_over_spin: f64,
}

/// Direction of a whirl angle change `dw` against a drive angle change `dth`.
pub fn direction(dw: f64, dth: f64) -> Direction {
    if dth.abs() <= 1e-12 || dw.abs() < 1e-3 * dth.abs() {
        Direction::None
    } else if dw * dth > 0.0 {
        Direction::Forward
    } else {
        Direction::Backward
    }
}

/// Whirl statistics of `window`.
pub fn whirl(window: &[Sample]) -> Whirl {
    let (Some(a), Some(b)) = (window.first(), window.last()) else {
        return Whirl {
            direction: Direction::None,
            whirl_over_drive: 0.0,
            whirl_over_spin: 0.0,
        };
    };
    let (dw, dth, dal) = (b.whirl - a.whirl, b.theta - a.theta, b.alpha - a.alpha);
    let ratio = |x: f64, y: f64| if y.abs() > 1e-12 { x / y } else { 0.0 };
    Whirl {
        direction: direction(dw, dth),
        whirl_over_drive: ratio(dw, dth),
        whirl_over_spin: ratio(dw, dal),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::synth::record;
    use crate::model::contact::ContactState;

    #[test]
    fn ratios_of_constructed_orbits() {
        // Backward rolling: spin 5 rad/s, whirl -3.87 * 5 rad/s, drive 5 rad/s.
        let r = record(
            10.0,
            100.0,
            5.0,
            5.0,
            -19.35,
            |_| 0.01,
            |_| ContactState::Slip,
        );
        let w = whirl(&r);
        assert_eq!(w.direction, Direction::Backward);
        assert!((w.whirl_over_spin + 3.87).abs() < 1e-12);
        assert!((w.whirl_over_drive + 3.87).abs() < 1e-12);
        // Synchronous forward whirl.
        let r = record(10.0, 100.0, 2.0, 2.0, 2.0, |_| 0.01, |_| ContactState::Free);
        assert_eq!(whirl(&r).direction, Direction::Forward);
        assert!((whirl(&r).whirl_over_drive - 1.0).abs() < 1e-12);
        // No whirl.
        let r = record(10.0, 100.0, 2.0, 2.0, 0.0, |_| 0.01, |_| ContactState::Free);
        assert_eq!(whirl(&r).direction, Direction::None);
    }
}
