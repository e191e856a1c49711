//! Butterworth IIR filters as second-order sections, and zero-phase (forward-backward)
//! filtering.
//!
//! The design follows scipy.signal.butter(N, Wn, btype, fs=fs, output='sos'): the analogue
//! Butterworth prototype, frequency transformation with pre-warped edges, bilinear transform.
//! [`sosfiltfilt`] matches scipy.signal.sosfiltfilt with its defaults (odd extension of
//! `3 * ntaps` samples at both ends, steady-state initial conditions from `sosfilt_zi`), so the
//! output agrees with scipy to rounding for the same filter. The grouping of poles into
//! sections may differ from scipy's `zpk2sos`; the overall filter, and so the output, is the
//! same.
//!
//! Zero-phase filtering squares the magnitude response (a 4th-order band-pass filtered
//! forward and backward attenuates like an 8th-order one) and leaves no phase shift, so a decay
//! envelope is not shifted in time.

use num_complex::Complex64;
use thiserror::Error;

/// Errors from filter design or filtering.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum FilterError {
    /// Order 0, or a band edge not strictly between 0 and the Nyquist frequency.
    #[error("{0}")]
    BadDesign(String),
    /// The signal is too short for the padding forward-backward filtering needs.
    #[error(
        "the signal has {len} samples but zero-phase filtering pads {padlen} samples at each end \
         and needs more than that"
    )]
    TooShort {
        #[doc = "Samples in the signal."]
        len: usize,
        #[doc = "Samples padded at each end."]
        padlen: usize,
    },
}

/// Which frequencies a filter passes. Frequencies in Hz.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum BandKind {
    /// Passes below `cutoff_hz`.
    Lowpass {
        #[doc = "Cutoff frequency, Hz."]
        cutoff_hz: f64,
    },
    /// Passes above `cutoff_hz`.
    Highpass {
        #[doc = "Cutoff frequency, Hz."]
        cutoff_hz: f64,
    },
    /// Passes between `low_hz` and `high_hz`.
    Bandpass {
        #[doc = "Lower edge of the pass band, Hz."]
        low_hz: f64,
        #[doc = "Upper edge of the pass band, Hz."]
        high_hz: f64,
    },
}

/// A digital filter as cascaded second-order sections, each `[b0, b1, b2, a0, a1, a2]` with
/// a0 = 1 (scipy's `sos` layout).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Sos {
    /// The sections, `[b0, b1, b2, a0, a1, a2]` each.
    pub sections: Vec<[f64; 6]>,
    /// What was designed (for reports), with the sample rate.
    pub kind: BandKind,
    /// Butterworth order N of the prototype (a band-pass has 2N poles).
    pub order: usize,
    /// Sample rate the filter is designed for, Hz.
    pub sample_rate_hz: f64,
}

/// Designs a digital Butterworth filter of order `order` as second-order sections, as
/// `scipy.signal.butter(order, edges, btype, fs=sample_rate_hz, output='sos')`.
///
/// ```
/// use modalkit::prep::{BandKind, butterworth};
/// let sos = butterworth(4, BandKind::Bandpass { low_hz: 8.0, high_hz: 12.0 }, 100.0).unwrap();
/// assert_eq!(sos.sections.len(), 4);
/// // Unit gain at the band centre (geometric mean of the pre-warped edges).
/// let g = sos.magnitude_at(9.95);
/// assert!((g - 1.0).abs() < 0.01);
/// ```
pub fn butterworth(order: usize, kind: BandKind, sample_rate_hz: f64) -> Result<Sos, FilterError> {
    if order == 0 {
        return Err(FilterError::BadDesign(
            "the filter order must be at least 1".into(),
        ));
    }
    if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
        return Err(FilterError::BadDesign(format!(
            "the sample rate must be a positive number of Hz, got {sample_rate_hz}"
        )));
    }
    let nyquist = sample_rate_hz / 2.0;
    let check = |name: &str, f: f64| -> Result<f64, FilterError> {
        if f.is_finite() && f > 0.0 && f < nyquist {
            // scipy normalizes to the Nyquist frequency and works at fs = 2 from there, so
            // the pre-warped analogue edge is 2 fs' tan(pi Wn / fs') with fs' = 2.
            let wn = f / nyquist;
            Ok(4.0 * (std::f64::consts::PI * wn / 2.0).tan())
        } else {
            Err(FilterError::BadDesign(format!(
                "the {name} frequency must be between 0 and the Nyquist frequency {nyquist} Hz \
                 (exclusive), got {f} Hz"
            )))
        }
    };
    // Analogue prototype: poles -exp(j pi m / (2N)), m = -N+1, -N+3, ..., N-1; no zeros; k = 1.
    let proto: Vec<Complex64> = (0..order)
        .map(|i| {
            let m = -(order as f64) + 1.0 + 2.0 * i as f64;
            -Complex64::from_polar(1.0, std::f64::consts::PI * m / (2.0 * order as f64))
        })
        .collect();
    let (zeros, poles, gain) = match kind {
        BandKind::Lowpass { cutoff_hz } => {
            let wo = check("cutoff", cutoff_hz)?;
            let p: Vec<Complex64> = proto.iter().map(|p| p * wo).collect();
            (Vec::new(), p, wo.powi(order as i32))
        }
        BandKind::Highpass { cutoff_hz } => {
            let wo = check("cutoff", cutoff_hz)?;
            let p: Vec<Complex64> = proto.iter().map(|p| wo / p).collect();
            // k * prod(-z) / prod(-p) with no prototype zeros.
            let prod: Complex64 = proto.iter().map(|p| -p).product();
            let k = (Complex64::new(1.0, 0.0) / prod).re;
            (vec![Complex64::new(0.0, 0.0); order], p, k)
        }
        BandKind::Bandpass { low_hz, high_hz } => {
            if low_hz >= high_hz {
                return Err(FilterError::BadDesign(format!(
                    "the band-pass low edge must be below the high edge, got {low_hz}:{high_hz} Hz"
                )));
            }
            let w1 = check("low edge", low_hz)?;
            let w2 = check("high edge", high_hz)?;
            let bw = w2 - w1;
            let wo2 = w1 * w2;
            let mut p = Vec::with_capacity(2 * order);
            for lp in &proto {
                let s = lp * (bw / 2.0);
                let root = (s * s - wo2).sqrt();
                p.push(s + root);
                p.push(s - root);
            }
            (
                vec![Complex64::new(0.0, 0.0); order],
                p,
                bw.powi(order as i32),
            )
        }
    };
    // Bilinear transform at fs' = 2 (so 2 fs' = 4); zeros at infinity map to z = -1.
    let fs2 = Complex64::new(4.0, 0.0);
    let degree = poles.len() - zeros.len();
    let zd: Vec<Complex64> = zeros
        .iter()
        .map(|z| (fs2 + z) / (fs2 - z))
        .chain(std::iter::repeat_n(Complex64::new(-1.0, 0.0), degree))
        .collect();
    let pd: Vec<Complex64> = poles.iter().map(|p| (fs2 + p) / (fs2 - p)).collect();
    let num: Complex64 = zeros.iter().map(|z| fs2 - z).product();
    let den: Complex64 = poles.iter().map(|p| fs2 - p).product();
    let kd = gain * (num / den).re;
    let sections = zpk_to_sections(&zd, &pd, kd);
    Ok(Sos {
        sections,
        kind,
        order,
        sample_rate_hz,
    })
}

/// Splits roots into pairs: conjugate pairs first, then real roots paired smallest with
/// largest (so a band-pass section gets one zero at z = 1 and one at z = -1); an odd real
/// root is left alone.
fn pair_roots(roots: &[Complex64]) -> Vec<(Complex64, Option<Complex64>)> {
    // Tolerance for calling a root real, relative to its magnitude (rounding in the transform).
    const REAL_TOL: f64 = 1e-10;
    let mut complex: Vec<Complex64> = Vec::new();
    let mut real: Vec<f64> = Vec::new();
    for r in roots {
        if r.im.abs() <= REAL_TOL * r.norm().max(1.0) {
            real.push(r.re);
        } else if r.im > 0.0 {
            complex.push(*r);
        }
    }
    real.sort_by(f64::total_cmp);
    let mut pairs: Vec<(Complex64, Option<Complex64>)> =
        complex.iter().map(|c| (*c, Some(c.conj()))).collect();
    let (mut i, mut j) = (0usize, real.len());
    while j >= i + 2 {
        pairs.push((
            Complex64::new(real[i], 0.0),
            Some(Complex64::new(real[j - 1], 0.0)),
        ));
        i += 1;
        j -= 1;
    }
    if j == i + 1 {
        pairs.push((Complex64::new(real[i], 0.0), None));
    }
    pairs
}

/// Coefficients [1, c1, c2] of (z - r1)(z - r2) in z^-1 form, or [1, -r1, 0] for one root.
fn quadratic(pair: (Complex64, Option<Complex64>)) -> [f64; 3] {
    match pair {
        (r1, Some(r2)) => [1.0, -(r1 + r2).re, (r1 * r2).re],
        (r1, None) => [1.0, -r1.re, 0.0],
    }
}

fn zpk_to_sections(zeros: &[Complex64], poles: &[Complex64], k: f64) -> Vec<[f64; 6]> {
    let mut zp = pair_roots(zeros);
    let mut pp = pair_roots(poles);
    // First-order pieces last in both lists, so they end up in the same section.
    zp.sort_by_key(|p| p.1.is_none());
    pp.sort_by_key(|p| p.1.is_none());
    let n = pp.len().max(zp.len());
    let mut out = Vec::with_capacity(n);
    for s in 0..n {
        let b = zp.get(s).map_or([1.0, 0.0, 0.0], |p| quadratic(*p));
        let a = pp.get(s).map_or([1.0, 0.0, 0.0], |p| quadratic(*p));
        let g = if s == 0 { k } else { 1.0 };
        out.push([g * b[0], g * b[1], g * b[2], a[0], a[1], a[2]]);
    }
    out
}

impl Sos {
    /// |H(f)| of the (single-pass) filter at `frequency_hz`.
    pub fn magnitude_at(&self, frequency_hz: f64) -> f64 {
        let w = 2.0 * std::f64::consts::PI * frequency_hz / self.sample_rate_hz;
        let z1 = Complex64::from_polar(1.0, -w);
        let z2 = z1 * z1;
        self.sections
            .iter()
            .map(|s| {
                let num = s[0] + s[1] * z1 + s[2] * z2;
                let den = s[3] + s[4] * z1 + s[5] * z2;
                (num / den).norm()
            })
            .product()
    }

    /// scipy's default padding for sosfiltfilt: 3 * (2 * sections + 1 - first-order sections).
    pub fn default_padlen(&self) -> usize {
        let b2_zero = self.sections.iter().filter(|s| s[2] == 0.0).count();
        let a2_zero = self.sections.iter().filter(|s| s[5] == 0.0).count();
        3 * (2 * self.sections.len() + 1 - b2_zero.min(a2_zero))
    }

    /// Steady-state initial conditions of each section for a unit step input, as
    /// scipy.signal.sosfilt_zi (each section scaled by the DC gain of those before it).
    pub fn zi(&self) -> Vec<[f64; 2]> {
        let mut scale = 1.0;
        self.sections
            .iter()
            .map(|s| {
                let (b0, b1, b2, a1, a2) = (s[0], s[1], s[2], s[4], s[5]);
                let dc = (b0 + b1 + b2) / (1.0 + a1 + a2);
                let z1 = b2 - a2 * dc;
                let z0 = b1 - a1 * dc + z1;
                let zi = [scale * z0, scale * z1];
                scale *= dc;
                zi
            })
            .collect()
    }

    /// Time (s) after which the filter's impulse response stays below `relative` of its
    /// largest value: how long the filter rings after an abrupt change (edges, the onset of a
    /// decay). Computed by running the filter on an impulse.
    pub fn settling_time_s(&self, relative: f64) -> f64 {
        // Long enough for any filter whose poles are not within 1e-6 of the unit circle.
        const MAX_SAMPLES: usize = 1 << 22;
        let mut state = vec![[0.0f64; 2]; self.sections.len()];
        let mut peak = 0.0f64;
        let mut last_above = 0usize;
        let mut quiet = 0usize;
        for n in 0..MAX_SAMPLES {
            let mut v = if n == 0 { 1.0 } else { 0.0 };
            for (s, z) in self.sections.iter().zip(state.iter_mut()) {
                v = step_section(s, z, v);
            }
            let a = v.abs();
            peak = peak.max(a);
            if a > relative * peak {
                last_above = n;
                quiet = 0;
            } else {
                quiet += 1;
                // Stop after a long quiet stretch relative to what has been seen.
                if quiet > 4 * (last_above + 16) {
                    break;
                }
            }
        }
        last_above as f64 / self.sample_rate_hz
    }
}

#[inline]
fn step_section(s: &[f64; 6], z: &mut [f64; 2], x: f64) -> f64 {
    // Transposed direct form II, as scipy's sosfilt.
    let y = s[0] * x + z[0];
    z[0] = s[1] * x - s[4] * y + z[1];
    z[1] = s[2] * x - s[5] * y;
    y
}

/// Filters `x` once, forward, from the initial state `zi` (per section; zeros for a filter at
/// rest), in place.
fn sosfilt_in_place(sos: &Sos, x: &mut [f64], zi: &[[f64; 2]]) {
    let mut state: Vec<[f64; 2]> = zi.to_vec();
    for v in x.iter_mut() {
        let mut y = *v;
        for (s, z) in sos.sections.iter().zip(state.iter_mut()) {
            y = step_section(s, z, y);
        }
        *v = y;
    }
}

/// Filters `x` forward once from rest (scipy.signal.sosfilt with zi = None).
///
/// ```
/// use modalkit::prep::{BandKind, butterworth, sosfilt};
/// let sos = butterworth(2, BandKind::Lowpass { cutoff_hz: 10.0 }, 1000.0).unwrap();
/// let y = sosfilt(&sos, &vec![1.0; 2000]);
/// assert!((y[1999] - 1.0).abs() < 1e-9); // unit DC gain
/// ```
pub fn sosfilt(sos: &Sos, x: &[f64]) -> Vec<f64> {
    let mut y = x.to_vec();
    let rest = vec![[0.0; 2]; sos.sections.len()];
    sosfilt_in_place(sos, &mut y, &rest);
    y
}

/// Zero-phase filtering: forward, then backward, with scipy.signal.sosfiltfilt's defaults
/// (odd extension of [`Sos::default_padlen`] samples at each end, steady-state initial
/// conditions).
///
/// ```
/// use modalkit::prep::{BandKind, butterworth, sosfiltfilt};
/// let fs = 1000.0;
/// let sos = butterworth(4, BandKind::Bandpass { low_hz: 40.0, high_hz: 60.0 }, fs).unwrap();
/// let x: Vec<f64> = (0..4000)
///     .map(|n| (2.0 * std::f64::consts::PI * 50.0 * n as f64 / fs).sin() + 3.0)
///     .collect();
/// let y = sosfiltfilt(&sos, &x).unwrap();
/// // The 50 Hz tone passes unshifted; the offset is gone.
/// assert!((y[2000] - (x[2000] - 3.0)).abs() < 1e-3);
/// ```
pub fn sosfiltfilt(sos: &Sos, x: &[f64]) -> Result<Vec<f64>, FilterError> {
    sosfiltfilt_padlen(sos, x, sos.default_padlen())
}

/// [`sosfiltfilt`] with an explicit odd-extension length `padlen` (scipy's `padlen`); 0 means
/// no padding.
pub fn sosfiltfilt_padlen(sos: &Sos, x: &[f64], padlen: usize) -> Result<Vec<f64>, FilterError> {
    let n = x.len();
    if n == 0 || n <= padlen {
        return Err(FilterError::TooShort { len: n, padlen });
    }
    // Odd extension: 2 x[0] - x[padlen..1] before, 2 x[n-1] - x[n-2..n-1-padlen] after.
    let mut ext = Vec::with_capacity(n + 2 * padlen);
    ext.extend((1..=padlen).rev().map(|i| 2.0 * x[0] - x[i]));
    ext.extend_from_slice(x);
    ext.extend((1..=padlen).map(|i| 2.0 * x[n - 1] - x[n - 1 - i]));
    let zi = sos.zi();
    let scaled = |v: f64| -> Vec<[f64; 2]> { zi.iter().map(|z| [z[0] * v, z[1] * v]).collect() };
    let x0 = ext[0];
    sosfilt_in_place(sos, &mut ext, &scaled(x0));
    ext.reverse();
    let y0 = ext[0];
    sosfilt_in_place(sos, &mut ext, &scaled(y0));
    ext.reverse();
    Ok(ext[padlen..padlen + n].to_vec())
}

/// Zero-phase Butterworth band-pass of `x` between `low_hz` and `high_hz` (order `order`,
/// forward-backward): `sosfiltfilt(butter(order, [low, high], 'band', fs=fs, output='sos'), x)`.
/// Where the record is shorter than scipy's padding the padding is shortened to fit.
///
/// ```
/// let fs = 200.0;
/// let x: Vec<f64> = (0..2000)
///     .map(|n| {
///         let t = n as f64 / fs;
///         (2.0 * std::f64::consts::PI * 5.0 * t).sin() + (2.0 * std::f64::consts::PI * 40.0 * t).sin()
///     })
///     .collect();
/// let y = modalkit::prep::band_pass_zero_phase(&x, fs, 30.0, 50.0, 4).unwrap();
/// let t = 1000.0 / fs;
/// assert!((y[1000] - (2.0 * std::f64::consts::PI * 40.0 * t).sin()).abs() < 1e-2);
/// ```
pub fn band_pass_zero_phase(
    x: &[f64],
    sample_rate_hz: f64,
    low_hz: f64,
    high_hz: f64,
    order: usize,
) -> Result<Vec<f64>, FilterError> {
    let sos = butterworth(
        order,
        BandKind::Bandpass { low_hz, high_hz },
        sample_rate_hz,
    )?;
    let padlen = sos.default_padlen().min(x.len().saturating_sub(1));
    sosfiltfilt_padlen(&sos, x, padlen)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lowpass_highpass_gains() {
        let fs = 1000.0;
        for order in 1..=6 {
            let lp = butterworth(order, BandKind::Lowpass { cutoff_hz: 100.0 }, fs).unwrap();
            assert!((lp.magnitude_at(0.0) - 1.0).abs() < 1e-12);
            // -3 dB at the cutoff (bilinear transform with pre-warping keeps the edge).
            assert!((lp.magnitude_at(100.0) - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-9);
            assert!(lp.magnitude_at(499.9) < 1e-3);
            assert_eq!(lp.sections.len(), order.div_ceil(2));
            let hp = butterworth(order, BandKind::Highpass { cutoff_hz: 100.0 }, fs).unwrap();
            assert!(hp.magnitude_at(0.0) < 1e-12);
            assert!((hp.magnitude_at(100.0) - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-9);
            assert!((hp.magnitude_at(499.999) - 1.0).abs() < 1e-6);
        }
    }

    #[test]
    fn bandpass_edges_are_minus_3_db() {
        let sos = butterworth(
            3,
            BandKind::Bandpass {
                low_hz: 20.0,
                high_hz: 80.0,
            },
            1000.0,
        )
        .unwrap();
        assert!((sos.magnitude_at(20.0) - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-9);
        assert!((sos.magnitude_at(80.0) - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-9);
        assert_eq!(sos.default_padlen(), 3 * 7);
    }

    #[test]
    fn bad_designs_and_short_signals() {
        assert!(butterworth(0, BandKind::Lowpass { cutoff_hz: 1.0 }, 10.0).is_err());
        assert!(butterworth(2, BandKind::Lowpass { cutoff_hz: 5.0 }, 10.0).is_err());
        assert!(
            butterworth(
                2,
                BandKind::Bandpass {
                    low_hz: 3.0,
                    high_hz: 2.0
                },
                10.0
            )
            .is_err()
        );
        assert!(butterworth(2, BandKind::Highpass { cutoff_hz: -1.0 }, 10.0).is_err());
        let sos = butterworth(2, BandKind::Lowpass { cutoff_hz: 1.0 }, 10.0).unwrap();
        assert!(matches!(
            sosfiltfilt(&sos, &[1.0; 5]),
            Err(FilterError::TooShort { .. })
        ));
    }

    #[test]
    fn settling_time_grows_as_the_band_narrows() {
        let fs = 1000.0;
        let wide = butterworth(
            2,
            BandKind::Bandpass {
                low_hz: 40.0,
                high_hz: 60.0,
            },
            fs,
        )
        .unwrap();
        let narrow = butterworth(
            2,
            BandKind::Bandpass {
                low_hz: 48.0,
                high_hz: 52.0,
            },
            fs,
        )
        .unwrap();
        let (tw, tn) = (wide.settling_time_s(1e-3), narrow.settling_time_s(1e-3));
        assert!(tn > 3.0 * tw, "{tw} {tn}");
        // Poles of a Butterworth band-pass decay at about pi * bandwidth * sin(pi/(2N)) 1/s;
        // 1e-3 takes ln(1000) / that.
        let rate = std::f64::consts::PI * 4.0 * (std::f64::consts::PI / 4.0).sin();
        assert!(
            tn > 0.5 * (1000f64).ln() / rate && tn < 2.0 * (1000f64).ln() / rate,
            "{tn}"
        );
    }
}
