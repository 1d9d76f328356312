//! Two systems with closed-form steady states, the references the method
//! is tested against (`tests/it/continuation.rs`):
//!
//! - [`ImpactOscillator`]: the harmonically forced linear oscillator against
//!   a rigid stop with restitution `r`, `x'' + 2 zeta x' + x = cos(omega t)`,
//!   `x <= sigma`, `x'+ = -r x'-` at `x = sigma` (Nordmark 1991, Bishop 1994):
//!   its non-impacting orbit grazes the stop where its amplitude equals
//!   `sigma`, and its period-one impacting orbits and their monodromy
//!   (the homogeneous flow times the impact's saltation) are closed forms;
//! - [`Jeffcott`]: the linear Jeffcott rotor with external and internal
//!   (rotating) damping under its unbalance, whose synchronous whirl and
//!   multipliers are closed forms and which loses stability at
//!   `omega_n (1 + c_e / c_i)`.

use super::orbit::{Family, Kind};
use super::system::Hybrid;
use std::f64::consts::TAU;

/// The forced impact oscillator (dimensionless: natural frequency 1, forcing amplitude 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpactOscillator {
    /// Damping ratio.
    pub zeta: f64,
    /// Distance of the stop from the spring's rest position.
    pub sigma: f64,
    /// Coefficient of restitution.
    pub r: f64,
    /// Forcing frequency.
    pub omega: f64,
}

/// The impact oscillator's one mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Flight;

impl Hybrid for ImpactOscillator {
    type Mode = Flight;
    fn dim(&self) -> usize {
        2
    }
    fn field(&self, _: Flight, t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -2.0 * self.zeta * x[1] - x[0] + (self.omega * t).cos();
    }
    fn guards(&self, _: Flight, _t: f64, x: &[f64], out: &mut Vec<f64>) {
        out.clear();
        out.push(self.sigma - x[0]);
    }
    fn jump(&self, _: Flight, _: usize, _t: f64, x: &[f64]) -> (Flight, Vec<f64>) {
        (Flight, vec![x[0], -self.r * x[1]])
    }
    fn mode_of(&self, _t: f64, _x: &[f64]) -> Flight {
        Flight
    }
    fn guard_name(&self, _: Flight, _: usize) -> &'static str {
        "impact"
    }
}

impl ImpactOscillator {
    /// Amplitude and phase lag of the non-impacting periodic orbit
    /// `x = A cos(omega t - lag)`.
    pub fn free_response(&self) -> (f64, f64) {
        let w = self.omega;
        let a = 1.0 / ((1.0 - w * w).powi(2) + (2.0 * self.zeta * w).powi(2)).sqrt();
        (a, (2.0 * self.zeta * w).atan2(1.0 - w * w))
    }

    /// The homogeneous flow's 2 x 2 transition matrix over `t` (underdamped).
    pub fn homogeneous(&self, t: f64) -> [[f64; 2]; 2] {
        let z = self.zeta;
        let wd = (1.0 - z * z).sqrt();
        let e = (-z * t).exp();
        let (s, c) = (wd * t).sin_cos();
        [
            [e * (c + z / wd * s), e * s / wd],
            [-e * s / wd, e * (c - z / wd * s)],
        ]
    }

    /// The period-one impacting orbits in closed form: for each, the
    /// forcing phase `omega t0` of the impact in `[0, 2 pi)`, the impact
    /// velocity `v > 0`, and the monodromy from just after the impact
    /// (`Phi_h(T) S`). Roots of the one-dimensional periodicity condition,
    /// found by scanning the phase; orbits that cross the stop between
    /// impacts (not admissible) are kept: the caller checks.
    pub fn period_one(&self) -> Vec<(f64, f64, [[f64; 2]; 2])> {
        let (amp, lag) = self.free_response();
        let w = self.omega;
        let t = TAU / w;
        let p = self.homogeneous(t);
        let (sig, r) = (self.sigma, self.r);
        // Impact velocity and periodicity residual at impact phase wt0.
        let at = |ph: f64| {
            let a = amp * (ph - lag).cos();
            let b = -amp * w * (ph - lag).sin();
            let v = (b * (1.0 - p[1][1]) + p[1][0] * (sig - a)) / (1.0 + r * p[1][1]);
            let res = (sig - a) * (1.0 - p[0][0]) - p[0][1] * (-r * v - b);
            (v, res)
        };
        let m = 4000;
        let mut out = Vec::new();
        for k in 0..m {
            let (a, b) = (TAU * k as f64 / m as f64, TAU * (k + 1) as f64 / m as f64);
            let (fa, fb) = (at(a).1, at(b).1);
            if fa == 0.0 || fa * fb < 0.0 {
                let (mut lo, mut hi, mut flo) = (a, b, fa);
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    let fm = at(mid).1;
                    if (fm < 0.0) == (flo < 0.0) {
                        lo = mid;
                        flo = fm;
                    } else {
                        hi = mid;
                    }
                }
                let ph = 0.5 * (lo + hi);
                let (v, _) = at(ph);
                if v > 0.0 {
                    let c = ph.cos();
                    let s = [[-r, 0.0], [(1.0 + r) * (c - sig) / v, -r]];
                    let mono = mul2(&p, &s);
                    out.push((ph, v, mono));
                }
            }
        }
        out
    }
}

fn mul2(a: &[[f64; 2]; 2], b: &[[f64; 2]; 2]) -> [[f64; 2]; 2] {
    let mut c = [[0.0; 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j];
        }
    }
    c
}

/// The impact oscillator continued in its forcing frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpactInOmega(pub ImpactOscillator);

impl Family for ImpactInOmega {
    type System = ImpactOscillator;
    fn at(&self, p: f64) -> ImpactOscillator {
        ImpactOscillator { omega: p, ..self.0 }
    }
    fn kind(&self, p: f64) -> Kind {
        Kind::Forced(TAU / p)
    }
}

/// The linear Jeffcott rotor: a disc of mass `m` at the middle of a massless
/// shaft of stiffness `k`, external damping `c_e` (on the absolute velocity)
/// and internal damping `c_i` (on the velocity seen from the shaft, which
/// turns at `omega`), and the unbalance `e`; state `(x, y, x', y')`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jeffcott {
    /// Mass \[kg\].
    pub m: f64,
    /// Shaft stiffness \[N/m\].
    pub k: f64,
    /// External damping \[N s/m\].
    pub c_e: f64,
    /// Internal damping \[N s/m\].
    pub c_i: f64,
    /// Unbalance eccentricity \[m\].
    pub e: f64,
    /// Shaft speed \[rad/s\].
    pub omega: f64,
}

/// The rotor's one mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Smooth;

impl Hybrid for Jeffcott {
    type Mode = Smooth;
    fn dim(&self) -> usize {
        4
    }
    fn field(&self, _: Smooth, t: f64, x: &[f64], dx: &mut [f64]) {
        let (w, m) = (self.omega, self.m);
        let c = self.c_e + self.c_i;
        let f = m * self.e * w * w;
        dx[0] = x[2];
        dx[1] = x[3];
        dx[2] = (f * (w * t).cos() - c * x[2] - self.k * x[0] - self.c_i * w * x[1]) / m;
        dx[3] = (f * (w * t).sin() - c * x[3] - self.k * x[1] + self.c_i * w * x[0]) / m;
    }
    fn guards(&self, _: Smooth, _t: f64, _x: &[f64], out: &mut Vec<f64>) {
        out.clear();
    }
    fn jump(&self, _: Smooth, _: usize, _t: f64, x: &[f64]) -> (Smooth, Vec<f64>) {
        (Smooth, x.to_vec())
    }
    fn mode_of(&self, _t: f64, _x: &[f64]) -> Smooth {
        Smooth
    }
    fn guard_name(&self, _: Smooth, _: usize) -> &'static str {
        ""
    }
    fn scale(&self, i: usize) -> f64 {
        if i < 2 {
            self.e
        } else {
            self.e * self.omega.max(1.0)
        }
    }
}

impl Jeffcott {
    /// The synchronous whirl `x + i y = A exp(i (omega t - lag))` in closed form: `(A, lag)`.
    pub fn synchronous(&self) -> (f64, f64) {
        // m s^2 + c s + k + c_i w (-i)... with s = i w: the complex equation
        // (k - m w^2 + i w c - i c_i w) A e^{-i lag} = m e w^2.
        let w = self.omega;
        let re = self.k - self.m * w * w;
        let im = w * (self.c_e + self.c_i) - self.c_i * w;
        let a = self.m * self.e * w * w / re.hypot(im);
        (a, im.atan2(re))
    }

    /// Eigenvalues of the free (homogeneous) motion in closed form: the roots of
    /// `m s^2 + (c_e + c_i) s + k -+ i c_i omega = 0`, as `(re, im)`.
    pub fn eigenvalues(&self) -> Vec<(f64, f64)> {
        let (m, c, k) = (self.m, self.c_e + self.c_i, self.k);
        let mut out = Vec::new();
        for sgn in [1.0, -1.0] {
            // s = (-c +- sqrt(c^2 - 4 m (k + i sgn c_i w))) / 2m, complex sqrt.
            let (dr, di) = (c * c - 4.0 * m * k, -4.0 * m * sgn * self.c_i * self.omega);
            let modulus = dr.hypot(di);
            let sr = ((modulus + dr) / 2.0).sqrt();
            let si = ((modulus - dr) / 2.0).sqrt() * if di < 0.0 { -1.0 } else { 1.0 };
            for pm in [1.0, -1.0] {
                out.push(((-c + pm * sr) / (2.0 * m), pm * si / (2.0 * m)));
            }
        }
        out
    }

    /// The speed above which the synchronous whirl is unstable, `omega_n (1 + c_e / c_i)`.
    pub fn threshold(&self) -> f64 {
        (self.k / self.m).sqrt() * (1.0 + self.c_e / self.c_i)
    }
}

/// The Jeffcott rotor continued in its speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JeffcottInSpeed(pub Jeffcott);

impl Family for JeffcottInSpeed {
    type System = Jeffcott;
    fn at(&self, p: f64) -> Jeffcott {
        Jeffcott { omega: p, ..self.0 }
    }
    fn kind(&self, p: f64) -> Kind {
        Kind::Forced(TAU / p)
    }
    fn parameter_scale(&self) -> f64 {
        (self.0.k / self.0.m).sqrt()
    }
}
