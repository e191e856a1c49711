//! Mode shapes by quadrature picking, normalization, MAC and baseline comparison.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use super::{FREQUENCY_SHIFT_FLAG_PERCENT, Mode};

/// One component of a mode shape: the response point and its normalized value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ShapeComponent {
    /// The output (response point) name.
    pub output: String,
    /// The shape component, normalized (largest |value| = 1).
    pub value: f64,
}

/// Normalizes a shape so its largest |component| is 1 and that component is positive (the
/// textbook's "equal maximum" convention, sign fixed so tools agree). An all-zero or empty
/// shape is returned unchanged.
///
/// ```
/// use modalkit::modal::normalize_shape;
/// assert_eq!(normalize_shape(&[0.5, -2.0, 1.0]), vec![-0.25, 1.0, -0.5]);
/// ```
pub fn normalize_shape(values: &[f64]) -> Vec<f64> {
    let big = values
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .max_by(|a, b| a.abs().total_cmp(&b.abs()));
    match big {
        Some(b) if b != 0.0 => values.iter().map(|v| v / b).collect(),
        _ => values.to_vec(),
    }
}

/// Modal assurance criterion of two complex shapes, |a^H b|^2 / ((a^H a)(b^H b)): 1 for
/// proportional shapes, 0 for orthogonal ones. `None` when the lengths differ or a shape is
/// zero.
///
/// ```
/// use modalkit::modal::mac_complex;
/// use num_complex::Complex64;
/// let a = [Complex64::new(1.0, 0.0), Complex64::new(0.0, 2.0)];
/// let b: Vec<Complex64> = a.iter().map(|v| v * Complex64::new(0.0, -3.0)).collect();
/// assert!((mac_complex(&a, &b).unwrap() - 1.0).abs() < 1e-12);
/// ```
pub fn mac_complex(a: &[Complex64], b: &[Complex64]) -> Option<f64> {
    if a.len() != b.len() || a.is_empty() {
        return None;
    }
    let ab: Complex64 = a.iter().zip(b).map(|(x, y)| x.conj() * y).sum();
    let aa: f64 = a.iter().map(|x| x.norm_sqr()).sum();
    let bb: f64 = b.iter().map(|x| x.norm_sqr()).sum();
    (aa > 0.0 && bb > 0.0).then(|| ab.norm_sqr() / (aa * bb))
}

/// MAC of two real shapes (see [`mac_complex`]).
///
/// ```
/// use modalkit::modal::mac;
/// assert!((mac(&[1.0, 1.0], &[1.0, -1.0]).unwrap()).abs() < 1e-12);
/// assert!((mac(&[1.0, 2.0], &[-2.0, -4.0]).unwrap() - 1.0).abs() < 1e-12);
/// ```
pub fn mac(a: &[f64], b: &[f64]) -> Option<f64> {
    if a.len() != b.len() || a.is_empty() {
        return None;
    }
    let ab: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
    let aa: f64 = a.iter().map(|x| x * x).sum();
    let bb: f64 = b.iter().map(|x| x * x).sum();
    (aa > 0.0 && bb > 0.0).then(|| ab * ab / (aa * bb))
}

fn values(m: &Mode) -> Vec<f64> {
    m.shape.iter().map(|c| c.value).collect()
}

/// Auto-MAC matrix between the modes' shapes: off-diagonal values near 0 show the modes are
/// distinct; a value near 1 means two "modes" look alike (a split peak, or too few points to
/// tell them apart). Entries that cannot be computed (a zero shape) are NaN.
pub fn auto_mac(modes: &[Mode]) -> Vec<Vec<f64>> {
    let shapes: Vec<Vec<f64>> = modes.iter().map(values).collect();
    shapes
        .iter()
        .map(|a| {
            shapes
                .iter()
                .map(|b| mac(a, b).unwrap_or(f64::NAN))
                .collect()
        })
        .collect()
}

/// A mode of a baseline result (as written by `modalkit modes --json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct BaselineMode {
    /// Natural frequency, Hz.
    pub frequency_hz: f64,
    /// Shape components by output name (empty: compare frequencies only).
    #[serde(default)]
    pub shape: Vec<ShapeComponent>,
}

/// A current mode against its baseline counterpart.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct ModeComparison {
    /// Index of the current mode (0-based, in frequency order).
    pub mode: usize,
    /// The current mode's frequency, Hz.
    pub frequency_hz: f64,
    /// The matched baseline mode, if any.
    pub baseline_index: Option<usize>,
    /// The baseline mode's frequency, Hz.
    pub baseline_frequency_hz: Option<f64>,
    /// frequency - baseline, Hz, and in percent of the baseline.
    pub frequency_shift_hz: Option<f64>,
    /// frequency - baseline, percent of the baseline.
    pub frequency_change_percent: Option<f64>,
    /// MAC against the baseline shape over the outputs both have (by name).
    pub mac: Option<f64>,
    /// How the pair was matched: `mac` (best MAC) or `frequency` (nearest frequency).
    pub matched_by: String,
    /// True when |change| exceeds [`FREQUENCY_SHIFT_FLAG_PERCENT`].
    pub flagged: bool,
}

/// MAC over the outputs two shapes share by name, with the number of shared outputs.
fn shared_mac(a: &[ShapeComponent], b: &[ShapeComponent]) -> Option<f64> {
    let mut va = Vec::new();
    let mut vb = Vec::new();
    for ca in a {
        if let Some(cb) = b
            .iter()
            .find(|cb| cb.output.eq_ignore_ascii_case(&ca.output))
        {
            va.push(ca.value);
            vb.push(cb.value);
        }
    }
    if va.len() < 2 {
        return None;
    }
    mac(&va, &vb)
}

/// Minimum MAC for a pairing by shape; below it the nearest frequency decides.
const MATCH_MIN_MAC: f64 = 0.8;

/// Pairs each current mode with a baseline mode (the best MAC above 0.8 when shapes share at
/// least two outputs, else the nearest frequency) and reports the frequency shift, flagging
/// changes beyond 10% (textbook case study 7.1, Ponte Morandi).
///
/// ```
/// use modalkit::modal::{compare_with_baseline, BaselineMode};
/// let base = [BaselineMode { frequency_hz: 10.0, shape: vec![] }];
/// let c = compare_with_baseline(&[8.8], &[vec![]], &base);
/// assert!(c[0].flagged && (c[0].frequency_change_percent.unwrap() + 12.0).abs() < 1e-9);
/// ```
pub fn compare_with_baseline(
    frequencies_hz: &[f64],
    shapes: &[Vec<ShapeComponent>],
    baseline: &[BaselineMode],
) -> Vec<ModeComparison> {
    frequencies_hz
        .iter()
        .enumerate()
        .map(|(i, &f)| {
            let shape = shapes.get(i).map(Vec::as_slice).unwrap_or(&[]);
            let by_mac = baseline
                .iter()
                .enumerate()
                .filter_map(|(j, b)| Some((j, shared_mac(shape, &b.shape)?)))
                .filter(|&(_, m)| m >= MATCH_MIN_MAC)
                .max_by(|a, b| a.1.total_cmp(&b.1));
            let (j, matched_by) = match by_mac {
                Some((j, _)) => (Some(j), "mac"),
                None => (
                    baseline
                        .iter()
                        .enumerate()
                        .min_by(|a, b| {
                            (a.1.frequency_hz - f)
                                .abs()
                                .total_cmp(&(b.1.frequency_hz - f).abs())
                        })
                        .map(|(j, _)| j),
                    "frequency",
                ),
            };
            let b = j.and_then(|j| baseline.get(j));
            let shift = b.map(|b| f - b.frequency_hz);
            let pct = b
                .filter(|b| b.frequency_hz != 0.0)
                .map(|b| 100.0 * (f - b.frequency_hz) / b.frequency_hz);
            ModeComparison {
                mode: i,
                frequency_hz: f,
                baseline_index: j,
                baseline_frequency_hz: b.map(|b| b.frequency_hz),
                frequency_shift_hz: shift,
                frequency_change_percent: pct,
                mac: b.and_then(|b| shared_mac(shape, &b.shape)),
                matched_by: matched_by.into(),
                flagged: pct.is_some_and(|p| p.abs() > FREQUENCY_SHIFT_FLAG_PERCENT),
            }
        })
        .collect()
}
