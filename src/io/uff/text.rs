//! Lines and fixed-width fields of UFF text: CRLF or LF, Fortran `D` exponents, values that run
//! together, short lines, bytes that are not UTF-8.

/// One line of the file: its bytes without the line end, its 1-based number and the byte
/// offset where it starts.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Line<'a> {
    pub text: &'a [u8],
    pub number: u64,
    pub offset: usize,
}

/// Walks a byte buffer line by line, or (for 58b) by a count of bytes.
pub(crate) struct Cursor<'a> {
    pub bytes: &'a [u8],
    pub pos: usize,
    /// Number of the next line.
    pub line: u64,
}

impl<'a> Cursor<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        Cursor {
            bytes,
            pos: 0,
            line: 1,
        }
    }

    pub fn at_end(&self) -> bool {
        self.pos >= self.bytes.len()
    }

    /// The next line (without `\n` or `\r\n`), or `None` at the end.
    pub fn next_line(&mut self) -> Option<Line<'a>> {
        if self.at_end() {
            return None;
        }
        let rest = &self.bytes[self.pos..];
        let (len, advance) = match memchr(b'\n', rest) {
            Some(i) => (i, i + 1),
            None => (rest.len(), rest.len()),
        };
        let mut text = &rest[..len];
        if let Some(stripped) = text.strip_suffix(b"\r") {
            text = stripped;
        }
        let line = Line {
            text,
            number: self.line,
            offset: self.pos,
        };
        self.pos += advance;
        self.line += 1;
        Some(line)
    }

    /// Takes `n` raw bytes (binary data); `None` when fewer remain. Line numbers advance by
    /// the line feeds inside, so later messages still name the right line.
    pub fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let end = self.pos.checked_add(n)?;
        if end > self.bytes.len() {
            return None;
        }
        let out = &self.bytes[self.pos..end];
        self.line += out.iter().filter(|&&b| b == b'\n').count() as u64;
        self.pos = end;
        Some(out)
    }
}

fn memchr(needle: u8, hay: &[u8]) -> Option<usize> {
    hay.iter().position(|&b| b == needle)
}

/// Whether a line is a dataset delimiter: `-1` right-justified in the first 6 columns, with
/// anything after it blank (some writers pad to 80 columns).
pub(crate) fn is_delimiter(text: &[u8]) -> bool {
    trim(text) == b"-1"
}

/// The line with ASCII blanks removed from both ends.
pub(crate) fn trim(mut s: &[u8]) -> &[u8] {
    while let [b' ' | b'\t' | b'\r', rest @ ..] = s {
        s = rest;
    }
    while let [rest @ .., b' ' | b'\t' | b'\r'] = s {
        s = rest;
    }
    s
}

/// Text of an ID or label field: UTF-8 where it is, else each byte as Latin-1 (real files hold
/// `°`, `µ` and umlauts in whatever code page the writer used), trimmed.
pub(crate) fn text(s: &[u8]) -> String {
    let s = trim(s);
    match std::str::from_utf8(s) {
        Ok(t) => t.to_string(),
        Err(_) => s.iter().map(|&b| b as char).collect(),
    }
}

/// Fixed-width fields: `widths` consecutive slices of the line (short lines give short or
/// empty fields, as Fortran reads them).
pub(crate) fn fields<'a>(line: &'a [u8], widths: &[usize]) -> Vec<(&'a [u8], usize)> {
    let mut out = Vec::with_capacity(widths.len());
    let mut start = 0usize;
    for &w in widths {
        let a = start.min(line.len());
        let b = (start + w).min(line.len());
        out.push((&line[a..b], start + 1));
        start += w;
    }
    out
}

/// A real number in Fortran notation: `E` or `D` exponent, any case; blanks around it.
pub(crate) fn parse_real(field: &[u8]) -> Option<f64> {
    let f = trim(field);
    if f.is_empty() || f.len() > 64 {
        return None;
    }
    // `inf`/`nan` spelled out parse in Rust but are no UFF numbers.
    if f.iter()
        .any(|b| b.is_ascii_alphabetic() && !matches!(b, b'e' | b'E' | b'd' | b'D'))
    {
        return None;
    }
    let v = if f.iter().any(|&b| b == b'D' || b == b'd') {
        let mut buf = [0u8; 64];
        for (o, &b) in buf.iter_mut().zip(f) {
            *o = if b == b'D' || b == b'd' { b'E' } else { b };
        }
        std::str::from_utf8(&buf[..f.len()])
            .ok()?
            .parse::<f64>()
            .ok()?
    } else {
        std::str::from_utf8(f).ok()?.parse::<f64>().ok()?
    };
    Some(v)
}

/// An integer field (blank is `None`).
pub(crate) fn parse_int(field: &[u8]) -> Option<i64> {
    let f = trim(field);
    if f.is_empty() {
        return None;
    }
    std::str::from_utf8(f).ok()?.parse::<i64>().ok()
}

/// Whitespace-separated tokens of a line (for records written free-format).
pub(crate) fn tokens(line: &[u8]) -> impl Iterator<Item = &[u8]> {
    line.split(|b| b.is_ascii_whitespace())
        .filter(|t| !t.is_empty())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fortran_numbers() {
        assert_eq!(parse_real(b" 1.5D+02"), Some(150.0));
        assert_eq!(parse_real(b"-2.5d-1 "), Some(-0.25));
        assert_eq!(parse_real(b"  3.0E0"), Some(3.0));
        assert_eq!(parse_real(b"   "), None);
        assert_eq!(parse_real(b"inf"), None);
        assert_eq!(parse_real(b"nan"), None);
        assert_eq!(parse_int(b"   42"), Some(42));
        assert_eq!(parse_int(b" 4 2"), None);
    }

    #[test]
    fn fixed_fields_run_together_and_short() {
        // 13-character values fill their E13.5-wide fields with no blank between them.
        let f = fields(b"-1.475530E-02-1.729570E-02 3.0", &[13, 13, 13, 13]);
        assert_eq!(parse_real(f[0].0), Some(-1.47553e-2));
        assert_eq!(parse_real(f[1].0), Some(-1.72957e-2));
        assert_eq!(parse_real(f[2].0), Some(3.0));
        assert!(f[3].0.is_empty());
        assert_eq!(f[1].1, 14);
    }

    #[test]
    fn lines_crlf_and_latin1() {
        let mut c = Cursor::new(b"a\r\nb\n\xb5m\n");
        assert_eq!(c.next_line().unwrap().text, b"a");
        assert_eq!(c.next_line().unwrap().text, b"b");
        let l = c.next_line().unwrap();
        assert_eq!(text(l.text), "\u{b5}m");
        assert_eq!(l.number, 3);
        assert!(c.next_line().is_none());
    }
}
