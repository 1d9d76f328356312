//! Identification of a reduced-order model from the multibody rig: the
//! lumped parameters that `drillsim reduce URDF` prints and writes as a ROM
//! scenario.
//!
//! Stiffnesses come from static tests on the multibody model itself (a
//! lateral force or a torque at the rotor, the rod damped until it settles,
//! gravity on as in the rig): K_r = K_t (the rod is round) and K_tor. Masses
//! and inertias come from the URDF's bodies (the rotor body carries the disc
//! and the lower half segment), D, d and K_p from the shell and the rotor.
//! The contact damping of the ROM scenario comes from an impact test on the
//! rig: the one-mode ROM gets the rig's coefficient of restitution, whose
//! loss is the energy the impact puts into the modes the ROM does not have.

use crate::model::contact::{ContactLaw, FrictionLaw};
use crate::model::drive::Drive;
use crate::model::params::RomParams;
use crate::multibody::{RapierSettings, RigSim};
use crate::rig::chain::{Chain, JointKind};
use crate::rig::urdf::chain_of;
use crate::rig::Rig;
use rapier3d_f64::prelude::Vector;
use serde::Serialize;

pub mod check;

/// What the identification found, with its analytic counterparts.
#[derive(Debug, Clone, Serialize)]
pub struct Identified {
    /// The lumped parameters (stiffnesses identified with gravity on, the
    /// lateral mass from the first lateral mode).
    pub params: RomParams,
    /// The rotor body's mass (disc and lower half segment, without m_b) \[kg\].
    pub rotor_body_mass: f64,
    /// First lateral natural frequency, top held, gravity on \[rad/s\].
    pub lateral_frequency: f64,
    /// Lateral stiffness without gravity, identified \[N/m\].
    pub lateral_no_gravity: f64,
    /// Lateral stiffness of the discrete chain from its springs, no gravity \[N/m\].
    pub lateral_springs: f64,
    /// Torsional stiffness of the discrete chain from its springs \[N m/rad\].
    pub torsion_springs: f64,
    /// Beam theory: the rod's EI from its joint springs (EI = k dl) \[N m^2\].
    pub ei: f64,
    /// Beam theory: the rod's GJ from its joint springs \[N m^2\].
    pub gj: f64,
    /// The rod's length (clamp to rotor centre) \[m\].
    pub length: f64,
    /// Beam theory: 3 EI / L^3 \[N/m\].
    pub cantilever: f64,
    /// Beam theory: the cantilever tensioned by the rotor's weight \[N/m\].
    pub tensioned_cantilever: f64,
    /// Beam theory: GJ / L \[N m/rad\].
    pub torsion_beam: f64,
    /// The unloaded bow's offset at the rotor, from the springs' rest angles
    /// ([`Chain::rest_offset`]; the ROM's `rho0` is the rest offset under
    /// gravity, [`static_rest_offset`]) \[m\].
    pub unloaded_rest_offset: f64,
    /// The rig's coefficient of restitution at the shell: the rotor thrown
    /// at the wall at 0.2 m/s (no gravity, friction or imbalance) loses part
    /// of its speed into the rod's higher modes and the disc's tilt.
    pub impact_restitution: f64,
    /// The contact damping that gives the one-mode ROM that restitution
    /// ([`damping_for_restitution`]) \[N s/m\]; the ROM scenario of
    /// [`rom_scenario`] uses it.
    pub contact_damping: f64,
}

pub use crate::model::contact::damping_for_restitution;

fn damped(chain: &Chain) -> Chain {
    let mut c = chain.clone();
    for j in c.joints.iter_mut() {
        if let JointKind::Ball { damping, .. } = &mut j.kind {
            *damping = [2.0, 2.0, 1.0];
        }
    }
    c
}

fn frictionless(chain: &Chain) -> ContactLaw {
    chain.contact_law(
        0.0,
        FrictionLaw::Switch {
            mu_s: 0.0,
            mu_k: 0.0,
        },
    )
}

/// The rig with its top disc held still and a frictionless shell: the
/// set-up of every identification test.
fn held(chain: &Chain, settings: RapierSettings) -> RigSim {
    RigSim::new(
        chain,
        frictionless(chain),
        Drive::constant_speed(0.0),
        settings,
    )
}

/// Static lateral stiffness at the rotor's centre: a small force along x,
/// the rod damped until it settles (20 s at dt = 1e-3) \[N/m\].
pub fn static_lateral_stiffness(chain: &Chain, gravity: bool) -> f64 {
    let settings = RapierSettings {
        dt: 1e-3,
        gravity,
        ..RapierSettings::default()
    };
    let c = damped(chain);
    let mut sim = held(&c, settings);
    // Settle first (the imbalance bends a hanging rod a little), then load.
    for _ in 0..5000 {
        sim.step();
    }
    let x0 = sim.rotor_centre();
    let f = 0.1;
    sim.add_rotor_force(Vector::new(f, 0.0, 0.0), x0);
    for _ in 0..20000 {
        sim.step();
    }
    f / (sim.rotor_centre().x - x0.x)
}

/// The rotor's rest offset from the axis in the rig's static equilibrium,
/// the imbalance removed \[m\]: the rod's rest shape (its pre-bend) under
/// gravity or without it. The ROM's `rho0` is this offset (its rotor rests at
/// rho0 at zero speed), identified under the same gravity as its `K_r`; on a
/// hanging rig the rotor's weight pulls it below the unloaded bow's
/// [`Chain::rest_offset`]. Zero for a straight rod.
pub fn static_rest_offset(chain: &Chain, gravity: bool) -> f64 {
    if chain.rest_offset() == 0.0 {
        return 0.0;
    }
    let mut plain = chain.clone();
    let _ = plain.set_imbalance(0.0, 0.0);
    let settings = RapierSettings {
        dt: 1e-3,
        gravity,
        ..RapierSettings::default()
    };
    let mut sim = held(&plain, settings);
    let _ = sim.settle_at_rest(1e-9);
    let c = sim.rotor_centre();
    c.x.hypot(c.y)
}

/// Static torsional stiffness: a torque on the rotor, settled \[N m/rad\].
pub fn static_torsional_stiffness(chain: &Chain) -> f64 {
    let settings = RapierSettings {
        dt: 1e-3,
        gravity: true,
        ..RapierSettings::default()
    };
    let c = damped(chain);
    let mut sim = held(&c, settings);
    let a0 = sim.sample().alpha;
    let tq = 0.05;
    sim.add_rotor_torque(Vector::new(0.0, 0.0, tq));
    for _ in 0..3000 {
        sim.step();
    }
    tq / (sim.sample().alpha - a0)
}

/// First lateral natural frequency with the top disc held: a free swing of
/// the undamped rig from a 5 mm deflection, its period from the zero
/// crossings over about three periods \[rad/s\].
pub fn lateral_frequency(chain: &Chain, gravity: bool) -> f64 {
    let dt = 2e-4;
    let settings = RapierSettings {
        dt,
        gravity,
        ..RapierSettings::default()
    };
    let mut sim = held(chain, settings);
    // Settle the static sag of the imbalance first (damped copy), then swing.
    let x_rest = {
        let c = damped(chain);
        let mut s = held(
            &c,
            RapierSettings {
                dt: 1e-3,
                ..settings
            },
        );
        for _ in 0..5000 {
            s.step();
        }
        s.rotor_centre().x
    };
    sim.displace_rotor(x_rest + 0.005, 0.0);
    let mut series = Vec::new();
    for _ in 0..((3.5 / dt) as usize) {
        sim.step();
        series.push((sim.t, sim.rotor_centre().x - x_rest));
    }
    angular_frequency(&series, 0.0)
}

/// Angular frequency of a free vibration `(t, x)` about `mean`, from the
/// mean spacing of its upward zero crossings (linearly interpolated); NaN
/// with fewer than two crossings \[rad/s\].
pub fn angular_frequency(series: &[(f64, f64)], mean: f64) -> f64 {
    let mut crossings = Vec::new();
    for w in series.windows(2) {
        let ((t0, a), (t1, b)) = (w[0], w[1]);
        let (a, b) = (a - mean, b - mean);
        if a < 0.0 && b >= 0.0 {
            crossings.push(t0 + (t1 - t0) * (-a) / (b - a));
        }
    }
    if crossings.len() < 2 {
        return f64::NAN;
    }
    let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    std::f64::consts::TAU / period
}

/// First torsional natural frequency with the top disc held: a free
/// torsional vibration from a static twist \[rad/s\].
pub fn torsional_frequency(chain: &Chain) -> f64 {
    let dt = 1e-4;
    let settings = RapierSettings {
        dt,
        ..RapierSettings::default()
    };
    let mut sim = held(chain, settings);
    sim.add_rotor_torque(Vector::new(0.0, 0.0, 0.02));
    let n = (0.6 / dt) as usize;
    let mut series = Vec::with_capacity(n);
    for k in 0..n {
        if k == 1 {
            sim.clear_rotor_loads();
        }
        sim.step();
        series.push((sim.t, sim.sample().alpha));
    }
    let mean = series.iter().map(|(_, a)| a).sum::<f64>() / n as f64;
    angular_frequency(&series, mean)
}

/// Identifies the ROM parameters of a chain.
///
/// The ROM has one lateral mode, so its lateral mass is the rig's modal
/// mass `K_r / omega^2` (the rotor body plus the share of the rod and the
/// disc's tilt inertia that move with the mode), less the unbalanced mass;
/// the rotor body's own mass is kept in [`Identified::rotor_body_mass`].
pub fn identify(chain: &Chain) -> Identified {
    identify_with(chain, true)
}

/// [`identify`] with gravity on or off (off: the rig as a Jeffcott rotor on
/// a weightless rod, for comparisons without the hanging disc's pendulum and
/// the imbalance weight's moment, which the ROMs do not have).
pub fn identify_with(chain: &Chain, gravity: bool) -> Identified {
    identify_reporting(chain, gravity, &mut |_| {})
}

/// The tests [`identify_with`] runs on the multibody, in order (what its
/// progress counts).
pub const TESTS: usize = 5;

/// [`identify_with`], calling `done(n)` after each of its [`TESTS`] tests
/// on the multibody (`drillsim reduce`'s progress).
pub fn identify_reporting(chain: &Chain, gravity: bool, done: &mut dyn FnMut(usize)) -> Identified {
    let mut params = chain.rom_params();
    let rotor_body_mass = params.m;
    let k = static_lateral_stiffness(chain, gravity);
    done(1);
    params.k_r = k;
    params.k_t = k;
    params.k_tor = static_torsional_stiffness(chain);
    params.rho0 = static_rest_offset(chain, gravity);
    done(2);
    let omega = lateral_frequency(chain, gravity);
    done(3);
    if omega.is_finite() {
        params.m = k / (omega * omega) - params.m_b;
    }
    // The continuous rod the springs stand for: joints dl apart, k = EI/dl.
    let arms = chain.joint_arms();
    let length = arms
        .first()
        .map(|a| a + 0.5 * (arms[0] - arms.get(1).copied().unwrap_or(0.0)).abs())
        .unwrap_or(0.0);
    let n = arms.len().max(1) as f64;
    let dl = length / n;
    let (kb, kt) = chain
        .joints
        .iter()
        .find_map(|j| match j.kind {
            JointKind::Ball { stiffness, .. } => Some((stiffness[0], stiffness[2])),
            _ => None,
        })
        .unwrap_or((0.0, 0.0));
    let (ei, gj) = (kb * dl, kt * dl);
    let t = chain.bodies[chain.rotor.body].mass * crate::rig::GRAVITY;
    let kk = (t / ei).sqrt();
    let mut plain = chain.clone();
    let _ = plain.set_imbalance(0.0, 0.0);
    let impact_restitution = impact_on(&plain, 1e-4, 0.2).restitution;
    done(4);
    let lateral_no_gravity = static_lateral_stiffness(chain, false);
    done(TESTS);
    Identified {
        params,
        rotor_body_mass,
        lateral_frequency: omega,
        lateral_no_gravity,
        unloaded_rest_offset: chain.rest_offset(),
        lateral_springs: chain.lateral_stiffness(),
        torsion_springs: chain.torsional_stiffness(),
        ei,
        gj,
        length,
        cantilever: 3.0 * ei / length.powi(3),
        tensioned_cantilever: t * kk / (kk * length - (kk * length).tanh()),
        torsion_beam: gj / length,
        impact_restitution,
        contact_damping: damping_for_restitution(
            impact_restitution,
            params.k_p,
            params.m + params.m_b,
        ),
    }
}

/// The table `drillsim reduce` prints: each identified parameter beside its
/// beam-theory counterpart.
pub fn table(id: &Identified) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let p = &id.params;
    let _ = writeln!(
        s,
        "{:<28} {:>14} {:>14}  reference",
        "parameter", "identified", "beam theory"
    );
    let _ = writeln!(
        s,
        "{:<28} {:>14.5} {:>14.5}  tensioned cantilever T k / (k L - tanh k L), T = rotor weight",
        "K_r = K_t, gravity [N/m]", p.k_r, id.tensioned_cantilever
    );
    let _ = writeln!(
        s,
        "{:<28} {:>14.5} {:>14.5}  3 EI / L^3 (springs in series: {:.5})",
        "lateral, no gravity [N/m]", id.lateral_no_gravity, id.cantilever, id.lateral_springs
    );
    let _ = writeln!(
        s,
        "{:<28} {:>14.5} {:>14.5}  GJ / L (springs in series: {:.5})",
        "K_tor [N m/rad]", p.k_tor, id.torsion_beam, id.torsion_springs
    );
    let _ = writeln!(
        s,"{:<28} {:>14.5}  modal: K_r / omega^2 - m_b, omega = {:.4} rad/s ({:.2} rpm); the rotor body alone: {:.5}", "m [kg]", p.m, id.lateral_frequency, crate::model::drive::to_rpm(id.lateral_frequency), id.rotor_body_mass);
    let _ = writeln!(s, "{:<28} {:>14.5}", "m_b [kg]", p.m_b);
    let _ = writeln!(s, "{:<28} {:>14.5}", "e [m]", p.e);
    let _ = writeln!(s, "{:<28} {:>14.6}", "I1 [kg m^2]", p.i1);
    let _ = writeln!(s, "{:<28} {:>14.6}", "I2 [kg m^2]", p.i2);
    let _ = writeln!(s, "{:<28} {:>14.5}", "D [m]", p.shell_diameter);
    let _ = writeln!(s, "{:<28} {:>14.5}", "d [m]", p.rotor_diameter);
    let _ = writeln!(s, "{:<28} {:>14.1}", "K_p [N/m]", p.k_p);
    let _ = writeln!(
        s,
        "{:<28} {:>14.5}  the rotor's rest offset in the rig's equilibrium (gravity as K_r), imbalance removed; the unloaded bow: {:.5}",
        "rho0 [m]", p.rho0, id.unloaded_rest_offset
    );
    let _ = writeln!(
        s,"{:<28} {:>14.4}  the rig's rotor thrown at the wall at 0.2 m/s (no gravity, friction, imbalance)", "impact restitution", id.impact_restitution);
    let _ = writeln!(
        s,
        "{:<28} {:>14.4}  gives the one-mode ROM that restitution (c = 2 zeta sqrt(K_p (m + m_b)))",
        "contact damping [N s/m]", id.contact_damping
    );
    s
}

/// A ROM scenario (TOML) that uses identified parameters: `model` at
/// `speed_rpm` with the friction `pair` and the identified contact damping
/// (the rig's impact restitution), 60 s.
pub fn rom_scenario(
    id: &Identified,
    source: &str,
    model: &str,
    speed_rpm: f64,
    pair: &str,
) -> String {
    let contact = format!(
        "# The contact damper gives the one-mode ROM the rig's impact restitution\n\
         # {:.4} (its rod's higher modes and the disc's tilt take the rest).\n\
         law = \"switch\"\npair = \"{pair}\"\ndamping = {:?}",
        id.impact_restitution, id.contact_damping
    );
    rom_scenario_with_contact(id, source, model, speed_rpm, &contact)
}

/// [`rom_scenario`] with the body of its `[contact]` table given.
pub fn rom_scenario_with_contact(
    id: &Identified,
    source: &str,
    model: &str,
    speed_rpm: f64,
    contact: &str,
) -> String {
    let p = &id.params;
    let source = check::comment_safe(source);
    format!(
        "# A reduced-order model of the rig in {source}, identified by `drillsim reduce`:\n\
         # stiffnesses from static tests on the multibody model (gravity on), the lateral\n\
         # mass from its first lateral mode, inertias from its bodies, D, d and K_p from\n\
         # its shell, the contact damping from the rig's impact restitution.\n\
         # What to look for: compare with the rig's run of the same drive and friction.\n\
         schema = 1\n\
         name = \"reduced\"\n\
         model = \"{model}\"\n\
         duration = 60.0\n\n\
         [rig]\n\
         m = {m}\nm_b = {m_b}\ne = {e}\ni1 = {i1}\ni2 = {i2}\ni3 = {i3}\n\
         k_r = {k_r}\nk_t = {k_t}\nk_tor = {k_tor}\nk_p = {k_p}\n\
         shell_diameter = {sd}\nrotor_diameter = {rd}\nrho0 = {rho0}\n\n\
         [contact]\n{contact}\n\n\
         [drive]\nspeed_rpm = {speed_rpm}\n\n\
         [initial]\nrho = {rho_init}\n",
        m = p.m,
        m_b = p.m_b,
        e = p.e,
        i1 = p.i1,
        i2 = p.i2,
        i3 = p.i3,
        k_r = p.k_r,
        k_t = p.k_t,
        k_tor = p.k_tor,
        k_p = p.k_p,
        sd = p.shell_diameter,
        rd = p.rotor_diameter,
        rho0 = p.rho0,
        rho_init = p.rho0.max(1e-4),
    )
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
        ..RapierSettings::default()
    };
    impact_at(chain, settings, speed)
}

/// [`impact_on`] at the given settings (gravity off whatever they say).
pub fn impact_at(chain: &Chain, settings: RapierSettings, speed: f64) -> Impact {
    let dt = settings.dt;
    let settings = RapierSettings {
        gravity: false,
        ..settings
    };
    let law = chain.contact_law(
        0.0,
        FrictionLaw::Switch {
            mu_s: 0.0,
            mu_k: 0.0,
        },
    );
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
        expected: std::f64::consts::PI * (m / chain.shell.k_p).sqrt(),
        effective_mass: m,
        restitution: -sim.rotor_centre_velocity().x / v_in,
    }
}
