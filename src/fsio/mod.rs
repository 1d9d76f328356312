//! Reading files with a bound: the one reader of every file drillsim reads,
//! in the lowest layer (scenarios, URDFs, rig files, calibration specs and
//! the files an output folder holds all go through it).
//!
//! - [`read_bounded`]: an **input** named on the command line or in another
//!   input (a scenario, a URDF, a rig file, a calibration spec): at most
//!   [`MAX_BYTES`] bytes; a device (`/dev/zero`) is refused without reading;
//!   a pipe is read up to one byte past the limit (so `<(...)` works), and
//!   is opened without blocking, so a FIFO with no writer reads as empty
//!   instead of hanging.
//! - [`read_back`]: a file drillsim **wrote itself** into an output folder
//!   and reads back (a point file, a manifest, `summary.json`, the lock's
//!   process id): a regular file only, never through a symbolic link, at
//!   most `limit` bytes ([`READ_BACK_MAX`] for the large ones), opened
//!   without blocking and checked again on the open handle, so that a FIFO,
//!   a device or a link planted in its place is refused, never waited on or
//!   followed.
//! - [`json`]: JSON read back with every number exact.

pub mod json;

use std::io::Read;
use std::path::Path;

/// Largest input file read, in bytes (16 MiB; the lab rig's URDF is 30 kB,
/// the largest shipped scenario 3 kB).
pub const MAX_BYTES: usize = 16 << 20;

/// Largest file read back from an output folder, in bytes (256 MiB: a point
/// file of a run at the sample limit holds its Poincare dots, some tens of
/// MB; a manifest holds a scenario of at most [`MAX_BYTES`]).
pub const READ_BACK_MAX: u64 = 256 << 20;

#[cfg(unix)]
fn open_nonblocking(path: &Path, nofollow: bool) -> std::io::Result<std::fs::File> {
    use std::os::unix::fs::OpenOptionsExt;
    let mut flags = libc::O_NONBLOCK;
    if nofollow {
        flags |= libc::O_NOFOLLOW;
    }
    std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(flags)
        .open(path)
}

#[cfg(not(unix))]
fn open_nonblocking(path: &Path, _nofollow: bool) -> std::io::Result<std::fs::File> {
    std::fs::File::open(path)
}

/// Back to blocking reads on a pipe opened without blocking (a writer that
/// is slow must not read as the end of the file).
#[cfg(unix)]
fn set_blocking(f: &std::fs::File) {
    use std::os::unix::io::AsRawFd;
    let fd = f.as_raw_fd();
    // SAFETY: fcntl on a file descriptor we own, with integer arguments.
    unsafe {
        let fl = libc::fcntl(fd, libc::F_GETFL);
        if fl >= 0 {
            libc::fcntl(fd, libc::F_SETFL, fl & !libc::O_NONBLOCK);
        }
    }
}

#[cfg(not(unix))]
fn set_blocking(_f: &std::fs::File) {}

/// What a file type is, in words ("a FIFO (named pipe)", "a folder", ...).
pub fn kind_of(t: std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() {
        "a folder"
    } else if t.is_symlink() {
        "a symbolic link"
    } else if t.is_file() {
        "a regular file"
    } else {
        "not a regular file"
    }
}

fn is_device(t: std::fs::FileType) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        t.is_char_device() || t.is_block_device()
    }
    #[cfg(not(unix))]
    {
        let _ = t;
        false
    }
}

/// Reads a text input (`what`: "a URDF", "a scenario", "a rig", ...), at
/// most [`MAX_BYTES`] bytes of it: a regular file above the limit is refused
/// before reading, a device (`/dev/zero`, `/dev/urandom`: never an input,
/// and endless) or a folder is refused without reading, and anything else (a
/// pipe) is read up to one byte past the limit, so no file named on the
/// command line or in a scenario can fill the memory. The error says why,
/// without the path (the caller names it).
pub fn read_bounded(path: &Path, what: &str) -> Result<String, String> {
    let too_large = |n: u64| {
        format!("{n} bytes: larger than the limit of {MAX_BYTES} bytes (16 MiB) for {what} file")
    };
    let refuse = |t: std::fs::FileType| -> Result<(), String> {
        if is_device(t) {
            return Err(format!("a device, not a file: {what} is read from a file"));
        }
        if t.is_dir() {
            return Err(format!("a folder, not a file: {what} is read from a file"));
        }
        Ok(())
    };
    if let Ok(m) = std::fs::metadata(path) {
        refuse(m.file_type())?;
        if m.is_file() && m.len() > MAX_BYTES as u64 {
            return Err(too_large(m.len()));
        }
    }
    let f = open_nonblocking(path, false).map_err(|e| format!("cannot read the file: {e}"))?;
    // Judged again on the handle: the path may have changed since.
    let m = f
        .metadata()
        .map_err(|e| format!("cannot read the file: {e}"))?;
    refuse(m.file_type())?;
    if m.is_file() && m.len() > MAX_BYTES as u64 {
        return Err(too_large(m.len()));
    }
    set_blocking(&f);
    let mut bytes = Vec::new();
    f.take(MAX_BYTES as u64 + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read the file: {e}"))?;
    if bytes.len() > MAX_BYTES {
        return Err(format!(
            "more than {MAX_BYTES} bytes: larger than the limit (16 MiB) for {what} file"
        ));
    }
    String::from_utf8(bytes).map_err(|e| format!("cannot read the file: not UTF-8 text ({e})"))
}

/// Reads back a file drillsim wrote into an output folder: `Ok(None)` if
/// it is absent; refused (`InvalidInput`, the message naming the path, what
/// it is and the rule) if it is not a regular file (a symbolic link, a
/// FIFO, a device, a folder) or holds more than `limit` bytes. Never blocks
/// on a FIFO, never follows a link.
pub fn read_back(path: &Path, limit: u64) -> std::io::Result<Option<Vec<u8>>> {
    let refused = |why: String| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!(
                "refusing to read {}: {why}; drillsim reads back only the regular files it wrote (remove it)",
                path.display()
            ),
        )
    };
    match std::fs::symlink_metadata(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(crate::exit::io_at("read", path, e)),
        Ok(m) if !m.file_type().is_file() => {
            return Err(refused(format!("it is {}", kind_of(m.file_type()))))
        }
        Ok(_) => {}
    }
    let f = match open_nonblocking(path, true) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(crate::exit::io_at("read", path, e)),
    };
    let m = f.metadata().map_err(crate::exit::at("read", path))?;
    if !m.file_type().is_file() {
        return Err(refused(format!("it is {}", kind_of(m.file_type()))));
    }
    if m.len() > limit {
        return Err(refused(format!(
            "{} bytes, more than the limit of {limit} bytes",
            m.len()
        )));
    }
    let mut bytes = Vec::new();
    f.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(crate::exit::at("read", path))?;
    if bytes.len() as u64 > limit {
        return Err(refused(format!("more than the limit of {limit} bytes")));
    }
    Ok(Some(bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmpdir(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("drillsim-fsio-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn read_back_takes_regular_files_only_and_caps_their_size() {
        let d = tmpdir("back");
        let f = d.join("f.json");
        std::fs::write(&f, "1234").unwrap();
        assert_eq!(read_back(&f, 4).unwrap().unwrap(), b"1234");
        assert!(read_back(&d.join("absent"), 4).unwrap().is_none());
        let e = read_back(&f, 3).unwrap_err().to_string();
        assert!(e.contains("more than the limit of 3 bytes"), "{e}");
        let e = read_back(&d, 10).unwrap_err().to_string();
        assert!(e.contains("a folder"), "{e}");
        #[cfg(unix)]
        {
            let link = d.join("link");
            std::os::unix::fs::symlink(&f, &link).unwrap();
            let e = read_back(&link, 10).unwrap_err().to_string();
            assert!(e.contains("symbolic link"), "{e}");
            let e = read_back(Path::new("/dev/zero"), 10)
                .unwrap_err()
                .to_string();
            assert!(e.contains("character device"), "{e}");
        }
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn inputs_refuse_devices_and_folders() {
        let e = read_bounded(Path::new("/dev/zero"), "a rig").unwrap_err();
        assert!(e.contains("a device"), "{e}");
        let e = read_bounded(&std::env::temp_dir(), "a rig").unwrap_err();
        assert!(e.contains("a folder"), "{e}");
    }
}
