//! Small statistics for the damping fits: weighted straight-line least squares with the
//! standard error of the slope, and Student-t quantiles for confidence intervals.

/// A weighted least-squares straight line y = intercept + slope * x.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, schemars::JsonSchema)]
pub struct LineFit {
    /// Slope b of y = a + b x.
    pub slope: f64,
    /// Intercept a of y = a + b x.
    pub intercept: f64,
    /// Standard error of the slope from the weighted residuals (scale estimated from the data).
    pub slope_se: f64,
    /// Weighted coefficient of determination 1 - SS_res / SS_tot.
    pub r2: f64,
    /// Number of points.
    pub n: usize,
    /// Lag-1 autocorrelation of the standardized residuals (0 for white residuals).
    pub residual_lag1: f64,
}

/// Fits y = a + b x by weighted least squares (weights are relative: the residual scale is
/// estimated from the data). Needs at least 3 points with positive weight and x not constant.
pub fn fit_line(x: &[f64], y: &[f64], w: &[f64]) -> Option<LineFit> {
    let n = x.len();
    if n < 3 || y.len() != n || w.len() != n {
        return None;
    }
    let sw: f64 = w.iter().sum();
    if !(sw > 0.0 && sw.is_finite()) {
        return None;
    }
    let xm = x.iter().zip(w).map(|(a, b)| a * b).sum::<f64>() / sw;
    let ym = y.iter().zip(w).map(|(a, b)| a * b).sum::<f64>() / sw;
    let mut sxx = 0.0;
    let mut sxy = 0.0;
    let mut syy = 0.0;
    for i in 0..n {
        let dx = x[i] - xm;
        let dy = y[i] - ym;
        sxx += w[i] * dx * dx;
        sxy += w[i] * dx * dy;
        syy += w[i] * dy * dy;
    }
    if sxx <= 0.0 {
        return None;
    }
    let slope = sxy / sxx;
    let intercept = ym - slope * xm;
    let std_res: Vec<f64> = (0..n)
        .map(|i| (y[i] - intercept - slope * x[i]) * w[i].sqrt())
        .collect();
    let ss_res: f64 = std_res.iter().map(|r| r * r).sum();
    let s2 = ss_res / (n - 2) as f64;
    let slope_se = (s2 / sxx).sqrt();
    let r2 = if syy > 0.0 { 1.0 - ss_res / syy } else { 1.0 };
    let lag1 = if ss_res > 0.0 {
        std_res.windows(2).map(|p| p[0] * p[1]).sum::<f64>() / ss_res
    } else {
        0.0
    };
    Some(LineFit {
        slope,
        intercept,
        slope_se,
        r2,
        n,
        residual_lag1: lag1,
    })
}

/// ln Gamma(x) for x > 0 (Lanczos approximation, g = 7, 9 coefficients; relative error
/// about 1e-15).
fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const COEF: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Gamma(x) Gamma(1 - x) = pi / sin(pi x).
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = COEF[0];
    let t = x + G + 0.5;
    for (i, c) in COEF.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Regularized incomplete beta I_x(a, b) by its continued fraction (modified Lentz).
fn incomplete_beta(x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let front =
        (ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln()).exp();
    // The fraction converges fast for x < (a + 1) / (a + b + 2); use symmetry otherwise.
    if x > (a + 1.0) / (a + b + 2.0) {
        return 1.0 - incomplete_beta(1.0 - x, b, a);
    }
    const TINY: f64 = 1e-300;
    const EPS: f64 = 1e-15;
    const MAX_TERMS: usize = 500;
    let mut c = 1.0;
    let mut d = 1.0 - (a + b) * x / (a + 1.0);
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut f = d;
    for m in 1..MAX_TERMS {
        let m = m as f64;
        // Even step.
        let num = m * (b - m) * x / ((a + 2.0 * m - 1.0) * (a + 2.0 * m));
        d = 1.0 + num * d;
        d = if d.abs() < TINY { TINY } else { d };
        c = 1.0 + num / c;
        c = if c.abs() < TINY { TINY } else { c };
        d = 1.0 / d;
        f *= d * c;
        // Odd step.
        let num = -(a + m) * (a + b + m) * x / ((a + 2.0 * m) * (a + 2.0 * m + 1.0));
        d = 1.0 + num * d;
        d = if d.abs() < TINY { TINY } else { d };
        c = 1.0 + num / c;
        c = if c.abs() < TINY { TINY } else { c };
        d = 1.0 / d;
        let delta = d * c;
        f *= delta;
        if (delta - 1.0).abs() < EPS {
            break;
        }
    }
    front * f / a
}

/// Student-t cumulative distribution with `dof` degrees of freedom.
fn student_t_cdf(t: f64, dof: f64) -> f64 {
    let tail = 0.5 * incomplete_beta(dof / (dof + t * t), dof / 2.0, 0.5);
    if t >= 0.0 { 1.0 - tail } else { tail }
}

/// The two-sided critical value t such that P(|T| <= t) = `confidence` for a Student-t with
/// `dof` degrees of freedom (dof may be fractional, e.g. an effective sample size).
///
/// ```
/// // t_{0.975, 10} = 2.228139 (tables); large dof tends to 1.959964.
/// let t = modalkit::damping::stats::t_critical(0.95, 10.0);
/// assert!((t - 2.228139).abs() < 1e-5);
/// assert!((modalkit::damping::stats::t_critical(0.95, 1e6) - 1.959964).abs() < 1e-5);
/// ```
pub fn t_critical(confidence: f64, dof: f64) -> f64 {
    let p = 0.5 + 0.5 * confidence.clamp(0.0, 1.0 - 1e-12);
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    while student_t_cdf(hi, dof) < p && hi < 1e12 {
        hi *= 2.0;
    }
    // Bisection to double precision.
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if student_t_cdf(mid, dof) < p {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-13 * hi {
            break;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_quantiles_match_tables() {
        // Two-sided 95 % critical values from standard tables.
        for (dof, t) in [
            (1.0, 12.706205),
            (2.0, 4.302653),
            (3.0, 3.182446),
            (5.0, 2.570582),
            (30.0, 2.042272),
            (120.0, 1.979930),
        ] {
            assert!((t_critical(0.95, dof) - t).abs() < 1e-5, "dof {dof}");
        }
        assert!((t_critical(0.99, 4.0) - 4.604095).abs() < 1e-5);
    }

    #[test]
    fn weighted_line_recovers_exact_data() {
        let x: Vec<f64> = (0..10).map(|i| i as f64).collect();
        let y: Vec<f64> = x.iter().map(|v| 2.0 - 0.5 * v).collect();
        let w = vec![1.0; 10];
        let f = fit_line(&x, &y, &w).unwrap();
        assert!((f.slope + 0.5).abs() < 1e-12 && (f.intercept - 2.0).abs() < 1e-12);
        assert!(f.slope_se < 1e-12 && (f.r2 - 1.0).abs() < 1e-12);
        assert!(fit_line(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0], &[1.0; 3]).is_none());
        assert!(fit_line(&[1.0, 2.0], &[1.0, 2.0], &[1.0; 2]).is_none());
    }
}
