//! Deciding what a report runs on which data, and writing down why.
//!
//! - A force channel makes a hammer (FRF) test: the one named by `input`, else one whose unit
//!   is a force unit, else one whose name says force/hammer, else one whose samples look like
//!   hammer pulses (a large crest factor with all the large samples of one sign).
//! - A recording with a single channel that rings down gets a free-decay damping analysis.
//! - Every recording gets statistics, checks, PSDs, a spectrogram and the autocorrelation.

use serde::Serialize;

use super::{Input, ReportError, Settings};
use crate::Recording;

/// Units that make a channel a force channel (compared case-sensitively: `N` is newton,
/// `n` is not a unit anyone writes for force; `kN` and `lbf` as printed on hammer data sheets).
pub const FORCE_UNITS: [&str; 4] = ["N", "kN", "mN", "lbf"];

/// Words in a channel name that make it a force channel (case-insensitive).
pub const FORCE_NAME_WORDS: [&str; 4] = ["force", "hammer", "impact", "excitation"];

/// Crest factor (peak / RMS, after removing the median) above which a channel may be a hammer
/// force: a few short pulses in a long quiet record give 20 and more (30.6 on the vtb case1
/// hammer channel), ambient vibration and responses 3 to 9 (measured on the committed records).
pub const IMPULSIVE_CREST_FACTOR: f64 = 12.0;

/// Share of the samples above half the peak that must have the peak's sign: hammer pulses are
/// one-sided, while a ringing response swings both ways through its largest cycles.
pub const IMPULSIVE_SIGN_SHARE: f64 = 0.9;

/// A single channel "rings down" when the RMS of its first quarter is at least this many times
/// that of its last quarter (a decay to a quarter of its amplitude over three quarters of the
/// record is the least a log decrement needs to see).
pub const DECAY_RMS_RATIO: f64 = 4.0;

/// What the report does with a channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// The FRF input (hammer force).
    Force,
    /// An FRF output.
    Response,
    /// A free-decay record analysed for damping.
    Decay,
    /// Statistics, checks and spectra only.
    Signal,
}

/// One choice the report made: which step, whether it runs, why, and how to change it.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Decision {
    /// The step (`frf`, `damping`, `streaming`, ...).
    pub step: String,
    /// Whether it runs.
    pub run: bool,
    /// Why, in terms of the data (settings named in backticks, e.g. `` `input` ``, as in the
    /// library's warnings; front ends show them as their own flags or arguments).
    pub reason: String,
    /// How to make the report choose otherwise: the settings to give, in backticks.
    pub change: String,
}

/// The FRF step's channels.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceChoice {
    /// Force channel name.
    pub input: String,
    /// Response channel names.
    pub outputs: Vec<String>,
    /// Indices of the recordings that take part (each has the force and output channels).
    pub recordings: Vec<usize>,
}

/// A recording chosen for the damping analysis and its channel.
#[derive(Debug, Clone, PartialEq)]
pub struct DecayChoice {
    /// Index of the recording among the inputs.
    pub recording: usize,
    /// Index of the ringing channel in it.
    pub channel: usize,
}

/// The whole plan.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Every choice, in the order made (what report.json's `plan` lists).
    pub decisions: Vec<Decision>,
    /// The FRF step's channels, when there is a force channel.
    pub force: Option<ForceChoice>,
    /// The recordings analysed as free decays.
    pub decays: Vec<DecayChoice>,
    roles: Vec<Vec<Role>>,
}

impl Plan {
    /// The role of each channel of recording `index`.
    pub fn roles_of(&self, index: usize) -> Vec<Role> {
        self.roles.get(index).cloned().unwrap_or_default()
    }
}

/// Crest factor and the share of large samples with the peak's sign, after removing the median
/// (robust to a DC offset and to the pulses themselves).
fn impulsiveness(samples: &[f64]) -> Option<(f64, f64)> {
    if samples.len() < 2 {
        return None;
    }
    let mut sorted: Vec<f64> = samples.iter().copied().filter(|v| v.is_finite()).collect();
    if sorted.len() < 2 {
        return None;
    }
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    let mut peak = 0.0f64;
    let mut sum_sq = 0.0;
    for &v in samples {
        let d = v - median;
        if d.is_finite() {
            sum_sq += d * d;
            if d.abs() > peak.abs() {
                peak = d;
            }
        }
    }
    let rms = (sum_sq / sorted.len() as f64).sqrt();
    if rms <= 0.0 || peak == 0.0 {
        return None;
    }
    let (mut big, mut same) = (0usize, 0usize);
    for &v in samples {
        let d = v - median;
        if d.abs() > 0.5 * peak.abs() {
            big += 1;
            if d.signum() == peak.signum() {
                same += 1;
            }
        }
    }
    Some((peak.abs() / rms, same as f64 / big.max(1) as f64))
}

/// How a channel was recognized as the force channel, if it is one.
fn force_reason(rec: &Recording, index: usize) -> Option<(u8, String)> {
    let ch = rec.channels.get(index)?;
    if FORCE_UNITS.contains(&ch.unit.trim()) {
        return Some((0, format!("its unit is {}, a force unit", ch.unit.trim())));
    }
    let lower = ch.name.to_lowercase();
    if let Some(word) = FORCE_NAME_WORDS.iter().find(|w| lower.contains(*w)) {
        return Some((1, format!("its name contains '{word}'")));
    }
    if rec.channels.len() >= 2
        && let Some((crest, share)) = impulsiveness(&ch.samples)
        && crest >= IMPULSIVE_CREST_FACTOR
        && share >= IMPULSIVE_SIGN_SHARE
    {
        return Some((
            2,
            format!(
                "its samples look like hammer pulses (crest factor {crest:.1}, and {:.0}% of \
                 the samples above half the peak have the peak's sign)",
                100.0 * share
            ),
        ));
    }
    None
}

fn rings_down(samples: &[f64]) -> Option<f64> {
    let q = samples.len() / 4;
    if q < 8 {
        return None;
    }
    let mean = samples.iter().sum::<f64>() / samples.len() as f64;
    let rms =
        |s: &[f64]| (s.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / s.len() as f64).sqrt();
    let (first, last) = (rms(&samples[..q]), rms(&samples[samples.len() - q..]));
    if last > 0.0 {
        Some(first / last)
    } else if first > 0.0 {
        Some(f64::INFINITY)
    } else {
        None
    }
}

/// Why a recording must be read whole rather than streamed, judged from its header (names,
/// units) and `rec`, which may be only a first excerpt: a force channel (named by `input`,
/// or recognized by unit, name or pulse shape) makes a hammer test, whose FRF needs every
/// hit; a single channel that rings down is a free decay, whose analysis needs the record.
/// `None`: the record is analysed in one streaming pass ([`super::stream`]).
pub fn needs_whole_record(rec: &Recording, settings: &Settings) -> Option<String> {
    if let Some(sel) = &settings.input
        && let Ok(c) = rec.channel_index(sel)
    {
        return Some(format!(
            "'{}' is named by `input` as the force channel",
            rec.channels[c].name
        ));
    }
    if let Some((_, c, why)) = (0..rec.channels.len())
        .filter_map(|c| force_reason(rec, c).map(|(rank, why)| (rank, c, why)))
        .min_by_key(|(rank, c, _)| (*rank, *c))
    {
        return Some(format!(
            "'{}' is a force channel: {why}",
            rec.channels[c].name
        ));
    }
    if rec.channels.len() == 1
        && rec
            .channels
            .first()
            .and_then(|c| rings_down(&c.samples))
            .is_some_and(|r| r >= DECAY_RMS_RATIO)
    {
        return Some("its single channel rings down (a free decay)".into());
    }
    None
}

/// Decides what runs on which recording: the force channel and responses of the FRF step,
/// the free decays, then the spectra and streaming notes, each choice with its reason.
pub fn plan(inputs: &[Input], settings: &Settings) -> Result<Plan, ReportError> {
    let mut made = Choices {
        decisions: Vec::new(),
        roles: inputs
            .iter()
            .map(|i| vec![Role::Signal; i.recording.channels.len()])
            .collect(),
    };
    let found = match &settings.input {
        Some(sel) => named_force(inputs, sel)?,
        None => recognized_force(inputs),
    };
    let force = frf_step(inputs, settings, found, &mut made)?;
    let decays = decay_step(inputs, force.as_ref(), &mut made);
    made.decisions.push(spectra_decision());
    made.decisions.extend(streaming_decisions(inputs));
    Ok(Plan {
        decisions: made.decisions,
        force,
        decays,
        roles: made.roles,
    })
}

/// What the plan has decided so far: the choices in order, and each channel's role.
struct Choices {
    decisions: Vec<Decision>,
    roles: Vec<Vec<Role>>,
}

/// The force channel found, with a reason per recording it was found in.
struct FoundForce {
    force: ForceChoice,
    reasons: Vec<String>,
}

const CHANGE_INPUT: &str = "pass `input` CHANNEL to name the force channel (and `output` to \
                            choose the responses)";

/// The force channel the user named, in every recording that has it (an error when none has).
fn named_force(inputs: &[Input], sel: &str) -> Result<Option<FoundForce>, ReportError> {
    let mut found: Option<FoundForce> = None;
    let mut first_err = None;
    for (i, input) in inputs.iter().enumerate() {
        match input.recording.channel_index(sel) {
            Ok(c) => {
                let name = input.recording.channels[c].name.clone();
                let f = found.get_or_insert_with(|| FoundForce {
                    force: ForceChoice {
                        input: name.clone(),
                        outputs: Vec::new(),
                        recordings: Vec::new(),
                    },
                    reasons: Vec::new(),
                });
                f.force.recordings.push(i);
                f.reasons
                    .push(format!("{}: '{}' named by `input`", input.file.path, name));
            }
            Err(e) => {
                first_err.get_or_insert(e);
            }
        }
    }
    if found.is_none()
        && let Some(e) = first_err
    {
        return Err(ReportError::Channel(e));
    }
    Ok(found)
}

/// The force channel recognized by unit, name or shape: the first recording's best, and the
/// recordings whose best has the same name.
fn recognized_force(inputs: &[Input]) -> Option<FoundForce> {
    let mut found: Option<FoundForce> = None;
    for (i, input) in inputs.iter().enumerate() {
        let rec = &input.recording;
        let best = (0..rec.channels.len())
            .filter_map(|c| force_reason(rec, c).map(|(rank, why)| (rank, c, why)))
            .min_by_key(|(rank, c, _)| (*rank, *c));
        if let Some((_, c, why)) = best {
            let name = rec.channels[c].name.clone();
            match &mut found {
                None => {
                    found = Some(FoundForce {
                        force: ForceChoice {
                            input: name.clone(),
                            outputs: Vec::new(),
                            recordings: vec![i],
                        },
                        reasons: Vec::new(),
                    })
                }
                Some(f) if f.force.input.eq_ignore_ascii_case(&name) => f.force.recordings.push(i),
                Some(_) => continue,
            }
            if let Some(f) = &mut found {
                f.reasons.push(format!(
                    "{}: '{}' is the force channel: {why}",
                    input.file.path, name
                ));
            }
        }
    }
    found
}

/// The FRF step: its responses (the user's list, else every other channel of the first FRF
/// recording), the recordings taking part, the roles, and the decision. `None` when there is
/// no force channel or no response beside it.
fn frf_step(
    inputs: &[Input],
    settings: &Settings,
    found: Option<FoundForce>,
    made: &mut Choices,
) -> Result<Option<ForceChoice>, ReportError> {
    let Some(FoundForce { mut force, reasons }) = found else {
        made.decisions.push(Decision {
            step: "frf".into(),
            run: false,
            reason: format!(
                "no force channel: none is named by `input`, and no channel has a force unit \
                 ({}), a name with {}, or samples that look like hammer pulses; so no FRF and \
                 no modal parameters",
                FORCE_UNITS.join(", "),
                FORCE_NAME_WORDS.join("/")
            ),
            change: CHANGE_INPUT.into(),
        });
        return Ok(None);
    };
    let f = &mut force;
    let first = &inputs[f.recordings[0]].recording;
    f.outputs = match &settings.output {
        Some(list) => {
            let mut names = Vec::new();
            for sel in list {
                let c = first.channel_index(sel)?;
                names.push(first.channels[c].name.clone());
            }
            names
        }
        None => first
            .channels
            .iter()
            .filter(|c| !c.name.eq_ignore_ascii_case(&f.input))
            .map(|c| c.name.clone())
            .collect(),
    };
    // Recordings that lack an output take no part.
    f.recordings.retain(|&i| {
        let rec = &inputs[i].recording;
        f.outputs.iter().all(|o| rec.channel_index(o).is_ok())
    });
    for &i in &f.recordings {
        let rec = &inputs[i].recording;
        for (c, ch) in rec.channels.iter().enumerate() {
            if ch.name.eq_ignore_ascii_case(&f.input) {
                made.roles[i][c] = Role::Force;
            } else if f.outputs.iter().any(|o| o.eq_ignore_ascii_case(&ch.name)) {
                made.roles[i][c] = Role::Response;
            }
        }
    }
    if f.outputs.is_empty() {
        made.decisions.push(Decision {
            step: "frf".into(),
            run: false,
            reason: format!(
                "{}; but there is no response channel beside it",
                reasons.join("; ")
            ),
            change: CHANGE_INPUT.into(),
        });
        return Ok(None);
    }
    made.decisions.push(Decision {
        step: "frf".into(),
        run: true,
        reason: format!(
            "{}. The FRF (H1, with coherence, averaged over the hits) of {} is \
             estimated, and the modes are picked from it",
            reasons.join("; "),
            f.outputs.join(", ")
        ),
        change: CHANGE_INPUT.into(),
    });
    Ok(Some(force))
}

/// Damping: single-channel recordings (outside the FRF) that ring down, each with its
/// decision, and one decision when there is none.
fn decay_step(
    inputs: &[Input],
    force: Option<&ForceChoice>,
    made: &mut Choices,
) -> Vec<DecayChoice> {
    let mut decays = Vec::new();
    for (i, input) in inputs.iter().enumerate() {
        let in_frf = force.is_some_and(|f| f.recordings.contains(&i));
        if in_frf {
            continue;
        }
        let rec = &input.recording;
        if rec.channels.len() != 1 {
            continue;
        }
        let ratio = rec.channels.first().and_then(|c| rings_down(&c.samples));
        match ratio {
            Some(r) if r >= DECAY_RMS_RATIO => {
                decays.push(DecayChoice {
                    recording: i,
                    channel: 0,
                });
                made.roles[i][0] = Role::Decay;
                made.decisions.push(Decision {
                    step: "damping".into(),
                    run: true,
                    reason: format!(
                        "{}: its single channel rings down (the RMS of the first quarter is \
                         {} times that of the last), so it is analysed as a free decay \
                         (a fit of the decaying sinusoid, started from the log decrement, with \
                         the envelope and half-power beside it)",
                        input.file.path,
                        if r.is_finite() {
                            format!("{r:.0}")
                        } else {
                            "infinitely many".into()
                        }
                    ),
                    change:
                        "pass `damping_band_hz` LO:HI to analyse one mode of a multi-mode decay"
                            .into(),
                });
            }
            _ => made.decisions.push(Decision {
                step: "damping".into(),
                run: false,
                reason: format!(
                    "{}: its single channel does not ring down (RMS of the first quarter less \
                     than {DECAY_RMS_RATIO} times that of the last), so no free-decay analysis",
                    input.file.path
                ),
                change: "trim the record to the decay (e.g. with modalkit damping `start`)".into(),
            }),
        }
    }
    if decays.is_empty() && !made.decisions.iter().any(|d| d.step == "damping") {
        made.decisions.push(Decision {
            step: "damping".into(),
            run: false,
            reason: "no recording is a single ringing channel, so no free-decay damping \
                     analysis"
                .into(),
            change: "give a free-decay record with one channel, or run modalkit damping \
                     `channel` C on one channel"
                .into(),
        });
    }
    decays
}

/// Every recording gets the spectra.
fn spectra_decision() -> Decision {
    Decision {
        step: "spectra".into(),
        run: true,
        reason: "every recording gets per-channel statistics, the sampling and quality checks, \
                 Welch PSDs, a spectrogram and the autocorrelation"
            .into(),
        change: "`nperseg`, `noverlap`, `nfft` and `window` set the spectral analysis".into(),
    }
}

/// One note per streamed recording.
fn streaming_decisions(inputs: &[Input]) -> Vec<Decision> {
    inputs
        .iter()
        .filter(|i| i.stream.is_some())
        .map(|input| Decision {
            step: "streaming".into(),
            run: true,
            reason: format!(
                "{}: longer than {:.0} s and, by its header and first {:.1} s, without a force \
                 channel (and not a single ringing channel), so it is not read into memory: \
                 one streaming pass gives the statistics, checks, PSDs, spectrogram and time \
                 plot of the whole record in bounded memory; the autocorrelation uses the \
                 first {:.1} s",
                input.file.path,
                super::excerpt::EXCERPT_S,
                input.recording.duration_s(),
                input.recording.duration_s()
            ),
            change: "name a force channel with `input` to read the record whole for an FRF".into(),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Channel, Source};

    fn pulses(n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| {
                if i % 1000 < 3 {
                    100.0
                } else {
                    0.01 * ((i * 7919) % 13) as f64
                }
            })
            .collect()
    }

    #[test]
    fn hammer_pulses_are_impulsive_and_a_sine_is_not() {
        let (crest, share) = impulsiveness(&pulses(5000)).unwrap();
        assert!(crest > IMPULSIVE_CREST_FACTOR && share > IMPULSIVE_SIGN_SHARE);
        let sine: Vec<f64> = (0..5000).map(|i| (0.1 * i as f64).sin()).collect();
        let (crest, _) = impulsiveness(&sine).unwrap();
        assert!(crest < 2.0);
        // A fast decay is peaky too, but swings both ways.
        let decay: Vec<f64> = (0..5000)
            .map(|i| (-0.01 * i as f64).exp() * (0.5 * i as f64).sin())
            .collect();
        let (_, share) = impulsiveness(&decay).unwrap();
        assert!(share < IMPULSIVE_SIGN_SHARE);
    }

    #[test]
    fn force_is_found_by_unit_name_or_shape() {
        let mk = |chans: Vec<Channel>| Input {
            file: super::super::InputFile {
                path: "a.csv".into(),
                sha256: String::new(),
            },
            recording: Recording::new(100.0, chans, Source::default()).unwrap(),
            read_warnings: vec![],
            summary: None,
            stream: None,
        };
        let noise: Vec<f64> = (0..5000)
            .map(|i| ((i * 7919) % 101) as f64 - 50.0)
            .collect();
        let by_unit = mk(vec![
            Channel::new("a", "m/s^2", noise.clone()),
            Channel::new("b", "N", noise.clone()),
        ]);
        let p = plan(&[by_unit], &Settings::new()).unwrap();
        assert_eq!(p.force.unwrap().input, "b");
        let by_shape = mk(vec![
            Channel::new("chan1", "V", pulses(5000)),
            Channel::new("chan2", "V", noise.clone()),
        ]);
        let p = plan(&[by_shape], &Settings::new()).unwrap();
        let f = p.force.unwrap();
        assert_eq!(
            (f.input.as_str(), f.outputs.clone()),
            ("chan1", vec!["chan2".to_string()])
        );
        let none = mk(vec![
            Channel::new("x", "V", noise.clone()),
            Channel::new("y", "V", noise.clone()),
        ]);
        let p = plan(&[none], &Settings::new()).unwrap();
        assert!(p.force.is_none());
        assert!(p.decisions[0].reason.contains("no force channel"));
        let mut s = Settings::new();
        s.input = Some("nope".into());
        let one = mk(vec![Channel::new("x", "V", noise)]);
        assert!(plan(&[one], &s).unwrap_err().to_string().contains("x"));
    }
}
