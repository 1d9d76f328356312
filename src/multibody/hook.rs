//! The shell contact and the stick-slip hook.
//!
//! Rapier sees two ball proxies (the shell's inner radius on a fixed body,
//! the disc's radius on the rotor), which always overlap and so always give
//! exactly one manifold with one point. [`ShellHook::modify_solver_contacts`]
//! replaces that point with the exact rim-wall contact ([`rim_contact`]),
//! drops it while there is a gap, and sets the friction coefficient from the
//! contact law: the static one
//! while the contact is in the stick state (its last step ended inside the
//! cone), else from the true slip velocity of the rim point (disc spin
//! included) at the start of the step. Rapier's Coulomb cone then holds stick
//! (zero slip velocity, the constraint force the stick needs) while that
//! force is inside `mu N`, and slides at the cone otherwise.

use crate::model::contact::FrictionLaw;
use rapier3d_f64::prelude::*;
use std::sync::Mutex;

/// The rim point of the disc that is farthest from the shell axis, and the
/// contact there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RimContact {
    /// The rim point (world) \[m\].
    pub point: Vector,
    /// The matching point on the shell wall (world) \[m\].
    pub wall: Vector,
    /// Outward radial unit vector at the contact (horizontal).
    pub normal: Vector,
    /// Gap between rim and wall \[m\] (negative: penetration).
    pub gap: f64,
}

/// The disc rim against the shell's inner wall: the disc (centre `c`, unit
/// axis `a`, radius `r`, half thickness `h`) in a vertical cylinder of radius
/// `rs` about the world z axis.
///
/// The rim point farthest from the axis lies in the direction of the centre's
/// radial direction projected into the disc plane, on the upper or lower rim
/// edge, whichever is farther out. Exact for an untilted disc; for a tilted
/// one the error in the gap is of second order in the tilt.
pub fn rim_contact(c: Vector, a: Vector, r: f64, h: f64, rs: f64) -> RimContact {
    let mut d = Vector::new(c.x, c.y, 0.0);
    if d.length() < 1e-15 {
        d = Vector::X;
    }
    let d = d.normalize();
    let dp = (d - a * a.dot(d)).normalize_or_zero();
    let dp = if dp == Vector::ZERO { d } else { dp };
    let mut best = c + dp * r;
    let mut best_rho = f64::NEG_INFINITY;
    for s in [-1.0, 1.0] {
        let p = c + a * (s * h) + dp * r;
        let rho = (p.x * p.x + p.y * p.y).sqrt();
        if rho > best_rho {
            best_rho = rho;
            best = p;
        }
    }
    let n = Vector::new(best.x, best.y, 0.0).normalize_or_zero();
    let n = if n == Vector::ZERO { d } else { n };
    RimContact {
        point: best,
        wall: Vector::new(n.x * rs, n.y * rs, best.z),
        normal: n,
        gap: rs - best_rho,
    }
}

/// What the hook saw at the start of the last step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HookObservation {
    /// The contact geometry, when the pair was processed.
    pub contact: Option<RimContact>,
    /// Tangential slip speed of the rim point at the start of the step \[m/s\].
    pub slip_speed: f64,
    /// The friction coefficient given to the solver.
    pub friction: f64,
}

/// The stick-slip contact hook.
pub struct ShellHook {
    /// The shell's proxy collider.
    pub shell_collider: ColliderHandle,
    /// The rotor body.
    pub rotor_body: RigidBodyHandle,
    /// Disc centre in the rotor body's frame.
    pub rotor_centre: Vector,
    /// Disc radius \[m\].
    pub rotor_radius: f64,
    /// Disc half thickness \[m\].
    pub rotor_half_thickness: f64,
    /// Shell inner radius \[m\].
    pub shell_radius: f64,
    /// The friction law.
    pub friction: FrictionLaw,
    /// Below this slip speed the static coefficient applies \[m/s\].
    pub stick_speed: f64,
    /// What the hook saw (written inside the step).
    pub seen: Mutex<HookObservation>,
    /// The last step ended in stick (its friction inside the cone): the
    /// contact is in the stick state, which only the static limit ends.
    pub stuck: std::sync::atomic::AtomicBool,
}

impl ShellHook {
    /// The rim contact of the rotor as the bodies stand.
    pub fn contact(&self, bodies: &RigidBodySet) -> RimContact {
        let rb = &bodies[self.rotor_body];
        let pose = rb.position();
        let c = pose * self.rotor_centre;
        let a = pose.rotation * Vector::Z;
        rim_contact(
            c,
            a,
            self.rotor_radius,
            self.rotor_half_thickness,
            self.shell_radius,
        )
    }

    /// Slip velocity of the rotor's rim point against the (fixed) wall,
    /// tangential part (world).
    pub fn slip_velocity(&self, bodies: &RigidBodySet, k: &RimContact) -> Vector {
        let v = bodies[self.rotor_body].velocity_at_point(k.point);
        v - k.normal * v.dot(k.normal)
    }

    /// The friction coefficient the law gives at slip speed `v`.
    pub fn coefficient(&self, v: f64) -> f64 {
        match self.friction {
            FrictionLaw::Switch { mu_s, mu_k } => {
                if v < self.stick_speed {
                    mu_s
                } else {
                    mu_k
                }
            }
            FrictionLaw::Regularized { mu, v_eps } => mu * (v / v_eps).tanh().max(1e-3),
            FrictionLaw::Paper { mu, .. } => mu,
        }
    }
}

impl PhysicsHooks for ShellHook {
    fn modify_solver_contacts(&self, ctx: &mut ContactModificationContext) {
        let shell_is_1 = ctx.collider1 == self.shell_collider;
        let k = self.contact(ctx.bodies);
        let slip = self.slip_velocity(ctx.bodies, &k).length();
        // Stick is a state: a step that ended inside the cone leaves the
        // contact in stick, and mu_s holds until the needed force exceeds
        // mu_s N. The start-of-step slip speed cannot tell: after a stuck
        // step it is not zero but O(dt) (the velocity-level constraint held
        // the previous contact point in the previous configuration; the new
        // rim point in the new one moves at about a dt, a the rim point's
        // acceleration), so at larger dt it crossed `stick_speed` and gave
        // mu_k to a sticking contact. The slip speed decides only after a
        // slipping step (re-stick below `stick_speed`) or a free one.
        let stuck = self.stuck.load(std::sync::atomic::Ordering::Relaxed);
        let mu = match self.friction {
            FrictionLaw::Switch { mu_s, .. } if stuck => mu_s,
            _ => self.coefficient(slip),
        };
        if let Ok(mut seen) = self.seen.lock() {
            *seen = HookObservation {
                contact: Some(k),
                slip_speed: slip,
                friction: mu,
            };
        }
        let Some(m) = ctx.rigid_mut() else { return };
        if k.gap > 0.0 || m.solver_contacts.is_empty() {
            m.solver_contacts.clear();
            return;
        }
        m.solver_contacts.truncate(1);
        let sc = &mut m.solver_contacts[0];
        if shell_is_1 {
            *m.normal = -k.normal;
            sc.anchor1 = k.wall;
            sc.anchor2 = k.point;
        } else {
            *m.normal = k.normal;
            sc.anchor1 = k.point;
            sc.anchor2 = k.wall;
        }
        sc.dist = k.gap;
        *m.friction = mu;
        *m.restitution = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn untilted_disc_touches_at_its_radial_direction() {
        let c = Vector::new(0.01, 0.015, -0.5);
        let k = rim_contact(c, Vector::Z, 0.076, 0.007, 0.0955);
        let rho = (c.x * c.x + c.y * c.y).sqrt();
        assert!((k.gap - (0.0955 - 0.076 - rho)).abs() < 1e-14);
        assert!((k.normal.dot(Vector::new(c.x, c.y, 0.0)) - rho).abs() < 1e-14);
        assert!(((k.wall.x.powi(2) + k.wall.y.powi(2)).sqrt() - 0.0955).abs() < 1e-14);
        assert!((k.wall.z - k.point.z).abs() < 1e-15);
    }

    #[test]
    fn tilted_disc_touches_with_its_outer_edge() {
        // Tilt about y by a small angle: the rim point farthest out in +x is on
        // the edge whose offset along the axis adds to x.
        let t: f64 = 0.02;
        let a = Vector::new(t.sin(), 0.0, t.cos());
        let c = Vector::new(0.01, 0.0, 0.0);
        let k = rim_contact(c, a, 0.076, 0.007, 0.0955);
        let expect = 0.01 + 0.076 * t.cos() + 0.007 * t.sin();
        assert!(
            (0.0955 - k.gap - expect).abs() < 1e-12,
            "{}",
            0.0955 - k.gap
        );
    }
}
