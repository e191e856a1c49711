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
//!
//! Cost (orders up to n on N_o outputs and N_f lines): on a grid of whole multiples of the line
//! spacing the Toeplitz sequences are DFTs (one FFT per sequence instead of N_f (n+1) terms);
//! the X_o and the Gram updates are matrix products; with one reference the poles of each order
//! are the roots of a scalar polynomial, found by the Aberth iteration from the previous
//! order's roots ([`super::roots`]) in O(n^2) instead of the companion matrix's O(n^3)
//! (which stays the fallback, and the method for several references).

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
    let sums = line_sums(frf, &lines, n, scale, f_top);
    let width = 2 * n + 1;

    // One Cholesky factor per distinct basis Gram matrix R (one for all outputs without
    // weights); X_o = L^-1 S_o through the explicit inverse of L, so that the products run
    // as matrix multiplications.
    let mut regularization: f64 = 0.0;
    let mut x_mats: Vec<DMatrix<f64>> = Vec::with_capacity(n_out);
    let mut l_inv: Option<DMatrix<f64>> = None;
    for o in 0..n_out {
        if l_inv.is_none() || sums.r.len() > 1 {
            let (inv, ridge) =
                basis_factor_inverse(&sums.r[o.min(sums.r.len() - 1)], n, lines.len())?;
            regularization = regularization.max(ridge);
            l_inv = Some(inv);
        }
        let s = &sums.s[o];
        let mut s_mat = DMatrix::<f64>::zeros(n1, nl);
        for q in 0..n1 {
            for b in 0..l {
                let seq = &s[b * width + q..b * width + q + n1];
                // Column q l + b holds s at lags q - p for p = 0..n: the sequence reversed.
                for (p, v) in s_mat.column_mut(q * l + b).iter_mut().enumerate() {
                    *v = seq[n - p];
                }
            }
        }
        x_mats.push(l_inv.as_ref().expect("factored above") * s_mat);
    }
    let t = &sums.t;
    let mut t_mat = DMatrix::<f64>::zeros(nl, nl);
    for q in 0..n1 {
        for b in 0..l {
            let mut col = t_mat.column_mut(q * l + b);
            for p in 0..n1 {
                for a in 0..l {
                    col[p * l + a] = t[(a * l + b) * width + (n + q) - p];
                }
            }
        }
    }
    // Gram of the first rows of the X_o, grown with the order by a product of the new rows.
    let mut gram = DMatrix::<f64>::zeros(nl, nl);
    let mut rows_done = 0;
    let mut out = Vec::with_capacity(orders.len());
    let mut m_buf = DMatrix::<f64>::zeros(nl, nl);
    let mut roots: Vec<Complex64> = Vec::new();
    for &order in &orders {
        let new_rows = order + 1 - rows_done;
        if new_rows > 0 {
            // Y^T with the new rows of every X_o as its columns.
            let mut y_t = DMatrix::<f64>::zeros(nl, new_rows * n_out);
            for (o, x) in x_mats.iter().enumerate() {
                for r in 0..new_rows {
                    y_t.column_mut(r * n_out + o)
                        .tr_copy_from(&x.row(rows_done + r));
                }
            }
            gram.gemm(1.0, &y_t, &y_t.transpose(), 1.0);
            rows_done = order + 1;
        }
        let size = (order + 1) * l;
        let mut m = m_buf.view_mut((0, 0), (size, size));
        m.copy_from(&t_mat.view((0, 0), (size, size)));
        m -= gram.view((0, 0), (size, size));
        let poles = order_poles(&m_buf, order, l, dt, &mut roots)?;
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

/// The Toeplitz sequences of the normal matrices: `r[o]` (lags 0..=n; a single entry when
/// every output shares it), `s[o]` (reference b's lags -n..=n at `b * (2n+1) + n + m`) and `t`
/// (summed over outputs; pair (a, b) at `(a * l + b) * (2n+1)`).
struct LineSums {
    r: Vec<Vec<f64>>,
    s: Vec<Vec<f64>>,
    t: Vec<f64>,
}

/// Sums over the lines of the band and their mirrors. On a grid of whole multiples of a line
/// spacing (any FFT-derived FRF) each sum over lines of x_k z_k^m is a DFT of length
/// 2 f_top / df, so one FFT per sequence gives every lag; otherwise the z powers are
/// accumulated line by line.
fn line_sums(frf: &FrfRows<'_>, lines: &[usize], n: usize, scale: f64, f_top: f64) -> LineSums {
    let l = frf.references;
    let n_out = frf.rows.len() / l;
    let width = 2 * n + 1;
    let shared_r = frf.weights.is_none();
    let weight = |o: usize, k: usize| frf.weights.map_or(1.0, |w| w[o][k]);
    if let Some((k_top, idx)) = grid_positions(frf.frequency_hz, lines, n) {
        let len = 2 * k_top;
        let fft = rustfft::FftPlanner::<f64>::new().plan_fft_forward(len);
        let mut scratch = vec![Complex64::new(0.0, 0.0); fft.get_inplace_scratch_len()];
        let mut buf = vec![Complex64::new(0.0, 0.0); len];
        // Line multiplicity in the two-sided sum: 0 Hz and the top line are their own mirrors.
        let mult: Vec<f64> = idx
            .iter()
            .map(|&i| if i == 0 || i == k_top { 1.0 } else { 2.0 })
            .collect();
        // Runs one DFT of the values placed at the lines' positions; returns the sums with
        // z^m (at m) and with conj(z)^m (at len - m).
        let mut dft = |fill: &mut dyn FnMut(usize) -> Complex64, buf: &mut Vec<Complex64>| {
            buf.iter_mut().for_each(|v| *v = Complex64::new(0.0, 0.0));
            for (j, &i) in idx.iter().enumerate() {
                buf[i] = fill(j);
            }
            fft.process_with_scratch(buf, &mut scratch);
        };
        let at = |buf: &[Complex64], m: usize| buf[m % len].re;
        let mirror = |buf: &[Complex64], m: usize| buf[(len - m % len) % len].re;
        let mut r = Vec::new();
        for o in 0..if shared_r { 1 } else { n_out } {
            dft(
                &mut |j| Complex64::new(mult[j] * weight(o, lines[j]), 0.0),
                &mut buf,
            );
            r.push((0..=n).map(|m| at(&buf, m)).collect());
        }
        let mut s = Vec::with_capacity(n_out);
        for o in 0..n_out {
            let mut s_seq = vec![0.0; l * width];
            for b in 0..l {
                let row = &frf.rows[o * l + b];
                dft(
                    &mut |j| row[lines[j]] * (scale * mult[j] * weight(o, lines[j])),
                    &mut buf,
                );
                let seq = &mut s_seq[b * width..(b + 1) * width];
                for m in 0..=n {
                    seq[n + m] = -at(&buf, m);
                    seq[n - m] = -mirror(&buf, m);
                }
            }
            s.push(s_seq);
        }
        let mut t = vec![0.0; l * l * width];
        for a in 0..l {
            for b in 0..l {
                dft(
                    &mut |j| {
                        let k = lines[j];
                        (0..n_out)
                            .map(|o| {
                                frf.rows[o * l + a][k].conj()
                                    * frf.rows[o * l + b][k]
                                    * (scale * scale * mult[j] * weight(o, k))
                            })
                            .sum()
                    },
                    &mut buf,
                );
                let seq = &mut t[(a * l + b) * width..(a * l + b + 1) * width];
                for m in 0..=n {
                    seq[n + m] = at(&buf, m);
                    seq[n - m] = mirror(&buf, m);
                }
            }
        }
        return LineSums { r, s, t };
    }

    let dt = 1.0 / (2.0 * f_top);
    let n1 = n + 1;
    let mut t = vec![0.0; l * l * width];
    let mut r = Vec::new();
    let mut s = Vec::with_capacity(n_out);
    let mut zpow = vec![Complex64::new(0.0, 0.0); n1];
    let multiplicity = |k: usize| {
        let f = frf.frequency_hz[k];
        if f == 0.0 || f == f_top { 1.0 } else { 2.0 }
    };
    for o in 0..n_out {
        let mut r_seq = vec![0.0; n1];
        let mut s_seq = vec![0.0; l * width];
        for &k in lines {
            let theta = 2.0 * std::f64::consts::PI * frf.frequency_hz[k] * dt;
            let z = Complex64::new(theta.cos(), -theta.sin());
            zpow[0] = Complex64::new(1.0, 0.0);
            for m in 1..n1 {
                zpow[m] = zpow[m - 1] * z;
            }
            let w = multiplicity(k) * weight(o, k);
            if r.is_empty() || !shared_r {
                for m in 0..n1 {
                    r_seq[m] += w * zpow[m].re;
                }
            }
            for b in 0..l {
                let h = frf.rows[o * l + b][k] * scale * w;
                let sb = &mut s_seq[b * width..(b + 1) * width];
                for m in 0..n1 {
                    // Re(h z^m) and Re(h z^-m) = Re(h conj(z^m)).
                    let (a, c) = (h.re * zpow[m].re, h.im * zpow[m].im);
                    sb[n + m] -= a - c;
                    if m > 0 {
                        sb[n - m] -= a + c;
                    }
                }
                for a_ref in 0..l {
                    let g = frf.rows[o * l + a_ref][k].conj() * scale * h;
                    let tb = &mut t[(a_ref * l + b) * width..(a_ref * l + b + 1) * width];
                    for m in 0..n1 {
                        let (x, y) = (g.re * zpow[m].re, g.im * zpow[m].im);
                        tb[n + m] += x - y;
                        if m > 0 {
                            tb[n - m] += x + y;
                        }
                    }
                }
            }
        }
        if r.is_empty() || !shared_r {
            r.push(r_seq);
        }
        s.push(s_seq);
    }
    LineSums { r, s, t }
}

/// Longest DFT the line sums use (complex values): 32 MiB of buffer.
const MAX_DFT_LEN: usize = 1 << 21;

/// When every line of the band sits at a whole multiple of the first spacing, the top line's
/// multiple K and each line's multiple; `None` on an irregular grid, or when the DFT of length
/// 2K would cost more than summing the `n + 1` powers directly (a narrow band far from 0 Hz).
fn grid_positions(freq: &[f64], lines: &[usize], n: usize) -> Option<(usize, Vec<usize>)> {
    let f_top = freq[*lines.last()?];
    let df = freq[lines[1]] - freq[lines[0]];
    // NaN fails every comparison, so the checks are written to pass only on good values.
    let k_top = (f_top / df).round();
    let usable = df > 0.0 && k_top >= 1.0 && 2.0 * k_top <= MAX_DFT_LEN as f64;
    if !usable {
        return None;
    }
    let len = 2.0 * k_top;
    if len * len.log2() > 4.0 * (lines.len() * (n + 1)) as f64 {
        return None;
    }
    let k_top = k_top as usize;
    let mut idx = Vec::with_capacity(lines.len());
    for &k in lines {
        // The phase error of z^m from the rounding is pi m (x - i) / K: below 1.3e-10 rad for
        // m <= 400 (a float grid k * df is off by about 1e-16 K).
        let x = freq[k] / f_top * k_top as f64;
        let i = x.round();
        if (x - i).abs() > 1e-13 * k_top as f64 || i < 0.0 {
            return None;
        }
        let i = i as usize;
        if idx.last().is_some_and(|&prev| i <= prev) {
            return None;
        }
        idx.push(i);
    }
    Some((k_top, idx))
}

/// Inverse of the Cholesky factor of the Toeplitz basis Gram matrix with first row `r`, and
/// the relative ridge that made it factorable (0: none).
fn basis_factor_inverse(
    r: &[f64],
    n: usize,
    lines: usize,
) -> Result<(DMatrix<f64>, f64), ModalError> {
    let n1 = n + 1;
    let r_mat = DMatrix::from_fn(n1, n1, |p, q| r[p.abs_diff(q)]);
    // On a narrow band (far from 0 Hz) the z powers are nearly dependent at high orders and
    // R is numerically singular: a ridge of relative size 1e-14, 1e-13, .. makes it
    // factorable without moving the well-determined poles.
    let mut chol = r_mat.clone().cholesky();
    let mut ridge = 1e-14;
    let mut used: f64 = 0.0;
    while chol.is_none() && ridge < 1e-6 {
        let mut reg = r_mat.clone();
        for d in 0..n1 {
            reg[(d, d)] += ridge * r[0];
        }
        chol = reg.cholesky();
        used = used.max(ridge);
        ridge *= 10.0;
    }
    let chol = chol.ok_or_else(|| {
        ModalError::BadGrid(format!(
            "the {lines}-line band cannot support order {n} (singular basis)"
        ))
    })?;
    let inv = chol
        .l()
        .solve_lower_triangular(&DMatrix::identity(n1, n1))
        .expect("Cholesky factor is invertible");
    Ok((inv, used))
}

/// Poles of one order from the leading ((order+1) l square) block of the reduced normal matrix
/// `m`. With one reference the poles are the roots of a scalar polynomial, found from
/// `roots` (the previous order's roots, replaced by this order's).
fn order_poles(
    m: &DMatrix<f64>,
    order: usize,
    l: usize,
    dt: f64,
    roots: &mut Vec<Complex64>,
) -> Result<Vec<Pole>, ModalError> {
    let k = order * l;
    let a = m.view((0, 0), (k, k)).into_owned();
    let rhs = -m.view((0, k), (k, l)).into_owned();
    let alpha = match solve_normal(a, &rhs) {
        Some(x) => x,
        None => {
            return Err(ModalError::BadGrid(format!(
                "singular normal equations at order {order}"
            )));
        }
    };
    let found = if l == 1 {
        super::roots::monic_roots(alpha.as_slice(), roots)
    } else {
        None
    };
    let eig: Vec<Complex64> = match found {
        Some(z) => {
            *roots = z;
            // The iteration leaves a real root with an imaginary part at rounding level.
            roots
                .iter()
                .map(|z| {
                    if z.im.abs() <= 1e-10 * z.norm() {
                        Complex64::new(z.re, 0.0)
                    } else {
                        *z
                    }
                })
                .collect()
        }
        None => {
            let z = companion_eigenvalues(&alpha, order, l);
            if l == 1 {
                roots.clone_from(&z);
            }
            z
        }
    };
    let mut poles = Vec::with_capacity(k / 2 + 1);
    for z in eig {
        if z.norm() == 0.0 || !z.re.is_finite() || !z.im.is_finite() {
            continue;
        }
        let lambda = -z.ln() / dt;
        if lambda.im <= 0.0 {
            continue;
        }
        let vector = (l > 1).then(|| participation(&alpha, order, l, z));
        poles.push(Pole::from_lambda(lambda, vector));
    }
    poles.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    Ok(poles)
}

/// Solves the order's normal equations `a x = rhs` (`a` symmetric positive semi-definite):
/// Cholesky, or LU where `a` is singular to rounding (past the number of modes the data hold).
fn solve_normal(a: DMatrix<f64>, rhs: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    match a.clone().cholesky() {
        Some(c) => Some(c.solve(rhs)),
        None => a.lu().solve(rhs),
    }
}

/// Eigenvalues of the block companion matrix of A(z) = sum z^i alpha_i + z^n I.
fn companion_eigenvalues(alpha: &DMatrix<f64>, order: usize, l: usize) -> Vec<Complex64> {
    let k = order * l;
    // z v = C v with v = [u; z u; ..; z^(n-1) u].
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
    c.complex_eigenvalues().iter().copied().collect()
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
