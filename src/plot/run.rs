//! Figures of one run (`drillsim run --plots`), from its record:
//!
//! - `orbit.png`: the rotor centre's path (x, y) with the clearance circle
//!   `rho = delta` (where contact begins);
//! - `rho.png`: rho(t), the axis range from the data; the clearance as a
//!   dashed line where it is near the data, else named in the legend;
//! - `phase-portrait.png`: (rho, rho_dot);
//! - `spectra.png`: amplitude spectra of the normal and tangential
//!   displacement after the transient ([`crate::analysis::spectrum`]), with
//!   the drive frequency and the rolling backward-whirl frequency
//!   `d/(D-d) * spin` (Eq. 2.1) marked; the amplitude axis spans the data
//!   (at most four decades below its peak).
//!
//! Each figure is planned first ([`Plan`]: title with the scenario's name,
//! axis ranges, legend) and rendered from the plan; the legend is drawn in
//! a strip below the axes, where it covers no curve.

use super::legend::{self, Entry, Plan};
use super::{init_font, io_err, paths, FAMILY};
use crate::analysis::{self, spectrum};
use crate::record::Sample;
use crate::scenario::Scenario;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

const BLUE_: RGBColor = RGBColor(31, 119, 180);
const RED_: RGBColor = RGBColor(214, 39, 40);
const GREEN_: RGBColor = RGBColor(44, 160, 44);
const GREY_: RGBColor = RGBColor(190, 190, 190);

/// The figures `drillsim run --plots` writes (file names).
pub const FILES: [&str; 4] = ["orbit.png", "rho.png", "phase-portrait.png", "spectra.png"];

/// The padded range of some values (0..1 when there are none): 5 % of the
/// span each side, the span at least a thousandth of the magnitude (a
/// constant signal gets a readable axis around its value).
pub fn range(xs: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = xs
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    let span = (hi - lo).max(1e-3 * lo.abs().max(hi.abs())).max(1e-9);
    let mid = 0.5 * (lo + hi);
    let half = 0.5 * span.max(hi - lo);
    (mid - half - 0.05 * span, mid + half + 0.05 * span)
}

/// Draws the four figures of a run into `dir`.
pub fn all(dir: &Path, sc: &Scenario, samples: &[Sample]) -> std::io::Result<()> {
    init_font();
    orbit(dir, sc, samples)?;
    rho(dir, sc, samples)?;
    portrait(dir, sc, samples)?;
    spectra(dir, sc, samples)
}

/// Removes the figures of an earlier `--plots` run from `dir` (a run
/// without `--plots` writes none, and old ones would read as this run's):
/// only regular files of the names in [`FILES`], never anything else.
/// Returns the names removed.
pub fn remove_stale(dir: &Path) -> Vec<&'static str> {
    FILES
        .iter()
        .filter(|name| {
            let p = dir.join(name);
            std::fs::symlink_metadata(&p).is_ok_and(|m| m.file_type().is_file())
                && std::fs::remove_file(&p).is_ok()
        })
        .copied()
        .collect()
}

/// A drawing area of a figure.
type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// A white canvas of `size` px split into the axes' area and a legend strip
/// below it, as tall as the legend needs: (whole, axes, legend).
fn canvas<'a>(
    tmp: &'a Path,
    size: (u32, u32),
    plan: &Plan,
) -> std::io::Result<(Area<'a>, Area<'a>, Area<'a>)> {
    let lh = if plan.legend.is_empty() {
        0
    } else {
        legend::height(&plan.legend, size.0)
    };
    let root = BitMapBackend::new(tmp, (size.0, size.1 + lh)).into_drawing_area();
    root.fill(&WHITE).map_err(io_err)?;
    let (main, strip) = root.split_vertically(size.1);
    Ok((root, main, strip))
}

/// The plan of `orbit.png`.
pub fn orbit_plan(sc: &Scenario, samples: &[Sample]) -> Plan {
    let delta = sc.params.clearance() * 1e3;
    let lim = samples
        .iter()
        .map(|s| s.rho * 1e3)
        .fold(1.1 * delta, f64::max)
        .min(3.0 * delta);
    Plan {
        name: "orbit",
        title: format!("{}: orbit of the rotor centre", sc.name),
        x_label: "x [mm]".into(),
        y_label: "y [mm]".into(),
        x: (-lim, lim),
        y: (-lim, lim),
        log_y: false,
        legend: vec![
            Entry::new("rotor centre", BLUE_),
            Entry::new(format!("clearance rho = {delta:.2} mm"), BLACK),
        ],
        legend_outside: true,
    }
}

/// `orbit.png`.
pub fn orbit(dir: &Path, sc: &Scenario, samples: &[Sample]) -> std::io::Result<()> {
    init_font();
    let plan = orbit_plan(sc, samples);
    let (tmp, target) = paths(dir, plan.name)?;
    let delta = sc.params.clearance() * 1e3;
    {
        let (root, main, strip) = canvas(&tmp, (640, 640), &plan)?;
        let mut ch = ChartBuilder::on(&main)
            .caption(&plan.title, (FAMILY, 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(plan.x.0..plan.x.1, plan.y.0..plan.y.1)
            .map_err(io_err)?;
        ch.configure_mesh()
            .x_desc(plan.x_label.as_str())
            .y_desc(plan.y_label.as_str())
            .label_style((FAMILY, 12))
            .draw()
            .map_err(io_err)?;
        ch.draw_series(LineSeries::new(
            samples.iter().map(|s| (s.x * 1e3, s.y * 1e3)),
            BLUE_.stroke_width(1),
        ))
        .map_err(io_err)?;
        let circle: Vec<(f64, f64)> = (0..=360)
            .map(|k| {
                let a = (k as f64).to_radians();
                (delta * a.cos(), delta * a.sin())
            })
            .collect();
        ch.draw_series(LineSeries::new(circle, BLACK.stroke_width(2)))
            .map_err(io_err)?;
        legend::draw(&strip, &plan.legend)?;
        root.present().map_err(|e| crate::plot::written(&tmp, e))?;
    }
    tmp.commit(&target)
}

/// The plan of `rho.png`: the y axis spans the data with a margin; the
/// clearance is on the axis (a dashed line) only if it lies within one
/// data span of the data, else the legend gives its value and side.
pub fn rho_plan(sc: &Scenario, samples: &[Sample]) -> Plan {
    let delta = sc.params.clearance() * 1e3;
    let t1 = samples.last().map_or(1.0, |s| s.t.max(1e-9));
    let data = range(samples.iter().map(|s| s.rho * 1e3));
    let span = data.1 - data.0;
    let near = delta >= data.0 - span && delta <= data.1 + span;
    let (y, clearance) = if near {
        (
            range(samples.iter().map(|s| s.rho * 1e3).chain([delta])),
            Entry::new(format!("clearance {delta:.2} mm (dashed)"), BLACK),
        )
    } else {
        let side = if delta > data.1 { "above" } else { "below" };
        (
            data,
            Entry::new(format!("clearance {delta:.2} mm ({side} the axis)"), GREY_),
        )
    };
    Plan {
        name: "rho",
        title: format!("{}: radial position of the rotor centre", sc.name),
        x_label: "t [s]".into(),
        y_label: "rho [mm]".into(),
        x: (0.0, t1),
        y,
        log_y: false,
        legend: vec![Entry::new("rho", BLUE_), clearance],
        legend_outside: true,
    }
}

/// `rho.png`.
pub fn rho(dir: &Path, sc: &Scenario, samples: &[Sample]) -> std::io::Result<()> {
    init_font();
    let plan = rho_plan(sc, samples);
    let (tmp, target) = paths(dir, plan.name)?;
    let delta = sc.params.clearance() * 1e3;
    {
        let (root, main, strip) = canvas(&tmp, (1000, 420), &plan)?;
        let mut ch = ChartBuilder::on(&main)
            .caption(&plan.title, (FAMILY, 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(65)
            .build_cartesian_2d(plan.x.0..plan.x.1, plan.y.0..plan.y.1)
            .map_err(io_err)?;
        ch.configure_mesh()
            .x_desc(plan.x_label.as_str())
            .y_desc(plan.y_label.as_str())
            .label_style((FAMILY, 12))
            .draw()
            .map_err(io_err)?;
        ch.draw_series(LineSeries::new(
            samples.iter().map(|s| (s.t, s.rho * 1e3)),
            BLUE_.stroke_width(1),
        ))
        .map_err(io_err)?;
        if delta >= plan.y.0 && delta <= plan.y.1 {
            ch.draw_series(DashedLineSeries::new(
                vec![(plan.x.0, delta), (plan.x.1, delta)],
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

/// The plan of `phase-portrait.png`.
pub fn portrait_plan(sc: &Scenario, samples: &[Sample]) -> Plan {
    Plan {
        name: "phase-portrait",
        title: format!("{}: phase portrait of the radial motion", sc.name),
        x_label: "rho [mm]".into(),
        y_label: "rho_dot [mm/s]".into(),
        x: range(samples.iter().map(|s| s.rho * 1e3)),
        y: range(samples.iter().map(|s| s.rho_dot * 1e3)),
        log_y: false,
        legend: Vec::new(),
        legend_outside: true,
    }
}

/// `phase-portrait.png`.
pub fn portrait(dir: &Path, sc: &Scenario, samples: &[Sample]) -> std::io::Result<()> {
    init_font();
    let plan = portrait_plan(sc, samples);
    let (tmp, target) = paths(dir, plan.name)?;
    {
        let (root, main, _) = canvas(&tmp, (700, 600), &plan)?;
        let mut ch = ChartBuilder::on(&main)
            .caption(&plan.title, (FAMILY, 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(plan.x.0..plan.x.1, plan.y.0..plan.y.1)
            .map_err(io_err)?;
        ch.configure_mesh()
            .x_desc(plan.x_label.as_str())
            .y_desc(plan.y_label.as_str())
            .label_style((FAMILY, 12))
            .draw()
            .map_err(io_err)?;
        ch.draw_series(LineSeries::new(
            samples.iter().map(|s| (s.rho * 1e3, s.rho_dot * 1e3)),
            BLUE_.stroke_width(1),
        ))
        .map_err(io_err)?;
        root.present().map_err(|e| crate::plot::written(&tmp, e))?;
    }
    tmp.commit(&target)
}

/// The spectra of a run and the plan of `spectra.png`.
#[derive(Debug, Clone)]
pub struct Spectra {
    /// The plan.
    pub plan: Plan,
    /// Normal displacement: (frequency \[Hz\], amplitude \[mm\]), up to the axis' end.
    pub normal: Vec<(f64, f64)>,
    /// Tangential displacement, as `normal`.
    pub tangential: Vec<(f64, f64)>,
    /// The marked frequencies \[Hz\] with their colours (in the legend too).
    pub marks: Vec<(f64, RGBColor)>,
}

/// Decades below the peak amplitude the spectra's axis reaches at most.
pub const SPECTRA_DECADES: f64 = 4.0;

/// The spectra of a run and the plan of `spectra.png`: the frequency axis
/// to four times the larger of the drive and rolling frequencies; the
/// amplitude axis from the data (its peak down to the larger of the
/// smallest amplitude shown and [`SPECTRA_DECADES`] below the peak).
pub fn spectra_plan(sc: &Scenario, samples: &[Sample]) -> Spectra {
    let w = analysis::after(samples, sc.transient);
    let (n, t) = spectrum::normal_tangential(w);
    let dt = spectrum::sample_step(w);
    let sn = spectrum::amplitude_spectrum(&n, dt);
    let st = spectrum::amplitude_spectrum(&t, dt);
    let m = analysis::metrics(samples, analysis::RigInfo::of(&sc.params), sc.transient);
    let f_roll = sc.params.backward_whirl_ratio() * m.spin_hz.abs();
    let fmax = sn
        .last()
        .map_or(1.0, |p| p.0)
        .min((4.0 * f_roll.max(m.drive_hz.abs())).max(1.0));
    let shown = |v: &[(f64, f64)]| -> Vec<(f64, f64)> {
        v.iter()
            .filter(|p| p.0 <= fmax)
            .map(|p| (p.0, p.1 * 1e3))
            .collect()
    };
    let (normal, tangential) = (shown(&sn), shown(&st));
    let positive = || {
        normal
            .iter()
            .chain(tangential.iter())
            .map(|p| p.1)
            .filter(|a| *a > 0.0 && a.is_finite())
    };
    let peak = positive().fold(0.0, f64::max);
    let least = positive().fold(f64::INFINITY, f64::min);
    let y = if peak > 0.0 {
        let floor = least.max(peak * 10f64.powf(-SPECTRA_DECADES));
        (floor / 1.5, peak * 1.5)
    } else {
        (1e-9, 1e-8)
    };
    let mut legend = vec![Entry::new("normal", BLUE_), Entry::new("tangential", RED_)];
    let mut marks = Vec::new();
    for (f, name, c) in [
        (m.drive_hz.abs(), "drive", BLACK),
        (f_roll, "d/(D-d) x spin", GREEN_),
    ] {
        if f > 0.0 && f < fmax {
            legend.push(Entry::new(format!("{name} {f:.3} Hz (dashed)"), c));
            marks.push((f, c));
        }
    }
    Spectra {
        plan: Plan {
            name: "spectra",
            title: format!(
                "{}: spectra of the normal and tangential displacement (after the transient)",
                sc.name
            ),
            x_label: "frequency [Hz]".into(),
            y_label: "amplitude [mm]".into(),
            x: (0.0, fmax),
            y,
            log_y: true,
            legend,
            legend_outside: true,
        },
        normal,
        tangential,
        marks,
    }
}

/// `spectra.png`.
pub fn spectra(dir: &Path, sc: &Scenario, samples: &[Sample]) -> std::io::Result<()> {
    init_font();
    let s = spectra_plan(sc, samples);
    let plan = &s.plan;
    let (tmp, target) = paths(dir, plan.name)?;
    let (lo, hi) = plan.y;
    {
        let (root, main, strip) = canvas(&tmp, (1000, 440), plan)?;
        let mut ch = ChartBuilder::on(&main)
            .caption(&plan.title, (FAMILY, 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(plan.x.0..plan.x.1, (lo..hi).log_scale())
            .map_err(io_err)?;
        ch.configure_mesh()
            .x_desc(plan.x_label.as_str())
            .y_desc(plan.y_label.as_str())
            .y_label_formatter(&|y: &f64| format!("{y:.0e}"))
            .label_style((FAMILY, 12))
            .draw()
            .map_err(io_err)?;
        // Below the axis a curve breaks (no line along the axis' floor).
        for (v, c) in [(&s.normal, BLUE_), (&s.tangential, RED_)] {
            for piece in v.split(|p| p.1 < lo) {
                ch.draw_series(LineSeries::new(
                    piece.iter().map(|p| (p.0, p.1.min(hi))),
                    c.stroke_width(1),
                ))
                .map_err(io_err)?;
            }
        }
        for (f, c) in &s.marks {
            ch.draw_series(DashedLineSeries::new(
                vec![(*f, lo), (*f, hi)],
                5,
                4,
                c.stroke_width(1),
            ))
            .map_err(io_err)?;
        }
        legend::draw(&strip, &plan.legend)?;
        root.present().map_err(|e| crate::plot::written(&tmp, e))?;
    }
    tmp.commit(&target)
}
