//! Peak detection on an indicator over all outputs, and mains-line flagging.

use serde::{Deserialize, Serialize};

use super::{ModalFrf, PickConfig, RejectedPeak};
use crate::Warning;

/// Mains base frequencies checked by default (Europe/Asia 50 Hz, the Americas 60 Hz).
pub const DEFAULT_MAINS_HZ: [f64; 2] = [50.0, 60.0];
/// Harmonics of each mains frequency checked by default. Hum from transformers, lighting and
/// ground loops is strongest in the first few harmonics; beyond the 10th it is rarely seen in
/// vibration records.
pub const DEFAULT_MAINS_MAX_HARMONIC: u32 = 10;
/// Relative tolerance on a mains harmonic's frequency: the grid frequency stays within about
/// +-0.1 Hz of 50 Hz in normal operation (continental European grid), i.e. 0.2%, and a
/// harmonic drifts in proportion. One line spacing is added for the frequency resolution.
pub const MAINS_RELATIVE_TOLERANCE: f64 = 0.002;
/// A peak on a mains harmonic whose half-power width is below this many lines looks like a
/// line (a sinusoid through the analysis window: 0.9 lines rectangular, 1.4 Hann), not a mode.
pub const MAINS_LINE_MAX_WIDTH_LINES: f64 = 2.5;
/// Half-width, in lines, of the window over which the indicator's local noise is measured.
const NOISE_WINDOW_LINES: usize = 50;
/// Scale from the median absolute value to the standard deviation of Gaussian scatter.
const MAD_TO_SIGMA: f64 = 1.4826;
/// The second difference of white scatter with standard deviation s has standard deviation
/// s sqrt(6) (1 + 4 + 1 from the weights 1, -2, 1).
const SECOND_DIFFERENCE_GAIN: f64 = 2.449_489_742_783_178;
/// Floor for magnitudes before taking dB, so exact zeros do not give -inf.
const TINY: f64 = 1e-300;

/// How the outputs are combined into one curve whose peaks are the modes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Indicator {
    /// First singular value of the FRF matrix over outputs; with one input that is
    /// sqrt(sum |H_i|^2). The outputs should share their units.
    FirstSingularValue,
    /// Sum of each output's magnitude divided by that output's maximum (unit-free).
    Sum,
}

impl Indicator {
    /// The indicator's name in settings: `first-singular-value` or `sum`.
    pub fn name(self) -> &'static str {
        match self {
            Indicator::FirstSingularValue => "first-singular-value",
            Indicator::Sum => "sum",
        }
    }
}

/// Its [`name`](Indicator::name), as settings show it.
impl std::fmt::Display for Indicator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// `svd` (or its full name, `first-singular-value`) or `sum`, in any case.
///
/// ```
/// use modalkit::modal::Indicator;
/// assert_eq!("svd".parse::<Indicator>(), Ok(Indicator::FirstSingularValue));
/// assert_eq!("Sum".parse::<Indicator>(), Ok(Indicator::Sum));
/// assert!("max".parse::<Indicator>().is_err());
/// ```
impl std::str::FromStr for Indicator {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "svd" | "first-singular-value" => Ok(Indicator::FirstSingularValue),
            "sum" => Ok(Indicator::Sum),
            _ => Err(format!("'{s}' is not svd or sum")),
        }
    }
}

/// A peak on a mains line (50/60 Hz or a harmonic).
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct MainsLine {
    /// Where the line is, Hz.
    pub frequency_hz: f64,
    /// The mains frequency it belongs to (50 or 60 Hz) and which harmonic (1 = fundamental).
    pub base_hz: f64,
    /// Harmonic number (1 = fundamental).
    pub harmonic: u32,
    /// Prominence of the FRF peak, dB (`None` for lines found in a response spectrum).
    pub level_db: Option<f64>,
    /// Where it was seen: `frf` (a peak of the indicator) or `spectrum:<channel>` (the
    /// sampling checks' mains-hum finding on that response channel).
    pub source: String,
    /// True when it was kept as a mode because mains lines were asked for.
    pub reported_as_mode: bool,
}

/// Combines the outputs into the peak indicator.
///
/// ```
/// use modalkit::modal::{peaks, FrfForm, Indicator, ModalFrf};
/// use num_complex::Complex64;
/// let a = ModalFrf::new("a", FrfForm::Receptance, vec![Complex64::new(3.0, 0.0); 3]);
/// let b = ModalFrf::new("b", FrfForm::Receptance, vec![Complex64::new(0.0, 4.0); 3]);
/// let f = [0.0, 1.0, 2.0];
/// let ind = peaks::indicator(&f, &[a, b], Indicator::FirstSingularValue);
/// assert!((ind[1] - 5.0).abs() < 1e-12);
/// ```
pub fn indicator(frequency_hz: &[f64], outputs: &[ModalFrf], kind: Indicator) -> Vec<f64> {
    let n = frequency_hz.len();
    let mut out = vec![0.0; n];
    match kind {
        Indicator::FirstSingularValue => {
            for o in outputs {
                for (acc, v) in out.iter_mut().zip(&o.values) {
                    *acc += v.norm_sqr();
                }
            }
            out.iter_mut().for_each(|v| *v = v.sqrt());
        }
        Indicator::Sum => {
            for o in outputs {
                let max = o.values.iter().map(|v| v.norm()).fold(0.0, f64::max);
                if max > 0.0 {
                    for (acc, v) in out.iter_mut().zip(&o.values) {
                        *acc += v.norm() / max;
                    }
                }
            }
        }
    }
    out
}

/// A peak of the indicator that passed the prominence and noise tests.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Line index of the local maximum.
    pub index: usize,
    /// Peak frequency interpolated between lines, Hz.
    pub frequency_hz: f64,
    /// Prominence of the peak over its surroundings, dB.
    pub prominence_db: f64,
    /// Local noise of the indicator around it, dB.
    pub noise_db: f64,
    /// Index of the reference output (largest relative response here).
    pub reference: usize,
    /// The mains harmonic (base Hz, harmonic number) this peak sits on, when it was kept as a
    /// mode (wider than a mains line, or mains lines asked for).
    pub on_mains: Option<(f64, u32)>,
}

/// What detection found.
#[derive(Debug, Clone, Default)]
pub struct Detection {
    /// Candidates to be estimated as modes, sorted by frequency.
    pub accepted: Vec<Candidate>,
    /// Peaks on mains lines.
    pub mains: Vec<MainsLine>,
    /// Peaks left out, with the reason.
    pub rejected: Vec<RejectedPeak>,
    /// Findings about the detection.
    pub warnings: Vec<Warning>,
}

fn db(v: f64) -> f64 {
    20.0 * v.max(TINY).log10()
}

/// The search range as line indices (inclusive), skipping 0 Hz.
pub(crate) fn search_range(frequency_hz: &[f64], config: &PickConfig) -> Option<(usize, usize)> {
    let fmin = config.fmin_hz.unwrap_or(0.0);
    let fmax = config.fmax_hz.unwrap_or(f64::INFINITY);
    let lo = frequency_hz.iter().position(|&f| f > 0.0 && f >= fmin)?;
    let hi = frequency_hz.iter().rposition(|&f| f <= fmax)?;
    (hi > lo + 1).then_some((lo, hi))
}

/// The output with the largest response at line `k` relative to its own maximum in the range:
/// the point that moves most in this mode, independent of units.
pub(crate) fn reference_output(outputs: &[ModalFrf], k: usize, lo: usize, hi: usize) -> usize {
    let mut best = (0, f64::NEG_INFINITY);
    for (i, o) in outputs.iter().enumerate() {
        let max = o
            .values
            .get(lo..=hi)
            .map_or(0.0, |s| s.iter().map(|v| v.norm()).fold(0.0, f64::max));
        let here = o.values.get(k).map_or(0.0, |v| v.norm());
        let rel = if max > 0.0 { here / max } else { 0.0 };
        if rel > best.1 {
            best = (i, rel);
        }
    }
    best.0
}

/// Local maxima of `level` (dB) strictly inside `lo..=hi`, with their prominence.
fn local_maxima(level: &[f64], lo: usize, hi: usize) -> Vec<(usize, f64)> {
    let mut peaks = Vec::new();
    for k in (lo + 1)..hi {
        let (l, c, r) = (level[k - 1], level[k], level[k + 1]);
        if c > l && c >= r {
            // Prominence as in scipy.signal.peak_prominences, confined to the search range:
            // the lowest point on each side before a higher peak, the higher of the two bases.
            let mut left_min = c;
            let mut j = k;
            while j > lo {
                j -= 1;
                if level[j] > c {
                    break;
                }
                left_min = left_min.min(level[j]);
            }
            let mut right_min = c;
            let mut j = k;
            while j < hi {
                j += 1;
                if level[j] > c {
                    break;
                }
                right_min = right_min.min(level[j]);
            }
            peaks.push((k, c - left_min.max(right_min)));
        }
    }
    peaks
}

/// Robust line-to-line scatter of `level` (dB) around line `k`: the median absolute second
/// difference over a window, scaled to a standard deviation.
fn local_noise_db(level: &[f64], k: usize, lo: usize, hi: usize) -> f64 {
    let a = k.saturating_sub(NOISE_WINDOW_LINES).max(lo + 1);
    let b = (k + NOISE_WINDOW_LINES).min(hi.saturating_sub(1));
    let mut d2: Vec<f64> = (a..=b)
        .filter_map(|i| {
            let (l, c, r) = (level.get(i - 1)?, level.get(i)?, level.get(i + 1)?);
            Some((l - 2.0 * c + r).abs())
        })
        .collect();
    if d2.is_empty() {
        return 0.0;
    }
    MAD_TO_SIGMA * crate::stats::median_in_place(&mut d2).unwrap_or(f64::NAN)
        / SECOND_DIFFERENCE_GAIN
}

/// Peak frequency by a parabola through the three lines around `k` (in dB).
pub(crate) fn interpolate_peak(frequency_hz: &[f64], level: &[f64], k: usize) -> f64 {
    let (Some(&l), Some(&c), Some(&r), Some(&f)) = (
        k.checked_sub(1).and_then(|j| level.get(j)),
        level.get(k),
        level.get(k + 1),
        frequency_hz.get(k),
    ) else {
        return frequency_hz.get(k).copied().unwrap_or(f64::NAN);
    };
    let denom = l - 2.0 * c + r;
    let df = frequency_hz.get(k + 1).map_or(0.0, |f1| f1 - f);
    if denom >= 0.0 {
        return f;
    }
    let delta = (0.5 * (l - r) / denom).clamp(-0.5, 0.5);
    f + delta * df
}

/// Half-power width of the indicator peak at `k`, in lines, within `NOISE_WINDOW_LINES`.
fn peak_width_lines(
    frequency_hz: &[f64],
    indicator: &[f64],
    k: usize,
    lo: usize,
    hi: usize,
) -> Option<f64> {
    let a = k.saturating_sub(NOISE_WINDOW_LINES).max(lo);
    let b = (k + NOISE_WINDOW_LINES).min(hi);
    let hp = crate::damping::half_power_at(
        frequency_hz.get(a..=b)?,
        indicator.get(a..=b)?,
        k - a,
        crate::damping::SpectrumKind::Magnitude,
    )
    .ok()?;
    Some(hp.bandwidth_hz / hp.df_hz)
}

/// The mains harmonic within tolerance of `f`, if any.
pub fn mains_match(f: f64, df_hz: f64, mains_hz: &[f64], max_harmonic: u32) -> Option<(f64, u32)> {
    let mut best: Option<(f64, u32, f64)> = None;
    for &base in mains_hz {
        for h in 1..=max_harmonic {
            let line = base * f64::from(h);
            let dist = (f - line).abs();
            if dist <= MAINS_RELATIVE_TOLERANCE * line + df_hz && best.is_none_or(|b| dist < b.2) {
                best = Some((base, h, dist));
            }
        }
    }
    best.map(|(b, h, _)| (b, h))
}

/// Runs detection: prominence and noise, mains, coherence, separation and count.
pub fn detect(
    frequency_hz: &[f64],
    indicator: &[f64],
    outputs: &[ModalFrf],
    config: &PickConfig,
    df_hz: f64,
) -> Detection {
    let mut det = Detection::default();
    let Some((lo, hi)) = search_range(frequency_hz, config) else {
        det.warnings.push(Warning::new(
            super::codes::EMPTY_RANGE,
            "the frequency range holds fewer than three lines: nothing to search",
        ));
        return det;
    };
    let level: Vec<f64> = indicator.iter().map(|&v| db(v)).collect();
    let mut cands: Vec<Candidate> = Vec::new();
    for (k, prominence_db) in local_maxima(&level, lo, hi) {
        let noise_db = local_noise_db(&level, k, lo, hi);
        let needed = config.min_prominence_db.max(config.noise_factor * noise_db);
        if prominence_db < needed {
            continue;
        }
        cands.push(Candidate {
            index: k,
            frequency_hz: interpolate_peak(frequency_hz, &level, k),
            prominence_db,
            noise_db,
            reference: reference_output(outputs, k, lo, hi),
            on_mains: None,
        });
    }
    // Most prominent first: they claim their neighbourhood before smaller ripples do.
    cands.sort_by(|a, b| b.prominence_db.total_cmp(&a.prominence_db));
    let min_sep = config
        .min_separation_hz
        .unwrap_or(super::DEFAULT_MIN_SEPARATION_LINES * df_hz);
    let mut kept: Vec<Candidate> = Vec::new();
    for mut c in cands {
        let reject = |reason: String, det: &mut Detection| {
            det.rejected.push(RejectedPeak {
                frequency_hz: c.frequency_hz,
                prominence_db: c.prominence_db,
                reason,
            })
        };
        if let Some((base, h)) = mains_match(
            c.frequency_hz,
            df_hz,
            &config.mains_hz,
            config.mains_max_harmonic,
        ) {
            // Hum is a steady sinusoid: in the FRF it is as narrow as the frequency
            // resolution. A peak on a mains harmonic but clearly wider is a mode that happens
            // to sit there.
            let width_lines = peak_width_lines(frequency_hz, indicator, c.index, lo, hi);
            let line_like = width_lines.is_none_or(|w| w < MAINS_LINE_MAX_WIDTH_LINES);
            if line_like {
                det.mains.push(MainsLine {
                    frequency_hz: c.frequency_hz,
                    base_hz: base,
                    harmonic: h,
                    level_db: Some(c.prominence_db),
                    source: "frf".into(),
                    reported_as_mode: config.include_mains,
                });
                if !config.include_mains {
                    continue;
                }
            }
            c.on_mains = Some((base, h));
        }
        let coherence = outputs
            .get(c.reference)
            .and_then(|o| o.coherence.as_ref())
            .and_then(|g| g.get(c.index).copied());
        if let Some(g) = coherence
            && g < config.min_coherence
        {
            reject(
                format!(
                    "coherence {g:.3} at the peak is below {:.2}",
                    config.min_coherence
                ),
                &mut det,
            );
            continue;
        }
        if let Some(near) = kept
            .iter()
            .find(|k| (k.frequency_hz - c.frequency_hz).abs() < min_sep)
        {
            let reason = format!(
                "within the minimum separation {min_sep:.4} Hz of the stronger peak at {:.4} Hz",
                near.frequency_hz
            );
            det.warnings.push(Warning::new(
                super::codes::PEAK_DROPPED_CLOSE,
                format!(
                    "peak at {:.4} Hz ({:.1} dB prominence) {reason}; lower `min_separation` \
                     if it is a separate mode",
                    c.frequency_hz, c.prominence_db
                ),
            ));
            reject(reason, &mut det);
            continue;
        }
        if config.max_modes.is_some_and(|m| kept.len() >= m) {
            reject("beyond the maximum number of modes".into(), &mut det);
            continue;
        }
        kept.push(c);
    }
    if det.rejected.iter().any(|r| r.reason.starts_with("beyond")) {
        det.warnings.push(Warning::new(
            super::codes::MAX_MODES_REACHED,
            format!(
                "{} more peak(s) passed the tests but were left out by the maximum number of modes",
                det.rejected
                    .iter()
                    .filter(|r| r.reason.starts_with("beyond"))
                    .count()
            ),
        ));
    }
    kept.sort_by_key(|c| c.index);
    det.accepted = kept;
    det.mains
        .sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    det
}

/// Mains lines from the sampling checks' `mains-hum` findings, for the bases asked for
/// (`mains_hz`, e.g. `[50.0, 60.0]`), so spectrum hum is flagged the same way everywhere.
///
/// ```
/// use modalkit::modal::peaks::mains_lines_from_findings;
/// assert!(mains_lines_from_findings(&[], &[50.0, 60.0]).is_empty());
/// ```
pub fn mains_lines_from_findings(
    findings: &[crate::sampling::Finding],
    mains_hz: &[f64],
) -> Vec<MainsLine> {
    let mut lines = Vec::new();
    for f in findings
        .iter()
        .filter(|f| f.code == crate::sampling::codes::MAINS_HUM)
    {
        let crate::sampling::FindingValues::Mains(v) = &f.values else {
            continue;
        };
        // A finding that could be either base (only shared harmonics) names none.
        let Some(base) = v.mains_hz.filter(|b| mains_hz.contains(b)) else {
            continue;
        };
        for (&h, &fr) in v.harmonics.iter().zip(&v.lines_hz) {
            if !fr.is_finite() {
                continue;
            }
            lines.push(MainsLine {
                frequency_hz: fr,
                base_hz: base,
                harmonic: u32::try_from(h).unwrap_or(u32::MAX),
                level_db: None,
                source: format!("spectrum:{}", f.channel.clone().unwrap_or_default()),
                reported_as_mode: false,
            });
        }
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prominence_matches_scipy_definition() {
        // scipy.signal.peak_prominences([0, 3, 1, 5, 0], [1, 3]) = [2, 5]
        let x = [0.0, 3.0, 1.0, 5.0, 0.0];
        let p = local_maxima(&x, 0, 4);
        assert_eq!(p, vec![(1, 2.0), (3, 5.0)]);
    }

    #[test]
    fn mains_match_finds_harmonics_not_neighbours() {
        assert_eq!(
            mains_match(120.05, 0.3125, &[50.0, 60.0], 10),
            Some((60.0, 2))
        );
        assert_eq!(mains_match(212.1, 0.3125, &[50.0, 60.0], 10), None);
        // 398.7 Hz is not the 8th harmonic of 50 Hz within 0.2% + one line.
        assert_eq!(mains_match(398.7, 0.3125, &[50.0, 60.0], 10), None);
        assert_eq!(mains_match(700.0, 0.3125, &[50.0], 10), None);
    }

    #[test]
    fn parabola_finds_vertex_between_lines() {
        let f = [0.0, 1.0, 2.0, 3.0];
        // Parabola with vertex at 1.3.
        let l: Vec<f64> = f.iter().map(|x: &f64| -(x - 1.3).powi(2)).collect();
        assert!((interpolate_peak(&f, &l, 1) - 1.3).abs() < 1e-12);
    }
}
