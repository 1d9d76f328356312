//! The crate's shape, read from its source: the layer order of the modules
//! of `src/` (no module imports from a module of a higher layer), no import
//! cycle between the files of `src/`, no source file over 700 lines and no
//! function over 150 lines (in `src/` and `tests/`).
//!
//! Imports are read from the code (comments and string literals removed):
//! every `crate::a::b` path, every `super::` and `self::` path, and a `use`
//! of a child module by its bare name. A path resolves to the deepest module
//! file it names (`crate::rom::hybrid::Mode` -> `rom::hybrid`), so an item
//! re-exported by a `mod.rs` counts as an import of that `mod.rs`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The layers, lowest first: a module may import from its own layer's
/// other modules and from lower layers only (and the import graph must still
/// be acyclic).
///
/// - `model`: value types of the physics (parameters, contact law, drive);
/// - `record`: the sample stream, its sinks' interface, run statistics;
/// - `analysis`, `rig`: pure functions of records; the rig's description;
/// - `rom`, `multibody`: the two engines; `continuation`: their steady states;
/// - `sink`, `progress`: CSV, summary, frames, Rerun; progress on stderr (a sink);
/// - `scenario`: parsing (only) of scenario files;
/// - `plot`, `reduce`, `eigen`: built from records and scenarios, and the
///   ROM identification on the multibody;
/// - `run`: prepare (URDF, identification) and run scenarios into sinks;
/// - `sweep`: grids of runs;
/// - `validate`, `bench`, `calibrate`, `judge`: checks, timings, calibrations
///   and verdicts built from runs and sweeps;
/// - `cli`: the subcommands of the binary.
pub const LAYERS: [&[&str]; 11] = [
    &["model", "exit", "interrupt", "fsio"],
    &["record"],
    &["analysis", "rig"],
    &["rom", "multibody", "continuation"],
    &["sink", "progress"],
    &["scenario"],
    &["plot", "reduce", "eigen"],
    &["run"],
    &["sweep", "bifurcation"],
    &["validate", "bench", "calibrate", "judge"],
    &["cli"],
];

const MAX_FILE_LINES: usize = 700;
const MAX_FN_LINES: usize = 150;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The code of a Rust file with comments, string and char literals blanked
/// (replaced by spaces, newlines kept), so that braces and paths in them do
/// not count.
fn code_only(text: &str) -> String {
    let b: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    let blank = |c: char| if c == '\n' { '\n' } else { ' ' };
    while i < b.len() {
        let c = b[i];
        let next = b.get(i + 1).copied().unwrap_or('\0');
        if c == '/' && next == '/' {
            while i < b.len() && b[i] != '\n' {
                out.push(' ');
                i += 1;
            }
        } else if c == '/' && next == '*' {
            let mut depth = 0;
            while i < b.len() {
                if b[i] == '/' && b.get(i + 1) == Some(&'*') {
                    depth += 1;
                    out.push_str("  ");
                    i += 2;
                } else if b[i] == '*' && b.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    out.push_str("  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    out.push(blank(b[i]));
                    i += 1;
                }
            }
        } else if c == 'r' && (next == '"' || next == '#') && !prev_ident(&b, i) {
            // Raw string r"..." or r#"..."#.
            let mut j = i + 1;
            let mut hashes = 0;
            while b.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if b.get(j) != Some(&'"') {
                out.push(c);
                i += 1;
                continue;
            }
            j += 1;
            loop {
                if j >= b.len() {
                    break;
                }
                if b[j] == '"' && (0..hashes).all(|k| b.get(j + 1 + k) == Some(&'#')) {
                    j += 1 + hashes;
                    break;
                }
                j += 1;
            }
            for &ch in &b[i..j.min(b.len())] {
                out.push(blank(ch));
            }
            i = j;
        } else if c == '"' {
            out.push(' ');
            i += 1;
            while i < b.len() && b[i] != '"' {
                if b[i] == '\\' {
                    out.push(' ');
                    i += 1;
                }
                if i < b.len() {
                    out.push(blank(b[i]));
                    i += 1;
                }
            }
            out.push(' ');
            i += 1;
        } else if c == '\'' && !prev_ident(&b, i) {
            // A char literal ('x', '\n', '\u{..}'), not a lifetime ('a).
            let end = if next == '\\' {
                (i + 2..b.len().min(i + 12)).find(|&k| b[k] == '\'')
            } else if b.get(i + 2) == Some(&'\'') {
                Some(i + 2)
            } else {
                None
            };
            match end {
                Some(e) => {
                    for _ in i..=e {
                        out.push(' ');
                    }
                    i = e + 1;
                }
                None => {
                    out.push(c);
                    i += 1;
                }
            }
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

fn prev_ident(b: &[char], i: usize) -> bool {
    i > 0 && (b[i - 1].is_alphanumeric() || b[i - 1] == '_')
}

/// The module path of a file of `src/` (`src/rom/hybrid.rs` -> `rom::hybrid`,
/// `src/rom/mod.rs` -> `rom`, `src/lib.rs` -> ``).
fn module_of(src: &Path, file: &Path) -> String {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if parts
        .last()
        .is_some_and(|p| p == "mod" || p == "lib" || p == "main")
    {
        parts.pop();
    }
    parts.join("::")
}

/// Every path the code names that starts with `crate::`, `super::` or
/// `self::`, with `use` groups (`a::{b, c::{d, e}}`) expanded.
fn paths_in(code: &str) -> Vec<String> {
    let b: Vec<char> = code.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = ["crate::", "super::", "self::"].iter().any(|s| {
            let s: Vec<char> = s.chars().collect();
            b[i..].starts_with(&s)
        });
        let boundary =
            i == 0 || !(b[i - 1].is_alphanumeric() || b[i - 1] == '_' || b[i - 1] == ':');
        if starts && boundary {
            i = path_at(&b, i, String::new(), &mut out);
        } else {
            i += 1;
        }
    }
    out
}

/// Reads the path starting at `b[i]` (after `prefix`), pushes it (or, for a
/// group, each of its members) to `out`, and returns the index after it.
fn path_at(b: &[char], mut i: usize, prefix: String, out: &mut Vec<String>) -> usize {
    let skip_ws = |b: &[char], mut i: usize| {
        while i < b.len() && b[i].is_whitespace() {
            i += 1;
        }
        i
    };
    let mut path = prefix;
    loop {
        i = skip_ws(b, i);
        let start = i;
        while i < b.len() && (b[i].is_alphanumeric() || b[i] == '_') {
            i += 1;
        }
        if i > start {
            if !path.is_empty() && !path.ends_with("::") {
                path.push_str("::");
            }
            path.extend(&b[start..i]);
        }
        let j = skip_ws(b, i);
        if b.get(j) == Some(&':') && b.get(j + 1) == Some(&':') {
            i = j + 2;
            if !path.ends_with("::") {
                path.push_str("::");
            }
            let k = skip_ws(b, i);
            if b.get(k) == Some(&'{') {
                // A group: each member is a path after `path`.
                i = k + 1;
                loop {
                    i = skip_ws(b, i);
                    match b.get(i) {
                        None => return i,
                        Some('}') => return i + 1,
                        Some(',') => i += 1,
                        _ => {
                            let before = i;
                            i = path_at(b, i, path.clone(), out);
                            if i == before {
                                i += 1;
                            }
                        }
                    }
                }
            }
            continue;
        }
        let p = path
            .trim_end_matches(':')
            .trim_end_matches("::self")
            .to_string();
        if !p.is_empty() {
            out.push(p);
        }
        return i;
    }
}

/// The bare `use x::...` first segments of the code (a child module `x`).
fn bare_uses(code: &str) -> Vec<String> {
    code.lines()
        .filter_map(|l| {
            let l = l.trim_start();
            let l = l.strip_prefix("pub ").unwrap_or(l);
            let l = l.strip_prefix("pub(crate) ").unwrap_or(l);
            let rest = l.strip_prefix("use ")?;
            let first: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            (!first.is_empty() && rest[first.len()..].starts_with("::")).then_some(first)
        })
        .collect()
}

/// Resolves a path written in module `here` to the deepest module of
/// `modules` it names.
fn resolve(here: &str, path: &str, modules: &BTreeSet<String>) -> Option<String> {
    let mut segs: Vec<String> = if here.is_empty() {
        Vec::new()
    } else {
        here.split("::").map(String::from).collect()
    };
    let mut parts = path.split("::").filter(|s| !s.is_empty()).peekable();
    match parts.peek().copied() {
        Some("crate") => {
            segs.clear();
            parts.next();
        }
        Some("super") => {
            while parts.peek() == Some(&"super") {
                parts.next();
                segs.pop()?;
            }
        }
        Some("self") => {
            parts.next();
        }
        _ => {}
    }
    let mut best = None;
    for p in parts {
        segs.push(p.to_string());
        let m = segs.join("::");
        if modules.contains(&m) {
            best = Some(m);
        } else {
            break;
        }
    }
    best
}

/// The top-level module of a module path.
fn top(m: &str) -> &str {
    m.split("::").next().unwrap_or("")
}

fn layer_of(top_module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&top_module))
}

/// The import graph of `src/` (library files; `src/bin/` is the binary).
fn import_graph() -> BTreeMap<String, BTreeSet<String>> {
    let src = root().join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.retain(|f| !f.starts_with(src.join("bin")));
    let modules: BTreeSet<String> = files.iter().map(|f| module_of(&src, f)).collect();
    let mut graph = BTreeMap::new();
    for f in &files {
        let here = module_of(&src, f);
        let code = code_only(&std::fs::read_to_string(f).unwrap());
        let mut deps = BTreeSet::new();
        for p in paths_in(&code) {
            if let Some(m) = resolve(&here, &p, &modules) {
                if m != here && !m.is_empty() {
                    deps.insert(m);
                }
            }
        }
        for b in bare_uses(&code) {
            let child = if here.is_empty() {
                b.clone()
            } else {
                format!("{here}::{b}")
            };
            if modules.contains(&child) {
                deps.insert(child);
            }
        }
        graph.insert(here, deps);
    }
    graph
}

#[test]
fn every_module_has_a_layer_and_imports_only_from_its_layer_or_below() {
    let graph = import_graph();
    let mut wrong = Vec::new();
    for (m, deps) in &graph {
        if m.is_empty() {
            continue;
        }
        let Some(lm) = layer_of(top(m)) else {
            wrong.push(format!(
                "{m}: its top module `{}` is in no layer of LAYERS",
                top(m)
            ));
            continue;
        };
        for d in deps {
            if top(d) == top(m) {
                continue;
            }
            match layer_of(top(d)) {
                Some(ld) if ld <= lm => {}
                Some(ld) => wrong.push(format!(
                    "{m} (layer {lm}) imports {d} (layer {ld}, above it)"
                )),
                None => wrong.push(format!("{m} imports {d}, which is in no layer")),
            }
        }
    }
    assert!(wrong.is_empty(), "layering broken:\n{}", wrong.join("\n"));
    // The layers name only modules that exist.
    for l in LAYERS.iter().flat_map(|l| l.iter()) {
        assert!(
            graph.contains_key(*l),
            "LAYERS names `{l}`, which src/ does not have"
        );
    }
}

#[test]
fn no_import_cycle_between_the_files_of_src() {
    let graph = import_graph();
    // Depth-first search with colours; report the first cycle found.
    let mut state: BTreeMap<&str, u8> = BTreeMap::new();
    fn visit<'a>(
        m: &'a str,
        graph: &'a BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<&'a str, u8>,
        stack: &mut Vec<&'a str>,
    ) -> Option<Vec<String>> {
        state.insert(m, 1);
        stack.push(m);
        for d in graph.get(m).into_iter().flatten() {
            match state.get(d.as_str()) {
                Some(1) => {
                    let from = stack.iter().position(|s| *s == d).unwrap_or(0);
                    let mut cycle: Vec<String> =
                        stack[from..].iter().map(|s| s.to_string()).collect();
                    cycle.push(d.clone());
                    return Some(cycle);
                }
                Some(_) => {}
                None => {
                    if let Some(c) = visit(d, graph, state, stack) {
                        return Some(c);
                    }
                }
            }
        }
        stack.pop();
        state.insert(m, 2);
        None
    }
    for m in graph.keys() {
        if !state.contains_key(m.as_str()) {
            if let Some(c) = visit(m, &graph, &mut state, &mut Vec::new()) {
                panic!("import cycle: {}", c.join(" -> "));
            }
        }
    }
}

/// The functions of a file: name, first line (1-based) and length in lines.
fn functions(code: &str) -> Vec<(String, usize, usize)> {
    let lines: Vec<&str> = code.lines().collect();
    let mut out = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let t = l.trim_start();
        let t = ["pub(crate) ", "pub(super) ", "pub "]
            .iter()
            .find_map(|p| t.strip_prefix(p))
            .unwrap_or(t);
        let t = ["const ", "unsafe ", "async "]
            .iter()
            .fold(t, |t, p| t.strip_prefix(p).unwrap_or(t));
        let Some(rest) = t.strip_prefix("fn ") else {
            continue;
        };
        let name: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        // The body: from the first `{` after the signature to its match
        // (a declaration without a body ends at `;` first).
        let mut depth = 0i64;
        let mut opened = false;
        let mut end = None;
        'scan: for (j, line) in lines.iter().enumerate().skip(i) {
            for ch in line.chars() {
                match ch {
                    ';' if !opened && depth == 0 => break 'scan,
                    '{' => {
                        depth += 1;
                        opened = true;
                    }
                    '}' => {
                        depth -= 1;
                        if opened && depth == 0 {
                            end = Some(j);
                            break 'scan;
                        }
                    }
                    _ => {}
                }
            }
        }
        if let Some(e) = end {
            out.push((name, i + 1, e - i + 1));
        }
    }
    out
}

#[test]
fn no_file_over_700_lines_and_no_function_over_150() {
    let mut files = Vec::new();
    rust_files(&root().join("src"), &mut files);
    rust_files(&root().join("tests"), &mut files);
    let mut wrong = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let rel = f.strip_prefix(root()).unwrap().display().to_string();
        let n = text.lines().count();
        if n > MAX_FILE_LINES {
            wrong.push(format!("{rel}: {n} lines (at most {MAX_FILE_LINES})"));
        }
        for (name, line, len) in functions(&code_only(&text)) {
            if len > MAX_FN_LINES {
                wrong.push(format!(
                    "{rel}:{line}: fn {name} has {len} lines (at most {MAX_FN_LINES})"
                ));
            }
        }
    }
    assert!(wrong.is_empty(), "too long:\n{}", wrong.join("\n"));
}

#[test]
fn main_is_thin() {
    // The binary: its definitions (args.rs, parsing only) and its dispatch
    // (main.rs), each small; the work is in the library's `cli`.
    for (file, most) in [("main.rs", 120), ("args.rs", 250)] {
        let path = root().join("src/bin/drillsim").join(file);
        let n = std::fs::read_to_string(&path).unwrap().lines().count();
        assert!(n < most, "{} has {n} lines (under {most})", path.display());
    }
}

#[test]
fn the_checks_see_what_they_should() {
    // The reader itself: a path in a comment or a string is no import, a
    // group is expanded, `super` climbs, and a known cycle is found.
    let code = code_only("use crate::a::{b, c::d}; // crate::x\nlet s = \"crate::y\"; let c = '{';\nfn f() {\n    super::e::g();\n}\n");
    let p = paths_in(&code);
    assert!(p.contains(&"crate::a::b".to_string()), "{p:?}");
    assert_eq!(
        paths_in("use crate::r::{self, x::{y, z}};"),
        ["crate::r", "crate::r::x::y", "crate::r::x::z"]
    );
    assert!(p.contains(&"crate::a::c::d".to_string()), "{p:?}");
    assert!(p.contains(&"super::e::g".to_string()), "{p:?}");
    assert!(
        !p.iter().any(|x| x.contains('x') || x.contains('y')),
        "{p:?}"
    );
    let modules: BTreeSet<String> = ["a", "a::c", "e"].iter().map(|s| s.to_string()).collect();
    assert_eq!(
        resolve("a::c", "crate::a::c::d", &modules),
        Some("a::c".into())
    );
    assert_eq!(
        resolve("a::c", "super::super::e::g", &modules),
        Some("e".into())
    );
    assert_eq!(functions(&code), vec![("f".to_string(), 3, 3)]);
    // And the graph of src/ has the edges it must have.
    let g = import_graph();
    for (from, to) in [
        ("run", "scenario"),
        ("run", "reduce"),
        ("rom::events", "rom::hybrid"),
        ("multibody::sim", "rig::chain"),
        ("scenario::rig", "multibody"),
        ("cli", "sweep"),
    ] {
        assert!(
            g[from].contains(to),
            "{from} -> {to} not seen: {:?}",
            g[from]
        );
    }
    let edges: usize = g.values().map(|d| d.len()).sum();
    assert!(edges > 150, "only {edges} imports seen");
}
