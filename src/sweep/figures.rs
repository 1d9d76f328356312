//! Figures of a sweep:
//!
//! - `characteristic.png`: the characteristic diagram (Figs. 4.1a, 4.3, 4.6-4.8):
//!   the once-per-revolution dots of rho against the last axis (the drive
//!   speed), one panel per combination of the other axes (columns: the first
//!   of them, e.g. mu; rows: the rest, e.g. m_b; an ensemble's runs share
//!   their panel, whose title says how many), coloured by the run's
//!   phase label, the clearance as a dashed line; a quasi-static run-down is
//!   drawn with crosses, the run-up with dots; a run without dots (it
//!   diverged or failed) is a large cross at the top of the axis;
//! - `extremes.png`: max and min of rho against the speed, the band between
//!   them filled, the speeds with contact shaded grey (Fig. 4.2a); the band
//!   breaks at a speed without a result (diverged or failed: shaded in its
//!   own colour, in the legend);
//! - `phase-map.png`: in [`crate::sweep::phase_map`], from the helpers here.
//!
//! Each figure is planned first ([`CharacteristicPlan`], [`ExtremesPlan`],
//! `PhaseMapPlan`: the title with the scenario's name, the panels with
//! their points, what is drawn in each, the legend of what is drawn) and
//! rendered from its plan.

use crate::plot::legend::{self, Entry};
use crate::plot::{init_font, io_err, label_colour, paths, title_size, FAMILY};
use crate::scenario::{AxisValue, Scenario};
use crate::sweep::grid::{Branch, Grid};
use crate::sweep::{PointResult, Status};
use plotters::prelude::*;
use std::path::Path;

pub(crate) fn x_of(v: &AxisValue, k: usize) -> f64 {
    match v {
        AxisValue::Number(x) => *x,
        AxisValue::Text(_) => k as f64,
    }
}

/// A tick label with as many decimals as the axis span needs.
pub(crate) fn tick(x: f64, span: f64) -> String {
    let decimals = if span >= 20.0 {
        0
    } else {
        (2.0 - span.log10().floor()).clamp(0.0, 6.0) as usize
    };
    format!("{x:.decimals$}")
}

/// Members of each panel's ensemble: the product of the ensemble axes'
/// lengths (1 without ensemble axes).
fn ensemble_members(grid: &Grid) -> usize {
    let ensemble = &grid.spec.ensemble;
    grid.spec
        .axes
        .iter()
        .filter(|a| ensemble.contains(&a.key))
        .map(|a| a.values.len())
        .product()
}

/// The legend's line for a sweep with ensemble axes: how many runs share
/// each speed of a panel and which axes perturb them (the panel titles say
/// only how many, to stay short).
pub(crate) fn ensemble_entry(grid: &Grid) -> Option<Entry> {
    let ensemble = &grid.spec.ensemble;
    if ensemble.is_empty() {
        return None;
    }
    let members = ensemble_members(grid);
    let over: Vec<&str> = ensemble.iter().map(|k| short(k)).collect();
    Some(Entry::new(
        format!(
            "an ensemble of {members} runs per speed over {}",
            over.join(" x ")
        ),
        WHITE,
    ))
}

fn short(key: &str) -> &str {
    key.rsplit('.').next().unwrap_or(key)
}

/// The panels: for each combination of the non-last axes, its title and the
/// results in it; plus the layout (rows, cols). The ensemble axes make no
/// panels of their own: an ensemble's runs share their panel (its title
/// says how many; [`ensemble_entry`] says over what, in the legend).
pub(crate) type Panels<'a> = (Vec<(String, Vec<&'a PointResult>)>, usize, usize);

pub(crate) fn panels<'a>(grid: &Grid, results: &'a [PointResult]) -> Panels<'a> {
    let axes = &grid.spec.axes;
    let ensemble = &grid.spec.ensemble;
    // The panels' axes: the other non-ensemble axes (the last is the x axis).
    let last = axes.len() - 1;
    let kept: Vec<usize> = grid
        .spec
        .non_ensemble_axes()
        .into_iter()
        .filter(|&i| i != last)
        .collect();
    let mut out: Vec<(Vec<AxisValue>, Vec<&PointResult>)> = Vec::new();
    for r in results {
        let key: Vec<AxisValue> = kept.iter().map(|&i| r.values[i].clone()).collect();
        match out.iter_mut().find(|(k, _)| *k == key) {
            Some((_, v)) => v.push(r),
            None => out.push((key, vec![r])),
        }
    }
    let members = ensemble_members(grid);
    let suffix = if ensemble.is_empty() {
        String::new()
    } else {
        format!("{members} runs per speed")
    };
    let cols = kept.first().map_or(1, |&i| axes[i].values.len());
    let n = out.len().max(1);
    let rows = n.div_ceil(cols);
    // Grid order varies the last axes fastest; lay out column = first axis.
    let per_col = n / cols.max(1);
    let mut laid: Vec<(String, Vec<&PointResult>)> = Vec::with_capacity(n);
    for row in 0..rows {
        for col in 0..cols {
            let i = col * per_col + row;
            if let Some((k, v)) = out.get(i) {
                let mut parts: Vec<String> = kept
                    .iter()
                    .zip(k)
                    .map(|(&a, v)| format!("{} = {v}", short(&axes[a].key)))
                    .collect();
                if !suffix.is_empty() {
                    parts.push(suffix.clone());
                }
                laid.push((parts.join(", "), v.clone()));
            }
        }
    }
    (laid, rows, cols)
}

pub(crate) fn x_axis(grid: &Grid) -> (String, f64, f64, f64) {
    let a = grid.spec.axes.last().expect("an axis");
    let xs: Vec<f64> = a
        .values
        .iter()
        .enumerate()
        .map(|(k, v)| x_of(v, k))
        .collect();
    let lo = xs.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let step = if xs.len() > 1 {
        (hi - lo) / (xs.len() - 1) as f64
    } else {
        1.0
    };
    let name = if a.key == crate::scenario::SPEED_KEY {
        "drive speed [rpm]".to_string()
    } else {
        a.key.clone()
    };
    let pad = 0.5 * step.max(1e-12);
    (name, lo - pad, hi + pad, step)
}

/// The colour of runs that diverged (ran away).
pub const DIVERGED: RGBColor = RGBColor(0, 0, 0);
/// The colour of runs that failed.
pub const FAILED: RGBColor = RGBColor(160, 160, 160);
/// The shading of speeds with contact in `extremes.png`.
pub const CONTACT_SHADE: RGBColor = RGBColor(220, 220, 220);
/// The shading of speeds that diverged in `extremes.png`.
pub const DIVERGED_SHADE: RGBColor = RGBColor(250, 200, 200);
/// The shading of speeds that failed in `extremes.png`.
pub const FAILED_SHADE: RGBColor = RGBColor(235, 225, 160);
const BAND: RGBColor = RGBColor(31, 119, 180);

/// The labels in order of first appearance, with their colours (every
/// completed run's, so a label has one colour in all figures of a sweep).
pub(crate) fn colours(results: &[PointResult]) -> Vec<(String, RGBColor)> {
    let mut out: Vec<(String, RGBColor)> = Vec::new();
    let mut mixes = 0;
    for m in results.iter().filter_map(|r| r.metrics.as_ref()) {
        if !out.iter().any(|(l, _)| *l == m.label) {
            let c = label_colour(&m.label, mixes);
            if m.label.contains('+') {
                mixes += 1;
            }
            out.push((m.label.clone(), c));
        }
    }
    out
}

pub(crate) fn colour_of(colours: &[(String, RGBColor)], r: &PointResult) -> RGBColor {
    match (&r.metrics, r.status) {
        (Some(m), _) => colours
            .iter()
            .find(|(l, _)| *l == m.label)
            .map(|(_, c)| *c)
            .unwrap_or(BLACK),
        (None, Status::Diverged) => DIVERGED,
        _ => FAILED,
    }
}

/// The class a run is drawn as: its label, `diverged` or `failed`.
pub(crate) fn class_of(r: &PointResult) -> String {
    match (&r.metrics, r.status) {
        (Some(m), _) => m.label.clone(),
        (None, Status::Diverged) => "diverged".into(),
        _ => "failed".into(),
    }
}

/// The legend of the classes in `drawn` (labels, `diverged`, `failed`),
/// in the order of `colours` then diverged, failed.
pub(crate) fn legend_of(colours: &[(String, RGBColor)], drawn: &[String]) -> Vec<Entry> {
    let mut out: Vec<Entry> = colours
        .iter()
        .filter(|(l, _)| drawn.contains(l))
        .map(|(l, c)| Entry::new(l.clone(), *c))
        .collect();
    for (name, c) in [("diverged", DIVERGED), ("failed", FAILED)] {
        if drawn.iter().any(|d| d == name) {
            out.push(Entry::new(name, c));
        }
    }
    out
}

/// Pixel size of one panel: larger when a figure has a single row or column.
fn cell_size(rows: usize, cols: usize) -> (u32, u32) {
    (
        if cols == 1 { 720 } else { 420 },
        if rows == 1 { 400 } else { 300 },
    )
}

/// Height of the title strip above the panels \[px\].
const TITLE_H: u32 = 34;

/// Draws `characteristic.png` and `extremes.png` of a finished sweep into
/// `dir` (`phase-map.png`: [`crate::sweep::phase_map`]).
pub fn all(
    dir: &Path,
    base: &Scenario,
    grid: &Grid,
    results: &[PointResult],
) -> std::io::Result<()> {
    init_font();
    characteristic(dir, base, grid, results)?;
    extremes(dir, base, grid, results)
}

/// The x position of a run in its panel (the value of the last axis).
pub(crate) fn x_in(grid: &Grid, r: &PointResult) -> f64 {
    let last = grid.spec.axes.len() - 1;
    let k = grid.spec.axes[last]
        .values
        .iter()
        .position(|v| *v == r.values[last])
        .unwrap_or(0);
    x_of(&r.values[last], k)
}

/// How a run's dots are drawn in the characteristic diagram.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// A dot: an independent run or a quasi-static run-up.
    Dot,
    /// A small cross: a quasi-static run-down.
    Cross,
}

/// One panel of the characteristic diagram.
#[derive(Debug, Clone, PartialEq)]
pub struct CharacteristicPanel {
    /// The point of the panel (`mu = 0.1, m_b = 0.01`; empty with one axis).
    pub title: String,
    /// The once-per-revolution dots: (x, rho \[mm\] clipped to the axis,
    /// colour, marker).
    pub dots: Vec<(f64, f64, RGBColor, Marker)>,
    /// Runs without dots (diverged, failed): a large cross at the top of
    /// the axis, (x, y, colour).
    pub marks: Vec<(f64, f64, RGBColor)>,
}

/// What `characteristic.png` shows.
#[derive(Debug, Clone, PartialEq)]
pub struct CharacteristicPlan {
    /// The figure's title (names the scenario).
    pub title: String,
    /// The x axis label.
    pub x_label: String,
    /// The x axis range.
    pub x: (f64, f64),
    /// The rho axis range \[mm\].
    pub y: (f64, f64),
    /// The clearance \[mm\] (a dashed line).
    pub clearance: f64,
    /// The panels, row by row.
    pub panels: Vec<CharacteristicPanel>,
    /// (rows, columns).
    pub layout: (usize, usize),
    /// The legend: the classes drawn, then the markers' key if quasi-static.
    pub legend: Vec<Entry>,
}

/// The plan of `characteristic.png`.
pub fn characteristic_plan(
    base: &Scenario,
    grid: &Grid,
    results: &[PointResult],
) -> CharacteristicPlan {
    let (panels, rows, cols) = panels(grid, results);
    let (x_label, x0, x1, step) = x_axis(grid);
    let delta = base.params.clearance() * 1e3;
    let top = results
        .iter()
        .flat_map(|r| r.dots.iter().map(|d| d.rho * 1e3))
        .fold(1.15 * delta, f64::max)
        .min(2.0 * delta);
    let cols_of = colours(results);
    let mut drawn: Vec<String> = Vec::new();
    let mut out = Vec::new();
    for (title, rs) in panels {
        let mut p = CharacteristicPanel {
            title,
            dots: Vec::new(),
            marks: Vec::new(),
        };
        for r in rs {
            // Run-up and run-down side by side (a fifth of a step
            // apart), so that hysteresis shows where both sit at one rho.
            let shift = match r.branch {
                Branch::None => 0.0,
                Branch::Up => -0.1 * step,
                Branch::Down => 0.1 * step,
            };
            let x = x_in(grid, r) + shift;
            let c = colour_of(&cols_of, r);
            let marker = if r.branch == Branch::Down {
                Marker::Cross
            } else {
                Marker::Dot
            };
            if r.dots.is_empty() && r.metrics.is_none() {
                p.marks.push((x, 0.96 * top, c));
            } else {
                p.dots.extend(
                    r.dots
                        .iter()
                        .map(|d| (x, (d.rho * 1e3).min(top), c, marker)),
                );
            }
            let class = class_of(r);
            if (!r.dots.is_empty() || r.metrics.is_none()) && !drawn.contains(&class) {
                drawn.push(class);
            }
        }
        out.push(p);
    }
    let mut legend = legend_of(&cols_of, &drawn);
    legend.extend(ensemble_entry(grid));
    if results.iter().any(|r| r.branch == Branch::Down) {
        legend.push(Entry::new("dots: run-up, crosses: run-down", WHITE));
    }
    CharacteristicPlan {
        title: format!(
            "{}: characteristic diagram (rho once per revolution)",
            base.name
        ),
        x_label,
        x: (x0, x1),
        y: (0.0, top),
        clearance: delta,
        panels: out,
        layout: (rows, cols),
        legend,
    }
}

/// The title strip, the panels' cells and the legend strip of a sweep
/// figure of `layout` panels with `legend` below.
type Areas<'a> = (
    DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>,
    Vec<DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>>,
    DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>,
);

fn areas<'a>(
    tmp: &'a Path,
    title: &str,
    layout: (usize, usize),
    legend: &[Entry],
) -> std::io::Result<Areas<'a>> {
    let (rows, cols) = layout;
    let (cw, chh) = cell_size(rows, cols);
    let (w, main_h) = (cw * cols as u32, chh * rows as u32);
    let lh = legend::height(legend, w);
    let root = BitMapBackend::new(tmp, (w, TITLE_H + main_h + lh)).into_drawing_area();
    root.fill(&WHITE).map_err(io_err)?;
    let (head, rest) = root.split_vertically(TITLE_H);
    head.draw(&Text::new(
        title.to_string(),
        (10, 8),
        (FAMILY, title_size(&head, title, w)),
    ))
    .map_err(io_err)?;
    let (main, strip) = rest.split_vertically(main_h);
    let cells = main.split_evenly((rows, cols));
    Ok((root, cells, strip))
}

/// `characteristic.png`.
pub fn characteristic(
    dir: &Path,
    base: &Scenario,
    grid: &Grid,
    results: &[PointResult],
) -> std::io::Result<()> {
    init_font();
    let plan = characteristic_plan(base, grid, results);
    let (tmp, target) = paths(dir, "characteristic")?;
    let (x0, x1) = plan.x;
    {
        let (root, cells, strip) = areas(&tmp, &plan.title, plan.layout, &plan.legend)?;
        for (p, area) in plan.panels.iter().zip(cells.iter()) {
            let mut b = ChartBuilder::on(area);
            if !p.title.is_empty() {
                b.caption(&p.title, (FAMILY, 16));
            }
            let mut ch = b
                .margin(8)
                .x_label_area_size(36)
                .y_label_area_size(48)
                .build_cartesian_2d(x0..x1, plan.y.0..plan.y.1)
                .map_err(io_err)?;
            ch.configure_mesh()
                .x_desc(plan.x_label.as_str())
                .x_labels(10)
                .x_label_formatter(&|x: &f64| tick(*x, x1 - x0))
                .y_desc("rho [mm]")
                .label_style((FAMILY, 12))
                .draw()
                .map_err(io_err)?;
            ch.draw_series(DashedLineSeries::new(
                vec![(x0, plan.clearance), (x1, plan.clearance)],
                6,
                4,
                BLACK.stroke_width(1),
            ))
            .map_err(io_err)?;
            for &(x, y, c, m) in &p.dots {
                match m {
                    Marker::Cross => {
                        ch.draw_series(std::iter::once(Cross::new((x, y), 3, c.stroke_width(1))))
                    }
                    Marker::Dot => {
                        ch.draw_series(std::iter::once(Circle::new((x, y), 2, c.filled())))
                    }
                }
                .map_err(io_err)?;
            }
            ch.draw_series(
                p.marks
                    .iter()
                    .map(|&(x, y, c)| Cross::new((x, y), 7, c.stroke_width(3))),
            )
            .map_err(io_err)?;
        }
        legend::draw(&strip, &plan.legend)?;
        root.present().map_err(|e| crate::plot::written(&tmp, e))?;
    }
    tmp.commit(&target)
}

/// One panel of `extremes.png`.
#[derive(Debug, Clone, PartialEq)]
pub struct ExtremesPanel {
    /// The point of the panel.
    pub title: String,
    /// The band, in pieces of consecutive speeds with a result: (x, rho min,
    /// rho max) \[mm\]; a speed without one (diverged, failed) breaks it.
    pub bands: Vec<Vec<(f64, f64, f64)>>,
    /// Shaded speeds: (x, colour): contact, diverged, failed.
    pub shades: Vec<(f64, RGBColor)>,
}

/// What `extremes.png` shows.
#[derive(Debug, Clone, PartialEq)]
pub struct ExtremesPlan {
    /// The figure's title (names the scenario).
    pub title: String,
    /// The x axis label.
    pub x_label: String,
    /// The x axis range.
    pub x: (f64, f64),
    /// The half width of a shaded speed (half a grid step).
    pub half_step: f64,
    /// The rho axis range \[mm\].
    pub y: (f64, f64),
    /// The clearance \[mm\].
    pub clearance: f64,
    /// The panels, row by row.
    pub panels: Vec<ExtremesPanel>,
    /// (rows, columns).
    pub layout: (usize, usize),
    /// The legend: the band, the shadings drawn, the clearance.
    pub legend: Vec<Entry>,
}

/// The plan of `extremes.png` (only the run-up, or independent runs, make
/// the band).
pub fn extremes_plan(base: &Scenario, grid: &Grid, results: &[PointResult]) -> ExtremesPlan {
    let (panels, rows, cols) = panels(grid, results);
    let (x_label, x0, x1, step) = x_axis(grid);
    let delta = base.params.clearance() * 1e3;
    let top = results
        .iter()
        .filter_map(|r| r.metrics.as_ref().map(|m| m.rho_max * 1e3))
        .fold(1.15 * delta, f64::max)
        .min(2.0 * delta);
    let mut out = Vec::new();
    for (title, rs) in panels {
        let mut runs: Vec<&PointResult> = rs
            .into_iter()
            .filter(|r| r.branch != Branch::Down)
            .collect();
        runs.sort_by(|a, b| x_in(grid, a).total_cmp(&x_in(grid, b)));
        let mut p = ExtremesPanel {
            title,
            bands: Vec::new(),
            shades: Vec::new(),
        };
        let mut piece: Vec<(f64, f64, f64)> = Vec::new();
        for r in runs {
            let x = x_in(grid, r);
            match &r.metrics {
                Some(m) => {
                    piece.push((x, (m.rho_min * 1e3).min(top), (m.rho_max * 1e3).min(top)));
                    if m.contact_fraction > 0.0 {
                        p.shades.push((x, CONTACT_SHADE));
                    }
                }
                None => {
                    let shade = if r.status == Status::Diverged {
                        DIVERGED_SHADE
                    } else {
                        FAILED_SHADE
                    };
                    p.shades.push((x, shade));
                    if !piece.is_empty() {
                        p.bands.push(std::mem::take(&mut piece));
                    }
                }
            }
        }
        if !piece.is_empty() {
            p.bands.push(piece);
        }
        out.push(p);
    }
    let shaded = |c: RGBColor| out.iter().any(|p| p.shades.iter().any(|s| s.1 == c));
    let mut legend = vec![Entry::new("rho max / min band", BAND)];
    for (c, name) in [
        (CONTACT_SHADE, "contact"),
        (DIVERGED_SHADE, "diverged (no band)"),
        (FAILED_SHADE, "failed (no band)"),
    ] {
        if shaded(c) {
            legend.push(Entry::new(name, c));
        }
    }
    legend.push(Entry::new("clearance (dashed)", BLACK));
    legend.extend(ensemble_entry(grid));
    ExtremesPlan {
        title: format!("{}: extremes of rho against the drive", base.name),
        x_label,
        x: (x0, x1),
        half_step: 0.5 * step,
        y: (0.0, top),
        clearance: delta,
        panels: out,
        layout: (rows, cols),
        legend,
    }
}

/// `extremes.png`.
pub fn extremes(
    dir: &Path,
    base: &Scenario,
    grid: &Grid,
    results: &[PointResult],
) -> std::io::Result<()> {
    init_font();
    let plan = extremes_plan(base, grid, results);
    let (tmp, target) = paths(dir, "extremes")?;
    let (x0, x1) = plan.x;
    let (y0, top) = plan.y;
    {
        let (root, cells, strip) = areas(&tmp, &plan.title, plan.layout, &plan.legend)?;
        for (p, area) in plan.panels.iter().zip(cells.iter()) {
            let mut b = ChartBuilder::on(area);
            if !p.title.is_empty() {
                b.caption(&p.title, (FAMILY, 16));
            }
            let mut ch = b
                .margin(8)
                .x_label_area_size(36)
                .y_label_area_size(48)
                .build_cartesian_2d(x0..x1, y0..top)
                .map_err(io_err)?;
            ch.configure_mesh()
                .x_desc(plan.x_label.as_str())
                .x_labels(10)
                .x_label_formatter(&|x: &f64| tick(*x, x1 - x0))
                .y_desc("rho max / min [mm]")
                .label_style((FAMILY, 12))
                .draw()
                .map_err(io_err)?;
            let h = plan.half_step;
            ch.draw_series(
                p.shades
                    .iter()
                    .map(|&(x, c)| Rectangle::new([(x - h, y0), (x + h, top)], c.filled())),
            )
            .map_err(io_err)?;
            for band in &p.bands {
                let mut poly: Vec<(f64, f64)> = band.iter().map(|b| (b.0, b.2)).collect();
                poly.extend(band.iter().rev().map(|b| (b.0, b.1)));
                if poly.len() >= 3 {
                    ch.draw_series(std::iter::once(Polygon::new(poly, BAND.mix(0.3).filled())))
                        .map_err(io_err)?;
                }
                ch.draw_series(LineSeries::new(
                    band.iter().map(|b| (b.0, b.2)),
                    BAND.stroke_width(2),
                ))
                .map_err(io_err)?;
                ch.draw_series(LineSeries::new(
                    band.iter().map(|b| (b.0, b.1)),
                    BAND.stroke_width(1),
                ))
                .map_err(io_err)?;
                // A lone speed: its max and min as short bars.
                if band.len() == 1 {
                    let (x, lo, hi) = band[0];
                    for y in [lo, hi] {
                        ch.draw_series(LineSeries::new(
                            [(x - 0.3 * h, y), (x + 0.3 * h, y)],
                            BAND.stroke_width(2),
                        ))
                        .map_err(io_err)?;
                    }
                }
            }
            ch.draw_series(DashedLineSeries::new(
                vec![(x0, plan.clearance), (x1, plan.clearance)],
                6,
                4,
                BLACK.stroke_width(1),
            ))
            .map_err(io_err)?;
        }
        legend::draw(&strip, &plan.legend)?;
        root.present().map_err(|e| crate::plot::written(&tmp, e))?;
    }
    tmp.commit(&target)
}
