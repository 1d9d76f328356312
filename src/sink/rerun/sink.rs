//! Rerun recordings: a [`Recording`] (one `.rrd` file or viewer stream, one or
//! several runs) and the [`RerunSink`] that logs one run into it as the run goes.
//!
//! Entity paths, under `NAME/` per run in a comparison:
//!
//! - `rig/`: `shell` (static), `top_disc`, `rod` (one cylinder per segment),
//!   `bottom_disc`, `imbalance`, `contact` (point) and `contact_force` (arrow)
//!   while in contact, coloured by state (stick blue, slip orange; drawn on
//!   the level of the bottom disc's top face, which would hide them, the
//!   arrow ending at the point); a
//!   transform per logged frame, at the frame rate (default 60 per simulated
//!   second) whatever the sample rate. Reduced-order runs are drawn with a
//!   straight rod ([`crate::rig`]); engines that send [`RigGeometry`] and
//!   [`RigFrame`]s are drawn as they send them.
//! - `orbit/`: `clearance` circle (static), `disc` (the disc centre, one row
//!   per sample), `path/NNNN` (the path as line pieces), `poincare` (the disc
//!   centre once per drive revolution, `theta` crossing a multiple of 2 pi);
//!   drawn as seen from above: logged as `(x, -y)` because 2-D views point y down.
//! - `plots/`: one scalar series per sample of each of [`blueprint::PLOTS`]
//!   (`forces` has two: F_n and F_t; `friction_ratio` has rows in contact
//!   only), and `contact`, the contact state as state changes.
//! - `docs/scenario`, `docs/summary`: the scenario text and `summary.json`.
//!
//! Time series are buffered [`CHUNK_ROWS`] samples at a time and sent with
//! `send_columns`, so memory stays bounded; the file sink writes chunks as
//! they come. One timeline: `sim_time` (seconds); `log_time` and `log_tick`
//! are turned off.

use super::layout::Layout;
use crate::model::contact::ContactState;
use crate::record::RunInfo;
use crate::record::{Outcome, RigFrame, RigGeometry, Sample, Sink};
use crate::rig::view::rom_frame;
use re_sdk::log::TimeColumn;
use re_sdk::RecordingStream;
use re_sdk_types::archetypes::{
    Arrows3D, Cylinders3D, Ellipsoids3D, LineStrips2D, Points2D, Points3D, Scalars, SeriesLines,
    StateChange, TextDocument, Transform3D, ViewCoordinates,
};
use re_sdk_types::components::{Color, FillMode};
use re_sdk_types::datatypes::Quaternion;
use std::sync::{Arc, Mutex};

/// Samples buffered per `send_columns` call.
pub const CHUNK_ROWS: usize = 1000;
/// Default 3-D frames per simulated second.
pub const DEFAULT_FRAME_RATE: f64 = 60.0;

const TIMELINE: &str = "sim_time";
use super::palette::{self, SLIP, STICK};

pub(super) fn io_err(e: impl std::fmt::Display) -> std::io::Error {
    std::io::Error::other(format!("rerun: {e}"))
}

/// A single-valued plot: entity under `plots/` and how to get the value.
type Series = (&'static str, fn(&Sample) -> f64);

/// The single-valued plots.
const SERIES: [Series; 12] = [
    ("rho", |s| s.rho),
    ("rho_dot", |s| s.rho_dot),
    ("whirl", |s| s.whirl),
    ("theta", |s| s.theta),
    ("alpha", |s| s.alpha),
    ("twist", |s| s.twist()),
    ("phi", |s| s.phi),
    ("state", |s| s.state.code() as f64),
    ("energy", |s| s.energy),
    ("drive_torque", |s| s.drive_torque),
    ("whirl_rate", |s| s.whirl_rate),
    ("alpha_dot", |s| s.alpha_dot),
];

/// Buffered time-series rows, sent as columns.
#[derive(Default)]
struct Columns {
    t: Vec<f64>,
    series: [Vec<f64>; SERIES.len()],
    forces: Vec<f64>,
    disc: Vec<[f32; 2]>,
    ratio_t: Vec<f64>,
    ratio: Vec<f64>,
    change_t: Vec<f64>,
    change: Vec<&'static str>,
}

/// Buffered 3-D frames, sent as columns.
#[derive(Default)]
struct Frames {
    t: Vec<f64>,
    top: Vec<([f32; 3], Quaternion)>,
    bottom: Vec<([f32; 3], Quaternion)>,
    segments: Vec<usize>,
    segment_poses: Vec<([f32; 3], Quaternion)>,
    imbalance: Vec<[f32; 3]>,
    contacts: Vec<usize>,
    contact_point: Vec<[f32; 3]>,
    contact_tail: Vec<[f32; 3]>,
    contact_force: Vec<[f32; 3]>,
    contact_colour: Vec<Color>,
    contact_label: Vec<String>,
}

impl Frames {
    fn clear(&mut self) {
        self.t.clear();
        self.top.clear();
        self.bottom.clear();
        self.segments.clear();
        self.segment_poses.clear();
        self.imbalance.clear();
        self.contacts.clear();
        self.contact_point.clear();
        self.contact_tail.clear();
        self.contact_force.clear();
        self.contact_colour.clear();
        self.contact_label.clear();
    }
}

fn v3(a: [f64; 3]) -> [f32; 3] {
    [a[0] as f32, a[1] as f32, a[2] as f32]
}

fn quat(q: [f64; 4]) -> Quaternion {
    Quaternion::from_xyzw([q[0] as f32, q[1] as f32, q[2] as f32, q[3] as f32])
}

fn rgb(c: [u8; 3]) -> Color {
    Color::from_rgb(c[0], c[1], c[2])
}

fn state_colour(s: ContactState) -> Color {
    let c = match s {
        ContactState::Free => [150, 150, 150],
        ContactState::Stick => STICK,
        ContactState::Slip => SLIP,
    };
    Color::from_rgb(c[0], c[1], c[2])
}

/// Logs one run into a [`Recording`] (see the module docs for what goes where).
pub struct RerunSink {
    rec: RecordingStream,
    root: String,
    label: String,
    colour: Option<[u8; 3]>,
    /// The recording's layout and this run's index in it.
    layout: (Arc<Mutex<Layout>>, usize),
    params: crate::model::params::RomParams,
    geometry: Option<RigGeometry>,
    engine_frames: bool,
    frame_period: f64,
    next_frame: f64,
    cols: Columns,
    piece: Vec<[f32; 2]>,
    piece_start: f64,
    piece_len: f64,
    pieces: usize,
    poincare: Vec<[f32; 2]>,
    prev: Option<Sample>,
    state: Option<ContactState>,
    frames: Frames,
}

impl RerunSink {
    pub(super) fn new(
        rec: RecordingStream,
        root: String,
        label: String,
        colour: Option<[u8; 3]>,
        layout: (Arc<Mutex<Layout>>, usize),
        run: &RunInfo,
        frame_rate: f64,
    ) -> std::io::Result<Self> {
        let sink = RerunSink {
            rec,
            root,
            label,
            colour,
            layout,
            params: run.params,
            geometry: None,
            engine_frames: false,
            frame_period: 1.0 / frame_rate.max(1e-9),
            next_frame: 0.0,
            cols: Columns::default(),
            piece: Vec::new(),
            piece_start: 0.0,
            piece_len: (run.duration / 200.0).max(1.0),
            pieces: 0,
            poincare: Vec::new(),
            prev: None,
            state: None,
            frames: Frames::default(),
        };
        sink.log_static_run(run).map_err(io_err)?;
        Ok(sink)
    }

    fn path(&self, p: &str) -> String {
        format!("{}{p}", self.root)
    }

    fn series_name(&self, n: &str) -> String {
        if self.label.is_empty() || self.colour.is_none() {
            n.to_string()
        } else {
            format!("{n} ({})", self.label)
        }
    }

    fn log_static_run(&self, run: &RunInfo) -> Result<(), Box<dyn std::error::Error>> {
        let rec = &self.rec;
        rec.log_static(
            self.path("docs/scenario"),
            &TextDocument::from_markdown(format!(
                "# {} ({})\n\nSource: `{}`, hash `{}`\n\n```toml\n{}\n```\n",
                run.name,
                run.model,
                run.source,
                run.hash,
                run.text.trim_end()
            )),
        )?;
        let line = |names: &[String]| {
            let s = SeriesLines::new().with_names(names.iter().cloned());
            match self.colour {
                Some(c) if names.len() == 1 => s.with_colors([Color::from_rgb(c[0], c[1], c[2])]),
                _ => s,
            }
        };
        for (n, _) in SERIES {
            rec.log_static(
                self.path(&format!("plots/{n}")),
                &line(&[self.series_name(n)]),
            )?;
        }
        rec.log_static(
            self.path("plots/friction_ratio"),
            &line(&[self.series_name("F_t/F_n")]),
        )?;
        rec.log_static(
            self.path("plots/forces"),
            &line(&[self.series_name("F_n"), self.series_name("F_t")]),
        )?;
        // Orbit: the clearance circle, as seen from above.
        let delta = run.params.clearance();
        let circle: Vec<[f32; 2]> = (0..=180)
            .map(|i| {
                let a = i as f64 * std::f64::consts::TAU / 180.0;
                [(delta * a.cos()) as f32, -(delta * a.sin()) as f32]
            })
            .collect();
        // Over the path (which rides on it while in contact), under the points.
        rec.log_static(
            self.path("orbit/clearance"),
            &LineStrips2D::new([circle])
                .with_colors([rgb(palette::SHELL)])
                .with_radii([(delta * 0.008) as f32])
                .with_draw_order(25.0)
                .with_labels([format!("clearance δ = {:.2} mm", delta * 1e3)]),
        )?;
        rec.log_static(
            self.path("orbit/disc"),
            &Points2D::update_fields()
                .with_radii([(delta * 0.03) as f32])
                .with_colors([Color::from_rgb(20, 20, 20)]),
        )?;
        rec.log_static(
            self.path("orbit/poincare"),
            &Points2D::update_fields()
                .with_radii([(delta * 0.02) as f32])
                .with_colors([Color::from_rgb(214, 39, 40)]),
        )?;
        Ok(())
    }

    /// Logs the rig's shapes, frames the layout's 3-D views on them.
    fn set_geometry(&mut self, g: &RigGeometry) -> Result<(), Box<dyn std::error::Error>> {
        self.log_geometry(g)?;
        self.layout
            .0
            .lock()
            .map_err(|_| "the layout's lock is poisoned")?
            .set_geometry(self.layout.1, g, &self.rec)?;
        self.geometry = Some(g.clone());
        Ok(())
    }

    fn log_geometry(&self, g: &RigGeometry) -> Result<(), Box<dyn std::error::Error>> {
        let rec = &self.rec;
        rec.log_static(self.path("rig"), &ViewCoordinates::RIGHT_HAND_Z_UP())?;
        let r = (g.shell_inner_radius + 0.5 * g.shell_wall) as f32;
        rec.log_static(
            self.path("rig/shell"),
            &Cylinders3D::from_lengths_and_radii([g.shell_length as f32], [r])
                .with_centers([[0.0, 0.0, g.shell_z as f32]])
                .with_colors([Color::from_unmultiplied_rgba(
                    palette::SHELL[0],
                    palette::SHELL[1],
                    palette::SHELL[2],
                    palette::SHELL_ALPHA,
                )])
                .with_fill_mode(FillMode::DenseWireframe),
        )?;
        let solid = |c: crate::record::Cylinder, rgb: [u8; 3]| {
            Cylinders3D::from_lengths_and_radii([c.length as f32], [c.radius as f32])
                .with_colors([Color::from_rgb(rgb[0], rgb[1], rgb[2])])
                .with_fill_mode(FillMode::Solid)
        };
        rec.log_static(
            self.path("rig/top_disc"),
            &solid(g.top_disc, palette::TOP_DISC),
        )?;
        rec.log_static(
            self.path("rig/bottom_disc"),
            &solid(g.bottom_disc, palette::BOTTOM_DISC),
        )?;
        rec.log_static(
            self.path("rig/rod"),
            &Cylinders3D::from_lengths_and_radii(
                g.segments.iter().map(|c| c.length as f32),
                g.segments.iter().map(|c| c.radius as f32),
            )
            .with_colors([rgb(palette::ROD)])
            .with_fill_mode(FillMode::Solid),
        )?;
        // The contact point: a dot of a fifth of the disc's thickness.
        rec.log_static(
            self.path("rig/contact"),
            &Points3D::update_fields().with_radii([(0.2 * g.bottom_disc.length) as f32]),
        )?;
        let ri = g.imbalance_radius as f32;
        rec.log_static(
            self.path("rig/imbalance"),
            &Ellipsoids3D::from_half_sizes([[ri, ri, ri]])
                .with_colors([rgb(palette::IMBALANCE)])
                .with_fill_mode(FillMode::Solid),
        )?;
        Ok(())
    }

    /// Buffers one 3-D frame; frames go out as columns with the time series.
    fn push_frame(&mut self, f: &RigFrame) {
        let b = &mut self.frames;
        b.t.push(f.t);
        b.top
            .push((v3(f.top_disc.translation), quat(f.top_disc.rotation)));
        b.bottom
            .push((v3(f.bottom_disc.translation), quat(f.bottom_disc.rotation)));
        b.segments.push(f.segments.len());
        b.segment_poses.extend(
            f.segments
                .iter()
                .map(|p| (v3(p.translation), quat(p.rotation))),
        );
        b.imbalance.push(v3(f.imbalance));
        match &f.contact {
            Some(c) => {
                let mag = (c.force[0].powi(2) + c.force[1].powi(2) + c.force[2].powi(2)).sqrt();
                // Arrow length 5 cm x ln(1 + |F| / 1 N): readable from mN to kN.
                let scale = if mag > 0.0 {
                    0.05 * mag.ln_1p() / mag
                } else {
                    0.0
                };
                b.contacts.push(1);
                // Drawn on the level of the bottom disc's top face, where
                // the solid disc does not hide it, the arrow ending at the
                // point (pushing on the disc from the wall's side).
                let lift = self
                    .geometry
                    .as_ref()
                    .map_or(0.0, |g| 0.5 * g.bottom_disc.length);
                let p = [c.point[0], c.point[1], c.point[2] + lift];
                let v = c.force.map(|x| x * scale);
                b.contact_point.push(v3(p));
                b.contact_tail
                    .push(v3([p[0] - v[0], p[1] - v[1], p[2] - v[2]]));
                b.contact_force.push(v3(v));
                b.contact_colour.push(state_colour(c.state));
                b.contact_label
                    .push(format!("{} {:.3} N", c.state.as_str(), mag));
            }
            None => b.contacts.push(0),
        }
    }

    fn flush_frames(&mut self) -> Result<(), Box<dyn std::error::Error>> {
        let b = std::mem::take(&mut self.frames);
        if b.t.is_empty() {
            self.frames = b;
            return Ok(());
        }
        let n = b.t.len();
        let time = || [TimeColumn::new_duration_secs(TIMELINE, b.t.iter().copied())];
        let rec = &self.rec;
        for (path, poses) in [("rig/top_disc", &b.top), ("rig/bottom_disc", &b.bottom)] {
            rec.send_columns(
                self.path(path),
                time(),
                Transform3D::update_fields()
                    .with_many_translation(poses.iter().map(|p| p.0))
                    .with_many_quaternion(poses.iter().map(|p| p.1))
                    .columns_of_unit_batches()?,
            )?;
        }
        rec.send_columns(
            self.path("rig/rod"),
            time(),
            Cylinders3D::update_fields()
                .with_centers(b.segment_poses.iter().map(|p| p.0))
                .with_quaternions(b.segment_poses.iter().map(|p| p.1))
                .columns(b.segments.iter().copied())?,
        )?;
        rec.send_columns(
            self.path("rig/imbalance"),
            time(),
            Ellipsoids3D::update_fields()
                .with_centers(b.imbalance.iter().copied())
                .columns(std::iter::repeat_n(1, n))?,
        )?;
        // One row per frame, with no instance while out of contact.
        rec.send_columns(
            self.path("rig/contact"),
            time(),
            Points3D::update_fields()
                .with_positions(b.contact_point.iter().copied())
                .with_colors(b.contact_colour.iter().copied())
                .columns(b.contacts.iter().copied())?,
        )?;
        rec.send_columns(
            self.path("rig/contact_force"),
            time(),
            Arrows3D::update_fields()
                .with_origins(b.contact_tail.iter().copied())
                .with_vectors(b.contact_force.iter().copied())
                .with_colors(b.contact_colour.iter().copied())
                .with_labels(b.contact_label.iter().cloned())
                .columns(b.contacts.iter().copied())?,
        )?;
        let mut b = b;
        b.clear();
        self.frames = b;
        Ok(())
    }

    fn due(&mut self, t: f64) -> bool {
        if t + 1e-9 < self.next_frame {
            return false;
        }
        self.next_frame = ((t / self.frame_period + 1e-9).floor() + 1.0) * self.frame_period;
        true
    }

    fn flush_columns(&mut self) -> Result<(), Box<dyn std::error::Error>> {
        self.flush_frames()?;
        let c = std::mem::take(&mut self.cols);
        if !c.t.is_empty() {
            let time = || [TimeColumn::new_duration_secs(TIMELINE, c.t.iter().copied())];
            for ((n, _), v) in SERIES.iter().zip(&c.series) {
                self.rec.send_columns(
                    self.path(&format!("plots/{n}")),
                    time(),
                    Scalars::new(v.iter().copied()).columns_of_unit_batches()?,
                )?;
            }
            self.rec.send_columns(
                self.path("plots/forces"),
                time(),
                Scalars::new(c.forces.iter().copied())
                    .columns(std::iter::repeat_n(2, c.t.len()))?,
            )?;
            self.rec.send_columns(
                self.path("orbit/disc"),
                time(),
                Points2D::update_fields()
                    .with_positions(c.disc.iter().copied())
                    .columns_of_unit_batches()?,
            )?;
        }
        if !c.ratio_t.is_empty() {
            self.rec.send_columns(
                self.path("plots/friction_ratio"),
                [TimeColumn::new_duration_secs(
                    TIMELINE,
                    c.ratio_t.iter().copied(),
                )],
                Scalars::new(c.ratio.iter().copied()).columns_of_unit_batches()?,
            )?;
        }
        if !c.change_t.is_empty() {
            self.rec.send_columns(
                self.path("plots/contact"),
                [TimeColumn::new_duration_secs(
                    TIMELINE,
                    c.change_t.iter().copied(),
                )],
                StateChange::update_fields()
                    .with_state(c.change.iter().copied())
                    .columns_of_unit_batches()?,
            )?;
        }
        // Keep the buffers' capacity.
        let mut c = c;
        c.t.clear();
        c.series.iter_mut().for_each(Vec::clear);
        c.forces.clear();
        c.disc.clear();
        c.ratio_t.clear();
        c.ratio.clear();
        c.change_t.clear();
        c.change.clear();
        self.cols = c;
        Ok(())
    }

    fn flush_piece(&mut self, t: f64) -> Result<(), Box<dyn std::error::Error>> {
        if self.piece.len() > 1 {
            self.rec.set_duration_secs(TIMELINE, t);
            self.rec.log(
                self.path(&format!("orbit/path/{:04}", self.pieces)),
                &LineStrips2D::new([self.piece.clone()])
                    .with_radii([(self.params.clearance() * 0.006) as f32])
                    .with_colors([match self.colour {
                        Some(c) => Color::from_rgb(c[0], c[1], c[2]),
                        None => Color::from_rgb(31, 119, 180),
                    }]),
            )?;
            self.pieces += 1;
        }
        let last = self.piece.last().copied();
        self.piece.clear();
        self.piece.extend(last);
        self.piece_start = t;
        Ok(())
    }

    fn take(&mut self, s: &Sample) -> Result<(), Box<dyn std::error::Error>> {
        if self.geometry.is_none() {
            self.set_geometry(&RigGeometry::rom(&self.params))?;
        }
        // Time series.
        self.cols.t.push(s.t);
        for ((_, f), v) in SERIES.iter().zip(self.cols.series.iter_mut()) {
            v.push(f(s));
        }
        self.cols.forces.extend([s.f_n, s.f_t]);
        let xy = [s.x as f32, -(s.y as f32)];
        self.cols.disc.push(xy);
        if s.state != ContactState::Free && s.f_n != 0.0 {
            self.cols.ratio_t.push(s.t);
            self.cols.ratio.push(s.f_t / s.f_n);
        }
        // Contact state changes.
        if self.state != Some(s.state) {
            self.state = Some(s.state);
            self.cols.change_t.push(s.t);
            self.cols.change.push(s.state.as_str());
        }
        // Orbit path pieces.
        self.piece.push(xy);
        if s.t - self.piece_start >= self.piece_len {
            self.flush_piece(s.t)?;
        }
        // Poincare dots: theta crossing a multiple of 2 pi, interpolated.
        if let Some(p) = self.prev {
            let tau = std::f64::consts::TAU;
            let (k0, k1) = ((p.theta / tau).floor(), (s.theta / tau).floor());
            if k0 != k1 && s.theta != p.theta {
                let th = tau * k0.max(k1);
                let w = ((th - p.theta) / (s.theta - p.theta)).clamp(0.0, 1.0);
                let lerp = |a: f64, b: f64| a + w * (b - a);
                self.poincare
                    .push([lerp(p.x, s.x) as f32, -(lerp(p.y, s.y) as f32)]);
                self.rec.set_duration_secs(TIMELINE, lerp(p.t, s.t));
                self.rec.log(
                    self.path("orbit/poincare"),
                    &Points2D::update_fields().with_positions(self.poincare.iter().copied()),
                )?;
            }
        }
        self.prev = Some(*s);
        // The 3-D rig, reconstructed, at the frame rate.
        if !self.engine_frames && self.due(s.t) {
            let g = self.geometry.as_ref().expect("geometry logged above");
            let f = rom_frame(s, g, self.params.e);
            self.push_frame(&f);
        }
        if self.cols.t.len() >= CHUNK_ROWS {
            self.flush_columns()?;
        }
        Ok(())
    }

    /// Logs the run's `summary.json` text as the `docs/summary` document.
    pub fn log_summary(&self, json: &str) -> std::io::Result<()> {
        self.rec
            .log_static(
                self.path("docs/summary"),
                &TextDocument::from_markdown(format!("```json\n{}\n```\n", json.trim_end())),
            )
            .map_err(io_err)
    }
}

impl Sink for RerunSink {
    fn sample(&mut self, s: &Sample) -> std::io::Result<()> {
        self.take(s).map_err(io_err)
    }

    fn geometry(&mut self, g: &RigGeometry) -> std::io::Result<()> {
        self.set_geometry(g).map_err(io_err)
    }

    fn frame(&mut self, f: &RigFrame) -> std::io::Result<()> {
        self.engine_frames = true;
        if self.due(f.t) {
            self.push_frame(f);
            if self.frames.t.len() >= CHUNK_ROWS {
                self.flush_frames().map_err(io_err)?;
            }
        }
        Ok(())
    }

    fn summary(&mut self, json: &str) -> std::io::Result<()> {
        self.log_summary(json)
    }

    fn finish(&mut self, _outcome: &Outcome) -> std::io::Result<()> {
        (|| -> Result<(), Box<dyn std::error::Error>> {
            if let Some(last) = self.prev {
                self.flush_piece(last.t)?;
                // The rig as it ends (a frame at the same time as the last
                // logged one just repeats it).
                if !self.engine_frames {
                    if let Some(g) = self.geometry.as_ref() {
                        let f = rom_frame(&last, g, self.params.e);
                        self.push_frame(&f);
                    }
                }
            }
            self.flush_columns()
        })()
        .map_err(io_err)
    }
}
