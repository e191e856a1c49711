//! Per-hit quality checks of an impact test: double hits, overload (clipping or the declared
//! range), weak hits, outlier FRFs, and the force spectrum's -10 dB bandwidth.

use num_complex::Complex64;

use super::segment::Pulse;
use crate::stats::median_in_place;

/// A second pulse counts as a double hit when it reaches this fraction of the main pulse's
/// peak (and the trigger level). Textbook Example 4.2 has 50 %; rebounds of a few per cent
/// already put notches into the force spectrum.
pub const DOUBLE_HIT_MIN_FRACTION: f64 = 0.05;

/// A channel is clipped when at least this many consecutive samples sit on its extreme value
/// (a flat top); a real peak is hit by one or two samples.
pub const CLIP_MIN_RUN: usize = 3;

/// Samples within this relative distance of the extreme value count as "at" it (converters
/// and float export round the rail by a few ulps).
pub const CLIP_TOLERANCE: f64 = 1e-9;

/// A signal at or beyond this fraction of the declared measurement range is overloaded.
pub const RANGE_FRACTION: f64 = 0.999;

/// A hit whose peak force is below this fraction of the median hit's is weak.
pub const WEAK_HIT_FRACTION: f64 = 0.25;

/// Weak-hit and outlier checks need at least this many hits to know what "the others" are.
pub const MIN_HITS_FOR_COMPARISON: usize = 3;

/// A hit's FRF is an outlier when its median relative deviation from the hits' median FRF
/// exceeds this multiple of the typical (median) hit's deviation ...
pub const OUTLIER_FACTOR: f64 = 4.0;

/// ... and is at least this large in absolute terms (30 % of |H|).
pub const OUTLIER_MIN_DEVIATION: f64 = 0.3;

/// The force spectrum's bandwidth is where it has fallen this many dB below its low-frequency
/// level (the usual criterion for the range a hammer tip excites).
pub const BANDWIDTH_DROP_DB: f64 = 10.0;

/// Lines at the bottom of the force spectrum averaged for its low-frequency reference level
/// (DC is left out: it holds any remaining offset).
pub const BANDWIDTH_REFERENCE_LINES: usize = 3;

/// Describes the clipping of `x`, if any: a flat top of [`CLIP_MIN_RUN`] samples at its
/// extreme, or a sample at [`RANGE_FRACTION`] of `declared_range` (absolute, in the channel's
/// unit).
///
/// ```
/// use modalkit::frf::quality::clipping;
/// assert!(clipping(&[0.0, 1.0, 3.0, 3.0, 3.0, 1.0], None).is_some());
/// assert!(clipping(&[0.0, 1.0, 3.0, 2.0, 1.0], None).is_none());
/// assert!(clipping(&[0.0, 9.995, 2.0], Some(10.0)).is_some());
/// ```
pub fn clipping(x: &[f64], declared_range: Option<f64>) -> Option<String> {
    clipping_with(x, Extremes::of(x), declared_range)
}

/// Largest and smallest sample of a signal (NaN samples ignored; -inf and +inf for an empty or
/// all-NaN signal), found in one pass that the compiler can vectorize.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extremes {
    /// Largest sample.
    pub max: f64,
    /// Smallest sample.
    pub min: f64,
}

/// Independent running extremes per lane, so the loop has no dependency chain between
/// neighbouring samples (the compiler turns it into vector max/min instructions).
const EXTREME_LANES: usize = 8;

impl Extremes {
    /// The extremes of `x`.
    pub fn of(x: &[f64]) -> Extremes {
        let mut lanes = LaneExtremes::new();
        let mut chunks = x.chunks_exact(EXTREME_LANES);
        for c in &mut chunks {
            lanes.push(c);
        }
        lanes.finish(chunks.remainder())
    }

    /// Copies `src - offset` into the start of `dst` (as many samples as both hold) and returns
    /// the extremes of `src` (the raw samples, before the offset), in the same single pass.
    pub fn copy_offset(src: &[f64], offset: f64, dst: &mut [f64]) -> Extremes {
        let n = src.len().min(dst.len());
        let (src_head, src_rest) = src.split_at(n);
        let dst = &mut dst[..n];
        let mut lanes = LaneExtremes::new();
        let mut s_chunks = src_head.chunks_exact(EXTREME_LANES);
        let mut d_chunks = dst.chunks_exact_mut(EXTREME_LANES);
        for (s, d) in (&mut s_chunks).zip(&mut d_chunks) {
            lanes.push(s);
            for (d, s) in d.iter_mut().zip(s) {
                *d = s - offset;
            }
        }
        for (d, s) in d_chunks
            .into_remainder()
            .iter_mut()
            .zip(s_chunks.remainder())
        {
            *d = s - offset;
        }
        let mut e = lanes.finish(s_chunks.remainder());
        // Samples that did not fit into `dst` still count for the extremes.
        if !src_rest.is_empty() {
            let r = Extremes::of(src_rest);
            e.max = max_ignoring_nan(e.max, r.max);
            e.min = min_ignoring_nan(e.min, r.min);
        }
        e
    }
}

/// `a` when `b` is not larger (NaN never is): the comparison the vector max instruction makes.
#[inline]
fn max_ignoring_nan(a: f64, b: f64) -> f64 {
    if b > a { b } else { a }
}

#[inline]
fn min_ignoring_nan(a: f64, b: f64) -> f64 {
    if b < a { b } else { a }
}

struct LaneExtremes {
    max: [f64; EXTREME_LANES],
    min: [f64; EXTREME_LANES],
}

impl LaneExtremes {
    fn new() -> LaneExtremes {
        LaneExtremes {
            max: [f64::NEG_INFINITY; EXTREME_LANES],
            min: [f64::INFINITY; EXTREME_LANES],
        }
    }

    #[inline]
    fn push(&mut self, chunk: &[f64]) {
        for ((hi, lo), s) in self.max.iter_mut().zip(self.min.iter_mut()).zip(chunk) {
            *hi = max_ignoring_nan(*hi, *s);
            *lo = min_ignoring_nan(*lo, *s);
        }
    }

    fn finish(self, rest: &[f64]) -> Extremes {
        let mut e = Extremes {
            max: self
                .max
                .iter()
                .copied()
                .fold(f64::NEG_INFINITY, max_ignoring_nan),
            min: self
                .min
                .iter()
                .copied()
                .fold(f64::INFINITY, min_ignoring_nan),
        };
        for s in rest {
            e.max = max_ignoring_nan(e.max, *s);
            e.min = min_ignoring_nan(e.min, *s);
        }
        e
    }
}

/// [`clipping`] with the extremes of `x` already known (e.g. from [`Extremes::copy_offset`]).
pub fn clipping_with(x: &[f64], extremes: Extremes, declared_range: Option<f64>) -> Option<String> {
    if let Some(range) = declared_range.filter(|r| *r > 0.0) {
        let level = RANGE_FRACTION * range;
        let n = x.iter().filter(|s| s.abs() >= level).count();
        if n > 0 {
            let peak = x.iter().fold(0.0f64, |a, s| a.max(s.abs()));
            return Some(format!(
                "{n} samples reach the declared range of {range} (peak {peak:.4})"
            ));
        }
    }
    for extreme in [extremes.max, extremes.min] {
        if !extreme.is_finite() || extreme == 0.0 {
            continue;
        }
        let tol = CLIP_TOLERANCE * extreme.abs();
        let at_extreme = |s: &f64| (s - extreme).abs() <= tol;
        // A real peak is reached by one or two samples: count first (a pass without branches),
        // and look for a run only when there are enough samples at the extreme to form one.
        if x.iter().filter(|s| at_extreme(s)).count() < CLIP_MIN_RUN {
            continue;
        }
        let mut run = 0;
        let mut longest = 0;
        for s in x {
            if at_extreme(s) {
                run += 1;
                longest = longest.max(run);
            } else {
                run = 0;
            }
        }
        if longest >= CLIP_MIN_RUN {
            return Some(format!(
                "flat top: {longest} consecutive samples at {extreme:.6} (clipped)"
            ));
        }
    }
    None
}

/// Describes a double hit: the largest extra pulse that reaches [`DOUBLE_HIT_MIN_FRACTION`]
/// of the main pulse. `fs` converts samples to seconds in the message.
pub fn double_hit(main: &Pulse, extra: &[Pulse], fs: f64) -> Option<String> {
    let second = extra
        .iter()
        .filter(|p| p.peak >= DOUBLE_HIT_MIN_FRACTION * main.peak)
        .max_by(|a, b| a.peak.total_cmp(&b.peak))?;
    let dt = (second.peak_index as f64 - main.peak_index as f64) / fs;
    let (what, when) = if dt >= 0.0 {
        ("first", "after")
    } else {
        ("largest", "before")
    };
    Some(format!(
        "a second pulse of {:.4} ({:.0} % of the {what}) {:.4} s {when} it",
        second.peak,
        100.0 * second.peak / main.peak,
        dt.abs()
    ))
}

/// The frequency where the force power spectrum `power` (lines 0, df, 2 df, ...) has first
/// fallen [`BANDWIDTH_DROP_DB`] below its low-frequency level, interpolated in dB between lines.
/// The last line's frequency when it never falls that far.
///
/// ```
/// use modalkit::frf::quality::bandwidth_hz;
/// // |F|^2 = 1 / (1 + (f/100)^2): -10 dB at f = 300.
/// let df = 1.0;
/// let p: Vec<f64> = (0..1000).map(|m| 1.0 / (1.0 + (m as f64 / 100.0).powi(2))).collect();
/// assert!((bandwidth_hz(&p, df) - 300.0).abs() < 1.0);
/// ```
pub fn bandwidth_hz(power: &[f64], df: f64) -> f64 {
    let refs: Vec<f64> = power
        .iter()
        .skip(1)
        .take(BANDWIDTH_REFERENCE_LINES)
        .copied()
        .collect();
    let last = power.len().saturating_sub(1) as f64 * df;
    if refs.is_empty() {
        return last;
    }
    let reference = refs.iter().sum::<f64>() / refs.len() as f64;
    let level = reference * 10f64.powf(-BANDWIDTH_DROP_DB / 10.0);
    for (m, pair) in power.windows(2).enumerate().skip(1) {
        let (a, b) = (pair[0], pair[1]);
        if b <= level {
            // Interpolate in dB between lines m and m + 1.
            let (la, lb, ll) = (
                10.0 * a.max(f64::MIN_POSITIVE).log10(),
                10.0 * b.max(f64::MIN_POSITIVE).log10(),
                10.0 * level.log10(),
            );
            let t = if la > lb {
                ((la - ll) / (la - lb)).clamp(0.0, 1.0)
            } else {
                1.0
            };
            return (m as f64 + t) * df;
        }
    }
    last
}

/// Indices (into `peaks`) of weak hits: peak below [`WEAK_HIT_FRACTION`] of the median peak.
/// Needs [`MIN_HITS_FOR_COMPARISON`] hits.
pub fn weak_hits(peaks: &[f64]) -> Vec<usize> {
    if peaks.len() < MIN_HITS_FOR_COMPARISON {
        return Vec::new();
    }
    let median = median_in_place(&mut peaks.to_vec()).unwrap_or(0.0);
    peaks
        .iter()
        .enumerate()
        .filter(|(_, p)| **p < WEAK_HIT_FRACTION * median)
        .map(|(i, _)| i)
        .collect()
}

/// Indices of hits whose FRF (sampled at the same lines for every hit) deviates from the
/// hits' median FRF much more than the others do; with each its median relative deviation.
pub fn outlier_hits(probes: &[Vec<Complex64>]) -> Vec<(usize, f64)> {
    if probes.len() < MIN_HITS_FOR_COMPARISON {
        return Vec::new();
    }
    let lines = probes.iter().map(Vec::len).min().unwrap_or(0);
    if lines == 0 {
        return Vec::new();
    }
    // Median FRF, component by component (robust to the outlier itself).
    let reference: Vec<Complex64> = (0..lines)
        .map(|b| {
            let mut re: Vec<f64> = probes
                .iter()
                .filter_map(|p| p.get(b))
                .map(|c| c.re)
                .collect();
            let mut im: Vec<f64> = probes
                .iter()
                .filter_map(|p| p.get(b))
                .map(|c| c.im)
                .collect();
            Complex64::new(
                median_in_place(&mut re).unwrap_or(0.0),
                median_in_place(&mut im).unwrap_or(0.0),
            )
        })
        .collect();
    let deviation: Vec<f64> = probes
        .iter()
        .map(|p| {
            let mut d: Vec<f64> = p
                .iter()
                .zip(&reference)
                .filter(|(_, r)| r.norm() > 0.0 && r.is_finite())
                .map(|(h, r)| {
                    let e = (h - r).norm() / r.norm();
                    if e.is_finite() { e } else { f64::MAX }
                })
                .collect();
            median_in_place(&mut d).unwrap_or(0.0)
        })
        .collect();
    let typical = median_in_place(&mut deviation.clone()).unwrap_or(0.0);
    deviation
        .iter()
        .enumerate()
        .filter(|(_, d)| **d > OUTLIER_MIN_DEVIATION && **d > OUTLIER_FACTOR * typical)
        .map(|(i, d)| (i, *d))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weak_and_outlier_hits_are_found() {
        assert_eq!(weak_hits(&[10.0, 11.0, 2.0, 9.0]), vec![2]);
        assert!(weak_hits(&[10.0, 1.0]).is_empty());
        let good = vec![Complex64::new(1.0, 1.0); 16];
        let mut near = good.clone();
        near[3] *= 1.05;
        let bad = vec![Complex64::new(-1.0, 2.0); 16];
        let out = outlier_hits(&[good.clone(), near, bad, good]);
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].0, 2);
    }

    #[test]
    fn extremes_match_a_plain_fold_and_ignore_nan() {
        let x: Vec<f64> = (0..1003)
            .map(|i| ((i * 7919) % 211) as f64 - 100.0 + if i == 500 { 0.5 } else { 0.0 })
            .collect();
        let e = Extremes::of(&x);
        assert_eq!(e.max, x.iter().copied().fold(f64::NEG_INFINITY, f64::max));
        assert_eq!(e.min, x.iter().copied().fold(f64::INFINITY, f64::min));
        let mut dst = vec![0.0; 1000];
        let c = Extremes::copy_offset(&x, 2.0, &mut dst);
        assert_eq!(c, e);
        assert!(dst.iter().zip(&x).all(|(d, s)| *d == s - 2.0));
        let e = Extremes::of(&[f64::NAN, 1.0, f64::NAN, -2.0]);
        assert_eq!((e.max, e.min), (1.0, -2.0));
        assert_eq!(Extremes::of(&[]).max, f64::NEG_INFINITY);
    }

    #[test]
    fn flat_tops_need_a_run_not_just_a_count() {
        // Three samples at the maximum, but never three in a row: not clipped.
        assert!(clipping(&[3.0, 1.0, 3.0, 1.0, 3.0, 1.0, 3.0, 3.0], None).is_none());
        let msg = clipping(&[0.0, -2.0, -2.0, -2.0, 1.0], None).unwrap();
        assert!(msg.contains("3 consecutive"), "{msg}");
    }

    #[test]
    fn double_hit_names_the_second_pulse() {
        let p = |i: usize, peak: f64| Pulse {
            start: i,
            peak_index: i,
            end: i + 1,
            peak,
        };
        let msg = double_hit(&p(0, 0.2), &[p(100, 0.1)], 1000.0).unwrap();
        assert!(msg.contains("50 %") && msg.contains("0.1000 s"), "{msg}");
        assert!(double_hit(&p(0, 1.0), &[p(100, 0.01)], 1000.0).is_none());
    }
}
