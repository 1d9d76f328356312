//! A calibration's output folder: its identity (`manifest.json`: the
//! hashes of the spec, the rig file and the observations' scenarios) and
//! the evaluations kept as they are made (`points/NNNNN.json`, each written
//! atomically), so that an interrupted calibration resumes and a folder of
//! another calibration is refused.

use super::Error;
use crate::sink::guard::{self, FolderLock};
use std::path::{Path, PathBuf};

/// What a calibration folder belongs to.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Identity {
    /// FNV-1a hash of the spec's text.
    pub spec: String,
    /// FNV-1a hash of the rig file's text.
    pub rig: String,
    /// FNV-1a hash of each observation's scenario text, in order.
    pub scenarios: Vec<String>,
}

impl Identity {
    /// The identity of a calibration with these inputs.
    pub fn of(spec: &str, rig: &str, scenarios: &[&str]) -> Identity {
        let h = |t: &str| format!("{:016x}", crate::scenario::fnv1a(t.as_bytes()));
        Identity {
            spec: h(spec),
            rig: h(rig),
            scenarios: scenarios.iter().map(|t| h(t)).collect(),
        }
    }
}

/// One kept evaluation (`points/NNNNN.json`). Numbers are kept as Rust
/// writes them (the shortest text that reads back to the same bits, `NaN`
/// where a run diverged): JSON numbers do not read back exactly, and a
/// resumed calibration must give the same report to the bit.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct Kept {
    values: Vec<String>,
    metrics: Vec<String>,
    chi2: String,
}

fn text(x: &f64) -> String {
    format!("{x:?}")
}

fn number(s: &str, path: &Path) -> Result<f64, Error> {
    s.parse()
        .map_err(|_| Error::input(format!("{}: `{s}` is not a number", path.display())))
}

/// The file of candidate `i` in `points/`.
fn point_name(i: usize) -> String {
    format!("{i:05}.json")
}

/// The output folder, locked while the calibration runs.
#[derive(Debug)]
pub struct Folder {
    dir: PathBuf,
    _lock: FolderLock,
}

/// The files a calibration writes at the top of its folder.
pub const FILES: [&str; 3] = ["manifest.json", "calibration.json", "calibration.md"];

impl Folder {
    /// Creates or reopens `dir` for a calibration of `identity` with
    /// `points` candidates whose calibrated rig is `rig_name`: refused
    /// before any work if it holds another calibration, or anything but a
    /// regular file (a link, a FIFO, ...) where one of its files is to be
    /// written (the outputs, `RIG.toml`, `RIG.urdf`, `points/` and each
    /// point file, with their temporaries).
    pub fn open(
        dir: &Path,
        identity: &Identity,
        rig_name: &str,
        points: usize,
    ) -> Result<Folder, Error> {
        let rig_files = [format!("{rig_name}.toml"), format!("{rig_name}.urdf")];
        let mut names: Vec<&str> = FILES.to_vec();
        names.extend(rig_files.iter().map(String::as_str));
        guard::check_folder(dir, &names).map_err(Error::input)?;
        let files: Vec<String> = (0..points).map(point_name).collect();
        guard::check_files_below(dir, Path::new("points"), &files).map_err(Error::input)?;
        let lock = FolderLock::acquire(dir).map_err(|e| Error {
            exit: e.exit(),
            msg: e.to_string(),
        })?;
        let manifest = dir.join("manifest.json");
        match crate::fsio::read_back(&manifest, crate::fsio::READ_BACK_MAX).map_err(Error::input)? {
            Some(bytes) => {
                let old: Identity = serde_json::from_slice(&bytes).map_err(|e| {
                    Error::input(format!("{}: unreadable manifest: {e}", manifest.display()))
                })?;
                if &old != identity {
                    return Err(Error::input(format!(
                        "{} holds a calibration of another spec, rig file or scenario; use another --out or remove it",
                        dir.display()
                    )));
                }
            }
            None => {
                let text = serde_json::to_string_pretty(identity).unwrap_or_default() + "\n";
                crate::sink::write_atomic(&manifest, text.as_bytes()).map_err(Error::io)?;
            }
        }
        guard::create_subfolder(dir, Path::new("points")).map_err(Error::io)?;
        Ok(Folder {
            dir: dir.to_path_buf(),
            _lock: lock,
        })
    }

    fn path(&self, i: usize) -> PathBuf {
        self.dir.join("points").join(point_name(i))
    }

    /// The metrics kept for each grid point (`None`: not evaluated yet, or
    /// kept for other values, which cannot happen under one identity).
    pub fn kept(&self, points: &[Vec<f64>]) -> Result<Vec<Option<Vec<f64>>>, Error> {
        points
            .iter()
            .enumerate()
            .map(|(i, values)| {
                let path = self.path(i);
                let read = crate::fsio::read_back(&path, crate::fsio::READ_BACK_MAX);
                let Some(bytes) = read.map_err(Error::input)? else {
                    return Ok(None);
                };
                let k: Kept = serde_json::from_slice(&bytes).map_err(|e| {
                    Error::input(format!("{}: unreadable evaluation: {e}", path.display()))
                })?;
                let kept: Vec<f64> = k
                    .values
                    .iter()
                    .map(|v| number(v, &path))
                    .collect::<Result<_, _>>()?;
                if &kept != values {
                    return Ok(None);
                }
                let metrics = k.metrics.iter().map(|m| number(m, &path));
                Ok(Some(metrics.collect::<Result<_, _>>()?))
            })
            .collect()
    }

    /// Keeps the evaluation of grid point `i`.
    pub fn keep(&self, i: usize, values: &[f64], metrics: &[f64], chi2: f64) -> Result<(), Error> {
        let k = Kept {
            values: values.iter().map(text).collect(),
            metrics: metrics.iter().map(text).collect(),
            chi2: text(&chi2),
        };
        let text = serde_json::to_string(&k).unwrap_or_default() + "\n";
        crate::sink::write_atomic(&self.path(i), text.as_bytes()).map_err(Error::io)
    }
}
