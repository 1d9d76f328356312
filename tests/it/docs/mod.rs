//! The documentation against the code: every command the README and
//! `docs/*.md` show names a subcommand and options that exist and parses
//! with the binary's own parser, and, unless marked, runs and exits as
//! shown (and prints the output a doc shows for it); every TOML block they
//! show is a valid scenario, sweep or calibration spec; every relative
//! link reaches its file and heading; the docs' index lists every document;
//! the exit codes' table is `src/exit.rs`'s; and every subcommand's
//! `--help` gives each option on one line and ends with examples that
//! parse. The conventions (what counts as a shown command, the
//! `<!-- docs: ... -->` markers) are in `docs/README.md`, "How these docs
//! are tested".

mod check;
mod markdown;
mod shell;

use check::{check_commands, check_toml, dead_links, parse_check, parser, run_in, workdir};
use markdown::{blocks, links, slug, table_after, Block};
use shell::{inline_commands, shown_commands, words, Shown};
use std::collections::BTreeSet;
use std::path::PathBuf;
use std::time::Instant;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The documents: the README and every `docs/*.md`, as (path relative to
/// the root, text).
fn documents() -> Vec<(String, String)> {
    let mut names: Vec<String> = std::fs::read_dir(root().join("docs"))
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".md"))
        .map(|n| format!("docs/{n}"))
        .collect();
    names.sort();
    names.insert(0, "README.md".to_string());
    names
        .into_iter()
        .map(|n| {
            let text = std::fs::read_to_string(root().join(&n)).unwrap();
            (n, text)
        })
        .collect()
}

#[test]
fn every_command_the_docs_show_exists_and_the_cheap_ones_run_as_shown() {
    let t0 = Instant::now();
    let docs = documents();
    let mut shown = shown_commands(&docs).unwrap_or_else(|e| panic!("{e}"));
    let ran = shown.iter().filter(|s| s.run).count();
    assert!(
        ran >= 8 && shown.len() >= 30,
        "the docs show {} commands, {ran} to run: is the block reader broken?",
        shown.len()
    );
    let inline = inline_commands(&docs);
    assert!(inline.len() >= 10, "only {} inline commands", inline.len());
    shown.extend(inline);
    let dir = workdir("docs-shown");
    let failures = check_commands(&shown, &dir);
    eprintln!(
        "docs: {} shown commands checked, {ran} run, in {:.1} s",
        shown.len(),
        t0.elapsed().as_secs_f64()
    );
    for s in shown
        .iter()
        .filter(|s| !s.run && !s.at.ends_with("(inline)"))
    {
        eprintln!("docs: not run: {}: {}", s.at, s.line());
    }
    assert!(
        failures.is_empty(),
        "{} shown commands drift from the code:\n{}",
        failures.len(),
        failures.join("\n")
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_command_checker_sees_a_changed_option_a_bad_value_and_a_failing_run() {
    let dir = workdir("docs-checker");
    let one = |line: &str, run: bool| {
        let mut s = Shown::new("test", line);
        s.run &= run;
        check_commands(&[s], &dir)
    };
    let bad_option = one("drillsim sweep X.toml --thread 2", false);
    assert!(
        bad_option.len() == 1 && bad_option[0].contains("has no option --thread"),
        "{bad_option:?}"
    );
    let bad_sub = one("drillsim swep X.toml", false);
    assert!(
        bad_sub.len() == 1 && bad_sub[0].contains("no subcommand"),
        "{bad_sub:?}"
    );
    let bad_value = one("drillsim bench --engine rapid", false);
    assert!(
        bad_value.len() == 1 && bad_value[0].contains("clap refuses"),
        "{bad_value:?}"
    );
    let missing = one(
        "drillsim continue scenarios/continue-exact3-centred.toml",
        false,
    );
    assert!(
        missing.len() == 1 && missing[0].contains("--to"),
        "{missing:?}"
    );
    // A synopsis is checked for its options only.
    assert!(one("drillsim sweep SCENARIO [--out DIR] [--threads N]", true).is_empty());
    assert!(!one("drillsim sweep SCENARIO [--outt DIR]", true).is_empty());
    let bad_run = one("drillsim check scenarios/no-such.toml", true);
    assert!(
        bad_run.len() == 1 && bad_run[0].contains("exited 2"),
        "{bad_run:?}"
    );
    let fine = one(
        "drillsim check scenarios/fig-3.7.toml --quiet  # a comment",
        true,
    );
    assert!(fine.is_empty(), "{fine:?}");
    // The output a doc shows is compared line by line, in order.
    let mut s = Shown::new("test", "drillsim --version");
    s.output = Some(vec![format!("drillsim {}", env!("CARGO_PKG_VERSION"))]);
    assert!(check_commands(&[s], &dir).is_empty());
    let mut s = Shown::new("test", "drillsim --version");
    s.output = Some(vec!["drillsim 0.0.0-not-this".into()]);
    assert_eq!(check_commands(&[s], &dir).len(), 1);
    let (w, shell) = words(r#"run "a b" 'c d' e\ f # g"#);
    assert_eq!(
        (w, shell),
        (
            vec!["run".into(), "a b".into(), "c d".into(), "e f".into()],
            false
        )
    );
    assert_eq!(
        words("reduce X > s.toml"),
        (vec!["reduce".into(), "X".into()], true)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn every_toml_block_the_docs_show_is_a_valid_scenario_sweep_or_spec() {
    let dir = workdir("docs-toml");
    let mut checked = 0;
    let mut failures = Vec::new();
    for (name, text) in documents() {
        for b in blocks(&text) {
            if b.lang.as_deref() != Some("toml") || b.marker("toml-not-checked").is_some() {
                continue;
            }
            checked += 1;
            if let Err(e) = check_toml(&b, &dir, checked) {
                failures.push(format!("{name}:{}: the TOML block is refused: {e}", b.line));
            }
        }
    }
    assert!(checked >= 3, "only {checked} TOML blocks found");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // A broken block is seen: a misspelt key in a sweep fragment, a value
    // out of range.
    for bad in ["drive.sped_rpm = [40.0, 50.0]", "contact.mu = [0.1, -0.3]"] {
        let broken = Block {
            line: 0,
            lang: Some("toml".into()),
            lines: vec!["[sweep]".into(), bad.into()],
            markers: vec![],
        };
        assert!(check_toml(&broken, &dir, 0).is_err(), "{bad} accepted");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn every_link_between_the_docs_reaches_its_file_and_heading() {
    let docs = documents();
    let n: usize = docs.iter().map(|(_, t)| links(t).len()).sum();
    assert!(n >= 60, "only {n} links found: is the link reader broken?");
    let failures = dead_links(&docs);
    assert!(failures.is_empty(), "dead links:\n{}", failures.join("\n"));
    // A dead link and a dead anchor are seen.
    let broken = vec![(
        "docs/README.md".to_string(),
        "[a](no-such.md) [b](safety.md#no-such-heading) [c](safety.md#exit-codes)".to_string(),
    )];
    let found = dead_links(&broken);
    assert!(
        found.len() == 2 && found[0].contains("no file") && found[1].contains("no heading"),
        "{found:?}"
    );
    assert_eq!(slug(" Recordings (Rerun)"), "recordings-rerun");
    assert_eq!(slug(" Figs. 4.6-4.8: results"), "figs-46-48-results");
}

#[test]
fn the_readme_is_the_front_door_and_the_docs_index_reaches_every_document() {
    let index = std::fs::read_to_string(root().join("docs/README.md")).unwrap();
    let linked: BTreeSet<String> = links(&index)
        .into_iter()
        .map(|(_, t)| t.split('#').next().unwrap().to_string())
        .collect();
    let missing: Vec<String> = documents()
        .into_iter()
        .filter_map(|(n, _)| n.strip_prefix("docs/").map(str::to_string))
        .filter(|n| n != "README.md" && !linked.contains(n))
        .collect();
    assert!(
        missing.is_empty(),
        "docs/README.md does not list {}",
        missing.join(", ")
    );
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    assert!(
        readme.lines().count() <= 300,
        "README.md has {} lines: the front door keeps to about 300 (move the rest into docs/)",
        readme.lines().count()
    );
    assert!(
        readme.contains("\n    cargo run --release -- run\n")
            && readme.contains("\n    cargo test --release\n"),
        "README.md shows the two commands"
    );
    assert!(
        readme.contains("](docs/README.md)"),
        "README.md links the docs' index"
    );
}

#[test]
fn the_exit_codes_table_is_the_codes_of_src_exit() {
    let safety = std::fs::read_to_string(root().join("docs/safety.md")).unwrap();
    let shown: Vec<u8> = table_after(&safety, "Exit codes")
        .iter()
        .map(|row| row[0].parse().expect("a code"))
        .collect();
    let codes: Vec<u8> = drillsim::exit::Exit::ALL.iter().map(|e| e.code()).collect();
    assert_eq!(
        shown, codes,
        "docs/safety.md's exit codes against src/exit.rs"
    );
}

/// `drillsim ARGS --help` as the binary prints it.
fn help_of(args: &[&str]) -> String {
    let dir = std::env::temp_dir();
    let mut argv: Vec<String> = args.iter().map(|a| a.to_string()).collect();
    argv.push("--help".into());
    let (code, out, err) = run_in(&dir, &argv).unwrap();
    assert_eq!(code, 0, "drillsim {} --help: {err}", args.join(" "));
    out
}

/// The lines of a help text's `Options:`, `Arguments:` and `Commands:`
/// sections that go on from an entry's line, or run past 100 columns.
fn long_entries(help: &str) -> Vec<String> {
    let mut section = None;
    let mut bad = Vec::new();
    for l in help.lines() {
        if !l.starts_with(' ') {
            section = ["Options:", "Arguments:", "Commands:"]
                .into_iter()
                .find(|s| l.trim_end() == *s);
            continue;
        }
        let Some(name) = section else { continue };
        let t = l.trim_start();
        // An option starts with `-`, an argument with `<` or `[`, a
        // subcommand at two spaces; anything else goes on from the line above.
        let entry =
            t.starts_with(['-', '<', '[']) || (name == "Commands:" && l.len() - t.len() == 2);
        if !entry || l.chars().count() > 100 {
            bad.push(l.to_string());
        }
    }
    bad
}

#[test]
fn every_subcommand_gives_each_option_on_one_line_and_ends_with_examples_that_parse() {
    let cmd = parser();
    let top = help_of(&[]);
    assert!(top.contains("Exit codes:"), "{top}");
    let mut failures: Vec<String> = long_entries(&top)
        .into_iter()
        .map(|l| format!("drillsim --help: more than one line, or too long: {l:?}"))
        .collect();
    let pages: BTreeSet<&str> = crate::help::PAGES.iter().map(|p| p.name).collect();
    for sub in cmd.get_subcommands().filter(|c| c.get_name() != "help") {
        let name = sub.get_name();
        if !pages.contains(name) {
            failures.push(format!(
                "`drillsim {name}` has no help page: add its notes and examples to PAGES in \
                 src/bin/drillsim/help.rs"
            ));
            continue;
        }
        let help = help_of(&[name]);
        for l in long_entries(&help) {
            failures.push(format!(
                "drillsim {name} --help: more than one line, or too long: {l:?}"
            ));
        }
        let examples = help.rsplit_once("\nExamples:\n").map(|(_, e)| e);
        let Some(examples) = examples.filter(|e| e.trim_start().starts_with("drillsim ")) else {
            failures.push(format!(
                "drillsim {name} --help does not end with examples:\n{help}"
            ));
            continue;
        };
        if examples.lines().any(|l| !l.starts_with("  ")) {
            failures.push(format!(
                "drillsim {name} --help: text after the examples:\n{examples}"
            ));
        }
    }
    for page in crate::help::PAGES {
        for (line, _) in page.examples {
            let s = Shown::new(&format!("help.rs, {}", page.name), line);
            if s.args.first().map(String::as_str) != Some(page.name) {
                failures.push(format!("help.rs: `{line}` is under {}", page.name));
            }
            if let Err(e) = parse_check(&cmd, &s) {
                failures.push(format!("help.rs: {e}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
