//! `autocorr`: autocorrelation of one or more channels by zero-padded FFT (no circular wrap),
//! mean removed first (textbook eq 4.96) unless `keep_mean`; the same numbers as
//! numpy.correlate(x, x, 'full') normalized.

use std::path::PathBuf;

use schemars::JsonSchema;
use serde::Serialize;

#[cfg(feature = "cli")]
use super::flags;
use super::input::{self, InputFile};
use super::{CommandError, Envelope, Inputs};
use crate::io::ReadOptions;
use crate::spectral::{Correlation, CorrelationConfig, Normalization, autocorrelation};
use crate::{Recording, Warning};

/// Share of the record used as the default largest lag: long lags rest on few products.
pub const DEFAULT_MAX_LAG_FRACTION: f64 = 0.1;

/// What to correlate.
#[derive(Debug, Clone)]
pub struct AutocorrRequest {
    /// The recording.
    pub path: PathBuf,
    /// How to read it.
    pub read: ReadOptions,
    /// The settings.
    pub params: AutocorrParams,
    /// Take the file's sha256 in the same read.
    pub hash: bool,
}

/// `settings` of the `autocorr` document.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct AutocorrSettings {
    /// The channel selector.
    pub channel: String,
    /// Normalization used.
    pub normalization: Normalization,
    /// Largest lag, s.
    pub max_lag_s: f64,
    /// Largest lag, samples.
    pub max_lag: usize,
    /// Whether the mean was removed.
    pub mean_removed: bool,
    /// FFT length used.
    pub nfft: usize,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// How it is computed.
    pub method: &'static str,
}

/// The autocorrelations.
#[derive(Debug, Clone)]
pub struct AutocorrOutput {
    /// Path and sha256 (when hashed).
    pub input: Option<InputFile>,
    /// The settings used.
    pub settings: AutocorrSettings,
    /// Per selected channel: its name and autocorrelation (at least one).
    pub channels: Vec<(String, Correlation)>,
    /// Samples per channel.
    pub samples: usize,
    /// Reader warnings and [`super::codes::MAX_LAG_REDUCED`].
    pub warnings: Vec<Warning>,
}

/// The settings of an autocorrelation, without the input. With the `cli` feature these are
/// the flags of `modalkit autocorr`; their docs are its `--help`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct AutocorrParams {
    /// Channels: names or 1-based numbers, comma-separated, or `all`.
    #[cfg_attr(feature = "cli", arg(long, value_name = "C[,C...]",
        default_value_t = AutocorrParams::default().channel))]
    pub channel: String,
    /// biased: 1/N (its transform is the periodogram); unbiased: 1/(N-|k|); coeff: R[0] = 1.
    // R[0] is the lag-0 value, not a link; the text is also `--help`, which shows no escapes.
    #[allow(rustdoc::broken_intra_doc_links)]
    #[cfg_attr(feature = "cli", arg(long, value_name = "KIND",
        default_value_t = AutocorrParams::default().normalization,
        value_parser = flags::one_of::<Normalization>(&["biased", "unbiased", "coeff"])))]
    pub normalization: Normalization,
    /// Largest lag in seconds [default: 10% of the record length].
    #[cfg_attr(feature = "cli", arg(long = "max-lag", value_name = "S"))]
    pub max_lag_s: Option<f64>,
    /// Do not remove the mean first.
    #[cfg_attr(feature = "cli", arg(long))]
    pub keep_mean: bool,
}

impl Default for AutocorrParams {
    /// Every channel, biased, [`DEFAULT_MAX_LAG_FRACTION`] of the record, mean removed.
    fn default() -> Self {
        AutocorrParams {
            channel: "all".into(),
            normalization: Normalization::default(),
            max_lag_s: None,
            keep_mean: false,
        }
    }
}

/// Reads the file and correlates each selected channel.
pub fn run(req: &AutocorrRequest) -> Result<AutocorrOutput, CommandError> {
    check_params(&req.params)?;
    let (rec, warnings, hashed) = input::load(&req.path, &req.read, req.hash)?;
    let mut out = analyse(&rec, &req.params, warnings)?;
    out.input = hashed.finish_if(req.hash)?;
    Ok(out)
}

fn check_params(p: &AutocorrParams) -> Result<(), CommandError> {
    if let Some(s) = p.max_lag_s
        && !(s.is_finite() && s >= 0.0)
    {
        return Err(CommandError::setting(
            "max_lag",
            format!("must be a non-negative number of seconds, got {s}"),
            "e.g. `max_lag` 0.5",
        ));
    }
    Ok(())
}

/// Correlates each selected channel of a recording in memory; `warnings` (the reader's)
/// come first.
pub fn analyse(
    rec: &Recording,
    p: &AutocorrParams,
    mut warnings: Vec<Warning>,
) -> Result<AutocorrOutput, CommandError> {
    check_params(p)?;
    let path = rec.source.path.clone().unwrap_or_default();
    let selected = input::select(
        rec.channels
            .iter()
            .map(|c| (c.name.as_str(), c.unit.as_str())),
        &p.channel,
        &path,
    )?;
    let n = rec.len();
    let fs = rec.sample_rate_hz;
    let max_lag = match p.max_lag_s {
        Some(s) => (s * fs).round() as usize,
        None => ((n as f64 * DEFAULT_MAX_LAG_FRACTION) as usize).max(1),
    };
    if max_lag >= n {
        warnings.push(Warning::new(
            super::codes::MAX_LAG_REDUCED,
            format!(
                "the largest lag is N-1 = {} samples ({} s)",
                n.saturating_sub(1),
                n.saturating_sub(1) as f64 / fs
            ),
        ));
    }
    let cfg = CorrelationConfig {
        normalization: p.normalization,
        max_lag: Some(max_lag),
        keep_mean: p.keep_mean,
    };
    let mut channels: Vec<(String, Correlation)> = Vec::new();
    for &i in &selected {
        let ch = &rec.channels[i];
        let r = autocorrelation(&ch.samples, fs, &cfg).map_err(|e| CommandError::Data {
            message: format!("channel '{}': {e}", ch.name),
            hint: None,
        })?;
        channels.push((ch.name.clone(), r.with_units(&ch.unit, &ch.unit)));
    }
    let st = &channels
        .first()
        .ok_or_else(|| CommandError::Data {
            message: "no channel selected".into(),
            hint: None,
        })?
        .1
        .settings;
    let settings = AutocorrSettings {
        channel: p.channel.clone(),
        normalization: st.normalization,
        max_lag_s: st.max_lag_s,
        max_lag: st.max_lag,
        mean_removed: st.mean_removed,
        nfft: st.nfft,
        sample_rate_hz: st.sample_rate_hz,
        method: "FFT, zero-padded to at least 2N-1 (no circular wrap)",
    };
    Ok(AutocorrOutput {
        input: None,
        settings,
        channels,
        samples: n,
        warnings,
    })
}

/// The command's own fields; arrays of numbers hold null where a value is not finite.
#[derive(Serialize, JsonSchema)]
struct Body<'a> {
    #[schemars(with = "Vec<f64>")]
    lag_s: &'a [f64],
    unit: &'a str,
    samples: usize,
    channels: Vec<ChannelView<'a>>,
    /// The one channel's values again, when there is one channel.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(with = "Option<Vec<Option<f64>>>")]
    autocorrelation: Option<&'a [f64]>,
}

#[derive(Serialize, JsonSchema)]
struct ChannelView<'a> {
    name: &'a str,
    unit: &'a str,
    #[schemars(with = "Vec<Option<f64>>")]
    autocorrelation: &'a [f64],
}

impl AutocorrOutput {
    /// The JSON Schema of the `autocorr` document.
    pub fn json_schema() -> schemars::Schema {
        super::output_schema::<Envelope<'static, AutocorrSettings, Body<'static>>>()
    }

    /// The first channel's correlation (lags and unit are shared).
    pub fn first(&self) -> &Correlation {
        &self.channels[0].1
    }

    /// The autocorrelations as CSV: a `# modalkit autocorr:` line with the settings, then
    /// `lag_s` and one column per channel headed `name[unit]`.
    pub fn to_csv(&self) -> String {
        use std::fmt::Write as _;
        let first = self.first();
        let st = &first.settings;
        let mut out = String::new();
        let _ = writeln!(
            out,
            "# modalkit autocorr: normalization={} max_lag_s={} mean_removed={}",
            st.normalization, st.max_lag_s, st.mean_removed
        );
        out.push_str("lag_s");
        for (name, r) in &self.channels {
            let _ = write!(out, ",{name}[{}]", r.unit);
        }
        out.push('\n');
        for (k, lag) in first.lag_s.iter().enumerate() {
            let _ = write!(out, "{lag}");
            for (_, r) in &self.channels {
                let _ = write!(out, ",{}", r.values[k]);
            }
            out.push('\n');
        }
        out
    }

    /// The autocorrelations over the lag, one line per channel (SVG, 1000 x 450).
    pub fn plot_svg(&self) -> Result<String, crate::plot::PlotError> {
        use crate::plot::{Axis, Panel, Series, render};
        let first = self.first();
        let mut panel = Panel::new(
            format!("autocorrelation ({})", first.settings.normalization),
            Axis::linear("lag [s]"),
            Axis::linear(format!("R [{}]", first.unit)),
        );
        for (name, r) in &self.channels {
            panel = panel.with(Series::line(
                name.clone(),
                r.lag_s.clone(),
                r.values.clone(),
            ));
        }
        render(&[panel], 1000, 450)
    }

    /// The `autocorr` JSON document.
    pub fn to_json(&self) -> Result<serde_json::Value, CommandError> {
        let first = self.first();
        let body = Body {
            lag_s: &first.lag_s,
            unit: &first.unit,
            samples: self.samples,
            channels: self
                .channels
                .iter()
                .map(|(name, r)| ChannelView {
                    name,
                    unit: &r.unit,
                    autocorrelation: &r.values,
                })
                .collect(),
            autocorrelation: (self.channels.len() == 1).then_some(first.values.as_slice()),
        };
        let inputs = Inputs::One(self.input.clone().unwrap_or_else(|| InputFile {
            path: String::new(),
            sha256: String::new(),
        }));
        Envelope::new("autocorr", &inputs, &self.settings, &self.warnings, &body).to_value()
    }
}
