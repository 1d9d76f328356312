//! Names that become path components: a scenario's `name` (its run folder
//! `out/<name>`, a sweep's default folder) and the file of a scenario's
//! `[output] rerun = "save=FILE"` (placed in the run's folder).
//!
//! # The rule
//! A name is **one path component** of **1 to [`MAX_LEN`] characters**, each
//! an ASCII letter, digit, `-`, `_` or `.`, **not starting with `.`** (so
//! never `.`, `..` or a hidden file). No `/`, `\`, space, control character,
//! NUL or non-ASCII character: such a name could leave the output folder,
//! break a file system's limits, or fail only when written.
//!
//! A name that breaks the rule is refused when the scenario is parsed
//! (`drillsim check` and every command that reads one), naming the file, the
//! key, the value (escaped and shortened by [`shown`]) and this rule.

/// The longest name, in characters (ASCII: also bytes).
pub const MAX_LEN: usize = 100;

pub use super::check::{for_display, shown};

/// The rule in words, for error messages.
pub const RULE: &str = "a name is one path component: 1 to 100 characters from ASCII letters, digits, `-`, `_` and `.`, not starting with `.`";

/// Whether `c` may appear in a name.
pub fn allowed_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.')
}

/// Checks a name against the rule; the error says which part is broken.
pub fn check(name: &str) -> Result<(), String> {
    let n = name.chars().count();
    if n == 0 {
        return Err(format!("empty: {RULE}"));
    }
    if n > MAX_LEN {
        return Err(format!("{n} characters, more than {MAX_LEN}: {RULE}"));
    }
    if name.starts_with('.') {
        return Err(format!("starts with `.`: {RULE}"));
    }
    if let Some(c) = name.chars().find(|c| !allowed_char(*c)) {
        return Err(format!("contains {c:?}: {RULE}"));
    }
    Ok(())
}

/// The scenario's name: `name` as given, else the file's stem.
pub(super) fn check_name(
    c: &super::check::Checker<'_>,
    given: Option<&str>,
    stem: &str,
) -> Result<(), super::ScenarioError> {
    match given {
        Some(n) => check(n).map_err(|rule| c.err("name", shown(n), rule)),
        None => check(stem).map_err(|rule| {
            c.err(
                "name",
                "",
                format!(
                    "missing, and the file's stem {} is no name: {rule}; set `name`",
                    shown(stem)
                ),
            )
        }),
    }
}

/// A recording file that a scenario names (`[output] rerun = "save=FILE"`)
/// is placed in the run's folder, so it is a name too; a path elsewhere is
/// the command line's to give (`--rerun save=PATH`).
pub(super) fn check_rerun_file(
    c: &super::check::Checker<'_>,
    target: Option<&crate::sink::rerun::target::RerunTarget>,
    written: Option<&str>,
) -> Result<(), super::ScenarioError> {
    use crate::sink::rerun::target::RerunTarget;
    if let Some(RerunTarget::Save(Some(f))) = target {
        let f = f.to_string_lossy();
        check(&f).map_err(|rule| {
            c.err(
                "output.rerun",
                shown(written.unwrap_or_default()),
                format!(
                    "the file {} goes into the run's folder: {rule} (a path elsewhere: --rerun save=PATH)",
                    shown(&f)
                ),
            )
        })?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn good_names_pass() {
        for n in [
            "default",
            "fig-3.12-liao-mu0.1",
            "exp-fig-2.11-2.14-rubber-rubber-55.6rpm",
            "a",
            "A_b-9.rrd",
            &"x".repeat(MAX_LEN),
        ] {
            assert_eq!(check(n), Ok(()), "{n}");
        }
    }

    #[test]
    fn bad_names_are_refused_with_the_rule() {
        for (n, why) in [
            ("", "empty"),
            (".", "starts with `.`"),
            ("..", "starts with `.`"),
            (".hidden", "starts with `.`"),
            ("../../x", "starts with `.`"),
            ("a/../../x", "'/'"),
            ("/abs", "'/'"),
            ("a\\b", "'\\\\'"),
            ("a b", "' '"),
            ("a\nb", "'\\n'"),
            ("a\0b", "'\\0'"),
            ("caf\u{e9}", "'\u{e9}'"),
            (&"x".repeat(MAX_LEN + 1), "101 characters"),
        ] {
            let e = check(n).unwrap_err();
            assert!(
                e.contains(why) && e.contains("one path component"),
                "{n:?}: {e}"
            );
        }
    }

    #[test]
    fn shown_is_escaped_and_short() {
        assert_eq!(shown("a\nb"), "\"a\\nb\"");
        assert_eq!(shown("a\0b"), "\"a\\0b\"");
        assert_eq!(shown("\u{e9}"), "\"\\u{e9}\"");
        let long = shown(&"y".repeat(5000));
        assert!(long.len() < 80, "{long}");
        assert!(long.ends_with("...\" (5000 characters)"), "{long}");
        // Cut inside an escape: still one line, no panic on multi-byte characters.
        let s = shown(&"\u{e9}\n".repeat(100));
        assert!(!s.contains('\n') && s.contains("(200 characters)"), "{s}");
    }
}
