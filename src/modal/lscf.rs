//! Poly-reference least-squares complex frequency-domain estimator (LSCF / PolyMAX) with the
//! reduced normal equations.
//!
//! Model (right matrix fraction, z-domain basis): for output o, the row of FRFs over the l
//! references is H_o(w) = B_o(z) A(z)^-1 with z = exp(-i w dt), dt = 1 / (2 f_top),
//! A(z) = sum_{i=0..n} z^i alpha_i (l x l), B_o(z) = sum z^i beta_oi (1 x l). The linearized
//! error E_o = B_o(z) - H_o A(z), summed in squares over the lines of the band and their
//! negative-frequency mirrors (so every coefficient is real), gives per output
//!
//!   R_o = Re sum w X0^H X0,  S_o = Re sum w X0^H X_o,  T_o = Re sum w X_o^H X_o
//!
//! with X0 = [1, z, .., z^n] and X_o = -X0 (x) H_o. Eliminating the numerators leaves
//! M alpha = 0 with M = sum_o (T_o - S_o^T R_o^-1 S_o); alpha_n = I fixes the scale. R, S and T
//! are Toeplitz in the z powers and the order-n matrices are leading blocks of the top order's,
//! so one Cholesky factor L_o of R_o and X_o = L_o^-1 S_o serve every order: M_n is T_n minus
//! the Gram of the first n+1 rows of the X_o, accumulated row by row as the order rises.
//! Poles are the roots of det A(z) (eigenvalues of the block companion matrix):
//! lambda = -ln(z) / dt; participation factors are the left null vectors of A(z_r).

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use serde::Serialize;

use super::ModalError;
use super::pole::{OrderPoles, Pole};

/// Highest model order accepted (the normal matrices grow as (order x references)^2).
pub const MAX_ORDER: usize = 400;

/// The FRFs an LSCF fit runs on: one row per (output, reference) pair, row `o * references + b`.
#[derive(Debug, Clone, Copy)]
pub struct FrfRows<'a> {
    /// Frequency lines, Hz, increasing.
    pub frequency_hz: &'a [f64],
    /// FRF values, `outputs * references` rows of one value per line.
    pub rows: &'a [Vec<Complex64>],
    pub references: usize,
    /// Optional weight per output and line (coherence, or 1 / variance of the FRF);
    /// one row per output. `None`: unit weights.
    pub weights: Option<&'a [Vec<f64>]>,
}

/// LSCF settings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LscfConfig {
    /// Lines used, Hz (inclusive); `None`: every line.
    pub band_hz: Option<(f64, f64)>,
    /// Model orders analysed (each gives up to order x references poles).
    pub orders: Vec<usize>,
}

/// Poles at every analysed order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LscfResult {
    pub orders: Vec<OrderPoles>,
    /// Sampling time of the z-domain basis, 1 / (2 f_top), s.
    pub sampling_time_s: f64,
    /// Lines in the band.
    pub lines: usize,
    /// Band actually used (first and last line), Hz.
    pub band_hz: (f64, f64),
    /// Relative ridge added to the basis Gram matrix R where it was numerically singular
    /// (0: none).
    pub basis_regularization: f64,
}

/// Runs LSCF on `frf` at every order of `config.orders`.
///
/// ```
/// use modalkit::modal::lscf::{lscf, FrfRows, LscfConfig};
/// use num_complex::Complex64;
/// let f: Vec<f64> = (0..=400).map(|k| k as f64 * 0.25).collect();
/// let pole = |fn_hz: f64, z: f64| {
///     let wn = 2.0 * std::f64::consts::PI * fn_hz;
///     Complex64::new(-z * wn, wn * (1.0 - z * z).sqrt())
/// };
/// let p = pole(30.0, 0.02);
/// let h: Vec<Complex64> = f
///     .iter()
///     .map(|&f| {
///         let s = Complex64::new(0.0, 2.0 * std::f64::consts::PI * f);
///         Complex64::new(0.0, -1.0) / (s - p) + Complex64::new(0.0, 1.0) / (s - p.conj())
///     })
///     .collect();
/// let rows = [h];
/// let frf = FrfRows { frequency_hz: &f, rows: &rows, references: 1, weights: None };
/// let res = lscf(&frf, &LscfConfig { band_hz: None, orders: vec![16] }).unwrap();
/// let best = res.orders[0].poles.iter().find(|q| (q.frequency_hz - 30.0).abs() < 0.01).unwrap();
/// assert!((best.zeta - 0.02).abs() < 1e-6);
/// ```
pub fn lscf(frf: &FrfRows<'_>, config: &LscfConfig) -> Result<LscfResult, ModalError> {
    let l = frf.references;
    if l == 0 || frf.rows.is_empty() || !frf.rows.len().is_multiple_of(l) {
        return Err(ModalError::BadSetting {
            name: "references",
            reason: format!(
                "{} FRF rows cannot be split over {l} references",
                frf.rows.len()
            ),
        });
    }
    let n_out = frf.rows.len() / l;
    let nf = frf.frequency_hz.len();
    for (i, r) in frf.rows.iter().enumerate() {
        if r.len() != nf {
            return Err(ModalError::BadOutput {
                output: format!("row {i}"),
                reason: format!("{} values for {nf} lines", r.len()),
            });
        }
    }
    if let Some(w) = frf.weights
        && (w.len() != n_out || w.iter().any(|r| r.len() != nf))
    {
        return Err(ModalError::BadSetting {
            name: "weights",
            reason: format!("need {n_out} rows of {nf} weights"),
        });
    }
    let (lo, hi) = config.band_hz.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
    let lines: Vec<usize> = (0..nf)
        .filter(|&k| frf.frequency_hz[k] >= lo && frf.frequency_hz[k] <= hi)
        .collect();
    let mut orders = config.orders.clone();
    orders.sort_unstable();
    orders.dedup();
    let n = *orders.last().ok_or(ModalError::BadSetting {
        name: "orders",
        reason: "no model order given".into(),
    })?;
    if orders[0] == 0 || n > MAX_ORDER {
        return Err(ModalError::BadSetting {
            name: "orders",
            reason: format!("orders must lie in 1..={MAX_ORDER}"),
        });
    }
    if lines.len() < 2 || lines.len() * n_out < n + 1 {
        return Err(ModalError::BadGrid(format!(
            "{} lines in the band for order {n}: too few",
            lines.len()
        )));
    }
    let f_top = frf.frequency_hz[*lines.last().expect("lines")];
    let f_first = frf.frequency_hz[lines[0]];
    if f_top.is_nan() || f_top <= 0.0 {
        return Err(ModalError::BadGrid(
            "the band's top line must be above 0 Hz".into(),
        ));
    }
    let dt = 1.0 / (2.0 * f_top);
    // Scale the data to unit rms: the poles do not change and the normal matrices stay well
    // scaled.
    let rms = (frf
        .rows
        .iter()
        .flat_map(|r| lines.iter().map(move |&k| r[k].norm_sqr()))
        .sum::<f64>()
        / (lines.len() * frf.rows.len()) as f64)
        .sqrt();
    let scale = if rms > 0.0 { 1.0 / rms } else { 1.0 };

    let n1 = n + 1;
    let nl = n1 * l;
    // Toeplitz sequences, index m + n for m in -n..=n.
    let width = 2 * n + 1;
    let mut t_seq = vec![0.0; l * l * width];
    let mut r_common: Option<Vec<f64>> = None;
    let mut x_mats: Vec<DMatrix<f64>> = Vec::with_capacity(n_out);
    let mut regularization: f64 = 0.0;
    let mut zpow = vec![Complex64::new(0.0, 0.0); n1];
    // Line multiplicity in the two-sided sum: 0 Hz and the top line are their own mirrors.
    let multiplicity = |k: usize| {
        let f = frf.frequency_hz[k];
        if f == 0.0 || f == f_top { 1.0 } else { 2.0 }
    };
    for o in 0..n_out {
        let mut r_seq = vec![0.0; n1];
        let mut s_seq = vec![0.0; l * width];
        for &k in &lines {
            let theta = 2.0 * std::f64::consts::PI * frf.frequency_hz[k] * dt;
            let z = Complex64::new(theta.cos(), -theta.sin());
            zpow[0] = Complex64::new(1.0, 0.0);
            for m in 1..n1 {
                zpow[m] = zpow[m - 1] * z;
            }
            let w = multiplicity(k) * frf.weights.map_or(1.0, |w| w[o][k]);
            if r_common.is_none() || frf.weights.is_some() {
                for m in 0..n1 {
                    r_seq[m] += w * zpow[m].re;
                }
            }
            for b in 0..l {
                let h = frf.rows[o * l + b][k] * scale * w;
                let s = &mut s_seq[b * width..(b + 1) * width];
                for m in 0..n1 {
                    // Re(h z^m) and Re(h z^-m) = Re(h conj(z^m)).
                    let (a, c) = (h.re * zpow[m].re, h.im * zpow[m].im);
                    s[n + m] -= a - c;
                    if m > 0 {
                        s[n - m] -= a + c;
                    }
                }
                for a_ref in 0..l {
                    let g = frf.rows[o * l + a_ref][k].conj() * scale * h;
                    let t = &mut t_seq[(a_ref * l + b) * width..(a_ref * l + b + 1) * width];
                    for m in 0..n1 {
                        let (x, y) = (g.re * zpow[m].re, g.im * zpow[m].im);
                        t[n + m] += x - y;
                        if m > 0 {
                            t[n - m] += x + y;
                        }
                    }
                }
            }
        }
        if r_common.is_none() && frf.weights.is_none() {
            r_common = Some(r_seq.clone());
        }
        let r = r_common.as_ref().unwrap_or(&r_seq);
        let r_mat = DMatrix::from_fn(n1, n1, |p, q| r[p.abs_diff(q)]);
        // On a narrow band (far from 0 Hz) the z powers are nearly dependent at high orders and
        // R is numerically singular: a ridge of relative size 1e-14, 1e-13, .. makes it
        // factorable without moving the well-determined poles.
        let mut chol = r_mat.clone().cholesky();
        let mut ridge = 1e-14;
        while chol.is_none() && ridge < 1e-6 {
            let mut reg = r_mat.clone();
            for d in 0..n1 {
                reg[(d, d)] += ridge * r[0];
            }
            chol = reg.cholesky();
            regularization = regularization.max(ridge);
            ridge *= 10.0;
        }
        let chol = chol.ok_or_else(|| {
            ModalError::BadGrid(format!(
                "the {}-line band cannot support order {n} (singular basis)",
                lines.len()
            ))
        })?;
        let s_mat = DMatrix::from_fn(n1, nl, |p, col| {
            let (q, b) = (col / l, col % l);
            s_seq[b * width + (n + q) - p]
        });
        let x = chol
            .l()
            .solve_lower_triangular(&s_mat)
            .expect("Cholesky factor is invertible");
        x_mats.push(x);
    }
    let t_mat = DMatrix::from_fn(nl, nl, |row, col| {
        let (p, a) = (row / l, row % l);
        let (q, b) = (col / l, col % l);
        t_seq[(a * l + b) * width + (n + q) - p]
    });
    // Gram of the first rows of the X_o, grown with the order.
    let mut gram = DMatrix::<f64>::zeros(nl, nl);
    let mut rows_done = 0;
    let mut out = Vec::with_capacity(orders.len());
    for &order in &orders {
        while rows_done <= order {
            for x in &x_mats {
                let row = x.row(rows_done);
                gram.ger(1.0, &row.transpose(), &row.transpose(), 1.0);
            }
            rows_done += 1;
        }
        let size = (order + 1) * l;
        let m = t_mat.view((0, 0), (size, size)) - gram.view((0, 0), (size, size));
        let poles = order_poles(&m, order, l, dt)?;
        out.push(OrderPoles { order, poles });
    }
    Ok(LscfResult {
        orders: out,
        sampling_time_s: dt,
        lines: lines.len(),
        band_hz: (f_first, f_top),
        basis_regularization: regularization,
    })
}

/// Poles of one order from its reduced normal matrix `m` ((order+1) l square).
fn order_poles(m: &DMatrix<f64>, order: usize, l: usize, dt: f64) -> Result<Vec<Pole>, ModalError> {
    let k = order * l;
    let a = m.view((0, 0), (k, k)).into_owned();
    let rhs = -m.view((0, k), (k, l)).into_owned();
    let alpha = match a.clone().cholesky() {
        Some(c) => c.solve(&rhs),
        None => a.lu().solve(&rhs).ok_or_else(|| {
            ModalError::BadGrid(format!("singular normal equations at order {order}"))
        })?,
    };
    // Block companion matrix: z v = C v with v = [u; z u; ..; z^(n-1) u].
    let mut c = DMatrix::<f64>::zeros(k, k);
    for i in 0..k.saturating_sub(l) {
        c[(i, i + l)] = 1.0;
    }
    for i in 0..order {
        for r in 0..l {
            for s in 0..l {
                // Last block row: -alpha_i^T acting on the stacked u (alpha_i multiplies u).
                c[(k - l + r, i * l + s)] = -alpha[(i * l + r, s)];
            }
        }
    }
    let eig = c.complex_eigenvalues();
    let mut poles = Vec::with_capacity(k / 2 + 1);
    for z in eig.iter() {
        if z.norm() == 0.0 || !z.re.is_finite() || !z.im.is_finite() {
            continue;
        }
        let lambda = -z.ln() / dt;
        if lambda.im <= 0.0 {
            continue;
        }
        let vector = (l > 1).then(|| participation(&alpha, order, l, *z));
        poles.push(Pole::from_lambda(lambda, vector));
    }
    poles.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    Ok(poles)
}

/// Left null vector of A(z) = sum z^i alpha_i (alpha_n = I): the participation factors.
fn participation(alpha: &DMatrix<f64>, order: usize, l: usize, z: Complex64) -> Vec<Complex64> {
    let mut a = DMatrix::<Complex64>::zeros(l, l);
    let mut zi = Complex64::new(1.0, 0.0);
    for i in 0..=order {
        for r in 0..l {
            for s in 0..l {
                let v = if i == order {
                    if r == s { 1.0 } else { 0.0 }
                } else {
                    alpha[(i * l + r, s)]
                };
                a[(r, s)] += zi * v;
            }
        }
        zi *= z;
    }
    // w^T A = 0  <=>  A^T w = 0: the right singular vector of A^T for its smallest value.
    let svd = a.transpose().svd(false, true);
    let v_t = svd.v_t.expect("asked for V");
    let (imin, _) = svd
        .singular_values
        .iter()
        .enumerate()
        .min_by(|x, y| x.1.total_cmp(y.1))
        .expect("l >= 1");
    let row = v_t.row(imin);
    let w: DVector<Complex64> = row.adjoint();
    w.iter().copied().collect()
}
