//! Reading Markdown as the docs test needs it: code blocks (fenced and
//! indented) with the `<!-- docs: ... -->` markers before them, headings'
//! anchors as GitHub spells them, and relative links.

use std::collections::{BTreeMap, BTreeSet};

/// A code block of a document.
pub struct Block {
    /// 1-based line of its first line.
    pub line: usize,
    /// The fence's language (`""` for none); `None` for an indented block.
    pub lang: Option<String>,
    /// Its lines (indented blocks: without the four spaces).
    pub lines: Vec<String>,
    /// The `<!-- docs: ... -->` markers just before it (the text after
    /// `docs:`).
    pub markers: Vec<String>,
}

impl Block {
    /// The text after a marker's name (`""` if none), if the block has it.
    pub fn marker(&self, name: &str) -> Option<&str> {
        self.markers.iter().find_map(|m| {
            let rest = m.strip_prefix(name)?;
            (rest.is_empty() || rest.starts_with(' ')).then(|| rest.trim())
        })
    }

    /// Whether a shell block (no language, or `sh`, `bash`, `console`).
    pub fn is_shell(&self) -> bool {
        matches!(
            self.lang.as_deref(),
            None | Some("" | "sh" | "bash" | "console")
        )
    }
}

/// The marker text of a `<!-- docs: ... -->` line.
fn marker_of(line: &str) -> Option<String> {
    let t = line.trim();
    let inner = t.strip_prefix("<!--")?.strip_suffix("-->")?.trim();
    Some(inner.strip_prefix("docs:")?.trim().to_string())
}

/// The code blocks of a Markdown text, fenced (```) and indented (four
/// spaces after a blank line), with the markers before each (blank lines
/// between a marker and its block allowed).
pub fn blocks(text: &str) -> Vec<Block> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    let mut markers: Vec<String> = Vec::new();
    let mut i = 0;
    let mut prev_blank = true;
    while i < lines.len() {
        let l = lines[i];
        let t = l.trim_start();
        if let Some(m) = marker_of(l) {
            markers.push(m);
            i += 1;
            prev_blank = true;
            continue;
        }
        if l.trim().is_empty() {
            prev_blank = true;
            i += 1;
            continue;
        }
        if t.starts_with("```") && l.len() - t.len() < 4 {
            let lang = t.trim_start_matches('`').trim().to_string();
            let start = i + 1;
            let mut body = Vec::new();
            i += 1;
            while i < lines.len() && !lines[i].trim_start().starts_with("```") {
                body.push(lines[i].to_string());
                i += 1;
            }
            out.push(Block {
                line: start + 1,
                lang: Some(lang),
                lines: body,
                markers: std::mem::take(&mut markers),
            });
            i += 1;
            prev_blank = false;
            continue;
        }
        if prev_blank && l.starts_with("    ") {
            let start = i;
            let mut body = Vec::new();
            while i < lines.len() && (lines[i].starts_with("    ") || lines[i].trim().is_empty()) {
                body.push(lines[i].get(4..).unwrap_or("").to_string());
                i += 1;
            }
            while body.last().is_some_and(|l| l.trim().is_empty()) {
                body.pop();
            }
            out.push(Block {
                line: start + 1,
                lang: None,
                lines: body,
                markers: std::mem::take(&mut markers),
            });
            prev_blank = false;
            continue;
        }
        markers.clear();
        prev_blank = false;
        i += 1;
    }
    out
}

/// The 1-based numbers of the lines inside code blocks (fences included).
pub fn code_lines(text: &str) -> BTreeSet<usize> {
    let mut out = BTreeSet::new();
    for b in blocks(text) {
        let end = b.line + b.lines.len();
        match b.lang {
            // The fences too.
            Some(_) => out.extend(b.line - 1..=end),
            None => out.extend(b.line..end),
        }
    }
    out
}

/// GitHub's anchor of a heading: lower case, punctuation but `-` and `_`
/// dropped, spaces to `-`.
pub fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || *c == ' ' || *c == '-' || *c == '_')
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The anchors of a Markdown text's headings (outside code blocks), with
/// GitHub's `-1`, `-2` for repeats.
pub fn anchors(text: &str) -> BTreeSet<String> {
    let code = code_lines(text);
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    let mut out = BTreeSet::new();
    for (i, l) in text.lines().enumerate() {
        if code.contains(&(i + 1)) {
            continue;
        }
        let Some(h) = l.strip_prefix('#') else {
            continue;
        };
        let h = h.trim_start_matches('#');
        if !h.starts_with(' ') {
            continue;
        }
        let s = slug(h);
        let n = seen.entry(s.clone()).or_insert(0);
        out.insert(if *n == 0 {
            s.clone()
        } else {
            format!("{s}-{n}")
        });
        *n += 1;
    }
    out
}

/// The relative links of a Markdown text (not in code): (line, target).
pub fn links(text: &str) -> Vec<(usize, String)> {
    let code = code_lines(text);
    let mut out = Vec::new();
    for (i, l) in text.lines().enumerate() {
        if code.contains(&(i + 1)) {
            continue;
        }
        // Drop inline code spans.
        let prose: String = l.split('`').step_by(2).collect::<Vec<_>>().join(" ");
        let mut rest = prose.as_str();
        while let Some(k) = rest.find("](") {
            let after = &rest[k + 2..];
            let end = after.find(')').unwrap_or(after.len());
            let target = after[..end].split_whitespace().next().unwrap_or("");
            if !target.is_empty() && !target.contains("://") && !target.starts_with("mailto:") {
                out.push((i + 1, target.to_string()));
            }
            rest = &after[end..];
        }
    }
    out
}

/// The rows of the first table after the heading `heading` (its cells,
/// trimmed; the header and the `|---|` line left out).
pub fn table_after(text: &str, heading: &str) -> Vec<Vec<String>> {
    let mut lines = text
        .lines()
        .skip_while(|l| l.trim_start_matches('#').trim() != heading);
    let rows = lines
        .by_ref()
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'));
    rows.skip(2)
        .map(|r| {
            r.trim()
                .trim_matches('|')
                .split('|')
                .map(|c| c.trim().to_string())
                .collect()
        })
        .collect()
}
