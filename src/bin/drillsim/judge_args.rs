//! `drillsim judge`'s arguments, beside [`crate::args`] (its notes and
//! examples in [`crate::help`]). Parsing only parses.

use clap::Args;
use std::path::PathBuf;

/// What `drillsim judge` takes.
#[derive(Args)]
pub struct Judge {
    /// A finished sweep's folder (manifest.json, runs.csv)
    pub sweep_dir: PathBuf,
    /// The observations file (TOML; e.g. docs/observations.toml)
    pub observations: PathBuf,
    /// Output folder [default: out/judge/<sweep name>]
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// The friction pair of a sweep whose scenario names none
    #[arg(long, value_name = "PAIR")]
    pub pair: Option<String>,
    /// The imbalance [g] of a sweep whose scenario gives no rig.m_b
    #[arg(long, value_name = "GRAMS")]
    pub imbalance_g: Option<f64>,
}
