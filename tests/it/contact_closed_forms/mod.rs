//! The rotor-shell contact against closed forms (issue #27, item 0): an
//! oblique impact of a spinning disc on the wall with Coulomb friction and
//! restitution (rigid-body impact theory), a lossy contact under a steady
//! pressing force (finite-time settling of the no-tension spring-dashpot),
//! and a disc sliding steadily along the curved wall under its imbalance's
//! pull (the synchronous forward whirl at the wall and its linear
//! stability). `docs/contact-closed-forms.md` derives the closed forms and
//! tabulates each engine's errors.
//!
//! The closed forms hold for a free disc (no rod, no gravity) or a rotor on
//! a lumped lateral spring; the rig variant built here is the lab rig's
//! bottom disc on a 20 m pendulum (one ball joint, the pivot on the drive
//! joint): its lateral mass is the disc's to 3e-6, its tilt below 1e-3 rad,
//! and with the ball joint's springs (k L^2 on the swing, k_tor on the
//! twist) it is a Jeffcott rotor of lateral stiffness k with torsion. The
//! reduced-order model is
//! `rom.exact3` (Cartesian) with the same parameters.

use drillsim::model::contact::{
    damping_for_restitution, restitution_for_zeta, zeta_for_restitution, ContactLaw, ContactState,
    FrictionLaw,
};
use drillsim::model::drive::Drive;
use drillsim::model::params::RomParams;
use drillsim::multibody::{RapierSettings, RigSim};
use drillsim::record::{Memory, Sample, Schedule};
use drillsim::rig::chain::{Body, Chain, Joint, JointKind, RotorContact, ShellContact};
use drillsim::rom::hybrid::RomSystem;
use drillsim::rom::models::Cartesian;
use drillsim::rom::phase::Phase;
use drillsim::rom::simulate::{simulate, Integrator, Method};
use rapier3d_f64::prelude::Vector;
use std::f64::consts::PI;

// The lab rig's bottom disc and shell (src/rig/mod.rs, Rig::lab).
const M: f64 = 0.708;
const I_P: f64 = 1.9e-3;
const R: f64 = 0.076;
const THICK: f64 = 0.01445;
const K_P: f64 = 2.7e5;
/// The lab shell's inner radius \[m\].
const R_SHELL: f64 = 0.0955;
/// The pendulum's length \[m\].
const ARM: f64 = 20.0;

fn i_t() -> f64 {
    M * (3.0 * R * R + THICK * THICK) / 12.0
}

/// The contact point's tangential effective mass of the free disc,
/// `1 / (1/m + r^2/I)` \[kg\].
fn m_t() -> f64 {
    1.0 / (1.0 / M + R * R / I_P)
}

/// A lumped rotor: lateral spring, torsion, imbalance.
#[derive(Clone, Copy, Debug, Default)]
struct Rotor {
    /// Lateral stiffness \[N/m\].
    k: f64,
    /// Torsional stiffness \[N m/rad\] and damping \[N m s/rad\].
    k_tor: f64,
    c_tor: f64,
    /// Imbalance mass \[kg\], radius \[m\], angle in the disc's frame \[rad\].
    m_b: f64,
    ecc: f64,
    angle: f64,
}

/// The disc on a pendulum of length `ARM` hanging from the drive joint at
/// `pivot`, in a shell of radius `shell` whose contact has the restitution
/// `e` (the engine sets the damping ratio from it at each step).
fn disc_chain(pivot: [f64; 3], shell: f64, e: f64, rotor: Rotor) -> Chain {
    let mt = M + rotor.m_b;
    let imb = [
        rotor.ecc * rotor.angle.cos(),
        rotor.ecc * rotor.angle.sin(),
        0.0,
    ];
    // Centre of mass (the disc centre at (0, 0, -ARM)) and the inertia about it.
    let off = [rotor.m_b * imb[0] / mt, rotor.m_b * imb[1] / mt];
    let mut inertia = [[i_t(), 0.0, 0.0], [0.0, i_t(), 0.0], [0.0, 0.0, I_P]];
    for (m, d) in [
        (M, [-off[0], -off[1], 0.0]),
        (rotor.m_b, [imb[0] - off[0], imb[1] - off[1], 0.0]),
    ] {
        let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        for i in 0..3 {
            for j in 0..3 {
                inertia[i][j] += m * (if i == j { d2 } else { 0.0 } - d[i] * d[j]);
            }
        }
    }
    Chain {
        name: "pendulum-disc".into(),
        bodies: vec![
            Body {
                name: "top_disc".into(),
                mass: 1.0,
                com: [0.0; 3],
                inertia: [[1e-2, 0.0, 0.0], [0.0, 1e-2, 0.0], [0.0, 0.0, 1e-2]],
                shapes: vec![],
            },
            Body {
                name: "bottom_disc".into(),
                mass: mt,
                com: [off[0], off[1], -ARM],
                inertia,
                shapes: vec![],
            },
        ],
        joints: vec![
            Joint {
                name: "drive".into(),
                parent: None,
                child: 0,
                origin: pivot,
                kind: JointKind::Drive {
                    axis: [0.0, 0.0, 1.0],
                    damping: 0.0,
                },
            },
            Joint {
                name: "pendulum".into(),
                parent: Some(0),
                child: 1,
                origin: [0.0; 3],
                kind: JointKind::Ball {
                    stiffness: [rotor.k * ARM * ARM, rotor.k * ARM * ARM, rotor.k_tor],
                    rest: [0.0; 3],
                    damping: [0.0, 0.0, rotor.c_tor],
                },
            },
        ],
        shell: ShellContact {
            inner_radius: shell,
            wall: 5e-3,
            length: 0.06,
            z: pivot[2] - ARM,
            k_p: K_P,
            damping: 0.0,
            restitution: Some(e),
        },
        rotor: RotorContact {
            body: 1,
            centre: [0.0, 0.0, -ARM],
            radius: R,
            thickness: THICK,
        },
        imbalance: None,
        stationary_damping: 0.0,
    }
}

fn switch(mu_s: f64, mu_k: f64) -> FrictionLaw {
    FrictionLaw::Switch { mu_s, mu_k }
}

fn rig_settings(dt: f64) -> RapierSettings {
    RapierSettings {
        dt,
        gravity: false,
        ..RapierSettings::default()
    }
}

/// A rig of the disc chain, the top held (or driven at `omega`).
fn rig(chain: &Chain, friction: FrictionLaw, omega: f64, settings: RapierSettings) -> RigSim {
    let law = ContactLaw {
        k_p: K_P,
        c_p: 0.0,
        friction,
    };
    RigSim::new(chain, law, Drive::constant_speed(omega), settings)
}

/// Sets the disc's centre velocity to `v` horizontally (world; the
/// pendulum adds the vertical part that keeps the arm's length, `v_z = -(arm_h
/// . v) / arm_z`, 5e-3 of `v_n` at the shell's clearance) and its spin
/// `spin` about its own axis, the top at rest at angle 0 (the ball joint's
/// rates are the disc's angular velocity in the world).
fn set_motion(sim: &mut RigSim, v: Vector, spin: f64) {
    let pivot = sim.body(0).position().translation;
    let c = sim.rotor_centre();
    let arm = c - pivot;
    let v = Vector::new(v.x, v.y, -(arm.x * v.x + arm.y * v.y) / arm.z);
    let axis = sim.rotor().position().rotation * Vector::Z;
    let w = axis * spin + arm.cross(v) / arm.length_squared();
    let mut s = sim.state();
    s.velocities[1] = w.x;
    s.velocities[2] = w.y;
    s.velocities[3] = w.z;
    sim.set_state(&s).expect("the same rig");
    let got = sim.rotor_centre_velocity();
    assert!(
        (got - v).length() < 1e-9 * (1.0 + v.length()),
        "{got:?} vs {v:?}"
    );
    assert!((sim.rotor().angvel().dot(axis) - spin).abs() < 1e-9);
}

/// Puts the ball joint at rotation vector `th` (the top at angle 0).
fn set_bend(sim: &mut RigSim, th: [f64; 3]) {
    let mut s = sim.state();
    s.joints[1] = th.to_vec();
    sim.set_state(&s).expect("the same rig");
}

/// The disc's motion as the impact sees it: normal (outward) and
/// tangential velocity of the centre, spin, slip of the rim point, in the
/// wall frame of normal `n`.
#[derive(Clone, Copy, Debug)]
struct Motion {
    v_n: f64,
    v_t: f64,
    spin: f64,
}

impl Motion {
    fn slip(&self) -> f64 {
        self.v_t + self.spin * R
    }
}

fn rig_motion(sim: &RigSim, n: Vector) -> Motion {
    let v = sim.rotor_centre_velocity();
    let t = Vector::Z.cross(n);
    Motion {
        v_n: v.dot(n),
        v_t: v.dot(t),
        spin: sim.rotor().angvel().z,
    }
}

/// The flat wall: a shell of radius 1000 m (the centripetal load of a 1 m/s
/// slide along it, 1e-3 m/s^2, changes the normal impulse of the slowest
/// impact here by 2e-4).
const FLAT: f64 = 1000.0;

/// The reduced-order model of the free disc: `rom.exact3` with no rod
/// (K_r = K_t = K_tor = 0), the stator held.
fn rom_params(shell_radius: f64, rotor: Rotor) -> RomParams {
    RomParams {
        m: M,
        m_b: rotor.m_b,
        e: rotor.ecc,
        i1: 1e-2,
        i2: I_P,
        i3: i_t(),
        k_r: rotor.k,
        k_t: rotor.k,
        k_tor: rotor.k_tor,
        k_p: K_P,
        shell_diameter: 2.0 * shell_radius,
        rotor_diameter: 2.0 * R,
        rho0: 0.0,
        c_r: 0.0,
        c_t: 0.0,
        c_tor: rotor.c_tor,
        // Read by the tilting models only.
        tilt: Default::default(),
    }
}

fn rom_system(p: RomParams, e: f64, friction: FrictionLaw, omega: f64) -> RomSystem<Cartesian, 4> {
    RomSystem {
        model: Cartesian { p },
        law: ContactLaw {
            k_p: K_P,
            c_p: damping_for_restitution(e, K_P, p.lateral_mass()),
            friction,
        },
        drive: Drive::constant_speed(omega),
        rotor_torque: 0.0,
        clearance: p.clearance(),
        paper_params: (p.i2, p.m, p.rotor_diameter, p.k_t, p.k_tor),
        dof: std::marker::PhantomData,
    }
}

fn rom_run(sys: &RomSystem<Cartesian, 4>, y0: Phase<4>, duration: f64, rate: f64) -> Vec<Sample> {
    let integrator = Integrator {
        method: Method::Dop853 {
            rtol: 1e-11,
            atol: 1e-13,
            max_step: 2e-5,
        },
        locate_events: true,
    };
    let mut m = Memory::default();
    simulate(
        sys,
        y0,
        &integrator,
        Schedule {
            duration,
            sample_rate: rate,
        },
        &mut m,
    )
    .expect("the run");
    m.samples
}

fn rom_motion(s: &Sample) -> Motion {
    Motion {
        v_n: s.rho_dot,
        v_t: s.rho * s.whirl_rate,
        spin: s.alpha_dot,
    }
}

/// The relative error `a / b - 1`, or the absolute one where `b` is 0.
fn rel(a: f64, b: f64) -> f64 {
    if b == 0.0 {
        a
    } else {
        a / b - 1.0
    }
}

mod impact;
mod per_pair;
mod settle;
mod slide;
