//! `drillsim sweep` and `drillsim merge`: refusal of bad grids before any run,
//! results independent of the thread count, resume after an interruption,
//! sharded + merged equal to unsharded, failed runs recorded, quasi-static
//! chains, and the figures.

use std::path::{Path, PathBuf};
use std::process::Output;

use crate::support::{drillsim, tmpdir};

/// A small, fast grid: rom.exact3, 4 s runs, 3 speeds x 2 mu x 2 m_b.
const BASE: &str = r#"schema = 1
name = "small"
model = "rom.exact3"
duration = 4.0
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
transient = 1.0
"#;

const GRID: &str = r#"[sweep]
drive.speed_rpm = { from = 40.0, to = 200.0, step = 80.0 }
contact.mu = [0.1, 0.7]
rig.m_b = [0.01, 0.08]
"#;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let f = dir.join(name);
    std::fs::write(&f, text).unwrap();
    f
}

fn sweep(file: &Path, out: &Path, extra: &[&str]) -> Output {
    let o = drillsim()
        .arg("sweep")
        .arg(file)
        .arg("--out")
        .arg(out)
        .arg("--quiet")
        .args(extra)
        .output()
        .unwrap();
    o
}

fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "exit {:?}: {}",
        o.status.code(),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn bad_grids_are_refused_before_any_run() {
    let d = tmpdir("bad");
    let cases: &[(&str, &[&str])] = &[
        (
            "[sweep]\nrig.mass_of_moon = [1.0, 2.0]\n",
            &["sweep.rig.mass_of_moon", "unknown field"],
        ),
        (
            "[sweep]\nwarp = [1.0]\n",
            &["sweep.warp", "names no parameter"],
        ),
        (
            "[sweep]\ndrive.speed_rpm = { from = 100.0, to = 10.0, step = 5.0 }\n",
            &["sweep.drive.speed_rpm", "empty range"],
        ),
        (
            "[sweep]\ndrive.speed_rpm = { from = 10.0, to = 100.0, step = 0.0 }\n",
            &["sweep.drive.speed_rpm.step", "zero"],
        ),
        ("[sweep]\nrig.m_b = []\n", &["sweep.rig.m_b", "empty list"]),
        (
            "[sweep]\nrig.m_b = [0.01, -0.02]\n",
            &["sweep.rig.m_b", "-0.02", "must be a finite number >= 0"],
        ),
        (
            "[sweep]\ncontact.pair = [\"rubber-aluminium\", \"glass-ice\"]\n",
            &["sweep.contact.pair", "glass-ice", "unknown friction pair"],
        ),
        (
            "[sweep]\nmode = \"quasi-static\"\nrig.m_b = [0.01]\n",
            &["sweep.mode", "drive.speed_rpm"],
        ),
        (
            "[sweep]\nmode = \"run-up\"\nrig.m_b = [0.01]\n",
            &["sweep.mode", "run-up", "drive.speed_rpm"],
        ),
        (
            "[sweep]\nensemble = [\"initial.phi\"]\nrig.m_b = [0.01]\n",
            &["sweep.ensemble", "initial.phi", "one of this sweep's axes"],
        ),
        (
            "[sweep]\nensemble = [\"drive.speed_rpm\"]\ndrive.speed_rpm = [40.0]\n",
            &["sweep.ensemble", "other than the drive speed"],
        ),
        (
            "[sweep]\nensemble = \"rig.m_b\"\nrig.m_b = [0.01]\n",
            &["sweep.ensemble", "list of axis keys"],
        ),
    ];
    for (i, (grid, expect)) in cases.iter().enumerate() {
        let f = write(&d, &format!("bad{i}.toml"), &format!("{BASE}{grid}"));
        let out = d.join(format!("out{i}"));
        for sub in ["check", "sweep"] {
            let mut cmd = drillsim();
            cmd.arg(sub).arg(&f);
            if sub == "sweep" {
                cmd.arg("--out").arg(&out).arg("--quiet");
            }
            let o = cmd.output().unwrap();
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{sub} case {i}: {err}");
            assert!(
                err.contains(&format!("bad{i}.toml")),
                "names the file: {err}"
            );
            for e in *expect {
                assert!(err.contains(e), "case {i}: expected `{e}` in: {err}");
            }
            assert!(!out.exists(), "case {i}: nothing may be written");
        }
    }
    // A bad shard spec.
    let f = write(&d, "good.toml", &format!("{BASE}{GRID}"));
    for spec in ["5/4", "0/3", "x"] {
        let o = sweep(&f, &d.join("shard"), &["--shard", spec]);
        assert_eq!(o.status.code(), Some(2), "{spec}");
        assert!(String::from_utf8_lossy(&o.stderr).contains("--shard"));
        assert!(!d.join("shard").exists());
    }
}

#[test]
fn thread_count_resume_and_shards_give_identical_outputs() {
    let d = tmpdir("det");
    let f = write(&d, "small.toml", &format!("{BASE}{GRID}"));
    let one = d.join("one");
    let two = d.join("two");
    let s1 = ok(&sweep(&f, &one, &["--threads", "1"]));
    assert!(s1.contains("12 points: 12 completed"), "{s1}");
    ok(&sweep(&f, &two, &["--threads", "2"]));
    let runs = read(&one.join("runs.csv"));
    assert_eq!(runs.lines().count(), 13);
    assert_eq!(runs, read(&two.join("runs.csv")), "1 vs 2 threads");
    assert_eq!(
        read(&one.join("poincare.csv")),
        read(&two.join("poincare.csv"))
    );
    for png in ["characteristic.png", "extremes.png", "phase-map.png"] {
        let b = std::fs::read(one.join(png)).unwrap();
        assert!(b.len() > 1000 && b.starts_with(b"\x89PNG"), "{png}");
    }

    // Resume: an interrupted sweep leaves some point files, maybe a temporary
    // file and (worst case) a truncated point file; the outputs are not there yet.
    let part = d.join("part");
    std::fs::create_dir_all(part.join("points")).unwrap();
    std::fs::copy(one.join("manifest.json"), part.join("manifest.json")).unwrap();
    for i in [0, 3, 4, 9] {
        let n = format!("points/{i:06}.json");
        std::fs::copy(one.join(&n), part.join(&n)).unwrap();
    }
    let half = read(&one.join("points/000005.json"));
    std::fs::write(part.join("points/000005.json"), &half[..half.len() / 2]).unwrap();
    std::fs::write(part.join("points/000006.json.tmp"), "{\"index\": 6").unwrap();
    let s = ok(&sweep(&f, &part, &["--threads", "2"]));
    assert!(s.contains("8 run now, 4 already done"), "{s}");
    assert_eq!(
        read(&part.join("runs.csv")),
        runs,
        "resumed == uninterrupted"
    );
    // Run again: nothing left to do.
    let s = ok(&sweep(&f, &part, &[]));
    assert!(s.contains("0 run now, 12 already done"), "{s}");

    // Shards: 3 slices in 3 folders, merged.
    let shards: Vec<PathBuf> = (1..=3).map(|i| d.join(format!("shard{i}"))).collect();
    for (i, dir) in shards.iter().enumerate() {
        let s = ok(&sweep(&f, dir, &["--shard", &format!("{}/3", i + 1)]));
        assert!(s.contains("drillsim merge"), "{s}");
        assert!(!dir.join("runs.csv").exists());
    }
    // Merging two of three shards is refused (points missing).
    let o = drillsim()
        .arg("merge")
        .args(&shards[..2])
        .arg("--out")
        .arg(d.join("merged2"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("4 of 12 grid points"), "{err}");
    // The shard folders say how many shards there are: the merge names the
    // one whose points are missing (chains dealt round-robin: the third).
    assert!(err.contains("shard 3/3"), "{err}");
    let merged = d.join("merged");
    ok(&drillsim()
        .arg("merge")
        .args(&shards)
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap());
    assert_eq!(
        read(&merged.join("runs.csv")),
        runs,
        "sharded + merged == unsharded"
    );
    assert_eq!(
        read(&merged.join("poincare.csv")),
        read(&one.join("poincare.csv"))
    );

    // A folder of another scenario is refused, not mixed.
    let other = write(
        &d,
        "other.toml",
        &format!("{BASE}{GRID}").replace("4.0", "3.0"),
    );
    let o = sweep(&other, &one, &[]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "a destination refused before any work"
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("another scenario"));
}

#[test]
fn a_diverging_run_is_recorded_and_the_sweep_goes_on() {
    // RK4 with dt = 50 ms is unstable on the contact stiffness (omega ~ 600
    // rad/s needs dt < 4.6 ms) and the rotor starts in contact: that point
    // must diverge, the other completes.
    let d = tmpdir("fail");
    let text = BASE
        .replace(
            "[output]\nsample_rate = 200.0",
            "[integrator]\nmethod = \"rk4\"\ndt = 1e-4\n[output]\nsample_rate = 10.0",
        )
        .replace("m_b = 0.03", "m_b = 0.08")
        .replace("rho = 0.019", "rho = 0.0197")
        + "[sweep]\nintegrator.dt = [1e-4, 0.05]\n";
    let f = write(&d, "fail.toml", &text);
    let s = ok(&sweep(&f, &d.join("out"), &[]));
    assert!(s.contains("2 points: 1 completed, 1 diverged"), "{s}");
    let runs = read(&d.join("out/runs.csv"));
    let rows: Vec<&str> = runs.lines().collect();
    assert!(rows[1].contains(",completed,"), "{}", rows[1]);
    assert!(rows[2].contains(",diverged,"), "{}", rows[2]);
    let json = read(&d.join("out/sweep.json"));
    assert!(json.contains("\"diverged\": 1"), "{json}");
}

#[test]
fn quasi_static_chains_run_up_then_down_from_the_previous_state() {
    let d = tmpdir("qs");
    let text = format!(
        "{BASE}[sweep]\nmode = \"quasi-static\"\ndrive.speed_rpm = [40.0, 120.0, 200.0]\nrig.m_b = [0.01, 0.08]\n"
    );
    let f = write(&d, "qs.toml", &text);
    let s = ok(&sweep(&f, &d.join("out"), &["--threads", "2"]));
    assert!(s.contains("10 points"), "{s}");
    let runs = read(&d.join("out/runs.csv"));
    let rows: Vec<Vec<&str>> = runs
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    // Per chain: up 40, 120, 200, then down 120, 40.
    let want = [
        ("up", "40"),
        ("up", "120"),
        ("up", "200"),
        ("down", "120"),
        ("down", "40"),
    ];
    for (k, r) in rows.iter().enumerate() {
        let (branch, speed) = want[k % 5];
        assert_eq!((r[2], r[4]), (branch, speed), "row {k}: {r:?}");
        assert_eq!(r[1], (k / 5).to_string());
        let from = if k % 5 == 0 { "initial" } else { "previous" };
        assert_eq!(r[6], from, "row {k}");
    }
}

#[test]
fn run_plots_writes_four_pngs() {
    let d = tmpdir("plots");
    let f = write(&d, "one.toml", BASE);
    let out = d.join("out");
    ok(&drillsim()
        .arg("run")
        .arg(&f)
        .arg("--out")
        .arg(&out)
        .arg("--plots")
        .output()
        .unwrap());
    for png in ["orbit.png", "rho.png", "phase-portrait.png", "spectra.png"] {
        let b = std::fs::read(out.join(png)).unwrap();
        assert!(b.len() > 1000 && b.starts_with(b"\x89PNG"), "{png}");
        assert!(!out.join(png.replace(".png", ".tmp.png")).exists());
    }
}

#[test]
fn ranges_and_lists_expand_to_the_values_asked_for() {
    use drillsim::run::load_text as parse;
    use drillsim::scenario::{AxisValue, SweepMode};
    let sc = |grid: &str| {
        parse(&format!("{BASE}{grid}"), "<test>", "t").unwrap_or_else(|e| panic!("{e}"))
    };
    let nums = |sc: &drillsim::scenario::Scenario, k: usize| -> Vec<f64> {
        sc.sweep.as_ref().unwrap().axes[k]
            .values
            .iter()
            .map(|v| match v {
                AxisValue::Number(x) => *x,
                AxisValue::Text(_) => f64::NAN,
            })
            .collect()
    };
    // 10 to 200 by 5: 39 speeds, both ends included (Figs. 4.6-4.8).
    let s = sc("[sweep]\ndrive.speed_rpm = { from = 10.0, to = 200.0, step = 5.0 }\n");
    let v = nums(&s, 0);
    assert_eq!(v.len(), 39);
    assert_eq!((v[0], v[38]), (10.0, 200.0));
    // Descending with a negative step; a count; a list; the speed axis goes last.
    let s = sc("[sweep]\ndrive.speed_rpm = { from = 30, to = 10, step = -10 }\nrig.m_b = { from = 0.0, to = 0.02, count = 3 }\nmode = \"quasi-static\"\n");
    let spec = s.sweep.as_ref().unwrap();
    assert_eq!(spec.mode, SweepMode::QuasiStatic);
    assert_eq!(spec.axes[0].key, "rig.m_b");
    assert_eq!(nums(&s, 0), vec![0.0, 0.01, 0.02]);
    assert_eq!(nums(&s, 1), vec![30.0, 20.0, 10.0]);
    let g = drillsim::sweep::grid::expand(&s).unwrap();
    // 3 chains of up 3 + down 2.
    assert_eq!(g.points.len(), 15);
    assert_eq!(g.chains(), 3);
    // A grid point is the base scenario with the axis values written in.
    let p = &g.points[1];
    assert_eq!(p.scenario.params.m_b, 0.0);
    assert_eq!(
        p.scenario.drive.speed(0.0),
        Some(drillsim::model::drive::rpm(20.0))
    );
    // contact.mu under the switch law sets mu_s = mu_k.
    let s = sc("[sweep]\ncontact.mu = [0.7]\n");
    let g = drillsim::sweep::grid::expand(&s).unwrap();
    assert_eq!(
        g.points[0].scenario.law.friction,
        drillsim::model::contact::FrictionLaw::Switch {
            mu_s: 0.7,
            mu_k: 0.7
        }
    );
}

/// A short quasi-static chain on the rig: up 60, up 70, down 60 rpm.
const RIG_CHAIN: &str = r#"schema = 1
name = "rig-qs"
model = "rapier"
duration = 0.2
[rig]
m_b = 0.028
[contact]
pair = "rubber-aluminium"
[drive]
speed_rpm = 60.0
[initial]
rho = 0.015
[output]
sample_rate = 1000.0
transient = 0.05
[sweep]
mode = "quasi-static"
drive.speed_rpm = [60.0, 70.0]
"#;

#[test]
fn a_quasi_static_rig_sweep_hands_the_whole_multibody_state_on() {
    let base = drillsim::run::load_text(RIG_CHAIN, "rig-qs.toml", "rig-qs").unwrap();
    let grid = drillsim::sweep::grid::expand(&base).unwrap();
    assert_eq!(grid.points.len(), 3, "up 60, up 70, down 60");
    let first = drillsim::sweep::run_point(&grid.points[0], None);
    let state = first
        .final_rig
        .clone()
        .expect("a completed rig run keeps its state");
    let end = first.final_state.unwrap();
    // The next speed starts where the previous one stopped: rotor position,
    // whirl and spin angles (and, unseen here, every joint and rate).
    let next = grid.points[1].scenario.starting_from_rig(state).unwrap();
    let mut m = drillsim::record::Memory::default();
    drillsim::run::run_into(&next, &mut m).unwrap();
    let s0 = &m.samples[0];
    assert!(
        (s0.rho - end[0]).abs() < 1e-12,
        "rho {} vs {}",
        s0.rho,
        end[0]
    );
    assert!((s0.whirl - (end[1] + end[2])).abs() < 1e-9, "whirl");
    assert!(
        (s0.alpha - end[3]).abs() < 1e-9,
        "alpha {} vs {}",
        s0.alpha,
        end[3]
    );
    assert!(
        s0.rho > 0.005,
        "started displaced, not from rest: rho {}",
        s0.rho
    );
    // Through the sweep: the same run, marked as continued.
    let second = drillsim::sweep::run_point(&grid.points[1], Some(&first));
    assert_eq!(second.started_from, "previous");
    let last = m.samples.last().unwrap();
    assert_eq!(second.final_state.unwrap()[0].to_bits(), last.rho.to_bits());
}

#[test]
fn an_interrupted_quasi_static_rig_chain_resumes_as_if_never_stopped() {
    let d = tmpdir("rig-resume");
    let f = write(&d, "r.toml", RIG_CHAIN);
    ok(&sweep(&f, &d.join("a"), &[]));
    ok(&sweep(&f, &d.join("b"), &[]));
    // Interrupt b after its first point: the rest of the chain must start
    // from the first point's file and give the same numbers.
    for k in 1..3 {
        std::fs::remove_file(d.join(format!("b/points/{k:06}.json"))).unwrap();
    }
    std::fs::remove_file(d.join("b/runs.csv")).unwrap();
    let s = ok(&sweep(&f, &d.join("b"), &[]));
    assert!(s.contains("1 already done"), "{s}");
    for file in ["runs.csv", "poincare.csv"] {
        assert_eq!(
            read(&d.join("a").join(file)),
            read(&d.join("b").join(file)),
            "{file}"
        );
    }
}

/// `drillsim check` of a grid of `n` x 100 x 10 points (n = 10: 10^4, 100:
/// 10^5): its stderr and its peak resident memory (VmHWM, kB, polled from
/// /proc while it runs; the high-water mark, so the last poll holds the
/// peak up to then).
fn check_grid_of(d: &Path, n: usize) -> (String, String, u64) {
    let text = format!(
        "{BASE}[sweep]\ndrive.speed_rpm = {{ from = 10.0, to = 200.0, count = 100 }}\nrig.m_b = {{ from = 0.01, to = 0.08, count = {n} }}\nrig.e = {{ from = 0.05, to = 0.07, count = 10 }}\n"
    );
    let f = write(d, &format!("grid{n}.toml"), &text);
    let mut child = drillsim()
        .arg("check")
        .arg(&f)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let status = format!("/proc/{}/status", child.id());
    let mut peak = 0;
    let (mut out, mut err) = (String::new(), String::new());
    let (mut so, mut se) = (child.stdout.take().unwrap(), child.stderr.take().unwrap());
    let reader = std::thread::spawn(move || {
        use std::io::Read;
        let mut e = String::new();
        se.read_to_string(&mut e).unwrap();
        e
    });
    let t = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if let Ok(s) = std::fs::read_to_string(&status) {
            if let Some(kb) = s
                .lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
            {
                peak = peak.max(kb);
            }
        }
        assert!(t.elapsed().as_secs() < 120, "check of {n}: over 120 s");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    use std::io::Read;
    so.read_to_string(&mut out).unwrap();
    err.push_str(&reader.join().unwrap());
    assert!(child.wait().unwrap().success(), "{err}");
    (out, err, peak)
}

#[test]
fn check_streams_a_large_grid_with_progress_in_bounded_memory() {
    let d = tmpdir("check-stream");
    let (_, _, small) = check_grid_of(&d, 10);
    let (out, err, large) = check_grid_of(&d, 100);
    assert!(
        out.contains("sweep: 100000 grid points, all valid"),
        "{out}"
    );
    // stderr is a pipe: plain lines at each tenth, the last at the end.
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("progress: small "))
        .collect();
    assert!(lines.len() >= 10, "{err}");
    assert!(
        lines
            .last()
            .unwrap()
            .contains("100 % (100000 / 100000 points"),
        "{err}"
    );
    // Ten times the points: not ten times the memory (holding every
    // point's scenario took 6.6 times as much at 10^5 as at 10^4).
    assert!(small > 0 && large > 0, "VmHWM not read");
    assert!(
        (large as f64) < 1.5 * small as f64,
        "peak memory {small} kB at 10^4 points, {large} kB at 10^5"
    );
    let q = drillsim()
        .args(["check", "--quiet"])
        .arg(d.join("grid10.toml"))
        .output()
        .unwrap();
    assert!(q.status.success() && q.stderr.is_empty(), "--quiet: {q:?}");
}

/// A sweep folder belongs to the parsed scenario, not its text: a comment
/// added, whitespace and key order changed, a number spelled otherwise,
/// and the same folder resumes (nothing to redo); a value changed, and it is
/// refused as another scenario. The manifest keeps the first text's hash.
#[test]
fn a_comment_or_whitespace_does_not_make_another_scenario() {
    let d = tmpdir("parsed");
    let grid = "[sweep]\ndrive.speed_rpm = [40.0, 120.0]\n";
    let f = write(&d, "s.toml", &format!("{BASE}{grid}"));
    let out = d.join("out");
    let s = ok(&sweep(&f, &out, &[]));
    assert!(s.contains("2 points: 2 completed"), "{s}");
    let manifest = read(&out.join("manifest.json"));
    let edited = format!("# a note on this sweep\n{BASE}{grid}")
        .replace("duration = 4.0", "duration   =   4.00    # seconds")
        .replace("[drive]\nspeed_rpm = 50.0", "[drive]\n\n  speed_rpm = 5e1");
    assert_ne!(edited, format!("{BASE}{grid}"));
    let g = write(&d, "edited.toml", &edited);
    let s = ok(&sweep(&g, &out, &[]));
    assert!(s.contains("0 run now, 2 already done"), "{s}");
    assert_eq!(
        read(&out.join("manifest.json")),
        manifest,
        "provenance kept"
    );
    let changed = edited.replace("duration   =   4.00", "duration = 3.0");
    let h = write(&d, "changed.toml", &changed);
    let o = sweep(&h, &out, &[]);
    assert_eq!(o.status.code(), Some(2), "another scenario is bad input");
    assert!(String::from_utf8_lossy(&o.stderr).contains("another scenario"));
}

/// A run-up ensemble: for each of two friction coefficients, three starts
/// (the rotor's initial whirl angle) run up three speeds each, every run
/// from the previous one's final state; the shares of each phase per
/// coefficient and speed, counted here from `runs.csv`, are those of
/// `shares.csv`.
#[test]
fn a_run_up_ensemble_reports_each_phases_share_per_speed() {
    let d = tmpdir("ensemble");
    let grid = "[sweep]\nmode = \"run-up\"\nensemble = [\"initial.phi\"]\ncontact.mu = [0.1, 0.7]\ninitial.phi = [0.0, 2.0, 4.0]\ndrive.speed_rpm = [40.0, 120.0, 200.0]\n";
    let f = write(&d, "ens.toml", &format!("{BASE}{grid}"));
    let out = d.join("out");
    ok(&sweep(&f, &out, &[]));
    let runs = read(&out.join("runs.csv"));
    let mut lines = runs.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    assert_eq!(rows.len(), 18, "6 chains of 3 speeds, no run-down");
    assert!(rows.iter().all(|r| r[col("branch")] == "up"));
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r[col("chain")], (k / 3).to_string());
        let from = &r[col("started_from")];
        assert_eq!(from == "initial", k % 3 == 0, "row {k}: {from}");
    }
    // Shares counted from runs.csv: (mu, speed, label) -> count.
    type Key = (String, String, String);
    let mut want: std::collections::BTreeMap<Key, usize> = Default::default();
    for r in &rows {
        let key = (
            r[col("contact.mu")].clone(),
            r[col("drive.speed_rpm")].clone(),
            r[col("label")].clone(),
        );
        *want.entry(key).or_default() += 1;
    }
    let shares = read(&out.join("shares.csv"));
    let mut sl = shares.lines();
    assert_eq!(
        sl.next().unwrap(),
        "contact.mu,drive.speed_rpm,branch,members,phase,count,share"
    );
    let mut got: std::collections::BTreeMap<Key, usize> = Default::default();
    let mut per_group: std::collections::BTreeMap<(String, String), f64> = Default::default();
    for l in sl {
        let c: Vec<&str> = l.split(',').collect();
        assert_eq!((c[2], c[3]), ("up", "3"), "{l}");
        let count: usize = c[5].parse().unwrap();
        let share: f64 = c[6].parse().unwrap();
        assert!((share - count as f64 / 3.0).abs() < 1e-15, "{l}");
        got.insert((c[0].into(), c[1].into(), c[4].into()), count);
        *per_group.entry((c[0].into(), c[1].into())).or_default() += share;
    }
    assert_eq!(got, want);
    assert_eq!(per_group.len(), 6, "2 mu x 3 speeds");
    assert!(per_group.values().all(|s| (s - 1.0).abs() < 1e-12));
}
