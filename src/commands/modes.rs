//! `modes`: modal parameters from recordings (the FRF step runs first) or from FRF files
//! (`frf --out` CSV, or UFF 58 FRFs), by peak picking or by the LSCF multi-mode fit.
//!
//! Everything a front end would otherwise decide lives here: which files are FRF files, the
//! FRF form peak picking assumes, the mains lines in the responses' own spectra, the warnings
//! on modes above the band the hits excited and on mains lines, the comparison with a
//! baseline, the LSCF band from `fmin`/`fmax`, and the JSON document.
//!
//! [`run`] reads files; [`analyse`] works on recordings in memory and [`analyse_frfs`] on FRF
//! results in memory (the Python bindings' entry points).

use std::path::{Path, PathBuf};

use serde::Serialize;

#[cfg(feature = "cli")]
use super::flags;
use super::input::{self, InputFile};
use super::{CommandError, Envelope, Inputs};
use crate::frf::{self, Estimator, FrfConfig, FrfResult, ImpactWindow, OutputSelection};
use crate::io::ReadOptions;
use crate::modal::fit::{FitConfig, FitResult, fit_outputs};
use crate::modal::{
    self, BaselineMode, ClusterConfig, FrfForm, Indicator, ModalFrf, ModalResult, ModeComparison,
    PickConfig, StabilizationConfig,
};
use crate::sampling::{self, CheckConfig};
use crate::{Recording, Warning};

/// How the modes are found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum ModesMethod {
    /// Peak picking (the textbook's method).
    #[default]
    Peak,
    /// The LSCF multi-mode fit over model orders, with a stabilization diagram and automatic
    /// pole selection.
    Lscf,
}

impl ModesMethod {
    /// The method's name in settings and JSON: `peak` or `lscf`.
    pub fn name(self) -> &'static str {
        match self {
            ModesMethod::Peak => "peak",
            ModesMethod::Lscf => "lscf",
        }
    }
}

/// Its [`name`](ModesMethod::name).
impl std::fmt::Display for ModesMethod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// `peak` or `lscf`, in any case.
///
/// ```
/// use modalkit::commands::modes::ModesMethod;
/// assert_eq!("LSCF".parse::<ModesMethod>(), Ok(ModesMethod::Lscf));
/// assert!("ssi".parse::<ModesMethod>().is_err());
/// ```
impl std::str::FromStr for ModesMethod {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "peak" => Ok(ModesMethod::Peak),
            "lscf" => Ok(ModesMethod::Lscf),
            _ => Err(format!("'{s}' is not peak or lscf")),
        }
    }
}

/// The `modes` settings (everything but the inputs). With the `cli` feature these are the
/// flags of `modalkit modes`; their docs are its `--help`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct ModesParams {
    /// Force (input) channel: name or 1-based number. Required for recordings; for FRF files,
    /// the input they must have been measured with (default: any).
    #[cfg_attr(feature = "cli", arg(long, value_name = "C"))]
    pub input: Option<String>,
    /// Response channels, comma-separated (`all`: every channel but the input). Required for
    /// recordings; for an FRF CSV it selects outputs (default: all).
    #[cfg_attr(feature = "cli", arg(long = "output", value_name = "C[,C...]",
        value_parser = flags::parsed::<OutputSelection>))]
    pub outputs: Option<OutputSelection>,
    /// Lowest frequency searched, Hz (default: the first line above 0 Hz).
    #[cfg_attr(feature = "cli", arg(long, value_name = "HZ"))]
    pub fmin: Option<f64>,
    /// Highest frequency searched, Hz (default: the last line).
    #[cfg_attr(feature = "cli", arg(long, value_name = "HZ"))]
    pub fmax: Option<f64>,
    /// Report at most N modes (the most prominent peaks).
    #[cfg_attr(feature = "cli", arg(long, value_name = "N"))]
    pub max_modes: Option<usize>,
    /// Report peaks on mains lines (50/60 Hz and harmonics) as modes, with a warning.
    #[cfg_attr(feature = "cli", arg(long))]
    pub include_mains: bool,
    /// Mains base frequencies whose harmonics are flagged, Hz.
    #[cfg_attr(feature = "cli", arg(long, value_name = "HZ[,HZ]", value_delimiter = ',',
        default_values_t = ModesParams::default().mains_hz))]
    pub mains_hz: Vec<f64>,
    /// Minimum peak prominence, dB.
    #[cfg_attr(feature = "cli", arg(long, value_name = "DB",
        default_value_t = ModesParams::default().min_prominence))]
    pub min_prominence: f64,
    /// A peak must stand this many times the local noise (dB rms line-to-line scatter) above
    /// its base.
    #[cfg_attr(feature = "cli", arg(long, value_name = "X",
        default_value_t = ModesParams::default().noise_factor))]
    pub noise_factor: f64,
    /// Coherence required at a peak (ignored with a single average).
    #[cfg_attr(feature = "cli", arg(long, value_name = "G",
        default_value_t = ModesParams::default().min_coherence))]
    pub min_coherence: f64,
    /// Minimum separation between peaks, Hz (default: 3 frequency lines).
    #[cfg_attr(feature = "cli", arg(long, value_name = "HZ"))]
    pub min_separation: Option<f64>,
    /// Peak indicator over outputs: `svd` (first singular value; outputs share units) or `sum`
    /// (sum of each output's magnitude over its maximum).
    // The flag's word for the default, `svd` (its `Display` is the JSON's name).
    #[cfg_attr(feature = "cli", arg(long, default_value = "svd",
        value_parser = flags::one_of::<Indicator>(&["svd", "sum"])))]
    pub indicator: Indicator,
    /// FRF estimator for recordings.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = ModesParams::default().estimator,
        value_parser = flags::one_of::<Estimator>(&["h1", "h2"])))]
    pub estimator: Estimator,
    /// Impact window for recordings: `none`, `force-exponential` (damping corrected) or `hann`.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = ModesParams::default().window,
        value_parser = flags::one_of::<ImpactWindow>(&["none", "force-exponential", "hann"])))]
    pub window: ImpactWindow,
    /// `peak` (peak picking, the textbook's method) or `lscf` (multi-mode fit over model
    /// orders with a stabilization diagram and automatic pole selection).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = ModesParams::default().method,
        value_parser = flags::one_of::<ModesMethod>(&["peak", "lscf"])))]
    pub method: ModesMethod,
    /// Baseline modes to compare with (MAC and frequency shift per mode); the CLI reads them
    /// from `--compare`.
    #[cfg_attr(feature = "cli", arg(skip))]
    pub compare: Option<Vec<BaselineMode>>,
    /// LSCF: lowest and highest model order (every second order is analysed).
    #[cfg_attr(feature = "cli", arg(long, value_name = "LO:HI",
        value_parser = flags::parse_range::<usize>))]
    pub orders: Option<(usize, usize)>,
    /// LSCF: band fitted, Hz (default: `fmin`/`fmax`, else every line above 0 Hz).
    #[cfg_attr(feature = "cli", arg(long, value_name = "LO:HI",
        value_parser = flags::parse_range::<f64>))]
    pub band: Option<(f64, f64)>,
    /// LSCF: choose the stable poles nearest these frequencies instead of the automatic choice.
    #[cfg_attr(
        feature = "cli",
        arg(long, value_name = "HZ[,HZ]", value_delimiter = ',')
    )]
    pub select: Option<Vec<f64>>,
    /// LSCF: list every pole of every order in the JSON (`poles`).
    #[cfg_attr(feature = "cli", arg(long))]
    pub poles: bool,
    /// LSCF stabilization: relative frequency tolerance between orders.
    #[cfg_attr(feature = "cli", arg(long, value_name = "X",
        default_value_t = ModesParams::default().freq_tol))]
    pub freq_tol: f64,
    /// LSCF stabilization: relative damping tolerance between orders.
    #[cfg_attr(feature = "cli", arg(long, value_name = "X",
        default_value_t = ModesParams::default().zeta_tol))]
    pub zeta_tol: f64,
    /// LSCF stabilization: tolerance on 1 - MAC of the participation vectors.
    #[cfg_attr(feature = "cli", arg(long, value_name = "X",
        default_value_t = ModesParams::default().mac_tol))]
    pub mac_tol: f64,
}

impl Default for ModesParams {
    fn default() -> Self {
        ModesParams {
            input: None,
            outputs: None,
            estimator: Estimator::H1,
            window: ImpactWindow::None,
            method: ModesMethod::Peak,
            fmin: None,
            fmax: None,
            max_modes: None,
            include_mains: false,
            mains_hz: modal::peaks::DEFAULT_MAINS_HZ.to_vec(),
            min_prominence: modal::DEFAULT_MIN_PROMINENCE_DB,
            noise_factor: modal::DEFAULT_NOISE_FACTOR,
            min_coherence: modal::DEFAULT_MIN_COHERENCE,
            min_separation: None,
            indicator: Indicator::FirstSingularValue,
            compare: None,
            orders: None,
            band: None,
            select: None,
            poles: false,
            freq_tol: modal::stabilization::DEFAULT_FREQ_TOL,
            zeta_tol: modal::stabilization::DEFAULT_ZETA_TOL,
            mac_tol: modal::stabilization::DEFAULT_MAC_TOL,
        }
    }
}

/// A `modes` analysis of files: recordings, or FRF files (never both).
#[derive(Debug, Clone)]
pub struct ModesRequest {
    /// Recordings, or FRF files (`frf --out` CSV or UFF FRFs, recognized by their content).
    pub paths: Vec<PathBuf>,
    /// How to read recordings.
    pub read: ReadOptions,
    /// The settings.
    pub params: ModesParams,
    /// A baseline `modes` JSON document to compare with (read into `params.compare`).
    pub compare: Option<PathBuf>,
    /// Give each input's sha256.
    pub hash: bool,
}

/// The FRFs the modes are found on, and where they came from.
#[derive(Debug, Clone)]
pub struct ModalFrfs {
    /// Frequency lines, Hz.
    pub frequency_hz: Vec<f64>,
    /// One FRF per output, in the form peak picking uses.
    pub outputs: Vec<ModalFrf>,
    /// `recordings` or `frf-csv`.
    pub source: &'static str,
    /// Averages behind the FRFs (the smallest over files).
    pub averages: usize,
    /// The estimator used.
    pub estimator: Estimator,
    /// Exponential window time constant, s (its damping is removed).
    pub exponential_tau_s: Option<f64>,
    /// The FRF step's settings as the JSON's `settings.frf` shows them.
    pub frf_settings: FrfSummary,
    /// Reader, FRF and form warnings.
    pub warnings: Vec<Warning>,
    /// Mains lines found in the responses' own spectra (recordings only).
    pub spectrum_mains: Vec<modal::MainsLine>,
    /// The band the accepted hits excited (the lowest of their -10 dB force bandwidths), Hz.
    pub excited_band_hz: Option<f64>,
}

/// `settings.frf` of the `modes` document.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct FrfSummary {
    /// `h1` or `h2`.
    pub estimator: Estimator,
    /// `impact` or `random`.
    pub excitation: Excitation,
    /// The window.
    pub window: String,
    /// Samples per frame or segment.
    pub frame_len: usize,
    /// FFT length.
    pub nfft: usize,
    /// Averages.
    pub averages: usize,
    /// Line spacing, Hz.
    pub df_hz: f64,
    /// Exponential window time constant, s.
    pub exponential_tau_s: Option<f64>,
    /// Each output's measured form and FRF unit.
    pub forms: Vec<OutputForm>,
}

use crate::frf::Excitation;

/// An output's measured FRF form.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct OutputForm {
    /// The output.
    pub output: String,
    /// `receptance`, `mobility`, `accelerance`, or null when the unit did not say.
    pub form: Option<&'static str>,
    /// The FRF's unit.
    pub unit: String,
}

/// `settings` of the peak-picking document: the pick settings and where the FRFs came from.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct PeakSettings {
    /// The peak-picking settings.
    #[serde(flatten)]
    pub pick: PickConfig,
    /// `recordings` or `frf-csv`.
    pub source: &'static str,
    /// The FRF step.
    pub frf: FrfSummary,
    /// The input selector given.
    pub input: Option<String>,
    /// The output selector given.
    pub output: Option<OutputSelection>,
}

/// `settings` of the LSCF document.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct LscfSettings {
    /// The fit settings.
    #[serde(flatten)]
    pub fit: FitConfig,
    /// `lscf`.
    pub method: ModesMethod,
    /// `recordings` or `frf-csv`.
    pub source: &'static str,
    /// The FRF step.
    pub frf: FrfSummary,
}

/// What the method found.
#[derive(Debug, Clone)]
pub enum ModesFound {
    /// Peak picking.
    Peak {
        /// Settings used.
        settings: Box<PeakSettings>,
        /// The modes, candidates, mains lines, MAC.
        result: Box<ModalResult>,
        /// Against the baseline, when one was given.
        comparison: Option<Vec<ModeComparison>>,
    },
    /// LSCF.
    Lscf {
        /// Settings used.
        settings: Box<LscfSettings>,
        /// The fitted modes, rejected clusters, stabilization.
        result: Box<FitResult>,
        /// List every pole in the JSON.
        poles: bool,
    },
}

/// The modes.
#[derive(Debug, Clone)]
pub struct ModesOutput {
    /// Path and sha256 of each input (when hashed).
    pub inputs: Vec<InputFile>,
    /// The FRFs analysed.
    pub frfs: ModalFrfs,
    /// What the method found.
    pub found: ModesFound,
    /// Every warning, each mode's own prefixed by the mode.
    pub warnings: Vec<Warning>,
}

/// Reads the files (recordings or FRF files) and finds the modes.
///
/// ```
/// use modalkit::commands::modes::{ModesFound, ModesParams, ModesRequest, run};
/// use modalkit::frf::OutputSelection;
/// let out = run(&ModesRequest {
///     paths: vec!["data/hammer_3dof.csv".into()],
///     read: Default::default(),
///     params: ModesParams {
///         input: Some("force".into()),
///         outputs: Some(OutputSelection::All),
///         ..Default::default()
///     },
///     compare: None,
///     hash: false,
/// })
/// .unwrap();
/// let ModesFound::Peak { result, .. } = &out.found else { unreachable!() };
/// assert_eq!(result.modes.len(), 3);
/// ```
pub fn run(req: &ModesRequest) -> Result<ModesOutput, CommandError> {
    check_params(&req.params)?;
    let mut params = req.params.clone();
    if let Some(path) = &req.compare {
        params.compare = Some(read_baseline(path)?);
    }
    let frf_files = req.paths.iter().filter(|p| is_frf_file(p)).count();
    let frfs = match frf_files {
        0 => {
            let mut recs = Vec::with_capacity(req.paths.len());
            let mut warnings = Vec::with_capacity(req.paths.len());
            for path in &req.paths {
                let (rec, w, _) = input::load(path, &req.read, false)?;
                recs.push(rec);
                warnings.push(w);
            }
            recording_frfs(&recs, &warnings, &params)?
        }
        n if n == req.paths.len() => {
            let results = req
                .paths
                .iter()
                .map(|p| read_frf_file(p).map(|r| (p.display().to_string(), r)))
                .collect::<Result<Vec<_>, _>>()?;
            file_frfs(&results, &params)?
        }
        _ => {
            return Err(CommandError::Data {
                message: "some inputs are FRF CSVs from `modalkit frf --out` and some are \
                          recordings"
                    .into(),
                hint: Some("give either recordings or FRF CSVs, not both".into()),
            });
        }
    };
    let mut out = find(frfs, &params)?;
    if req.hash {
        out.inputs = req
            .paths
            .iter()
            .map(|p| input::describe(p))
            .collect::<Result<_, _>>()?;
    }
    Ok(out)
}

/// [`run`] on recordings in memory: one continuous hammer record, or one recording per hit.
/// `reader_warnings[i]` are the warnings of reading `recs[i]` (may be empty).
pub fn analyse(
    recs: &[Recording],
    reader_warnings: &[Vec<Warning>],
    params: &ModesParams,
) -> Result<ModesOutput, CommandError> {
    check_params(params)?;
    finite(recs)?;
    find(recording_frfs(recs, reader_warnings, params)?, params)
}

/// Samples from memory must be finite (the readers refuse NaN/inf in files; a NaN outside
/// every hit's frame would otherwise pass unseen).
fn finite(recs: &[Recording]) -> Result<(), CommandError> {
    for rec in recs {
        for c in &rec.channels {
            if let Some((index, value)) = c.samples.iter().enumerate().find(|(_, v)| !v.is_finite())
            {
                return Err(CommandError::Data {
                    message: format!(
                        "sample {index} (t = {:.6} s) of channel '{}' is not finite ({value})",
                        index as f64 / rec.sample_rate_hz,
                        c.name
                    ),
                    hint: Some("remove or interpolate the NaN/inf samples first".into()),
                });
            }
        }
    }
    Ok(())
}

/// [`run`] on FRF results in memory, each with a name for messages (its path): several are
/// combined when they share the frequency grid and the window.
pub fn analyse_frfs(
    results: &[(String, FrfResult)],
    params: &ModesParams,
) -> Result<ModesOutput, CommandError> {
    check_params(params)?;
    find(file_frfs(results, params)?, params)
}

/// Peak picking (or the LSCF fit) on the result of an FRF step already run on recordings:
/// what [`analyse`] does after its own FRF step, for a front end that shows the FRF step
/// separately (`modalkit report`). `first` is the first recording the FRF came from; the
/// mains lines are looked for in its responses' own spectra.
///
/// Unlike [`analyse`], the output's warnings are only those of the modal step (the FRF step's
/// own are the caller's), and no `mode-above-bandwidth` warning is attached to the modes: the
/// caller has the hit log and places the hits' bandwidth itself.
///
/// ```
/// use modalkit::commands::modes::{ModesFound, ModesParams, analyse_estimated};
/// use modalkit::frf::{FrfConfig, OutputSelection, estimate};
/// let (rec, _) = modalkit::io::read("data/hammer_3dof.csv".as_ref(), &Default::default()).unwrap();
/// let frf = estimate(&rec, &FrfConfig::new("force", OutputSelection::All)).unwrap();
/// let out = analyse_estimated(&frf, Some(&rec), &ModesParams::default()).unwrap();
/// let ModesFound::Peak { result, .. } = &out.found else { unreachable!() };
/// assert_eq!(result.modes.len(), 3);
/// ```
pub fn analyse_estimated(
    res: &FrfResult,
    first: Option<&Recording>,
    params: &ModesParams,
) -> Result<ModesOutput, CommandError> {
    check_params(params)?;
    find(estimated_frfs(res, first, params), params)
}

fn check_params(p: &ModesParams) -> Result<(), CommandError> {
    for (name, v) in [("fmin", p.fmin), ("fmax", p.fmax)] {
        if let Some(v) = v
            && !(v.is_finite() && v >= 0.0)
        {
            return Err(CommandError::setting(
                name,
                format!("must be a frequency >= 0 Hz, got {v}"),
                "give frequencies in Hz, e.g. `fmin` 10 `fmax` 500",
            ));
        }
    }
    if let (Some(lo), Some(hi)) = (p.fmin, p.fmax)
        && lo >= hi
    {
        return Err(CommandError::setting(
            "fmin",
            format!("{lo} Hz is not below `fmax` {hi} Hz"),
            "swap them, or widen the range",
        ));
    }
    if p.max_modes == Some(0) {
        return Err(CommandError::setting(
            "max_modes",
            "must be at least 1",
            "leave it out for no limit",
        ));
    }
    if !(0.0..=1.0).contains(&p.min_coherence) {
        return Err(CommandError::setting(
            "min_coherence",
            format!("must lie between 0 and 1, got {}", p.min_coherence),
            "e.g. 0.8; with one average the coherence is not checked",
        ));
    }
    Ok(())
}

/// The baseline modes of a `modes --json` document.
pub fn read_baseline(path: &Path) -> Result<Vec<BaselineMode>, CommandError> {
    const HINT: &str = "`compare` takes the output of `modalkit modes --json`";
    let bad = |message: String| CommandError::Data {
        message,
        hint: Some(HINT.into()),
    };
    let text = std::fs::read_to_string(path).map_err(|source| crate::io::IoError::Io {
        path: path.display().to_string(),
        source,
    })?;
    let doc: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| bad(format!("'{}' is not JSON: {e}", path.display())))?;
    let modes = doc
        .get("modes")
        .cloned()
        .ok_or_else(|| bad(format!("'{}' has no \"modes\" list", path.display())))?;
    serde_json::from_value(modes).map_err(|e| {
        bad(format!(
            "the \"modes\" of '{}' are not a list of {{frequency_hz, shape}}: {e}",
            path.display()
        ))
    })
}

/// True when `path` is an FRF file: a CSV written by `modalkit frf --out` (its first line says
/// so) or a UFF file holding FRFs.
pub fn is_frf_file(path: &Path) -> bool {
    use std::io::BufRead;
    if crate::io::uff::is_uff_path(path) {
        return read_uff_frf(path).is_ok();
    }
    let Ok(f) = std::fs::File::open(path) else {
        return false;
    };
    let mut first = String::new();
    if std::io::BufReader::new(f).read_line(&mut first).is_err() {
        return false;
    }
    first.trim_start().starts_with("# modalkit: frf")
}

/// The FRFs (58, function type 4) of a UFF file.
fn read_uff_frf(path: &Path) -> Result<FrfResult, crate::io::IoError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| crate::io::IoError::Io {
        path: name.clone(),
        source,
    })?;
    let file = crate::io::uff::parse(&bytes, &name, &crate::io::uff::ParseOptions::default())?;
    file.frf_result(&name)
}

/// The FRF result of an FRF file (UFF or `frf --out` CSV).
pub fn read_frf_file(path: &Path) -> Result<FrfResult, CommandError> {
    if crate::io::uff::is_uff_path(path) {
        return Ok(read_uff_frf(path)?);
    }
    FrfResult::read_csv(path).map_err(|source| CommandError::Frf {
        hint: Some(format!(
            "'{}' must be a CSV written by `modalkit frf --out`",
            path.display()
        )),
        source,
    })
}

/// The modal view of an FRF result's outputs, and the warnings on its coherence and forms.
fn modal_outputs(res: &FrfResult, warnings: &mut Vec<Warning>) -> Vec<ModalFrf> {
    let est = res.settings.estimator;
    let informative = res.coherence_informative();
    // An FRF estimated from one average already says so, under the same code.
    let said = res
        .warnings
        .iter()
        .any(|w| w.code == crate::spectral::codes::COHERENCE_ONE_AVERAGE);
    if !informative && !said {
        warnings.push(crate::spectral::coherence_one_average("segment or hit"));
    }
    res.outputs
        .iter()
        .map(|o| {
            let form = o.form.unwrap_or(FrfForm::Accelerance);
            if o.form.is_none() {
                warnings.push(Warning::new(
                    crate::modal::codes::FRF_FORM_ASSUMED,
                    format!(
                        "output '{}' has unit '{}', not a motion unit: peak picking assumes an \
                         accelerometer (accelerance); frequencies hardly depend on it, shape \
                         signs and damping slightly do. Give the unit (CSV header or `units`)",
                        o.name, o.unit
                    ),
                ));
            }
            let frf = ModalFrf::new(o.name.clone(), form, o.h(est).to_vec());
            if informative {
                frf.with_coherence(o.coherence.clone())
            } else {
                frf
            }
        })
        .collect()
}

fn frf_summary(res: &FrfResult) -> FrfSummary {
    FrfSummary {
        estimator: res.settings.estimator,
        excitation: res.settings.excitation,
        window: res.settings.window.clone(),
        frame_len: res.settings.frame_len,
        nfft: res.settings.nfft,
        averages: res.averages,
        df_hz: res.df_hz(),
        exponential_tau_s: res.settings.exponential.map(|e| e.tau_s),
        forms: res
            .outputs
            .iter()
            .map(|o| OutputForm {
                output: o.name.clone(),
                form: o.form.map(FrfForm::name),
                unit: o.frf_unit.clone(),
            })
            .collect(),
    }
}

/// The FRFs of FRF files, combined (a roving hammer: one file per point) when they share the
/// frequency grid and the window.
fn file_frfs(results: &[(String, FrfResult)], p: &ModesParams) -> Result<ModalFrfs, CommandError> {
    let data = |message: String, hint: Option<&str>| CommandError::Data {
        message,
        hint: hint.map(str::to_string),
    };
    let mut loaded: Option<ModalFrfs> = None;
    for (path, res) in results {
        if let Some(input) = &p.input
            && !res.input_name.eq_ignore_ascii_case(input)
        {
            return Err(data(
                format!(
                    "'{path}' holds FRFs for input '{}', not '{input}'",
                    res.input_name
                ),
                Some("leave out `input` for FRF CSVs, or give the input they were measured with"),
            ));
        }
        let mut warnings = res.warnings.clone();
        let mut outputs = modal_outputs(res, &mut warnings);
        if let Some(OutputSelection::Channels(sel)) = &p.outputs {
            let mut picked = Vec::new();
            for name in sel.iter().map(|s| s.trim()) {
                let by_number = name
                    .parse::<usize>()
                    .ok()
                    .and_then(|n| n.checked_sub(1))
                    .and_then(|i| outputs.get(i));
                let found = by_number
                    .or_else(|| outputs.iter().find(|o| o.name.eq_ignore_ascii_case(name)));
                match found {
                    Some(o) => picked.push(o.clone()),
                    None => {
                        let held: Vec<&str> = outputs.iter().map(|o| o.name.as_str()).collect();
                        return Err(CommandError::Data {
                            message: format!("output '{name}' is not in '{path}'"),
                            hint: Some(format!("the file holds: {}", held.join(", "))),
                        });
                    }
                }
            }
            outputs = picked;
        }
        let tau = res.settings.exponential.map(|e| e.tau_s);
        match &mut loaded {
            None => {
                loaded = Some(ModalFrfs {
                    frequency_hz: res.frequency_hz.clone(),
                    outputs,
                    source: "frf-csv",
                    averages: res.averages,
                    estimator: res.settings.estimator,
                    exponential_tau_s: tau,
                    frf_settings: frf_summary(res),
                    warnings,
                    spectrum_mains: Vec::new(),
                    excited_band_hz: None,
                });
            }
            Some(l) => {
                let first = results.first().map_or("", |(p, _)| p.as_str());
                if l.frequency_hz != res.frequency_hz {
                    return Err(data(
                        format!(
                            "'{path}' has a different frequency grid from '{first}': FRFs can \
                             only be combined on one grid"
                        ),
                        None,
                    ));
                }
                if l.exponential_tau_s != tau {
                    return Err(data(
                        format!(
                            "'{path}' was windowed differently (exponential window) from \
                             '{first}': their damping cannot be corrected together"
                        ),
                        None,
                    ));
                }
                for mut o in outputs {
                    if l.outputs
                        .iter()
                        .any(|q| q.name.eq_ignore_ascii_case(&o.name))
                    {
                        let stem = Path::new(path)
                            .file_stem()
                            .map(|s| s.to_string_lossy().to_string())
                            .unwrap_or_default();
                        o.name = format!("{stem}:{}", o.name);
                    }
                    l.outputs.push(o);
                }
                l.averages = l.averages.min(res.averages);
                l.warnings.extend(warnings);
            }
        }
    }
    loaded.ok_or_else(|| data("no FRF CSV given".into(), None))
}

/// The FRF step on recordings, and the mains lines in the responses' own spectra.
fn recording_frfs(
    recs: &[Recording],
    reader_warnings: &[Vec<Warning>],
    p: &ModesParams,
) -> Result<ModalFrfs, CommandError> {
    let (Some(input), Some(outputs)) = (&p.input, &p.outputs) else {
        return Err(CommandError::Data {
            message: "modes on recordings needs `input` (the force channel) and `output` (the \
                      responses)"
                .into(),
            hint: Some("e.g. modalkit modes test.csv --input force --output acc1,acc2".into()),
        });
    };
    let mut warnings: Vec<Warning> = reader_warnings.iter().flatten().cloned().collect();
    let mut cfg = FrfConfig::new(input.clone(), outputs.clone());
    cfg.estimator = p.estimator;
    cfg.window = p.window;
    let res = match recs {
        [one] => frf::estimate(one, &cfg),
        _ => frf::estimate_hits(recs, &cfg),
    }
    .map_err(|source| CommandError::Frf { source, hint: None })?;
    warnings.extend(res.warnings.iter().cloned());
    let mut frfs = estimated_frfs(&res, recs.first(), p);
    warnings.append(&mut frfs.warnings);
    frfs.warnings = warnings;
    frfs.excited_band_hz = res
        .hits
        .iter()
        .filter(|h| h.accepted && h.bandwidth_hz.is_finite() && h.bandwidth_hz > 0.0)
        .map(|h| h.bandwidth_hz)
        .reduce(f64::min);
    Ok(frfs)
}

/// The modal view of an FRF step's result: the outputs in their measured forms (with the
/// coherence and form warnings only, not the FRF step's own), and the mains lines in the
/// responses' own spectra of `first` (the first recording the FRF came from).
fn estimated_frfs(res: &FrfResult, first: Option<&Recording>, p: &ModesParams) -> ModalFrfs {
    let mut warnings = Vec::new();
    let modal = modal_outputs(res, &mut warnings);
    // Hum is a steady sinusoid: the sampling checks look for it in each response's own
    // spectrum, where the FRF can hide it under the structure's response.
    let mut spectrum_mains = Vec::new();
    if let Some(rec) = first {
        let channels: Vec<usize> = res
            .outputs
            .iter()
            .filter_map(|o| rec.channel_index(&o.name).ok())
            .collect();
        let check = CheckConfig {
            channels: Some(channels),
            ..CheckConfig::default()
        };
        if let Ok(report) = sampling::check_recording(rec, &check, &[]) {
            spectrum_mains = modal::peaks::mains_lines_from_findings(&report.findings, &p.mains_hz);
        }
    }
    ModalFrfs {
        frequency_hz: res.frequency_hz.clone(),
        outputs: modal,
        source: "recordings",
        averages: res.averages,
        estimator: res.settings.estimator,
        exponential_tau_s: res.settings.exponential.map(|e| e.tau_s),
        frf_settings: frf_summary(res),
        warnings,
        spectrum_mains,
        excited_band_hz: None,
    }
}

fn find(frfs: ModalFrfs, p: &ModesParams) -> Result<ModesOutput, CommandError> {
    match p.method {
        ModesMethod::Peak => pick(frfs, p),
        ModesMethod::Lscf => fit(frfs, p),
    }
}

fn pick(mut frfs: ModalFrfs, p: &ModesParams) -> Result<ModesOutput, CommandError> {
    let config = PickConfig {
        fmin_hz: p.fmin,
        fmax_hz: p.fmax,
        max_modes: p.max_modes,
        min_prominence_db: p.min_prominence,
        noise_factor: p.noise_factor,
        min_separation_hz: p.min_separation,
        min_coherence: p.min_coherence,
        indicator: p.indicator,
        mains_hz: p.mains_hz.clone(),
        include_mains: p.include_mains,
        exponential_tau_s: frfs.exponential_tau_s,
        ..PickConfig::default()
    };
    let mut result =
        modal::pick_modes(&frfs.frequency_hz, &frfs.outputs, &config).map_err(|source| {
            CommandError::Modal {
                context: "peak picking failed".into(),
                source,
                hint: None,
            }
        })?;
    result.add_spectrum_mains(std::mem::take(&mut frfs.spectrum_mains));
    if let Some(band) = frfs.excited_band_hz {
        for m in result.modes.iter_mut().filter(|m| m.frequency_hz > band) {
            m.warnings
                .push(crate::frf::mode_above_bandwidth(m.frequency_hz, band));
        }
    }
    let comparison = p.compare.as_ref().map(|base| {
        let freqs: Vec<f64> = result.modes.iter().map(|m| m.frequency_hz).collect();
        let shapes: Vec<_> = result.modes.iter().map(|m| m.shape.clone()).collect();
        modal::compare_with_baseline(&freqs, &shapes, base)
    });
    let mut warnings = frfs.warnings.clone();
    warnings.extend(result.warnings.iter().cloned());
    for (i, m) in result.modes.iter().enumerate() {
        for w in &m.warnings {
            warnings.push(Warning::new(
                w.code.clone(),
                format!("mode {}: {}", i + 1, w.message),
            ));
        }
    }
    for line in &result.mains {
        if !line.reported_as_mode {
            warnings.push(Warning::new(
                crate::modal::codes::MAINS_LINE,
                format!(
                    "{:.3} Hz is mains hum ({} x {} Hz, seen in {}), not reported as a mode \
                     (`include_mains` reports it)",
                    line.frequency_hz, line.harmonic, line.base_hz, line.source
                ),
            ));
        }
    }
    for c in comparison.iter().flatten().filter(|c| c.flagged) {
        warnings.push(Warning::new(
            crate::modal::codes::FREQUENCY_SHIFT,
            format!(
                "mode {} at {:.4} Hz differs by {:+.1}% from the baseline's {:.4} Hz (more than \
                 {}%): in the textbook's Ponte Morandi case such a shift marked damage",
                c.mode + 1,
                c.frequency_hz,
                c.frequency_change_percent.unwrap_or(f64::NAN),
                c.baseline_frequency_hz.unwrap_or(f64::NAN),
                modal::FREQUENCY_SHIFT_FLAG_PERCENT
            ),
        ));
    }
    let settings = PeakSettings {
        pick: config,
        source: frfs.source,
        frf: frfs.frf_settings.clone(),
        input: p.input.clone(),
        output: p.outputs.clone(),
    };
    Ok(ModesOutput {
        inputs: Vec::new(),
        frfs,
        found: ModesFound::Peak {
            settings: Box::new(settings),
            result: Box::new(result),
            comparison,
        },
        warnings,
    })
}

fn fit(frfs: ModalFrfs, p: &ModesParams) -> Result<ModesOutput, CommandError> {
    let band = p.band.or(match (p.fmin, p.fmax) {
        (None, None) => None,
        (lo, hi) => Some((lo.unwrap_or(0.0), hi.unwrap_or(f64::INFINITY))),
    });
    let config = FitConfig {
        band_hz: band,
        orders: p.orders.unwrap_or(modal::fit::DEFAULT_ORDERS),
        stabilization: StabilizationConfig {
            freq_tol: p.freq_tol,
            zeta_tol: p.zeta_tol,
            mac_tol: p.mac_tol,
            ..Default::default()
        },
        cluster: ClusterConfig::default(),
        select_hz: p.select.clone(),
        ..Default::default()
    };
    let result = fit_outputs(&frfs.frequency_hz, &frfs.outputs, &config).map_err(|source| {
        CommandError::Modal {
            context: "the LSCF fit failed".into(),
            source,
            hint: Some(
                "check `band` (it must hold enough lines) and `orders` (1 <= LO <= HI <= 400)"
                    .into(),
            ),
        }
    })?;
    let mut warnings = frfs.warnings.clone();
    if result.modes.is_empty() {
        warnings.push(Warning::new(
            crate::modal::codes::NO_MODES,
            "no cluster of poles stayed stable over enough orders: widen `band` or raise `orders`",
        ));
    }
    let settings = LscfSettings {
        fit: config,
        method: ModesMethod::Lscf,
        source: frfs.source,
        frf: frfs.frf_settings.clone(),
    };
    Ok(ModesOutput {
        inputs: Vec::new(),
        frfs,
        found: ModesFound::Lscf {
            settings: Box::new(settings),
            result: Box::new(result),
            poles: p.poles,
        },
        warnings,
    })
}

/// A mode as `modes --json` shows it (peak picking).
#[derive(Serialize, schemars::JsonSchema)]
struct PeakModeView<'a> {
    frequency_hz: f64,
    zeta: Option<f64>,
    method: modal::FrequencyMethod,
    /// |H| at the peak; null when the line is missing (NaN).
    #[schemars(with = "Option<f64>")]
    magnitude: f64,
    coherence: Option<f64>,
    shape: &'a [modal::ShapeComponent],
    peak_frequency_hz: f64,
    zeta_fit: Option<f64>,
    zeta_half_power: Option<f64>,
    zeta_method: modal::ZetaMethod,
    zeta_why: &'a str,
    fit_misfit: Option<f64>,
    damping_method: &'a str,
    half_power: Option<HalfPowerView>,
    reference_output: &'a str,
    prominence_db: f64,
    noise_db: f64,
    /// prominence / noise; null (infinite) on a noise-free FRF.
    #[schemars(with = "Option<f64>")]
    peak_to_noise: f64,
    warnings: &'a [Warning],
}

#[derive(Serialize, schemars::JsonSchema)]
struct HalfPowerView {
    f1_hz: f64,
    f2_hz: f64,
    peak_frequency_hz: f64,
    bandwidth_hz: f64,
    lines_in_band: usize,
    /// (f2 - f1) / (2 f_r), before any exponential-window correction (the mode's
    /// `zeta_half_power` is corrected), named as in report.json and the library.
    zeta: f64,
}

#[derive(Serialize, schemars::JsonSchema)]
struct PeakBody<'a> {
    modes: Vec<PeakModeView<'a>>,
    /// MAC between the modes' shapes; null where it is undefined (a zero shape).
    #[schemars(with = "Vec<Vec<Option<f64>>>")]
    mac: &'a [Vec<f64>],
    mains: &'a [modal::MainsLine],
    rejected: &'a [modal::RejectedPeak],
    candidates: &'a [modal::ModeCandidate],
    outputs: &'a [String],
    df_hz: f64,
    averages: usize,
    estimator: Estimator,
    comparison: Option<&'a [ModeComparison]>,
}

#[derive(Serialize, schemars::JsonSchema)]
struct Complex {
    re: f64,
    im: f64,
}

#[derive(Serialize, schemars::JsonSchema)]
struct LscfShapeView<'a> {
    output: &'a str,
    value: f64,
    complex: Complex,
}

#[derive(Serialize, schemars::JsonSchema)]
struct LscfModeView<'a> {
    frequency_hz: f64,
    zeta: f64,
    frequency_spread_hz: f64,
    zeta_spread: f64,
    method: ModesMethod,
    shape: Vec<LscfShapeView<'a>>,
    mpc: f64,
    mpd: f64,
    cluster_size: usize,
    modal_mass: Option<f64>,
}

#[derive(Serialize, schemars::JsonSchema)]
struct LscfCandidate<'a> {
    frequency_hz: f64,
    zeta: f64,
    cluster_size: usize,
    reason: &'a str,
}

#[derive(Serialize, schemars::JsonSchema)]
struct FitError<'a> {
    output: &'a str,
    percent: f64,
}

#[derive(Serialize, schemars::JsonSchema)]
struct StabilizationView<'a> {
    orders: &'a [usize],
    dropped: &'a modal::stabilization::Dropped,
    settings: &'a StabilizationConfig,
}

#[derive(Serialize, schemars::JsonSchema)]
struct LscfBody<'a> {
    modes: Vec<LscfModeView<'a>>,
    candidates: Vec<LscfCandidate<'a>>,
    /// MAC between the modes' shapes; null where it is undefined (a zero shape).
    #[schemars(with = "Vec<Vec<Option<f64>>>")]
    mac: &'a [Vec<f64>],
    fit_error: Vec<FitError<'a>>,
    stabilization: StabilizationView<'a>,
    outputs: Vec<&'a str>,
    averages: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    poles: Option<&'a [modal::stabilization::ClassifiedPole]>,
}

/// The two layouts of the `modes` document (for the schema only): peak picking, and the
/// LSCF fit (`settings.method` is `lscf`).
#[derive(schemars::JsonSchema)]
#[serde(untagged)]
#[allow(dead_code)]
enum ModesDocument<'a> {
    /// `--method peak`.
    Peak(Envelope<'a, PeakSettings, PeakBody<'a>>),
    /// `--method lscf`.
    Lscf(Envelope<'a, LscfSettings, LscfBody<'a>>),
}

impl ModesOutput {
    /// The JSON Schema of the `modes` document: one of its two layouts, peak picking or LSCF.
    pub fn json_schema() -> schemars::Schema {
        super::output_schema::<ModesDocument<'static>>()
    }

    /// The modes as UFF dataset 55 shapes take them (frequency, damping, real shape; LSCF's
    /// complex shape too).
    pub fn uff_modes(&self) -> Vec<crate::io::uff::write::OutputMode> {
        let shape = |s: &[modal::ShapeComponent]| -> Vec<(String, f64)> {
            s.iter().map(|c| (c.output.clone(), c.value)).collect()
        };
        match &self.found {
            ModesFound::Peak { result, .. } => result
                .modes
                .iter()
                .map(|m| crate::io::uff::write::OutputMode {
                    frequency_hz: m.frequency_hz,
                    zeta: m.zeta.unwrap_or(f64::NAN),
                    shape: shape(&m.shape),
                    complex_shape: None,
                })
                .collect(),
            ModesFound::Lscf { result, .. } => result
                .modes
                .iter()
                .map(|m| crate::io::uff::write::OutputMode {
                    frequency_hz: m.frequency_hz,
                    zeta: m.zeta,
                    shape: shape(&m.shape),
                    // LSCF shapes are complex: written as complex modes (55, analysis type 3).
                    complex_shape: Some(m.complex_shape.clone()),
                })
                .collect(),
        }
    }

    /// The modes as the bytes of a `.uff` file: datasets 151 and 164, then one 55 per mode
    /// ([`ModesOutput::uff_modes`]).
    pub fn to_uff(&self) -> Result<Vec<u8>, CommandError> {
        use crate::io::uff::write;
        let set = write::mode_set_from_outputs(&self.uff_modes());
        let mut bytes = Vec::new();
        write::write_modes(&set, None, &mut bytes)?;
        Ok(bytes)
    }

    /// The modes plot (SVG): the FRFs with the modes marked, and the shapes (peak picking).
    pub fn plot_svg(&self) -> Result<Option<String>, crate::plot::PlotError> {
        match &self.found {
            ModesFound::Peak { result, .. } => crate::plot::modes::render_modes(
                &self.frfs.frequency_hz,
                &self.frfs.outputs,
                result,
            )
            .map(Some),
            ModesFound::Lscf { .. } => Ok(None),
        }
    }

    /// The stabilization diagram (SVG) over the sum of |H| (LSCF only).
    pub fn stabilization_svg(&self) -> Result<Option<String>, crate::plot::PlotError> {
        let ModesFound::Lscf { result, .. } = &self.found else {
            return Ok(None);
        };
        let f = &self.frfs;
        let sum: Vec<f64> = (0..f.frequency_hz.len())
            .map(|k| f.outputs.iter().map(|o| o.values[k].norm()).sum())
            .collect();
        let selected: Vec<f64> = result.modes.iter().map(|m| m.frequency_hz).collect();
        crate::plot::stabilization::render_stabilization(
            &result.stabilization,
            Some(crate::plot::stabilization::Background {
                label: "sum |H|",
                frequency_hz: &f.frequency_hz,
                values: &sum,
            }),
            &selected,
            1000,
            600,
        )
        .map(Some)
    }

    /// The `modes` JSON document.
    pub fn to_json(&self) -> Result<serde_json::Value, CommandError> {
        let inputs = Inputs::Many(self.inputs.clone());
        match &self.found {
            ModesFound::Peak {
                settings,
                result,
                comparison,
            } => {
                let body = PeakBody {
                    modes: result.modes.iter().map(peak_mode_view).collect(),
                    mac: &result.mac,
                    mains: &result.mains,
                    rejected: &result.rejected,
                    candidates: &result.candidates,
                    outputs: &result.outputs,
                    df_hz: result.df_hz,
                    averages: self.frfs.averages,
                    estimator: self.frfs.estimator,
                    comparison: comparison.as_deref(),
                };
                Envelope::new("modes", &inputs, settings.as_ref(), &self.warnings, &body).to_value()
            }
            ModesFound::Lscf {
                settings,
                result,
                poles,
            } => {
                let body = LscfBody {
                    modes: result
                        .modes
                        .iter()
                        .map(|m| LscfModeView {
                            frequency_hz: m.frequency_hz,
                            zeta: m.zeta,
                            frequency_spread_hz: m.frequency_spread_hz,
                            zeta_spread: m.zeta_spread,
                            method: ModesMethod::Lscf,
                            shape: m
                                .shape
                                .iter()
                                .zip(&m.complex_shape)
                                .map(|(c, z)| LscfShapeView {
                                    output: &c.output,
                                    value: c.value,
                                    complex: Complex { re: z.re, im: z.im },
                                })
                                .collect(),
                            mpc: m.mpc,
                            mpd: m.mpd_deg,
                            cluster_size: m.cluster_size,
                            modal_mass: m.modal_mass,
                        })
                        .collect(),
                    candidates: result
                        .rejected
                        .iter()
                        .map(|r| LscfCandidate {
                            frequency_hz: r.frequency_hz,
                            zeta: r.zeta,
                            cluster_size: r.cluster_size,
                            reason: &r.reason,
                        })
                        .collect(),
                    mac: &result.mac,
                    fit_error: self
                        .frfs
                        .outputs
                        .iter()
                        .zip(&result.fit_error_percent)
                        .map(|(o, e)| FitError {
                            output: &o.name,
                            percent: *e,
                        })
                        .collect(),
                    stabilization: StabilizationView {
                        orders: &result.stabilization.orders,
                        dropped: &result.stabilization.dropped,
                        settings: &result.stabilization.settings,
                    },
                    outputs: self.frfs.outputs.iter().map(|o| o.name.as_str()).collect(),
                    averages: self.frfs.averages,
                    poles: poles.then_some(result.stabilization.poles.as_slice()),
                };
                Envelope::new("modes", &inputs, settings.as_ref(), &self.warnings, &body).to_value()
            }
        }
    }
}

fn peak_mode_view(m: &modal::Mode) -> PeakModeView<'_> {
    PeakModeView {
        frequency_hz: m.frequency_hz,
        zeta: m.zeta,
        method: m.method,
        magnitude: m.magnitude,
        coherence: m.coherence,
        shape: &m.shape,
        peak_frequency_hz: m.peak_frequency_hz,
        zeta_fit: m.zeta_fit,
        zeta_half_power: m.zeta_half_power,
        zeta_method: m.zeta_method,
        zeta_why: &m.zeta_why,
        fit_misfit: m.fit_misfit,
        damping_method: &m.damping_method,
        half_power: m.half_power.as_ref().map(|h| HalfPowerView {
            f1_hz: h.f1_hz,
            f2_hz: h.f2_hz,
            peak_frequency_hz: h.peak_frequency_hz,
            bandwidth_hz: h.bandwidth_hz,
            lines_in_band: h.lines_in_band,
            zeta: h.zeta,
        }),
        reference_output: &m.reference_output,
        prominence_db: m.prominence_db,
        noise_db: m.noise_db,
        peak_to_noise: m.peak_to_noise,
        warnings: &m.warnings,
    }
}
