//! Test support: the binary under test, fresh temporary folders, and a
//! Python virtual environment with pinned packages, made on first use (so
//! `cargo test --release` works on a fresh machine with python3 and network
//! access) and reused afterwards.
//!
//! `DRILLSIM_VENV` names the folder (`.ci/run` keeps it beside the build
//! cache); by default it is `target/tmp/drillsim-venv`. A venv that cannot be
//! made is a test failure with the reason, never a silent skip.

use std::path::PathBuf;
use std::process::Command;

/// The `drillsim` binary of this build.
pub fn drillsim() -> Command {
    Command::new(env!("CARGO_BIN_EXE_drillsim"))
}

/// A fresh, empty folder for one test: `drillsim-<test file>-<pid>-<name>`
/// in the system's temporary folder (the caller's file names it, so the
/// modules of the one test binary never share a folder).
#[track_caller]
pub fn tmpdir(name: &str) -> PathBuf {
    let file = std::path::Path::new(std::panic::Location::caller().file())
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let d = std::env::temp_dir().join(format!("drillsim-{file}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The venv folder: `$DRILLSIM_VENV`, else `$DRILLSIM_RERUN_VENV` (the name
/// the Rerun tests used), else `$HOME/.cache/drillsim-venv`, else
/// `target/tmp/drillsim-venv`.
pub fn venv_dir() -> PathBuf {
    std::env::var_os("DRILLSIM_VENV")
        .or_else(|| std::env::var_os("DRILLSIM_RERUN_VENV"))
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache/drillsim-venv")))
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("drillsim-venv"))
}

fn run(cmd: &mut Command, what: &str) {
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("{what}: cannot start: {e}"));
    assert!(
        out.status.success(),
        "{what} failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A Python interpreter in the venv in which `import_name` imports, after
/// `pip install`ing `requirement` (pinned, e.g. `yourdfpy==0.0.60`) if needed.
pub fn python_with(requirement: &str, import_name: &str) -> PathBuf {
    python_checked(requirement, &format!("import {import_name}"))
}

/// A Python interpreter in the venv on which the Python code `check` exits
/// 0, after `pip install`ing `requirement` if it did not. The one venv maker
/// of the tests: one maker at a time (a lock folder beside the venv).
pub fn python_checked(requirement: &str, check: &str) -> PathBuf {
    let dir = venv_dir();
    let python = dir.join("bin").join("python");
    let imports = |py: &PathBuf| {
        Command::new(py)
            .args(["-c", check])
            .output()
            .map(|o| o.status.success())
            .unwrap_or(false)
    };
    if python.exists() && imports(&python) {
        return python;
    }
    // One maker at a time (tests run in parallel, and other test runs may share the venv).
    std::fs::create_dir_all(dir.parent().unwrap()).unwrap();
    let lock = dir.with_extension("lock");
    let mut waited = 0;
    while std::fs::create_dir(&lock).is_err() {
        std::thread::sleep(std::time::Duration::from_millis(500));
        waited += 1;
        assert!(waited < 1200, "waited 10 min for {}", lock.display());
    }
    let result = std::panic::catch_unwind(|| {
        if !python.exists() {
            run(
                Command::new("python3").args(["-m", "venv"]).arg(&dir),
                "python3 -m venv (install python3 with its venv module)",
            );
        }
        if !imports(&python) {
            run(
                Command::new(&python).args([
                    "-m",
                    "pip",
                    "install",
                    "--disable-pip-version-check",
                    "-q",
                    requirement,
                ]),
                &format!("pip install {requirement} (needs network access to PyPI)"),
            );
        }
    });
    let _ = std::fs::remove_dir(&lock);
    if let Err(e) = result {
        std::panic::resume_unwind(e);
    }
    assert!(
        imports(&python),
        "{requirement} installed but `{check}` fails"
    );
    python
}
