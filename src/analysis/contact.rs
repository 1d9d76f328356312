//! Contact statistics of a record: the fraction of samples in contact, the
//! fraction of the contact samples in stick, and the number of impacts (a
//! sample in contact after a free one; a record that starts in contact does
//! not count that as an impact).

use crate::model::contact::ContactState;
use crate::record::Sample;

/// Contact statistics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactStats {
    /// Fraction of the samples in contact (slip or stick).
    pub contact_fraction: f64,
    /// Fraction of the contact samples in stick (0 without contact).
    pub stick_fraction: f64,
    /// Free-to-contact transitions.
    pub impacts: u64,
}

/// Contact statistics of `window`.
pub fn contact(window: &[Sample]) -> ContactStats {
    let (mut c, mut st, mut imp) = (0u64, 0u64, 0u64);
    for (i, s) in window.iter().enumerate() {
        if s.state != ContactState::Free {
            c += 1;
            if s.state == ContactState::Stick {
                st += 1;
            }
            if i > 0 && window[i - 1].state == ContactState::Free {
                imp += 1;
            }
        }
    }
    ContactStats {
        contact_fraction: if window.is_empty() {
            0.0
        } else {
            c as f64 / window.len() as f64
        },
        stick_fraction: if c > 0 { st as f64 / c as f64 } else { 0.0 },
        impacts: imp,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::synth::record;

    #[test]
    fn counts_of_a_constructed_contact_pattern() {
        // 10 s at 100 Hz (1001 samples); contact during the first 0.2 s of every
        // second (t mod 1 < 0.2: 20 samples of each 100, 201 in all: t = 10.0
        // too), stick in the first half of each contact burst.
        let r = record(
            10.0,
            100.0,
            1.0,
            1.0,
            1.0,
            |_| 0.0,
            |t| {
                let f = (t + 1e-9).rem_euclid(1.0);
                if f < 0.1 - 1e-9 {
                    ContactState::Stick
                } else if f < 0.2 - 1e-9 {
                    ContactState::Slip
                } else {
                    ContactState::Free
                }
            },
        );
        let c = contact(&r);
        assert!((c.contact_fraction - 201.0 / 1001.0).abs() < 1e-12);
        assert!((c.stick_fraction - 101.0 / 201.0).abs() < 1e-12);
        // Bursts start at t = 1, 2, ..., 10 after a free sample (t = 0 starts in contact).
        assert_eq!(c.impacts, 10);
    }
}
