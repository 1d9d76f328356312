//! The one atomic writer: a file is written under a temporary name beside
//! its target and renamed into place once complete, so no output is ever
//! left half written. [`AtomicFile`] and [`write_atomic`] for the files we
//! write ourselves; [`Pending`] for writers that take a path (the Rerun file
//! sink; the PNG figures, drawn to `NAME.tmp.png` because the encoder takes
//! the format from the extension, see [`crate::plot::paths`]).
//!
//! **No temporary outlives a failed write**: an [`AtomicFile`] or a
//! [`Pending`] not committed removes its temporary when dropped (an error on
//! the way, a full disk, a panic unwinding), a failed commit removes it too,
//! and while open each is known to [`crate::interrupt::track`], so a process
//! ended by a signal removes it as well.

use super::guard;
use crate::exit::at;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// A file that appears under its name only once it is complete.
pub struct AtomicFile {
    target: PathBuf,
    tmp: PathBuf,
    writer: Option<BufWriter<File>>,
    _tracked: crate::interrupt::Tracked,
}

impl AtomicFile {
    /// Opens `target.tmp` for writing; a target that is not a regular file
    /// is refused ([`guard::check_target`]).
    pub fn create(target: &Path) -> std::io::Result<Self> {
        guard::check_target(target)?;
        let tmp = tmp_path(target);
        let tracked = crate::interrupt::track(&tmp);
        let writer = BufWriter::with_capacity(1 << 16, guard::create_tmp(&tmp)?);
        Ok(Self {
            target: target.to_path_buf(),
            tmp,
            writer: Some(writer),
            _tracked: tracked,
        })
    }

    /// The temporary file written (what an error while writing names).
    pub fn tmp(&self) -> &Path {
        &self.tmp
    }

    /// The writer.
    pub fn writer(&mut self) -> &mut BufWriter<File> {
        self.writer.as_mut().expect("file already committed")
    }

    /// Flushes, syncs and renames into place.
    pub fn commit(&mut self) -> std::io::Result<()> {
        if let Some(mut w) = self.writer.take() {
            let done = (|| {
                w.flush().map_err(at("write", &self.tmp))?;
                w.get_ref().sync_all().map_err(at("write", &self.tmp))?;
                drop(w);
                commit(&self.tmp, &self.target)
            })();
            if done.is_err() {
                let _ = std::fs::remove_file(&self.tmp);
            }
            done?;
        }
        Ok(())
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Writes `contents` to `target` atomically; an error names the path and
/// the operation.
pub fn write_atomic(target: &Path, contents: &[u8]) -> std::io::Result<()> {
    let mut f = AtomicFile::create(target)?;
    let tmp = f.tmp().to_path_buf();
    f.writer().write_all(contents).map_err(at("write", &tmp))?;
    f.commit()
}

/// A temporary file that another writer fills through its path (the PNG
/// encoder, the Rerun file sink): removed when dropped unless committed
/// ([`Pending::commit`]), so an error on the way leaves nothing behind.
#[derive(Debug)]
pub struct Pending {
    tmp: PathBuf,
    done: bool,
    _tracked: crate::interrupt::Tracked,
}

impl Pending {
    /// The temporary `tmp`, a stale one (a link planted there, too) removed
    /// first, never followed ([`guard::clear_stale_tmp`]).
    pub fn new(tmp: &Path) -> std::io::Result<Pending> {
        let tracked = crate::interrupt::track(tmp);
        guard::clear_stale_tmp(tmp)?;
        Ok(Pending {
            tmp: tmp.to_path_buf(),
            done: false,
            _tracked: tracked,
        })
    }

    /// The temporary's path.
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// Puts the complete temporary in place as `target` ([`commit`]); on
    /// failure the temporary is removed.
    pub fn commit(mut self, target: &Path) -> std::io::Result<()> {
        self.done = true;
        let r = commit(&self.tmp, target);
        if r.is_err() {
            let _ = std::fs::remove_file(&self.tmp);
        }
        r
    }
}

impl std::ops::Deref for Pending {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.tmp
    }
}

impl AsRef<Path> for Pending {
    fn as_ref(&self) -> &Path {
        &self.tmp
    }
}

impl Drop for Pending {
    fn drop(&mut self) {
        if !self.done {
            // Only a regular file: what the writer made (never a link).
            if std::fs::symlink_metadata(&self.tmp).is_ok_and(|m| m.file_type().is_file()) {
                let _ = std::fs::remove_file(&self.tmp);
            }
        }
    }
}

/// The temporary path of `target`: `target.tmp` beside it.
pub fn tmp_path(target: &Path) -> PathBuf {
    guard::tmp_of(target)
}

/// Puts the complete temporary file `tmp` in place as `target`, if the
/// target is (still) absent or a regular file ([`guard::check_target`]).
pub fn commit(tmp: &Path, target: &Path) -> std::io::Result<()> {
    guard::check_target(target)?;
    std::fs::rename(tmp, target).map_err(|e| {
        std::io::Error::new(
            e.kind(),
            format!(
                "cannot rename {} to {}: {e}",
                tmp.display(),
                target.display()
            ),
        )
    })
}
