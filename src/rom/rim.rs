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

/// Newton steps on dual numbers after the value has converged (the first
/// makes the first derivatives exact, the second the second derivatives).
const EXTRA_STEPS: usize = 2;
/// Newton steps at most.
const MAX_STEPS: usize = 30;

/// The edge point at angle `s` and its derivative along the edge
/// (horizontal parts), `base` the edge's centre.
fn edge_point<D: Scalar>(
    base: [D; 2],
    u1: &[D; 3],
    u2: &[D; 3],
    radius: f64,
    s: D,
) -> ([D; 2], [D; 2]) {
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
}

/// One Newton step on `f'(s) = 0`, `f = |p(s)|^2 / 2`: `f' = p.dp`,
/// `f'' = dp.dp + p.ddp` with `ddp = -(p - base)`.
fn newton_step<D: Scalar>(base: [D; 2], u1: &[D; 3], u2: &[D; 3], radius: f64, s: D) -> D {
    let (p, dp) = edge_point(base, u1, u2, radius, s);
    let f1 = p[0] * dp[0] + p[1] * dp[1];
    let f2 = dp[0] * dp[0] + dp[1] * dp[1] - p[0] * (p[0] - base[0]) - p[1] * (p[1] - base[1]);
    f1 / f2
}

/// The edge at `zeta` on plain numbers: its farthest point's angle and
/// distance from the axis.
pub fn solve_edge(c: [f64; 2], frame: &[[f64; 3]; 3], radius: f64, zeta: f64) -> (f64, f64) {
    let [u1, u2, n] = frame;
    let base = [c[0] + n[0] * zeta, c[1] + n[1] * zeta];
    // Start: the radial direction of the edge's centre, projected on the plane.
    let (dx, dy) = if base[0].hypot(base[1]) > 1e-12 {
        (base[0], base[1])
    } else {
        (1.0, 0.0)
    };
    let mut s = (dx * u2[0] + dy * u2[1]).atan2(dx * u1[0] + dy * u1[1]);
    for _ in 0..MAX_STEPS {
        let step = newton_step(base, u1, u2, radius, s);
        s -= step;
        if step.abs() < 1e-13 {
            break;
        }
    }
    let (p, _) = edge_point(base, u1, u2, radius, s);
    (s, p[0].hypot(p[1]))
}

/// The farther edge (`zeta`) and its farthest point's angle, on plain numbers.
pub fn farthest_edge(
    c: [f64; 2],
    frame: &[[f64; 3]; 3],
    radius: f64,
    half_thickness: f64,
) -> (f64, f64) {
    let edges: &[f64] = if half_thickness == 0.0 {
        &[0.0]
    } else {
        &[half_thickness, -half_thickness]
    };
    let (zeta, s, _) = edges
        .iter()
        .map(|&z| {
            let (s, r) = solve_edge(c, frame, radius, z);
            (z, s, r)
        })
        .fold(
            (0.0, 0.0, f64::NEG_INFINITY),
            |a, b| {
                if b.2 > a.2 {
                    b
                } else {
                    a
                }
            },
        );
    (zeta, s)
}

/// The edge point at `zeta` and angle `s` (no search).
pub fn point_at<D: Scalar>(
    c: [D; 2],
    frame: &[[D; 3]; 3],
    radius: f64,
    zeta: f64,
    s: D,
) -> RimPoint<D> {
    let [u1, u2, n] = frame;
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
/// thickness. The search runs on plain numbers; [`EXTRA_STEPS`] Newton steps
/// from its result on the inputs' scalar type give the derivatives.
pub fn farthest_rim_point<D: Scalar>(
    c: [D; 2],
    frame: &[[D; 3]; 3],
    radius: f64,
    half_thickness: f64,
) -> RimPoint<D> {
    let c_re = [c[0].re(), c[1].re()];
    let frame_re = frame.map(|col| col.map(|x| x.re()));
    let (zeta, s0) = farthest_edge(c_re, &frame_re, radius, half_thickness);
    let [u1, u2, n] = frame;
    let base = [c[0] + n[0] * zeta, c[1] + n[1] * zeta];
    let mut s = D::from(s0);
    for _ in 0..EXTRA_STEPS {
        s -= newton_step(base, u1, u2, radius, s);
    }
    point_at(c, frame, radius, zeta, s)
}
