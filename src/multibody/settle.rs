//! The rig's start at rest: its static equilibrium under gravity.
//!
//! The multibody is built with every joint at zero, a straight rod; a rod
//! with a pre-bend (the springs' rest angles, `rod.rho0`) released from
//! there swings about its bent equilibrium, and with no damping in the rod
//! that free vibration never ends. [`RigSim::settle_at_rest`] finds the
//! equilibrium first, by dynamic relaxation (kinetic damping): steps with
//! the top disc held, every rate zeroed whenever the kinetic energy passes
//! a maximum (at the maximum of a mode's swing its potential energy is at
//! its minimum along the swing), until the rotor's centre stays put.

use super::RigSim;
use crate::model::drive::Drive;

/// The window over which the rotor must stay put \[s\].
const WINDOW: f64 = 0.2;
/// Relaxation time at most \[s\].
const MAX_TIME: f64 = 60.0;

impl RigSim {
    /// Kinetic energy of the bodies about their centres of mass, from the
    /// chain's mass properties \[J\].
    pub fn kinetic_energy(&self) -> f64 {
        let mut e = 0.0;
        for (i, h) in self.bodies.iter().enumerate() {
            let rb = &self.world.bodies[*h];
            let b = &self.chain.bodies[i];
            let v = rb.velocity_at_point(self.com(i));
            let w = rb.position().rotation.inverse() * rb.angvel();
            let iw: [f64; 3] =
                std::array::from_fn(|a| (0..3).map(|k| b.inertia[a][k] * w[k]).sum());
            e +=
                0.5 * b.mass * v.length_squared() + 0.5 * (w.x * iw[0] + w.y * iw[1] + w.z * iw[2]);
        }
        e
    }

    fn zero_rates(&mut self) {
        let (mb, _) = self
            .world
            .multibody_joints
            .get_mut(self.joints[0])
            .expect("drive");
        mb.generalized_velocity_mut().fill(0.0);
        self.sync();
    }

    /// Brings the rig to rest in its static equilibrium (gravity, the rod's
    /// rest shape, the imbalance's weight), the top disc held, until the
    /// rotor's centre moves less than `tol` \[m\] over 0.2 s of relaxation;
    /// then time, steps and the angle histories start afresh (the drive
    /// angle at zero). Returns the relaxation time it took \[s\] (`None` if
    /// it did not settle within 60 s).
    pub fn settle_at_rest(&mut self, tol: f64) -> Option<f64> {
        let drive = self.drive;
        self.drive = Drive::constant_speed(0.0);
        let dt = self.settings.dt;
        let window = (WINDOW / dt).ceil() as u64;
        let mut mark = self.rotor_centre();
        let mut last = 0.0;
        let mut settled = None;
        for k in 1..=(MAX_TIME / dt).ceil() as u64 {
            self.step();
            // Every rate to zero at each maximum of the kinetic energy.
            let e = self.kinetic_energy();
            if e < last {
                self.zero_rates();
                last = 0.0;
            } else {
                last = e;
            }
            if k % window == 0 {
                let c = self.rotor_centre();
                if (c - mark).length() < tol {
                    settled = Some(k as f64 * dt);
                    break;
                }
                mark = c;
            }
        }
        self.zero_rates();
        self.drive = drive;
        self.restart_clock();
        settled
    }

    /// Time, steps, the angle histories and the energy's gravity datum
    /// start afresh at the present state (the rig at rest).
    pub(super) fn restart_clock(&mut self) {
        self.t = 0.0;
        self.steps = 0;
        self.drive_torque = 0.0;
        self.theta = Default::default();
        self.alpha = Default::default();
        self.whirl = Default::default();
        self.set_drive_velocity(0.0);
        self.sync();
        self.track_angles();
        self.gravity_datum = (0..self.bodies.len())
            .map(|i| -self.chain.bodies[i].mass * self.world.gravity.dot(self.com(i)))
            .sum();
    }
}
