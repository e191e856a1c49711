//! `alias`: the apparent frequency of tones after sampling (aliasing), with a plain
//! explanation; optionally the quantization of an N-bit converter. No input file.

use schemars::JsonSchema;
use serde::Serialize;

use super::{CommandError, Envelope, Inputs};
use crate::sampling::{Alias, alias};
use crate::sampling::{Quantization, quantization};

/// The converter input range assumed with `bits` when none is given: -1..+1.
pub const DEFAULT_FULL_SCALE: f64 = 1.0;

/// Tones and a sample rate. With the `cli` feature these are the flags of `modalkit alias`
/// (but the tones, which it declares itself); their docs are its `--help`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct AliasRequest {
    /// Tone frequencies, Hz (at least one).
    // The CLI's own `freq` flag fills it (its test of negative values reads that field).
    #[cfg_attr(feature = "cli", arg(skip))]
    pub freq_hz: Vec<f64>,
    /// Sample rate in samples per second (S/s = Hz).
    #[cfg_attr(feature = "cli", arg(long = "fs", value_name = "HZ"))]
    pub fs_hz: f64,
    /// Also show the quantization of an N-bit converter: step (1 LSB), rms noise and ideal SNR
    /// of a full-scale sine (6.02 N + 1.76 dB, standard ADC theory).
    #[cfg_attr(feature = "cli", arg(long, value_name = "N"))]
    pub bits: Option<u32>,
    /// Converter input range is -VALUE..+VALUE (e.g. 5 for a +-5 V input); the step is in the
    /// same unit. Used with `bits`.
    #[cfg_attr(feature = "cli", arg(long, value_name = "VALUE",
        default_value_t = DEFAULT_FULL_SCALE, requires = "bits"))]
    pub full_scale: f64,
    /// Where the caller writes a plot (recorded in `settings` only).
    #[cfg_attr(feature = "cli", arg(skip))]
    pub plot: Option<String>,
}

/// `settings` of the `alias` document.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct AliasSettings {
    /// Hz.
    pub freq_hz: Vec<f64>,
    /// S/s.
    pub fs_hz: f64,
    /// Word length, or null.
    pub bits: Option<u32>,
    /// Input range; null without `bits`.
    pub full_scale: Option<f64>,
    /// Plot path, or null.
    pub plot: Option<String>,
}

/// Where each tone appears.
#[derive(Debug, Clone)]
pub struct AliasOutput {
    /// The settings used.
    pub settings: AliasSettings,
    /// One per tone, in the order given (at least one).
    pub tones: Vec<Alias>,
    /// The converter's quantization, with `bits`.
    pub quantization: Option<Quantization>,
}

/// Computes the aliases (and the quantization).
///
/// ```
/// use modalkit::commands::alias::{AliasRequest, run};
/// // 900 Hz sampled at 1000 S/s folds to 100 Hz.
/// let out = run(&AliasRequest {
///     freq_hz: vec![900.0],
///     fs_hz: 1000.0,
///     bits: None,
///     full_scale: 1.0,
///     plot: None,
/// })
/// .unwrap();
/// assert!((out.tones[0].alias_hz - 100.0).abs() < 1e-9);
/// assert!(out.tones[0].aliased);
/// ```
pub fn run(req: &AliasRequest) -> Result<AliasOutput, CommandError> {
    let tones = req
        .freq_hz
        .iter()
        .map(|&f| alias(f, req.fs_hz))
        .collect::<Result<Vec<Alias>, _>>()
        .map_err(|e| CommandError::Data {
            message: e.to_string(),
            hint: Some(
                "give `fs` as a positive sample rate and each `freq` as 0 Hz or more".into(),
            ),
        })?;
    if tones.is_empty() {
        return Err(CommandError::setting(
            "freq",
            "needs at least one frequency",
            "e.g. `freq` 100",
        ));
    }
    let quantization = match req.bits {
        Some(bits) => Some(quantization(bits, req.full_scale).map_err(|e| CommandError::Data {
            message: e.to_string(),
            hint: Some(
                "`bits` is the converter's word length (e.g. 16 or 24), `full_scale` the peak of its input range"
                    .into(),
            ),
        })?),
        None => None,
    };
    Ok(AliasOutput {
        settings: AliasSettings {
            freq_hz: req.freq_hz.clone(),
            fs_hz: req.fs_hz,
            bits: req.bits,
            full_scale: req.bits.map(|_| req.full_scale),
            plot: req.plot.clone(),
        },
        tones,
        quantization,
    })
}

#[derive(Serialize, JsonSchema)]
struct Tone {
    frequency_hz: f64,
    alias_hz: f64,
    aliased: bool,
    at_nyquist: bool,
    zone: u64,
    inverted: bool,
    nearest_multiple: u64,
    /// null when infinite (a 0 Hz tone).
    #[schemars(with = "Option<f64>")]
    samples_per_cycle: f64,
    min_sample_rate_hz: f64,
    time_domain_sample_rate_hz: f64,
    explanation: String,
}

impl From<&Alias> for Tone {
    fn from(a: &Alias) -> Self {
        Tone {
            frequency_hz: a.frequency_hz,
            alias_hz: a.alias_hz,
            aliased: a.aliased,
            at_nyquist: a.at_nyquist,
            zone: a.zone,
            inverted: a.inverted,
            nearest_multiple: a.nearest_multiple,
            samples_per_cycle: a.samples_per_cycle,
            min_sample_rate_hz: a.min_sample_rate_hz,
            time_domain_sample_rate_hz: a.time_domain_sample_rate_hz,
            explanation: a.explanation(),
        }
    }
}

#[derive(Serialize, JsonSchema)]
struct Body<'a> {
    /// The first tone's fields at the top level.
    #[serde(flatten)]
    first: Tone,
    sample_rate_hz: f64,
    nyquist_hz: f64,
    tones: Vec<Tone>,
    quantization: Option<&'a Quantization>,
}

impl AliasOutput {
    /// The `--plot` SVG: each tone (up to 4), its samples and the alias through them, and the
    /// folding diagram.
    pub fn plot_svg(&self) -> Result<String, crate::plot::PlotError> {
        crate::plot::alias::alias_svg(&self.tones, 900)
    }

    /// The JSON Schema of the `alias` document.
    pub fn json_schema() -> schemars::Schema {
        super::output_schema::<Envelope<'static, AliasSettings, Body<'static>>>()
    }

    /// The `alias` JSON document: the first tone's fields at the top level, every tone in
    /// `tones`.
    pub fn to_json(&self) -> Result<serde_json::Value, CommandError> {
        let body = Body {
            first: Tone::from(&self.tones[0]),
            sample_rate_hz: self.settings.fs_hz,
            nyquist_hz: self.settings.fs_hz / 2.0,
            tones: self.tones.iter().map(Tone::from).collect(),
            quantization: self.quantization.as_ref(),
        };
        Envelope::new("alias", &Inputs::none(), &self.settings, &[], &body).to_value()
    }
}
