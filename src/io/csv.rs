//! CSV reader: header with units, comments and metadata, an optional time column, delimiter
//! and decimal-comma detection; streamed row by row with errors naming line and column.

use std::io::BufRead;

use super::{
    ChannelInfo, Format, FrameSource, IoError, OpenCtx, ReadOptions, StreamInfo,
    apply_channel_options,
};
use crate::Warning;
use crate::recording::split_name_unit;

/// Rows read at open to find the sample rate from the time column (bounded, so memory does not
/// depend on the file length).
const PRESCAN_ROWS: usize = 16_384;

/// ... and at most this many samples (all channels), so wide files stay small too.
const PRESCAN_SAMPLES: usize = 1 << 20;

/// Bytes at the start of the file checked for binary content.
const SNIFF_BYTES: usize = 8192;

/// Time steps may differ from the expected step by this fraction (plus the resolution the time
/// stamps are printed with) before the sampling is reported as non-uniform.
pub const JITTER_TOLERANCE: f64 = 0.01;

/// A step longer than this many expected steps is a gap (one missing sample makes it 2).
pub const GAP_FACTOR: f64 = 1.5;

/// Relative difference below which two sample rates are the same (an `--fs` that agrees with
/// the time column gets no warning; a `# sample_rate:` that agrees is used as the exact value).
const RATE_AGREEMENT: f64 = 1e-6;

/// A rate from the time column this close (relative) to whole hertz is whole hertz: the
/// difference is floating-point noise of `n / fs` printed in full precision.
const WHOLE_HZ_SNAP: f64 = 1e-9;

/// Sample clocks of acquisition hardware whose rates are the clock divided by a whole number
/// (NI's DSA devices run from 51.2 kHz, audio interfaces from 48 and 44.1 kHz): a rate from time
/// stamps that is one of these, within what the stamps can tell, is that exact fraction.
const SAMPLE_CLOCKS_HZ: [f64; 4] = [51_200.0, 48_000.0, 44_100.0, 65_536.0];

/// A time column that strays from `t0 + n / fs` by more than this many steps (with no gaps)
/// is reported: the clock and the assumed rate disagree.
pub const DRIFT_LIMIT_STEPS: f64 = 0.5;

/// Longest numeric cell copied for decimal-comma conversion.
const MAX_NUMBER_CHARS: usize = 64;

/// Longest line read (a header of 300,000 channel names is about 3.5 MB): beyond it the file is
/// not line-oriented text, and reading on would hold it all.
const MAX_LINE_BYTES: usize = 16 << 20;

/// Text lines before the first data row searched for the header (free-text preambles of DAQ
/// exports are a few lines); beyond these, the first line is the header as usual.
const MAX_PREAMBLE_LINES: usize = 64;

/// ... and at most this many bytes of them.
const MAX_PREAMBLE_BYTES: usize = 32 << 20;

/// Characters of a cell or line quoted in a message.
const MESSAGE_CHARS: usize = 100;

/// `text` cut to [`MESSAGE_CHARS`] characters, saying how long it was.
fn cut(text: &str) -> String {
    let n = text.chars().count();
    if n <= MESSAGE_CHARS {
        text.to_string()
    } else {
        let head: String = text.chars().take(MESSAGE_CHARS).collect();
        format!("{head}... ({n} characters)")
    }
}

/// Reads one line ending in `\n`, `\r\n` or a lone `\r` (old Mac exports) into `buf`, without
/// its ending. Returns the bytes consumed (0 at the end of the input).
fn read_line<R: BufRead>(reader: &mut R, buf: &mut Vec<u8>) -> std::io::Result<usize> {
    let mut consumed = 0;
    loop {
        let avail = match reader.fill_buf() {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        };
        if avail.is_empty() {
            return Ok(consumed);
        }
        match memchr::memchr2(b'\n', b'\r', avail) {
            Some(i) => {
                let cr = avail[i] == b'\r';
                buf.extend_from_slice(&avail[..i]);
                reader.consume(i + 1);
                consumed += i + 1;
                if cr {
                    // `\r\n`: the `\n` may be in the next buffer.
                    let next = loop {
                        match reader.fill_buf() {
                            Ok(b) => break b.first().copied(),
                            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                            Err(e) => return Err(e),
                        }
                    };
                    if next == Some(b'\n') {
                        reader.consume(1);
                        consumed += 1;
                    }
                }
                return Ok(consumed);
            }
            None => {
                let n = avail.len();
                buf.extend_from_slice(avail);
                reader.consume(n);
                consumed += n;
                if buf.len() > MAX_LINE_BYTES {
                    return Err(std::io::Error::new(
                        std::io::ErrorKind::InvalidData,
                        format!(
                            "a line longer than {} MiB: this is not line-oriented CSV text",
                            MAX_LINE_BYTES >> 20
                        ),
                    ));
                }
            }
        }
    }
}

/// One cell of a row: its byte range, and whether it was in double quotes.
#[derive(Debug, Clone, Copy)]
struct CellSpan {
    start: usize,
    end: usize,
    quoted: bool,
}

/// Splits a row on `delim` outside double quotes into `out`.
fn split_row(line: &[u8], delim: u8, out: &mut Vec<CellSpan>) {
    out.clear();
    if memchr::memchr(b'"', line).is_none() {
        let mut start = 0;
        for i in memchr::memchr_iter(delim, line) {
            out.push(CellSpan {
                start,
                end: i,
                quoted: false,
            });
            start = i + 1;
        }
        out.push(CellSpan {
            start,
            end: line.len(),
            quoted: false,
        });
        return;
    }
    let (mut start, mut in_quotes, mut quoted) = (0, false, false);
    for (i, &b) in line.iter().enumerate() {
        if b == b'"' {
            in_quotes = !in_quotes;
            quoted = true;
        } else if b == delim && !in_quotes {
            out.push(CellSpan {
                start,
                end: i,
                quoted,
            });
            start = i + 1;
            quoted = false;
        }
    }
    out.push(CellSpan {
        start,
        end: line.len(),
        quoted,
    });
}

pub(crate) struct CsvSource<R> {
    reader: R,
    ctx: OpenCtx,
    info: StreamInfo,
    delim: u8,
    decimal_comma: bool,
    /// Header cells of every file column (time included), for messages.
    headers: Vec<String>,
    has_time: bool,
    time_to_s: f64,
    line: Vec<u8>,
    line_no: u64,
    /// One parsed row (every file column).
    row: Vec<f64>,
    scale: Vec<f64>,
    /// Rows read at open, not yet handed out: (data values of each row, flattened).
    pending: Vec<f64>,
    pending_pos: usize,
    time: TimeCheck,
    /// Most decimal places seen in a time cell.
    time_decimals: u32,
    /// Whether --fs was given (then the file need not give a rate).
    fs_given: bool,
    fixed_warnings: Vec<Warning>,
    done: bool,
    /// Lines read while looking for the header that are data rows (line number, bytes).
    carry: std::collections::VecDeque<(u64, Vec<u8>)>,
    /// The cells of the current row.
    spans: Vec<CellSpan>,
    /// Data rows read from the file so far and the bytes of their lines (comments between
    /// them included): their mean width estimates the record length from the file size.
    rows_read: u64,
    row_bytes: u64,
}

/// Running check of the time column against the expected step (also the LVM reader's).
#[derive(Debug, Default)]
pub(crate) struct TimeCheck {
    /// Expected step in seconds (from the time column, not from --fs).
    dt: f64,
    /// The rate that step comes from, for messages.
    rate_hz: f64,
    prev: Option<(f64, u64)>,
    steps: u64,
    max_dev: f64,
    sum_dev2: f64,
    gaps: u64,
    first_gap: Option<(u64, f64)>,
    longest_gap_s: f64,
    /// First time stamp and rows since it, for the drift from `t0 + n dt`.
    t0: Option<f64>,
    rows: u64,
    /// Largest |t - (t0 + n dt)| and its line.
    max_drift: (f64, u64),
}

impl TimeCheck {
    /// A check against the step of `rate_hz`.
    pub(crate) fn with_rate(rate_hz: f64) -> Self {
        TimeCheck {
            dt: 1.0 / rate_hz,
            rate_hz,
            ..TimeCheck::default()
        }
    }

    /// Checks one time stamp (seconds) on `line`; decreasing or repeated time is an error.
    pub(crate) fn push(&mut self, t: f64, line: u64, ctx: &OpenCtx) -> Result<(), IoError> {
        if let Some((prev, prev_line)) = self.prev {
            let step = t - prev;
            if step <= 0.0 {
                let problem = if step == 0.0 {
                    format!("time {t} s repeats the time on line {prev_line}")
                } else {
                    format!("time goes backwards: {t} s after {prev} s on line {prev_line}")
                };
                return Err(IoError::Line {
                    path: ctx.name.clone(),
                    line,
                    problem: format!("{problem}; time must increase from row to row"),
                    hint: Some(
                        "sort the rows by time or remove the repeated ones (a restarted acquisition may have appended a second record)"
                            .into(),
                    ),
                });
            }
            if self.dt > 0.0 {
                if step > GAP_FACTOR * self.dt {
                    self.gaps += 1;
                    if self.first_gap.is_none() {
                        self.first_gap = Some((line, step));
                    }
                    self.longest_gap_s = self.longest_gap_s.max(step);
                } else {
                    let dev = (step - self.dt).abs();
                    self.steps += 1;
                    self.max_dev = self.max_dev.max(dev);
                    self.sum_dev2 += dev * dev;
                }
            }
        }
        if self.dt > 0.0 {
            let t0 = *self.t0.get_or_insert(t);
            let drift = (t - t0 - self.rows as f64 * self.dt).abs();
            if drift > self.max_drift.0 {
                self.max_drift = (drift, line);
            }
            self.rows += 1;
        }
        self.prev = Some((t, line));
        Ok(())
    }

    /// Warnings about the time column; `resolution_s` is the printed resolution of the time
    /// stamps (a step can be off by that much from rounding alone).
    pub(crate) fn warnings(&self, resolution_s: f64) -> Vec<Warning> {
        let mut out = Vec::new();
        if self.dt <= 0.0 {
            return out;
        }
        if let Some((line, step)) = self.first_gap {
            out.push(Warning::new(
                super::codes::TIME_GAP,
                format!(
                    "{} gap(s) in the time column (first at line {line}: a step of {} s, {:.1} times the expected step {} s; longest {} s); samples are treated as equally spaced",
                    self.gaps,
                    seconds(step),
                    step / self.dt,
                    seconds(self.dt),
                    seconds(self.longest_gap_s)
                ),
            ));
        }
        let (drift, drift_line) = self.max_drift;
        if self.gaps == 0 && drift > DRIFT_LIMIT_STEPS * self.dt + resolution_s {
            out.push(Warning::new(
                super::codes::TIME_DRIFT,
                format!(
                    "the time column drifts from t0 + n/fs by up to {} s ({:.2} samples, at line {drift_line}); the clock and the sample rate {} Hz disagree",
                    seconds(drift),
                    drift / self.dt,
                    self.rate_hz
                ),
            ));
        }
        let tolerance = JITTER_TOLERANCE * self.dt + resolution_s;
        if self.max_dev > tolerance && self.steps > 0 {
            let rms = (self.sum_dev2 / self.steps as f64).sqrt();
            out.push(Warning::new(
                crate::io::codes::NON_UNIFORM_SAMPLING,
                format!(
                    "time step jitter up to {:.3}% (rms {:.3}%) of the expected step {} s, beyond the {}% tolerance; samples are treated as equally spaced",
                    100.0 * self.max_dev / self.dt,
                    100.0 * rms / self.dt,
                    seconds(self.dt),
                    100.0 * JITTER_TOLERANCE
                ),
            ));
        }
        out
    }
}

/// Seconds for messages, to the nanosecond (steps and gaps differ in float noise below that).
fn seconds(x: f64) -> f64 {
    (x * 1e9).round() / 1e9
}

/// What went wrong with one cell.
pub(crate) enum CellProblem {
    Empty,
    NotNumber,
    NotFinite,
}

pub(crate) fn parse_number(cell: &[u8], decimal_comma: bool) -> Result<f64, CellProblem> {
    let cell = strip_quotes(cell.trim_ascii());
    if cell.is_empty() {
        return Err(CellProblem::Empty);
    }
    let mut buf = [0u8; MAX_NUMBER_CHARS];
    let text = if decimal_comma && cell.contains(&b',') {
        if cell.len() > MAX_NUMBER_CHARS {
            return Err(CellProblem::NotNumber);
        }
        let part = &mut buf[..cell.len()];
        part.copy_from_slice(cell);
        for b in part.iter_mut() {
            if *b == b',' {
                *b = b'.';
            }
        }
        &buf[..cell.len()]
    } else {
        cell
    };
    let value: f64 = std::str::from_utf8(text)
        .ok()
        .and_then(|s| s.parse().ok())
        .ok_or(CellProblem::NotNumber)?;
    if value.is_finite() {
        Ok(value)
    } else {
        Err(CellProblem::NotFinite)
    }
}

fn strip_quotes(cell: &[u8]) -> &[u8] {
    if cell.len() >= 2 && cell[0] == b'"' && cell[cell.len() - 1] == b'"' {
        &cell[1..cell.len() - 1]
    } else {
        cell
    }
}

/// Decodes a text line: UTF-8, or Latin-1 (common in lab exports, e.g. `°C`) where it is not.
pub(crate) fn decode(line: &[u8]) -> String {
    match std::str::from_utf8(line) {
        Ok(s) => s.to_string(),
        Err(_) => line.iter().map(|&b| b as char).collect(),
    }
}

/// Splits a header line on `delim`, keeping delimiters inside double quotes.
fn split_header(line: &str, delim: char) -> Vec<String> {
    let mut cells = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    for ch in line.chars() {
        if ch == '"' {
            quoted = !quoted;
        } else if ch == delim && !quoted {
            cells.push(std::mem::take(&mut cur).trim().to_string());
        } else {
            cur.push(ch);
        }
    }
    cells.push(cur.trim().to_string());
    cells
}

/// The header's delimiter: tab, else `;`, else `,`, counting only characters outside double
/// quotes (a quoted `"acc x;y [g]"` does not make a comma file `;`-separated).
fn detect_delimiter(header: &str) -> u8 {
    let outside = outside_quotes(header);
    if outside.contains('\t') {
        b'\t'
    } else if outside.contains(';') {
        b';'
    } else {
        b','
    }
}

/// The characters of `line` that are not inside double quotes.
fn outside_quotes(line: &str) -> String {
    let mut quoted = false;
    line.chars()
        .filter(|&c| {
            if c == '"' {
                quoted = !quoted;
            }
            !quoted && c != '"'
        })
        .collect()
}

/// Whether a header has more than one column.
fn has_delimiter(header: &str) -> bool {
    outside_quotes(header).contains([',', ';', '\t'])
}

/// The delimiter and decimal-comma rule a header implies.
fn delimiter_rule(header: &str) -> (u8, bool) {
    if has_delimiter(header) {
        let delim = detect_delimiter(header);
        (delim, delim != b',')
    } else {
        // With one column there is no delimiter to confuse with a decimal comma.
        (b'\t', true)
    }
}

/// How a line before the data reads under a header's delimiter rule.
#[derive(Debug, PartialEq, Eq, PartialOrd, Ord)]
enum LineKind {
    /// Every cell a number (a trailing empty cell allowed): a data row.
    Numbers,
    /// Half or more of the cells numbers: a data row with a bad cell (the reader says which).
    MostlyNumbers,
    /// Text.
    Text,
}

fn line_kind(line: &[u8], (delim, decimal_comma): (u8, bool)) -> (LineKind, usize) {
    let mut spans = Vec::new();
    split_row(line, delim, &mut spans);
    if spans.len() > 1 && line[spans[spans.len() - 1].start..].trim_ascii().is_empty() {
        spans.pop();
    }
    let numbers = spans
        .iter()
        .filter(|c| parse_number(&line[c.start..c.end], decimal_comma || c.quoted).is_ok())
        .count();
    let kind = if numbers == spans.len() {
        LineKind::Numbers
    } else if 2 * numbers >= spans.len() && numbers > 0 {
        LineKind::MostlyNumbers
    } else {
        LineKind::Text
    };
    (kind, spans.len())
}

/// A units row under the header (`s,g,g` below `time,acc1,acc2`): as many cells as the header,
/// each empty or short and unit-like, and the header cells without units of their own.
fn units_row(header: &[String], line: &str, delim: u8) -> Option<Vec<String>> {
    let cells = split_header(line, delim as char);
    if cells.len() != header.len() || cells.iter().all(|c| c.is_empty()) {
        return None;
    }
    let unit_like = |c: &str| {
        let c = c
            .trim_start_matches(['[', '('])
            .trim_end_matches([']', ')']);
        c.chars().count() <= 16
            && c.parse::<f64>().is_err()
            && c.chars()
                .all(|ch| ch.is_alphanumeric() || "/^*.-%°µμ²³·".contains(ch))
    };
    let header_has_units = header
        .iter()
        .zip(&cells)
        .any(|(h, u)| !u.is_empty() && split_name_unit(h).1.is_some());
    (cells.iter().all(|c| unit_like(c)) && !header_has_units).then(|| {
        cells
            .into_iter()
            .map(|c| {
                c.trim_start_matches(['[', '('])
                    .trim_end_matches([']', ')'])
                    .to_string()
            })
            .collect()
    })
}

/// Seconds per unit of the time column, or `None` for a unit that is not a time.
fn time_unit_to_s(unit: Option<&str>) -> Option<f64> {
    match unit.map(str::trim) {
        None | Some("") | Some("s") | Some("sec") | Some("seconds") => Some(1.0),
        Some("ms") => Some(1e-3),
        Some("us") | Some("µs") | Some("μs") => Some(1e-6),
        Some("ns") => Some(1e-9),
        Some(_) => None,
    }
}

fn is_time_name(name: &str) -> bool {
    name.eq_ignore_ascii_case("time") || name.eq_ignore_ascii_case("t")
}

/// The sample rate from the sorted time steps of a regular stretch of the record.
///
/// The mean step is much less affected by jitter and by rounding of the printed stamps than
/// any single step. The spread of the steps near the median (within the jitter tolerance plus
/// the printed resolution) bounds what the stamps can say about the rate: when a whole-hertz rate
/// lies inside it, that is the acquisition's rate (time columns accumulated in float32 drift by
/// parts in 1e4, yet the rate they were made from is whole hertz).
pub(crate) fn estimate_rate(sorted_steps: &[f64], span_s: f64, resolution_s: f64) -> f64 {
    let median = sorted_steps[sorted_steps.len() / 2];
    // Never so wide that a gap counts as a regular step.
    let band = (JITTER_TOLERANCE * median + resolution_s).min((GAP_FACTOR - 1.0) * median);
    let in_band: Vec<f64> = sorted_steps
        .iter()
        .copied()
        .filter(|s| (s - median).abs() <= band)
        .collect();
    let (lo, hi) = match (in_band.first(), in_band.last()) {
        (Some(&lo), Some(&hi)) => (lo, hi),
        _ => (median, median),
    };
    let no_gaps = sorted_steps
        .last()
        .is_some_and(|&longest| longest <= GAP_FACTOR * median);
    // Without gaps the whole span gives the unbiased mean step (jitter and rounding average
    // out); with gaps, the steps near the median do.
    let mean = if no_gaps {
        span_s / sorted_steps.len() as f64
    } else {
        in_band.iter().sum::<f64>() / in_band.len().max(1) as f64
    };
    let central = 1.0 / mean;
    let whole = central.round();
    if whole > 0.0 && ((central - whole) / central).abs() < WHOLE_HZ_SNAP {
        return whole;
    }
    let inside = |fs: f64| fs >= 1.0 / hi && fs <= 1.0 / lo;
    if !no_gaps {
        return if whole > 0.0 && inside(whole) {
            whole
        } else {
            central
        };
    }
    // Without gaps the span says more than the spread of single steps: a candidate rate must also
    // put the last stamp within half a step (plus the printed resolution) of where it is. NI's
    // 51200/31 S/s prints as steps of 0.000605 and 0.000606, inside which lies 1652 Hz, but
    // 16 000 rows of 1652 Hz end 3.7 steps early.
    let steps = sorted_steps.len() as f64;
    let fits_span = |fs: f64| (span_s - steps / fs).abs() <= DRIFT_LIMIT_STEPS / fs + resolution_s;
    if whole > 0.0 && inside(whole) && fits_span(whole) {
        return whole;
    }
    for clock in SAMPLE_CLOCKS_HZ {
        let k = (clock / central).round();
        if k >= 1.0 {
            let fs = clock / k;
            if inside(fs) && fits_span(fs) {
                return fs;
            }
        }
    }
    central
}

/// Decimal places of a number as printed (`0.00125` -> 5); 0 for exponent notation.
pub(crate) fn printed_decimals(cell: &[u8]) -> u32 {
    let cell = cell.trim_ascii();
    if cell.iter().any(|&b| b == b'e' || b == b'E') {
        return 0;
    }
    match cell.iter().position(|&b| b == b'.' || b == b',') {
        Some(p) => (cell.len() - p - 1) as u32,
        None => 0,
    }
}

/// What the lines above the first data row held: `# key: value` metadata (and a sample rate
/// among it), the text lines (the header is among them), and the first data row if one was
/// reached.
struct Preamble {
    metadata: Vec<(String, String)>,
    /// The `# sample_rate:` value and its line.
    meta_rate: Option<(f64, u64)>,
    /// (line number, text, bytes) of each text line, in order.
    texts: Vec<(u64, String, Vec<u8>)>,
    /// The first data row: line number and bytes.
    first_row: Option<(u64, Vec<u8>)>,
}

/// The header found in a [`Preamble`]: column names (units row applied), delimiter rule, and
/// the data lines already read.
struct HeaderLayout {
    /// Line of the header.
    line: u64,
    headers: Vec<String>,
    delim: u8,
    decimal_comma: bool,
    /// `csv-preamble` when free text stood above the header.
    preamble_warning: Option<Warning>,
    /// Data rows read while looking for the header, for `next_row` to read again.
    carry: std::collections::VecDeque<(u64, Vec<u8>)>,
}

/// The channels of the columns: whether the first is time, and its unit's factor to seconds.
struct ColumnLayout {
    has_time: bool,
    time_to_s: f64,
    channels: Vec<ChannelInfo>,
}

/// Refuses a file that is WAV, another known format, or binary, by its first bytes.
fn refuse_other_formats(head: &[u8], ctx: &OpenCtx) -> Result<(), IoError> {
    let sniff = &head[..head.len().min(SNIFF_BYTES)];
    if sniff.starts_with(b"RIFF") {
        return Err(ctx.invalid(
            "this is a WAV (RIFF) file, not a CSV text file",
            Some("pass `format` wav, or give the file a .wav extension"),
        ));
    }
    if let Some(other) = super::sniff::other_format(sniff) {
        return Err(ctx.invalid(
            format!("not a CSV text file: this is {}", other.what),
            Some(other.hint),
        ));
    }
    if let Some(pos) = sniff.iter().position(|&b| b == 0) {
        return Err(ctx.invalid(
            format!("not a text CSV file: binary data (a zero byte at offset {pos})"),
            Some("modalkit reads CSV text, WAV, UFF 58/58b (.uff/.unv) and LabVIEW .lvm files; export the recording as one of them"),
        ));
    }
    Ok(())
}

/// Reads comments and text lines up to the first data row (or the preamble limits), with
/// `line` as the line buffer.
fn read_preamble<R: BufRead>(
    reader: &mut R,
    ctx: &OpenCtx,
    line: &mut Vec<u8>,
) -> Result<Preamble, IoError> {
    let mut line_no = 0u64;
    let mut metadata = Vec::new();
    let mut meta_rate: Option<(f64, u64)> = None;
    // The text lines read so far (line number, text, bytes), up to the first data row: the
    // header is the last of them (or the one above a units row); lines above it are a
    // free-text preamble.
    let mut texts: Vec<(u64, String, Vec<u8>)> = Vec::new();
    let mut text_bytes = 0usize;
    let mut first_row: Option<(u64, Vec<u8>)> = None;
    loop {
        line.clear();
        let n = read_line(reader, line).map_err(|e| ctx.io_err(e))?;
        if n == 0 {
            break;
        }
        line_no += 1;
        let mut text = decode(line);
        if line_no == 1 && text.starts_with('\u{feff}') {
            text.remove(0);
        }
        let text = text.trim();
        if text.is_empty() {
            continue;
        }
        if let Some(comment) = text.strip_prefix('#') {
            if let Some((key, value)) = comment.split_once(':') {
                let (key, value) = (key.trim().to_string(), value.trim().to_string());
                if matches!(key.as_str(), "sample_rate" | "sample_rate_hz" | "fs") {
                    meta_rate = Some((metadata_rate(ctx, &key, &value, line_no)?, line_no));
                }
                if !key.is_empty() {
                    metadata.push((key, value));
                }
            }
            continue;
        }
        if let Some((_, prev, _)) = texts.last() {
            // Data under the rule of the line above it or under its own.
            let kind = line_kind(text.as_bytes(), delimiter_rule(prev))
                .0
                .min(line_kind(text.as_bytes(), delimiter_rule(text)).0);
            if kind != LineKind::Text {
                first_row = Some((line_no, std::mem::take(line)));
                break;
            }
        }
        text_bytes += line.len();
        texts.push((line_no, text.to_string(), std::mem::take(line)));
        if texts.len() > MAX_PREAMBLE_LINES || text_bytes > MAX_PREAMBLE_BYTES {
            break;
        }
    }
    Ok(Preamble {
        metadata,
        meta_rate,
        texts,
        first_row,
    })
}

/// The sample rate of a `# sample_rate: <Hz>` comment on `line_no`.
fn metadata_rate(ctx: &OpenCtx, key: &str, value: &str, line_no: u64) -> Result<f64, IoError> {
    match value.trim_end_matches("Hz").trim().parse::<f64>() {
        Ok(r) if r.is_finite() && r > 0.0 => Ok(r),
        _ => Err(IoError::Line {
            path: ctx.name.clone(),
            line: line_no,
            problem: format!(
                "'{}' is not a positive sample rate in Hz",
                cut(&format!("{key}: {value}"))
            ),
            hint: Some("write it as `# sample_rate: 51200`".into()),
        }),
    }
}

/// Finds the header among the text lines: where the data starts, the text line above it, or
/// the one above that when it is a units row; without data rows in reach, the first line as
/// usual. Free text above the header is skipped with a warning when it cannot be the header.
fn locate_header(
    ctx: &OpenCtx,
    mut texts: Vec<(u64, String, Vec<u8>)>,
    first_row: Option<(u64, Vec<u8>)>,
) -> Result<HeaderLayout, IoError> {
    if texts.is_empty() {
        return Err(ctx.invalid(
            "no header line: the file holds only comments or blank lines",
            Some(
                "the first non-comment line must name the columns, e.g. `time[s],force[N],acc[g]`",
            ),
        ));
    }
    let mut header_at = 0;
    let mut units: Option<Vec<String>> = None;
    if first_row.is_some() {
        header_at = texts.len() - 1;
        if header_at >= 1 {
            let above = &texts[header_at - 1].1;
            let (delim, _) = delimiter_rule(above);
            if let Some(u) = units_row(
                &split_header(above, delim as char),
                &texts[header_at].1,
                delim,
            ) {
                header_at -= 1;
                units = Some(u);
            }
        }
    }
    let (header_line, header) = (texts[header_at].0, texts[header_at].1.clone());
    let (delim, decimal_comma) = delimiter_rule(&header);
    let mut headers = split_header(&header, delim as char);
    let mut preamble_warning = None;
    if header_at > 0 {
        let first = texts[0].0;
        let cells = headers.len();
        let (kind, data_cells) = first_row
            .as_ref()
            .map_or((LineKind::Numbers, cells), |(_, row)| {
                line_kind(row, (delim, decimal_comma))
            });
        if data_cells != cells || kind == LineKind::Text {
            return Err(IoError::Line {
                path: ctx.name.clone(),
                line: header_line,
                problem: format!(
                    "lines {first} to {header_line} are text above the data, and the last of them ('{}', {cells} cell(s)) does not fit the data rows below it ({data_cells} cell(s)), so which line names the columns is not clear",
                    cut(&header)
                ),
                hint: Some(
                    "mark the lines above the header with `#` (or delete them), so the first line names the columns".into(),
                ),
            });
        }
        preamble_warning = Some(Warning::new(
            super::codes::CSV_PREAMBLE,
            format!(
                "line(s) {first} to {} above the header (line {header_line}) are free text ('{}'): skipped; mark them with `#` to keep them as comments",
                texts[header_at - 1].0,
                cut(&texts[0].1)
            ),
        ));
    }
    // Lines after the header (and the units row) are data rows, read again by next_row.
    let mut carry: std::collections::VecDeque<(u64, Vec<u8>)> = texts
        .drain(header_at + 1 + usize::from(units.is_some())..)
        .map(|(no, _, bytes)| (no, bytes))
        .collect();
    carry.extend(first_row);
    name_columns(
        ctx,
        &mut headers,
        units.as_deref(),
        decimal_comma,
        header_line,
    )?;
    Ok(HeaderLayout {
        line: header_line,
        headers,
        delim,
        decimal_comma,
        preamble_warning,
        carry,
    })
}

/// Completes the column names: drops the empty cell of a trailing delimiter, appends the units
/// row's units, names empty cells `colN`; refuses a header of numbers.
fn name_columns(
    ctx: &OpenCtx,
    headers: &mut Vec<String>,
    units: Option<&[String]>,
    decimal_comma: bool,
    line_no: u64,
) -> Result<(), IoError> {
    // A trailing delimiter (spreadsheet export) leaves an empty last cell.
    if headers.len() > 1 && headers.last().is_some_and(|h| h.is_empty()) {
        headers.pop();
    }
    if let Some(units) = units {
        for (h, u) in headers.iter_mut().zip(units) {
            if !u.is_empty() {
                *h = format!("{h} [{u}]");
            }
        }
    }
    for (i, h) in headers.iter_mut().enumerate() {
        if h.is_empty() {
            *h = format!("col{}", i + 1);
        }
    }
    if headers
        .iter()
        .all(|h| parse_number(h.as_bytes(), decimal_comma).is_ok())
    {
        return Err(IoError::Line {
            path: ctx.name.clone(),
            line: line_no,
            problem: "the first line holds numbers, not column names".into(),
            hint: None,
        }
        .with_hint_header());
    }
    Ok(())
}

/// The channels of the header's columns (a first column named like time is the time base),
/// with `# unit.<channel>: <unit>` filling in units the header does not give.
fn lay_out_columns(
    ctx: &OpenCtx,
    headers: &[String],
    line_no: u64,
    metadata: &[(String, String)],
) -> Result<ColumnLayout, IoError> {
    let (first_name, first_unit) = split_name_unit(&headers[0]);
    let has_time = is_time_name(&first_name);
    let time_to_s = if has_time {
        time_unit_to_s(first_unit.as_deref()).ok_or_else(|| IoError::Cell {
            path: ctx.name.clone(),
            line: line_no,
            column: 1,
            name: headers[0].clone(),
            problem: format!(
                "time unit '{}' is not understood (use s, ms, us or ns)",
                first_unit.clone().unwrap_or_default()
            ),
        })?
    } else {
        1.0
    };
    let data_headers = if has_time { &headers[1..] } else { headers };
    if data_headers.is_empty() {
        return Err(ctx.invalid(
            "the file has a time column but no data columns",
            Some("add at least one channel column after the time column"),
        ));
    }
    let mut channels: Vec<ChannelInfo> = data_headers
        .iter()
        .map(|h| {
            let (name, unit) = split_name_unit(h);
            ChannelInfo {
                name,
                unit: unit.unwrap_or_default(),
                full_scale: None,
            }
        })
        .collect();
    for (key, value) in metadata {
        if let Some(ch) = key.strip_prefix("unit.")
            && let Some(c) = channels
                .iter_mut()
                .find(|c| c.unit.is_empty() && c.name.eq_ignore_ascii_case(ch))
        {
            c.unit = value.clone();
        }
    }
    Ok(ColumnLayout {
        has_time,
        time_to_s,
        channels,
    })
}

/// How the source describes itself: `CSV, 3 channel(s), delimiter ',', time column`.
fn describe(nch: usize, delim: u8, decimal_comma: bool, has_time: bool) -> String {
    format!(
        "CSV, {nch} channel(s), delimiter '{}'{}{}",
        match delim {
            b'\t' => "tab".to_string(),
            d => (d as char).to_string(),
        },
        if decimal_comma { ", decimal comma" } else { "" },
        if has_time { ", time column" } else { "" }
    )
}

impl<R: BufRead> CsvSource<R> {
    /// Opens a CSV stream: refuses other formats, finds the header (and a units row and
    /// metadata above it), lays out the channels, and prescans the first rows for the sample
    /// rate.
    pub(crate) fn open(mut reader: R, ctx: OpenCtx, opts: &ReadOptions) -> Result<Self, IoError> {
        refuse_other_formats(reader.fill_buf().map_err(|e| ctx.io_err(e))?, &ctx)?;
        let mut line = Vec::new();
        let pre = read_preamble(&mut reader, &ctx, &mut line)?;
        let header = locate_header(&ctx, pre.texts, pre.first_row)?;
        let line_no = header.line;
        let mut cols = lay_out_columns(&ctx, &header.headers, line_no, &pre.metadata)?;
        let scale = apply_channel_options(&ctx, &mut cols.channels, opts)?;
        let ncols = header.headers.len();
        let nch = cols.channels.len();
        let description = describe(nch, header.delim, header.decimal_comma, cols.has_time);
        let info = StreamInfo {
            format: Format::Csv,
            sample_rate_hz: 0.0,
            channels: cols.channels,
            frames_hint: None,
            source: ctx.source(Format::Csv, description),
            metadata: pre.metadata,
        };
        let mut src = CsvSource {
            reader,
            ctx,
            info,
            delim: header.delim,
            decimal_comma: header.decimal_comma,
            headers: header.headers,
            has_time: cols.has_time,
            time_to_s: cols.time_to_s,
            line,
            line_no,
            row: vec![0.0; ncols],
            scale,
            pending: Vec::new(),
            pending_pos: 0,
            time: TimeCheck::default(),
            time_decimals: 0,
            fs_given: opts.fs.is_some(),
            fixed_warnings: header.preamble_warning.into_iter().collect(),
            done: false,
            carry: header.carry,
            spans: Vec::new(),
            rows_read: 0,
            row_bytes: 0,
        };
        let (times, lines) = src.prescan(nch)?;
        let file_rate = if src.has_time {
            src.rate_from_time(&times, &lines, pre.meta_rate)?
        } else {
            pre.meta_rate.map(|(r, _)| r)
        };
        src.info.sample_rate_hz = src.choose_rate(opts.fs, file_rate)?;
        Ok(src)
    }

    /// Reads the first rows into `pending` (they give the sample rate and prove there is
    /// data); returns their time stamps, s, and line numbers.
    fn prescan(&mut self, nch: usize) -> Result<(Vec<f64>, Vec<u64>), IoError> {
        let mut times = Vec::new();
        let mut lines = Vec::new();
        let mut rows = 0usize;
        let prescan_rows = PRESCAN_ROWS.min(PRESCAN_SAMPLES / nch.max(1)).max(2);
        while rows < prescan_rows && self.next_row()? {
            rows += 1;
            if self.has_time {
                times.push(self.row[0] * self.time_to_s);
                lines.push(self.line_no);
            }
            let start = usize::from(self.has_time);
            for (v, s) in self.row[start..].iter().zip(&self.scale) {
                self.pending.push(v * s);
            }
        }
        if rows == 0 {
            return Err(self.ctx.invalid(
                format!(
                    "no data rows: the file has a header ({}) but no numbers below it",
                    cut(&self.headers.join(", "))
                ),
                Some("the recording may not have been exported; check the file"),
            ));
        }
        self.info.frames_hint = if self.done { Some(rows as u64) } else { None };
        Ok((times, lines))
    }

    /// The sample rate: `fs` given overrides the file's (with `fs-override` when they
    /// differ); without either, an error.
    fn choose_rate(&mut self, fs: Option<f64>, file_rate: Option<f64>) -> Result<f64, IoError> {
        match (fs, file_rate) {
            (Some(fs), Some(file)) => {
                if ((fs - file) / file).abs() > RATE_AGREEMENT {
                    let source = if self.has_time {
                        "time column"
                    } else {
                        "`# sample_rate:` line"
                    };
                    self.fixed_warnings
                        .push(crate::io::fs_override(fs, file, source));
                }
                Ok(fs)
            }
            (Some(fs), None) => Ok(fs),
            (None, Some(file)) => Ok(file),
            (None, None) => Err(IoError::NoSampleRate {
                path: self.ctx.name.clone(),
            }),
        }
    }

    /// Sample rate from the prescanned time stamps; also runs the time checks over them.
    fn rate_from_time(
        &mut self,
        times: &[f64],
        lines: &[u64],
        meta_rate: Option<(f64, u64)>,
    ) -> Result<Option<f64>, IoError> {
        // Monotonicity first, so a bad time column is an error, not a strange rate.
        let mut check = TimeCheck::default();
        for (&t, &line) in times.iter().zip(lines) {
            check.push(t, line, &self.ctx)?;
        }
        if times.len() < 2 {
            // One row: no step to measure; the metadata (or --fs) must say.
            return match (meta_rate, self.fs_given) {
                (None, false) => Err(self.ctx.invalid(
                    "only one data row: a time column needs two rows to give the sample rate",
                    Some("pass the sample rate with `fs` HZ"),
                )),
                _ => Ok(meta_rate.map(|(r, _)| r)),
            };
        }
        let mut steps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
        steps.sort_by(f64::total_cmp);
        let span = times[times.len() - 1] - times[0];
        let mut rate = estimate_rate(&steps, span, self.time_resolution_s());
        if !(rate.is_finite() && rate > 0.0) {
            return Err(self.ctx.invalid(
                format!("the time column gives an impossible sample rate ({rate} Hz)"),
                Some("check the time column's unit, or pass `fs` HZ"),
            ));
        }
        if let Some((meta, meta_line)) = meta_rate {
            if ((meta - rate) / rate).abs() <= JITTER_TOLERANCE {
                rate = meta;
            } else {
                self.fixed_warnings.push(Warning::new(
                    super::codes::SAMPLE_RATE_MISMATCH,
                    format!(
                        "line {meta_line} says the sample rate is {meta} Hz but the time column gives {rate} Hz; using the time column"
                    ),
                ));
            }
        }
        self.time.dt = 1.0 / rate;
        self.time.rate_hz = rate;
        for (&t, &line) in times.iter().zip(lines) {
            self.time.push(t, line, &self.ctx)?;
        }
        Ok(Some(rate))
    }

    /// Resolution of the printed time stamps in seconds (0 when unknown).
    fn time_resolution_s(&self) -> f64 {
        if self.time_decimals == 0 {
            0.0
        } else {
            10f64.powi(-(self.time_decimals as i32)) * self.time_to_s
        }
    }

    /// Reads the next data row into `self.row`; false at the end of the file.
    fn next_row(&mut self) -> Result<bool, IoError> {
        if self.done {
            return Ok(false);
        }
        let mut consumed = 0u64;
        loop {
            if let Some((no, bytes)) = self.carry.pop_front() {
                self.line = bytes;
                self.line_no = no;
            } else {
                self.line.clear();
                let n =
                    read_line(&mut self.reader, &mut self.line).map_err(|e| self.ctx.io_err(e))?;
                if n == 0 {
                    self.done = true;
                    return Ok(false);
                }
                self.line_no += 1;
                consumed += n as u64;
            }
            let line: &[u8] = &self.line;
            let trimmed = line.trim_ascii();
            if trimmed.is_empty() || trimmed[0] == b'#' {
                continue;
            }
            if let Some(pos) = line.iter().position(|&b| b == 0) {
                return Err(IoError::Line {
                    path: self.ctx.name.clone(),
                    line: self.line_no,
                    problem: format!(
                        "binary data (a zero byte at character {}); this is not a text CSV file",
                        pos + 1
                    ),
                    hint: Some(
                        "modalkit reads CSV text, WAV, UFF 58/58b (.uff/.unv) and LabVIEW .lvm files; export the recording as one of them"
                            .into(),
                    ),
                });
            }
            let ncols = self.headers.len();
            split_row(line, self.delim, &mut self.spans);
            // Tolerate one trailing delimiter (spreadsheet exports).
            if self.spans.len() == ncols + 1
                && line[self.spans[ncols].start..].trim_ascii().is_empty()
            {
                self.spans.pop();
            }
            let cells = self.spans.len();
            if cells != ncols {
                return Err(IoError::Line {
                    path: self.ctx.name.clone(),
                    line: self.line_no,
                    problem: format!(
                        "the row has {cells} cells but the header has {ncols} ({})",
                        cut(&self.headers.join(", "))
                    ),
                    hint: Some(
                        "every row must have as many cells as the header; fix or remove that line"
                            .into(),
                    ),
                });
            }
            for (col, span) in self.spans.iter().enumerate() {
                let cell = &line[span.start..span.end];
                // A quoted cell may hold a decimal comma even in a comma-separated file.
                let decimal_comma = self.decimal_comma || (span.quoted && !cell.contains(&b'.'));
                match parse_number(cell, decimal_comma) {
                    Ok(v) => self.row[col] = v,
                    Err(problem) => {
                        let text = cut(&decode(strip_quotes(cell.trim_ascii())));
                        let problem = match problem {
                            CellProblem::Empty => "the cell is empty".to_string(),
                            CellProblem::NotNumber => format!("'{text}' is not a number"),
                            CellProblem::NotFinite => format!(
                                "'{text}' is not a finite number (NaN and infinity are not allowed)"
                            ),
                        };
                        return Err(IoError::Cell {
                            path: self.ctx.name.clone(),
                            line: self.line_no,
                            column: col + 1,
                            name: cut(&self.headers[col]),
                            problem,
                        });
                    }
                }
                if col == 0 && self.has_time {
                    self.time_decimals = self.time_decimals.max(printed_decimals(cell));
                }
            }
            if consumed > 0 {
                self.rows_read += 1;
                self.row_bytes += consumed;
            }
            return Ok(true);
        }
    }
}

impl IoError {
    fn with_hint_header(self) -> IoError {
        match self {
            IoError::Line {
                path,
                line,
                problem,
                ..
            } => IoError::Invalid {
                path,
                problem: format!("line {line}: {problem}"),
                hint: Some(
                    "add a header line naming the columns, e.g. `time[s],force[N],acc[g]`".into(),
                ),
            },
            other => other,
        }
    }
}

impl<R: BufRead> FrameSource for CsvSource<R> {
    fn info(&self) -> &StreamInfo {
        &self.info
    }

    fn read_block(&mut self, out: &mut [Vec<f64>], max_frames: usize) -> Result<usize, IoError> {
        for o in out.iter_mut() {
            o.clear();
        }
        let nch = self.info.channels.len();
        let mut frames = 0;
        // First the rows read at open.
        while frames < max_frames && self.pending_pos < self.pending.len() {
            let row = &self.pending[self.pending_pos..self.pending_pos + nch];
            for (o, v) in out.iter_mut().zip(row) {
                o.push(*v);
            }
            self.pending_pos += nch;
            frames += 1;
        }
        if self.pending_pos >= self.pending.len() && !self.pending.is_empty() {
            self.pending = Vec::new();
            self.pending_pos = 0;
        }
        let start = usize::from(self.has_time);
        while frames < max_frames && self.next_row()? {
            if self.has_time {
                let t = self.row[0] * self.time_to_s;
                self.time.push(t, self.line_no, &self.ctx)?;
            }
            for ((o, v), s) in out.iter_mut().zip(&self.row[start..]).zip(&self.scale) {
                o.push(v * s);
            }
            frames += 1;
        }
        Ok(frames)
    }

    fn warnings(&self) -> Vec<Warning> {
        let mut w = self.fixed_warnings.clone();
        w.extend(self.time.warnings(self.time_resolution_s()));
        w
    }

    /// The file's size over the mean width of the rows read so far (a regular file only).
    fn estimated_frames(&self) -> Option<u64> {
        if self.rows_read < MIN_ESTIMATE_ROWS {
            return None;
        }
        let path = self.ctx.path.as_ref()?;
        let meta = std::fs::metadata(path).ok().filter(|m| m.is_file())?;
        let width = self.row_bytes as f64 / self.rows_read as f64;
        Some((meta.len() as f64 / width) as u64)
    }
}

/// Rows whose mean width is trusted to estimate a file's length.
const MIN_ESTIMATE_ROWS: u64 = 1000;
