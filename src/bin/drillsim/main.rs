//! The `drillsim` command line: the definitions ([`args`]) and the dispatch
//! onto the library. Errors are reported once, in `main`, with the exit code
//! of their class ([`drillsim::exit::Exit`], listed in `--help`).

mod args;
mod help;
mod judge_args;

use args::{Cli, Command};
use drillsim::cli::{self, Failure};
use drillsim::run::RunOptions;
use std::process::ExitCode;

fn main() -> ExitCode {
    match try_main(help::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            if !f.msg.is_empty() {
                eprintln!("error: {}", f.msg);
            }
            ExitCode::from(f.exit.code())
        }
    }
}

fn try_main(args: Cli) -> Result<(), Failure> {
    let q = args.quiet;
    match args.command {
        Command::Check { scenario, quiet } => cli::check(&scenario, args.allow_large, quiet),
        Command::Run {
            scenarios,
            out,
            json,
            plots,
            rerun,
            frame_rate,
        } => {
            let opts = RunOptions {
                plots,
                frame_rate,
                json,
                quiet: q,
                allow_large: args.allow_large,
            };
            cli::run(&scenarios, out.as_deref(), rerun.as_ref(), opts)
        }
        Command::Sweep {
            scenario,
            out,
            threads,
            shard,
        } => cli::sweep(&scenario, out, threads, shard, q, args.allow_large),
        Command::Merge { dirs, out } => cli::merge(&dirs, out),
        Command::Eigen {
            scenario,
            contact,
            json,
        } => cli::eigen(&scenario, contact, json),
        Command::Model {
            rig,
            out,
            provenance,
        } => cli::model(rig.as_deref(), out.as_deref(), provenance),
        Command::Validate { suite, out, fast } => cli::validate(&suite, &out, fast, q),
        Command::Reduce {
            urdf,
            out,
            model,
            speed_rpm,
            pair,
        } => cli::reduce(&urdf, out.as_deref(), &model, speed_rpm, &pair, q),
        Command::Bench {
            reps,
            engine,
            grid,
            threads,
            against,
        } => {
            let mujoco = against.is_some();
            cli::bench(reps, &engine, grid.as_deref(), threads, mujoco, q)
        }
        Command::Calibrate { spec, out, threads } => cli::calibrate(&spec, out, threads, q),
        Command::Judge(a) => {
            let opts = drillsim::judge::Options {
                pair: a.pair,
                imbalance_g: a.imbalance_g,
            };
            cli::judge(&a.sweep_dir, &a.observations, a.out, &opts)
        }
        Command::Continue {
            scenario,
            param,
            to,
            out,
            max_points,
            ds_max,
            sweep,
            param2,
            to2,
        } => cli::continuation(
            &scenario,
            &param,
            to,
            out,
            max_points,
            ds_max,
            sweep.as_deref(),
            param2.as_deref().zip(to2),
            q,
        ),
    }
}
