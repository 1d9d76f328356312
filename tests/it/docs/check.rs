//! The checks of what the docs show against the code: a command against the
//! binary's own parser (`src/bin/drillsim/args.rs` and `help.rs`, compiled
//! into this test) and then against the binary, a TOML block against the
//! scenario and calibration readers and `drillsim check`, a link against
//! the files and their headings.

use super::markdown::{anchors, links, Block};
use super::root;
use super::shell::Shown;
use crate::support::{drillsim, tmpdir};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

/// Seconds a shown command may run before the test fails asking for a
/// `no-run` marker.
const RUN_LIMIT_S: u64 = 120;

/// The binary's parser, built (so `--help` and `--version` are there).
pub fn parser() -> clap::Command {
    let mut cmd = crate::help::command();
    cmd.build();
    cmd
}

/// The subcommand a command runs (`""` for `drillsim` itself).
fn subcommand(args: &[String]) -> &str {
    args.iter()
        .find(|a| !a.starts_with('-'))
        .map(String::as_str)
        .unwrap_or_default()
}

/// The options a command names (`--name`, without a value).
fn options(args: &[String]) -> Vec<String> {
    args.iter()
        .map(|a| a.trim_start_matches('[').trim_end_matches([']', '.']))
        .filter(|a| a.starts_with("--") && a.len() > 2)
        .map(|a| a.split('=').next().unwrap().to_string())
        .collect()
}

/// Checks a command against the parser: its subcommand and every option it
/// names exist, and (unless it is a synopsis) clap accepts it as written.
pub fn parse_check(cmd: &clap::Command, s: &Shown) -> Result<(), String> {
    let sub = subcommand(&s.args);
    let target = if sub.is_empty() {
        cmd
    } else {
        cmd.find_subcommand(sub)
            .ok_or_else(|| format!("`{}`: no subcommand {sub:?}", s.line()))?
    };
    for o in options(&s.args) {
        let long = &o[2..];
        let known = |c: &clap::Command| c.get_arguments().any(|a| a.get_long() == Some(long));
        if !known(target) && !known(cmd) {
            return Err(format!(
                "`{}`: `drillsim {sub}` has no option {o}",
                s.line()
            ));
        }
    }
    if s.synopsis {
        return Ok(());
    }
    let argv = std::iter::once("drillsim".to_string()).chain(s.args.iter().cloned());
    match cmd.clone().try_get_matches_from(argv) {
        Ok(m) => <crate::args::Cli as clap::FromArgMatches>::from_arg_matches(&m)
            .map(|_| ())
            .map_err(|e| format!("`{}`: {}", s.line(), e.render())),
        Err(e)
            if matches!(
                e.kind(),
                clap::error::ErrorKind::DisplayHelp | clap::error::ErrorKind::DisplayVersion
            ) =>
        {
            Ok(())
        }
        Err(e) => Err(format!("`{}`: clap refuses it: {}", s.line(), e.render())),
    }
}

/// The folder shown commands run in: fresh, with the repository's
/// `scenarios/`, `models/` and `docs/` linked in.
#[track_caller]
pub fn workdir(name: &str) -> PathBuf {
    let d = tmpdir(name);
    for sub in ["scenarios", "models", "docs"] {
        std::os::unix::fs::symlink(root().join(sub), d.join(sub)).unwrap();
    }
    d
}

/// Runs `drillsim ARGS` in `dir`: its exit code, stdout and stderr, or why
/// not.
pub fn run_in(dir: &Path, args: &[String]) -> Result<(i32, String, String), String> {
    let mut child = drillsim()
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start: {e}"))?;
    // Read both pipes on their own threads, so a chatty command never blocks.
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let read = |r: &mut dyn std::io::Read| {
        let mut v = Vec::new();
        let _ = r.read_to_end(&mut v);
        String::from_utf8_lossy(&v).into_owned()
    };
    std::thread::scope(|scope| {
        let o = scope.spawn(|| read(&mut out));
        let e = scope.spawn(|| read(&mut err));
        let t0 = Instant::now();
        let status = loop {
            if let Some(status) = child.try_wait().unwrap() {
                break Some(status);
            }
            if t0.elapsed() > Duration::from_secs(RUN_LIMIT_S) {
                let _ = child.kill();
                let _ = child.wait();
                break None;
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        let (o, e) = (o.join().unwrap(), e.join().unwrap());
        match status {
            Some(st) => Ok((st.code().unwrap_or(-1), o, e)),
            None => Err(format!(
                "still running after {RUN_LIMIT_S} s: too expensive for the docs test, \
                 put `<!-- docs: no-run (REASON) -->` before its block"
            )),
        }
    })
}

/// The last lines of a command's output, for a failure message.
fn tail(text: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    lines[lines.len().saturating_sub(15)..].join("\n")
}

/// Checks shown commands: each against the parser, then the runnable ones
/// run in `dir` (exit code, and output where the doc shows it). Returns the
/// failures.
pub fn check_commands(shown: &[Shown], dir: &Path) -> Vec<String> {
    let cmd = parser();
    let mut failures = Vec::new();
    // A line shown twice runs once.
    let mut ran: BTreeMap<Vec<String>, (i32, String, String)> = BTreeMap::new();
    for s in shown {
        if let Err(e) = parse_check(&cmd, s) {
            failures.push(format!("{}: {e}", s.at));
            continue;
        }
        if !s.run {
            continue;
        }
        let (code, out, err) = match ran.get(&s.args) {
            Some(r) => r.clone(),
            None => {
                let t0 = Instant::now();
                let result = run_in(dir, &s.args);
                let took = t0.elapsed().as_secs_f64();
                eprintln!("docs: ran {}: {} in {took:.1} s", s.at, s.line());
                match result {
                    Ok(r) => ran.entry(s.args.clone()).or_insert(r).clone(),
                    Err(e) => {
                        failures.push(format!("{}: `{}`: {e}", s.at, s.line()));
                        continue;
                    }
                }
            }
        };
        if code != s.exit {
            failures.push(format!(
                "{}: `{}` exited {code}, the doc expects {}:\n{}",
                s.at,
                s.line(),
                s.exit,
                tail(&format!("{out}{err}"))
            ));
            continue;
        }
        if let Some(expected) = &s.output {
            let all = format!("{out}{err}");
            let mut got = all.lines().map(str::trim_end);
            if let Some(missing) = expected
                .iter()
                .find(|want| !got.any(|l| l == want.trim_end()))
            {
                failures.push(format!(
                    "{}: `{}` printed no line {missing:?} (in the doc's order); it printed:\n{all}",
                    s.at,
                    s.line()
                ));
            }
        }
    }
    failures
}

/// Checks one TOML block with the library and the command line; `Err` says
/// why it is refused. A calibration spec is read as if it were beside the
/// shipped one; a block with `schema =` is a whole scenario; any other is
/// a fragment added to a base scenario (`scenarios/rom-default.toml`, or
/// the file its `toml-fragment` marker names).
pub fn check_toml(b: &Block, dir: &Path, n: usize) -> Result<(), String> {
    let text = b.lines.join("\n");
    if text.contains("[[observation]]") || text.contains("[[parameter]]") {
        let at = root().join("scenarios/calibration/docs-example.toml");
        return drillsim::calibrate::spec::Spec::from_text(&text, &at).map(|_| ());
    }
    let whole = if text.contains("schema =") {
        if b.marker("toml-fragment").is_some() {
            return Err("a block with `schema =` is a whole scenario, not a fragment".into());
        }
        text
    } else {
        let base = b
            .marker("toml-fragment")
            .filter(|m| !m.is_empty())
            .unwrap_or("scenarios/rom-default.toml");
        let base_text = std::fs::read_to_string(root().join(base))
            .map_err(|e| format!("the fragment's base {base}: {e}"))?;
        format!("{base_text}\n{text}\n")
    };
    drillsim::scenario::parse(&whole, "<docs>", "docs").map_err(|e| e.to_string())?;
    let file = dir.join(format!("block-{n}.toml"));
    std::fs::write(&file, &whole).unwrap();
    match run_in(
        dir,
        &["check".into(), file.display().to_string(), "--quiet".into()],
    )? {
        (0, _, _) => Ok(()),
        (code, out, err) => Err(format!(
            "drillsim check: exit {code}: {}{}",
            out.trim(),
            err.trim()
        )),
    }
}

/// The dead links among all documents' links.
pub fn dead_links(docs: &[(String, String)]) -> Vec<String> {
    let mut failures = Vec::new();
    for (name, text) in docs {
        let here = root().join(name);
        let folder = here.parent().unwrap();
        for (line, target) in links(text) {
            let (path, anchor) = match target.split_once('#') {
                Some((p, a)) => (p, Some(a)),
                None => (target.as_str(), None),
            };
            let file = if path.is_empty() {
                here.clone()
            } else {
                folder.join(path)
            };
            if !file.exists() {
                failures.push(format!(
                    "{name}:{line}: {target}: no file {}",
                    file.display()
                ));
                continue;
            }
            let Some(a) = anchor else { continue };
            let is_md = file.extension().is_some_and(|x| x == "md");
            let text = if file == here {
                text.clone()
            } else {
                std::fs::read_to_string(&file).unwrap_or_default()
            };
            if is_md && !anchors(&text).contains(a) {
                failures.push(format!(
                    "{name}:{line}: {target}: no heading #{a} in {}",
                    file.display()
                ));
            }
        }
    }
    failures
}
