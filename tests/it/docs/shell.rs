//! The commands the docs show: the `drillsim ...` lines of their shell
//! blocks (and `cargo run --release -- ...`), split into words as a shell
//! would, with what the markers ask of each.

use super::markdown::{blocks, code_lines};

/// A shown command: where it is, its words after `drillsim`, whether it
/// may run, the exit code it must give, and the output it must print.
pub struct Shown {
    pub at: String,
    pub args: Vec<String>,
    /// Has placeholders (`[--out DIR]`, `DIR...`): only its subcommand and
    /// options are checked.
    pub synopsis: bool,
    pub run: bool,
    pub exit: i32,
    /// The lines of a `<!-- docs: output -->` block after it: each must be
    /// a line of its output (stdout, then stderr), in this order.
    pub output: Option<Vec<String>>,
}

impl Shown {
    pub fn new(at: &str, line: &str) -> Shown {
        let (args, shell) = drillsim_words(line).expect("a drillsim line");
        let synopsis = is_synopsis(&args);
        Shown {
            at: at.into(),
            args,
            synopsis,
            run: !shell && !synopsis,
            exit: 0,
            output: None,
        }
    }

    pub fn line(&self) -> String {
        format!("drillsim {}", self.args.join(" "))
    }
}

/// Whether words hold placeholders of a synopsis.
fn is_synopsis(args: &[String]) -> bool {
    args.iter().any(|a| {
        a.contains("...")
            || a.starts_with('[')
            || a.contains('|')
            || (a.len() > 1 && a.chars().all(|c| c.is_ascii_uppercase() || c == '_'))
    })
}

/// Splits a shell line into the words of its first command (single and
/// double quotes, backslash escapes; a `#` starting a word ends the line, a
/// pipe, a redirection, `;` or `&` ends the command), and whether it uses
/// the shell (those, `$`, globs), which the test does not run.
pub fn words(line: &str) -> (Vec<String>, bool) {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut in_word = false;
    let mut shell = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\'' => {
                in_word = true;
                for d in chars.by_ref() {
                    if d == '\'' {
                        break;
                    }
                    cur.push(d);
                }
            }
            '"' => {
                in_word = true;
                while let Some(d) = chars.next() {
                    match d {
                        '"' => break,
                        '\\' => cur.extend(chars.next()),
                        '$' | '`' => {
                            shell = true;
                            cur.push(d)
                        }
                        _ => cur.push(d),
                    }
                }
            }
            '\\' => {
                in_word = true;
                cur.extend(chars.next());
            }
            ' ' | '\t' => {
                if in_word {
                    out.push(std::mem::take(&mut cur));
                    in_word = false;
                }
            }
            '#' if !in_word => break,
            // Alternatives of a synopsis: `rom|rapier|all`.
            '|' if in_word => cur.push(c),
            // The command ends at a pipe, a redirection or a list.
            '|' | '>' | '<' | ';' | '&' => {
                shell = true;
                break;
            }
            '$' | '`' | '*' | '(' | ')' => {
                shell = true;
                in_word = true;
                cur.push(c);
            }
            _ => {
                in_word = true;
                cur.push(c);
            }
        }
    }
    if in_word {
        out.push(cur);
    }
    (out, shell)
}

/// The `drillsim` command of a shell line, if it is one: its words after
/// the program, and whether it uses the shell.
pub fn drillsim_words(line: &str) -> Option<(Vec<String>, bool)> {
    let t = line.trim();
    let rest = if let Some(r) = t.strip_prefix("cargo run --release -- ") {
        r
    } else if t == "cargo run --release --" || t == "drillsim" {
        ""
    } else {
        t.strip_prefix("drillsim ")?
    };
    Some(words(rest))
}

/// The logical lines of a block: a line ending in `\` goes on. With the
/// index of each one's first line.
fn logical_lines(lines: &[String]) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut k = 0;
    while k < lines.len() {
        let first = k;
        let mut line = lines[k].clone();
        while line.trim_end().ends_with('\\') && k + 1 < lines.len() {
            line = line.trim_end().trim_end_matches('\\').to_string();
            k += 1;
            line.push(' ');
            line.push_str(lines[k].trim());
        }
        k += 1;
        out.push((first, line));
    }
    out
}

/// Every command shown in a shell block of the documents, with the markers
/// of its block applied; `Err` for a marker that cannot apply.
pub fn shown_commands(docs: &[(String, String)]) -> Result<Vec<Shown>, String> {
    let mut out: Vec<Shown> = Vec::new();
    for (name, text) in docs {
        let mut last_block_end = None;
        for b in blocks(text) {
            if b.marker("output").is_some() {
                let Some(i) = last_block_end else {
                    return Err(format!(
                        "{name}:{}: an output block follows no command",
                        b.line
                    ));
                };
                let s: &mut Shown = &mut out[i - 1];
                if !s.run {
                    return Err(format!(
                        "{name}:{}: an output block after a command that is not run ({})",
                        b.line, s.at
                    ));
                }
                s.output = Some(
                    b.lines
                        .iter()
                        .filter(|l| !l.trim().is_empty())
                        .cloned()
                        .collect(),
                );
                last_block_end = None;
                continue;
            }
            last_block_end = None;
            if !b.is_shell() {
                continue;
            }
            let no_run = b.marker("no-run").is_some();
            let exit = match b.marker("exit") {
                Some(n) => n.parse().map_err(|_| {
                    format!("{name}:{}: `<!-- docs: exit N -->` takes a number", b.line)
                })?,
                None => 0,
            };
            for (first, line) in logical_lines(&b.lines) {
                if drillsim_words(&line).is_none() {
                    continue;
                }
                let mut s = Shown::new(&format!("{name}:{}", b.line + first), &line);
                s.run &= !no_run;
                s.exit = exit;
                out.push(s);
                last_block_end = Some(out.len());
            }
        }
    }
    Ok(out)
}

/// The `drillsim ...` inline code spans of the prose (outside code blocks):
/// their subcommand and options are checked (as a synopsis's), they are
/// not run.
pub fn inline_commands(docs: &[(String, String)]) -> Vec<Shown> {
    let mut out = Vec::new();
    for (name, text) in docs {
        let code = code_lines(text);
        // Spans may break across lines: join each paragraph.
        let mut para = String::new();
        let mut para_line = 0;
        let lines: Vec<&str> = text.lines().collect();
        for i in 0..=lines.len() {
            let l = lines.get(i).copied().unwrap_or("");
            if l.trim().is_empty() || code.contains(&(i + 1)) {
                for (j, span) in para.split('`').enumerate() {
                    let Some(rest) = span.strip_prefix("drillsim ") else {
                        continue;
                    };
                    let (args, _) = words(rest);
                    let real = args.first().is_some_and(|a| {
                        a.starts_with("--") || a.chars().all(|c| c.is_ascii_lowercase())
                    });
                    if j % 2 == 1 && real {
                        // Prose names a subcommand and its options; a
                        // span need not be a whole command line.
                        let mut s = Shown::new(&format!("{name}:{para_line} (inline)"), span);
                        s.run = false;
                        s.synopsis = true;
                        out.push(s);
                    }
                }
                para.clear();
                continue;
            }
            if para.is_empty() {
                para_line = i + 1;
            }
            para.push_str(l);
            para.push(' ');
        }
    }
    out
}
