use drillsim::contact::*;
use drillsim::params::TABLE_3_3;
use drillsim::record::*;
use drillsim::rom::engine::*;
use drillsim::rom::models::*;
use drillsim::rom::Lagrangian;
use std::marker::PhantomData;
fn main() {
    let mut p = TABLE_3_3.params;
    p.m_b = 0.028;
    let model = TwoSection {
        p,
        variant: TwoSectionVariant::Liao,
    };
    let omega = 55.6 * std::f64::consts::TAU / 60.0;
    for (name, law, drive) in [
        (
            "cons",
            ContactLaw {
                k_p: p.k_p,
                c_p: 0.0,
                friction: FrictionLaw::Switch {
                    mu_s: 0.0,
                    mu_k: 0.0,
                },
            },
            Drive::Torque(0.0),
        ),
        (
            "default",
            ContactLaw {
                k_p: p.k_p,
                c_p: 0.0,
                friction: FrictionLaw::Switch {
                    mu_s: 0.36,
                    mu_k: 0.3,
                },
            },
            Drive::constant_speed(omega),
        ),
    ] {
        let sys = RomSystem {
            model,
            law,
            drive,
            clearance: p.clearance(),
            paper_sign: -1.0,
            paper_params: (p.i2, p.m, p.rotor_diameter, p.k_t, p.k_tor),
            dof: PhantomData,
        };
        let (q, v) = model.from_polar(&drillsim::rom::PolarState {
            rho: p.rho0,
            theta_dot: if name == "cons" { 1.0 } else { omega },
            alpha_dot: if name == "cons" { 1.0 } else { omega },
            ..Default::default()
        });
        let y0 = Phase { q, v };
        let integ = Integrator {
            method: Method::Dop853 {
                rtol: 1e-8,
                atol: 1e-10,
                max_step: 0.0,
            },
            locate_events: true,
        };
        let mut mem = Memory::default();
        let t0 = std::time::Instant::now();
        let (stats, outcome) = simulate(
            &sys,
            y0,
            &integ,
            Schedule {
                duration: 60.0,
                sample_rate: 200.0,
            },
            &mut mem,
        )
        .unwrap();
        let dt = t0.elapsed();
        let e0 = mem.samples[0].energy;
        let e1 = mem.samples.last().unwrap().energy;
        let contact = mem
            .samples
            .iter()
            .filter(|s| s.state != ContactState::Free)
            .count();
        let stick = mem
            .samples
            .iter()
            .filter(|s| s.state == ContactState::Stick)
            .count();
        let rmax = mem.samples.iter().map(|s| s.rho).fold(0.0, f64::max);
        if name == "default" {
            dump(&mem);
        }
        println!("{name}: {:?} {:?} {:?} E0={e0:.9e} E1={e1:.9e} rel={:.3e} contact={contact} stick={stick} rmax={rmax:.5} whirl/theta={:.3}", dt, stats, outcome, (e1-e0)/e0, mem.samples.last().unwrap().whirl / mem.samples.last().unwrap().theta);
    }
}
#[allow(dead_code)]
fn dump(m: &Memory) {
    for s in m.samples.iter().step_by(400) {
        println!(
            "{:.2} rho={:.5} phi={:.3} tw={:.3} st={:?} fn={:.2}",
            s.t,
            s.rho,
            s.phi,
            s.alpha - s.theta,
            s.state,
            s.f_n
        );
    }
}
