//! The tables of docs/experiment.md that `drillsim judge` makes: each is
//! what `judge` writes from the shipped sweep outputs, byte for byte, and
//! the shipped `runs.csv` is what this build's sweep gives.

use super::{judge, stderr};
use crate::support::{drillsim, tmpdir};
use std::path::Path;

/// The block of docs/experiment.md between the markers around `sweep`'s
/// judge table.
fn shipped_block(doc: &str, sweep: &str) -> String {
    let begin = format!("<!-- judge {sweep}: begin -->\n");
    let end = format!("<!-- judge {sweep}: end -->");
    let a = doc.find(&begin).unwrap_or_else(|| panic!("no {begin:?}")) + begin.len();
    let b = doc[a..].find(&end).unwrap_or_else(|| panic!("no {end:?}")) + a;
    doc[a..b].to_string()
}

/// The sweeps whose outputs are shipped under docs/experiment/, each with
/// its `judge` table in docs/experiment.md.
const SHIPPED: [&str; 1] = ["sweep-predict-28g-run-up-rom"];

#[test]
fn the_shipped_table_is_what_judge_writes_from_the_shipped_runs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let doc = std::fs::read_to_string(root.join("docs/experiment.md")).unwrap();
    let d = tmpdir("shipped");
    for sweep in SHIPPED {
        let out = d.join(sweep);
        let o = judge(
            &root.join("docs/experiment").join(sweep),
            &root.join("docs/observations.toml"),
            &out,
            &[],
        );
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let written = std::fs::read_to_string(out.join("judge.md")).unwrap();
        assert_eq!(
            shipped_block(&doc, sweep),
            written,
            "docs/experiment.md's table of {sweep} is not judge's output: rerun `drillsim judge docs/experiment/{sweep} docs/observations.toml` and paste judge.md"
        );
    }
}

/// The rows of `runs.csv` text whose columns `pick` hold their values,
/// without the columns of the grid position (`index`, `chain`,
/// `started_from`).
fn chain_rows(text: &str, pick: &[(&str, &str)]) -> Vec<String> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |k: &str| header.iter().position(|h| *h == k).unwrap();
    let cols: Vec<(usize, &str)> = pick.iter().map(|(k, v)| (col(k), *v)).collect();
    let position = [col("index"), col("chain"), col("started_from")];
    lines
        .map(|l| l.split(',').collect::<Vec<&str>>())
        .filter(|f| cols.iter().all(|&(i, v)| f[i] == v))
        .map(|f| {
            let kept: Vec<&str> = f
                .iter()
                .enumerate()
                .filter(|(i, _)| !position.contains(i))
                .map(|(_, x)| *x)
                .collect();
            kept.join(",")
        })
        .collect()
}

/// The shipped ROM sweep's `runs.csv` is this build's: one of its 24 chains
/// (rubber-rubber, the last start) swept again from the shipped scenario
/// gives the same 16 rows, every metric to the last digit.
#[test]
fn the_shipped_rom_runs_are_what_the_sweep_gives() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let shipped_dir = root.join("docs/experiment/sweep-predict-28g-run-up-rom");
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(shipped_dir.join("manifest.json")).unwrap()).unwrap();
    let scenario = m["text"].as_str().unwrap();
    let shipped_scenario =
        std::fs::read_to_string(root.join("scenarios/sweep-predict-28g-run-up-rom.toml")).unwrap();
    assert_eq!(
        scenario, shipped_scenario,
        "the shipped runs are of another scenario"
    );
    let mut one = String::new();
    for l in scenario.lines() {
        if l.starts_with("contact.pair = [") {
            one.push_str("contact.pair = [\"rubber-rubber\"]\n");
        } else if l.starts_with("initial.phi = [") {
            one.push_str("initial.phi = [0.35]\n");
        } else {
            one.push_str(l);
            one.push('\n');
        }
    }
    let d = tmpdir("rom-chain");
    let f = d.join("one-chain.toml");
    std::fs::write(&f, one).unwrap();
    let out = d.join("sweep");
    let o = drillsim()
        .args(["sweep", "--quiet", "--threads", "1"])
        .arg(&f)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let pick = [("contact.pair", "rubber-rubber"), ("initial.phi", "0.35")];
    let again = chain_rows(
        &std::fs::read_to_string(out.join("runs.csv")).unwrap(),
        &pick,
    );
    let shipped = chain_rows(
        &std::fs::read_to_string(shipped_dir.join("runs.csv")).unwrap(),
        &pick,
    );
    assert_eq!(again.len(), 16);
    assert_eq!(again, shipped);
}
