//! The test description: a TOML file that says where the points are (geometry), which sensor
//! is which (sensitivity, unit), and which channel of which file is which node and direction.
//!
//! The keys are listed in `docs/campaign.md`; every problem is an error that names the key's
//! line in the TOML file (and the measurement it belongs to).
//!
//! ```
//! use modalkit::campaign::parse_description as parse;
//! let text = r#"
//! [geometry]
//! nodes = [[1, 0.0, 0.0, 0.0], [2, 0.1, 0.0, 0.0]]
//! lines = [[1, 2]]
//! [[measurement]]
//! file = "point02.csv"
//! reference = { channel = "force", node = 2, direction = "+Z" }
//! responses = [{ channel = "acc", node = 1, direction = "-Z" }]
//! "#;
//! let d = parse(text, std::path::Path::new("test.toml")).unwrap();
//! assert_eq!(d.geometry.nodes.len(), 2);
//! assert_eq!(d.measurements[0].responses[0].dof.direction.sign, -1.0);
//! ```

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use toml::Spanned;

use super::CampaignError;
use crate::geometry::{CoordinateSystem, Geometry, Node, TraceLine, cross, dot};

/// Most measurements one description may list (each is at least one file read whole).
pub const MAX_MEASUREMENTS: usize = 10_000;

/// Most files one glob may match.
pub const MAX_FILES_PER_GLOB: usize = 10_000;

/// A direction along a global (or the node's displacement system's) axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Direction {
    /// 0 = X, 1 = Y, 2 = Z.
    pub axis: usize,
    /// +1 or -1.
    pub sign: f64,
}

impl Direction {
    /// Parses `+X -X +Y -Y +Z -Z` (also `X`, lower case).
    ///
    /// ```
    /// use modalkit::campaign::Direction;
    /// assert_eq!(Direction::parse("-y").unwrap().axis, 1);
    /// assert!(Direction::parse("+W").is_none());
    /// ```
    pub fn parse(text: &str) -> Option<Direction> {
        let t = text.trim().to_ascii_uppercase();
        let (sign, axis) = match t.as_bytes() {
            [b'+', a] => (1.0, *a),
            [b'-', a] => (-1.0, *a),
            [a] => (1.0, *a),
            _ => return None,
        };
        let axis = match axis {
            b'X' => 0,
            b'Y' => 1,
            b'Z' => 2,
            _ => return None,
        };
        Some(Direction { axis, sign })
    }

    /// `+X`, `-Z`, ...
    pub fn label(&self) -> String {
        format!(
            "{}{}",
            if self.sign < 0.0 { '-' } else { '+' },
            axis_name(self.axis)
        )
    }
}

/// `X`, `Y` or `Z`.
pub fn axis_name(axis: usize) -> char {
    ['X', 'Y', 'Z'].get(axis).copied().unwrap_or('?')
}

/// A node and a direction: one degree of freedom.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Dof {
    /// The node's id in the geometry.
    pub node: i64,
    /// The axis and its sign (of the node's csys when it has one).
    pub direction: Direction,
}

impl Dof {
    /// The same DOF ignoring the sign (node and axis).
    pub fn key(&self) -> (i64, usize) {
        (self.node, self.direction.axis)
    }

    /// `11+Z`.
    pub fn label(&self) -> String {
        format!("{}{}", self.node, self.direction.label())
    }
}

/// A sensor's calibration: `sensitivity` mV per `unit`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sensor {
    /// The sensor's name in `[sensors]`.
    pub name: String,
    /// Sensitivity, mV per `unit`.
    pub sensitivity_mv_per_unit: f64,
    /// The physical unit the sensitivity refers to (`m/s^2`, `g`, `N`, ...).
    pub unit: String,
}

/// One channel of a measurement file and what it measures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelRole {
    /// Channel name or 1-based number, as in the file.
    pub channel: String,
    /// The DOF it measures.
    pub dof: Dof,
    /// The sensor's name in `[sensors]`, when the record is in volts.
    pub sensor: Option<String>,
}

/// One `[[measurement]]`: its files (a glob expanded, sorted) and channel roles.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Measurement {
    /// 1-based number in the description.
    pub number: usize,
    /// Line of its `[[measurement]]` entry (its `file` key).
    pub line: usize,
    /// The `file` value as written.
    pub file_pattern: String,
    /// The files it matched.
    pub files: Vec<PathBuf>,
    /// The force (hammer) or shaker-drive channels: one, or several (MIMO).
    pub references: Vec<ChannelRole>,
    /// The response channels and their DOFs.
    pub responses: Vec<ChannelRole>,
}

impl Measurement {
    /// `measurement 3 (point03.csv)`.
    pub fn label(&self) -> String {
        format!("measurement {} ({})", self.number, self.file_pattern)
    }
}

/// The `[frf]` settings shared by every measurement, named as the `frf` command's flags.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default, schemars::JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct FrfOptions {
    /// `none`, `hann` or `force-exponential` (impact).
    pub window: Option<String>,
    /// `impact` or `random`.
    pub excitation: Option<String>,
    /// `H1` or `H2`.
    pub estimator: Option<String>,
    /// Impact frame length, s.
    pub frame: Option<f64>,
    /// Part of the frame before the trigger, s.
    pub pretrigger: Option<f64>,
    /// Force window length after the pulse start, s.
    pub force_window: Option<f64>,
    /// Exponential window value at the end of the frame (with `force-exponential`).
    pub exponential_end: Option<f64>,
    /// Trigger level in noise standard deviations above the force baseline.
    pub trigger_level: Option<f64>,
    /// Welch segment length (random excitation).
    pub nperseg: Option<usize>,
    /// Welch segment overlap in samples (random excitation).
    pub noverlap: Option<usize>,
    /// The band the modes are fitted in, `[lo, hi]` Hz.
    pub band: Option<[f64; 2]>,
    /// Model orders of the LSCF fit, `[lo, hi]`.
    pub orders: Option<[usize; 2]>,
}

/// The whole description, checked and resolved (globs expanded, units converted to SI).
#[derive(Debug, Clone, PartialEq)]
pub struct TestDescription {
    /// The TOML file.
    pub path: PathBuf,
    /// The test's name.
    pub name: String,
    /// Nodes, lines and coordinate systems, lengths in m.
    pub geometry: Geometry,
    /// The UFF file the geometry came from, if any.
    pub geometry_file: Option<PathBuf>,
    /// The sensors by name.
    pub sensors: BTreeMap<String, Sensor>,
    /// The `[frf]` settings shared by every measurement.
    pub frf: FrfOptions,
    /// The measurements, in the order they are listed.
    pub measurements: Vec<Measurement>,
}

// ---------------------------------------------------------------------------------------------
// The raw TOML shape.

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    test: Option<RawTest>,
    units: Option<RawUnits>,
    geometry: Option<RawGeometry>,
    #[serde(default)]
    sensors: BTreeMap<String, Spanned<RawSensor>>,
    frf: Option<FrfOptions>,
    #[serde(default)]
    measurement: Vec<Spanned<RawMeasurement>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTest {
    name: Option<String>,
    #[serde(default)]
    #[allow(dead_code)]
    description: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawUnits {
    length: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGeometry {
    file: Option<Spanned<String>>,
    nodes: Option<Vec<Spanned<Vec<toml::Value>>>>,
    lines: Option<Vec<Spanned<Vec<i64>>>>,
    csys: Option<Vec<Spanned<RawCsys>>>,
}

/// A local coordinate system for the directions at a node: `{ id, axes }`, the rows of `axes`
/// the local x, y and z unit vectors in global coordinates (as UFF 2420 stores them).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCsys {
    id: Spanned<i64>,
    axes: Spanned<Vec<Vec<f64>>>,
}

/// How far from orthonormal (and right-handed) a csys' axes may be.
const AXES_TOLERANCE: f64 = 1e-6;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSensor {
    sensitivity: f64,
    unit: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMeasurement {
    file: Spanned<String>,
    reference: Option<Spanned<RawChannel>>,
    references: Option<Vec<Spanned<RawChannel>>>,
    #[serde(default)]
    responses: Vec<Spanned<RawChannel>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawChannel {
    channel: Spanned<toml::Value>,
    node: Spanned<i64>,
    direction: Spanned<String>,
    sensor: Option<Spanned<String>>,
}

/// 1-based line of a byte offset.
fn line_of(text: &str, offset: usize) -> usize {
    text.as_bytes()[..offset.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

struct Ctx<'a> {
    text: &'a str,
    path: &'a Path,
}

impl Ctx<'_> {
    fn err(&self, span: Range<usize>, message: String, hint: &str) -> CampaignError {
        CampaignError::Description {
            path: self.path.display().to_string(),
            line: line_of(self.text, span.start),
            message,
            hint: hint.to_string(),
        }
    }
}

/// Reads and resolves the description at `path` (globs relative to its folder).
pub fn read(path: &Path) -> Result<TestDescription, CampaignError> {
    let bytes = std::fs::read(path).map_err(|e| CampaignError::Read {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    let text = String::from_utf8(bytes).map_err(|e| CampaignError::Description {
        path: path.display().to_string(),
        line: line_of(
            &String::from_utf8_lossy(e.as_bytes()),
            e.utf8_error().valid_up_to(),
        ),
        message: "the test description is not UTF-8 text".into(),
        hint: "save the TOML file as UTF-8".into(),
    })?;
    let mut d = parse(&text, path)?;
    resolve_files(&text, path, &mut d)?;
    Ok(d)
}

/// Parses and checks a description's text (`path` names it in errors and is the base for
/// relative paths). Files are not looked for: [`read`] expands the globs.
pub fn parse(text: &str, path: &Path) -> Result<TestDescription, CampaignError> {
    let cx = Ctx { text, path };
    let raw: Raw = toml::from_str(text).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        cx.err(
            span,
            e.message().trim().to_string(),
            "see docs/campaign.md for the keys of a test description",
        )
    })?;
    let base = path.parent().unwrap_or(Path::new(""));
    let length_to_m = match raw.units.as_ref().and_then(|u| u.length.as_ref()) {
        None => 1.0,
        Some(s) => match s.get_ref().trim() {
            "m" => 1.0,
            "mm" => 1e-3,
            "cm" => 1e-2,
            "in" => 0.0254,
            "ft" => 0.3048,
            other => {
                return Err(cx.err(
                    s.span(),
                    format!("[units] length '{other}' is not a length unit modalkit knows"),
                    "use m, mm, cm, in or ft",
                ));
            }
        },
    };
    let (geometry, geometry_file) = geometry(&cx, raw.geometry.as_ref(), base, length_to_m)?;
    let mut sensors = BTreeMap::new();
    for (name, s) in &raw.sensors {
        let r = s.get_ref();
        if !(r.sensitivity.is_finite() && r.sensitivity > 0.0) {
            return Err(cx.err(
                s.span(),
                format!(
                    "sensor '{name}': sensitivity must be a positive number of mV per {}, got {}",
                    r.unit, r.sensitivity
                ),
                "e.g. sensitivity = 10.2 with unit = \"m/s^2\" for 10.2 mV/(m/s^2)",
            ));
        }
        if super::units::to_si(&r.unit).is_none() {
            return Err(cx.err(
                s.span(),
                format!(
                    "sensor '{name}': unit '{}' is not one modalkit knows",
                    r.unit
                ),
                "use N, kN, lbf, m/s^2, g, mm/s^2, m/s, mm/s, m or mm",
            ));
        }
        sensors.insert(
            name.clone(),
            Sensor {
                name: name.clone(),
                sensitivity_mv_per_unit: r.sensitivity,
                unit: r.unit.clone(),
            },
        );
    }
    if raw.measurement.is_empty() {
        return Err(cx.err(
            0..0,
            "the test description lists no [[measurement]]".into(),
            "add one [[measurement]] per file (or glob) with its reference and responses",
        ));
    }
    if raw.measurement.len() > MAX_MEASUREMENTS {
        return Err(cx.err(
            raw.measurement[MAX_MEASUREMENTS].span(),
            format!("more than {MAX_MEASUREMENTS} measurements"),
            "split the test into several descriptions",
        ));
    }
    let mut measurements = Vec::with_capacity(raw.measurement.len());
    for (i, m) in raw.measurement.iter().enumerate() {
        let number = i + 1;
        let r = m.get_ref();
        let label = format!("measurement {number} ({})", r.file.get_ref());
        let refs: Vec<&Spanned<RawChannel>> = match (&r.reference, &r.references) {
            (Some(one), None) => vec![one],
            (None, Some(many)) if !many.is_empty() => many.iter().collect(),
            (Some(_), Some(_)) => {
                return Err(cx.err(
                    m.span(),
                    format!("{label} has both 'reference' and 'references'"),
                    "give one reference as 'reference = {...}' or several as 'references = [...]'",
                ));
            }
            _ => {
                return Err(cx.err(
                    r.file.span(),
                    format!("{label} has no reference (force or shaker drive channel)"),
                    "add reference = { channel = \"force\", node = N, direction = \"+Z\" }",
                ));
            }
        };
        if r.responses.is_empty() {
            return Err(cx.err(
                r.file.span(),
                format!("{label} has no responses"),
                "add responses = [{ channel = \"acc\", node = N, direction = \"+Z\" }]",
            ));
        }
        let role = |c: &Spanned<RawChannel>| -> Result<ChannelRole, CampaignError> {
            let c = c.get_ref();
            let channel = match c.channel.get_ref() {
                toml::Value::String(s) => s.clone(),
                toml::Value::Integer(n) if *n >= 1 => n.to_string(),
                _ => {
                    return Err(cx.err(
                        c.channel.span(),
                        format!("{label}: 'channel' must be a channel name or a number from 1"),
                        "e.g. channel = \"acc\" or channel = 2",
                    ));
                }
            };
            let direction = Direction::parse(c.direction.get_ref()).ok_or_else(|| {
                cx.err(
                    c.direction.span(),
                    format!(
                        "{label}: direction '{}' is not one of +X -X +Y -Y +Z -Z",
                        c.direction.get_ref()
                    ),
                    "write the axis the sensor (or hammer) points along, e.g. \"+Z\"",
                )
            })?;
            let node = *c.node.get_ref();
            if !geometry.nodes.is_empty() && geometry.node(node).is_none() {
                return Err(cx.err(
                    c.node.span(),
                    format!("{label}: node {node} is not defined in [geometry]"),
                    "add the node to [geometry] nodes (or correct the node number)",
                ));
            }
            if let Some(s) = &c.sensor
                && !sensors.contains_key(s.get_ref())
            {
                return Err(cx.err(
                    s.span(),
                    format!(
                        "{label}: sensor '{}' is not defined in [sensors]",
                        s.get_ref()
                    ),
                    "add a [sensors.NAME] table with sensitivity and unit",
                ));
            }
            Ok(ChannelRole {
                channel,
                dof: Dof { node, direction },
                sensor: c.sensor.as_ref().map(|s| s.get_ref().clone()),
            })
        };
        let references = refs.into_iter().map(role).collect::<Result<Vec<_>, _>>()?;
        let responses = r
            .responses
            .iter()
            .map(role)
            .collect::<Result<Vec<_>, _>>()?;
        let mut seen: Vec<&str> = Vec::new();
        for c in references.iter().chain(&responses) {
            if seen.iter().any(|s| s.eq_ignore_ascii_case(&c.channel)) {
                return Err(cx.err(
                    r.file.span(),
                    format!("{label}: channel '{}' is given two roles", c.channel),
                    "each channel is either the reference or one response",
                ));
            }
            seen.push(&c.channel);
        }
        measurements.push(Measurement {
            number,
            line: line_of(text, r.file.span().start),
            file_pattern: r.file.get_ref().clone(),
            files: Vec::new(),
            references,
            responses,
        });
    }
    Ok(TestDescription {
        path: path.to_path_buf(),
        name: raw
            .test
            .and_then(|t| t.name)
            .unwrap_or_else(|| path.display().to_string()),
        geometry,
        geometry_file,
        sensors,
        frf: raw.frf.unwrap_or_default(),
        measurements,
    })
}

fn geometry(
    cx: &Ctx,
    raw: Option<&RawGeometry>,
    base: &Path,
    to_m: f64,
) -> Result<(Geometry, Option<PathBuf>), CampaignError> {
    let mut g = Geometry::default();
    let Some(raw) = raw else {
        return Ok((g, None));
    };
    let mut file = None;
    if let Some(f) = &raw.file {
        if raw.nodes.is_some() {
            return Err(cx.err(
                f.span(),
                "[geometry] has both 'file' and 'nodes'".into(),
                "give the geometry either as a UFF file or as nodes in the TOML",
            ));
        }
        let p = base.join(f.get_ref());
        let bytes = std::fs::read(&p).map_err(|e| {
            cx.err(
                f.span(),
                format!("cannot read the geometry file '{}': {e}", p.display()),
                "give the path relative to the test description's folder",
            )
        })?;
        let uff = crate::io::uff::parse(
            &bytes,
            &p.display().to_string(),
            &crate::io::uff::ParseOptions::default(),
        )
        .map_err(|e| {
            cx.err(
                f.span(),
                format!("the geometry file '{}': {e}", p.display()),
                "a geometry file is UFF with datasets 15/2411 (nodes), 18/2420 and 82",
            )
        })?;
        g = uff.geometry();
        if g.nodes.is_empty() {
            return Err(cx.err(
                f.span(),
                format!(
                    "the geometry file '{}' holds no nodes (15 or 2411)",
                    p.display()
                ),
                "a geometry file is UFF with datasets 15/2411 (nodes), 18/2420 and 82",
            ));
        }
        file = Some(p);
    }
    for c in raw.csys.iter().flatten() {
        let r = c.get_ref();
        let id = *r.id.get_ref();
        if id < 1 || g.system(id).is_some() {
            return Err(cx.err(
                r.id.span(),
                format!("[geometry] csys id {id}: ids are integers from 1, each used once"),
                "e.g. csys = [{ id = 1, axes = [[0, 0, -1], [0, 1, 0], [1, 0, 0]] }]",
            ));
        }
        let axes = csys_axes(r.axes.get_ref()).map_err(|why| {
            cx.err(
                r.axes.span(),
                format!("[geometry] csys {id}: {why}"),
                "axes = [[x], [y], [z]]: the local x, y and z unit vectors in global \
                 coordinates, at right angles and right-handed",
            )
        })?;
        g.coordinate_systems.push(CoordinateSystem {
            id,
            kind: 0,
            name: format!("csys {id}"),
            axes,
            origin: [0.0; 3],
        });
    }
    for n in raw.nodes.iter().flatten() {
        let v = n.get_ref();
        let num = |x: &toml::Value| match x {
            toml::Value::Integer(i) => Some(*i as f64),
            toml::Value::Float(f) if f.is_finite() => Some(*f),
            _ => None,
        };
        let id = match v.first() {
            Some(toml::Value::Integer(i)) if *i >= 1 => *i,
            _ => {
                return Err(cx.err(
                    n.span(),
                    "[geometry] a node is [id, x, y, z] with an integer id from 1".into(),
                    "e.g. nodes = [[1, 0.0, 0.0, 0.0], [2, 0.1, 0.0, 0.0]]",
                ));
            }
        };
        let xyz: Vec<f64> = v.iter().skip(1).take(3).filter_map(num).collect();
        if !(v.len() == 4 || v.len() == 5) || xyz.len() != 3 {
            return Err(cx.err(
                n.span(),
                format!(
                    "[geometry] node {id}: expected [id, x, y, z] or [id, x, y, z, csys] with \
                     finite numbers"
                ),
                "e.g. [2, 0.1, 0.0, 0.0]",
            ));
        }
        // The fifth value: the csys its directions are given in (UFF's displacement system).
        let disp_cs = match v.get(4) {
            None => 0,
            Some(toml::Value::Integer(c)) if g.system(*c).is_some() => *c,
            Some(other) => {
                return Err(cx.err(
                    n.span(),
                    format!(
                        "[geometry] node {id}: csys {other} is not defined in [geometry] csys"
                    ),
                    "define it, e.g. csys = [{ id = 1, axes = [[0, 0, -1], [0, 1, 0], [1, 0, 0]] }]",
                ));
            }
        };
        if g.node(id).is_some() {
            return Err(cx.err(
                n.span(),
                format!("[geometry] node {id} is defined twice"),
                "give every node a unique id",
            ));
        }
        g.nodes.push(Node {
            id,
            def_cs: 0,
            disp_cs,
            color: 0,
            xyz: [xyz[0] * to_m, xyz[1] * to_m, xyz[2] * to_m],
        });
    }
    for (i, l) in raw.lines.iter().flatten().enumerate() {
        for &id in l.get_ref() {
            if id != 0 && g.node(id).is_none() {
                return Err(cx.err(
                    l.span(),
                    format!(
                        "[geometry] trace line {} uses node {id}, which is not defined",
                        i + 1
                    ),
                    "define the node in 'nodes' (0 lifts the pen)",
                ));
            }
        }
        g.lines.push(TraceLine {
            id: i as i64 + 1,
            color: 0,
            label: String::new(),
            nodes: l.get_ref().clone(),
        });
    }
    Ok((g, file))
}

/// The rows of a csys' `axes`, checked: three unit vectors at right angles, right-handed.
fn csys_axes(rows: &[Vec<f64>]) -> Result<[[f64; 3]; 3], String> {
    if rows.len() != 3 || rows.iter().any(|r| r.len() != 3) {
        return Err("axes must be three rows of three numbers".into());
    }
    if rows.iter().flatten().any(|v| !v.is_finite()) {
        return Err("axes must be finite numbers".into());
    }
    let a: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|k| rows[i][k]));
    for i in 0..3 {
        for j in 0..3 {
            let want = if i == j { 1.0 } else { 0.0 };
            if (dot(a[i], a[j]) - want).abs() > AXES_TOLERANCE {
                return Err(format!(
                    "the axes are not unit vectors at right angles (row {} . row {} = {:.6})",
                    i + 1,
                    j + 1,
                    dot(a[i], a[j])
                ));
            }
        }
    }
    if dot(cross(a[0], a[1]), a[2]) < 0.0 {
        return Err("the axes are left-handed (x cross y is -z)".into());
    }
    Ok(a)
}

impl TestDescription {
    /// The global unit vector of `axis` (0 = X, 1 = Y, 2 = Z) at `node`: that axis of the
    /// node's csys when it has one, else the global axis.
    ///
    /// ```
    /// use modalkit::campaign::parse_description as parse;
    /// let text = r#"
    /// [geometry]
    /// csys = [{ id = 1, axes = [[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]] }]
    /// nodes = [[1, 0.0, 0.0, 0.0], [2, 0.1, 0.0, 0.0, 1]]
    /// [[measurement]]
    /// file = "point02.csv"
    /// reference = { channel = "force", node = 2, direction = "-X" }
    /// responses = [{ channel = "acc", node = 1, direction = "+Z" }]
    /// "#;
    /// let d = parse(text, std::path::Path::new("test.toml")).unwrap();
    /// assert_eq!(d.axis_vector(2, 0), [0.0, 0.0, -1.0]); // node 2's local +X is global -Z
    /// assert_eq!(d.axis_vector(1, 2), [0.0, 0.0, 1.0]);
    /// ```
    pub fn axis_vector(&self, node: i64, axis: usize) -> [f64; 3] {
        let mut unit = [0.0; 3];
        unit[axis.min(2)] = 1.0;
        let g = &self.geometry;
        g.node(node)
            .filter(|n| n.disp_cs != 0)
            .and_then(|n| g.system(n.disp_cs))
            .map_or(unit, |cs| cs.axes[axis.min(2)])
    }

    /// Does `node` give its directions in a csys of its own?
    pub fn has_csys(&self, node: i64) -> bool {
        let g = &self.geometry;
        g.node(node)
            .is_some_and(|n| n.disp_cs != 0 && g.system(n.disp_cs).is_some())
    }
}

/// Expands each measurement's `file` (a path or a glob with `*` and `?` in its last component),
/// relative to the description's folder; a file listed twice is an error.
fn resolve_files(text: &str, path: &Path, d: &mut TestDescription) -> Result<(), CampaignError> {
    let base = path.parent().unwrap_or(Path::new("")).to_path_buf();
    let mut owner: BTreeMap<PathBuf, usize> = BTreeMap::new();
    let _ = text;
    for m in &mut d.measurements {
        let err = |message: String, hint: &str| CampaignError::Description {
            path: path.display().to_string(),
            line: m.line,
            message,
            hint: hint.to_string(),
        };
        let full = base.join(&m.file_pattern);
        let name = full
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default();
        let files = if name.contains(['*', '?']) {
            let dir = full.parent().unwrap_or(Path::new("")).to_path_buf();
            let dir_read = if dir.as_os_str().is_empty() {
                Path::new(".").to_path_buf()
            } else {
                dir.clone()
            };
            let entries = std::fs::read_dir(&dir_read).map_err(|e| {
                err(
                    format!(
                        "measurement {}: cannot list '{}' for the glob '{}': {e}",
                        m.number,
                        dir_read.display(),
                        m.file_pattern
                    ),
                    "paths are relative to the test description's folder",
                )
            })?;
            let mut files: Vec<PathBuf> = entries
                .filter_map(|e| e.ok())
                .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
                .map(|e| e.file_name().to_string_lossy().to_string())
                .filter(|n| glob_match(&name, n))
                .map(|n| dir.join(n))
                .collect();
            files.sort();
            if files.len() > MAX_FILES_PER_GLOB {
                return Err(err(
                    format!(
                        "measurement {}: the glob '{}' matches {} files, more than {MAX_FILES_PER_GLOB}",
                        m.number,
                        m.file_pattern,
                        files.len()
                    ),
                    "narrow the glob",
                ));
            }
            files
        } else if full.is_file() {
            vec![full]
        } else {
            Vec::new()
        };
        if files.is_empty() {
            return Err(err(
                format!(
                    "measurement {}: no file matches '{}'",
                    m.number, m.file_pattern
                ),
                "paths are relative to the test description's folder",
            ));
        }
        for f in &files {
            let key = f.canonicalize().unwrap_or_else(|_| f.clone());
            if let Some(first) = owner.insert(key, m.number) {
                return Err(err(
                    format!(
                        "measurement {}: the file '{}' is already listed by measurement {first}",
                        m.number,
                        f.display()
                    ),
                    "list every file once (a file is one measurement)",
                ));
            }
        }
        m.files = files;
    }
    Ok(())
}

/// Shell-style match of one file name: `*` any run, `?` one character.
///
/// ```
/// use modalkit::campaign::glob_match;
/// assert!(glob_match("point*.csv", "point01.csv"));
/// assert!(!glob_match("point?.csv", "point01.csv"));
/// ```
pub fn glob_match(pattern: &str, name: &str) -> bool {
    let p: Vec<char> = pattern.chars().collect();
    let n: Vec<char> = name.chars().collect();
    let (mut pi, mut ni) = (0, 0);
    let (mut star, mut mark) = (None, 0);
    while ni < n.len() {
        if pi < p.len() && (p[pi] == '?' || p[pi] == n[ni]) {
            pi += 1;
            ni += 1;
        } else if pi < p.len() && p[pi] == '*' {
            star = Some(pi);
            mark = ni;
            pi += 1;
        } else if let Some(s) = star {
            pi = s + 1;
            mark += 1;
            ni = mark;
        } else {
            return false;
        }
    }
    while pi < p.len() && p[pi] == '*' {
        pi += 1;
    }
    pi == p.len()
}
