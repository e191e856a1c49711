//! Multiple-input FRFs (shaker tests with several drives): H1 by least squares over the input
//! cross-spectral matrix, with multiple and ordinary coherence and the condition number of G_xx.
//!
//! With inputs x (q of them) and outputs y (p), G_xx = <x* x^T> (q x q, entry j k =
//! <conj(X_j) X_k>, the convention of the single-input path) and G_xy = <x* y^T> (q x p). The
//! model y = H x gives G_xy = G_xx H^T, so H^T = G_xx^-1 G_xy, line by line: H = G_yx G_xx^-1
//! in the usual notation. The multiple coherence of output o is the share of its power the
//! inputs explain, `Re(sum_j H_oj conj(G_xy[j][o])) / G_yy[o]`; the ordinary coherence of each
//! pair is `|G_xy[j][o]|^2 / (G_xx[j][j] G_yy[o])`. Strongly correlated inputs make G_xx nearly
//! singular: its condition number (largest over smallest singular value) is returned per line and
//! a `mimo-correlated-inputs` warning is raised when its median over the lines exceeds
//! [`CONDITION_WARNING`]. Segments: periodic Hann, mean removed per segment, as the Welch path.
//!
//! ```
//! use modalkit::frf::mimo::{estimate_mimo, MimoConfig};
//! // y = 2 x1 + 0.5 x2 with two independent inputs.
//! let mut s = 1u64;
//! let mut rnd = || { s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407); (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5 };
//! let x1: Vec<f64> = (0..8192).map(|_| rnd()).collect();
//! let x2: Vec<f64> = (0..8192).map(|_| rnd()).collect();
//! let y: Vec<f64> = x1.iter().zip(&x2).map(|(a, b)| 2.0 * a + 0.5 * b).collect();
//! let r = estimate_mimo(&[&x1, &x2], &[&y], 100.0, &MimoConfig::new(256)).unwrap();
//! assert!((r.h[0][0][40].re - 2.0).abs() < 1e-9 && (r.h[0][1][40].re - 0.5).abs() < 1e-9);
//! assert!(r.warnings.is_empty());
//! ```

use nalgebra::DMatrix;
use num_complex::Complex64;
use realfft::RealFftPlanner;
use serde::Serialize;

use super::FrfError;
use crate::Warning;

/// Median condition number of G_xx above which the inputs count as strongly correlated (the
/// inverse then amplifies the noise by about this factor).
pub const CONDITION_WARNING: f64 = 100.0;

/// Above this condition number a line's G_xx is taken as singular: H is NaN there.
pub const CONDITION_SINGULAR: f64 = 1e10;

/// Segmenting of a multiple-input estimate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct MimoConfig {
    /// Samples per segment.
    pub nperseg: usize,
    /// Overlap, samples; `None` is nperseg / 2.
    pub noverlap: Option<usize>,
}

impl MimoConfig {
    /// nperseg samples per segment, half overlap.
    pub fn new(nperseg: usize) -> MimoConfig {
        MimoConfig {
            nperseg,
            noverlap: None,
        }
    }
}

/// H1 of every (output, input) pair with its coherences.
#[derive(Debug, Clone, PartialEq)]
pub struct MimoResult {
    /// Lines f_m = m fs / nperseg, m = 0..=nperseg/2.
    pub frequency_hz: Vec<f64>,
    /// `h[o][j][line]`: output o per input j, the other inputs held at zero.
    pub h: Vec<Vec<Vec<Complex64>>>,
    /// `multiple_coherence[o][line]`, 0..1.
    pub multiple_coherence: Vec<Vec<f64>>,
    /// `ordinary_coherence[o][j][line]`, 0..1.
    pub ordinary_coherence: Vec<Vec<Vec<f64>>>,
    /// Condition number of G_xx per line.
    pub condition_number: Vec<f64>,
    /// Segments averaged.
    pub averages: usize,
    /// Samples per segment.
    pub nperseg: usize,
    /// Overlap between segments, samples.
    pub noverlap: usize,
    /// Warnings with stable codes.
    pub warnings: Vec<Warning>,
}

/// Estimates the FRF matrix from `inputs` and `outputs` (equal lengths), sampled at `fs`.
pub fn estimate_mimo(
    inputs: &[&[f64]],
    outputs: &[&[f64]],
    fs: f64,
    config: &MimoConfig,
) -> Result<MimoResult, FrfError> {
    let (q, p) = (inputs.len(), outputs.len());
    if q == 0 {
        return Err(FrfError::NoInput);
    }
    if p == 0 {
        return Err(FrfError::NoOutputs);
    }
    let n = inputs[0].len();
    if inputs.iter().chain(outputs).any(|c| c.len() != n) {
        return Err(FrfError::BadSetting(
            "every channel of a multiple-input estimate needs the same length".into(),
        ));
    }
    let nperseg = config.nperseg;
    let noverlap = config.noverlap.unwrap_or(nperseg / 2);
    if nperseg < 8 || noverlap >= nperseg {
        return Err(FrfError::BadSetting(format!(
            "'nperseg' must be >= 8 and above 'noverlap', got {nperseg} and {noverlap}"
        )));
    }
    if n < nperseg {
        return Err(FrfError::BadSetting(format!(
            "the record has {n} samples, fewer than one segment of {nperseg}"
        )));
    }
    crate::limits::within_budget(
        "MIMO cross-spectra",
        nperseg as u64,
        ((nperseg / 2 + 1) * (q + p) * (q + p) * 16) as u64,
    )
    .map_err(|e| FrfError::BadSetting(e.to_string()))?;
    let nb = nperseg / 2 + 1;
    let window: Vec<f64> = (0..nperseg)
        .map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / nperseg as f64).cos())
        .collect();
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(nperseg);
    let mut buf = fft.make_input_vec();
    let mut scratch = fft.make_scratch_vec();
    let mut gxx = vec![Complex64::default(); nb * q * q];
    let mut gxy = vec![Complex64::default(); nb * q * p];
    let mut gyy = vec![0.0; nb * p];
    let mut spectra: Vec<Vec<Complex64>> = vec![fft.make_output_vec(); q + p];
    let step = nperseg - noverlap;
    let mut averages = 0;
    let mut start = 0;
    while start + nperseg <= n {
        for (c, chan) in inputs.iter().chain(outputs).enumerate() {
            let seg = &chan[start..start + nperseg];
            let mean = seg.iter().sum::<f64>() / nperseg as f64;
            for ((b, v), w) in buf.iter_mut().zip(seg).zip(&window) {
                *b = (v - mean) * w;
            }
            fft.process_with_scratch(&mut buf, &mut spectra[c], &mut scratch)
                .map_err(|e| FrfError::BadSetting(e.to_string()))?;
        }
        for k in 0..nb {
            for j in 0..q {
                let xj = spectra[j][k].conj();
                for l in 0..q {
                    gxx[(k * q + j) * q + l] += xj * spectra[l][k];
                }
                for o in 0..p {
                    gxy[(k * q + j) * p + o] += xj * spectra[q + o][k];
                }
            }
            for o in 0..p {
                gyy[k * p + o] += spectra[q + o][k].norm_sqr();
            }
        }
        averages += 1;
        start += step;
    }
    let nan = Complex64::new(f64::NAN, f64::NAN);
    let mut h = vec![vec![vec![nan; nb]; q]; p];
    let mut multiple = vec![vec![f64::NAN; nb]; p];
    let mut ordinary = vec![vec![vec![f64::NAN; nb]; q]; p];
    let mut condition = vec![f64::INFINITY; nb];
    for k in 0..nb {
        let a = DMatrix::from_fn(q, q, |j, l| gxx[(k * q + j) * q + l]);
        let b = DMatrix::from_fn(q, p, |j, o| gxy[(k * q + j) * p + o]);
        let sv = a.clone().singular_values();
        let (smax, smin) = (sv.max(), sv.min());
        condition[k] = if smin > 0.0 {
            smax / smin
        } else {
            f64::INFINITY
        };
        for o in 0..p {
            for j in 0..q {
                let d = gxx[(k * q + j) * q + j].re * gyy[k * p + o];
                if d > 0.0 {
                    ordinary[o][j][k] = (b[(j, o)].norm_sqr() / d).clamp(0.0, 1.0);
                }
            }
        }
        if condition[k] > CONDITION_SINGULAR {
            continue;
        }
        let Some(ht) = a.lu().solve(&b) else {
            continue;
        };
        for o in 0..p {
            let mut explained = 0.0;
            for j in 0..q {
                h[o][j][k] = ht[(j, o)];
                explained += (ht[(j, o)] * b[(j, o)].conj()).re;
            }
            if gyy[k * p + o] > 0.0 {
                multiple[o][k] = (explained / gyy[k * p + o]).clamp(0.0, 1.0);
            }
        }
    }
    let mut warnings = Vec::new();
    if q > 1 {
        let mut c: Vec<f64> = condition.iter().skip(1).copied().collect();
        c.sort_by(f64::total_cmp);
        let median = c.get(c.len() / 2).copied().unwrap_or(f64::INFINITY);
        if median > CONDITION_WARNING {
            warnings.push(Warning::new(
                super::codes::MIMO_CORRELATED_INPUTS,
                format!(
                    "the {q} inputs are strongly correlated: the median condition number of \
                     their cross-spectral matrix G_xx is {median:.3e} (above {CONDITION_WARNING}); \
                     the FRFs cannot be separated reliably (drive the shakers with independent \
                     random signals)"
                ),
            ));
        }
    }
    Ok(MimoResult {
        frequency_hz: (0..nb).map(|k| k as f64 * fs / nperseg as f64).collect(),
        h,
        multiple_coherence: multiple,
        ordinary_coherence: ordinary,
        condition_number: condition,
        averages,
        nperseg,
        noverlap,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn noise(seed: u64, n: usize) -> Vec<f64> {
        let mut rng = crate::model::synth::Rng::new(seed);
        (0..n).map(|_| rng.normal()).collect()
    }

    /// Two FIR paths per output (a gain and a one-sample delay): H is known exactly.
    #[test]
    fn two_uncorrelated_inputs_give_the_analytic_matrix() {
        let (x1, x2) = (noise(1, 65536), noise(2, 65536));
        let fs = 1000.0;
        let y: Vec<f64> = (0..x1.len())
            .map(|i| 1.5 * x1[i] - if i > 0 { 0.75 * x2[i - 1] } else { 0.0 })
            .collect();
        let r = estimate_mimo(&[&x1, &x2], &[&y], fs, &MimoConfig::new(512)).unwrap();
        for k in [10, 100, 200] {
            let w = 2.0 * std::f64::consts::PI * r.frequency_hz[k] / fs;
            let h12 = -0.75 * Complex64::from_polar(1.0, -w);
            assert!((r.h[0][0][k] - 1.5).norm() < 0.02, "{}", r.h[0][0][k]);
            assert!((r.h[0][1][k] - h12).norm() < 0.02, "{}", r.h[0][1][k]);
            assert!(r.multiple_coherence[0][k] > 0.99);
            // Each input alone explains its share of the output power.
            let share = 1.5f64.powi(2) / (1.5f64.powi(2) + 0.75f64.powi(2));
            assert!((r.ordinary_coherence[0][0][k] - share).abs() < 0.1);
            assert!(r.condition_number[k] < 3.0);
        }
        assert!(r.warnings.is_empty());
    }

    #[test]
    fn fully_correlated_inputs_warn() {
        let x1 = noise(3, 16384);
        let x2: Vec<f64> = x1.iter().map(|v| 0.5 * v).collect();
        let y: Vec<f64> = x1.iter().map(|v| 2.0 * v).collect();
        let r = estimate_mimo(&[&x1, &x2], &[&y], 100.0, &MimoConfig::new(256)).unwrap();
        assert_eq!(r.warnings.len(), 1);
        assert_eq!(
            r.warnings[0].code,
            crate::frf::codes::MIMO_CORRELATED_INPUTS
        );
    }
}
