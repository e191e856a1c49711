//! Detrending: none, constant (mean) or linear (least-squares line), as scipy.signal.detrend.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// What is removed from a segment (or a whole record) before it is windowed.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Detrend {
    /// Leave the samples as they are.
    None,
    /// Subtract the mean (scipy's default for Welch).
    #[default]
    Constant,
    /// Subtract the least-squares straight line a + b*n.
    Linear,
}

impl Detrend {
    /// The name used in settings and on the command line: `none`, `constant`, `linear`.
    pub fn name(self) -> &'static str {
        match self {
            Detrend::None => "none",
            Detrend::Constant => "constant",
            Detrend::Linear => "linear",
        }
    }
}

impl fmt::Display for Detrend {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Detrend {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "none" | "false" => Ok(Detrend::None),
            "constant" | "mean" => Ok(Detrend::Constant),
            "linear" => Ok(Detrend::Linear),
            other => Err(format!(
                "unknown detrend '{other}'; use constant, linear or none"
            )),
        }
    }
}

/// Independent partial sums in [`sum`]: breaks the floating-point add dependency chain so the
/// loop vectorizes (8 f64 lanes = one AVX-512 register, two AVX2 registers).
const SUM_LANES: usize = 8;

/// Sum of `x` with [`SUM_LANES`] partial sums (faster than a sequential sum and at least as
/// accurate); the order is fixed, so the result depends only on `x`.
#[inline(always)]
pub(crate) fn sum(x: &[f64]) -> f64 {
    let mut acc = [0.0f64; SUM_LANES];
    // Whole arrays, not slices: no length check, so each lane is one vector lane.
    let (chunks, rest) = x.as_chunks::<SUM_LANES>();
    for c in chunks {
        for (a, v) in acc.iter_mut().zip(c) {
            *a += v;
        }
    }
    let mut total =
        ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
    for v in rest {
        total += v;
    }
    total
}

/// sum over n of (n - centre) (x[n] - mean), with the same lane structure as [`sum`]
/// (subtracting the mean first keeps a large offset from cancelling the slope's digits).
#[inline(always)]
fn moment(x: &[f64], centre: f64, mean: f64) -> f64 {
    let mut acc = [0.0f64; SUM_LANES];
    let chunks = x.chunks_exact(SUM_LANES);
    let rest_start = x.len() - chunks.remainder().len();
    for (k, c) in chunks.enumerate() {
        let base = (k * SUM_LANES) as f64 - centre;
        for (j, (a, v)) in acc.iter_mut().zip(c).enumerate() {
            *a += (base + j as f64) * (v - mean);
        }
    }
    let mut total =
        ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
    for (i, v) in x.iter().enumerate().skip(rest_start) {
        total += (i as f64 - centre) * (v - mean);
    }
    total
}

/// Mean and least-squares slope (per sample) of `x` about its centre index (N-1)/2.
///
/// Fitting about the centre keeps the normal equations well conditioned for long segments.
#[inline(always)]
pub(crate) fn line_fit(x: &[f64]) -> (f64, f64) {
    let n = x.len();
    if n == 0 {
        return (0.0, 0.0);
    }
    let mean = sum(x) / n as f64;
    if n < 2 {
        return (mean, 0.0);
    }
    let centre = (n as f64 - 1.0) / 2.0;
    let sxy = moment(x, centre, mean);
    // sum over n of (n - centre)^2 = N (N^2 - 1) / 12
    let nf = n as f64;
    let sxx = nf * (nf * nf - 1.0) / 12.0;
    (mean, sxy / sxx)
}

/// Removes the trend from `x` in place.
///
/// ```
/// use modalkit::prep::{Detrend, detrend_in_place};
/// let mut x = vec![1.0, 3.0, 5.0, 7.0];
/// detrend_in_place(&mut x, Detrend::Linear);
/// assert!(x.iter().all(|v| v.abs() < 1e-12));
/// ```
pub fn detrend_in_place(x: &mut [f64], kind: Detrend) {
    match kind {
        Detrend::None => {}
        Detrend::Constant => {
            if x.is_empty() {
                return;
            }
            let mean = sum(x) / x.len() as f64;
            x.iter_mut().for_each(|v| *v -= mean);
        }
        Detrend::Linear => {
            let (mean, slope) = line_fit(x);
            let centre = (x.len() as f64 - 1.0) / 2.0;
            for (i, v) in x.iter_mut().enumerate() {
                *v -= mean + slope * (i as f64 - centre);
            }
        }
    }
}

/// Returns a detrended copy of `x`.
///
/// ```
/// use modalkit::prep::{Detrend, detrend};
/// assert_eq!(detrend(&[1.0, 2.0, 3.0], Detrend::Constant), vec![-1.0, 0.0, 1.0]);
/// assert_eq!(detrend(&[1.0, 2.0], Detrend::None), vec![1.0, 2.0]);
/// ```
pub fn detrend(x: &[f64], kind: Detrend) -> Vec<f64> {
    let mut out = x.to_vec();
    detrend_in_place(&mut out, kind);
    out
}

/// A sample type the Welch transform's input may be stored in: the detrend and window are
/// computed in double precision and the product is rounded once into it.
pub(crate) trait FftSample: Copy {
    fn from_f64(v: f64) -> Self;
}

impl FftSample for f64 {
    #[inline(always)]
    fn from_f64(v: f64) -> Self {
        v
    }
}

impl FftSample for f32 {
    #[inline(always)]
    fn from_f64(v: f64) -> Self {
        v as f32
    }
}

/// Detrends `x` and multiplies by `w` into `out[..x.len()]` in one pass (the Welch hot loop),
/// in double precision; each product is then stored as `T` (for `f64`, unchanged).
///
/// On x86-64 with AVX2 (checked once at run time; the crate is built for baseline x86-64,
/// SSE2) the same code runs compiled for AVX2: the element-wise steps are as exact in wider
/// registers, FMA stays off and the mean's partial sums keep their order, so the output has
/// the same bits either way (tested).
pub(crate) fn detrend_window_into<T: FftSample>(
    x: &[f64],
    kind: Detrend,
    w: &[f64],
    out: &mut [T],
) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just above.
        unsafe { detrend_window_avx2(x, kind, w, out) };
        return;
    }
    detrend_window_portable(x, kind, w, out);
}

/// [`detrend_window_portable`] compiled with AVX2 enabled (the caller checks the CPU has it).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn detrend_window_avx2<T: FftSample>(x: &[f64], kind: Detrend, w: &[f64], out: &mut [T]) {
    detrend_window_portable(x, kind, w, out);
}

/// The detrend-and-window pass itself, inlined into each of the two builds above.
#[inline(always)]
fn detrend_window_portable<T: FftSample>(x: &[f64], kind: Detrend, w: &[f64], out: &mut [T]) {
    match kind {
        Detrend::None => {
            for ((o, &v), &wi) in out.iter_mut().zip(x).zip(w) {
                *o = T::from_f64(v * wi);
            }
        }
        Detrend::Constant => {
            let mean = if x.is_empty() {
                0.0
            } else {
                sum(x) / x.len() as f64
            };
            for ((o, &v), &wi) in out.iter_mut().zip(x).zip(w) {
                *o = T::from_f64((v - mean) * wi);
            }
        }
        Detrend::Linear => {
            let (mean, slope) = line_fit(x);
            let centre = (x.len() as f64 - 1.0) / 2.0;
            for (i, ((o, &v), &wi)) in out.iter_mut().zip(x).zip(w).enumerate() {
                *o = T::from_f64((v - (mean + slope * (i as f64 - centre))) * wi);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_removes_line_and_keeps_residual_orthogonal() {
        let x: Vec<f64> = (0..101)
            .map(|i| 2.0 + 0.5 * i as f64 + (i as f64 * 0.7).sin())
            .collect();
        let r = detrend(&x, Detrend::Linear);
        let mean: f64 = r.iter().sum::<f64>() / r.len() as f64;
        let tilt: f64 = r.iter().enumerate().map(|(i, v)| i as f64 * v).sum();
        assert!(mean.abs() < 1e-12);
        assert!(tilt.abs() < 1e-9);
    }

    #[test]
    fn short_inputs_do_not_panic() {
        assert!(detrend(&[], Detrend::Linear).is_empty());
        assert_eq!(detrend(&[4.0], Detrend::Linear), vec![0.0]);
        assert_eq!("MEAN".parse::<Detrend>().unwrap(), Detrend::Constant);
        assert!("quadratic".parse::<Detrend>().is_err());
    }

    /// The AVX2 build of the detrend-and-window pass gives the same bits as the portable one
    /// (f64 and f32 output, every detrend, lengths that leave a remainder after the 8 lanes).
    #[test]
    fn avx2_detrend_window_has_the_portable_bits() {
        #[cfg(target_arch = "x86_64")]
        {
            if !std::arch::is_x86_feature_detected!("avx2") {
                return;
            }
            let mut state = 0x9e37_79b9_7f4a_7c15u64;
            for n in [1usize, 7, 64, 1001, 4096] {
                let x: Vec<f64> = (0..n)
                    .map(|i| {
                        state ^= state << 13;
                        state ^= state >> 7;
                        state ^= state << 17;
                        1e3 + 0.01 * i as f64 + (state >> 11) as f64 / (1u64 << 53) as f64
                    })
                    .collect();
                let w: Vec<f64> = (0..n).map(|i| (0.37 * i as f64).sin().abs()).collect();
                for kind in [Detrend::None, Detrend::Constant, Detrend::Linear] {
                    let (mut p64, mut v64) = (vec![0.0f64; n], vec![0.0f64; n]);
                    detrend_window_portable(&x, kind, &w, &mut p64);
                    // SAFETY: AVX2 is present (checked above).
                    unsafe { detrend_window_avx2(&x, kind, &w, &mut v64) };
                    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(&p64), bits(&v64), "f64, n {n}, {kind}");
                    let (mut p32, mut v32) = (vec![0.0f32; n], vec![0.0f32; n]);
                    detrend_window_portable(&x, kind, &w, &mut p32);
                    // SAFETY: as above.
                    unsafe { detrend_window_avx2(&x, kind, &w, &mut v32) };
                    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(&p32), bits(&v32), "f32, n {n}, {kind}");
                }
            }
        }
    }
}
