//! Sending a recording's layout ([`super::blueprint`]) once the rig's shapes of
//! every run are known, with the 3-D views' eyes framed on them.
//!
//! Rerun 0.36's Rust blueprint API has no setter for a 3-D view's eye
//! (`EyeControls3D`), so the layout's messages are captured from
//! [`Blueprint::send`] into memory, an `EyeControls3D` per 3-D view is logged
//! into the same blueprint store at `VIEW_PATH/EyeControls3D` (where the
//! Python API puts it), and the whole is sent with
//! [`RecordingStream::send_blueprint`], activated once complete. The viewer
//! clones the blueprint it activates, so the eyes must be in it before the
//! activation: the layout is sent once, when the last run's shapes arrive (or
//! without eyes when the recording closes before that).

use super::blueprint::blueprint;
use super::framing::Eye;
use crate::record::RigGeometry;
use re_sdk::blueprint::{Blueprint, BlueprintActivation};
use re_sdk::external::re_log_types::{BlueprintActivationCommand, LogMsg};
use re_sdk::{EntityPath, RecordingStream, RecordingStreamBuilder};
use re_sdk_types::blueprint::archetypes::EyeControls3D;
use re_sdk_types::blueprint::components::Eye3DKind;

/// The layout of one recording, sent when every run's shapes are known.
pub(super) struct Layout {
    app_id: &'static str,
    roots: Vec<String>,
    labels: Vec<String>,
    geometries: Vec<Option<RigGeometry>>,
    sent: bool,
}

impl Layout {
    /// The layout of runs logged under `roots`, labelled `labels`.
    pub(super) fn new(app_id: &'static str, roots: &[String], labels: &[String]) -> Self {
        Layout {
            app_id,
            roots: roots.to_vec(),
            labels: labels.to_vec(),
            geometries: vec![None; roots.len()],
            sent: false,
        }
    }

    /// Notes run `index`'s shapes; sends the layout to `stream` when they were
    /// the last ones missing.
    pub(super) fn set_geometry(
        &mut self,
        index: usize,
        g: &RigGeometry,
        stream: &RecordingStream,
    ) -> Result<(), Box<dyn std::error::Error>> {
        if let Some(slot) = self.geometries.get_mut(index) {
            *slot = Some(g.clone());
        }
        if self.geometries.iter().all(Option::is_some) {
            self.send(stream)?;
        }
        Ok(())
    }

    /// Sends the layout (framed where shapes are known) unless already sent.
    pub(super) fn send(
        &mut self,
        stream: &RecordingStream,
    ) -> Result<(), Box<dyn std::error::Error>> {
        if self.sent {
            return Ok(());
        }
        let (bp, eyes) = blueprint(&self.roots, &self.labels, &self.geometries);
        let (msgs, cmd) = messages(self.app_id, &bp, &eyes)?;
        stream.send_blueprint(msgs, cmd);
        self.sent = true;
        Ok(())
    }
}

/// The eye as Rerun's blueprint property: an orbital eye, up +z.
fn eye_controls(e: &Eye) -> EyeControls3D {
    let f = |v: [f64; 3]| [v[0] as f32, v[1] as f32, v[2] as f32];
    EyeControls3D::new()
        .with_kind(Eye3DKind::Orbital)
        .with_position(f(e.position))
        .with_look_target(f(e.target))
        .with_eye_up([0.0f32, 0.0, 1.0])
}

/// The messages of blueprint `bp` with the `eyes` of its 3-D views, and the
/// command that activates it (as the active and the default layout).
pub fn messages(
    app_id: &'static str,
    bp: &Blueprint,
    eyes: &[(EntityPath, Eye)],
) -> Result<(Vec<LogMsg>, BlueprintActivationCommand), Box<dyn std::error::Error>> {
    // Blueprint::send records the blueprint store's messages and its
    // activation command into the capturing stream's sink.
    let (capture, storage) = RecordingStreamBuilder::new(app_id).memory()?;
    bp.send(
        &capture,
        BlueprintActivation {
            make_active: true,
            make_default: true,
        },
    )?;
    capture.flush_blocking()?;
    let mut msgs = Vec::new();
    let mut cmd = None;
    for m in storage.take() {
        match m {
            LogMsg::BlueprintActivationCommand(c) => cmd = Some(c),
            m if m.store_id().is_blueprint() => msgs.push(m),
            _ => {} // the capturing stream's own store info
        }
    }
    let cmd = cmd.ok_or("the blueprint sent no activation command (rerun API changed?)")?;
    // The eyes, logged into the same blueprint store (same id, same
    // "blueprint" timeline as the layout).
    let (bp_stream, storage) = RecordingStreamBuilder::new(app_id)
        .recording_id(cmd.blueprint_id.recording_id().clone())
        .blueprint()
        .memory()?;
    bp_stream.set_time_sequence("blueprint", 0);
    for (path, eye) in eyes {
        bp_stream.log(format!("{path}/EyeControls3D"), &eye_controls(eye))?;
    }
    bp_stream.flush_blocking()?;
    msgs.extend(
        storage
            .take()
            .into_iter()
            .filter(|m| matches!(m, LogMsg::ArrowMsg(id, _) if *id == cmd.blueprint_id)),
    );
    Ok((msgs, cmd))
}
