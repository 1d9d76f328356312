//! `drillsim judge`: a tiny synthetic sweep folder whose shares are known
//! by construction gives the verdicts the observations file's rule says,
//! at the rule's boundaries (5 of 8 agrees, 4 of 8 does not; a contact
//! fraction exactly at the threshold is centred; a metric exactly sigma off
//! shows); bad input is refused with exit code 2, a message naming the
//! file, the key, the value and the rule, and nothing written. The shipped
//! tables: [`shipped`].

mod shipped;

use crate::support::{drillsim, tmpdir};
use std::path::{Path, PathBuf};
use std::process::Output;

/// The grid speeds of the synthetic sweep \[rpm\].
const SPEEDS: [f64; 3] = [10.0, 20.0, 30.0];
/// Members per ensemble.
const MEMBERS: usize = 8;

/// The synthetic sweep's scenario (the manifest's text): two pairs, an
/// 8-member ensemble over `initial.phi`, three speeds, 28 g.
const SCENARIO: &str = r#"schema = 1
name = "tiny"
model = "rom.exact3"
duration = 4.0
[rig]
table = "table-3.3"
m_b = 0.028
[contact]
pair = "rubber-aluminium"
[drive]
speed_rpm = 10.0
[sweep]
mode = "run-up"
ensemble = ["initial.phi"]
contact.pair = ["rubber-aluminium", "rubber-rubber"]
initial.phi = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]
drive.speed_rpm = [10.0, 20.0, 30.0]
"#;

/// The metrics columns of `runs.csv` after `label` (as `drillsim sweep`
/// writes them).
const HEADER: &str = "index,chain,branch,contact.pair,initial.phi,drive.speed_rpm,status,started_from,label,rho_max,rho_min,rho_mean,contact_fraction,stick_fraction,impacts,whirl_direction,whirl_over_drive,whirl_over_spin,normal_peak_hz,normal_peak2_hz,tangential_peak_hz,drive_hz,spin_hz,rolling_peak_hz,steps,diverged_at,error";

/// One synthetic run: status, label, contact fraction, whirl / spin.
type Made = (&'static str, &'static str, f64, f64);

/// What member `k` of `pair` shows at `rpm`, by construction:
/// - rubber-aluminium: at 10 rpm all 8 centred; at 20 rpm 5 exactly at the
///   contact threshold (0.01: centred) and 3 in contact with
///   `bumping+backward-whirl`; at 30 rpm 4 centred and 4 in contact with
///   `backward-whirl`;
/// - rubber-rubber: at 10 rpm all centred; at 20 rpm 7 centred and one
///   diverged; at 30 rpm 6 `bumping+backward-whirl` (5 of them exactly
///   sigma off the ratio's target, one 0.5 off) and 2 `forward-whirl`.
fn made(pair: &str, k: usize, rpm: f64) -> Made {
    let free = ("completed", "centred", 0.0, 0.0);
    match (pair, rpm as u32) {
        ("rubber-aluminium", 10) => free,
        ("rubber-aluminium", 20) if k < 5 => ("completed", "bumping", 0.01, 0.0),
        ("rubber-aluminium", 20) => ("completed", "bumping+backward-whirl", 0.02, -3.9),
        ("rubber-aluminium", _) if k < 4 => free,
        ("rubber-aluminium", _) => ("completed", "backward-whirl", 0.9, -3.9),
        (_, 10) => free,
        (_, 20) if k == 7 => ("diverged", "", 0.0, 0.0),
        (_, 20) => free,
        (_, _) if k < 5 => ("completed", "bumping+backward-whirl", 0.8, -3.75),
        (_, _) if k == 5 => ("completed", "bumping+backward-whirl", 0.8, -3.5),
        (_, _) => ("completed", "forward-whirl", 0.7, 1.0),
    }
}

/// `runs.csv` and `shares.csv` of the synthetic sweep (`edit` may change a
/// run's line before it is written).
fn sweep_files(edit: impl Fn(usize, String) -> String) -> (String, String) {
    let mut runs = format!("{HEADER}\n");
    let mut shares =
        String::from("contact.pair,drive.speed_rpm,branch,members,phase,count,share\n");
    let mut index = 0;
    for (c, pair) in ["rubber-aluminium", "rubber-rubber"].iter().enumerate() {
        for &rpm in &SPEEDS {
            let mut counts = std::collections::BTreeMap::<String, usize>::new();
            for k in 0..MEMBERS {
                let (status, label, contact, ratio) = made(pair, k, rpm);
                let phase = if status == "completed" { label } else { status };
                *counts.entry(phase.to_string()).or_default() += 1;
                let metrics = if status == "completed" {
                    format!("{label},0.012,0.008,0.01,{contact},0,0,0,0,{ratio},0,0,0,0.1,0.1,0.4")
                } else {
                    ",".repeat(15)
                };
                let phi = k as f64 / 10.0;
                let line = format!(
                    "{index},{},up,{pair},{phi},{rpm},{status},{},{metrics},1000,,",
                    c * MEMBERS + k,
                    if rpm == SPEEDS[0] {
                        -1
                    } else {
                        index as i64 - 1
                    }
                );
                runs.push_str(&edit(index, line));
                runs.push('\n');
                index += 1;
            }
            for (phase, n) in counts {
                shares.push_str(&format!(
                    "{pair},{rpm},up,{MEMBERS},{phase},{n},{}\n",
                    n as f64 / MEMBERS as f64
                ));
            }
        }
    }
    (runs, shares)
}

/// The synthetic observations file: grid 10, 20, 30 rpm, the rule's
/// numbers as docs/observations.toml's.
const OBSERVATIONS: &str = r#"schema = 1
grid_rpm = [10.0, 20.0, 30.0]

[rule]
in_contact_above = 0.01
agree_above = 0.5

[[observation]]
id = "ra-centred"
text = "rubber-Al, 10-30 rpm: centred"
source = "Fig. A"
pair = "rubber-aluminium"
imbalance_g = 28.0
lab_rpm = [10.1, 19.9, 30.0]
rpm = [10.0, 20.0, 30.0]
observed = ["centred"]
role = "training"

[[observation]]
id = "ra-contact-30"
text = "rubber-Al, 30 rpm: contact"
source = "Fig. B"
pair = "rubber-aluminium"
imbalance_g = 28.0
lab_rpm = [30.0]
rpm = [30.0]
observed = ["contact"]
role = "training"

[[observation]]
id = "ra-backward-20-30"
text = "rubber-Al, 20 and 30 rpm: bumping then backward whirl"
source = "Fig. C"
pair = "rubber-aluminium"
imbalance_g = 28.0
lab_rpm = [20.0, 30.0]
rpm = [20.0, 30.0]
observed = ["bumping", "backward-whirl"]
role = "training"

[[observation]]
id = "rr-sequence-30"
text = "rubber-rubber, 30 rpm: forward whirl, bumping, backward whirl"
source = "Fig. D"
pair = "rubber-rubber"
imbalance_g = 28.0
lab_rpm = [30.0]
rpm = [30.0]
observed = ["forward-whirl", "bumping", "backward-whirl"]
role = "held-out"

[[observation]]
id = "rr-ratio-30"
text = "rubber-rubber, 30 rpm: whirl at -4 x the spin"
source = "Fig. E"
pair = "rubber-rubber"
imbalance_g = 28.0
lab_rpm = [30.0]
rpm = [30.0]
metric = "whirl_over_spin"
target = -4.0
sigma = 0.25
role = "held-out"

[[observation]]
id = "rr-centred-10-20"
text = "rubber-rubber, 10-20 rpm: centred"
source = "Fig. F"
pair = "rubber-rubber"
imbalance_g = 28.0
lab_rpm = [10.0, 20.0]
rpm = [10.0, 20.0]
observed = ["centred"]
role = "held-out"

[[observation]]
id = "heavy-centred-10"
text = "61.7 g rubber-Al, 10 rpm: centred"
source = "Fig. G"
pair = "rubber-aluminium"
imbalance_g = 61.7
lab_rpm = [10.0]
rpm = [10.0]
observed = ["centred"]
role = "held-out"

[[observation]]
id = "alal-centred-10"
text = "Al-Al (or rubber-Al), 10 rpm: centred"
source = "Fig. H"
pair = "aluminium-aluminium"
pair_alternative = "rubber-aluminium"
pair_note = "caption and text disagree"
imbalance_g = 28.0
lab_rpm = [10.0]
rpm = [10.0]
observed = ["centred"]
role = "held-out"
"#;

/// A synthetic sweep folder in `d/sweep` and the observations file
/// `d/obs.toml` (`obs` its text); `edit` may change a runs.csv line.
fn folder(d: &Path, obs: &str, edit: impl Fn(usize, String) -> String) -> (PathBuf, PathBuf) {
    let sweep = d.join("sweep");
    std::fs::create_dir_all(&sweep).unwrap();
    let (runs, shares) = sweep_files(edit);
    let points = 2 * SPEEDS.len() * MEMBERS;
    let manifest = serde_json::json!({
        "source": "tiny.toml",
        "text": SCENARIO,
        "scenario_hash": "0",
        "points": points,
    });
    std::fs::write(sweep.join("manifest.json"), manifest.to_string()).unwrap();
    std::fs::write(sweep.join("runs.csv"), runs).unwrap();
    std::fs::write(sweep.join("shares.csv"), shares).unwrap();
    let o = d.join("obs.toml");
    std::fs::write(&o, obs).unwrap();
    (sweep, o)
}

fn judge(sweep: &Path, obs: &Path, out: &Path, extra: &[&str]) -> Output {
    drillsim()
        .arg("judge")
        .arg(sweep)
        .arg(obs)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The JSON row of observation `id` (its primary reading unless `pair`).
fn row<'a>(j: &'a serde_json::Value, id: &str, pair: &str) -> &'a serde_json::Value {
    j["rows"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["id"] == id && r["pair"] == pair)
        .unwrap_or_else(|| panic!("no row {id} ({pair}) in {j}"))
}

/// `(showing, members)` per speed of a row.
fn counts(r: &serde_json::Value) -> Vec<(u64, u64)> {
    r["speeds"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            (
                s["showing"].as_u64().unwrap(),
                s["members"].as_u64().unwrap(),
            )
        })
        .collect()
}

#[test]
fn known_shares_give_the_rules_verdicts_at_its_boundaries() {
    let d = tmpdir("verdicts");
    let (sweep, obs) = folder(&d, OBSERVATIONS, |_, l| l);
    let out = d.join("out");
    let o = judge(&sweep, &obs, &out, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("judge.json")).unwrap()).unwrap();
    let ra = "rubber-aluminium";
    let rr = "rubber-rubber";
    // 8/8; 5/8 at the contact threshold (centred, and 5 of 8 > 0.5); 4/8
    // (not more than half).
    let r = row(&j, "ra-centred", ra);
    assert_eq!(counts(r), [(8, 8), (5, 8), (4, 8)]);
    assert_eq!(r["verdict"], "partly");
    assert_eq!(r["agreeing"], 2);
    // 4 of 8 in contact: exactly half does not agree.
    let r = row(&j, "ra-contact-30", ra);
    assert_eq!(counts(r), [(4, 8)]);
    assert_eq!(r["verdict"], "disagrees");
    // The sequence judged on its last phase, found inside a `+` label.
    let r = row(&j, "ra-backward-20-30", ra);
    assert_eq!(counts(r), [(3, 8), (4, 8)]);
    assert_eq!(r["verdict"], "disagrees");
    let r = row(&j, "rr-sequence-30", rr);
    assert_eq!(counts(r), [(6, 8)]);
    assert_eq!(r["verdict"], "agrees");
    // |-3.75 - (-4)| = sigma exactly shows, 0.5 off and +1 do not: 5/8.
    let r = row(&j, "rr-ratio-30", rr);
    assert_eq!(counts(r), [(5, 8)]);
    assert_eq!(r["verdict"], "agrees");
    assert_eq!(r["speeds"][0]["range"], serde_json::json!([-3.75, 1.0]));
    // A diverged member counts and shows nothing: 7/8.
    let r = row(&j, "rr-centred-10-20", rr);
    assert_eq!(counts(r), [(8, 8), (7, 8)]);
    assert_eq!(r["verdict"], "agrees");
    // The alternative reading judged, not scored; the primary not covered.
    let r = row(&j, "alal-centred-10", ra);
    assert_eq!(r["scored"], false);
    assert_eq!(r["verdict"], "agrees");
    let nc: Vec<&str> = j["not_covered"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n["id"].as_str().unwrap())
        .collect();
    assert_eq!(nc, ["heavy-centred-10", "alal-centred-10"]);
    // Scores: training 0 agree, 1 partly, 2 disagree; held out 3 agree (the
    // alternative reading is not counted).
    let s = &j["scores"][0];
    assert_eq!(
        s["training"],
        serde_json::json!({"agree": 0, "partly": 1, "disagree": 2})
    );
    assert_eq!(
        s["held_out"],
        serde_json::json!({"agree": 3, "partly": 0, "disagree": 0})
    );
    let md = std::fs::read_to_string(out.join("judge.md")).unwrap();
    assert!(
        md.contains("| training: rubber-Al, 10-30 rpm: centred | Fig. A | 10: 8/8; 20: 5/8; 30: 4/8 | partly (2 of 3 speeds) |\n"),
        "{md}"
    );
    assert!(
        md.contains("training fit: 0 of 3 agree, 1 partly, 2 disagree; held out: 3 of 3 agree, 0 partly, 0 disagree."),
        "{md}"
    );
    // The same inputs give the same bytes again (the files replaced).
    let first = std::fs::read(out.join("judge.json")).unwrap();
    let o = judge(&sweep, &obs, &out, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(std::fs::read(out.join("judge.json")).unwrap(), first);
}

/// A sweep without ensemble axes: every start is a case of its own (one
/// member per speed), judged and scored on its own.
#[test]
fn without_an_ensemble_each_start_is_a_case_scored_on_its_own() {
    let d = tmpdir("cases");
    let (sweep, obs) = folder(&d, OBSERVATIONS, |_, l| l);
    rewrite_manifest(
        &sweep,
        &SCENARIO.replace("ensemble = [\"initial.phi\"]\n", ""),
    );
    std::fs::remove_file(sweep.join("shares.csv")).unwrap();
    let out = d.join("out");
    let o = judge(&sweep, &obs, &out, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("judge.json")).unwrap()).unwrap();
    let scores = j["scores"].as_array().unwrap();
    assert_eq!(scores.len(), MEMBERS);
    let tally =
        |a: u64, p: u64, x: u64| serde_json::json!({"agree": a, "partly": p, "disagree": x});
    // The first start (centred at 20 rpm, on the threshold) and the last
    // (in contact from 20 rpm, diverged at 20 rpm with rubber-rubber,
    // forward whirl at 30), from `made`.
    assert_eq!(scores[0]["case"], serde_json::json!(["initial.phi = 0"]));
    assert_eq!(scores[0]["training"], tally(1, 0, 2));
    assert_eq!(scores[0]["held_out"], tally(3, 0, 0));
    assert_eq!(scores[7]["case"], serde_json::json!(["initial.phi = 0.7"]));
    assert_eq!(scores[7]["training"], tally(2, 1, 0));
    assert_eq!(scores[7]["held_out"], tally(0, 1, 2));
    let md = std::fs::read_to_string(out.join("judge.md")).unwrap();
    assert!(
        md.contains("| training: rubber-Al, 10-30 rpm: centred [initial.phi = 0.7] | Fig. A | 10: 1/1; 20: 0/1; 30: 0/1 | partly (1 of 3 speeds) |\n"),
        "{md}"
    );
}

/// A sweep whose scenario gives no imbalance is judged with the one given
/// on the command line, as if the scenario gave it.
#[test]
fn the_imbalance_of_a_sweep_that_gives_none_comes_from_the_command_line() {
    let d = tmpdir("imbalance-option");
    let (sweep, obs) = folder(&d, OBSERVATIONS, |_, l| l);
    let o = judge(&sweep, &obs, &d.join("given"), &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    rewrite_manifest(&sweep, &SCENARIO.replace("m_b = 0.028\n", ""));
    let o = judge(&sweep, &obs, &d.join("option"), &["--imbalance-g", "28"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let json = |dir: &str| std::fs::read(d.join(dir).join("judge.json")).unwrap();
    assert_eq!(json("given"), json("option"));
}

/// Judging `obs` (with runs.csv lines edited by `edit`) is refused with
/// exit 2, naming everything in `needles`, and writes nothing.
fn refused(
    name: &str,
    obs: &str,
    edit: impl Fn(usize, String) -> String,
    prepare: impl Fn(&Path, &Path),
    extra: &[&str],
    needles: &[&str],
) {
    let d = tmpdir(name);
    let (sweep, o) = folder(&d, obs, edit);
    let out = d.join("out");
    prepare(&sweep, &out);
    let before = std::fs::read_dir(&out).map(|r| r.count()).unwrap_or(0);
    let r = judge(&sweep, &o, &out, extra);
    let err = stderr(&r);
    assert_eq!(r.status.code(), Some(2), "{name}: {err}");
    for n in needles {
        assert!(err.contains(n), "{name}: {n:?} not in {err}");
    }
    let after = std::fs::read_dir(&out).map(|r| r.count()).unwrap_or(0);
    assert_eq!(before, after, "{name}: something was written");
}

#[test]
fn a_bad_observations_file_is_refused_naming_the_file_key_value_and_rule() {
    let same = |_: usize, l: String| l;
    let nothing = |_: &Path, _: &Path| {};
    refused(
        "pair",
        &OBSERVATIONS.replacen("pair = \"rubber-aluminium\"", "pair = \"rubber-steel\"", 1),
        same,
        nothing,
        &[],
        &[
            "obs.toml",
            "observation 1 (`ra-centred`)",
            "`pair` = \"rubber-steel\"",
            "unknown friction pair",
        ],
    );
    refused(
        "off-grid",
        &OBSERVATIONS.replacen("\nrpm = [30.0]", "\nrpm = [25.0]", 1),
        same,
        nothing,
        &[],
        &[
            "observation 2 (`ra-contact-30`)",
            "`rpm` = 25",
            "not a speed of `grid_rpm`",
        ],
    );
    refused(
        "nearest",
        &OBSERVATIONS.replacen("lab_rpm = [30.0]", "lab_rpm = [21.0]", 1),
        same,
        nothing,
        &[],
        &["`rpm` = 30", "`lab_rpm` = 21", "nearest one, 20"],
    );
    refused(
        "rule",
        &OBSERVATIONS.replace("agree_above = 0.5", "agree_above = 1.5"),
        same,
        nothing,
        &[],
        &["`rule.agree_above` = 1.5", "a fraction"],
    );
    refused(
        "unknown-key",
        &OBSERVATIONS.replacen("role = \"training\"", "role = \"training\"\nweight = 2", 1),
        same,
        nothing,
        &[],
        &["obs.toml (line", "weight"],
    );
    refused(
        "duplicate",
        &OBSERVATIONS.replace("id = \"ra-contact-30\"", "id = \"ra-centred\""),
        same,
        nothing,
        &[],
        &["observation 2 (`ra-centred`)", "ids are unique"],
    );
}

/// Rewrites the synthetic sweep's manifest with the scenario `text`.
fn rewrite_manifest(sweep: &Path, text: &str) {
    let f = sweep.join("manifest.json");
    let mut m: serde_json::Value = serde_json::from_slice(&std::fs::read(&f).unwrap()).unwrap();
    m["text"] = serde_json::Value::from(text);
    std::fs::write(f, m.to_string()).unwrap();
}

#[test]
fn a_bad_sweep_folder_or_option_is_refused_naming_the_file_and_rule() {
    #[cfg(unix)]
    {
        // A device is no observations file (and is never read).
        let d = tmpdir("device");
        let (sweep, _) = folder(&d, OBSERVATIONS, |_, l| l);
        let o = judge(&sweep, Path::new("/dev/zero"), &d.join("out"), &[]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains("/dev/zero: a device"), "{}", stderr(&o));
        assert!(!d.join("out").exists());
    }
    let same = |_: usize, l: String| l;
    let nothing = |_: &Path, _: &Path| {};
    refused(
        "not-a-number",
        OBSERVATIONS,
        |i, l| {
            if i == 3 {
                l.replace(",0.012,", ",abc,")
            } else {
                l
            }
        },
        nothing,
        &[],
        &[
            "runs.csv (line 5)",
            "column `rho_max` = \"abc\"",
            "not a number",
        ],
    );
    refused(
        "fields",
        OBSERVATIONS,
        |i, l| if i == 0 { format!("{l},extra") } else { l },
        nothing,
        &[],
        &["runs.csv (line 2)", "fields, the header has 27"],
    );
    refused(
        "missing-runs",
        OBSERVATIONS,
        same,
        |s, _| std::fs::remove_file(s.join("runs.csv")).unwrap(),
        &[],
        &["runs.csv: no such file"],
    );
    refused(
        "shares",
        OBSERVATIONS,
        same,
        |s, _| {
            let t = std::fs::read_to_string(s.join("shares.csv")).unwrap();
            std::fs::write(
                s.join("shares.csv"),
                t.replacen(",8,centred,8,", ",8,centred,7,", 1),
            )
            .unwrap()
        },
        &[],
        &["shares.csv", "not those of runs.csv"],
    );
    refused(
        "points",
        OBSERVATIONS,
        same,
        |s, _| {
            let t = std::fs::read_to_string(s.join("runs.csv")).unwrap();
            let cut: Vec<&str> = t.lines().take(40).collect();
            std::fs::write(s.join("runs.csv"), cut.join("\n") + "\n").unwrap();
            std::fs::remove_file(s.join("shares.csv")).unwrap();
        },
        &[],
        &["39 runs, but the manifest's grid has 48 points"],
    );
    refused(
        "pair-option",
        OBSERVATIONS,
        same,
        nothing,
        &["--pair", "rubber-rubber"],
        &[
            "--pair rubber-rubber",
            "names its pair itself",
            "drop --pair",
        ],
    );
    refused(
        "no-imbalance",
        OBSERVATIONS,
        same,
        |s, _| rewrite_manifest(s, &SCENARIO.replace("m_b = 0.028\n", "")),
        &[],
        &["manifest.json", "gives no `rig.m_b`", "give --imbalance-g"],
    );
    refused(
        "bad-name",
        OBSERVATIONS,
        same,
        |s, _| rewrite_manifest(s, &SCENARIO.replace("name = \"tiny\"", "name = \"../up\"")),
        &[],
        &["manifest.json", "`name` = \"../up\""],
    );
    refused(
        "uncovered",
        &OBSERVATIONS.replace("imbalance_g = 28.0", "imbalance_g = 61.7"),
        same,
        nothing,
        &[],
        &["covers none of the observations", "rubber-aluminium, 28 g"],
    );
    #[cfg(unix)]
    {
        refused(
            "linked-runs",
            OBSERVATIONS,
            same,
            |s, _| {
                std::fs::rename(s.join("runs.csv"), s.join("real.csv")).unwrap();
                std::os::unix::fs::symlink(s.join("real.csv"), s.join("runs.csv")).unwrap();
            },
            &[],
            &["refusing to read", "runs.csv", "symbolic link"],
        );
        refused(
            "linked-output",
            OBSERVATIONS,
            same,
            |s, out| {
                std::fs::create_dir_all(out).unwrap();
                std::os::unix::fs::symlink(s.join("runs.csv"), out.join("judge.md")).unwrap();
            },
            &[],
            &["refusing to write", "judge.md", "symbolic link"],
        );
    }
}
