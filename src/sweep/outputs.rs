//! The outputs of a finished sweep, written from the point files in grid order
//! (so they are the same whatever the threads, shards or interruptions):
//!
//! - `runs.csv`: one row per grid point: `index, chain, branch`, the axis
//!   values (one column per axis key), `status, started_from, label`, the
//!   [`Metrics`](crate::analysis::Metrics) (SI units, frequencies in Hz),
//!   `rolling_peak_hz = d/(D-d) * spin_hz` (the backward-whirl frequency of
//!   Eq. 2.1, to compare with `normal_peak_hz`), `steps, diverged_at, error`;
//! - `poincare.csv`: `index, branch`, the axis values, `t, rho`: the
//!   once-per-revolution dots of every completed run;
//! - `shares.csv` (a sweep with `ensemble` axes): each phase's share of every
//!   ensemble (see [`crate::sweep::shares`]);
//! - `sweep.json`: counts (completed, diverged, failed), labels, the axes, the
//!   clearance, total integrator steps and run wall time;
//! - `characteristic.png`, `extremes.png`, `phase-map.png` (see [`crate::sweep::figures`]).

use super::grid::Grid;
use super::{PointResult, Status};
use crate::scenario::Scenario;
use crate::sink::csv::csv_field;
use crate::sink::write_atomic;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

fn opt(x: Option<f64>) -> String {
    x.map(|v| v.to_string()).unwrap_or_default()
}

/// The text of `runs.csv`.
pub fn runs_csv(base: &Scenario, grid: &Grid, results: &[PointResult]) -> String {
    let ratio = base.params.backward_whirl_ratio();
    let mut s = String::from("index,chain,branch");
    for a in &grid.spec.axes {
        s.push(',');
        s.push_str(&csv_field(&a.key));
    }
    s.push_str(",status,started_from,label,rho_max,rho_min,rho_mean,contact_fraction,stick_fraction,impacts,whirl_direction,whirl_over_drive,whirl_over_spin,normal_peak_hz,normal_peak2_hz,tangential_peak_hz,drive_hz,spin_hz,rolling_peak_hz,steps,diverged_at,error\n");
    for r in results {
        let _ = write!(s, "{},{},{}", r.index, r.chain, r.branch.name());
        for v in &r.values {
            s.push(',');
            s.push_str(&csv_field(&v.to_string()));
        }
        let _ = write!(s, ",{},{}", r.status.name(), r.started_from);
        match &r.metrics {
            Some(m) => {
                let _ = write!(
                    s,
                    ",{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                    m.label,
                    m.rho_max,
                    m.rho_min,
                    m.rho_mean,
                    m.contact_fraction,
                    m.stick_fraction,
                    m.impacts,
                    m.whirl_direction,
                    m.whirl_over_drive,
                    m.whirl_over_spin,
                    m.normal_peak_hz,
                    m.normal_peak2_hz,
                    m.tangential_peak_hz,
                    m.drive_hz,
                    m.spin_hz,
                    ratio * m.spin_hz
                );
            }
            None => s.push_str(",,,,,,,,,,,,,,,,"),
        }
        let _ = writeln!(
            s,
            ",{},{},{}",
            r.steps,
            opt(r.diverged_at),
            csv_field(&r.error)
        );
    }
    s
}

/// The text of `poincare.csv`.
pub fn poincare_csv(grid: &Grid, results: &[PointResult]) -> String {
    let mut s = String::from("index,branch");
    for a in &grid.spec.axes {
        s.push(',');
        s.push_str(&csv_field(&a.key));
    }
    s.push_str(",t,rho\n");
    for r in results {
        let mut head = format!("{},{}", r.index, r.branch.name());
        for v in &r.values {
            head.push(',');
            head.push_str(&csv_field(&v.to_string()));
        }
        for d in &r.dots {
            let _ = writeln!(s, "{head},{},{}", d.t, d.rho);
        }
    }
    s
}

/// The content of `sweep.json`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SweepSummary<'a> {
    /// Scenario name.
    pub scenario: &'a str,
    /// Source file.
    pub source: &'a str,
    /// Hash of the scenario text.
    pub scenario_hash: String,
    /// Model.
    pub model: &'static str,
    /// Mode and axes.
    pub sweep: &'a crate::scenario::SweepSpec,
    /// Radial clearance \[m\].
    pub clearance: f64,
    /// Grid points.
    pub points: usize,
    /// Completed runs.
    pub completed: usize,
    /// Runs that diverged (ran away).
    pub diverged: usize,
    /// Runs that failed.
    pub failed: usize,
    /// Completed runs per label.
    pub labels: BTreeMap<String, usize>,
    /// Integrator steps, all runs.
    pub steps: u64,
    /// Wall time of the runs, summed over threads \[s\].
    pub run_wall_time: f64,
    /// drillsim version.
    pub drillsim_version: &'static str,
}

/// Writes every output of a finished sweep into `dir`.
pub fn write(
    dir: &Path,
    base: &Scenario,
    grid: &Grid,
    results: &[PointResult],
) -> std::io::Result<()> {
    write_atomic(
        &dir.join("runs.csv"),
        runs_csv(base, grid, results).as_bytes(),
    )?;
    write_atomic(
        &dir.join("poincare.csv"),
        poincare_csv(grid, results).as_bytes(),
    )?;
    if let Some(text) = super::shares::shares_csv(grid, results) {
        write_atomic(&dir.join("shares.csv"), text.as_bytes())?;
    }
    let count = |s: Status| results.iter().filter(|r| r.status == s).count();
    let mut labels = BTreeMap::new();
    for m in results.iter().filter_map(|r| r.metrics.as_ref()) {
        *labels.entry(m.label.clone()).or_insert(0) += 1;
    }
    let summary = SweepSummary {
        scenario: &base.name,
        source: &base.source,
        scenario_hash: base.hash(),
        model: base.model.name(),
        sweep: &grid.spec,
        clearance: base.params.clearance(),
        points: results.len(),
        completed: count(Status::Completed),
        diverged: count(Status::Diverged),
        failed: count(Status::Failed),
        labels,
        steps: results.iter().map(|r| r.steps).sum(),
        run_wall_time: results.iter().map(|r| r.wall_time).sum(),
        drillsim_version: env!("CARGO_PKG_VERSION"),
    };
    let json = serde_json::to_vec_pretty(&summary).map_err(std::io::Error::other)?;
    write_atomic(&dir.join("sweep.json"), &json)?;
    crate::sweep::figures::all(dir, base, grid, results)?;
    crate::sweep::phase_map::phase_map(dir, base, grid, results)
}
