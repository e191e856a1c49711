//! Welch's method: the streaming analyzer and the whole-slice welch / csd / coherence.

use std::sync::Arc;

use num_complex::{Complex32, Complex64};
use realfft::RealToComplex;
use serde::Serialize;

use super::{
    Average, FftPlan, Precision, Scaling, SpectralError, auto_unit, cross_unit, median_bias,
};
use crate::Warning;
use crate::prep::detrend_window_into;
use crate::prep::{Detrend, Window, WindowKind};

/// Parameters of a Welch estimate, named as in scipy.signal.welch.
///
/// ```
/// use modalkit::spectral::WelchConfig;
/// let cfg = WelchConfig::new(1024);
/// assert_eq!(cfg.resolved_noverlap(), 512);
/// assert_eq!(cfg.resolved_nfft(), 1024);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct WelchConfig {
    /// Segment length L in samples.
    pub nperseg: usize,
    /// Overlap O in samples; `None` is nperseg / 2 (scipy's default).
    pub noverlap: Option<usize>,
    /// FFT length M >= nperseg (zero padding); `None` is nperseg.
    pub nfft: Option<usize>,
    /// Window applied to each segment (default Hann).
    pub window: WindowKind,
    /// Symmetric instead of periodic window (scipy `sym=True`); periodic is the default.
    pub symmetric: bool,
    /// Per-segment detrend (default: mean removed).
    pub detrend: Detrend,
    /// Density (unit^2/Hz) or spectrum (unit^2).
    pub scaling: Scaling,
    /// One-sided spectrum of a real signal (bins 0..=M/2, doubled except DC and Nyquist);
    /// `false` gives all M bins in numpy.fft order (negative frequencies last).
    pub onesided: bool,
    /// How the segment spectra are averaged: mean (Welch) or median.
    pub average: Average,
}

impl WelchConfig {
    /// Hann (periodic), 50% overlap, nfft = nperseg, mean removed, density, one-sided, mean.
    pub fn new(nperseg: usize) -> Self {
        WelchConfig {
            nperseg,
            noverlap: None,
            nfft: None,
            window: WindowKind::Hann,
            symmetric: false,
            detrend: Detrend::Constant,
            scaling: Scaling::Density,
            onesided: true,
            average: Average::Mean,
        }
    }

    /// The overlap used, samples: `noverlap`, or nperseg / 2.
    pub fn resolved_noverlap(&self) -> usize {
        self.noverlap.unwrap_or(self.nperseg / 2)
    }

    /// The FFT length used: `nfft`, or nperseg.
    pub fn resolved_nfft(&self) -> usize {
        self.nfft.unwrap_or(self.nperseg)
    }

    fn validate(&self) -> Result<(), SpectralError> {
        if self.nperseg == 0 {
            return Err(SpectralError::ZeroNperseg);
        }
        let noverlap = self.resolved_noverlap();
        if noverlap >= self.nperseg {
            return Err(SpectralError::NoverlapTooLarge {
                noverlap,
                nperseg: self.nperseg,
            });
        }
        let nfft = self.resolved_nfft();
        if nfft < self.nperseg {
            return Err(SpectralError::NfftTooSmall {
                nfft,
                nperseg: self.nperseg,
            });
        }
        Ok(())
    }

    /// The same config with nperseg capped at `n` samples (as scipy does, with a warning) and
    /// an explicit noverlap / nfft left as given.
    fn capped(&self, n: usize) -> (WelchConfig, Option<Warning>) {
        if n >= self.nperseg || n == 0 {
            return (self.clone(), None);
        }
        let mut c = self.clone();
        c.nperseg = n;
        let w = super::nperseg_reduced(self.nperseg, n);
        (c, Some(w))
    }
}

/// Every parameter a spectrum was computed with (the `settings` of JSON output).
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct SpectralSettings {
    /// Window name (`hann`, `flattop`, ...).
    pub window: String,
    /// Symmetric (true) or periodic (false, the default) window.
    pub symmetric: bool,
    /// Segment length L, samples.
    pub nperseg: usize,
    /// Overlap between segments, samples.
    pub noverlap: usize,
    /// FFT length M, samples (>= nperseg: zero padding).
    pub nfft: usize,
    /// What is removed from each segment before windowing.
    pub detrend: Detrend,
    /// Density (unit^2/Hz) or spectrum (unit^2).
    pub scaling: Scaling,
    /// One-sided spectrum (bins 0..=M/2).
    pub onesided: bool,
    /// Mean or median of the segment spectra.
    pub average: Average,
    /// Number of segments averaged (K).
    pub averages: usize,
    /// Sample rate fs, Hz.
    pub sample_rate_hz: f64,
    /// Line spacing fs / nfft.
    pub df_hz: f64,
    /// Equivalent noise bandwidth fs sum(w^2) / (sum w)^2.
    pub enbw_hz: f64,
    /// ENBW in bins of fs / nperseg: nperseg sum(w^2) / (sum w)^2.
    pub enbw_bins: f64,
    /// Coherent gain sum(w) / nperseg.
    pub coherent_gain: f64,
}

/// A power spectral density (or power spectrum) of one channel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Psd {
    /// Frequency of each line, Hz.
    pub frequency_hz: Vec<f64>,
    /// The spectrum at each line, in `unit`.
    pub values: Vec<f64>,
    /// e.g. `g^2/Hz` (density) or `g^2` (spectrum).
    pub unit: String,
    /// The settings it was computed with.
    pub settings: SpectralSettings,
    /// What may make it misleading (one average, a short record, ...).
    pub warnings: Vec<Warning>,
}

/// A cross spectral density P_xy = <conj(X) Y> of two channels.
#[derive(Debug, Clone, PartialEq)]
pub struct Csd {
    /// Frequency of each line, Hz.
    pub frequency_hz: Vec<f64>,
    /// The complex cross spectrum at each line, in `unit`.
    pub values: Vec<Complex64>,
    /// e.g. `N g/Hz` (density) or `N g` (spectrum).
    pub unit: String,
    /// The settings it was computed with.
    pub settings: SpectralSettings,
    /// What may make it misleading.
    pub warnings: Vec<Warning>,
}

/// Magnitude-squared coherence |P_xy|^2 / (P_xx P_yy), between 0 and 1. With one average it
/// is identically 1 and carries no information (see `warnings`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Coherence {
    /// Frequency of each line, Hz.
    pub frequency_hz: Vec<f64>,
    /// gamma^2 at each line, 0..=1.
    pub values: Vec<f64>,
    /// Always `1` (dimensionless).
    pub unit: String,
    /// The settings it was computed with.
    pub settings: SpectralSettings,
    /// What may make it misleading (one average gives 1 everywhere).
    pub warnings: Vec<Warning>,
}

/// All auto spectra of a set of channels and the cross spectra of chosen pairs, from one pass.
#[derive(Debug, Clone, PartialEq)]
pub struct CrossSpectra {
    /// Frequency of each line, Hz.
    pub frequency_hz: Vec<f64>,
    /// One auto spectrum per channel.
    pub auto: Vec<Vec<f64>>,
    /// The (i, j) pairs of `cross`, P_ij = <conj(X_i) X_j>.
    pub pairs: Vec<(usize, usize)>,
    /// The cross spectrum of each pair in `pairs`, in the same order.
    pub cross: Vec<Vec<Complex64>>,
    /// Channel units (empty where unknown).
    pub units: Vec<String>,
    /// The settings they were computed with.
    pub settings: SpectralSettings,
    /// What may make them misleading.
    pub warnings: Vec<Warning>,
}

impl CrossSpectra {
    /// The auto spectrum of channel `i`.
    pub fn psd(&self, i: usize) -> Option<Psd> {
        let values = self.auto.get(i)?.clone();
        Some(Psd {
            frequency_hz: self.frequency_hz.clone(),
            values,
            unit: auto_unit(self.unit(i), self.settings.scaling),
            settings: self.settings.clone(),
            warnings: self.warnings.clone(),
        })
    }

    /// The cross spectrum P_ij (conj of channel i times channel j); (j, i) of a computed pair
    /// is its conjugate, (i, i) is the auto spectrum.
    pub fn csd(&self, i: usize, j: usize) -> Option<Csd> {
        let values = self.cross_values(i, j)?;
        Some(Csd {
            frequency_hz: self.frequency_hz.clone(),
            values,
            unit: cross_unit(self.unit(i), self.unit(j), self.settings.scaling),
            settings: self.settings.clone(),
            warnings: self.warnings.clone(),
        })
    }

    /// Coherence between channels i and j.
    pub fn coherence(&self, i: usize, j: usize) -> Option<Coherence> {
        let pxy = self.cross_values(i, j)?;
        let (pxx, pyy) = (self.auto.get(i)?, self.auto.get(j)?);
        let values = pxy
            .iter()
            .zip(pxx)
            .zip(pyy)
            .map(|((p, a), b)| p.norm_sqr() / a / b)
            .collect();
        let mut warnings = self.warnings.clone();
        if self.settings.averages == 1 {
            warnings.push(super::coherence_one_average("segment"));
        }
        Some(Coherence {
            frequency_hz: self.frequency_hz.clone(),
            values,
            unit: "1".into(),
            settings: self.settings.clone(),
            warnings,
        })
    }

    fn unit(&self, i: usize) -> &str {
        self.units.get(i).map_or("", |s| s.as_str())
    }

    fn cross_values(&self, i: usize, j: usize) -> Option<Vec<Complex64>> {
        if i == j {
            return Some(
                self.auto
                    .get(i)?
                    .iter()
                    .map(|&v| Complex64::new(v, 0.0))
                    .collect(),
            );
        }
        if let Some(p) = self.pairs.iter().position(|&q| q == (i, j)) {
            return self.cross.get(p).cloned();
        }
        let p = self.pairs.iter().position(|&q| q == (j, i))?;
        Some(self.cross.get(p)?.iter().map(|v| v.conj()).collect())
    }
}

/// Streaming Welch estimator for one or more channels: owns the FFT plan, window and scratch
/// buffers; [`push`](Self::push) blocks of any size, then [`finish`](Self::finish). Memory is
/// proportional to nperseg times the number of channels (mean averaging), and the result is
/// bit-identical for any way the record is cut into blocks.
///
/// ```
/// use modalkit::spectral::{WelchAnalyzer, WelchConfig, welch};
/// let x: Vec<f64> = (0..4000).map(|n| (0.3 * n as f64).sin()).collect();
/// let cfg = WelchConfig::new(256);
/// let mut a = WelchAnalyzer::new(1000.0, 1, &cfg).unwrap();
/// for block in x.chunks(333) {
///     a.push(block).unwrap();
/// }
/// let streamed = a.finish().unwrap().psd(0).unwrap();
/// assert_eq!(streamed.values, welch(&x, 1000.0, &cfg).unwrap().values);
/// ```
pub struct WelchAnalyzer {
    fs: f64,
    cfg: WelchConfig,
    noverlap: usize,
    nfft: usize,
    nbins: usize,
    window: Window,
    /// The FFT plan (of the precision in use), shared by the threads.
    plan: FftPlan,
    /// The calling thread's transform and the segment it is accumulating.
    own: Worker,
    /// Extra threads' transforms and chunk buffers (see [`with_threads`](Self::with_threads)).
    helpers: Vec<Helper>,
    /// Segments per chunk handed to a thread (threaded analyzers only).
    batch: usize,
    /// The samples of the next segment that has not all arrived yet (fewer than nperseg per
    /// channel, starting where that segment starts): the only samples copied.
    pending: Vec<Vec<f64>>,
    sums: Sums,
    samples: u64,
    units: Vec<String>,
    warnings: Vec<Warning>,
}

/// Detrend, window, zero padding and FFT of one segment: the FFT plan and its buffers (one per
/// thread; the plan itself is shared). Allocated once; nothing is allocated per segment.
enum Transform {
    F64 {
        fft: Arc<dyn RealToComplex<f64>>,
        fft_in: Vec<f64>,
        /// The spectrum when the caller does not keep it (auto spectra only).
        spectrum: Vec<Complex64>,
        scratch: Vec<Complex64>,
    },
    /// Single-precision transform: the detrended, windowed segment is rounded once to `f32`,
    /// transformed, and |X|^2 formed in `f64` straight from the `f32` spectrum.
    F32 {
        fft: Arc<dyn RealToComplex<f32>>,
        fft_in: Vec<f32>,
        spectrum: Vec<Complex32>,
        scratch: Vec<Complex32>,
    },
}

impl Transform {
    fn new(plan: &FftPlan) -> Self {
        match plan {
            FftPlan::F64(fft) => Transform::F64 {
                fft: Arc::clone(fft),
                fft_in: vec![0.0; fft.len()],
                spectrum: fft.make_output_vec(),
                scratch: fft.make_scratch_vec(),
            },
            FftPlan::F32(fft) => Transform::F32 {
                fft: Arc::clone(fft),
                fft_in: vec![0.0; fft.len()],
                spectrum: fft.make_output_vec(),
                scratch: fft.make_scratch_vec(),
            },
        }
    }

    /// Transforms `seg` into its power |X|^2 (`power`) and, when `keep` is not empty, its
    /// spectrum (for cross spectra). The power is `Complex64::norm_sqr` of the (widened)
    /// spectrum, whichever thread forms it, so the sums do not depend on where it was formed.
    fn run(
        &mut self,
        seg: &[f64],
        detrend: Detrend,
        window: &[f64],
        power: &mut [f64],
        keep: &mut [Complex64],
    ) -> Result<(), SpectralError> {
        let n = seg.len().min(window.len());
        match self {
            Transform::F64 {
                fft,
                fft_in,
                spectrum,
                scratch,
            } => {
                let (head, tail) = fft_in.split_at_mut(n);
                detrend_window_into(seg, detrend, window, head);
                // realfft uses its input as scratch: the zero padding must be restored each time.
                tail.fill(0.0);
                let out = if keep.is_empty() {
                    &mut spectrum[..]
                } else {
                    &mut keep[..]
                };
                fft.process_with_scratch(fft_in, out, scratch)
                    .map_err(|e| SpectralError::Fft(e.to_string()))?;
                for (p, x) in power.iter_mut().zip(out.iter()) {
                    *p = x.norm_sqr();
                }
                Ok(())
            }
            Transform::F32 {
                fft,
                fft_in,
                spectrum,
                scratch,
            } => {
                let (head, tail) = fft_in.split_at_mut(n);
                detrend_window_into(seg, detrend, window, head);
                tail.fill(0.0);
                fft.process_with_scratch(fft_in, spectrum, scratch)
                    .map_err(|e| SpectralError::Fft(e.to_string()))?;
                for (p, c) in power.iter_mut().zip(spectrum.iter()) {
                    let (re, im) = (f64::from(c.re), f64::from(c.im));
                    *p = re * re + im * im;
                }
                for (o, c) in keep.iter_mut().zip(spectrum.iter()) {
                    *o = Complex64::new(f64::from(c.re), f64::from(c.im));
                }
                Ok(())
            }
        }
    }
}

/// Two real segments in one complex FFT, for single-precision auto spectra averaged by their
/// mean: a (detrended, windowed) segment a is the real part and the next one b the imaginary
/// part of z, and Z = FFT(z) gives A_m = (Z_m + conj Z_{N-m}) / 2, B_m = (Z_m - conj Z_{N-m}) / 2i,
/// so |A_m|^2 + |B_m|^2 = (|Z_m|^2 + |Z_{N-m}|^2) / 2 (Z_N = Z_0): the sum the mean wants, for
/// one complex FFT instead of two real ones and without the real transform's post-pass.
struct Packed {
    fft: Arc<dyn rustfft::Fft<f32>>,
    /// z, nfft points (zero padded past nperseg), transformed in place.
    z: Vec<Complex32>,
    scratch: Vec<Complex32>,
    /// The two segments, detrended, windowed and rounded to `f32` (nperseg each).
    a: Vec<f32>,
    b: Vec<f32>,
}

impl Packed {
    fn new(nfft: usize, nperseg: usize) -> Self {
        let fft = super::plans::complex_forward_f32(nfft);
        Packed {
            z: vec![Complex32::new(0.0, 0.0); nfft],
            scratch: vec![Complex32::new(0.0, 0.0); fft.get_inplace_scratch_len()],
            fft,
            a: vec![0.0; nperseg],
            b: vec![0.0; nperseg],
        }
    }

    /// |A_m|^2 + |B_m|^2 of `a` and `b` into `power` (nbins lines), in `f64` from the `f32`
    /// spectrum. With `b` all zeros it is |A_m|^2 alone (a segment left without a partner).
    fn transform(&mut self, power: &mut [f64]) {
        interleave(&mut self.z, &self.a, &self.b);
        self.fft
            .process_with_scratch(&mut self.z, &mut self.scratch);
        pair_power(&self.z, power);
    }
}

/// z = a + i b over `a`'s length, zeros after it (the zero padding; the in-place FFT
/// overwrote the previous ones). Compiled for AVX2 too, chosen at run time (same bits: only
/// moves).
fn interleave(z: &mut [Complex32], a: &[f32], b: &[f32]) {
    #[inline(always)]
    fn portable(z: &mut [Complex32], a: &[f32], b: &[f32]) {
        let (head, tail) = z.split_at_mut(a.len().min(z.len()));
        for ((z, &re), &im) in head.iter_mut().zip(a).zip(b) {
            *z = Complex32::new(re, im);
        }
        tail.fill(Complex32::new(0.0, 0.0));
    }
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn avx2(z: &mut [Complex32], a: &[f32], b: &[f32]) {
        portable(z, a, b);
    }
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just above.
        unsafe { avx2(z, a, b) };
        return;
    }
    portable(z, a, b);
}

/// (|Z_m|^2 + |Z_{N-m}|^2) / 2 for m = 0..power.len() (Z_N = Z_0), widened to `f64` before
/// squaring. The mirror lines are walked backwards, so the loop has no index arithmetic or
/// bounds checks and vectorizes; compiled for AVX2 too (no FMA: the same bits either way).
fn pair_power(z: &[Complex32], power: &mut [f64]) {
    #[inline(always)]
    fn norm(c: Complex32) -> f64 {
        let (re, im) = (f64::from(c.re), f64::from(c.im));
        re * re + im * im
    }
    #[inline(always)]
    fn portable(z: &[Complex32], power: &mut [f64]) {
        let nfft = z.len();
        let Some((dc, rest)) = power.split_first_mut() else {
            return;
        };
        let Some(&z0) = z.first() else {
            return;
        };
        *dc = 0.5 * (norm(z0) + norm(z0));
        let lines = rest.len().min(nfft.saturating_sub(1));
        let (low, high) = (&z[1..1 + lines], &z[nfft - lines..]);
        for ((p, &x), &y) in rest.iter_mut().zip(low).zip(high.iter().rev()) {
            *p = 0.5 * (norm(x) + norm(y));
        }
    }
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn avx2(z: &[Complex32], power: &mut [f64]) {
        portable(z, power);
    }
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just above.
        unsafe { avx2(z, power) };
        return;
    }
    portable(z, power);
}

/// A thread's transform and the buffers of one segment: |X|^2 of every channel
/// (channel-major, nbins each) and, with cross spectra, the spectra themselves.
struct Worker {
    transform: Transform,
    power: Vec<f64>,
    spectra: Vec<Complex64>,
    /// The two-segment transform (created on the first packed pass).
    packed: Option<Packed>,
    /// The calling thread's last segment of every channel (detrended, windowed, `f32`) when a
    /// packed pass ended on an odd segment: it is paired with the next pass's first one, so the
    /// pairs (and the bits) do not depend on how the record was cut into blocks.
    carry: Option<Vec<Vec<f32>>>,
}

impl Worker {
    fn new(plan: &FftPlan) -> Self {
        Worker {
            transform: Transform::new(plan),
            power: Vec::new(),
            spectra: Vec::new(),
            packed: None,
            carry: None,
        }
    }
}

/// The results of a chunk of segments (segment-major, then channel-major), passed from a
/// helper thread to the calling thread, which adds them in file order.
#[derive(Default)]
struct Chunk {
    power: Vec<f64>,
    spectra: Vec<Complex64>,
}

/// An extra thread's transform and its two chunk buffers (one filled while the other is
/// added), kept from batch to batch.
struct Helper {
    transform: Transform,
    packed: Option<Packed>,
    chunks: Vec<Chunk>,
}

/// Bytes of segment results in one chunk: about a core's L2 cache, and enough segments that
/// handing a chunk between threads is a small part of its work. Bounds the memory the threads
/// add (two chunks per helper), whatever the record length.
const HELPER_SPECTRA_BYTES: usize = 1 << 20;

/// How a pass transforms its segments: read-only, shared by the threads.
struct Engine<'a> {
    detrend: Detrend,
    window: &'a [f64],
    /// Segments (pairs, when packed) per chunk handed to a thread.
    batch: usize,
    channels: usize,
    nbins: usize,
    /// FFT length (for the packed transform's buffers).
    nfft: usize,
    /// Cross spectra are formed, so the spectra are kept as well as |X|^2.
    cross: bool,
    /// Two segments per complex FFT ([`Packed`]): single precision, auto spectra only, mean
    /// averaging, nothing kept per segment.
    packed: bool,
}

/// Fewest segments in a push for which the helper thread is started.
const MIN_THREADED_PUSH: usize = 8;

impl Engine<'_> {
    /// Segments per unit of work: a pair when packed, else one.
    fn per_unit(&self) -> usize {
        if self.packed { 2 } else { 1 }
    }

    /// Unit `k` of every channel into `power` (and `spectra` when cross spectra are formed):
    /// segment `k`, or when packed the pair of segments `2k` and `2k + 1`, |X|^2 summed.
    fn transform<'s, F>(
        &self,
        t: &mut Transform,
        pk: &mut Option<Packed>,
        segment: &F,
        k: usize,
        power: &mut [f64],
        spectra: &mut [Complex64],
    ) -> Result<(), SpectralError>
    where
        F: Fn(usize, usize) -> &'s [f64],
    {
        let nb = self.nbins;
        if self.packed {
            let pk = pk.get_or_insert_with(|| Packed::new(self.nfft, self.window.len()));
            for c in 0..self.channels {
                detrend_window_into(segment(c, 2 * k), self.detrend, self.window, &mut pk.a);
                detrend_window_into(segment(c, 2 * k + 1), self.detrend, self.window, &mut pk.b);
                pk.transform(&mut power[c * nb..(c + 1) * nb]);
            }
            return Ok(());
        }
        for c in 0..self.channels {
            let keep = spectra.get_mut(c * nb..(c + 1) * nb).unwrap_or(&mut []);
            t.run(
                segment(c, k),
                self.detrend,
                self.window,
                &mut power[c * nb..(c + 1) * nb],
                keep,
            )?;
        }
        Ok(())
    }

    /// Transforms segments `0..count` and adds them to `sums` in order. Packed, the segments
    /// are paired from the first one (after completing a pair with the segment carried over
    /// from the last pass), and an odd last segment is carried to the next pass.
    fn run<'s, F>(
        &self,
        count: usize,
        segment: &F,
        own: &mut Worker,
        helpers: &mut [Helper],
        sums: &mut Sums,
    ) -> Result<(), SpectralError>
    where
        F: Fn(usize, usize) -> &'s [f64] + Sync,
    {
        if !self.packed {
            return self.run_units(count, segment, own, helpers, sums);
        }
        let per = self.channels * self.nbins;
        own.power.resize(per, 0.0);
        let mut first = 0;
        if count > 0
            && let Some(carry) = own.carry.take()
        {
            let nb = self.nbins;
            let pk = own
                .packed
                .get_or_insert_with(|| Packed::new(self.nfft, self.window.len()));
            for (c, held) in carry.iter().enumerate() {
                pk.a.copy_from_slice(held);
                detrend_window_into(segment(c, 0), self.detrend, self.window, &mut pk.b);
                pk.transform(&mut own.power[c * nb..(c + 1) * nb]);
            }
            sums.add(&own.power, &[], 2);
            first = 1;
        }
        let rest = count - first;
        let shifted = |c: usize, k: usize| segment(c, first + k);
        self.run_units(rest / 2, &shifted, own, helpers, sums)?;
        if rest % 2 == 1 {
            let carry = (0..self.channels)
                .map(|c| {
                    let mut held = vec![0.0f32; self.window.len()];
                    detrend_window_into(
                        segment(c, count - 1),
                        self.detrend,
                        self.window,
                        &mut held,
                    );
                    held
                })
                .collect();
            own.carry = Some(carry);
        }
        Ok(())
    }

    /// The carried segment of every channel (see [`Worker::carry`]) transformed alone and
    /// added: the end of a packed record with an odd number of segments.
    fn flush(&self, own: &mut Worker, sums: &mut Sums) {
        let Some(carry) = own.carry.take() else {
            return;
        };
        let nb = self.nbins;
        own.power.resize(self.channels * nb, 0.0);
        let pk = own
            .packed
            .get_or_insert_with(|| Packed::new(self.nfft, self.window.len()));
        pk.b.fill(0.0);
        for (c, held) in carry.iter().enumerate() {
            pk.a.copy_from_slice(held);
            pk.transform(&mut own.power[c * nb..(c + 1) * nb]);
        }
        sums.add(&own.power, &[], 1);
    }

    /// Transforms units `0..count` (see [`transform`](Self::transform)) and adds them to
    /// `sums` in order. With a helper, the units are cut into chunks that alternate between
    /// this thread and the helper; the helper's results are added here, in file order, while
    /// it computes its next chunk.
    fn run_units<'s, F>(
        &self,
        count: usize,
        segment: &F,
        own: &mut Worker,
        helpers: &mut [Helper],
        sums: &mut Sums,
    ) -> Result<(), SpectralError>
    where
        F: Fn(usize, usize) -> &'s [f64] + Sync,
    {
        let per = self.channels * self.nbins;
        let cross_len = if self.cross { per } else { 0 };
        let unit = self.per_unit();
        own.power.resize(per, 0.0);
        own.spectra.resize(cross_len, Complex64::new(0.0, 0.0));
        let Some(helper) = helpers.first_mut().filter(|_| count >= MIN_THREADED_PUSH) else {
            for k in 0..count {
                self.transform(
                    &mut own.transform,
                    &mut own.packed,
                    segment,
                    k,
                    &mut own.power,
                    &mut own.spectra,
                )?;
                sums.add(&own.power, &own.spectra, unit);
            }
            return Ok(());
        };
        let chunk = self.batch.min(count.div_ceil(2)).max(1);
        let chunks = count.div_ceil(chunk);
        let range = move |i: usize| i * chunk..((i + 1) * chunk).min(count);
        let Helper {
            transform: theirs,
            packed: their_packed,
            chunks: bufs,
        } = helper;
        let mut spare = std::mem::take(bufs);
        spare.resize_with(2, Chunk::default);
        std::thread::scope(|scope| {
            let (full_tx, full_rx) = std::sync::mpsc::sync_channel::<Chunk>(2);
            let (empty_tx, empty_rx) = std::sync::mpsc::channel::<Chunk>();
            let worker = scope.spawn(move || {
                for i in (1..chunks).step_by(2) {
                    let Some(mut buf) = spare.pop().or_else(|| empty_rx.recv().ok()) else {
                        break;
                    };
                    let r = range(i);
                    buf.power.resize(r.len() * per, 0.0);
                    buf.spectra
                        .resize(r.len() * cross_len, Complex64::new(0.0, 0.0));
                    for (j, k) in r.enumerate() {
                        let spectra = &mut buf.spectra[j * cross_len..(j + 1) * cross_len];
                        let power = &mut buf.power[j * per..(j + 1) * per];
                        self.transform(theirs, their_packed, segment, k, power, spectra)?;
                    }
                    // Fails only when the caller stopped on an error.
                    if full_tx.send(buf).is_err() {
                        break;
                    }
                }
                drop(full_tx);
                // The buffers come back until the caller is done with them.
                spare.extend(empty_rx.iter());
                Ok::<_, SpectralError>(spare)
            });
            let mut result = Ok(());
            'chunks: for i in 0..chunks {
                if i % 2 == 0 {
                    for k in range(i) {
                        let (power, spectra) = (&mut own.power, &mut own.spectra);
                        if let Err(e) = self.transform(
                            &mut own.transform,
                            &mut own.packed,
                            segment,
                            k,
                            power,
                            spectra,
                        ) {
                            result = Err(e);
                            break 'chunks;
                        }
                        sums.add(&own.power, &own.spectra, unit);
                    }
                } else {
                    // A closed channel means the helper failed: its error comes from the join.
                    let Ok(buf) = full_rx.recv() else { break };
                    for j in 0..range(i).len() {
                        sums.add(
                            &buf.power[j * per..(j + 1) * per],
                            &buf.spectra[j * cross_len..(j + 1) * cross_len],
                            unit,
                        );
                    }
                    let _ = empty_tx.send(buf);
                }
            }
            drop(empty_tx);
            drop(full_rx);
            *bufs = worker
                .join()
                .map_err(|_| SpectralError::Fft("an FFT thread panicked".into()))??;
            result
        })
    }
}

/// Whether a pass packs two segments per complex FFT (see [`Packed`]): single precision, no
/// cross spectra, mean averaging and no segment kept (spectrogram). Every other pass, and the
/// whole double-precision path, transforms one real segment at a time.
fn packs(plan: &FftPlan, sums: &Sums) -> bool {
    plan.precision() == Precision::F32
        && sums.pairs.is_empty()
        && !sums.median
        && !sums.keep_segments
}

/// The running sums (or kept segments) of the auto and cross spectra, in segment order.
struct Sums {
    nbins: usize,
    pairs: Vec<(usize, usize)>,
    auto_sum: Vec<Vec<f64>>,
    cross_sum: Vec<Vec<Complex64>>,
    /// Segment spectra kept for median averaging (segment-major rows of nbins).
    auto_segments: Vec<Vec<f64>>,
    cross_segments: Vec<Vec<Complex64>>,
    median: bool,
    /// Keep every segment's auto spectrum (spectrogram) even with mean averaging.
    keep_segments: bool,
    segments: usize,
}

impl Sums {
    /// Adds `segments` segments (one, or a packed pair): `power` holds their |X|^2 (summed)
    /// of every channel and `spectra` (used only with cross pairs, one segment) the spectra,
    /// channel-major.
    fn add(&mut self, power: &[f64], spectra: &[Complex64], segments: usize) {
        let nb = self.nbins;
        let median = self.median;
        for (c, pow) in power.chunks_exact(nb).enumerate() {
            if (median || self.keep_segments)
                && let Some(rows) = self.auto_segments.get_mut(c)
            {
                rows.extend_from_slice(pow);
            }
            if !median && let Some(sum) = self.auto_sum.get_mut(c) {
                for (s, p) in sum.iter_mut().zip(pow) {
                    *s += p;
                }
            }
        }
        let channel = |i: usize| spectra.get(i * nb..(i + 1) * nb).unwrap_or(&[]);
        for (p, &(i, j)) in self.pairs.iter().enumerate() {
            let (xi, xj) = (channel(i), channel(j));
            if median {
                if let Some(rows) = self.cross_segments.get_mut(p) {
                    rows.extend(xi.iter().zip(xj).map(|(a, b)| a.conj() * b));
                }
            } else if let Some(sum) = self.cross_sum.get_mut(p) {
                for ((s, a), b) in sum.iter_mut().zip(xi).zip(xj) {
                    *s += a.conj() * b;
                }
            }
        }
        self.segments += segments;
    }
}

impl WelchAnalyzer {
    /// An analyzer of `nchannels` channels at sample rate `fs` computing auto spectra only;
    /// add cross spectra with [`with_pairs`](Self::with_pairs) or
    /// [`with_all_pairs`](Self::with_all_pairs).
    pub fn new(fs: f64, nchannels: usize, cfg: &WelchConfig) -> Result<Self, SpectralError> {
        if !(fs.is_finite() && fs > 0.0) {
            return Err(SpectralError::BadSampleRate(fs));
        }
        cfg.validate()?;
        let nfft = cfg.resolved_nfft();
        let nbins = nfft / 2 + 1;
        // Checked before anything is allocated: a huge nperseg or nfft is refused, not an abort.
        let (nperseg, nch) = (cfg.nperseg as u64, nchannels.max(1) as u64);
        let bytes = 8u64
            .saturating_mul(nperseg)
            .saturating_mul(nch + 1)
            .saturating_add((nfft as u64).saturating_mul(40))
            .saturating_add((nbins as u64).saturating_mul(nch).saturating_mul(40));
        let (what, value) = if cfg.nfft.is_some_and(|m| m > cfg.nperseg) {
            ("nfft", nfft as u64)
        } else {
            ("nperseg", nperseg)
        };
        crate::limits::within_budget(what, value, bytes)?;
        // Cached: for short records planning and the window cost more than the transforms.
        let window = super::plans::window(cfg.window, cfg.nperseg, cfg.symmetric)?;
        let plan = FftPlan::new(nfft, Precision::F64);
        Ok(WelchAnalyzer {
            fs,
            noverlap: cfg.resolved_noverlap(),
            nfft,
            nbins,
            window,
            own: Worker::new(&plan),
            plan,
            helpers: Vec::new(),
            batch: 1,
            // Grown as samples arrive: bounded by the record, not by the setting.
            pending: vec![Vec::new(); nchannels],
            sums: Sums {
                nbins,
                pairs: Vec::new(),
                auto_sum: vec![vec![0.0; nbins]; nchannels],
                cross_sum: Vec::new(),
                auto_segments: vec![Vec::new(); nchannels],
                cross_segments: Vec::new(),
                median: cfg.average == Average::Median,
                keep_segments: false,
                segments: 0,
            },
            samples: 0,
            units: vec![String::new(); nchannels],
            warnings: Vec::new(),
            cfg: cfg.clone(),
        })
    }

    /// Also compute the cross spectra P_ij = <conj(X_i) X_j> of these pairs.
    pub fn with_pairs(mut self, pairs: &[(usize, usize)]) -> Result<Self, SpectralError> {
        let n = self.pending.len();
        for &(i, j) in pairs {
            if i >= n || j >= n {
                return Err(SpectralError::BadPair(i, j, n));
            }
        }
        let bytes = (self.nbins as u64)
            .saturating_mul(pairs.len() as u64)
            .saturating_mul(32);
        crate::limits::within_budget("nfft", self.nfft as u64, bytes)?;
        self.sums.pairs = pairs.to_vec();
        self.sums.cross_sum = vec![vec![Complex64::new(0.0, 0.0); self.nbins]; pairs.len()];
        self.sums.cross_segments = vec![Vec::new(); pairs.len()];
        Ok(self)
    }

    /// Also compute every cross spectrum P_ij with i < j (the full CSD matrix).
    pub fn with_all_pairs(self) -> Result<Self, SpectralError> {
        let n = self.pending.len();
        let pairs: Vec<_> = (0..n)
            .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
            .collect();
        self.with_pairs(&pairs)
    }

    /// Channel units, used for the result units (`g` gives `g^2/Hz`).
    pub fn with_units(mut self, units: &[String]) -> Self {
        for (u, given) in self.units.iter_mut().zip(units) {
            u.clone_from(given);
        }
        self
    }

    /// Transform each segment in `precision` (`F32` or `F64`; `Auto` is taken as `F64`, as
    /// the analyzer does not know the input's precision: resolve it first with
    /// [`Precision::resolve`]). The sums are double precision either way; `F64` is the default
    /// and gives the same bits as before this option existed.
    ///
    /// ```
    /// use modalkit::spectral::{Precision, WelchAnalyzer, WelchConfig};
    /// let x: Vec<f64> = (0..20_000).map(|n| (0.37 * n as f64).sin() as f32 as f64).collect();
    /// let cfg = WelchConfig::new(1024);
    /// let mut double = WelchAnalyzer::new(1000.0, 1, &cfg).unwrap();
    /// let mut single = WelchAnalyzer::new(1000.0, 1, &cfg).unwrap().with_precision(Precision::F32);
    /// double.push(&x).unwrap();
    /// single.push(&x).unwrap();
    /// assert_eq!(single.precision(), Precision::F32);
    /// let (d, s) = (double.finish().unwrap(), single.finish().unwrap());
    /// let peak = d.auto[0].iter().cloned().fold(0.0, f64::max);
    /// let (i, &p) = d.auto[0].iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)).unwrap();
    /// assert!(((s.auto[0][i] - p) / peak).abs() < 1e-5);
    /// ```
    pub fn with_precision(mut self, precision: Precision) -> Self {
        let precision = match precision {
            Precision::F32 => Precision::F32,
            _ => Precision::F64,
        };
        if precision != self.plan.precision() {
            self.plan = FftPlan::new(self.nfft, precision);
            self.own.transform = Transform::new(&self.plan);
            for h in &mut self.helpers {
                h.transform = Transform::new(&self.plan);
            }
        }
        self
    }

    /// The precision the segments are transformed in (`F32` or `F64`).
    pub fn precision(&self) -> Precision {
        self.plan.precision()
    }

    /// Transform segments on `threads` threads (the caller's and `threads - 1` more, started
    /// once per pushed block). The sums are still formed one segment at a time in file order,
    /// so the result is bit-identical to one thread; memory grows by a few MiB (two chunks of
    /// segment results per extra thread), still independent of the record length.
    ///
    /// ```
    /// use modalkit::spectral::{WelchAnalyzer, WelchConfig};
    /// let x: Vec<f64> = (0..50_000).map(|n| (0.37 * n as f64).sin() + (n % 7) as f64).collect();
    /// let cfg = WelchConfig::new(512);
    /// let mut one = WelchAnalyzer::new(1000.0, 1, &cfg).unwrap();
    /// let mut two = WelchAnalyzer::new(1000.0, 1, &cfg)
    ///     .unwrap()
    ///     .with_threads(2)
    ///     .with_batch(8);
    /// one.push(&x).unwrap();
    /// two.push(&x).unwrap();
    /// assert_eq!(one.finish().unwrap(), two.finish().unwrap());
    /// ```
    pub fn with_threads(mut self, threads: usize) -> Self {
        let threads = threads.max(1);
        // |X|^2 per bin, plus the spectrum when cross spectra are formed.
        let per_bin = if self.sums.pairs.is_empty() { 8 } else { 24 };
        let per_segment = (self.nbins * self.pending.len() * per_bin).max(1);
        self.helpers = (1..threads)
            .map(|_| Helper {
                transform: Transform::new(&self.plan),
                packed: None,
                chunks: Vec::new(),
            })
            .collect();
        self.batch = if threads == 1 {
            1
        } else {
            (HELPER_SPECTRA_BYTES / per_segment).max(1)
        };
        self
    }

    /// Segments per chunk handed to a thread when threaded (default: as many as keep a chunk
    /// near 1 MiB). Smaller chunks are handed over more often; the result is the same for any
    /// chunk size.
    pub fn with_batch(mut self, segments: usize) -> Self {
        if !self.helpers.is_empty() {
            self.batch = segments.max(1);
        }
        self
    }

    /// The window in use (with its correction factors).
    pub fn window(&self) -> &Window {
        &self.window
    }

    /// Segments completed so far (every complete segment is transformed when it arrives).
    pub fn segments(&self) -> usize {
        // A segment waiting for its packed partner is complete too.
        self.sums.segments + usize::from(self.own.carry.is_some())
    }

    /// Adds a segment still waiting for its packed partner (see [`Worker::carry`]) on its own.
    fn flush_carry(&mut self) {
        let WelchAnalyzer {
            window,
            own,
            sums,
            cfg,
            plan,
            nfft,
            pending,
            ..
        } = self;
        let engine = Engine {
            detrend: cfg.detrend,
            window: window.values(),
            batch: 1,
            channels: pending.len(),
            nbins: sums.nbins,
            nfft: *nfft,
            cross: false,
            packed: packs(plan, sums),
        };
        engine.flush(own, sums);
    }

    /// Pushes a block of a single-channel analyzer.
    pub fn push(&mut self, block: &[f64]) -> Result<(), SpectralError> {
        self.push_channels(&[block])
    }

    /// Pushes one block per channel (all equally long). Segments that lie inside the blocks
    /// are transformed where they are; only a segment cut by a block's end is copied.
    pub fn push_channels<S: AsRef<[f64]>>(&mut self, blocks: &[S]) -> Result<(), SpectralError> {
        self.check_shape(blocks)?;
        for (c, b) in blocks.iter().enumerate() {
            let b = b.as_ref();
            // A branch-free scan first (vectorizes); the position only on failure.
            if !b.iter().fold(true, |ok, v| ok & v.is_finite())
                && let Some(i) = b.iter().position(|v| !v.is_finite())
            {
                return Err(SpectralError::NotFinite {
                    channel: c,
                    index: self.samples + i as u64,
                    value: b[i],
                });
            }
        }
        let blocks: Vec<&[f64]> = blocks.iter().map(|b| b.as_ref()).collect();
        self.push_unchecked(&blocks)
    }

    /// [`push_channels`](Self::push_channels) for blocks whose samples the caller has
    /// already found finite (a reader that refuses NaN and infinity, see
    /// [`crate::io::FrameSource::finite`]), so they are not scanned a second time. A
    /// non-finite sample here gives non-finite spectra, not an error.
    ///
    /// ```
    /// use modalkit::spectral::{WelchAnalyzer, WelchConfig};
    /// let x: Vec<f64> = (0..4000).map(|n| (0.3 * n as f64).sin()).collect();
    /// let cfg = WelchConfig::new(256);
    /// let mut checked = WelchAnalyzer::new(1000.0, 1, &cfg).unwrap();
    /// let mut trusted = WelchAnalyzer::new(1000.0, 1, &cfg).unwrap();
    /// checked.push(&x).unwrap();
    /// trusted.push_finite_channels(&[&x[..]]).unwrap();
    /// assert_eq!(checked.finish().unwrap(), trusted.finish().unwrap());
    /// ```
    pub fn push_finite_channels<S: AsRef<[f64]>>(
        &mut self,
        blocks: &[S],
    ) -> Result<(), SpectralError> {
        self.check_shape(blocks)?;
        let blocks: Vec<&[f64]> = blocks.iter().map(|b| b.as_ref()).collect();
        self.push_unchecked(&blocks)
    }

    fn check_shape<S: AsRef<[f64]>>(&self, blocks: &[S]) -> Result<(), SpectralError> {
        if blocks.len() != self.pending.len() {
            return Err(SpectralError::ChannelCount {
                expected: self.pending.len(),
                got: blocks.len(),
            });
        }
        let n = blocks.first().map_or(0, |b| b.as_ref().len());
        if let Some(b) = blocks.iter().find(|b| b.as_ref().len() != n) {
            return Err(SpectralError::LengthMismatch(n, b.as_ref().len()));
        }
        Ok(())
    }

    fn push_unchecked(&mut self, blocks: &[&[f64]]) -> Result<(), SpectralError> {
        let n = blocks.first().map_or(0, |b| b.len());
        let nperseg = self.cfg.nperseg;
        let step = nperseg - self.noverlap;
        // `pending` starts where the next segment starts and holds less than one segment.
        // First the segments that begin in `pending`: completed with the block's first samples.
        let mut pos = 0;
        let have = self.pending.first().map_or(0, |p| p.len());
        if have > 0 {
            let straddling = (have - 1) / step + 1;
            let need = (straddling - 1) * step + nperseg - have;
            let take = need.min(n);
            for (p, b) in self.pending.iter_mut().zip(blocks) {
                p.extend_from_slice(&b[..take]);
            }
            let held = have + take;
            let count = if held < nperseg {
                0
            } else {
                (held - nperseg) / step + 1
            };
            if count > 0 {
                let WelchAnalyzer {
                    pending,
                    window,
                    own,
                    helpers,
                    sums,
                    batch,
                    cfg,
                    plan,
                    nfft,
                    ..
                } = self;
                let pending: &[Vec<f64>] = pending;
                let segment = |c: usize, k: usize| &pending[c][k * step..k * step + nperseg];
                let engine = Engine {
                    detrend: cfg.detrend,
                    window: window.values(),
                    batch: *batch,
                    channels: pending.len(),
                    nbins: sums.nbins,
                    nfft: *nfft,
                    cross: !sums.pairs.is_empty(),
                    packed: packs(plan, sums),
                };
                engine.run(count, &segment, own, helpers, sums)?;
            }
            if take < need {
                // The block ended inside these segments: keep what they still need.
                for p in &mut self.pending {
                    p.drain(..count * step);
                }
                self.samples += n as u64;
                return Ok(());
            }
            for p in &mut self.pending {
                p.clear();
            }
            // The next segment starts in the block (a step after the last one in `pending`).
            pos = straddling * step - have;
        }
        // The segments inside the block, straight from it.
        let count = if n - pos < nperseg {
            0
        } else {
            (n - pos - nperseg) / step + 1
        };
        if count > 0 {
            let WelchAnalyzer {
                window,
                own,
                helpers,
                sums,
                batch,
                cfg,
                plan,
                nfft,
                ..
            } = self;
            let segment = |c: usize, k: usize| {
                let start = pos + k * step;
                &blocks[c][start..start + nperseg]
            };
            let engine = Engine {
                detrend: cfg.detrend,
                window: window.values(),
                batch: *batch,
                channels: blocks.len(),
                nbins: sums.nbins,
                nfft: *nfft,
                cross: !sums.pairs.is_empty(),
                packed: packs(plan, sums),
            };
            engine.run(count, &segment, own, helpers, sums)?;
        }
        pos += count * step;
        for (p, b) in self.pending.iter_mut().zip(blocks) {
            p.extend_from_slice(&b[pos..]);
        }
        self.samples += n as u64;
        Ok(())
    }

    fn settings(&self) -> SpectralSettings {
        SpectralSettings {
            window: self.cfg.window.name(),
            symmetric: self.cfg.symmetric,
            nperseg: self.cfg.nperseg,
            noverlap: self.noverlap,
            nfft: self.nfft,
            detrend: self.cfg.detrend,
            scaling: self.cfg.scaling,
            onesided: self.cfg.onesided,
            average: self.cfg.average,
            averages: self.sums.segments,
            sample_rate_hz: self.fs,
            df_hz: self.fs / self.nfft as f64,
            enbw_hz: self.window.enbw_hz(self.fs),
            enbw_bins: self.window.enbw_bins(),
            coherent_gain: self.window.coherent_gain(),
        }
    }

    /// Per-bin factor: the scaling divisor D and the one-sided doubling c_m.
    fn bin_factors(&self) -> Vec<f64> {
        let scale = match self.cfg.scaling {
            Scaling::Density => 1.0 / (self.fs * self.window.sum_sq()),
            Scaling::Spectrum => 1.0 / (self.window.sum() * self.window.sum()),
        };
        (0..self.nbins)
            .map(|m| {
                let unpaired = m == 0 || (self.nfft.is_multiple_of(2) && m == self.nfft / 2);
                if self.cfg.onesided && !unpaired {
                    2.0 * scale
                } else {
                    scale
                }
            })
            .collect()
    }

    /// Bin frequencies: rfftfreq (one-sided) or fftfreq order (two-sided).
    fn frequencies(&self) -> Vec<f64> {
        let n = self.nfft;
        if self.cfg.onesided {
            (0..self.nbins)
                .map(|m| m as f64 * self.fs / n as f64)
                .collect()
        } else {
            (0..n)
                .map(|m| {
                    let signed = if m <= (n - 1) / 2 {
                        m as f64
                    } else {
                        m as f64 - n as f64
                    };
                    signed * self.fs / n as f64
                })
                .collect()
        }
    }

    /// Every segment's scaled spectrum of channel 0 (rows in time order) with the segment
    /// centre times (nperseg / 2 + k step) / fs: the spectrogram.
    fn finish_segments(self) -> Result<Spectrogram, SpectralError> {
        if self.sums.segments == 0 {
            return Err(SpectralError::TooShort {
                samples: self.samples,
                nperseg: self.cfg.nperseg,
            });
        }
        let factors = self.bin_factors();
        let nb = self.nbins;
        let rows = self
            .sums
            .auto_segments
            .first()
            .map_or(&[][..], |r| r.as_slice());
        let power = rows
            .chunks_exact(nb)
            .map(|row| {
                let half: Vec<f64> = row.iter().zip(&factors).map(|(v, f)| v * f).collect();
                if self.cfg.onesided {
                    half
                } else {
                    mirror_real(&half, self.nfft)
                }
            })
            .collect();
        let step = (self.cfg.nperseg - self.noverlap) as f64;
        let time_s = (0..self.sums.segments)
            .map(|k| (self.cfg.nperseg as f64 / 2.0 + k as f64 * step) / self.fs)
            .collect();
        Ok(Spectrogram {
            time_s,
            frequency_hz: self.frequencies(),
            power,
            unit: auto_unit(
                self.units.first().map_or("", |u| u.as_str()),
                self.cfg.scaling,
            ),
            settings: self.settings(),
            warnings: self.warnings,
        })
    }

    /// Averages the segments into the spectra. Errors when not even one segment was complete.
    pub fn finish(mut self) -> Result<CrossSpectra, SpectralError> {
        self.flush_carry();
        if self.sums.segments == 0 {
            return Err(if self.samples == 0 {
                SpectralError::EmptyInput
            } else {
                SpectralError::TooShort {
                    samples: self.samples,
                    nperseg: self.cfg.nperseg,
                }
            });
        }
        let factors = self.bin_factors();
        let k = self.sums.segments;
        let (auto, cross): (Vec<Vec<f64>>, Vec<Vec<Complex64>>) = match self.cfg.average {
            Average::Mean => {
                let kf = k as f64;
                let auto = self
                    .sums
                    .auto_sum
                    .iter()
                    .map(|s| s.iter().zip(&factors).map(|(v, f)| v / kf * f).collect())
                    .collect();
                let cross = self
                    .sums
                    .cross_sum
                    .iter()
                    .map(|s| s.iter().zip(&factors).map(|(v, f)| v / kf * f).collect())
                    .collect();
                (auto, cross)
            }
            Average::Median => {
                let bias = median_bias(k);
                let nb = self.nbins;
                let mut column = Vec::with_capacity(k);
                let mut med = |rows: &[f64], m: usize| {
                    column.clear();
                    column.extend((0..k).map(|s| rows[s * nb + m]));
                    crate::stats::median_in_place(&mut column).unwrap_or(f64::NAN)
                };
                let auto: Vec<Vec<f64>> = self
                    .sums
                    .auto_segments
                    .iter()
                    .map(|rows| (0..nb).map(|m| med(rows, m) * factors[m] / bias).collect())
                    .collect();
                let mut cross = Vec::with_capacity(self.sums.pairs.len());
                for rows in &self.sums.cross_segments {
                    let re: Vec<f64> = rows.iter().map(|c| c.re).collect();
                    let im: Vec<f64> = rows.iter().map(|c| c.im).collect();
                    cross.push(
                        (0..nb)
                            .map(|m| Complex64::new(med(&re, m), med(&im, m)) * (factors[m] / bias))
                            .collect(),
                    );
                }
                (auto, cross)
            }
        };
        let settings = self.settings();
        let (frequency_hz, auto, cross) = if self.cfg.onesided {
            let f = (0..self.nbins)
                .map(|m| m as f64 * self.fs / self.nfft as f64)
                .collect();
            (f, auto, cross)
        } else {
            let n = self.nfft;
            let f = (0..n)
                .map(|m| {
                    let signed = if m <= (n - 1) / 2 {
                        m as f64
                    } else {
                        m as f64 - n as f64
                    };
                    signed * self.fs / n as f64
                })
                .collect();
            let auto = auto
                .iter()
                .map(|h| (0..n).map(|m| h[m.min(n - m)]).collect())
                .collect();
            let cross = cross
                .iter()
                .map(|h| {
                    (0..n)
                        .map(|m| {
                            if m < self.nbins {
                                h[m]
                            } else {
                                h[n - m].conj()
                            }
                        })
                        .collect()
                })
                .collect();
            (f, auto, cross)
        };
        Ok(CrossSpectra {
            frequency_hz,
            auto,
            pairs: self.sums.pairs,
            cross,
            units: self.units,
            settings,
            warnings: self.warnings,
        })
    }
}

/// The full two-sided spectrum (numpy.fft order) of a real signal from its one-sided half.
fn mirror_real(half: &[f64], n: usize) -> Vec<f64> {
    (0..n).map(|m| half[m.min(n - m)]).collect()
}

/// Short-time power spectra: one scaled (density or spectrum, one-sided doubled) periodogram
/// per segment, as scipy.signal.spectrogram with mode `psd`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Spectrogram {
    /// Segment centre times (nperseg / 2 + k (nperseg - noverlap)) / fs.
    pub time_s: Vec<f64>,
    /// Frequency of each column, Hz.
    pub frequency_hz: Vec<f64>,
    /// One row per time, one column per frequency.
    pub power: Vec<Vec<f64>>,
    /// e.g. `g^2/Hz` (density) or `g^2` (spectrum).
    pub unit: String,
    /// `averages` is the number of segments (columns in time); `average` is not used.
    pub settings: SpectralSettings,
    /// What may make it misleading.
    pub warnings: Vec<Warning>,
}

/// scipy.signal.spectrogram's defaults for a segment length: Tukey(0.25) and noverlap
/// nperseg / 8 (less overlap than Welch, so the time slices are more independent).
///
/// ```
/// let cfg = modalkit::spectral::spectrogram_config(256);
/// assert_eq!(cfg.resolved_noverlap(), 32);
/// ```
pub fn spectrogram_config(nperseg: usize) -> WelchConfig {
    WelchConfig {
        window: WindowKind::Tukey { alpha: 0.25 },
        noverlap: Some(nperseg / 8),
        ..WelchConfig::new(nperseg)
    }
}

/// Spectrogram of `x` (scipy.signal.spectrogram, mode `psd`; nperseg is reduced to the record
/// length with a warning when longer, as scipy does). Memory grows with the number of segments.
///
/// ```
/// use modalkit::spectral::{WelchConfig, spectrogram};
/// let x: Vec<f64> = (0..1000).map(|n| (0.5 * n as f64).sin()).collect();
/// let s = spectrogram(&x, 100.0, &WelchConfig::new(200)).unwrap();
/// assert_eq!(s.time_s, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
/// assert_eq!(s.power.len(), 9);
/// assert_eq!(s.power[0].len(), 101);
/// ```
pub fn spectrogram(x: &[f64], fs: f64, cfg: &WelchConfig) -> Result<Spectrogram, SpectralError> {
    if x.is_empty() {
        return Err(SpectralError::EmptyInput);
    }
    let (cfg, warning) = cfg.capped(x.len());
    crate::limits::padding_within_record(cfg.resolved_nfft() as u64, x.len() as u64)?;
    let mut a = WelchAnalyzer::new(fs, 1, &cfg)?;
    a.sums.keep_segments = true;
    a.warnings.extend(warning);
    a.push(x)?;
    a.finish_segments()
}

/// A streaming spectrogram: push blocks, then finish.
impl WelchAnalyzer {
    /// An analyzer that keeps each segment's spectrum for [`finish_spectrogram`](Self::finish_spectrogram)
    /// (single channel).
    pub fn spectrogram(fs: f64, cfg: &WelchConfig) -> Result<Self, SpectralError> {
        let mut a = WelchAnalyzer::new(fs, 1, cfg)?;
        a.sums.keep_segments = true;
        Ok(a)
    }

    /// The spectrogram of everything pushed into an analyzer made by
    /// [`WelchAnalyzer::spectrogram`].
    pub fn finish_spectrogram(self) -> Result<Spectrogram, SpectralError> {
        self.finish_segments()
    }
}

fn whole_record(
    channels: &[&[f64]],
    fs: f64,
    cfg: &WelchConfig,
    pairs: &[(usize, usize)],
) -> Result<CrossSpectra, SpectralError> {
    let n = channels.first().map_or(0, |c| c.len());
    if n == 0 {
        return Err(SpectralError::EmptyInput);
    }
    if let Some(c) = channels.iter().find(|c| c.len() != n) {
        return Err(SpectralError::LengthMismatch(n, c.len()));
    }
    let (cfg, warning) = cfg.capped(n);
    crate::limits::padding_within_record(cfg.resolved_nfft() as u64, n as u64)?;
    let mut a = WelchAnalyzer::new(fs, channels.len(), &cfg)?.with_pairs(pairs)?;
    a.warnings.extend(warning);
    a.push_channels(channels)?;
    a.finish()
}

/// Welch PSD of `x` sampled at `fs` (scipy.signal.welch). When nperseg exceeds the record it is
/// reduced to the record length with a warning, as scipy does.
///
/// ```
/// use modalkit::spectral::{WelchConfig, welch};
/// // Unit-variance white noise has a one-sided density of 2 / fs (here 2/100 per Hz).
/// let x: Vec<f64> = (0..20000).map(|n| if (n * 7919) % 2 == 0 { 1.0 } else { -1.0 }).collect();
/// let p = welch(&x, 100.0, &WelchConfig::new(100)).unwrap();
/// assert_eq!(p.frequency_hz.len(), 51);
/// assert_eq!(p.unit, "1/Hz");
/// assert_eq!(p.settings.averages, 399);
/// ```
pub fn welch(x: &[f64], fs: f64, cfg: &WelchConfig) -> Result<Psd, SpectralError> {
    let cs = whole_record(&[x], fs, cfg, &[])?;
    cs.psd(0).ok_or(SpectralError::EmptyInput)
}

/// Cross spectral density P_xy = <conj(X) Y> (scipy.signal.csd: the FIRST argument is
/// conjugated). `x` and `y` must be equally long.
///
/// ```
/// use modalkit::spectral::{WelchConfig, csd, welch};
/// let x: Vec<f64> = (0..2048).map(|n| (0.2 * n as f64).sin()).collect();
/// let p = csd(&x, &x, 1.0, &WelchConfig::new(256)).unwrap();
/// let a = welch(&x, 1.0, &WelchConfig::new(256)).unwrap();
/// assert!(p.values.iter().zip(&a.values).all(|(c, r)| (c.re - r).abs() <= 1e-12 * r.abs().max(1e-30) && c.im == 0.0));
/// ```
pub fn csd(x: &[f64], y: &[f64], fs: f64, cfg: &WelchConfig) -> Result<Csd, SpectralError> {
    let cs = whole_record(&[x, y], fs, cfg, &[(0, 1)])?;
    cs.csd(0, 1).ok_or(SpectralError::EmptyInput)
}

/// Magnitude-squared coherence |P_xy|^2 / (P_xx P_yy) (scipy.signal.coherence).
///
/// ```
/// use modalkit::spectral::{WelchConfig, coherence};
/// let x: Vec<f64> = (0..4096).map(|n| ((n * n) % 17) as f64).collect();
/// let y: Vec<f64> = x.iter().map(|v| 3.0 * v).collect();
/// let c = coherence(&x, &y, 1.0, &WelchConfig::new(256)).unwrap();
/// assert!(c.values[1..].iter().all(|g| (g - 1.0).abs() < 1e-9));
/// ```
pub fn coherence(
    x: &[f64],
    y: &[f64],
    fs: f64,
    cfg: &WelchConfig,
) -> Result<Coherence, SpectralError> {
    let cs = whole_record(&[x, y], fs, cfg, &[(0, 1)])?;
    cs.coherence(0, 1).ok_or(SpectralError::EmptyInput)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A reproducible mix of a tone, noise and an offset (xorshift; no test data needed).
    fn signal(n: usize, seed: u64) -> Vec<f64> {
        let mut state = seed | 1;
        (0..n)
            .map(|i| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                let u = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                0.7 + 0.002 * i as f64 + (0.31 * i as f64).sin() + 0.4 * u
            })
            .collect()
    }

    /// The plain DFT of a complex sequence, in f64 (the reference the identities are checked
    /// against).
    fn dft(z: &[Complex64]) -> Vec<Complex64> {
        let n = z.len();
        (0..n)
            .map(|m| {
                z.iter()
                    .enumerate()
                    .map(|(k, v)| {
                        let phase = -2.0 * std::f64::consts::PI * ((m * k) % n) as f64 / n as f64;
                        v * Complex64::new(phase.cos(), phase.sin())
                    })
                    .sum()
            })
            .collect()
    }

    /// |A_m|^2 + |B_m|^2 = (|Z_m|^2 + |Z_{N-m}|^2) / 2 for z = a + ib, checked with plain DFTs
    /// for an even and an odd length (where N/2 is not a line).
    #[test]
    fn two_real_spectra_from_one_complex_transform() {
        for n in [16usize, 15] {
            let (a, b) = (signal(n, 3), signal(n, 11));
            let real = |x: &[f64]| {
                dft(&x
                    .iter()
                    .map(|&v| Complex64::new(v, 0.0))
                    .collect::<Vec<_>>())
            };
            let (fa, fb) = (real(&a), real(&b));
            let z: Vec<Complex64> = a
                .iter()
                .zip(&b)
                .map(|(&r, &i)| Complex64::new(r, i))
                .collect();
            let fz = dft(&z);
            for m in 0..=n / 2 {
                let want = fa[m].norm_sqr() + fb[m].norm_sqr();
                let got = 0.5 * (fz[m].norm_sqr() + fz[(n - m) % n].norm_sqr());
                assert!(
                    (got - want).abs() <= 1e-12 * want,
                    "n {n}, m {m}: {got} vs {want}"
                );
            }
        }
    }

    /// The packed transform in f32 gives the sum of the two segments' power spectra of the
    /// f64 DFT to f32 accuracy (relative to the largest line), zero padding included.
    #[test]
    fn packed_transform_matches_the_per_segment_sum() {
        for (nperseg, nfft) in [(64usize, 64usize), (48, 64), (63, 63)] {
            let (a, b) = (signal(nperseg, 5), signal(nperseg, 7));
            let mut pk = Packed::new(nfft, nperseg);
            for (d, s) in pk.a.iter_mut().zip(&a) {
                *d = *s as f32;
            }
            for (d, s) in pk.b.iter_mut().zip(&b) {
                *d = *s as f32;
            }
            let nb = nfft / 2 + 1;
            let mut power = vec![0.0; nb];
            pk.transform(&mut power);
            let padded = |x: &[f64]| {
                let mut z: Vec<Complex64> = x
                    .iter()
                    .map(|&v| Complex64::new(v as f32 as f64, 0.0))
                    .collect();
                z.resize(nfft, Complex64::new(0.0, 0.0));
                dft(&z)
            };
            let (fa, fb) = (padded(&a), padded(&b));
            let want: Vec<f64> = (0..nb)
                .map(|m| fa[m].norm_sqr() + fb[m].norm_sqr())
                .collect();
            let max = want.iter().cloned().fold(0.0, f64::max);
            for (m, (g, w)) in power.iter().zip(&want).enumerate() {
                assert!(
                    (g - w).abs() <= 2e-6 * max,
                    "nfft {nfft}, m {m}: {g} vs {w}"
                );
            }
        }
    }

    fn spectra(
        x: &[Vec<f64>],
        cfg: &WelchConfig,
        precision: Precision,
        threads: usize,
        block: usize,
    ) -> CrossSpectra {
        let mut a = WelchAnalyzer::new(100.0, x.len(), cfg)
            .unwrap()
            .with_precision(precision)
            .with_threads(threads)
            .with_batch(3);
        let n = x[0].len();
        let mut start = 0;
        while start < n {
            let end = (start + block).min(n);
            let blocks: Vec<&[f64]> = x.iter().map(|c| &c[start..end]).collect();
            a.push_channels(&blocks).unwrap();
            start = end;
        }
        a.finish().unwrap()
    }

    /// The packed single-precision path against the double-precision one: odd and even segment
    /// counts (1 to 41), zero padding, several channels, every detrend; to 1e-5 relative on
    /// every line above 1e-4 of the channel's largest (a single periodogram's weakest lines
    /// sit near the f32 rounding floor) and within 1e-6 of the largest on every line. And its bits do not depend on the
    /// blocks the record came in or on the threads.
    #[test]
    fn packed_f32_matches_f64_and_does_not_depend_on_blocks_or_threads() {
        let nperseg = 64;
        for segments in [1usize, 2, 3, 4, 7, 41] {
            for (nfft, detrend) in [
                (None, Detrend::Constant),
                (Some(100), Detrend::Constant),
                (None, Detrend::None),
                (None, Detrend::Linear),
            ] {
                let n = nperseg + (segments - 1) * nperseg / 2 + 5;
                let x: Vec<Vec<f64>> = (0..3u64).map(|c| signal(n, 17 + c)).collect();
                let cfg = WelchConfig {
                    nfft,
                    detrend,
                    ..WelchConfig::new(nperseg)
                };
                let double = spectra(&x, &cfg, Precision::F64, 1, n);
                let single = spectra(&x, &cfg, Precision::F32, 1, n);
                assert_eq!(single.settings.averages, segments);
                for (s, d) in single.auto.iter().zip(&double.auto) {
                    let max = d.iter().cloned().fold(0.0, f64::max);
                    for (m, (a, b)) in s.iter().zip(d).enumerate() {
                        assert!((a - b).abs() <= 1e-6 * max, "line {m}: {a} vs {b}");
                        if *b > 1e-4 * max {
                            let rel = (a - b).abs() / b;
                            assert!(
                                rel < 1e-5,
                                "{segments} segments, {nfft:?}, {detrend}, line {m}: {rel:e}"
                            );
                        }
                    }
                    assert_ne!(s, d, "the f32 path must really be single precision");
                }
                for (threads, block) in [(1, 37), (2, 1000), (2, 29), (1, 1)] {
                    assert_eq!(
                        spectra(&x, &cfg, Precision::F32, threads, block),
                        single,
                        "{segments} segments, {threads} threads, blocks of {block}"
                    );
                }
            }
        }
    }

    /// Median averaging, cross spectra and the spectrogram keep one real FFT per segment in
    /// f32 too (they need each segment's own spectrum): checked against f64 as above.
    #[test]
    fn unpacked_f32_passes_still_match_f64() {
        let x: Vec<Vec<f64>> = (0..2u64).map(|c| signal(2000, 40 + c)).collect();
        let median = WelchConfig {
            average: Average::Median,
            ..WelchConfig::new(128)
        };
        let d = spectra(&x, &median, Precision::F64, 1, 2000);
        let s = spectra(&x, &median, Precision::F32, 2, 333);
        for (a, b) in s.auto[0].iter().zip(&d.auto[0]) {
            assert!((a - b).abs() <= 1e-5 * b, "{a} vs {b}");
        }
        let cfg = WelchConfig::new(128);
        let run = |p: Precision| {
            let mut a = WelchAnalyzer::new(100.0, 2, &cfg)
                .unwrap()
                .with_pairs(&[(0, 1)])
                .unwrap()
                .with_precision(p);
            a.push_channels(&x).unwrap();
            a.finish().unwrap()
        };
        let (d, s) = (run(Precision::F64), run(Precision::F32));
        let max = d.cross[0].iter().map(|c| c.norm()).fold(0.0, f64::max);
        for (a, b) in s.cross[0].iter().zip(&d.cross[0]) {
            assert!((a - b).norm() <= 1e-5 * max, "{a} vs {b}");
        }
    }
}
