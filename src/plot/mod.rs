//! PNG figures drawn with `plotters` on its bitmap backend.
//!
//! Text is drawn with DejaVu Sans, embedded in the binary
//! (`assets/fonts/DejaVuSans.ttf`, licence beside it) and rasterised by
//! `ab_glyph`: no system font library is needed. Each figure is drawn to
//! `NAME.tmp.png` and renamed when complete, so no half-drawn file is left.
//!
//! - the sweep figures (`sweep::figures`): characteristic diagram, extreme-value band, phase map;
//! - [`run`]: one run's orbit, rho(t), phase portrait and spectra;
//! - [`bifurcation`]: a continuation's branches and special points;
//! - [`overlay`]: several records of one quantity on one time axis;
//! - [`legend`]: the plan a figure is rendered from, and its legend.
//!
//! Every title names the scenario (and, in a sweep's panels, the point).

pub mod bifurcation;
pub mod legend;
pub mod overlay;
pub mod run;

use plotters::coord::Shift;
use plotters::prelude::{BitMapBackend, DrawingArea, IntoFont, TextStyle};
use plotters::style::RGBColor;
use std::path::{Path, PathBuf};

/// The embedded font.
pub const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// The font family name the figures use.
pub const FAMILY: &str = "sans-serif";

/// Registers the embedded font with plotters (once).
pub fn init_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font(FAMILY, plotters::style::FontStyle::Normal, FONT);
    });
}

/// A plotting error as an I/O error.
pub fn io_err<E: std::fmt::Display>(e: E) -> std::io::Error {
    std::io::Error::other(format!("plot: {e}"))
}

/// An error of writing the figure drawn to `tmp` (the encoder's), naming
/// the file.
pub fn written<E: std::fmt::Display>(tmp: &Path, e: E) -> std::io::Error {
    std::io::Error::other(format!("cannot write {}: {e}", tmp.display()))
}

/// The temporary a figure is drawn to (`NAME.tmp.png`: the encoder takes
/// the format from the extension; removed if the figure is not committed,
/// [`crate::sink::atomic::Pending`]), and its final path; the drawn figure
/// is put in place with [`crate::sink::atomic::Pending::commit`].
pub fn paths(dir: &Path, name: &str) -> std::io::Result<(crate::sink::atomic::Pending, PathBuf)> {
    let tmp = crate::sink::atomic::Pending::new(&dir.join(format!("{name}.tmp.png")))?;
    Ok((tmp, dir.join(format!("{name}.png"))))
}

/// Colour of a label: the pure phases have fixed colours (centred blue,
/// bumping orange, forward whirl green, backward whirl red); mixes take
/// further colours in order of first use (`index` among the mixes).
pub fn label_colour(label: &str, mix_index: usize) -> RGBColor {
    match label {
        "centred" => RGBColor(31, 119, 180),
        "bumping" => RGBColor(255, 127, 14),
        "forward-whirl" => RGBColor(44, 160, 44),
        "backward-whirl" => RGBColor(214, 39, 40),
        _ => {
            const MIX: [RGBColor; 6] = [
                RGBColor(148, 103, 189),
                RGBColor(140, 86, 75),
                RGBColor(227, 119, 194),
                RGBColor(188, 189, 34),
                RGBColor(23, 190, 207),
                RGBColor(127, 127, 127),
            ];
            MIX[mix_index % MIX.len()]
        }
    }
}

/// The title's font size: 19, or smaller (down to 11) where a long sweep
/// name would run off a figure `width` wide.
pub(crate) fn title_size(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    title: &str,
    width: u32,
) -> f64 {
    let mut size = 19.0;
    while size > 11.0 {
        let fits = area
            .estimate_text_size(title, &TextStyle::from((FAMILY, size).into_font()))
            .map(|(tw, _)| tw + 20 <= width)
            .unwrap_or(true);
        if fits {
            break;
        }
        size -= 1.0;
    }
    size
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::prelude::IntoDrawingArea;

    /// A long sweep name shrinks the title until its estimated width fits
    /// the figure; a short one keeps the full size.
    #[test]
    fn long_titles_shrink_to_fit_the_figure() {
        init_font();
        let dir = std::env::temp_dir().join(format!("drillsim-title-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let path = dir.join("t.png");
        let area = BitMapBackend::new(&path, (720, 40)).into_drawing_area();
        let long = "sweep-fig-4.3a-rig-quasi-static-contact-damping: characteristic diagram (rho once per revolution)";
        let size = title_size(&area, long, 720);
        let (w, _) = area
            .estimate_text_size(long, &TextStyle::from((FAMILY, size).into_font()))
            .expect("estimate");
        assert!(size < 19.0 && w + 20 <= 720, "size {size}, width {w}");
        assert_eq!(
            title_size(&area, "sweep: characteristic diagram", 720),
            19.0
        );
        drop(area);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
