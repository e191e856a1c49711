//! Geometry and nodal datasets: 15/2411 nodes, 18/2420 coordinate systems, 82 trace lines,
//! 2412 elements, 55 data at nodes; and the 151 header and 164 units.

use num_complex::Complex64;

use super::text::{self, Line, fields, parse_int, parse_real};
use super::{DsCtx, Header, NodalData, Units, prealloc};
use crate::geometry::{CoordinateSystem, Element, Node, TraceLine, cross, dot};
use crate::io::IoError;

/// Numbers of a line by fixed widths, or blank-separated when the widths do not fit (free-format
/// writers); `reals` says which positions are reals.
fn numbers(ds: &DsCtx, line: &Line, widths: &[usize], what: &str) -> Result<Vec<f64>, IoError> {
    let fixed: Option<Vec<f64>> = fields(line.text, widths)
        .iter()
        .map(|(f, _)| parse_real(f))
        .collect();
    if let Some(v) = fixed
        && v.iter().all(|x| x.is_finite())
    {
        return Ok(v);
    }
    let toks: Vec<&[u8]> = text::tokens(line.text).collect();
    if toks.len() == widths.len() {
        let mut out = Vec::with_capacity(toks.len());
        for t in toks {
            match parse_real(t) {
                Some(v) if v.is_finite() => out.push(v),
                _ => return Err(ds.field(line, 1, what, t)),
            }
        }
        return Ok(out);
    }
    let bad = fields(line.text, widths)
        .into_iter()
        .find(|(f, _)| parse_real(f).is_none_or(|v| !v.is_finite()))
        .unwrap_or((line.text, 1));
    Err(ds.field(line, bad.1, what, bad.0))
}

fn int_of(ds: &DsCtx, line: &Line, v: f64, what: &str) -> Result<i64, IoError> {
    if v.fract() != 0.0 || v.abs() > 9.0e15 {
        return Err(ds.at(line.number, format!("{what}: {v} is not an integer")));
    }
    Ok(v as i64)
}

/// Dataset 15: (4I10,1P3E13.5) per node: label, definition CS, displacement CS, color, x y z.
pub(crate) fn read15(ds: &DsCtx, lines: &[Line]) -> Result<Vec<Node>, IoError> {
    let mut out = Vec::with_capacity(prealloc(lines.len()));
    for l in lines.iter().filter(|l| !text::trim(l.text).is_empty()) {
        let v = numbers(ds, l, &[10, 10, 10, 10, 13, 13, 13], "node record")?;
        out.push(Node {
            id: int_of(ds, l, v[0], "node label")?,
            def_cs: int_of(ds, l, v[1], "definition coordinate system")?,
            disp_cs: int_of(ds, l, v[2], "displacement coordinate system")?,
            color: int_of(ds, l, v[3], "color")?,
            xyz: [v[4], v[5], v[6]],
        });
    }
    Ok(out)
}

/// Non-blank lines of a dataset.
fn content<'a, 'b>(lines: &'b [Line<'a>]) -> Vec<&'b Line<'a>> {
    lines
        .iter()
        .filter(|l| !text::trim(l.text).is_empty())
        .collect()
}

/// A record that must be there.
fn need<'a, 'b>(
    ds: &DsCtx,
    lines: &[&'b Line<'a>],
    i: usize,
    what: &str,
) -> Result<&'b Line<'a>, IoError> {
    lines.get(i).copied().ok_or_else(|| {
        ds.at(
            lines.last().map_or(ds.start, |l| l.number),
            format!("truncated: {what} is missing"),
        )
    })
}

/// Dataset 2411: record 1 (4I10) label, export CS, displacement CS, color; record 2
/// (1P3D25.16) coordinates.
pub(crate) fn read2411(ds: &DsCtx, lines: &[Line]) -> Result<Vec<Node>, IoError> {
    let lines = content(lines);
    let mut out = Vec::with_capacity(prealloc(lines.len() / 2));
    for i in (0..lines.len()).step_by(2) {
        let a = lines[i];
        let b = need(ds, &lines, i + 1, "a node's coordinate record")?;
        let h = numbers(ds, a, &[10, 10, 10, 10], "node record 1")?;
        let c = numbers(ds, b, &[25, 25, 25], "node coordinates")?;
        out.push(Node {
            id: int_of(ds, a, h[0], "node label")?,
            def_cs: int_of(ds, a, h[1], "export coordinate system")?,
            disp_cs: int_of(ds, a, h[2], "displacement coordinate system")?,
            color: int_of(ds, a, h[3], "color")?,
            xyz: [c[0], c[1], c[2]],
        });
    }
    Ok(out)
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn unit(a: [f64; 3]) -> Option<[f64; 3]> {
    let n = dot(a, a).sqrt();
    (n > 0.0 && n.is_finite()).then(|| [a[0] / n, a[1] / n, a[2] / n])
}

/// Dataset 18: per system (5I10) label, type, reference CS, color, method; (40A1) name;
/// (1P6E13.5) origin and a point on the x axis; (1P3E13.5) a point in the xz plane, all in the
/// reference system. Returned in global coordinates (reference systems defined earlier in the
/// file are applied; the global one is 0).
pub(crate) fn read18(ds: &DsCtx, lines: &[Line]) -> Result<Vec<CoordinateSystem>, IoError> {
    let mut out: Vec<CoordinateSystem> = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        if text::trim(lines[i].text).is_empty() {
            i += 1;
            continue;
        }
        if i + 3 >= lines.len() {
            return Err(ds.at(
                lines[i].number,
                "truncated: a coordinate system needs 4 records",
            ));
        }
        let h = numbers(ds, &lines[i], &[10, 10, 10, 10, 10], "record 1")?;
        let name = text::text(lines[i + 1].text);
        let p = numbers(ds, &lines[i + 2], &[13; 6], "origin and x-axis point")?;
        let q = numbers(ds, &lines[i + 3], &[13; 3], "xz-plane point")?;
        let (o, xp, xz) = ([p[0], p[1], p[2]], [p[3], p[4], p[5]], [q[0], q[1], q[2]]);
        let bad = || {
            ds.at(
                lines[i + 2].number,
                "the coordinate system's three points do not span a plane",
            )
        };
        let x = unit(sub(xp, o)).ok_or_else(bad)?;
        let v = sub(xz, o);
        let along = dot(v, x);
        let z = unit(sub(v, [x[0] * along, x[1] * along, x[2] * along])).ok_or_else(bad)?;
        let y = cross(z, x);
        let mut cs = CoordinateSystem {
            id: int_of(ds, &lines[i], h[0], "label")?,
            kind: int_of(ds, &lines[i], h[1], "type")? as i32,
            name,
            axes: [x, y, z],
            origin: o,
        };
        let reference = int_of(ds, &lines[i], h[2], "reference system")?;
        if reference != 0
            && let Some(r) = out.iter().find(|c| c.id == reference).cloned()
        {
            let rotate = |a: [f64; 3]| {
                let mut g = [0.0; 3];
                for (axis, v) in r.axes.iter().zip(a) {
                    for k in 0..3 {
                        g[k] += axis[k] * v;
                    }
                }
                g
            };
            cs.origin = r.to_global(cs.origin);
            cs.axes = cs.axes.map(rotate);
        }
        out.push(cs);
        i += 4;
    }
    Ok(out)
}

/// Dataset 2420: (I10) part UID, (40A2) part name, then per system (3I10) label, type, color;
/// (40A2) name; four (1P3D25.16) rows: the local x, y, z axes and the origin.
pub(crate) fn read2420(ds: &DsCtx, lines: &[Line]) -> Result<Vec<CoordinateSystem>, IoError> {
    let mut out = Vec::new();
    let mut i = 2;
    while i < lines.len() {
        if text::trim(lines[i].text).is_empty() {
            i += 1;
            continue;
        }
        if i + 5 >= lines.len() {
            return Err(ds.at(
                lines[i].number,
                "truncated: a coordinate system needs 6 records",
            ));
        }
        let h = numbers(ds, &lines[i], &[10, 10, 10], "record 3")?;
        let name = text::text(lines[i + 1].text);
        let mut rows = [[0.0; 3]; 4];
        for (k, row) in rows.iter_mut().enumerate() {
            let v = numbers(ds, &lines[i + 2 + k], &[25, 25, 25], "transformation row")?;
            *row = [v[0], v[1], v[2]];
        }
        out.push(CoordinateSystem {
            id: int_of(ds, &lines[i], h[0], "label")?,
            kind: int_of(ds, &lines[i], h[1], "type")? as i32,
            name,
            axes: [rows[0], rows[1], rows[2]],
            origin: rows[3],
        });
        i += 6;
    }
    Ok(out)
}

/// Integers of lines from `from` on, (8I10) or blank-separated, until `count` are read.
fn ints(
    ds: &DsCtx,
    lines: &[&Line],
    count: usize,
    what: &str,
) -> Result<(Vec<i64>, usize), IoError> {
    let mut out = Vec::with_capacity(prealloc(count));
    let mut used = 0;
    for l in lines {
        if out.len() >= count {
            break;
        }
        used += 1;
        let fixed: Option<Vec<i64>> = {
            let f = fields(l.text, &[10; 8]);
            let mut v = Vec::new();
            let mut ok = true;
            for (field, _) in f {
                if text::trim(field).is_empty() {
                    continue;
                }
                match parse_int(field) {
                    Some(x) => v.push(x),
                    None => ok = false,
                }
            }
            ok.then_some(v)
        };
        let v = match fixed {
            Some(v) if l.text.len() <= 80 => v,
            _ => {
                let mut v = Vec::new();
                for t in text::tokens(l.text) {
                    v.push(parse_int(t).ok_or_else(|| ds.field(l, 1, what, t))?);
                }
                v
            }
        };
        out.extend(v);
    }
    if out.len() < count {
        return Err(ds.at(
            lines.last().map_or(ds.start, |l| l.number),
            format!("truncated: {} of {count} {what}", out.len()),
        ));
    }
    out.truncate(count);
    Ok((out, used))
}

/// Dataset 82: (3I10) trace line number, number of nodes, color; (80A1) label; (8I10) nodes
/// (0 lifts the pen).
pub(crate) fn read82(ds: &DsCtx, lines: &[Line]) -> Result<TraceLine, IoError> {
    let Some(first) = lines.first() else {
        return Err(ds.at(ds.start + 1, "truncated: record 1 is missing"));
    };
    let h = numbers(ds, first, &[10, 10, 10], "record 1")?;
    let n = int_of(ds, first, h[1], "number of nodes")?;
    let n = usize::try_from(n).map_err(|_| ds.at(first.number, format!("record 1: {n} nodes")))?;
    let label = lines.get(1).map(|l| text::text(l.text)).unwrap_or_default();
    let rest: Vec<&Line> = lines.iter().skip(2).collect();
    let (nodes, _) = ints(ds, &rest, n, "node labels")?;
    Ok(TraceLine {
        id: int_of(ds, first, h[0], "trace line number")?,
        color: int_of(ds, first, h[2], "color")?,
        label,
        nodes,
    })
}

/// Dataset 2412: (6I10) label, FE descriptor, physical and material property, color, number of
/// nodes; beams (descriptors 11, 21-24) add a (3I10) orientation record; then (8I10) nodes.
pub(crate) fn read2412(ds: &DsCtx, lines: &[Line]) -> Result<Vec<Element>, IoError> {
    let lines = content(lines);
    let mut out = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let h = numbers(ds, lines[i], &[10; 6], "element record 1")?;
        let descriptor = int_of(ds, lines[i], h[1], "FE descriptor")?;
        let n = int_of(ds, lines[i], h[5], "number of nodes")?;
        let n = usize::try_from(n)
            .ok()
            .filter(|&n| n <= 1000)
            .ok_or_else(|| ds.at(lines[i].number, format!("element with {n} nodes")))?;
        let mut j = i + 1;
        if matches!(descriptor, 11 | 21 | 22 | 23 | 24) {
            need(ds, &lines, j, "the beam orientation record")?;
            j += 1;
        }
        need(ds, &lines, j, "the element's node record")?;
        let (nodes, used) = ints(ds, &lines[j..], n, "element nodes")?;
        out.push(Element {
            id: int_of(ds, lines[i], h[0], "element label")?,
            fe_descriptor: descriptor,
            color: int_of(ds, lines[i], h[4], "color")?,
            nodes,
        });
        i = j + used;
    }
    Ok(out)
}

/// Reals of lines, (6E13.5) or blank-separated, until `count` are read.
fn reals(
    ds: &DsCtx,
    lines: &[&Line],
    count: usize,
    what: &str,
) -> Result<(Vec<f64>, usize), IoError> {
    let mut out = Vec::with_capacity(prealloc(count));
    let mut used = 0;
    for l in lines {
        if out.len() >= count {
            break;
        }
        used += 1;
        let mut v = Vec::new();
        let mut ok = true;
        let mut pos = 0;
        while pos < l.text.len() {
            let end = (pos + 13).min(l.text.len());
            match parse_real(&l.text[pos..end]) {
                Some(x) if x.is_finite() => v.push(x),
                _ if text::trim(&l.text[pos..]).is_empty() => break,
                _ => {
                    ok = false;
                    break;
                }
            }
            pos = end;
        }
        if !ok {
            v.clear();
            for t in text::tokens(l.text) {
                match parse_real(t) {
                    Some(x) if x.is_finite() => v.push(x),
                    _ => return Err(ds.field(l, 1, what, t)),
                }
            }
        }
        out.extend(v);
    }
    if out.len() < count {
        return Err(ds.at(
            lines.last().map_or(ds.start, |l| l.number),
            format!("truncated: {} of {count} {what}", out.len()),
        ));
    }
    out.truncate(count);
    Ok((out, used))
}

/// Dataset 55: five ID lines; (6I10) model type, analysis type, data characteristic, specific
/// data type, data type, values per node; (8I10) NINT, NRVAL and NINT integers; (6E13.5) NRVAL
/// reals; then per node (I10) label and (6E13.5) its values (real and imaginary parts for
/// complex data).
pub(crate) fn read55(ds: &DsCtx, lines: &[Line]) -> Result<NodalData, IoError> {
    if lines.len() < 8 {
        return Err(ds.at(
            lines.last().map_or(ds.start, |l| l.number),
            "truncated: fewer than the 8 header records",
        ));
    }
    let id = std::array::from_fn(|i| text::text(lines[i].text));
    let r6 = &lines[5];
    let h = numbers(ds, r6, &[10; 6], "record 6")?;
    let data_type = int_of(ds, r6, h[4], "data type")?;
    if !matches!(data_type, 2 | 5) {
        return Err(ds.at(
            r6.number,
            format!("record 6: data type {data_type} is not 2 (real) or 5 (complex)"),
        ));
    }
    let per = int_of(ds, r6, h[5], "values per node")?;
    let per = usize::try_from(per)
        .ok()
        .filter(|&p| (1..=100).contains(&p))
        .ok_or_else(|| ds.at(r6.number, format!("record 6: {per} values per node")))?;
    let rest: Vec<&Line> = lines[6..].iter().collect();
    let (counts, _) = ints(ds, &rest[..1], 2, "record 7 counts")?;
    let (nint, nrval) = (counts[0], counts[1]);
    let (nint, nrval) = match (usize::try_from(nint), usize::try_from(nrval)) {
        (Ok(a), Ok(b)) if a <= 100 && b <= 100 => (a, b),
        _ => {
            return Err(ds.at(
                rest[0].number,
                format!("record 7: NINT {nint}, NRVAL {nrval}"),
            ));
        }
    };
    let (all_ints, used_i) = ints(ds, &rest, nint + 2, "record 7 integers")?;
    let (reals_hdr, used_r) = reals(ds, &rest[used_i..], nrval, "record 8 reals")?;
    let mut k = used_i + used_r;
    let complex = data_type == 5;
    let nvals = per * if complex { 2 } else { 1 };
    let mut nodes = Vec::new();
    let mut values = Vec::new();
    while k < rest.len() {
        let l = rest[k];
        if text::trim(l.text).is_empty() {
            k += 1;
            continue;
        }
        let node = parse_int(l.text).ok_or_else(|| ds.field(l, 1, "node label", l.text))?;
        let (v, used) = reals(ds, &rest[k + 1..], nvals, "node values")?;
        nodes.push(node);
        if complex {
            values.extend(v.chunks_exact(2).map(|c| Complex64::new(c[0], c[1])));
        } else {
            values.extend(v.iter().map(|&x| Complex64::new(x, 0.0)));
        }
        k += 1 + used;
    }
    Ok(NodalData {
        id,
        model_type: int_of(ds, r6, h[0], "model type")?,
        analysis_type: int_of(ds, r6, h[1], "analysis type")?,
        data_characteristic: int_of(ds, r6, h[2], "data characteristic")?,
        specific_data_type: int_of(ds, r6, h[3], "specific data type")?,
        data_type,
        values_per_node: per,
        ints: all_ints[2..].to_vec(),
        reals: reals_hdr,
        nodes,
        values,
    })
}

/// Dataset 151: model name, description, application, creation date, save date, program, write
/// date (text; missing lines are empty).
pub(crate) fn read151(lines: &[Line]) -> Header {
    let t = |i: usize| lines.get(i).map(|l| text::text(l.text)).unwrap_or_default();
    Header {
        model_name: t(0),
        description: t(1),
        db_app: t(2),
        dates: vec![t(3), t(4), t(6)],
        program: t(5),
    }
}

/// Dataset 164: (I10,20A1,I10) units code, description, temperature mode; (3D25.17) length,
/// force, temperature factors; (D25.17) temperature offset.
pub(crate) fn read164(ds: &DsCtx, lines: &[Line]) -> Result<Units, IoError> {
    let Some(first) = lines.first() else {
        return Err(ds.at(ds.start + 1, "truncated: record 1 is missing"));
    };
    let f = fields(first.text, &[10, 20, 10]);
    let code = parse_int(f[0].0).ok_or_else(|| ds.field(first, 1, "units code", f[0].0))?;
    let temperature_mode = parse_int(f[2].0).unwrap_or(0);
    let rest: Vec<&Line> = lines[1..].iter().collect();
    let mut v = Vec::with_capacity(4);
    for l in &rest {
        for t in text::tokens(l.text) {
            v.push(
                parse_real(t)
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| ds.field(l, 1, "unit factor", t))?,
            );
        }
    }
    if v.len() < 4 {
        return Err(ds.at(
            lines.last().map_or(ds.start, |l| l.number),
            format!("truncated: {} of the 4 unit factors", v.len()),
        ));
    }
    if v[..3].contains(&0.0) {
        return Err(ds.at(first.number + 1, "a unit factor is 0"));
    }
    Ok(Units {
        code,
        description: text::text(f[1].0),
        temperature_mode,
        length: v[0],
        force: v[1],
        temperature: v[2],
        temperature_offset: v[3],
    })
}
