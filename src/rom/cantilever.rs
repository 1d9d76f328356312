//! The rod of the tilting-disc models: a massless cantilever per bending
//! plane with the disc at its tip, clamped at the top through a rotational
//! spring (the clamp's compliance; 0 for a rigid clamp).
//!
//! Per plane the tip's deflection `u = (w, w')` (offset and slope, `s` running
//! down the rod from the clamp) answers a tip force and moment `(F, M)` by the
//! flexibility
//!
//! `C = [[L^3/(3 EI) + L^2 c_s, L^2/(2 EI) + L c_s], [L^2/(2 EI) + L c_s, L/EI + c_s]]`,
//!
//! and the stiffness is `K = C^-1` (`EI/L^3 [[12, -6L], [-6L, 4L^2]]` on a rigid
//! clamp). Under tip loads alone the rod's shape is that of the loads: the
//! clamp's rotation `c_s (F L + M)` plus the cubic through the rest of the tip
//! deflection. Its slope `w'(s) = g(s) . u` gives the tip's rise as the rod
//! bends (its axial shortening), `1/2 int_0^L w'^2 ds`, and the rise of the
//! rod's own weight, `1/2 int_0^L (L - s) w'^2 ds` (per unit weight per unit
//! length): the tension of the hanging weights, through the consistent
//! geometric stiffness of the load's shape ([`Shortening`]).

/// A massless cantilever in one bending plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cantilever {
    /// Bending stiffness `EI` \[N m^2\].
    pub ei: f64,
    /// Length `L` from the clamp to the tip \[m\].
    pub length: f64,
    /// The clamp's rotational compliance `c_s` \[rad/(N m)\] (0: rigid).
    pub clamp_compliance: f64,
}

/// The quadratic form of a weighted axial shortening of a rod whose rest
/// shape has the uniform curvature `kappa` (rest slope `kappa s`) and whose
/// tip is deflected by `u` from its rest:
/// `1/2 int_0^L weight(s) (kappa s + g(s).u)^2 ds = 1/2 u^T G u + kappa h.u + 1/2 kappa^2 c`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shortening {
    /// `G = int weight g g^T ds` \[1/m, 1; 1, m\] times the weight's unit.
    pub g: [[f64; 2]; 2],
    /// `h = int weight s g ds`.
    pub h: [f64; 2],
    /// `c = int weight s^2 ds`.
    pub c: f64,
}

impl Shortening {
    /// Its value at the deflection `u` for the rest curvature `kappa`.
    pub fn at<D: super::Scalar>(&self, u: [D; 2], kappa: f64) -> D {
        let [a, b] = u;
        (a * a * self.g[0][0] + a * b * (2.0 * self.g[0][1]) + b * b * self.g[1][1]) * 0.5
            + (a * self.h[0] + b * self.h[1]) * kappa
            + D::from(0.5 * kappa * kappa * self.c)
    }
}

/// The 3-point Gauss-Legendre rule on `[0, 1]` (exact to degree 5: the
/// shortening's integrands are of degree 4, 5 with the weight `L - s`).
const GAUSS: [(f64, f64); 3] = [
    (0.112_701_665_379_258_31, 5.0 / 18.0),
    (0.5, 8.0 / 18.0),
    (0.887_298_334_620_741_7, 5.0 / 18.0),
];

impl Cantilever {
    /// The cantilever whose tip stiffness (a lateral force, the tip free to
    /// tilt) is `k`: `1/k = L^3/(3 EI) + L^2 c_s`. `None` if the clamp alone
    /// is softer than `k` (`L^2 c_s >= 1/k`) or an input is not positive.
    pub fn from_tip_stiffness(k: f64, length: f64, clamp_compliance: f64) -> Option<Self> {
        let beam = 1.0 / k - length * length * clamp_compliance;
        (k > 0.0 && length > 0.0 && clamp_compliance >= 0.0 && beam > 0.0).then(|| Cantilever {
            ei: length.powi(3) / (3.0 * beam),
            length,
            clamp_compliance,
        })
    }

    /// The flexibility `C`: `(w, w') = C (F, M)` at the tip.
    pub fn flexibility(&self) -> [[f64; 2]; 2] {
        let (l, ei, c) = (self.length, self.ei, self.clamp_compliance);
        [
            [
                l.powi(3) / (3.0 * ei) + l * l * c,
                l * l / (2.0 * ei) + l * c,
            ],
            [l * l / (2.0 * ei) + l * c, l / ei + c],
        ]
    }

    /// The stiffness `K = C^-1`: `(F, M) = K (w, w')`.
    pub fn stiffness(&self) -> [[f64; 2]; 2] {
        let c = self.flexibility();
        let det = c[0][0] * c[1][1] - c[0][1] * c[1][0];
        [
            [c[1][1] / det, -c[0][1] / det],
            [-c[1][0] / det, c[0][0] / det],
        ]
    }

    /// `g(s)`: the slope of the rod at `s` below the clamp when the tip is
    /// deflected by `u` (by tip loads), `w'(s) = g(s) . u`.
    pub fn slope_shape(&self, s: f64) -> [f64; 2] {
        let l = self.length;
        let t = s / l;
        // The cubic with w(0) = w'(0) = 0 through the tip's (w, w'): slopes
        // of its two shape functions.
        let n1 = 6.0 * (t - t * t) / l;
        let n2 = 3.0 * t * t - 2.0 * t;
        // The clamp turns by c_s (F L + M) = c_s (L, 1) K u.
        let k = self.stiffness();
        let r = [l * k[0][0] + k[1][0], l * k[0][1] + k[1][1]];
        let rigid = self.clamp_compliance * (1.0 - l * n1 - n2);
        [rigid * r[0] + n1, rigid * r[1] + n2]
    }

    /// The weighted shortening's quadratic form (`weight(s)` a polynomial of
    /// degree at most 1: 1 for the tip's rise, `L - s` for the rod's weight).
    pub fn shortening(&self, weight: impl Fn(f64) -> f64) -> Shortening {
        let l = self.length;
        let mut out = Shortening {
            g: [[0.0; 2]; 2],
            h: [0.0; 2],
            c: 0.0,
        };
        for (t, w) in GAUSS {
            let s = t * l;
            let ww = w * l * weight(s);
            let g = self.slope_shape(s);
            for i in 0..2 {
                for j in 0..2 {
                    out.g[i][j] += ww * g[i] * g[j];
                }
                out.h[i] += ww * s * g[i];
            }
            out.c += ww * s * s;
        }
        out
    }
}
