//! Issue #29, "Hardening, round 2", as a hostile user would try it: names
//! that become paths, links below an output folder, duplicate free
//! parameters, FIFOs and devices where drillsim reads, temporaries on a
//! full disk, refusals before the work, command-line numbers, and numbers
//! carried bit-exactly through point files.

use crate::support::{drillsim, tmpdir};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// A small ROM sweep: rom.exact3, 2 s runs, 3 speeds x 2 mu (6 points,
/// well under a second each).
const SWEEP: &str = r#"schema = 1
name = "tiny"
model = "rom.exact3"
duration = 2.0
[rig]
table = "table-3.3"
m_b = 0.03
[contact]
mu_s = 0.3
mu_k = 0.3
[drive]
speed_rpm = 50.0
[initial]
rho = 0.019
[output]
sample_rate = 200.0
transient = 0.5
[sweep]
drive.speed_rpm = [40.0, 97.3, 151.1]
contact.mu = [0.13, 0.7]
"#;

/// A ROM run of 1 s (no recording).
const RUN: &str = r#"schema = 1
name = "short"
model = "rom.exact3"
duration = 1.0
[rig]
table = "table-3.3"
[contact]
mu_s = 0.3
mu_k = 0.3
[drive]
speed_rpm = 50.0
[initial]
rho = 0.019
[output]
rerun = "off"
"#;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let f = dir.join(name);
    std::fs::write(&f, text).unwrap();
    f
}

fn err_of(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs `cmd`, killed (and the test failed) if it takes more than 60 s: a
/// hang is a failure, not a stuck test run.
fn bounded(cmd: &mut Command) -> Output {
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            let o = child.wait_with_output().unwrap();
            panic!("still running after 60 s (a hang): {}", err_of(&o));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn symlink(to: &Path, at: &Path) {
    std::os::unix::fs::symlink(to, at).unwrap();
}

fn mkfifo(at: &Path) {
    let ok = Command::new("mkfifo").arg(at).status().unwrap().success();
    assert!(ok, "mkfifo {}", at.display());
}

fn files_in(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            let t = std::fs::symlink_metadata(&p).unwrap().file_type();
            if t.is_dir() {
                stack.push(p);
            } else {
                found.push(p);
            }
        }
    }
    found.sort();
    found
}

fn temporaries(dir: &Path) -> Vec<PathBuf> {
    files_in(dir)
        .into_iter()
        .filter(|p| p.to_string_lossy().contains(".tmp"))
        .collect()
}

// ---- Calibration inputs (none of them runs: every refusal is before work)

/// A calibration spec in `d` on a two-segment lab rig with one rig
/// observation; `params` are its `[[parameter]]` tables.
fn calibration(d: &Path, name: &str, params: &str) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let rig = std::fs::read_to_string(root.join("models/lab-rig-nominal.toml"))
        .unwrap()
        .replace("segments = 8 ", "segments = 2 ");
    write(d, "rig.toml", &rig);
    let urdf = root.join("models/lab-rig-nominal.urdf");
    write(
        d,
        "obs.toml",
        &format!(
            "schema = 1\nname = \"obs\"\nmodel = \"rapier\"\nduration = 0.5\n[rig]\nurdf = \"{}\"\n[contact]\nlaw = \"switch\"\npair = \"rubber-aluminium\"\n[drive]\nspeed_rpm = 30.0\n[rapier]\ndt = 1e-3\n[output]\nsample_rate = 100.0\ntransient = 0.1\n",
            urdf.display()
        ),
    );
    write(
        d,
        "spec.toml",
        &format!(
            "name = {name:?}\nrig = \"rig.toml\"\n{params}\n[[observation]]\nname = \"orbit\"\nscenario = \"obs.toml\"\nmetric = \"rho_mean\"\ntarget = 0.01\nsigma = 0.002\n"
        ),
    )
}

const ONE_PARAM: &str =
    "[[parameter]]\nkey = \"imbalance.mass\"\nmin = 0.01\nmax = 0.05\ncount = 2\n";

fn calibrate(spec: &Path, out: Option<&Path>, cwd: &Path) -> Output {
    let mut c = drillsim();
    c.current_dir(cwd).args(["calibrate", "--quiet"]).arg(spec);
    if let Some(o) = out {
        c.arg("--out").arg(o);
    }
    bounded(&mut c)
}

/// Item 1: the spec's name is a name (one path component) before any work.
#[test]
fn a_calibration_name_that_is_no_name_is_refused_before_any_work() {
    let d = tmpdir("cal-names");
    let work = d.join("work");
    std::fs::create_dir_all(&work).unwrap();
    let long = "x".repeat(300);
    let abs = d.join("abs").display().to_string();
    for (name, why) in [
        ("../../../escaped", "starts with `.`"),
        (abs.as_str(), "'/'"),
        ("", "empty"),
        ("a/b", "'/'"),
        (long.as_str(), "300 characters"),
        // With the suffix it would be 101 characters.
        (&"y".repeat(95), "calibrated rig"),
    ] {
        let spec = calibration(&d, name, ONE_PARAM);
        let o = calibrate(&spec, None, &work);
        let err = err_of(&o);
        assert_eq!(o.status.code(), Some(2), "{name:?}: {err}");
        assert!(
            err.contains("`name`") && err.contains(why) && err.contains("one path component"),
            "{name:?}: {err}"
        );
        assert!(err.contains("spec.toml"), "the error names the file: {err}");
    }
    // Nothing written anywhere: not in the work folder, not beside it.
    assert_eq!(files_in(&work), Vec::<PathBuf>::new());
    assert!(!d.join("escaped").exists() && !d.join("abs").exists());
    assert!(!d.parent().unwrap().join("escaped").exists());
}

/// Item 3: a key free twice is refused, naming both entries.
#[test]
fn a_parameter_free_twice_is_refused() {
    let d = tmpdir("cal-dup");
    let twice = format!(
        "{ONE_PARAM}[[parameter]]\nkey = \"imbalance.mass\"\nmin = 1.0\nmax = 8.0\ncount = 2\n"
    );
    let spec = calibration(&d, "dup", &twice);
    let o = calibrate(&spec, Some(&d.join("out")), &d);
    let err = err_of(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("`imbalance.mass` is free twice ([[parameter]] 1 and 2)"),
        "{err}"
    );
    assert!(!d.join("out").exists());
}

/// Items 2 and 7: links below a calibration folder (`points`, a point file,
/// the calibrated rig's file) are refused before any candidate runs.
#[test]
fn links_in_a_calibration_folder_are_refused_before_any_work() {
    let d = tmpdir("cal-links");
    let spec = calibration(&d, "linked", ONE_PARAM);
    let elsewhere = d.join("elsewhere");
    std::fs::create_dir_all(&elsewhere).unwrap();
    type Plant = fn(&Path, &Path);
    let cases: [(&str, Plant, &str); 3] = [
        (
            "points",
            |out, to| symlink(to, &out.join("points")),
            "points",
        ),
        (
            "point file",
            |out, to| {
                std::fs::create_dir_all(out.join("points")).unwrap();
                symlink(&to.join("victim.json"), &out.join("points/00001.json"));
            },
            "00001.json",
        ),
        (
            "calibrated rig",
            |out, to| symlink(&to.join("victim.toml"), &out.join("linked-calibrated.toml")),
            "linked-calibrated.toml",
        ),
    ];
    for (what, plant, named) in cases {
        let out = d.join(format!("out-{}", what.replace(' ', "-")));
        std::fs::create_dir_all(&out).unwrap();
        plant(&out, &elsewhere);
        let t = Instant::now();
        let o = calibrate(&spec, Some(&out), &d);
        let err = err_of(&o);
        assert_eq!(o.status.code(), Some(2), "{what}: {err}");
        assert!(
            err.contains(named) && err.contains("symbolic link"),
            "{what}: {err}"
        );
        assert!(
            t.elapsed() < Duration::from_secs(20),
            "{what}: refused late"
        );
        assert_eq!(files_in(&elsewhere), Vec::<PathBuf>::new(), "{what}");
        assert!(!out.join("calibration.md").exists(), "{what}");
    }
}

// ---- Sweeps

fn sweep_in(scenario: &Path, out: &Path, extra: &[&str]) -> Output {
    bounded(
        drillsim()
            .args(["sweep", "--quiet", "--threads", "2"])
            .arg(scenario)
            .arg("--out")
            .arg(out)
            .args(extra),
    )
}

/// Items 2 and 7: a `points` link (to a folder elsewhere) and a linked point
/// file are refused before any point runs; nothing is written through them.
#[test]
fn links_in_a_sweep_folder_are_refused_before_any_work() {
    let d = tmpdir("sweep-links");
    let f = write(&d, "tiny.toml", SWEEP);
    let elsewhere = d.join("elsewhere");
    std::fs::create_dir_all(&elsewhere).unwrap();
    let out = d.join("a");
    std::fs::create_dir_all(&out).unwrap();
    symlink(&elsewhere, &out.join("points"));
    let o = sweep_in(&f, &out, &[]);
    let err = err_of(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("points") && err.contains("symbolic link"),
        "{err}"
    );
    assert_eq!(files_in(&elsewhere), Vec::<PathBuf>::new());
    let out = d.join("b");
    std::fs::create_dir_all(out.join("points")).unwrap();
    symlink(&elsewhere.join("victim"), &out.join("points/000004.json"));
    let o = sweep_in(&f, &out, &[]);
    let err = err_of(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("000004.json"), "{err}");
    // Before any work: no point file made.
    assert_eq!(std::fs::read_dir(out.join("points")).unwrap().count(), 1);
    assert_eq!(files_in(&elsewhere), Vec::<PathBuf>::new());
}

/// Item 4: a FIFO in place of a point file (on resume) and of a merged
/// folder's manifest is refused at once, never opened.
#[test]
fn a_fifo_where_drillsim_reads_its_own_file_is_refused_not_waited_on() {
    let d = tmpdir("fifo");
    let f = write(&d, "tiny.toml", SWEEP);
    let out = d.join("s");
    let o = sweep_in(&f, &out, &["--shard", "1/2"]);
    assert!(o.status.success(), "{}", err_of(&o));
    let fifo = out.join("points/000005.json");
    let _ = std::fs::remove_file(&fifo);
    mkfifo(&fifo);
    let o = sweep_in(&f, &out, &[]);
    let err = err_of(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("000005.json") && err.contains("FIFO"), "{err}");
    // merge: a FIFO manifest in a folder to merge.
    let other = d.join("other");
    std::fs::create_dir_all(&other).unwrap();
    mkfifo(&other.join("manifest.json"));
    let o = bounded(
        drillsim()
            .arg("merge")
            .arg(&other)
            .arg("--out")
            .arg(d.join("merged")),
    );
    let err = err_of(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("manifest.json") && err.contains("FIFO"),
        "{err}"
    );
}

/// Item 4: one SIGTERM ends a sweep whose threads are blocked writing to a
/// full pipe (its stderr), after the grace period, with code 130.
#[test]
fn one_signal_ends_a_sweep_blocked_in_io() {
    let d = tmpdir("blocked");
    let slow = SWEEP.replace("duration = 2.0", "duration = 60.0");
    let f = write(&d, "slow.toml", &slow);
    let pipe = d.join("stderr.fifo");
    mkfifo(&pipe);
    // The shell holds the FIFO open for reading (fd 3, never read), fills
    // it (64 KiB, a pipe's capacity on Linux) and becomes drillsim with
    // stderr on it: drillsim's first line of progress blocks.
    let script = format!(
        "exec 3<>'{p}'; head -c 65536 /dev/zero >'{p}'; exec \"$0\" sweep --threads 1 '{f}' --out '{o}' 2>'{p}'",
        p = pipe.display(),
        f = f.display(),
        o = d.join("out").display()
    );
    let mut child: Child = Command::new("sh")
        .args(["-c", &script, env!("CARGO_BIN_EXE_drillsim")])
        .env("DRILLSIM_STOP_GRACE", "1")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let pid = child.id();
    // Wait until one of its threads sleeps in a pipe write (at most 30 s).
    let blocked = || {
        std::fs::read_dir(format!("/proc/{pid}/task"))
            .map(|ts| {
                ts.flatten().any(|t| {
                    std::fs::read_to_string(t.path().join("wchan"))
                        .is_ok_and(|w| w.contains("pipe_write") || w.contains("pipe_wait"))
                })
            })
            .unwrap_or(false)
    };
    let t = Instant::now();
    while !blocked() && t.elapsed() < Duration::from_secs(30) {
        std::thread::sleep(Duration::from_millis(50));
    }
    assert!(child.try_wait().unwrap().is_none(), "ended by itself");
    let ok = Command::new("kill")
        .args(["-TERM", &pid.to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok);
    let t = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if t.elapsed() > Duration::from_secs(20) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("one SIGTERM did not end a process blocked in I/O within 20 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    assert_eq!(status.code(), Some(130));
    assert_eq!(temporaries(&d.join("out")), Vec::<PathBuf>::new());
}

/// Item 9: `runs.csv` holds exactly the floats of the point files, for a
/// fresh, a resumed and a merged sweep. The point files' numbers are read
/// here from their text with Rust's exact parser (not serde_json's).
#[test]
fn runs_csv_carries_the_point_files_numbers_bit_exactly() {
    let d = tmpdir("exact");
    let f = write(&d, "tiny.toml", SWEEP);
    let fresh = d.join("fresh");
    assert!(sweep_in(&f, &fresh, &[]).status.success());
    let resumed = d.join("resumed");
    assert!(sweep_in(&f, &resumed, &["--shard", "2/3"]).status.success());
    let o = sweep_in(&f, &resumed, &[]);
    assert!(o.status.success(), "{}", err_of(&o));
    let (s1, s2) = (d.join("s1"), d.join("s2"));
    assert!(sweep_in(&f, &s1, &["--shard", "1/2"]).status.success());
    assert!(sweep_in(&f, &s2, &["--shard", "2/2"]).status.success());
    let merged = d.join("merged");
    let o = bounded(
        drillsim()
            .arg("merge")
            .arg(&s1)
            .arg(&s2)
            .arg("--out")
            .arg(&merged),
    );
    assert!(o.status.success(), "{}", err_of(&o));
    const METRICS: [&str; 13] = [
        "rho_max",
        "rho_min",
        "rho_mean",
        "contact_fraction",
        "stick_fraction",
        "whirl_over_drive",
        "whirl_over_spin",
        "normal_peak_hz",
        "normal_peak2_hz",
        "tangential_peak_hz",
        "drive_hz",
        "spin_hz",
        "impacts",
    ];
    let mut compared = 0;
    for dir in [&fresh, &resumed, &merged] {
        let csv = std::fs::read_to_string(dir.join("runs.csv")).unwrap();
        let mut lines = csv.lines();
        let head: Vec<&str> = lines.next().unwrap().split(',').collect();
        for row in lines {
            let cells: Vec<&str> = row.split(',').collect();
            let index: usize = cells[0].parse().unwrap();
            let json =
                std::fs::read_to_string(dir.join(format!("points/{index:06}.json"))).unwrap();
            for m in METRICS {
                let col = head.iter().position(|h| *h == m).unwrap();
                let in_csv: f64 = cells[col].parse().unwrap();
                let in_json = number_after(&json, &format!("\"{m}\":"));
                assert!(
                    in_csv.to_bits() == in_json.to_bits() || (in_csv.is_nan() && in_json.is_nan()),
                    "{}: point {index} {m}: runs.csv {in_csv:e}, point file {in_json:e}",
                    dir.display()
                );
                compared += 1;
            }
        }
    }
    assert_eq!(compared, 3 * 6 * METRICS.len());
}

/// The number after `key` in a JSON text, parsed exactly.
fn number_after(json: &str, key: &str) -> f64 {
    let at = json.find(key).unwrap_or_else(|| panic!("{key} in {json}")) + key.len();
    let end = json[at..]
        .find([',', '}', ']'])
        .map(|e| at + e)
        .unwrap_or(json.len());
    match json[at..end].trim() {
        "null" => f64::NAN,
        t => t.parse().unwrap(),
    }
}

/// Item 6: a sweep whose figures cannot be written (the file size limit,
/// as on a full disk) fails naming the file and leaves no temporary.
#[test]
fn a_sweep_that_cannot_write_its_figures_leaves_no_temporary() {
    let d = tmpdir("full-sweep");
    let f = write(&d, "tiny.toml", SWEEP);
    let out = d.join("out");
    // 24 KiB per file: the point files and CSVs fit, a PNG does not.
    let o = bounded(Command::new("sh").args([
        "-c",
        "trap '' XFSZ; ulimit -f 48; exec \"$0\" sweep --quiet \"$1\" --out \"$2\"",
        env!("CARGO_BIN_EXE_drillsim"),
        &f.display().to_string(),
        &out.display().to_string(),
    ]));
    let err = err_of(&o);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(err.contains(".png") && err.contains("too large"), "{err}");
    assert_eq!(temporaries(&out), Vec::<PathBuf>::new(), "{err}");
}

/// Item 6: a recording on a full disk fails saying so ("No space left on
/// device", not the Rerun file writer's "shut down prematurely") and leaves
/// no `.rrd.tmp`. Needs a small tmpfs (root); elsewhere it says it did not
/// run.
#[test]
fn a_recording_on_a_full_disk_says_so_and_leaves_no_temporary() {
    let d = tmpdir("full-rrd");
    let small = d.join("small");
    std::fs::create_dir_all(&small).unwrap();
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs"])
        .arg(&small)
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        assert!(
            std::env::var_os("DRILLSIM_REQUIRE_TMPFS").is_none(),
            "cannot mount a tmpfs (DRILLSIM_REQUIRE_TMPFS is set)"
        );
        eprintln!("note: a_recording_on_a_full_disk...: not run (mounting a tmpfs needs root)");
        return;
    }
    let long = RUN.replace("duration = 1.0", "duration = 60.0");
    let f = write(&d, "long.toml", &long);
    let rrd = small.join("rec.rrd");
    let o = bounded(
        drillsim()
            .args(["run", "--quiet"])
            .arg(&f)
            .arg("--out")
            .arg(d.join("out"))
            .arg("--rerun")
            .arg(format!("save={}", rrd.display())),
    );
    let listed = files_in(&small);
    let _ = Command::new("umount").arg(&small).status();
    let err = err_of(&o);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(err.contains("No space left on device"), "{err}");
    assert!(err.contains("rec.rrd"), "{err}");
    assert_eq!(listed, Vec::<PathBuf>::new(), "{err}");
}

// ---- validate, run, model, reduce

/// Items 2 and 7: `validate` refuses a link in place of a file it writes
/// before the suite runs (exit 2 in seconds, not after the checks).
#[test]
fn validate_refuses_a_linked_report_before_the_suite() {
    let d = tmpdir("validate");
    let victim = write(&d, "victim.md", "keep");
    for file in ["validation.md", "backward-whirl-rho.png"] {
        let out = d.join(format!("out-{file}"));
        std::fs::create_dir_all(&out).unwrap();
        symlink(&victim, &out.join(file));
        let t = Instant::now();
        let o = bounded(
            drillsim()
                .args(["validate", "all", "--fast", "--quiet", "--out"])
                .arg(&out),
        );
        let err = err_of(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(file) && err.contains("symbolic link"), "{err}");
        assert!(t.elapsed() < Duration::from_secs(10), "refused late");
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep");
    }
}

/// Item 2: a run's folder under `--out` (several scenarios) that is a link
/// is refused before any run.
#[test]
fn run_refuses_a_linked_run_folder_below_its_output_folder() {
    let d = tmpdir("run-link");
    let a = write(&d, "a.toml", &RUN.replace("\"short\"", "\"a\""));
    let b = write(&d, "b.toml", &RUN.replace("\"short\"", "\"b\""));
    let elsewhere = d.join("elsewhere");
    std::fs::create_dir_all(&elsewhere).unwrap();
    let root = d.join("root");
    std::fs::create_dir_all(&root).unwrap();
    symlink(&elsewhere, &root.join("b"));
    let o = bounded(
        drillsim()
            .args(["run", "--quiet"])
            .arg(&a)
            .arg(&b)
            .arg("--out")
            .arg(&root),
    );
    let err = err_of(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("symbolic link"), "{err}");
    assert_eq!(files_in(&elsewhere), Vec::<PathBuf>::new());
    assert!(!root.join("a").exists(), "no run started");
}

/// Item 5: `model RIG` reads the rig file bounded: a device is refused
/// without reading, a 20 MB file before reading.
#[test]
fn model_reads_its_rig_file_bounded() {
    let o = bounded(drillsim().args(["model", "/dev/zero"]));
    let err = err_of(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("/dev/zero") && err.contains("a device"),
        "{err}"
    );
    let d = tmpdir("model");
    let big = d.join("big.toml");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(20_000_000).unwrap();
    let o = bounded(drillsim().arg("model").arg(&big));
    let err = err_of(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("20000000 bytes") && err.contains("limit"),
        "{err}"
    );
}

/// Item 8: `reduce --speed-rpm nan` is refused up front, naming the option.
#[test]
fn reduce_checks_its_numbers_before_identifying() {
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/lab-rig-nominal.urdf");
    for bad in ["nan", "inf", "-inf"] {
        let t = Instant::now();
        let o = bounded(
            drillsim()
                .arg("reduce")
                .arg(&urdf)
                .arg(format!("--speed-rpm={bad}")),
        );
        let err = err_of(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(
            err.contains("--speed-rpm") && err.contains("must be a finite number"),
            "{err}"
        );
        assert!(
            !err.contains("identifying"),
            "refused after the work: {err}"
        );
        assert!(t.elapsed() < Duration::from_secs(5));
    }
}
