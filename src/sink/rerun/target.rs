//! Where a recording goes: the `--rerun` / `[output] rerun` setting, its
//! resolution to a file, a spawned viewer or a running viewer, and the checks
//! made before a run starts.
//!
//! No Rerun types here: the scenario parser uses [`RerunTarget`] too.

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::time::Duration;

/// The file name of a recording saved without a name, in the run's folder.
pub const DEFAULT_FILE: &str = "recording.rrd";
/// The file name of a comparison of several runs saved without a name.
pub const DEFAULT_COMPARE_FILE: &str = "compare.rrd";
/// The address of a viewer started with `rerun` (its default gRPC port).
pub const DEFAULT_URL: &str = "rerun+http://127.0.0.1:9876/proxy";
/// The `rerun-sdk` / `rerun-cli` version that matches the crate this build uses.
pub const VIEWER_VERSION: &str = "0.36.3";

/// What the user asked for: `off`, `save[=FILE]`, `spawn` or `connect[=URL]`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RerunTarget {
    /// No recording.
    Off,
    /// Write an `.rrd` file (`None`: the default name in the output folder).
    Save(Option<PathBuf>),
    /// Start a viewer and stream to it.
    Spawn,
    /// Stream to a viewer that is already running (`None`: [`DEFAULT_URL`]).
    Connect(Option<String>),
}

impl FromStr for RerunTarget {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let (mode, arg) = match s.split_once('=') {
            Some((m, a)) => (m, Some(a)),
            None => (s, None),
        };
        let empty = |what: &str| format!("`{mode}=` needs a {what} after `=`");
        match (mode, arg) {
            ("off", None) => Ok(RerunTarget::Off),
            ("save", None) => Ok(RerunTarget::Save(None)),
            ("save", Some("")) => Err(empty("file name")),
            ("save", Some(f)) => Ok(RerunTarget::Save(Some(PathBuf::from(f)))),
            ("spawn", None) => Ok(RerunTarget::Spawn),
            ("connect", None) => Ok(RerunTarget::Connect(None)),
            ("connect", Some("")) => Err(empty("URL")),
            ("connect", Some(u)) => {
                socket_of(u)?;
                Ok(RerunTarget::Connect(Some(u.to_string())))
            }
            ("off" | "spawn", Some(_)) => Err(format!("`{mode}` takes no `=` value")),
            _ => Err(format!(
                "unknown recording mode `{s}`; known: off, save, save=FILE, spawn, connect, connect=URL"
            )),
        }
    }
}

impl fmt::Display for RerunTarget {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RerunTarget::Off => write!(f, "off"),
            RerunTarget::Save(None) => write!(f, "save"),
            RerunTarget::Save(Some(p)) => write!(f, "save={}", p.display()),
            RerunTarget::Spawn => write!(f, "spawn"),
            RerunTarget::Connect(None) => write!(f, "connect"),
            RerunTarget::Connect(Some(u)) => write!(f, "connect={u}"),
        }
    }
}

/// Where a recording is sent, resolved.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Destination {
    /// An `.rrd` file, written as `FILE.tmp` and renamed when complete.
    File(PathBuf),
    /// A viewer started from the `rerun` executable on `PATH`.
    Spawn,
    /// A running viewer at this gRPC proxy URL.
    Connect(String),
}

impl fmt::Display for Destination {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Destination::File(p) => write!(f, "{}", p.display()),
            Destination::Spawn => write!(f, "a spawned Rerun viewer"),
            Destination::Connect(u) => write!(f, "the Rerun viewer at {u}"),
        }
    }
}

impl RerunTarget {
    /// The destination: `None` for [`RerunTarget::Off`]; a file without a name
    /// becomes `default_file`; a relative file name given in a scenario is
    /// taken relative to `base` (`None`: as written, i.e. the working folder).
    pub fn destination(&self, default_file: &Path, base: Option<&Path>) -> Option<Destination> {
        match self {
            RerunTarget::Off => None,
            RerunTarget::Save(None) => Some(Destination::File(default_file.to_path_buf())),
            RerunTarget::Save(Some(p)) => Some(Destination::File(match base {
                Some(b) if p.is_relative() => b.join(p),
                _ => p.clone(),
            })),
            RerunTarget::Spawn => Some(Destination::Spawn),
            RerunTarget::Connect(u) => Some(Destination::Connect(
                u.clone().unwrap_or_else(|| DEFAULT_URL.to_string()),
            )),
        }
    }
}

/// A recording that cannot be made: what and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecordingError {
    /// What was asked for (a path, a URL).
    pub what: String,
    /// Why it cannot be done, in words.
    pub why: String,
}

impl fmt::Display for RecordingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "cannot record to {}: {}", self.what, self.why)
    }
}

impl std::error::Error for RecordingError {}

/// Checks that a recording file can be written at `path`: its folder exists,
/// is a folder and takes a new file (a probe file is created and removed);
/// `path` itself is not a folder.
pub fn check_file(path: &Path) -> Result<(), RecordingError> {
    let err = |why: String| RecordingError {
        what: path.display().to_string(),
        why,
    };
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !parent.exists() {
        return Err(err(format!(
            "the folder {} does not exist (create it first)",
            parent.display()
        )));
    }
    if !parent.is_dir() {
        return Err(err(format!("{} is not a folder", parent.display())));
    }
    if path.is_dir() {
        return Err(err("that is a folder, not a file name".into()));
    }
    crate::sink::guard::check_target(path).map_err(|e| err(e.why))?;
    let mut probe = path.as_os_str().to_owned();
    probe.push(".probe");
    let probe = PathBuf::from(probe);
    match crate::sink::guard::create_tmp(&probe) {
        Ok(_) => {
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        Err(e) => Err(err(format!(
            "the folder {} is not writable ({e})",
            parent.display()
        ))),
    }
}

/// The socket address of a `rerun+http://HOST:PORT/proxy` URL.
pub fn socket_of(url: &str) -> Result<String, String> {
    let rest = ["rerun+http://", "rerun+https://", "rerun://", "http://"]
        .iter()
        .find_map(|p| url.strip_prefix(p))
        .ok_or_else(|| {
            format!("`{url}` is not a viewer URL; expected rerun+http://HOST:PORT/proxy")
        })?;
    let hostport = rest.split('/').next().unwrap_or("");
    if hostport.is_empty() {
        return Err(format!("`{url}` has no host"));
    }
    Ok(if hostport.contains(':') {
        hostport.to_string()
    } else {
        format!("{hostport}:9876")
    })
}

/// Whether something accepts TCP connections at the URL's address (within 1 s).
pub fn viewer_listens(url: &str) -> Result<(), String> {
    use std::net::{TcpStream, ToSocketAddrs};
    let addr = socket_of(url)?;
    let addrs: Vec<_> = addr
        .to_socket_addrs()
        .map_err(|e| format!("cannot resolve {addr}: {e}"))?
        .collect();
    let mut last = format!("{addr} resolves to no address");
    for a in addrs {
        match TcpStream::connect_timeout(&a, Duration::from_secs(1)) {
            Ok(_) => return Ok(()),
            Err(e) => last = format!("nothing listens at {a} ({e})"),
        }
    }
    Err(last)
}

/// One recording to make: which runs go into it, where it goes, and the file
/// it falls back to (also its default name).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Plan {
    /// Indices of the runs it holds, in order.
    pub runs: Vec<usize>,
    /// Where it goes.
    pub destination: Destination,
    /// The file spawn and connect fall back to.
    pub fallback: PathBuf,
}

/// The recordings of one command: the command line's `cli` target takes every
/// run into one recording (default file: `DEFAULT_FILE` in the run's folder,
/// or `DEFAULT_COMPARE_FILE` in `root` for several runs); without it, each run
/// whose scenario sets a target (`scenario_targets[i]`) gets its own, with file
/// names relative to its folder `dirs[i]`.
pub fn plan(
    cli: Option<&RerunTarget>,
    scenario_targets: &[Option<RerunTarget>],
    dirs: &[PathBuf],
    root: &Path,
) -> Vec<Plan> {
    match cli {
        Some(t) => {
            let fallback = if dirs.len() > 1 {
                root.join(DEFAULT_COMPARE_FILE)
            } else {
                dirs[0].join(DEFAULT_FILE)
            };
            // A file named on the command line may be a link to a regular
            // file: that file is written (see crate::sink::guard).
            t.destination(&fallback, None)
                .map(|d| match d {
                    Destination::File(f) if t != &RerunTarget::Save(None) => {
                        Destination::File(crate::sink::guard::explicit(&f))
                    }
                    d => d,
                })
                .map(|destination| Plan {
                    runs: (0..dirs.len()).collect(),
                    destination,
                    fallback,
                })
                .into_iter()
                .collect()
        }
        None => scenario_targets
            .iter()
            .zip(dirs)
            .enumerate()
            .filter_map(|(i, (t, dir))| {
                let fallback = dir.join(DEFAULT_FILE);
                let destination = t.as_ref()?.destination(&fallback, Some(dir))?;
                Some(Plan {
                    runs: vec![i],
                    destination,
                    fallback,
                })
            })
            .collect(),
    }
}

impl Plan {
    /// The folder this recording may create (the run's folder, or the one
    /// beside the runs for a comparison): that of the default file, unless
    /// the user named a file elsewhere, whose folder must exist already.
    pub fn folder_to_create(&self) -> Option<&Path> {
        match &self.destination {
            Destination::File(f) if f.parent() != self.fallback.parent() => None,
            _ => self.fallback.parent().filter(|p| !p.as_os_str().is_empty()),
        }
    }
}

/// How to get a viewer, for messages.
pub fn viewer_hint() -> String {
    format!(
        "get a viewer with `pip install rerun-sdk=={VIEWER_VERSION}` (it installs the `rerun` command) \
         or `cargo install rerun-cli --version {VIEWER_VERSION} --locked`"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn modes_parse_and_print_back() {
        for s in [
            "off",
            "save",
            "save=a/b.rrd",
            "spawn",
            "connect",
            "connect=rerun+http://127.0.0.1:9000/proxy",
        ] {
            let t: RerunTarget = s.parse().unwrap();
            assert_eq!(t.to_string(), s);
        }
        for bad in [
            "",
            "sav",
            "save=",
            "spawn=x",
            "connect=",
            "connect=localhost:1",
        ] {
            assert!(bad.parse::<RerunTarget>().is_err(), "{bad}");
        }
    }

    #[test]
    fn url_gives_host_and_port() {
        assert_eq!(socket_of(DEFAULT_URL).unwrap(), "127.0.0.1:9876");
        assert_eq!(
            socket_of("rerun+http://localhost/proxy").unwrap(),
            "localhost:9876"
        );
    }

    #[test]
    fn command_line_takes_every_run_scenarios_their_own() {
        let dirs = [PathBuf::from("o/a"), PathBuf::from("o/b")];
        let root = Path::new("o");
        let save: RerunTarget = "save".parse().unwrap();
        let p = plan(Some(&save), &[None, None], &dirs, root);
        assert_eq!(p.len(), 1);
        assert_eq!(p[0].runs, [0, 1]);
        assert_eq!(p[0].destination, Destination::File("o/compare.rrd".into()));
        assert_eq!(p[0].folder_to_create(), Some(root));
        let off: RerunTarget = "off".parse().unwrap();
        assert!(plan(Some(&off), &[Some(save.clone()), None], &dirs, root).is_empty());
        let named: RerunTarget = "save=x.rrd".parse().unwrap();
        let p = plan(None, &[None, Some(named)], &dirs, root);
        assert_eq!(p.len(), 1);
        assert_eq!(p[0].runs, [1]);
        assert_eq!(p[0].destination, Destination::File("o/b/x.rrd".into()));
        assert_eq!(p[0].folder_to_create(), Some(Path::new("o/b")));
        let elsewhere: RerunTarget = "save=/elsewhere/x.rrd".parse().unwrap();
        let p = plan(Some(&elsewhere), &[None], &dirs[..1], root);
        assert_eq!(p[0].folder_to_create(), None);
    }

    #[test]
    fn missing_folder_is_refused() {
        let e = check_file(Path::new("/nonexistent-drillsim-folder/x.rrd")).unwrap_err();
        assert!(e.why.contains("does not exist"), "{e}");
    }
}
