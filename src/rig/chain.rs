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
    /// Radial contact stiffness \[N/m\].
    pub stiffness: f64,
    /// Radial contact damping \[N s/m\].
    pub damping: f64,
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
