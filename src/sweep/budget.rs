//! A sweep's output estimate: each point as a run held in memory
//! ([`crate::scenario::budget`]), its largest point and the whole grid.

use crate::scenario::budget::{self, count, estimate, limit, Estimate, MAX_GRID_SAMPLES};
use crate::scenario::{Scenario, ScenarioError};
use crate::sweep::grid::Grid;

/// A sweep's estimate: its largest point and the whole grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridEstimate {
    /// The point with the most samples (its index and estimate).
    pub largest: (usize, Estimate),
    /// Samples over all points.
    pub samples: f64,
    /// Fixed steps over all points, if every point has a fixed step.
    pub steps: Option<f64>,
}

/// The estimate of a grid, each point run in memory (as a sweep runs it).
pub fn estimate_grid(grid: &Grid) -> Option<GridEstimate> {
    let mut largest: Option<(usize, Estimate)> = None;
    let (mut samples, mut steps) = (0.0, Some(0.0));
    for p in &grid.points {
        let e = estimate(&p.scenario, p.scenario.frame_rate, false, true);
        samples += e.samples;
        steps = steps.zip(e.steps).map(|(a, b)| a + b);
        if largest.is_none_or(|(_, l)| e.samples > l.samples) {
            largest = Some((p.index, e));
        }
    }
    Some(GridEstimate {
        largest: largest?,
        samples,
        steps,
    })
}

/// Refuses a grid whose largest point or whole is above the limits.
pub fn check_grid(base: &Scenario, grid: &Grid, g: &GridEstimate) -> Result<(), ScenarioError> {
    let (i, e) = g.largest;
    budget::check(&grid.points[i].scenario, &e, &format!("grid point {i}")).map_err(
        |mut err| {
            err.key = format!("sweep ({})", err.key);
            err
        },
    )?;
    if g.samples > MAX_GRID_SAMPLES {
        return Err(budget::refuse(
            base,
            "sweep",
            format!("{} points", grid.points.len()),
            format!(
                "the grid would take {} samples in all, above the limit of {}",
                count(g.samples),
                limit(MAX_GRID_SAMPLES)
            ),
        ));
    }
    Ok(())
}

/// The `check` line of a grid.
pub fn describe_grid(g: &GridEstimate, points: usize) -> String {
    let mut s = format!(
        "{} samples over {points} points; the largest point (index {}): {}",
        count(g.samples),
        g.largest.0,
        budget::describe(&g.largest.1)
    );
    if let Some(n) = g.steps {
        s += &format!("; {} fixed steps in all", count(n));
    }
    s
}
