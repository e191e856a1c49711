//! `synth <kind>`: a synthesized recording (tone, chirp, noise, free decay, hammer test,
//! random test) with its true parameters, encoded as the bytes of a CSV or WAV file.
//!
//! The command does not write the file: the front end places [`SynthOutput::bytes`] where the
//! user asked (the CLI through `modalkit::output`, whole or not at all). A WAV file holds each
//! channel scaled to full scale 1.0 (its largest magnitude); the factors that convert back to
//! engineering units are in the document's `output.wav_scale`.
//!
//! Setting names (in messages and hints) are the request's field names: `fs`, `duration`,
//! `freq`, `masses`, `hit`, ...

use std::f64::consts::PI;
use std::path::Path;

use schemars::JsonSchema;
use serde::{Serialize, Serializer};

#[cfg(feature = "cli")]
use super::flags;
use super::{CommandError, Envelope, Inputs};
use crate::Recording;
use crate::io::{WavEncoding, write_csv, write_wav_to};
use crate::model::spring_mass_chain;
use crate::model::synth::{
    self, Acquisition, DoubleHit, HammerTest, RandomTest, ResponseKind, SignalSpec, Sweep,
    Synthesized, Tone,
};
use crate::model::{Mdof, ModelError, Sdof};

/// Default top of a random test's band as a fraction of fs: below Nyquist with room for an
/// anti-alias filter's transition band, as analysers do (0.4 fs ~ 2.56 samples per Hz).
pub const DEFAULT_BAND_FRACTION: f64 = 0.4;

/// What to synthesize, with the settings every kind shares and the file to encode.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthRequest {
    /// The signal or test and its own settings.
    pub signal: Signal,
    /// Sample rate, seed and quantization.
    pub common: Common,
    /// The output's name as the document reports it (`output.path`).
    pub path: String,
    /// The file format to encode.
    pub format: FileFormat,
}

/// The settings every kind takes (JSON: `fs_hz`, `seed`, `bits` in `settings`). With the
/// `cli` feature these (and each kind's settings) are the flags of `modalkit synth <kind>`;
/// their docs are its `--help`. Serialized: the field order is the JSON's.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct Common {
    /// Sample rate in Hz.
    #[serde(rename = "fs_hz")]
    #[cfg_attr(feature = "cli", arg(long, value_name = "HZ", default_value_t = Common::default().fs))]
    pub fs: f64,
    /// Random seed (the same seed gives the same file).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = Common::default().seed))]
    pub seed: u64,
    /// Quantize every channel to N bits over its range (or its largest magnitude).
    #[cfg_attr(feature = "cli", arg(long, value_name = "N"))]
    pub bits: Option<u32>,
}

impl Default for Common {
    fn default() -> Self {
        Common {
            fs: 1000.0,
            seed: 0,
            bits: None,
        }
    }
}

/// The file a synthesized record is encoded as.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileFormat {
    /// A time column and one column per channel, `name[unit]` headers.
    Csv,
    /// WAV with this encoding, each channel scaled to full scale 1.0.
    Wav(WavEncoding),
}

/// The kind of file an output name asks for, by its extension (`.csv` or `.wav`, any case).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileKind {
    /// `.csv`.
    Csv,
    /// `.wav`.
    Wav,
}

/// The file kind of `path` from its extension; anything but `.csv` and `.wav` is refused.
///
/// ```
/// use modalkit::commands::synth::{file_kind, FileKind};
/// assert_eq!(file_kind("out/TONE.WAV".as_ref()).unwrap(), FileKind::Wav);
/// assert!(file_kind("tone.txt".as_ref()).is_err());
/// ```
pub fn file_kind(path: &Path) -> Result<FileKind, CommandError> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    match ext.as_str() {
        "csv" => Ok(FileKind::Csv),
        "wav" => Ok(FileKind::Wav),
        _ => Err(CommandError::Data {
            message: format!("cannot tell the output format of '{}'", path.display()),
            hint: Some("name the output FILE.csv or FILE.wav".into()),
        }),
    }
}

/// The signal or test to synthesize. Serializes (flattened) as the kind's own `settings` keys.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[serde(untagged)]
pub enum Signal {
    /// A tone or a sum of tones.
    Tone(ToneParams),
    /// A linear or logarithmic sweep.
    Chirp(ChirpParams),
    /// White or band-limited Gaussian noise.
    Noise(NoiseParams),
    /// An SDOF free decay.
    Decay(DecayParams),
    /// A hammer test on a chain or an SDOF.
    Hammer(HammerParams),
    /// A random (shaker) test on a chain or an SDOF.
    Random(RandomParams),
}

impl Signal {
    /// The kind's name: `tone`, `chirp`, `noise`, `decay`, `hammer` or `random`.
    pub fn kind(&self) -> &'static str {
        match self {
            Signal::Tone(_) => "tone",
            Signal::Chirp(_) => "chirp",
            Signal::Noise(_) => "noise",
            Signal::Decay(_) => "decay",
            Signal::Hammer(_) => "hammer",
            Signal::Random(_) => "random",
        }
    }
}

/// Name, unit and noise of a plain signal's one channel.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct ChannelParams {
    /// Channel name.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = ChannelParams::default().name))]
    pub name: String,
    /// Channel unit (e.g. V, g, m/s^2).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = ChannelParams::default().unit))]
    pub unit: String,
    /// RMS of white Gaussian noise added (in the channel's unit).
    #[serde(rename = "noise_rms")]
    #[cfg_attr(feature = "cli", arg(long, value_name = "RMS",
        default_value_t = ChannelParams::default().noise))]
    pub noise: f64,
}

impl Default for ChannelParams {
    fn default() -> Self {
        ChannelParams {
            name: "signal".into(),
            unit: String::new(),
            noise: 0.0,
        }
    }
}

/// A sum of tones a sin(2 pi f t + phase).
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct ToneParams {
    /// Frequencies in Hz, comma-separated.
    #[serde(rename = "freq_hz")]
    #[cfg_attr(
        feature = "cli",
        arg(long, value_name = "HZ,...", value_delimiter = ',', required = true)
    )]
    pub freq: Vec<f64>,
    /// Amplitudes, one per tone (the last repeats). Default 1.
    #[cfg_attr(
        feature = "cli",
        arg(long, value_name = "A,...", value_delimiter = ',')
    )]
    pub amplitude: Vec<f64>,
    /// Phases in degrees, one per tone (the last repeats). Default 0.
    #[serde(rename = "phase_deg")]
    #[cfg_attr(
        feature = "cli",
        arg(long, value_name = "DEG,...", value_delimiter = ',')
    )]
    pub phase: Vec<f64>,
    /// Record length in seconds.
    #[serde(rename = "duration_s")]
    #[cfg_attr(feature = "cli", arg(long, value_name = "S",
        default_value_t = ToneParams::new(Vec::new()).duration))]
    pub duration: f64,
    /// The channel.
    #[serde(flatten)]
    #[cfg_attr(feature = "cli", command(flatten))]
    pub channel: ChannelParams,
}

impl ToneParams {
    /// Tones at `freq` (Hz) with the other settings' defaults: amplitude 1, phase 0, 1 s.
    ///
    /// ```
    /// let p = modalkit::commands::synth::ToneParams::new(vec![50.0, 120.0]);
    /// assert_eq!(p.duration, 1.0);
    /// ```
    pub fn new(freq: Vec<f64>) -> Self {
        ToneParams {
            freq,
            amplitude: Vec::new(),
            phase: Vec::new(),
            duration: 1.0,
            channel: ChannelParams::default(),
        }
    }
}

/// A sweep a cos(phase(t)) from `f0` to `f1` over the record.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct ChirpParams {
    /// Start frequency, Hz.
    #[serde(rename = "f0_hz")]
    #[cfg_attr(feature = "cli", arg(long, value_name = "HZ"))]
    pub f0: f64,
    /// End frequency, Hz.
    #[serde(rename = "f1_hz")]
    #[cfg_attr(feature = "cli", arg(long, value_name = "HZ"))]
    pub f1: f64,
    /// Amplitude.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = ChirpParams::new(0.0, 0.0).amplitude))]
    pub amplitude: f64,
    /// Sweep law.
    // JSON: `linear` or `log`.
    #[serde(serialize_with = "sweep_name")]
    #[schemars(with = "SweepName")]
    #[cfg_attr(feature = "cli", arg(long, default_value_t = ChirpParams::new(0.0, 0.0).sweep,
        value_parser = flags::one_of::<Sweep>(&["linear", "log"])))]
    pub sweep: Sweep,
    /// Record length in seconds.
    #[serde(rename = "duration_s")]
    #[cfg_attr(feature = "cli", arg(long, value_name = "S",
        default_value_t = ChirpParams::new(0.0, 0.0).duration))]
    pub duration: f64,
    /// The channel.
    #[serde(flatten)]
    #[cfg_attr(feature = "cli", command(flatten))]
    pub channel: ChannelParams,
}

impl ChirpParams {
    /// A sweep from `f0` to `f1` (Hz) with the other settings' defaults: amplitude 1, linear,
    /// 10 s.
    ///
    /// ```
    /// let p = modalkit::commands::synth::ChirpParams::new(0.0, 10.0);
    /// assert_eq!(p.duration, 10.0);
    /// ```
    pub fn new(f0: f64, f1: f64) -> Self {
        ChirpParams {
            f0,
            f1,
            amplitude: 1.0,
            sweep: Sweep::Linear,
            duration: 10.0,
            channel: ChannelParams::default(),
        }
    }
}

/// White Gaussian noise, or band-limited noise (flat PSD inside the band, nothing outside).
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct NoiseParams {
    /// RMS of the noise.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = NoiseParams::default().rms))]
    pub rms: f64,
    /// Band-limit to LO:HI Hz (flat PSD inside, nothing outside; at most fs/2). Default: white.
    // [lo, hi]; JSON "LO:HI".
    #[serde(rename = "band_hz", serialize_with = "band_text")]
    #[schemars(with = "Option<String>")]
    #[cfg_attr(feature = "cli", arg(long, value_name = "LO:HI", value_parser = flags::parse_band))]
    pub band: Option<[f64; 2]>,
    /// Record length in seconds.
    #[serde(rename = "duration_s")]
    #[cfg_attr(feature = "cli", arg(long, value_name = "S",
        default_value_t = NoiseParams::default().duration))]
    pub duration: f64,
    /// The channel.
    #[serde(flatten)]
    #[cfg_attr(feature = "cli", command(flatten))]
    pub channel: ChannelParams,
}

impl Default for NoiseParams {
    fn default() -> Self {
        NoiseParams {
            rms: 1.0,
            band: None,
            duration: 10.0,
            channel: ChannelParams::default(),
        }
    }
}

/// SDOF free decay from `x0`, `v0` (closed form).
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct DecayParams {
    /// Natural frequency f_n in Hz.
    #[serde(rename = "freq_hz")]
    #[cfg_attr(feature = "cli", arg(long, value_name = "HZ"))]
    pub freq: f64,
    /// Damping ratio zeta.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = DecayParams::new(0.0).zeta))]
    pub zeta: f64,
    /// Mass in kg (sets k = m (2 pi f_n)^2 and c).
    #[serde(rename = "mass_kg")]
    #[cfg_attr(feature = "cli", arg(long, value_name = "KG",
        default_value_t = DecayParams::new(0.0).mass))]
    pub mass: f64,
    /// Initial displacement, m.
    #[serde(rename = "x0_m")]
    #[cfg_attr(feature = "cli", arg(long, default_value_t = DecayParams::new(0.0).x0))]
    pub x0: f64,
    /// Initial velocity, m/s.
    #[serde(rename = "v0_m_s")]
    #[cfg_attr(feature = "cli", arg(long, default_value_t = DecayParams::new(0.0).v0))]
    pub v0: f64,
    /// What the sensor measures: displacement, velocity or acceleration.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = DecayParams::new(0.0).kind,
        value_parser = flags::parsed::<ResponseKind>))]
    pub kind: ResponseKind,
    /// RMS of white noise added, in the response unit.
    #[serde(rename = "noise_rms")]
    #[cfg_attr(feature = "cli", arg(long, value_name = "RMS",
        default_value_t = DecayParams::new(0.0).noise))]
    pub noise: f64,
    /// Record length in seconds.
    #[serde(rename = "duration_s")]
    #[cfg_attr(feature = "cli", arg(long, value_name = "S",
        default_value_t = DecayParams::new(0.0).duration))]
    pub duration: f64,
}

impl DecayParams {
    /// A decay at `freq` (Hz) with the other settings' defaults: zeta 0.02, 1 kg, x0 1 mm at
    /// rest, displacement, no noise, 5 s.
    ///
    /// ```
    /// let p = modalkit::commands::synth::DecayParams::new(12.0);
    /// assert_eq!((p.zeta, p.x0, p.duration), (0.02, 0.001, 5.0));
    /// ```
    pub fn new(freq: f64) -> Self {
        DecayParams {
            freq,
            zeta: 0.02,
            mass: 1.0,
            x0: 0.001,
            v0: 0.0,
            kind: ResponseKind::Displacement,
            noise: 0.0,
            duration: 5.0,
        }
    }
}

/// The structure of a hammer or random test and its sensors: a spring-mass chain (`masses`
/// and `springs`) or an SDOF (`freq`, `mass`). DOFs count from 1.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct StructureParams {
    /// Chain masses in kg, comma-separated.
    #[serde(rename = "masses_kg")]
    #[cfg_attr(
        feature = "cli",
        arg(
            long,
            value_name = "M1,M2,...",
            value_delimiter = ',',
            requires = "springs"
        )
    )]
    pub masses: Option<Vec<f64>>,
    /// Chain springs in N/m: n-1 (free-free), n (fixed-free) or n+1 (fixed-fixed) for n masses.
    #[serde(rename = "springs_n_per_m")]
    #[cfg_attr(
        feature = "cli",
        arg(long, value_name = "K1,K2,...", value_delimiter = ',')
    )]
    pub springs: Option<Vec<f64>>,
    /// SDOF natural frequency in Hz instead of a chain.
    #[serde(rename = "freq_hz")]
    #[cfg_attr(
        feature = "cli",
        arg(long, value_name = "HZ", conflicts_with = "masses")
    )]
    pub freq: Option<f64>,
    /// SDOF mass in kg (with `freq`).
    #[serde(rename = "mass_kg")]
    #[cfg_attr(feature = "cli", arg(long, value_name = "KG",
        default_value_t = StructureParams::default().mass))]
    pub mass: f64,
    /// Modal damping ratios, one per mode (the last repeats).
    #[cfg_attr(feature = "cli", arg(long, value_name = "Z1,...", value_delimiter = ',',
        default_values_t = StructureParams::default().zeta))]
    pub zeta: Vec<f64>,
    /// DOF that is excited (1-based).
    #[serde(rename = "hit_dof")]
    #[cfg_attr(feature = "cli", arg(long, value_name = "DOF",
        default_value_t = StructureParams::default().hit))]
    pub hit: usize,
    /// Response DOFs (1-based, comma-separated). Default: all.
    #[serde(rename = "response_dofs")]
    #[cfg_attr(
        feature = "cli",
        arg(long, value_name = "DOF,...", value_delimiter = ',')
    )]
    pub response: Option<Vec<usize>>,
    /// What the response sensors measure: displacement, velocity or acceleration.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = StructureParams::default().kind,
        value_parser = flags::parsed::<ResponseKind>))]
    pub kind: ResponseKind,
    /// RMS noise on the force channel, N.
    #[serde(rename = "force_noise_n")]
    #[cfg_attr(feature = "cli", arg(long, value_name = "N",
        default_value_t = StructureParams::default().force_noise))]
    pub force_noise: f64,
    /// RMS noise on the response channels, in their unit.
    #[cfg_attr(feature = "cli", arg(long, value_name = "RMS",
        default_value_t = StructureParams::default().response_noise))]
    pub response_noise: f64,
    /// Force sensor range, N: the recorded force clips beyond it (overload).
    #[serde(rename = "force_range_n")]
    #[cfg_attr(feature = "cli", arg(long, value_name = "N"))]
    pub force_range: Option<f64>,
    /// Response sensor range, in the response unit.
    #[cfg_attr(feature = "cli", arg(long, value_name = "R"))]
    pub response_range: Option<f64>,
}

impl Default for StructureParams {
    fn default() -> Self {
        StructureParams {
            masses: None,
            springs: None,
            freq: None,
            mass: 1.0,
            zeta: vec![0.02],
            hit: 1,
            response: None,
            kind: ResponseKind::Acceleration,
            force_noise: 0.0,
            response_noise: 0.0,
            force_range: None,
            response_range: None,
        }
    }
}

/// A hammer test: half-sine force pulses on one DOF, several hits in one record.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct HammerParams {
    /// The structure and sensors.
    #[cfg_attr(feature = "cli", command(flatten))]
    pub structure: StructureParams,
    /// Number of hits in the record.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = HammerParams::default().hits))]
    pub hits: usize,
    /// Nominal peak force, N.
    #[serde(rename = "peak_force_n")]
    #[cfg_attr(feature = "cli", arg(long, value_name = "N",
        default_value_t = HammerParams::default().peak_force))]
    pub peak_force: f64,
    /// Random variation of each hit's peak, +- fraction.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = HammerParams::default().variation))]
    pub variation: f64,
    /// Half-sine pulse duration, s (hard tip: short pulse, wide band).
    #[serde(rename = "pulse_s")]
    #[cfg_attr(feature = "cli", arg(long, value_name = "S",
        default_value_t = HammerParams::default().pulse))]
    pub pulse: f64,
    /// Time between hits, s. Default: until the slowest mode has decayed 60 dB.
    #[serde(rename = "spacing_s")]
    #[cfg_attr(feature = "cli", arg(long, value_name = "S"))]
    pub spacing: Option<f64>,
    /// A double hit HIT:DELAY_S:RATIO on hit number HIT (1-based), e.g. 3:0.004:0.5.
    // Held 0-based ([`DoubleHit::hit`]); its JSON and text count from 1.
    #[serde(serialize_with = "double_hit_text")]
    #[schemars(with = "Option<String>")]
    #[cfg_attr(feature = "cli", arg(long, value_name = "HIT:DELAY:RATIO",
        value_parser = flags::parsed::<DoubleHit>))]
    pub double_hit: Option<DoubleHit>,
}

impl Default for HammerParams {
    fn default() -> Self {
        HammerParams {
            structure: StructureParams::default(),
            hits: 5,
            peak_force: 100.0,
            variation: 0.2,
            pulse: 0.002,
            spacing: None,
            double_hit: None,
        }
    }
}

/// A random (shaker) test: band-limited Gaussian force on one DOF.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct RandomParams {
    /// The structure and sensors.
    #[cfg_attr(feature = "cli", command(flatten))]
    pub structure: StructureParams,
    /// RMS of the force, N.
    #[serde(rename = "force_rms_n")]
    #[cfg_attr(feature = "cli", arg(long, value_name = "N",
        default_value_t = RandomParams::default().force_rms))]
    pub force_rms: f64,
    /// Excitation band LO:HI in Hz (at most fs/2). Default: up to 0.4 fs.
    // [lo, hi], JSON "LO:HI"; the default's top is DEFAULT_BAND_FRACTION fs.
    #[serde(rename = "band_hz", serialize_with = "band_text")]
    #[schemars(with = "Option<String>")]
    #[cfg_attr(feature = "cli", arg(long, value_name = "LO:HI", value_parser = flags::parse_band))]
    pub band: Option<[f64; 2]>,
    /// Record length in seconds.
    #[serde(rename = "duration_s")]
    #[cfg_attr(feature = "cli", arg(long, value_name = "S",
        default_value_t = RandomParams::default().duration))]
    pub duration: f64,
}

impl Default for RandomParams {
    fn default() -> Self {
        RandomParams {
            structure: StructureParams::default(),
            force_rms: 10.0,
            band: None,
            duration: 60.0,
        }
    }
}

/// The JSON names of [`Sweep`] (for the schema).
#[derive(JsonSchema)]
#[serde(rename_all = "lowercase")]
#[allow(dead_code)]
enum SweepName {
    Linear,
    Log,
}

fn sweep_name<S: Serializer>(sweep: &Sweep, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(sweep.name())
}

fn band_text<S: Serializer>(band: &Option<[f64; 2]>, s: S) -> Result<S::Ok, S::Error> {
    match band {
        Some([lo, hi]) => s.serialize_str(&format!("{lo}:{hi}")),
        None => s.serialize_none(),
    }
}

fn double_hit_text<S: Serializer>(d: &Option<DoubleHit>, s: S) -> Result<S::Ok, S::Error> {
    match d {
        Some(d) => s.collect_str(d),
        None => s.serialize_none(),
    }
}

/// The `settings` object: the kind's settings, then `fs_hz`, `seed`, `bits`.
#[derive(Debug, Serialize, JsonSchema)]
pub struct SynthSettings<'a> {
    #[serde(flatten)]
    signal: &'a Signal,
    #[serde(flatten)]
    common: &'a Common,
}

/// The encoded file as the document describes it (`output`).
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct FileDescription {
    /// The output's name.
    pub path: String,
    /// `csv` or `wav`.
    pub format: &'static str,
    /// WAV only: the encoding (`int16`, `int24`, `int32`, `float32`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub encoding: Option<String>,
    /// WAV only: per channel, the factor a stored sample is multiplied by to give the value in
    /// the channel's unit (its largest magnitude, or 1 for a silent channel).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wav_scale: Option<Vec<f64>>,
    /// WAV only: the channel names, comma-separated (WAV has no header for them).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub names: Option<String>,
    /// WAV only: the channel units, comma-separated.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub units: Option<String>,
}

/// A synthesized record, encoded.
#[derive(Debug, Clone)]
pub struct SynthOutput {
    /// The request's signal and shared settings (the document's `settings`).
    pub signal: Signal,
    /// Sample rate, seed, bits.
    pub common: Common,
    /// The record and its true parameters.
    pub synthesized: Synthesized,
    /// The file's description.
    pub file: FileDescription,
    /// The file's bytes.
    pub bytes: Vec<u8>,
}

/// Synthesizes the record and encodes it.
///
/// ```
/// use modalkit::commands::synth::*;
/// let req = SynthRequest {
///     signal: Signal::Tone(ToneParams::new(vec![50.0])),
///     common: Common::default(),
///     path: "tone.csv".into(),
///     format: FileFormat::Csv,
/// };
/// let out = run(&req).unwrap();
/// assert_eq!(out.synthesized.recording.len(), 1000);
/// assert!(out.bytes.starts_with(b"# sample_rate: 1000\n"));
/// assert_eq!(out.to_json().unwrap()["command"], "synth tone");
/// ```
pub fn run(req: &SynthRequest) -> Result<SynthOutput, CommandError> {
    let c = &req.common;
    check_nyquist(&req.signal, c.fs)?;
    let synthesized = match &req.signal {
        Signal::Tone(p) => tone(p, c),
        Signal::Chirp(p) => synth::chirp(
            &spec(c, p.duration, &p.channel),
            p.f0,
            p.f1,
            p.amplitude,
            p.sweep,
        )
        .map_err(|e| model_error(e, SIGNAL_HINT)),
        Signal::Noise(p) => noise(p, c),
        Signal::Decay(p) => decay(p, c),
        Signal::Hammer(p) => hammer(p, c),
        Signal::Random(p) => random(p, c),
    }?;
    let (file, bytes) = encode(&synthesized.recording, &req.path, req.format)?;
    Ok(SynthOutput {
        signal: req.signal.clone(),
        common: req.common.clone(),
        synthesized,
        file,
        bytes,
    })
}

/// Refuses a band or sweep end above the Nyquist frequency: the synthesizers would quietly clip
/// a band there (and a sweep would alias), so the record would not hold what was asked for.
/// A tone above Nyquist stays allowed: showing its alias is what `synth tone` is for.
fn check_nyquist(signal: &Signal, fs: f64) -> Result<(), CommandError> {
    let nyquist = fs / 2.0;
    // A bad `fs` itself is the synthesizer's error (it names `fs`).
    if !(fs.is_finite() && fs > 0.0) {
        return Ok(());
    }
    let above = |setting: &'static str, what: String, hz: f64| {
        if hz > nyquist {
            Err(CommandError::setting(
                setting,
                format!("{what} reaches above the Nyquist frequency {nyquist} Hz (fs {fs} Hz)"),
                format!(
                    "keep `{setting}` at or below fs/2 = {nyquist} Hz, or raise `fs` to more than \
                     twice its top"
                ),
            ))
        } else {
            Ok(())
        }
    };
    match signal {
        Signal::Noise(NoiseParams {
            band: Some([lo, hi]),
            ..
        })
        | Signal::Random(RandomParams {
            band: Some([lo, hi]),
            ..
        }) => above("band", format!("{lo}:{hi} Hz"), lo.max(*hi)),
        Signal::Chirp(p) => {
            above("f0", format!("{} Hz", p.f0), p.f0)?;
            above("f1", format!("{} Hz", p.f1), p.f1)
        }
        _ => Ok(()),
    }
}

const SIGNAL_HINT: &str = "check `fs` (Hz, > 0), `duration` (s, > 0) and the signal's parameters";

fn model_error(e: ModelError, hint: &str) -> CommandError {
    CommandError::Data {
        message: e.to_string(),
        hint: Some(hint.to_string()),
    }
}

fn acquisition(c: &Common, noise: f64, range: Option<f64>) -> Acquisition {
    Acquisition {
        noise_rms: noise,
        range,
        quantization_bits: c.bits,
    }
}

fn spec(c: &Common, duration: f64, ch: &ChannelParams) -> SignalSpec {
    SignalSpec {
        fs: c.fs,
        duration_s: duration,
        name: ch.name.clone(),
        unit: ch.unit.clone(),
        acquisition: acquisition(c, ch.noise, None),
        seed: c.seed,
    }
}

fn tone(p: &ToneParams, c: &Common) -> Result<Synthesized, CommandError> {
    let pick =
        |v: &[f64], i: usize, default: f64| v.get(i).or(v.last()).copied().unwrap_or(default);
    let tones: Vec<Tone> = p
        .freq
        .iter()
        .enumerate()
        .map(|(i, &f)| Tone {
            frequency_hz: f,
            amplitude: pick(&p.amplitude, i, 1.0),
            phase_rad: pick(&p.phase, i, 0.0) * PI / 180.0,
        })
        .collect();
    synth::tones(&spec(c, p.duration, &p.channel), &tones).map_err(|e| model_error(e, SIGNAL_HINT))
}

fn noise(p: &NoiseParams, c: &Common) -> Result<Synthesized, CommandError> {
    let s = spec(c, p.duration, &p.channel);
    match p.band {
        Some([lo, hi]) => synth::band_noise(&s, lo, hi, p.rms)
            .map_err(|e| model_error(e, "the band must lie inside 0..fs/2")),
        None => synth::white_noise(&s, p.rms).map_err(|e| model_error(e, SIGNAL_HINT)),
    }
}

fn decay(p: &DecayParams, c: &Common) -> Result<Synthesized, CommandError> {
    let s = Sdof::from_natural_frequency(p.freq, p.zeta, p.mass)
        .map_err(|e| model_error(e, "`freq` (Hz) and `mass` (kg) must be > 0, `zeta` >= 0"))?;
    synth::sdof_decay(
        &s,
        p.x0,
        p.v0,
        &synth::DecayRecord {
            kind: p.kind,
            fs: c.fs,
            duration_s: p.duration,
        },
        &acquisition(c, p.noise, None),
        c.seed,
    )
    .map_err(|e| model_error(e, SIGNAL_HINT))
}

fn structure(s: &StructureParams) -> Result<Mdof, CommandError> {
    let sys = match (&s.masses, &s.springs, s.freq) {
        (Some(m), Some(k), None) => spring_mass_chain(m, k, None).map_err(|e| {
            model_error(
                e,
                "for n masses give n-1 springs (free-free), n (fixed-free) or n+1 (fixed-fixed), \
                 all > 0",
            )
        })?,
        (None, None, Some(f)) => Mdof::from_sdof(
            &Sdof::from_natural_frequency(f, 0.0, s.mass)
                .map_err(|e| model_error(e, "`freq` (Hz) and `mass` (kg) must be > 0"))?,
        ),
        _ => {
            return Err(CommandError::Data {
                message: "no structure given: pass `masses` and `springs` (a chain) or `freq` \
                          (an SDOF)"
                    .into(),
                hint: None,
            });
        }
    };
    sys.with_modal_damping(&s.zeta).map_err(|e| {
        model_error(
            e,
            "`zeta` takes damping ratios >= 0, e.g. 0.02 or 0.01,0.02",
        )
    })
}

/// 1-based DOF numbers to 0-based indices, with a clear error for 0.
fn dofs(list: &[usize], count: usize, setting: &'static str) -> Result<Vec<usize>, CommandError> {
    list.iter()
        .map(|&d| {
            if d == 0 || d > count {
                Err(CommandError::setting(
                    setting,
                    format!("{d}: the model has DOFs 1..={count}"),
                    "DOFs count from 1 along the chain",
                ))
            } else {
                Ok(d - 1)
            }
        })
        .collect()
}

/// The system, the excited DOF and the response DOFs (0-based).
fn setup(s: &StructureParams) -> Result<(Mdof, usize, Vec<usize>), CommandError> {
    let sys = structure(s)?;
    let n = sys.dofs();
    let hit = dofs(&[s.hit], n, "hit")?[0];
    let response = match &s.response {
        Some(r) => dofs(r, n, "response")?,
        None => (0..n).collect(),
    };
    Ok((sys, hit, response))
}

fn hammer(p: &HammerParams, c: &Common) -> Result<Synthesized, CommandError> {
    let s = &p.structure;
    let (sys, hit, response) = setup(s)?;
    let test = HammerTest {
        fs: c.fs,
        excitation_dof: hit,
        response_dofs: response,
        response_kind: s.kind,
        hits: p.hits,
        peak_force_n: p.peak_force,
        amplitude_variation: p.variation,
        pulse_duration_s: p.pulse,
        spacing_s: p.spacing,
        double_hit: p.double_hit,
        force: acquisition(c, s.force_noise, s.force_range),
        response: acquisition(c, s.response_noise, s.response_range),
        seed: c.seed,
        ..HammerTest::default()
    };
    synth::hammer(&sys, &test)
        .map_err(|e| model_error(e, "check `fs`, `pulse`, `spacing`, `hits` and `double_hit`"))
}

fn random(p: &RandomParams, c: &Common) -> Result<Synthesized, CommandError> {
    let s = &p.structure;
    let (sys, hit, response) = setup(s)?;
    let test = RandomTest {
        fs: c.fs,
        duration_s: p.duration,
        excitation_dof: hit,
        response_dofs: response,
        response_kind: s.kind,
        force_rms_n: p.force_rms,
        band_hz: p.band.unwrap_or([0.0, DEFAULT_BAND_FRACTION * c.fs]),
        force: acquisition(c, s.force_noise, s.force_range),
        response: acquisition(c, s.response_noise, s.response_range),
        seed: c.seed,
    };
    synth::random(&sys, &test).map_err(|e| {
        model_error(
            e,
            "the band must lie inside 0..fs/2 and hold frequency lines",
        )
    })
}

/// Encodes the record as CSV, or as WAV with each channel scaled to full scale 1.0.
fn encode(
    rec: &Recording,
    path: &str,
    format: FileFormat,
) -> Result<(FileDescription, Vec<u8>), CommandError> {
    let cannot = |what: &str, e: crate::io::IoError| CommandError::Data {
        message: format!("cannot {what}: {e}"),
        hint: None,
    };
    match format {
        FileFormat::Csv => {
            let mut bytes = Vec::new();
            write_csv(rec, &mut bytes).map_err(|e| cannot("format the CSV", e))?;
            let file = FileDescription {
                path: path.to_string(),
                format: "csv",
                encoding: None,
                wav_scale: None,
                names: None,
                units: None,
            };
            Ok((file, bytes))
        }
        FileFormat::Wav(encoding) => {
            let mut scaled = rec.clone();
            let mut scales = Vec::with_capacity(scaled.channels.len());
            for ch in &mut scaled.channels {
                let peak = ch.samples.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let scale = if peak > 0.0 { peak } else { 1.0 };
                for v in &mut ch.samples {
                    *v /= scale;
                }
                scales.push(scale);
            }
            let mut cursor = std::io::Cursor::new(Vec::new());
            write_wav_to(&scaled, &mut cursor, encoding)
                .map_err(|e| cannot("encode the WAV", e))?;
            let join = |f: fn(&crate::Channel) -> &str| {
                rec.channels.iter().map(f).collect::<Vec<_>>().join(",")
            };
            let file = FileDescription {
                path: path.to_string(),
                format: "wav",
                encoding: Some(encoding.to_string()),
                wav_scale: Some(scales),
                names: Some(join(|c| &c.name)),
                units: Some(join(|c| &c.unit)),
            };
            Ok((file, cursor.into_inner()))
        }
    }
}

/// One channel's name and unit.
#[derive(Serialize, JsonSchema)]
pub struct ChannelView<'a> {
    name: &'a str,
    unit: &'a str,
}

/// The document's own fields.
#[derive(Serialize, JsonSchema)]
pub struct SynthBody<'a> {
    kind: &'static str,
    output: &'a FileDescription,
    sample_rate_hz: f64,
    samples: usize,
    duration_s: f64,
    channels: Vec<ChannelView<'a>>,
    description: &'a str,
    truth: &'a synth::Truth,
}

/// The `synth <kind>` document's type.
pub type SynthDocument<'a> = Envelope<'a, SynthSettings<'a>, SynthBody<'a>>;

impl SynthOutput {
    /// The JSON Schema of every `synth <kind>` document.
    pub fn json_schema() -> schemars::Schema {
        super::output_schema::<SynthDocument<'static>>()
    }

    /// The `settings` object.
    pub fn settings(&self) -> SynthSettings<'_> {
        SynthSettings {
            signal: &self.signal,
            common: &self.common,
        }
    }

    /// The `synth <kind>` JSON document.
    pub fn to_json(&self) -> Result<serde_json::Value, CommandError> {
        let rec = &self.synthesized.recording;
        let kind = self.signal.kind();
        let body = SynthBody {
            kind,
            output: &self.file,
            sample_rate_hz: rec.sample_rate_hz,
            samples: rec.len(),
            duration_s: rec.duration_s(),
            channels: rec
                .channels
                .iter()
                .map(|c| ChannelView {
                    name: &c.name,
                    unit: &c.unit,
                })
                .collect(),
            description: &rec.source.description,
            truth: &self.synthesized.truth,
        };
        let command = format!("synth {kind}");
        Envelope::new(&command, &Inputs::none(), &self.settings(), &[], &body).to_value()
    }
}
