//! The shooting problem on the rig's map, its damped Broyden corrector,
//! and the pseudo-arclength branch with each point's multipliers.

use super::map::{flow, DriveFrame, RigFamily, RigKind, RigObserved};
use crate::continuation::orbit::eigenvalues;
use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

/// A steady state of the rig.
#[derive(Debug, Clone)]
pub struct RigSteady {
    /// The reduced state (drive frame) at the start of the map.
    pub z: Vec<f64>,
    /// The period seen from the drive \[s\] (0 for an equilibrium).
    pub period: f64,
    /// The parameter.
    pub p: f64,
    /// The multipliers of the map, largest modulus first (for an orbit the
    /// trivial one, near 1, is among them).
    pub multipliers: Vec<(f64, f64)>,
    /// What it does over one map.
    pub observed: RigObserved,
    /// The unit tangent of the branch here (scaled unknowns, the parameter last).
    pub tangent: Vec<f64>,
    /// Newton iterations the corrector took.
    pub iterations: usize,
}

impl RigSteady {
    /// Largest modulus of a multiplier, the trivial one of an orbit (the
    /// one nearest `1 + 0i`) left out.
    pub fn max_multiplier(&self, kind: RigKind) -> f64 {
        let mut mu = self.multipliers.clone();
        if let RigKind::Orbit { .. } = kind {
            if let Some(i) = (0..mu.len()).min_by(|&a, &b| {
                let d = |k: usize| (mu[k].0 - 1.0).hypot(mu[k].1);
                d(a).total_cmp(&d(b))
            }) {
                mu.remove(i);
            }
        }
        mu.iter().map(|m| m.0.hypot(m.1)).fold(0.0, f64::max)
    }

    /// Stable: every multiplier (the trivial one aside) inside the unit
    /// circle by `tol`.
    pub fn stable(&self, kind: RigKind, tol: f64) -> bool {
        self.max_multiplier(kind) < 1.0 + tol
    }
}

/// Settings of a rig continuation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigSettings {
    /// First step (scaled arclength).
    pub ds: f64,
    /// Smallest step before the run stops.
    pub ds_min: f64,
    /// Largest step.
    pub ds_max: f64,
    /// At most this many points.
    pub max_points: usize,
    /// The parameter's range: the run stops on leaving it.
    pub p_range: (f64, f64),
    /// Towards increasing (`+1`) or decreasing (`-1`) parameter.
    pub direction: f64,
    /// Converged when every scaled residual and step is below this.
    pub tol: f64,
    /// At most this many corrector iterations.
    pub max_iter: usize,
    /// Relative forward-difference step.
    pub fd: f64,
    /// Stability margin on the multipliers' moduli.
    pub stability_tol: f64,
}

impl Default for RigSettings {
    fn default() -> Self {
        RigSettings {
            ds: 0.05,
            ds_min: 1e-4,
            ds_max: 0.2,
            max_points: 40,
            p_range: (f64::NEG_INFINITY, f64::INFINITY),
            direction: 1.0,
            tol: 1e-7,
            max_iter: 12,
            fd: 1e-6,
            stability_tol: 1e-6,
        }
    }
}

/// The largest scaled change of an unknown in one corrector iteration.
const MAX_STEP: f64 = 0.5;

/// The shooting problem: unknowns `u = (z, [T], p)`.
struct Shooting<'a, F: RigFamily> {
    family: &'a F,
    frame: DriveFrame,
    kind: RigKind,
    /// Phase condition of an orbit: `dir . (z - z_ref) = 0`.
    phase: Option<(Vec<f64>, Vec<f64>)>,
    /// Scales of the unknowns.
    scale: Vec<f64>,
}

impl<F: RigFamily> Shooting<'_, F> {
    fn n(&self) -> usize {
        self.frame.dim()
    }

    /// The number of equations (unknowns without the parameter).
    fn k(&self) -> usize {
        self.n() + usize::from(matches!(self.kind, RigKind::Orbit { .. }))
    }

    fn run(&self, u: &[f64], observe: bool) -> Result<(Vec<f64>, Option<RigObserved>), String> {
        let n = self.n();
        if u.iter().any(|v| !v.is_finite()) {
            return Err("the corrector left the finite numbers".into());
        }
        let model = self.family.at(u[self.k()])?;
        let (steps, dt) = match self.kind {
            RigKind::Equilibrium { steps } => (steps, model.settings.dt),
            RigKind::Orbit { steps } => (steps, u[n] / steps as f64),
        };
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(format!("the period went to {}", u[n]));
        }
        flow(&model, &self.frame, &u[..n], steps, dt, observe)
    }

    fn residual(&self, u: &[f64]) -> Result<Vec<f64>, String> {
        let n = self.n();
        let (end, _) = self.run(u, false)?;
        let mut r: Vec<f64> = end.iter().zip(&u[..n]).map(|(a, b)| a - b).collect();
        if let Some((zr, dir)) = &self.phase {
            r.push((0..n).map(|i| dir[i] * (u[i] - zr[i])).sum());
        }
        Ok(r)
    }

    /// `dR/du` (k x (k+1)) by forward differences, columns in parallel.
    fn jacobian(&self, u: &[f64], r0: &[f64], fd: f64) -> Result<DMatrix<f64>, String> {
        let k = self.k();
        let cols: Vec<Result<Vec<f64>, String>> = (0..=k)
            .into_par_iter()
            .map(|j| {
                let h = fd * self.scale[j].max(u[j].abs());
                let mut uj = u.to_vec();
                uj[j] += h;
                let h = uj[j] - u[j];
                let r = self.residual(&uj)?;
                Ok(r.iter().zip(r0).map(|(a, b)| (a - b) / h).collect())
            })
            .collect();
        let mut jac = DMatrix::zeros(k, k + 1);
        for (j, c) in cols.into_iter().enumerate() {
            jac.set_column(j, &DVector::from_vec(c?));
        }
        Ok(jac)
    }

    fn scaled_max(&self, v: &[f64]) -> f64 {
        v.iter()
            .zip(&self.scale)
            .map(|(a, s)| (a / s).abs())
            .fold(0.0, f64::max)
    }

    /// Newton with Broyden updates from `u` on `R = 0` plus, when `arc` is
    /// given, `tau . (u - u_pred) = 0` (scaled); else at fixed parameter.
    /// `jac` is the starting Jacobian (updated in place).
    fn correct(
        &self,
        u: &mut [f64],
        jac: &mut DMatrix<f64>,
        arc: Option<(&[f64], &[f64])>,
        set: &RigSettings,
    ) -> Result<usize, String> {
        let k = self.k();
        let m = if arc.is_some() { k + 1 } else { k };
        let mut r = self.residual(u)?;
        for it in 0..set.max_iter {
            let mut a = DMatrix::zeros(m, m);
            a.view_mut((0, 0), (k, m)).copy_from(&jac.columns(0, m));
            let mut rhs = DVector::zeros(m);
            for i in 0..k {
                rhs[i] = -r[i];
            }
            if let Some((tau, pred)) = arc {
                for j in 0..=k {
                    a[(k, j)] = tau[j] / self.scale[j];
                    rhs[k] -= tau[j] * (u[j] - pred[j]) / self.scale[j];
                }
            }
            let mut du = a.lu().solve(&rhs).ok_or("singular Jacobian")?;
            // A damped step: no unknown moves by more than half its scale
            // in one iteration (a seed from a run that has not settled, or
            // a map across contact events, can ask for a step that leaves
            // the basin: a period of the wrong sign, a disc in the wall).
            let big = self.scaled_max(du.as_slice());
            if big > MAX_STEP {
                du *= MAX_STEP / big;
            }
            for (ui, d) in u.iter_mut().zip(du.iter()) {
                *ui += d;
            }
            let r_new = self.residual(u)?;
            let step = self.scaled_max(du.as_slice());
            let res = self.scaled_max(&r_new);
            if !res.is_finite() || !step.is_finite() {
                return Err("the corrector diverged".into());
            }
            // Broyden's update of the columns that moved.
            let dd = du.dot(&du);
            if dd > 0.0 {
                let mut y = DVector::from_vec(r_new.iter().zip(&r).map(|(a, b)| a - b).collect());
                y -= jac.columns(0, m) * &du;
                let upd = y * du.transpose() / dd;
                let mut cols = jac.columns_mut(0, m);
                cols += upd;
            }
            r = r_new;
            if res < set.tol && step < set.tol {
                return Ok(it + 1);
            }
        }
        Err(format!("no convergence in {} iterations", set.max_iter))
    }

    /// The point at `u` (converged): a fresh Jacobian, the multipliers, the
    /// tangent (oriented along `prev`, or towards `direction` in the
    /// parameter), what it does.
    fn point(
        &self,
        u: &[f64],
        prev: Option<&[f64]>,
        direction: f64,
        iterations: usize,
        fd: f64,
    ) -> Result<(RigSteady, DMatrix<f64>), String> {
        let n = self.n();
        let k = self.k();
        let r0 = self.residual(u)?;
        let jac = self.jacobian(u, &r0, fd)?;
        let mut mono = jac.view((0, 0), (n, n)).into_owned();
        for i in 0..n {
            mono[(i, i)] += 1.0;
        }
        let multipliers = eigenvalues(&mono);
        // Tangent: the null vector of the scaled [R_u R_p], fixed by a row.
        let mut a = DMatrix::zeros(k + 1, k + 1);
        for i in 0..k {
            for j in 0..=k {
                a[(i, j)] = jac[(i, j)] * self.scale[j];
            }
        }
        let mut rhs = DVector::zeros(k + 1);
        rhs[k] = 1.0;
        match prev {
            Some(t) => {
                for j in 0..=k {
                    a[(k, j)] = t[j];
                }
            }
            None => a[(k, k)] = 1.0,
        }
        let mut t = a.lu().solve(&rhs).ok_or("singular tangent system")?;
        t /= t.norm();
        let sign = match prev {
            Some(p) => t.dot(&DVector::from_column_slice(p)).signum(),
            None => (t[k] * direction).signum(),
        };
        t *= if sign == 0.0 { 1.0 } else { sign };
        let (_, obs) = self.run(u, true)?;
        Ok((
            RigSteady {
                z: u[..n].to_vec(),
                period: if k > n { u[n] } else { 0.0 },
                p: u[k],
                multipliers,
                observed: obs.expect("observed"),
                tangent: t.as_slice().to_vec(),
                iterations,
            },
            jac,
        ))
    }
}

/// A branch of the rig's steady states.
#[derive(Debug, Clone)]
pub struct RigBranch {
    /// Equilibrium or orbit.
    pub kind: RigKind,
    /// Its points, in order.
    pub points: Vec<RigSteady>,
    /// Why it ended.
    pub end: String,
}

/// Continues the steady state near `z0` (and period `t0` for an orbit) of
/// the rig `family.at(p0)` in the parameter, from `frame`'s template.
/// `progress` hears each point's parameter and a line about it.
///
/// # Errors
/// The first point does not converge.
#[allow(clippy::too_many_arguments)]
pub fn continue_rig<F: RigFamily>(
    family: &F,
    frame: DriveFrame,
    kind: RigKind,
    z0: &[f64],
    t0: f64,
    p0: f64,
    set: &RigSettings,
    progress: &mut dyn FnMut(f64, &str),
) -> Result<RigBranch, String> {
    let n = frame.dim();
    let na = frame.angles();
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt();
    let sa = rms(&z0[..na]).max(1e-6);
    // Rates: a synchronous whirl's are near zero in the drive frame, so
    // their scale is the angles' over a tenth of a second (else the
    // arclength would be spent on them and the parameter would crawl).
    let sv = rms(&z0[na..]).max(10.0 * sa);
    let mut scale: Vec<f64> = (0..n).map(|i| if i < na { sa } else { sv }).collect();
    let orbit = matches!(kind, RigKind::Orbit { .. });
    let mut u: Vec<f64> = z0.to_vec();
    let phase = if orbit {
        // The phase condition: no shift along the flow at the start.
        let model = family.at(p0)?;
        let steps = match kind {
            RigKind::Orbit { steps } => steps,
            RigKind::Equilibrium { .. } => unreachable!(),
        };
        let dt = t0 / steps as f64;
        let (z1, _) = flow(&model, &frame, z0, 1, dt, false)?;
        let dir: Vec<f64> = z1
            .iter()
            .zip(z0)
            .zip(&scale)
            .map(|((a, b), s)| (a - b) / dt / (s * s))
            .collect();
        scale.push(t0);
        u.push(t0);
        Some((z0.to_vec(), dir))
    } else {
        None
    };
    scale.push(p0.abs().max(1e-9));
    u.push(p0);
    let prob = Shooting {
        family,
        frame,
        kind,
        phase,
        scale,
    };
    let k = prob.k();
    // The first point at the fixed parameter.
    let r0 = prob.residual(&u)?;
    let mut jac = prob.jacobian(&u, &r0, set.fd)?;
    let it = prob
        .correct(&mut u, &mut jac, None, set)
        .map_err(|e| format!("the starting {} did not converge: {e}", kind.name()))?;
    let (first, mut jac) = prob.point(&u, None, set.direction, it, set.fd)?;
    progress(first.p, &describe(&first, kind));
    let mut points = vec![first];
    let mut ds = set.ds;
    let end;
    loop {
        if points.len() >= set.max_points {
            end = format!("{} points", set.max_points);
            break;
        }
        let last = points.last().expect("a point");
        let tau = last.tangent.clone();
        let mut base = last.z.clone();
        if orbit {
            base.push(last.period);
        }
        base.push(last.p);
        let mut pred: Vec<f64> = (0..=k)
            .map(|j| base[j] + ds * tau[j] * prob.scale[j])
            .collect();
        // A step over the range's end lands on it instead: the last point
        // is corrected at the end's value itself.
        let bound = if pred[k] > set.p_range.1 {
            Some(set.p_range.1)
        } else if pred[k] < set.p_range.0 {
            Some(set.p_range.0)
        } else {
            None
        };
        if let Some(b) = bound {
            let s = (b - base[k]) / (pred[k] - base[k]);
            for j in 0..=k {
                pred[j] = base[j] + s * (pred[j] - base[j]);
            }
            pred[k] = b;
        }
        let arc = if bound.is_some() {
            None
        } else {
            Some((tau.as_slice(), pred.as_slice()))
        };
        let mut w = pred.clone();
        let mut jw = jac.clone();
        let mut tried = prob.correct(&mut w, &mut jw, arc, set);
        if tried.is_err() {
            // Past a kink (contact appears or vanishes) the last point's
            // Jacobian misleads: once more from a fresh one at the predictor.
            w = pred.clone();
            tried = prob.residual(&w).and_then(|r0| {
                jw = prob.jacobian(&w, &r0, set.fd)?;
                prob.correct(&mut w, &mut jw, arc, set)
            });
        }
        match tried {
            Ok(it) => {
                let p = w[k];
                if p < set.p_range.0 || p > set.p_range.1 {
                    end = format!("left the range at {p}");
                    break;
                }
                let (pt, j) = prob.point(&w, Some(&tau), set.direction, it, set.fd)?;
                progress(pt.p, &describe(&pt, kind));
                jac = j;
                points.push(pt);
                if bound.is_some() {
                    end = format!("reached the range's end at {p}");
                    break;
                }
                if it <= 3 {
                    ds = (ds * 1.5).min(set.ds_max);
                } else if it >= 7 {
                    ds *= 0.5;
                }
            }
            Err(e) => {
                ds *= 0.5;
                if ds < set.ds_min {
                    end = format!("step below {} ({e})", set.ds_min);
                    break;
                }
            }
        }
    }
    Ok(RigBranch { kind, points, end })
}

fn describe(pt: &RigSteady, kind: RigKind) -> String {
    format!(
        "{} rho {:.3} mm whirl {:.3} contact {:.2} |mu| {:.6}",
        pt.observed.stats.label(),
        pt.observed.stats.rho_mean * 1e3,
        pt.observed.stats.whirl_ratio,
        pt.observed.stats.contact_fraction,
        pt.max_multiplier(kind)
    )
}
