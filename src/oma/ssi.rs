//! Covariance-driven stochastic subspace identification (SSI-cov; Peeters and De Roeck 1999).
//!
//! For outputs y (l channels) and references y_ref (r of them, a subset of the outputs):
//!
//! 1. Output correlations R_k = E[y(t + k) y_ref(t)^T] (l x r), k = 1..2i-1, estimated
//!    unbiased (1 / (N - k)) by FFT from the mean-removed record.
//! 2. The block Hankel matrix H (i l x i r) with block (p, q) = R_{p+q+1}; for a system
//!    x(t+1) = A x(t) + w, y = C x + v it factors as H = O G with the observability matrix
//!    O = [C; C A; ...; C A^(i-1)].
//! 3. H = U S V^T; for model order n, O_n = U_n S_n^(1/2), C = the first l rows of O_n and A
//!    the least-squares solution of O_up A = O_down (O without its last / first block row).
//!    The least squares of every order come from one QR of U_up (its first n columns are the
//!    QR of U_up,n), so the order sweep costs little beyond the SVD.
//! 4. The eigenvalues mu of A give the poles lambda = fs ln(mu) and the eigenvectors psi the
//!    observed shapes phi = C psi. Only the member of each conjugate pair with Im(mu) > 0 is
//!    kept; real eigenvalues carry no oscillation and are dropped.

use nalgebra::{DMatrix, Schur};
use num_complex::Complex64;
use realfft::RealFftPlanner;
use serde::Serialize;

use super::OmaError;
use crate::modal::{OrderPoles, Pole};

/// Default number of block rows i (the Hankel matrix is i l x i r). It must exceed half the
/// highest order over the number of references; 40 suits records with a few channels and
/// modes up to about fs / 10 (the correlations then span 80 samples).
pub const DEFAULT_BLOCK_ROWS: usize = 40;
/// Default order range (system order n; n / 2 poles at most).
pub const DEFAULT_ORDERS: (usize, usize) = (2, 80);
/// Default order step: odd orders add only a real pole.
pub const DEFAULT_ORDER_STEP: usize = 2;
/// Largest Hankel dimension accepted (i l): a 4096-row SVD takes seconds and 128 MiB.
pub const MAX_HANKEL_ROWS: usize = 4096;
/// Schur iterations allowed per order before giving up on that order.
const SCHUR_MAX_ITER: usize = 10_000;

/// SSI-cov settings.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct SsiConfig {
    /// Block rows i of the Hankel matrix.
    pub block_rows: usize,
    /// Lowest and highest model order (system order), inclusive.
    pub orders: (usize, usize),
    /// Step between model orders.
    pub order_step: usize,
    /// 0-based reference channels (`None`: all channels).
    pub references: Option<Vec<usize>>,
}

impl Default for SsiConfig {
    fn default() -> Self {
        SsiConfig {
            block_rows: DEFAULT_BLOCK_ROWS,
            orders: DEFAULT_ORDERS,
            order_step: DEFAULT_ORDER_STEP,
            references: None,
        }
    }
}

/// What SSI-cov identified.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct SsiResult {
    /// Poles per order; each pole's `vector` is its observed shape phi = C psi.
    pub orders: Vec<OrderPoles>,
    /// Singular values of the Hankel matrix, descending (their drop suggests the order).
    pub hankel_singular_values: Vec<f64>,
    /// References actually used (0-based).
    pub references: Vec<usize>,
    /// The settings used.
    pub settings: SsiConfig,
    /// Samples per channel.
    pub samples: usize,
}

/// Validates the settings against the record and returns (references, highest order).
fn resolve(cfg: &SsiConfig, channels: usize, samples: usize) -> Result<Vec<usize>, OmaError> {
    let refs: Vec<usize> = match &cfg.references {
        Some(r) if r.is_empty() => {
            return Err(OmaError::BadSetting {
                name: "references",
                reason: "empty list; give at least one reference channel".into(),
            });
        }
        Some(r) => r.clone(),
        None => (0..channels).collect(),
    };
    if let Some(&bad) = refs.iter().find(|&&r| r >= channels) {
        return Err(OmaError::BadSetting {
            name: "references",
            reason: format!("channel {} does not exist ({channels} channels)", bad + 1),
        });
    }
    let i = cfg.block_rows;
    if i < 2 {
        return Err(OmaError::BadSetting {
            name: "block_rows",
            reason: format!("need at least 2, got {i}"),
        });
    }
    if i * channels > MAX_HANKEL_ROWS || i * refs.len() > MAX_HANKEL_ROWS {
        return Err(OmaError::BadSetting {
            name: "block_rows",
            reason: format!(
                "{i} block rows x {channels} channels exceed the largest Hankel matrix \
                 ({MAX_HANKEL_ROWS} rows); use fewer block rows or channels"
            ),
        });
    }
    let (lo, hi) = cfg.orders;
    let max_order = (i - 1) * channels.min(refs.len()).max(1);
    let max_order = max_order.min(i * refs.len()).min((i - 1) * channels);
    if lo == 0 || lo > hi {
        return Err(OmaError::BadSetting {
            name: "orders",
            reason: format!("need 1 <= low <= high, got {lo}:{hi}"),
        });
    }
    if hi > max_order {
        return Err(OmaError::BadSetting {
            name: "orders",
            reason: format!(
                "highest order {hi} exceeds what {i} block rows with {} reference(s) can \
                 identify ({max_order}); raise `block_rows` or lower the orders",
                refs.len()
            ),
        });
    }
    if cfg.order_step == 0 {
        return Err(OmaError::BadSetting {
            name: "order_step",
            reason: "must be at least 1".into(),
        });
    }
    // The correlations need lags up to 2i - 1, each averaged over many samples.
    if samples < 20 * 2 * i {
        return Err(OmaError::TooShort(format!(
            "{samples} samples for {i} block rows: SSI needs at least {} (20 x the largest lag)",
            40 * i
        )));
    }
    Ok(refs)
}

/// Runs SSI-cov on channels sampled at `fs`.
///
/// ```
/// use modalkit::model::shear_building;
/// use modalkit::model::synth::{ambient, AmbientTest};
/// use modalkit::oma::ssi::{ssi_cov, SsiConfig};
/// let sys = shear_building(&[1.0, 1.0], &[4e3, 4e3], Some(&[0.4, 0.4])).unwrap();
/// let test = AmbientTest { duration_s: 120.0, response_dofs: vec![0, 1], seed: 3, ..AmbientTest::default() };
/// let rec = ambient(&sys, &test).unwrap();
/// let x: Vec<&[f64]> = rec.recording.channels.iter().map(|c| &c.samples[..]).collect();
/// let cfg = SsiConfig { block_rows: 20, orders: (4, 4), ..SsiConfig::default() };
/// let res = ssi_cov(&x, 100.0, &cfg).unwrap();
/// let f1 = rec.truth.modes[0].natural_frequency_hz;
/// assert!(res.orders[0].poles.iter().any(|p| (p.frequency_hz - f1).abs() < 0.01 * f1));
/// ```
pub fn ssi_cov<S: AsRef<[f64]>>(
    channels: &[S],
    fs: f64,
    cfg: &SsiConfig,
) -> Result<SsiResult, OmaError> {
    if !(fs.is_finite() && fs > 0.0) {
        return Err(OmaError::BadSetting {
            name: "sample rate",
            reason: format!("must be positive and finite, got {fs}"),
        });
    }
    let names: Vec<String> = (1..=channels.len()).map(|c| c.to_string()).collect();
    let n = super::check_channels(channels, &names)?;
    let refs = resolve(cfg, channels.len(), n)?;
    let i = cfg.block_rows;
    let corr = correlations(channels, &refs, 2 * i)?;
    let h = hankel(&corr, channels.len(), refs.len(), i);
    from_hankel(&h, channels.len(), i, fs, cfg, refs, n)
}

/// SSI-cov from correlations already estimated (`corr[k][a * r + b]`, k = 0..2i-1, e.g. by
/// [`super::correlation::CorrelationStream`] on a streamed record) of `channels` outputs
/// over `samples` samples: the settings are checked as [`ssi_cov`] checks them.
pub fn ssi_from_correlations(
    corr: &[Vec<f64>],
    channels: usize,
    samples: usize,
    fs: f64,
    cfg: &SsiConfig,
) -> Result<SsiResult, OmaError> {
    if !(fs.is_finite() && fs > 0.0) {
        return Err(OmaError::BadSetting {
            name: "sample rate",
            reason: format!("must be positive and finite, got {fs}"),
        });
    }
    let refs = resolve(cfg, channels, samples)?;
    let i = cfg.block_rows;
    if corr.len() < 2 * i || corr.iter().any(|row| row.len() != channels * refs.len()) {
        return Err(OmaError::BadSetting {
            name: "block_rows",
            reason: format!(
                "{} correlation lags of {} values for {i} block rows and {channels} x {} \
                 channels",
                corr.len(),
                corr.first().map_or(0, Vec::len),
                refs.len()
            ),
        });
    }
    let h = hankel(corr, channels, refs.len(), i);
    from_hankel(&h, channels, i, fs, cfg, refs, samples)
}

/// The reference channels [`ssi_cov`] uses for these settings (all channels by default),
/// after checking them against the record.
pub fn references(
    cfg: &SsiConfig,
    channels: usize,
    samples: usize,
) -> Result<Vec<usize>, OmaError> {
    resolve(cfg, channels, samples)
}

/// Output correlations R_k (k = 0..lags-1) as `[k][a * r + b]` = E[y_a(t + k) y_ref_b(t)].
pub fn correlations<S: AsRef<[f64]>>(
    channels: &[S],
    refs: &[usize],
    lags: usize,
) -> Result<Vec<Vec<f64>>, OmaError> {
    let n = channels.first().map_or(0, |c| c.as_ref().len());
    let l = channels.len();
    let r = refs.len();
    if n <= lags {
        return Err(OmaError::TooShort(format!(
            "{n} samples for correlations up to lag {lags}"
        )));
    }
    // Zero padding to at least n + lags keeps lags 0..lags free of circular wrap.
    let nfft = (n + lags).next_power_of_two();
    let mut planner = RealFftPlanner::<f64>::new();
    let forward = planner.plan_fft_forward(nfft);
    let inverse = planner.plan_fft_inverse(nfft);
    let mut spectra = Vec::with_capacity(l);
    let mut buf = forward.make_input_vec();
    for x in channels {
        let x = x.as_ref();
        let mean = x.iter().sum::<f64>() / n as f64;
        for (b, v) in buf.iter_mut().zip(x) {
            *b = v - mean;
        }
        buf[n..].iter_mut().for_each(|b| *b = 0.0);
        let mut spec = forward.make_output_vec();
        forward
            .process(&mut buf, &mut spec)
            .map_err(|e| OmaError::Numerical(format!("FFT failed: {e}")))?;
        spectra.push(spec);
    }
    let mut out = vec![vec![0.0; l * r]; lags];
    let mut prod = inverse.make_input_vec();
    let mut back = inverse.make_output_vec();
    for a in 0..l {
        for (bi, &b) in refs.iter().enumerate() {
            // sum_t y_a(t + k) y_b(t) is the inverse FFT of Y_a conj(Y_b).
            for ((p, ya), yb) in prod.iter_mut().zip(&spectra[a]).zip(&spectra[b]) {
                *p = ya * yb.conj();
            }
            // The DC and Nyquist bins of a real signal's product are real; rounding is not.
            prod[0].im = 0.0;
            if let Some(last) = prod.last_mut() {
                last.im = 0.0;
            }
            inverse
                .process(&mut prod, &mut back)
                .map_err(|e| OmaError::Numerical(format!("inverse FFT failed: {e}")))?;
            for (k, row) in out.iter_mut().enumerate() {
                // realfft's inverse is unnormalized (a factor nfft); unbiased 1 / (n - k).
                row[a * r + bi] = back[k] / (nfft as f64 * (n - k) as f64);
            }
        }
    }
    Ok(out)
}

/// The block Hankel matrix (i l x i r) of correlations, block (p, q) = R_{p+q+1}.
pub fn hankel(corr: &[Vec<f64>], l: usize, r: usize, i: usize) -> DMatrix<f64> {
    let mut h = DMatrix::zeros(i * l, i * r);
    for p in 0..i {
        for q in 0..i {
            let rk = &corr[p + q + 1];
            for a in 0..l {
                for b in 0..r {
                    h[(p * l + a, q * r + b)] = rk[a * r + b];
                }
            }
        }
    }
    h
}

/// Poles of every order from a Hankel matrix of `l` outputs and `i` block rows.
pub fn from_hankel(
    h: &DMatrix<f64>,
    l: usize,
    i: usize,
    fs: f64,
    cfg: &SsiConfig,
    references: Vec<usize>,
    samples: usize,
) -> Result<SsiResult, OmaError> {
    if h.iter().any(|v| !v.is_finite()) {
        return Err(OmaError::Numerical(
            "the correlation matrix holds non-finite values".into(),
        ));
    }
    let (lo, hi) = cfg.orders;
    let svd = h.clone().svd(true, false);
    let u = svd
        .u
        .ok_or_else(|| OmaError::Numerical("SVD of the Hankel matrix failed".into()))?;
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|&a, &b| svd.singular_values[b].total_cmp(&svd.singular_values[a]));
    let s: Vec<f64> = order.iter().map(|&k| svd.singular_values[k]).collect();
    if s.first().is_none_or(|&s0| s0.is_nan() || s0 <= 0.0) {
        return Err(OmaError::Numerical(
            "the correlations are all zero (constant channels?)".into(),
        ));
    }
    let nmax = hi.min(s.len());
    // U_n in singular-value order, first nmax columns.
    let mut un = DMatrix::zeros(u.nrows(), nmax);
    for (c, &k) in order.iter().take(nmax).enumerate() {
        un.set_column(c, &u.column(k));
    }
    let rows_up = (i - 1) * l;
    let u_up = un.rows(0, rows_up).into_owned();
    let u_dn = un.rows(l, rows_up).into_owned();
    let qr = u_up.qr();
    let (q, rmat) = (qr.q(), qr.r());
    // M = Q^T U_dn: the order-n least squares is R_n^-1 M[..n, ..n].
    let m = q.transpose() * &u_dn;
    let mut orders = Vec::new();
    let mut n = lo;
    while n <= nmax {
        let sq: Vec<f64> = s[..n].iter().map(|v| v.sqrt()).collect();
        let r_n = rmat.view((0, 0), (n, n)).into_owned();
        let m_n = m.view((0, 0), (n, n)).into_owned();
        let Some(x) = r_n.solve_upper_triangular(&m_n) else {
            n += cfg.order_step;
            continue;
        };
        // A = S^-1/2 X S^1/2 in the coordinates O_n = U_n S^1/2; C = U_n[..l] S^1/2.
        let a = DMatrix::from_fn(n, n, |p, c| x[(p, c)] * sq[c] / sq[p]);
        let c = DMatrix::from_fn(l, n, |p, k| un[(p, k)] * sq[k]);
        orders.push(OrderPoles {
            order: n,
            poles: poles(&a, &c, fs),
        });
        n += cfg.order_step;
    }
    Ok(SsiResult {
        orders,
        hankel_singular_values: s,
        references,
        settings: cfg.clone(),
        samples,
    })
}

/// The complex Schur form A = Q T Q^H of a real matrix, from its real Schur form: the
/// iteration runs in real arithmetic (several times cheaper than on the complexified matrix),
/// then each 2x2 diagonal block is made triangular by one unitary rotation (the classic
/// real-to-complex Schur step).
fn complex_schur(a: &DMatrix<f64>) -> Option<(DMatrix<Complex64>, DMatrix<Complex64>)> {
    let (q, t) = Schur::try_new(a.clone(), f64::EPSILON, SCHUR_MAX_ITER)?.unpack();
    let n = t.nrows();
    let mut t = t.map(|v| Complex64::new(v, 0.0));
    let mut q = q.map(|v| Complex64::new(v, 0.0));
    for m in (1..n).rev() {
        let below = t[(m, m - 1)];
        if below.norm() == 0.0 {
            continue;
        }
        // One eigenvalue of the block [a b; c d], less d, and the sub-diagonal entry give the
        // rotation G = [conj(cs) sn; -conj(sn) cs] with (G T G^H)[m, m-1] = 0.
        let (ba, bb, bd) = (t[(m - 1, m - 1)], t[(m - 1, m)], t[(m, m)]);
        let half_trace = (ba + bd) * 0.5;
        let det = ba * bd - bb * below;
        let ev = half_trace + (half_trace * half_trace - det).sqrt();
        let mu = ev - bd;
        let r = (mu.norm_sqr() + below.norm_sqr()).sqrt();
        if r == 0.0 {
            continue;
        }
        let (cs, sn) = (mu / r, below / r);
        for j in (m - 1)..n {
            let (x, y) = (t[(m - 1, j)], t[(m, j)]);
            t[(m - 1, j)] = cs.conj() * x + sn * y;
            t[(m, j)] = -sn.conj() * x + cs * y;
        }
        for i in 0..=m {
            let (x, y) = (t[(i, m - 1)], t[(i, m)]);
            t[(i, m - 1)] = x * cs + y * sn.conj();
            t[(i, m)] = -x * sn + y * cs.conj();
        }
        for i in 0..n {
            let (x, y) = (q[(i, m - 1)], q[(i, m)]);
            q[(i, m - 1)] = x * cs + y * sn.conj();
            q[(i, m)] = -x * sn + y * cs.conj();
        }
        t[(m, m - 1)] = Complex64::new(0.0, 0.0);
    }
    Some((q, t))
}

/// Poles and observed shapes of (A, C): eigenvalues by the complex Schur form T = Q^H A Q,
/// eigenvectors by back-substitution in T.
fn poles(a: &DMatrix<f64>, c: &DMatrix<f64>, fs: f64) -> Vec<Pole> {
    let n = a.nrows();
    let Some((qm, t)) = complex_schur(a) else {
        return Vec::new();
    };
    let scale = t.iter().map(|v| v.norm()).fold(0.0, f64::max).max(1.0);
    let tiny = f64::EPSILON * scale;
    // The observed shape C psi = (C Q) y: one l x n product per order instead of psi = Q y
    // (n x k) for every pole.
    let cq = c.map(|v| Complex64::new(v, 0.0)) * &qm;
    let mut out = Vec::new();
    for k in 0..n {
        let mu = t[(k, k)];
        // One member per conjugate pair; real eigenvalues carry no oscillation.
        if mu.im <= tiny || mu.norm() == 0.0 {
            continue;
        }
        let mut y = vec![Complex64::new(0.0, 0.0); n];
        y[k] = Complex64::new(1.0, 0.0);
        for j in (0..k).rev() {
            let mut sum = Complex64::new(0.0, 0.0);
            for (mm, ym) in y.iter().enumerate().take(k + 1).skip(j + 1) {
                sum += t[(j, mm)] * ym;
            }
            let mut d = t[(j, j)] - mu;
            if d.norm() < tiny {
                d = Complex64::new(tiny, 0.0);
            }
            y[j] = -sum / d;
        }
        let shape: Vec<Complex64> = (0..c.nrows())
            .map(|row| (0..=k).map(|col| cq[(row, col)] * y[col]).sum())
            .collect();
        out.push(Pole::from_lambda(mu.ln() * fs, Some(shape)));
    }
    out.sort_by(|p, q| p.frequency_hz.total_cmp(&q.frequency_hz));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn complex_schur_of_a_real_matrix_is_unitary_triangular_and_reproduces_it() {
        // A damped oscillator pair, a real pole and a random coupling: complex and real
        // eigenvalues together.
        let n = 7;
        let a = DMatrix::from_fn(n, n, |i, j| {
            let x = ((i * 7 + j * 13) % 11) as f64 / 11.0 - 0.5;
            if i == j { 0.3 + 0.1 * i as f64 } else { x }
        });
        let (q, t) = complex_schur(&a).unwrap();
        for i in 0..n {
            for j in 0..i {
                assert_eq!(t[(i, j)].norm(), 0.0, "T[{i},{j}]");
            }
        }
        let qh = q.adjoint();
        let eye = &qh * &q;
        let back = &q * &t * &qh;
        for i in 0..n {
            for j in 0..n {
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((eye[(i, j)] - Complex64::new(want, 0.0)).norm() < 1e-12);
                assert!((back[(i, j)] - Complex64::new(a[(i, j)], 0.0)).norm() < 1e-12);
            }
        }
        // The same eigenvalues as the complexified matrix's own Schur form.
        let direct = Schur::new(a.map(|v| Complex64::new(v, 0.0))).unpack().1;
        let mut ours: Vec<Complex64> = (0..n).map(|k| t[(k, k)]).collect();
        let mut theirs: Vec<Complex64> = (0..n).map(|k| direct[(k, k)]).collect();
        let key = |z: &Complex64| {
            (z.re * 1e9).round() as i64 * 1_000_000_000 + (z.im * 1e6).round() as i64
        };
        ours.sort_by_key(key);
        theirs.sort_by_key(key);
        assert!(
            ours.iter()
                .zip(&theirs)
                .all(|(a, b)| (a - b).norm() < 1e-10),
            "{ours:?} vs {theirs:?}"
        );
    }

    #[test]
    fn correlations_match_direct_sums() {
        let x: Vec<f64> = (0..500).map(|n| ((n * 37) % 11) as f64 - 5.0).collect();
        let y: Vec<f64> = (0..500).map(|n| ((n * 13) % 7) as f64 * 0.5).collect();
        let c = correlations(&[&x[..], &y[..]], &[1], 6).unwrap();
        let mx = x.iter().sum::<f64>() / 500.0;
        let my = y.iter().sum::<f64>() / 500.0;
        for k in 0..6 {
            let direct: f64 = (0..500 - k)
                .map(|t| (x[t + k] - mx) * (y[t] - my))
                .sum::<f64>()
                / (500 - k) as f64;
            assert!((c[k][0] - direct).abs() < 1e-10, "lag {k}");
        }
    }

    #[test]
    fn exact_correlations_of_a_known_system_give_its_poles() {
        // R_k = C A^(k-1) G for a 2-mode system: SSI at order 4 returns the poles exactly.
        let fs = 50.0;
        let modes = [(2.0, 0.02), (7.0, 0.05)];
        let mut a = DMatrix::zeros(4, 4);
        for (m, &(f, z)) in modes.iter().enumerate() {
            let wn = 2.0 * std::f64::consts::PI * f;
            let lam = Complex64::new(-z * wn, wn * (1.0 - z * z).sqrt());
            let mu = (lam / fs).exp();
            a[(2 * m, 2 * m)] = mu.re;
            a[(2 * m, 2 * m + 1)] = mu.im;
            a[(2 * m + 1, 2 * m)] = -mu.im;
            a[(2 * m + 1, 2 * m + 1)] = mu.re;
        }
        let c = DMatrix::from_row_slice(2, 4, &[1.0, 0.3, 0.5, -0.2, 0.8, 0.1, -1.0, 0.4]);
        let g = DMatrix::from_row_slice(4, 2, &[0.2, 1.0, 0.7, -0.3, 0.4, 0.9, -0.6, 0.5]);
        let i = 6;
        let mut corr = Vec::new();
        let mut ak = DMatrix::<f64>::identity(4, 4);
        corr.push(vec![0.0; 4]);
        for _ in 1..2 * i {
            let rk = &c * &ak * &g;
            corr.push(rk.transpose().iter().copied().collect::<Vec<f64>>());
            ak = &ak * &a;
        }
        // corr[k] is row-major (a * r + b): transpose of column-major storage.
        let h = hankel(&corr, 2, 2, i);
        let cfg = SsiConfig {
            block_rows: i,
            orders: (4, 4),
            order_step: 2,
            references: None,
        };
        let res = from_hankel(&h, 2, i, fs, &cfg, vec![0, 1], 0).unwrap();
        let p = &res.orders[0].poles;
        assert_eq!(p.len(), 2);
        for (pole, &(f, z)) in p.iter().zip(&modes) {
            assert!(
                (pole.frequency_hz - f).abs() < 1e-9 * f,
                "{}",
                pole.frequency_hz
            );
            assert!((pole.zeta - z).abs() < 1e-9, "{}", pole.zeta);
        }
    }
}
