//! Overlays of several records on one time axis (`drillsim validate`: the
//! reduced-order model against the rig).

use super::legend::{self, Entry};
use super::run::range;
use super::{init_font, io_err, paths, FAMILY};
use crate::record::Sample;
use plotters::prelude::*;
use std::path::Path;

const COLOURS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
];

/// `NAME.png`: one quantity of several labelled records against time.
pub fn overlay(
    dir: &Path,
    name: &str,
    title: &str,
    y_label: &str,
    runs: &[(&str, &[Sample])],
    quantity: fn(&Sample) -> f64,
) -> std::io::Result<()> {
    init_font();
    let (tmp, target) = paths(dir, name)?;
    let t1 = runs
        .iter()
        .filter_map(|(_, s)| s.last().map(|x| x.t))
        .fold(1e-9, f64::max);
    let (lo, hi) = range(runs.iter().flat_map(|(_, s)| s.iter().map(quantity)));
    let entries: Vec<Entry> = runs
        .iter()
        .enumerate()
        .map(|(k, (label, _))| Entry::new(*label, COLOURS[k % COLOURS.len()]))
        .collect();
    {
        let lh = legend::height(&entries, 1000);
        let root = BitMapBackend::new(&tmp, (1000, 420 + lh)).into_drawing_area();
        root.fill(&WHITE).map_err(io_err)?;
        let (main, strip) = root.split_vertically(420);
        let mut ch = ChartBuilder::on(&main)
            .caption(title, (FAMILY, 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..t1, lo..hi)
            .map_err(io_err)?;
        ch.configure_mesh()
            .x_desc("t [s]")
            .y_desc(y_label)
            .label_style((FAMILY, 12))
            .draw()
            .map_err(io_err)?;
        for (k, (_, s)) in runs.iter().enumerate() {
            let c = COLOURS[k % COLOURS.len()];
            ch.draw_series(LineSeries::new(
                s.iter().map(|x| (x.t, quantity(x))),
                c.stroke_width(1),
            ))
            .map_err(io_err)?;
        }
        // The legend below the axes, where it covers no curve.
        legend::draw(&strip, &entries)?;
        root.present().map_err(|e| crate::plot::written(&tmp, e))?;
    }
    tmp.commit(&target)
}
