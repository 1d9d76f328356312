//! Test support: the binary under test, fresh temporary folders, a Python
//! virtual environment with pinned packages, made on first use (so `cargo
//! test --release` works on a fresh machine with python3 and network access)
//! and reused afterwards, and the headless viewer's Vulkan driver (Debian's
//! `mesa-vulkan-drivers`, installed on first use where the tests run as
//! root; `DRILLSIM_NO_APT=1` forbids it).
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
    with_setup_lock(|| {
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
    assert!(
        imports(&python),
        "{requirement} installed but `{check}` fails"
    );
    python
}

/// Runs `f` holding the tests' set-up lock: a lock folder beside the venv
/// (`<venv>.lock`), so one test at a time, in this run or in another one
/// sharing the venv, makes the venv or installs a system package. A panic in
/// `f` releases the lock and goes on.
pub fn with_setup_lock<T>(f: impl FnOnce() -> T) -> T {
    let dir = venv_dir();
    std::fs::create_dir_all(dir.parent().unwrap()).unwrap();
    let lock = dir.with_extension("lock");
    let mut waited = 0;
    while std::fs::create_dir(&lock).is_err() {
        std::thread::sleep(std::time::Duration::from_millis(500));
        waited += 1;
        assert!(
            waited < 1200,
            "waited 10 min for {} (left by a killed test run? remove it)",
            lock.display()
        );
    }
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    let _ = std::fs::remove_dir(&lock);
    result.unwrap_or_else(|e| std::panic::resume_unwind(e))
}

/// The folders a Vulkan loader reads its drivers' JSON manifests from.
const ICD_DIRS: [&str; 3] = [
    "/usr/share/vulkan/icd.d",
    "/etc/vulkan/icd.d",
    "/usr/local/share/vulkan/icd.d",
];

/// The Vulkan driver manifests on this machine (`*.json` in [`ICD_DIRS`]).
fn vulkan_icds() -> Vec<PathBuf> {
    ICD_DIRS
        .iter()
        .filter_map(|d| std::fs::read_dir(d).ok())
        .flatten()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect()
}

/// Whether Mesa's software Vulkan driver (lavapipe, `lvp_icd.*.json`) is
/// installed.
fn lavapipe() -> bool {
    vulkan_icds().iter().any(|p| {
        p.file_name()
            .is_some_and(|n| n.to_string_lossy().starts_with("lvp_icd"))
    })
}

/// The fix a user types when the headless viewer has no Vulkan driver.
pub const VULKAN_FIX: &str = "apt-get install -y mesa-vulkan-drivers \
     (as root; on another system install Mesa's lavapipe Vulkan driver)";

/// Makes sure the headless Rerun viewer has a Vulkan driver to render with:
/// Mesa's software one (Debian's `mesa-vulkan-drivers`, which puts
/// `lvp_icd.*.json` under `/usr/share/vulkan/icd.d`). Missing, it is
/// installed once, under [`with_setup_lock`], where that is possible: as
/// root with `apt-get` (`apt-get update` first if the plain install fails),
/// unless `DRILLSIM_NO_APT=1`. Panics at once, with the command that fixes
/// it, when no Vulkan driver is there afterwards (a machine with a GPU's own
/// driver but no lavapipe goes on: the viewer may render with that).
pub fn vulkan_driver() {
    static DONE: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    let r = DONE.get_or_init(|| {
        if lavapipe() {
            return Ok(());
        }
        let root = Command::new("id")
            .arg("-u")
            .output()
            .is_ok_and(|o| o.stdout.trim_ascii() == b"0");
        let allowed = std::env::var("DRILLSIM_NO_APT").as_deref() != Ok("1");
        let apt = Command::new("apt-get").arg("--version").output().is_ok();
        let mut tried = String::new();
        if root && allowed && apt {
            with_setup_lock(|| {
                if lavapipe() {
                    return;
                }
                let install = || {
                    Command::new("apt-get")
                        .args([
                            "install",
                            "-y",
                            "-q",
                            "-o",
                            "DPkg::Lock::Timeout=300",
                            "mesa-vulkan-drivers",
                        ])
                        .env("DEBIAN_FRONTEND", "noninteractive")
                        .output()
                };
                let ok = |o: &std::io::Result<std::process::Output>| {
                    o.as_ref().is_ok_and(|o| o.status.success())
                };
                eprintln!("installing mesa-vulkan-drivers (the headless viewer's Vulkan driver)");
                let mut o = install();
                if !ok(&o) {
                    let _ = Command::new("apt-get")
                        .args(["update", "-q", "-o", "DPkg::Lock::Timeout=300"])
                        .output();
                    o = install();
                }
                if !ok(&o) {
                    tried = match &o {
                        Ok(o) => format!(
                            "; `apt-get install -y mesa-vulkan-drivers` failed:\n{}",
                            String::from_utf8_lossy(&o.stderr)
                        ),
                        Err(e) => format!("; apt-get: {e}"),
                    };
                }
            });
        } else {
            tried = format!(
                " (not installed here: {})",
                if !allowed {
                    "DRILLSIM_NO_APT=1"
                } else if !root {
                    "not root"
                } else {
                    "no apt-get"
                }
            );
        }
        if lavapipe() || !vulkan_icds().is_empty() {
            Ok(())
        } else {
            Err(format!(
                "no Vulkan driver for the headless Rerun viewer: no *.json under {}{tried}\n\
                 fix: {VULKAN_FIX}",
                ICD_DIRS.join(", ")
            ))
        }
    });
    if let Err(why) = r {
        panic!("{why}");
    }
}
