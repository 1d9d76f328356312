//! JSON read back to the bit: [`parse`] reads a JSON text into a
//! [`serde_json::Value`] whose numbers are the exact floats their text
//! denotes (Rust's `str::parse`, correctly rounded), and [`from_slice`]
//! deserializes a type from it.
//!
//! serde_json's default float parser is fast but not exact (about one value
//! in six of a sweep's metrics came back one ulp off); its exact parser is a
//! crate feature that would rebuild every crate of the Rerun SDK that uses
//! serde_json. drillsim writes its numbers with serde_json (the shortest
//! text that reads back to the same bits), so reading them with this parser
//! carries every number of a point file bit-exactly into a resumed or merged
//! sweep and its `runs.csv`.

use serde_json::{Map, Number, Value};

/// Deepest nesting of arrays and objects read (a point file's is 4).
pub const MAX_DEPTH: usize = 128;

const QUOTE: u8 = 0x22;
const BACKSLASH: u8 = 0x5c;

/// Deserializes `T` from the JSON `bytes`, numbers read exactly.
pub fn from_slice<T: serde::de::DeserializeOwned>(bytes: &[u8]) -> Result<T, String> {
    let v = parse(bytes)?;
    serde_json::from_value(v).map_err(|e| e.to_string())
}

/// Parses a JSON text, numbers read exactly; the error gives the byte offset.
pub fn parse(bytes: &[u8]) -> Result<Value, String> {
    let text = std::str::from_utf8(bytes).map_err(|e| format!("not UTF-8: {e}"))?;
    let mut p = Parser {
        s: text.as_bytes(),
        text,
        i: 0,
    };
    let v = p.value(0)?;
    p.ws();
    if p.i != p.s.len() {
        return Err(p.err("trailing characters"));
    }
    Ok(v)
}

struct Parser<'a> {
    s: &'a [u8],
    text: &'a str,
    i: usize,
}

impl Parser<'_> {
    fn err(&self, what: &str) -> String {
        format!("{what} at byte {}", self.i)
    }

    fn ws(&mut self) {
        while self.i < self.s.len() && matches!(self.s[self.i], b' ' | b'\t' | b'\n' | b'\r') {
            self.i += 1;
        }
    }

    fn eat(&mut self, lit: &str) -> Result<(), String> {
        if self.s[self.i..].starts_with(lit.as_bytes()) {
            self.i += lit.len();
            Ok(())
        } else {
            Err(self.err("expected a JSON value"))
        }
    }

    fn value(&mut self, depth: usize) -> Result<Value, String> {
        if depth > MAX_DEPTH {
            return Err(self.err(&format!("nested deeper than {MAX_DEPTH} levels")));
        }
        self.ws();
        match self.s.get(self.i).copied() {
            None => Err(self.err("unexpected end")),
            Some(b'{') => self.object(depth),
            Some(b'[') => self.array(depth),
            Some(QUOTE) => Ok(Value::String(self.string()?)),
            Some(b't') => self.eat("true").map(|()| Value::Bool(true)),
            Some(b'f') => self.eat("false").map(|()| Value::Bool(false)),
            Some(b'n') => self.eat("null").map(|()| Value::Null),
            Some(b'-' | b'0'..=b'9') => self.number(),
            Some(_) => Err(self.err("expected a JSON value")),
        }
    }

    fn object(&mut self, depth: usize) -> Result<Value, String> {
        self.i += 1;
        let mut m = Map::new();
        self.ws();
        if self.s.get(self.i) == Some(&b'}') {
            self.i += 1;
            return Ok(Value::Object(m));
        }
        loop {
            self.ws();
            let k = self.string()?;
            self.ws();
            if self.s.get(self.i) != Some(&b':') {
                return Err(self.err("expected `:`"));
            }
            self.i += 1;
            let at = self.i;
            let v = self.value(depth + 1)?;
            if m.insert(k.clone(), v).is_some() {
                return Err(format!("duplicate key {k:?} (at byte {at})"));
            }
            self.ws();
            match self.s.get(self.i).copied() {
                Some(b',') => self.i += 1,
                Some(b'}') => {
                    self.i += 1;
                    return Ok(Value::Object(m));
                }
                _ => return Err(self.err("expected `,` or `}`")),
            }
        }
    }

    fn array(&mut self, depth: usize) -> Result<Value, String> {
        self.i += 1;
        let mut a = Vec::new();
        self.ws();
        if self.s.get(self.i) == Some(&b']') {
            self.i += 1;
            return Ok(Value::Array(a));
        }
        loop {
            a.push(self.value(depth + 1)?);
            self.ws();
            match self.s.get(self.i).copied() {
                Some(b',') => self.i += 1,
                Some(b']') => {
                    self.i += 1;
                    return Ok(Value::Array(a));
                }
                _ => return Err(self.err("expected `,` or `]`")),
            }
        }
    }

    /// A string: its extent found here, its escapes read by serde_json.
    fn string(&mut self) -> Result<String, String> {
        if self.s.get(self.i) != Some(&QUOTE) {
            return Err(self.err("expected a string"));
        }
        let start = self.i;
        self.i += 1;
        loop {
            match self.s.get(self.i).copied() {
                None => return Err(self.err("unterminated string")),
                Some(BACKSLASH) => self.i += 2,
                Some(QUOTE) => {
                    self.i += 1;
                    break;
                }
                Some(_) => self.i += 1,
            }
        }
        let raw = self
            .text
            .get(start..self.i)
            .ok_or_else(|| self.err("bad string"))?;
        serde_json::from_str::<String>(raw).map_err(|e| format!("{e} (string at byte {start})"))
    }

    fn number(&mut self) -> Result<Value, String> {
        let start = self.i;
        while self.i < self.s.len()
            && matches!(
                self.s[self.i],
                b'-' | b'+' | b'.' | b'e' | b'E' | b'0'..=b'9'
            )
        {
            self.i += 1;
        }
        let t = &self.text[start..self.i];
        let bad = || format!("`{t}` is not a JSON number (at byte {start})");
        // JSON's grammar (Rust's parsers accept more: "+1", ".5", "1.").
        let digits = t.strip_prefix('-').unwrap_or(t);
        let (int, rest) = digits.split_at(digits.find(['.', 'e', 'E']).unwrap_or(digits.len()));
        if int.is_empty()
            || !int.bytes().all(|b| b.is_ascii_digit())
            || (int.len() > 1 && int.starts_with('0'))
        {
            return Err(bad());
        }
        let (frac, exp) = rest.split_at(rest.find(['e', 'E']).unwrap_or(rest.len()));
        if let Some(f) = frac.strip_prefix('.') {
            if f.is_empty() || !f.bytes().all(|b| b.is_ascii_digit()) {
                return Err(bad());
            }
        } else if !frac.is_empty() {
            return Err(bad());
        }
        if !exp.is_empty() {
            let e = &exp[1..];
            let e = e.strip_prefix(['+', '-']).unwrap_or(e);
            if e.is_empty() || !e.bytes().all(|b| b.is_ascii_digit()) {
                return Err(bad());
            }
        }
        if rest.is_empty() {
            if let Ok(u) = t.parse::<u64>() {
                return Ok(Value::Number(u.into()));
            }
            if let Ok(i) = t.parse::<i64>() {
                return Ok(Value::Number(i.into()));
            }
        }
        let x: f64 = t.parse().map_err(|_| bad())?;
        Number::from_f64(x)
            .map(Value::Number)
            .ok_or_else(|| format!("`{t}` is out of range (at byte {start})"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_come_back_to_the_bit() {
        // Values serde_json's default parser reads one ulp off.
        let xs: [f64; 7] = [
            10.0 + 140.0 * 7.0 / 15.0,
            0.1 + 0.2,
            0.012345678901234567,
            1.0 / 3.0,
            2.2250738585072014e-308,
            1.7976931348623157e308,
            -4.9e-324,
        ];
        for x in xs {
            let text = serde_json::to_string(&x).unwrap();
            let back: f64 = from_slice(text.as_bytes()).unwrap();
            assert_eq!(back.to_bits(), x.to_bits(), "{text}");
        }
        let v = parse(br#"{"a":[1,-2,3.5e-3,true,null,"x\"\u00e9"],"b":{}}"#).unwrap();
        assert_eq!(
            v,
            serde_json::json!({"a": [1, -2, 3.5e-3, true, null, "x\"\u{e9}"], "b": {}})
        );
    }

    #[test]
    fn malformed_texts_are_refused() {
        for t in [
            "",
            "[",
            "{\"a\" 1}",
            "01",
            "1.",
            ".5",
            "+1",
            "1e",
            "--1",
            "[1,]",
            "\"abc",
            "nul",
            "1 2",
            "1e999",
            "{\"a\":1,\"a\":2}",
        ] {
            assert!(parse(t.as_bytes()).is_err(), "{t:?}");
        }
        let deep = "[".repeat(MAX_DEPTH + 2) + &"]".repeat(MAX_DEPTH + 2);
        assert!(parse(deep.as_bytes()).unwrap_err().contains("deeper"));
    }
}
