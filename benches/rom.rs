//! `cargo bench`: the reduced-order model benchmarks (same as `drillsim bench`).
fn main() {
    // cargo passes `--bench`; any other argument is a filter we do not need.
    for r in drillsim::bench::rom_suite(7) {
        println!(
            "{:<62} median {:>9.3} ms  min {:>9.3} ms  ({} reps, {} steps, {} evaluations)",
            r.name,
            r.median * 1e3,
            r.min * 1e3,
            r.reps,
            r.steps,
            r.evaluations
        );
    }
    let c = drillsim::bench::continuation::continuation_suite(3, 200);
    print!("{}", drillsim::bench::continuation::line(&c));
}
