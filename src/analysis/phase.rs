//! The phase label of a run, after the criteria of Sec. 2.3.4.
//!
//! The window after the transient is cut into segments of one drive
//! revolution each, but at least [`MIN_SEGMENT`] seconds (a stalled drive
//! gives segments of that length). Each segment gets one phase:
//!
//! | phase | rule on the segment | Sec. 2.3.4 |
//! |---|---|---|
//! | `centred` | no sample in contact | rotation about the centre, no contact |
//! | `bumping` | in contact, but for less than [`SUSTAINED`] of the samples (the rotor leaves the shell and hits it again) | repeated impacts, radial velocity jumps, sharp orbit corners |
//! | `forward-whirl` | in contact for at least [`SUSTAINED`] of the samples, whirl angle advancing with the drive | radial displacement at the shell, radial velocity oscillating about zero, orbit in the drive direction |
//! | `backward-whirl` | as above, whirl angle running against the drive | orbit against the drive; saw-tooth radial history, spectral peak near d/(D-d) times the spin |
//!
//! Contact is the record's contact state (free / slip / stick), which every
//! engine reports; it is the model's own statement of "radial displacement at
//! the border of the shell". A sustained-contact segment with no net whirl
//! (stuck to the shell while the drive winds the rod up) is counted as
//! `bumping`: it is neither whirl, and it ends in a release.
//!
//! The run's label lists the phases that hold at least [`MIN_SHARE`] of the
//! segments, in the order of their first segment, joined by `+`
//! (`bumping+backward-whirl`): brief episodes do not make a mix. The
//! spectral criterion is reported beside the label (`runs.csv`:
//! `normal_peak_hz` vs `rolling_ratio * spin_hz`) rather than used in it,
//! because a bumping rotor's spectrum is broadband and the peak alone decides
//! nothing.

use super::RigInfo;
use crate::model::contact::ContactState;
use crate::record::Sample;
use std::fmt;

/// A segment in contact for at least this fraction of its samples is whirl.
pub const SUSTAINED: f64 = 0.9;
/// A phase must hold at least this fraction of the segments to be in the label.
pub const MIN_SHARE: f64 = 0.1;
/// Shortest segment \[s\].
pub const MIN_SEGMENT: f64 = 1.0;

/// One qualitative phase of the rotor's motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Phase {
    /// No contact: rotation about the centre.
    Centred,
    /// Repeated impacts.
    Bumping,
    /// Sustained contact, orbit with the drive.
    ForwardWhirl,
    /// Sustained contact, orbit against the drive.
    BackwardWhirl,
}

impl Phase {
    /// All phases.
    pub const ALL: [Phase; 4] = [
        Phase::Centred,
        Phase::Bumping,
        Phase::ForwardWhirl,
        Phase::BackwardWhirl,
    ];

    /// The name used in labels.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Centred => "centred",
            Phase::Bumping => "bumping",
            Phase::ForwardWhirl => "forward-whirl",
            Phase::BackwardWhirl => "backward-whirl",
        }
    }

    /// The phase of a name.
    pub fn from_name(name: &str) -> Option<Phase> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }
}

/// A run's label: its phases in order of appearance.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Label(pub Vec<Phase>);

impl fmt::Display for Label {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names: Vec<_> = self.0.iter().map(|p| p.name()).collect();
        write!(f, "{}", names.join("+"))
    }
}

/// One classified segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Start \[s\].
    pub t0: f64,
    /// End \[s\].
    pub t1: f64,
    /// Its phase.
    pub phase: Phase,
}

fn classify(seg: &[Sample]) -> Phase {
    let n = seg.len() as f64;
    let contact = seg.iter().filter(|s| s.state != ContactState::Free).count() as f64;
    if contact == 0.0 {
        return Phase::Centred;
    }
    if contact < SUSTAINED * n {
        return Phase::Bumping;
    }
    let (a, b) = (seg[0], seg[seg.len() - 1]);
    let (dw, dth) = (b.whirl - a.whirl, b.theta - a.theta);
    match super::whirl::direction(dw, dth) {
        super::whirl::Direction::Forward => Phase::ForwardWhirl,
        super::whirl::Direction::Backward => Phase::BackwardWhirl,
        super::whirl::Direction::None => Phase::Bumping,
    }
}

/// The classified segments of `window`.
pub fn segments(window: &[Sample]) -> Vec<Segment> {
    let mut out = Vec::new();
    let mut i = 0;
    while i + 1 < window.len() {
        let (t0, th0) = (window[i].t, window[i].theta);
        let mut j = i + 1;
        while j < window.len()
            && ((window[j].theta - th0).abs() < std::f64::consts::TAU
                || window[j].t - t0 < MIN_SEGMENT)
        {
            j += 1;
        }
        // A short tail (less than half the previous segment) is dropped.
        let end = if j >= window.len() {
            window.len()
        } else {
            j + 1
        };
        let seg = &window[i..end];
        let last = out.last().map(|s: &Segment| s.t1 - s.t0).unwrap_or(0.0);
        if j >= window.len() && !out.is_empty() && seg[seg.len() - 1].t - t0 < 0.5 * last {
            break;
        }
        out.push(Segment {
            t0,
            t1: seg[seg.len() - 1].t,
            phase: classify(seg),
        });
        i = end - 1;
        if end == window.len() {
            break;
        }
    }
    out
}

/// The label of `window` (the record after the transient).
pub fn label(window: &[Sample], _rig: RigInfo) -> Label {
    let segs = segments(window);
    if segs.is_empty() {
        return Label::default();
    }
    let mut order: Vec<Phase> = Vec::new();
    for s in &segs {
        if !order.contains(&s.phase) {
            order.push(s.phase);
        }
    }
    let n = segs.len() as f64;
    Label(
        order
            .into_iter()
            .filter(|p| segs.iter().filter(|s| s.phase == *p).count() as f64 >= MIN_SHARE * n)
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::synth::{record, record_with};
    use std::f64::consts::TAU;

    const RIG: RigInfo = RigInfo {
        clearance: 0.0195,
        rolling_ratio: 3.897,
    };

    fn state_of(rho: f64) -> ContactState {
        if rho >= RIG.clearance {
            ContactState::Slip
        } else {
            ContactState::Free
        }
    }

    fn lab(r: &[Sample]) -> String {
        label(r, RIG).to_string()
    }

    #[test]
    fn centred_circle_without_contact() {
        // Synchronous circle at rho0 = 19 mm < clearance, drive 1 rev/s.
        let r = record(50.0, 200.0, TAU, TAU, TAU, |_| 0.019, |_| state_of(0.019));
        assert_eq!(lab(&r), "centred");
    }

    #[test]
    fn forward_circle_in_contact() {
        // Rolling on the shell with the drive: rho at clearance + 0.1 mm, in slip.
        let r = record(
            50.0,
            200.0,
            TAU,
            TAU,
            0.8 * TAU,
            |_| 0.0196,
            |_| state_of(0.0196),
        );
        assert_eq!(lab(&r), "forward-whirl");
    }

    #[test]
    fn backward_circle_in_contact() {
        // Backward rolling: whirl = -d/(D-d) * spin, drive and spin 1 rev/s.
        let r = record(
            50.0,
            200.0,
            TAU,
            TAU,
            -RIG.rolling_ratio * TAU,
            |_| 0.0196,
            |_| state_of(0.0196),
        );
        assert_eq!(lab(&r), "backward-whirl");
    }

    #[test]
    fn impacts_are_bumping() {
        // The rotor bounces off the shell twice a second: rho reaches the shell
        // for 10% of each half-period.
        let rho = |t: f64| 0.018 + 0.0016 * (TAU * t).sin().abs();
        let frac = (0..10000)
            .filter(|i| rho(*i as f64 * 5e-3) >= RIG.clearance)
            .count();
        assert!(frac > 0 && frac < 9000);
        let r = record(50.0, 200.0, TAU, TAU, TAU, rho, |t| state_of(rho(t)));
        assert_eq!(lab(&r), "bumping");
    }

    #[test]
    fn mixes_in_order_of_appearance() {
        // 20 s of impacts, then 30 s of backward rolling whirl.
        let rho = |t: f64| {
            if t < 20.0 {
                0.018 + 0.0016 * (TAU * t).sin().abs()
            } else {
                0.0196
            }
        };
        let whirl = |t: f64| {
            if t < 20.0 {
                TAU * t
            } else {
                TAU * 20.0 - RIG.rolling_ratio * TAU * (t - 20.0)
            }
        };
        let r = record_with(50.0, 200.0, TAU, TAU, whirl, rho, |t| state_of(rho(t)));
        assert_eq!(lab(&r), "bumping+backward-whirl");
        // Reversed in time order: backward first.
        let rho2 = |t: f64| rho(50.0 - t);
        let whirl2 = |t: f64| -whirl(50.0 - t) + 2.0 * TAU * t;
        let r = record_with(50.0, 200.0, TAU, TAU, whirl2, rho2, |t| state_of(rho2(t)));
        assert_eq!(lab(&r), "backward-whirl+bumping");
    }

    #[test]
    fn a_brief_episode_is_not_a_mix() {
        // One impact burst of 2 s in 50 s of centred motion (< 10% of segments).
        let rho = |t: f64| {
            if (20.0..21.5).contains(&t) {
                0.0196
            } else {
                0.019
            }
        };
        let r = record(50.0, 200.0, TAU, TAU, TAU, rho, |t| state_of(rho(t)));
        assert_eq!(lab(&r), "centred");
    }
}
