//! `oma`: operational (output-only) modal analysis of one recording: FDD or EFDD on the
//! cross-spectral matrix streamed through the Welch engine (memory independent of the record
//! length), or SSI-cov with stabilization and automatic selection (the record in memory).

use std::path::PathBuf;

use serde::Serialize;

use super::input::{self, InputFile};
use super::welch::{self, StreamSpec, WelchRequest, default_nperseg};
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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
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
    pub fn name(self) -> &'static str {
        match self {
            OmaMethod::Fdd => "fdd",
            OmaMethod::Efdd => "efdd",
            OmaMethod::Ssi => "ssi",
        }
    }
}

/// What to analyse, and how.
#[derive(Debug, Clone)]
pub struct OmaRequest {
    pub path: PathBuf,
    pub read: ReadOptions,
    /// Channels: `all`, or names / 1-based numbers, comma-separated.
    pub channels: String,
    pub method: OmaMethod,
    /// Frequency band searched [lo, hi], Hz (`None`: 0 to `fmax_hz` or Nyquist).
    pub band_hz: Option<(f64, f64)>,
    /// Highest frequency of interest, Hz (the band's top when no band is given).
    pub fmax_hz: Option<f64>,
    /// Welch settings of the spectral matrix (FDD/EFDD, and SSI's s1 background).
    pub welch: WelchRequest,
    /// SSI block rows (`None`: [`ssi::DEFAULT_BLOCK_ROWS`]).
    pub block_rows: Option<usize>,
    /// SSI model orders [lo, hi] (`None`: [`ssi::DEFAULT_ORDERS`]).
    pub orders: Option<(usize, usize)>,
    /// SSI reference channels among the selected ones (0-based; `None`: all).
    pub references: Option<Vec<usize>>,
    /// Take the file's sha256 in the same read.
    pub hash: bool,
}

/// `settings` of the `oma` document.
#[derive(Debug, Clone, Serialize)]
pub struct OmaSettings {
    pub method: OmaMethod,
    pub channels: String,
    pub band_hz: Option<[f64; 2]>,
    pub fmax_hz: Option<f64>,
    /// The spectral matrix's Welch settings.
    pub spectral: SpectralSettings,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub efdd: Option<EfddConfig>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ssi: Option<SsiSettings>,
}

/// SSI settings as used.
#[derive(Debug, Clone, Serialize)]
pub struct SsiSettings {
    pub block_rows: usize,
    pub orders: [usize; 2],
    pub order_step: usize,
    /// Reference channel names.
    pub references: Vec<String>,
    pub stabilization: StabilizationConfig,
    pub clustering: ClusterConfig,
}

/// The result of `oma`.
#[derive(Debug, Clone)]
pub struct OmaOutput {
    /// The recording's path, and its sha256 when hashed.
    pub path: PathBuf,
    pub input: Option<InputFile>,
    pub settings: OmaSettings,
    /// Accepted modes, candidates and warnings.
    pub modes: OmaModes,
    /// Singular values of the spectral matrix (for the s1 plot).
    pub singular: SingularSpectra,
    /// SSI's classified poles (for the stabilization diagram).
    pub stabilization: Option<Stabilization>,
    pub names: Vec<String>,
    pub sample_rate_hz: f64,
    pub samples: u64,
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

fn band(req: &OmaRequest, nyquist: f64) -> Result<Option<(f64, f64)>, CommandError> {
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
            "give LO:HI with 0 <= LO < HI, e.g. --band 1:50",
        ));
    }
    Ok(b)
}

/// Runs OMA on one recording.
///
/// ```
/// use modalkit::commands::oma::{OmaMethod, OmaRequest, run};
/// let out = run(&OmaRequest {
///     path: "tests/data/synth/ambient_5dof_500hz.wav".into(),
///     read: Default::default(),
///     channels: "all".into(),
///     method: OmaMethod::Fdd,
///     band_hz: None,
///     fmax_hz: None,
///     welch: modalkit::commands::welch::WelchRequest { nperseg: Some(2048), ..Default::default() },
///     block_rows: None,
///     orders: None,
///     references: None,
///     hash: false,
/// }).unwrap();
/// assert!(out.modes.modes.iter().any(|m| (m.frequency_hz - 25.0).abs() < 0.2));
/// ```
pub fn run(req: &OmaRequest) -> Result<OmaOutput, CommandError> {
    match req.method {
        OmaMethod::Fdd | OmaMethod::Efdd => run_fdd(req),
        OmaMethod::Ssi => run_ssi(req),
    }
}

fn run_fdd(req: &OmaRequest) -> Result<OmaOutput, CommandError> {
    let spec = StreamSpec {
        path: &req.path,
        read: &req.read,
        hash: req.hash,
        channels: &req.channels,
    };
    let s = welch::stream_through(&spec, &req.welch, default_nperseg, |fs, n, cfg| {
        analyzer(fs, n, cfg).map_err(|e| match e {
            OmaError::Spectral(s) => s,
            other => crate::spectral::SpectralError::Fft(other.to_string()),
        })
    })?;
    let spectra = s.analyzer.finish()?;
    let g = SpectralMatrix::from_cross_spectra(&spectra).map_err(oma_error)?;
    let band = band(req, s.sample_rate_hz / 2.0)?;
    let (modes, singular, efdd_cfg) = fdd_modes(&g, &s.names, band, req.method)?;
    let mut warnings = s.warnings;
    warnings.extend(welch::few_averages_warning(g.settings.averages));
    warnings.extend(modes.warnings.iter().cloned());
    Ok(OmaOutput {
        path: req.path.clone(),
        input: s.input,
        settings: OmaSettings {
            method: req.method,
            channels: req.channels.clone(),
            band_hz: band.map(|b| [b.0, b.1]),
            fmax_hz: req.fmax_hz,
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
    let band = band(req, fs / 2.0)?;
    let cfg = SsiConfig {
        block_rows: req.block_rows.unwrap_or(ssi::DEFAULT_BLOCK_ROWS),
        orders: req.orders.unwrap_or(ssi::DEFAULT_ORDERS),
        order_step: ssi::DEFAULT_ORDER_STEP,
        references: req.references.clone(),
    };
    let res = ssi_cov(&x, fs, &cfg).map_err(oma_error)?;
    let (sel, stab_cfg, clus_cfg) = ssi_modes(&res, &names, band);
    // s1 of the spectral matrix as the stabilization diagram's background.
    let n = rec.len() as u64;
    let wcfg = req.welch.config_with(Some(default_nperseg(n)))?;
    let g = crate::oma::fdd::spectral_matrix(&x, fs, &wcfg).map_err(oma_error)?;
    let singular = singular_spectra(&g);
    warnings.extend(sel.modes.warnings.iter().cloned());
    Ok(OmaOutput {
        path: req.path.clone(),
        input: hashed.finish_if(req.hash)?,
        settings: OmaSettings {
            method: req.method,
            channels: req.channels.clone(),
            band_hz: band.map(|b| [b.0, b.1]),
            fmax_hz: req.fmax_hz,
            spectral: g.settings.clone(),
            efdd: None,
            ssi: Some(SsiSettings {
                block_rows: cfg.block_rows,
                orders: [cfg.orders.0, cfg.orders.1],
                order_step: cfg.order_step,
                references: res.references.iter().map(|&r| names[r].clone()).collect(),
                stabilization: stab_cfg,
                clustering: clus_cfg,
            }),
        },
        modes: sel.modes,
        singular,
        stabilization: Some(sel.stabilization),
        names,
        sample_rate_hz: fs,
        samples: n,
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

#[derive(Serialize)]
struct Body<'a> {
    method: OmaMethod,
    modes: &'a [OmaMode],
    candidates: &'a [select::OmaCandidate],
    outputs: &'a [String],
    sample_rate_hz: f64,
    samples: u64,
    duration_s: f64,
}
