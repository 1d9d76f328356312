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
    let mut probe = path.as_os_str().to_owned();
    probe.push(".probe");
    let probe = PathBuf::from(probe);
    match std::fs::File::create(&probe) {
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
    fn missing_folder_is_refused() {
        let e = check_file(Path::new("/nonexistent-drillsim-folder/x.rrd")).unwrap_err();
        assert!(e.why.contains("does not exist"), "{e}");
    }
}
