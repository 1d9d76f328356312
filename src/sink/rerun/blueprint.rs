//! The layout a recording opens with: on the left the whole rig in 3-D beside
//! a close-up 3-D view of the bottom disc in its shell over the orbit, on the
//! right the key plots, the other plots and the run's documents in tabs.
//! With several runs (a comparison) each run gets its own 3-D and orbit views
//! and every plot overlays the runs. The 3-D views' eyes are framed on the
//! rig's shapes ([`super::framing`]).

use super::framing::{self, Eye};
use crate::record::RigGeometry;
use re_sdk::blueprint::components::PanelState;
use re_sdk::blueprint::{
    Blueprint, BlueprintPanel, ContainerLike, Horizontal, SelectionPanel, Spatial2DView,
    Spatial3DView, StateTimelineView, Tabs, TextDocumentView, TimePanel, TimeSeriesView, Vertical,
};
use re_sdk::EntityPath;

/// Width of a run's whole-rig view relative to its column of close-up and orbit.
pub const RIG_SHARE: f32 = 0.8;

/// The plots of a recording: entity under `plots/` and view title.
pub const PLOTS: [(&str, &str); 14] = [
    ("rho", "ρ radial position [m]"),
    ("forces", "contact forces F_n, F_t [N]"),
    ("twist", "twist α − θ [rad]"),
    ("rho_dot", "ρ̇ radial velocity [m/s]"),
    ("whirl", "whirl angle [rad]"),
    ("theta", "θ top disc [rad]"),
    ("alpha", "α bottom disc [rad]"),
    ("phi", "φ bending angle [rad]"),
    ("friction_ratio", "F_t / F_n (in contact)"),
    ("state", "contact state 0 free, 1 stick, 2 slip"),
    ("energy", "energy [J]"),
    ("drive_torque", "drive torque [N m]"),
    ("whirl_rate", "whirl rate [rad/s]"),
    ("alpha_dot", "α̇ spin rate [rad/s]"),
];

/// How many of [`PLOTS`] are shown beside the 3-D view (the rest are in tabs).
const KEY_PLOTS: usize = 3;

fn plot(name: &str, title: &str, roots: &[String]) -> ContainerLike {
    TimeSeriesView::new(title)
        .with_origin("/")
        .with_contents(roots.iter().map(|r| format!("+ /{r}plots/{name}")))
        .into()
}

/// A 3-D view as a container item, with its blueprint path (where its
/// `EyeControls3D` property goes).
fn spatial(view: Spatial3DView) -> (ContainerLike, EntityPath) {
    let c: ContainerLike = view.into();
    let path = match &c {
        ContainerLike::View(v) => v.blueprint_path(),
        _ => unreachable!("a Spatial3DView converts to ContainerLike::View"),
    };
    (c, path)
}

/// The layout for runs logged under `roots` (`""` for a single run, `"NAME/"`
/// per run of a comparison); `labels` name the runs in view titles and
/// `geometries` (one per run, where known) frame each run's 3-D views.
/// Returns the layout and the eyes of its 3-D views (blueprint path, eye).
pub fn blueprint(
    roots: &[String],
    labels: &[String],
    geometries: &[Option<RigGeometry>],
) -> (Blueprint, Vec<(EntityPath, Eye)>) {
    let title = |what: &str, i: usize| {
        if roots.len() > 1 {
            format!("{what}: {}", labels[i])
        } else {
            what.to_string()
        }
    };
    let mut eyes = Vec::new();
    let runs: Vec<ContainerLike> = roots
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let g = geometries.get(i).and_then(Option::as_ref);
            let (rig, rig_path) =
                spatial(Spatial3DView::new(title("rig", i)).with_origin(format!("/{r}rig")));
            let (close, close_path) = spatial(
                Spatial3DView::new(title("disc and shell", i)).with_origin(format!("/{r}rig")),
            );
            if let Some(g) = g {
                eyes.push((rig_path, framing::whole_rig(g)));
                eyes.push((close_path, framing::close_up(g)));
            }
            let orbit = Spatial2DView::new(title("orbit (top view, x right, y up)", i))
                .with_origin(format!("/{r}orbit"))
                .into();
            Horizontal::new([rig, Vertical::new([close, orbit]).into()])
                .with_column_shares([RIG_SHARE, 1.0])
                .into()
        })
        .collect();
    let left = Horizontal::new(runs);

    let mut right: Vec<ContainerLike> = PLOTS[..KEY_PLOTS]
        .iter()
        .map(|(n, t)| plot(n, t, roots))
        .collect();
    right.push(
        StateTimelineView::new("contact state")
            .with_origin("/")
            .with_contents(roots.iter().map(|r| format!("+ /{r}plots/contact")))
            .into(),
    );
    let mut tabs: Vec<ContainerLike> = PLOTS[KEY_PLOTS..]
        .iter()
        .map(|(n, t)| plot(n, t, roots))
        .collect();
    for (i, r) in roots.iter().enumerate() {
        tabs.push(
            TextDocumentView::new(title("scenario", i))
                .with_origin(format!("/{r}docs/scenario"))
                .into(),
        );
        tabs.push(
            TextDocumentView::new(title("summary", i))
                .with_origin(format!("/{r}docs/summary"))
                .into(),
        );
    }
    right.push(Tabs::new(tabs).into());
    let right = Vertical::new(right).with_row_shares([2.0, 2.0, 2.0, 1.0, 3.0]);

    let bp =
        Blueprint::new(Horizontal::new([left.into(), right.into()]).with_column_shares([3.0, 2.0]))
            // The views get the whole window: the time panel shows its time
            // bar only, the other panels are collapsed; each opens with a click.
            .with_time_panel(
                TimePanel::new()
                    .with_timeline("sim_time")
                    .with_state(PanelState::Collapsed),
            )
            .with_blueprint_panel(BlueprintPanel::from_state(PanelState::Collapsed))
            .with_selection_panel(SelectionPanel::from_state(PanelState::Collapsed));
    (bp, eyes)
}
