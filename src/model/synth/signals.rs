//! Plain test signals: sums of tones, chirps, white and band-limited noise.

use std::f64::consts::PI;

use num_complex::Complex64;
use realfft::RealFftPlanner;
use serde::Serialize;

use super::{Acquisition, Rng, Synthesized, Truth, check_rate, recording};
use crate::Channel;
use crate::model::ModelError;

/// Where, how long and how a plain signal is recorded.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SignalSpec {
    /// Sample rate, Hz.
    pub fs: f64,
    /// Record length, s.
    pub duration_s: f64,
    /// Channel name.
    pub name: String,
    /// Channel unit.
    pub unit: String,
    /// Noise, clipping and quantization applied.
    pub acquisition: Acquisition,
    /// Seed of the noise.
    pub seed: u64,
}

impl SignalSpec {
    /// A spec with channel `signal`, no unit, no noise and seed 0.
    pub fn new(fs: f64, duration_s: f64) -> SignalSpec {
        SignalSpec {
            fs,
            duration_s,
            name: "signal".into(),
            unit: String::new(),
            acquisition: Acquisition::default(),
            seed: 0,
        }
    }
}

/// One tone a sin(2 pi f t + phase).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Tone {
    /// Frequency f, Hz.
    pub frequency_hz: f64,
    /// Amplitude a, in the channel's unit.
    pub amplitude: f64,
    /// Phase at t = 0, rad.
    pub phase_rad: f64,
}

/// Frequency law of a chirp.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Sweep {
    /// f(t) = f0 + (f1 - f0) t / T.
    Linear,
    /// f(t) = f0 (f1/f0)^(t/T).
    Logarithmic,
}

impl Sweep {
    /// The law's name in settings: `linear` or `log`.
    pub fn name(self) -> &'static str {
        match self {
            Sweep::Linear => "linear",
            Sweep::Logarithmic => "log",
        }
    }
}

/// Its [`name`](Sweep::name).
impl std::fmt::Display for Sweep {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// `linear` or `log` (also `logarithmic`), in any case.
///
/// ```
/// use modalkit::model::synth::Sweep;
/// assert_eq!("log".parse::<Sweep>(), Ok(Sweep::Logarithmic));
/// assert!("exponential".parse::<Sweep>().is_err());
/// ```
impl std::str::FromStr for Sweep {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "linear" => Ok(Sweep::Linear),
            "log" | "logarithmic" => Ok(Sweep::Logarithmic),
            _ => Err(format!("'{s}' is not linear or log")),
        }
    }
}

fn finish(
    spec: &SignalSpec,
    mut x: Vec<f64>,
    description: String,
    truth: Truth,
) -> Result<Synthesized, ModelError> {
    spec.acquisition.check("signal")?;
    let mut rng = Rng::new(spec.seed ^ NOISE_STREAM);
    spec.acquisition.apply(&mut x, &mut rng);
    let rec = recording(
        spec.fs,
        vec![Channel::new(spec.name.clone(), spec.unit.clone(), x)],
        description,
        vec![("seed".into(), spec.seed.to_string())],
    )?;
    Ok(Synthesized {
        recording: rec,
        truth,
    })
}

/// Sensor noise draws from a stream separate from the signal's own randomness, so adding noise
/// does not change the underlying signal of a seed.
pub(crate) const NOISE_STREAM: u64 = 0x9e37_79b9_7f4a_7c15;

/// A sum of tones, x(t) = sum a_i sin(2 pi f_i t + phase_i), at t = n / fs.
///
/// ```
/// use modalkit::model::synth::{signals::SignalSpec, Tone, tones};
/// let s = tones(&SignalSpec::new(5.0, 2.0), &[Tone { frequency_hz: 3.0, amplitude: 1.0, phase_rad: 0.0 }]).unwrap();
/// assert_eq!(s.recording.len(), 10); // 3 Hz at 5 S/s: the textbook's aliasing example
/// ```
pub fn tones(spec: &SignalSpec, tones: &[Tone]) -> Result<Synthesized, ModelError> {
    let n = check_rate(spec.fs, spec.duration_s)?;
    if tones.is_empty() {
        return Err(ModelError::BadSettings("no tones given".into()));
    }
    for t in tones {
        crate::model::non_negative("tone frequency", t.frequency_hz)?;
        crate::model::finite("tone amplitude", t.amplitude)?;
        crate::model::finite("tone phase", t.phase_rad)?;
    }
    let x = (0..n)
        .map(|i| {
            let t = i as f64 / spec.fs;
            tones
                .iter()
                .map(|tone| {
                    tone.amplitude * (2.0 * PI * tone.frequency_hz * t + tone.phase_rad).sin()
                })
                .sum()
        })
        .collect();
    let desc = tones
        .iter()
        .map(|t| format!("{} Hz x {}", t.frequency_hz, t.amplitude))
        .collect::<Vec<_>>()
        .join(" + ");
    let truth = Truth {
        frequencies_hz: tones.iter().map(|t| t.frequency_hz).collect(),
        method: "closed form at the sample instants".into(),
        ..Truth::default()
    };
    finish(spec, x, format!("tones: {desc}"), truth)
}

/// A chirp a cos(phase(t)) sweeping from f0 to f1 over the record (phase 0 at t = 0, as
/// scipy.signal.chirp with phi = 0).
///
/// ```
/// use modalkit::model::synth::{signals::SignalSpec, Sweep, chirp};
/// let s = chirp(&SignalSpec::new(100.0, 10.0), 0.0, 10.0, 1.0, Sweep::Linear).unwrap();
/// assert_eq!(s.recording.channels[0].samples[0], 1.0);
/// ```
pub fn chirp(
    spec: &SignalSpec,
    f0_hz: f64,
    f1_hz: f64,
    amplitude: f64,
    sweep: Sweep,
) -> Result<Synthesized, ModelError> {
    let n = check_rate(spec.fs, spec.duration_s)?;
    crate::model::non_negative("start frequency", f0_hz)?;
    crate::model::non_negative("end frequency", f1_hz)?;
    crate::model::finite("amplitude", amplitude)?;
    // The sweep spans the record: T = time of the last sample (scipy's t1).
    let big_t = ((n - 1) as f64 / spec.fs).max(f64::MIN_POSITIVE);
    if sweep == Sweep::Logarithmic && (f0_hz <= 0.0 || f1_hz <= 0.0) {
        return Err(ModelError::BadSettings(
            "a logarithmic sweep needs start and end frequencies > 0".into(),
        ));
    }
    let x = (0..n)
        .map(|i| {
            let t = i as f64 / spec.fs;
            let phase = match sweep {
                Sweep::Linear => 2.0 * PI * (f0_hz * t + 0.5 * (f1_hz - f0_hz) * t * t / big_t),
                Sweep::Logarithmic => {
                    if (f1_hz - f0_hz).abs() <= f64::EPSILON * f0_hz {
                        2.0 * PI * f0_hz * t
                    } else {
                        let ratio = f1_hz / f0_hz;
                        2.0 * PI * f0_hz * big_t / ratio.ln() * (ratio.powf(t / big_t) - 1.0)
                    }
                }
            };
            amplitude * phase.cos()
        })
        .collect();
    let truth = Truth {
        frequencies_hz: vec![f0_hz, f1_hz],
        method: "closed form at the sample instants".into(),
        ..Truth::default()
    };
    finish(
        spec,
        x,
        format!(
            "chirp {f0_hz} -> {f1_hz} Hz ({})",
            match sweep {
                Sweep::Linear => "linear",
                Sweep::Logarithmic => "logarithmic",
            }
        ),
        truth,
    )
}

/// White Gaussian noise with the given RMS (expected one-sided PSD rms^2 / (fs/2) per Hz).
pub fn white_noise(spec: &SignalSpec, rms: f64) -> Result<Synthesized, ModelError> {
    let n = check_rate(spec.fs, spec.duration_s)?;
    crate::model::non_negative("rms", rms)?;
    let mut rng = Rng::new(spec.seed);
    let x = (0..n).map(|_| rms * rng.normal()).collect();
    let truth = Truth {
        band_hz: Some([0.0, spec.fs / 2.0]),
        method: "independent Gaussian samples".into(),
        ..Truth::default()
    };
    finish(spec, x, format!("white noise, rms {rms}"), truth)
}

/// Band-limited Gaussian noise: flat expected PSD between `f_lo` and `f_hi` (Hz), nothing
/// outside, expected mean square rms^2. One period of a periodic random signal made in the
/// frequency domain (complex Gaussian lines, inverse real FFT).
///
/// ```
/// use modalkit::model::synth::{signals::SignalSpec, band_noise};
/// let s = band_noise(&SignalSpec::new(1000.0, 16.0), 50.0, 150.0, 2.0).unwrap();
/// let x = &s.recording.channels[0].samples;
/// let ms = x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64;
/// assert!((ms.sqrt() - 2.0).abs() < 0.1);
/// ```
pub fn band_noise(
    spec: &SignalSpec,
    f_lo: f64,
    f_hi: f64,
    rms: f64,
) -> Result<Synthesized, ModelError> {
    let n = check_rate(spec.fs, spec.duration_s)?;
    let mut rng = Rng::new(spec.seed);
    let (lines, k_lo, k_hi) = band_lines(n, spec.fs, f_lo, f_hi, rms, &mut rng)?;
    let x = inverse_real(n, &lines)?;
    let df = spec.fs / n as f64;
    let truth = Truth {
        band_hz: Some([k_lo as f64 * df, k_hi as f64 * df]),
        method: "periodic random: complex Gaussian FFT lines in band, inverse FFT".into(),
        ..Truth::default()
    };
    finish(
        spec,
        x,
        format!("band noise {f_lo}..{f_hi} Hz, rms {rms}"),
        truth,
    )
}

/// Complex Gaussian lines k_lo..=k_hi of an n-point real spectrum with E[x^2] = rms^2 under the
/// unnormalized inverse transform; returns the lines and the line range.
pub(crate) fn band_lines(
    n: usize,
    fs: f64,
    f_lo: f64,
    f_hi: f64,
    rms: f64,
    rng: &mut Rng,
) -> Result<(Vec<Complex64>, usize, usize), ModelError> {
    crate::model::non_negative("rms", rms)?;
    crate::model::non_negative("band start", f_lo)?;
    crate::model::positive("band end", f_hi)?;
    let df = fs / n as f64;
    let half = n / 2;
    // Lines strictly between DC and Nyquist (both must be real for a real signal).
    let k_lo = ((f_lo / df).ceil() as usize).max(1);
    let k_hi =
        ((f_hi / df).floor() as usize).min(if n.is_multiple_of(2) { half - 1 } else { half });
    if f_hi <= f_lo || k_hi < k_lo {
        return Err(ModelError::BadSettings(format!(
            "band {f_lo}..{f_hi} Hz holds no frequency line (resolution {df} Hz, Nyquist {} Hz)",
            fs / 2.0
        )));
    }
    let count = (k_hi - k_lo + 1) as f64;
    // Each line contributes 2 |X_k|^2 to the mean square: sigma^2 = rms^2 / (2 count), split
    // equally between real and imaginary parts.
    let sigma = rms / (2.0 * count).sqrt() / 2f64.sqrt();
    let mut lines = vec![Complex64::new(0.0, 0.0); half + 1];
    for line in lines.iter_mut().take(k_hi + 1).skip(k_lo) {
        *line = Complex64::new(sigma * rng.normal(), sigma * rng.normal());
    }
    Ok((lines, k_lo, k_hi))
}

/// Unnormalized inverse real FFT: x_n = sum over all k of X_k e^(2 pi j k n / N).
pub(crate) fn inverse_real(n: usize, lines: &[Complex64]) -> Result<Vec<f64>, ModelError> {
    let mut planner = RealFftPlanner::<f64>::new();
    let plan = planner.plan_fft_inverse(n);
    let mut spectrum = lines.to_vec();
    let mut out = plan.make_output_vec();
    plan.process(&mut spectrum, &mut out)
        .map_err(|e| ModelError::BadSettings(format!("inverse FFT failed: {e}")))?;
    Ok(out)
}
