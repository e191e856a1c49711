//! Universal File Format (UFF, also `.unv`): the datasets that carry measurement data, test
//! geometry and mode shapes.
//!
//! - [`parse`] reads a whole file (bytes in memory) into a [`UffFile`]: 58 (ASCII) and 58b
//!   (binary) functions, 151 header, 164 units, 15/2411 nodes, 18/2420 coordinate systems, 82
//!   trace lines, 55 data at nodes (mode shapes), 2412 elements. Any other dataset is skipped
//!   with a warning naming it and its line. Errors name the dataset, its first line and the line
//!   and column (or the byte offset, in binary data) of the problem.
//! - [`UffFile::recording`] makes the type-58 time responses one [`Recording`](crate::Recording);
//!   [`UffFile::frf_result`] the type-58 FRFs (function 4, with coherence, function 6) one
//!   [`FrfResult`](crate::frf::FrfResult); [`UffFile::geometry`] and [`UffFile::mode_set`] the
//!   geometry and the modes.
//! - [`write`](mod@write) writes datasets back out in the exact field widths of the format.
//!
//! ASCII fields are read by their fixed widths (values that run together are split where the
//! format says), `D` exponents are accepted, lines may end in CRLF and be short, ID lines may
//! hold any bytes. A 58b dataset's byte order (record "58b 1 2 11 N": 1 little, 2 big endian)
//! and its byte count are honoured; a byte count that disagrees with the points the header
//! promises is used only where the `-1` delimiter confirms it, with a warning.
//!
//! ```
//! use modalkit::io::uff::{self, ParseOptions};
//! let mut bytes = Vec::new();
//! let rec = modalkit::Recording::new(
//!     1000.0,
//!     vec![modalkit::Channel::new("acc", "m/s^2", vec![0.5, -1.0, 0.25])],
//!     modalkit::Source::default(),
//! )
//! .unwrap();
//! uff::write::write_recording(&rec, &uff::write::WriteOptions::default(), &mut bytes).unwrap();
//! let file = uff::parse(&bytes, "x.uff", &ParseOptions::default()).unwrap();
//! assert_eq!(file.datasets.len(), 3); // 151, 164, 58
//! let (back, _warnings) = file.recording("x.uff").unwrap();
//! assert_eq!(back.sample_rate_hz, 1000.0);
//! assert_eq!(back.channels[0].samples, vec![0.5, -1.0, 0.25]);
//! ```

use num_complex::Complex64;

use super::IoError;
use crate::Warning;
use crate::geometry::{CoordinateSystem, Element, Node, TraceLine};

mod dataset58;
mod nodes;
mod recording;
mod text;
pub mod write;

pub use recording::{direction_label, rate_from_increment};

use text::{Cursor, Line};

/// Datasets this reader understands (others are skipped with a warning).
pub const KNOWN_DATASETS: [u32; 10] = [15, 18, 55, 58, 82, 151, 164, 2411, 2412, 2420];

/// Largest number of points one dataset may declare that is read without a matching amount of
/// data in the file (a damaged count must not allocate gigabytes).
const MAX_PREALLOC: usize = 1 << 20;

/// How to read a file.
#[derive(Debug, Clone, Default, PartialEq)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct ParseOptions {
    /// UFF: skip a dataset that cannot be read (with a warning naming it) instead of failing.
    #[cfg_attr(feature = "cli", arg(long))]
    pub skip_bad_datasets: bool,
}

/// A whole file: its datasets in file order and what was noticed while reading.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct UffFile {
    /// The datasets, in file order.
    pub datasets: Vec<Dataset>,
    /// What was noticed while reading (skipped datasets, odd headers).
    pub warnings: Vec<Warning>,
}

/// One dataset: its number, where it starts, and what it holds.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// Dataset number (58 for 58 and 58b).
    pub number: u32,
    /// Line of its opening `-1`.
    pub line: u64,
    /// Whether it was the binary variant (58b).
    pub binary: bool,
    /// What the dataset holds.
    pub data: DatasetData,
}

impl Dataset {
    /// `58`, `58b`, `151`, ... as written in the file.
    pub fn type_name(&self) -> String {
        if self.binary {
            format!("{}b", self.number)
        } else {
            self.number.to_string()
        }
    }

    /// What it holds: the function type for 58 (`time response`, `FRF`, ...), else `header`,
    /// `units`, `nodes`, `coordinate systems`, `trace line`, `elements`, `mode shape` or `data
    /// at nodes`.
    pub fn kind(&self) -> &'static str {
        match &self.data {
            DatasetData::Function(f) => function_type_name(f.function_type),
            DatasetData::Header(_) => "header",
            DatasetData::Units(_) => "units",
            DatasetData::Nodes(_) => "nodes",
            DatasetData::CoordinateSystems(_) => "coordinate systems",
            DatasetData::TraceLine(_) => "trace line",
            DatasetData::Elements(_) => "elements",
            DatasetData::NodalData(d) if matches!(d.analysis_type, 2 | 3 | 7) => "mode shape",
            DatasetData::NodalData(_) => "data at nodes",
        }
    }

    /// `{number, type, name, line, binary}` for `info --json`.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "number": self.number,
            "type": self.kind(),
            "name": self.name(),
            "line": self.line,
            "binary": self.binary,
        })
    }

    /// A short name for listings (`info`): a function's ID line and DOF, a header's model name,
    /// counts of nodes or lines.
    pub fn name(&self) -> String {
        match &self.data {
            DatasetData::Function(f) => format!(
                "{} ({}, {} points)",
                f.channel_stem(),
                function_type_name(f.function_type),
                f.len()
            ),
            DatasetData::Header(h) => h.model_name.clone(),
            DatasetData::Units(u) => format!("units {} {}", u.code, u.description),
            DatasetData::Nodes(n) => format!("{} nodes", n.len()),
            DatasetData::CoordinateSystems(c) => format!("{} coordinate systems", c.len()),
            DatasetData::TraceLine(t) => format!("trace line {} {}", t.id, t.label),
            DatasetData::Elements(e) => format!("{} elements", e.len()),
            DatasetData::NodalData(d) => d.describe(),
        }
    }
}

/// The contents of a dataset.
#[derive(Debug, Clone, PartialEq)]
pub enum DatasetData {
    /// 58/58b: a function at a DOF (time response, spectrum, FRF, coherence, ...).
    Function(Box<Function>),
    /// 151: model and program header.
    Header(Header),
    /// 164: the unit system.
    Units(Units),
    /// 15 or 2411: nodes.
    Nodes(Vec<Node>),
    /// 18 or 2420: coordinate systems, in global coordinates.
    CoordinateSystems(Vec<CoordinateSystem>),
    /// 82: one trace line.
    TraceLine(TraceLine),
    /// 2412: elements.
    Elements(Vec<Element>),
    /// 55: data at nodes (mode shapes, operating shapes).
    NodalData(Box<NodalData>),
}

/// A response or reference degree of freedom: entity name, node and direction.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FunctionDof {
    /// Entity name (10 characters; `NONE` when unused).
    pub entity: String,
    /// Node label.
    pub node: i64,
    /// 0 scalar, 1..3 +X +Y +Z, 4..6 +RX +RY +RZ; negative for the opposite direction.
    pub direction: i64,
}

/// One of records 8 to 11: what an axis holds.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AxisInfo {
    /// Specific data type: 0 unknown, 1 general, 8 displacement, 11 velocity, 12 acceleration,
    /// 13 excitation force, 15 pressure, 17 time, 18 frequency, 21 sound pressure, ...
    pub data_type: i64,
    /// Exponents of length, force and temperature in the unit (0 0 0 for a pure number).
    pub length_exp: i64,
    /// Exponent of force in the unit.
    pub force_exp: i64,
    /// Exponent of temperature in the unit.
    pub temperature_exp: i64,
    /// Axis label as written in the file.
    pub label: String,
    /// Unit name as written in the file.
    pub unit: String,
}

/// Ordinate values of a function.
#[derive(Debug, Clone, PartialEq)]
pub enum Ordinate {
    /// Real values.
    Real(Vec<f64>),
    /// Complex values.
    Complex(Vec<Complex64>),
}

impl Ordinate {
    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            Ordinate::Real(v) => v.len(),
            Ordinate::Complex(v) => v.len(),
        }
    }

    /// Whether there are no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A dataset 58/58b: the 11 header records and the data.
#[derive(Debug, Clone, PartialEq)]
pub struct Function {
    /// Records 1-5: ID lines (record 3 usually holds the date).
    pub id: [String; 5],
    /// 0 general, 1 time response, 2 auto spectrum, 3 cross spectrum, 4 FRF, 5 transmissibility,
    /// 6 coherence, 7 auto correlation, 8 cross correlation, 9 PSD, 10 ESD, 11 probability
    /// density, 12 spectrum, 13 cumulative frequency, 14 peaks valley, 15 stress/cycles,
    /// 16 strain/cycles, 17 orbit, 18 mode indicator function, 19 force pattern, 20 partial
    /// power, 21 partial coherence, 22 eigenvalue, 23 eigenvector, 24 shock response spectrum,
    /// 25 finite impulse response filter, 26 multiple coherence, 27 order function.
    pub function_type: i64,
    /// Function identification number (record 6).
    pub function_id: i64,
    /// Version or sequence number.
    pub version: i64,
    /// Load case identification number.
    pub load_case: i64,
    /// The response DOF.
    pub response: FunctionDof,
    /// The reference (excitation) DOF.
    pub reference: FunctionDof,
    /// 2 real single, 4 real double, 5 complex single, 6 complex double.
    pub ordinate_type: i64,
    /// Record 7: even abscissa spacing (else the abscissa values are stored with the data).
    pub even: bool,
    /// First abscissa value (s or Hz).
    pub abscissa_min: f64,
    /// Abscissa increment (s or Hz) for even spacing.
    pub abscissa_inc: f64,
    /// Half a unit in the last digit the abscissa increment was printed with (its precision).
    pub abscissa_inc_resolution: f64,
    /// Z-axis value (record 7).
    pub z_value: f64,
    /// Record 8: the abscissa axis.
    pub abscissa: AxisInfo,
    /// Record 9: the ordinate (numerator) axis.
    pub ordinate: AxisInfo,
    /// Record 10: the ordinate denominator axis.
    pub denominator: AxisInfo,
    /// Record 11: the z axis.
    pub z_axis: AxisInfo,
    /// Abscissa values when the spacing is uneven.
    pub x: Option<Vec<f64>>,
    /// The ordinate values.
    pub values: Ordinate,
}

impl Function {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Whether it has no points.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// The abscissa value of point `i`.
    pub fn abscissa_at(&self, i: usize) -> f64 {
        match &self.x {
            Some(x) => x[i],
            None => self.abscissa_min + i as f64 * self.abscissa_inc,
        }
    }

    /// Whether the data is single precision (ordinate types 2 and 5).
    pub fn single_precision(&self) -> bool {
        matches!(self.ordinate_type, 2 | 5)
    }

    /// `ID line 1` and the response DOF (`node` + direction), the base of channel names. A
    /// file modalkit wrote (ID line 5 `modalkit ...`) holds the whole name in ID line 1; a DOF of
    /// node 0, direction 0 (none) adds nothing.
    pub fn channel_stem(&self) -> String {
        let id = &self.id[0];
        let named = !id.is_empty() && !id.eq_ignore_ascii_case("NONE");
        if named
            && (self.id[4].starts_with("modalkit")
                || (self.response.node == 0 && self.response.direction == 0))
        {
            return id.clone();
        }
        let dof = format!(
            "{}{}",
            self.response.node,
            direction_label(self.response.direction)
        );
        if !named { dof } else { format!("{id} {dof}") }
    }
}

/// Name of a function type (record 6 field 1).
pub fn function_type_name(t: i64) -> &'static str {
    match t {
        0 => "general",
        1 => "time response",
        2 => "auto spectrum",
        3 => "cross spectrum",
        4 => "FRF",
        5 => "transmissibility",
        6 => "coherence",
        7 => "auto correlation",
        8 => "cross correlation",
        9 => "PSD",
        10 => "ESD",
        12 => "spectrum",
        18 => "mode indicator function",
        26 => "multiple coherence",
        27 => "order function",
        _ => "other function",
    }
}

/// Dataset 151: where the model came from.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Header {
    /// Model file name.
    pub model_name: String,
    /// Model file description.
    pub description: String,
    /// Program that created the database.
    pub db_app: String,
    /// The lines after the application line: creation date and version, save date, program,
    /// write date (kept as text).
    pub dates: Vec<String>,
    /// Program that wrote the file.
    pub program: String,
}

/// Dataset 164: the unit system and its factors.
#[derive(Debug, Clone, PartialEq)]
pub struct Units {
    /// 1 SI (m, kg, s), 2 BG, 3 MG, 4 BA, 5 MM (mm, t), 6 CM, 7 IN, 8 GM, 9 user, 10 MN.
    pub code: i64,
    /// Name of the unit system.
    pub description: String,
    /// 1 absolute, 2 relative temperature.
    pub temperature_mode: i64,
    /// Factors that convert the file's units to SI by division: length, force, temperature,
    /// temperature offset (UFF convention: SI = file value / factor).
    pub length: f64,
    /// Force factor.
    pub force: f64,
    /// Temperature factor.
    pub temperature: f64,
    /// Temperature offset.
    pub temperature_offset: f64,
}

impl Units {
    /// SI, factors 1.
    pub fn si() -> Self {
        Units {
            code: 1,
            description: "SI".into(),
            temperature_mode: 2,
            length: 1.0,
            force: 1.0,
            temperature: 1.0,
            temperature_offset: 273.15,
        }
    }

    /// The factor that turns a value with these length and force exponents into SI.
    pub fn to_si(&self, length_exp: i64, force_exp: i64) -> f64 {
        let e = |f: f64, k: i64| if k == 0 { 1.0 } else { f.powi(-(k as i32)) };
        e(self.length, length_exp) * e(self.force, force_exp)
    }
}

/// Dataset 55: data at nodes, e.g. one mode shape.
#[derive(Debug, Clone, PartialEq)]
pub struct NodalData {
    /// Records 1-5: ID lines.
    pub id: [String; 5],
    /// 0 unknown, 1 structural, 2 heat transfer, 3 fluid flow.
    pub model_type: i64,
    /// 0 unknown, 1 static, 2 normal mode, 3 complex eigenvalue first order, 4 transient,
    /// 5 frequency response, 6 buckling, 7 complex eigenvalue second order.
    pub analysis_type: i64,
    /// 0 unknown, 1 scalar, 2 3 DOF translation, 3 6 DOF translation and rotation, ...
    pub data_characteristic: i64,
    /// Specific data type (as for a function's axes: 8 displacement, 12 acceleration, ...).
    pub specific_data_type: i64,
    /// 2 real, 5 complex.
    pub data_type: i64,
    /// Values per node.
    pub values_per_node: usize,
    /// Record 7's integers after the two counts (e.g. load case, mode number).
    pub ints: Vec<i64>,
    /// Record 8's reals (e.g. frequency, modal mass, damping ratios; or the eigenvalue).
    pub reals: Vec<f64>,
    /// Node labels, one per node with data.
    pub nodes: Vec<i64>,
    /// `values_per_node` values per node, node after node.
    pub values: Vec<Complex64>,
}

impl NodalData {
    /// Mode number (normal and complex modes), else the second integer.
    pub fn mode_number(&self) -> i64 {
        self.ints.get(1).copied().unwrap_or(0)
    }

    /// Frequency in Hz: record 8's first real for normal modes and frequency responses; from
    /// the eigenvalue lambda (rad/s) for complex modes.
    pub fn frequency_hz(&self) -> f64 {
        match self.analysis_type {
            3 | 7 => self.eigenvalue().norm() / (2.0 * std::f64::consts::PI),
            _ => self.reals.first().copied().unwrap_or(f64::NAN),
        }
    }

    /// Viscous damping ratio: record 8's third real for normal modes, -Re(lambda)/|lambda| for
    /// complex modes; NaN otherwise.
    pub fn zeta(&self) -> f64 {
        match self.analysis_type {
            2 => self.reals.get(2).copied().unwrap_or(f64::NAN),
            3 | 7 => {
                let l = self.eigenvalue();
                if l.norm() > 0.0 {
                    -l.re / l.norm()
                } else {
                    f64::NAN
                }
            }
            _ => f64::NAN,
        }
    }

    /// Modal mass (normal modes, when not 0).
    pub fn modal_mass(&self) -> Option<f64> {
        match (self.analysis_type, self.reals.get(1)) {
            (2, Some(&m)) if m != 0.0 => Some(m),
            _ => None,
        }
    }

    fn eigenvalue(&self) -> Complex64 {
        Complex64::new(
            self.reals.first().copied().unwrap_or(0.0),
            self.reals.get(1).copied().unwrap_or(0.0),
        )
    }

    fn describe(&self) -> String {
        match self.analysis_type {
            2 | 3 | 7 => format!(
                "mode {} at {:.6} Hz ({} nodes)",
                self.mode_number(),
                self.frequency_hz(),
                self.nodes.len()
            ),
            _ => format!(
                "data at {} nodes (analysis type {})",
                self.nodes.len(),
                self.analysis_type
            ),
        }
    }
}

/// Reads a whole UFF file held in memory; `name` appears in messages. This is also the entry
/// point for fuzzing: any bytes give a result or an error, never a panic.
///
/// ```
/// use modalkit::io::uff::{self, DatasetData, ParseOptions};
/// let text = "    -1\n    15\n         1         0         0         0  1.00000E+00  2.00000E+00  3.00000E+00\n    -1\n    -1\n  9999\nwhatever\n    -1\n";
/// let f = uff::parse(text.as_bytes(), "g.unv", &ParseOptions::default()).unwrap();
/// assert_eq!(f.datasets.len(), 1);
/// let DatasetData::Nodes(nodes) = &f.datasets[0].data else { panic!() };
/// assert_eq!(nodes[0].xyz, [1.0, 2.0, 3.0]);
/// assert_eq!(f.warnings[0].code, "uff-unknown-dataset");
/// assert!(f.warnings[0].message.contains("9999") && f.warnings[0].message.contains("line 5"));
/// ```
pub fn parse(bytes: &[u8], name: &str, opts: &ParseOptions) -> Result<UffFile, IoError> {
    let mut cur = Cursor::new(bytes);
    let mut file = UffFile::default();
    let mut stray: Option<(u64, usize)> = None;
    // Line of the last closing delimiter (a dataset number right after it means one is missing).
    let mut last_close: Option<u64> = None;
    while let Some(line) = cur.next_line() {
        if !text::is_delimiter(line.text) {
            if last_close == Some(line.number.saturating_sub(1))
                && let Some((number, _, _)) = dataset_number(line.text)
            {
                let e = err(
                    name,
                    line.number,
                    format!(
                        "line {} reads like the number line of a dataset {number}, but no `    -1` line opens it: the dataset before it is missing its closing delimiter, so its end is unknown",
                        line.number
                    ),
                    Some(
                        "add the missing `    -1` line; with `skip_bad_datasets` the datasets that can be read are kept",
                    ),
                );
                if !opts.skip_bad_datasets {
                    return Err(e);
                }
                file.warnings.push(Warning::new(
                    crate::io::codes::UFF_DATASET_SKIPPED,
                    format!("{e}; skipped"),
                ));
            }
            if !text::trim(line.text).is_empty() {
                let s = stray.get_or_insert((line.number, 0));
                s.1 += 1;
            }
            continue;
        }
        let start = line.number;
        let Some(head) = cur.next_line() else {
            if file.datasets.is_empty() {
                return Err(err(name, start, "the file ends after a `-1` line", None));
            }
            break;
        };
        let Some((number, binary, _)) = dataset_number(head.text) else {
            // Two delimiters in a row (some writers double them) or text: look for the next.
            if !text::is_delimiter(head.text) && !text::trim(head.text).is_empty() {
                let s = stray.get_or_insert((head.number, 0));
                s.1 += 1;
            } else if text::is_delimiter(head.text) {
                // `-1 -1`: the second may open the next dataset.
                cur.pos = head.offset;
                cur.line = head.number;
            }
            continue;
        };
        let ds = DsCtx {
            file: name,
            number,
            start,
        };
        let result = if number == 58 && binary {
            dataset58::read_binary(&mut cur, &ds, head, &mut file.warnings)
        } else if number == 58 {
            dataset58::read_ascii(&mut cur, &ds).map(|f| Some(DatasetData::Function(Box::new(f))))
        } else {
            match body(&mut cur, &ds) {
                Ok(lines) => read_ascii(&ds, &lines, &mut file.warnings),
                Err(e) => Err(e),
            }
        };
        last_close = Some(cur.line.saturating_sub(1));
        match result {
            Ok(Some(data)) => file.datasets.push(Dataset {
                number,
                line: start,
                binary,
                data,
            }),
            Ok(None) => {}
            Err(e) if opts.skip_bad_datasets => {
                file.warnings.push(Warning::new(
                    crate::io::codes::UFF_DATASET_SKIPPED,
                    format!("dataset {number} at line {start} skipped: {e}"),
                ));
                // Resynchronize on the next delimiter line.
                skip_to_delimiter(&mut cur);
            }
            Err(e) => return Err(e),
        }
    }
    if let Some((line, count)) = stray {
        file.warnings.push(Warning::new(
            crate::io::codes::UFF_STRAY_TEXT,
            format!(
                "{count} line(s) outside any dataset ignored (first at line {line}); datasets start and end with a `    -1` line"
            ),
        ));
    }
    if file.datasets.is_empty() && !file.warnings.iter().any(|w| w.code.starts_with("uff-")) {
        return Err(IoError::Invalid {
            path: name.to_string(),
            problem: "no UFF dataset found (a dataset starts with a line `    -1` followed by its number)".into(),
            hint: Some("check that this is a Universal File Format (.uff/.unv) file".into()),
        });
    }
    Ok(file)
}

/// Number, binary flag and the rest of a dataset's number line (`    58b     1 ...`).
fn dataset_number(line: &[u8]) -> Option<(u32, bool, &[u8])> {
    let t = text::trim(line);
    let digits = t.iter().take_while(|b| b.is_ascii_digit()).count();
    if digits == 0 || digits > 6 {
        return None;
    }
    let number: u32 = std::str::from_utf8(&t[..digits]).ok()?.parse().ok()?;
    let rest = &t[digits..];
    let binary = matches!(rest.first(), Some(b'b' | b'B'));
    let rest = if binary { &rest[1..] } else { rest };
    if !binary && !text::trim(rest).is_empty() {
        return None;
    }
    Some((number, binary, rest))
}

/// Which dataset is being read, for messages.
pub(crate) struct DsCtx<'a> {
    pub file: &'a str,
    pub number: u32,
    pub start: u64,
}

impl DsCtx<'_> {
    /// An error on a line of this dataset.
    pub fn at(&self, line: u64, problem: impl std::fmt::Display) -> IoError {
        err(
            self.file,
            line,
            format!(
                "dataset {} (starting at line {}): {problem}",
                self.number, self.start
            ),
            Some("fix or remove that dataset; with `skip_bad_datasets` the others are kept"),
        )
    }

    /// An error at a column of a line (a field).
    pub fn field(&self, line: &Line, column: usize, what: &str, raw: &[u8]) -> IoError {
        self.at(
            line.number,
            format!(
                "column {column}: {what}: `{}` is not a number",
                text::text(raw)
            ),
        )
    }

    /// An error about data bytes at a byte offset.
    pub fn at_byte(&self, line: u64, offset: usize, problem: impl std::fmt::Display) -> IoError {
        self.at(line, format!("byte offset {offset}: {problem}"))
    }
}

fn err(path: &str, line: u64, problem: impl Into<String>, hint: Option<&str>) -> IoError {
    IoError::Line {
        path: path.to_string(),
        line,
        problem: problem.into(),
        hint: hint.map(str::to_string),
    }
}

/// The lines of an ASCII dataset up to (not including) its closing `-1`.
fn body<'a>(cur: &mut Cursor<'a>, ds: &DsCtx) -> Result<Vec<Line<'a>>, IoError> {
    let mut lines = Vec::new();
    loop {
        match cur.next_line() {
            Some(l) if text::is_delimiter(l.text) => return Ok(lines),
            Some(l) => lines.push(l),
            None => return Err(unterminated(cur, ds)),
        }
    }
}

/// The error for a dataset the file ends inside (the cursor is at the end).
pub(crate) fn unterminated(cur: &Cursor, ds: &DsCtx) -> IoError {
    ds.at(
        cur.line.saturating_sub(1).max(ds.start),
        "the file ends before the dataset's closing `    -1` line (truncated, or the delimiter is missing)",
    )
}

/// Reads lines through the next delimiter; false when the file ends first.
pub(crate) fn skip_past_delimiter(cur: &mut Cursor) -> bool {
    while let Some(l) = cur.next_line() {
        if text::is_delimiter(l.text) {
            return true;
        }
    }
    false
}

fn skip_to_delimiter(cur: &mut Cursor) {
    while let Some(l) = cur.next_line() {
        if text::is_delimiter(l.text) {
            // Leave the delimiter to open the next dataset if a number follows it.
            let save = (cur.pos, cur.line);
            match cur.next_line() {
                Some(n) if dataset_number(n.text).is_some() => {
                    cur.pos = l.offset;
                    cur.line = l.number;
                }
                _ => {
                    cur.pos = save.0;
                    cur.line = save.1;
                }
            }
            return;
        }
    }
}

fn read_ascii(
    ds: &DsCtx,
    lines: &[Line],
    warnings: &mut Vec<Warning>,
) -> Result<Option<DatasetData>, IoError> {
    Ok(Some(match ds.number {
        15 => DatasetData::Nodes(nodes::read15(ds, lines)?),
        2411 => DatasetData::Nodes(nodes::read2411(ds, lines)?),
        18 => DatasetData::CoordinateSystems(nodes::read18(ds, lines)?),
        2420 => DatasetData::CoordinateSystems(nodes::read2420(ds, lines)?),
        82 => DatasetData::TraceLine(nodes::read82(ds, lines)?),
        2412 => DatasetData::Elements(nodes::read2412(ds, lines)?),
        55 => DatasetData::NodalData(Box::new(nodes::read55(ds, lines)?)),
        151 => DatasetData::Header(nodes::read151(lines)),
        164 => DatasetData::Units(nodes::read164(ds, lines)?),
        n => {
            warnings.push(Warning::new(
                crate::io::codes::UFF_UNKNOWN_DATASET,
                format!(
                    "dataset {n} at line {} is not read by modalkit (it reads {}); skipped",
                    ds.start,
                    KNOWN_DATASETS.map(|d| d.to_string()).join(", ")
                ),
            ));
            return Ok(None);
        }
    }))
}

/// Whether bytes look like a UFF file: the first non-blank line is a `-1` delimiter.
/// Whether a path names a UFF file by its extension (`.uff`, `.unv`, `.uf`, any case).
///
/// ```
/// assert!(modalkit::io::uff::is_uff_path(std::path::Path::new("frf.UNV")));
/// assert!(!modalkit::io::uff::is_uff_path(std::path::Path::new("frf.csv")));
/// ```
pub fn is_uff_path(path: &std::path::Path) -> bool {
    let lower = path.display().to_string().to_ascii_lowercase();
    [".uff", ".unv", ".uf"].iter().any(|e| lower.ends_with(e))
}

/// Whether the first non-blank line is the `-1` delimiter that opens every UFF dataset.
pub fn looks_like_uff(head: &[u8]) -> bool {
    let mut c = Cursor::new(head);
    while let Some(l) = c.next_line() {
        let t = text::trim(l.text);
        if !t.is_empty() {
            return t == b"-1";
        }
    }
    false
}

pub(crate) fn prealloc(n: usize) -> usize {
    n.min(MAX_PREALLOC)
}
