//! Modal parameters by peak picking: natural frequencies, damping, mode shapes and MAC.
//!
//! The input is a set of FRFs on one frequency grid, one per response point (roving
//! accelerometer) or per hammer point (roving hammer), all for the same single input. The
//! steps, each in its own file:
//!
//! - [`peaks`]: a peak indicator over all outputs (the first singular value, which for one
//!   input is the 2-norm over outputs, or the sum of normalized magnitudes), so a mode is found
//!   once even where one point sits on its node; candidates by prominence against the local
//!   noise, minimum separation, coherence at the peak, frequency range and a maximum count;
//!   mains lines (50/60 Hz and harmonics) are flagged and not reported as modes unless asked.
//! - `params`: per mode the natural frequency (a local single-mode fit, or the receptance
//!   phase crossing, or the interpolated peak, whichever worked, named in `method`), damping by
//!   half-power with its line-count warning, quality (coherence, prominence over noise) and
//!   warnings for closely spaced modes, never merging two modes silently.
//! - [`shapes`]: quadrature picking (imaginary part of receptance at f_n), normalization
//!   (max |component| = 1, largest positive), MAC, the auto-MAC matrix and the comparison with a
//!   baseline (frequency shift, MAC, >10% frequency change flagged).
//!
//! Conventions (see `docs/modal.md`): the receptance peak of a mode sits at
//! f_n sqrt(1 - 2 zeta^2) and its phase passes -90 degrees at f_n (textbook section 3.4); the
//! mobility peak sits exactly at f_n and its half-power points give zeta = (f2 - f1) / (2 f_n)
//! exactly, so half-power is evaluated on mobility.
//!
//! ```
//! use modalkit::modal::{pick_modes, FrfForm, ModalFrf, PickConfig};
//! use num_complex::Complex64;
//! // An SDOF receptance, f_n = 10 Hz, zeta = 2%, on a 0.01 Hz grid.
//! let (fn_hz, zeta) = (10.0, 0.02);
//! let f: Vec<f64> = (0..2000).map(|k| k as f64 * 0.01).collect();
//! let h: Vec<Complex64> = f
//!     .iter()
//!     .map(|&f| {
//!         let (w, wn) = (2.0 * std::f64::consts::PI * f, 2.0 * std::f64::consts::PI * fn_hz);
//!         Complex64::new(1.0, 0.0) / Complex64::new(wn * wn - w * w, 2.0 * zeta * wn * w)
//!     })
//!     .collect();
//! let out = ModalFrf::new("x1", FrfForm::Receptance, h);
//! let res = pick_modes(&f, &[out], &PickConfig::default()).unwrap();
//! assert_eq!(res.modes.len(), 1);
//! assert!((res.modes[0].frequency_hz - 10.0).abs() < 1e-3);
//! assert!((res.modes[0].zeta.unwrap() - 0.02).abs() < 0.002);
//! ```

pub mod cluster;
pub mod codes;
pub mod fit;
pub mod lscf;
pub mod lsfd;
mod params;
pub mod peaks;
pub mod pole;
pub mod roots;
pub mod shapes;
pub mod stabilization;

use num_complex::Complex64;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::Warning;

pub use crate::damping::HalfPower;
pub use cluster::{ClusterConfig, RejectedCluster, SelectedMode, Selection, select_modes};
pub use params::FIT_RESIDUAL_WARN;
pub use peaks::{Indicator, MainsLine};
pub use pole::{OrderPoles, Pole};
pub use shapes::{
    BaselineMode, ModeComparison, ShapeComponent, auto_mac, compare_with_baseline, mac,
    mac_complex, normalize_shape,
};
pub use stabilization::{
    ClassifiedPole, Dropped, Stability, Stabilization, StabilizationConfig, stabilize,
};

/// Peak picking could not run on this input.
#[derive(Debug, Error, PartialEq)]
pub enum ModalError {
    /// No FRF was given.
    #[error("no FRF given: modal parameters need at least one output")]
    NoOutputs,
    /// The frequency grid is too short, not increasing or not finite.
    #[error("frequency grid unusable: {0}")]
    BadGrid(String),
    /// An FRF (or its coherence) does not have one value per frequency line, or holds NaN/inf.
    #[error("output '{output}': {reason}")]
    BadOutput {
        /// The output.
        output: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A setting is out of its range.
    #[error("setting {name}: {reason}")]
    BadSetting {
        /// The setting.
        name: &'static str,
        /// What is wrong with its value.
        reason: String,
    },
}

/// Which quantity an FRF relates to the force (the output's unit decides it; see
/// [`crate::frf::form`]). For a response whose unit is not a motion unit (e.g. volts) the caller
/// chooses; `modalkit modes` assumes an accelerometer (accelerance) and says so.
pub use crate::model::FrfForm;

/// `values` (in form `from`, on `frequency_hz`) converted to form `to`.
pub(crate) fn in_form(
    values: &[Complex64],
    frequency_hz: &[f64],
    from: FrfForm,
    to: FrfForm,
) -> Vec<Complex64> {
    crate::frf::convert(values, frequency_hz, from, to)
}

/// One measured FRF: response point `name` over the common input, on the common grid.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalFrf {
    /// Response (or hammer) point name, used in mode shapes.
    pub name: String,
    /// Receptance, mobility or accelerance.
    pub form: FrfForm,
    /// Complex FRF, one value per frequency line.
    pub values: Vec<Complex64>,
    /// Coherence per line, when it carries information (more than one average).
    pub coherence: Option<Vec<f64>>,
}

impl ModalFrf {
    /// An FRF without coherence.
    pub fn new(name: impl Into<String>, form: FrfForm, values: Vec<Complex64>) -> Self {
        ModalFrf {
            name: name.into(),
            form,
            values,
            coherence: None,
        }
    }

    /// The same FRF with its coherence.
    pub fn with_coherence(mut self, coherence: Vec<f64>) -> Self {
        self.coherence = Some(coherence);
        self
    }
}

/// Minimum prominence of a peak in dB of the indicator, whatever the noise (6 dB: the peak
/// stands at twice the level of the deeper of its two flanking troughs' higher one).
pub const DEFAULT_MIN_PROMINENCE_DB: f64 = 6.0;

/// A peak must also stand this many times the local line-to-line scatter (dB rms) above its
/// base, so noise spikes in badly excited bands are not taken for modes.
pub const DEFAULT_NOISE_FACTOR: f64 = 8.0;
/// Coherence required at a peak (when coherence carries information). A well-excited mode in a
/// hammer test shows gamma^2 well above 0.9; 0.6 still keeps modes measured with some noise.
pub const DEFAULT_MIN_COHERENCE: f64 = 0.6;
/// Default minimum separation between two peaks, in frequency lines: closer maxima are the same
/// peak's ripple. Peaks dropped by it are reported, never silently.
pub const DEFAULT_MIN_SEPARATION_LINES: f64 = 3.0;
/// Two modes closer than this many half-power bandwidths (of the wider one) get a
/// closely-spaced warning: their peaks overlap and peak picking biases both.
pub const CLOSE_MODES_BANDWIDTHS: f64 = 3.0;
/// Frequency change against a baseline flagged as significant (textbook case study 7.1: the
/// Morandi stays on the pier that later collapsed differed by more than 10%).
pub const FREQUENCY_SHIFT_FLAG_PERCENT: f64 = 10.0;

/// Peak-picking settings. `Default` gives the documented defaults.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct PickConfig {
    /// Lowest frequency searched (default: the first line above 0 Hz).
    pub fmin_hz: Option<f64>,
    /// Highest frequency searched (default: the last line).
    pub fmax_hz: Option<f64>,
    /// At most this many modes (the most prominent), `None` for no limit.
    pub max_modes: Option<usize>,
    /// Minimum prominence in dB.
    pub min_prominence_db: f64,
    /// Required prominence in multiples of the local noise (dB rms line-to-line scatter).
    pub noise_factor: f64,
    /// Minimum separation between peaks in Hz (default: [`DEFAULT_MIN_SEPARATION_LINES`] lines).
    pub min_separation_hz: Option<f64>,
    /// Coherence required at the peak.
    pub min_coherence: f64,
    /// How the outputs are combined for detection.
    pub indicator: Indicator,
    /// Mains base frequencies whose harmonics are flagged (default 50 and 60 Hz).
    pub mains_hz: Vec<f64>,
    /// Harmonics of each mains frequency checked (1 = the fundamental only).
    pub mains_max_harmonic: u32,
    /// Report peaks on mains lines as modes (with a warning) instead of leaving them out.
    pub include_mains: bool,
    /// Time constant of an exponential window applied to the responses, in s: the damping it
    /// added, 1 / (tau w_n), is subtracted (conventions: impact testing).
    pub exponential_tau_s: Option<f64>,
}

impl Default for PickConfig {
    fn default() -> Self {
        PickConfig {
            fmin_hz: None,
            fmax_hz: None,
            max_modes: None,
            min_prominence_db: DEFAULT_MIN_PROMINENCE_DB,
            noise_factor: DEFAULT_NOISE_FACTOR,
            min_separation_hz: None,
            min_coherence: DEFAULT_MIN_COHERENCE,
            indicator: Indicator::FirstSingularValue,
            mains_hz: peaks::DEFAULT_MAINS_HZ.to_vec(),
            mains_max_harmonic: peaks::DEFAULT_MAINS_MAX_HARMONIC,
            include_mains: false,
            exponential_tau_s: None,
        }
    }
}

/// How a mode's natural frequency was refined from the interpolated peak.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum FrequencyMethod {
    /// A local single-mode rational fit (one pole pair plus a constant residual) to the complex
    /// receptance of every output over the peak's band: f_n from the pole.
    SdofFit,
    /// Where the real part of receptance crosses zero (phase -90 degrees, textbook 3.4),
    /// interpolated between lines on the reference output.
    PhaseCrossing,
    /// The peak of the indicator interpolated between lines (parabola in dB through three lines)
    /// and corrected from the form's peak to f_n with the half-power zeta.
    PeakInterpolation,
}

impl FrequencyMethod {
    /// The method's name in JSON.
    pub fn name(self) -> &'static str {
        match self {
            FrequencyMethod::SdofFit => "sdof-fit",
            FrequencyMethod::PhaseCrossing => "phase-crossing",
            FrequencyMethod::PeakInterpolation => "peak-interpolation",
        }
    }
}

/// One identified mode.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Mode {
    /// Natural frequency f_n, Hz.
    pub frequency_hz: f64,
    /// The indicator's maximum, interpolated between lines, Hz.
    pub peak_frequency_hz: f64,
    /// The headline viscous damping ratio: the better-founded of the two estimates (the
    /// single-mode fit where it describes the peak, else half-power; `zeta_method` says which
    /// and `zeta_why` why), corrected for an exponential window when given.
    pub zeta: Option<f64>,
    /// Damping ratio by half-power on the mobility.
    pub zeta_half_power: Option<f64>,
    /// Damping ratio from the local single-mode fit.
    pub zeta_fit: Option<f64>,
    /// Which estimate `zeta` is.
    pub zeta_method: ZetaMethod,
    /// Why `zeta` is that estimate.
    pub zeta_why: String,
    /// Relative rms misfit of the local single-mode fit over the outputs and lines of the peak.
    pub fit_misfit: Option<f64>,
    /// A two-pole fit explains the peak much better than one: two close modes share it.
    pub merged_modes: bool,
    /// MAC between the quadrature patterns at the two half-power points (1: one mode).
    pub shape_mac_across_peak: Option<f64>,
    /// How `frequency_hz` was found.
    pub method: FrequencyMethod,
    /// How `zeta` was found.
    pub damping_method: String,
    /// The half-power band behind `zeta`.
    pub half_power: Option<HalfPower>,
    /// |H| of the reference output at the peak, in that output's form and units.
    pub magnitude: f64,
    /// The output used for the phase crossing, half-power and coherence (largest relative
    /// response at this mode).
    pub reference_output: String,
    /// Coherence of the reference output at the peak line, when known.
    pub coherence: Option<f64>,
    /// Prominence of the indicator peak, dB.
    pub prominence_db: f64,
    /// Local line-to-line scatter of the indicator, dB rms (the noise the prominence is judged
    /// against).
    pub noise_db: f64,
    /// Prominence over noise, dB/dB (peak-to-noise ratio).
    pub peak_to_noise: f64,
    /// Normalized mode shape (max |value| = 1, largest positive), one entry per output.
    pub shape: Vec<ShapeComponent>,
    /// Findings about this mode (close modes, few lines, disagreement of estimates).
    pub warnings: Vec<Warning>,
}

/// Which estimate a mode's headline damping is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum ZetaMethod {
    /// The single-mode fit of the complex FRF across the peak.
    SdofFit,
    /// Half-power points on the mobility.
    HalfPower,
}

impl ZetaMethod {
    /// The method's name in JSON: `sdof-fit` or `half-power`.
    pub fn name(self) -> &'static str {
        match self {
            ZetaMethod::SdofFit => "sdof-fit",
            ZetaMethod::HalfPower => "half-power",
        }
    }
}

/// A peak that was looked at and not accepted as a mode (listed as `candidates`): detection
/// rejects (noise, coherence, separation, count), mains lines and peaks that failed the
/// quality gates ([`quality_gates`]).
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct ModeCandidate {
    /// The peak's frequency, Hz.
    pub frequency_hz: f64,
    /// Stable code: `quality-gates`, `mains-line` or the detection's reason.
    pub code: String,
    /// Why it is not a mode, with the measured values and thresholds.
    pub reason: String,
}

impl ModeCandidate {
    /// Did the peak pass detection but fail the quality gates (rather than detection, or being
    /// a mains line)? Those are the only candidates the text table lists.
    pub fn failed_quality_gates(&self) -> bool {
        self.code == codes::QUALITY_GATES
    }
}

/// A single-mode fit with more misfit than this does not describe the peak at all (unless a
/// two-mode fit does): not a mode's peak.
pub const CANDIDATE_MAX_MISFIT: f64 = 0.3;
/// Quality gates that each alone only doubt a peak; two of them failing reject it. Coherence at
/// the peak (when it carries information) ...
pub const CANDIDATE_MIN_COHERENCE: f64 = 0.8;
/// ... prominence over noise, in multiples of [`PickConfig::noise_factor`] ...
pub const CANDIDATE_PEAK_TO_NOISE_FACTOR: f64 = 2.0;
/// ... the single-mode misfit above [`FIT_RESIDUAL_WARN`], and the quadrature pattern
/// changing across the peak (MAC below this) without a two-mode explanation.
pub const CANDIDATE_MIN_SHAPE_MAC: f64 = 0.9;

/// The quality gates a detected peak must pass to be a mode; `None` when it passes, else the
/// reason listing every failed gate. Hard: a single-mode misfit above
/// [`CANDIDATE_MAX_MISFIT`] with no two-mode explanation. Soft (two reject): coherence below
/// [`CANDIDATE_MIN_COHERENCE`], peak/noise below [`CANDIDATE_PEAK_TO_NOISE_FACTOR`] x the noise
/// factor, misfit above [`FIT_RESIDUAL_WARN`], shape MAC across the peak below
/// [`CANDIDATE_MIN_SHAPE_MAC`]. Two merged modes fail no fit or shape gate: they are real. A
/// mains line reported as a mode on request (`include_mains`) passes.
pub fn quality_gates(mode: &Mode, config: &PickConfig) -> Option<String> {
    // Mains lines asked for as modes are reported as they are (with their warning).
    if config.include_mains
        && mode
            .warnings
            .iter()
            .any(|w| w.code == codes::MODE_AT_MAINS_FREQUENCY)
    {
        return None;
    }
    let mut hard = Vec::new();
    let mut soft = Vec::new();
    if let Some(r) = mode.fit_misfit.filter(|_| !mode.merged_modes) {
        if r > CANDIDATE_MAX_MISFIT {
            hard.push(format!(
                "single-mode fit misfit {:.0} % > {:.0} %",
                100.0 * r,
                100.0 * CANDIDATE_MAX_MISFIT
            ));
        } else if r > params::FIT_RESIDUAL_WARN {
            soft.push(format!(
                "single-mode fit misfit {:.0} % > {:.0} %",
                100.0 * r,
                100.0 * params::FIT_RESIDUAL_WARN
            ));
        }
    }
    if let Some(g) = mode.coherence.filter(|g| *g < CANDIDATE_MIN_COHERENCE) {
        soft.push(format!("coherence {g:.2} < {CANDIDATE_MIN_COHERENCE}"));
    }
    let min_pn = CANDIDATE_PEAK_TO_NOISE_FACTOR * config.noise_factor;
    if mode.peak_to_noise < min_pn {
        soft.push(format!(
            "peak/noise {:.1} < {min_pn:.0}",
            mode.peak_to_noise
        ));
    }
    if let Some(m) = mode
        .shape_mac_across_peak
        .filter(|m| *m < CANDIDATE_MIN_SHAPE_MAC && !mode.merged_modes)
    {
        soft.push(format!(
            "shape MAC across the peak {m:.2} < {CANDIDATE_MIN_SHAPE_MAC}"
        ));
    }
    if hard.is_empty() && soft.len() < 2 {
        return None;
    }
    hard.extend(soft);
    Some(format!(
        "failed the quality gates: {} (a mode needs a misfit of at most {:.0} % and at most one \
         doubtful gate)",
        hard.join("; "),
        100.0 * CANDIDATE_MAX_MISFIT
    ))
}

/// A stable code for a detection reject (its reason is prose).
fn rejected_code(reason: &str) -> &'static str {
    if reason.starts_with("coherence") {
        codes::LOW_COHERENCE
    } else if reason.starts_with("within the minimum separation") {
        codes::TOO_CLOSE
    } else if reason.starts_with("beyond") {
        codes::BEYOND_MAX_MODES
    } else {
        codes::REJECTED
    }
}

/// A peak that was seen but not reported as a mode, and why.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct RejectedPeak {
    /// The peak's frequency, Hz.
    pub frequency_hz: f64,
    /// Its prominence over the surrounding indicator, dB.
    pub prominence_db: f64,
    /// Why it was left out.
    pub reason: String,
}

/// Everything peak picking found, with the settings used.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct ModalResult {
    /// Modes sorted by frequency.
    pub modes: Vec<Mode>,
    /// Auto-MAC between the modes' shapes (`mac[i][j]`), 1 on the diagonal.
    pub mac: Vec<Vec<f64>>,
    /// Peaks on mains lines (not in `modes` unless `include_mains`).
    pub mains: Vec<MainsLine>,
    /// Other peaks left out (noise, low coherence, too close, beyond `max_modes`).
    pub rejected: Vec<RejectedPeak>,
    /// Every peak that is not a mode, with its reason, by frequency: `rejected`, the mains
    /// lines, and peaks that failed the quality gates (their estimates are in `gated`).
    pub candidates: Vec<ModeCandidate>,
    /// Peaks that were estimated as modes but failed the quality gates.
    pub gated: Vec<Mode>,
    /// Output names, in shape order.
    pub outputs: Vec<String>,
    /// Frequency line spacing, Hz.
    pub df_hz: f64,
    /// Findings about the whole result.
    pub warnings: Vec<Warning>,
    /// The settings used.
    pub settings: PickConfig,
}

impl ModalResult {
    /// Adds mains lines found in the responses' own spectra (e.g. the `mains-hum` findings of
    /// [`crate::sampling::check_recording`]): lines already flagged from the FRF are not
    /// repeated, and a mode on such a line gets a `mode-near-mains-line` warning.
    pub fn add_spectrum_mains(&mut self, lines: Vec<MainsLine>) {
        for line in lines {
            let tol = peaks::MAINS_RELATIVE_TOLERANCE * line.frequency_hz + self.df_hz;
            for m in &mut self.modes {
                if (m.frequency_hz - line.frequency_hz).abs() <= tol
                    && !m.warnings.iter().any(|w| w.code.contains("mains"))
                {
                    m.warnings.push(Warning::new(
                        codes::MODE_NEAR_MAINS_LINE,
                        format!(
                            "the mode at {:.4} Hz coincides with a mains line ({} x {} Hz) in \
                             the response spectrum ({}): hum may distort its estimates",
                            m.frequency_hz, line.harmonic, line.base_hz, line.source
                        ),
                    ));
                }
            }
            let known = self
                .mains
                .iter()
                .any(|l| (l.frequency_hz - line.frequency_hz).abs() <= tol);
            if !known {
                self.mains.push(line);
            }
        }
        self.mains
            .sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    }
}

/// Finds the modes in a set of FRFs sharing one frequency grid (Hz, increasing, uniform).
///
/// See the module documentation for the steps and an example.
pub fn pick_modes(
    frequency_hz: &[f64],
    outputs: &[ModalFrf],
    config: &PickConfig,
) -> Result<ModalResult, ModalError> {
    validate(frequency_hz, outputs, config)?;
    let df_hz =
        (frequency_hz[frequency_hz.len() - 1] - frequency_hz[0]) / (frequency_hz.len() - 1) as f64;
    let indicator = peaks::indicator(frequency_hz, outputs, config.indicator);
    let detection = peaks::detect(frequency_hz, &indicator, outputs, config, df_hz);
    let mut warnings = detection.warnings;
    let mut modes = Vec::with_capacity(detection.accepted.len());
    for (i, cand) in detection.accepted.iter().enumerate() {
        // The fit band may not reach into a neighbouring peak: stop halfway to it.
        let lo_limit = i
            .checked_sub(1)
            .and_then(|j| detection.accepted.get(j))
            .map_or(0, |p| (p.index + cand.index).div_ceil(2));
        let hi_limit = detection
            .accepted
            .get(i + 1)
            .map_or(frequency_hz.len() - 1, |p| (p.index + cand.index) / 2);
        let neighbours = params::Neighbours { lo_limit, hi_limit };
        modes.push(params::estimate(
            frequency_hz,
            outputs,
            cand,
            neighbours,
            config,
        ));
    }
    // The quality gates: a peak that fails them is a candidate, not a mode (mode numbers
    // count accepted modes only).
    let (modes, gated): (Vec<Mode>, Vec<Mode>) = modes
        .into_iter()
        .partition(|m| quality_gates(m, config).is_none());
    let mut modes = modes;
    params::check_close_modes(&mut modes);
    let mut candidates: Vec<ModeCandidate> = gated
        .iter()
        .filter_map(|m| {
            Some(ModeCandidate {
                frequency_hz: m.frequency_hz,
                code: codes::QUALITY_GATES.into(),
                reason: quality_gates(m, config)?,
            })
        })
        .collect();
    candidates.extend(detection.rejected.iter().map(|r| ModeCandidate {
        frequency_hz: r.frequency_hz,
        code: rejected_code(&r.reason).into(),
        reason: r.reason.clone(),
    }));
    candidates.extend(detection.mains.iter().map(|l| ModeCandidate {
        frequency_hz: l.frequency_hz,
        code: codes::MAINS_LINE.into(),
        reason: format!(
            "a mains line ({} x {} Hz), not a mode",
            l.harmonic, l.base_hz
        ),
    }));
    candidates.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    if !gated.is_empty() {
        warnings.push(Warning::new(
            codes::PEAKS_NOT_MODES,
            format!(
                "{} peak(s) failed the quality gates and are listed as candidates, not modes: {}",
                gated.len(),
                candidates
                    .iter()
                    .filter(|c| c.failed_quality_gates())
                    .map(|c| format!("{:.4} Hz ({})", c.frequency_hz, c.reason))
                    .collect::<Vec<_>>()
                    .join("; ")
            ),
        ));
    }
    let mac = auto_mac(&modes);
    if outputs.len() == 1 && modes.len() > 1 {
        warnings.push(Warning::new(
            codes::MAC_UNINFORMATIVE,
            "with one output every shape is the single value 1, so the auto-MAC is identically 1 \
             and cannot tell modes apart: measure several response points for shapes and MAC",
        ));
    }
    if modes.is_empty() {
        warnings.push(Warning::new(
            codes::NO_MODES,
            "no peak passed the prominence, noise and coherence tests in the searched range",
        ));
    }
    Ok(ModalResult {
        modes,
        mac,
        mains: detection.mains,
        rejected: detection.rejected,
        candidates,
        gated,
        outputs: outputs.iter().map(|o| o.name.clone()).collect(),
        df_hz,
        warnings,
        settings: config.clone(),
    })
}

/// Smallest number of frequency lines peak picking can work on.
const MIN_LINES: usize = 5;

fn validate(
    frequency_hz: &[f64],
    outputs: &[ModalFrf],
    config: &PickConfig,
) -> Result<(), ModalError> {
    if outputs.is_empty() {
        return Err(ModalError::NoOutputs);
    }
    let n = frequency_hz.len();
    if n < MIN_LINES {
        return Err(ModalError::BadGrid(format!(
            "{n} lines, at least {MIN_LINES} needed"
        )));
    }
    if frequency_hz.iter().any(|f| !f.is_finite() || *f < 0.0) {
        return Err(ModalError::BadGrid(
            "frequencies must be finite and not negative".into(),
        ));
    }
    if frequency_hz.windows(2).any(|w| w[1] <= w[0]) {
        return Err(ModalError::BadGrid(
            "frequencies must increase line by line".into(),
        ));
    }
    for o in outputs {
        if o.values.len() != n {
            return Err(ModalError::BadOutput {
                output: o.name.clone(),
                reason: format!("{} FRF values for {n} frequency lines", o.values.len()),
            });
        }
        if let Some(k) = o
            .values
            .iter()
            .position(|v| !v.re.is_finite() || !v.im.is_finite())
        {
            return Err(ModalError::BadOutput {
                output: o.name.clone(),
                reason: format!("FRF value at line {k} is not finite"),
            });
        }
        if let Some(c) = &o.coherence {
            if c.len() != n {
                return Err(ModalError::BadOutput {
                    output: o.name.clone(),
                    reason: format!("{} coherence values for {n} frequency lines", c.len()),
                });
            }
            if c.iter().any(|g| !g.is_finite()) {
                return Err(ModalError::BadOutput {
                    output: o.name.clone(),
                    reason: "coherence holds a value that is not finite".into(),
                });
            }
        }
    }
    let positive = |name: &'static str, v: f64| {
        if v.is_finite() && v >= 0.0 {
            Ok(())
        } else {
            Err(ModalError::BadSetting {
                name,
                reason: format!("must be a finite number >= 0, got {v}"),
            })
        }
    };
    positive("min_prominence_db", config.min_prominence_db)?;
    positive("noise_factor", config.noise_factor)?;
    positive("min_coherence", config.min_coherence)?;
    if let Some(v) = config.min_separation_hz {
        positive("min_separation_hz", v)?;
    }
    if let (Some(lo), Some(hi)) = (config.fmin_hz, config.fmax_hz)
        && lo >= hi
    {
        return Err(ModalError::BadSetting {
            name: "fmin_hz/fmax_hz",
            reason: format!("fmin {lo} Hz is not below fmax {hi} Hz"),
        });
    }
    if let Some(tau) = config.exponential_tau_s
        && !(tau.is_finite() && tau > 0.0)
    {
        return Err(ModalError::BadSetting {
            name: "exponential_tau_s",
            reason: format!("must be a positive number of seconds, got {tau}"),
        });
    }
    if config.mains_hz.iter().any(|f| !(f.is_finite() && *f > 0.0)) {
        return Err(ModalError::BadSetting {
            name: "mains_hz",
            reason: "mains frequencies must be positive".into(),
        });
    }
    Ok(())
}
