//! The rig at one parameter value, its state in the frame turning with the
//! drive, and one evaluation of the step map.

use crate::continuation::rom::OrbitStats;
use crate::model::contact::{ContactLaw, ContactState};
use crate::model::drive::Drive;
use crate::multibody::{RapierSettings, RigSim, RigState};
use crate::rig::chain::Chain;

/// The rig at one value of the continuation parameter: what a [`RigSim`] is
/// built from, under a constant-speed drive.
#[derive(Debug, Clone)]
pub struct RigModel {
    /// The discretized rig.
    pub chain: Chain,
    /// The contact law.
    pub law: ContactLaw,
    /// The drive's constant speed \[rad/s\].
    pub omega: f64,
    /// The engine's settings (its `dt` is an equilibrium's step).
    pub settings: RapierSettings,
}

impl RigModel {
    /// A fresh rig of this model stepping by `dt`.
    pub fn sim(&self, dt: f64) -> RigSim {
        RigSim::new(
            &self.chain,
            self.law,
            Drive::constant_speed(self.omega),
            RapierSettings {
                dt,
                ..self.settings
            },
        )
    }
}

/// The rig's state in the frame turning with the drive: the rod joints'
/// rotation vectors, then the generalized velocities without the drive's
/// own rate; the drive's angle (which the symmetry makes irrelevant) and the
/// rest of a [`RigState`] are kept from a template.
#[derive(Debug, Clone)]
pub struct DriveFrame {
    template: RigState,
    drive_dof: usize,
}

impl DriveFrame {
    /// The frame of states like `template`, the drive's rate at index
    /// `drive_dof` of the velocities ([`RigSim::drive_dof`]).
    pub fn new(template: RigState, drive_dof: usize) -> Self {
        DriveFrame {
            template,
            drive_dof,
        }
    }

    /// The number of joint-angle components (the rates follow them).
    pub fn angles(&self) -> usize {
        self.template.joints[1..].iter().map(Vec::len).sum()
    }

    /// The dimension of the reduced state.
    pub fn dim(&self) -> usize {
        self.angles() + self.template.velocities.len() - 1
    }

    /// The reduced state of `s`.
    pub fn reduce(&self, s: &RigState) -> Vec<f64> {
        let mut z: Vec<f64> = s.joints[1..].iter().flatten().copied().collect();
        z.extend(
            s.velocities
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != self.drive_dof)
                .map(|(_, v)| *v),
        );
        z
    }

    /// The rig's state of the reduced state `z`.
    pub fn expand(&self, z: &[f64]) -> RigState {
        let mut s = self.template.clone();
        let mut k = 0;
        for j in s.joints[1..].iter_mut() {
            for c in j.iter_mut() {
                *c = z[k];
                k += 1;
            }
        }
        for (i, v) in s.velocities.iter_mut().enumerate() {
            if i != self.drive_dof {
                *v = z[k];
                k += 1;
            }
        }
        s
    }
}

/// What kind of steady state, and how the map is sampled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RigKind {
    /// A relative equilibrium (synchronous whirl): a fixed point of `steps`
    /// steps of the model's `dt`.
    Equilibrium {
        /// Steps of the map.
        steps: usize,
    },
    /// A periodic orbit seen from the drive, its period `T` unknown: `steps`
    /// steps of `T / steps`.
    Orbit {
        /// Steps per period.
        steps: usize,
    },
}

impl RigKind {
    /// `equilibrium` or `orbit`.
    pub fn name(self) -> &'static str {
        match self {
            RigKind::Equilibrium { .. } => "equilibrium",
            RigKind::Orbit { .. } => "orbit",
        }
    }
}

/// What a steady state does over one evaluation of its map.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RigObserved {
    /// Lab-frame statistics (as the ROMs' branches give them).
    pub stats: OrbitStats,
    /// Smallest normal force over the map's steps \[N\] (0 when it leaves
    /// the wall).
    pub normal_min: f64,
    /// Largest normal force \[N\].
    pub normal_max: f64,
    /// Smallest rim-wall gap \[m\] (negative: pressed into the wall).
    pub gap_min: f64,
}

/// Runs the map from `z`: `steps` steps of `dt` on a fresh rig; the end
/// state, and what it did when `observe`.
///
/// # Errors
/// A state the rig does not take, or one that blows up.
pub fn flow(
    model: &RigModel,
    frame: &DriveFrame,
    z: &[f64],
    steps: usize,
    dt: f64,
    observe: bool,
) -> Result<(Vec<f64>, Option<RigObserved>), String> {
    let mut sim = model.sim(dt);
    sim.set_state(&frame.expand(z))?;
    let mut acc = Accumulator::default();
    for _ in 0..steps {
        sim.step();
        if observe {
            let s = sim.sample();
            acc.add(&s, sim.rim().gap);
        }
    }
    let end = frame.reduce(&sim.state());
    if end.iter().any(|v| !v.is_finite()) {
        return Err("the rig's state blew up".into());
    }
    Ok((end, observe.then(|| acc.finish(model.omega))))
}

#[derive(Default)]
struct Accumulator {
    n: usize,
    rho: (f64, f64, f64),
    whirl: f64,
    contact: usize,
    stick: usize,
    normal: (f64, f64),
    gap: f64,
}

impl Accumulator {
    fn add(&mut self, s: &crate::record::Sample, gap: f64) {
        if self.n == 0 {
            self.rho = (s.rho, 0.0, s.rho);
            self.normal = (s.f_n, s.f_n);
            self.gap = gap;
        }
        self.n += 1;
        self.rho.0 = self.rho.0.max(s.rho);
        self.rho.1 += s.rho;
        self.rho.2 = self.rho.2.min(s.rho);
        self.whirl += s.whirl_rate;
        self.contact += usize::from(s.state != ContactState::Free);
        self.stick += usize::from(s.state == ContactState::Stick);
        self.normal.0 = self.normal.0.min(s.f_n);
        self.normal.1 = self.normal.1.max(s.f_n);
        self.gap = self.gap.min(gap);
    }

    fn finish(&self, omega: f64) -> RigObserved {
        let n = self.n.max(1) as f64;
        RigObserved {
            stats: OrbitStats {
                rho_max: self.rho.0,
                rho_mean: self.rho.1 / n,
                rho_min: self.rho.2,
                whirl_ratio: self.whirl / n / omega,
                contact_fraction: self.contact as f64 / n,
                stick_fraction: self.stick as f64 / n,
            },
            normal_min: self.normal.0,
            normal_max: self.normal.1,
            gap_min: self.gap,
        }
    }
}

/// A family of rigs in one parameter.
pub trait RigFamily: Sync {
    /// The rig at parameter value `p`.
    ///
    /// # Errors
    /// A value the scenario's rules refuse.
    fn at(&self, p: f64) -> Result<RigModel, String>;
}

impl<F: Fn(f64) -> Result<RigModel, String> + Sync> RigFamily for F {
    fn at(&self, p: f64) -> Result<RigModel, String> {
        self(p)
    }
}
