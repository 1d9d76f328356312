//! A Rerun recording: one `.rrd` file (written as `FILE.tmp`, renamed when
//! closed) or a viewer stream, holding one or several runs, with the
//! fall-back to a file when no viewer can be reached.

use super::layout::Layout;
use super::sink::{io_err, RerunSink};
use super::target::{check_file, viewer_hint, viewer_listens, Destination, RecordingError};
use crate::record::RunInfo;
use crate::sink::atomic::Pending;
use re_sdk::{RecordingStream, RecordingStreamBuilder};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// The application id of drillsim's recordings (a viewer keys layouts by it).
pub const APP_ID: &str = "drillsim";

/// The colours of the runs of a comparison, in order.
const RUN_COLOURS: [[u8; 3]; 6] = [
    [31, 119, 180],
    [214, 39, 40],
    [44, 160, 44],
    [148, 103, 189],
    [255, 127, 14],
    [23, 190, 207],
];

/// An open recording: a file (written as `FILE.tmp`, renamed by [`Recording::close`])
/// or a viewer stream.
pub struct Recording {
    stream: RecordingStream,
    /// The temporary being written (removed unless committed) and the target.
    file: Option<(Pending, PathBuf)>,
    destination: Destination,
    roots: Vec<String>,
    labels: Vec<String>,
    layout: Arc<Mutex<Layout>>,
}

/// `name` as one entity-path part: letters, digits, `-`, `_` and `.` kept,
/// anything else (spaces, `/`) turned into `_`.
pub fn entity_part(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() {
        "_".into()
    } else {
        s
    }
}

impl Recording {
    /// Opens a recording for runs labelled `labels` (one run: logged at the
    /// root; several: under `LABEL/` each). A file destination is checked
    /// (folder exists and is writable) before anything is written.
    ///
    /// If no viewer can be spawned (`rerun` is not on `PATH`) or none listens
    /// at the connect URL, the recording is saved to `fallback` instead and
    /// the returned note says so (for stderr).
    pub fn open(
        destination: &Destination,
        fallback: &Path,
        labels: &[String],
        name: &str,
    ) -> Result<(Recording, Option<String>), RecordingError> {
        let roots: Vec<String> = if labels.len() > 1 {
            labels
                .iter()
                .map(|l| format!("{}/", entity_part(l)))
                .collect()
        } else {
            vec![String::new()]
        };
        let builder = || RecordingStreamBuilder::new(APP_ID).recording_name(name);
        let rerr = |what: String, e: &dyn std::fmt::Display| RecordingError {
            what,
            why: e.to_string(),
        };
        let save =
            |path: &Path| -> Result<(RecordingStream, Option<(Pending, PathBuf)>), RecordingError> {
                check_file(path)?;
                let tmp = Pending::new(&crate::sink::atomic::tmp_path(path))
                    .map_err(|e| rerr(path.display().to_string(), &e))?;
                let s = builder()
                    .save(tmp.path())
                    .map_err(|e| rerr(path.display().to_string(), &e))?;
                Ok((s, Some((tmp, path.to_path_buf()))))
            };
        let (stream, file, dest, note) = match destination {
            Destination::File(p) => {
                let (s, f) = save(p)?;
                (s, f, destination.clone(), None)
            }
            Destination::Connect(url) => match viewer_listens(url) {
                Ok(()) => {
                    let s = builder()
                        .connect_grpc_opts(url.clone())
                        .map_err(|e| rerr(url.clone(), &e))?;
                    (s, None, destination.clone(), None)
                }
                Err(why) => {
                    let (s, f) = save(fallback)?;
                    let note = format!(
                        "no Rerun viewer at {url}: {why}; saving the recording to {} instead \
                         (start a viewer with `rerun` first, or open the file with `rerun {}`)",
                        fallback.display(),
                        fallback.display()
                    );
                    (s, f, Destination::File(fallback.into()), Some(note))
                }
            },
            Destination::Spawn => {
                let opts = re_sdk::SpawnOptions {
                    wait_for_bind: true,
                    ..Default::default()
                };
                let url = format!("rerun+http://{}/proxy", opts.connect_addr());
                let why = match builder().spawn_opts(&opts) {
                    Ok(s) => match viewer_listens(&url) {
                        Ok(()) => Ok(s),
                        Err(e) => Err(format!(
                            "a viewer was started but does not listen at {url} ({e}; no display?)"
                        )),
                    },
                    Err(e) => Err(format!(
                        "cannot start a Rerun viewer ({}); {}",
                        e.to_string().lines().next().unwrap_or(""),
                        viewer_hint()
                    )),
                };
                match why {
                    Ok(s) => (s, None, destination.clone(), None),
                    Err(why) => {
                        let (s, f) = save(fallback)?;
                        let note = format!(
                            "{why}; saving the recording to {} instead",
                            fallback.display()
                        );
                        (s, f, Destination::File(fallback.into()), Some(note))
                    }
                }
            }
        };
        stream.set_log_time_enabled(false);
        stream.set_log_tick_enabled(false);
        let layout = Arc::new(Mutex::new(Layout::new(APP_ID, &roots, labels)));
        Ok((
            Recording {
                stream,
                file,
                destination: dest,
                roots,
                labels: labels.to_vec(),
                layout,
            },
            note,
        ))
    }

    /// Where the recording goes (after any fall-back).
    pub fn destination(&self) -> &Destination {
        &self.destination
    }

    /// A sink for run number `index` (its label given to [`Recording::open`]).
    pub fn sink(&self, index: usize, run: &RunInfo, frame_rate: f64) -> std::io::Result<RerunSink> {
        let root = self.roots.get(index).cloned().unwrap_or_default();
        let label = self.labels.get(index).cloned().unwrap_or_default();
        let colour = (self.roots.len() > 1).then(|| RUN_COLOURS[index % RUN_COLOURS.len()]);
        let layout = (self.layout.clone(), index);
        RerunSink::new(
            self.stream.clone(),
            root,
            label,
            colour,
            layout,
            run,
            frame_rate,
        )
    }

    /// Flushes everything; a file is completed (footer written) and renamed
    /// into place. Returns a warning for stderr when a viewer did not take all
    /// the data (the run's own outputs are unaffected).
    pub fn close(mut self) -> Result<Option<String>, std::io::Error> {
        // The layout, unframed where a run sent no shapes (it failed early).
        self.layout
            .lock()
            .map_err(|_| io_err("the layout's lock is poisoned"))?
            .send(&self.stream)
            .map_err(io_err)?;
        match self.file.take() {
            Some((tmp, target)) => {
                let flushed = self.stream.flush_blocking();
                self.stream.finalize_deferred_sinks();
                if let Err(e) = flushed {
                    // `tmp` goes when dropped here: no half-written file.
                    return Err(writer_failed(&tmp, e));
                }
                tmp.commit(&target)?;
                Ok(None)
            }
            None => Ok(self
                .stream
                .flush_with_timeout(Duration::from_secs(10))
                .err()
                .map(|e| {
                    format!(
                        "the recording did not reach {} completely: {e}",
                        self.destination
                    )
                })),
        }
    }
}

impl Drop for Recording {
    fn drop(&mut self) {
        // Not closed (an error on the way): leave no half-written file
        // (the temporary goes once the file sink has let it go).
        if let Some((tmp, _)) = self.file.take() {
            self.stream.finalize_deferred_sinks();
            drop(tmp);
        }
    }
}

/// The error of a file recording whose writer stopped: the Rerun file sink
/// does not pass on why ("File-writer thread shut down prematurely"), so
/// the temporary is written to once more and the system's answer (no space
/// left on device, file too large, ...) is the cause given.
fn writer_failed(tmp: &Path, e: impl std::fmt::Display) -> std::io::Error {
    use std::io::Write;
    let probe = std::fs::OpenOptions::new()
        .append(true)
        .open(tmp)
        .and_then(|mut f| {
            f.write_all(&[0u8; 1 << 16])?;
            f.sync_all()
        });
    match probe {
        Err(cause) => std::io::Error::new(
            cause.kind(),
            format!(
                "cannot write {}: {cause} (the Rerun file writer stopped: {e})",
                tmp.display()
            ),
        ),
        Ok(()) => io_err(format!(
            "cannot write {}: the Rerun file writer stopped ({e}), and a new write succeeds (was the disk full for a while?)",
            tmp.display()
        )),
    }
}
