//! A probe of bad input through the command line: for each kind, the exit
//! code, that the message names what it should (the file, the key or
//! element, the value, the rule), and that nothing was written, neither in
//! the output folder nor anywhere else in the probe's folder (its whole tree
//! is compared before and after; the commands run three folders deep, so a
//! name that climbs out with `../..` would land inside it).
//!
//! `DRILLSIM_PROBE_BIN=PATH` runs the probes against another binary (an
//! older build) and `DRILLSIM_PROBE_REPORT=1` prints the table of what each
//! probe got instead of failing: how the issue's table of handled and new
//! refusals was made.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use crate::support::tmpdir;

const GOOD: &str = r#"schema = 1
name = "probe"
model = "rom.liao4"
duration = 2.0
[rig]
table = "table-3.3"
m = 0.708
[contact]
pair = "rubber-aluminium"
[drive]
torque = 0.0205
"#;

const SWEEP: &str = r#"schema = 1
name = "probe-sweep"
model = "rom.exact3"
duration = 2.0
[rig]
table = "table-3.3"
[contact]
mu_s = 0.3
mu_k = 0.3
[drive]
speed_rpm = 50.0
[initial]
rho = 0.019
[sweep]
drive.speed_rpm = [40.0, 80.0]
"#;

fn binary() -> PathBuf {
    std::env::var_os("DRILLSIM_PROBE_BIN")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_BIN_EXE_drillsim")))
}

fn report_mode() -> bool {
    std::env::var_os("DRILLSIM_PROBE_REPORT").is_some()
}

fn lab_urdf() -> String {
    drillsim::rig::urdf::write(&drillsim::rig::Rig::lab())
}

/// The text of the URDF's first `<tag ...>` inside `<link name="LINK">`.
fn in_link(urdf: &str, link: &str, old: &str, new: &str) -> String {
    let at = urdf.find(&format!("<link name=\"{link}\">")).unwrap();
    let rel = urdf[at..]
        .find(old)
        .unwrap_or_else(|| panic!("{old} in {link}"));
    format!(
        "{}{new}{}",
        &urdf[..at + rel],
        &urdf[at + rel + old.len()..]
    )
}

/// Every entry under `d`: its kind and, for a file, its bytes.
fn snapshot(d: &Path) -> BTreeMap<PathBuf, (String, Vec<u8>)> {
    let mut out = BTreeMap::new();
    let mut stack = vec![d.to_path_buf()];
    while let Some(p) = stack.pop() {
        let Ok(rd) = std::fs::read_dir(&p) else {
            continue;
        };
        for e in rd.flatten() {
            let path = e.path();
            let meta = std::fs::symlink_metadata(&path).unwrap();
            let t = meta.file_type();
            let (kind, bytes) = if t.is_symlink() {
                (
                    format!("link -> {:?}", std::fs::read_link(&path).unwrap()),
                    Vec::new(),
                )
            } else if t.is_dir() {
                stack.push(path.clone());
                ("dir".into(), Vec::new())
            } else if t.is_file() {
                ("file".into(), std::fs::read(&path).unwrap())
            } else {
                (format!("{t:?}"), Vec::new())
            };
            out.insert(path.strip_prefix(d).unwrap().to_path_buf(), (kind, bytes));
        }
    }
    out
}

/// What a probe sets up in its work folder (false: not possible here).
type Setup = Box<dyn Fn(&Path) -> bool>;

/// One kind of bad input.
struct Probe {
    kind: &'static str,
    /// Files to make in the work folder (`w`), by name: text.
    files: Vec<(&'static str, String)>,
    /// What else to set up in the work folder before the command.
    setup: Option<Setup>,
    /// Arguments; `@` starts a path in the work folder.
    args: Vec<String>,
    code: i32,
    /// What stderr must contain.
    expect: Vec<String>,
    /// Whether the probe was already refused before this branch (for the table).
    before: bool,
}

fn probe(
    kind: &'static str,
    files: &[(&'static str, &str)],
    args: &str,
    code: i32,
    expect: &[&str],
) -> Probe {
    Probe {
        kind,
        files: files.iter().map(|(n, t)| (*n, t.to_string())).collect(),
        setup: None,
        args: args.split_whitespace().map(String::from).collect(),
        code,
        expect: expect.iter().map(|s| s.to_string()).collect(),
        before: false,
    }
}

impl Probe {
    fn old(mut self) -> Self {
        self.before = true;
        self
    }
    fn with(mut self, f: impl Fn(&Path) -> bool + 'static) -> Self {
        self.setup = Some(Box::new(f));
        self
    }
    fn file(mut self, name: &'static str, text: String) -> Self {
        self.files.push((name, text));
        self
    }
}

fn mkfifo(p: &Path) -> bool {
    Command::new("mkfifo")
        .arg(p)
        .status()
        .is_ok_and(|s| s.success())
}

/// A character device like /dev/null, made in the probe's folder (root only).
fn mknod_null(p: &Path) -> bool {
    Command::new("mknod")
        .arg(p)
        .args(["c", "1", "3"])
        .status()
        .is_ok_and(|s| s.success())
}

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

/// A folder no one but root may write into.
fn read_only(d: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    std::fs::create_dir(d).is_ok()
        && std::fs::set_permissions(d, std::fs::Permissions::from_mode(0o555)).is_ok()
}

/// Locks `d` as a writer does and keeps the lock for the rest of the test
/// process (another writer: this process).
fn hold_lock(d: &Path) -> bool {
    match drillsim::sink::guard::FolderLock::acquire(d) {
        Ok(l) => {
            std::mem::forget(l);
            true
        }
        Err(_) => false,
    }
}

fn symlink(to: &Path, at: &Path) -> bool {
    std::os::unix::fs::symlink(to, at).is_ok()
}

/// Runs one probe; `Err` says what went wrong.
fn run(p: &Probe, n: usize) -> Result<(Output, f64), String> {
    let root = tmpdir(&format!("probe{n}"));
    let w = root.join("a/b/w");
    std::fs::create_dir_all(&w).unwrap();
    for (name, text) in &p.files {
        let f = w.join(name);
        std::fs::create_dir_all(f.parent().unwrap()).unwrap();
        std::fs::write(f, text).unwrap();
    }
    if let Some(s) = &p.setup {
        if !s(&w) {
            return Err("SKIP: setup not possible here".into());
        }
    }
    let before = snapshot(&root);
    let args: Vec<String> = p
        .args
        .iter()
        .map(|a| match a.strip_prefix('@') {
            Some(rest) => w.join(rest).display().to_string(),
            None => a.replace("=@", &format!("={}/", w.display())),
        })
        .collect();
    let t = Instant::now();
    // stdout and stderr go to files outside the probe's folder; a command
    // still running after a minute (an old build running a huge scenario)
    // is killed.
    let logs = tmpdir(&format!("probe{n}-log"));
    let mut child = Command::new(binary())
        .args(&args)
        .current_dir(&w)
        .stdin(std::process::Stdio::null())
        .stdout(std::fs::File::create(logs.join("stdout")).unwrap())
        .stderr(std::fs::File::create(logs.join("stderr")).unwrap())
        .spawn()
        .unwrap();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break Some(s);
        }
        if t.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let secs = t.elapsed().as_secs_f64();
    let Some(status) = status else {
        let _ = std::fs::remove_dir_all(&root);
        return Err("TIMEOUT: still running after 60 s".into());
    };
    let out = Output {
        status,
        stdout: std::fs::read(logs.join("stdout")).unwrap(),
        stderr: std::fs::read(logs.join("stderr")).unwrap(),
    };
    let _ = std::fs::remove_dir_all(&logs);
    let after = snapshot(&root);
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    let mut problems = Vec::new();
    if out.status.code() != Some(p.code) {
        problems.push(format!("exit {:?}, expected {}", out.status.code(), p.code));
    }
    for e in &p.expect {
        if !err.contains(e.as_str()) {
            problems.push(format!("stderr lacks {e:?}"));
        }
    }
    if before != after {
        let changed: Vec<String> = after
            .keys()
            .chain(before.keys())
            .filter(|k| before.get(*k) != after.get(*k))
            .map(|k| k.display().to_string())
            .collect();
        problems.push(format!("wrote or changed {changed:?}"));
    }
    let _ = std::fs::remove_dir_all(&root);
    if problems.is_empty() {
        Ok((out, secs))
    } else {
        Err(format!("{}; stderr: {}", problems.join("; "), err.trim()))
    }
}

fn probes() -> Vec<Probe> {
    let g = GOOD;
    let urdf = lab_urdf();
    let deep = format!(
        "<robot name=\"x\">{}{}</robot>",
        "<a>".repeat(50_000),
        "</a>".repeat(50_000)
    );
    let reduce = "reduce @rig.urdf --out @o/reduced.toml";
    let run = |f: &str| format!("run @{f} --out @o");
    let p = vec![
        // Scenario syntax, types, ranges: refused before this branch.
        probe("TOML syntax error", &[("s.toml", &g.replace("duration = 2.0", "duration = = 2"))], &run("s.toml"), 2, &["s.toml", ":4"]).old(),
        probe("unknown key", &[("s.toml", &g.replace("m = 0.708", "m = 0.708\nmass_of_moon = 1"))], &run("s.toml"), 2, &["s.toml", "mass_of_moon"]).old(),
        probe("wrong type", &[("s.toml", &g.replace("m = 0.708", "m = \"heavy\""))], &run("s.toml"), 2, &["s.toml", "rig.m"]).old(),
        probe("missing key", &[("s.toml", &g.replace("duration = 2.0\n", ""))], &run("s.toml"), 2, &["s.toml", "duration"]).old(),
        probe("negative mass", &[("s.toml", &g.replace("m = 0.708", "m = -1.0"))], &run("s.toml"), 2, &["rig.m", "-1", "> 0"]).old(),
        probe("imbalance angle on a ROM", &[("s.toml", &g.replace("m = 0.708", "m = 0.708\nimbalance_angle = 1.0"))], &run("s.toml"), 2, &["s.toml", "rig.imbalance_angle", "pre-bend", "rapier"]),
        probe("NaN parameter", &[("s.toml", &g.replace("m = 0.708", "m = nan"))], &run("s.toml"), 2, &["rig.m", "NaN", "finite"]).old(),
        probe("infinite duration", &[("s.toml", &g.replace("duration = 2.0", "duration = inf"))], &run("s.toml"), 2, &["duration", "finite"]).old(),
        probe("unknown model", &[("s.toml", &g.replace("rom.liao4", "rom.nope"))], &run("s.toml"), 2, &["model", "rom.nope", "unknown model"]).old(),
        probe("other schema", &[("s.toml", &g.replace("schema = 1", "schema = 7"))], &run("s.toml"), 2, &["schema", "7"]).old(),
        probe("two drives", &[("s.toml", &g.replace("torque = 0.0205", "torque = 0.0205\nspeed_rpm = 5.0"))], &run("s.toml"), 2, &["drive", "exactly one"]).old(),
        probe("rotor larger than shell", &[("s.toml", &g.replace("m = 0.708", "rotor_diameter = 0.5"))], &run("s.toml"), 2, &["rig.rotor_diameter", "smaller"]).old(),
        probe("unknown recording mode", &[("s.toml", format!("{g}[output]\nrerun = \"tape\"\n").as_str())], &run("s.toml"), 2, &["output.rerun", "tape"]).old(),
        probe("missing scenario file", &[], &run("nope.toml"), 2, &["nope.toml", "cannot read"]).old(),
        probe("scenario is a folder", &[], "check @.", 2, &["a folder, not a file"]).old(),
        probe("--frame-rate 0", &[("s.toml", g)], &format!("{} --frame-rate 0", run("s.toml")), 2, &["--frame-rate"]).old(),
        probe("--pair unknown (reduce)", &[], "reduce @rig.urdf --pair rubber-cheese --out @o/r.toml", 2, &["rubber-cheese", "unknown friction pair"]).old().file("rig.urdf", urdf.clone()),
        // Sweep grammar.
        probe("sweep: empty list", &[("s.toml", &SWEEP.replace("[40.0, 80.0]", "[]"))], "sweep @s.toml --out @o --quiet", 2, &["sweep.drive.speed_rpm", "empty list"]).old(),
        probe("sweep: zero step", &[("s.toml", &SWEEP.replace("[40.0, 80.0]", "{ from = 1.0, to = 2.0, step = 0.0 }"))], "sweep @s.toml --out @o --quiet", 2, &["step", "zero"]).old(),
        probe("sweep: unknown range key", &[("s.toml", &SWEEP.replace("[40.0, 80.0]", "{ from = 1.0, to = 2.0, by = 1.0 }"))], "sweep @s.toml --out @o --quiet", 2, &["by", "unknown range key"]).old(),
        probe("sweep: quasi-static without speed", &[("s.toml", &SWEEP.replace("drive.speed_rpm = [40.0, 80.0]", "mode = \"quasi-static\"\nrig.m_b = [0.01]"))], "sweep @s.toml --out @o --quiet", 2, &["quasi-static", "drive.speed_rpm"]).old(),
        probe("sweep: bad point inside the grid", &[("s.toml", &SWEEP.replace("drive.speed_rpm = [40.0, 80.0]", "rig.m_b = [0.01, -1.0]"))], "sweep @s.toml --out @o --quiet", 2, &["sweep.rig.m_b", "-1", "inside the grid"]).old(),
        probe("sweep: more than 10^6 points", &[("s.toml", &SWEEP.replace("drive.speed_rpm = [40.0, 80.0]", "rig.m_b = { from = 0.0, to = 0.01, count = 1000 }\nrig.e = { from = 0.0, to = 0.01, count = 1001 }"))], "sweep @s.toml --out @o --quiet", 2, &["10^6"]).old(),
        probe("sweep: unknown table", &[("s.toml", &SWEEP.replace("drive.speed_rpm", "moon.speed_rpm"))], "sweep @s.toml --out @o --quiet", 2, &["sweep.moon", "names no parameter"]).old(),
        probe("--shard 3/2", &[("s.toml", SWEEP)], "sweep @s.toml --out @o --quiet --shard 3/2", 2, &["--shard", "1 <= I <= N"]).old(),
        probe("merge: not a sweep folder", &[("x/readme", "x")], "merge @x --out @o", 2, &["manifest.json", "not a sweep folder"]).old(),
        // URDF: structure (before) and numbers (new).
        probe("URDF not well-formed", &[("rig.urdf", "<robot name=\"x\"><link")], reduce, 2, &["rig.urdf", "does not parse"]).old(),
        probe("URDF missing link", &[], reduce, 2, &["rig.urdf", "shell"]).old().file("rig.urdf", urdf.replace("<link name=\"shell\"/>", "")),
        probe("URDF spring stiffness NaN", &[], reduce, 2, &["rod_2_y", "stiffness", "finite"]).old().file("rig.urdf", urdf.replacen("joint=\"rod_2_y\" stiffness=\"", "joint=\"rod_2_y\" stiffness=\"NaN\" was=\"", 1)),
        probe("URDF mass NaN", &[], reduce, 2, &["link \"rod_3\"", "mass", "NaN", "finite"]).file("rig.urdf", in_link(&urdf, "rod_3", "<mass value=\"", "<mass value=\"NaN\" was=\"")),
        probe("URDF mass negative", &[], reduce, 2, &["link \"bottom_disc\"", "mass", ">= 0"]).file("rig.urdf", in_link(&urdf, "bottom_disc", "<mass value=\"", "<mass value=\"-")),
        probe("URDF mass 0 with inertia", &[], reduce, 2, &["link \"bottom_disc\"", "without mass"]).file("rig.urdf", in_link(&urdf, "bottom_disc", "<mass value=\"", "<mass value=\"0\" was=\"")),
        probe("URDF inertia negative", &[], reduce, 2, &["link \"rod_2\"", "inertia", "semi-definite"]).file("rig.urdf", in_link(&urdf, "rod_2", "ixx=\"", "ixx=\"-")),
        probe("URDF inertia zero on a body", &[], reduce, 2, &["link \"rod_3\"", "positive definite"]).file("rig.urdf", in_link(&urdf, "rod_3", "<inertia ixx=", "<inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/><x a=")),
        probe("URDF inertia breaks the triangle inequality", &[], reduce, 2, &["link \"top_disc\"", "triangle inequality"]).file("rig.urdf", in_link(&urdf, "top_disc", "izz=\"", "izz=\"1").replace("izz=\"10.0059\"", "izz=\"1\"")),
        probe("URDF inertia infinite", &[], reduce, 2, &["link \"rod_1\"", "inf"]).file("rig.urdf", in_link(&urdf, "rod_1", "iyy=\"", "iyy=\"inf\" was=\"")),
        probe("URDF origin xyz NaN", &[], reduce, 2, &["joint \"rod_0_clamp\"", "origin xyz", "finite"]).file("rig.urdf", urdf.replacen("<origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>\n  </joint>\n  <link name=\"rod_1_x_link\"/>", "<origin xyz=\"0 NaN 0\" rpy=\"0 0 0\"/>\n  </joint>\n  <link name=\"rod_1_x_link\"/>", 1)),
        probe("URDF origin rpy infinite", &[], reduce, 2, &["link \"rod_4\"", "inertial/origin rpy", "finite"]).file("rig.urdf", in_link(&urdf, "rod_4", "rpy=\"0 0 0\"", "rpy=\"0 inf 0\"")),
        probe("URDF duplicate link", &[], reduce, 2, &["link \"rod_2\"", "defined twice"]).file("rig.urdf", urdf.replacen("<link name=\"shell\"/>", "<link name=\"shell\"/><link name=\"rod_2\"/>", 1)),
        probe("URDF duplicate joint", &[], reduce, 2, &["joint \"drive\"", "defined twice"]).file("rig.urdf", urdf.replacen("<joint name=\"shell_mount\"", "<joint name=\"drive\"", 1)),
        probe("URDF spring on no joint", &[], reduce, 2, &["rod_99_x", "names no joint"]).file("rig.urdf", urdf.replacen("</robot>", "<drillsim:spring joint=\"rod_99_x\" stiffness=\"1\"/></robot>", 1)),
        probe("URDF 50,000 nested elements", &[("rig.urdf", &deep)], reduce, 2, &["rig.urdf", "deeper than 64"]),
        probe("URDF over 16 MiB", &[], reduce, 2, &["rig.urdf", "16 MiB"]).file("rig.urdf", urdf.replacen("<robot", &format!("<!--{}--><robot", " ".repeat(17 << 20)), 1)),
        // Names (new).
        probe("name climbing out (../../x)", &[("s.toml", &g.replace("name = \"probe\"", "name = \"../../drillsim-escape\""))], "run @s.toml", 2, &["s.toml", "key `name`", "../../drillsim-escape", "one path component"]),
        probe("name absolute", &[("s.toml", &g.replace("name = \"probe\"", "name = \"/tmp/drillsim-escape\""))], "run @s.toml", 2, &["key `name`", "one path component"]),
        probe("name ..", &[("s.toml", &g.replace("name = \"probe\"", "name = \"..\""))], "run @s.toml", 2, &["key `name`", "starts with `.`"]),
        probe("name .", &[("s.toml", &g.replace("name = \"probe\"", "name = \".\""))], "run @s.toml", 2, &["key `name`", "starts with `.`"]),
        probe("name empty", &[("s.toml", &g.replace("name = \"probe\"", "name = \"\""))], "run @s.toml", 2, &["key `name`", "empty"]),
        probe("name with a newline", &[("s.toml", &g.replace("name = \"probe\"", "name = \"a\\nb\""))], "check @s.toml", 2, &["key `name`", "\"a\\nb\"", "'\\n'"]),
        probe("name with NUL", &[("s.toml", &g.replace("name = \"probe\"", "name = \"a\\u0000b\""))], "check @s.toml", 2, &["key `name`", "'\\0'"]),
        probe("name of 5,000 characters", &[("s.toml", &g.replace("name = \"probe\"", &format!("name = \"{}\"", "n".repeat(5000))))], "check @s.toml", 2, &["key `name`", "(5000 characters)", "more than 100"]),
        probe("file stem that is no name", &[("my+run.toml", &g.replace("name = \"probe\"\n", ""))], "run @my+run.toml", 2, &["my+run.toml", "stem", "set `name`"]),
        probe("recording file climbing out", &[("s.toml", format!("{g}[output]\nrerun = \"save=../../x.rrd\"\n").as_str())], &run("s.toml"), 2, &["output.rerun", "goes into the run's folder"]),
        probe("sweep axis setting a recording path", &[("s.toml", &SWEEP.replace("drive.speed_rpm = [40.0, 80.0]", "output.rerun = [\"save=../../x.rrd\"]"))], "sweep @s.toml --out @o --quiet", 2, &["sweep.output.rerun", "goes into the run's folder"]),
        // Write targets (new).
        probe("model --out FIFO", &[], "model --out @fifo", 2, &["fifo", "FIFO"]).with(|w| mkfifo(&w.join("fifo"))),
        probe("model --out character device", &[], "model --out @node", 2, &["node", "character device"]).with(|w| mknod_null(&w.join("node"))),
        probe("model --out folder", &[("d/x", "x")], "model --out @d", 2, &["folder"]),
        probe("model --out link to a folder", &[("d/x", "x")], "model --out @link", 2, &["link", "symbolic link (to a folder)"]).with(|w| symlink(&w.join("d"), &w.join("link"))),
        probe("model --out dangling link", &[], "model --out @link", 2, &["link", "dangling"]).with(|w| symlink(&w.join("nowhere"), &w.join("link"))),
        probe("reduce --out FIFO (before identifying)", &[], "reduce @rig.urdf --out @fifo", 2, &["fifo", "FIFO"]).file("rig.urdf", urdf.clone()).with(|w| mkfifo(&w.join("fifo"))),
        probe("--rerun save=FIFO", &[("s.toml", g)], &format!("{} --rerun save=@fifo", run("s.toml")), 2, &["fifo", "FIFO"]).with(|w| mkfifo(&w.join("fifo"))),
        probe("samples.csv is a FIFO in the run folder", &[("s.toml", g)], &run("s.toml"), 2, &["samples.csv", "FIFO"]).with(|w| std::fs::create_dir(w.join("o")).is_ok() && mkfifo(&w.join("o/samples.csv"))),
        probe("summary.json is a link in the run folder", &[("s.toml", g), ("victim", "keep")], &run("s.toml"), 2, &["summary.json", "symbolic link"]).with(|w| std::fs::create_dir(w.join("o")).is_ok() && symlink(&w.join("victim"), &w.join("o/summary.json"))),
        probe("runs.csv is a link in the sweep folder", &[("s.toml", SWEEP), ("victim", "keep")], "sweep @s.toml --out @o --quiet", 2, &["runs.csv", "symbolic link"]).with(|w| std::fs::create_dir(w.join("o")).is_ok() && symlink(&w.join("victim"), &w.join("o/runs.csv"))),
        // I/O on the way (exit 3), each naming the path and the operation.
        probe("run --out onto a regular file", &[("s.toml", g), ("file", "keep")], "run @s.toml --out @file", 3, &["cannot create folder", "a/b/w/file", "a regular file, not a folder"]),
        probe("sweep --out onto a regular file", &[("s.toml", SWEEP), ("file", "keep")], "sweep @s.toml --out @file --quiet", 3, &["cannot create folder", "a/b/w/file", "a regular file, not a folder"]),
        probe("validate --out onto a regular file", &[("file", "keep")], "validate theory --fast --out @file", 3, &["cannot create folder", "a/b/w/file", "a regular file, not a folder"]),
        probe("run --out under a regular file", &[("s.toml", g), ("file", "keep")], "run @s.toml --out @file/o", 3, &["cannot create folder", "a/b/w/file/o", "Not a directory"]),
        probe("model --out under a regular file", &[("file", "keep")], "model --out @file/x.urdf", 3, &["cannot create", "a/b/w/file/x.urdf.tmp", "Not a directory"]),
        probe("run --out in a read-only folder (not root)", &[("s.toml", g)], "run @s.toml --out @ro/o", 3, &["cannot create folder", "a/b/w/ro/o", "Permission denied"]).with(|w| !is_root() && read_only(&w.join("ro"))),
        probe("run --out where no one may write (/sys)", &[("s.toml", g)], "run @s.toml --out /sys/drillsim-probe", 3, &["cannot create folder /sys/drillsim-probe"]),
        probe("model --out where no one may write (/sys)", &[], "model --out /sys/drillsim-probe.urdf", 3, &["cannot create /sys/drillsim-probe.urdf.tmp"]),
        probe("run --out with a name too long", &[("s.toml", g)], &format!("run @s.toml --out @o/{}", "n".repeat(300)), 3, &["cannot create folder", "a/b/w/o/nnnn", "File name too long"]),
        probe("sweep --out with a name too long", &[("s.toml", SWEEP)], &format!("sweep @s.toml --out @o/{} --quiet", "n".repeat(300)), 3, &["cannot create folder", "a/b/w/o/nnnn", "File name too long"]),
        // Another writer (exit 4).
        probe("run into a folder locked by another process", &[("s.toml", g)], "run @s.toml --out @o", 4, &["a/b/w/o is in use", &format!("process {}", std::process::id())]).with(|w| hold_lock(&w.join("o"))),
        probe("sweep into a folder locked by another process", &[("s.toml", SWEEP)], "sweep @s.toml --out @o --quiet", 4, &["a/b/w/o is in use"]).with(|w| hold_lock(&w.join("o"))),
        // Output size (new).
        probe("sample_rate = 1e9", &[("s.toml", format!("{g}[output]\nsample_rate = 1e9\n").as_str())], &run("s.toml"), 2, &["output.sample_rate", "2.00e9 samples", "10^8", "--allow-large"]),
        probe("duration = 1e12", &[("s.toml", &g.replace("duration = 2.0", "duration = 1e12"))], "check @s.toml", 2, &["samples", "--allow-large"]),
        probe("rk4 with 10^10 steps", &[("s.toml", format!("{g}[integrator]\nmethod = \"rk4\"\ndt = 1e-8\n[output]\nsample_rate = 1.0\n").replace("duration = 2.0", "duration = 1000.0").as_str())], "check @s.toml", 2, &["integrator.dt", "fixed steps", "--allow-large"]),
        probe("rig run writing over 2 GB", &[("s.toml", "schema = 1\nname = \"big\"\nmodel = \"rapier\"\nduration = 3000.0\n[rapier]\ndt = 1e-4\n[contact]\npair = \"rubber-aluminium\"\n[drive]\nspeed_rpm = 50.0\n[output]\nsample_rate = 10000.0\nframe_rate = 1000.0\n")], &run("s.toml"), 2, &["would write", "2.0 GB", "--allow-large"]),
        probe("sweep point too large", &[("s.toml", &SWEEP.replace("drive.speed_rpm = [40.0, 80.0]", "output.sample_rate = [100.0, 1e9]"))], "sweep @s.toml --out @o --quiet", 2, &["sweep (output.sample_rate)", "grid point 1", "--allow-large"]),
    ];
    p
}

#[test]
fn every_kind_of_bad_input_is_refused_and_nothing_is_written() {
    let probes = probes();
    assert!(probes.len() >= 40, "{} probes", probes.len());
    let mut failures = Vec::new();
    let mut table = vec![
        "| kind | exit | message (first line) | before |".to_string(),
        "|---|---|---|---|".to_string(),
    ];
    for (n, p) in probes.iter().enumerate() {
        match run(p, n) {
            Ok((out, secs)) => {
                let err = String::from_utf8_lossy(&out.stderr);
                let first = err.lines().next().unwrap_or("").replace('|', "\\|");
                let first: String = first.chars().take(160).collect();
                table.push(format!(
                    "| {} | {} | `{}` | {} |",
                    p.kind,
                    p.code,
                    first,
                    if p.before { "handled" } else { "new" }
                ));
                assert!(secs < 30.0, "{}: took {secs:.1} s", p.kind);
            }
            Err(e) if e.starts_with("SKIP") => {
                table.push(format!("| {} | - | (skipped: {e}) | |", p.kind));
            }
            Err(e) => {
                table.push(format!(
                    "| {} | FAILED | {} | {} |",
                    p.kind,
                    e.replace('|', "\\|"),
                    if p.before { "handled" } else { "new" }
                ));
                failures.push(format!("{}: {e}", p.kind));
            }
        }
    }
    if report_mode() {
        println!("{}", table.join("\n"));
        return;
    }
    assert!(
        failures.is_empty(),
        "{} probes failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn deep_xml_is_refused_fast() {
    let d = tmpdir("deep");
    let f = d.join("deep.urdf");
    std::fs::write(
        &f,
        format!(
            "<robot name=\"x\">{}{}</robot>",
            "<a>".repeat(50_000),
            "</a>".repeat(50_000)
        ),
    )
    .unwrap();
    let t = Instant::now();
    let o = Command::new(binary())
        .arg("reduce")
        .arg(&f)
        .output()
        .unwrap();
    let secs = t.elapsed().as_secs_f64();
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(secs < 2.0, "took {secs:.2} s");
}

/// A sweep that takes a few seconds: 6 points of 20 s.
const SLOW_SWEEP: &str = r#"schema = 1
name = "slow"
model = "rom.exact3"
duration = 20.0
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
[sweep]
drive.speed_rpm = [40.0, 60.0, 80.0, 100.0, 120.0, 140.0]
"#;

#[test]
fn a_second_writer_is_refused_at_once_with_the_holders_pid() {
    let d = tmpdir("lock");
    let f = d.join("slow.toml");
    std::fs::write(&f, SLOW_SWEEP).unwrap();
    let out = d.join("o");
    let first = Command::new(binary())
        .args(["sweep", "--quiet", "--threads", "1"])
        .arg(&f)
        .arg("--out")
        .arg(&out)
        .stderr(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let lock = out.join(".drillsim.lock");
    let t = Instant::now();
    while !std::fs::read_to_string(&lock).is_ok_and(|s| s.trim() == first.id().to_string())
        || !out.join("manifest.json").is_file()
    {
        assert!(
            t.elapsed() < Duration::from_secs(30),
            "no lock file with the first pid"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    for cmd in ["sweep", "run", "merge"] {
        let mut c = Command::new(binary());
        match cmd {
            "sweep" => c.args(["sweep", "--quiet"]).arg(&f),
            "run" => c.arg("run").arg(&f),
            _ => c.arg("merge").arg(&out),
        };
        let t = Instant::now();
        let second = c.arg("--out").arg(&out).output().unwrap();
        let err = String::from_utf8_lossy(&second.stderr);
        assert_eq!(second.status.code(), Some(4), "{cmd}: {err}");
        assert!(
            err.contains(&format!("process {}", first.id()))
                && err.contains(&out.display().to_string()),
            "{cmd}: {err}"
        );
        assert!(
            t.elapsed() < Duration::from_secs(5),
            "{cmd}: refused at once"
        );
    }
    let o = first.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        out.join("runs.csv").is_file(),
        "the first completes normally"
    );
    assert!(!lock.exists(), "the lock file goes with its holder");
    let runs = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    assert_eq!(runs.lines().count(), 7, "{runs}");
}

#[test]
fn a_link_named_on_the_command_line_is_kept_and_its_file_replaced() {
    let d = tmpdir("explicit-link");
    let real = d.join("real.urdf");
    std::fs::write(&real, "old").unwrap();
    let link = d.join("link.urdf");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    let o = Command::new(binary())
        .arg("model")
        .arg("--out")
        .arg(&link)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(std::fs::read_to_string(&real).unwrap().contains("<robot"));
}

#[test]
fn threads_are_capped_and_an_empty_shard_is_said() {
    let d = tmpdir("limits");
    let f = d.join("s.toml");
    std::fs::write(&f, SWEEP).unwrap();
    let o = Command::new(binary())
        .args(["sweep", "--quiet", "--threads", "100000", "--shard", "3/5"])
        .arg(&f)
        .arg("--out")
        .arg(d.join("o"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("--threads 100000 capped"), "{err}");
    assert!(err.contains("shard 3/5 holds no points"), "{err}");
}

#[test]
fn check_prints_the_estimate_and_allow_large_lifts_the_limit() {
    let d = tmpdir("estimate");
    let f = d.join("s.toml");
    std::fs::write(&f, format!("{GOOD}[output]\nsample_rate = 1e9\n")).unwrap();
    let o = Command::new(binary())
        .arg("check")
        .arg(&f)
        .arg("--allow-large")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(text.contains("estimate: 2.00e9 samples"), "{text}");
    let g = d.join("g.toml");
    std::fs::write(&g, SWEEP).unwrap();
    let o = Command::new(binary())
        .arg("check")
        .arg(&g)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success());
    assert!(text.contains("samples over 2 points"), "{text}");
}

#[test]
fn help_lists_the_exit_codes_by_class() {
    let o = Command::new(binary()).arg("--help").output().unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success());
    for e in drillsim::exit::Exit::ALL {
        let line = format!("{:<4} {}", e.code(), e.meaning());
        assert!(text.contains(&line), "--help lacks `{line}`:\n{text}");
    }
}
