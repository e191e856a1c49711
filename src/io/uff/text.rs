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
    memchr::memchr(needle, hay)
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
///
/// Data lines hold millions of these, so the common case is decoded directly: mantissa digits
/// into an integer, then one exact scaling. That is exact only in the classic fast-path range
/// (mantissa below 2^53, power of ten at most 22 either way, where both operands are exact
/// doubles and IEEE multiplication or division rounds once); everything else goes through
/// the standard parser, so the result is always the correctly rounded value `str::parse` gives.
#[inline]
pub(crate) fn parse_real(field: &[u8]) -> Option<f64> {
    if let Some(v) = e_format(field) {
        return Some(v);
    }
    match fast_real(field) {
        Fast::Value(v) => Some(v),
        Fast::Invalid => None,
        Fast::Slow => parse_real_std(field),
    }
}

/// [`parse_real`] for data values: `None` also for infinities (an out-of-range exponent). The
/// fast paths only give finite values, so only the standard parser's results are checked and
/// the common path does not wait for the value before going on.
#[inline]
pub(crate) fn parse_finite(field: &[u8]) -> Option<f64> {
    if let Some(v) = e_format(field) {
        return Some(v);
    }
    match fast_real(field) {
        Fast::Value(v) => Some(v),
        Fast::Invalid => None,
        Fast::Slow => parse_real_std(field).filter(|v| v.is_finite()),
    }
}

enum Fast {
    Value(f64),
    /// Certainly not a number `parse_real_std` accepts.
    Invalid,
    /// Possibly a number, outside the exact range: ask the standard parser.
    Slow,
}

/// Exact powers of ten as doubles (10^22 is the largest with an exact f64).
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

const ONES: u64 = 0x0101_0101_0101_0101;

/// 2^52: doubles from it up to 2^53 step by exactly 1.
const TWO_POW_52: f64 = 4_503_599_627_370_496.0;

/// The value of up to eight digits held one per byte, the most significant in the lowest byte
/// (zero bytes below the digits are leading zeros): pairs, then quads, then the eight.
#[inline]
fn swar8(mut v: u64) -> u64 {
    v = (v.wrapping_mul(10) + (v >> 8)) & 0x00FF_00FF_00FF_00FF;
    v = (v.wrapping_mul(100) + (v >> 16)) & 0x0000_FFFF_0000_FFFF;
    (v.wrapping_mul(10000) + (v >> 32)) & 0xFFFF_FFFF
}

/// The layout single-precision data lines use, `[blanks][sign]d.ddddd(E|D)(+|-)dd` with 1 to 6
/// fraction digits (E13.5, E13.6), checked at fixed positions from the field's end instead of
/// character by character; `None` for anything else. The mantissa is below 10^7, so with the
/// power of ten in -22..=22 one IEEE operation gives the correctly rounded value.
#[inline(always)]
fn e_format(f: &[u8]) -> Option<f64> {
    let n = f.len();
    if !(12..=64).contains(&n) {
        return None;
    }
    let e = u32::from_le_bytes(f[n - 4..].try_into().ok()?);
    let letter = (e as u8) | 0x20;
    let exp_sign = (e >> 8) as u8;
    let d1 = ((e >> 16) as u8).wrapping_sub(b'0');
    let d2 = ((e >> 24) as u8).wrapping_sub(b'0');
    if !matches!(letter, b'e' | b'd') || !matches!(exp_sign, b'+' | b'-') || d1 > 9 || d2 > 9 {
        return None;
    }
    // The eight bytes before the exponent hold the point, the fraction and the integer digit.
    let c = u64::from_le_bytes(f[n - 12..n - 4].try_into().ok()?);
    // Zero bytes of `dot` are '.'; the lowest one is found exactly (borrows only go upwards).
    let dot = c ^ (b'.' as u64 * ONES);
    let zero = dot.wrapping_sub(ONES) & !dot & (0x80 * ONES);
    let k = (zero.trailing_zeros() / 8) as usize; // 8 when there is none
    let p = 7usize.wrapping_sub(k);
    if !(1..=6).contains(&p) {
        return None;
    }
    // Non-zero bytes of `bad` are not digits: high nibble 3 and low nibble at most 9, tested
    // without carries between bytes.
    let lo = c & (0x0F * ONES);
    let bad = ((c & (0xF0 * ONES)) ^ (0x30 * ONES)) | ((lo + 0x06 * ONES) & (0x10 * ONES));
    let frac_mask = !0u64 << (8 * (8 - p));
    let int_shift = 8 * (6 - p);
    if bad & (frac_mask | (0xFF << int_shift)) != 0 {
        return None;
    }
    let m = ((lo >> int_shift) & 0xF) * POW10_U64[p] + swar8(lo & frac_mask);
    // Before the integer digit: a sign right next to it or not, and blanks.
    let pre = n - 6 - p;
    let s = if pre > 0 { f[pre - 1] } else { b' ' };
    let negative = s == b'-';
    let blanks = pre - usize::from(negative || s == b'+');
    // Branch-free for the usual one or two blanks (their count follows the sign).
    if blanks <= 8 {
        let head = u64::from_le_bytes(f[..8].try_into().ok()?) ^ (b' ' as u64 * ONES);
        let mask = if blanks == 8 {
            !0
        } else {
            (1u64 << (8 * blanks)) - 1
        };
        if head & mask != 0 {
            return None;
        }
    } else if !f[..blanks].iter().all(|&b| b == b' ') {
        return None;
    }
    let e = i32::from(d1 * 10 + d2);
    let e = if exp_sign == b'-' { -e } else { e };
    let scale = e - p as i32;
    if !(-22..=22).contains(&scale) {
        return None;
    }
    // Below 10^7 < 2^52: placed in the mantissa of 2^52 and 2^52 taken off, which is exact.
    // Not `m as f64`: its instruction (cvtsi2sd) also reads the register it writes, which holds
    // the previous field's quotient, so every field waited for the last one's division.
    let x = f64::from_bits(m | TWO_POW_52.to_bits()) - TWO_POW_52;
    let v = if scale >= 0 {
        x * POW10[scale as usize]
    } else {
        x / POW10[(-scale) as usize]
    };
    // The sign bit set without a branch (signs in data are random).
    Some(f64::from_bits(v.to_bits() | (u64::from(negative) << 63)))
}

/// The fixed-width decoder: `[blanks][sign]digits[.digits][(E|D)[sign]digits][blanks]` with at
/// least one and at most 19 mantissa digits (so the integer cannot overflow; leading zeros
/// count), in the exact range; anything else is `Slow` (or `Invalid` for a blank field), so
/// that the standard parser decides.
#[inline]
fn fast_real(f: &[u8]) -> Fast {
    let n = f.len();
    if n > 64 {
        return Fast::Slow;
    }
    let mut i = 0;
    while i < n && is_blank(f[i]) {
        i += 1;
    }
    if i == n {
        return Fast::Invalid;
    }
    let negative = f[i] == b'-';
    if negative || f[i] == b'+' {
        i += 1;
    }
    let mut m: u64 = 0;
    let start = i;
    digit_run(f, &mut i, &mut m);
    let mut digits = i - start;
    let mut scale: i32 = 0;
    if i < n && f[i] == b'.' {
        i += 1;
        let s1 = i;
        digit_run(f, &mut i, &mut m);
        digits += i - s1;
        scale = -((i - s1) as i32);
    }
    if digits == 0 || digits > 19 {
        return Fast::Slow;
    }
    if i < n && matches!(f[i], b'E' | b'e' | b'D' | b'd') {
        i += 1;
        let exp_negative = i < n && f[i] == b'-';
        if exp_negative || (i < n && f[i] == b'+') {
            i += 1;
        }
        let s2 = i;
        let mut e: i32 = 0;
        while i < n {
            let d = f[i].wrapping_sub(b'0');
            if d > 9 {
                break;
            }
            e = e * 10 + i32::from(d);
            i += 1;
            // Past four exponent digits the value is outside the fast range anyway.
            if i - s2 > 4 {
                return Fast::Slow;
            }
        }
        if i == s2 {
            return Fast::Slow;
        }
        scale += if exp_negative { -e } else { e };
    }
    while i < n && is_blank(f[i]) {
        i += 1;
    }
    if i != n {
        return Fast::Slow;
    }
    let v = if m == 0 {
        0.0
    } else {
        // Trailing zeros of the mantissa (`1.0000000000000000D+00`) move into the exponent.
        while m > (1 << 53) && m.is_multiple_of(10) {
            m /= 10;
            scale += 1;
        }
        if m > (1 << 53) || !(-22..=22).contains(&scale) {
            return Fast::Slow;
        }
        let x = m as f64;
        if scale >= 0 {
            x * POW10[scale as usize]
        } else {
            x / POW10[(-scale) as usize]
        }
    };
    Fast::Value(if negative { -v } else { v })
}

/// Six E13.5 fields make a full single-precision data line (what pyuff, modalkit and most
/// writers emit).
pub(crate) const E13_5_LINE: usize = 78;

/// A whole data line of six E13.5 fields (`  d.dddddE+dd` or ` -d.dddddE-dd`), decoded with
/// one validity branch for the line instead of one per field; `None` for anything else, which
/// the caller hands to the general field loop. Each value is the same IEEE operation as in
/// [`e_format`], so the bits are the same.
///
/// Why: per field the general loop spends more instructions on bookkeeping (widths, bounds,
/// the `Option`) than on the digits, and fewer instructions per field let more fields'
/// divisions overlap.
#[inline]
pub(crate) fn e13_5_line(line: &[u8]) -> Option<[f64; 6]> {
    let line: &[u8; E13_5_LINE] = line.try_into().ok()?;
    let mut out = [0.0; 6];
    let mut bad = 0u64;
    for (k, v) in out.iter_mut().enumerate() {
        let f: &[u8; 13] = line[13 * k..13 * k + 13].try_into().ok()?;
        let (x, b) = e13_5(f);
        *v = x;
        bad |= b;
    }
    (bad == 0).then_some(out)
}

/// One E13.5 field: the value and a non-zero word when the field is not in that exact layout
/// (the value is then meaningless).
#[inline(always)]
fn e13_5(f: &[u8; 13]) -> (f64, u64) {
    // Bytes 1..9: sign or blank, the integer digit, '.', five fraction digits.
    let c = u64::from_le_bytes([f[1], f[2], f[3], f[4], f[5], f[6], f[7], f[8]]);
    let lo = c & (0x0F * ONES);
    // Non-zero bytes are not digits (the test of e_format, without carries between bytes).
    let not_digit = ((c & (0xF0 * ONES)) ^ (0x30 * ONES)) | ((lo + 0x06 * ONES) & (0x10 * ONES));
    const DIGITS: u64 = 0xFFFF_FFFF_FF00_FF00;
    let sign = f[1];
    let negative = sign == b'-';
    let mut bad = not_digit & DIGITS;
    bad |= u64::from(f[0] != b' ') | u64::from(f[3] != b'.');
    bad |= u64::from(!(negative || sign == b' ' || sign == b'+'));
    let letter = f[9] | 0x20;
    bad |= u64::from(letter != b'e' && letter != b'd');
    let exp_sign = f[10];
    bad |= u64::from(exp_sign != b'+' && exp_sign != b'-');
    let d1 = f[11].wrapping_sub(b'0');
    let d2 = f[12].wrapping_sub(b'0');
    bad |= u64::from(d1 > 9 || d2 > 9);
    // The integer digit moved next to the fraction: digits d0..d5 in bytes 2..7, leading
    // zeros below, as swar8 reads them.
    let m = swar8((lo & 0xFFFF_FFFF_FF00_0000) | ((lo & 0xFF00) << 8));
    let e = i32::from(d1) * 10 + i32::from(d2);
    let scale = if exp_sign == b'-' { -e } else { e } - 5;
    bad |= u64::from(!(-22..=22).contains(&scale));
    let x = f64::from_bits(m | TWO_POW_52.to_bits()) - TWO_POW_52;
    let s = scale.unsigned_abs().min(22) as usize;
    let v = if scale >= 0 {
        x * POW10[s]
    } else {
        x / POW10[s]
    };
    (
        f64::from_bits(v.to_bits() | (u64::from(negative) << 63)),
        bad,
    )
}

/// 10^k for the eight-digit chunks.
const POW10_U64: [u64; 9] = [
    1, 10, 100, 1000, 10000, 100000, 1000000, 10000000, 100000000,
];

/// Appends the run of ASCII digits at `*i` to `m` (wrapping: the caller bounds the count),
/// eight bytes at a time where eight remain.
#[inline]
fn digit_run(f: &[u8], i: &mut usize, m: &mut u64) {
    while *i + 8 <= f.len() {
        let chunk = u64::from_le_bytes(f[*i..*i + 8].try_into().unwrap());
        let x = chunk.wrapping_sub(0x3030_3030_3030_3030);
        // High bit of a byte: below '0' (borrow) or above '9' (the add carries into it). A
        // borrow only disturbs later bytes, so the first non-digit is found exactly.
        let non = (x | x.wrapping_add(0x7676_7676_7676_7676)) & 0x8080_8080_8080_8080;
        let len = (non.trailing_zeros() / 8) as usize;
        if len == 0 {
            return;
        }
        // The digits to the top bytes (zeros below them are leading zeros).
        let v = swar8(x << (8 * (8 - len)));
        *m = m.wrapping_mul(POW10_U64[len]).wrapping_add(v);
        *i += len;
        if len < 8 {
            return;
        }
    }
    while *i < f.len() {
        let d = f[*i].wrapping_sub(b'0');
        if d > 9 {
            return;
        }
        *m = m.wrapping_mul(10).wrapping_add(u64::from(d));
        *i += 1;
    }
}
#[inline]
fn is_blank(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r')
}

/// The reference decoder: Fortran `D` exponents mapped to `E`, then `str::parse`.
pub(crate) fn parse_real_std(field: &[u8]) -> Option<f64> {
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

    fn bits(v: Option<f64>) -> Option<u64> {
        v.map(f64::to_bits)
    }

    fn finite_std(s: &[u8]) -> Option<f64> {
        parse_real_std(s).filter(|v| v.is_finite())
    }

    /// Edge cases of the grammar and of the exact range, against the standard parser.
    #[test]
    fn fast_decoder_edges_equal_std() {
        let cases: &[&[u8]] = &[
            b" 0.00000E+00",
            b"-0.00000E+00",
            b"-0",
            b"+0.0",
            b"1.",
            b".5",
            b"-.5",
            b"+.5E1",
            b".",
            b"-",
            b"+",
            b"E5",
            b"1E",
            b"1E+",
            b"1E-",
            b"1.e5",
            b"1.E-5",
            b"1e5",
            b"1d5",
            b"1D-05",
            b"1.5D+02",
            b" 1.52588E-05",
            b"1.0000000000000000D+00",
            b"2.7314999999999998D+02",
            b"9007199254740993",
            b"9007199254740992",
            b"12345678901234567890",
            b"1234567890123456789",
            b"0.1234567890123456789012",
            b"00000000000000000000000001.5",
            b"1E22",
            b"1E23",
            b"1E-22",
            b"1E-23",
            b"4.9406564584124654E-324",
            b"2.2250738585072014E-308",
            b"1.7976931348623157E+308",
            b"1E309",
            b"1E-400",
            b"1E0005",
            b"1E00005",
            b"1E99999999999",
            b"--1",
            b"+-1",
            b"1-",
            b"1.2.3",
            b"1E5.0",
            b"1 E5",
            b"1E 5",
            b"\t1.5\t",
            b"1.5\r",
            b"inf",
            b"nan",
            b"infinity",
            b"0x10",
            b"1_0",
            b"\xb51",
            b"",
            b"   ",
            b"1,5",
            b"1e+-5",
            b"-1.475530E-02",
            b"123456789012345678E-5",
            b"9999999999999999999E22",
            b"0.000000000000000000000000001",
        ];
        for c in cases {
            assert_eq!(
                bits(parse_real(c)),
                bits(parse_real_std(c)),
                "{:?}",
                String::from_utf8_lossy(c)
            );
            assert_eq!(bits(parse_finite(c)), bits(finite_std(c)));
        }
    }

    /// A Fortran-style field `[sign]d.dddE+xx` (or `D`, or a bare integer/decimal) padded
    /// to `width`, from parts.
    fn fortran_field(
        neg: bool,
        mant: &str,
        point: usize,
        exp: i32,
        letter: u8,
        width: usize,
    ) -> Vec<u8> {
        let mut t = String::new();
        if neg {
            t.push('-');
        }
        let p = point.min(mant.len());
        t.push_str(&mant[..p]);
        t.push('.');
        t.push_str(&mant[p..]);
        if letter != b' ' {
            t.push(letter as char);
            t.push_str(&format!("{exp:+03}"));
        }
        let mut out = vec![b' '; width.saturating_sub(t.len())];
        out.extend_from_slice(t.as_bytes());
        out
    }

    /// The fields real writers print take the fast path (the tests above would pass with a
    /// decoder that always falls back).
    #[test]
    fn common_fields_are_decoded_directly() {
        for c in [
            &b" 1.52588E-05"[..],
            b"-1.475530E-02",
            b"  -1.234567890123E+00",
            b" 3.12500D-04",
            b"   1.0000000000000000D+00",
            b"         0",
            b"   -2.5",
        ] {
            assert!(matches!(fast_real(c), Fast::Value(_)), "{c:?}");
        }
        assert!(matches!(fast_real(b"2.7314999999999998D+02"), Fast::Slow));
        for c in [
            &b" 1.52588E-05"[..],
            b"-1.475530E-02",
            b" -9.99999d+22",
            b"1.234567E+00",
        ] {
            assert_eq!(e_format(c), parse_real_std(c), "{c:?}");
            assert!(e_format(c).is_some(), "{c:?}");
        }
        for c in [
            &b"  1.52588E-5 "[..],
            b" 1.5.588E-05",
            b"x1.52588E-05",
            b"  .152588E-05",
        ] {
            assert!(e_format(c).is_none(), "{c:?}");
        }
        assert!(matches!(fast_real(b"   "), Fast::Invalid));
    }

    mod prop {
        use super::super::*;
        use super::{bits, finite_std, fortran_field};
        use proptest::prelude::*;

        proptest! {
            #![proptest_config(ProptestConfig::with_cases(4000))]

            /// Every finite double printed as E13.5, E20.12 and E25.17 (17 significant
            /// digits: the fallback) reads back as the standard parser reads it.
            #[test]
            fn printed_doubles(x in any::<f64>().prop_filter("finite", |x| x.is_finite())) {
                for (digits, width) in [(6usize, 13usize), (13, 20), (17, 25)] {
                    let s = format!("{:.*E}", digits - 1, x);
                    let (m, e) = s.split_once('E').unwrap();
                    let e: i32 = e.parse().unwrap();
                    let f = format!("{m}E{e:+03}");
                    let mut field = vec![b' '; width.saturating_sub(f.len())];
                    field.extend_from_slice(f.as_bytes());
                    prop_assert_eq!(bits(parse_real(&field)), bits(parse_real_std(&field)));
                prop_assert_eq!(bits(parse_finite(&field)), bits(finite_std(&field)));
                    let d: Vec<u8> = field.iter().map(|&b| if b == b'E' { b'D' } else { b }).collect();
                    prop_assert_eq!(bits(parse_real(&d)), bits(parse_real_std(&d)));
                }
            }

            /// Random mantissas of 1..=25 digits with the point anywhere, exponents across the
            /// whole range (subnormal, overflow), E/D/no exponent, signs, blanks.
            #[test]
            fn random_fields(
                neg in any::<bool>(),
                mant in "[0-9]{1,25}",
                point in 0usize..26,
                exp in -340i32..340,
                letter in prop::sample::select(vec![b'E', b'e', b'D', b'd', b' ']),
                width in 0usize..30,
            ) {
                let field = fortran_field(neg, &mant, point, exp, letter, width);
                prop_assert_eq!(bits(parse_real(&field)), bits(parse_real_std(&field)));
                prop_assert_eq!(bits(parse_finite(&field)), bits(finite_std(&field)));
            }

            /// E13.5/E13.6-shaped fields with one or two bytes replaced: the fixed-position
            /// decoder rejects or reads them exactly as the standard parser does.
            #[test]
            fn mutated_e_format(
                x in -1e30f64..1e30,
                six in any::<bool>(),
                edits in proptest::collection::vec((0usize..13, prop::sample::select(
                    b"0123456789+-.eEdD \tx".to_vec())), 0..3),
            ) {
                let s = if six { format!("{x:.6E}") } else { format!("{x:.5E}") };
                let (m, e) = s.split_once('E').unwrap();
                let e: i32 = e.parse().unwrap();
                let f = format!("{m}E{e:+03}");
                let mut field = vec![b' '; 13usize.saturating_sub(f.len())];
                field.extend_from_slice(f.as_bytes());
                for (at, b) in edits {
                    if let Some(c) = field.get_mut(at) {
                        *c = b;
                    }
                }
                prop_assert_eq!(bits(parse_real(&field)), bits(parse_real_std(&field)));
                prop_assert_eq!(bits(parse_finite(&field)), bits(finite_std(&field)));
            }

            /// Lines of six E13.5 fields, some with bytes replaced: the whole-line decoder
            /// either declines or gives exactly the standard parser's six values, and it
            /// never declines an unmutated line whose exponents are in its range.
            #[test]
            fn e13_5_lines(
                xs in proptest::collection::vec(-1e20f64..1e20, 6),
                edits in proptest::collection::vec((0usize..E13_5_LINE, prop::sample::select(
                    b"0123456789+-.eEdD \tx".to_vec())), 0..3),
            ) {
                let mut line = Vec::new();
                for x in &xs {
                    let s = format!("{x:.5E}");
                    let (m, e) = s.split_once('E').unwrap();
                    let e: i32 = e.parse().unwrap();
                    let f = format!("{m}E{e:+03}");
                    line.extend(std::iter::repeat_n(b' ', 13 - f.len()));
                    line.extend_from_slice(f.as_bytes());
                }
                let clean = edits.is_empty();
                for (at, b) in edits {
                    line[at] = b;
                }
                let got = e13_5_line(&line);
                if clean {
                    let in_range = xs.iter().all(|x| *x == 0.0 || (1e-17..1e17).contains(&x.abs()));
                    prop_assert!(got.is_some() || !in_range, "{:?}", String::from_utf8_lossy(&line));
                }
                if let Some(six) = got {
                    for (k, v) in six.iter().enumerate() {
                        let want = parse_real_std(&line[13 * k..13 * k + 13]);
                        prop_assert_eq!(Some(v.to_bits()), bits(want));
                    }
                }
            }

            /// Random strings over the bytes numbers are made of (and a few they are not):
            /// the fast decoder accepts and rejects exactly what the standard parser does.
            #[test]
            fn random_strings(s in proptest::collection::vec(
                prop::sample::select(b"0123456789+-.eEdD \t\rx".to_vec()), 0..30)) {
                prop_assert_eq!(bits(parse_real(&s)), bits(parse_real_std(&s)));
                prop_assert_eq!(bits(parse_finite(&s)), bits(finite_std(&s)));
            }
        }
    }
}
