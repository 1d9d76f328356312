//! Benchmarks and accuracy probes of the multibody rig (`drillsim bench
//! --engine rapier`, `cargo bench --bench rapier`): the cost per step and the
//! real-time factor against the rod's discretization, with and without
//! sustained contact, and the impact's duration and restitution against dt.

use super::{RapierSettings, RigSim};
use crate::contact::{ContactLaw, FrictionLaw};
use crate::rig::chain::Chain;
use crate::rig::urdf::chain_of;
use crate::rig::Rig;
use crate::rom::engine::Drive;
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

/// An elastic impact of the rotor on the wall.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Impact {
    /// Time step \[s\].
    pub dt: f64,
    /// Contact duration \[s\].
    pub duration: f64,
    /// pi sqrt(m_eff / K_p) with the mean effective mass during contact \[s\].
    pub expected: f64,
    /// Mean effective mass at the contact \[kg\].
    pub effective_mass: f64,
    /// Coefficient of restitution (radial velocity out over in).
    pub restitution: f64,
}

/// Throws the lab rig's rotor (no gravity, top held, no friction, no
/// imbalance) at the wall from 0.5 mm away at `speed` and measures the
/// contact.
pub fn impact(dt: f64, speed: f64) -> Impact {
    let mut rig = Rig::lab();
    rig.imbalance.mass = 0.0;
    impact_on(&chain_of(&rig), dt, speed)
}

/// [`impact`] on any chain (its imbalance, if any, is left on; the shell's
/// contact damping is not used: the restitution measured is the rig's own).
pub fn impact_on(chain: &Chain, dt: f64, speed: f64) -> Impact {
    let settings = RapierSettings {
        dt,
        gravity: false,
        ..RapierSettings::default()
    };
    let law = ContactLaw {
        k_p: chain.shell.stiffness,
        c_p: 0.0,
        friction: FrictionLaw::Switch {
            mu_s: 0.0,
            mu_k: 0.0,
        },
    };
    let mut sim = RigSim::new(chain, law, Drive::constant_speed(0.0), settings);
    let clearance = chain.shell.inner_radius - chain.rotor.radius;
    sim.displace_rotor(clearance - 5e-4, 0.0);
    sim.give_rotor_velocity(speed, 0.0);
    let (mut first, mut last, mut masses) = (None, None, Vec::new());
    let mut v_in = speed;
    let steps = (0.05 / dt) as usize;
    for _ in 0..steps {
        let before = sim.rotor_centre_velocity().x;
        sim.step();
        if sim.contact_forces().normal > 0.0 {
            if first.is_none() {
                first = Some(sim.t - dt);
                v_in = before;
            }
            last = Some(sim.t);
            masses.push(sim.contact_effective_mass());
        } else if first.is_some() {
            break;
        }
    }
    let duration = match (first, last) {
        (Some(a), Some(b)) => b - a,
        _ => 0.0,
    };
    let m = masses.iter().sum::<f64>() / masses.len().max(1) as f64;
    Impact {
        dt,
        duration,
        expected: std::f64::consts::PI * (m / chain.shell.stiffness).sqrt(),
        effective_mass: m,
        restitution: -sim.rotor_centre_velocity().x / v_in,
    }
}

/// Median wall time per step of the lab rig with `segments` segments at
/// 73.8 rpm; with `contact` the rotor is pushed outward (a radial 5 N at
/// its centre) so that it rolls and slides on the wall throughout.
pub fn step_cost(segments: usize, contact: bool, dt: f64, steps: usize, reps: usize) -> StepCost {
    let mut rig = Rig::lab();
    rig.rod.segments = segments;
    let law = ContactLaw {
        k_p: rig.shell.contact_stiffness,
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
            Drive::constant_speed(crate::scenario::rpm(73.8)),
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
