//! The impact path shared by continuous records and one-hit-per-file tests: per-hit checks,
//! windows, and the averaged spectra of the accepted hits.
//!
//! Two passes over the data. Pass 1 reads only the force channel: pulse geometry and baseline,
//! the pulse's -10 dB bandwidth, double hits and force overload. Pass 2 reads every response
//! frame once: while it is copied into the FFT buffer its extremes are taken for the response
//! overload check, then it is windowed, checked for decay, transformed in place and summed.
//! Which hits are weak (and so which are summed) depends on the overloads of all hits; pass 2
//! assumes the responses are not overloaded and repeats itself, with the overloaded hits left
//! out, in the rare case that one is. The result is the same as checking everything first.
//!
//! Both passes split their work over threads ([`super::parallel`]): pass 1 by hits, pass 2 by
//! outputs (each group of outputs sums its hits in hit order), so the result does not depend
//! on the number of threads.

use num_complex::Complex64;
use std::ops::Range;

use super::averaging::FrameAccumulator;
use super::quality::{self, Extremes};
use super::result::{Excitation, accepted_bandwidth_hz};
use super::segment::{self, Pulse};
use super::{
    BANDWIDTH_WARNING_FRACTION, Candidate, DEFAULT_EXPONENTIAL_END, ExponentialWindow,
    FORCE_WINDOW_MARGIN_WIDTHS, FORCE_WINDOW_MIN_MARGIN, FrfConfig, FrfError, FrfResult,
    FrfSettings, HitRecord, ImpactWindow, OUTLIER_PROBE_LINES, SpectralError, outputs_from,
    parallel, rejection_summary, samples, seconds_to_samples,
};
use crate::Warning;
use crate::prep::{Decay, Window, WindowKind};
use crate::spectral::FftPlan;

/// Each thread of pass 2 transforms the force once per hit besides its outputs, so with an
/// automatic thread count a thread gets at least this many outputs (fewer would spend a third
/// or more of its work on repeated forces).
const MIN_OUTPUTS_PER_THREAD: usize = 2;

/// The force baseline of a frame: the median of the pre-trigger when there are enough samples,
/// else of the frame outside the pulse and its margin.
fn force_baseline(force: &[f64], pulse_start: usize, pulse_end: usize, margin: usize) -> f64 {
    if pulse_start >= segment::MIN_BASELINE_SAMPLES {
        return crate::stats::median_in_place(&mut force[..pulse_start.min(force.len())].to_vec())
            .unwrap_or(0.0);
    }
    let skip_end = (pulse_end + margin).min(force.len());
    let mut rest: Vec<f64> = force[..pulse_start.min(skip_end)]
        .iter()
        .chain(&force[skip_end..])
        .copied()
        .collect();
    crate::stats::median_in_place(&mut rest).unwrap_or(0.0)
}

/// Where a hit sits in its frame: samples relative to the frame start.
#[derive(Debug, Clone, Copy)]
struct FrameGeometry {
    /// One past the frame's last sample in the recording (cut at the recording's end).
    end: usize,
    pulse_start: usize,
    /// The force window covers samples 0..force_window_end of the frame.
    force_window_end: usize,
    force_baseline: f64,
}

impl FrameGeometry {
    fn new(
        c: &Candidate<'_>,
        pulse: &Pulse,
        frame_len: usize,
        fs: f64,
        cfg: &FrfConfig,
    ) -> Result<FrameGeometry, FrfError> {
        let force = samples(c.rec, c.input);
        let end = (c.start + frame_len).min(force.len());
        let frame = &force[c.start.min(end)..end];
        let pulse_start = pulse.start.saturating_sub(c.start);
        let pulse_end = pulse.end.saturating_sub(c.start);
        let margin = ((FORCE_WINDOW_MARGIN_WIDTHS * pulse.width_samples() as f64).ceil() as usize)
            .max(FORCE_WINDOW_MIN_MARGIN);
        let force_window_end = match cfg.force_window_s {
            Some(s) => pulse_start + seconds_to_samples(s, fs, "`force_window`")?.max(1),
            None => pulse_end + margin,
        }
        .min(frame_len);
        Ok(FrameGeometry {
            end,
            pulse_start,
            force_window_end,
            force_baseline: force_baseline(frame, pulse_start, pulse_end, margin),
        })
    }
}

/// Tail level of a windowed response relative to its loudest block: (decayed, ratio).
fn tail_decay(x: &[f64], noise: f64) -> (bool, f64) {
    let block = segment::DECAY_BLOCK;
    let rms = |s: &[f64]| (s.iter().map(|v| v * v).sum::<f64>() / s.len().max(1) as f64).sqrt();
    let peak = x.chunks(block).map(rms).fold(0.0f64, f64::max);
    let tail_len = block.max(x.len() / 50).min(x.len());
    let tail = rms(&x[x.len() - tail_len..]);
    let level = (segment::DECAY_FRACTION * peak).max(segment::DECAY_NOISE_MULTIPLE * noise);
    let ratio = if peak > 0.0 { tail / peak } else { 0.0 };
    (tail <= level, ratio)
}

/// The windows every frame gets, built once.
struct Windows {
    /// Exponential window on force and responses (force-exponential).
    exponential: Option<Vec<f64>>,
    hann: Option<Vec<f64>>,
    /// The exponential window's value at the frame's end (1 without one): the noise floor
    /// the tail is compared with is scaled by it.
    end_gain: f64,
}

/// What pass 1 found for one candidate.
struct ForceCheck {
    record: HitRecord,
    /// `None` for a file without a pulse.
    geometry: Option<FrameGeometry>,
    /// Passed the double-hit and force checks, so its responses are checked next.
    check_responses: bool,
}

/// Pass 1 for one candidate: the force channel only.
fn force_check(
    c: &Candidate<'_>,
    acc: &mut FrameAccumulator,
    frame_len: usize,
    fs: f64,
    cfg: &FrfConfig,
) -> Result<ForceCheck, FrfError> {
    let force = samples(c.rec, c.input);
    let start_s = c.start as f64 / fs;
    let df = fs / frame_len as f64;
    let Some(pulse) = c.pulse else {
        return Ok(ForceCheck {
            record: HitRecord {
                source: c.source.clone(),
                start_s,
                peak_force: c.largest_excursion,
                pulse_width_s: 0.0,
                bandwidth_hz: f64::NAN,
                accepted: false,
                reason: super::codes::NO_IMPACT.into(),
                detail: format!(
                    "no pulse above {} noise sigmas on the force channel",
                    cfg.trigger_level_sigmas
                ),
            },
            geometry: None,
            check_responses: false,
        });
    };
    let g = FrameGeometry::new(c, &pulse, frame_len, fs, cfg)?;
    let frame = &force[c.start.min(g.end)..g.end];
    let pulse_only: Vec<f64> = frame
        .iter()
        .take(g.force_window_end)
        .map(|v| v - g.force_baseline)
        .collect();
    let power = acc.power_spectrum(&pulse_only);
    let mut record = HitRecord {
        source: c.source.clone(),
        start_s,
        peak_force: pulse.peak,
        pulse_width_s: pulse.width_samples() as f64 / fs,
        bandwidth_hz: quality::bandwidth_hz(&power, df),
        accepted: true,
        reason: super::codes::HIT_OK.into(),
        detail: String::new(),
    };
    if let Some(msg) = quality::double_hit(&pulse, &c.extra, fs) {
        record.accepted = false;
        record.reason = super::codes::DOUBLE_HIT.into();
        record.detail = msg;
    } else if let Some(msg) = quality::clipping(frame, cfg.force_range) {
        record.accepted = false;
        record.reason = super::codes::OVERLOAD.into();
        record.detail = format!("force channel: {msg}");
    }
    let check_responses = record.accepted;
    Ok(ForceCheck {
        record,
        geometry: Some(g),
        check_responses,
    })
}

/// Marks weak hits among the accepted ones (peak force far below the median hit's).
fn mark_weak_hits(records: &mut [HitRecord]) {
    let live: Vec<usize> = (0..records.len())
        .filter(|i| records[*i].accepted)
        .collect();
    let peaks: Vec<f64> = live.iter().map(|i| records[*i].peak_force).collect();
    let median_peak = crate::stats::median_in_place(&mut peaks.clone()).unwrap_or(0.0);
    for w in quality::weak_hits(&peaks) {
        if let Some(r) = live.get(w).and_then(|i| records.get_mut(*i)) {
            r.accepted = false;
            r.reason = super::codes::WEAK_HIT.into();
            r.detail = format!(
                "peak force {:.4} is below {:.0} % of the median hit ({:.4})",
                r.peak_force,
                100.0 * quality::WEAK_HIT_FRACTION,
                median_peak
            );
        }
    }
}

/// Probe lines for the outlier check: spread over the band every accepted hit excited.
fn probe_bins(records: &[HitRecord], df: f64, nbins: usize) -> Vec<usize> {
    let band = accepted_bandwidth_hz(records);
    let top = ((band / df).floor() as usize).clamp(1, nbins.saturating_sub(1).max(1));
    let step = (top / OUTLIER_PROBE_LINES).max(1);
    (1..=top).step_by(step).collect()
}

/// What pass 2 needs to know about every candidate.
struct Plan<'p> {
    candidates: &'p [Candidate<'p>],
    geometry: &'p [Option<FrameGeometry>],
    /// Summed into the spectra.
    accumulate: &'p [bool],
    /// Responses checked for overload.
    check: &'p [bool],
    probe_bins: &'p [usize],
    windows: &'p Windows,
    response_range: Option<f64>,
}

/// What pass 2 found for one candidate on one group of outputs.
#[derive(Default)]
struct HitOutcome {
    /// The first overloaded response (position among the outputs) and why.
    overload: Option<(usize, String)>,
    decayed: bool,
    /// Worst tail-to-peak ratio over the outputs.
    tail: f64,
    /// X/F at the probe lines, output-major.
    probes: Vec<Complex64>,
}

/// One thread of pass 2: a group of outputs, all hits.
struct Group {
    outputs: Range<usize>,
    acc: FrameAccumulator,
    force_buf: Vec<f64>,
    resp_buf: Vec<f64>,
}

impl Group {
    fn new(outputs: Range<usize>, fft: FftPlan, frame_len: usize) -> Group {
        Group {
            acc: FrameAccumulator::with_frame_plan(fft, outputs.len()),
            outputs,
            force_buf: vec![0.0; frame_len],
            resp_buf: vec![0.0; frame_len],
        }
    }

    /// The windowed, baseline-free force frame of hit `c` into `force_buf`.
    fn prepare_force(&mut self, c: &Candidate<'_>, g: &FrameGeometry, w: &Windows) {
        let force = samples(c.rec, c.input);
        let frame = &force[c.start.min(g.end)..g.end];
        let n = frame.len().min(self.force_buf.len());
        for (b, v) in self.force_buf.iter_mut().zip(frame) {
            *b = v - g.force_baseline;
        }
        self.force_buf[n..].fill(0.0);
        if let Some(e) = &w.exponential {
            // Force window: 1 over the pulse and its margin, 0 after.
            let width = g.force_window_end.max(1);
            for (n, (b, e)) in self.force_buf.iter_mut().zip(e).enumerate() {
                *b *= e * if n < width { 1.0 } else { 0.0 };
            }
        }
        if let Some(h) = &w.hann {
            for (b, g) in self.force_buf.iter_mut().zip(h) {
                *b *= g;
            }
        }
    }

    /// The response frame of output `j` (position among the candidate's outputs) of hit `c`,
    /// baseline removed, into `resp_buf`; returns the raw frame and its extremes.
    fn prepare_response<'a>(
        &mut self,
        c: &'a Candidate<'_>,
        j: usize,
        g: &FrameGeometry,
    ) -> (&'a [f64], Extremes) {
        let x = c.outputs.get(j).map_or(&[][..], |&o| samples(c.rec, o));
        let xf = &x[c.start.min(x.len())..g.end.min(x.len())];
        let offset = if g.pulse_start >= segment::MIN_BASELINE_SAMPLES {
            xf.iter().take(g.pulse_start).sum::<f64>() / g.pulse_start as f64
        } else {
            0.0
        };
        let e = Extremes::copy_offset(xf, offset, &mut self.resp_buf);
        let n = xf.len().min(self.resp_buf.len());
        self.resp_buf[n..].fill(0.0);
        (xf, e)
    }

    /// Windows the prepared response and measures its decay: (decayed, tail ratio).
    fn window_response(
        &mut self,
        c: &Candidate<'_>,
        j: usize,
        g: &FrameGeometry,
        w: &Windows,
    ) -> (bool, f64) {
        if let Some(e) = &w.exponential {
            for (b, g) in self.resp_buf.iter_mut().zip(e) {
                *b *= g;
            }
        }
        if let Some(h) = &w.hann {
            for (b, g) in self.resp_buf.iter_mut().zip(h) {
                *b *= g;
            }
        }
        let avail = g.end.saturating_sub(c.start);
        let noise = c.response_noise.get(j).copied().unwrap_or(0.0);
        tail_decay(
            &self.resp_buf[..avail.min(self.resp_buf.len())],
            noise * w.end_gain,
        )
    }

    /// Pass 2 over every candidate for this group's outputs.
    fn run(&mut self, p: &Plan<'_>) -> Vec<HitOutcome> {
        let mut out = Vec::with_capacity(p.candidates.len());
        for (i, c) in p.candidates.iter().enumerate() {
            let mut o = HitOutcome {
                decayed: true,
                ..HitOutcome::default()
            };
            let accumulate = p.accumulate.get(i) == Some(&true);
            let check = p.check.get(i) == Some(&true);
            let Some(g) = p
                .geometry
                .get(i)
                .copied()
                .flatten()
                .filter(|_| accumulate || check)
            else {
                out.push(o);
                continue;
            };
            if accumulate {
                self.prepare_force(c, &g, p.windows);
                self.acc.add_force(&mut self.force_buf, 1.0);
            }
            for (k, j) in self.outputs.clone().enumerate() {
                let (raw, e) = self.prepare_response(c, j, &g);
                if check
                    && o.overload.is_none()
                    && let Some(msg) = quality::clipping_with(raw, e, p.response_range)
                {
                    o.overload = Some((j, msg));
                }
                if accumulate {
                    let (decayed, tail) = self.window_response(c, j, &g, p.windows);
                    o.decayed &= decayed;
                    o.tail = o.tail.max(tail);
                    self.acc
                        .add_response(k, &mut self.resp_buf, 1.0, p.probe_bins, &mut o.probes);
                }
            }
            out.push(o);
        }
        out
    }

    /// Takes hit `c` out of the sums again (an outlier).
    fn remove(&mut self, c: &Candidate<'_>, g: &FrameGeometry, w: &Windows) {
        self.prepare_force(c, g, w);
        self.acc.add_force(&mut self.force_buf, -1.0);
        for (k, j) in self.outputs.clone().enumerate() {
            self.prepare_response(c, j, g);
            self.window_response(c, j, g, w);
            self.acc
                .add_response(k, &mut self.resp_buf, -1.0, &[], &mut Vec::new());
        }
    }
}

/// A frame too short for an FRF worth the name is refused, with the reason (a 2-line FRF of
/// 12.8 kHz lines says nothing and must not pass silently).
fn check_frame(frame_len: usize, fs: f64) -> Result<(), FrfError> {
    let lines = frame_len / 2 + 1;
    let seconds = frame_len as f64 / fs;
    if frame_len < segment::min_frame_len(fs) {
        return Err(FrfError::BadSetting(format!(
            "the frame of {frame_len} samples ({:.2} ms) gives {lines} frequency lines of {:.1} Hz; \
             an impact FRF needs at least {} lines and {} ms: give a longer `frame`, or (with \
             an automatic frame) leave more time between the hits",
            1e3 * seconds,
            fs / frame_len.max(1) as f64,
            segment::MIN_FRAME_LINES,
            1e3 * segment::MIN_FRAME_S
        )));
    }
    Ok(())
}

/// The frame every hit is cut to: its length in samples, at the record's rate.
#[derive(Debug, Clone, Copy)]
struct FrameSpec {
    frame_len: usize,
    fs: f64,
}

impl FrameSpec {
    /// Frequency lines of one frame's spectrum (the FFT length is the frame length).
    fn nbins(&self) -> usize {
        self.frame_len / 2 + 1
    }

    /// Line spacing, Hz.
    fn df(&self) -> f64 {
        self.fs / self.frame_len as f64
    }
}

/// The impact path shared by continuous records and one-hit-per-file tests: the frame and
/// windows checked and built, pass 1 (forces), pass 2 (responses), the decay and outlier
/// checks of the accepted hits, then the FRFs and the test's warnings.
pub(super) fn impact(
    candidates: Vec<Candidate<'_>>,
    frame_len: usize,
    pretrigger: usize,
    fs: f64,
    cfg: &FrfConfig,
) -> Result<FrfResult, FrfError> {
    let first = candidates.first().ok_or(FrfError::NoInput)?;
    let spec = FrameSpec { frame_len, fs };
    check_sizes(first, spec)?;
    let fft = FftPlan::new(frame_len, cfg.precision);
    let mut warnings = Vec::new();
    let (windows, exponential) = build_windows(cfg, spec, &mut warnings)?;
    let ForcePass {
        geometry,
        check,
        records,
        force_window_widths,
    } = force_pass(&candidates, &fft, spec, cfg)?;
    let ctx = PassContext {
        candidates: &candidates,
        geometry: &geometry,
        windows: &windows,
        fft: &fft,
        spec,
        cfg,
    };
    let ResponsePass {
        mut records,
        mut groups,
        outcomes,
    } = response_pass(&ctx, records, check);
    let decay = decay_and_outliers(&ctx, &mut records, outcomes, &mut groups);
    let sums = Sums::side_by_side(groups);
    let hits = records;
    let accepted = hits.iter().filter(|h| h.accepted).count();
    if accepted == 0 {
        return Err(FrfError::NoUsableHit {
            summary: rejection_summary(&hits),
            hits,
        });
    }
    test_warnings(&hits, decay, exponential, spec, cfg, &mut warnings);
    let outputs = outputs_from(
        first.rec,
        first.input,
        &first.outputs,
        &sums.gff,
        &sums.gxx,
        &sums.gfx,
        sums.frames,
    );
    let force_window_s = match cfg.window {
        ImpactWindow::ForceExponential => force_window_widths.iter().copied().reduce(f64::max),
        _ => None,
    };
    let input_ch = first.rec.channels.get(first.input);
    let df = spec.df();
    Ok(FrfResult {
        frequency_hz: (0..spec.nbins()).map(|m| m as f64 * df).collect(),
        sample_rate_hz: fs,
        input_name: input_ch.map_or_else(String::new, |c| c.name.clone()),
        input_unit: input_ch.map_or_else(String::new, |c| c.unit.clone()),
        outputs,
        averages: sums.frames,
        hits,
        settings: FrfSettings {
            estimator: cfg.estimator,
            excitation: Excitation::Impact,
            window: cfg.window.name().to_string(),
            frame_len,
            noverlap: 0,
            nfft: frame_len,
            pretrigger,
            trigger_level_sigmas: cfg.trigger_level_sigmas,
            force_window_s,
            exponential,
            detrend: "baseline".into(),
        },
        warnings,
    })
}

/// The frame's length refused when too short, and bounded by the record (frames past its end
/// are zero-padded) and by the memory budget, before the FFT plan and the per-hit buffers are
/// allocated.
fn check_sizes(first: &Candidate<'_>, spec: FrameSpec) -> Result<(), FrfError> {
    check_frame(spec.frame_len, spec.fs)?;
    let n_out = first.outputs.len();
    let frame_len = spec.frame_len as u64;
    let padded =
        crate::limits::padding_within_record(frame_len, first.rec.len() as u64).map_err(|mut e| {
            e.what = "frame".into();
            e
        });
    padded.map_err(SpectralError::from)?;
    let bytes = frame_len.saturating_mul(48 + 40 * n_out as u64);
    crate::limits::within_budget("frame", frame_len, bytes).map_err(SpectralError::from)?;
    Ok(())
}

/// The windows of `cfg.window` for this frame (warning about a Hann window on impact frames),
/// and the exponential window's parameters for the settings.
fn build_windows(
    cfg: &FrfConfig,
    spec: FrameSpec,
    warnings: &mut Vec<Warning>,
) -> Result<(Windows, Option<ExponentialWindow>), FrfError> {
    let exp_window = match cfg.window {
        ImpactWindow::ForceExponential => {
            let end = cfg.exponential_end.unwrap_or(DEFAULT_EXPONENTIAL_END);
            if !(end > 0.0 && end < 1.0) {
                return Err(FrfError::BadSetting(format!(
                    "the exponential window's end value must be between 0 and 1, got {end}"
                )));
            }
            Some((
                Window::new(
                    WindowKind::Exponential {
                        decay: Decay::FinalValue(end),
                    },
                    spec.frame_len,
                    false,
                )?,
                end,
            ))
        }
        _ => None,
    };
    let exponential = exp_window.as_ref().and_then(|(w, end)| {
        w.exponential_tau_samples().map(|tau| ExponentialWindow {
            end_value: *end,
            tau_s: tau / spec.fs,
        })
    });
    let hann = match cfg.window {
        ImpactWindow::Hann => {
            warnings.push(Warning::new(
                super::codes::HANN_ON_IMPACT,
                "a Hann window on impact frames attenuates the force pulse near the frame start \
                 and the early response, distorting the FRF; prefer `window` none (responses that \
                 decay in the frame) or `window` force-exponential",
            ));
            Some(Window::periodic(WindowKind::Hann, spec.frame_len)?)
        }
        _ => None,
    };
    let windows = Windows {
        end_gain: exp_window
            .as_ref()
            .and_then(|(w, _)| w.values().last().copied())
            .unwrap_or(1.0),
        exponential: exp_window.map(|(w, _)| w.values().to_vec()),
        hann: hann.map(|w| w.values().to_vec()),
    };
    Ok((windows, exponential))
}

/// What pass 1 found over all candidates, in candidate order.
struct ForcePass {
    /// Where each hit sits in its frame (`None`: no pulse).
    geometry: Vec<Option<FrameGeometry>>,
    /// Whose responses are checked for overload in pass 2.
    check: Vec<bool>,
    /// The hit log so far (force checks only).
    records: Vec<HitRecord>,
    /// The force window's length of every hit with a pulse, s.
    force_window_widths: Vec<f64>,
}

/// Pass 1: the force channel of every hit, hits split over threads.
fn force_pass(
    candidates: &[Candidate<'_>],
    fft: &FftPlan,
    spec: FrameSpec,
    cfg: &FrfConfig,
) -> Result<ForcePass, FrfError> {
    let runs = parallel::split(
        candidates.len(),
        parallel::thread_count(cfg.threads, candidates.len()),
    );
    let mut checks = Vec::with_capacity(candidates.len());
    for run in parallel::run(runs, |r: Range<usize>| {
        let mut acc = FrameAccumulator::with_frame_plan(fft.clone(), 0);
        candidates
            .get(r)
            .unwrap_or(&[])
            .iter()
            .map(|c| force_check(c, &mut acc, spec.frame_len, spec.fs, cfg))
            .collect::<Result<Vec<_>, _>>()
    }) {
        checks.extend(run?);
    }
    Ok(ForcePass {
        force_window_widths: checks
            .iter()
            .filter_map(|k| k.geometry.map(|g| g.force_window_end as f64 / spec.fs))
            .collect(),
        geometry: checks.iter().map(|k| k.geometry).collect(),
        check: checks.iter().map(|k| k.check_responses).collect(),
        records: checks.into_iter().map(|k| k.record).collect(),
    })
}

/// What pass 2 and the checks after it read: the candidates, pass 1's geometry, the windows,
/// the shared FFT plan and the settings.
struct PassContext<'a> {
    candidates: &'a [Candidate<'a>],
    geometry: &'a [Option<FrameGeometry>],
    windows: &'a Windows,
    fft: &'a FftPlan,
    spec: FrameSpec,
    cfg: &'a FrfConfig,
}

/// What pass 2 leaves: the hit log with weak and overloaded hits marked, every output group
/// with its sums, and every hit's outcome over all outputs.
struct ResponsePass {
    records: Vec<HitRecord>,
    groups: Vec<Group>,
    outcomes: Vec<HitOutcome>,
}

/// Pass 2: the responses, outputs split over threads. Run again (once) without the hits whose
/// responses turned out to be overloaded, since they change which hits are weak.
fn response_pass(
    ctx: &PassContext<'_>,
    mut base: Vec<HitRecord>,
    mut check: Vec<bool>,
) -> ResponsePass {
    let candidates = ctx.candidates;
    let n_out = candidates.first().map_or(0, |c| c.outputs.len());
    let most_groups = match ctx.cfg.threads {
        Some(_) => n_out,
        None => (n_out / MIN_OUTPUTS_PER_THREAD).max(1),
    };
    let groups = parallel::split(n_out, parallel::thread_count(ctx.cfg.threads, most_groups));
    loop {
        let mut records = base.clone();
        mark_weak_hits(&mut records);
        let bins = probe_bins(&records, ctx.spec.df(), ctx.spec.nbins());
        let accumulate: Vec<bool> = records.iter().map(|r| r.accepted).collect();
        let plan = Plan {
            candidates,
            geometry: ctx.geometry,
            accumulate: &accumulate,
            check: &check,
            probe_bins: &bins,
            windows: ctx.windows,
            response_range: ctx.cfg.response_range,
        };
        let results = parallel::run(groups.clone(), |outputs| {
            let mut g = Group::new(outputs, ctx.fft.clone(), ctx.spec.frame_len);
            let outcomes = g.run(&plan);
            (g, outcomes)
        });
        let (groups, per_group): (Vec<Group>, Vec<Vec<HitOutcome>>) = results.into_iter().unzip();
        let outcomes = merge(per_group, candidates.len());
        if !mark_overloads(&mut base, &mut check, &outcomes, candidates) {
            return ResponsePass {
                records,
                groups,
                outcomes,
            };
        }
    }
}

/// Marks the hits pass 2 found overloaded (among those it checked) as rejected in `base`, and
/// clears `check` (no hit is checked twice); true when there was one.
fn mark_overloads(
    base: &mut [HitRecord],
    check: &mut [bool],
    outcomes: &[HitOutcome],
    candidates: &[Candidate<'_>],
) -> bool {
    let mut overloaded = false;
    for (((r, o), k), c) in base
        .iter_mut()
        .zip(outcomes)
        .zip(check.iter_mut())
        .zip(candidates)
    {
        if let (Some((j, msg)), true) = (&o.overload, *k) {
            overloaded = true;
            r.accepted = false;
            r.reason = super::codes::OVERLOAD.into();
            let name = c
                .outputs
                .get(*j)
                .and_then(|o| c.rec.channels.get(*o))
                .map_or("", |ch| ch.name.as_str());
            r.detail = format!("response '{name}': {msg}");
        }
        *k = false;
    }
    overloaded
}

/// How many accepted hits had not decayed by the frame's end, and the worst tail among them.
#[derive(Debug, Clone, Copy, Default)]
struct DecaySummary {
    not_decayed: usize,
    worst_tail: f64,
}

/// The decay of the accepted hits (marked in the log; they stay in the sums), then the outlier
/// check on their FRFs at the probe lines: an outlier is taken out of every group's sums.
fn decay_and_outliers(
    ctx: &PassContext<'_>,
    records: &mut [HitRecord],
    outcomes: Vec<HitOutcome>,
    groups: &mut [Group],
) -> DecaySummary {
    let mut decay = DecaySummary::default();
    let mut probes: Vec<(usize, Vec<Complex64>)> = Vec::new();
    for (i, (r, o)) in records.iter_mut().zip(outcomes).enumerate() {
        if !r.accepted {
            continue;
        }
        if !o.decayed {
            decay.not_decayed += 1;
            decay.worst_tail = decay.worst_tail.max(o.tail);
            r.reason = super::codes::RESPONSE_NOT_DECAYED.into();
            r.detail = format!(
                "the response is still at {:.1} dB of its peak at the end of the frame (leakage)",
                20.0 * o.tail.max(f64::MIN_POSITIVE).log10()
            );
        }
        probes.push((i, o.probes));
    }
    let outliers =
        quality::outlier_hits(&probes.iter().map(|(_, p)| p.clone()).collect::<Vec<_>>());
    for (k, dev) in outliers {
        let Some((i, _)) = probes.get(k) else {
            continue;
        };
        let (Some(c), Some(Some(g))) = (ctx.candidates.get(*i), ctx.geometry.get(*i)) else {
            continue;
        };
        for group in groups.iter_mut() {
            group.remove(c, g, ctx.windows);
        }
        if let Some(r) = records.get_mut(*i) {
            r.accepted = false;
            r.reason = super::codes::OUTLIER.into();
            r.detail = format!(
                "its FRF differs from the other hits' by {:.0} % (median over the excited band)",
                100.0 * dev
            );
        }
    }
    decay
}

/// The warnings about the test as a whole: rejected hits, undecayed responses, a single
/// average, the hits' bandwidth (and modes of interest above it), the exponential window's
/// added damping.
fn test_warnings(
    hits: &[HitRecord],
    decay: DecaySummary,
    exponential: Option<ExponentialWindow>,
    spec: FrameSpec,
    cfg: &FrfConfig,
    warnings: &mut Vec<Warning>,
) {
    let accepted = hits.iter().filter(|h| h.accepted).count();
    let rejected = hits.len() - accepted;
    if rejected > 0 {
        warnings.push(Warning::new(
            super::codes::HITS_REJECTED,
            format!(
                "{rejected} of {} hits rejected ({}); the FRF averages the other {accepted}",
                hits.len(),
                rejection_summary(hits)
            ),
        ));
    }
    if decay.not_decayed > 0 {
        warnings.push(Warning::new(
            super::codes::RESPONSE_NOT_DECAYED,
            format!(
                "in {} of {accepted} accepted hits the response has not decayed by the \
                 end of the frame (still {:.1} dB of its peak): leakage widens the peaks and \
                 overstates damping; use a longer `frame` or `window` force-exponential",
                decay.not_decayed,
                20.0 * decay.worst_tail.max(f64::MIN_POSITIVE).log10()
            ),
        ));
    }
    if accepted == 1 {
        warnings.push(crate::spectral::coherence_one_average("hit"));
    }
    let min_band = accepted_bandwidth_hz(hits);
    let nyquist = spec.fs / 2.0;
    if min_band < BANDWIDTH_WARNING_FRACTION * nyquist {
        warnings.push(Warning::new(
            super::codes::HIT_BANDWIDTH,
            format!(
                "the hits excite up to {min_band:.1} Hz (force spectrum -10 dB); above that the \
                 FRF rests on little force and is less reliable: use a harder hammer tip for \
                 modes higher up"
            ),
        ));
    }
    for f in cfg.modes_hz.iter().filter(|f| **f > min_band) {
        warnings.push(super::mode_above_bandwidth(*f, min_band));
    }
    if let Some(e) = exponential {
        warnings.push(Warning::new(
            super::codes::EXPONENTIAL_WINDOW_DAMPING,
            format!(
                "the exponential window (tau = {:.6} s, end value {}) adds damping to every \
                 mode: zeta_true = zeta_measured - 1 / (tau * 2 pi f_n)",
                e.tau_s, e.end_value
            ),
        ));
    }
}

/// The averaged spectra of all outputs.
struct Sums {
    gff: Vec<f64>,
    gxx: Vec<Vec<f64>>,
    gfx: Vec<Vec<Complex64>>,
    frames: usize,
}

impl Sums {
    /// The groups' sums side by side again, in output order (G_ff is the same in every group).
    fn side_by_side(groups: Vec<Group>) -> Sums {
        let frames = groups.first().map_or(0, |g| g.acc.frames);
        let gff = groups.first().map_or_else(Vec::new, |g| g.acc.gff.clone());
        let mut gxx = Vec::with_capacity(groups.iter().map(|g| g.outputs.len()).sum());
        let mut gfx = Vec::with_capacity(gxx.capacity());
        for g in groups {
            gxx.extend(g.acc.gxx);
            gfx.extend(g.acc.gfx);
        }
        Sums {
            gff,
            gxx,
            gfx,
            frames,
        }
    }
}

/// The groups' outcomes of every hit combined: the first overloaded output, decay over all
/// outputs, probes in output order.
fn merge(per_group: Vec<Vec<HitOutcome>>, hits: usize) -> Vec<HitOutcome> {
    let mut out: Vec<HitOutcome> = (0..hits)
        .map(|_| HitOutcome {
            decayed: true,
            ..HitOutcome::default()
        })
        .collect();
    for group in per_group {
        for (m, o) in out.iter_mut().zip(group) {
            if m.overload.is_none() {
                m.overload = o.overload;
            }
            m.decayed &= o.decayed;
            m.tail = m.tail.max(o.tail);
            m.probes.extend(o.probes);
        }
    }
    out
}
