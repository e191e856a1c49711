//! Least-squares frequency-domain (LSFD) residues for given poles, and what follows from them:
//! complex and real-normal mode shapes, MPC, MPD, modal scaling at a driving point.
//!
//! Each FRF row (output o, reference b) is fitted, in the form it was measured in
//! ((i w)^k times receptance, k = 0, 1, 2), by
//!
//!   H(w) = (i w)^k [ sum_r ( R_r / (i w - lambda_r) + conj(R_r) / (i w - conj(lambda_r)) )
//!                    - LR / w^2 + UR ]
//!
//! with complex residues R_r and complex lower (LR: modes below the band, mass-like) and upper
//! (UR: modes above, stiffness-like) residuals. All rows share the basis, so one SVD of the
//! real-stacked basis solves every row.

use nalgebra::DMatrix;
use num_complex::Complex64;
use serde::Serialize;

use super::lscf::FrfRows;
use super::{FrfForm, ModalError, normalize_shape};

/// Residues and the fit they give.
#[derive(Debug, Clone, PartialEq)]
pub struct LsfdResult {
    /// `residues[r][row]`: receptance residue of mode r on FRF row `o * references + b`.
    pub residues: Vec<Vec<Complex64>>,
    /// Lower and upper residual per row.
    pub lower_residual: Vec<Complex64>,
    /// Upper residual per row (modes above the band).
    pub upper_residual: Vec<Complex64>,
    /// The synthesized FRFs (same form and lines as the input band), one per row.
    pub synthesized: Vec<Vec<Complex64>>,
    /// Indices of the input lines the fit used.
    pub lines: Vec<usize>,
    /// Fit error per row: ||H_syn - H|| / ||H|| over the band, percent.
    pub fit_error_percent: Vec<f64>,
}

fn basis(lambdas: &[Complex64], w: f64, k: i32) -> Vec<Complex64> {
    let jw = Complex64::new(0.0, w);
    let factor = jw.powi(k);
    let mut out = Vec::with_capacity(2 * lambdas.len() + 4);
    for &lam in lambdas {
        let (a, b) = (1.0 / (jw - lam), 1.0 / (jw - lam.conj()));
        // Re R multiplies a + b, Im R multiplies i a - i b.
        out.push(factor * (a + b));
        out.push(factor * Complex64::new(0.0, 1.0) * (a - b));
    }
    let lower = factor * (-1.0 / (w * w));
    out.push(lower);
    out.push(lower * Complex64::new(0.0, 1.0));
    out.push(factor);
    out.push(factor * Complex64::new(0.0, 1.0));
    out
}

fn form_power(form: FrfForm) -> i32 {
    match form {
        FrfForm::Receptance => 0,
        FrfForm::Mobility => 1,
        FrfForm::Accelerance => 2,
    }
}

/// Fits residues for the poles `lambdas` (rad/s, Im > 0) to every row of `frf` over `band_hz`.
pub fn lsfd(
    frf: &FrfRows<'_>,
    form: FrfForm,
    lambdas: &[Complex64],
    band_hz: Option<(f64, f64)>,
) -> Result<LsfdResult, ModalError> {
    let (lo, hi) = band_hz.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
    let lines: Vec<usize> = (0..frf.frequency_hz.len())
        .filter(|&k| {
            let f = frf.frequency_hz[k];
            f > 0.0 && f >= lo && f <= hi
        })
        .collect();
    let unknowns = 2 * lambdas.len() + 4;
    if 2 * lines.len() < unknowns {
        return Err(ModalError::BadGrid(format!(
            "{} lines cannot fit {} modes with residuals",
            lines.len(),
            lambdas.len()
        )));
    }
    let k = form_power(form);
    let nl = lines.len();
    let omega: Vec<f64> = lines
        .iter()
        .map(|&i| 2.0 * std::f64::consts::PI * frf.frequency_hz[i])
        .collect();
    let rows_basis: Vec<Vec<Complex64>> = omega.iter().map(|&w| basis(lambdas, w, k)).collect();
    let mut a = DMatrix::<f64>::zeros(2 * nl, unknowns);
    for (i, b) in rows_basis.iter().enumerate() {
        for (j, v) in b.iter().enumerate() {
            a[(i, j)] = v.re;
            a[(nl + i, j)] = v.im;
        }
    }
    // Column scaling: the residual columns differ from the modal ones by orders of magnitude.
    let norms: Vec<f64> = (0..unknowns)
        .map(|j| a.column(j).norm().max(f64::MIN_POSITIVE))
        .collect();
    for (j, s) in norms.iter().enumerate() {
        a.column_mut(j).scale_mut(1.0 / s);
    }
    let nrows = frf.rows.len();
    let mut rhs = DMatrix::<f64>::zeros(2 * nl, nrows);
    for (r, row) in frf.rows.iter().enumerate() {
        for (i, &line) in lines.iter().enumerate() {
            rhs[(i, r)] = row[line].re;
            rhs[(nl + i, r)] = row[line].im;
        }
    }
    let svd = a.svd(true, true);
    let mut x = svd
        .solve(&rhs, 1e-12)
        .map_err(|e| ModalError::BadGrid(format!("LSFD least squares failed: {e}")))?;
    for (j, s) in norms.iter().enumerate() {
        x.row_mut(j).scale_mut(1.0 / s);
    }
    let m = lambdas.len();
    let residues: Vec<Vec<Complex64>> = (0..m)
        .map(|r| {
            (0..nrows)
                .map(|c| Complex64::new(x[(2 * r, c)], x[(2 * r + 1, c)]))
                .collect()
        })
        .collect();
    let lower_residual = (0..nrows)
        .map(|c| Complex64::new(x[(2 * m, c)], x[(2 * m + 1, c)]))
        .collect();
    let upper_residual = (0..nrows)
        .map(|c| Complex64::new(x[(2 * m + 2, c)], x[(2 * m + 3, c)]))
        .collect();
    let mut synthesized = Vec::with_capacity(nrows);
    let mut fit_error_percent = Vec::with_capacity(nrows);
    for c in 0..nrows {
        let syn: Vec<Complex64> = rows_basis
            .iter()
            .map(|b| {
                b.iter()
                    .enumerate()
                    .map(|(j, v)| v * x[(j, c)])
                    .sum::<Complex64>()
            })
            .collect();
        let (mut num, mut den) = (0.0, 0.0);
        for (i, &line) in lines.iter().enumerate() {
            num += (syn[i] - frf.rows[c][line]).norm_sqr();
            den += frf.rows[c][line].norm_sqr();
        }
        fit_error_percent.push(if den > 0.0 {
            100.0 * (num / den).sqrt()
        } else {
            0.0
        });
        synthesized.push(syn);
    }
    Ok(LsfdResult {
        residues,
        lower_residual,
        upper_residual,
        synthesized,
        lines,
        fit_error_percent,
    })
}

/// A mode's shape over the outputs from its residues, with its quality figures.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct ShapeFit {
    /// Complex shape (one value per output), scaled so the largest |value| is 1 and real.
    #[serde(skip)]
    pub complex: Vec<Complex64>,
    /// Real normal-mode approximation: the complex shape projected on its principal direction
    /// in the complex plane, max |value| = 1, largest positive.
    pub real: Vec<f64>,
    /// Modal phase collinearity, 0..1 (1: all components in phase or in antiphase).
    pub mpc: f64,
    /// Mean phase deviation from the principal direction, degrees, weighted by |value|.
    pub mpd_deg: f64,
    /// Modal mass for the `real` shape's scaling, when a driving point was given.
    pub modal_mass: Option<f64>,
    /// Mass-normalized real shape, when a driving point was given.
    pub mass_normalized: Option<Vec<f64>>,
}

/// The shape of mode `r` (pole `lambda`) from LSFD residues over `references` references.
/// `driving_point`: the (output, reference) pair measured at one DOF in one direction.
pub fn shape_fit(
    residues: &[Complex64],
    references: usize,
    lambda: Complex64,
    driving_point: Option<(usize, usize)>,
) -> ShapeFit {
    let outputs = residues.len() / references.max(1);
    // Rank-one residue matrix R = psi L^T: the reference with the largest residues carries psi.
    let b_best = (0..references)
        .max_by(|&a, &b| {
            let na: f64 = (0..outputs)
                .map(|o| residues[o * references + a].norm_sqr())
                .sum();
            let nb: f64 = (0..outputs)
                .map(|o| residues[o * references + b].norm_sqr())
                .sum();
            na.total_cmp(&nb)
        })
        .unwrap_or(0);
    let raw: Vec<Complex64> = (0..outputs)
        .map(|o| residues[o * references + b_best])
        .collect();
    let (mpc, angle) = collinearity(&raw);
    let rot = Complex64::from_polar(1.0, -angle);
    let rotated: Vec<Complex64> = raw.iter().map(|v| v * rot).collect();
    let real_raw: Vec<f64> = rotated.iter().map(|v| v.re).collect();
    let real = normalize_shape(&real_raw);
    let amax = rotated.iter().map(|v| v.norm()).fold(0.0, f64::max);
    let sign = if real_raw
        .iter()
        .zip(&real)
        .any(|(a, b)| *a != 0.0 && a.signum() != b.signum())
    {
        -1.0
    } else {
        1.0
    };
    let complex: Vec<Complex64> = rotated
        .iter()
        .map(|v| v * (sign / amax.max(f64::MIN_POSITIVE)))
        .collect();
    let wsum: f64 = raw.iter().map(|v| v.norm()).sum();
    let mpd_deg = if wsum > 0.0 {
        rotated
            .iter()
            .map(|v| {
                let n = v.norm();
                if n == 0.0 {
                    0.0
                } else {
                    n * (v.re.abs() / n).clamp(0.0, 1.0).acos().to_degrees()
                }
            })
            .sum::<f64>()
            / wsum
    } else {
        0.0
    };
    let (modal_mass, mass_normalized) = match driving_point {
        Some((o, b)) if b == b_best && o < outputs => {
            // Receptance residue of a mass-normalized mode: R_ob = psi_o psi_b / (2 i w_d).
            let two_i_wd = Complex64::new(0.0, 2.0 * lambda.im);
            let psi_b2 = (residues[o * references + b] * two_i_wd).re;
            if psi_b2 > 0.0 {
                // For a normal mode R * 2 i w_d is real; its real part is the projection.
                let psi_b = psi_b2.sqrt();
                let psi: Vec<f64> = raw.iter().map(|r| (r * two_i_wd).re / psi_b).collect();
                let pmax = psi.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
                (Some(1.0 / (pmax * pmax)), Some(psi))
            } else {
                (None, None)
            }
        }
        _ => (None, None),
    };
    ShapeFit {
        complex,
        real,
        mpc,
        mpd_deg,
        modal_mass,
        mass_normalized,
    }
}

/// MPC from the eigenvalues of the 2 x 2 covariance of (Re, Im) and the principal angle.
fn collinearity(v: &[Complex64]) -> (f64, f64) {
    let sxx: f64 = v.iter().map(|c| c.re * c.re).sum();
    let syy: f64 = v.iter().map(|c| c.im * c.im).sum();
    let sxy: f64 = v.iter().map(|c| c.re * c.im).sum();
    let tr = sxx + syy;
    if tr == 0.0 {
        return (1.0, 0.0);
    }
    let disc = ((sxx - syy).powi(2) + 4.0 * sxy * sxy).sqrt();
    let (l1, l2) = (0.5 * (tr + disc), 0.5 * (tr - disc));
    let mpc = ((l1 - l2) / (l1 + l2)).powi(2);
    let angle = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    (mpc, angle)
}
