//! `cargo bench --bench rapier`: the multibody rig's cost per step and its
//! impact accuracy (same as `drillsim bench --engine rapier`).
fn main() {
    let (costs, impacts) = drillsim::bench::rapier::suite(3);
    print!("{}", drillsim::bench::rapier::report(&costs, &impacts));
    let acc = drillsim::bench::rapier::accuracy_suite();
    print!("{}", drillsim::bench::rapier::accuracy_report(&acc));
    let c = drillsim::bench::continuation::rig_continuation_suite(3, 20);
    print!("{}", drillsim::bench::continuation::rig_line(&c));
}
