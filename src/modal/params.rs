//! Per-mode parameters: natural frequency, damping, quality and warnings.

use std::f64::consts::PI;

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use super::peaks::Candidate;
use super::shapes::{self, ShapeComponent};
use super::{
    CLOSE_MODES_BANDWIDTHS, FrequencyMethod, FrfForm, ModalFrf, Mode, PickConfig, ZetaMethod,
    in_form,
};
use crate::Warning;
use crate::damping::{self, HalfPower, SpectrumKind};

/// The local fit spans this many half-power bandwidths on each side of the peak: enough lines
/// to pin the pole, little enough that neighbouring modes stay out.
const FIT_HALF_WIDTH_BANDWIDTHS: f64 = 1.5;
/// ... and at least this many lines on each side.
const FIT_MIN_HALF_WIDTH_LINES: usize = 4;
/// At most this many lines enter the local fit (a wider band is sampled every few lines):
/// plenty for one or two pole pairs, and it keeps the least-squares problem small.
const FIT_MAX_LINES: usize = 96;
/// Sanathanan-Koerner iterations of the linearized rational fit (the first is Levy's).
const FIT_ITERATIONS: usize = 4;
/// A fitted pole with a larger damping ratio is not a believable lightly damped mode.
const FIT_MAX_ZETA: f64 = 0.3;
/// Relative singular value below which the least-squares solve treats directions as null.
const FIT_RCOND: f64 = 1e-12;
/// The single-mode fit leaving more than this relative residual (and well above the noise)
/// suggests the peak is not one mode.
pub const FIT_RESIDUAL_WARN: f64 = 0.1;
/// ... "well above the noise": this many times the noise's relative amplitude.
const FIT_RESIDUAL_NOISE_FACTOR: f64 = 3.0;
/// A two-mode fit explaining the band this many times better than the one-mode fit (residual
/// ratio), with both poles inside the band, means two modes share the peak.
const TWO_MODE_IMPROVEMENT: f64 = 5.0;
/// The fit's zeta is the headline only when its half-power bandwidth 2 zeta f_n spans at
/// least this many lines: a peak much narrower than a line is not resolved by the grid (the
/// frame's leakage, not damping, shapes it). The example data's 19.2 Hz mode spans 2 lines and
/// a synthesized 7 Hz mode at zeta 0.02 0.8 lines, both fitted within 1 %; the real analyser
/// record's 34 Hz peak "fits" zeta 0.0002, 0.05 lines.
const FIT_MIN_BANDWIDTH_LINES: f64 = 0.5;
/// MAC between the response vectors at the two half-power points below this means the shape
/// changes across the peak: more than one mode is there.
const SHAPE_CONSISTENCY_MAC: f64 = 0.9;
/// Half-power and fit damping differing by more than this fraction get a warning.
const ZETA_DISAGREEMENT: f64 = 0.3;
/// Only outputs whose normalized shape component reaches this size are candidates for the
/// half-power reference (a point near a node shows the mode too weakly).
const DAMPING_REFERENCE_MIN_SHAPE: f64 = 0.3;
/// Lines searched on each side of the indicator peak for the quadrature peak.
const QUADRATURE_PEAK_SEARCH_LINES: usize = 2;
/// dB to natural-log amplitude: 20 / ln(10).
const DB_PER_NEPER: f64 = 8.685_889_638_065_035;

/// Lines the estimate for one mode may use (halfway to the neighbouring peaks).
#[derive(Debug, Clone, Copy)]
pub struct Neighbours {
    /// Lowest line the estimate may use.
    pub lo_limit: usize,
    /// Highest line the estimate may use.
    pub hi_limit: usize,
}

/// A linearized rational-fraction fit to several FRFs sharing one denominator.
#[derive(Debug, Clone)]
pub(crate) struct RationalFit {
    /// Poles with positive imaginary part, in rad/s.
    pub poles: Vec<Complex64>,
    /// Relative rms misfit over all outputs and lines.
    pub residual: f64,
}

/// Fits H_i(s) = N_i(s) / D(s) with D monic of degree 2 * `pairs` and N_i of the same degree
/// (so a constant residual from modes outside the band is allowed), iterating
/// Sanathanan-Koerner weights 1 / |D_prev|. `s` is j w in rad/s.
pub(crate) fn rational_fit(
    omega: &[f64],
    frfs: &[Vec<Complex64>],
    pairs: usize,
) -> Option<RationalFit> {
    let nl = omega.len();
    let order = 2 * pairs;
    let no = frfs.len();
    if nl == 0 || no == 0 || pairs == 0 {
        return None;
    }
    // Normalize frequency and magnitude so the least-squares problem is well conditioned.
    let w0 = omega.iter().sum::<f64>() / nl as f64;
    let scale = frfs
        .iter()
        .flat_map(|h| h.iter().map(|v| v.norm()))
        .fold(0.0, f64::max);
    if !(w0 > 0.0 && scale > 0.0) {
        return None;
    }
    let s: Vec<Complex64> = omega.iter().map(|w| Complex64::new(0.0, w / w0)).collect();
    let h: Vec<Vec<Complex64>> = frfs
        .iter()
        .map(|v| v.iter().map(|x| x / scale).collect())
        .collect();
    let ncols = order + no * (order + 1);
    let nrows = 2 * nl * no;
    if nrows < ncols {
        return None;
    }
    let mut weights = vec![1.0; nl];
    let mut den = vec![0.0; order];
    let mut nums = vec![vec![0.0; order + 1]; no];
    for _ in 0..FIT_ITERATIONS {
        let mut a = DMatrix::<f64>::zeros(nrows, ncols);
        let mut b = DVector::<f64>::zeros(nrows);
        for (i, hi) in h.iter().enumerate() {
            for (k, (&sk, &hk)) in s.iter().zip(hi).enumerate() {
                let w = weights[k];
                let row = 2 * (i * nl + k);
                let mut sp = Complex64::new(1.0, 0.0);
                for j in 0..=order {
                    if j < order {
                        let c = hk * sp * w;
                        a[(row, j)] = c.re;
                        a[(row + 1, j)] = c.im;
                    }
                    let c = -sp * w;
                    let col = order + i * (order + 1) + j;
                    a[(row, col)] = c.re;
                    a[(row + 1, col)] = c.im;
                    if j < order {
                        sp *= sk;
                    }
                }
                let rhs = -hk * sp * w;
                b[row] = rhs.re;
                b[row + 1] = rhs.im;
            }
        }
        let svd = a.svd(true, true);
        let smax = svd.singular_values.iter().copied().fold(0.0, f64::max);
        let x = svd.solve(&b, smax * FIT_RCOND).ok()?;
        if x.iter().any(|v| !v.is_finite()) {
            return None;
        }
        den.copy_from_slice(&x.as_slice()[..order]);
        for (i, n) in nums.iter_mut().enumerate() {
            let start = order + i * (order + 1);
            n.copy_from_slice(&x.as_slice()[start..start + order + 1]);
        }
        for (wk, &sk) in weights.iter_mut().zip(&s) {
            let d = poly_monic(&den, sk).norm();
            *wk = if d > 0.0 { 1.0 / d } else { 1.0 };
        }
    }
    let mut err = 0.0;
    let mut tot = 0.0;
    for (hi, n) in h.iter().zip(&nums) {
        for (&sk, &hk) in s.iter().zip(hi) {
            let model = poly(n, sk) / poly_monic(&den, sk);
            err += (hk - model).norm_sqr();
            tot += hk.norm_sqr();
        }
    }
    let residual = if tot > 0.0 { (err / tot).sqrt() } else { 0.0 };
    let mut poles = monic_roots(&den)?;
    poles.retain(|p| p.im > 0.0);
    let poles = poles.into_iter().map(|p| p * w0).collect();
    Some(RationalFit { poles, residual })
}

fn poly(coef: &[f64], s: Complex64) -> Complex64 {
    coef.iter()
        .rev()
        .fold(Complex64::new(0.0, 0.0), |acc, &c| acc * s + c)
}

fn poly_monic(coef: &[f64], s: Complex64) -> Complex64 {
    coef.iter()
        .rev()
        .fold(Complex64::new(1.0, 0.0), |acc, &c| acc * s + c)
}

/// Roots of s^n + c[n-1] s^(n-1) + ... + c[0] (companion-matrix eigenvalues).
fn monic_roots(c: &[f64]) -> Option<Vec<Complex64>> {
    let n = c.len();
    if n == 0 {
        return Some(Vec::new());
    }
    let mut m = DMatrix::<f64>::zeros(n, n);
    for i in 1..n {
        m[(i, i - 1)] = 1.0;
    }
    for (i, &ci) in c.iter().enumerate() {
        m[(i, n - 1)] = -ci;
    }
    let ev = m.complex_eigenvalues();
    let roots: Vec<Complex64> = ev.iter().copied().collect();
    roots
        .iter()
        .all(|r| r.re.is_finite() && r.im.is_finite())
        .then_some(roots)
}

/// Natural frequency (Hz) and damping ratio of a pole in rad/s.
fn pole_params(p: Complex64) -> (f64, f64) {
    let wn = p.norm();
    (wn / (2.0 * PI), -p.re / wn)
}

/// Complex value of an FRF at frequency `f`, interpolated linearly between lines.
pub(crate) fn value_at(frequency_hz: &[f64], values: &[Complex64], f: f64) -> Complex64 {
    let n = frequency_hz.len().min(values.len());
    if n == 0 {
        return Complex64::new(f64::NAN, f64::NAN);
    }
    let k = frequency_hz[..n].partition_point(|&x| x <= f);
    if k == 0 {
        return values[0];
    }
    if k >= n {
        return values[n - 1];
    }
    let (fa, fb) = (frequency_hz[k - 1], frequency_hz[k]);
    let t = (f - fa) / (fb - fa);
    values[k - 1] * (1.0 - t) + values[k] * t
}

/// Half-power on the quadrature (dissipative) part of `output` around line `k`, confined to
/// halfway to the neighbouring peaks: q = Re(mobility) = -w Im(receptance), signed so it is
/// positive at the peak. For one mode q = c |Y|^2, so q falls to half its peak exactly where
/// |Y| falls to peak / sqrt(2): the same half-power points, zeta = (f2 - f1) / (2 f_n) exact,
/// while neighbouring modes add to q only through their own small damping (their real-part
/// tails, which bias |H|, do not enter).
fn half_power_on(
    frequency_hz: &[f64],
    output: &ModalFrf,
    k: usize,
    limits: Neighbours,
) -> Option<HalfPower> {
    let n = frequency_hz.len();
    let re_mobility: Vec<f64> =
        in_form(&output.values, frequency_hz, output.form, FrfForm::Mobility)
            .iter()
            .map(|v| if v.re.is_finite() { v.re } else { 0.0 })
            .collect();
    let window = (k
        .saturating_sub(QUADRATURE_PEAK_SEARCH_LINES)
        .max(limits.lo_limit + 1)
        ..=(k + QUADRATURE_PEAK_SEARCH_LINES).min(limits.hi_limit.saturating_sub(1)))
        .filter(|&j| j > 0 && j + 1 < n);
    let k_q = window
        .max_by(|&a, &b| re_mobility[a].abs().total_cmp(&re_mobility[b].abs()))
        .unwrap_or(k);
    let sign = re_mobility.get(k_q).map_or(1.0, |v| v.signum());
    let quadrature: Vec<f64> = re_mobility.iter().map(|v| (v * sign).max(0.0)).collect();
    // 0 Hz holds no mobility when the FRF is accelerance.
    let first_positive = frequency_hz.iter().position(|&f| f > 0.0).unwrap_or(0);
    let (lo, hi) = (
        limits.lo_limit.max(first_positive),
        limits.hi_limit.min(n - 1),
    );
    damping::half_power_at(
        frequency_hz.get(lo..=hi)?,
        quadrature.get(lo..=hi)?,
        k_q.saturating_sub(lo),
        SpectrumKind::Power,
    )
    .ok()
}

/// Receptance of `o` at `f`, interpolated between lines.
fn receptance_at(frequency_hz: &[f64], o: &ModalFrf, f: f64) -> Complex64 {
    let v = value_at(frequency_hz, &o.values, f);
    in_form(&[v], &[f], o.form, FrfForm::Receptance)
        .first()
        .copied()
        .unwrap_or(v)
}

/// Estimates one mode's parameters around a detected peak.
pub fn estimate(
    frequency_hz: &[f64],
    outputs: &[ModalFrf],
    cand: &Candidate,
    limits: Neighbours,
    config: &PickConfig,
) -> Mode {
    let at = PeakSite {
        frequency_hz,
        outputs,
        cand,
        limits,
    };
    let mut warnings = Vec::new();
    let df = frequency_hz.get(1).map_or(1.0, |f1| f1 - frequency_hz[0]);
    let detection_ref = outputs.get(cand.reference).unwrap_or(&outputs[0]);
    let half_power_0 = half_power_on(frequency_hz, detection_ref, cand.index, limits);
    let local = local_fit(&at, half_power_0.as_ref());
    let (frequency_hz_n, method) = natural_frequency(&at, &local, half_power_0.as_ref());
    // Quadrature picking at f_n: the imaginary part of receptance across the outputs.
    let at_fn: Vec<Complex64> = outputs
        .iter()
        .map(|o| receptance_at(frequency_hz, o, frequency_hz_n))
        .collect();
    let raw: Vec<f64> = at_fn.iter().map(|v| v.im).collect();
    let normalized = shapes::normalize_shape(&raw);
    let damping_ref_index = damping_reference(&normalized, &at_fn, cand.reference);
    let reference = outputs.get(damping_ref_index).unwrap_or(detection_ref);
    let half_power = if damping_ref_index == cand.reference {
        half_power_0
    } else {
        half_power_on(frequency_hz, reference, cand.index, limits)
    };
    if half_power.is_none() {
        warnings.push(Warning::new(
            super::codes::HALF_POWER_NOT_FOUND,
            format!(
                "near {:.4} Hz the mobility of '{}' does not fall to peak/sqrt(2) on both \
                 sides before the neighbouring peak or the band edge: no half-power damping",
                cand.frequency_hz, reference.name
            ),
        ));
    }
    if let Some(hp) = &half_power {
        warnings.extend(hp.warnings.iter().cloned());
    }
    let (zeta, zeta_fit) = damping_estimates(
        half_power.as_ref().map(|h| h.zeta),
        local.pole.map(|(_, z, _)| z),
        frequency_hz_n,
        config,
        &mut warnings,
    );
    let fit_misfit = local.fit.as_ref().map(|f| f.residual);
    let merged = one_mode_check(&at, &local, &mut warnings);
    let shape_mac_across_peak = shape_check(&at, half_power.as_ref(), &mut warnings);
    if let Some((base, h)) = cand.on_mains {
        warnings.push(Warning::new(
            super::codes::MODE_AT_MAINS_FREQUENCY,
            format!(
                "the mode at {frequency_hz_n:.4} Hz sits on harmonic {h} of {base} Hz mains; \
                 its peak is wider than a mains line so it is reported as a mode, but check the \
                 response spectrum for hum"
            ),
        ));
    }
    let shape: Vec<ShapeComponent> = outputs
        .iter()
        .zip(normalized)
        .map(|(o, value)| ShapeComponent {
            output: o.name.clone(),
            value,
        })
        .collect();
    let coherence = reference
        .coherence
        .as_ref()
        .and_then(|g| g.get(cand.index).copied());
    // A fitted peak narrower than a line is not resolved: its zeta is not founded either.
    let fit_resolved =
        zeta_fit.is_some_and(|z| 2.0 * z * frequency_hz_n >= FIT_MIN_BANDWIDTH_LINES * df);
    let fit_trusted = fit_misfit.is_some_and(|r| r <= FIT_RESIDUAL_WARN) && !merged && fit_resolved;
    let headline = headline_zeta(zeta, zeta_fit, fit_misfit, fit_trusted, half_power.as_ref());
    let mut damping_method = String::from(match headline.method {
        ZetaMethod::SdofFit => "single-mode fit of the complex FRF over the peak",
        ZetaMethod::HalfPower => "half-power on mobility",
    });
    if let Some(tau) = config.exponential_tau_s {
        damping_method.push_str(&format!(
            ", corrected for an exponential window (tau {tau} s): zeta - 1/(tau w_n)"
        ));
    }
    Mode {
        frequency_hz: frequency_hz_n,
        peak_frequency_hz: cand.frequency_hz,
        zeta: headline.value,
        zeta_half_power: zeta,
        zeta_fit,
        zeta_method: headline.method,
        zeta_why: headline.why,
        fit_misfit,
        merged_modes: merged,
        shape_mac_across_peak,
        method,
        damping_method,
        half_power,
        magnitude: reference
            .values
            .get(cand.index)
            .map_or(f64::NAN, |v| v.norm()),
        reference_output: reference.name.clone(),
        coherence,
        prominence_db: cand.prominence_db,
        noise_db: cand.noise_db,
        peak_to_noise: if cand.noise_db > 0.0 {
            cand.prominence_db / cand.noise_db
        } else {
            f64::INFINITY
        },
        shape,
        warnings,
    }
}

/// The FRFs around one detected peak: what every step of [`estimate`] looks at.
struct PeakSite<'a> {
    /// Frequency lines, Hz.
    frequency_hz: &'a [f64],
    /// Every output's FRF.
    outputs: &'a [ModalFrf],
    /// The detected peak.
    cand: &'a Candidate,
    /// Lines the estimate may use.
    limits: Neighbours,
}

/// The single-mode rational fit over the lines around the peak.
struct LocalFit {
    /// The band's lines, Hz.
    band_f: Vec<f64>,
    /// Every output's receptance over the band.
    receptances: Vec<Vec<Complex64>>,
    /// The lines fitted (every stride-th), rad/s.
    omega: Vec<f64>,
    /// The receptances at those lines.
    receptances_fit: Vec<Vec<Complex64>>,
    /// The band's first and last line, Hz.
    band: (f64, f64),
    /// The one-pole-pair fit.
    fit: Option<RationalFit>,
    /// Its pole (f_n Hz, zeta, misfit) when it lies inside the band and is believable.
    pole: Option<(f64, f64, f64)>,
}

/// The local fit's band ([`FIT_HALF_WIDTH_BANDWIDTHS`] half-power bandwidths either side,
/// within the neighbours' limits) and the one-pole-pair fit over it.
fn local_fit(at: &PeakSite, half_power_0: Option<&HalfPower>) -> LocalFit {
    let (frequency_hz, cand, limits) = (at.frequency_hz, at.cand, at.limits);
    let n = frequency_hz.len();
    let df = frequency_hz.get(1).map_or(1.0, |f1| f1 - frequency_hz[0]);
    let bw = half_power_0.map_or(0.0, |hp| hp.bandwidth_hz).max(0.0);
    let half_lines =
        ((FIT_HALF_WIDTH_BANDWIDTHS * bw / df).ceil() as usize).max(FIT_MIN_HALF_WIDTH_LINES);
    let fit_lo = cand
        .index
        .saturating_sub(half_lines)
        .max(limits.lo_limit)
        .max(1);
    let fit_hi = (cand.index + half_lines).min(limits.hi_limit).min(n - 1);
    let band_f: &[f64] = &frequency_hz[fit_lo..=fit_hi];
    let omega: Vec<f64> = band_f.iter().map(|f| 2.0 * PI * f).collect();
    let receptances: Vec<Vec<Complex64>> = at
        .outputs
        .iter()
        .map(|o| {
            in_form(
                &o.values[fit_lo..=fit_hi],
                band_f,
                o.form,
                FrfForm::Receptance,
            )
        })
        .collect();
    // Wide bands (fine df) hold far more lines than two poles need: fit every stride-th.
    let stride = band_f.len().div_ceil(FIT_MAX_LINES).max(1);
    let omega: Vec<f64> = omega.iter().step_by(stride).copied().collect();
    let receptances_fit: Vec<Vec<Complex64>> = receptances
        .iter()
        .map(|r| r.iter().step_by(stride).copied().collect())
        .collect();
    let fit = rational_fit(&omega, &receptances_fit, 1);
    let band = (band_f[0], band_f[band_f.len() - 1]);
    let pole = fit.as_ref().and_then(|f| {
        let p = *f.poles.first()?;
        let (fn_hz, z) = pole_params(p);
        (fn_hz > band.0 && fn_hz < band.1 && z > 0.0 && z < FIT_MAX_ZETA)
            .then_some((fn_hz, z, f.residual))
    });
    LocalFit {
        band_f: band_f.to_vec(),
        receptances,
        omega,
        receptances_fit,
        band,
        fit,
        pole,
    }
}

/// f_n: the fitted pole's, else where the receptance's real part crosses zero, else the peak
/// corrected for the FRF's form by the half-power zeta.
fn natural_frequency(
    at: &PeakSite,
    local: &LocalFit,
    half_power_0: Option<&HalfPower>,
) -> (f64, FrequencyMethod) {
    let cand = at.cand;
    if let Some((fn_hz, _, _)) = local.pole {
        (fn_hz, FrequencyMethod::SdofFit)
    } else if let Some(f) = phase_crossing(
        &local.band_f,
        &local.receptances[cand.reference.min(local.receptances.len() - 1)],
    ) {
        (f, FrequencyMethod::PhaseCrossing)
    } else {
        let detection_ref = at.outputs.get(cand.reference).unwrap_or(&at.outputs[0]);
        let z = half_power_0.map_or(0.0, |h| h.zeta);
        let r = (1.0 - 2.0 * z * z).max(f64::MIN_POSITIVE).sqrt();
        let f = match detection_ref.form {
            FrfForm::Receptance => cand.frequency_hz / r,
            FrfForm::Mobility => cand.frequency_hz,
            FrfForm::Accelerance => cand.frequency_hz * r,
        };
        (f, FrequencyMethod::PeakInterpolation)
    }
}

/// The output half-power is taken on: where this mode dominates the response most (its
/// quadrature share |Im H| / |H| at f_n is largest among points that move at least a little
/// in this mode); there the neighbours' tails distort the peak least.
fn damping_reference(normalized: &[f64], at_fn: &[Complex64], fallback: usize) -> usize {
    normalized
        .iter()
        .zip(at_fn)
        .enumerate()
        .filter(|(_, (s, _))| s.abs() >= DAMPING_REFERENCE_MIN_SHAPE)
        .map(|(i, (_, v))| {
            (
                i,
                if v.norm() > 0.0 {
                    v.im.abs() / v.norm()
                } else {
                    0.0
                },
            )
        })
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map_or(fallback, |(i, _)| i)
}

/// The half-power and fit zetas, corrected for an exponential window (an estimate the
/// window's damping exceeds is dropped with a warning), and a warning when they disagree.
fn damping_estimates(
    hp_zeta: Option<f64>,
    fit_zeta: Option<f64>,
    frequency_hz_n: f64,
    config: &PickConfig,
    warnings: &mut Vec<Warning>,
) -> (Option<f64>, Option<f64>) {
    let mut correct = |label: &str, z: f64| -> Option<f64> {
        let Some(tau) = config.exponential_tau_s else {
            return Some(z);
        };
        match damping::remove_exponential_window(z, frequency_hz_n, tau) {
            Ok(c) => Some(c.zeta),
            Err(e) => {
                warnings.push(Warning::new(
                    super::codes::WINDOW_DAMPING_EXCEEDS_MEASURED,
                    format!("{label} damping at {frequency_hz_n:.4} Hz not reported: {e}"),
                ));
                None
            }
        }
    };
    let zeta = hp_zeta.and_then(|z| correct("half-power", z));
    let zeta_fit = fit_zeta.and_then(|z| correct("fit", z));
    if let (Some(a), Some(b)) = (zeta, zeta_fit)
        && (a - b).abs() > ZETA_DISAGREEMENT * a.max(b)
    {
        warnings.push(Warning::new(
            super::codes::DAMPING_ESTIMATES_DISAGREE,
            format!(
                "at {frequency_hz_n:.4} Hz half-power zeta {a:.5} and fit zeta {b:.5} differ by \
                 more than {:.0}%: a neighbouring mode, leakage or noise distorts the peak",
                ZETA_DISAGREEMENT * 100.0
            ),
        ));
    }
    (zeta, zeta_fit)
}

/// Is this one mode? A two-mode fit explaining the band much better means two merged modes
/// (returns true); otherwise a single-mode misfit well above the noise earns a warning.
fn one_mode_check(at: &PeakSite, local: &LocalFit, warnings: &mut Vec<Warning>) -> bool {
    let cand = at.cand;
    let noise_rel = cand.noise_db / DB_PER_NEPER;
    let band = local.band;
    let Some(f1) = &local.fit else {
        return false;
    };
    let poor = f1.residual > FIT_RESIDUAL_WARN.max(FIT_RESIDUAL_NOISE_FACTOR * noise_rel);
    let two = rational_fit(&local.omega, &local.receptances_fit, 2).and_then(|f2| {
        let inside: Vec<(f64, f64)> = f2
            .poles
            .iter()
            .map(|&p| pole_params(p))
            .filter(|&(f, z)| f > band.0 && f < band.1 && z > 0.0 && z < FIT_MAX_ZETA)
            .collect();
        (inside.len() == 2
            && f2.residual * TWO_MODE_IMPROVEMENT < f1.residual
            && f1.residual > FIT_RESIDUAL_NOISE_FACTOR * noise_rel)
            .then_some(inside)
    });
    if let Some(two) = two {
        warnings.push(Warning::new(
            super::codes::POSSIBLE_MERGED_MODES,
            format!(
                "the peak at {:.4} Hz is explained much better by two modes, near {:.4} Hz \
                 (zeta {:.4}) and {:.4} Hz (zeta {:.4}), than by one: closely spaced modes \
                 that peak picking cannot separate; use a finer df or a multi-mode fit",
                cand.frequency_hz, two[0].0, two[0].1, two[1].0, two[1].1
            ),
        ));
        return true;
    }
    if poor {
        warnings.push(Warning::new(
            super::codes::SDOF_FIT_POOR,
            format!(
                "a single mode fits the peak at {:.4} Hz with {:.0}% misfit: the peak may \
                 hold more than one mode, or be distorted by noise or leakage",
                cand.frequency_hz,
                f1.residual * 100.0
            ),
        ));
    }
    false
}

/// MAC of the quadrature pattern at the two half-power points (two outputs or more), with a
/// warning when the shape changes across the peak.
fn shape_check(
    at: &PeakSite,
    half_power: Option<&HalfPower>,
    warnings: &mut Vec<Warning>,
) -> Option<f64> {
    let hp = half_power?;
    if at.outputs.len() < 2 {
        return None;
    }
    // The quadrature parts: one mode gives the same pattern at both points, while the
    // neighbours' real-part tails, which differ across points, stay out.
    let pattern = |f: f64| -> Vec<f64> {
        at.outputs
            .iter()
            .map(|o| receptance_at(at.frequency_hz, o, f).im)
            .collect()
    };
    let consistency = shapes::mac(&pattern(hp.f1_hz), &pattern(hp.f2_hz));
    if let Some(m) = consistency
        && m < SHAPE_CONSISTENCY_MAC
    {
        warnings.push(Warning::new(
            super::codes::SHAPE_CHANGES_ACROSS_PEAK,
            format!(
                "the quadrature pattern at the two half-power points of the peak at {:.4} Hz \
                 differs (MAC {m:.3}): more than one mode is likely there",
                at.cand.frequency_hz
            ),
        ));
    }
    consistency
}

/// The headline damping and why it was chosen.
struct Headline {
    value: Option<f64>,
    method: ZetaMethod,
    why: String,
}

/// The better-founded of the two damping estimates. The single-mode fit uses the complex FRF
/// at every line across the peak, so where it describes the peak (misfit at most
/// [`FIT_RESIDUAL_WARN`], not two modes) its zeta is the headline; half-power rests on two
/// interpolated points, and leakage, noise and line spacing move them (on the example hammer
/// data it gives 0.01584 and 0.01041 where the truth and the fit are 0.015 and 0.010).
fn headline_zeta(
    half_power: Option<f64>,
    fit: Option<f64>,
    misfit: Option<f64>,
    fit_trusted: bool,
    hp: Option<&HalfPower>,
) -> Headline {
    let lines = hp.map_or(String::new(), |h| {
        format!(
            ", {} lines in its band at df {:.4} Hz",
            h.lines_in_band, h.df_hz
        )
    });
    match (fit, half_power) {
        (Some(z), _) if fit_trusted => Headline {
            value: Some(z),
            method: ZetaMethod::SdofFit,
            why: format!(
                "the single-mode fit describes the peak ({:.1} % misfit, at most {:.0} %): it \
                 uses every line across the peak, half-power ({}) only two interpolated \
                 points{lines}",
                100.0 * misfit.unwrap_or(0.0),
                100.0 * FIT_RESIDUAL_WARN,
                half_power.map_or("not found".to_string(), |z| format!("{z:.5}"))
            ),
        },
        (_, Some(z)) => Headline {
            value: Some(z),
            method: ZetaMethod::HalfPower,
            why: match (fit, misfit) {
                (Some(zf), Some(r)) => format!(
                    "the single-mode fit (zeta {zf:.5}, {:.1} % misfit) does not describe the \
                     peak well enough (misfit above {:.0} %, two modes, or a peak narrower than \
                     a line): half-power on the mobility{lines}",
                    100.0 * r,
                    100.0 * FIT_RESIDUAL_WARN
                ),
                _ => format!("no single-mode fit: half-power on the mobility{lines}"),
            },
        },
        (Some(z), None) => Headline {
            value: Some(z),
            method: ZetaMethod::SdofFit,
            why: "no half-power points were found; the single-mode fit is the only estimate".into(),
        },
        (None, None) => Headline {
            value: None,
            method: ZetaMethod::HalfPower,
            why: "neither half-power points nor a single-mode fit were found".into(),
        },
    }
}

/// Where the real part of receptance changes sign (phase -90 degrees), between lines, closest
/// to the middle of the band.
fn phase_crossing(frequency_hz: &[f64], receptance: &[Complex64]) -> Option<f64> {
    let mid = frequency_hz.len() / 2;
    let mut best: Option<(usize, f64)> = None;
    for k in 1..frequency_hz.len().min(receptance.len()) {
        let (a, b) = (receptance[k - 1].re, receptance[k].re);
        // A mode's real part goes from positive (below f_n) to negative (above f_n).
        if a > 0.0 && b <= 0.0 {
            let f = frequency_hz[k - 1] + a / (a - b) * (frequency_hz[k] - frequency_hz[k - 1]);
            let d = k.abs_diff(mid);
            if best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, f));
            }
        }
    }
    best.map(|(_, f)| f)
}

/// Adds closely-spaced warnings to modes within [`CLOSE_MODES_BANDWIDTHS`] half-power
/// bandwidths of each other.
pub fn check_close_modes(modes: &mut [Mode]) {
    for i in 1..modes.len() {
        let (a, b) = (&modes[i - 1], &modes[i]);
        let bw = |m: &Mode| {
            m.half_power
                .as_ref()
                .map(|h| h.bandwidth_hz)
                .or(m.zeta.map(|z| 2.0 * z * m.frequency_hz))
                .unwrap_or(0.0)
        };
        let width = bw(a).max(bw(b));
        let sep = b.frequency_hz - a.frequency_hz;
        if width > 0.0 && sep < CLOSE_MODES_BANDWIDTHS * width {
            let msg = format!(
                "modes at {:.4} Hz and {:.4} Hz are {:.2} half-power bandwidths apart (less than \
                 {CLOSE_MODES_BANDWIDTHS}): their peaks overlap, so peak-picked frequencies, \
                 damping and shapes of both are biased",
                a.frequency_hz,
                b.frequency_hz,
                sep / width
            );
            modes[i - 1].warnings.push(Warning::new(
                super::codes::CLOSELY_SPACED_MODES,
                msg.clone(),
            ));
            modes[i]
                .warnings
                .push(Warning::new(super::codes::CLOSELY_SPACED_MODES, msg));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sdof_receptance(f: f64, fn_hz: f64, zeta: f64) -> Complex64 {
        let (w, wn) = (2.0 * PI * f, 2.0 * PI * fn_hz);
        Complex64::new(1.0, 0.0) / Complex64::new(wn * wn - w * w, 2.0 * zeta * wn * w)
    }

    #[test]
    fn rational_fit_recovers_sdof_pole_exactly() {
        let f: Vec<f64> = (0..21).map(|k| 95.0 + 0.5 * k as f64).collect();
        let w: Vec<f64> = f.iter().map(|f| 2.0 * PI * f).collect();
        let h: Vec<Complex64> = f
            .iter()
            .map(|&f| sdof_receptance(f, 100.3, 0.01) + 1e-7)
            .collect();
        let fit = rational_fit(&w, &[h], 1).unwrap();
        let (fn_hz, z) = pole_params(fit.poles[0]);
        assert!((fn_hz - 100.3).abs() < 1e-6, "{fn_hz}");
        assert!((z - 0.01).abs() < 1e-6, "{z}");
        assert!(fit.residual < 1e-8);
    }
}
