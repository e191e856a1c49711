//! Test geometry (nodes, coordinate systems, trace lines, elements) and sets of mode shapes, as
//! data: read from UFF 15/2411, 18/2420, 82, 2412 and 55 (see `io::uff`), drawn by `plot`,
//! measured on by test campaigns.
//!
//! ```
//! use modalkit::geometry::{CoordinateSystem, Geometry, Node};
//! let mut g = Geometry::default();
//! // A local system 1 m up z, turned 90 degrees about z: its x axis is global y.
//! g.coordinate_systems.push(CoordinateSystem {
//!     id: 1,
//!     kind: 0,
//!     name: "top".into(),
//!     axes: [[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
//!     origin: [0.0, 0.0, 1.0],
//! });
//! g.nodes.push(Node { id: 7, def_cs: 1, disp_cs: 0, color: 0, xyz: [2.0, 0.0, 0.0] });
//! let p = g.global_xyz(&g.nodes[0]).unwrap();
//! assert!((p[0] - 0.0).abs() < 1e-12 && (p[1] - 2.0).abs() < 1e-12 && (p[2] - 1.0).abs() < 1e-12);
//! ```

use num_complex::Complex64;

/// A measurement point.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    /// Node label as the file numbers it.
    pub id: i64,
    /// Coordinate system the coordinates are given in (0: global).
    pub def_cs: i64,
    /// Coordinate system the node's displacements (DOF directions) are given in (0: global).
    pub disp_cs: i64,
    /// Display colour code (UFF colour number).
    pub color: i64,
    /// Coordinates in `def_cs` (cartesian x, y, z; cylindrical r, theta in degrees, z;
    /// spherical r, theta, phi in degrees), in m when the file's units were known.
    pub xyz: [f64; 3],
}

/// A local coordinate system: its axes and origin in the global system.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinateSystem {
    /// Coordinate system label.
    pub id: i64,
    /// 0 cartesian, 1 cylindrical, 2 spherical.
    pub kind: i32,
    /// Name given in the file.
    pub name: String,
    /// Unit vectors of the local x, y and z axes, in global coordinates (rows).
    pub axes: [[f64; 3]; 3],
    /// The local origin in global coordinates.
    pub origin: [f64; 3],
}

impl CoordinateSystem {
    /// Global coordinates of a point given in this system.
    pub fn to_global(&self, local: [f64; 3]) -> [f64; 3] {
        let c = match self.kind {
            1 => {
                let t = local[1].to_radians();
                [local[0] * t.cos(), local[0] * t.sin(), local[2]]
            }
            2 => {
                let (t, p) = (local[1].to_radians(), local[2].to_radians());
                [
                    local[0] * t.sin() * p.cos(),
                    local[0] * t.sin() * p.sin(),
                    local[0] * t.cos(),
                ]
            }
            _ => local,
        };
        let mut g = self.origin;
        for (axis, v) in self.axes.iter().zip(c) {
            for k in 0..3 {
                g[k] += axis[k] * v;
            }
        }
        g
    }
}

/// The dot product of two 3-vectors.
pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The cross product a x b of two 3-vectors.
pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// A trace line: a polyline through nodes, drawn between the measurement points; node 0 lifts
/// the pen (starts a new polyline).
#[derive(Debug, Clone, PartialEq)]
pub struct TraceLine {
    /// Trace line number.
    pub id: i64,
    /// Display colour code.
    pub color: i64,
    /// Name given in the file.
    pub label: String,
    /// Node labels in drawing order (0: pen up).
    pub nodes: Vec<i64>,
}

impl TraceLine {
    /// The line as node pairs (segments), pen-ups (node 0) removed.
    pub fn segments(&self) -> Vec<(i64, i64)> {
        self.nodes
            .windows(2)
            .filter(|w| w[0] != 0 && w[1] != 0)
            .map(|w| (w[0], w[1]))
            .collect()
    }
}

/// A finite element (for display): its type code (UFF FE descriptor) and nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    /// Element label.
    pub id: i64,
    /// UFF FE descriptor id: 11 rod, 21-24 beams, 41/91 triangles, 44/94 quadrilaterals, ...
    pub fe_descriptor: i64,
    /// Display colour code.
    pub color: i64,
    /// Node labels of its corners, in the descriptor's order.
    pub nodes: Vec<i64>,
}

/// Everything that describes where the test points are.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Geometry {
    /// Measurement points.
    pub nodes: Vec<Node>,
    /// Local coordinate systems the nodes refer to.
    pub coordinate_systems: Vec<CoordinateSystem>,
    /// Trace lines between the nodes.
    pub lines: Vec<TraceLine>,
    /// Display elements.
    pub elements: Vec<Element>,
}

impl Geometry {
    /// Whether nothing is known.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty() && self.lines.is_empty() && self.elements.is_empty()
    }

    /// The coordinate system with this id (0 and unknown ids are global: `None`).
    pub fn system(&self, id: i64) -> Option<&CoordinateSystem> {
        if id == 0 {
            return None;
        }
        self.coordinate_systems.iter().find(|c| c.id == id)
    }

    /// A node's global coordinates; `None` when it refers to a coordinate system that is not
    /// defined.
    pub fn global_xyz(&self, node: &Node) -> Option<[f64; 3]> {
        if node.def_cs == 0 {
            return Some(node.xyz);
        }
        self.system(node.def_cs).map(|cs| cs.to_global(node.xyz))
    }

    /// The node with this id.
    pub fn node(&self, id: i64) -> Option<&Node> {
        self.nodes.iter().find(|n| n.id == id)
    }
}

/// One mode: frequency, damping, modal mass and its shape at nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct NodalMode {
    /// Mode number as the file gives it (1-based).
    pub number: i64,
    /// Natural (or damped, as the file gives it) frequency, Hz.
    pub frequency_hz: f64,
    /// Viscous damping ratio (NaN when the file does not give one).
    pub zeta: f64,
    /// Modal mass (for the file's scaling), when given.
    pub modal_mass: Option<f64>,
    /// Shape values per node: 3 (translations) or 6 (translations and rotations) per node, in
    /// the node's displacement coordinate system.
    pub shape: Vec<NodeShape>,
    /// Whether the shape is complex (complex modes) rather than real (normal modes).
    pub complex: bool,
    /// The dataset's first ID line.
    pub label: String,
}

/// A mode shape's values at one node.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeShape {
    /// Node label.
    pub node: i64,
    /// Shape values in the node's DOF directions.
    pub values: Vec<Complex64>,
}

/// A set of modes, ordered as read.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModeSet {
    /// The modes.
    pub modes: Vec<NodalMode>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cylindrical_and_pen_up() {
        let cs = CoordinateSystem {
            id: 2,
            kind: 1,
            name: String::new(),
            axes: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            origin: [1.0, 0.0, 0.0],
        };
        let p = cs.to_global([2.0, 90.0, 3.0]);
        assert!((p[0] - 1.0).abs() < 1e-12 && (p[1] - 2.0).abs() < 1e-12 && p[2] == 3.0);
        let l = TraceLine {
            id: 1,
            color: 0,
            label: String::new(),
            nodes: vec![1, 2, 0, 3, 4],
        };
        assert_eq!(l.segments(), vec![(1, 2), (3, 4)]);
    }
}
