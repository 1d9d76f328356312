//! The process's stop request, and the temporaries it must not leave.
//!
//! [`install`] (every subcommand that writes) handles SIGINT and SIGTERM:
//!
//! - [`Stop::Graceful`] (`run`, `sweep`, `calibrate`): the first signal
//!   sets the flag that the engines read at each output sample
//!   ([`requested`]); they then end the run as
//!   [`crate::record::Outcome::Interrupted`] with every sink finished
//!   normally. If the process has not ended [`grace`] seconds later (it is
//!   blocked in I/O: a full pipe on stderr, a hung file system), the
//!   watchdog ends it.
//! - [`Stop::Immediate`] (the subcommands that do not poll the flag:
//!   `merge`, `validate`, `model`, `reduce`): the first signal ends the
//!   process.
//!
//! Either way a **second** signal ends it at once, and whoever ends the
//! process (the watchdog, a thread of its own so that it runs while the
//! others are blocked) first removes every temporary still open
//! ([`track`]: the atomic writer's `FILE.tmp`, a figure's `NAME.tmp.png`, a
//! recording's `FILE.rrd.tmp`), then exits with code 130. A third signal
//! exits from the handler itself, should even the watchdog be stuck.
//!
//! Without [`install`] (library use, the tests in process) nothing sets the
//! flag but [`request`].

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// The flag the first signal (or [`request`]) sets.
static FLAG: AtomicBool = AtomicBool::new(false);
/// Signals received.
static SIGNALS: AtomicUsize = AtomicUsize::new(0);
/// The temporaries open now, by id.
static OPEN: Mutex<Vec<(u64, PathBuf)>> = Mutex::new(Vec::new());
static NEXT_ID: AtomicU64 = AtomicU64::new(0);

/// The exit code of an interrupted process.
const CODE: i32 = crate::exit::Exit::Interrupted as i32;

/// Whether a stop was requested (a signal came, or [`request`]).
pub fn requested() -> bool {
    FLAG.load(Ordering::Relaxed)
}

/// Requests a stop, as the first signal does.
pub fn request() {
    FLAG.store(true, Ordering::Relaxed);
}

/// Withdraws a stop request (set by [`request`] or a signal), so that the
/// next run goes to its end: for library use, where one call is stopped and
/// the process goes on (the Python binding turns a KeyboardInterrupt into a
/// [`request`] and withdraws it once the stopped call has returned). The
/// signal count of [`install`]'s handlers is not reset.
///
/// ```
/// use drillsim::{interrupt, record::{Memory, Outcome}, run};
/// let mut sc = run::rom_default_scenario();
/// sc.duration = 0.2;
/// interrupt::request();
/// let mut stopped = Memory::default();
/// run::run_into(&sc, &mut stopped).unwrap();
/// assert!(matches!(stopped.outcome, Some(Outcome::Interrupted { .. })));
/// interrupt::clear();
/// let mut whole = Memory::default();
/// run::run_into(&sc, &mut whole).unwrap();
/// assert_eq!(whole.outcome, Some(Outcome::Completed));
/// assert!(whole.samples.len() > stopped.samples.len());
/// ```
pub fn clear() {
    FLAG.store(false, Ordering::Relaxed);
}

/// How the first signal stops the process.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stop {
    /// The flag; the watchdog ends the process [`grace`] seconds later if
    /// it is still running.
    Graceful,
    /// The process ends at once (its temporaries removed).
    Immediate,
}

/// The default of [`grace`], in seconds.
pub const DEFAULT_GRACE: f64 = 10.0;

/// How long a graceful stop may take before the watchdog ends the process:
/// `DRILLSIM_STOP_GRACE` seconds if set (a number >= 0), else
/// [`DEFAULT_GRACE`].
pub fn grace() -> Duration {
    std::env::var("DRILLSIM_STOP_GRACE")
        .ok()
        .and_then(|s| s.trim().parse::<f64>().ok())
        .filter(|g| g.is_finite() && *g >= 0.0)
        .map(Duration::from_secs_f64)
        .unwrap_or(Duration::from_secs_f64(DEFAULT_GRACE))
}

/// A temporary that the watchdog removes if the process is ended while it
/// is open; dropping this handle forgets it (the file itself is its
/// writer's to remove or rename).
#[derive(Debug)]
pub struct Tracked(u64);

impl Drop for Tracked {
    fn drop(&mut self) {
        let mut open = OPEN.lock().unwrap_or_else(|e| e.into_inner());
        open.retain(|(id, _)| *id != self.0);
    }
}

/// Records `tmp` as an open temporary until the returned handle is dropped.
pub fn track(tmp: &Path) -> Tracked {
    let id = NEXT_ID.fetch_add(1, Ordering::Relaxed);
    let mut open = OPEN.lock().unwrap_or_else(|e| e.into_inner());
    open.push((id, tmp.to_path_buf()));
    Tracked(id)
}

/// The temporaries open now.
pub fn open_temporaries() -> Vec<PathBuf> {
    let open = OPEN.lock().unwrap_or_else(|e| e.into_inner());
    open.iter().map(|(_, p)| p.clone()).collect()
}

/// Removes the open temporaries (each only if it is a regular file: never
/// through a link) and ends the process with code 130, after trying (for at
/// most 200 ms: stderr may be the blocked pipe) to say why.
fn end(why: &str) -> ! {
    // A lock held by a thread stuck elsewhere must not stop us: try a while.
    let t = Instant::now();
    let open = loop {
        match OPEN.try_lock() {
            Ok(g) => break g.clone(),
            Err(std::sync::TryLockError::Poisoned(e)) => break e.into_inner().clone(),
            Err(std::sync::TryLockError::WouldBlock) if t.elapsed() < Duration::from_secs(1) => {
                std::thread::sleep(Duration::from_millis(5));
            }
            Err(std::sync::TryLockError::WouldBlock) => break Vec::new(),
        }
    };
    for (_, p) in &open {
        if std::fs::symlink_metadata(p).is_ok_and(|m| m.file_type().is_file()) {
            let _ = std::fs::remove_file(p);
        }
    }
    let msg = format!("error: {why}; exiting (code {CODE}), temporaries removed\n");
    let (tx, rx) = std::sync::mpsc::channel();
    let _ = std::thread::Builder::new().spawn(move || {
        use std::io::Write;
        let _ = std::io::stderr().write_all(msg.as_bytes());
        let _ = tx.send(());
    });
    let _ = rx.recv_timeout(Duration::from_millis(200));
    // SAFETY: _exit ends the process without running destructors or atexit
    // handlers (another thread may hold the locks they would take).
    unsafe { libc::_exit(CODE) }
}

/// Installs the handlers of SIGINT and SIGTERM and starts the watchdog
/// (see the module's documentation). Once per process; a later call with
/// another `stop` keeps the first.
pub fn install(stop: Stop) -> std::io::Result<()> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    static INSTALLED: std::sync::OnceLock<()> = std::sync::OnceLock::new();
    if INSTALLED.get().is_some() {
        return Ok(());
    }
    for sig in [SIGINT, SIGTERM] {
        let handler = || {
            // Async-signal-safe: atomics and _exit only.
            let n = SIGNALS.fetch_add(1, Ordering::SeqCst);
            FLAG.store(true, Ordering::SeqCst);
            if n >= 2 {
                // SAFETY: _exit is async-signal-safe.
                unsafe { libc::_exit(CODE) }
            }
        };
        // SAFETY: the handler is async-signal-safe (above).
        unsafe { signal_hook::low_level::register(sig, handler) }?;
    }
    let grace = grace();
    std::thread::Builder::new()
        .name("drillsim-stop-watchdog".into())
        .spawn(move || watchdog(stop, grace))?;
    let _ = INSTALLED.set(());
    Ok(())
}

fn watchdog(stop: Stop, grace: Duration) {
    let mut first: Option<Instant> = None;
    loop {
        std::thread::sleep(Duration::from_millis(20));
        let n = SIGNALS.load(Ordering::SeqCst);
        if n == 0 {
            continue;
        }
        let since = *first.get_or_insert_with(Instant::now);
        if n >= 2 {
            end("a second stop signal");
        }
        if stop == Stop::Immediate {
            end("stopped by a signal");
        }
        if since.elapsed() >= grace {
            end(&format!(
                "a stop was requested {:.1} s ago and the process is still running (blocked in I/O?)",
                grace.as_secs_f64()
            ));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tracked_temporaries_are_forgotten_when_dropped() {
        let p = std::env::temp_dir().join("drillsim-interrupt-tracked.tmp");
        let t = track(&p);
        assert!(open_temporaries().contains(&p));
        drop(t);
        assert!(!open_temporaries().contains(&p));
    }
}
