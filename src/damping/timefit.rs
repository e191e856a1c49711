//! The refinement of the log decrement: a direct least-squares fit of the decaying sinusoid
//! (plus the baseline) to the samples themselves,
//!
//! y(t) = e^(-alpha t) (a cos w_d t + b sin w_d t) + c0 + c1 t,
//!
//! i.e. A e^(-alpha t) cos(w_d t + phi) + c0 + c1 t, by Levenberg-Marquardt (Gauss-Newton with
//! a damping term) from the log-decrement estimate. Peaks use only the samples near each
//! extremum and must stop at the noise floor; this fit uses every sample of the window with
//! its proper weight, so it keeps working where a heavily damped mode leaves only a few peaks
//! (zeta = 0.2 at 5 samples per cycle leaves about four above the noise at 40 dB SNR). Under
//! white Gaussian noise it is the maximum-likelihood estimate, and its covariance
//! s^2 (J'J)^-1 gives the interval.
//!
//! Band-passed records carry coloured noise: the interval then uses the noise level at the
//! mode, not the residual's average level (see [`TimeFitConfig::noise_variance_factor`]).

use nalgebra::{DMatrix, DVector};

use super::DampingError;
use super::logdec::CONFIDENCE;
use super::stats::t_critical;

/// Most Levenberg-Marquardt iterations (from the log-decrement start a fit converges in a few).
const MAX_ITERATIONS: usize = 60;
/// The fit has converged when the relative decrease of the residual sum of squares is below
/// this.
const RELATIVE_TOLERANCE: f64 = 1e-12;
/// Starting Marquardt damping (relative to the diagonal of J'J) and its change per step.
const LAMBDA_START: f64 = 1e-3;
const LAMBDA_FACTOR: f64 = 10.0;
/// Give up when the damping term grows beyond this (no step lowers the cost).
const LAMBDA_MAX: f64 = 1e12;

/// How to fit.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, schemars::JsonSchema)]
pub struct TimeFitConfig {
    /// Fit the offset c0 and drift c1 too (off for band-passed signals, which have none).
    pub with_baseline: bool,
    /// Ratio of the noise variance that matters for the fit (the noise spectral density at the
    /// mode, as an equivalent white-noise variance) to the residual's variance: 1 for white
    /// noise; for a band-passed record (fs/2) |H(f_d)|^2 / integral |H|^2 df of the filter.
    pub noise_variance_factor: f64,
    /// Degrees of freedom of the t quantile; `None`: samples - parameters (white noise).
    pub dof: Option<f64>,
}

impl Default for TimeFitConfig {
    fn default() -> Self {
        TimeFitConfig {
            with_baseline: true,
            noise_variance_factor: 1.0,
            dof: None,
        }
    }
}

/// The fitted decaying sinusoid.
#[derive(Debug, Clone, PartialEq, serde::Serialize, schemars::JsonSchema)]
pub struct DecaySineFit {
    /// alpha = zeta w_n, 1/s.
    pub decay_rate_per_s: f64,
    /// Standard error of alpha, 1/s.
    pub decay_rate_se_per_s: f64,
    /// f_d = w_d / (2 pi), Hz.
    pub damped_frequency_hz: f64,
    /// Standard error of the damped frequency, Hz.
    pub damped_frequency_se_hz: f64,
    /// f_n = sqrt(alpha^2 + w_d^2) / (2 pi), Hz.
    pub natural_frequency_hz: f64,
    /// zeta = alpha / sqrt(alpha^2 + w_d^2) (the same as delta / sqrt(4 pi^2 + delta^2)).
    pub zeta: f64,
    /// Standard error of zeta (delta method on alpha and w_d with their covariance).
    pub zeta_se: f64,
    /// 95 % interval for zeta (t quantile, lower end clamped at 0).
    pub zeta_ci95: [f64; 2],
    /// A at the window start (amplitude of the sinusoid).
    pub amplitude: f64,
    /// phi at the window start, rad (y = A e^(-alpha t) cos(w_d t + phi)).
    pub phase_rad: f64,
    /// Offset c0 at the window start and drift c1 (0 without a baseline).
    pub offset: f64,
    /// Baseline drift c1, per second (0 without a baseline).
    pub drift_per_s: f64,
    /// Residual standard deviation.
    pub residual_rms: f64,
    /// 1 - SS_res / SS_tot over the window.
    pub fit_r2: f64,
    /// Fit window, s from the first sample of the record.
    pub start_s: f64,
    /// End of the fitted samples, s.
    pub end_s: f64,
    /// Samples fitted.
    pub samples: usize,
    /// Parameters fitted: 4 (sinusoid) or 6 (with offset and drift).
    pub parameters: usize,
    /// Degrees of freedom of the t quantile.
    pub dof: f64,
    /// See [`TimeFitConfig::noise_variance_factor`].
    pub noise_variance_factor: f64,
    /// Levenberg-Marquardt iterations taken.
    pub iterations: usize,
}

/// e^(-alpha t_k) (cos w t_k, sin w t_k) for t_k = k dt, k = 0, 1, ..., by complex
/// multiplication (one rotation per sample instead of an exp and a sin_cos), recomputed
/// exactly every [`PHASOR_ANCHOR`] samples so rounding cannot accumulate.
pub(crate) struct DecayingPhasor {
    alpha: f64,
    omega: f64,
    dt: f64,
    k: usize,
    re: f64,
    im: f64,
    step_re: f64,
    step_im: f64,
}

/// Samples between exact recomputations of [`DecayingPhasor`] (rounding then stays near
/// 1e-13 relative).
const PHASOR_ANCHOR: usize = 256;

impl DecayingPhasor {
    pub(crate) fn new(alpha: f64, omega: f64, dt: f64) -> Self {
        let e = (-alpha * dt).exp();
        let (s, c) = (omega * dt).sin_cos();
        DecayingPhasor {
            alpha,
            omega,
            dt,
            k: 0,
            re: 1.0,
            im: 0.0,
            step_re: e * c,
            step_im: e * s,
        }
    }
}

impl Iterator for DecayingPhasor {
    /// (e^(-alpha t) cos w t, e^(-alpha t) sin w t).
    type Item = (f64, f64);

    fn next(&mut self) -> Option<(f64, f64)> {
        if self.k.is_multiple_of(PHASOR_ANCHOR) {
            let t = self.k as f64 * self.dt;
            let e = (-self.alpha * t).exp();
            let (s, c) = (self.omega * t).sin_cos();
            self.re = e * c;
            self.im = e * s;
        }
        let out = (self.re, self.im);
        let re = self.re * self.step_re - self.im * self.step_im;
        self.im = self.re * self.step_im + self.im * self.step_re;
        self.re = re;
        self.k += 1;
        Some(out)
    }
}

/// Sums over the window for the current parameters: J'J, J'r and r'r.
struct Normal {
    jtj: DMatrix<f64>,
    jtr: DVector<f64>,
    rss: f64,
}

/// Parameters: [a, b, alpha, omega, c0, c1] (c0, c1 only with a baseline); t from the first
/// sample of `y`,
/// c1 multiplies t / duration (conditioning).
fn normal(y: &[f64], fs: f64, p: &[f64], with_baseline: bool) -> Normal {
    let np = p.len();
    let dur = (y.len().max(1)) as f64 / fs;
    let mut jtj = DMatrix::<f64>::zeros(np, np);
    let mut jtr = DVector::<f64>::zeros(np);
    let mut rss = 0.0;
    let mut j = [0.0f64; 6];
    let phasor = DecayingPhasor::new(p[2], p[3], 1.0 / fs);
    for (k, (&yk, (ec, es))) in y.iter().zip(phasor).enumerate() {
        let t = k as f64 / fs;
        let mut m = p[0] * ec + p[1] * es;
        j[0] = ec;
        j[1] = es;
        j[2] = -t * m;
        j[3] = t * (p[1] * ec - p[0] * es);
        if with_baseline {
            let tau = t / dur;
            m += p[4] + p[5] * tau;
            j[4] = 1.0;
            j[5] = tau;
        }
        let r = yk - m;
        rss += r * r;
        for a in 0..np {
            jtr[a] += j[a] * r;
            for b in 0..=a {
                jtj[(a, b)] += j[a] * j[b];
            }
        }
    }
    for a in 0..np {
        for b in 0..a {
            jtj[(b, a)] = jtj[(a, b)];
        }
    }
    Normal { jtj, jtr, rss }
}

/// Fits y = e^(-alpha t)(a cos w t + b sin w t) [+ c0 + c1 t] to `y[i0..i1]` (sampled at `fs`,
/// t from sample `i0`) from the start values `alpha0` (1/s) and `omega0` (rad/s).
///
/// ```
/// use modalkit::damping::timefit::{TimeFitConfig, fit_decaying_sinusoid};
/// // 5 samples per cycle, zeta = 0.2, with an offset and a drift.
/// let (fs, f_n, zeta) = (200.0, 40.0_f64, 0.2_f64);
/// let w_n = 2.0 * std::f64::consts::PI * f_n;
/// let (alpha, w_d) = (zeta * w_n, w_n * (1.0 - zeta * zeta).sqrt());
/// let y: Vec<f64> = (0..100)
///     .map(|i| {
///         let t = i as f64 / fs;
///         0.5 + 0.4 * t + (-alpha * t).exp() * (w_d * t + 0.3).cos()
///     })
///     .collect();
/// let f = fit_decaying_sinusoid(&y, fs, 0, y.len(), 0.8 * alpha, 1.02 * w_d, &TimeFitConfig::default())
///     .unwrap();
/// assert!((f.zeta - zeta).abs() < 1e-9);
/// assert!((f.natural_frequency_hz - f_n).abs() < 1e-9);
/// assert!((f.offset - 0.5).abs() < 1e-9 && (f.drift_per_s - 0.4).abs() < 1e-9);
/// ```
pub fn fit_decaying_sinusoid(
    y: &[f64],
    fs: f64,
    i0: usize,
    i1: usize,
    alpha0: f64,
    omega0: f64,
    cfg: &TimeFitConfig,
) -> Result<DecaySineFit, DampingError> {
    let np = if cfg.with_baseline { 6 } else { 4 };
    let i1 = i1.min(y.len());
    if i1 <= i0 + 2 * np {
        return Err(DampingError::BadInput(format!(
            "the time-domain fit window holds {} samples, fewer than {} for {np} parameters",
            i1.saturating_sub(i0),
            2 * np
        )));
    }
    if !(alpha0.is_finite() && alpha0 > 0.0 && omega0.is_finite() && omega0 > 0.0) {
        return Err(DampingError::BadInput(format!(
            "the time-domain fit needs a positive start decay rate and frequency, got {alpha0} \
             1/s and {omega0} rad/s"
        )));
    }
    let w = &y[i0..i1];
    let n = w.len();
    let dur = n as f64 / fs;

    // Linear parameters for the start (alpha, omega): one linear least-squares solve.
    let mut p = vec![0.0; np];
    p[2] = alpha0;
    p[3] = omega0;
    let lin: Vec<usize> = if cfg.with_baseline {
        vec![0, 1, 4, 5]
    } else {
        vec![0, 1]
    };
    {
        let ne = normal(w, fs, &p, cfg.with_baseline);
        let sub = DMatrix::from_fn(lin.len(), lin.len(), |r, c| ne.jtj[(lin[r], lin[c])]);
        let rhs = DVector::from_fn(lin.len(), |r, _| ne.jtr[lin[r]]);
        let step = sub.lu().solve(&rhs).ok_or_else(|| {
            DampingError::BadInput("the time-domain fit's linear start is singular".into())
        })?;
        for (k, &idx) in lin.iter().enumerate() {
            p[idx] += step[k];
        }
    }

    // Levenberg-Marquardt on all parameters.
    let mut ne = normal(w, fs, &p, cfg.with_baseline);
    let mut lambda = LAMBDA_START;
    let mut iterations = 0;
    while iterations < MAX_ITERATIONS {
        iterations += 1;
        let mut a = ne.jtj.clone();
        for d in 0..np {
            a[(d, d)] += lambda * ne.jtj[(d, d)].max(f64::MIN_POSITIVE);
        }
        let Some(step) = a.cholesky().map(|c| c.solve(&ne.jtr)) else {
            lambda *= LAMBDA_FACTOR;
            if lambda > LAMBDA_MAX {
                break;
            }
            continue;
        };
        let trial: Vec<f64> = p.iter().zip(step.iter()).map(|(x, s)| x + s).collect();
        if !(trial[2] > 0.0 && trial[3] > 0.0) {
            lambda *= LAMBDA_FACTOR;
            if lambda > LAMBDA_MAX {
                break;
            }
            continue;
        }
        let tn = normal(w, fs, &trial, cfg.with_baseline);
        if tn.rss <= ne.rss {
            let decrease = (ne.rss - tn.rss) / ne.rss.max(f64::MIN_POSITIVE);
            p = trial;
            ne = tn;
            lambda = (lambda / LAMBDA_FACTOR).max(1e-12);
            if decrease < RELATIVE_TOLERANCE {
                break;
            }
        } else {
            lambda *= LAMBDA_FACTOR;
            if lambda > LAMBDA_MAX {
                break;
            }
        }
    }
    let (alpha, omega) = (p[2], p[3]);
    if !(alpha.is_finite() && alpha > 0.0) {
        return Err(DampingError::NotDecaying {
            decay_rate_per_s: alpha,
        });
    }
    let cov = ne.jtj.clone().try_inverse().ok_or_else(|| {
        DampingError::BadInput("the time-domain fit's normal equations are singular".into())
    })?;
    let dof_res = (n - np) as f64;
    let s2 = ne.rss / dof_res * cfg.noise_variance_factor.max(0.0);
    let var_a = (s2 * cov[(2, 2)]).max(0.0);
    let var_w = (s2 * cov[(3, 3)]).max(0.0);
    let cov_aw = s2 * cov[(2, 3)];
    let wn2 = alpha * alpha + omega * omega;
    let wn = wn2.sqrt();
    let zeta = alpha / wn;
    // d zeta / d alpha = w^2 / wn^3, d zeta / d omega = -alpha w / wn^3.
    let (ga, gw) = (omega * omega / (wn2 * wn), -alpha * omega / (wn2 * wn));
    let zeta_se = (ga * ga * var_a + 2.0 * ga * gw * cov_aw + gw * gw * var_w)
        .max(0.0)
        .sqrt();
    let dof = cfg.dof.unwrap_or(dof_res).max(1.0);
    let tc = t_critical(CONFIDENCE, dof);
    let mean = w.iter().sum::<f64>() / n as f64;
    let sst: f64 = w.iter().map(|v| (v - mean).powi(2)).sum();
    let two_pi = 2.0 * std::f64::consts::PI;
    let (c0, c1) = if cfg.with_baseline {
        (p[4], p[5] / dur)
    } else {
        (0.0, 0.0)
    };
    Ok(DecaySineFit {
        decay_rate_per_s: alpha,
        decay_rate_se_per_s: var_a.sqrt(),
        damped_frequency_hz: omega / two_pi,
        damped_frequency_se_hz: var_w.sqrt() / two_pi,
        natural_frequency_hz: wn / two_pi,
        zeta,
        zeta_se,
        zeta_ci95: [(zeta - tc * zeta_se).max(0.0), zeta + tc * zeta_se],
        amplitude: p[0].hypot(p[1]),
        // a cos + b sin = A cos(w t + phi) with A cos phi = a, -A sin phi = b.
        phase_rad: (-p[1]).atan2(p[0]),
        offset: c0,
        drift_per_s: c1,
        residual_rms: (ne.rss / n as f64).sqrt(),
        fit_r2: if sst > 0.0 { 1.0 - ne.rss / sst } else { 1.0 },
        start_s: i0 as f64 / fs,
        end_s: i1 as f64 / fs,
        samples: n,
        parameters: np,
        dof,
        noise_variance_factor: cfg.noise_variance_factor,
        iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decaying_phasor_matches_exp_and_sin_cos_over_a_long_run() {
        let (alpha, omega, dt) = (0.3, 2.0 * std::f64::consts::PI * 23.4, 1e-4);
        for (k, (c, s)) in DecayingPhasor::new(alpha, omega, dt)
            .take(1_000_000)
            .enumerate()
        {
            if k % 997 == 0 {
                let t = k as f64 * dt;
                let e = (-alpha * t).exp();
                let (es, ec) = ((omega * t).sin() * e, (omega * t).cos() * e);
                // The reference itself rounds the phase w t (about 1e-12 rad at 5000 rad).
                assert!(
                    (c - ec).abs() < 1e-11 * e && (s - es).abs() < 1e-11 * e,
                    "k {k}"
                );
            }
        }
    }

    #[test]
    fn recovers_a_clean_decay_without_baseline_and_refuses_bad_starts() {
        let (fs, alpha, w) = (1000.0, 0.8, 2.0 * std::f64::consts::PI * 12.0);
        let y: Vec<f64> = (0..4000)
            .map(|i| {
                let t = i as f64 / fs;
                2.0 * (-alpha * t).exp() * (w * t - 1.0).cos()
            })
            .collect();
        let cfg = TimeFitConfig {
            with_baseline: false,
            ..TimeFitConfig::default()
        };
        let f = fit_decaying_sinusoid(&y, fs, 500, 3500, 0.7, w * 1.001, &cfg).unwrap();
        assert!((f.decay_rate_per_s - alpha).abs() < 1e-9);
        // The amplitude at the window start (t = 0.5 s).
        assert!((f.amplitude - 2.0 * (-alpha * 0.5f64).exp()).abs() < 1e-9);
        assert!(f.zeta_ci95[0] <= f.zeta && f.zeta <= f.zeta_ci95[1]);
        assert!(fit_decaying_sinusoid(&y, fs, 0, 5, 0.7, w, &cfg).is_err());
        assert!(fit_decaying_sinusoid(&y, fs, 0, 4000, -1.0, w, &cfg).is_err());
    }
}
