//! The FRF matrix of a campaign: every measured FRF with its response and reference DOF.
//!
//! One reference per measurement: `frf::estimate` (a continuous record with several hits, or a
//! shaker record) or `frf::estimate_hits` (a glob of one-hit files). Several references: the
//! multiple-input estimate of `frf::mimo` on one random record. Every channel is converted to SI
//! first (a sensor's sensitivity for records in volts), every FRF to accelerance, and its sign
//! turned by the two directions' signs so it relates the positive axes.

use num_complex::Complex64;
use serde::Serialize;

use super::description::{ChannelRole, Dof, Measurement, TestDescription};
use super::finding::{Check, Severity};
use super::{CampaignError, units};
use crate::frf::mimo::{MimoConfig, estimate_mimo};
use crate::frf::{
    self, Estimator, Excitation, FrfConfig, FrfError, FrfForm, HitRecord, ImpactWindow,
    form::motion_unit,
};
use crate::spectral::WelchConfig;
use crate::{Recording, Warning};

/// One FRF of the matrix.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrfEntry {
    /// The measurement's number (1-based) and its `file` as written.
    pub measurement: usize,
    /// The measurement's `file` as written (a pattern's match).
    pub file: String,
    /// The response DOF.
    pub response: Dof,
    /// The reference (excitation) DOF.
    pub reference: Dof,
    /// The response's channel name in the file.
    pub response_channel: String,
    /// The reference's channel name in the file.
    pub reference_channel: String,
    /// Accelerance in (m/s^2)/N, relating the positive axes of the two DOFs.
    #[serde(skip)]
    pub h: Vec<Complex64>,
    /// Ordinary (one reference) or multiple (several references) coherence.
    #[serde(skip)]
    pub coherence: Vec<f64>,
    /// `ordinary` or `multiple`.
    pub coherence_kind: &'static str,
    /// Hits or segments averaged.
    pub averages: usize,
}

impl FrfEntry {
    /// Whether the coherence says anything (more than one average).
    pub fn coherence_informative(&self) -> bool {
        self.averages > 1
    }
}

/// The hit log of one measurement.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct MeasurementLog {
    /// The measurement's number (1-based).
    pub measurement: usize,
    /// The file the hits came from, as the description names it.
    pub file: String,
    /// Every hit found in the file, accepted or not (empty for random excitation).
    #[schemars(with = "Vec<HitJson>")]
    pub hits: Vec<HitRecord>,
    /// What the FRF step found doubtful in this file.
    pub warnings: Vec<Warning>,
}

/// The JSON of one [`HitRecord`] (for the schema: the frf module's type is written as these
/// fields; a number that is not finite is written as null).
#[derive(schemars::JsonSchema)]
#[allow(dead_code)]
struct HitJson {
    /// The file the hit came from.
    source: String,
    /// Frame start, s from the start of the file.
    start_s: f64,
    /// Largest force excursion from the baseline, in the force channel's unit.
    peak_force: Option<f64>,
    /// Time the force stays above 10 % of its peak, s.
    pulse_width_s: Option<f64>,
    /// -10 dB bandwidth of the force spectrum, Hz (null when infinite).
    bandwidth_hz: Option<f64>,
    /// Whether the hit went into the average.
    accepted: bool,
    /// `ok`, the check that rejected the hit, or a caution on an accepted one.
    reason: String,
    /// A sentence explaining the reason.
    detail: String,
}

/// All FRFs on one frequency grid.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct FrfMatrix {
    #[serde(skip)]
    /// The frequency lines, Hz (one grid for every FRF).
    pub frequency_hz: Vec<f64>,
    /// Sample rate of the measurements, Hz.
    pub sample_rate_hz: f64,
    /// Every FRF, in the order measured.
    pub entries: Vec<FrfEntry>,
    /// The hit log of each measurement.
    pub logs: Vec<MeasurementLog>,
    /// The band every accepted hit excited (infinite for shaker tests), Hz.
    pub excited_band_hz: f64,
    /// Frame (impact) or segment (random) length in samples.
    pub frame_len: usize,
}

/// The `frf` settings of the description as an [`FrfConfig`] (input and outputs filled in
/// per measurement).
pub fn frf_config(d: &TestDescription) -> Result<FrfConfig, String> {
    let o = &d.frf;
    let mut cfg = FrfConfig::new("1", frf::OutputSelection::channels(["2"]));
    if let Some(w) = &o.window {
        cfg.window = match w.as_str() {
            "none" => ImpactWindow::None,
            "hann" => ImpactWindow::Hann,
            "force-exponential" => ImpactWindow::ForceExponential,
            other => {
                return Err(format!(
                    "[frf] window '{other}' is not none, hann or force-exponential"
                ));
            }
        };
    }
    if let Some(e) = &o.excitation {
        cfg.excitation = Some(
            Excitation::parse(e)
                .ok_or(format!("[frf] excitation '{e}' is not impact or random"))?,
        );
    }
    if let Some(e) = &o.estimator {
        cfg.estimator =
            Estimator::parse(e).ok_or(format!("[frf] estimator '{e}' is not H1 or H2"))?;
    }
    cfg.frame_s = o.frame;
    cfg.pretrigger_s = o.pretrigger;
    cfg.force_window_s = o.force_window;
    cfg.exponential_end = o.exponential_end;
    if let Some(t) = o.trigger_level {
        cfg.trigger_level_sigmas = t;
    }
    if cfg.excitation == Some(Excitation::Random) {
        let mut w = WelchConfig::new(o.nperseg.unwrap_or(frf::DEFAULT_NPERSEG));
        w.noverlap = o.noverlap;
        cfg.welch = Some(w);
    }
    Ok(cfg)
}

/// Reads every measurement and estimates its FRFs. A measurement whose hits are all rejected
/// (or that shows no impact) is reported as a check and left out; anything else wrong is an
/// error naming the measurement and file.
pub fn build(
    d: &TestDescription,
    load: &mut dyn FnMut(&std::path::Path) -> Result<Recording, CampaignError>,
    checks: &mut Vec<Check>,
) -> Result<FrfMatrix, CampaignError> {
    let mut cfg = frf_config(d).map_err(|message| CampaignError::Description {
        path: d.path.display().to_string(),
        line: 1,
        message,
        hint: "see docs/campaign.md for the [frf] keys".into(),
    })?;
    let mut matrix = FrfMatrix {
        excited_band_hz: f64::INFINITY,
        ..FrfMatrix::default()
    };
    for m in &d.measurements {
        let label = format!("{} at line {}", m.label(), m.line);
        let merr =
            |file: &std::path::Path, message: String, hint: &str| CampaignError::Measurement {
                measurement: label.clone(),
                file: file.display().to_string(),
                message,
                hint: hint.to_string(),
            };
        let mut recs = Vec::with_capacity(m.files.len());
        for f in &m.files {
            let mut rec = load(f)?;
            if matrix.sample_rate_hz == 0.0 {
                matrix.sample_rate_hz = rec.sample_rate_hz;
            } else if (rec.sample_rate_hz - matrix.sample_rate_hz).abs()
                > 1e-9 * matrix.sample_rate_hz
            {
                return Err(merr(
                    f,
                    format!(
                        "sampled at {} Hz, but the campaign's first file at {} Hz",
                        rec.sample_rate_hz, matrix.sample_rate_hz
                    ),
                    "every file of a campaign needs the same sample rate (resample, or split the test)",
                ));
            }
            for role in m.references.iter().chain(&m.responses) {
                let assumed = to_si(d, &mut rec, role, m.references.iter().any(|r| r == role))
                    .map_err(|(msg, hint)| merr(f, msg, hint))?;
                // Said once per measurement and channel (not once per file of a glob).
                if let Some(unit) = assumed.filter(|_| recs.is_empty()) {
                    checks.push(Check::new(
                        super::codes::UNIT_ASSUMED,
                        Severity::Warning,
                        format!(
                            "{}: channel '{}' has no unit; it is taken as {unit} (write the \
                             unit in the file's header, e.g. 'acc [g]', or give a sensor for a \
                             record in volts)",
                            m.label(),
                            role.channel
                        ),
                        Some(role.dof.node),
                        Some(&m.file_pattern),
                    ));
                }
            }
            recs.push(rec);
        }
        let first = m
            .files
            .first()
            .map(|p| p.as_path())
            .unwrap_or(d.path.as_path());
        let entries = if m.references.len() == 1 {
            single_reference(m, &recs, &mut cfg, &mut matrix, checks)
                .map_err(|(msg, hint)| merr(first, msg, hint))?
        } else {
            multiple_references(d, m, &recs, &mut matrix)
                .map_err(|(msg, hint)| merr(first, msg, hint))?
        };
        for (freq, e) in entries {
            if matrix.frequency_hz.is_empty() {
                matrix.frequency_hz = freq;
            } else if matrix.frequency_hz.len() != freq.len()
                || matrix
                    .frequency_hz
                    .iter()
                    .zip(&freq)
                    .any(|(a, b)| (a - b).abs() > 1e-9 * a.abs().max(1.0))
            {
                return Err(merr(
                    first,
                    format!(
                        "its FRF has {} lines up to {} Hz, the campaign's first FRF {} lines: \
                         the frames differ",
                        freq.len(),
                        freq.last().copied().unwrap_or(0.0),
                        matrix.frequency_hz.len()
                    ),
                    "set 'frame' (impact, s) or 'nperseg' (random) in [frf] so every measurement uses one frame",
                ));
            }
            matrix.entries.push(e);
        }
    }
    Ok(matrix)
}

type Failure = (String, &'static str);

/// Converts a role's channel to SI in place (a sensor's sensitivity first when given).
/// Returns the SI unit assumed for a channel written without a unit.
fn to_si(
    d: &TestDescription,
    rec: &mut Recording,
    role: &ChannelRole,
    is_reference: bool,
) -> Result<Option<&'static str>, Failure> {
    let names: Vec<String> = rec.channels.iter().map(|c| c.name.clone()).collect();
    let idx = rec.channel_index(&role.channel).map_err(|e| {
        (
            format!(
                "channel '{}' not found ({e}); the file has: {}",
                role.channel,
                names.join(", ")
            ),
            "name the channel as the file does, or by its 1-based number",
        )
    })?;
    let ch = &mut rec.channels[idx];
    let mut assumed = None;
    let (factor, si) = if let Some(s) = role.sensor.as_ref().and_then(|s| d.sensors.get(s)) {
        let v = units::volts(&ch.unit).ok_or((
            format!(
                "channel '{}' is in '{}', but sensor '{}' converts volts",
                ch.name, ch.unit, s.name
            ),
            "give 'sensor' only for channels recorded in V or mV",
        ))?;
        let (to_si, si) = units::to_si(&s.unit).ok_or(("sensor unit unknown".to_string(), ""))?;
        (v * 1000.0 / s.sensitivity_mv_per_unit * to_si, si)
    } else if let Some((f, si)) = units::to_si(&ch.unit) {
        (f, si)
    } else if ch.unit.trim().is_empty() {
        // No unit written: SI assumed (a force in N, a response in m/s^2), and said.
        let si = if is_reference { "N" } else { "m/s^2" };
        assumed = Some(si);
        (1.0, si)
    } else {
        return Err((
            format!(
                "channel '{}' has the unit '{}', which is neither a force nor a motion unit",
                ch.name, ch.unit
            ),
            "for a record in volts add 'sensor = \"NAME\"' and a [sensors.NAME] table",
        ));
    };
    if is_reference && si != "N" {
        return Err((
            format!(
                "the reference channel '{}' is in '{}', not a force unit",
                ch.name, ch.unit
            ),
            "the reference is the force (hammer or shaker drive) channel in N, kN or lbf",
        ));
    }
    if factor != 1.0 {
        for v in &mut ch.samples {
            *v *= factor;
        }
    }
    ch.unit = si.to_string();
    Ok(assumed)
}

fn channel_number(rec: &Recording, role: &ChannelRole) -> String {
    rec.channel_index(&role.channel)
        .map(|i| (i + 1).to_string())
        .unwrap_or_else(|_| role.channel.clone())
}

fn single_reference(
    m: &Measurement,
    recs: &[Recording],
    cfg: &mut FrfConfig,
    matrix: &mut FrfMatrix,
    checks: &mut Vec<Check>,
) -> Result<Vec<(Vec<f64>, FrfEntry)>, Failure> {
    let reference = &m.references[0];
    let Some(first) = recs.first() else {
        return Ok(Vec::new());
    };
    cfg.input = channel_number(first, reference);
    cfg.outputs = frf::OutputSelection::Channels(
        m.responses
            .iter()
            .map(|r| channel_number(first, r))
            .collect(),
    );
    let result = if recs.len() == 1 {
        frf::estimate(&recs[0], cfg)
    } else {
        frf::estimate_hits(recs, cfg)
    };
    let result = match result {
        Ok(r) => r,
        Err(e @ (FrfError::NoUsableHit { .. } | FrfError::NoImpact { .. })) => {
            checks.push(Check::new(
                super::codes::NO_USABLE_HIT,
                Severity::Error,
                format!("{}: {e}; the measurement is left out", m.label()),
                Some(reference.dof.node),
                Some(&m.file_pattern),
            ));
            return Ok(Vec::new());
        }
        Err(e) => {
            return Err((
                e.to_string(),
                "check the measurement's files and the [frf] settings",
            ));
        }
    };
    // Every later measurement uses the first one's frame, so all FRFs share one grid.
    if cfg.frame_s.is_none() && result.settings.excitation == Excitation::Impact {
        cfg.frame_s = Some(result.settings.frame_len as f64 / result.sample_rate_hz);
    }
    matrix.frame_len = result.settings.frame_len;
    matrix.excited_band_hz = matrix.excited_band_hz.min(result.excited_band_hz());
    matrix.logs.push(MeasurementLog {
        measurement: m.number,
        file: m.file_pattern.clone(),
        hits: result.hits.clone(),
        warnings: result.warnings.clone(),
    });
    let acc = result
        .to_form(FrfForm::Accelerance)
        .map_err(|e| (e.to_string(), "responses need a motion unit"))?;
    Ok(acc
        .outputs
        .iter()
        .zip(&m.responses)
        .map(|(o, role)| {
            let sign = role.dof.direction.sign * reference.dof.direction.sign;
            (
                acc.frequency_hz.clone(),
                FrfEntry {
                    measurement: m.number,
                    file: m.file_pattern.clone(),
                    response: role.dof,
                    reference: reference.dof,
                    response_channel: role.channel.clone(),
                    reference_channel: reference.channel.clone(),
                    h: o.h(result.settings.estimator)
                        .iter()
                        .map(|v| v * sign)
                        .collect(),
                    coherence: o.coherence.clone(),
                    coherence_kind: "ordinary",
                    averages: acc.averages,
                },
            )
        })
        .collect())
}

fn multiple_references(
    d: &TestDescription,
    m: &Measurement,
    recs: &[Recording],
    matrix: &mut FrfMatrix,
) -> Result<Vec<(Vec<f64>, FrfEntry)>, Failure> {
    let [rec] = recs else {
        return Err((
            format!(
                "{} references need one random record, {} files matched",
                m.references.len(),
                recs.len()
            ),
            "give a multiple-input (MIMO) measurement as one file with every drive and response",
        ));
    };
    let chan = |role: &ChannelRole| -> &[f64] {
        rec.channel(&role.channel)
            .map(|c| c.samples.as_slice())
            .unwrap_or(&[])
    };
    let inputs: Vec<&[f64]> = m.references.iter().map(chan).collect();
    let outputs: Vec<&[f64]> = m.responses.iter().map(chan).collect();
    let config = MimoConfig {
        nperseg: d.frf.nperseg.unwrap_or(frf::DEFAULT_NPERSEG),
        noverlap: d.frf.noverlap,
    };
    let r = estimate_mimo(&inputs, &outputs, rec.sample_rate_hz, &config)
        .map_err(|e| (e.to_string(), "check the record and 'nperseg' in [frf]"))?;
    matrix.frame_len = r.nperseg;
    matrix.logs.push(MeasurementLog {
        measurement: m.number,
        file: m.file_pattern.clone(),
        hits: Vec::new(),
        warnings: r.warnings.clone(),
    });
    let mut out = Vec::new();
    for (o, role) in m.responses.iter().enumerate() {
        let unit = rec
            .channel(&role.channel)
            .map(|c| c.unit.clone())
            .unwrap_or_default();
        let form = motion_unit(&unit).form.unwrap_or(FrfForm::Accelerance);
        for (j, reference) in m.references.iter().enumerate() {
            let sign = role.dof.direction.sign * reference.dof.direction.sign;
            let h = frf::convert(&r.h[o][j], &r.frequency_hz, form, FrfForm::Accelerance);
            out.push((
                r.frequency_hz.clone(),
                FrfEntry {
                    measurement: m.number,
                    file: m.file_pattern.clone(),
                    response: role.dof,
                    reference: reference.dof,
                    response_channel: role.channel.clone(),
                    reference_channel: reference.channel.clone(),
                    h: h.iter().map(|v| v * sign).collect(),
                    coherence: r.multiple_coherence[o].clone(),
                    coherence_kind: "multiple",
                    averages: r.averages,
                },
            ));
        }
    }
    Ok(out)
}

/// Lines of the band the checks look at: above 0 Hz and within the excited band.
pub fn band_lines(matrix: &FrfMatrix, band: Option<[f64; 2]>) -> (usize, usize) {
    let f = &matrix.frequency_hz;
    let (lo, hi) = match band {
        Some([lo, hi]) => (lo, hi),
        None => (
            f64::MIN_POSITIVE,
            matrix
                .excited_band_hz
                .min(0.9 * f.last().copied().unwrap_or(0.0)),
        ),
    };
    let a = f.iter().position(|&x| x >= lo && x > 0.0).unwrap_or(0);
    let b = f.iter().rposition(|&x| x <= hi).unwrap_or(0);
    (a, b.max(a))
}
