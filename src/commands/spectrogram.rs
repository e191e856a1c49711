//! `spectrogram`: short-time power spectra of one channel (scipy.signal.spectrogram, mode
//! psd), read in one streaming pass: one Welch periodogram per segment, no averaging; times
//! are segment centres (nperseg/2 + k (nperseg - noverlap)) / fs.

/// Dynamic range of the spectrogram plot below its peak, dB (`--range-db`).
pub use crate::plot::heatmap::DEFAULT_RANGE_DB;
use std::path::PathBuf;

use schemars::JsonSchema;
use serde::Serialize;

use super::input::InputFile;
use super::welch::{self, Slices, StreamSpec, WelchRequest};
use super::{ArraySlots, CommandError, Envelope, Inputs};
use crate::Warning;
use crate::io::ReadOptions;
use crate::prep::Detrend;
use crate::spectral::{Precision, Scaling, Spectrogram, WelchAnalyzer};

/// Time slices aimed at by the default nperseg (with 50% overlap).
pub const TARGET_SLICES: u64 = 100;
/// Smallest default nperseg for a spectrogram.
pub const MIN_SPECTROGRAM_NPERSEG: u64 = 64;
/// Largest default nperseg for a spectrogram.
pub const MAX_SPECTROGRAM_NPERSEG: u64 = 8192;

/// The default spectrogram segment: the largest power of two with at least [`TARGET_SLICES`]
/// half-overlapping segments, within 64..=8192 samples and never longer than the record.
///
/// ```
/// assert_eq!(modalkit::commands::spectrogram::default_nperseg(4096), 64);
/// ```
pub fn default_nperseg(samples: u64) -> usize {
    let fit = 2 * samples / (TARGET_SLICES + 1);
    let mut l = MIN_SPECTROGRAM_NPERSEG;
    while l * 2 <= fit && l * 2 <= MAX_SPECTROGRAM_NPERSEG {
        l *= 2;
    }
    l.min(samples.max(1)) as usize
}

/// What to analyse.
#[derive(Debug, Clone)]
pub struct SpectrogramRequest {
    /// The recording.
    pub path: PathBuf,
    /// How to read it.
    pub read: ReadOptions,
    /// The settings.
    pub params: SpectrogramParams,
    /// Take the file's sha256 in the same read.
    pub hash: bool,
}

/// The settings of a spectrogram, without the input. With the `cli` feature these are the
/// flags of `modalkit spectrogram`; their docs are its `--help`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct SpectrogramParams {
    /// The channel: a name or 1-based number.
    #[cfg_attr(feature = "cli", arg(long, value_name = "C",
        default_value_t = SpectrogramParams::default().channel))]
    pub channel: String,
    /// The Welch settings (nperseg `None`: [`default_nperseg`]; `average` is not used).
    #[cfg_attr(feature = "cli", command(flatten))]
    pub welch: WelchRequest,
    /// Precision of the segment FFTs: f32, f64, or auto (f32 for float32 and 8/16/24-bit WAV
    /// input, which hold at most 24 significant bits; f64 otherwise). Sums are always f64.
    #[cfg_attr(feature = "cli", arg(long, value_name = "P",
        default_value_t = SpectrogramParams::default().precision))]
    pub precision: Precision,
}

impl Default for SpectrogramParams {
    /// The first channel, scipy's Welch defaults (nperseg from the record), precision from
    /// the input.
    fn default() -> Self {
        SpectrogramParams {
            channel: "1".into(),
            welch: WelchRequest::default(),
            precision: Precision::default(),
        }
    }
}

/// `settings` of the `spectrogram` document: the spectral settings but the averaging ones
/// (one periodogram per time: nothing is averaged), and the number of segments.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct SpectrogramSettings {
    /// The channel selector.
    pub channel: String,
    /// Window name.
    pub window: String,
    /// Symmetric window form.
    pub symmetric: bool,
    /// Segment length, samples.
    pub nperseg: usize,
    /// Overlap, samples.
    pub noverlap: usize,
    /// FFT length.
    pub nfft: usize,
    /// Per-segment detrend.
    pub detrend: Detrend,
    /// Density or spectrum.
    pub scaling: Scaling,
    /// One-sided spectra.
    pub onesided: bool,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Line spacing, Hz.
    pub df_hz: f64,
    /// Equivalent noise bandwidth, Hz.
    pub enbw_hz: f64,
    /// Equivalent noise bandwidth, lines.
    pub enbw_bins: f64,
    /// Window coherent gain.
    pub coherent_gain: f64,
    /// Time slices.
    pub segments: usize,
    /// The precision of the segment FFTs: `f32` or `f64`.
    pub precision: Precision,
}

/// The spectrogram.
#[derive(Debug, Clone)]
pub struct SpectrogramOutput {
    /// Path and sha256 (when hashed).
    pub input: Option<InputFile>,
    /// The settings used.
    pub settings: SpectrogramSettings,
    /// The channel's name.
    pub name: String,
    /// Times, frequencies and power.
    pub spectrogram: Spectrogram,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Samples read.
    pub samples: u64,
    /// Reader, segmenting and spectral warnings.
    pub warnings: Vec<Warning>,
}

/// Computes the spectrogram in one pass over the file.
pub fn run(req: &SpectrogramRequest) -> Result<SpectrogramOutput, CommandError> {
    let p = &req.params;
    if p.channel.contains(',') || p.channel.trim().eq_ignore_ascii_case("all") {
        return Err(CommandError::Data {
            message: format!("spectrogram takes one channel, got `channel` {}", p.channel),
            hint: Some("run it once per channel".into()),
        });
    }
    let spec = StreamSpec {
        path: &req.path,
        read: &req.read,
        hash: req.hash,
        channels: &p.channel,
    };
    let s = welch::stream_through_at(
        &spec,
        &p.welch,
        p.precision,
        default_nperseg,
        |fs, _, cfg| WelchAnalyzer::spectrogram(fs, cfg),
    )?;
    let sg = s.analyzer.finish_spectrogram()?;
    let mut warnings = s.warnings;
    warnings.extend(sg.warnings.iter().cloned());
    let settings = settings_of(&sg, p.channel.clone(), s.precision);
    Ok(SpectrogramOutput {
        input: s.input,
        settings,
        name: s.names.first().cloned().unwrap_or_default(),
        spectrogram: sg,
        sample_rate_hz: s.sample_rate_hz,
        samples: s.samples,
        warnings,
    })
}

/// [`run`] on one channel in memory (no file, no sha256).
pub fn run_slices(
    data: &Slices<'_>,
    welch: &WelchRequest,
) -> Result<SpectrogramOutput, CommandError> {
    if data.channels.len() != 1 {
        return Err(CommandError::Data {
            message: format!("spectrogram takes one channel, got {}", data.channels.len()),
            hint: Some("run it once per channel".into()),
        });
    }
    let (analyzer, mut warnings) =
        welch::analyse_slices(data, welch, default_nperseg, |fs, _, cfg| {
            WelchAnalyzer::spectrogram(fs, cfg)
        })?;
    let sg = analyzer.finish_spectrogram()?;
    warnings.extend(sg.warnings.iter().cloned());
    Ok(SpectrogramOutput {
        input: None,
        settings: settings_of(&sg, data.names[0].clone(), Precision::F64),
        name: data.names[0].clone(),
        spectrogram: sg,
        sample_rate_hz: data.sample_rate_hz,
        samples: data.channels[0].len() as u64,
        warnings,
    })
}

fn settings_of(sg: &Spectrogram, channel: String, precision: Precision) -> SpectrogramSettings {
    let st = &sg.settings;
    SpectrogramSettings {
        channel,
        window: st.window.clone(),
        symmetric: st.symmetric,
        nperseg: st.nperseg,
        noverlap: st.noverlap,
        nfft: st.nfft,
        detrend: st.detrend,
        scaling: st.scaling,
        onesided: st.onesided,
        sample_rate_hz: st.sample_rate_hz,
        df_hz: st.df_hz,
        enbw_hz: st.enbw_hz,
        enbw_bins: st.enbw_bins,
        coherent_gain: st.coherent_gain,
        segments: sg.time_s.len(),
        precision,
    }
}

/// The command's own fields; `A` is an array of numbers (or its slot while streaming);
/// `power` has one row per time slice.
#[derive(Serialize, JsonSchema)]
struct Body<'a, A> {
    channel: &'a str,
    unit: &'a str,
    time_s: A,
    frequency_hz: A,
    power: Vec<A>,
    sample_rate_hz: f64,
    samples: u64,
}

impl SpectrogramOutput {
    /// The JSON Schema of the `spectrogram` document (the streamed bytes of
    /// [`SpectrogramOutput::write_json`] and the tree of [`SpectrogramOutput::to_json`]
    /// alike): every array of numbers holds numbers or null (a non-finite value).
    pub fn json_schema() -> schemars::Schema {
        super::output_schema::<
            Envelope<'static, SpectrogramSettings, Body<'static, Vec<Option<f64>>>>,
        >()
    }

    /// The power as CSV: two `#` lines (what the cells hold, the settings), then `time_s` and
    /// one column per frequency, one row per segment time.
    pub fn to_csv(&self) -> String {
        use std::fmt::Write as _;
        let sg = &self.spectrogram;
        let st = &sg.settings;
        let mut out = String::new();
        let _ = writeln!(
            out,
            "# modalkit spectrogram of {}: power in {} per cell; columns after time_s are frequencies in Hz",
            self.name, sg.unit
        );
        let _ = writeln!(
            out,
            "# window={} nperseg={} noverlap={} nfft={} detrend={} scaling={} df_hz={} enbw_hz={}",
            st.window,
            st.nperseg,
            st.noverlap,
            st.nfft,
            st.detrend,
            st.scaling,
            st.df_hz,
            st.enbw_hz
        );
        out.push_str("time_s");
        for f in &sg.frequency_hz {
            let _ = write!(out, ",{f}");
        }
        out.push('\n');
        for (t, row) in sg.time_s.iter().zip(&sg.power) {
            let _ = write!(out, "{t}");
            for p in row {
                let _ = write!(out, ",{p}");
            }
            out.push('\n');
        }
        out
    }

    /// The heat map (SVG, 1000 x 500): time, frequency and power in dB, the colour scale
    /// spanning `range_db` below the largest cell.
    pub fn plot_svg(&self, range_db: f64) -> Result<String, crate::plot::PlotError> {
        let sg = &self.spectrogram;
        let st = &sg.settings;
        let map = crate::plot::heatmap::Heatmap {
            title: format!(
                "{}: spectrogram ({} window, nperseg {}, df {:.4} Hz)",
                self.name, st.window, st.nperseg, st.df_hz
            ),
            time_s: &sg.time_s,
            frequency_hz: &sg.frequency_hz,
            power: &sg.power,
            unit: sg.unit.clone(),
            range_db,
        };
        crate::plot::heatmap::render_heatmap(&map, 1000, 500)
    }

    /// The `spectrogram` JSON document.
    pub fn to_json(&self) -> Result<serde_json::Value, CommandError> {
        self.document(&|v| v)
    }

    /// Writes the `spectrogram` JSON document (the bytes `to_json` would print) with the
    /// times, frequencies and power streamed as numbers, not built into a JSON tree first.
    pub fn write_json(&self, out: &mut dyn std::io::Write) -> std::io::Result<()> {
        let slots = ArraySlots::new();
        let doc = self
            .document(&|v| slots.slot(v))
            .map_err(|e| std::io::Error::other(e.to_string()))?;
        slots.write_pretty(&doc, out)?;
        writeln!(out)
    }

    /// The document, each array of numbers given by `arr` (the numbers, or a slot).
    fn document<'x, A: Serialize>(
        &'x self,
        arr: &dyn Fn(&'x [f64]) -> A,
    ) -> Result<serde_json::Value, CommandError> {
        let sg = &self.spectrogram;
        let body = Body {
            channel: &self.name,
            unit: &sg.unit,
            time_s: arr(&sg.time_s),
            frequency_hz: arr(&sg.frequency_hz),
            power: sg.power.iter().map(|row| arr(row)).collect(),
            sample_rate_hz: self.sample_rate_hz,
            samples: self.samples,
        };
        let inputs = Inputs::One(self.input.clone().unwrap_or_else(|| InputFile {
            path: String::new(),
            sha256: String::new(),
        }));
        Envelope::new(
            "spectrogram",
            &inputs,
            &self.settings,
            &self.warnings,
            &body,
        )
        .to_value()
    }
}
