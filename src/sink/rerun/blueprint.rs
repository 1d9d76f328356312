//! The layout a recording opens with: the 3-D rig and the orbit on the left,
//! the key plots on the right, the other plots and the run's documents in tabs.
//! With several runs (a comparison) each run gets its own 3-D and orbit view
//! and every plot overlays the runs.

use rerun::blueprint::{
    Blueprint, ContainerLike, Horizontal, Spatial2DView, Spatial3DView, StateTimelineView, Tabs,
    TextDocumentView, TimePanel, TimeSeriesView, Vertical,
};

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

/// The layout for runs logged under `roots` (`""` for a single run, `"NAME/"`
/// per run of a comparison); `labels` name the runs in view titles.
pub fn blueprint(roots: &[String], labels: &[String]) -> Blueprint {
    let title = |what: &str, i: usize| {
        if roots.len() > 1 {
            format!("{what}: {}", labels[i])
        } else {
            what.to_string()
        }
    };
    let rigs: Vec<ContainerLike> = roots
        .iter()
        .enumerate()
        .map(|(i, r)| {
            Spatial3DView::new(title("rig", i))
                .with_origin(format!("/{r}rig"))
                .into()
        })
        .collect();
    let orbits: Vec<ContainerLike> = roots
        .iter()
        .enumerate()
        .map(|(i, r)| {
            Spatial2DView::new(title("orbit (top view, x right, y up)", i))
                .with_origin(format!("/{r}orbit"))
                .into()
        })
        .collect();
    let left = Vertical::new([Horizontal::new(rigs).into(), Horizontal::new(orbits).into()])
        .with_row_shares([3.0, 2.0]);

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

    Blueprint::new(Horizontal::new([left.into(), right.into()]).with_column_shares([3.0, 2.0]))
        .with_time_panel(TimePanel::new().with_timeline("sim_time"))
}
