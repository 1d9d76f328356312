//! The discretized rig as the multibody engine builds it: rigid bodies with
//! their mass properties, joined by a drive joint and spring-loaded ball
//! joints, plus the shell and the rotor's contact geometry.
//!
//! A [`Chain`] is what a URDF file holds once its fixed joints are fused and
//! each coincident triplet of revolute joints (about x, y, z) is fused into
//! one ball joint (see [`super::urdf`]).

use crate::record::Cylinder;

/// A 3-vector.
pub type Vec3 = [f64; 3];

/// A rigid body of the chain, in its own link frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Name of the URDF link the body's frame belongs to.
    pub name: String,
    /// Mass \[kg\].
    pub mass: f64,
    /// Centre of mass in the link frame \[m\].
    pub com: Vec3,
    /// Inertia tensor about the centre of mass, in link axes \[kg m^2\].
    pub inertia: [[f64; 3]; 3],
    /// Cylinders to draw (see [`Shape`]).
    pub shapes: Vec<Shape>,
}

/// A cylinder of a body, for drawing, with the URDF link it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Shape {
    /// The URDF link (`top_disc`, `rod_3`, `bottom_disc`, ...).
    pub link: String,
    /// Centre in the body frame (the axis along the body's z) \[m\].
    pub centre: Vec3,
    /// The cylinder.
    pub cylinder: Cylinder,
}

/// The kind of a joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointKind {
    /// The motor's joint: a revolute joint about `axis` (of the parent frame).
    Drive {
        /// Unit axis.
        axis: Vec3,
        /// Viscous damping \[N m s/rad\].
        damping: f64,
    },
    /// A rod joint: rotations about x, y (bending) and z (torsion), each
    /// with a spring `stiffness` about the rest angle `rest` and a damper.
    Ball {
        /// Spring stiffness per axis \[N m/rad\].
        stiffness: Vec3,
        /// Rest angle per axis \[rad\].
        rest: Vec3,
        /// Damping per axis \[N m s/rad\].
        damping: Vec3,
    },
}

/// A joint between two bodies of the chain.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Name (the URDF joint's, or the first of a fused triplet).
    pub name: String,
    /// Parent body index, `None` for the fixed ground (world).
    pub parent: Option<usize>,
    /// Child body index.
    pub child: usize,
    /// Joint position in the parent's frame (the child's frame origin at rest) \[m\].
    pub origin: Vec3,
    /// What it allows.
    pub kind: JointKind,
}

/// The shell's contact surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShellContact {
    /// Inner radius \[m\].
    pub inner_radius: f64,
    /// Wall thickness \[m\].
    pub wall: f64,
    /// Length along the axis \[m\].
    pub length: f64,
    /// Height of the shell's centre in the world frame \[m\].
    pub z: f64,
    /// Radial contact stiffness K_p \[N/m\].
    pub k_p: f64,
    /// Radial contact damping \[N s/m\].
    pub damping: f64,
    /// The contact's coefficient of restitution, if given instead of the
    /// damping: the engine then sets the damping ratio from it for the
    /// effective mass at the contact of each step.
    pub restitution: Option<f64>,
}

/// The rotor's contact geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorContact {
    /// Index of the body that carries the rotor.
    pub body: usize,
    /// Centre of the disc in that body's frame \[m\].
    pub centre: Vec3,
    /// Disc radius \[m\].
    pub radius: f64,
    /// Disc thickness \[m\].
    pub thickness: f64,
}

/// The discretized rig.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    /// Robot name.
    pub name: String,
    /// Bodies: 0 is the top disc, the last carries the rotor.
    pub bodies: Vec<Body>,
    /// Joints: 0 is the drive (ground to top disc), then the rod joints top to bottom.
    pub joints: Vec<Joint>,
    /// The shell.
    pub shell: ShellContact,
    /// The rotor.
    pub rotor: RotorContact,
    /// The unbalanced mass, if any: body, position in its frame, mass.
    pub imbalance: Option<(usize, Vec3, f64)>,
    /// Non-rotating lateral damping of the rotor's centre \[N s/m\]: a force
    /// `-c v` from the centre's horizontal world velocity (0: none).
    pub stationary_damping: f64,
}

impl Chain {
    /// World position of each body's frame origin at rest (all joints at zero).
    pub fn rest_origins(&self) -> Vec<Vec3> {
        let mut out = vec![[0.0; 3]; self.bodies.len()];
        for j in &self.joints {
            let base = j.parent.map(|p| out[p]).unwrap_or([0.0; 3]);
            out[j.child] = [
                base[0] + j.origin[0],
                base[1] + j.origin[1],
                base[2] + j.origin[2],
            ];
        }
        out
    }

    /// Total mass \[kg\].
    pub fn mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }
}

impl Chain {
    /// Lever arm of each rod joint above the rotor's centre \[m\] (rod joints in order).
    pub fn joint_arms(&self) -> Vec<f64> {
        let o = self.rest_origins();
        let tip = o[self.rotor.body][2] + self.rotor.centre[2];
        self.joints
            .iter()
            .filter(|j| matches!(j.kind, JointKind::Ball { .. }))
            .map(|j| j.parent.map(|p| o[p][2]).unwrap_or(0.0) + j.origin[2] - tip)
            .collect()
    }

    fn ball_springs(&self) -> Vec<(Vec3, Vec3)> {
        self.joints
            .iter()
            .filter_map(|j| match j.kind {
                JointKind::Ball {
                    stiffness, rest, ..
                } => Some((stiffness, rest)),
                _ => None,
            })
            .collect()
    }

    /// Static lateral stiffness of the discrete rod at the rotor's centre,
    /// without gravity, for a force along x \[N/m\]: 1 / sum(arm^2 / k).
    pub fn lateral_stiffness(&self) -> f64 {
        let c: f64 = self
            .joint_arms()
            .iter()
            .zip(self.ball_springs())
            .map(|(a, (k, _))| a * a / k[1])
            .sum();
        1.0 / c
    }

    /// Static torsional stiffness of the discrete rod: springs in series \[N m/rad\].
    pub fn torsional_stiffness(&self) -> f64 {
        1.0 / self
            .ball_springs()
            .iter()
            .map(|(k, _)| 1.0 / k[2])
            .sum::<f64>()
    }

    /// Rest offset of the rotor's centre from the axis (pre-curvature) \[m\],
    /// to first order in the rest angles.
    pub fn rest_offset(&self) -> f64 {
        let (mut x, mut y) = (0.0, 0.0);
        for (a, (_, r)) in self.joint_arms().iter().zip(self.ball_springs()) {
            // A rotation b about y moves the point an arm below by -b*arm along x;
            // one about x by +b*arm along y.
            x -= r[1] * a;
            y += r[0] * a;
        }
        (x * x + y * y).sqrt()
    }

    /// The angle of the unbalanced mass about the rotor's axis, from the
    /// rotor's x (the direction the rod's pre-bend puts the rotor) \[rad\]; `None` if
    /// the chain has no imbalance link.
    pub fn imbalance_angle(&self) -> Option<f64> {
        let (_, p, _) = self.imbalance?;
        Some((p[1] - self.rotor.centre[1]).atan2(p[0] - self.rotor.centre[0]))
    }

    /// Moves the unbalanced mass to `mass` at `radius` along the rotor's x,
    /// updating the rotor body's mass properties. `None` if the chain has no
    /// imbalance link.
    pub fn set_imbalance(&mut self, mass: f64, radius: f64) -> Option<()> {
        self.set_imbalance_at(mass, radius, 0.0)
    }

    /// Moves the unbalanced mass to `mass` at `radius` and `angle` \[rad\]
    /// from the rotor's x (the pre-bend's direction) about its axis, updating
    /// the rotor body's mass properties. `None` if the chain has no
    /// imbalance link.
    pub fn set_imbalance_at(&mut self, mass: f64, radius: f64, angle: f64) -> Option<()> {
        let (b, p, m0) = self.imbalance?;
        let body = &mut self.bodies[b];
        // Inertia about the body origin, remove the old point, add the new.
        let about_origin = |m: f64, c: Vec3, i: [[f64; 3]; 3], sign: f64| {
            let c2: f64 = c.iter().map(|x| x * x).sum();
            let mut out = i;
            for (a, row) in out.iter_mut().enumerate() {
                for (k, x) in row.iter_mut().enumerate() {
                    let d = if a == k { 1.0 } else { 0.0 };
                    *x += sign * m * (c2 * d - c[a] * c[k]);
                }
            }
            out
        };
        let zero = [[0.0; 3]; 3];
        let mut i_o = about_origin(body.mass, body.com, body.inertia, 1.0);
        let rem = about_origin(m0, p, zero, 1.0);
        let new_p = [
            self.rotor.centre[0] + radius * angle.cos(),
            self.rotor.centre[1] + radius * angle.sin(),
            p[2],
        ];
        let add = about_origin(mass, new_p, zero, 1.0);
        for a in 0..3 {
            for k in 0..3 {
                i_o[a][k] += add[a][k] - rem[a][k];
            }
        }
        let m_new = body.mass - m0 + mass;
        let com: Vec3 = std::array::from_fn(|a| {
            (body.mass * body.com[a] - m0 * p[a] + mass * new_p[a]) / m_new
        });
        body.inertia = about_origin(m_new, com, i_o, -1.0);
        body.mass = m_new;
        body.com = com;
        self.imbalance = Some((b, new_p, mass));
        Some(())
    }

    /// Lumped reduced-order parameters of this chain: masses and inertias
    /// from its bodies, K_r = K_t and K_tor from its springs (static, without
    /// gravity), D, d, K_p from the shell and rotor.
    pub fn rom_params(&self) -> crate::model::params::RomParams {
        let rb = &self.bodies[self.rotor.body];
        let (m_b, e) = self
            .imbalance
            .map(|(_, p, m)| {
                let dx = p[0] - self.rotor.centre[0];
                let dy = p[1] - self.rotor.centre[1];
                (m, (dx * dx + dy * dy).sqrt())
            })
            .unwrap_or((0.0, 0.0));
        let dx = rb.com[0] - self.rotor.centre[0];
        let dy = rb.com[1] - self.rotor.centre[1];
        let i_axis = rb.inertia[2][2] + rb.mass * (dx * dx + dy * dy);
        let k = self.lateral_stiffness();
        crate::model::params::RomParams {
            m: rb.mass - m_b,
            m_b,
            e,
            i1: self.bodies[0].inertia[2][2],
            i2: i_axis - m_b * e * e,
            i3: 0.5 * (i_axis - m_b * e * e),
            k_r: k,
            k_t: k,
            k_tor: self.torsional_stiffness(),
            k_p: self.shell.k_p,
            shell_diameter: 2.0 * self.shell.inner_radius,
            rotor_diameter: 2.0 * self.rotor.radius,
            rho0: self.rest_offset(),
            c_r: 0.0,
            c_t: 0.0,
            c_tor: 0.0,
            tilt: self.tilt_params(),
        }
    }

    /// What the tilting-disc models read beyond the lumped parameters, from
    /// the chain: the rod's length (the rotor centre's depth below the
    /// clamp at rest), the clamp's compliance (the `support` joint's, 0
    /// without one), the rotor's thickness, the imbalance's height above the
    /// disc's centre, the mass of the rod's bodies between the top disc and
    /// the rotor body (the rotor body's half segment counts as disc), gravity.
    pub fn tilt_params(&self) -> crate::model::params::TiltParams {
        let o = self.rest_origins();
        let depth = -(o[self.rotor.body][2] + self.rotor.centre[2]);
        let clamp_compliance = self
            .joints
            .iter()
            .find_map(|j| match j.kind {
                JointKind::Ball { stiffness, .. } if j.name.starts_with("support") => {
                    Some(1.0 / stiffness[0])
                }
                _ => None,
            })
            .unwrap_or(0.0);
        crate::model::params::TiltParams {
            rod_length: depth,
            clamp_compliance,
            disc_thickness: self.rotor.thickness,
            imbalance_height: self
                .imbalance
                .map_or(0.0, |(_, p, _)| p[2] - self.rotor.centre[2]),
            rod_mass: self
                .bodies
                .iter()
                .take(self.rotor.body)
                .skip(1)
                .map(|b| b.mass)
                .sum(),
            gravity: crate::rig::GRAVITY,
        }
    }

    /// The contact law at this chain's shell: its K_p, damping `c_p`
    /// \[N s/m\] and `friction`.
    pub fn contact_law(
        &self,
        c_p: f64,
        friction: crate::model::contact::FrictionLaw,
    ) -> crate::model::contact::ContactLaw {
        crate::model::contact::ContactLaw {
            k_p: self.shell.k_p,
            c_p,
            friction,
        }
    }
}
