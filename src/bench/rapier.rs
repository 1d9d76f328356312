//! Benchmarks and accuracy probes of the multibody rig (`drillsim bench
//! --engine rapier`, `cargo bench --bench rapier`): the cost per step and the
//! real-time factor against the rod's discretization, with and without
//! sustained contact, and the impact's duration and restitution against dt.

use crate::model::contact::{ContactLaw, FrictionLaw};
use crate::model::drive::Drive;
use crate::multibody::{RapierSettings, RigSim};
use crate::reduce::{impact, Impact};
use crate::rig::urdf::chain_of;
use crate::rig::Rig;
use rapier3d_f64::prelude::Vector;
use std::time::Instant;

/// The cost of stepping one rig.
#[derive(Debug, Clone, serde::Serialize)]
pub struct StepCost {
    /// Rod segments.
    pub segments: usize,
    /// Whether the rotor was held in contact with the shell.
    pub contact: bool,
    /// Time step \[s\].
    pub dt: f64,
    /// Median wall time per step over the repetitions \[s\].
    pub per_step: f64,
    /// Simulated time over wall time.
    pub real_time_factor: f64,
}

/// Median wall time per step of the lab rig with `segments` segments at
/// 73.8 rpm; with `contact` the rotor is pushed outward (a radial 5 N at
/// its centre) so that it rolls and slides on the wall throughout.
pub fn step_cost(segments: usize, contact: bool, dt: f64, steps: usize, reps: usize) -> StepCost {
    let mut rig = Rig::lab();
    rig.rod.segments = segments;
    let law = ContactLaw {
        k_p: rig.shell.k_p,
        c_p: 0.0,
        friction: FrictionLaw::Switch {
            mu_s: 0.36,
            mu_k: 0.3,
        },
    };
    let settings = RapierSettings {
        dt,
        ..RapierSettings::default()
    };
    let chain = chain_of(&rig);
    let mut times = Vec::new();
    for _ in 0..reps.max(1) {
        let mut sim = RigSim::new(
            &chain,
            law,
            Drive::constant_speed(crate::model::drive::rpm(73.8)),
            settings,
        );
        if contact {
            sim.displace_rotor(rig.clearance(), 0.0);
        }
        let start = Instant::now();
        for _ in 0..steps {
            if contact {
                let c = sim.rotor_centre();
                let radial = Vector::new(c.x, c.y, 0.0).normalize_or_zero();
                sim.clear_rotor_loads();
                sim.add_rotor_force(radial * 5.0, c);
            }
            sim.step();
        }
        times.push(start.elapsed().as_secs_f64() / steps as f64);
        std::hint::black_box(sim.sample());
    }
    times.sort_by(f64::total_cmp);
    let per_step = times[times.len() / 2];
    StepCost {
        segments,
        contact,
        dt,
        per_step,
        real_time_factor: dt / per_step,
    }
}

/// The rig's benchmark suite: step costs for N = 4, 8, 16, 32 without and
/// with contact at dt = 1e-4, and the impact against dt.
pub fn suite(reps: usize) -> (Vec<StepCost>, Vec<Impact>) {
    let mut costs = Vec::new();
    for n in [4, 8, 16, 32] {
        let steps = if n >= 32 { 500 } else { 2000 };
        for contact in [false, true] {
            costs.push(step_cost(n, contact, 1e-4, steps, reps));
        }
    }
    for dt in [2e-4, 5e-4] {
        costs.push(step_cost(8, true, dt, 2000, reps));
    }
    let impacts = [2.5e-5, 1e-4, 2e-4, 5e-4, 1e-3]
        .iter()
        .map(|&dt| impact(dt, 0.2))
        .collect();
    (costs, impacts)
}

/// The suite's results as a text table.
pub fn report(costs: &[StepCost], impacts: &[Impact]) -> String {
    let mut s = String::from("rig step cost (lab rig, 73.8 rpm)\n  N  contact  dt [s]   per step [ms]  real-time factor\n");
    for c in costs {
        s += &format!(
            "{:>3}  {:<7}  {:<7.1e}  {:>13.4}  {:>16.2}\n",
            c.segments,
            if c.contact { "yes" } else { "no" },
            c.dt,
            c.per_step * 1e3,
            c.real_time_factor
        );
    }
    s += "impact at 0.2 m/s (N = 8): duration vs pi sqrt(m_eff/K_p)\n  dt [s]    duration [ms]  expected [ms]  error [%]  restitution\n";
    for i in impacts {
        s += &format!(
            "  {:<8.1e}  {:>13.4}  {:>13.4}  {:>9.2}  {:>11.3}\n",
            i.dt,
            i.duration * 1e3,
            i.expected * 1e3,
            100.0 * (i.duration / i.expected - 1.0),
            i.restitution
        );
    }
    s
}
