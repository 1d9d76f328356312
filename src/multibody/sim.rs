//! The multibody rig in Rapier: a reduced-coordinate multibody built from a
//! [`Chain`], stepped at a fixed dt, with the shell contact of [`hook`].
//!
//! - The top disc hangs from the fixed ground on a revolute joint: kinematic
//!   for a speed drive (its velocity is written every step), dynamic with a
//!   constant torque otherwise.
//! - Each rod joint is a spherical multibody joint with implicit per-axis
//!   springs (`MultibodyJoint::set_spring`, integrated by Rapier's linearly
//!   implicit Euler). Rapier's 3-DOF joint coordinates drift from the joint's
//!   true rotation when a segment cones; every step re-anchors each spring
//!   so that it acts on the true rotation vector. Rapier's default joint
//!   damping (0.1 per axis) is replaced by the rig's.
//! - The contact stiffness is K_p exactly: Rapier's soft contact acts as an
//!   implicit spring of stiffness `r omega^2`, r the effective mass at the
//!   contact, so every step sets `omega = sqrt(K_p / r)` from the multibody's
//!   Jacobian and augmented mass matrix (one contact point, no relax pass).

use super::hook::{HookObservation, ShellHook};
use super::settings::RapierSettings;
use crate::model::contact::{ContactLaw, ContactState};
use crate::model::drive::Drive;
use crate::rig::chain::{Chain, JointKind};
use rapier3d_f64::prelude::*;
use std::sync::Mutex;

/// Unwraps an angle sequence.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Unwrap {
    pub(super) last: Option<f64>,
    pub(super) total: f64,
}

impl Unwrap {
    pub(super) fn push(&mut self, wrapped: f64) -> f64 {
        match self.last {
            None => self.total = wrapped,
            Some(l) => {
                let mut d = wrapped - l;
                d -= std::f64::consts::TAU * (d / std::f64::consts::TAU).round();
                self.total += d;
            }
        }
        self.last = Some(wrapped);
        self.total
    }
}

/// Twist angle of a rotation about the world z axis (swing-twist split).
fn twist_z(q: Rotation) -> f64 {
    2.0 * q.z.atan2(q.w)
}

/// Contact forces after a step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactForces {
    /// Normal force on the rotor, towards the axis \[N\].
    pub normal: f64,
    /// Friction force on the rotor (world) \[N\].
    pub friction: Vector,
    /// Contact state.
    pub state: ContactState,
}

/// The rig in Rapier, ready to step.
pub struct RigSim {
    /// The chain it was built from.
    pub chain: Chain,
    /// Settings.
    pub settings: RapierSettings,
    /// The contact law (stiffness, damping, friction).
    pub law: ContactLaw,
    /// The drive.
    pub drive: Drive,
    pub(super) world: PhysicsWorld,
    pub(super) bodies: Vec<RigidBodyHandle>,
    pub(super) joints: Vec<MultibodyJointHandle>,
    pub(super) disc_collider: ColliderHandle,
    pub(super) hook: ShellHook,
    pub(super) drive_dof: usize,
    /// Time \[s\].
    pub t: f64,
    /// Steps taken.
    pub steps: u64,
    pub(super) forces: ContactForces,
    pub(super) theta: Unwrap,
    pub(super) alpha: Unwrap,
    pub(super) whirl: Unwrap,
    pub(super) drive_torque: f64,
    pub(super) gravity_datum: f64,
    scratch: Scratch,
    /// The damping ratio that gives the shell's restitution, if the chain
    /// gives one (found by bisection: once, at construction).
    restitution_zeta: Option<f64>,
    /// The external loads on the rotor (force at its centre of mass, torque)
    /// that [`RigSim::add_rotor_force`] and [`RigSim::add_rotor_torque`] set.
    loads: (Vector, Vector),
}

/// Two vectors over the non-kinematic dofs, kept between steps.
type Scratch = (nalgebra::DVector<f64>, nalgebra::DVector<f64>);

/// The drive joint's axis (in the world, which is its parent's frame).
fn drive_axis(chain: &Chain) -> Vector {
    match chain.joints[0].kind {
        JointKind::Drive { axis, .. } => v3(axis),
        _ => Vector::Z,
    }
}

pub(super) fn v3(a: [f64; 3]) -> Vector {
    Vector::new(a[0], a[1], a[2])
}

/// Inserts the chain's joints into the multibody, in chain order: the drive
/// joint (kinematic under a speed drive) and the rod's spherical joints.
fn insert_joints(
    world: &mut PhysicsWorld,
    chain: &Chain,
    bodies: &[RigidBodyHandle],
    ground: RigidBodyHandle,
    drive: &Drive,
) -> Vec<MultibodyJointHandle> {
    let mut joints = Vec::new();
    for j in &chain.joints {
        let parent = j.parent.map(|p| bodies[p]).unwrap_or(ground);
        let child = bodies[j.child];
        let h = match j.kind {
            JointKind::Drive { axis, .. } => {
                let data = RevoluteJointBuilder::new(v3(axis))
                    .local_anchor1(v3(j.origin))
                    .local_anchor2(Vector::ZERO)
                    .contacts_enabled(false);
                if matches!(drive, Drive::Speed { .. }) {
                    world
                        .multibody_joints
                        .insert_kinematic(parent, child, data, true)
                } else {
                    world.multibody_joints.insert(parent, child, data, true)
                }
            }
            JointKind::Ball { .. } => {
                let data = SphericalJointBuilder::new()
                    .local_anchor1(v3(j.origin))
                    .local_anchor2(Vector::ZERO)
                    .contacts_enabled(false);
                world.multibody_joints.insert(parent, child, data, true)
            }
        }
        .expect("a chain joint inserts into the multibody");
        joints.push(h);
    }
    joints
}

/// Sets the joint springs and damping of the chain (replacing Rapier's
/// default 0.1 per DOF); returns the drive joint's degree of freedom.
fn set_springs(
    world: &mut PhysicsWorld,
    chain: &Chain,
    joints: &[MultibodyJointHandle],
    settings: &RapierSettings,
) -> usize {
    // Rapier's springs are backward Euler (force at q + h v+); a joint
    // damping of -(1 - beta) k h moves that to q + beta h v+.
    let step = settings.substep();
    let less_implicit = 1.0 - settings.spring_implicitness;
    // Springs and damping (replacing Rapier's default 0.1 per DOF).
    let mut drive_dof = 0;
    {
        let (mb, _) = world
            .multibody_joints
            .get_mut(joints[0])
            .expect("drive joint");
        mb.forward_kinematics(&world.bodies, true);
        mb.set_refinement_tolerance(settings.coriolis_tolerance);
        mb.set_coriolis_implicitness(settings.coriolis_implicitness);
    }
    for (j, h) in chain.joints.iter().zip(joints) {
        let (mb, link_id) = world.multibody_joints.get_mut(*h).expect("joint");
        let link = mb.link_mut(link_id).expect("link");
        let a = link.assembly_id();
        match j.kind {
            JointKind::Drive { damping, .. } => {
                drive_dof = a;
                mb.damping_mut()[a] = damping;
            }
            JointKind::Ball {
                stiffness,
                rest,
                damping,
            } => {
                for k in 0..3 {
                    link.joint.set_spring(3 + k, stiffness[k], rest[k]);
                }
                for (k, c) in damping.iter().enumerate() {
                    mb.damping_mut()[a + k] = *c - less_implicit * stiffness[k] * step;
                }
            }
        }
    }
    drive_dof
}

impl RigSim {
    /// Builds the multibody of `chain`.
    pub fn new(chain: &Chain, law: ContactLaw, drive: Drive, settings: RapierSettings) -> Self {
        let mut world = PhysicsWorld::new();
        world.gravity = if settings.gravity {
            Vector::new(0.0, 0.0, -crate::rig::GRAVITY)
        } else {
            Vector::ZERO
        };
        let ground = world.bodies.insert(RigidBodyBuilder::fixed());
        let origins = chain.rest_origins();
        let mut bodies = Vec::new();
        for (b, o) in chain.bodies.iter().zip(&origins) {
            let i = b.inertia;
            let m = Matrix::from_cols(
                Vector::new(i[0][0], i[1][0], i[2][0]),
                Vector::new(i[0][1], i[1][1], i[2][1]),
                Vector::new(i[0][2], i[1][2], i[2][2]),
            );
            let mp = MassProperties::with_inertia_matrix(v3(b.com), b.mass, m);
            let rb = RigidBodyBuilder::dynamic()
                .translation(v3(*o))
                .additional_mass_properties(mp)
                .can_sleep(false)
                .linear_damping(0.0)
                .angular_damping(0.0);
            bodies.push(world.bodies.insert(rb));
        }
        // Contact proxies: two balls that always overlap.
        let shell_body = world
            .bodies
            .insert(RigidBodyBuilder::fixed().translation(Vector::new(0.0, 0.0, chain.shell.z)));
        let shell_collider = world.colliders.insert_with_parent(
            ColliderBuilder::ball(chain.shell.inner_radius).density(0.0),
            shell_body,
            &mut world.bodies,
        );
        let rotor = bodies[chain.rotor.body];
        let disc_collider = world.colliders.insert_with_parent(
            ColliderBuilder::ball(chain.rotor.radius)
                .translation(v3(chain.rotor.centre))
                .density(0.0)
                .active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS),
            rotor,
            &mut world.bodies,
        );
        let joints = insert_joints(&mut world, chain, &bodies, ground, &drive);
        let drive_dof = set_springs(&mut world, chain, &joints, &settings);
        if let Drive::Torque(tq) = drive {
            world.bodies[bodies[0]].add_torque(drive_axis(chain) * tq, true);
        }
        let p = &mut world.integration_parameters;
        p.dt = settings.dt;
        p.num_solver_iterations = settings.substeps.max(1);
        p.num_internal_pgs_iterations = settings.pgs_iterations.max(1);
        p.num_internal_stabilization_iterations = 0;
        p.normalized_max_corrective_velocity = 1e6;
        p.max_ccd_substeps = 0;
        let friction = law.friction;
        let hook = ShellHook {
            shell_collider,
            rotor_body: rotor,
            rotor_centre: v3(chain.rotor.centre),
            rotor_radius: chain.rotor.radius,
            rotor_half_thickness: 0.5 * chain.rotor.thickness,
            shell_radius: chain.shell.inner_radius,
            friction,
            stick_speed: settings.stick_speed,
            seen: Mutex::new(HookObservation::default()),
            stuck: std::sync::atomic::AtomicBool::new(false),
        };
        let mut sim = RigSim {
            chain: chain.clone(),
            settings,
            law,
            drive,
            world,
            bodies,
            joints,
            disc_collider,
            hook,
            drive_dof,
            t: 0.0,
            steps: 0,
            forces: ContactForces::default(),
            theta: Unwrap::default(),
            alpha: Unwrap::default(),
            whirl: Unwrap::default(),
            drive_torque: 0.0,
            gravity_datum: 0.0,
            scratch: Scratch::default(),
            restitution_zeta: chain
                .shell
                .restitution
                .map(crate::model::contact::zeta_for_restitution),
            loads: (Vector::ZERO, Vector::ZERO),
        };
        // The drive's rate, the angles' histories and gravity's datum (its
        // potential is counted from the rig hanging at rest) at the start.
        sim.restart_clock();
        sim
    }

    pub(super) fn set_drive_velocity(&mut self, t: f64) {
        if let Some(w) = self.drive.speed(t) {
            let (mb, _) = self
                .world
                .multibody_joints
                .get_mut(self.joints[0])
                .expect("drive");
            mb.generalized_velocity_mut()[self.drive_dof] = w;
        }
    }

    /// Updates the link poses and velocities of the rigid bodies from the
    /// generalized coordinates and velocities (Rapier's forward kinematics
    /// writes the poses only: without the velocities a state set between
    /// steps showed the old ones to [`RigSim::sample`], to the stationary
    /// damping and to the hook's slip speed in the next step).
    pub(super) fn sync(&mut self) {
        let (mb, _) = self
            .world
            .multibody_joints
            .get_mut(self.joints[0])
            .expect("drive");
        mb.forward_kinematics(&self.world.bodies, true);
        mb.update_rigid_bodies(&mut self.world.bodies, true);
        mb.update_velocities(&mut self.world.bodies);
    }

    /// Bends every rod joint about x and y so that the rotor's centre moves
    /// by about (dx, dy) as under a lateral tip load (the static shape of a
    /// cantilever: joint angles proportional to their distance from the
    /// tip), on top of the rest shape.
    pub fn displace_rotor(&mut self, dx: f64, dy: f64) {
        let origins = self.chain.rest_origins();
        let tip_z = origins[self.chain.rotor.body][2] + self.chain.rotor.centre[2];
        let arms: Vec<f64> = self.chain.joints[1..]
            .iter()
            .map(|j| {
                let z = j.parent.map(|p| origins[p][2]).unwrap_or(0.0) + j.origin[2];
                z - tip_z
            })
            .collect();
        let s2: f64 = arms.iter().map(|a| a * a).sum();
        for (j, arm) in self.joints[1..].iter().zip(&arms) {
            let (mb, link_id) = self.world.multibody_joints.get_mut(*j).expect("joint");
            let link = mb.link_mut(link_id).expect("link");
            // Rotating about y by +b moves the point below by -b*arm along x.
            let bx = dy * arm / s2; // about x: moves below by +b*arm along y
            let by = -dx * arm / s2;
            let mut disp = [0.0; 3];
            disp[0] = bx;
            disp[1] = by;
            link.joint.apply_displacement(&disp);
        }
        self.sync();
        // The whirl angle starts afresh at the displaced position.
        self.whirl = Unwrap::default();
        self.track_angles();
    }

    /// Sets the rod's joint rates so that the rotor's centre moves at about
    /// (vx, vy) in the first bending mode shape (joint rates proportional to
    /// their distance from the tip); the other rates are left as they are.
    pub fn give_rotor_velocity(&mut self, vx: f64, vy: f64) {
        let arms = self.chain.joint_arms();
        let s2: f64 = arms.iter().map(|a| a * a).sum();
        for (j, arm) in self.joints[1..].iter().zip(&arms) {
            let (mb, link_id) = self.world.multibody_joints.get_mut(*j).expect("joint");
            let a = mb.link(link_id).expect("link").assembly_id();
            let mut v = mb.generalized_velocity_mut();
            v[a] += vy * arm / s2;
            v[a + 1] -= vx * arm / s2;
        }
        self.sync();
    }

    /// Re-anchors each rod spring on the joint's true rotation vector.
    fn reanchor_springs(&mut self) {
        for (j, h) in self.chain.joints.iter().zip(&self.joints) {
            if let JointKind::Ball {
                stiffness, rest, ..
            } = j.kind
            {
                let (mb, link_id) = self.world.multibody_joints.get_mut(*h).expect("joint");
                let joint = &mut mb.link_mut(link_id).expect("link").joint;
                let q = joint.coords();
                let th = joint.joint_rot().to_scaled_axis();
                for k in 0..3 {
                    joint.set_spring(3 + k, stiffness[k], rest[k] + q[3 + k] - th[k]);
                }
            }
        }
    }

    /// The effective mass of the multibody at the rim point along `n`, as the
    /// contact solver sees it (the augmented mass includes the implicit
    /// springs and damping) \[kg\]. `scratch` holds the contact's generalized
    /// direction and its solve (reused from step to step: no allocation).
    fn effective_mass(&self, point: Vector, n: Vector, scratch: &mut Scratch) -> f64 {
        let (mb, link_id) = self
            .world
            .multibody_joints
            .get(self.joints[self.chain.rotor.body])
            .expect("rotor joint");
        let fallback = self.chain.bodies[self.chain.rotor.body].mass;
        let ndofs = mb.ndofs();
        let com = self.com(self.chain.rotor.body);
        let jac = mb.body_jacobian(link_id);
        let torque = (point - com).cross(n);
        let f = [n.x, n.y, n.z, torque.x, torque.y, torque.z];
        let (jr, x) = (&mut scratch.0, &mut scratch.1);
        if jr.len() != ndofs {
            *jr = nalgebra::DVector::zeros(ndofs);
            *x = nalgebra::DVector::zeros(ndofs);
        }
        // The solve is over the non-kinematic dofs (it zeroes the kinematic
        // ones' entries): their generalized direction is zero.
        jr.fill(0.0);
        for link in mb.links().filter(|l| !l.joint.kinematic) {
            let a = link.assembly_id();
            for c in a..a + link.joint.ndofs() {
                jr[c] = (0..6).map(|r| jac[(r, c)] * f[r]).sum();
            }
        }
        x.copy_from(jr);
        if !mb.solve_augmented_mass(x) {
            // Before the first step the factorization does not exist yet.
            return fallback;
        }
        let inv = jr.dot(x);
        if inv > 0.0 {
            1.0 / inv
        } else {
            fallback
        }
    }

    /// How Rapier factorizes the multibody's mass matrix: along the tree as
    /// articulated-body inertias, without a dense matrix (the default of the
    /// vendored crate), by its tree assembly and LU, or by its original dense
    /// sum over the links at O(links x ndofs^2); the same solves up to
    /// rounding (for before/after benchmarks).
    pub fn set_mass_matrix_assembly(&mut self, assembly: MassMatrixAssembly) {
        let (mb, _) = self
            .world
            .multibody_joints
            .get_mut(self.joints[0])
            .expect("drive");
        mb.set_mass_matrix_assembly(assembly);
    }

    /// Contact stiffness K_p through the effective mass at the contact, for
    /// the step about to be taken; with a gap the hook drops the contact
    /// (from the same poses), so the softness is not read and not computed.
    fn set_contact_softness(&mut self) {
        let k = self.hook.contact(&self.world.bodies);
        if k.gap > 0.0 {
            return;
        }
        let mut scratch = std::mem::take(&mut self.scratch);
        let r = self.effective_mass(k.point, k.normal, &mut scratch);
        self.scratch = scratch;
        let omega = (self.law.k_p / r).sqrt();
        // Rapier's soft contact is a backward-Euler spring-damper: it adds a
        // numerical damping h K_p (COR 0.88 at dt = 1e-4). Remove all but the
        // kept fraction of it, which leaves the contact spring integrated
        // nearly symplectically (COR independent of dt, see `bench`).
        let h = self.settings.substep();
        let physical = self
            .restitution_zeta
            .unwrap_or_else(|| self.law.c_p / (2.0 * (self.law.k_p * r).sqrt()));
        let zeta = physical - 0.5 * (1.0 - self.settings.contact_numerical_damping) * omega * h;
        self.world.integration_parameters.static_contact_softness =
            SpringCoefficients::new(omega / std::f64::consts::TAU, zeta);
    }

    /// Advances one step.
    pub fn step(&mut self) {
        let dt = self.settings.dt;
        self.set_drive_velocity(self.t + 0.5 * dt);
        self.reanchor_springs();
        self.set_contact_softness();
        self.apply_stationary_damping();
        self.apply_motor_torque();
        self.world.step_with_events(&self.hook, &());
        self.t = (self.steps + 1) as f64 * dt;
        self.steps += 1;
        self.read_forces();
        self.drive_torque = self.compute_drive_torque();
        self.track_angles();
    }

    /// Unwraps the drive, spin and whirl angles (every step, so that no turn
    /// is lost however seldom the record is sampled).
    pub(super) fn track_angles(&mut self) {
        let top = twist_z(self.body(0).position().rotation);
        let spin = twist_z(self.rotor().position().rotation);
        let c = self.rotor_centre();
        self.theta.push(top);
        self.alpha.push(spin);
        self.whirl.push(c.y.atan2(c.x));
    }

    fn read_forces(&mut self) {
        let dt = self.settings.dt;
        // Rapier keeps the step's total normal impulse but only the last
        // substep's friction impulse (its warm start): the friction force is
        // that over the substep, and the cone is the last substep's (the one
        // the solver clamped to). With one substep, the step's.
        let h = self.settings.substep();
        let mut f = ContactForces::default();
        let mut last_normal = 0.0;
        let shell_is_1;
        if let Some(pair) = self
            .world
            .narrow_phase
            .contact_pair(self.hook.shell_collider, self.disc_collider)
        {
            shell_is_1 = pair.collider1 == self.hook.shell_collider;
            for m in pair.solver_manifolds() {
                for sc in &m.data.solver_contacts {
                    let d = &m.points[sc.contact_indices()[0] as usize].data;
                    // The friction impulse acts on body 1 along the
                    // tangent (the solver applies +t to body 1, -t to
                    // body 2): on the rotor it is that with the rotor's sign.
                    let sign = if shell_is_1 { -1.0 } else { 1.0 };
                    f.normal += d.impulse / dt;
                    last_normal += d.warmstart_impulse / h;
                    f.friction += d.warmstart_tangent_world * (sign / h);
                }
            }
        }
        let mu = self.hook.seen.lock().map(|s| s.friction).unwrap_or(0.0);
        f.state = if f.normal <= 0.0 {
            ContactState::Free
        } else if f.friction.length() < mu * last_normal * (1.0 - 1e-6) {
            ContactState::Stick
        } else {
            ContactState::Slip
        };
        self.hook.stuck.store(
            f.state == ContactState::Stick,
            std::sync::atomic::Ordering::Relaxed,
        );
        self.forces = f;
    }

    /// The torque the drive applies to the top disc \[N m\]: the prescribed
    /// torque, or for a speed drive the reaction of the first rod joint
    /// (its torsion spring and damper) plus I1 times the drive acceleration.
    fn compute_drive_torque(&self) -> f64 {
        match self.drive {
            Drive::Torque(tq) => tq,
            Drive::Motor { .. } => self.drive.torque_at(self.drive_speed()).unwrap_or(0.0),
            Drive::Speed { .. } => {
                let j = &self.chain.joints[1];
                let (mb, link_id) = self.world.multibody_joints.get(self.joints[1]).expect("j");
                let link = mb.link(link_id).expect("link");
                let th = link.joint().joint_rot().to_scaled_axis();
                let a = link.assembly_id();
                let v = mb.generalized_velocity()[a + 2];
                let (k, rest, c) = match j.kind {
                    JointKind::Ball {
                        stiffness,
                        rest,
                        damping,
                    } => (stiffness[2], rest[2], damping[2]),
                    _ => (0.0, 0.0, 0.0),
                };
                let i1 = self.chain.bodies[0].inertia[2][2];
                let acc = self.drive.step_acceleration(self.t, self.settings.dt);
                -(k * (th.z - rest) + c * v) + i1 * acc
            }
        }
    }

    /// The drive joint's rate's index in [`crate::multibody::RigState::velocities`].
    pub fn drive_dof(&self) -> usize {
        self.drive_dof
    }

    /// The drive joint's speed \[rad/s\].
    pub fn drive_speed(&self) -> f64 {
        let (mb, _) = self
            .world
            .multibody_joints
            .get(self.joints[0])
            .expect("drive");
        mb.generalized_velocity()[self.drive_dof]
    }

    /// A motor drive's torque for the coming step, from the drive's speed at
    /// its start (explicit: the line's slope times dt over I1 is tiny).
    fn apply_motor_torque(&mut self) {
        if let Drive::Motor { .. } = self.drive {
            let tq = self.drive.torque_at(self.drive_speed()).unwrap_or(0.0);
            let axis = drive_axis(&self.chain);
            let top = &mut self.world.bodies[self.bodies[0]];
            top.reset_torques(false);
            top.add_torque(axis * tq, false);
        }
    }

    /// Effective mass at the rotor's rim point along the contact normal, as
    /// the contact solver sees it \[kg\].
    pub fn contact_effective_mass(&self) -> f64 {
        let k = self.rim();
        self.effective_mass(k.point, k.normal, &mut Scratch::default())
    }

    /// World centre of mass of body `i` (from the chain, valid before the first step).
    pub(super) fn com(&self, i: usize) -> Vector {
        self.body(i).position() * v3(self.chain.bodies[i].com)
    }

    /// Adds a constant external force on the rotor at a world point (it acts
    /// until [`RigSim::clear_rotor_loads`]).
    pub fn add_rotor_force(&mut self, force: Vector, point: Vector) {
        let com = self.com(self.chain.rotor.body);
        let torque = (point - com).cross(force);
        self.loads.0 += force;
        self.loads.1 += torque;
        let rb = self.rotor_mut();
        rb.add_force(force, true);
        rb.add_torque(torque, true);
    }

    /// Adds a constant external torque on the rotor.
    pub fn add_rotor_torque(&mut self, torque: Vector) {
        self.loads.1 += torque;
        self.rotor_mut().add_torque(torque, true);
    }

    /// Removes the external loads on the rotor.
    pub fn clear_rotor_loads(&mut self) {
        self.loads = (Vector::ZERO, Vector::ZERO);
        let rb = self.rotor_mut();
        rb.reset_forces(true);
        rb.reset_torques(true);
    }

    /// The rotor's loads for the coming step: the external ones plus the
    /// stationary damping `-c v` on the centre's horizontal velocity, at
    /// the centre (explicit: `c dt / m` is tiny for any physical `c`).
    fn apply_stationary_damping(&mut self) {
        let c = self.chain.stationary_damping;
        if c == 0.0 {
            return;
        }
        let v = self.rotor_centre_velocity();
        let f = Vector::new(-c * v.x, -c * v.y, 0.0);
        let arm = self.rotor_centre() - self.com(self.chain.rotor.body);
        let (force, torque) = (self.loads.0 + f, self.loads.1 + arm.cross(f));
        let rb = self.rotor_mut();
        rb.reset_forces(false);
        rb.reset_torques(false);
        rb.add_force(force, false);
        rb.add_torque(torque, false);
    }

    /// Contact forces of the last step.
    pub fn contact_forces(&self) -> ContactForces {
        self.forces
    }

    /// The rotor's rim contact as the bodies stand now.
    pub fn rim(&self) -> super::hook::RimContact {
        self.hook.contact(&self.world.bodies)
    }

    /// The rotor body.
    pub fn rotor(&self) -> &RigidBody {
        &self.world.bodies[self.bodies[self.chain.rotor.body]]
    }

    /// Mutable access to the rotor body (external loads in tests).
    pub fn rotor_mut(&mut self) -> &mut RigidBody {
        &mut self.world.bodies[self.bodies[self.chain.rotor.body]]
    }

    /// A body of the chain.
    pub fn body(&self, i: usize) -> &RigidBody {
        &self.world.bodies[self.bodies[i]]
    }

    /// World position of the rotor's centre \[m\].
    pub fn rotor_centre(&self) -> Vector {
        self.rotor().position() * v3(self.chain.rotor.centre)
    }

    /// Velocity of the rotor's centre \[m/s\].
    pub fn rotor_centre_velocity(&self) -> Vector {
        self.rotor().velocity_at_point(self.rotor_centre())
    }
}
