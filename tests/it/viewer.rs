//! Recordings opened in the real Rerun viewer: the viewer of the pinned
//! `rerun-sdk` wheel runs headless (software Vulkan: Debian's
//! `mesa-vulkan-drivers`), the recording is logged into it and screenshots
//! of the whole viewer and of each 3-D and 2-D view are taken
//! (`tests/it/viewer_shot.py`). The pictures are checked: the views are not
//! uniform, the 3-D views have the eyes the blueprint sets, the rig's bodies
//! are in frame where they belong (found by their colours,
//! [`drillsim::sink::rerun::palette`]), and the orbit view shows the
//! clearance circle.
//!
//! With `DRILLSIM_UPDATE_SHOTS=1` the viewer's screenshots are also written
//! to `docs/screenshots/` (the pictures in the README); otherwise they stay
//! in the test's temporary folder. If the viewer cannot start, the test fails
//! saying why; it never skips. The driver is set up by the test itself
//! ([`crate::support::vulkan_driver`]: installed as root with `apt-get` when
//! missing), and a viewer that reports it cannot render fails the test within
//! seconds with the command that fixes it, not after [`TIMEOUT_S`].

use crate::rerun_client::{free_port, venv};
use crate::support::{drillsim, tmpdir};
use drillsim::sink::rerun::palette;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

/// One headless viewer at a time (software rendering takes both cores).
static VIEWER: Mutex<()> = Mutex::new(());

/// Seconds the screenshot script may take for one recording.
const TIMEOUT_S: u32 = 400;

/// The script's view of one view: its title, picture and colours found.
struct View<'a>(&'a Value);

/// Where a colour was found in a view's picture.
struct Found {
    /// Share of the view's pixels.
    share: f64,
    /// Bounding box `[x0, x1, y0, y1]`, fractions of the view's size.
    bbox: [f64; 4],
    /// Centre `[x, y]`, fractions.
    centre: [f64; 2],
    /// Median distance from the centre (fraction of the smaller side), share
    /// of the pixels near it, sectors of 8 holding pixels.
    ring: [f64; 3],
}

impl View<'_> {
    fn title(&self) -> &str {
        self.0["title"].as_str().unwrap_or("")
    }

    fn colour(&self, name: &str) -> Option<Found> {
        let c = &self.0["colours"][name];
        let count = c["count"].as_f64()?;
        if count == 0.0 {
            return None;
        }
        let size = &self.0["size"];
        let pixels = size[0].as_f64()? * size[1].as_f64()?;
        let f = |v: &Value, i: usize| v[i].as_f64().unwrap();
        Some(Found {
            share: count / pixels,
            bbox: [0, 1, 2, 3].map(|i| f(&c["box"], i)),
            centre: [0, 1].map(|i| f(&c["centre"], i)),
            ring: [0, 1, 2].map(|i| f(&c["ring"], i)),
        })
    }

    /// The colour, which must be in the picture.
    fn must(&self, name: &str, what: &str) -> Found {
        self.colour(name).unwrap_or_else(|| {
            panic!(
                "{what}: no {name} pixels in the view {:?} ({})",
                self.title(),
                self.0["png"]
            )
        })
    }
}

fn palette_json() -> String {
    serde_json::json!({
        "top_disc": palette::TOP_DISC,
        "bottom_disc": palette::BOTTOM_DISC,
        "shell": palette::SHELL,
        "imbalance": palette::IMBALANCE,
    })
    .to_string()
}

/// Runs `scenario` with a saved recording, opens it in the headless viewer,
/// returns the script's report (and the folder of the screenshots).
fn shoot(scenario: &Path, name: &str) -> (Value, PathBuf) {
    // First the driver: without one the test fails here, at once, with the fix.
    crate::support::vulkan_driver();
    let d = tmpdir(name);
    let o = drillsim()
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .arg("run")
        .arg(scenario)
        .arg("--out")
        .arg(d.join("o"))
        .args(["--rerun", "save", "--quiet"])
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "drillsim run {}: {}",
        scenario.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    let rrd = d.join("o/recording.rrd");
    let python = crate::support::python_checked("pillow==13.0.0", "import PIL, numpy");
    // The viewer the script spawns is the wheel's `rerun`, found on PATH.
    let bin = venv().join("bin");
    let path = std::env::join_paths(std::iter::once(bin.clone()).chain(std::env::split_paths(
        &std::env::var_os("PATH").unwrap_or_default(),
    )))
    .unwrap();
    let shots = d.join("shots");
    let _one = VIEWER.lock().unwrap_or_else(|e| e.into_inner());
    let o = Command::new(python)
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/it/viewer_shot.py"))
        .arg(&rrd)
        .arg(&shots)
        .arg(free_port().to_string())
        .arg(TIMEOUT_S.to_string())
        .arg(palette_json())
        .env("PATH", path)
        .env("XDG_RUNTIME_DIR", &d)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "the Rerun viewer gave no screenshots of {} ({:?}):\n{}",
        rrd.display(),
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
    let report: Value = serde_json::from_slice(&o.stdout).unwrap_or_else(|e| {
        panic!(
            "viewer_shot.py's report: {e}\n{}",
            String::from_utf8_lossy(&o.stdout)
        )
    });
    if std::env::var("DRILLSIM_UPDATE_SHOTS").as_deref() == Ok("1") {
        let docs = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/screenshots");
        std::fs::create_dir_all(&docs).unwrap();
        std::fs::copy(shots.join("viewer.png"), docs.join(format!("{name}.png"))).unwrap();
    }
    (report, shots)
}

/// The view titled `title`.
fn view<'a>(report: &'a Value, title: &str) -> View<'a> {
    report["views"]
        .as_array()
        .unwrap()
        .iter()
        .map(View)
        .find(|v| v.title() == title)
        .unwrap_or_else(|| panic!("no view {title:?} in the blueprint: {report}"))
}

/// Checks the pictures of one recording's views (`what` names it).
fn check(report: &Value, what: &str) {
    let inside = |b: [f64; 4]| b[0] > 0.0 && b[1] < 1.0 && b[2] > 0.0 && b[3] < 1.0;
    for v in report["views"].as_array().unwrap().iter().map(View) {
        let spread = v.0["spread"].as_f64().unwrap();
        assert!(
            spread > 10.0,
            "{what}: view {:?} is nearly uniform (colour spread {spread:.1})",
            v.title()
        );
        if v.0["class"] == "3D" {
            assert_eq!(v.0["eye"], true, "{what}: {:?} has no eye set", v.title());
        }
    }

    // The whole rig, from the side: the top disc at the top, the bottom disc
    // in its shell at the bottom, all of it in frame.
    let rig = view(report, "rig");
    let top = rig.must("top_disc", what);
    let bottom = rig.must("bottom_disc", what);
    let shell = rig.must("shell", what);
    assert!(
        top.centre[1] < 0.25 && bottom.centre[1] > 0.6 && shell.centre[1] > 0.6,
        "{what}: the rig view has the top disc at y = {:.2}, the bottom disc at {:.2}, \
         the shell at {:.2} (fractions of the height, 0 top)",
        top.centre[1],
        bottom.centre[1],
        shell.centre[1]
    );
    assert!(
        (shell.centre[0] - bottom.centre[0]).abs() < 0.1
            && (shell.centre[1] - bottom.centre[1]).abs() < 0.1,
        "{what}: the bottom disc is not in its shell in the rig view"
    );
    for (name, f) in [("top disc", &top), ("shell", &shell)] {
        assert!(
            inside(f.bbox),
            "{what}: the {name} runs out of the rig view ({:?})",
            f.bbox
        );
    }
    assert!(
        bottom.share > 2e-4 && top.share > 2e-3,
        "{what}: the discs are specks in the rig view ({:.4}, {:.4} of the pixels)",
        top.share,
        bottom.share
    );
    // The whole rig takes most of the view's height.
    assert!(
        shell.bbox[3] - top.bbox[2] > 0.6,
        "{what}: the rig spans {:.2} of the view's height",
        shell.bbox[3] - top.bbox[2]
    );

    // The close-up: the bottom disc large in the middle, the shell around it,
    // no top disc.
    let close = view(report, "disc and shell");
    let disc = close.must("bottom_disc", what);
    let wall = close.must("shell", what);
    assert!(
        disc.share > 0.03 && disc.centre.iter().all(|c| (0.3..0.7).contains(c)),
        "{what}: the close-up shows the bottom disc on {:.3} of its pixels, centred at {:?}",
        disc.share,
        disc.centre
    );
    assert!(
        wall.bbox[0] < disc.bbox[0] && wall.bbox[1] > disc.bbox[1],
        "{what}: the shell does not surround the disc in the close-up ({:?} vs {:?})",
        wall.bbox,
        disc.bbox
    );
    assert!(
        close.colour("top_disc").is_none(),
        "{what}: the close-up shows the top disc"
    );

    // The orbit: the clearance circle, whole, centred.
    let orbit = view(report, "orbit (top view, x right, y up)");
    let circle = orbit.must("shell", what);
    assert!(
        circle.ring[2] == 8.0
            && circle.ring[1] > 0.7
            && circle.ring[0] > 0.2
            && circle.centre.iter().all(|c| (0.4..0.6).contains(c)),
        "{what}: the orbit view's clearance circle is not a whole centred ring \
         (radius {:.2} of the view, {:.2} of its pixels near it, {} of 8 sectors, centre {:?})",
        circle.ring[0],
        circle.ring[1],
        circle.ring[2],
        circle.centre
    );
}

#[test]
fn default_rig_recording_in_the_viewer_shows_the_whole_rig_the_contact_and_the_orbit() {
    let (report, shots) = shoot(Path::new("scenarios/default.toml"), "default");
    check(&report, "default rig");
    // The rig's unbalanced mass rides on the bottom disc in the close-up.
    let close = view(&report, "disc and shell");
    assert!(
        close.colour("imbalance").is_some(),
        "default rig: no unbalanced mass in the close-up ({})",
        shots.display()
    );
}

#[test]
fn rom_recording_in_the_viewer_shows_the_whole_rig_and_the_orbit() {
    let (report, _) = shoot(Path::new("scenarios/fig-3.7.toml"), "rom-fig-3.7");
    check(&report, "rom.liao4 (fig-3.7)");
}
