//! Shared helpers of the text formats: a line splitter with 1-based line numbers
//! (LF and CRLF endings), tokenizers, number parsing with errors that name the
//! offending token, and the point / normal checks every reader applies.

use crate::error::{GeometryError, Origin, Result};

/// Lines of a byte buffer, without their `\n` / `\r\n` terminators, numbered from 1.
pub(crate) struct Lines<'a> {
    data: &'a [u8],
    pos: usize,
    line: usize,
}

impl<'a> Lines<'a> {
    /// Lines of `data`, the first one numbered `first_line`.
    pub(crate) fn new(data: &'a [u8], first_line: usize) -> Self {
        Self { data, pos: 0, line: first_line.saturating_sub(1) }
    }

    /// Bytes not yet returned.
    pub(crate) fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }

    /// Byte offset (into the buffer given to [`Lines::new`]) of the next line.
    pub(crate) fn position(&self) -> usize {
        self.pos
    }

    /// Number of the last line returned (0 before the first).
    pub(crate) fn line_number(&self) -> usize {
        self.line
    }
}

impl<'a> Iterator for Lines<'a> {
    type Item = (usize, &'a [u8]);

    fn next(&mut self) -> Option<Self::Item> {
        if self.pos >= self.data.len() {
            return None;
        }
        let rest = &self.data[self.pos..];
        let (mut line, advance) = match rest.iter().position(|&b| b == b'\n') {
            Some(i) => (&rest[..i], i + 1),
            None => (rest, rest.len()),
        };
        if let [head @ .., b'\r'] = line {
            line = head;
        }
        self.pos += advance;
        self.line += 1;
        Some((self.line, line))
    }
}

/// The part of `line` before the first `marker` byte (e.g. `#` comments).
pub(crate) fn strip_comment(line: &[u8], marker: u8) -> &[u8] {
    match line.iter().position(|&b| b == marker) {
        Some(i) => &line[..i],
        None => line,
    }
}

/// Tokens separated by ASCII whitespace.
pub(crate) fn words(line: &[u8]) -> impl Iterator<Item = &[u8]> {
    line.split(|b| b.is_ascii_whitespace()).filter(|t| !t.is_empty())
}

/// Tokens separated by whitespace and/or commas. Empty fields between two
/// commas are kept (as empty tokens) so that a missing value is reported.
pub(crate) fn fields(line: &[u8]) -> Vec<&[u8]> {
    if line.contains(&b',') { line.split(|&b| b == b',').map(trim).collect() } else { words(line).collect() }
}

/// `bytes` without leading and trailing ASCII whitespace.
pub(crate) fn trim(bytes: &[u8]) -> &[u8] {
    let start = bytes.iter().position(|b| !b.is_ascii_whitespace()).unwrap_or(bytes.len());
    let end = bytes.iter().rposition(|b| !b.is_ascii_whitespace()).map_or(start, |i| i + 1);
    &bytes[start..end]
}

/// Whether a line is empty or only whitespace.
pub(crate) fn is_blank(line: &[u8]) -> bool {
    line.iter().all(|b| b.is_ascii_whitespace())
}

/// A token for an error message: lossy UTF-8, at most 40 characters.
pub(crate) fn show(token: &[u8]) -> String {
    let s = String::from_utf8_lossy(token);
    if s.chars().count() > 40 { format!("{}...", s.chars().take(40).collect::<String>()) } else { s.into() }
}

/// Parses a floating-point token; `what` names the value in the error.
/// NaN and infinities parse (callers reject them with the point index).
pub(crate) fn parse_f64(token: &[u8], origin: &Origin, what: &str) -> Result<f64> {
    std::str::from_utf8(token).ok().and_then(|s| s.parse::<f64>().ok()).ok_or_else(|| {
        GeometryError::parse(origin, format!("non-numeric token '{}' for {what}", show(token)))
    })
}

/// Parses a (possibly negative) integer token; `what` names the value in the error.
pub(crate) fn parse_i64(token: &[u8], origin: &Origin, what: &str) -> Result<i64> {
    std::str::from_utf8(token).ok().and_then(|s| s.parse::<i64>().ok()).ok_or_else(|| {
        GeometryError::parse(origin, format!("non-integer token '{}' for {what}", show(token)))
    })
}

/// Rejects a point with a NaN or infinite coordinate, naming its index.
pub(crate) fn check_point(origin: &Origin, index: usize, p: [f64; 3]) -> Result<()> {
    if p.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(GeometryError::parse(
            origin,
            format!(
                "point {index} has a non-finite (NaN or infinite) coordinate ({}, {}, {})",
                p[0], p[1], p[2]
            ),
        ))
    }
}

/// Rejects a normal that is non-finite or zero-length, naming its point index.
pub(crate) fn check_normal(origin: &Origin, index: usize, n: [f64; 3]) -> Result<()> {
    if !n.iter().all(|v| v.is_finite()) {
        return Err(GeometryError::parse(
            origin,
            format!("normal of point {index} is non-finite (NaN or infinite) ({}, {}, {})", n[0], n[1], n[2]),
        ));
    }
    let norm2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
    if norm2.sqrt() < 1e-12 {
        return Err(GeometryError::parse(
            origin,
            format!(
                "normal of point {index} is zero-length ({}, {}, {}); normals must be non-zero",
                n[0], n[1], n[2]
            ),
        ));
    }
    Ok(())
}

/// Capacity to reserve for `declared` records when at least `min_bytes` bytes
/// each must follow in `remaining` bytes: never more than the data can hold.
pub(crate) fn bounded_capacity(declared: usize, remaining: usize, min_bytes: usize) -> usize {
    declared.min(remaining / min_bytes.max(1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_handle_crlf_and_number_from_one() {
        let lines: Vec<_> = Lines::new(b"a\r\nb\n\nc", 1).collect();
        assert_eq!(lines, vec![(1, &b"a"[..]), (2, &b"b"[..]), (3, &b""[..]), (4, &b"c"[..])]);
    }

    #[test]
    fn fields_split_on_commas_or_whitespace() {
        assert_eq!(fields(b"1, 2,3"), vec![&b"1"[..], b"2", b"3"]);
        assert_eq!(fields(b" 1 \t2  3 "), vec![&b"1"[..], b"2", b"3"]);
        assert_eq!(fields(b"1,,3"), vec![&b"1"[..], b"", b"3"]);
    }

    #[test]
    fn numbers_and_checks_report_problems() {
        let o = Origin::file("f").at_line(3);
        assert_eq!(parse_f64(b"-1.5e2", &o, "x").unwrap(), -150.0);
        let e = parse_f64(b"abc", &o, "x").unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("non-numeric token 'abc'"), "{e}");
        assert!(check_point(&o, 7, [0.0, f64::NAN, 0.0]).unwrap_err().to_string().contains("point 7"));
        assert!(check_normal(&o, 2, [0.0; 3]).unwrap_err().to_string().contains("zero-length"));
        assert_eq!(bounded_capacity(usize::MAX, 100, 12), 8);
    }
}
