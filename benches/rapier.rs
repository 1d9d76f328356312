//! `cargo bench --bench rapier`: the multibody rig's cost per step and its
//! impact accuracy (same as `drillsim bench --engine rapier`).
fn main() {
    let (costs, impacts) = drillsim::rapier::bench::suite(3);
    print!("{}", drillsim::rapier::bench::report(&costs, &impacts));
    let acc: Vec<_> = [1e-4, 2e-4]
        .iter()
        .map(|&dt| drillsim::rapier::bench::accuracy(dt))
        .collect();
    print!("{}", drillsim::rapier::bench::accuracy_report(&acc));
}
