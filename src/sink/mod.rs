//! Sinks that consume the record: CSV samples, the rig's 3-D frames, the JSON
//! summary and Rerun recordings.
//!
//! Files are written to a temporary name beside the target and renamed when
//! complete, so no output is ever left half written; a sink dropped before
//! `finish` (an error, a panic) removes its temporary file.

pub mod csv;
pub mod frames;
pub mod rerun;
pub mod summary;

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// A file that appears under its name only once it is complete.
pub struct AtomicFile {
    target: PathBuf,
    tmp: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Opens `target.tmp` for writing.
    pub fn create(target: &Path) -> std::io::Result<Self> {
        let mut tmp = target.as_os_str().to_owned();
        tmp.push(".tmp");
        let tmp = PathBuf::from(tmp);
        let writer = BufWriter::with_capacity(1 << 16, File::create(&tmp)?);
        Ok(Self {
            target: target.to_path_buf(),
            tmp,
            writer: Some(writer),
        })
    }

    /// The writer.
    pub fn writer(&mut self) -> &mut BufWriter<File> {
        self.writer.as_mut().expect("file already committed")
    }

    /// Flushes, syncs and renames into place.
    pub fn commit(&mut self) -> std::io::Result<()> {
        if let Some(mut w) = self.writer.take() {
            w.flush()?;
            w.get_ref().sync_all()?;
            drop(w);
            std::fs::rename(&self.tmp, &self.target)?;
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

/// Writes `contents` to `target` atomically.
pub fn write_atomic(target: &Path, contents: &[u8]) -> std::io::Result<()> {
    let mut f = AtomicFile::create(target)?;
    f.writer().write_all(contents)?;
    f.commit()
}
