//! The typed sections of `report.json`: what each completed analysis writes, built from the
//! library's own result types (the FRF result, peak picking's modes, the decay analysis, the
//! check report, the fit, the OMA modes) so that the JSON, its schema and the HTML/Markdown
//! renderers all read the same fields.
//!
//! Where a section borrows a large result (the FRF), it holds the owned result and serializes
//! through the result's borrowed view, as the `frf` command does.

use std::borrow::Cow;
use std::collections::BTreeMap;

use serde::{Serialize, Serializer};

use super::Section;
use crate::Warning;
use crate::frf::{FrfJson, FrfResult, FrfSettings};
use crate::io::{ChannelSummary, Summary};
use crate::modal::cluster::{ClusterConfig, RejectedCluster};
use crate::modal::fit::FitConfig;
use crate::modal::stabilization::{Dropped, StabilizationConfig};
use crate::modal::{MainsLine, Mode, ModeCandidate, PickConfig, RejectedPeak, ShapeComponent};
use crate::oma::OmaMode;
use crate::oma::efdd::EfddConfig;
use crate::oma::select::OmaCandidate;
use crate::sampling::{AppliedCheckSettings, Finding, Status};
use crate::spectral::SpectralSettings;

/// `channels` of a recording: the `info` command's statistics of each channel.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct ChannelsSection {
    /// The format read: `csv`, `wav`, `uff`, ...
    pub format: &'static str,
    /// What the source is, in words.
    pub description: String,
    /// Sample rate, Hz (null when the file has no time data).
    #[schemars(with = "Option<f64>")]
    pub sample_rate_hz: f64,
    /// Samples per channel.
    pub samples: u64,
    /// Record length, s (null when the file has no time data).
    #[schemars(with = "Option<f64>")]
    pub duration_s: f64,
    /// Statistics and clipping of each channel.
    pub channels: Vec<ChannelSummary>,
    /// The file's key-value metadata (the last value of a repeated key).
    pub metadata: BTreeMap<String, String>,
    /// The clipping rule.
    pub settings: ClipSettings,
}

/// `settings` of the `channels` section.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct ClipSettings {
    /// Shortest run of equal samples at an extreme counted as clipping.
    pub clip_min_run: u64,
}

impl ChannelsSection {
    /// The section of a reader's (or the in-memory) summary.
    pub fn new(s: &Summary) -> Self {
        let view = s.json_view();
        ChannelsSection {
            format: view.format,
            description: view.description.to_string(),
            sample_rate_hz: view.sample_rate_hz,
            samples: view.samples,
            duration_s: view.duration_s,
            channels: view.channels.to_vec(),
            metadata: view
                .metadata
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect(),
            settings: ClipSettings {
                clip_min_run: crate::io::CLIP_MIN_RUN,
            },
        }
    }
}

/// `check`: the sampling and quality checks (the `check` command's fields without the
/// per-channel measures).
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct CheckSection {
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// fs / 2, Hz.
    pub nyquist_hz: f64,
    /// `ok`, `warning` or `error`: the most serious finding.
    pub status: Status,
    /// Names of the channels checked.
    pub channels: Vec<String>,
    /// Everything found, in the order the checks ran.
    pub findings: Vec<Finding>,
    /// The settings used, thresholds included.
    pub settings: AppliedCheckSettings,
}

/// `psd`: the Welch PSD of every channel.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct PsdSection {
    /// Frequency lines, Hz.
    pub frequency_hz: Vec<f64>,
    /// One PSD per channel.
    pub channels: Vec<PsdChannel>,
    /// The PSDs' unit, or `per channel` when the channels differ.
    pub unit: String,
    /// Window, nperseg, noverlap, nfft, detrend, scaling, averages, df, ENBW, ...
    pub settings: SpectralSettings,
    /// What the estimate found doubtful (a shortened nperseg, few averages).
    pub warnings: Vec<Warning>,
}

/// One channel's PSD.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct PsdChannel {
    /// The channel's name.
    pub name: String,
    /// The PSD's unit, e.g. `g^2/Hz`.
    pub unit: String,
    /// One value per frequency line.
    pub psd: Vec<f64>,
}

/// `spectrogram`: the spectrogram of one channel, in a bounded number of rows (each the
/// Welch average of consecutive segments when the record has more).
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct SpectrogramSection {
    /// The channel shown.
    pub channel: String,
    /// Centre time of each row, s.
    pub time_s: Vec<f64>,
    /// Frequency lines, Hz.
    pub frequency_hz: Vec<f64>,
    /// One row per time, one value per line.
    pub power: Vec<Vec<f64>>,
    /// Unit of `power`.
    pub unit: String,
    /// The settings used.
    pub settings: SpectrogramSectionSettings,
    /// What the estimate found doubtful.
    pub warnings: Vec<Warning>,
}

/// `settings` of the spectrogram section.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct SpectrogramSectionSettings {
    /// Window name.
    pub window: String,
    /// Segment length, samples.
    pub nperseg: usize,
    /// Overlap of consecutive segments, samples.
    pub noverlap: usize,
    /// FFT length.
    pub nfft: usize,
    /// Detrending of each segment.
    pub detrend: crate::prep::Detrend,
    /// `density` or `spectrum`.
    pub scaling: crate::spectral::Scaling,
    /// Line spacing, Hz.
    pub df_hz: f64,
    /// Equivalent noise bandwidth, Hz.
    pub enbw_hz: f64,
    /// Rows in `power`.
    pub rows: usize,
    /// Segments averaged into each row (1: one row per segment).
    pub rows_averaged: usize,
}

/// `autocorr`: the autocorrelation of every channel, normalized to 1 at lag 0.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct AutocorrSection {
    /// Lags, s.
    pub lag_s: Vec<f64>,
    /// One autocorrelation per channel.
    pub channels: Vec<AutocorrChannel>,
    /// `1`: normalized.
    pub unit: &'static str,
    /// The settings used.
    pub settings: AutocorrSectionSettings,
    /// Present when computed on the first excerpt of a streamed record.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub excerpt: Option<ExcerptNote>,
}

/// One channel's autocorrelation.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct AutocorrChannel {
    /// The channel's name.
    pub name: String,
    /// One value per lag.
    pub autocorrelation: Vec<f64>,
}

/// `settings` of the autocorrelation section.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct AutocorrSectionSettings {
    /// `coeff`.
    pub normalization: &'static str,
    /// Longest lag, s.
    pub max_lag_s: f64,
    /// Longest lag, samples.
    pub max_lag: usize,
    /// The mean was removed first.
    pub mean_removed: bool,
    /// FFT length of the correlation.
    pub nfft: usize,
}

/// The note a section carries when it used the excerpt of a longer, streamed record.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct ExcerptNote {
    /// Length of the excerpt, s.
    pub excerpt_s: f64,
    /// Length of the whole record, s.
    pub record_duration_s: f64,
    /// The same in a sentence.
    pub note: String,
}

/// `damping`: the free-decay analysis of one channel (the library's
/// [`crate::damping::DecayAnalysis`]) and the channel it ran on.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct DampingSection {
    /// The analysis' fields.
    #[serde(flatten)]
    pub analysis: crate::damping::DecayAnalysis,
    /// The channel analysed.
    pub channel: String,
    /// Its unit.
    pub unit: String,
}

/// `oma`: the modes FDD/EFDD and SSI-cov agree on, and each method's own.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct OmaSection {
    /// The modes both methods find (SSI's frequency, damping and shape).
    pub modes: Vec<AgreedMode>,
    /// FDD modes SSI does not confirm.
    pub fdd_only: Vec<UnconfirmedMode>,
    /// SSI modes FDD does not confirm.
    pub ssi_only: Vec<UnconfirmedMode>,
    /// FDD/EFDD's own result.
    pub fdd: FddPart,
    /// SSI-cov's own result, or why there is none.
    pub ssi: Section<SsiPart>,
    /// The settings of the comparison.
    pub settings: OmaSectionSettings,
}

/// A mode FDD and SSI agree on.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct AgreedMode {
    /// SSI's natural frequency, Hz.
    pub frequency_hz: f64,
    /// SSI's damping ratio.
    pub zeta: Option<f64>,
    /// FDD's peak frequency, Hz.
    pub fdd_frequency_hz: f64,
    /// EFDD's damping ratio.
    pub efdd_zeta: Option<f64>,
    /// SSI's mode shape.
    pub shape: Vec<ShapeComponent>,
    /// SSI's modal phase collinearity.
    pub mpc: f64,
    /// MAC between the two methods' shapes.
    pub mac_fdd_ssi: Option<f64>,
    /// `fdd+ssi`.
    pub method: &'static str,
}

/// A mode one method finds and the other does not confirm.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct UnconfirmedMode {
    /// Natural frequency, Hz.
    pub frequency_hz: f64,
    /// Damping ratio.
    pub zeta: Option<f64>,
    /// Modal phase collinearity.
    pub mpc: f64,
    /// Why it is not reported as a mode.
    pub note: String,
}

/// FDD/EFDD's part of the OMA section.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct FddPart {
    /// FDD's modes (EFDD damping).
    pub modes: Vec<OmaMode>,
    /// Peaks FDD left out, with why.
    pub candidates: Vec<OmaCandidate>,
    /// The spectral matrix's and EFDD's settings.
    pub settings: FddSettings,
}

/// `settings` of FDD's part.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct FddSettings {
    /// The cross-spectral matrix's Welch settings.
    pub spectral: SpectralSettings,
    /// EFDD's settings.
    pub efdd: Option<EfddConfig>,
}

/// SSI-cov's part of the OMA section.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct SsiPart {
    /// SSI's modes.
    pub modes: Vec<OmaMode>,
    /// Clusters SSI left out, with why.
    pub candidates: Vec<OmaCandidate>,
    /// The settings used.
    pub settings: SsiPartSettings,
}

/// `settings` of SSI's part.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct SsiPartSettings {
    /// Block rows of the Toeplitz matrix.
    pub block_rows: usize,
    /// Lowest and highest model order.
    pub orders: [usize; 2],
    /// Step between orders.
    pub order_step: usize,
    /// The reference channels.
    pub references: Vec<String>,
    /// Stabilization criteria.
    pub stabilization: StabilizationConfig,
    /// Clustering of stable poles.
    pub clustering: ClusterConfig,
    /// How the correlations were computed.
    pub correlations: &'static str,
}

/// `settings` of the OMA section.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct OmaSectionSettings {
    /// The band searched, Hz (`fmin`, `fmax`), null for the whole spectrum.
    pub band_hz: Option<[f64; 2]>,
    /// FDD and SSI modes closer than this (relative) are one mode.
    pub agree_rel: f64,
    /// The channels analysed.
    pub channels: Vec<String>,
}

/// `frf`: the FRF of the hammer test (the `frf` command's fields: the result's
/// [`FrfJson`] view, its settings and warnings).
#[derive(Debug, Clone)]
pub struct FrfSection {
    /// The FRF step's result.
    pub result: FrfResult,
}

/// What [`FrfSection`] serializes: the result's borrowed view and two more fields.
#[derive(Serialize, schemars::JsonSchema)]
struct FrfSectionView<'a> {
    #[serde(flatten)]
    fields: FrfJson<'a>,
    /// The FRF settings used.
    settings: &'a FrfSettings,
    /// What the FRF step found doubtful.
    warnings: &'a [Warning],
}

impl Serialize for FrfSection {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        FrfSectionView {
            fields: self.result.json_fields(),
            settings: &self.result.settings,
            warnings: &self.result.warnings,
        }
        .serialize(s)
    }
}

impl schemars::JsonSchema for FrfSection {
    fn schema_name() -> Cow<'static, str> {
        "FrfSection".into()
    }
    fn json_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
        FrfSectionView::<'static>::json_schema(generator)
    }
}

/// `modes`: peak picking's result (the library's [`crate::modal::ModalResult`] fields), each
/// mode with its summary damping.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct ModesSection {
    /// Modes sorted by frequency.
    pub modes: Vec<PickedMode>,
    /// Auto-MAC between the modes' shapes.
    pub mac: Vec<Vec<f64>>,
    /// Peaks on mains lines.
    pub mains: Vec<MainsLine>,
    /// Other peaks left out.
    pub rejected: Vec<RejectedPeak>,
    /// Every peak that is not a mode, with its reason.
    pub candidates: Vec<ModeCandidate>,
    /// Peaks estimated as modes that failed the quality gates.
    pub gated: Vec<Mode>,
    /// Output names, in shape order.
    pub outputs: Vec<String>,
    /// Frequency line spacing, Hz.
    pub df_hz: f64,
    /// The result's warnings and the modes step's.
    pub warnings: Vec<Warning>,
    /// The peak-picking settings used.
    pub settings: PickConfig,
}

/// One picked mode and its summary damping.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct PickedMode {
    /// The mode's fields.
    #[serde(flatten)]
    pub mode: Mode,
    /// The damping the summary shows, when the mode has one.
    #[serde(flatten)]
    pub summary: Option<SummaryZeta>,
}

/// The damping ratio a summary shows for a mode, and why that one.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct SummaryZeta {
    /// The ratio.
    #[serde(rename = "zeta_summary")]
    pub value: f64,
    /// `sdof-fit` or `half-power`.
    #[serde(rename = "zeta_summary_method")]
    pub method: &'static str,
    /// Why that estimate.
    #[serde(rename = "zeta_summary_why")]
    pub why: String,
}

/// `lscf`: the multi-mode fit (the `modes --method lscf` fields) and its comparison with
/// peak picking.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct LscfSection {
    /// The fitted modes.
    pub modes: Vec<LscfMode>,
    /// Clusters left out, with why.
    pub candidates: Vec<RejectedCluster>,
    /// Misfit of the synthesized FRF, per output.
    pub fit_error: Vec<OutputFitError>,
    /// Each fitted mode beside the picked one.
    pub comparison: Vec<ComparisonRow>,
    /// The stabilization diagram in numbers.
    pub stabilization: StabilizationSummary,
    /// The fit settings used.
    pub settings: FitConfig,
}

/// One fitted mode.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct LscfMode {
    /// Natural frequency, Hz.
    pub frequency_hz: f64,
    /// Damping ratio.
    pub zeta: f64,
    /// Spread of the frequency over the cluster, Hz.
    pub frequency_spread_hz: f64,
    /// Spread of the damping ratio over the cluster.
    pub zeta_spread: f64,
    /// `lscf`.
    pub method: &'static str,
    /// LSFD mode shape.
    pub shape: Vec<ShapeComponent>,
    /// Modal phase collinearity (null when not finite).
    #[schemars(with = "Option<f64>")]
    pub mpc: f64,
    /// Mean phase deviation, degrees (null when not finite).
    #[schemars(with = "Option<f64>")]
    pub mpd: f64,
    /// Poles in the cluster.
    pub cluster_size: usize,
}

/// One output's fit error.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct OutputFitError {
    /// The output.
    pub output: String,
    /// Relative misfit, % (null when not finite).
    #[schemars(with = "Option<f64>")]
    pub percent: f64,
}

/// The stabilization diagram in numbers.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct StabilizationSummary {
    /// Model orders fitted.
    pub orders: Vec<usize>,
    /// Poles classified.
    pub poles: usize,
    /// Poles dropped, by reason.
    pub dropped: Dropped,
}

/// One row of the comparison of the fit with peak picking.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct ComparisonRow {
    /// The fitted mode's frequency, Hz.
    pub lscf_frequency_hz: Option<f64>,
    /// The fitted mode's damping ratio.
    pub lscf_zeta: Option<f64>,
    /// The picked mode's frequency, Hz.
    pub peak_frequency_hz: Option<f64>,
    /// The picked mode's damping ratio.
    pub peak_zeta: Option<f64>,
    /// `agree`, `frequency`, `damping`, `frequency-damping`, `lscf-only` or `peak-only`.
    pub agreement: &'static str,
    /// What to make of it, in a sentence.
    pub note: String,
}
