//! Errors of a scenario file and the checker that builds them: every
//! refusal names the file, the key (a dotted path), the value as written, the
//! rule broken and, where TOML gives one, the line.

use std::fmt;

/// A refused scenario: where, what, and which rule.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioError {
    /// The file (or `<embedded default>`).
    pub file: String,
    /// The key, as a dotted path (`rig.m_b`).
    pub key: String,
    /// The offending value as written (empty when the key is missing).
    pub value: String,
    /// The rule broken, in words.
    pub rule: String,
    /// The 1-based line, where known.
    pub line: Option<usize>,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(l) => write!(f, "{}:{}: ", self.file, l)?,
            None => write!(f, "{}: ", self.file)?,
        }
        if self.key.is_empty() {
            write!(f, "{}", self.rule)
        } else if self.value.is_empty() {
            write!(f, "key `{}`: {}", self.key, self.rule)
        } else {
            let value = for_display(&self.value);
            write!(f, "key `{}` = {}: {}", self.key, value, self.rule)
        }
    }
}

impl std::error::Error for ScenarioError {}

/// Builds the errors of one scenario text: each names the file, the key,
/// the value and the rule, and the key's line where the text has it.
pub struct Checker<'a> {
    file: &'a str,
    text: &'a str,
    doc: Option<toml::Spanned<toml::de::DeTable<'a>>>,
}

impl<'a> Checker<'a> {
    /// A checker of `text`, read from `file`.
    pub fn new(file: &'a str, text: &'a str) -> Self {
        Checker {
            file,
            text,
            doc: toml::de::DeTable::parse(text).ok(),
        }
    }

    /// The 1-based line of the dotted `key` in the text, where it is written.
    pub fn line_of(&self, key: &str) -> Option<usize> {
        let doc = self.doc.as_ref()?;
        let mut parts = key.split('.');
        let first = parts.next()?;
        let mut span = None;
        let mut cur: Option<&toml::de::DeValue<'a>> = None;
        for (k, v) in doc.get_ref().iter() {
            if k.get_ref().as_ref() == first {
                span = Some(v.span());
                cur = Some(v.get_ref());
            }
        }
        for p in parts {
            let v = cur?.get(p)?;
            span = Some(v.span());
            cur = Some(v.get_ref());
        }
        span.map(|s| {
            self.text[..s.start.min(self.text.len())]
                .matches('\n')
                .count()
                + 1
        })
    }

    /// The error: `key` = `value` breaks `rule`.
    pub fn err(
        &self,
        key: &str,
        value: impl fmt::Display,
        rule: impl Into<String>,
    ) -> ScenarioError {
        ScenarioError {
            file: self.file.to_string(),
            key: key.to_string(),
            value: value.to_string(),
            rule: rule.into(),
            line: self.line_of(key),
        }
    }

    /// `x` if it is finite and > 0.
    pub fn positive(&self, key: &str, x: f64) -> Result<f64, ScenarioError> {
        self.number(key, x, Rule::Positive)
    }

    /// `x` if it is finite and >= 0.
    pub fn non_negative(&self, key: &str, x: f64) -> Result<f64, ScenarioError> {
        self.number(key, x, Rule::NonNegative)
    }

    /// `x` if it is finite.
    pub fn finite(&self, key: &str, x: f64) -> Result<f64, ScenarioError> {
        self.number(key, x, Rule::Finite)
    }

    /// `x` if it follows `rule`.
    pub fn number(&self, key: &str, x: f64, rule: Rule) -> Result<f64, ScenarioError> {
        rule.check(x).map_err(|r| self.err(key, x, r))
    }
}

/// The rules of a number: what a scenario key and the command-line option
/// that stands for it ([`option`]) both check.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rule {
    /// Finite.
    Finite,
    /// Finite and > 0.
    Positive,
    /// Finite and >= 0.
    NonNegative,
}

impl Rule {
    /// `x` if it follows the rule, else the rule in words.
    pub fn check(self, x: f64) -> Result<f64, &'static str> {
        let (ok, words) = match self {
            Rule::Finite => (x.is_finite(), "must be a finite number"),
            Rule::Positive => (x.is_finite() && x > 0.0, "must be a finite number > 0"),
            Rule::NonNegative => (x.is_finite() && x >= 0.0, "must be a finite number >= 0"),
        };
        if ok {
            Ok(x)
        } else {
            Err(words)
        }
    }
}

/// A number given on the command line as `option` for the scenario key
/// `key`, checked by the key's `rule` before any work: the error names the
/// option, the value and the rule.
pub fn option(option: &str, key: &str, x: f64, rule: Rule) -> Result<f64, String> {
    rule.check(x)
        .map_err(|r| format!("{option} {x}: {r} (the rule of `{key}` in a scenario)"))
}

/// The dotted key whose value spans byte `pos` of the document.
fn key_at(text: &str, pos: usize) -> Option<String> {
    fn walk(prefix: &str, table: &toml::de::DeTable<'_>, pos: usize) -> Option<String> {
        for (k, v) in table.iter() {
            let key = if prefix.is_empty() {
                k.get_ref().to_string()
            } else {
                format!("{prefix}.{}", k.get_ref())
            };
            let span = v.span();
            if let toml::de::DeValue::Table(t) = v.get_ref() {
                if let Some(found) = walk(&key, t, pos) {
                    return Some(found);
                }
            } else if span.start <= pos && pos < span.end.max(span.start + 1) {
                return Some(key);
            }
        }
        None
    }
    let doc = toml::de::DeTable::parse(text).ok()?;
    walk("", doc.get_ref(), pos)
}

/// The error of a text that is not valid TOML or does not fit the schema
/// (an unknown key, a missing one, a wrong type), from the TOML reader's.
pub fn toml_error(text: &str, file: &str, e: &toml::de::Error) -> ScenarioError {
    let line = e
        .span()
        .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
    let msg = e.message().trim().to_string();
    let key = msg
        .split('`')
        .nth(1)
        .filter(|_| msg.starts_with("unknown field") || msg.starts_with("missing field"))
        .unwrap_or("")
        .to_string();
    let key = if key.is_empty() {
        e.span()
            .and_then(|sp| key_at(text, sp.start))
            .unwrap_or_default()
    } else {
        key
    };
    let value = e
        .span()
        .map(|sp| {
            text[sp.start.min(text.len())..sp.end.min(text.len())]
                .trim()
                .to_string()
        })
        .unwrap_or_default();
    let value = if value.contains('\n') || value.len() > 60 {
        String::new()
    } else {
        value
    };
    ScenarioError {
        file: file.to_string(),
        key,
        value,
        rule: msg,
        line,
    }
}

/// A user's string for an error message: escaped (control characters, NUL,
/// quotes and non-ASCII as Rust escapes) and, past 40 characters, cut with
/// the full length given, so a 50 MB value prints as one short line.
pub fn shown(s: &str) -> String {
    const KEEP: usize = 40;
    let n = s.chars().count();
    if n <= KEEP {
        format!("{:?}", s).escape_default_non_ascii()
    } else {
        let head: String = s.chars().take(KEEP).collect();
        let q = format!("{:?}", head).escape_default_non_ascii();
        format!("{}...\" ({n} characters)", &q[..q.len() - 1])
    }
}

/// A value for an error message as it stands: unchanged when short and
/// printable (the common case: `-1`, `"rubber"`), else escaped and cut like
/// [`shown`] (a value with a newline, a NUL or megabytes of text).
pub fn for_display(value: &str) -> String {
    if value.chars().count() <= 80 && !value.chars().any(char::is_control) {
        value.to_string()
    } else {
        shown(value)
    }
}

trait EscapeNonAscii {
    fn escape_default_non_ascii(self) -> String;
}

impl EscapeNonAscii for String {
    /// Rust's `{:?}` keeps printable non-ASCII characters; escape them too,
    /// so that a message shows exactly which code points a name holds.
    fn escape_default_non_ascii(self) -> String {
        self.chars()
            .map(|c| {
                if c.is_ascii() {
                    c.to_string()
                } else {
                    c.escape_unicode().to_string()
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_error_names_file_line_key_value_and_rule() {
        let c = Checker::new("a.toml", "schema = 1\n[rig]\nm_b = -1.0\n");
        let e = c.err("rig.m_b", -1.0, "must be >= 0");
        assert_eq!(e.line, Some(3));
        assert_eq!(e.to_string(), "a.toml:3: key `rig.m_b` = -1: must be >= 0");
        let e = c.err("rig.k_r", "", "missing");
        assert_eq!(e.to_string(), "a.toml: key `rig.k_r`: missing");
        assert!(c.positive("x", 0.0).is_err() && c.positive("x", 1.0).is_ok());
        assert!(c.non_negative("x", -1e-9).is_err() && c.non_negative("x", 0.0).is_ok());
        assert!(c.finite("x", f64::NAN).is_err());
    }

    #[test]
    fn toml_errors_name_the_key_and_line() {
        let text = "schema = 1\n[rig]\nm_q = 1.0\n";
        let e = toml::from_str::<toml::Table>("x = [").unwrap_err();
        assert!(toml_error("x = [", "b.toml", &e)
            .to_string()
            .starts_with("b.toml:1: "));
        #[derive(Debug, serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        #[allow(dead_code)]
        struct R {
            m: Option<f64>,
        }
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct T {
            schema: u32,
            rig: R,
        }
        let e = toml::from_str::<T>(text).unwrap_err();
        let e = toml_error(text, "b.toml", &e);
        assert_eq!((e.key.as_str(), e.line), ("m_q", Some(3)), "{e}");
    }
}
