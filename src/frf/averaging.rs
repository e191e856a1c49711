//! H1, H2, coherence and random error from averaged auto and cross spectra, and the frame
//! accumulator for impact tests (one FFT per channel per hit, reused plan and buffers).
//!
//! With F the force spectrum and X a response spectrum of one frame, the sums over frames are
//! G_ff = sum |F|^2, G_xx = sum |X|^2 and G_fx = sum conj(F) X (first argument conjugated, as
//! scipy's csd), so H1 = G_fx / G_ff has the phase of X relative to F: a pure delay of d samples
//! gives -2 pi f d / fs. Common scale factors cancel in every ratio, so no density scaling is
//! applied to impact frames.

use std::sync::Arc;

use num_complex::{Complex32, Complex64};
use realfft::{RealFftPlanner, RealToComplex};

use crate::spectral::FftPlan;

/// H1, H2 and coherence of one output from averaged spectra.
#[derive(Debug, Clone, PartialEq)]
pub struct FrfEstimate {
    /// H1 = G_fx / G_ff per line.
    pub h1: Vec<Complex64>,
    /// H2 = G_xx / conj(G_fx) per line.
    pub h2: Vec<Complex64>,
    /// Ordinary coherence per line, 0..1.
    pub coherence: Vec<f64>,
}

/// H1 = G_fx / G_ff, H2 = G_xx / conj(G_fx), coherence = |G_fx|^2 / (G_ff G_xx), line by line.
/// Lines with no force (G_ff = 0) or no response give NaN, not a made-up number.
///
/// ```
/// use modalkit::frf::averaging::from_spectra;
/// use num_complex::Complex64;
/// // One frame with F = 2, X = 2j: H = j, coherence 1.
/// let e = from_spectra(&[4.0], &[4.0], &[Complex64::new(0.0, 4.0)]);
/// assert_eq!(e.h1[0], Complex64::new(0.0, 1.0));
/// assert_eq!(e.h2[0], Complex64::new(0.0, 1.0));
/// assert_eq!(e.coherence[0], 1.0);
/// ```
pub fn from_spectra(gff: &[f64], gxx: &[f64], gfx: &[Complex64]) -> FrfEstimate {
    let n = gff.len().min(gxx.len()).min(gfx.len());
    let nan = Complex64::new(f64::NAN, f64::NAN);
    let mut h1 = Vec::with_capacity(n);
    let mut h2 = Vec::with_capacity(n);
    let mut coherence = Vec::with_capacity(n);
    for ((ff, xx), fx) in gff.iter().zip(gxx).zip(gfx) {
        h1.push(if *ff > 0.0 { fx / ff } else { nan });
        let fx_norm = fx.norm_sqr();
        h2.push(if fx_norm > 0.0 { xx / fx.conj() } else { nan });
        coherence.push(if *ff > 0.0 && *xx > 0.0 {
            // Rounding can push a single-average coherence a hair above 1.
            (fx_norm / (ff * xx)).min(1.0)
        } else {
            f64::NAN
        });
    }
    FrfEstimate { h1, h2, coherence }
}

/// Normalized random error of |H1| for coherence g2 over n_d independent averages (Bendat and
/// Piersol, Random Data, eq. 9.73): e = sqrt(1 - g2) / (sqrt(g2) sqrt(2 n_d)). About 68 % of
/// estimates fall within |H| (1 +- e). `None` for a single average, where g2 = 1 says nothing.
///
/// ```
/// use modalkit::frf::averaging::random_error;
/// let e = random_error(&[0.5, 1.0], 8).unwrap();
/// assert!((e[0] - 0.25).abs() < 1e-12);
/// assert_eq!(e[1], 0.0);
/// assert!(random_error(&[1.0], 1).is_none());
/// ```
pub fn random_error(coherence: &[f64], n_d: usize) -> Option<Vec<f64>> {
    if n_d < 2 {
        return None;
    }
    let k = (2.0 * n_d as f64).sqrt();
    Some(
        coherence
            .iter()
            .map(|g2| {
                let g2 = g2.clamp(0.0, 1.0);
                (1.0 - g2).sqrt() / (g2.sqrt() * k)
            })
            .collect(),
    )
}

/// A forward real FFT plan for frames of `nfft` samples (at least 1).
pub fn plan(nfft: usize) -> Arc<dyn RealToComplex<f64>> {
    RealFftPlanner::<f64>::new().plan_fft_forward(nfft.max(1))
}

/// A spectrum line of either precision, widened to f64 where it is summed (the sums are
/// double whatever the FFT's precision).
trait Line: Copy + Default {
    fn wide(self) -> Complex64;
}

impl Line for Complex64 {
    #[inline]
    fn wide(self) -> Complex64 {
        self
    }
}

impl Line for Complex32 {
    #[inline]
    fn wide(self) -> Complex64 {
        Complex64::new(f64::from(self.re), f64::from(self.im))
    }
}

/// `g += weight |F|^2`, line by line.
fn add_power<T: Line>(g: &mut [f64], spec: &[T], weight: f64) {
    for (g, f) in g.iter_mut().zip(spec) {
        *g += weight * f.wide().norm_sqr();
    }
}

/// `gxx += weight |X|^2` and `gfx += weight conj(F) X`, line by line.
fn add_cross<T: Line>(
    gxx: &mut [f64],
    gfx: &mut [Complex64],
    force: &[T],
    resp: &[T],
    weight: f64,
) {
    for (((gx, gc), f), r) in gxx.iter_mut().zip(gfx.iter_mut()).zip(force).zip(resp) {
        let (f, r) = (f.wide(), r.wide());
        *gx += weight * r.norm_sqr();
        *gc += weight * (f.conj() * r);
    }
}

/// X/F at `bins`, appended to `probes`.
fn push_probes<T: Line>(probes: &mut Vec<Complex64>, force: &[T], resp: &[T], bins: &[usize]) {
    for &b in bins {
        let (f, r) = (
            force.get(b).copied().unwrap_or_default().wide(),
            resp.get(b).copied().unwrap_or_default().wide(),
        );
        probes.push(r / f);
    }
}

/// The FFT, its reused buffers and the latest force and response spectra, in one precision.
enum Transformer {
    F64 {
        fft: Arc<dyn RealToComplex<f64>>,
        scratch: Vec<Complex64>,
        force: Vec<Complex64>,
        resp: Vec<Complex64>,
    },
    F32 {
        fft: Arc<dyn RealToComplex<f32>>,
        input: Vec<f32>,
        scratch: Vec<Complex32>,
        force: Vec<Complex32>,
        resp: Vec<Complex32>,
    },
}

impl Transformer {
    fn new(plan: FftPlan) -> Transformer {
        match plan {
            FftPlan::F64(fft) => Transformer::F64 {
                scratch: fft.make_scratch_vec(),
                force: fft.make_output_vec(),
                resp: fft.make_output_vec(),
                fft,
            },
            FftPlan::F32(fft) => Transformer::F32 {
                input: fft.make_input_vec(),
                scratch: fft.make_scratch_vec(),
                force: fft.make_output_vec(),
                resp: fft.make_output_vec(),
                fft,
            },
        }
    }

    /// FFT of `input` (exactly nfft samples; overwritten in double precision) into the force
    /// or the response spectrum.
    fn run(&mut self, input: &mut [f64], to_force: bool) {
        // Lengths are fixed by construction, so the FFTs cannot fail.
        match self {
            Transformer::F64 {
                fft,
                scratch,
                force,
                resp,
            } => {
                let out = if to_force { force } else { resp };
                let _ = fft.process_with_scratch(input, out, scratch);
            }
            Transformer::F32 {
                fft,
                input: single,
                scratch,
                force,
                resp,
            } => {
                for (d, v) in single.iter_mut().zip(input.iter()) {
                    *d = *v as f32;
                }
                let out = if to_force { force } else { resp };
                let _ = fft.process_with_scratch(single, out, scratch);
            }
        }
    }
}

/// Accumulates G_ff, G_xx and G_fx over impact frames of one length.
pub struct FrameAccumulator {
    nfft: usize,
    fft: Transformer,
    input: Vec<f64>,
    /// G_ff per line: the frames' |F|^2 summed (unnormalized; H1, H2 and coherence are ratios).
    pub gff: Vec<f64>,
    /// G_xx per output and line, summed like `gff`.
    pub gxx: Vec<Vec<f64>>,
    /// G_fx per output and line, summed like `gff`.
    pub gfx: Vec<Vec<Complex64>>,
    /// Frames in the sums (added less removed).
    pub frames: usize,
}

impl FrameAccumulator {
    /// An accumulator for frames of `nfft` samples and `outputs` response channels.
    pub fn new(nfft: usize, outputs: usize) -> FrameAccumulator {
        FrameAccumulator::with_plan(plan(nfft), outputs)
    }

    /// An accumulator that shares an FFT plan made by [`plan`] (building a plan computes its
    /// twiddle factors, so accumulators working on the same frames share one).
    pub fn with_plan(fft: Arc<dyn RealToComplex<f64>>, outputs: usize) -> FrameAccumulator {
        FrameAccumulator::with_frame_plan(FftPlan::F64(fft), outputs)
    }

    /// An accumulator that shares a [`FftPlan`] of either precision.
    pub fn with_frame_plan(fft: FftPlan, outputs: usize) -> FrameAccumulator {
        let nfft = fft.nfft();
        let nbins = nfft / 2 + 1;
        FrameAccumulator {
            nfft,
            input: vec![0.0; nfft],
            fft: Transformer::new(fft),
            gff: vec![0.0; nbins],
            gxx: vec![vec![0.0; nbins]; outputs],
            gfx: vec![vec![Complex64::default(); nbins]; outputs],
            frames: 0,
        }
    }

    /// Number of frequency lines, nfft / 2 + 1.
    pub fn nbins(&self) -> usize {
        self.nfft / 2 + 1
    }

    /// FFT of `x` (zero-padded or cut to nfft) into the force or the response spectrum. A
    /// slice of exactly nfft samples is transformed in place (and overwritten), without a copy.
    fn transform(&mut self, x: &mut [f64], to_force: bool) {
        let input = if x.len() == self.nfft {
            x
        } else {
            let n = x.len().min(self.nfft);
            self.input[..n].copy_from_slice(&x[..n]);
            self.input[n..].fill(0.0);
            &mut self.input
        };
        self.fft.run(input, to_force);
    }

    /// |FFT|^2 of one signal (e.g. the force pulse alone, for its bandwidth).
    pub fn power_spectrum(&mut self, x: &[f64]) -> Vec<f64> {
        let n = x.len().min(self.nfft);
        self.input[..n].copy_from_slice(&x[..n]);
        self.input[n..].fill(0.0);
        self.fft.run(&mut self.input, true);
        match &self.fft {
            Transformer::F64 { force, .. } => force.iter().map(|c| c.norm_sqr()).collect(),
            Transformer::F32 { force, .. } => force.iter().map(|c| c.wide().norm_sqr()).collect(),
        }
    }

    /// Adds (`weight` = 1) or removes (`weight` = -1) one frame: the windowed force and the
    /// windowed responses (one per output). Returns this frame's X/F at `probe_bins` for each
    /// output (output-major), for the outlier check.
    pub fn add_frame(
        &mut self,
        force: &[f64],
        responses: &[&[f64]],
        weight: f64,
        probe_bins: &[usize],
    ) -> Vec<Complex64> {
        let mut buf = force.to_vec();
        self.add_force(&mut buf, weight);
        let mut probes = Vec::with_capacity(probe_bins.len() * responses.len());
        for (j, x) in responses.iter().enumerate() {
            buf.clear();
            buf.extend_from_slice(x);
            self.add_response(j, &mut buf, weight, probe_bins, &mut probes);
        }
        probes
    }

    /// The force half of [`FrameAccumulator::add_frame`]: transforms `force` (overwriting it
    /// when it holds nfft samples), adds `weight` |F|^2 to G_ff and counts the frame. Call
    /// [`FrameAccumulator::add_response`] for each output next, before the next force.
    pub fn add_force(&mut self, force: &mut [f64], weight: f64) {
        self.transform(force, true);
        match &self.fft {
            Transformer::F64 { force, .. } => add_power(&mut self.gff, force, weight),
            Transformer::F32 { force, .. } => add_power(&mut self.gff, force, weight),
        }
        if weight > 0.0 {
            self.frames += 1;
        } else {
            self.frames = self.frames.saturating_sub(1);
        }
    }

    /// Output `j` of the frame whose force [`FrameAccumulator::add_force`] took last:
    /// transforms `x` (overwriting it when it holds nfft samples), adds `weight` |X|^2 to G_xx
    /// and `weight` conj(F) X to G_fx, and appends X/F at `probe_bins` to `probes`.
    pub fn add_response(
        &mut self,
        j: usize,
        x: &mut [f64],
        weight: f64,
        probe_bins: &[usize],
        probes: &mut Vec<Complex64>,
    ) {
        self.transform(x, false);
        if let (Some(gxx), Some(gfx)) = (self.gxx.get_mut(j), self.gfx.get_mut(j)) {
            match &self.fft {
                Transformer::F64 { force, resp, .. } => add_cross(gxx, gfx, force, resp, weight),
                Transformer::F32 { force, resp, .. } => add_cross(gxx, gfx, force, resp, weight),
            }
        }
        match &self.fft {
            Transformer::F64 { force, resp, .. } => push_probes(probes, force, resp, probe_bins),
            Transformer::F32 { force, resp, .. } => push_probes(probes, force, resp, probe_bins),
        }
    }

    /// H1, H2 and coherence of every output from the sums so far.
    pub fn estimates(&self) -> Vec<FrfEstimate> {
        self.gxx
            .iter()
            .zip(&self.gfx)
            .map(|(gxx, gfx)| from_spectra(&self.gff, gxx, gfx))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delay_gives_negative_phase_slope() {
        let n = 256;
        let d = 3;
        let f: Vec<f64> = (0..n).map(|i| ((i * 7919) % 101) as f64 - 50.0).collect();
        let x: Vec<f64> = (0..n).map(|i| f[(i + n - d) % n]).collect();
        let mut acc = FrameAccumulator::new(n, 1);
        acc.add_frame(&f, &[&x], 1.0, &[]);
        let e = &acc.estimates()[0];
        for (m, h) in e.h1.iter().enumerate().skip(1).take(20) {
            let want = -2.0 * std::f64::consts::PI * (m * d) as f64 / n as f64;
            let diff = (h.arg() - want).rem_euclid(2.0 * std::f64::consts::PI);
            assert!(diff < 1e-9 || 2.0 * std::f64::consts::PI - diff < 1e-9);
            assert!((h.norm() - 1.0).abs() < 1e-9);
        }
    }

    #[test]
    fn removing_a_frame_undoes_it() {
        let mut acc = FrameAccumulator::new(8, 1);
        let a = [1.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let b = [0.5, -1.0, 3.0, 0.0, 1.0, 0.0, 0.0, 0.0];
        acc.add_frame(&a, &[&b], 1.0, &[]);
        let before = acc.gfx[0].clone();
        acc.add_frame(&b, &[&a], 1.0, &[]);
        acc.add_frame(&b, &[&a], -1.0, &[]);
        for (x, y) in acc.gfx[0].iter().zip(&before) {
            assert!((x - y).norm() < 1e-12);
        }
        assert_eq!(acc.frames, 1);
    }
}
