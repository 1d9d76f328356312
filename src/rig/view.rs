//! The lab rig's 3-D layout for reduced-order runs: the shapes of the rig
//! ([`RigGeometry`]) built from a scenario's parameters, and the rig's pose at
//! one sample ([`rom_frame`]) reconstructed from the rotor's coordinates with a
//! straight rod from the top disc's centre to the bottom disc's centre.
//!
//! Only what the reduced-order models do not know is fixed here: the rod
//! length (0.885 m) and the top disc's diameter (0.2032 m) of the lab rig, and
//! drawing sizes (disc and shell thickness, rod radius) that only affect the
//! picture. Shell diameter `D`, rotor diameter `d` and the imbalance radius `e`
//! come from the scenario.

use crate::model::contact::ContactState;
use crate::model::params::RomParams;
use crate::record::{ContactPoint, Cylinder, Pose, RigFrame, RigGeometry, Sample};

/// Length of the lab rig's rod, from the top disc's clamp to the bottom disc \[m\].
pub const ROD_LENGTH: f64 = 0.885;
/// Diameter of the lab rig's top disc \[m\].
pub const TOP_DISC_DIAMETER: f64 = 0.2032;
/// Drawn thickness of the top disc \[m\] (picture only).
pub const TOP_DISC_THICKNESS: f64 = 0.0127;
/// Drawn thickness of the bottom disc \[m\] (picture only).
pub const BOTTOM_DISC_THICKNESS: f64 = 0.0254;
/// Drawn radius of the rod \[m\] (picture only).
pub const ROD_RADIUS: f64 = 0.004;
/// Drawn wall thickness of the shell \[m\] (picture only).
pub const SHELL_WALL: f64 = 0.005;
/// Drawn length of the shell along the axis \[m\] (picture only).
pub const SHELL_LENGTH: f64 = 0.15;

impl RigGeometry {
    /// The lab rig as a reduced-order scenario sees it: one straight rod
    /// segment of [`ROD_LENGTH`], the bottom disc of diameter `d` in a shell of
    /// inner diameter `D` centred on the disc's plane, the top disc of
    /// [`TOP_DISC_DIAMETER`] at the origin.
    pub fn rom(p: &RomParams) -> Self {
        RigGeometry {
            shell_inner_radius: 0.5 * p.shell_diameter,
            shell_wall: SHELL_WALL,
            shell_z: -ROD_LENGTH,
            shell_length: SHELL_LENGTH,
            top_disc: Cylinder {
                radius: 0.5 * TOP_DISC_DIAMETER,
                length: TOP_DISC_THICKNESS,
            },
            segments: vec![Cylinder {
                radius: ROD_RADIUS,
                length: ROD_LENGTH,
            }],
            bottom_disc: Cylinder {
                radius: p.rotor_radius(),
                length: BOTTOM_DISC_THICKNESS,
            },
            imbalance_radius: (0.15 * p.rotor_radius()).max(0.002),
        }
    }

    /// Length of the rod: the segments' lengths added up \[m\].
    pub fn rod_length(&self) -> f64 {
        self.segments.iter().map(|c| c.length).sum()
    }
}

/// Unit quaternion `[x, y, z, w]` of a rotation by `angle` about the z axis.
pub fn rotation_z(angle: f64) -> [f64; 4] {
    let h = 0.5 * angle;
    [0.0, 0.0, h.sin(), h.cos()]
}

/// Unit quaternion `[x, y, z, w]` that turns the z axis onto the direction of `v`
/// (the shortest rotation; `v` must not point along -z).
pub fn z_onto(v: [f64; 3]) -> [f64; 4] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let u = [v[0] / n, v[1] / n, v[2] / n];
    // q = (z x u, 1 + z.u), normalised.
    let q = [-u[1], u[0], 0.0, 1.0 + u[2]];
    let m = (q[0] * q[0] + q[1] * q[1] + q[3] * q[3]).sqrt();
    [q[0] / m, q[1] / m, 0.0, q[3] / m]
}

/// The rig at one sample of a reduced-order run: top disc at the origin turned
/// by `theta`, a straight rod from there to the disc centre `(x, y)` on the
/// plane `z = -rod length`, the disc turned by `alpha` (tilt not drawn), the
/// unbalanced mass at radius `e` and angle `alpha`, and while in contact the
/// contact point on the shell wall at the whirl angle with the force
/// `-F_n` radially plus `F_t` along the whirl tangent.
pub fn rom_frame(s: &Sample, g: &RigGeometry, e: f64) -> RigFrame {
    let z = -g.rod_length();
    let disc = [s.x, s.y, z];
    let mid = [0.5 * s.x, 0.5 * s.y, 0.5 * z];
    let up = [-s.x, -s.y, -z];
    let segments = vec![Pose {
        translation: mid,
        rotation: z_onto(up),
    }];
    let (sw, cw) = s.whirl.sin_cos();
    let contact = (s.state != ContactState::Free).then(|| {
        let r = g.shell_inner_radius;
        ContactPoint {
            point: [r * cw, r * sw, z],
            force: [-s.f_n * cw - s.f_t * sw, -s.f_n * sw + s.f_t * cw, 0.0],
            state: s.state,
        }
    });
    let (sa, ca) = s.alpha.sin_cos();
    RigFrame {
        t: s.t,
        top_disc: Pose {
            translation: [0.0, 0.0, 0.0],
            rotation: rotation_z(s.theta),
        },
        segments,
        bottom_disc: Pose {
            translation: disc,
            rotation: rotation_z(s.alpha),
        },
        imbalance: [s.x + e * ca, s.y + e * sa, z],
        contact,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rotate(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
        // v' = v + 2 w (q x v) + 2 q x (q x v)
        let (x, y, z, w) = (q[0], q[1], q[2], q[3]);
        let c = [
            y * v[2] - z * v[1],
            z * v[0] - x * v[2],
            x * v[1] - y * v[0],
        ];
        let cc = [
            y * c[2] - z * c[1],
            z * c[0] - x * c[2],
            x * c[1] - y * c[0],
        ];
        [
            v[0] + 2.0 * (w * c[0] + cc[0]),
            v[1] + 2.0 * (w * c[1] + cc[1]),
            v[2] + 2.0 * (w * c[2] + cc[2]),
        ]
    }

    #[test]
    fn rod_segment_joins_top_centre_and_disc_centre() {
        let p = crate::model::params::table("table-3.3").unwrap().params;
        let g = RigGeometry::rom(&p);
        let s = Sample {
            x: 0.012,
            y: -0.007,
            alpha: 1.0,
            ..Sample::default()
        };
        let f = rom_frame(&s, &g, p.e);
        let seg = f.segments[0];
        let half = rotate(seg.rotation, [0.0, 0.0, 0.5 * g.segments[0].length]);
        let top = [
            seg.translation[0] + half[0],
            seg.translation[1] + half[1],
            seg.translation[2] + half[2],
        ];
        let bottom = [
            seg.translation[0] - half[0],
            seg.translation[1] - half[1],
            seg.translation[2] - half[2],
        ];
        // The drawn segment keeps the rod length; its ends miss the exact points
        // by the rod's stretch (rho^2 / 2L, micrometres).
        for (a, b) in top.iter().zip([0.0, 0.0, 0.0]) {
            assert!((a - b).abs() < 1e-4, "{top:?}");
        }
        for (a, b) in bottom.iter().zip(f.bottom_disc.translation) {
            assert!((a - b).abs() < 1e-4, "{bottom:?}");
        }
        let d = (f.imbalance[0] - s.x).hypot(f.imbalance[1] - s.y);
        assert!((d - p.e).abs() < 1e-12);
        assert!(f.contact.is_none());
    }
}
