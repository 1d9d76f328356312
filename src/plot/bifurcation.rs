//! `bifurcation.png`: a continuation's branches, the largest rho over the
//! orbit against the parameter, stable solid and unstable dashed, coloured
//! by the phase label, the special points marked and named (`GR1`, `FP1`,
//! ...), the clearance dashed, and, when given, a sweep's runs as grey
//! rings (each run's largest rho).

use crate::plot::legend::{self, Entry};
use crate::plot::{init_font, io_err, label_colour, paths};
use plotters::prelude::*;
use std::path::Path;

/// A piece of a branch drawn in one style.
#[derive(Debug, Clone, PartialEq)]
pub struct Piece {
    /// `(parameter, rho_max [mm])` in order.
    pub points: Vec<(f64, f64)>,
    /// Stable (solid) or not (dashed).
    pub stable: bool,
    /// The phase label (its colour).
    pub label: String,
}

/// What the figure shows.
#[derive(Debug, Clone, PartialEq)]
pub struct BifurcationPlan {
    /// The title (names the scenario).
    pub title: String,
    /// The x axis label.
    pub x_label: String,
    /// The branches in pieces.
    pub pieces: Vec<Piece>,
    /// Special points: `(parameter, rho_max [mm], label)`.
    pub special: Vec<(f64, f64, String)>,
    /// A sweep's runs: `(parameter, rho_max [mm])`.
    pub dots: Vec<(f64, f64)>,
    /// The clearance \[mm\].
    pub clearance: f64,
}

/// Splits a branch `(parameter, rho_max [mm], stable, label)` into pieces of one style.
pub fn pieces(points: &[(f64, f64, bool, String)]) -> Vec<Piece> {
    let mut out: Vec<Piece> = Vec::new();
    for (x, y, stable, label) in points {
        match out.last_mut() {
            Some(p) if p.stable == *stable && p.label == *label => p.points.push((*x, *y)),
            last => {
                // Join the new piece to the previous one's last point.
                let start = last.and_then(|p| p.points.last().copied());
                let mut pts: Vec<(f64, f64)> = start.into_iter().collect();
                pts.push((*x, *y));
                out.push(Piece {
                    points: pts,
                    stable: *stable,
                    label: label.clone(),
                });
            }
        }
    }
    out
}

fn range(xs: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = 0.03 * (hi - lo).max(1e-9);
    (lo - pad, hi + pad)
}

/// Draws `bifurcation.png` into `dir`.
pub fn draw(dir: &Path, plan: &BifurcationPlan) -> std::io::Result<()> {
    init_font();
    let (tmp, target) = paths(dir, "bifurcation")?;
    let all_x = plan
        .pieces
        .iter()
        .flat_map(|p| p.points.iter().map(|q| q.0))
        .chain(plan.dots.iter().map(|d| d.0));
    let (x0, x1) = range(all_x);
    // The y range: the branches, the dots and the clearance, padded (a
    // branch on the wall varies by micrometres in 19.5 mm: the range is
    // the data's, not from zero).
    let (y0, y1) = range(
        plan.pieces
            .iter()
            .flat_map(|p| p.points.iter().map(|q| q.1))
            .chain(plan.dots.iter().map(|d| d.1))
            .chain(std::iter::once(plan.clearance)),
    );
    let (y0, y1) = (y0 - 0.05 * (y1 - y0), y1 + 0.05 * (y1 - y0));
    let mut labels: Vec<String> = Vec::new();
    for p in &plan.pieces {
        if !labels.contains(&p.label) {
            labels.push(p.label.clone());
        }
    }
    let mut entries: Vec<Entry> = labels
        .iter()
        .map(|l| Entry::new(l.as_str(), label_colour(l, 0)))
        .collect();
    entries.push(Entry::new("solid: stable, dashed: unstable", WHITE));
    if !plan.dots.is_empty() {
        entries.push(Entry::new(
            "grey rings: the sweep's runs (rho max of each)",
            RGBColor(110, 110, 110),
        ));
    }
    {
        let (w, h) = (1100u32, 700u32);
        let lh = legend::height(&entries, w);
        let root = BitMapBackend::new(&tmp, (w, h + lh)).into_drawing_area();
        root.fill(&WHITE).map_err(io_err)?;
        let (main, strip) = root.split_vertically(h);
        let mut ch = ChartBuilder::on(&main)
            .caption(&plan.title, (crate::plot::FAMILY, 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(56)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(io_err)?;
        ch.configure_mesh()
            .x_desc(plan.x_label.as_str())
            .y_desc("rho max over the orbit [mm]")
            .label_style((crate::plot::FAMILY, 13))
            .draw()
            .map_err(io_err)?;
        ch.draw_series(DashedLineSeries::new(
            vec![(x0, plan.clearance), (x1, plan.clearance)],
            6,
            4,
            BLACK.stroke_width(1),
        ))
        .map_err(io_err)?;
        for p in &plan.pieces {
            let c = label_colour(&p.label, 0);
            if p.stable {
                ch.draw_series(LineSeries::new(p.points.clone(), c.stroke_width(3)))
                    .map_err(io_err)?;
            } else {
                ch.draw_series(DashedLineSeries::new(
                    p.points.clone(),
                    8,
                    6,
                    c.stroke_width(2),
                ))
                .map_err(io_err)?;
            }
        }
        // The sweep's runs over the branches, as open circles: a run that
        // ends on a branch shows as a ring on its line.
        let grey = RGBColor(110, 110, 110);
        ch.draw_series(
            plan.dots
                .iter()
                .map(|&(x, y)| Circle::new((x, y), 5, grey.stroke_width(2))),
        )
        .map_err(io_err)?;
        for (x, y, label) in &plan.special {
            ch.draw_series(std::iter::once(TriangleMarker::new(
                (*x, *y),
                6,
                BLACK.filled(),
            )))
            .map_err(io_err)?;
            ch.draw_series(std::iter::once(Text::new(
                label.clone(),
                (*x, *y + 0.02 * (y1 - y0)),
                (crate::plot::FAMILY, 14),
            )))
            .map_err(io_err)?;
        }
        legend::draw(&strip, &entries)?;
        root.present().map_err(|e| crate::plot::written(&tmp, e))?;
    }
    tmp.commit(&target)
}

/// Draws `two-parameter.png` into `dir`: each curve `(label, points)` in
/// the plane of the two parameters, named at its middle point.
pub fn draw_curves(
    dir: &Path,
    title: &str,
    labels: (&str, &str),
    curves: &[(String, Vec<(f64, f64)>)],
) -> std::io::Result<()> {
    init_font();
    let (tmp, target) = paths(dir, "two-parameter")?;
    let (x0, x1) = range(curves.iter().flat_map(|c| c.1.iter().map(|p| p.0)));
    let (y0, y1) = range(curves.iter().flat_map(|c| c.1.iter().map(|p| p.1)));
    {
        let root = BitMapBackend::new(&tmp, (900, 650)).into_drawing_area();
        root.fill(&WHITE).map_err(io_err)?;
        let mut ch = ChartBuilder::on(&root)
            .caption(title, (crate::plot::FAMILY, 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(64)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(io_err)?;
        ch.configure_mesh()
            .x_desc(labels.0)
            .y_desc(labels.1)
            .label_style((crate::plot::FAMILY, 13))
            .draw()
            .map_err(io_err)?;
        for (i, (label, pts)) in curves.iter().enumerate() {
            let c = label_colour("", i);
            ch.draw_series(LineSeries::new(pts.clone(), c.stroke_width(3)))
                .map_err(io_err)?;
            if let Some(&(x, y)) = pts.get(pts.len() / 2) {
                ch.draw_series(std::iter::once(Text::new(
                    label.clone(),
                    (x, y),
                    (crate::plot::FAMILY, 14),
                )))
                .map_err(io_err)?;
            }
        }
        root.present().map_err(|e| crate::plot::written(&tmp, e))?;
    }
    tmp.commit(&target)
}
