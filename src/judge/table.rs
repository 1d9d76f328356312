//! The verdicts as `judge.md` (the table of `docs/experiment.md`: one row
//! per observation and case, a cell per speed with the members showing it,
//! the verdict; then the scores) and `judge.json` (the same as data), and
//! their writing into the output folder (checked, locked, atomic: nothing is
//! written before the judgement is complete).

use super::{Judgement, Row, SpeedVerdict};
use crate::sink::guard::{self, FolderLock};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// The files `judge` writes into its folder.
pub const FILES: [&str; 2] = ["judge.md", "judge.json"];

/// A number with `digits` decimals.
fn fixed(x: f64, digits: usize) -> String {
    format!("{x:.digits$}")
}

/// A metric's range over an ensemble, as the table words it.
fn metric_text(column: &str, range: Option<(f64, f64)>) -> String {
    let Some((a, b)) = range else {
        return format!("{column}: no completed run");
    };
    let span = |a: String, b: String, sep: &str| if a == b { a } else { format!("{a}{sep}{b}") };
    if column.starts_with("rho_") {
        return format!(
            "{column} {} mm",
            span(fixed(1e3 * a, 2), fixed(1e3 * b, 2), "-")
        );
    }
    match column {
        "whirl_over_spin" => format!("{} x the spin", span(fixed(a, 3), fixed(b, 3), " .. ")),
        "whirl_over_drive" => format!("{} x the drive", span(fixed(a, 3), fixed(b, 3), " .. ")),
        _ => format!("{column} {}", span(fixed(a, 4), fixed(b, 4), " .. ")),
    }
}

fn cell(s: &SpeedVerdict, metric: Option<&str>) -> String {
    match metric {
        Some(m) => format!(
            "{}: {} in {}/{}",
            s.rpm,
            metric_text(m, s.range),
            s.showing,
            s.members
        ),
        None => format!("{}: {}/{}", s.rpm, s.showing, s.members),
    }
}

fn escape(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

fn verdict_text(r: &Row) -> String {
    if r.verdict == "partly" {
        format!("partly ({} of {} speeds)", r.agreeing, r.speeds.len())
    } else {
        r.verdict.clone()
    }
}

/// Per role: agree, partly, disagree.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct Tally {
    /// Observations that agree at every speed.
    pub agree: usize,
    /// At some speeds.
    pub partly: usize,
    /// At none.
    pub disagree: usize,
}

impl Tally {
    /// Observations judged.
    pub fn judged(&self) -> usize {
        self.agree + self.partly + self.disagree
    }

    fn add(&mut self, verdict: &str) {
        match verdict {
            "agrees" => self.agree += 1,
            "partly" => self.partly += 1,
            _ => self.disagree += 1,
        }
    }

    fn text(&self, what: &str) -> String {
        if self.judged() == 0 {
            return format!("{what}: none in this sweep");
        }
        format!(
            "{what}: {} of {} agree, {} partly, {} disagree",
            self.agree,
            self.judged(),
            self.partly,
            self.disagree
        )
    }
}

/// The scores of one case's extra axes (none on a sweep whose cases are
/// its pairs and imbalances).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Score {
    /// The case's other axes (`key = value`).
    pub case: Vec<String>,
    /// The training fit.
    pub training: Tally,
    /// The held-out predictions.
    pub held_out: Tally,
}

/// The scores of the scored rows, per case.
pub fn scores(j: &Judgement) -> Vec<Score> {
    let mut out: Vec<Score> = Vec::new();
    for r in j.rows.iter().filter(|r| r.scored) {
        let i = match out.iter().position(|s| s.case == r.case) {
            Some(i) => i,
            None => {
                out.push(Score {
                    case: r.case.clone(),
                    training: Tally::default(),
                    held_out: Tally::default(),
                });
                out.len() - 1
            }
        };
        let t = if r.role == "training" {
            &mut out[i].training
        } else {
            &mut out[i].held_out
        };
        t.add(&r.verdict);
    }
    out
}

/// The text of `judge.md`.
pub fn markdown(j: &Judgement) -> String {
    let mut s = String::from(
        "| observation | source | rpm: members showing it | verdict |\n|---|---|---|---|\n",
    );
    for r in &j.rows {
        let Some(o) = j.observations.observations.iter().find(|o| o.id == r.id) else {
            continue;
        };
        let mut what = String::new();
        if r.role == "training" {
            what.push_str("training: ");
        }
        what.push_str(&o.text);
        if !r.scored {
            let _ = write!(
                what,
                " (read as {}: {}; not scored)",
                r.pair,
                o.pair_note.as_deref().unwrap_or("")
            );
        }
        if !r.case.is_empty() {
            let _ = write!(what, " [{}]", r.case.join(", "));
        }
        let metric = o.metric.as_deref();
        let cells: Vec<String> = r.speeds.iter().map(|v| cell(v, metric)).collect();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} |",
            escape(&what),
            escape(&o.source),
            cells.join("; "),
            verdict_text(r)
        );
    }
    let _ = write!(
        s,
        "\nScores (`drillsim judge`: sweep `{}`, {} runs, against `{}`; a speed agrees when more than {} of its members show the observation):",
        j.sweep, j.runs, j.observations_file, j.observations.rule.agree_above
    );
    for sc in scores(j) {
        let head = if sc.case.is_empty() {
            String::new()
        } else {
            format!(" [{}]", sc.case.join(", "))
        };
        let _ = write!(
            s,
            "{head} {}; {}.",
            sc.training.text("training fit"),
            sc.held_out.text("held out")
        );
    }
    s.push('\n');
    if !j.not_covered.is_empty() {
        let items: Vec<String> = j
            .not_covered
            .iter()
            .map(|n| format!("`{}` ({})", n.id, n.why))
            .collect();
        let _ = writeln!(s, "\nNot covered by this sweep: {}.", items.join(", "));
    }
    s
}

/// The content of `judge.json`.
#[derive(Debug, Serialize)]
struct JudgeJson<'a> {
    sweep: &'a str,
    runs: usize,
    observations: &'a str,
    rule: &'a super::observations::Rule,
    rows: &'a [Row],
    not_covered: &'a [super::NotCovered],
    scores: Vec<Score>,
}

/// The text of `judge.json`.
pub fn json(j: &Judgement) -> String {
    let doc = JudgeJson {
        sweep: &j.sweep,
        runs: j.runs,
        observations: &j.observations_file,
        rule: &j.observations.rule,
        rows: &j.rows,
        not_covered: &j.not_covered,
        scores: scores(j),
    };
    let mut s = serde_json::to_string_pretty(&doc).unwrap_or_default();
    s.push('\n');
    s
}

/// Why the outputs could not be written.
#[derive(Debug)]
pub enum WriteError {
    /// A target refused (exit 2).
    Target(guard::TargetError),
    /// The folder is locked by another process (exit 4), or its lock
    /// cannot be made.
    Locked(guard::LockError),
    /// An I/O failure (exit 3).
    Io(std::io::Error),
}

/// Writes `judge.md` and `judge.json` into `dir` (created if absent),
/// holding the folder's lock; every target is checked first.
pub fn write(dir: &Path, j: &Judgement) -> Result<(), WriteError> {
    guard::check_folder(dir, &FILES).map_err(WriteError::Target)?;
    guard::create_folder(dir).map_err(WriteError::Io)?;
    let _lock = FolderLock::acquire(dir).map_err(WriteError::Locked)?;
    crate::sink::write_atomic(&dir.join("judge.md"), markdown(j).as_bytes())
        .map_err(WriteError::Io)?;
    crate::sink::write_atomic(&dir.join("judge.json"), json(j).as_bytes())
        .map_err(WriteError::Io)?;
    Ok(())
}
