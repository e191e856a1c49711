//! `damping`: damping from a free-decay record (log decrement with a 95 % interval, Hilbert
//! envelope, amplitude dependence, half-power on the record's spectrum), for one mode or every
//! mode the spectrum shows, with the sampling checks for time-domain work.
//!
//! [`run`] reads a file; [`analyse`] works on a [`Recording`] already in memory (the Python
//! bindings' entry point).

use std::path::PathBuf;

use serde::Serialize;

#[cfg(feature = "cli")]
use super::flags;
use super::input::{self, InputFile};
use super::{CommandError, Envelope, Inputs};
use crate::damping::decay::{self, DecayAnalysis};
use crate::damping::{DampingError, DecayConfig, analyse_all_modes, analyse_decay};
use crate::io::ReadOptions;
use crate::sampling::{CheckConfig, check_recording};
use crate::{Recording, Warning};

/// Metadata keys (CSV `# key: value`) that declare an exponential window on the record.
/// `exponential.tau_s` is the key the `frf` command writes for its exponential window.
pub const EXP_WINDOW_KEYS: [&str; 3] = [
    "exponential_window_tau_s",
    "exp_window_tau_s",
    "exponential.tau_s",
];

/// Mass and stiffness for the damping coefficient c = 2 zeta sqrt(k m).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Physical {
    /// No coefficient.
    #[default]
    None,
    /// Translational: mass, kg, and stiffness, N/m.
    Linear {
        /// m, kg.
        mass: f64,
        /// k, N/m.
        stiffness: f64,
    },
    /// Torsional: moment of inertia, kg m^2, and stiffness, N m/rad.
    Torsional {
        /// J, kg m^2.
        inertia: f64,
        /// k_theta, N m/rad.
        stiffness: f64,
    },
}

impl Physical {
    /// The pair a front end was given (`mass`, `stiffness`, `inertia`, `torsional_stiffness`,
    /// each optional): both of one pair, or none; anything else is a setting error.
    pub fn from_parts(
        mass: Option<f64>,
        stiffness: Option<f64>,
        inertia: Option<f64>,
        torsional_stiffness: Option<f64>,
    ) -> Result<Self, CommandError> {
        match (mass, stiffness, inertia, torsional_stiffness) {
            (None, None, None, None) => Ok(Physical::None),
            (Some(mass), Some(stiffness), None, None) => Ok(Physical::Linear { mass, stiffness }),
            (None, None, Some(inertia), Some(stiffness)) => {
                Ok(Physical::Torsional { inertia, stiffness })
            }
            _ => Err(CommandError::Data {
                message: "give `mass` with `stiffness` (translational), or `inertia` with \
                          `torsional_stiffness` (torsional)"
                    .into(),
                hint: Some("c = 2 zeta sqrt(k m) needs both the mass and the stiffness".into()),
            }),
        }
    }
}

/// The analysis settings (everything but the input). With the `cli` feature these are the
/// flags of `modalkit damping` (the CLI fills `physical` from its own four flags); their docs
/// are its `--help`. `exp_window_tau` defaults to any of [`EXP_WINDOW_KEYS`] in the metadata.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct DampingParams {
    /// Channel: name or 1-based number (default: the first channel).
    #[cfg_attr(feature = "cli", arg(long, value_name = "C"))]
    pub channel: Option<String>,
    /// Band-pass LO:HI Hz (zero-phase Butterworth) around one mode before the analysis.
    #[cfg_attr(feature = "cli", arg(long, value_name = "LO:HI",
        value_parser = flags::parse_range::<f64>))]
    pub band: Option<(f64, f64)>,
    /// Analyse every mode seen in the spectrum, each in its own band.
    #[cfg_attr(feature = "cli", arg(long))]
    pub all_modes: bool,
    /// Fit window start, s (default: the largest peak).
    #[cfg_attr(feature = "cli", arg(long, value_name = "S"))]
    pub start: Option<f64>,
    /// Fit window end, s (default: the last peak above the noise floor).
    #[cfg_attr(feature = "cli", arg(long, value_name = "S"))]
    pub end: Option<f64>,
    /// Fit at most N cycles from the start.
    #[cfg_attr(feature = "cli", arg(long, value_name = "N"))]
    pub cycles: Option<f64>,
    /// Mass and stiffness for the damping coefficient ([`Physical::from_parts`] makes it from
    /// `mass`, `stiffness`, `inertia` and `torsional_stiffness`).
    #[cfg_attr(feature = "cli", arg(skip))]
    pub physical: Physical,
    /// The record was multiplied by exp(-t/tau) (impact-test exponential window): remove the
    /// damping it added (zeta_w = 1/(tau w_n)); the JSON's `exponential_window` states the
    /// measured, added and corrected zeta. Default: the record's metadata key
    /// `exponential_window_tau_s` (CSV `# exponential_window_tau_s: 0.5`), if present.
    #[cfg_attr(
        feature = "cli",
        arg(long, value_name = "S", visible_alias = "exponential-tau")
    )]
    pub exp_window_tau: Option<f64>,
    /// Butterworth order of the band-pass (applied forward and backward).
    #[cfg_attr(feature = "cli", arg(long, value_name = "N",
        default_value_t = DampingParams::default().band_order))]
    pub band_order: usize,
}

impl Default for DampingParams {
    fn default() -> Self {
        DampingParams {
            channel: None,
            band: None,
            all_modes: false,
            start: None,
            end: None,
            cycles: None,
            physical: Physical::None,
            exp_window_tau: None,
            band_order: decay::DEFAULT_BAND_ORDER,
        }
    }
}

/// A damping analysis of a file.
#[derive(Debug, Clone)]
pub struct DampingRequest {
    /// The recording.
    pub path: PathBuf,
    /// How to read it.
    pub read: ReadOptions,
    /// The analysis settings.
    pub params: DampingParams,
    /// Take the file's sha256 in the same read.
    pub hash: bool,
}

/// `settings` of the `damping` document.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct DampingSettings {
    /// The reader's format name.
    pub format: String,
    /// Sample rate override given, Hz.
    pub fs: Option<f64>,
    /// Sample rate used, Hz.
    pub sample_rate_hz: f64,
    /// The channel selector.
    pub channel: String,
    /// Band-pass [low, high] Hz.
    pub band_hz: Option<[f64; 2]>,
    /// Butterworth order.
    pub band_order: usize,
    /// Fit window start, s.
    pub start_s: Option<f64>,
    /// Fit window end, s.
    pub end_s: Option<f64>,
    /// Cycles fitted at most.
    pub cycles: Option<f64>,
    /// Every mode analysed.
    pub all_modes: bool,
    /// Exponential window time constant, s.
    pub exp_window_tau_s: Option<f64>,
    /// Where tau came from (`exp_window_tau`, or `metadata 'key'`).
    pub exp_window_tau_source: Option<String>,
    /// m, kg.
    pub mass_kg: Option<f64>,
    /// k, N/m.
    pub stiffness_n_per_m: Option<f64>,
    /// J, kg m^2.
    pub inertia_kg_m2: Option<f64>,
    /// k_theta, N m/rad.
    pub torsional_stiffness_n_m_per_rad: Option<f64>,
    /// Peaks count when at least this many times their noise.
    pub noise_floor_factor: f64,
    /// Confidence of the intervals.
    pub confidence: f64,
}

/// The damping coefficient c and what it was computed from.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Coefficient {
    /// c.
    pub value: f64,
    /// `kg/s` or `N m s/rad`.
    pub unit: &'static str,
    /// 2 sqrt(k m) (or 2 sqrt(k_theta J)).
    pub critical_damping: f64,
    /// m, kg (translational).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass_kg: Option<f64>,
    /// k, N/m (translational).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stiffness_n_per_m: Option<f64>,
    /// J, kg m^2 (torsional).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub inertia_kg_m2: Option<f64>,
    /// k_theta, N m/rad (torsional).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub torsional_stiffness_n_m_per_rad: Option<f64>,
}

/// One analysed mode and its damping coefficient (when mass and stiffness were given).
#[derive(Debug, Clone)]
pub struct ModeDamping {
    /// The decay analysis.
    pub analysis: DecayAnalysis,
    /// c, when [`Physical`] was given.
    pub coefficient: Option<Coefficient>,
}

/// The damping analysis.
#[derive(Debug, Clone)]
pub struct DampingOutput {
    /// Path and sha256 (when hashed).
    pub input: Option<InputFile>,
    /// The settings used.
    pub settings: DampingSettings,
    /// The analysed channel's name.
    pub channel: String,
    /// Its unit.
    pub unit: String,
    /// Its label (name and unit) for text and plots.
    pub label: String,
    /// The strongest analysed mode (the only one without `all_modes`).
    pub primary: ModeDamping,
    /// With `all_modes`: the other analysed modes.
    pub others: Vec<ModeDamping>,
    /// Reader, sampling-check and analysis warnings.
    pub warnings: Vec<Warning>,
}

/// Reads the file and analyses its decay.
///
/// ```
/// use modalkit::commands::damping::{DampingRequest, run};
/// let out = run(&DampingRequest {
///     path: "data/decay_sdof.csv".into(),
///     read: Default::default(),
///     params: Default::default(),
///     hash: false,
/// }).unwrap();
/// assert!(out.primary.analysis.zeta > 0.0 && out.primary.analysis.zeta < 0.1);
/// ```
pub fn run(req: &DampingRequest) -> Result<DampingOutput, CommandError> {
    check_params(&req.params)?;
    let (rec, warnings, hashed) = input::load(&req.path, &req.read, req.hash)?;
    let mut out = analyse(&rec, &req.params, warnings)?;
    out.input = hashed.finish_if(req.hash)?;
    out.settings.fs = req.read.fs;
    Ok(out)
}

fn check_params(p: &DampingParams) -> Result<(), CommandError> {
    let positive = |name: &'static str, v: f64| -> Result<f64, CommandError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(CommandError::setting(
                name,
                format!("must be a positive number, got {v}"),
                "e.g. `mass` 3 `stiffness` 43 (textbook Example 2.9)",
            ))
        }
    };
    match p.physical {
        Physical::None => {}
        Physical::Linear { mass, stiffness } => {
            positive("mass", mass)?;
            positive("stiffness", stiffness)?;
        }
        Physical::Torsional { inertia, stiffness } => {
            positive("inertia", inertia)?;
            positive("torsional_stiffness", stiffness)?;
        }
    }
    // The decay settings are checked once, by the analysis's own configuration.
    decay_config(p, None).check().map_err(|e| {
        setting_error(e).unwrap_or_else(|source| CommandError::Damping {
            context: "the damping settings cannot be used".into(),
            source,
            hint: None,
        })
    })
}

/// The decay analysis's configuration from the request.
fn decay_config(p: &DampingParams, tau: Option<f64>) -> DecayConfig {
    DecayConfig {
        band_hz: p.band,
        start_s: p.start,
        end_s: p.end,
        cycles: p.cycles,
        band_order: p.band_order,
        exponential_window_tau_s: tau,
        ..DecayConfig::default()
    }
}

/// A refused decay setting as the request names it, with what to do; any other damping
/// error is given back.
fn setting_error(err: DampingError) -> Result<CommandError, DampingError> {
    let DampingError::Setting { setting, message } = err else {
        return Err(err);
    };
    let (name, hint) = match setting {
        "band_hz" => ("band", "e.g. `band` 8:12 around a mode near 10 Hz"),
        "start_s" => ("start", "times are in seconds from the first sample"),
        "end_s" => ("end", "times are in seconds from the first sample"),
        "cycles" => ("cycles", "e.g. `cycles` 10"),
        "band_order" => ("band_order", "e.g. `band_order` 4"),
        _ => return Err(DampingError::Setting { setting, message }),
    };
    Ok(CommandError::setting(name, message, hint))
}

/// What to do about a damping error, naming the settings that help.
fn damping_hint(err: &DampingError) -> Option<String> {
    let h = match err {
        DampingError::NotOscillating { .. } => {
            "log decrement needs an underdamped record (zeta < 1) that rings for at least a few \
             cycles; check the channel, and that the record contains the decay"
        }
        DampingError::TooFewPeaks { .. } => {
            "use a longer or less noisy record, set the window with `start`/`end`, or isolate \
             the mode with `band` LO:HI"
        }
        DampingError::NoModeInBand { .. } => {
            "widen `band`, or leave it out to see the modes the record has"
        }
        DampingError::NotDecaying { .. } => {
            "give a free-decay record (after the excitation stopped); `start` S skips the \
             forced part"
        }
        DampingError::WindowDominates { .. } => {
            "check `exp_window_tau`: the window must decay much more slowly than the mode"
        }
        _ => return None,
    };
    Some(h.to_string())
}

/// The exponential window's tau and where it came from: the request, else the record's
/// metadata.
fn window_tau(
    rec: &Recording,
    p: &DampingParams,
) -> Result<(Option<f64>, Option<String>), CommandError> {
    let path = || {
        rec.source
            .path
            .as_ref()
            .map_or("the record".to_string(), |p| format!("'{}'", p.display()))
    };
    let (tau, source) = match p.exp_window_tau {
        Some(t) => (Some(t), Some("`exp_window_tau`".to_string())),
        None => match rec
            .metadata
            .iter()
            .find(|(k, _)| EXP_WINDOW_KEYS.contains(&k.trim().to_ascii_lowercase().as_str()))
        {
            Some((k, v)) => {
                let t = v
                    .trim()
                    .trim_end_matches('s')
                    .trim()
                    .parse::<f64>()
                    .map_err(|_| CommandError::Data {
                        message: format!(
                            "metadata '{k}: {v}' in {} is not a number of seconds",
                            path()
                        ),
                        hint: Some("write it as `# exponential_window_tau_s: 0.5`".into()),
                    })?;
                (Some(t), Some(format!("metadata '{k}'")))
            }
            None => (None, None),
        },
    };
    if let Some(t) = tau
        && !(t.is_finite() && t > 0.0)
    {
        return Err(CommandError::setting(
            "exp_window_tau",
            format!(
                "(the exponential window time constant tau) must be a positive number of \
                 seconds, got {t}{}",
                source
                    .as_deref()
                    .map_or(String::new(), |s| format!(" (from {s})"))
            ),
            "w(t) = exp(-t/tau): e.g. `exp_window_tau` 0.5",
        ));
    }
    Ok((tau, source))
}

/// The coefficient of one analysed mode.
fn coefficient(a: &DecayAnalysis, phys: Physical) -> Result<Option<Coefficient>, CommandError> {
    let c = |zeta: f64, m: f64, k: f64| {
        crate::damping::damping_coefficient(zeta, m, k).map_err(|e| CommandError::Data {
            message: e.to_string(),
            hint: None,
        })
    };
    Ok(match phys {
        Physical::None => None,
        Physical::Linear { mass, stiffness } => Some(Coefficient {
            value: c(a.zeta, mass, stiffness)?,
            unit: "kg/s",
            critical_damping: 2.0 * (mass * stiffness).sqrt(),
            mass_kg: Some(mass),
            stiffness_n_per_m: Some(stiffness),
            inertia_kg_m2: None,
            torsional_stiffness_n_m_per_rad: None,
        }),
        Physical::Torsional { inertia, stiffness } => Some(Coefficient {
            value: c(a.zeta, inertia, stiffness)?,
            unit: "N m s/rad",
            critical_damping: 2.0 * (inertia * stiffness).sqrt(),
            mass_kg: None,
            stiffness_n_per_m: None,
            inertia_kg_m2: Some(inertia),
            torsional_stiffness_n_m_per_rad: Some(stiffness),
        }),
    })
}

/// Analyses the decay of one channel of a recording in memory; `warnings` (e.g. the reader's)
/// come first in the output's list. `settings.fs` is `None` (no reader override).
///
/// ```
/// use modalkit::{Channel, Recording, Source};
/// use modalkit::commands::damping::{DampingParams, analyse};
/// let fs = 1000.0;
/// let x: Vec<f64> = (0..4000)
///     .map(|i| {
///         let t = i as f64 / fs;
///         (-0.02 * 2.0 * std::f64::consts::PI * 10.0 * t).exp()
///             * (2.0 * std::f64::consts::PI * 10.0 * t).cos()
///     })
///     .collect();
/// let rec = Recording::new(fs, vec![Channel::new("x", "m", x)], Source::default()).unwrap();
/// let out = analyse(&rec, &DampingParams::default(), Vec::new()).unwrap();
/// assert!((out.primary.analysis.zeta - 0.02).abs() < 1e-3);
/// ```
pub fn analyse(
    rec: &Recording,
    p: &DampingParams,
    mut warnings: Vec<Warning>,
) -> Result<DampingOutput, CommandError> {
    check_params(p)?;
    let selector = p.channel.clone().unwrap_or_else(|| "1".into());
    let index = rec
        .channel_index(&selector)
        .map_err(|source| CommandError::Channels {
            path: rec
                .source
                .path
                .as_ref()
                .map_or(String::new(), |p| p.display().to_string()),
            source,
        })?;
    let channel = &rec.channels[index];
    let fs = rec.sample_rate_hz;
    let (tau, tau_source) = window_tau(rec, p)?;
    let cfg = decay_config(p, tau);
    let context = || match &rec.source.path {
        Some(path) => format!(
            "cannot identify damping in channel '{}' of '{}'",
            channel.name,
            path.display()
        ),
        None => format!("cannot identify damping in channel '{}'", channel.name),
    };
    let failed = |source: DampingError| match setting_error(source) {
        Ok(refused) => refused,
        Err(source) => CommandError::Damping {
            hint: damping_hint(&source),
            context: context(),
            source,
        },
    };
    let (primary, others) = if p.all_modes {
        let (_, results) = analyse_all_modes(&channel.samples, fs, &cfg).map_err(failed)?;
        let mut ok: Vec<DecayAnalysis> = Vec::new();
        let mut why_not: Vec<String> = Vec::new();
        for r in results {
            match r {
                Ok(a) => ok.push(a),
                Err(e) => why_not.push(e.to_string()),
            }
        }
        if ok.is_empty() {
            return Err(CommandError::Data {
                message: format!(
                    "{}: no mode could be analysed: {}",
                    context(),
                    why_not.first().cloned().unwrap_or_default()
                ),
                hint: Some(
                    "isolate one mode with `band` LO:HI, or set the window with `start`/`end`"
                        .into(),
                ),
            });
        }
        for why in why_not {
            warnings.push(Warning::new(super::codes::MODE_NOT_ANALYSED, why));
        }
        // The strongest analysed mode carries the top-level fields.
        let level = |x: &DecayAnalysis| {
            x.modes_seen
                .iter()
                .find(|m| m.frequency_hz == x.analysed_mode_hz)
                .map_or(f64::NEG_INFINITY, |m| m.level_db)
        };
        let strongest = ok
            .iter()
            .enumerate()
            .max_by(|a, b| level(a.1).total_cmp(&level(b.1)))
            .map_or(0, |(i, _)| i);
        let primary = ok.remove(strongest);
        (primary, ok)
    } else {
        (
            analyse_decay(&channel.samples, fs, &cfg).map_err(failed)?,
            Vec::new(),
        )
    };
    // The sampling checks, for time-domain work, up to the analysed frequency.
    let highest = std::iter::once(&primary)
        .chain(others.iter())
        .map(|a| a.natural_frequency_hz)
        .fold(0.0f64, f64::max);
    let check = check_recording(
        rec,
        &CheckConfig {
            max_freq_hz: (highest > 0.0).then_some(highest),
            time_domain: true,
            channels: Some(vec![index]),
            ..CheckConfig::default()
        },
        &[],
    );
    let check_warnings = match check {
        Ok(r) => r.warnings(),
        Err(e) => vec![Warning::new(
            super::codes::SAMPLING_CHECK_FAILED,
            e.to_string(),
        )],
    };
    let mut own: Vec<Warning> = primary.warnings.clone();
    own.retain(|w| !check_warnings.iter().any(|c| c.code == w.code));
    warnings.extend(check_warnings);
    warnings.extend(own);

    let (mass, stiffness, inertia, torsional) = match p.physical {
        Physical::None => (None, None, None, None),
        Physical::Linear { mass, stiffness } => (Some(mass), Some(stiffness), None, None),
        Physical::Torsional { inertia, stiffness } => (None, None, Some(inertia), Some(stiffness)),
    };
    let settings = DampingSettings {
        format: rec.source.format.clone(),
        fs: None,
        sample_rate_hz: fs,
        channel: selector,
        band_hz: p.band.map(|(l, h)| [l, h]),
        band_order: p.band_order,
        start_s: p.start,
        end_s: p.end,
        cycles: p.cycles,
        all_modes: p.all_modes,
        exp_window_tau_s: tau,
        exp_window_tau_source: tau_source,
        mass_kg: mass,
        stiffness_n_per_m: stiffness,
        inertia_kg_m2: inertia,
        torsional_stiffness_n_m_per_rad: torsional,
        noise_floor_factor: decay::NOISE_FLOOR_FACTOR,
        confidence: crate::damping::logdec::CONFIDENCE,
    };
    let with_c = |a: DecayAnalysis| -> Result<ModeDamping, CommandError> {
        Ok(ModeDamping {
            coefficient: coefficient(&a, p.physical)?,
            analysis: a,
        })
    };
    let primary = with_c(primary)?;
    let others = others
        .into_iter()
        .map(with_c)
        .collect::<Result<Vec<_>, _>>()?;
    Ok(DampingOutput {
        input: None,
        settings,
        channel: channel.name.clone(),
        unit: channel.unit.clone(),
        label: channel.label(),
        primary,
        others,
        warnings,
    })
}

impl DampingOutput {
    /// The `--plot` SVG of the reported decay: the record, its envelope and the fit.
    pub fn plot_svg(&self) -> Result<String, crate::plot::PlotError> {
        crate::plot::damping::render_decay(&self.primary.analysis, &self.label, 900, 700)
    }

    /// The JSON Schema of the `damping` document.
    pub fn json_schema() -> schemars::Schema {
        super::output_schema::<Envelope<'static, DampingSettings, Body<'static>>>()
    }

    /// Every analysed mode, by frequency.
    pub fn modes(&self) -> Vec<&ModeDamping> {
        let mut all: Vec<&ModeDamping> = std::iter::once(&self.primary)
            .chain(self.others.iter())
            .collect();
        all.sort_by(|a, b| {
            a.analysis
                .natural_frequency_hz
                .total_cmp(&b.analysis.natural_frequency_hz)
        });
        all
    }

    /// The `damping` JSON document.
    pub fn to_json(&self) -> Result<serde_json::Value, CommandError> {
        let body = Body {
            mode: ModeView::of(&self.primary),
            channel: &self.channel,
            unit: &self.unit,
            modes: self
                .settings
                .all_modes
                .then(|| self.modes().into_iter().map(ModeView::of).collect()),
        };
        let inputs = Inputs::Many(self.input.iter().cloned().collect());
        Envelope::new("damping", &inputs, &self.settings, &self.warnings, &body).to_value()
    }
}

#[derive(Serialize, schemars::JsonSchema)]
struct Body<'a> {
    #[serde(flatten)]
    mode: ModeView<'a>,
    channel: &'a str,
    unit: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    modes: Option<Vec<ModeView<'a>>>,
}

/// One analysed mode as JSON.
#[derive(Serialize, schemars::JsonSchema)]
struct ModeView<'a> {
    natural_frequency_hz: f64,
    damped_frequency_hz: f64,
    /// null (infinite) for zeta >= 1.
    #[schemars(with = "Option<f64>")]
    log_decrement: f64,
    zeta: f64,
    zeta_ci95: [f64; 2],
    fit_r2: f64,
    method: &'a str,
    estimate: &'a decay::Estimate,
    time_fit: &'a Option<crate::damping::timefit::DecaySineFit>,
    peaks_used: &'a [decay::ReportedPeak],
    window_s: [f64; 2],
    decay_rate_per_s: f64,
    noise_rms: f64,
    log_decrement_n_peak: &'a Option<crate::damping::logdec::NPeakDecrement>,
    envelope: &'a Option<crate::damping::envelope::EnvelopeFit>,
    half_power: &'a Option<crate::damping::HalfPower>,
    amplitude_dependence: &'a Option<crate::damping::amplitude::AmplitudeDependence>,
    band: &'a Option<decay::AppliedBand>,
    modes_seen: &'a [crate::damping::peaks::SpectralMode],
    analysed_mode_hz: f64,
    exponential_window: &'a Option<crate::damping::ExponentialWindowCorrection>,
    fit: &'a crate::damping::logdec::LogDecrementFit,
    #[serde(skip_serializing_if = "Option::is_none")]
    damping_coefficient: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    damping_coefficient_detail: Option<&'a Coefficient>,
}

impl<'a> ModeView<'a> {
    fn of(m: &'a ModeDamping) -> Self {
        let a = &m.analysis;
        ModeView {
            natural_frequency_hz: a.natural_frequency_hz,
            damped_frequency_hz: a.damped_frequency_hz,
            log_decrement: a.log_decrement,
            zeta: a.zeta,
            zeta_ci95: a.zeta_ci95,
            fit_r2: a.fit.fit_r2,
            method: &a.method,
            estimate: &a.estimate,
            time_fit: &a.time_fit,
            peaks_used: &a.peaks_used,
            window_s: a.window_s,
            decay_rate_per_s: a.fit.decay_rate_per_s,
            noise_rms: a.noise_rms,
            log_decrement_n_peak: &a.n_peak,
            envelope: &a.envelope,
            half_power: &a.half_power,
            amplitude_dependence: &a.amplitude_dependence,
            band: &a.band,
            modes_seen: &a.modes_seen,
            analysed_mode_hz: a.analysed_mode_hz,
            exponential_window: &a.exponential_window,
            fit: &a.fit,
            damping_coefficient: m.coefficient.as_ref().map(|c| c.value),
            damping_coefficient_detail: m.coefficient.as_ref(),
        }
    }
}
