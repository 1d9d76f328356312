//! What the rig reports: its energy, the record's samples, the 3-D geometry
//! and frames, the divergence check, and the run loop that feeds them to a
//! sink ([`simulate`]).

use super::sim::{v3, RigSim};
use crate::model::contact::ContactState;
use crate::record::RunStats;
use crate::record::{
    ContactPoint, Outcome, Pose as RecordPose, RigFrame, RigGeometry, Sample, Sink,
};
use crate::rig::chain::JointKind;
use rapier3d_f64::prelude::*;

impl RigSim {
    /// Mechanical energy: kinetic, gravity (from the rest configuration),
    /// springs, contact \[J\].
    pub fn energy(&self) -> f64 {
        let g = self.world.gravity;
        let mut e = self.kinetic_energy() - self.gravity_datum;
        for i in 0..self.bodies.len() {
            e -= self.chain.bodies[i].mass * g.dot(self.com(i));
        }
        for (j, h) in self.chain.joints.iter().zip(&self.joints) {
            if let JointKind::Ball {
                stiffness, rest, ..
            } = j.kind
            {
                let (mb, link_id) = self.world.multibody_joints.get(*h).expect("joint");
                let th = mb
                    .link(link_id)
                    .expect("link")
                    .joint()
                    .joint_rot()
                    .to_scaled_axis();
                for k in 0..3 {
                    e += 0.5 * stiffness[k] * (th[k] - rest[k]).powi(2);
                }
            }
        }
        let k = self.rim();
        if k.gap < 0.0 {
            e += 0.5 * self.law.k_p * k.gap * k.gap;
        }
        e
    }

    /// The record of the rotor now.
    pub fn sample(&mut self) -> Sample {
        let c = self.rotor_centre();
        let v = self.rotor_centre_velocity();
        let rho = (c.x * c.x + c.y * c.y).sqrt();
        let theta_dot = self.body(0).angvel().z;
        let theta = self.theta.total;
        let q = self.rotor().position().rotation;
        let w = self.rotor().angvel();
        let axis = q * Vector::Z;
        let psi = axis.z.clamp(-1.0, 1.0).acos();
        let psi_dot = if psi.sin() > 1e-12 {
            -w.cross(axis).z / psi.sin()
        } else {
            0.0
        };
        let alpha = self.alpha.total;
        let whirl = self.whirl.total;
        let (rho_dot, whirl_rate) = if rho > 1e-15 {
            (
                (c.x * v.x + c.y * v.y) / rho,
                (c.x * v.y - c.y * v.x) / (rho * rho),
            )
        } else {
            (0.0, 0.0)
        };
        let k = self.rim();
        let et = Vector::Z.cross(k.normal);
        let v_rel = self.hook.slip_velocity(&self.world.bodies, &k).dot(et);
        let f = self.forces;
        Sample {
            t: self.t,
            x: c.x,
            y: c.y,
            rho,
            rho_dot,
            whirl,
            whirl_rate,
            theta,
            theta_dot,
            phi: whirl - theta,
            phi_dot: whirl_rate - theta_dot,
            alpha,
            alpha_dot: w.z,
            psi,
            psi_dot,
            f_n: f.normal,
            f_t: f.friction.dot(et),
            v_rel,
            state: f.state,
            drive_torque: self.drive_torque,
            energy: self.energy(),
        }
    }

    /// The rig's shapes for viewers.
    pub fn geometry(&self) -> RigGeometry {
        let mut segments = Vec::new();
        let mut top = None;
        let mut bottom = None;
        for b in &self.chain.bodies {
            for s in &b.shapes {
                match s.link.as_str() {
                    "top_disc" => top = Some(s.cylinder),
                    "bottom_disc" => bottom = Some(s.cylinder),
                    _ => segments.push(s.cylinder),
                }
            }
        }
        let sh = &self.chain.shell;
        RigGeometry {
            shell_inner_radius: sh.inner_radius,
            shell_wall: sh.wall,
            shell_z: sh.z,
            shell_length: sh.length,
            top_disc: top.unwrap_or(crate::record::Cylinder {
                radius: 0.1,
                length: 0.01,
            }),
            segments,
            bottom_disc: bottom.unwrap_or(crate::record::Cylinder {
                radius: self.chain.rotor.radius,
                length: self.chain.rotor.thickness,
            }),
            imbalance_radius: 0.005,
        }
    }

    /// The 3-D frame now: poses of every shape, the imbalance and the contact.
    pub fn frame(&self) -> RigFrame {
        let pose_of = |body: usize, centre: [f64; 3]| {
            let rb = self.body(body);
            let p = rb.position() * v3(centre);
            let q = rb.position().rotation;
            RecordPose {
                translation: [p.x, p.y, p.z],
                rotation: [q.x, q.y, q.z, q.w],
            }
        };
        let mut segments = Vec::new();
        let mut top = RecordPose::at([0.0; 3]);
        let mut bottom = RecordPose::at([0.0; 3]);
        for (i, b) in self.chain.bodies.iter().enumerate() {
            for s in &b.shapes {
                let p = pose_of(i, s.centre);
                match s.link.as_str() {
                    "top_disc" => top = p,
                    "bottom_disc" => bottom = p,
                    _ => segments.push(p),
                }
            }
        }
        let imbalance = self
            .chain
            .imbalance
            .map(|(b, p, _)| {
                let x = self.body(b).position() * v3(p);
                [x.x, x.y, x.z]
            })
            .unwrap_or(bottom.translation);
        let f = self.forces;
        let contact = (f.state != ContactState::Free).then(|| {
            let k = self.rim();
            let force = -k.normal * f.normal + f.friction;
            ContactPoint {
                point: [k.wall.x, k.wall.y, k.wall.z],
                force: [force.x, force.y, force.z],
                state: f.state,
            }
        });
        RigFrame {
            t: self.t,
            top_disc: top,
            segments,
            bottom_disc: bottom,
            imbalance,
            contact,
        }
    }

    /// Why the state is not acceptable, if it is not: non-finite values or a
    /// penetration deeper than the clearance.
    pub fn check(&self) -> Option<String> {
        let c = self.rotor_centre();
        let v = self.rotor_centre_velocity();
        if !(c.is_finite() && v.is_finite()) {
            return Some(format!(
                "non-finite state: rotor centre {c:?}, velocity {v:?}"
            ));
        }
        let k = self.rim();
        let clearance = self.chain.shell.inner_radius - self.chain.rotor.radius;
        if -k.gap > clearance {
            return Some(format!(
                "penetration {:.6} m deeper than the clearance {clearance} m: rotor centre ({:.6}, {:.6}, {:.6}) m, velocity ({:.4}, {:.4}, {:.4}) m/s",
                -k.gap, c.x, c.y, c.z, v.x, v.y, v.z
            ));
        }
        None
    }
}

/// Runs the rig for `duration`, feeding samples at `sample_rate` and frames
/// at the settings' frame rate to `sink`.
pub fn simulate(
    sim: &mut RigSim,
    duration: f64,
    sample_rate: f64,
    sink: &mut dyn Sink,
) -> std::io::Result<(RunStats, Outcome)> {
    let dt = sim.settings.dt;
    let n = (duration / dt).round() as u64;
    let mut stats = RunStats::default();
    sink.geometry(&sim.geometry())?;
    let s = sim.sample();
    sink.sample(&s)?;
    stats.samples += 1;
    sink.frame(&sim.frame())?;
    let mut next_sample = 1u64;
    let mut next_frame = 1u64;
    let frame_rate = sim.settings.frame_rate;
    for _ in 0..n {
        sim.step();
        stats.steps += 1;
        if let Some(reason) = sim.check() {
            let outcome = Outcome::Diverged {
                t: sim.t,
                reason: format!("at t = {:.6} s: {reason}", sim.t),
            };
            sink.finish(&outcome)?;
            return Ok((stats, outcome));
        }
        let t = sim.t;
        if t + 0.5 * dt >= next_sample as f64 / sample_rate {
            let s = sim.sample();
            sink.sample(&s)?;
            stats.samples += 1;
            if crate::interrupt::requested() {
                let outcome = Outcome::Interrupted { interrupted_at: t };
                stats.evaluations = stats.steps;
                sink.finish(&outcome)?;
                return Ok((stats, outcome));
            }
            while t + 0.5 * dt >= next_sample as f64 / sample_rate {
                next_sample += 1;
            }
        }
        if frame_rate > 0.0 && t + 0.5 * dt >= next_frame as f64 / frame_rate {
            sink.frame(&sim.frame())?;
            while t + 0.5 * dt >= next_frame as f64 / frame_rate {
                next_frame += 1;
            }
        }
    }
    stats.evaluations = stats.steps;
    let outcome = Outcome::Completed;
    sink.finish(&outcome)?;
    Ok((stats, outcome))
}
