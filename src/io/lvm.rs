//! LabVIEW Measurement files (`.lvm`): a file header up to `***End_of_Header***`, then one or
//! more segments, each with its own header (`Channels`, `Samples`, `Y_Unit_Label`,
//! `X_Dimension`, `X0`, `Delta_X`, ... up to `***End_of_Header***`), a column heading row
//! (`X_Value`, channel names, `Comment`) and rows of numbers.
//!
//! The separator (`Separator`: `Tab` or `Comma`) and the decimal separator
//! (`Decimal_Separator`: `.` or `,`) are the header's. `X_Value` columns may be absent, empty
//! (`X_Columns No`), one (`One`) or one before each channel (`Multi`); the heading row says
//! which. Segments with the same channels are one record, one after the other.
//!
//! [`parse`] reads a whole file held in memory; any bytes give a result or an error, never a
//! panic.
//!
//! ```
//! let text = "LabVIEW Measurement\t\nSeparator\tTab\nDecimal_Separator\t,\n***End_of_Header***\t\n\t\n\
//!     Channels\t1\t\nSamples\t3\t\nY_Unit_Label\tNewtons\t\nX_Dimension\tTime\t\nX0\t0,0E+0\t\n\
//!     Delta_X\t1,953125E-5\t\n***End_of_Header***\t\t\nX_Value\tForce\tComment\n\
//!     \t0,5\n\t-1,25\n\t2\n";
//! let (rec, warnings) = modalkit::io::lvm::parse(text.as_bytes(), "x.lvm", None).unwrap();
//! assert!(warnings.is_empty());
//! assert_eq!(rec.sample_rate_hz, 51200.0);
//! assert_eq!(rec.channels[0].name, "Force");
//! assert_eq!(rec.channels[0].unit, "N");
//! assert_eq!(rec.channels[0].samples, vec![0.5, -1.25, 2.0]);
//! ```

use super::IoError;
use super::csv::{CellProblem, TimeCheck, decode, estimate_rate, parse_number, printed_decimals};
use crate::{Channel, Recording, Source, Warning};

/// The first characters of every LVM file.
pub const MAGIC: &str = "LabVIEW Measurement";

const END_OF_HEADER: &str = "***End_of_Header***";

/// Tags that open (or continue) a segment header.
const SEGMENT_TAGS: [&str; 16] = [
    "Channels",
    "Samples",
    "Date",
    "Time",
    "Y_Unit_Label",
    "X_Dimension",
    "X0",
    "Delta_X",
    "Notes",
    "Test_Name",
    "Test_Numbers",
    "Test_Series",
    "UUT_M/N",
    "UUT_Name",
    "UUT_S/N",
    "X_Unit_Label",
];

/// File header tags kept as metadata under their own (lower-case) name; others as `lvm.Tag`.
const PLAIN_METADATA: [&str; 5] = ["Date", "Time", "Operator", "Description", "Project"];

/// Delta_X printed this coarsely (relative half-unit of its last digit) leaves the rate open
/// when no X_Value column says more: a warning asks for `--fs`.
const COARSE_DELTA_X: f64 = 1e-5;

/// Two rates (Delta_X and the X_Value column) that differ by more than this, beyond their
/// printed precision, are reported.
const RATE_AGREEMENT: f64 = 1e-3;

/// Whether bytes start like an LVM file.
pub fn looks_like_lvm(head: &[u8]) -> bool {
    let head = head.strip_prefix(b"\xef\xbb\xbf").unwrap_or(head);
    head.starts_with(MAGIC.as_bytes())
}

/// One line: its 1-based number and its bytes without the line end.
struct Line<'a> {
    number: u64,
    text: &'a [u8],
}

fn lines(bytes: &[u8]) -> impl Iterator<Item = Line<'_>> {
    // A last line end ends the last line; it does not open another.
    let bytes = bytes.strip_suffix(b"\n").unwrap_or(bytes);
    bytes.split(|&b| b == b'\n').enumerate().map(|(i, l)| Line {
        number: i as u64 + 1,
        text: l.strip_suffix(b"\r").unwrap_or(l),
    })
}

/// What a channel's segment header says.
#[derive(Debug, Clone, Default)]
struct ChannelHeader {
    name: String,
    unit: String,
    x_dimension: String,
    /// Delta_X as printed and its line.
    delta_x: Option<(f64, f64, u64)>,
    x0: Option<f64>,
    samples: Option<u64>,
}

/// One segment being read.
struct Segment {
    /// Line of its first header line (or of its heading row).
    line: u64,
    /// Column index of each channel.
    columns: Vec<usize>,
    x_column: Option<usize>,
    headers: Vec<ChannelHeader>,
    values: Vec<Vec<f64>>,
    /// First line where a channel's cell was empty.
    first_empty: Vec<Option<u64>>,
    /// X_Value stamps and their lines (first X column).
    times: Vec<(f64, u64)>,
    time_decimals: u32,
    rows: u64,
}

/// The parts of the file header the reader needs.
struct FileHeader {
    sep: u8,
    decimal_comma: bool,
    metadata: Vec<(String, String)>,
    x_columns: String,
}

struct Reader<'a> {
    name: &'a str,
    sep: u8,
    decimal_comma: bool,
}

impl Reader<'_> {
    fn err(&self, line: u64, problem: impl Into<String>, hint: &str) -> IoError {
        IoError::Line {
            path: self.name.to_string(),
            line,
            problem: problem.into(),
            hint: Some(hint.to_string()),
        }
    }

    fn cells<'b>(&self, text: &'b [u8]) -> Vec<&'b [u8]> {
        text.split(|&b| b == self.sep).collect()
    }

    fn number(&self, raw: &[u8], line: u64, what: &str) -> Result<f64, IoError> {
        parse_number(raw, self.decimal_comma).map_err(|_| {
            self.err(
                line,
                format!("{what}: '{}' is not a number", decode(raw.trim_ascii())),
                "fix the header value; the decimal separator is the one `Decimal_Separator` declares",
            )
        })
    }
}

fn is_blank(cells: &[&[u8]]) -> bool {
    cells.iter().all(|c| c.trim_ascii().is_empty())
}

fn text_of(cell: &[u8]) -> String {
    decode(cell.trim_ascii())
}

/// Half a unit in the last printed digit of a number (`0.000605` -> 5e-7, `1.953125E-5` ->
/// 5e-12).
fn printed_resolution(raw: &[u8]) -> f64 {
    let t = raw.trim_ascii();
    let (mantissa, exp) = match t.iter().position(|&b| b == b'e' || b == b'E') {
        Some(p) => (
            &t[..p],
            std::str::from_utf8(&t[p + 1..])
                .ok()
                .and_then(|e| e.parse::<i32>().ok())
                .unwrap_or(0),
        ),
        None => (t, 0),
    };
    let decimals = mantissa
        .iter()
        .position(|&b| b == b'.' || b == b',')
        .map_or(0, |p| (mantissa.len() - p - 1) as i32);
    0.5 * 10f64.powi(exp.clamp(-300, 300) - decimals.min(300))
}

/// `Volts` -> `V` and the other long unit names LabVIEW writes; anything else as it is.
fn unit_of(label: &str) -> String {
    let l = label.trim();
    match l.to_ascii_lowercase().as_str() {
        "volts" | "volt" => "V".into(),
        "millivolts" => "mV".into(),
        "amps" | "amperes" => "A".into(),
        "newtons" => "N".into(),
        "pascals" => "Pa".into(),
        "seconds" => "s".into(),
        "deg c" | "degc" => "°C".into(),
        "" | "none" => String::new(),
        _ => l.to_string(),
    }
}

/// Reads a whole LVM file held in memory into a [`Recording`]; `name` appears in messages,
/// `fs` is used when the file gives no sample rate (no `Delta_X` and no `X_Value` column).
pub fn parse(
    bytes: &[u8],
    name: &str,
    fs: Option<f64>,
) -> Result<(Recording, Vec<Warning>), IoError> {
    let bytes = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
    if bytes.is_empty() {
        return Err(IoError::Empty {
            path: name.to_string(),
        });
    }
    if !looks_like_lvm(bytes) {
        let first = bytes.split(|&b| b == b'\n').next().unwrap_or_default();
        return Err(IoError::Line {
            path: name.to_string(),
            line: 1,
            problem: format!(
                "not a LabVIEW Measurement file: it starts with '{}', not `{MAGIC}`",
                decode(&first[..first.len().min(40)]).trim()
            ),
            hint: Some(
                "an .lvm file starts with the line `LabVIEW Measurement`; for a plain text table pass `format` csv"
                    .into(),
            ),
        });
    }
    if let Some(pos) = bytes.iter().position(|&b| b == 0) {
        let line = bytes[..pos].iter().filter(|&&b| b == b'\n').count() as u64 + 1;
        return Err(IoError::Line {
            path: name.to_string(),
            line,
            problem: format!("binary data (a zero byte at byte offset {pos}) in a text file"),
            hint: Some("the file is damaged or not an .lvm text file".into()),
        });
    }
    let mut all = lines(bytes).peekable();
    let header = file_header(&mut all, name)?;
    let r = Reader {
        name,
        sep: header.sep,
        decimal_comma: header.decimal_comma,
    };
    let mut warnings = Vec::new();
    let segments = read_segments(&r, &mut all, &mut warnings)?;
    build(&r, header, segments, fs, warnings)
}

fn file_header<'a>(
    all: &mut std::iter::Peekable<impl Iterator<Item = Line<'a>>>,
    name: &str,
) -> Result<FileHeader, IoError> {
    let mut tags: Vec<(String, String, u64)> = Vec::new();
    let mut last = 1;
    let mut special = false;
    let mut ended = false;
    for line in all.by_ref() {
        last = line.number;
        // Tag and value split at the first tab or comma (the separator is not known yet).
        let text = line.text;
        let cut = text.iter().position(|&b| b == b'\t' || b == b',');
        let (tag, value) = match cut {
            Some(p) => (text_of(&text[..p]), &text[p + 1..]),
            None => (text_of(text), &b""[..]),
        };
        if special {
            special = tag != "***End_Special***";
            continue;
        }
        if tag == "***Start_Special***" {
            special = true;
            continue;
        }
        if tag == END_OF_HEADER {
            ended = true;
            break;
        }
        if line.number == 1 || tag.is_empty() {
            continue;
        }
        // A value ends at the next separator (values of the file header are single cells).
        let value = value
            .split(|&b| b == b'\t')
            .next()
            .unwrap_or_default()
            .trim_ascii();
        tags.push((tag, decode(value), line.number));
    }
    if !ended {
        return Err(IoError::Line {
            path: name.to_string(),
            line: last,
            problem: format!(
                "the file header has no `{END_OF_HEADER}` line (the file ends at line {last})"
            ),
            hint: Some("the file is truncated, or not a complete .lvm file".into()),
        });
    }
    let get = |t: &str| tags.iter().find(|(k, _, _)| k.eq_ignore_ascii_case(t));
    let sep = match get("Separator") {
        None => b'\t',
        Some((_, v, line)) => match v.trim().to_ascii_lowercase().as_str() {
            "tab" | "" => b'\t',
            "comma" | "," => b',',
            other => {
                return Err(IoError::Line {
                    path: name.to_string(),
                    line: *line,
                    problem: format!("`Separator` is '{other}'; LVM files use Tab or Comma"),
                    hint: Some("set the line to `Separator<TAB>Tab`".into()),
                });
            }
        },
    };
    let decimal_comma = match get("Decimal_Separator") {
        None => false,
        Some((_, v, line)) => match v.trim() {
            "." | "" => false,
            "," => true,
            other => {
                return Err(IoError::Line {
                    path: name.to_string(),
                    line: *line,
                    problem: format!("`Decimal_Separator` is '{other}'; it must be `.` or `,`"),
                    hint: Some("set the line to `Decimal_Separator<TAB>.`".into()),
                });
            }
        },
    };
    if decimal_comma && sep == b',' {
        let line = get("Decimal_Separator").map_or(1, |t| t.2);
        return Err(IoError::Line {
            path: name.to_string(),
            line,
            problem: "the separator and the decimal separator are both commas".into(),
            hint: Some(
                "the file cannot be split into columns; export it with Tab as separator".into(),
            ),
        });
    }
    let x_columns = get("X_Columns").map_or_else(String::new, |t| t.1.clone());
    let metadata = tags
        .iter()
        .filter(|(k, _, _)| {
            !matches!(
                k.as_str(),
                "Separator"
                    | "Decimal_Separator"
                    | "Reader_Version"
                    | "Multi_Headings"
                    | "X_Columns"
            )
        })
        .map(|(k, v, _)| {
            let key = if PLAIN_METADATA.iter().any(|p| p.eq_ignore_ascii_case(k)) {
                k.to_ascii_lowercase()
            } else {
                format!("lvm.{k}")
            };
            (key, v.clone())
        })
        .collect();
    Ok(FileHeader {
        sep,
        decimal_comma,
        metadata,
        x_columns,
    })
}

fn read_segments<'a>(
    r: &Reader,
    all: &mut std::iter::Peekable<impl Iterator<Item = Line<'a>>>,
    warnings: &mut Vec<Warning>,
) -> Result<Vec<Segment>, IoError> {
    let mut segments: Vec<Segment> = Vec::new();
    // Segment header lines collected so far: (tag, cells, line).
    let mut pending: Vec<(String, Vec<Vec<u8>>, u64)> = Vec::new();
    let mut in_header = false;
    let mut expect_heading = false;
    let mut header_line = 0;
    while let Some(line) = all.next() {
        let cells = r.cells(line.text);
        if is_blank(&cells) {
            continue;
        }
        let first = text_of(cells[0]);
        if in_header {
            if first == END_OF_HEADER {
                in_header = false;
                expect_heading = true;
            } else if first == "***Start_Special***" {
                skip_special(all);
            } else {
                pending.push((
                    first,
                    cells.iter().map(|c| c.to_vec()).collect(),
                    line.number,
                ));
            }
            continue;
        }
        if expect_heading {
            expect_heading = false;
            let seg = heading(r, &cells, line.number, header_line, &pending, warnings)?;
            pending.clear();
            segments.push(seg);
            continue;
        }
        if first == "***Start_Special***" {
            skip_special(all);
            continue;
        }
        if SEGMENT_TAGS.iter().any(|t| t.eq_ignore_ascii_case(&first)) || first == END_OF_HEADER {
            in_header = first != END_OF_HEADER;
            expect_heading = !in_header;
            header_line = line.number;
            if in_header {
                pending.push((
                    first,
                    cells.iter().map(|c| c.to_vec()).collect(),
                    line.number,
                ));
            }
            continue;
        }
        let Some(seg) = segments.last_mut() else {
            return Err(r.err(
                line.number,
                format!(
                    "'{}' where a segment header (`Channels`, `Samples`, ... `{END_OF_HEADER}`) must start",
                    decode(&line.text[..line.text.len().min(40)])
                ),
                "an .lvm file's data follows a segment header and a heading row `X_Value ...`",
            ));
        };
        data_row(r, seg, &cells, line.number)?;
    }
    if in_header || expect_heading {
        return Err(r.err(
            header_line.max(1),
            if in_header {
                format!("the segment header starting here has no `{END_OF_HEADER}` line")
            } else {
                "the segment header is not followed by a heading row (`X_Value`, channel names)"
                    .to_string()
            },
            "the file is truncated",
        ));
    }
    Ok(segments)
}

fn skip_special<'a>(all: &mut impl Iterator<Item = Line<'a>>) {
    for line in all.by_ref() {
        let cut = line
            .text
            .iter()
            .position(|&b| b == b'\t' || b == b',')
            .unwrap_or(line.text.len());
        if text_of(&line.text[..cut]) == "***End_Special***" {
            return;
        }
    }
}

/// The heading row: which columns are channels and which are X values; the segment header's
/// values per channel (a value sits in its channel's column).
fn heading(
    r: &Reader,
    cells: &[&[u8]],
    line: u64,
    header_line: u64,
    pending: &[(String, Vec<Vec<u8>>, u64)],
    warnings: &mut Vec<Warning>,
) -> Result<Segment, IoError> {
    let mut names: Vec<String> = cells.iter().map(|c| text_of(c)).collect();
    while names.last().is_some_and(String::is_empty) {
        names.pop();
    }
    if names
        .last()
        .is_some_and(|n| n.eq_ignore_ascii_case("Comment"))
    {
        names.pop();
    }
    if names
        .iter()
        .all(|n| n.is_empty() || parse_number(n.as_bytes(), r.decimal_comma).is_ok())
    {
        return Err(r.err(
            line,
            "expected the heading row (`X_Value`, the channel names, `Comment`) after the segment header; found numbers",
            "LabVIEW writes a heading row after every segment header; add one, e.g. `X_Value<TAB>force<TAB>Comment`",
        ));
    }
    // Header values sit in the column of their channel when the heading starts with X_Value;
    // else one cell to the right of it (the tag takes the first cell).
    let offset = usize::from(names.first().is_none_or(|n| n != "X_Value"));
    let x_column = names.iter().position(|n| n == "X_Value");
    let columns: Vec<usize> = (0..names.len())
        .filter(|&i| names[i] != "X_Value")
        .collect();
    if columns.is_empty() {
        return Err(r.err(
            line,
            "the heading row names no channel (only X_Value columns)",
            "the segment holds no data; remove it",
        ));
    }
    let value = |tag: &str, col: usize| -> Option<(&[u8], u64)> {
        pending
            .iter()
            .find(|(t, _, _)| t.eq_ignore_ascii_case(tag))
            .and_then(|(_, c, l)| c.get(col + offset).map(|v| (v.as_slice(), *l)))
            .filter(|(v, _)| !v.trim_ascii().is_empty())
    };
    let mut headers = Vec::with_capacity(columns.len());
    for (k, &col) in columns.iter().enumerate() {
        let mut h = ChannelHeader {
            name: names[col].clone(),
            ..ChannelHeader::default()
        };
        if h.name.is_empty() {
            h.name = format!("ch{}", k + 1);
        }
        if let Some((v, _)) = value("Y_Unit_Label", col) {
            h.unit = text_of(v);
        }
        if let Some((v, _)) = value("X_Dimension", col) {
            h.x_dimension = text_of(v);
        }
        if let Some((v, l)) = value("Delta_X", col) {
            let dx = r.number(v, l, &format!("Delta_X of channel '{}'", h.name))?;
            h.delta_x = Some((dx, printed_resolution(v), l));
        }
        if let Some((v, l)) = value("X0", col) {
            h.x0 = Some(r.number(v, l, &format!("X0 of channel '{}'", h.name))?);
        }
        if let Some((v, l)) = value("Samples", col) {
            let n = r.number(v, l, &format!("Samples of channel '{}'", h.name))?;
            h.samples = (n >= 0.0 && n.fract() == 0.0).then_some(n as u64);
        }
        headers.push(h);
    }
    if let Some((_, c, l)) = pending
        .iter()
        .find(|(t, _, _)| t.eq_ignore_ascii_case("Channels"))
    {
        let declared = c
            .get(1)
            .and_then(|v| parse_number(v, false).ok())
            .unwrap_or(f64::NAN);
        if declared != columns.len() as f64 {
            warnings.push(Warning::new(
                super::codes::LVM_CHANNEL_COUNT,
                format!(
                    "line {l} says {} channel(s) but the heading row at line {line} names {}; the heading row is used",
                    text_of(c.get(1).map_or(&b""[..], |v| v.as_slice())),
                    columns.len()
                ),
            ));
        }
    }
    let n = columns.len();
    Ok(Segment {
        line: if header_line > 0 { header_line } else { line },
        columns,
        x_column,
        headers,
        values: vec![Vec::new(); n],
        first_empty: vec![None; n],
        times: Vec::new(),
        time_decimals: 0,
        rows: 0,
    })
}

fn data_row(r: &Reader, seg: &mut Segment, cells: &[&[u8]], line: u64) -> Result<(), IoError> {
    seg.rows += 1;
    if let Some(x) = seg.x_column
        && let Some(raw) = cells.get(x).filter(|c| !c.trim_ascii().is_empty())
    {
        let t = cell_number(r, raw, line, x, "X_Value")?;
        seg.times.push((t, line));
        seg.time_decimals = seg.time_decimals.max(printed_decimals(raw));
    }
    for k in 0..seg.columns.len() {
        let col = seg.columns[k];
        match cells.get(col).filter(|c| !c.trim_ascii().is_empty()) {
            Some(raw) => {
                let v = cell_number(r, raw, line, col, &seg.headers[k].name)?;
                if let Some(empty_line) = seg.first_empty[k] {
                    return Err(IoError::Cell {
                        path: r.name.to_string(),
                        line: empty_line,
                        column: col + 1,
                        name: seg.headers[k].name.clone(),
                        problem: format!(
                            "the cell is empty but the channel has values further down (line {line})"
                        ),
                    });
                }
                seg.values[k].push(v);
            }
            None => {
                seg.first_empty[k].get_or_insert(line);
            }
        }
    }
    Ok(())
}

fn cell_number(r: &Reader, raw: &[u8], line: u64, col: usize, name: &str) -> Result<f64, IoError> {
    parse_number(raw, r.decimal_comma).map_err(|p| {
        let text = text_of(raw);
        IoError::Cell {
            path: r.name.to_string(),
            line,
            column: col + 1,
            name: name.to_string(),
            problem: match p {
                CellProblem::Empty => "the cell is empty".into(),
                CellProblem::NotNumber => format!(
                    "'{text}' is not a number{}",
                    if r.decimal_comma {
                        " (the header declares a decimal comma)"
                    } else {
                        ""
                    }
                ),
                CellProblem::NotFinite => {
                    format!("'{text}' is not a finite number (NaN and infinity are not allowed)")
                }
            },
        }
    })
}

/// Names made unique by ` #2`, ` #3`, ... in order.
fn unique(names: Vec<String>) -> Vec<String> {
    let mut out: Vec<String> = Vec::with_capacity(names.len());
    for n in names {
        let mut name = n.clone();
        let mut k = 2;
        while out.iter().any(|o| o.eq_ignore_ascii_case(&name)) {
            name = format!("{n} #{k}");
            k += 1;
        }
        out.push(name);
    }
    out
}

fn build(
    r: &Reader,
    header: FileHeader,
    mut segments: Vec<Segment>,
    fs: Option<f64>,
    mut warnings: Vec<Warning>,
) -> Result<(Recording, Vec<Warning>), IoError> {
    if segments.is_empty() {
        return Err(IoError::Invalid {
            path: r.name.to_string(),
            problem: "no data: the file has a header but no segment".into(),
            hint: Some("the acquisition may not have saved any data; check the export".into()),
        });
    }
    // Channels without a single value (LabVIEW keeps unused channels as empty columns) go.
    for seg in &mut segments {
        let mut k = 0;
        while k < seg.columns.len() {
            if seg.values[k].is_empty() && seg.columns.len() > 1 {
                warnings.push(Warning::new(
                    super::codes::LVM_EMPTY_CHANNEL,
                    format!(
                        "channel '{}' of the segment at line {} holds no values; left out",
                        seg.headers[k].name, seg.line
                    ),
                ));
                seg.columns.remove(k);
                seg.headers.remove(k);
                seg.values.remove(k);
                seg.first_empty.remove(k);
            } else {
                k += 1;
            }
        }
        let len = seg.values.iter().map(Vec::len).max().unwrap_or(0);
        if len == 0 {
            return Err(IoError::Invalid {
                path: r.name.to_string(),
                problem: format!("the segment at line {} holds no data rows", seg.line),
                hint: Some("the file is truncated or the acquisition saved nothing".into()),
            });
        }
        for k in 0..seg.values.len() {
            if seg.values[k].len() < len {
                return Err(IoError::Cell {
                    path: r.name.to_string(),
                    line: seg.first_empty[k].unwrap_or(seg.line),
                    column: seg.columns[k] + 1,
                    name: seg.headers[k].name.clone(),
                    problem: format!(
                        "the channel has {} values but others in its segment have {len}; modalkit needs equally long channels",
                        seg.values[k].len()
                    ),
                });
            }
            if let Some(declared) = seg.headers[k].samples
                && declared > len as u64
            {
                warnings.push(Warning::new(
                    super::codes::LVM_TRUNCATED,
                    format!(
                        "the segment at line {} declares {declared} samples for '{}' but holds {len}; the values present are read",
                        seg.line, seg.headers[k].name
                    ),
                ));
            }
        }
    }
    let first = &segments[0];
    let names: Vec<String> = first.headers.iter().map(|h| h.name.clone()).collect();
    for seg in &segments[1..] {
        let these: Vec<String> = seg.headers.iter().map(|h| h.name.clone()).collect();
        if these != names {
            return Err(r.err(
                seg.line,
                format!(
                    "this segment has the channels ({}) but the first segment (line {}) has ({}); modalkit reads segments of the same channels as one record",
                    these.join(", "),
                    first.line,
                    names.join(", ")
                ),
                "split the file into one file per set of channels",
            ));
        }
    }
    for h in &first.headers {
        let d = h.x_dimension.to_ascii_lowercase();
        if !(d.is_empty() || d == "time") {
            return Err(r.err(
                first.line,
                format!(
                    "channel '{}' has X_Dimension '{}': not time data; modalkit reads time histories",
                    h.name, h.x_dimension
                ),
                "export the time signals, not spectra",
            ));
        }
    }
    let total: usize = segments.iter().map(|s| s.values[0].len()).sum();
    let rate = sample_rate(r, &segments, total, fs, &mut warnings)?;

    // Time checks per segment (X_Value stamps) and the joins between segments (X0).
    let mut offset = 0usize;
    let ctx = super::OpenCtx {
        name: r.name.to_string(),
        path: None,
    };
    let x0_first = first.headers[0].x0;
    for seg in &segments {
        if seg.times.len() >= 2 {
            let mut check = TimeCheck::with_rate(rate);
            for &(t, line) in &seg.times {
                check.push(t, line, &ctx)?;
            }
            let res = if seg.time_decimals == 0 {
                0.0
            } else {
                10f64.powi(-(seg.time_decimals as i32))
            };
            warnings.extend(check.warnings(res));
        }
        if offset > 0
            && let (Some(x0), Some(start)) = (seg.headers[0].x0, x0_first)
        {
            let expected = start + offset as f64 / rate;
            if (x0 - expected).abs() > 0.5 / rate {
                warnings.push(Warning::new(
                    super::codes::LVM_SEGMENT_GAP,
                    format!(
                        "the segment at line {} starts at X0 = {x0} s, not at {expected} s where the one before ends ({:.1} samples apart); the segments are joined as if contiguous",
                        seg.line,
                        (x0 - expected) * rate
                    ),
                ));
            }
        }
        offset += seg.values[0].len();
    }

    let units: Vec<String> = first.headers.iter().map(|h| unit_of(&h.unit)).collect();
    // `Temperatura (°C)` with unit °C is `Temperatura`; `Excitation (Trigger)` stays.
    let names = unique(
        names
            .into_iter()
            .zip(&units)
            .map(|(n, u)| match crate::recording::split_name_unit(&n) {
                (stem, Some(sfx)) if !u.is_empty() && sfx == *u => stem,
                _ => n,
            })
            .collect(),
    );
    let nseg = segments.len();
    let mut columns: Vec<Vec<f64>> = vec![Vec::with_capacity(total); names.len()];
    for seg in segments {
        for (c, v) in columns.iter_mut().zip(seg.values) {
            c.extend(v);
        }
    }
    let channels = names
        .into_iter()
        .zip(units)
        .zip(columns)
        .map(|((n, u), s)| Channel::new(n, u, s))
        .collect();
    let description = format!(
        "LVM (LabVIEW Measurement), {nseg} segment(s), separator {}{}{}",
        if r.sep == b'\t' { "tab" } else { "comma" },
        if r.decimal_comma {
            ", decimal comma"
        } else {
            ""
        },
        if header.x_columns.is_empty() {
            String::new()
        } else {
            format!(", X_Columns {}", header.x_columns)
        }
    );
    let mut rec = Recording::new(
        rate,
        channels,
        Source {
            path: None,
            format: "lvm".into(),
            description,
        },
    )?;
    rec.metadata = header.metadata;
    Ok((rec, warnings))
}

/// The sample rate: from Delta_X (which LabVIEW prints with 6 decimals or 7 significant
/// digits) and from the X_Value stamps where there are any, whichever is more precise.
fn sample_rate(
    r: &Reader,
    segments: &[Segment],
    total: usize,
    fs: Option<f64>,
    warnings: &mut Vec<Warning>,
) -> Result<f64, IoError> {
    let first = &segments[0];
    // Delta_X: every channel of every segment must agree.
    let mut dx: Option<(f64, f64, u64)> = None;
    for seg in segments {
        for h in &seg.headers {
            let Some((d, res, line)) = h.delta_x else {
                continue;
            };
            if !(d.is_finite() && d > 0.0) {
                return Err(r.err(
                    line,
                    format!(
                        "Delta_X of channel '{}' is {d}: the sample interval must be positive",
                        h.name
                    ),
                    "fix Delta_X, or pass the sample rate with `fs` HZ",
                ));
            }
            match dx {
                None => dx = Some((d, res, line)),
                Some((d0, res0, line0)) if (d - d0).abs() > res + res0 => {
                    return Err(r.err(
                        line,
                        format!(
                            "channel '{}' has Delta_X {d} s but line {line0} gives {d0} s; modalkit needs one sample rate for all channels",
                            h.name
                        ),
                        "export the channels at one rate, or into separate files",
                    ));
                }
                _ => {}
            }
        }
    }
    let from_dx =
        dx.map(|(d, res, _)| (super::uff::rate_from_increment(d, res, total), res / d, d));
    // X_Value stamps of the first segment (the longest run without a restart).
    let from_x = if first.times.len() >= 3 {
        let t: Vec<f64> = first.times.iter().map(|p| p.0).collect();
        let mut steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
        if steps.iter().all(|s| *s > 0.0) {
            steps.sort_by(f64::total_cmp);
            let span = t[t.len() - 1] - t[0];
            let res = if first.time_decimals == 0 {
                0.0
            } else {
                10f64.powi(-(first.time_decimals as i32))
            };
            let rate = estimate_rate(&steps, span, res);
            (rate.is_finite() && rate > 0.0).then_some((rate, (2.0 * res / span).max(1e-15)))
        } else {
            None
        }
    } else {
        None
    };
    let rate = match (from_dx, from_x) {
        (Some((rd, pd, _)), Some((rx, px))) => {
            if ((rx - rd) / rd).abs() > pd + px + RATE_AGREEMENT {
                warnings.push(Warning::new(
                    super::codes::LVM_RATE_DISAGREES,
                    format!(
                        "Delta_X gives {rd} Hz but the X_Value column gives {rx} Hz; using the X_Value column"
                    ),
                ));
                rx
            } else if px < pd {
                rx
            } else {
                rd
            }
        }
        (Some((rd, pd, d)), None) => {
            if pd > COARSE_DELTA_X && fs.is_none() {
                warnings.push(Warning::new(
                    super::codes::LVM_RATE_IMPRECISE,
                    format!(
                        "Delta_X {d} s is printed to about {:.0e} relative, so the sample rate is known only as {:.2} to {:.2} Hz; using {rd} Hz; pass `fs` HZ with the acquisition's rate",
                        pd,
                        1.0 / (d * (1.0 + pd)),
                        1.0 / (d * (1.0 - pd))
                    ),
                ));
            }
            rd
        }
        (None, Some((rx, _))) => rx,
        (None, None) => match fs {
            Some(f) => f,
            None => {
                return Err(IoError::Invalid {
                    path: r.name.to_string(),
                    problem: format!(
                        "no sample rate: the segment at line {} has no Delta_X and no X_Value stamps",
                        first.line
                    ),
                    hint: Some("pass the acquisition's sample rate with `fs` HZ".into()),
                });
            }
        },
    };
    Ok(rate)
}
