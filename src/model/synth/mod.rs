//! Synthesized recordings with known answers: tones, chirps, noise, free decays, hammer tests
//! and random (shaker) tests, as [`Recording`]s, with the true parameters alongside.
//!
//! Every generator is deterministic for a given seed. Exactness:
//! - Free decays are the closed-form responses at the sample instants (modal superposition, or
//!   the state transition e^(A dt) for non-proportional damping): exact.
//! - Hammer tests use an exact first-order-hold discretization (the force is piecewise linear
//!   between grid points; per-mode 2x2 transition matrices for proportional damping, the full
//!   state space otherwise), on a grid `oversample` x finer than fs while a pulse is on and one
//!   step per sample between pulses (zero force: exact). The response equals the convolution
//!   of the half-sine force with the impulse response up to the piecewise-linear approximation
//!   of the pulse on the fine grid (relative error ~ (pi dt_fine / T_pulse)^2 / 12, a few 1e-6
//!   with the defaults).
//! - Random tests are computed in the frequency domain: the force is one period of a periodic,
//!   band-limited Gaussian noise and each response line is H(j w_k) F_k, so the response is the
//!   exact periodic steady state and its PSD is |H|^2 times the force PSD with no
//!   discretization error at any frequency (no start-up transient either).

use rand_core::{Rng as _, SeedableRng};
use rand_pcg::Pcg64;
use serde::Serialize;

use super::ModelError;
use super::mdof::{Mdof, Modes, ShapeNormalization};
use crate::{Channel, Recording, Source};

mod ambient;
mod roving;
pub mod signals;
mod structural;

pub use ambient::{AmbientTest, HarmonicForce, ambient};
pub use roving::{RovingHammerTest, roving_hammer};
pub use signals::{SignalSpec, Sweep, Tone, band_noise, chirp, tones, white_noise};
pub use structural::{
    DEFAULT_OVERSAMPLE, DecayRecord, DoubleHit, HammerTest, RandomTest, forced_response, hammer,
    mdof_decay, random, sdof_decay,
};

/// What a response channel measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ResponseKind {
    /// Displacement, m.
    Displacement,
    /// Velocity, m/s.
    Velocity,
    /// Acceleration, m/s^2.
    Acceleration,
}

impl ResponseKind {
    /// SI unit of the channel.
    pub fn unit(self) -> &'static str {
        match self {
            ResponseKind::Displacement => "m",
            ResponseKind::Velocity => "m/s",
            ResponseKind::Acceleration => "m/s^2",
        }
    }

    /// Channel name prefix: `disp`, `vel`, `acc` (followed by the 1-based DOF number).
    pub fn prefix(self) -> &'static str {
        match self {
            ResponseKind::Displacement => "disp",
            ResponseKind::Velocity => "vel",
            ResponseKind::Acceleration => "acc",
        }
    }

    /// The FRF form response / force has for this kind.
    pub fn frf_form(self) -> super::FrfForm {
        match self {
            ResponseKind::Displacement => super::FrfForm::Receptance,
            ResponseKind::Velocity => super::FrfForm::Mobility,
            ResponseKind::Acceleration => super::FrfForm::Accelerance,
        }
    }

    /// The kind's name in settings: `displacement`, `velocity` or `acceleration`.
    pub fn name(self) -> &'static str {
        match self {
            ResponseKind::Displacement => "displacement",
            ResponseKind::Velocity => "velocity",
            ResponseKind::Acceleration => "acceleration",
        }
    }
}

/// Its [`name`](ResponseKind::name).
impl std::fmt::Display for ResponseKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// `displacement`, `velocity` or `acceleration` (or `disp`/`d`, `vel`/`v`, `acc`/`a`), in any
/// case.
///
/// ```
/// use modalkit::model::synth::ResponseKind;
/// assert_eq!("acc".parse::<ResponseKind>(), Ok(ResponseKind::Acceleration));
/// assert!("force".parse::<ResponseKind>().is_err());
/// ```
impl std::str::FromStr for ResponseKind {
    type Err = String;
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        match text.trim().to_ascii_lowercase().as_str() {
            "displacement" | "disp" | "d" => Ok(ResponseKind::Displacement),
            "velocity" | "vel" | "v" => Ok(ResponseKind::Velocity),
            "acceleration" | "acc" | "a" => Ok(ResponseKind::Acceleration),
            _ => Err(format!(
                "unknown response kind '{text}': use displacement, velocity or acceleration"
            )),
        }
    }
}

/// A mode as it really is in the synthesized system.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct TrueMode {
    /// Undamped natural frequency, Hz.
    pub natural_frequency_hz: f64,
    /// Undamped natural frequency, rad/s.
    pub natural_frequency_rad_s: f64,
    /// `None` for rigid-body modes.
    pub zeta: Option<f64>,
    /// Max-normalized (largest component +1) over all DOFs.
    pub shape: Vec<f64>,
    /// Whether it is a rigid-body (zero-frequency) mode.
    pub rigid_body: bool,
}

/// One hammer hit as it was made.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct TrueHit {
    /// Time the pulse starts, s.
    pub start_s: f64,
    /// Peak of the half-sine pulse, N.
    pub peak_force_n: f64,
    /// Start of a second, accidental impact within this hit, if any.
    pub double_hit_start_s: Option<f64>,
    /// True when the recorded force was clipped at the sensor range during this hit.
    pub force_clipped: bool,
}

/// The true parameters of a synthesized record.
#[derive(Debug, Clone, PartialEq, Serialize, Default, schemars::JsonSchema)]
pub struct Truth {
    /// Modes of the structure (empty for plain signals).
    pub modes: Vec<TrueMode>,
    /// 1-based DOF the force acts on.
    pub excitation_dof: Option<usize>,
    /// 1-based DOFs of the response channels, in channel order.
    pub response_dofs: Vec<usize>,
    /// Displacement, velocity or acceleration.
    pub response_kind: Option<ResponseKind>,
    /// The hammer hits, in time order.
    pub hits: Vec<TrueHit>,
    /// One-sided force PSD in N^2/Hz inside the excitation band (random tests).
    pub force_psd_n2_per_hz: Option<f64>,
    /// Excitation band (random tests), Hz.
    pub band_hz: Option<[f64; 2]>,
    /// For signals: the tones' or sweep's frequencies, Hz.
    pub frequencies_hz: Vec<f64>,
    /// Method of computing the response (for the record).
    pub method: String,
}

/// A synthesized recording with its true parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Synthesized {
    /// The synthesized channels.
    pub recording: Recording,
    /// What a correct analysis should find.
    pub truth: Truth,
}

/// What the data acquisition does to the clean signals: sensor noise, overload clipping and
/// quantization. Applied per channel in that order: clip at the sensor range, add noise,
/// quantize to `bits` over the full scale (the range, or the channel's largest magnitude).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Acquisition {
    /// RMS of white Gaussian noise added, in the channel's unit.
    pub noise_rms: f64,
    /// Sensor range: samples beyond +-range are clipped (overload).
    pub range: Option<f64>,
    /// ADC bits (2..=32).
    pub quantization_bits: Option<u32>,
}

/// Largest ADC resolution accepted (beyond this quantization is below f64 rounding of typical
/// signals).
const MAX_BITS: u32 = 32;

impl Acquisition {
    fn check(&self, what: &str) -> Result<(), ModelError> {
        if !(self.noise_rms.is_finite() && self.noise_rms >= 0.0) {
            return Err(ModelError::BadSettings(format!(
                "{what} noise RMS must be >= 0, got {}",
                self.noise_rms
            )));
        }
        if let Some(r) = self.range
            && !(r.is_finite() && r > 0.0)
        {
            return Err(ModelError::BadSettings(format!(
                "{what} range must be > 0, got {r}"
            )));
        }
        if let Some(b) = self.quantization_bits
            && !(2..=MAX_BITS).contains(&b)
        {
            return Err(ModelError::BadSettings(format!(
                "quantization bits must be 2..={MAX_BITS}, got {b}"
            )));
        }
        Ok(())
    }

    /// Applies clipping, noise and quantization to `x`; returns whether anything was clipped.
    fn apply(&self, x: &mut [f64], rng: &mut Rng) -> bool {
        let mut clipped = false;
        if let Some(r) = self.range {
            for v in x.iter_mut() {
                if v.abs() > r {
                    *v = v.clamp(-r, r);
                    clipped = true;
                }
            }
        }
        if self.noise_rms > 0.0 {
            for v in x.iter_mut() {
                *v += self.noise_rms * rng.normal();
            }
        }
        if let Some(bits) = self.quantization_bits {
            let full_scale = self
                .range
                .unwrap_or_else(|| x.iter().fold(0.0f64, |m, v| m.max(v.abs())));
            quantize(x, bits, full_scale);
        }
        clipped
    }
}

/// Rounds to a `bits`-bit ADC over [-full_scale, full_scale): step 2 full_scale / 2^bits,
/// codes clamped to the ADC's range (the most positive code is full_scale - step).
///
/// ```
/// let mut x = vec![0.26, -1.5, 0.99];
/// modalkit::model::synth::quantize(&mut x, 3, 1.0); // step 0.25
/// assert_eq!(x, vec![0.25, -1.0, 0.75]);
/// ```
pub fn quantize(x: &mut [f64], bits: u32, full_scale: f64) {
    if !(full_scale.is_finite() && full_scale > 0.0) || bits == 0 {
        return;
    }
    let step = 2.0 * full_scale / 2f64.powi(bits.min(MAX_BITS) as i32);
    for v in x.iter_mut() {
        *v = ((*v / step).round() * step).clamp(-full_scale, full_scale - step);
    }
}

/// Deterministic random numbers for synthesis (PCG64 seeded from a u64).
pub(crate) struct Rng(Pcg64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(Pcg64::seed_from_u64(seed))
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        // 53 random bits into the mantissa.
        (self.0.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Standard normal (Box-Muller).
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform(); // (0, 1]
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// The true modes of a system for [`Truth`].
pub fn true_modes(modes: &Modes) -> Vec<TrueMode> {
    (0..modes.len())
        .map(|i| TrueMode {
            natural_frequency_hz: modes.natural_frequency_hz[i],
            natural_frequency_rad_s: modes.natural_frequency_rad_s[i],
            zeta: modes.zeta[i],
            shape: modes.shape(i, ShapeNormalization::MaxAbs),
            rigid_body: modes.rigid_body[i],
        })
        .collect()
}

pub(crate) fn check_rate(fs: f64, duration_s: f64) -> Result<usize, ModelError> {
    super::positive("sample rate", fs)?;
    super::positive("duration", duration_s)?;
    let n = (fs * duration_s).round();
    if !(2.0..=MAX_SAMPLES).contains(&n) {
        return Err(ModelError::BadSettings(format!(
            "{n} samples ({duration_s} s at {fs} Hz): need 2..={MAX_SAMPLES}"
        )));
    }
    Ok(n as usize)
}

/// Largest record synthesized in one go (about 1 GB of f64 per 1e8 samples per channel).
const MAX_SAMPLES: f64 = 1e8;

pub(crate) fn recording(
    fs: f64,
    channels: Vec<Channel>,
    description: String,
    metadata: Vec<(String, String)>,
) -> Result<Recording, ModelError> {
    let mut rec = Recording::new(
        fs,
        channels,
        Source {
            path: None,
            format: "synth".into(),
            description,
        },
    )
    .map_err(|e| ModelError::BadSettings(e.to_string()))?;
    rec.metadata = metadata;
    Ok(rec)
}

pub(crate) fn check_dofs(system: &Mdof, dofs: &[usize]) -> Result<(), ModelError> {
    if dofs.is_empty() {
        return Err(ModelError::BadSettings("no response DOFs given".into()));
    }
    for &d in dofs {
        system.check_dof(d)?;
    }
    Ok(())
}
