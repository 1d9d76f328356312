//! Edge contact of a tilted disc in a round shell: the point of the disc's
//! rim edges farthest from the shell's axis (the nearest to the wall).
//!
//! The disc (centre `c`, orientation with columns `u1, u2` spanning its plane
//! and the axis `n`, radius `R`, thickness `h`) has two rim edges, the circles
//! `c + zeta n + R (cos s u1 + sin s u2)`, `zeta = +-h/2`. The distance from
//! the axis of a point of the disc's cylindrical face is convex in `zeta`, so
//! the farthest point is on an edge. On each edge the squared horizontal
//! distance `f(s) = |p(s)|^2` is maximized by Newton's method on `f'(s) = 0`,
//! started where the centre's radial direction, projected into the disc
//! plane, meets the edge (the maximizer of the small-tilt closed form, see
//! `docs/equations.md`). On dual numbers the iteration carries the
//! derivatives of the contact point's angle with respect to the coordinates
//! (once the value has converged, each further step makes them exact), which
//! the contact's slip Jacobian and its rate need.

use super::Scalar;

/// The rim point farthest from the axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RimPoint<D> {
    /// The point relative to the disc's centre (3-D, shell axes) \[m\].
    pub offset: [D; 3],
    /// Its horizontal position in the shell frame \[m\].
    pub horizontal: [D; 2],
    /// Its distance from the shell's axis \[m\].
    pub radius: D,
    /// Its angle on the rim from `u1` towards `u2` \[rad\].
    pub angle: D,
    /// Which edge: `+h/2` or `-h/2` along the axis (0 for a thin disc) \[m\].
    pub zeta: f64,
}

/// Newton steps after the value has converged (the first makes the first
/// derivatives exact, the second the second derivatives).
const EXTRA_STEPS: usize = 2;
/// Newton steps at most.
const MAX_STEPS: usize = 30;

/// The farthest point of the edge at `zeta` from the axis.
fn on_edge<D: Scalar>(c: [D; 2], frame: &[[D; 3]; 3], radius: f64, zeta: f64) -> RimPoint<D> {
    let [u1, u2, n] = frame;
    let base = [c[0] + n[0] * zeta, c[1] + n[1] * zeta];
    // Start: the radial direction of the edge's centre, projected on the plane.
    let (bx, by) = (base[0].re(), base[1].re());
    let (dx, dy) = if bx.hypot(by) > 1e-12 {
        (bx, by)
    } else {
        (1.0, 0.0)
    };
    let mut s =
        D::from((dx * u2[0].re() + dy * u2[1].re()).atan2(dx * u1[0].re() + dy * u1[1].re()));
    let point = |s: D| -> ([D; 2], [D; 2]) {
        let (sn, cs) = (s.sin(), s.cos());
        let p = [
            base[0] + (u1[0] * cs + u2[0] * sn) * radius,
            base[1] + (u1[1] * cs + u2[1] * sn) * radius,
        ];
        let dp = [
            (u2[0] * cs - u1[0] * sn) * radius,
            (u2[1] * cs - u1[1] * sn) * radius,
        ];
        (p, dp)
    };
    let mut extra = 0;
    for _ in 0..MAX_STEPS {
        let (p, dp) = point(s);
        // f/2 = |p|^2 / 2: first derivative p.dp, second dp.dp + p.ddp with
        // ddp = -(p - base).
        let f1 = p[0] * dp[0] + p[1] * dp[1];
        let f2 = dp[0] * dp[0] + dp[1] * dp[1] - p[0] * (p[0] - base[0]) - p[1] * (p[1] - base[1]);
        let step = f1 / f2;
        s -= step;
        if step.re().abs() < 1e-12 {
            extra += 1;
            if extra > EXTRA_STEPS {
                break;
            }
        }
    }
    let (sn, cs) = (s.sin(), s.cos());
    let offset: [D; 3] = core::array::from_fn(|k| (u1[k] * cs + u2[k] * sn) * radius + n[k] * zeta);
    let horizontal = [c[0] + offset[0], c[1] + offset[1]];
    RimPoint {
        offset,
        horizontal,
        radius: (horizontal[0] * horizontal[0] + horizontal[1] * horizontal[1]).sqrt(),
        angle: s,
        zeta,
    }
}

/// The point of the disc's rim edges farthest from the shell's axis: the
/// disc's centre `c` (horizontal, shell frame), `frame = [u1, u2, n]` (the
/// disc's axes in the shell frame, `n` its axis), its radius and half
/// thickness.
pub fn farthest_rim_point<D: Scalar>(
    c: [D; 2],
    frame: &[[D; 3]; 3],
    radius: f64,
    half_thickness: f64,
) -> RimPoint<D> {
    if half_thickness == 0.0 {
        return on_edge(c, frame, radius, 0.0);
    }
    let upper = on_edge(c, frame, radius, half_thickness);
    let lower = on_edge(c, frame, radius, -half_thickness);
    if upper.radius.re() >= lower.radius.re() {
        upper
    } else {
        lower
    }
}
