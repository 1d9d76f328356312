//! Steps the lab rig a given number of times, for instruction counts
//! (`valgrind --tool=callgrind target/release/examples/rig_steps 8 contact
//! tree 2000`): segments, `free` or `contact` (rotor pushed on the wall with
//! 5 N), `articulated`, `refined`, `tree` or `dense` mass-matrix assembly, steps, and
//! optionally dt.
use drillsim::bench::rapier::step_cost_with;
use rapier3d_f64::prelude::MassMatrixAssembly;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |i: usize, default: &str| args.get(i).cloned().unwrap_or_else(|| default.into());
    let segments: usize = arg(1, "8").parse().expect("segments");
    let contact = arg(2, "contact") == "contact";
    let assembly = match arg(3, "tree").as_str() {
        "dense" => MassMatrixAssembly::Dense,
        "tree" => MassMatrixAssembly::Tree,
        "refined" => MassMatrixAssembly::TreeRefined,
        _ => MassMatrixAssembly::Articulated,
    };
    let steps: usize = arg(4, "2000").parse().expect("steps");
    let dt: f64 = arg(5, "1e-4").parse().expect("dt");
    let per_step = step_cost_with(segments, contact, dt, steps, 1, assembly).per_step;
    println!(
        "N = {segments}, contact {contact}, {assembly:?}, dt {dt:e}: {:.4} ms per step, real-time factor {:.2}",
        per_step * 1e3,
        dt / per_step
    );
}
