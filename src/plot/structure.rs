//! Mode shapes drawn on the test structure: an isometric line drawing of the geometry (trace
//! lines between nodes), undeformed in grey and deformed in colour, animated with SMIL (no
//! script: it plays in a browser from a file and under a strict content-security policy; a
//! static viewer shows the deformed state).
//!
//! Displacements are scaled so the largest is [`AMPLITUDE_SHARE`] of the structure's size.
//! A node without a measured value takes the mean of its trace-line neighbours when at least two
//! have one; any other stays at rest and is drawn hollow.
//!
//! ```
//! use modalkit::geometry::{Geometry, Node, TraceLine};
//! use modalkit::plot::structure::{mode_shape_svg, NodeValue};
//! let mut g = Geometry::default();
//! for (id, x) in [(1, 0.0), (2, 0.5), (3, 1.0)] {
//!     g.nodes.push(Node { id, def_cs: 0, disp_cs: 0, color: 0, xyz: [x, 0.0, 0.0] });
//! }
//! g.lines.push(TraceLine { id: 1, color: 0, label: String::new(), nodes: vec![1, 2, 3] });
//! let shape = [NodeValue { node: 1, axis: 2, value: 0.5 }, NodeValue { node: 3, axis: 2, value: 1.0 }];
//! let svg = mode_shape_svg(&g, &shape, "mode 1");
//! assert!(svg.starts_with("<svg") && svg.contains("<animate"));
//! assert_eq!(svg.matches("class=\"deformed\"").count(), 2);
//! ```

use std::collections::BTreeMap;
use std::fmt::Write as _;

use crate::geometry::Geometry;

/// Largest displacement drawn, as a share of the structure's bounding-box diagonal.
pub const AMPLITUDE_SHARE: f64 = 0.15;

/// Drawing width in px.
pub const WIDTH: f64 = 480.0;
/// Drawing height in px.
pub const HEIGHT: f64 = 300.0;

/// Seconds per cycle of the animation.
pub const PERIOD_S: f64 = 1.6;

/// A shape value at one node along one axis (0 X, 1 Y, 2 Z of the node's displacement system).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NodeValue {
    /// The node's id in the geometry.
    pub node: i64,
    /// Direction: 0 X, 1 Y, 2 Z.
    pub axis: usize,
    /// The shape component.
    pub value: f64,
}

/// Isometric projection to the page plane (x right, y up).
fn project(p: [f64; 3]) -> [f64; 2] {
    let c = std::f64::consts::FRAC_PI_6.cos();
    let s = std::f64::consts::FRAC_PI_6.sin();
    [(p[0] - p[1]) * c, p[2] + (p[0] + p[1]) * s]
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The SVG drawing of one mode shape on `geometry`.
pub fn mode_shape_svg(geometry: &Geometry, shape: &[NodeValue], title: &str) -> String {
    let mut pos: BTreeMap<i64, [f64; 3]> = BTreeMap::new();
    for n in &geometry.nodes {
        if let Some(p) = geometry.global_xyz(n) {
            pos.insert(n.id, p);
        }
    }
    // Displacement vectors in global coordinates.
    let mut disp: BTreeMap<i64, [f64; 3]> = BTreeMap::new();
    for v in shape {
        let Some(node) = geometry.node(v.node) else {
            continue;
        };
        let axis = geometry
            .system(node.disp_cs)
            .map(|cs| cs.axes[v.axis.min(2)])
            .unwrap_or_else(|| {
                let mut a = [0.0; 3];
                a[v.axis.min(2)] = 1.0;
                a
            });
        let d = disp.entry(v.node).or_insert([0.0; 3]);
        for k in 0..3 {
            d[k] += axis[k] * v.value;
        }
    }
    let segments: Vec<(i64, i64)> = geometry
        .lines
        .iter()
        .flat_map(|l| l.segments())
        .filter(|(a, b)| pos.contains_key(a) && pos.contains_key(b))
        .collect();
    // Unmeasured nodes: the mean of measured trace-line neighbours, else at rest.
    let mut interpolated = Vec::new();
    let mut at_rest = Vec::new();
    for &id in pos.keys() {
        if disp.contains_key(&id) {
            continue;
        }
        let neighbours: Vec<[f64; 3]> = segments
            .iter()
            .filter_map(|&(a, b)| {
                if a == id {
                    disp.get(&b).copied()
                } else if b == id {
                    disp.get(&a).copied()
                } else {
                    None
                }
            })
            .collect();
        // One neighbour gives no interpolation (an end node would just copy it): at rest.
        if neighbours.len() < 2 {
            at_rest.push(id);
        } else {
            let mut m = [0.0; 3];
            for n in &neighbours {
                for k in 0..3 {
                    m[k] += n[k] / neighbours.len() as f64;
                }
            }
            interpolated.push((id, m));
        }
    }
    for (id, m) in interpolated {
        disp.insert(id, m);
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in pos.values() {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let size = (0..3)
        .map(|k| (hi[k] - lo[k]).max(0.0).powi(2))
        .sum::<f64>()
        .sqrt();
    let size = if size > 0.0 && size.is_finite() {
        size
    } else {
        1.0
    };
    let dmax = disp
        .values()
        .map(|d| d.iter().map(|v| v * v).sum::<f64>().sqrt())
        .fold(0.0, f64::max);
    let gain = if dmax > 0.0 {
        AMPLITUDE_SHARE * size / dmax
    } else {
        0.0
    };
    let state = |id: i64, s: f64| -> [f64; 2] {
        let p = pos[&id];
        let d = disp.get(&id).copied().unwrap_or([0.0; 3]);
        project([
            p[0] + s * gain * d[0],
            p[1] + s * gain * d[1],
            p[2] + s * gain * d[2],
        ])
    };
    // Page scale from the extremes of the undeformed and both deformed states.
    let (mut plo, mut phi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for &id in pos.keys() {
        for s in [-1.0, 0.0, 1.0] {
            let q = state(id, s);
            for k in 0..2 {
                plo[k] = plo[k].min(q[k]);
                phi[k] = phi[k].max(q[k]);
            }
        }
    }
    let margin = 24.0;
    let top = 28.0;
    let span = [(phi[0] - plo[0]).max(1e-12), (phi[1] - plo[1]).max(1e-12)];
    let scale = ((WIDTH - 2.0 * margin) / span[0]).min((HEIGHT - top - margin) / span[1]);
    let scale = if scale.is_finite() { scale } else { 1.0 };
    let ox = margin + 0.5 * ((WIDTH - 2.0 * margin) - scale * span[0]);
    let oy = top + 0.5 * ((HEIGHT - top - margin) - scale * span[1]);
    let page = |q: [f64; 2]| -> (f64, f64) {
        (ox + (q[0] - plo[0]) * scale, oy + (phi[1] - q[1]) * scale)
    };
    let at = |id: i64, s: f64| page(state(id, s));
    let mut svg = String::with_capacity(4096 + 600 * segments.len());
    let _ = write!(
        svg,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{WIDTH}\" height=\"{HEIGHT}\" \
         viewBox=\"0 0 {WIDTH} {HEIGHT}\" class=\"mode-shape\">\
         <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\
         <text x=\"{}\" y=\"18\" font-family=\"sans-serif\" font-size=\"13\">{}</text>",
        margin,
        escape(title)
    );
    for &(a, b) in &segments {
        let (p, q) = (at(a, 0.0), at(b, 0.0));
        let _ = write!(
            svg,
            "<line class=\"undeformed\" x1=\"{:.2}\" y1=\"{:.2}\" x2=\"{:.2}\" y2=\"{:.2}\" \
             stroke=\"#b0b0b0\" stroke-width=\"1.2\" stroke-dasharray=\"4 3\"/>",
            p.0, p.1, q.0, q.1
        );
    }
    // Animation values: deformed, rest, opposite, rest, deformed.
    let cycle = |id: i64, k: usize| -> String {
        [1.0, 0.0, -1.0, 0.0, 1.0]
            .iter()
            .map(|&s| {
                let p = at(id, s);
                format!("{:.2}", if k == 0 { p.0 } else { p.1 })
            })
            .collect::<Vec<_>>()
            .join(";")
    };
    let animate = |attr: &str, values: String| {
        format!(
            "<animate attributeName=\"{attr}\" values=\"{values}\" dur=\"{PERIOD_S}s\" \
             repeatCount=\"indefinite\"/>"
        )
    };
    for &(a, b) in &segments {
        let (p, q) = (at(a, 1.0), at(b, 1.0));
        let _ = write!(
            svg,
            "<line class=\"deformed\" x1=\"{:.2}\" y1=\"{:.2}\" x2=\"{:.2}\" y2=\"{:.2}\" \
             stroke=\"#0b62c4\" stroke-width=\"2.2\">{}{}{}{}</line>",
            p.0,
            p.1,
            q.0,
            q.1,
            animate("x1", cycle(a, 0)),
            animate("y1", cycle(a, 1)),
            animate("x2", cycle(b, 0)),
            animate("y2", cycle(b, 1))
        );
    }
    for &id in pos.keys() {
        let rest = at_rest.contains(&id);
        let p = at(id, 1.0);
        let _ = write!(
            svg,
            "<circle class=\"{}\" cx=\"{:.2}\" cy=\"{:.2}\" r=\"3\" fill=\"{}\" stroke=\"#0b62c4\">{}{}<title>node {id}{}</title></circle>",
            if rest { "node at-rest" } else { "node" },
            p.0,
            p.1,
            if rest { "white" } else { "#0b62c4" },
            animate("cx", cycle(id, 0)),
            animate("cy", cycle(id, 1)),
            if rest {
                " (not measured, drawn at rest)"
            } else {
                ""
            }
        );
    }
    svg.push_str("</svg>\n");
    svg
}
