//! Modes of the whole structure from the campaign's FRF matrix.
//!
//! The matrix is arranged as rows x columns for the poly-reference LSCF fit (`modal::fit`):
//! columns are the DOFs held fixed (the references of a roving-response test), rows the DOFs
//! that rove. A roving-hammer test (one fixed accelerometer, the force at changing points) has
//! more references than responses: by reciprocity (H_ij = H_ji) the matrix is transposed, the
//! accelerometer becomes the one column and the hammer points the rows. A row enters the fit only
//! when it is measured against every column. When LSCF finds nothing (or fails), peak picking on
//! the first column is the fallback. Shapes are real, max |value| = 1, one value per row DOF
//! along its positive axis; a row at the same DOF as a column (the driving point) scales them to
//! modal mass.

use std::collections::BTreeMap;

use num_complex::Complex64;
use serde::Serialize;

use super::description::{TestDescription, axis_name};
use super::finding::{Check, Severity};
use super::matrix::{FrfMatrix, band_lines};
use crate::modal::fit::{FitConfig, fit_modes};
use crate::modal::lscf::FrfRows;
use crate::modal::{FrfForm, ModalFrf, PickConfig, mac, pick_modes};

/// Lowest modal phase collinearity of a fitted pole taken as a mode of the structure.
pub const MIN_MPC: f64 = 0.5;

/// One shape value: `{node, direction, value}`.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct ShapeValue {
    /// The node's id in the geometry.
    pub node: i64,
    /// The positive axis the value is along: `+X`, `+Y` or `+Z` (of the node's csys when it
    /// has one).
    pub direction: String,
    /// The shape's value there (the largest |value| of the mode is 1).
    pub value: f64,
    /// At a node with a csys of its own: the value as a global vector, `value` times the
    /// local axis in global coordinates.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub global: Option<[f64; 3]>,
}

/// One mode of the structure.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct CampaignMode {
    /// Natural frequency, Hz.
    pub frequency_hz: f64,
    /// Damping ratio (fraction of critical); `None` when the fit gives none.
    pub zeta: Option<f64>,
    /// At every DOF in the fit, max |value| = 1.
    pub shape: Vec<ShapeValue>,
    /// Modal mass for this scaling, kg, when a driving point was measured.
    pub modal_mass_kg: Option<f64>,
    /// Modal phase collinearity (LSCF only).
    pub mpc: Option<f64>,
    /// `lscf` or `peak`.
    pub method: &'static str,
}

/// The modes with how they were found.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct CampaignModes {
    /// The modes, lowest first.
    pub modes: Vec<CampaignMode>,
    /// AutoMAC of the shapes.
    pub auto_mac: Vec<Vec<f64>>,
    /// `lscf`, `peak` or `none`.
    pub method: String,
    /// `responses` (rows are response DOFs) or `references` (transposed by reciprocity).
    pub rows_are: String,
    /// The columns (fixed DOFs) of the fit, `node+axis`.
    pub columns: Vec<String>,
    /// The driving point used for modal mass, if any.
    pub driving_point: Option<String>,
    /// Band fitted, Hz.
    pub band_hz: [f64; 2],
}

type Key = (i64, usize);

fn label(k: Key) -> String {
    format!("{}+{}", k.0, axis_name(k.1))
}

/// Fits the modes on the entries not in `excluded`.
pub fn fit(
    d: &TestDescription,
    m: &FrfMatrix,
    excluded: &[usize],
    checks: &mut Vec<Check>,
) -> CampaignModes {
    let used: Vec<usize> = (0..m.entries.len())
        .filter(|i| !excluded.contains(i))
        .collect();
    let mut responses: Vec<Key> = used.iter().map(|&i| m.entries[i].response.key()).collect();
    let mut references: Vec<Key> = used.iter().map(|&i| m.entries[i].reference.key()).collect();
    responses.sort_unstable();
    responses.dedup();
    references.sort_unstable();
    references.dedup();
    let transpose = references.len() > responses.len();
    let (rows_all, cols) = if transpose {
        (references, responses)
    } else {
        (responses, references)
    };
    let mut cell: BTreeMap<(Key, Key), usize> = BTreeMap::new();
    for &i in &used {
        let e = &m.entries[i];
        let (r, c) = if transpose {
            (e.reference.key(), e.response.key())
        } else {
            (e.response.key(), e.reference.key())
        };
        cell.entry((r, c)).or_insert(i);
    }
    let mut rows = Vec::new();
    for &r in &rows_all {
        let missing: Vec<String> = cols
            .iter()
            .filter(|&&c| !cell.contains_key(&(r, c)))
            .map(|&c| label(c))
            .collect();
        if missing.is_empty() {
            rows.push(r);
        } else {
            checks.push(Check::new(
                super::codes::INCOMPLETE_ROW,
                Severity::Warning,
                format!(
                    "DOF {} is not measured against {}: it is left out of the modal fit",
                    label(r),
                    missing.join(", ")
                ),
                Some(r.0),
                None,
            ));
        }
    }
    let (a, b) = band_lines(m, d.frf.band);
    let band_hz = [m.frequency_hz[a], m.frequency_hz[b]];
    let mut out = CampaignModes {
        method: "none".into(),
        rows_are: if transpose { "references" } else { "responses" }.into(),
        columns: cols.iter().map(|&c| label(c)).collect(),
        band_hz,
        ..CampaignModes::default()
    };
    if rows.is_empty() || b <= a + 4 {
        checks.push(Check::new(
            super::codes::NO_MODAL_FIT,
            Severity::Error,
            "no complete set of FRFs (or too few lines in the band) to fit modes on".into(),
            None,
            None,
        ));
        return out;
    }
    if rows.iter().any(|&r| {
        cols.iter().any(|&c| {
            m.entries[cell[&(r, c)]].h[a..=b]
                .iter()
                .any(|v| !v.is_finite())
        })
    }) {
        checks.push(Check::new(
            super::codes::NO_MODAL_FIT,
            Severity::Error,
            "an FRF of the fit is not finite in the band (singular input matrix of a \
             multiple-input measurement?): no modes fitted"
                .into(),
            None,
            None,
        ));
        return out;
    }
    let frf_rows: Vec<Vec<Complex64>> = rows
        .iter()
        .flat_map(|&r| cols.iter().map(move |&c| (r, c)))
        .map(|k| m.entries[cell[&k]].h.clone())
        .collect();
    let informative = used.iter().all(|&i| m.entries[i].coherence_informative());
    let weights: Option<Vec<Vec<f64>>> = informative.then(|| {
        rows.iter()
            .map(|&r| {
                (0..m.frequency_hz.len())
                    .map(|k| {
                        cols.iter()
                            .map(|&c| m.entries[cell[&(r, c)]].coherence[k].clamp(0.0, 1.0))
                            .sum::<f64>()
                            / cols.len() as f64
                    })
                    .collect()
            })
            .collect()
    });
    // Every (row, column) pair at one DOF is a driving point. The LSFD scaling uses the one
    // whose column carries the mode best; with several columns each candidate is fitted once
    // and a mode takes its modal mass from the first that gives one.
    let drivings: Vec<(usize, usize)> = rows
        .iter()
        .enumerate()
        .filter_map(|(o, r)| cols.iter().position(|c| c == r).map(|b| (o, b)))
        .collect();
    let driving = drivings.first().copied();
    out.driving_point = driving.map(|(o, _)| label(rows[o]));
    let names: Vec<String> = rows.iter().map(|&r| label(r)).collect();
    let config = FitConfig {
        band_hz: Some((band_hz[0], band_hz[1])),
        orders: d
            .frf
            .orders
            .map_or(crate::modal::fit::DEFAULT_ORDERS, |[lo, hi]| (lo, hi)),
        driving_point: driving,
        ..FitConfig::default()
    };
    let frf = FrfRows {
        frequency_hz: &m.frequency_hz,
        rows: &frf_rows,
        references: cols.len(),
        weights: weights.as_deref(),
    };
    let mut lscf = fit_modes(&frf, FrfForm::Accelerance, &names, &config);
    if let Ok(fit) = &mut lscf {
        for &dp in drivings.iter().skip(1) {
            if fit.modes.iter().all(|m| m.modal_mass.is_some()) {
                break;
            }
            let other = FitConfig {
                driving_point: Some(dp),
                ..config.clone()
            };
            let Ok(again) = fit_modes(&frf, FrfForm::Accelerance, &names, &other) else {
                continue;
            };
            for (a, b) in fit.modes.iter_mut().zip(&again.modes) {
                if a.modal_mass.is_none() && (a.frequency_hz - b.frequency_hz).abs() < 1e-9 {
                    a.modal_mass = b.modal_mass;
                }
            }
        }
    }
    let shape_of = |values: &[f64]| -> Vec<ShapeValue> {
        rows.iter()
            .zip(values)
            .map(|(&(node, axis), &value)| ShapeValue {
                node,
                direction: format!("+{}", axis_name(axis)),
                value,
                global: d
                    .has_csys(node)
                    .then(|| d.axis_vector(node, axis).map(|a| a * value)),
            })
            .collect()
    };
    match lscf {
        Ok(fit) if !fit.modes.is_empty() => {
            out.method = "lscf".into();
            out.modes = fit
                .modes
                .iter()
                .map(|fm| CampaignMode {
                    frequency_hz: fm.frequency_hz,
                    zeta: Some(fm.zeta),
                    shape: shape_of(&fm.shape.iter().map(|s| s.value).collect::<Vec<_>>()),
                    modal_mass_kg: fm.modal_mass,
                    mpc: Some(fm.mpc),
                    method: "lscf",
                })
                .collect();
            // A pole whose shape is far from a normal mode's (MPC near 0: phases scattered
            // over the points) is a computational mode of the fit on noise, not a mode of a
            // lightly damped structure: said and left out, unless it is all there is.
            let (normal, scattered): (Vec<_>, Vec<_>) = std::mem::take(&mut out.modes)
                .into_iter()
                .partition(|m| m.mpc.is_none_or(|p| p >= MIN_MPC));
            if normal.is_empty() {
                out.modes = scattered;
            } else {
                for m in &scattered {
                    checks.push(Check::new(
                        super::codes::LOW_MPC,
                        Severity::Info,
                        format!(
                            "the pole at {:.2} Hz (zeta {:.4}) has a shape with MPC {:.2} (a \
                             normal mode's is near 1): taken as a computational mode of the fit, \
                             not a mode of the structure, and left out",
                            m.frequency_hz,
                            m.zeta.unwrap_or(f64::NAN),
                            m.mpc.unwrap_or(f64::NAN)
                        ),
                        None,
                        None,
                    ));
                }
                out.modes = normal;
            }
        }
        other => {
            let why = match other {
                Err(e) => e.to_string(),
                Ok(_) => "no stable pole".into(),
            };
            let outputs: Vec<ModalFrf> = rows
                .iter()
                .map(|&r| {
                    let e = &m.entries[cell[&(r, cols[0])]];
                    let o = ModalFrf::new(label(r), FrfForm::Accelerance, e.h.clone());
                    if e.coherence_informative() {
                        o.with_coherence(e.coherence.clone())
                    } else {
                        o
                    }
                })
                .collect();
            let pick = PickConfig {
                fmin_hz: Some(band_hz[0]),
                fmax_hz: Some(band_hz[1]),
                ..PickConfig::default()
            };
            match pick_modes(&m.frequency_hz, &outputs, &pick) {
                Ok(r) => {
                    checks.push(Check::new(
                        super::codes::MODAL_FIT_FALLBACK,
                        Severity::Warning,
                        format!("the LSCF fit found no modes ({why}): the modes are peak-picked"),
                        None,
                        None,
                    ));
                    out.method = "peak".into();
                    out.modes = r
                        .modes
                        .iter()
                        .map(|pm| CampaignMode {
                            frequency_hz: pm.frequency_hz,
                            zeta: pm.zeta,
                            shape: shape_of(&pm.shape.iter().map(|s| s.value).collect::<Vec<_>>()),
                            modal_mass_kg: None,
                            mpc: None,
                            method: "peak",
                        })
                        .collect();
                }
                Err(e) => checks.push(Check::new(
                    super::codes::NO_MODAL_FIT,
                    Severity::Error,
                    format!("neither LSCF ({why}) nor peak picking ({e}) found modes"),
                    None,
                    None,
                )),
            }
        }
    }
    out.auto_mac = out
        .modes
        .iter()
        .map(|x| {
            out.modes
                .iter()
                .map(|y| {
                    let vx: Vec<f64> = x.shape.iter().map(|s| s.value).collect();
                    let vy: Vec<f64> = y.shape.iter().map(|s| s.value).collect();
                    mac(&vx, &vy).unwrap_or(f64::NAN)
                })
                .collect()
        })
        .collect();
    out
}
