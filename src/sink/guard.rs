//! What drillsim may write onto, and one writer per output folder.
//!
//! # Write targets
//! A file drillsim writes (every output, `model --out`, `reduce --out`,
//! `--rerun save=FILE`, the plots) replaces its target only if the target is
//! **absent or a regular file**. A folder, a FIFO, a socket, a character or
//! block device is refused ([`check_target`]) before any work, naming the
//! path and what it is.
//!
//! **Symbolic links**: a file the user names on the command line
//! (`model --out`, `reduce --out`, `--rerun save=FILE`) may be a link to a
//! regular file: the link is kept and the file it points to is replaced
//! (atomically, beside that file; [`explicit`]). Every other link is
//! refused: the files drillsim names itself inside an output folder
//! (`samples.csv`, `points/000001.json`, ...) are never written through a
//! link, so an output folder cannot send a write elsewhere. A stale
//! temporary (`FILE.tmp`) is removed, never followed ([`create_tmp`]).
//!
//! # The output-folder lock
//! `run`, `sweep`, `merge` and `validate` hold an advisory lock
//! ([`FolderLock`], `flock(2)` through `fs4`) on the file [`LOCK_FILE`] in
//! their output folder for as long as they write there; the file holds the
//! holder's process id. A second writer into the same folder refuses at once
//! ([`LockError`]) naming the folder and that process, with exit code
//! [`Exit::Locked`]. The lock file stays in the folder (removing it
//! would let two writers lock two different files); it is empty of meaning
//! once no process holds its lock.

use crate::exit::{io_at, Exit};
use crate::fsio::kind_of;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The lock file in an output folder.
pub const LOCK_FILE: &str = ".drillsim.lock";

/// The files a run writes into its folder (outputs, plots, the default
/// recording); each is checked with its temporary before the run.
pub const RUN_FILES: [&str; 8] = [
    "samples.csv",
    "frames.csv",
    "summary.json",
    "recording.rrd",
    "orbit.png",
    "rho.png",
    "phase-portrait.png",
    "spectra.png",
];

/// The files a sweep (or merge) writes into its folder besides `points/`.
pub const SWEEP_FILES: [&str; 8] = [
    "manifest.json",
    "runs.csv",
    "poincare.csv",
    "shares.csv",
    "sweep.json",
    "characteristic.png",
    "extremes.png",
    "phase-map.png",
];

/// A write target that is refused: the path and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TargetError {
    /// The path.
    pub path: PathBuf,
    /// What it is and the rule, in words.
    pub why: String,
}

impl std::fmt::Display for TargetError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "refusing to write {}: {}", self.path.display(), self.why)
    }
}

impl std::error::Error for TargetError {}

impl From<TargetError> for std::io::Error {
    fn from(e: TargetError) -> Self {
        std::io::Error::new(std::io::ErrorKind::InvalidInput, e.to_string())
    }
}

/// Checks that `path` may be written: absent, or a regular file (not a
/// link). Anything else is refused with what it is.
pub fn check_target(path: &Path) -> Result<(), TargetError> {
    let Ok(meta) = std::fs::symlink_metadata(path) else {
        // Absent (or unreadable: the write itself will say why).
        return Ok(());
    };
    let t = meta.file_type();
    if t.is_file() {
        return Ok(());
    }
    let why = if t.is_symlink() {
        let to = match std::fs::metadata(path) {
            Ok(m) => kind_of(m.file_type()),
            Err(_) => "nothing (dangling)",
        };
        format!(
            "it is a symbolic link (to {to}); drillsim writes through a link only to a regular file named on the command line"
        )
    } else {
        format!("it is {}, not a regular file", kind_of(t))
    };
    Err(TargetError {
        path: path.to_path_buf(),
        why,
    })
}

/// The file to write for a path the user named on the command line: a
/// symbolic link to a regular file resolves to that file (the link is
/// kept); any other path is returned as it is (and [`check_target`] judges
/// it).
pub fn explicit(path: &Path) -> PathBuf {
    let is_link = std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink());
    if is_link && std::fs::metadata(path).is_ok_and(|m| m.is_file()) {
        if let Ok(p) = std::fs::canonicalize(path) {
            return p;
        }
    }
    path.to_path_buf()
}

/// [`explicit`] then [`check_target`]: the file to write for a path named on
/// the command line, or why it is refused.
pub fn check_user_target(path: &Path) -> Result<PathBuf, TargetError> {
    let p = explicit(path);
    check_target(&p).map_err(|e| TargetError {
        path: path.to_path_buf(),
        why: e.why,
    })?;
    Ok(p)
}

/// The temporary beside `target`: `target.tmp`.
pub fn tmp_of(target: &Path) -> PathBuf {
    let mut s = target.as_os_str().to_owned();
    s.push(".tmp");
    PathBuf::from(s)
}

/// Removes a stale temporary left by an interrupted run, if it is a regular
/// file or a link (the link itself, never what it points to); refuses
/// anything else.
pub fn clear_stale_tmp(tmp: &Path) -> std::io::Result<()> {
    match std::fs::symlink_metadata(tmp) {
        Err(_) => Ok(()),
        Ok(m) if m.file_type().is_file() || m.file_type().is_symlink() => {
            std::fs::remove_file(tmp).map_err(crate::exit::at("remove the stale temporary", tmp))
        }
        Ok(m) => Err(TargetError {
            path: tmp.to_path_buf(),
            why: format!(
                "a stale temporary that is {}, not a regular file",
                kind_of(m.file_type())
            ),
        }
        .into()),
    }
}

/// Creates `tmp` afresh for writing: a stale one is removed first
/// ([`clear_stale_tmp`]) and the new one is created exclusively, so a link
/// planted under that name is never followed.
pub fn create_tmp(tmp: &Path) -> std::io::Result<File> {
    clear_stale_tmp(tmp)?;
    OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(tmp)
        .map_err(crate::exit::at("create", tmp))
}

/// Checks the files `names` (and their temporaries) in `dir` with
/// [`check_target`]; a missing folder passes.
pub fn check_folder(dir: &Path, names: &[&str]) -> Result<(), TargetError> {
    if !dir.is_dir() {
        return Ok(());
    }
    for n in names {
        let target = dir.join(n);
        check_target(&target)?;
        check_target(&tmp_of(&target))?;
        if let Some(stem) = n.strip_suffix(".png") {
            check_target(&dir.join(format!("{stem}.tmp.png")))?;
        }
    }
    Ok(())
}

/// Checks the folder `dir/sub` that drillsim names itself below an output
/// folder `dir` (a sweep's `points/`, a run's folder under `--out` with
/// several scenarios): absent, or a folder that is no symbolic link. A link
/// there (even to a folder) or anything else is refused: a write below an
/// output folder never goes through a link. `sub` may have several
/// components; each is checked.
pub fn check_subfolder(dir: &Path, sub: &Path) -> Result<(), TargetError> {
    let mut at = dir.to_path_buf();
    for c in sub.components() {
        at.push(c);
        match std::fs::symlink_metadata(&at) {
            Err(_) => return Ok(()),
            Ok(m) if m.file_type().is_dir() => {}
            Ok(m) => {
                let t = m.file_type();
                let why = if t.is_symlink() {
                    "it is a symbolic link: drillsim never writes through a link below an output folder; remove it".to_string()
                } else {
                    format!("it is {}, not a folder", kind_of(t))
                };
                return Err(TargetError { path: at, why });
            }
        }
    }
    Ok(())
}

/// Creates the folder `dir/sub` below the output folder `dir` (which must
/// exist), one component at a time, refusing a link or anything but a
/// folder at each ([`check_subfolder`]); returns its path.
pub fn create_subfolder(dir: &Path, sub: &Path) -> std::io::Result<PathBuf> {
    let mut at = dir.to_path_buf();
    for c in sub.components() {
        at.push(c);
        match std::fs::create_dir(&at) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
            Err(e) => return Err(io_at("create folder", &at, e)),
        }
        check_subfolder(dir, sub).map_err(std::io::Error::from)?;
    }
    Ok(at)
}

/// Checks every file `names` (and its temporary) in the folder `dir/sub`
/// below the output folder `dir`: the folder with [`check_subfolder`], each
/// file with [`check_target`] (a missing folder passes).
pub fn check_files_below(dir: &Path, sub: &Path, names: &[String]) -> Result<(), TargetError> {
    check_subfolder(dir, sub)?;
    let d = dir.join(sub);
    if !d.is_dir() {
        return Ok(());
    }
    for n in names {
        let target = d.join(n);
        check_target(&target)?;
        check_target(&tmp_of(&target))?;
    }
    Ok(())
}

/// Creates the folder `dir` and its parents: an error names the folder
/// ("cannot create folder DIR: ...") and, where `dir` exists and is no
/// folder, what it is.
pub fn create_folder(dir: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| {
        let e = match std::fs::symlink_metadata(dir) {
            Ok(m) if !m.is_dir() => std::io::Error::new(
                e.kind(),
                format!("{e}: it is {}, not a folder", kind_of(m.file_type())),
            ),
            _ => e,
        };
        io_at("create folder", dir, e)
    })
}

/// Another process holds an output folder, or its lock cannot be taken.
#[derive(Debug)]
pub enum LockError {
    /// Another process writes there.
    Held {
        /// The folder.
        dir: PathBuf,
        /// Its process id, as its lock file says (if readable).
        pid: Option<u32>,
    },
    /// The folder or its lock file cannot be made.
    Io {
        /// The folder or the lock file.
        path: PathBuf,
        /// The error (its message names the path and the operation).
        error: std::io::Error,
    },
}

impl std::fmt::Display for LockError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LockError::Held { dir, pid } => {
                write!(f, "{} is in use: ", dir.display())?;
                match pid {
                    Some(p) => write!(f, "another drillsim (process {p}) writes there")?,
                    None => write!(f, "another process holds its lock")?,
                }
                write!(
                    f,
                    " (lock {}); wait for it to finish or use another --out",
                    dir.join(LOCK_FILE).display()
                )
            }
            LockError::Io { error, .. } => write!(f, "{error}"),
        }
    }
}

impl std::error::Error for LockError {}

impl LockError {
    /// [`Exit::Locked`] if another process holds the folder, [`Exit::Io`]
    /// if the folder or its lock cannot be made.
    pub fn exit(&self) -> Exit {
        match self {
            LockError::Held { .. } => Exit::Locked,
            LockError::Io { .. } => Exit::Io,
        }
    }
}

/// An exclusive advisory lock on an output folder, held until dropped.
#[derive(Debug)]
pub struct FolderLock {
    file: File,
    dir: PathBuf,
    /// The folders `acquire` created, deepest first.
    created: Vec<PathBuf>,
}

impl FolderLock {
    /// The folder held.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Creates `dir` if needed and locks it, without waiting: a folder that
    /// another process holds is refused with its process id.
    pub fn acquire(dir: &Path) -> Result<FolderLock, LockError> {
        use fs4::FileExt;
        let path = dir.join(LOCK_FILE);
        let io = |error: std::io::Error| LockError::Io {
            path: path.clone(),
            error: io_at("lock", &path, error),
        };
        let created: Vec<PathBuf> = dir
            .ancestors()
            .take_while(|a| !a.as_os_str().is_empty() && std::fs::symlink_metadata(a).is_err())
            .map(Path::to_path_buf)
            .collect();
        if let Err(error) = create_folder(dir) {
            // Leave nothing behind: the folders made before the failure go.
            for d in &created {
                let _ = std::fs::remove_dir(d);
            }
            return Err(LockError::Io {
                path: dir.to_path_buf(),
                error,
            });
        }
        check_target(&path).map_err(|e| LockError::Io {
            path: path.clone(),
            error: e.into(),
        })?;
        // A holder that removed the file between our open and our lock
        // would leave us a lock on a file no one else sees: retry then.
        for _ in 0..8 {
            let mut opts = OpenOptions::new();
            opts.read(true).write(true).create(true).truncate(false);
            #[cfg(unix)]
            {
                // Never through a link, never blocked on a FIFO planted there.
                use std::os::unix::fs::OpenOptionsExt;
                opts.custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK);
            }
            let file = opts.open(&path).map_err(io)?;
            if !file.metadata().map_err(io)?.is_file() {
                return Err(LockError::Io {
                    path: path.clone(),
                    error: TargetError {
                        path: path.clone(),
                        why: "it is not a regular file".into(),
                    }
                    .into(),
                });
            }
            match FileExt::try_lock(&file) {
                Ok(()) => {}
                Err(fs4::TryLockError::WouldBlock) => {
                    let pid = crate::fsio::read_back(&path, 64)
                        .ok()
                        .flatten()
                        .and_then(|b| String::from_utf8(b).ok())
                        .and_then(|s| s.trim().parse().ok());
                    return Err(LockError::Held {
                        dir: dir.to_path_buf(),
                        pid,
                    });
                }
                Err(fs4::TryLockError::Error(e)) => return Err(io(e)),
            }
            if !same_file(&file, &path) {
                continue;
            }
            let mut w = &file;
            file.set_len(0).map_err(io)?;
            writeln!(w, "{}", std::process::id()).map_err(io)?;
            w.flush().map_err(io)?;
            return Ok(FolderLock {
                file,
                dir: dir.to_path_buf(),
                created,
            });
        }
        Err(io(std::io::Error::other(
            "the lock file kept changing under us",
        )))
    }
}

impl FolderLock {
    /// Releases the lock of a command refused before it wrote anything:
    /// the lock file goes, and so do the folders [`FolderLock::acquire`]
    /// created (if still empty), so that a refusal leaves nothing behind.
    pub fn undo(self) {
        let created = self.created.clone();
        drop(self);
        for d in &created {
            let _ = std::fs::remove_dir(d);
        }
    }
}

/// Locks several folders (each once) in order; if one is held, those already
/// taken are undone ([`FolderLock::undo`]).
pub fn lock_all(dirs: &[&Path]) -> Result<Vec<FolderLock>, LockError> {
    let mut locks: Vec<FolderLock> = Vec::new();
    for d in dirs {
        if locks.iter().any(|l| l.dir == *d) {
            continue;
        }
        match FolderLock::acquire(d) {
            Ok(l) => locks.push(l),
            Err(e) => {
                locks.into_iter().rev().for_each(FolderLock::undo);
                return Err(e);
            }
        }
    }
    Ok(locks)
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        // Remove the file, then close it (which releases the lock): a process
        // that opened it meanwhile and then gets the lock finds the name no
        // longer its file and starts again (`acquire`), so no two hold it.
        let path = self.dir.join(LOCK_FILE);
        if same_file(&self.file, &path) {
            let _ = std::fs::remove_file(&path);
        }
    }
}

#[cfg(unix)]
fn same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_file: &File, _path: &Path) -> bool {
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmpdir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("drillsim-guard-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn regular_files_and_absent_paths_pass_others_are_refused() {
        let d = tmpdir("targets");
        let file = d.join("file");
        std::fs::write(&file, "x").unwrap();
        assert_eq!(check_target(&file), Ok(()));
        assert_eq!(check_target(&d.join("absent")), Ok(()));
        let e = check_target(&d).unwrap_err();
        assert!(e.why.contains("a folder"), "{e}");
        #[cfg(unix)]
        {
            let link = d.join("link");
            std::os::unix::fs::symlink(&file, &link).unwrap();
            let e = check_target(&link).unwrap_err();
            assert!(e.why.contains("symbolic link (to a regular file)"), "{e}");
            // Named on the command line: the file it points to is written.
            assert_eq!(
                check_user_target(&link).unwrap(),
                std::fs::canonicalize(&file).unwrap()
            );
            let dangling = d.join("dangling");
            std::os::unix::fs::symlink(d.join("nowhere"), &dangling).unwrap();
            assert!(check_user_target(&dangling).is_err());
            let to_dir = d.join("to-dir");
            std::os::unix::fs::symlink(&d, &to_dir).unwrap();
            let e = check_user_target(&to_dir).unwrap_err();
            assert!(e.why.contains("to a folder"), "{e}");
            assert_eq!(e.path, to_dir);
            let dev = Path::new("/dev/null");
            let e = check_target(dev).unwrap_err();
            assert!(e.why.contains("character device"), "{e}");
        }
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn a_planted_temporary_link_is_removed_not_followed() {
        let d = tmpdir("tmp-link");
        let victim = d.join("victim");
        std::fs::write(&victim, "keep me").unwrap();
        let tmp = d.join("out.tmp");
        std::os::unix::fs::symlink(&victim, &tmp).unwrap();
        let mut f = create_tmp(&tmp).unwrap();
        f.write_all(b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep me");
        assert!(std::fs::symlink_metadata(&tmp).unwrap().is_file());
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_second_lock_is_refused_with_the_holders_pid() {
        let d = tmpdir("lock");
        let first = FolderLock::acquire(&d).unwrap();
        assert_eq!(first.dir(), d.as_path());
        match FolderLock::acquire(&d) {
            Err(LockError::Held { pid, .. }) => assert_eq!(pid, Some(std::process::id())),
            other => panic!("expected Held, got {other:?}"),
        }
        drop(first);
        let again = FolderLock::acquire(&d).unwrap();
        drop(again);
        // A refused command leaves no folder of its own behind.
        let fresh = d.join("a/b");
        let l = lock_all(&[&fresh, &fresh]).unwrap();
        assert_eq!(l.len(), 1);
        l.into_iter().for_each(FolderLock::undo);
        assert!(!d.join("a").exists());
        std::fs::remove_dir_all(&d).unwrap();
    }
}
