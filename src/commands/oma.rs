//! `oma`: operational (output-only) modal analysis of one recording: FDD or EFDD on the
//! cross-spectral matrix streamed through the Welch engine (memory independent of the record
//! length), or SSI-cov with stabilization and automatic selection (the record in memory).

use std::path::PathBuf;

use serde::Serialize;

#[cfg(feature = "cli")]
use super::flags;
use super::input::{self, InputFile};
use super::welch::{self, Slices, StreamSpec, WelchRequest, default_nperseg};
use super::{CommandError, Envelope, Inputs};
use crate::Warning;
use crate::io::ReadOptions;
use crate::modal::{ClusterConfig, PickConfig, Stabilization, StabilizationConfig};
use crate::oma::efdd::{EfddConfig, efdd};
use crate::oma::fdd::{
    FddConfig, SingularSpectra, SpectralMatrix, analyzer, fdd, singular_spectra,
};
use crate::oma::harmonics::window_half_power_width_hz;
use crate::oma::select::{self, OmaModes};
use crate::oma::ssi::{self, SsiConfig, ssi_cov};
use crate::oma::{OmaError, OmaMode};
use crate::prep::Window;
use crate::spectral::SpectralSettings;

/// Which OMA method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum OmaMethod {
    /// Peaks of the first singular value; no damping.
    Fdd,
    /// FDD plus damping from each peak's SDOF bell.
    #[default]
    Efdd,
    /// Covariance-driven SSI with stabilization and clustering.
    Ssi,
}

impl OmaMethod {
    /// The method's name in settings and JSON: `fdd`, `efdd` or `ssi`.
    pub fn name(self) -> &'static str {
        match self {
            OmaMethod::Fdd => "fdd",
            OmaMethod::Efdd => "efdd",
            OmaMethod::Ssi => "ssi",
        }
    }
}

/// Its [`name`](OmaMethod::name).
impl std::fmt::Display for OmaMethod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// `fdd`, `efdd` or `ssi`, in any case.
///
/// ```
/// use modalkit::commands::oma::OmaMethod;
/// assert_eq!("SSI".parse::<OmaMethod>(), Ok(OmaMethod::Ssi));
/// assert!("lscf".parse::<OmaMethod>().is_err());
/// ```
impl std::str::FromStr for OmaMethod {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "fdd" => Ok(OmaMethod::Fdd),
            "efdd" => Ok(OmaMethod::Efdd),
            "ssi" => Ok(OmaMethod::Ssi),
            _ => Err(format!("'{s}' is not fdd, efdd or ssi")),
        }
    }
}

/// What to analyse, and how: the recording and the analysis.
#[derive(Debug, Clone)]
pub struct OmaRequest {
    /// The recording.
    pub path: PathBuf,
    /// How to read it.
    pub read: ReadOptions,
    /// Channels: `all`, or names / 1-based numbers, comma-separated.
    pub channels: String,
    /// Take the file's sha256 in the same read.
    pub hash: bool,
    /// Method and settings (also what [`run_slices`] takes for channels in memory).
    pub analysis: OmaAnalysis,
}

/// The method and its settings, wherever the samples come from. With the `cli` feature these
/// are the flags of `modalkit oma` (the Welch settings apart); their docs are its `--help`.
#[derive(Debug, Clone, Default)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct OmaAnalysis {
    /// fdd: peaks of the first singular value of the spectral matrix (no damping); efdd: FDD
    /// plus damping from each peak's SDOF bell; ssi: covariance-driven stochastic subspace
    /// identification with stabilization and clustering (closely spaced modes).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = OmaAnalysis::default().method,
        value_parser = flags::one_of::<OmaMethod>(&["fdd", "efdd", "ssi"])))]
    pub method: OmaMethod,
    /// Band searched for modes, Hz.
    #[cfg_attr(feature = "cli", arg(long = "band", value_name = "LO:HI",
        value_parser = flags::parse_range::<f64>))]
    pub band_hz: Option<(f64, f64)>,
    /// Highest frequency of interest, Hz (the band's top when `band_hz` is not given).
    #[cfg_attr(feature = "cli", arg(long = "fmax", value_name = "HZ"))]
    pub fmax_hz: Option<f64>,
    /// SSI: block rows of the correlation Hankel matrix (default 40).
    #[cfg_attr(feature = "cli", arg(long, value_name = "N"))]
    pub block_rows: Option<usize>,
    /// SSI: model orders LO:HI (default 2:80, even orders).
    #[cfg_attr(feature = "cli", arg(long, value_name = "LO:HI",
        value_parser = flags::parse_range::<usize>))]
    pub orders: Option<(usize, usize)>,
    /// SSI: reference channels among the selected ones, 0-based (`None`: all).
    // The flag takes them 1-based (`flags::one_based`), so its help is its own.
    #[cfg_attr(feature = "cli", arg(long, value_name = "N[,N...]", value_delimiter = ',',
        value_parser = flags::one_based,
        help = "SSI: reference channels (1-based among the selected channels, comma-separated; \
                default all)"))]
    pub references: Option<Vec<usize>>,
    /// Welch settings of the spectral matrix (FDD/EFDD, and SSI's s1 background).
    #[cfg_attr(feature = "cli", command(flatten))]
    pub welch: WelchRequest,
}

/// `settings` of the `oma` document.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct OmaSettings {
    /// The method used.
    pub method: OmaMethod,
    /// The channel selector given.
    pub channels: String,
    /// Band searched [low, high], Hz (null: from 0).
    pub band_hz: Option<[f64; 2]>,
    /// Highest frequency of interest, Hz.
    pub fmax_hz: Option<f64>,
    /// The spectral matrix's Welch settings.
    pub spectral: SpectralSettings,
    /// EFDD settings (EFDD only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub efdd: Option<EfddConfig>,
    /// SSI settings (SSI only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ssi: Option<SsiSettings>,
}

/// SSI settings as used.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct SsiSettings {
    /// Block rows i of the Hankel matrix.
    pub block_rows: usize,
    /// Lowest and highest model order.
    pub orders: [usize; 2],
    /// Step between model orders.
    pub order_step: usize,
    /// Reference channel names.
    pub references: Vec<String>,
    /// Stabilization tolerances.
    pub stabilization: StabilizationConfig,
    /// Clustering of the stable poles.
    pub clustering: ClusterConfig,
}

/// The result of `oma`.
#[derive(Debug, Clone)]
pub struct OmaOutput {
    /// The recording's path, and its sha256 when hashed.
    pub path: PathBuf,
    /// Path and sha256 (when hashed).
    pub input: Option<InputFile>,
    /// The settings used.
    pub settings: OmaSettings,
    /// Accepted modes, candidates and warnings.
    pub modes: OmaModes,
    /// Singular values of the spectral matrix (for the s1 plot).
    pub singular: SingularSpectra,
    /// SSI's classified poles (for the stabilization diagram).
    pub stabilization: Option<Stabilization>,
    /// The analysed channels' names.
    pub names: Vec<String>,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Samples per channel.
    pub samples: u64,
    /// Reader, sampling-check and method warnings.
    pub warnings: Vec<Warning>,
}

fn oma_error(e: OmaError) -> CommandError {
    match e {
        OmaError::BadSetting { name, reason } => CommandError::Setting {
            setting: match name {
                "block_rows" => "block_rows",
                "orders" => "orders",
                "references" => "references",
                other => other,
            },
            message: reason,
            hint: "see `modalkit oma --help` for the ranges".into(),
        },
        OmaError::Spectral(s) => CommandError::Spectral(s),
        other => CommandError::Data {
            message: other.to_string(),
            hint: None,
        },
    }
}

fn band(req: &OmaAnalysis, nyquist: f64) -> Result<Option<(f64, f64)>, CommandError> {
    let b = match (req.band_hz, req.fmax_hz) {
        (Some(b), _) => Some(b),
        (None, Some(f)) => Some((0.0, f)),
        (None, None) => None,
    };
    if let Some((lo, hi)) = b
        && !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && lo < hi && lo < nyquist)
    {
        return Err(CommandError::setting(
            "band",
            format!("{lo}:{hi} Hz is not a band below the Nyquist frequency {nyquist} Hz"),
            "give LO:HI with 0 <= LO < HI, e.g. `band` 1:50",
        ));
    }
    Ok(b)
}

/// Runs OMA on one recording.
///
/// ```
/// use modalkit::commands::oma::{OmaAnalysis, OmaMethod, OmaRequest, run};
/// let out = run(&OmaRequest {
///     path: "tests/data/synth/ambient_5dof_500hz.wav".into(),
///     read: Default::default(),
///     channels: "all".into(),
///     hash: false,
///     analysis: OmaAnalysis {
///         method: OmaMethod::Fdd,
///         welch: modalkit::commands::welch::WelchRequest { nperseg: Some(2048), ..Default::default() },
///         ..Default::default()
///     },
/// }).unwrap();
/// assert!(out.modes.modes.iter().any(|m| (m.frequency_hz - 25.0).abs() < 0.2));
/// ```
pub fn run(req: &OmaRequest) -> Result<OmaOutput, CommandError> {
    match req.analysis.method {
        OmaMethod::Fdd | OmaMethod::Efdd => run_fdd(req),
        OmaMethod::Ssi => run_ssi(req),
    }
}

/// Runs OMA on channels already in memory (the Python bindings): the same analysis as
/// [`run`] on a file holding these channels. The output's `path` is empty and `input` `None`.
///
/// ```
/// use modalkit::commands::oma::{OmaAnalysis, OmaMethod, run_slices};
/// use modalkit::commands::welch::Slices;
/// // Two outputs of a 12 Hz mode (zeta 2 %) driven by noise, 100 S/s for 200 s.
/// let (fs, n) = (100.0, 20_000);
/// let (w, z) = (2.0 * std::f64::consts::PI * 12.0, 0.02);
/// let (mut x, mut v, mut seed) = (0.0f64, 0.0f64, 1u64);
/// let mut a = Vec::with_capacity(n);
/// for _ in 0..n {
///     seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
///     let f = (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
///     for _ in 0..10 {
///         let dt = 0.1 / fs;
///         v += (f - 2.0 * z * w * v - w * w * x) * dt;
///         x += v * dt;
///     }
///     a.push(x);
/// }
/// let b: Vec<f64> = a.iter().map(|s| -0.5 * s).collect();
/// let names = ["a".to_string(), "b".to_string()];
/// let units = [String::new(), String::new()];
/// let data = Slices { channels: &[&a, &b], names: &names, units: &units, sample_rate_hz: fs };
/// let out = run_slices(&data, &OmaAnalysis { method: OmaMethod::Fdd, ..Default::default() }).unwrap();
/// assert!((out.modes.modes[0].frequency_hz - 12.0).abs() < 0.3);
/// ```
pub fn run_slices(data: &Slices<'_>, a: &OmaAnalysis) -> Result<OmaOutput, CommandError> {
    let n = data.check()? as u64;
    let fs = data.sample_rate_hz;
    match a.method {
        OmaMethod::Fdd | OmaMethod::Efdd => {
            let (analyzer, warnings) =
                welch::analyse_slices(data, &a.welch, default_nperseg, fdd_analyzer)?;
            let s = welch::Streamed {
                analyzer,
                names: data.names.to_vec(),
                sample_rate_hz: fs,
                samples: n,
                warnings,
                input: None,
                // OMA stays in double precision (its SVDs are of sums over many segments).
                precision: crate::spectral::Precision::F64,
            };
            fdd_output(s, PathBuf::new(), "all", a)
        }
        OmaMethod::Ssi => {
            finite(data)?;
            let x = ssi_output(data.channels, data.names.to_vec(), fs, a)?;
            Ok(OmaOutput {
                path: PathBuf::new(),
                input: None,
                settings: x.settings("all".into(), a),
                modes: x.modes,
                singular: x.singular,
                stabilization: Some(x.stabilization),
                names: x.names,
                sample_rate_hz: fs,
                samples: n,
                warnings: x.warnings,
            })
        }
    }
}

/// The samples from memory must be finite (the readers refuse NaN/inf in files).
fn finite(data: &Slices<'_>) -> Result<(), CommandError> {
    for (c, samples) in data.channels.iter().enumerate() {
        if let Some((index, value)) = samples.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(CommandError::Data {
                message: format!(
                    "sample {index} (t = {:.6} s) of channel '{}' is not finite ({value})",
                    index as f64 / data.sample_rate_hz,
                    data.names.get(c).map_or("?", |n| n.as_str())
                ),
                hint: Some("remove or interpolate the NaN/inf samples first".into()),
            });
        }
    }
    Ok(())
}

fn fdd_analyzer(
    fs: f64,
    n: usize,
    cfg: &crate::spectral::WelchConfig,
) -> Result<crate::spectral::WelchAnalyzer, crate::spectral::SpectralError> {
    analyzer(fs, n, cfg).map_err(|e| match e {
        OmaError::Spectral(s) => s,
        other => crate::spectral::SpectralError::Fft(other.to_string()),
    })
}

fn run_fdd(req: &OmaRequest) -> Result<OmaOutput, CommandError> {
    let spec = StreamSpec {
        path: &req.path,
        read: &req.read,
        hash: req.hash,
        channels: &req.channels,
    };
    let s = welch::stream_through(&spec, &req.analysis.welch, default_nperseg, fdd_analyzer)?;
    fdd_output(s, req.path.clone(), &req.channels, &req.analysis)
}

/// FDD/EFDD on the spectral matrix of every block pushed (from a file or from memory).
fn fdd_output(
    s: welch::Streamed,
    path: PathBuf,
    channels: &str,
    a: &OmaAnalysis,
) -> Result<OmaOutput, CommandError> {
    let spectra = s.analyzer.finish()?;
    let g = SpectralMatrix::from_cross_spectra(&spectra).map_err(oma_error)?;
    let band = band(a, s.sample_rate_hz / 2.0)?;
    let (modes, singular, efdd_cfg) = fdd_modes(&g, &s.names, band, a.method)?;
    let mut warnings = s.warnings;
    warnings.extend(welch::few_averages_warning(g.settings.averages));
    warnings.extend(modes.warnings.iter().cloned());
    Ok(OmaOutput {
        path,
        input: s.input,
        settings: OmaSettings {
            method: a.method,
            channels: channels.to_string(),
            band_hz: band.map(|b| [b.0, b.1]),
            fmax_hz: a.fmax_hz,
            spectral: g.settings.clone(),
            efdd: efdd_cfg,
            ssi: None,
        },
        modes,
        singular,
        stabilization: None,
        names: s.names,
        sample_rate_hz: s.sample_rate_hz,
        samples: s.samples,
        warnings,
    })
}

/// FDD (or EFDD) modes of a spectral matrix already estimated (e.g. in a report's
/// streaming pass): peaks of s1 in `band`, harmonics flagged, EFDD damping when asked.
/// Returns the modes, the singular values and the EFDD settings used.
pub fn fdd_modes(
    g: &SpectralMatrix,
    names: &[String],
    band: Option<(f64, f64)>,
    method: OmaMethod,
) -> Result<(OmaModes, SingularSpectra, Option<EfddConfig>), CommandError> {
    let cfg = FddConfig {
        peaks: PickConfig {
            fmin_hz: band.map(|b| b.0),
            fmax_hz: band.map(|b| b.1),
            ..PickConfig::default()
        },
    };
    let res = fdd(g, names, &cfg).map_err(oma_error)?;
    let width = window_width(&g.settings)?;
    let (modes, efdd_cfg) = if method == OmaMethod::Efdd {
        let ecfg = EfddConfig::default();
        let e = efdd(&res, &g.settings, &ecfg).map_err(oma_error)?;
        (select::from_efdd(&res, &e, width), Some(ecfg))
    } else {
        (select::from_fdd(&res, width), None)
    };
    Ok((modes, res.singular, efdd_cfg))
}

fn window_width(settings: &SpectralSettings) -> Result<f64, CommandError> {
    let kind = settings
        .window
        .parse()
        .map_err(|e: crate::prep::WindowError| {
            CommandError::setting("window", e.to_string(), "use hann for OMA")
        })?;
    let w = Window::new(kind, settings.nperseg, settings.symmetric)
        .map_err(|e| CommandError::setting("window", e.to_string(), "use hann for OMA"))?;
    Ok(window_half_power_width_hz(&w, settings.sample_rate_hz))
}

fn run_ssi(req: &OmaRequest) -> Result<OmaOutput, CommandError> {
    let (rec, mut warnings, hashed) = input::load(&req.path, &req.read, req.hash)?;
    let selected = input::select(
        rec.channels
            .iter()
            .map(|c| (c.name.as_str(), c.unit.as_str())),
        &req.channels,
        &req.path,
    )?;
    let fs = rec.sample_rate_hz;
    let names: Vec<String> = selected
        .iter()
        .map(|&i| rec.channels[i].name.clone())
        .collect();
    let x: Vec<&[f64]> = selected
        .iter()
        .map(|&i| rec.channels[i].samples.as_slice())
        .collect();
    let out = ssi_output(&x, names, fs, &req.analysis)?;
    warnings.extend(out.warnings.iter().cloned());
    Ok(OmaOutput {
        path: req.path.clone(),
        input: hashed.finish_if(req.hash)?,
        settings: out.settings(req.channels.clone(), &req.analysis),
        modes: out.modes,
        singular: out.singular,
        stabilization: Some(out.stabilization),
        names: out.names,
        sample_rate_hz: fs,
        samples: rec.len() as u64,
        warnings,
    })
}

/// What SSI-cov gives on the selected channels, before it is placed in an [`OmaOutput`].
struct SsiOutput {
    modes: OmaModes,
    stabilization: Stabilization,
    singular: SingularSpectra,
    spectral: SpectralSettings,
    ssi: SsiSettings,
    band: Option<(f64, f64)>,
    names: Vec<String>,
    warnings: Vec<Warning>,
}

impl SsiOutput {
    fn settings(&self, channels: String, a: &OmaAnalysis) -> OmaSettings {
        OmaSettings {
            method: a.method,
            channels,
            band_hz: self.band.map(|b| [b.0, b.1]),
            fmax_hz: a.fmax_hz,
            spectral: self.spectral.clone(),
            efdd: None,
            ssi: Some(self.ssi.clone()),
        }
    }
}

/// SSI-cov with stabilization and selection on channels `x` (all of one length).
fn ssi_output(
    x: &[&[f64]],
    names: Vec<String>,
    fs: f64,
    a: &OmaAnalysis,
) -> Result<SsiOutput, CommandError> {
    let band = band(a, fs / 2.0)?;
    let cfg = SsiConfig {
        block_rows: a.block_rows.unwrap_or(ssi::DEFAULT_BLOCK_ROWS),
        orders: a.orders.unwrap_or(ssi::DEFAULT_ORDERS),
        order_step: ssi::DEFAULT_ORDER_STEP,
        references: a.references.clone(),
    };
    let res = ssi_cov(x, fs, &cfg).map_err(oma_error)?;
    let (sel, stab_cfg, clus_cfg) = ssi_modes(&res, &names, band);
    // s1 of the spectral matrix as the stabilization diagram's background.
    let n = x.first().map_or(0, |c| c.len()) as u64;
    let wcfg = a.welch.config_with(Some(default_nperseg(n)))?;
    let g = crate::oma::fdd::spectral_matrix(x, fs, &wcfg).map_err(oma_error)?;
    let singular = singular_spectra(&g);
    let warnings = sel.modes.warnings.clone();
    Ok(SsiOutput {
        ssi: SsiSettings {
            block_rows: cfg.block_rows,
            orders: [cfg.orders.0, cfg.orders.1],
            order_step: cfg.order_step,
            references: res.references.iter().map(|&r| names[r].clone()).collect(),
            stabilization: stab_cfg,
            clustering: clus_cfg,
        },
        modes: sel.modes,
        stabilization: sel.stabilization,
        singular,
        spectral: g.settings.clone(),
        band,
        names,
        warnings,
    })
}

/// Stabilization, clustering and harmonic flags on SSI's poles, with the settings used
/// (poles outside `band` dropped).
pub fn ssi_modes(
    res: &ssi::SsiResult,
    names: &[String],
    band: Option<(f64, f64)>,
) -> (select::SsiSelection, StabilizationConfig, ClusterConfig) {
    let stab_cfg = StabilizationConfig {
        band_hz: band,
        ..StabilizationConfig::default()
    };
    let clus_cfg = ClusterConfig::default();
    let sel = select::from_ssi(res, names, &stab_cfg, &clus_cfg);
    (sel, stab_cfg, clus_cfg)
}

impl OmaOutput {
    /// The JSON Schema of the `oma` document.
    pub fn json_schema() -> schemars::Schema {
        super::output_schema::<Envelope<'static, OmaSettings, Body<'static>>>()
    }

    /// The plot (SVG): for SSI the stabilization diagram over the first singular value; for
    /// FDD and EFDD the first three singular values (log axis) with the modes marked.
    pub fn plot_svg(&self) -> Result<String, crate::plot::PlotError> {
        use crate::plot::stabilization::{Background, render_stabilization};
        use crate::plot::{Axis, Panel, Series, render};
        let s = &self.singular;
        let modes: Vec<f64> = self.modes.modes.iter().map(|m| m.frequency_hz).collect();
        if let Some(stab) = &self.stabilization {
            let bg = Background {
                label: "s1",
                frequency_hz: &s.frequency_hz,
                values: &s.values[0],
            };
            return render_stabilization(stab, Some(bg), &modes, 1000, 600);
        }
        let mut panel = Panel::new(
            format!(
                "singular values of the spectral matrix ({} channels, nperseg {}, {} averages)",
                self.names.len(),
                self.settings.spectral.nperseg,
                self.settings.spectral.averages
            ),
            Axis::linear("frequency [Hz]"),
            Axis::log("singular value"),
        );
        for (k, sv) in s.values.iter().enumerate().take(3) {
            panel = panel.with(Series::log_line(format!("s{}", k + 1), &s.frequency_hz, sv));
        }
        let (mf, mv): (Vec<f64>, Vec<f64>) = self
            .modes
            .modes
            .iter()
            .filter_map(|m| {
                let k = s.frequency_hz.iter().position(|&f| f >= m.frequency_hz)?;
                Some((m.frequency_hz, s.values[0][k]))
            })
            .unzip();
        panel = panel.with(Series::points("modes", mf, mv));
        render(&[panel], 1000, 500)
    }

    /// The `oma` JSON document.
    pub fn to_json(&self) -> Result<serde_json::Value, CommandError> {
        let body = Body {
            method: self.settings.method,
            modes: &self.modes.modes,
            candidates: &self.modes.candidates,
            outputs: &self.names,
            sample_rate_hz: self.sample_rate_hz,
            samples: self.samples,
            duration_s: self.samples as f64 / self.sample_rate_hz,
        };
        let inputs = Inputs::One(self.input.clone().unwrap_or_else(|| InputFile {
            path: self.path.display().to_string(),
            sha256: String::new(),
        }));
        Envelope::new("oma", &inputs, &self.settings, &self.warnings, &body).to_value()
    }
}

#[derive(Serialize, schemars::JsonSchema)]
struct Body<'a> {
    method: OmaMethod,
    modes: &'a [OmaMode],
    candidates: &'a [select::OmaCandidate],
    outputs: &'a [String],
    sample_rate_hz: f64,
    samples: u64,
    duration_s: f64,
}
