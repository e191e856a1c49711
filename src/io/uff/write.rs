//! UFF writers: datasets in the exact field widths of the format (`%6i` delimiters, 80-column
//! ID lines, E13.5 / E20.12 values), so other readers (pyuff, commercial modal packages) accept
//! them.

use std::io::Write;

use num_complex::Complex64;

use super::{AxisInfo, Function, FunctionDof, Ordinate, Units};
use crate::frf::FrfResult;
use crate::geometry::{Geometry, ModeSet};
use crate::io::IoError;
use crate::{Channel, Recording};

/// How functions are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WriteOptions {
    /// 58b (binary, little endian) instead of ASCII 58.
    pub binary: bool,
    /// Double precision (ordinate types 4/6) instead of single (2/5).
    pub double: bool,
}

impl Default for WriteOptions {
    fn default() -> Self {
        WriteOptions {
            binary: false,
            double: true,
        }
    }
}

fn werr(e: std::io::Error) -> IoError {
    IoError::Write {
        what: "UFF data".into(),
        problem: e.to_string(),
    }
}

/// A number in Fortran `Ew.d` notation: `d` decimals, a two-digit (or wider) signed exponent,
/// right-justified in `w` columns.
///
/// ```
/// use modalkit::io::uff::write::fortran_e;
/// assert_eq!(fortran_e(1.52587890625e-5, 13, 5), "  1.52588E-05");
/// assert_eq!(fortran_e(-0.0, 13, 5), " -0.00000E+00");
/// assert_eq!(fortran_e(0.0, 13, 5), "  0.00000E+00");
/// ```
pub fn fortran_e(v: f64, w: usize, d: usize) -> String {
    let s = format!("{v:.d$e}");
    let (mant, exp) = s.split_once('e').unwrap_or((&s, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    let sign = if exp < 0 { '-' } else { '+' };
    format!("{:>w$}", format!("{mant}E{sign}{:02}", exp.abs()))
}

/// Text padded or cut to `w` columns (ASCII only: other characters become `?`, so field widths
/// stay exact).
fn col(s: &str, w: usize) -> String {
    let mut t: String = s
        .chars()
        .map(|c| {
            if c.is_ascii() && !c.is_ascii_control() {
                c
            } else {
                '?'
            }
        })
        .take(w)
        .collect();
    while t.len() < w {
        t.push(' ');
    }
    t
}

fn id_line(s: &str) -> String {
    let s = if s.trim().is_empty() { "NONE" } else { s };
    col(s, 80).trim_end().to_string()
}

/// Dataset 151: model name, description, application, dates, program.
pub fn write_151(w: &mut impl Write, model: &str, description: &str) -> Result<(), IoError> {
    let now = "01-Jan-70 00:00:00";
    let body = format!(
        "{:>6}\n{:>6}\n{}\n{}\n{}\n{:<10}{:<10}{:>10}{:>10}{:>10}\n{:<10}{:<10}\n{}\n{:<10}{:<10}\n{:>6}\n",
        -1,
        151,
        id_line(model),
        id_line(description),
        id_line("modalkit"),
        &now[..9],
        &now[10..],
        0,
        0,
        0,
        &now[..9],
        &now[10..],
        id_line(&format!("modalkit {}", crate::VERSION)),
        &now[..9],
        &now[10..],
        -1
    );
    w.write_all(body.as_bytes()).map_err(werr)
}

/// Dataset 164: the unit system (SI when `units` is SI) with its four factors in `D25.17`.
pub fn write_164(w: &mut impl Write, units: &Units) -> Result<(), IoError> {
    let d = |v: f64| fortran_e(v, 25, 16).replace('E', "D");
    let body = format!(
        "{:>6}\n{:>6}\n{:>10}{:<20}{:>10}\n{}{}{}\n{}\n{:>6}\n",
        -1,
        164,
        units.code,
        col(&units.description, 20),
        units.temperature_mode,
        d(units.length),
        d(units.force),
        d(units.temperature),
        d(units.temperature_offset),
        -1
    );
    w.write_all(body.as_bytes()).map_err(werr)
}

fn axis_line(a: &AxisInfo) -> String {
    format!(
        "{:>10}{:>5}{:>5}{:>5} {} {}",
        a.data_type,
        a.length_exp,
        a.force_exp,
        a.temperature_exp,
        col(if a.label.is_empty() { "NONE" } else { &a.label }, 20),
        col(if a.unit.is_empty() { "NONE" } else { &a.unit }, 20)
    )
}

fn entity(s: &str) -> String {
    col(if s.is_empty() { "NONE" } else { s }, 10)
}

/// Dataset 58 or 58b: the 11 header records and the data, as `opts` says (the function's own
/// ordinate type is replaced by the chosen precision).
pub fn write_58(w: &mut impl Write, f: &Function, opts: &WriteOptions) -> Result<(), IoError> {
    let complex = matches!(f.values, Ordinate::Complex(_));
    let ord_type = match (complex, opts.double) {
        (false, false) => 2,
        (false, true) => 4,
        (true, false) => 5,
        (true, true) => 6,
    };
    let n = f.len();
    let mut flat: Vec<f64> = Vec::with_capacity(n * 3);
    for i in 0..n {
        if f.x.is_some() {
            flat.push(f.abscissa_at(i));
        }
        match &f.values {
            Ordinate::Real(v) => flat.push(v[i]),
            Ordinate::Complex(v) => {
                flat.push(v[i].re);
                flat.push(v[i].im);
            }
        }
    }
    let width = if opts.double { 8 } else { 4 };
    let mut head = String::new();
    head.push_str(&format!("{:>6}\n{:>6}", -1, 58));
    if opts.binary {
        head.push_str(&format!(
            "b{:>6}{:>6}{:>12}{:>12}{:>6}{:>6}{:>12}{:>12}\n",
            1,
            2,
            11,
            flat.len() * width,
            0,
            0,
            0,
            0
        ));
    } else {
        head.push('\n');
    }
    for id in &f.id {
        head.push_str(&id_line(id));
        head.push('\n');
    }
    let dof = |d: &FunctionDof| format!(" {}{:>10}{:>4}", entity(&d.entity), d.node, d.direction);
    head.push_str(&format!(
        "{:>5}{:>10}{:>5}{:>10}{}{}\n",
        f.function_type,
        f.function_id,
        f.version,
        f.load_case,
        dof(&f.response),
        dof(&f.reference)
    ));
    let even = f.x.is_none();
    head.push_str(&format!(
        "{:>10}{:>10}{:>10}{}{}{}\n",
        ord_type,
        n,
        i32::from(even),
        fortran_e(if even { f.abscissa_min } else { 0.0 }, 13, 5),
        fortran_e(if even { f.abscissa_inc } else { 0.0 }, 13, 5),
        fortran_e(f.z_value, 13, 5)
    ));
    for a in [&f.abscissa, &f.ordinate, &f.denominator, &f.z_axis] {
        head.push_str(&axis_line(a));
        head.push('\n');
    }
    w.write_all(head.as_bytes()).map_err(werr)?;
    if opts.binary {
        let mut buf = Vec::with_capacity(flat.len() * width);
        for v in &flat {
            if opts.double {
                buf.extend_from_slice(&v.to_le_bytes());
            } else {
                buf.extend_from_slice(&(*v as f32).to_le_bytes());
            }
        }
        w.write_all(&buf).map_err(werr)?;
        w.write_all(b"\n    -1\n").map_err(werr)?;
        return Ok(());
    }
    // ASCII: 6E13.5 (single); 4E20.12 (double, even); 2(E13.5,E20.12) and (E13.5,2E20.12)
    // (double, uneven).
    let (widths, per_line): (&[(usize, usize)], usize) = match (opts.double, even, complex) {
        (false, _, _) => (&[(13, 5)], 6),
        (true, true, _) => (&[(20, 12)], 4),
        (true, false, false) => (&[(13, 5), (20, 12)], 4),
        (true, false, true) => (&[(13, 5), (20, 12), (20, 12)], 3),
    };
    let mut out = String::with_capacity(flat.len() * 21 + flat.len() / 3);
    for (k, v) in flat.iter().enumerate() {
        let (fw, d) = widths[k % widths.len()];
        out.push_str(&fortran_e(*v, fw, d));
        if (k + 1) % per_line == 0 || k + 1 == flat.len() {
            out.push('\n');
        }
    }
    out.push_str("    -1\n");
    w.write_all(out.as_bytes()).map_err(werr)
}

/// Data type and exponents (records 8-11) for a unit modalkit knows, with the unit as label.
fn axis_for(unit: &str, label: &str) -> AxisInfo {
    let u = unit.trim();
    let (data_type, l, f) = match u {
        "s" => (17, 0, 0),
        "Hz" => (18, 0, 0),
        "m" | "mm" | "um" => (8, 1, 0),
        "m/s" | "mm/s" => (11, 1, 0),
        "m/s^2" | "mm/s^2" | "g" => (12, 1, 0),
        "N" | "kN" => (13, 0, 1),
        "Pa" => (15, -2, 1),
        _ => (1, 0, 0),
    };
    AxisInfo {
        data_type,
        length_exp: l,
        force_exp: f,
        temperature_exp: 0,
        label: label.to_string(),
        unit: u.to_string(),
    }
}

fn none_axis() -> AxisInfo {
    AxisInfo {
        label: "NONE".into(),
        unit: "NONE".into(),
        ..AxisInfo::default()
    }
}

/// The node and direction a channel stands for: `dof.NAME: node N +Z` metadata (kept from a
/// UFF file), else node 0, direction 0 (none).
fn dof_of(rec_meta: &[(String, String)], name: &str) -> FunctionDof {
    let key = format!("dof.{name}");
    if let Some((_, v)) = rec_meta.iter().find(|(k, _)| *k == key) {
        let mut it = v.split_whitespace().skip(1);
        let node = it.next().and_then(|s| s.parse().ok()).unwrap_or(0);
        let direction = it.next().map_or(0, parse_direction);
        return FunctionDof {
            entity: "NONE".into(),
            node,
            direction,
        };
    }
    FunctionDof {
        entity: "NONE".into(),
        node: 0,
        direction: 0,
    }
}

/// `+Z` -> 3, `-RX` -> -4, else 0.
pub fn parse_direction(s: &str) -> i64 {
    let (sign, axis) = match s.strip_prefix('-') {
        Some(a) => (-1, a),
        None => (1, s.strip_prefix('+').unwrap_or(s)),
    };
    let k = match axis.to_ascii_uppercase().as_str() {
        "X" => 1,
        "Y" => 2,
        "Z" => 3,
        "RX" => 4,
        "RY" => 5,
        "RZ" => 6,
        _ => 0,
    };
    sign * k
}

/// A recording as UFF: 151, 164 (SI) and one 58 time response (function type 1) per channel;
/// ID line 1 is the channel name, the unit goes to record 9.
pub fn write_recording(
    rec: &Recording,
    opts: &WriteOptions,
    w: &mut impl Write,
) -> Result<(), IoError> {
    write_151(w, "modalkit recording", &rec.source.description)?;
    write_164(w, &Units::si())?;
    let date = rec
        .metadata
        .iter()
        .find(|(k, _)| k == "date")
        .map_or("NONE".to_string(), |(_, v)| v.clone());
    for ch in &rec.channels {
        let response = dof_of(&rec.metadata, &ch.name);
        let f = time_function(ch, &response, rec.sample_rate_hz, &date);
        write_58(w, &f, opts)?;
    }
    Ok(())
}

fn time_function(ch: &Channel, response: &FunctionDof, fs: f64, date: &str) -> Function {
    Function {
        id: [
            ch.name.clone(),
            "NONE".into(),
            date.to_string(),
            "NONE".into(),
            "modalkit time".into(),
        ],
        function_type: 1,
        function_id: 0,
        version: 0,
        load_case: 0,
        response: response.clone(),
        reference: FunctionDof {
            entity: "NONE".into(),
            node: 0,
            direction: 0,
        },
        ordinate_type: 4,
        even: true,
        abscissa_min: 0.0,
        abscissa_inc: 1.0 / fs,
        abscissa_inc_resolution: 0.0,
        z_value: 0.0,
        abscissa: axis_for("s", "Time"),
        ordinate: axis_for(&ch.unit, "Response"),
        denominator: none_axis(),
        z_axis: none_axis(),
        x: None,
        values: Ordinate::Real(ch.samples.clone()),
    }
}

/// FRFs as UFF: 151, 164, and per output one 58 FRF (function type 4, complex) and one 58
/// coherence (function type 6). ID line 1 is the output name (with `H1 `/`H2 ` first), ID
/// line 2 `reference: INPUT`, ID line 4 `averages N`; the response node is the output's number
/// (1, 2, ...), the reference node 0 unless `dofs` gives (node, direction) for the input and
/// every output.
pub fn write_frf(
    res: &FrfResult,
    estimator: crate::frf::Estimator,
    dofs: Option<&[(i64, i64)]>,
    opts: &WriteOptions,
    w: &mut impl Write,
) -> Result<(), IoError> {
    write_151(w, "modalkit FRF", &format!("input {}", res.input_name))?;
    write_164(w, &Units::si())?;
    let n = res.frequency_hz.len();
    let df = if n > 1 {
        res.frequency_hz[1] - res.frequency_hz[0]
    } else {
        res.df_hz()
    };
    let reference = FunctionDof {
        entity: "NONE".into(),
        node: dofs.and_then(|d| d.first()).map_or(0, |d| d.0),
        direction: dofs.and_then(|d| d.first()).map_or(0, |d| d.1),
    };
    let est = match estimator {
        crate::frf::Estimator::H1 => "H1",
        crate::frf::Estimator::H2 => "H2",
    };
    for (i, o) in res.outputs.iter().enumerate() {
        let (node, direction) = dofs
            .and_then(|d| d.get(i + 1).copied())
            .unwrap_or((i as i64 + 1, 0));
        let response = FunctionDof {
            entity: "NONE".into(),
            node,
            direction,
        };
        let base = |function_type: i64,
                    id1: String,
                    values: Ordinate,
                    ordinate: AxisInfo,
                    denominator: AxisInfo| Function {
            id: [
                id1,
                format!("reference: {}", res.input_name),
                "NONE".into(),
                format!("averages {}", res.averages),
                format!("modalkit {est}"),
            ],
            function_type,
            function_id: i as i64 + 1,
            version: 0,
            load_case: 0,
            response: response.clone(),
            reference: reference.clone(),
            ordinate_type: 6,
            even: true,
            abscissa_min: res.frequency_hz.first().copied().unwrap_or(0.0),
            abscissa_inc: df,
            abscissa_inc_resolution: 0.0,
            z_value: 0.0,
            abscissa: axis_for("Hz", "Frequency"),
            ordinate,
            denominator,
            z_axis: none_axis(),
            x: None,
            values,
        };
        let h: Vec<Complex64> = o.h(estimator).to_vec();
        let f = base(
            4,
            o.name.clone(),
            Ordinate::Complex(h),
            axis_for(&o.unit, "Response"),
            axis_for(&res.input_unit, "Reference"),
        );
        write_58(w, &f, opts)?;
        let c = base(
            6,
            format!("coherence {}", o.name),
            Ordinate::Real(o.coherence.clone()),
            none_axis(),
            none_axis(),
        );
        write_58(w, &c, opts)?;
    }
    Ok(())
}

/// Power spectral densities as UFF 58 function type 9 (PSD), one per channel, `unit^2/Hz`.
pub fn write_psd(
    frequency_hz: &[f64],
    channels: &[(String, String, Vec<f64>)],
    opts: &WriteOptions,
    w: &mut impl Write,
) -> Result<(), IoError> {
    write_151(w, "modalkit PSD", "Welch power spectral density")?;
    write_164(w, &Units::si())?;
    let df = if frequency_hz.len() > 1 {
        frequency_hz[1] - frequency_hz[0]
    } else {
        1.0
    };
    for (i, (name, unit, psd)) in channels.iter().enumerate() {
        let mut ordinate = axis_for(unit, "PSD");
        ordinate.unit = if unit.is_empty() {
            "1/Hz".into()
        } else if unit.contains('/') {
            format!("({unit})^2/Hz")
        } else {
            format!("{unit}^2/Hz")
        };
        let f = Function {
            id: [
                name.clone(),
                "NONE".into(),
                "NONE".into(),
                "NONE".into(),
                "modalkit psd".into(),
            ],
            function_type: 9,
            function_id: i as i64 + 1,
            version: 0,
            load_case: 0,
            response: FunctionDof {
                entity: "NONE".into(),
                node: i as i64 + 1,
                direction: 0,
            },
            reference: FunctionDof {
                entity: "NONE".into(),
                node: i as i64 + 1,
                direction: 0,
            },
            ordinate_type: 4,
            even: true,
            abscissa_min: frequency_hz.first().copied().unwrap_or(0.0),
            abscissa_inc: df,
            abscissa_inc_resolution: 0.0,
            z_value: 0.0,
            abscissa: axis_for("Hz", "Frequency"),
            ordinate,
            denominator: none_axis(),
            z_axis: none_axis(),
            x: None,
            values: Ordinate::Real(psd.clone()),
        };
        write_58(w, &f, opts)?;
    }
    Ok(())
}

/// Nodes as dataset 15 (4I10,1P3E13.5).
pub fn write_15(w: &mut impl Write, g: &Geometry) -> Result<(), IoError> {
    let mut s = format!("{:>6}\n{:>6}\n", -1, 15);
    for n in &g.nodes {
        s.push_str(&format!(
            "{:>10}{:>10}{:>10}{:>10}{}{}{}\n",
            n.id,
            n.def_cs,
            n.disp_cs,
            n.color,
            fortran_e(n.xyz[0], 13, 5),
            fortran_e(n.xyz[1], 13, 5),
            fortran_e(n.xyz[2], 13, 5)
        ));
    }
    s.push_str("    -1\n");
    w.write_all(s.as_bytes()).map_err(werr)
}

/// Each trace line as dataset 82 (3I10; 80A1; 8I10).
pub fn write_82(w: &mut impl Write, g: &Geometry) -> Result<(), IoError> {
    for l in &g.lines {
        let mut s = format!(
            "{:>6}\n{:>6}\n{:>10}{:>10}{:>10}\n{}\n",
            -1,
            82,
            l.id,
            l.nodes.len(),
            l.color,
            id_line(&l.label)
        );
        for chunk in l.nodes.chunks(8) {
            for n in chunk {
                s.push_str(&format!("{n:>10}"));
            }
            s.push('\n');
        }
        s.push_str("    -1\n");
        w.write_all(s.as_bytes()).map_err(werr)?;
    }
    Ok(())
}

/// Modes as dataset 55: normal modes (analysis type 2; frequency, modal mass, viscous damping
/// ratio) with real shapes, complex modes (analysis type 3; eigenvalue lambda in rad/s from
/// frequency and damping) with complex shapes; as many values per node as the shape has (3 or
/// 6; complex shapes at most 3).
pub fn write_55(w: &mut impl Write, modes: &ModeSet) -> Result<(), IoError> {
    for m in &modes.modes {
        let per = m.shape.first().map_or(3, |s| s.values.len()).max(1);
        let complex = m.complex;
        let per = if complex { per.min(3) } else { per };
        let mut s = format!("{:>6}\n{:>6}\n", -1, 55);
        for id in [m.label.as_str(), "NONE", "NONE", "NONE", "modalkit modes"] {
            s.push_str(&id_line(id));
            s.push('\n');
        }
        let characteristic = if per == 6 { 3 } else { 2 };
        s.push_str(&format!(
            "{:>10}{:>10}{:>10}{:>10}{:>10}{:>10}\n",
            1,
            if complex { 3 } else { 2 },
            characteristic,
            8,
            if complex { 5 } else { 2 },
            per
        ));
        if complex {
            let wn = 2.0 * std::f64::consts::PI * m.frequency_hz;
            let z = if m.zeta.is_finite() { m.zeta } else { 0.0 };
            let lambda = Complex64::new(-z * wn, wn * (1.0 - z * z).max(0.0).sqrt());
            s.push_str(&format!("{:>10}{:>10}{:>10}{:>10}\n", 2, 6, 1, m.number));
            for v in [lambda.re, lambda.im, 0.0, 0.0, 0.0, 0.0] {
                s.push_str(&fortran_e(v, 13, 5));
            }
            s.push('\n');
        } else {
            s.push_str(&format!("{:>10}{:>10}{:>10}{:>10}\n", 2, 4, 1, m.number));
            for v in [
                m.frequency_hz,
                m.modal_mass.unwrap_or(0.0),
                if m.zeta.is_finite() { m.zeta } else { 0.0 },
                0.0,
            ] {
                s.push_str(&fortran_e(v, 13, 5));
            }
            s.push('\n');
        }
        for ns in &m.shape {
            s.push_str(&format!("{:>10}\n", ns.node));
            let mut vals = Vec::new();
            for k in 0..per {
                let v = ns.values.get(k).copied().unwrap_or_default();
                vals.push(v.re);
                if complex {
                    vals.push(v.im);
                }
            }
            for chunk in vals.chunks(6) {
                for v in chunk {
                    s.push_str(&fortran_e(*v, 13, 5));
                }
                s.push('\n');
            }
        }
        s.push_str("    -1\n");
        w.write_all(s.as_bytes()).map_err(werr)?;
    }
    Ok(())
}

/// Modes, with geometry when it is known: 151, 164, then 15 and 82 (if `geometry` has nodes),
/// then one 55 per mode.
pub fn write_modes(
    modes: &ModeSet,
    geometry: Option<&Geometry>,
    w: &mut impl Write,
) -> Result<(), IoError> {
    write_151(w, "modalkit modes", "mode shapes")?;
    write_164(w, &Units::si())?;
    if let Some(g) = geometry.filter(|g| !g.nodes.is_empty()) {
        write_15(w, g)?;
        write_82(w, g)?;
    }
    write_55(w, modes)
}

/// One mode as `modalkit modes` reports it: frequency, damping ratio and one shape value per
/// output, for [`mode_set_from_outputs`].
#[derive(Debug, Clone, PartialEq)]
pub struct OutputMode {
    /// Natural frequency, Hz.
    pub frequency_hz: f64,
    /// Damping ratio.
    pub zeta: f64,
    /// (output name, value), one per output: the real (normal-mode) shape.
    pub shape: Vec<(String, f64)>,
    /// The complex shape, one value per output in the order of `shape`, when the method
    /// estimates one (LSCF/LSFD); the mode is then written as a complex mode.
    pub complex_shape: Option<Vec<Complex64>>,
}

/// The node and direction an output name ends in (`acc 12+Z`, `MPS Dof1 1-RX`): what
/// [`super::Function::channel_stem`] appends to the ID line.
fn dof_of_name(name: &str) -> Option<(i64, i64)> {
    let last = name.split_whitespace().last()?;
    let sign_at = last.find(['+', '-'])?;
    let node: i64 = last[..sign_at].parse().ok()?;
    let axis = match &last[sign_at + 1..] {
        "X" => 1,
        "Y" => 2,
        "Z" => 3,
        "RX" => 4,
        "RY" => 5,
        "RZ" => 6,
        _ => return None,
    };
    Some((
        node,
        if last.as_bytes()[sign_at] == b'-' {
            -axis
        } else {
            axis
        },
    ))
}

/// Modes for dataset 55 from per-output shapes: normal modes (analysis type 2) from the real
/// shapes, complex modes (type 3) where a complex shape is given. An output whose name ends
/// in a node and direction (as names read from UFF do, `... 3+Z`) goes to that node and
/// direction; the others to nodes 1, 2, 3, ... in output order, direction +Z. Nodes hold 3
/// translations, or 6 values when a rotation occurs.
///
/// ```
/// use modalkit::io::uff::write::{OutputMode, mode_set_from_outputs};
/// let m = OutputMode {
///     frequency_hz: 12.5,
///     zeta: 0.02,
///     shape: vec![("acc1".into(), 1.0), ("tip 7-Y".into(), 0.5)],
///     complex_shape: None,
/// };
/// let set = mode_set_from_outputs(&[m]);
/// let shape = &set.modes[0].shape;
/// assert_eq!((shape[0].node, shape[0].values[2].re), (1, 1.0));
/// assert_eq!((shape[1].node, shape[1].values[1].re), (7, -0.5));
/// ```
pub fn mode_set_from_outputs(modes: &[OutputMode]) -> crate::geometry::ModeSet {
    use crate::geometry::{NodalMode, NodeShape};
    let dofs = |m: &OutputMode| -> Vec<(i64, i64)> {
        m.shape
            .iter()
            .enumerate()
            .map(|(k, (name, _))| dof_of_name(name).unwrap_or((k as i64 + 1, 3)))
            .collect()
    };
    let per_node = if modes.iter().flat_map(dofs).any(|(_, d)| d.abs() > 3) {
        6
    } else {
        3
    };
    let modes = modes
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let complex = m.complex_shape.as_deref();
            let mut shape: Vec<NodeShape> = Vec::new();
            for ((node, dir), (_, value)) in dofs(m).into_iter().zip(&m.shape) {
                let k = match shape.iter().position(|s| s.node == node) {
                    Some(k) => k,
                    None => {
                        shape.push(NodeShape {
                            node,
                            values: vec![Complex64::new(0.0, 0.0); per_node],
                        });
                        shape.len() - 1
                    }
                };
                let v = if dir < 0 { -value } else { *value };
                shape[k].values[(dir.unsigned_abs() - 1) as usize] = Complex64::new(v, 0.0);
            }
            if let Some(z) = complex.filter(|z| z.len() == m.shape.len()) {
                for ((node, dir), &v) in dofs(m).into_iter().zip(z) {
                    let k = shape.iter().position(|s| s.node == node).unwrap_or(0);
                    shape[k].values[(dir.unsigned_abs() - 1) as usize] =
                        if dir < 0 { -v } else { v };
                }
            }
            NodalMode {
                number: i as i64 + 1,
                frequency_hz: m.frequency_hz,
                zeta: m.zeta,
                modal_mass: None,
                shape,
                complex: complex.is_some_and(|z| z.len() == m.shape.len()),
                label: format!("modalkit mode {}", i + 1),
            }
        })
        .collect();
    crate::geometry::ModeSet { modes }
}
