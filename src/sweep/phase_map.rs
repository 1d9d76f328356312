//! `phase-map.png` of a sweep: one row per panel (a combination of the
//! axes but the last), one cell per speed, coloured by label
//! (quasi-static: the upper half of a cell is the run-up, the lower the
//! run-down); black cells ran away, grey ones failed. An ensemble's runs
//! at one speed split their cell into stripes sorted by class (a colour's
//! stripes are its share). The legend names only the classes drawn.

use crate::plot::legend::{self, Entry};
use crate::plot::{init_font, io_err, paths, FAMILY};
use crate::scenario::Scenario;
use crate::sweep::figures::{class_of, colour_of, colours, legend_of, panels, tick, x_axis, x_in};
use crate::sweep::grid::{Branch, Grid};
use crate::sweep::PointResult;
use plotters::prelude::*;
use std::path::Path;

/// What `phase-map.png` shows.
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseMapPlan {
    /// The figure's title (names the scenario).
    pub title: String,
    /// The rows' points, top to bottom of the y axis' order.
    pub rows: Vec<String>,
    /// The cells: (row, x, y from, y to, colour).
    pub cells: Vec<(usize, f64, f64, f64, RGBColor)>,
    /// The legend of the classes drawn.
    pub legend: Vec<Entry>,
}

/// The plan of `phase-map.png`.
pub fn phase_map_plan(base: &Scenario, grid: &Grid, results: &[PointResult]) -> PhaseMapPlan {
    let (panels, _, _) = panels(grid, results);
    let cols_of = colours(results);
    let mut drawn: Vec<String> = Vec::new();
    let mut cells = Vec::new();
    let mut rows = Vec::new();
    for (row, (title, rs)) in panels.into_iter().enumerate() {
        rows.push(title);
        // The runs of one cell (an ensemble's members at one speed and
        // branch) split it into stripes, sorted by class: the stripes of a
        // colour are that class's share.
        let mut cell: Vec<((u64, u8), Vec<&PointResult>)> = Vec::new();
        for r in rs {
            let key = (x_in(grid, r).to_bits(), r.branch as u8);
            match cell.iter_mut().find(|(k, _)| *k == key) {
                Some((_, v)) => v.push(r),
                None => cell.push((key, vec![r])),
            }
        }
        for (_, mut members) in cell {
            members.sort_by_key(|r| class_of(r));
            let n = members.len() as f64;
            for (k, r) in members.into_iter().enumerate() {
                let y = row as f64;
                let (ya, yb) = match r.branch {
                    Branch::None => (y + 0.05, y + 0.95),
                    Branch::Up => (y + 0.5, y + 0.95),
                    Branch::Down => (y + 0.05, y + 0.5),
                };
                let h = (yb - ya) / n;
                let (a, b) = (ya + k as f64 * h, ya + (k + 1) as f64 * h);
                cells.push((row, x_in(grid, r), a, b, colour_of(&cols_of, r)));
                let class = class_of(r);
                if !drawn.contains(&class) {
                    drawn.push(class);
                }
            }
        }
    }
    PhaseMapPlan {
        title: format!("{}: phase map", base.name),
        rows,
        cells,
        legend: legend_of(&cols_of, &drawn)
            .into_iter()
            .chain(super::figures::ensemble_entry(grid))
            .collect(),
    }
}

/// `phase-map.png`.
pub fn phase_map(
    dir: &Path,
    base: &Scenario,
    grid: &Grid,
    results: &[PointResult],
) -> std::io::Result<()> {
    init_font();
    let plan = phase_map_plan(base, grid, results);
    let (tmp, target) = paths(dir, "phase-map")?;
    let (xname, x0, x1, step) = x_axis(grid);
    let n = plan.rows.len();
    {
        let lh = legend::height(&plan.legend, 1000);
        let main_h = 60 + 34 * n as u32 + 50;
        let root = BitMapBackend::new(&tmp, (1000, main_h + lh)).into_drawing_area();
        root.fill(&WHITE).map_err(io_err)?;
        let (main, strip) = root.split_vertically(main_h);
        let titles = &plan.rows;
        // Room for the longest row title (about 7 px a character at 12 px).
        let longest = titles.iter().map(|t| t.chars().count()).max().unwrap_or(0);
        let label_w = (longest as u32 * 7 + 16).clamp(170, 480);
        let mut ch = ChartBuilder::on(&main)
            .caption(&plan.title, (FAMILY, 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(label_w)
            .build_cartesian_2d(x0..x1, 0.0..n as f64)
            .map_err(io_err)?;
        ch.configure_mesh()
            .x_desc(xname.as_str())
            .x_labels(10)
            .x_label_formatter(&|x: &f64| tick(*x, x1 - x0))
            .y_labels(n.max(1) * 2 + 1)
            .y_label_formatter(&|y: &f64| {
                let f = y - y.floor();
                if (f - 0.5).abs() < 1e-6 {
                    titles.get(*y as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            })
            .disable_y_mesh()
            .label_style((FAMILY, 12))
            .draw()
            .map_err(io_err)?;
        let xs = cell_centres(&plan.cells);
        ch.draw_series(plan.cells.iter().map(|&(_, x, ya, yb, c)| {
            let (l, r) = cell_span(&xs, x, step);
            Rectangle::new([(l, ya), (r, yb)], c.filled())
        }))
        .map_err(io_err)?;
        legend::draw(&strip, &plan.legend)?;
        root.present().map_err(|e| crate::plot::written(&tmp, e))?;
    }
    tmp.commit(&target)
}

/// The cells' distinct x positions, sorted.
fn cell_centres(cells: &[(usize, f64, f64, f64, RGBColor)]) -> Vec<f64> {
    let mut xs: Vec<f64> = cells.iter().map(|c| c.1).collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    xs
}

/// A cell's extent at `x`: 90 % of the way to the midpoints with its
/// neighbours (half a `step` at the ends), so that an uneven speed grid (the
/// experiment's speeds) draws cells that neither overlap nor leave gaps.
fn cell_span(xs: &[f64], x: f64, step: f64) -> (f64, f64) {
    let k = xs.partition_point(|&v| v < x);
    let left = if k > 0 { x - xs[k - 1] } else { step };
    let right = xs.get(k + 1).map_or(step, |&v| v - x);
    (x - 0.45 * left, x + 0.45 * right)
}
