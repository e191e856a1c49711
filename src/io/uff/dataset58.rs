//! Dataset 58 (ASCII) and 58b (binary): the 11 header records and the data.

use num_complex::Complex64;

use super::text::{self, Cursor, Line, fields, parse_int, parse_real};
use super::{AxisInfo, DsCtx, Function, FunctionDof, Ordinate, prealloc};
use crate::Warning;
use crate::io::IoError;

/// The header records, before the data.
struct Head {
    f: Function,
    /// Points promised by record 7.
    num_pts: usize,
}

impl Head {
    fn complex(&self) -> bool {
        matches!(self.f.ordinate_type, 5 | 6)
    }

    /// Values stored per point: ordinate (1 real, 2 complex) plus the abscissa when uneven.
    fn values_per_point(&self) -> usize {
        (if self.complex() { 2 } else { 1 }) + usize::from(!self.f.even)
    }
}

fn int_field(ds: &DsCtx, line: &Line, f: (&[u8], usize), what: &str) -> Result<i64, IoError> {
    if text::trim(f.0).is_empty() {
        return Ok(0);
    }
    parse_int(f.0).ok_or_else(|| ds.field(line, f.1, what, f.0))
}

fn real_field(ds: &DsCtx, line: &Line, f: (&[u8], usize), what: &str) -> Result<f64, IoError> {
    if text::trim(f.0).is_empty() {
        return Ok(0.0);
    }
    parse_real(f.0)
        .filter(|v| v.is_finite())
        .ok_or_else(|| ds.field(line, f.1, what, f.0))
}

/// Half a unit in the last printed digit of a number field (`1.52588E-05` -> 5e-11).
fn resolution(field: &[u8]) -> f64 {
    let t = text::trim(field);
    let (mant, exp) = match t
        .iter()
        .position(|b| matches!(b, b'E' | b'e' | b'D' | b'd'))
    {
        Some(i) => (&t[..i], parse_int(&t[i + 1..]).unwrap_or(0)),
        None => (t, 0),
    };
    let decimals = mant
        .iter()
        .position(|&b| b == b'.')
        .map_or(0, |p| mant.len() - p - 1) as i32;
    0.5 * 10f64.powi(exp.clamp(-300, 300) as i32 - decimals)
}

fn read_head(ds: &DsCtx, recs: &[Line]) -> Result<Head, IoError> {
    debug_assert!(recs.len() >= 11);
    let id = std::array::from_fn(|i| text::text(recs[i].text));
    // Record 6: (2(I5,I10),2(1X,10A1,I10,I4))
    let r6 = &recs[5];
    let f6 = fields(r6.text, &[5, 10, 5, 10, 11, 10, 4, 11, 10, 4]);
    let function_type =
        parse_int(f6[0].0).ok_or_else(|| ds.field(r6, 1, "record 6, function type", f6[0].0))?;
    let dof = |e: usize| -> Result<FunctionDof, IoError> {
        Ok(FunctionDof {
            entity: text::text(f6[e].0),
            node: int_field(ds, r6, f6[e + 1], "record 6, node")?,
            direction: int_field(ds, r6, f6[e + 2], "record 6, direction")?,
        })
    };
    let response = dof(4)?;
    let reference = dof(7)?;
    // Record 7: (3I10,3E13.5); free-format writers are accepted when the fixed fields fail.
    let r7 = &recs[6];
    let mut f7: Vec<(&[u8], usize)> = fields(r7.text, &[10, 10, 10, 13, 13, 13]);
    let fixed_ok = f7[..3].iter().all(|f| parse_int(f.0).is_some())
        && f7[3..]
            .iter()
            .all(|f| text::trim(f.0).is_empty() || parse_real(f.0).is_some());
    if !fixed_ok {
        let toks: Vec<&[u8]> = text::tokens(r7.text).collect();
        let all_numbers = toks.len() >= 5
            && toks[..3].iter().all(|t| parse_int(t).is_some())
            && toks[3..].iter().all(|t| parse_real(t).is_some());
        if all_numbers {
            f7 = toks.iter().map(|t| (*t, 1)).collect();
            f7.resize(6, (&[], 1));
        }
    }
    let ordinate_type = int_field(ds, r7, f7[0], "record 7, ordinate data type")?;
    if !matches!(ordinate_type, 2 | 4 | 5 | 6) {
        return Err(ds.at(
            r7.number,
            format!(
                "record 7: ordinate data type {ordinate_type} is not 2 (real single), 4 (real double), 5 (complex single) or 6 (complex double)"
            ),
        ));
    }
    let num_pts = int_field(ds, r7, f7[1], "record 7, number of points")?;
    let Ok(num_pts) = usize::try_from(num_pts) else {
        return Err(ds.at(r7.number, format!("record 7: {num_pts} points")));
    };
    let even = int_field(ds, r7, f7[2], "record 7, abscissa spacing")? == 1;
    let abscissa_min = real_field(ds, r7, f7[3], "record 7, abscissa minimum")?;
    let abscissa_inc = real_field(ds, r7, f7[4], "record 7, abscissa increment")?;
    if even && abscissa_inc <= 0.0 {
        return Err(ds.at(
            r7.number,
            format!(
                "record 7, column {}: the abscissa increment is {abscissa_inc}; evenly spaced data needs a positive increment",
                f7[4].1
            ),
        ));
    }
    let z_value = real_field(ds, r7, f7[5], "record 7, z axis value")?;
    let axis = |r: &Line| -> Result<AxisInfo, IoError> {
        // (I10,3I5,2(1X,20A1))
        let f = fields(r.text, &[10, 5, 5, 5, 21, 21]);
        Ok(AxisInfo {
            data_type: int_field(ds, r, f[0], "specific data type")?,
            length_exp: int_field(ds, r, f[1], "length unit exponent")?,
            force_exp: int_field(ds, r, f[2], "force unit exponent")?,
            temperature_exp: int_field(ds, r, f[3], "temperature unit exponent")?,
            label: text::text(f[4].0),
            unit: text::text(f[5].0),
        })
    };
    Ok(Head {
        num_pts,
        f: Function {
            id,
            function_type,
            function_id: int_field(ds, r6, f6[1], "record 6, function id")?,
            version: int_field(ds, r6, f6[2], "record 6, version")?,
            load_case: int_field(ds, r6, f6[3], "record 6, load case")?,
            response,
            reference,
            ordinate_type,
            even,
            abscissa_min,
            abscissa_inc,
            abscissa_inc_resolution: resolution(f7[4].0),
            z_value,
            abscissa: axis(&recs[7])?,
            ordinate: axis(&recs[8])?,
            denominator: axis(&recs[9])?,
            z_axis: axis(&recs[10])?,
            x: None,
            values: Ordinate::Real(Vec::new()),
        },
    })
}

/// Splits the flat value list into abscissa and ordinate.
fn finish(mut head: Head, values: Vec<f64>) -> Function {
    let complex = head.complex();
    let per = head.values_per_point();
    let n = values.len() / per;
    if head.f.even {
        head.f.values = if complex {
            Ordinate::Complex(
                values
                    .chunks_exact(2)
                    .map(|c| Complex64::new(c[0], c[1]))
                    .collect(),
            )
        } else {
            Ordinate::Real(values)
        };
    } else {
        let mut x = Vec::with_capacity(n);
        if complex {
            let mut y = Vec::with_capacity(n);
            for c in values.chunks_exact(3) {
                x.push(c[0]);
                y.push(Complex64::new(c[1], c[2]));
            }
            head.f.values = Ordinate::Complex(y);
        } else {
            let mut y = Vec::with_capacity(n);
            for c in values.chunks_exact(2) {
                x.push(c[0]);
                y.push(c[1]);
            }
            head.f.values = Ordinate::Real(y);
        }
        head.f.abscissa_min = x.first().copied().unwrap_or(0.0);
        head.f.x = Some(x);
    }
    head.f
}

/// ASCII widths of the values, cycling: 6E13.5 for single precision; 4E20.12 for double
/// (even); 2(E13.5,E20.12) real and (E13.5,2E20.12) complex double with uneven abscissa.
fn widths(head: &Head) -> &'static [usize] {
    match (head.f.single_precision(), head.f.even, head.complex()) {
        (true, _, _) => &[13],
        (false, true, _) => &[20],
        (false, false, false) => &[13, 20],
        (false, false, true) => &[13, 20, 20],
    }
}

/// How reading an ASCII dataset stopped short.
enum Stop {
    /// The file ended before the closing delimiter.
    Eof,
    /// An error while the dataset is still open (its delimiter not yet read).
    Open(IoError),
    /// An error found at the closing delimiter, which has been read.
    Closed(IoError),
}

/// Reads an ASCII 58 dataset from the line after its number line through its closing
/// delimiter, decoding the data lines as they come (a large dataset is never held as a list
/// of lines). The errors and their precedence are those of reading the dataset's lines first:
/// a dataset the file ends inside is reported as that, whatever else is wrong with it.
pub(crate) fn read_ascii(cur: &mut Cursor, ds: &DsCtx) -> Result<Function, IoError> {
    match read_ascii_lines(cur, ds) {
        Ok(f) => Ok(f),
        Err(Stop::Closed(e)) => Err(e),
        Err(Stop::Open(e)) if super::skip_past_delimiter(cur) => Err(e),
        Err(Stop::Open(_) | Stop::Eof) => Err(super::unterminated(cur, ds)),
    }
}

fn read_ascii_lines(cur: &mut Cursor, ds: &DsCtx) -> Result<Function, Stop> {
    let mut recs: Vec<Line> = Vec::with_capacity(11);
    while recs.len() < 11 {
        match cur.next_line() {
            None => return Err(Stop::Eof),
            Some(l) if text::is_delimiter(l.text) => {
                let at = recs.last().map_or(ds.start + 1, |l| l.number);
                return Err(Stop::Closed(ds.at(
                    at,
                    format!(
                        "only {} of the 11 header records before the closing `-1`",
                        recs.len()
                    ),
                )));
            }
            Some(l) => recs.push(l),
        }
    }
    let head = read_head(ds, &recs).map_err(Stop::Open)?;
    let want = head
        .num_pts
        .checked_mul(head.values_per_point())
        .ok_or_else(|| Stop::Open(ds.at(recs[6].number, "record 7: too many points")))?;
    let widths = widths(&head);
    let mut values: Vec<f64> = Vec::with_capacity(prealloc(want));
    let mut last = recs[10].number;
    loop {
        let Some(line) = cur.next_line() else {
            return Err(Stop::Eof);
        };
        if text::is_delimiter(line.text) {
            break;
        }
        last = line.number;
        let before = values.len();
        if values.len() >= want && !text::trim(line.text).is_empty() {
            return Err(Stop::Open(ds.at(
                line.number,
                format!(
                    "more data than the {} points record 7 promises (a missing `    -1` delimiter?)",
                    head.num_pts
                ),
            )));
        }
        // The usual full line of six single-precision values, decoded as one.
        if widths == [13]
            && values.len() + 6 <= want
            && let Some(six) = text::e13_5_line(line.text)
        {
            values.extend_from_slice(&six);
            continue;
        }
        if let Err(column) = fixed_values(line.text, widths, &mut values) {
            // Not the standard widths: accept blank-separated numbers (free-format writers).
            values.truncate(before);
            let mut ok = true;
            for t in text::tokens(line.text) {
                match parse_real(t) {
                    Some(v) if v.is_finite() => values.push(v),
                    _ => {
                        ok = false;
                        break;
                    }
                }
            }
            if !ok {
                values.truncate(before);
                let end = (column - 1 + widths[0]).min(line.text.len());
                return Err(Stop::Open(ds.field(
                    &line,
                    column,
                    "data value",
                    &line.text[column - 1..end],
                )));
            }
        }
        if values.len() > want {
            return Err(Stop::Open(ds.at(
                line.number,
                format!(
                    "more data than the {} points record 7 promises",
                    head.num_pts
                ),
            )));
        }
    }
    if values.len() < want {
        return Err(Stop::Closed(ds.at(
            last,
            format!(
                "truncated: {} of the {} values record 7 promises ({} points)",
                values.len(),
                want,
                head.num_pts
            ),
        )));
    }
    Ok(finish(head, values))
}

/// Parses one data line by fixed widths; `Err(column)` names the first field that is not a
/// number. Trailing blank fields (short last lines) end the line.
fn fixed_values(line: &[u8], widths: &[usize], out: &mut Vec<f64>) -> Result<(), usize> {
    let mut pos = 0;
    // Index of the next field's width (the cycle continues across lines); one division per
    // line, not per field.
    let mut k = out.len() % widths.len();
    while pos < line.len() {
        let w = widths[k];
        let end = (pos + w).min(line.len());
        let field = &line[pos..end];
        match text::parse_finite(field) {
            Some(v) => out.push(v),
            None => {
                if text::trim(&line[pos..]).is_empty() {
                    return Ok(());
                }
                return Err(pos + 1);
            }
        }
        pos = end;
        k += 1;
        if k == widths.len() {
            k = 0;
        }
    }
    Ok(())
}

/// Reads a 58b dataset from its number line on: the header fields, the ASCII records, the
/// bytes, the closing delimiter.
pub(crate) fn read_binary<'a>(
    cur: &mut Cursor<'a>,
    ds: &DsCtx,
    head_line: Line<'a>,
    warnings: &mut Vec<Warning>,
) -> Result<Option<super::DatasetData>, IoError> {
    // `    58b     1     2          11      889600     0     0           0           0`:
    // (I6,1A1,I6,I6,I12,I12,I6,I6,I12,I12): byte order, float format, ASCII lines, bytes.
    let t = head_line.text;
    let after_b = t
        .iter()
        .position(|b| matches!(b, b'b' | b'B'))
        .map_or(t.len(), |p| p + 1);
    let nums: Vec<Option<i64>> = text::tokens(&t[after_b..]).map(parse_int).collect();
    let get = |i: usize, what: &str| -> Result<i64, IoError> {
        nums.get(i).copied().flatten().ok_or_else(|| {
            ds.at(
                head_line.number,
                format!("the 58b line has no {what} (field {} after `58b`)", i + 1),
            )
        })
    };
    let byte_order = get(0, "byte order")?;
    let fp_format = get(1, "floating-point format")?;
    let ascii_lines = get(2, "count of ASCII lines")?;
    let n_bytes = get(3, "byte count")?;
    if !matches!(byte_order, 1 | 2) {
        return Err(ds.at(
            head_line.number,
            format!("58b byte order {byte_order} is not 1 (little endian) or 2 (big endian)"),
        ));
    }
    if fp_format != 2 {
        return Err(ds.at(
            head_line.number,
            format!(
                "58b floating-point format {fp_format} is not 2 (IEEE 754); modalkit reads IEEE floats only"
            ),
        ));
    }
    if !(11..=1000).contains(&ascii_lines) {
        return Err(ds.at(
            head_line.number,
            format!("58b header announces {ascii_lines} ASCII lines; the format has 11"),
        ));
    }
    let Ok(n_bytes) = usize::try_from(n_bytes) else {
        return Err(ds.at(head_line.number, format!("58b byte count {n_bytes}")));
    };
    let mut recs = Vec::with_capacity(11);
    for _ in 0..ascii_lines {
        match cur.next_line() {
            Some(l) if text::is_delimiter(l.text) => {
                return Err(ds.at(
                    l.number,
                    format!(
                        "the dataset closes after {} of its {ascii_lines} header lines",
                        recs.len()
                    ),
                ));
            }
            Some(l) => recs.push(l),
            None => {
                return Err(ds.at(
                    cur.line.saturating_sub(1),
                    "the file ends inside the 58b header records",
                ));
            }
        }
    }
    let head = read_head(ds, &recs[..11])?;
    let width = if head.f.single_precision() { 4 } else { 8 };
    let data_line = cur.line;
    let start = cur.pos;
    let len = cur.bytes.len();
    let expected = head
        .num_pts
        .checked_mul(head.values_per_point())
        .and_then(|v| v.checked_mul(width))
        .ok_or_else(|| ds.at(recs[6].number, "record 7: too many points"))?;
    let bytes = cur.bytes;
    let closes = |n: usize| closing_after(bytes, start, n);
    if start.saturating_add(n_bytes) > len {
        return Err(ds.at_byte(
            data_line,
            start,
            format!(
                "the 58b byte count {n_bytes} runs past the end of the file ({} bytes follow the header)",
                len - start
            ),
        ));
    }
    let used = if n_bytes == expected {
        n_bytes
    } else if n_bytes > expected && closes(n_bytes).is_some() {
        warnings.push(Warning::new(
            crate::io::codes::UFF_BYTE_COUNT,
            format!(
                "dataset 58b at line {}: the header says {n_bytes} data bytes but its {} points need {expected}; the first {expected} were read",
                ds.start, head.num_pts
            ),
        ));
        n_bytes
    } else if closes(expected).is_some() {
        warnings.push(Warning::new(
            crate::io::codes::UFF_BYTE_COUNT,
            format!(
                "dataset 58b at line {}: the header says {n_bytes} data bytes but its {} points need {expected} and the `-1` delimiter follows those; {expected} were read",
                ds.start, head.num_pts
            ),
        ));
        expected
    } else {
        return Err(ds.at_byte(
            data_line,
            start,
            format!(
                "the 58b byte count {n_bytes} does not match the {expected} bytes that {} points need",
                head.num_pts
            ),
        ));
    };
    if start + expected > len {
        return Err(ds.at_byte(
            data_line,
            start,
            format!(
                "truncated: {} points need {expected} bytes but only {} follow the header",
                head.num_pts,
                len - start
            ),
        ));
    }
    let data = &bytes[start..start + expected];
    let values = decode(data, width, byte_order == 2);
    let Some(end) = closes(used) else {
        return Err(ds.at_byte(
            data_line,
            start + used,
            format!("no closing `    -1` line after the {used} data bytes"),
        ));
    };
    // Keep the line count right for later messages.
    cur.take(end - start);
    Ok(Some(super::DatasetData::Function(Box::new(finish(
        head, values,
    )))))
}

/// The position after the delimiter that closes binary data of `n` bytes from `start`
/// (directly, or after a line end), if there is one.
fn closing_after(bytes: &[u8], start: usize, n: usize) -> Option<usize> {
    let mut p = start.checked_add(n)?;
    if p > bytes.len() {
        return None;
    }
    if bytes[p..].starts_with(b"\r\n") {
        p += 2;
    } else if bytes[p..].starts_with(b"\n") {
        p += 1;
    }
    let rest = &bytes[p..];
    let eol = rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
    if text::is_delimiter(&rest[..eol]) {
        Some(p + (eol + 1).min(rest.len()))
    } else {
        None
    }
}

fn decode(data: &[u8], width: usize, big: bool) -> Vec<f64> {
    if width == 4 {
        data.chunks_exact(4)
            .map(|c| {
                let b = [c[0], c[1], c[2], c[3]];
                f64::from(if big {
                    f32::from_be_bytes(b)
                } else {
                    f32::from_le_bytes(b)
                })
            })
            .collect()
    } else {
        data.chunks_exact(8)
            .map(|c| {
                let b = [c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]];
                if big {
                    f64::from_be_bytes(b)
                } else {
                    f64::from_le_bytes(b)
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn printed_resolution() {
        assert!((resolution(b" 1.52588E-05") - 5e-11).abs() < 1e-25);
        assert!((resolution(b"0.0003125") - 5e-8).abs() < 1e-20);
        assert!((resolution(b" 3.12500D-04") - 5e-10).abs() < 1e-22);
    }
}
