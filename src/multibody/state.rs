//! A snapshot of the rig's motion ([`RigState`]): the multibody's joint
//! coordinates and generalized velocities and the unwrapped angles, enough
//! for a new [`RigSim`] of the same chain to go on where a run stopped (a
//! quasi-static sweep's next drive speed starts from the previous speed's
//! final state, as in the experiment where the speed was raised step by step).

use super::sim::{RigSim, Unwrap};
use rapier3d_f64::prelude::*;
use serde::{Deserialize, Serialize};

/// The rig's motion at one instant, independent of the Rapier world that
/// produced it (plain numbers, serializable into a sweep's point files).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RigState {
    /// Per joint, in chain order, the joint's free angular coordinates
    /// \[rad\]: the drive joint's angle, or a ball joint's rotation vector.
    pub joints: Vec<Vec<f64>>,
    /// The multibody's generalized velocities, in Rapier's assembly order
    /// \[rad/s\].
    pub velocities: Vec<f64>,
    /// The unwrapped drive angle theta, spin alpha and whirl angle, each as
    /// `[total, last wrapped value]` \[rad\].
    pub angles: [[f64; 2]; 3],
    /// The rim contact is in the stick state (its last step ended inside the
    /// friction cone; absent in older snapshots: not stuck).
    #[serde(default)]
    pub stuck: bool,
}

/// The indices of a joint's free angular axes (0 = x, 1 = y, 2 = z).
fn free_angular_axes(joint: &MultibodyJoint) -> Vec<usize> {
    let locked = joint.data.locked_axes.bits() >> 3;
    (0..3).filter(|k| locked & (1 << k) == 0).collect()
}

fn save(u: &Unwrap) -> [f64; 2] {
    [u.total, u.last.unwrap_or(u.total)]
}

fn load(a: [f64; 2]) -> Unwrap {
    Unwrap {
        last: Some(a[1]),
        total: a[0],
    }
}

impl RigSim {
    /// The rig's motion now.
    pub fn state(&self) -> RigState {
        let mut joints = Vec::with_capacity(self.joints.len());
        for h in &self.joints {
            let (mb, link_id) = self.world.multibody_joints.get(*h).expect("joint");
            let joint = mb.link(link_id).expect("link").joint();
            let free = free_angular_axes(joint);
            joints.push(if free.len() == 3 {
                let th = joint.joint_rot().to_scaled_axis();
                vec![th.x, th.y, th.z]
            } else {
                free.iter().map(|&k| joint.coords()[3 + k]).collect()
            });
        }
        let (mb, _) = self.world.multibody_joints.get(self.joints[0]).expect("j");
        RigState {
            joints,
            velocities: mb.generalized_velocity().iter().copied().collect(),
            angles: [save(&self.theta), save(&self.alpha), save(&self.whirl)],
            stuck: self.hook.stuck.load(std::sync::atomic::Ordering::Relaxed),
        }
    }

    /// Puts the rig in `state` (taken from a rig of the same chain). Under a
    /// speed drive the top disc turns at the drive's speed now (as a ROM's
    /// quasi-static start, [`crate::scenario::Scenario::starting_from`]);
    /// the time and step count are left as they are.
    ///
    /// # Errors
    /// A state of another chain (other joint count or degrees of freedom).
    pub fn set_state(&mut self, state: &RigState) -> Result<(), String> {
        let ndofs = {
            let (mb, _) = self.world.multibody_joints.get(self.joints[0]).expect("j");
            mb.ndofs()
        };
        if state.joints.len() != self.joints.len() || state.velocities.len() != ndofs {
            return Err(format!(
                "the state holds {} joints and {} velocities, the rig has {} joints and {ndofs} degrees of freedom",
                state.joints.len(),
                state.velocities.len(),
                self.joints.len()
            ));
        }
        for (h, coords) in self.joints.iter().zip(&state.joints) {
            let (mb, link_id) = self.world.multibody_joints.get_mut(*h).expect("joint");
            let link = mb.link_mut(link_id).expect("link");
            let n = free_angular_axes(&link.joint).len();
            if coords.len() != n {
                return Err(format!(
                    "a joint has {n} free axes, the state gives {}",
                    coords.len()
                ));
            }
            // A fresh joint at zero, displaced by the saved coordinates:
            // exactly the saved angle (revolute) or rotation (ball). The
            // springs' anchors are set again before every step.
            link.joint = MultibodyJoint::new(link.joint.data, link.joint.kinematic);
            link.joint.apply_displacement(coords);
        }
        {
            let (mb, _) = self
                .world
                .multibody_joints
                .get_mut(self.joints[0])
                .expect("j");
            mb.generalized_velocity_mut()
                .copy_from_slice(&state.velocities);
        }
        self.set_drive_velocity(self.t);
        self.sync();
        self.theta = load(state.angles[0]);
        self.alpha = load(state.angles[1]);
        self.whirl = load(state.angles[2]);
        self.hook
            .stuck
            .store(state.stuck, std::sync::atomic::Ordering::Relaxed);
        Ok(())
    }
}
