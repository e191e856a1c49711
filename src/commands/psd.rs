//! `psd`: Welch power spectral density of one or more channels, read in one streaming pass
//! (optionally with every cross spectrum and coherence), with scipy.signal.welch's
//! conventions: one-sided, per Hz (density) or per line (spectrum), periodic window, the
//! FIRST channel conjugated in cross spectra.

use std::path::PathBuf;

use schemars::JsonSchema;
use serde::Serialize;

use super::input::InputFile;
use super::welch::{self, Slices, StreamSpec, WelchRequest, default_nperseg, few_averages_warning};
use super::{ArraySlots, CommandError, Envelope, Inputs};
use crate::Warning;
use crate::io::ReadOptions;
use crate::spectral::{
    CrossSpectra, Precision, Scaling, SpectralSettings, WelchAnalyzer, auto_unit,
};

/// What to analyse, and how.
#[derive(Debug, Clone)]
pub struct PsdRequest {
    /// The recording.
    pub path: PathBuf,
    /// How to read it.
    pub read: ReadOptions,
    /// The settings.
    pub params: PsdParams,
    /// Take the file's sha256 in the same read.
    pub hash: bool,
}

/// The settings of a PSD, without the input. With the `cli` feature these are the flags of
/// `modalkit psd`; their docs are its `--help`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct PsdParams {
    /// Channels: names or 1-based numbers, comma-separated, or `all`.
    #[cfg_attr(feature = "cli", arg(long, value_name = "C[,C...]",
        default_value_t = PsdParams::default().channel))]
    pub channel: String,
    /// The Welch settings.
    #[cfg_attr(feature = "cli", command(flatten))]
    pub welch: WelchRequest,
    /// Also compute the cross spectrum and coherence of every channel pair (same pass).
    #[cfg_attr(feature = "cli", arg(long))]
    pub cross: bool,
    /// Precision of the segment FFTs: f32, f64, or auto (f32 for float32 and 8/16/24-bit WAV
    /// input, which hold at most 24 significant bits; f64 otherwise). Sums are always f64.
    #[cfg_attr(feature = "cli", arg(long, value_name = "P",
        default_value_t = PsdParams::default().precision))]
    pub precision: Precision,
}

impl Default for PsdParams {
    /// Every channel, scipy's Welch defaults, no cross spectra, precision from the input.
    fn default() -> Self {
        PsdParams {
            channel: "all".into(),
            welch: WelchRequest::default(),
            cross: false,
            precision: Precision::default(),
        }
    }
}

/// `settings` of the `psd` document: every spectral setting used, the channel selector and
/// `cross`.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct PsdSettings {
    /// Window, nperseg, noverlap, nfft, detrend, scaling, average, averages, df, ENBW, ...
    #[serde(flatten)]
    pub spectral: SpectralSettings,
    /// The channel selector.
    pub channel: String,
    /// Cross spectra computed.
    pub cross: bool,
    /// The precision of the segment FFTs: `f32` or `f64` (sums are double either way).
    pub precision: Precision,
}

/// The spectra.
#[derive(Debug, Clone)]
pub struct PsdOutput {
    /// Path and sha256 (when hashed).
    pub input: Option<InputFile>,
    /// The settings used.
    pub settings: PsdSettings,
    /// Auto spectra of every selected channel (and cross spectra with `cross`).
    pub spectra: CrossSpectra,
    /// Names of the selected channels.
    pub names: Vec<String>,
    /// Samples per channel read.
    pub samples: u64,
    /// Reader, segmenting and spectral warnings.
    pub warnings: Vec<Warning>,
}

/// Computes the PSDs in one pass over the file (reading and FFTs on two threads).
///
/// ```
/// use modalkit::commands::psd::{PsdRequest, run};
/// let out = run(&PsdRequest {
///     path: "data/decay_sdof.csv".into(),
///     read: Default::default(),
///     params: Default::default(),
///     hash: false,
/// }).unwrap();
/// assert_eq!(out.spectra.frequency_hz.len(), out.settings.spectral.nfft / 2 + 1);
/// ```
pub fn run(req: &PsdRequest) -> Result<PsdOutput, CommandError> {
    let p = &req.params;
    let cross = p.cross;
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
        |fs, n, cfg| {
            let a = WelchAnalyzer::new(fs, n, cfg)?;
            if cross { a.with_all_pairs() } else { Ok(a) }
        },
    )?;
    let spectra = s.analyzer.finish()?;
    let mut warnings = s.warnings;
    warnings.extend(few_averages_warning(spectra.settings.averages));
    warnings.extend(spectra.warnings.iter().cloned());
    for (name, p) in s.names.iter().zip(&spectra.auto) {
        warnings.extend(crate::warning::non_finite(
            &format!("the PSD of '{name}'"),
            p.iter().copied(),
        ));
    }
    Ok(PsdOutput {
        input: s.input,
        settings: PsdSettings {
            spectral: spectra.settings.clone(),
            channel: p.channel.clone(),
            cross,
            precision: s.precision,
        },
        spectra,
        names: s.names,
        samples: s.samples,
        warnings,
    })
}

/// [`run`] on channels in memory (no file, no sha256): the same defaults, checks, warnings
/// and document.
///
/// ```
/// use modalkit::commands::psd::run_slices;
/// use modalkit::commands::welch::{Slices, WelchRequest};
/// let x: Vec<f64> = (0..4096).map(|i| (0.3 * i as f64).sin()).collect();
/// let names = ["x".to_string()];
/// let units = ["m".to_string()];
/// let data = Slices { channels: &[&x], names: &names, units: &units, sample_rate_hz: 100.0 };
/// let out = run_slices(&data, &WelchRequest::default(), false).unwrap();
/// assert_eq!(out.settings.spectral.nperseg, 256);
/// ```
pub fn run_slices(
    data: &Slices<'_>,
    welch: &WelchRequest,
    cross: bool,
) -> Result<PsdOutput, CommandError> {
    let (analyzer, mut warnings) =
        welch::analyse_slices(data, welch, default_nperseg, |fs, n, cfg| {
            let a = WelchAnalyzer::new(fs, n, cfg)?;
            if cross { a.with_all_pairs() } else { Ok(a) }
        })?;
    let spectra = analyzer.finish()?;
    warnings.extend(few_averages_warning(spectra.settings.averages));
    warnings.extend(spectra.warnings.iter().cloned());
    Ok(PsdOutput {
        input: None,
        settings: PsdSettings {
            spectral: spectra.settings.clone(),
            channel: "all".into(),
            cross,
            precision: Precision::F64,
        },
        spectra,
        names: data.names.to_vec(),
        samples: data.channels.first().map_or(0, |c| c.len() as u64),
        warnings,
    })
}

impl PsdOutput {
    /// The JSON Schema of the `psd` document (the streamed bytes of [`PsdOutput::write_json`]
    /// and the tree of [`PsdOutput::to_json`] alike): every array of numbers holds numbers or
    /// null (a non-finite value).
    pub fn json_schema() -> schemars::Schema {
        super::output_schema::<Envelope<'static, PsdSettings, Body<'static, Vec<Option<f64>>>>>()
    }

    /// Unit of channel `i`'s spectrum (`V^2/Hz`, `V^2`).
    pub fn unit(&self, i: usize) -> String {
        auto_unit(
            self.spectra.units.get(i).map_or("", |u| u.as_str()),
            self.spectra.settings.scaling,
        )
    }

    /// RMS of channel `i` from its spectrum: sqrt(sum(P) df). Exact for rect windows with full
    /// coverage; for other windows the ENBW normalization makes it the broadband mean square
    /// on average.
    pub fn rms(&self, i: usize) -> f64 {
        (self.spectra.auto[i].iter().sum::<f64>() * self.spectra.settings.df_hz).sqrt()
    }

    /// Frequency and value of channel `i`'s largest line above 0 Hz (NaN frequency when
    /// there is none).
    pub fn peak(&self, i: usize) -> (f64, f64) {
        self.spectra
            .frequency_hz
            .iter()
            .zip(&self.spectra.auto[i])
            .skip(1)
            .fold((f64::NAN, f64::NEG_INFINITY), |best, (&fi, &pi)| {
                if pi > best.1 { (fi, pi) } else { best }
            })
    }

    /// The `--out` file: UFF 58 when `path` ends in `.uff`/`.unv`, CSV otherwise.
    pub fn file_bytes(&self, path: &std::path::Path) -> Result<Vec<u8>, CommandError> {
        if crate::io::uff::is_uff_path(path) {
            self.to_uff()
        } else {
            Ok(self.to_csv().into_bytes())
        }
    }

    /// The auto spectra as UFF 58 datasets (one per channel, each in its channel's unit), the
    /// bytes of a `.uff` file.
    pub fn to_uff(&self) -> Result<Vec<u8>, CommandError> {
        let cs = &self.spectra;
        let channels: Vec<(String, String, Vec<f64>)> = self
            .names
            .iter()
            .zip(&cs.auto)
            .enumerate()
            .map(|(i, (n, a))| {
                let unit = cs.units.get(i).cloned().unwrap_or_default();
                (n.clone(), unit, a.clone())
            })
            .collect();
        let mut bytes = Vec::new();
        let opts = crate::io::uff::write::WriteOptions::default();
        crate::io::uff::write::write_psd(&cs.frequency_hz, &channels, &opts, &mut bytes)
            .map_err(CommandError::Io)?;
        Ok(bytes)
    }

    /// The auto spectra as CSV: a `# modalkit psd:` line with the settings, then
    /// `frequency_hz` and one column per channel headed `name[unit]`.
    ///
    /// ```
    /// use modalkit::commands::psd::{PsdRequest, run};
    /// let out = run(&PsdRequest {
    ///     path: "data/decay_sdof.csv".into(),
    ///     read: Default::default(),
    ///     params: Default::default(),
    ///     hash: false,
    /// }).unwrap();
    /// let csv = out.to_csv();
    /// assert!(csv.starts_with("# modalkit psd: window=hann"));
    /// assert_eq!(csv.lines().count(), 2 + out.spectra.frequency_hz.len());
    /// ```
    pub fn to_csv(&self) -> String {
        use std::fmt::Write as _;
        let cs = &self.spectra;
        let st = &cs.settings;
        let mut out = String::new();
        let _ = writeln!(
            out,
            "# modalkit psd: window={} nperseg={} noverlap={} nfft={} detrend={} scaling={} average={} averages={} df_hz={} enbw_hz={}",
            st.window,
            st.nperseg,
            st.noverlap,
            st.nfft,
            st.detrend,
            st.scaling,
            st.average,
            st.averages,
            st.df_hz,
            st.enbw_hz
        );
        let mut header = vec!["frequency_hz".to_string()];
        header.extend(
            self.names
                .iter()
                .enumerate()
                .map(|(i, n)| format!("{n}[{}]", self.unit(i))),
        );
        let _ = writeln!(out, "{}", header.join(","));
        for (m, f) in cs.frequency_hz.iter().enumerate() {
            let _ = write!(out, "{f}");
            for a in &cs.auto {
                let _ = write!(out, ",{}", a[m]);
            }
            out.push('\n');
        }
        out
    }

    /// The auto spectra drawn on a log axis (SVG, 1000 x 500), one line per channel; lines
    /// at zero or not finite (the DC line after mean removal) are left out.
    pub fn plot_svg(&self) -> Result<String, crate::plot::PlotError> {
        use crate::plot::{Axis, Panel, Series, render};
        let cs = &self.spectra;
        let st = &cs.settings;
        let what = match st.scaling {
            Scaling::Density => "PSD",
            Scaling::Spectrum => "power spectrum",
        };
        let mut panel = Panel::new(
            format!(
                "{what} ({} window, nperseg {}, {} averages, df {:.4} Hz)",
                st.window, st.nperseg, st.averages, st.df_hz
            ),
            Axis::linear("frequency [Hz]"),
            Axis::log(format!("{what} [{}]", self.unit(0))),
        );
        for (i, name) in self.names.iter().enumerate() {
            let label = format!("{name} [{}]", self.unit(i));
            panel = panel.with(Series::log_line(label, &cs.frequency_hz, &cs.auto[i]));
        }
        render(&[panel], 1000, 500)
    }

    /// The `psd` JSON document.
    pub fn to_json(&self) -> Result<serde_json::Value, CommandError> {
        let cross = self.cross_arrays();
        self.document(&cross, &|v| v)
    }

    /// Writes the `psd` JSON document (the bytes `to_json` would print) with the spectra
    /// streamed as numbers, not built into a JSON tree first.
    pub fn write_json(&self, out: &mut dyn std::io::Write) -> std::io::Result<()> {
        let cross = self.cross_arrays();
        let slots = ArraySlots::new();
        let doc = self
            .document(&cross, &|v| slots.slot(v))
            .map_err(|e| std::io::Error::other(e.to_string()))?;
        slots.write_pretty(&doc, out)?;
        writeln!(out)
    }

    /// Each computed pair's CSD unit, real and imaginary parts, and coherence.
    fn cross_arrays(&self) -> Vec<CrossArrays<'_>> {
        let cs = &self.spectra;
        cs.pairs
            .iter()
            .filter_map(|&(i, j)| {
                let p = cs.csd(i, j)?;
                let g = cs.coherence(i, j)?;
                Some(CrossArrays {
                    x: &self.names[i],
                    y: &self.names[j],
                    unit: p.unit,
                    re: p.values.iter().map(|v| v.re).collect(),
                    im: p.values.iter().map(|v| v.im).collect(),
                    coherence: g.values,
                })
            })
            .collect()
    }

    /// The document, each array of numbers given by `arr` (the numbers, or a slot).
    fn document<'x, A: Serialize>(
        &'x self,
        cross_arrays: &'x [CrossArrays<'x>],
        arr: &dyn Fn(&'x [f64]) -> A,
    ) -> Result<serde_json::Value, CommandError> {
        let cs = &self.spectra;
        let st = &cs.settings;
        let channels: Vec<ChannelView<'_, A>> = self
            .names
            .iter()
            .enumerate()
            .map(|(i, name)| {
                let (fp, pp) = self.peak(i);
                ChannelView {
                    name,
                    channel_unit: &cs.units[i],
                    unit: self.unit(i),
                    psd: arr(&cs.auto[i]),
                    peak_frequency_hz: fp,
                    peak_value: pp,
                    rms: (st.scaling == Scaling::Density).then(|| self.rms(i)),
                }
            })
            .collect();
        let cross: Option<Vec<CrossView<'_, A>>> = (!cs.pairs.is_empty()).then(|| {
            cross_arrays
                .iter()
                .map(|c| CrossView {
                    x: c.x,
                    y: c.y,
                    convention: "conj(X) * Y",
                    unit: &c.unit,
                    re: arr(&c.re),
                    im: arr(&c.im),
                    coherence: arr(&c.coherence),
                })
                .collect()
        });
        let body = Body {
            frequency_hz: arr(&cs.frequency_hz),
            unit: self.unit(0),
            sample_rate_hz: st.sample_rate_hz,
            samples: self.samples,
            duration_s: self.samples as f64 / st.sample_rate_hz,
            averages: st.averages,
            df_hz: st.df_hz,
            enbw_hz: st.enbw_hz,
            channels,
            psd: (self.names.len() == 1).then(|| arr(cs.auto[0].as_slice())),
            cross,
        };
        let inputs = Inputs::One(self.input.clone().unwrap_or_else(|| InputFile {
            path: String::new(),
            sha256: String::new(),
        }));
        Envelope::new("psd", &inputs, &self.settings, &self.warnings, &body).to_value()
    }
}

/// The arrays of one cross pair, computed once for the document.
struct CrossArrays<'a> {
    x: &'a str,
    y: &'a str,
    unit: String,
    re: Vec<f64>,
    im: Vec<f64>,
    coherence: Vec<f64>,
}

/// The command's own fields; `A` is an array of numbers (or its slot while streaming).
#[derive(Serialize, JsonSchema)]
struct Body<'a, A> {
    frequency_hz: A,
    unit: String,
    sample_rate_hz: f64,
    samples: u64,
    duration_s: f64,
    averages: usize,
    df_hz: f64,
    enbw_hz: f64,
    channels: Vec<ChannelView<'a, A>>,
    /// The one channel's PSD again, when there is one channel.
    #[serde(skip_serializing_if = "Option::is_none")]
    psd: Option<A>,
    #[serde(skip_serializing_if = "Option::is_none")]
    cross: Option<Vec<CrossView<'a, A>>>,
}

#[derive(Serialize, JsonSchema)]
struct ChannelView<'a, A> {
    name: &'a str,
    channel_unit: &'a str,
    unit: String,
    psd: A,
    /// null when no line lies above 0 Hz.
    #[schemars(with = "Option<f64>")]
    peak_frequency_hz: f64,
    /// null when no line lies above 0 Hz (or the spectrum is not finite).
    #[schemars(with = "Option<f64>")]
    peak_value: f64,
    /// Only for density scaling.
    #[serde(skip_serializing_if = "Option::is_none")]
    rms: Option<f64>,
}

#[derive(Serialize, JsonSchema)]
struct CrossView<'a, A> {
    x: &'a str,
    y: &'a str,
    convention: &'static str,
    unit: &'a str,
    re: A,
    im: A,
    coherence: A,
}
