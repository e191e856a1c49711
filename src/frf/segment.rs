//! Impact detection on a force channel and framing of hits.
//!
//! The force channel's baseline and noise floor are estimated robustly (median and scaled
//! median absolute deviation), so a few pulse samples do not move them. The trigger level is
//! the larger of [`TRIGGER_NOISE_MULTIPLE`] noise sigmas and [`TRIGGER_PEAK_FRACTION`] of the
//! largest excursion in the record. A pulse is everything from where the force leaves the noise
//! band ([`NOISE_BAND_SIGMAS`]) before its peak to where it is back in the band after it: the
//! start is found by walking back from the peak, so the few rising samples a real pulse has
//! after the anti-alias filter belong to it and never trigger hits of their own. Its end (for
//! the force window) is where it falls below [`PULSE_EDGE_FRACTION`] of its own peak.
//!
//! Pulses are grouped into hits by the responses and the rhythm of the test: a pulse that
//! arrives before the responses have decayed from the previous one belongs to the same hit (a
//! double hit, textbook Example 4.2) when it is also much closer to it than the hits are to
//! each other (gap below [`BOUNCE_GAP_FRACTION`] of the longest gap, with three or more
//! pulses); otherwise it starts a new hit, and the frame is cut at the hit spacing.

use crate::stats::median_in_place;

/// Scale from the median absolute deviation to the standard deviation of Gaussian noise
/// (1 / Phi^-1(3/4)).
pub const MAD_TO_SIGMA: f64 = 1.482_602_218_505_602;

/// A hit must rise this many noise standard deviations above the baseline. Ten keeps the false
/// trigger rate on Gaussian noise negligible (P(|z| > 10) ~ 1e-23) while a usable hammer hit is
/// typically 100 to 10 000 times the noise floor.
pub const TRIGGER_NOISE_MULTIPLE: f64 = 10.0;

/// Pulse edges: the force is part of the pulse while it is above this fraction of the pulse's
/// peak (a half-sine of contact time T is above 10 % for 0.94 T).
pub const PULSE_EDGE_FRACTION: f64 = 0.1;

/// When the force channel has no measurable noise (synthesized data), pulses must exceed this
/// fraction of the largest excursion.
pub const NOISELESS_TRIGGER_FRACTION: f64 = 0.01;

/// Whatever the noise, a pulse must exceed this fraction of the largest excursion in the
/// record: a hammer test's hits are of one size, and the smallest second pulse that matters
/// (a double hit, [`super::quality::DOUBLE_HIT_MIN_FRACTION`] = 5 %) stays well above it.
pub const TRIGGER_PEAK_FRACTION: f64 = 0.02;

/// The noise band around the baseline, in noise sigmas: a pulse starts where the force leaves
/// it and has settled where it is back in it (P(|z| > 3) = 0.27 % per noise sample).
pub const NOISE_BAND_SIGMAS: f64 = 3.0;

/// A pulse has settled back into the noise band at most this many pulse widths after its end.
pub const SETTLE_MAX_WIDTHS: usize = 4;

/// With three or more pulses, a pulse closer to the previous one than this fraction of the
/// longest gap between pulses may be a double hit of it (if the responses are still ringing);
/// a pulse further away starts a new hit. Hits of a test come at a rhythm (gaps within a factor
/// of two of each other), a bounce comes a few milliseconds after its hit.
pub const BOUNCE_GAP_FRACTION: f64 = 0.25;

/// The shortest frame an impact FRF is computed from, in frequency lines (0..fs/2) ...
pub const MIN_FRAME_LINES: usize = 64;

/// ... and in seconds (a frame this short resolves nothing below 100 Hz).
pub const MIN_FRAME_S: f64 = 0.01;

/// The response counts as decayed once its block RMS has fallen to this fraction (-40 dB) of
/// its largest block RMS after the hit ...
pub const DECAY_FRACTION: f64 = 0.01;

/// ... or to this multiple of the response's noise floor (its quietest block RMS in the record).
pub const DECAY_NOISE_MULTIPLE: f64 = 3.0;

/// The automatic frame is this multiple of the measured decay time (to -40 dB or into the
/// noise), limited by the spacing of the hits. A lightly damped mode hidden under faster ones
/// keeps ringing below the noise, and truncating it biases |H| at its resonance by about its
/// remaining amplitude; three decay times leave a single exponential decay at -120 dB.
pub const AUTO_FRAME_DECAY_MULTIPLE: f64 = 3.0;

/// Block length in samples for the response envelope (RMS per block) used to measure decay.
pub const DECAY_BLOCK: usize = 32;

/// Default pre-trigger as a fraction of the frame: enough samples before the pulse to see its
/// rise and the baseline, little enough not to waste the frame.
pub const PRETRIGGER_FRACTION: f64 = 0.01;

/// Fewest pre-trigger samples used to estimate a baseline from the pre-trigger alone.
pub const MIN_BASELINE_SAMPLES: usize = 8;

/// Robust level and spread of a channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseFloor {
    /// Median of the samples.
    pub baseline: f64,
    /// Standard deviation estimated as [`MAD_TO_SIGMA`] times the median absolute deviation.
    pub sigma: f64,
}

/// Median and scaled MAD of `x` (both 0 for an empty slice). NaN samples are ignored.
///
/// ```
/// use modalkit::frf::segment::noise_floor;
/// let mut x = vec![1.0; 100];
/// x[10] = 1000.0; // a pulse does not move the estimate
/// let nf = noise_floor(&x);
/// assert_eq!(nf.baseline, 1.0);
/// assert_eq!(nf.sigma, 0.0);
/// ```
pub fn noise_floor(x: &[f64]) -> NoiseFloor {
    let mut v: Vec<f64> = x.iter().copied().filter(|s| !s.is_nan()).collect();
    let baseline = median_in_place(&mut v).unwrap_or(0.0);
    for s in v.iter_mut() {
        *s = (*s - baseline).abs();
    }
    let mad = median_in_place(&mut v).unwrap_or(0.0);
    NoiseFloor {
        baseline,
        sigma: MAD_TO_SIGMA * mad,
    }
}

/// One force pulse, in samples of the channel it was found in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pulse {
    /// First sample outside the noise band ([`NOISE_BAND_SIGMAS`]) on the way up to the peak.
    pub start: usize,
    /// Sample of the largest excursion.
    pub peak_index: usize,
    /// One past the last sample above [`PULSE_EDGE_FRACTION`] of the peak.
    pub end: usize,
    /// Largest excursion from the baseline, in the channel's unit, sign of the hammer applied
    /// (so always positive).
    pub peak: f64,
}

impl Pulse {
    /// Samples the pulse spans (at least 1).
    pub fn width_samples(&self) -> usize {
        self.end.saturating_sub(self.start).max(1)
    }
}

/// What the pulse search found on a force channel.
#[derive(Debug, Clone, PartialEq)]
pub struct PulseSearch {
    /// Baseline and noise level of the force channel.
    pub floor: NoiseFloor,
    /// +1 when the hammer pushes the signal up, -1 when the sensor reads compression negative.
    pub polarity: f64,
    /// Excursion (above the baseline, polarity applied) a pulse must exceed.
    pub threshold: f64,
    /// The largest excursion from the baseline in either direction.
    pub largest_excursion: f64,
    /// The pulses found, in time order.
    pub pulses: Vec<Pulse>,
}

impl PulseSearch {
    /// Largest excursion in units of the noise floor (infinite for a noiseless channel).
    pub fn excursion_in_sigmas(&self) -> f64 {
        if self.floor.sigma > 0.0 {
            self.largest_excursion / self.floor.sigma
        } else if self.largest_excursion > 0.0 {
            f64::INFINITY
        } else {
            0.0
        }
    }
}

/// Finds the force pulses in `force` that rise `level_sigmas` noise standard deviations above
/// the baseline.
///
/// ```
/// use modalkit::frf::segment::{find_pulses, TRIGGER_NOISE_MULTIPLE};
/// let mut f = vec![0.0; 1000];
/// for (i, v) in [0.5, 1.0, 0.5].iter().enumerate() {
///     f[100 + i] = *v;
///     f[600 + i] = 2.0 * v;
/// }
/// let found = find_pulses(&f, TRIGGER_NOISE_MULTIPLE);
/// assert_eq!(found.pulses.len(), 2);
/// assert_eq!(found.pulses[0].peak_index, 101);
/// assert_eq!(found.pulses[1].peak, 2.0);
/// ```
pub fn find_pulses(force: &[f64], level_sigmas: f64) -> PulseSearch {
    let floor = noise_floor(force);
    let (mut hi, mut lo) = (0.0f64, 0.0f64);
    for &s in force.iter().filter(|s| s.is_finite()) {
        hi = hi.max(s - floor.baseline);
        lo = lo.min(s - floor.baseline);
    }
    let polarity = if -lo > hi { -1.0 } else { 1.0 };
    let largest_excursion = hi.max(-lo);
    let threshold = if floor.sigma > 0.0 {
        (level_sigmas * floor.sigma).max(TRIGGER_PEAK_FRACTION * largest_excursion)
    } else {
        NOISELESS_TRIGGER_FRACTION * largest_excursion
    };
    let band = NOISE_BAND_SIGMAS * floor.sigma;
    let excursion = |i: usize| -> f64 {
        force
            .get(i)
            .map_or(0.0, |s| polarity * (s - floor.baseline))
    };
    let mut pulses = Vec::new();
    // Where the last pulse is back in the noise band.
    let mut settled = 0usize;
    let mut n = 0;
    // A channel of zeros has threshold 0 and no pulses.
    while threshold > 0.0 && n < force.len() {
        if excursion(n) <= threshold {
            n += 1;
            continue;
        }
        // The run above the threshold, and its peak.
        let run_start = n;
        let mut peak_index = n;
        while n < force.len() && excursion(n) > threshold {
            if excursion(n) > excursion(peak_index) {
                peak_index = n;
            }
            n += 1;
        }
        let peak = excursion(peak_index);
        let edge = PULSE_EDGE_FRACTION * peak;
        // Back from the peak to where the force leaves the noise band (not into the previous
        // pulse).
        let floor_start = pulses.last().map_or(0, |p: &Pulse| p.end);
        let mut start = run_start;
        while start > floor_start && excursion(start - 1) > band {
            start -= 1;
        }
        let mut end = n;
        while end < force.len() && excursion(end) > edge {
            end += 1;
        }
        // Not further than a few pulse widths: a force channel whose offset shifts after a
        // hit would otherwise swallow every later pulse.
        let settle_limit = (end + SETTLE_MAX_WIDTHS * (end - start).max(1)).min(force.len());
        let mut back_in_band = end;
        while back_in_band < settle_limit && excursion(back_in_band) > band {
            back_in_band += 1;
        }
        // A run that begins before the previous pulse is back in the noise band is part of it
        // (noise or the pulse's own shape can split one pulse into several runs).
        if let Some(last) = pulses.last_mut() {
            let last: &mut Pulse = last;
            if run_start < settled {
                if peak > last.peak {
                    last.peak = peak;
                    last.peak_index = peak_index;
                }
                last.end = last.end.max(end);
                settled = settled.max(back_in_band);
                n = n.max(end);
                continue;
            }
        }
        pulses.push(Pulse {
            start,
            peak_index,
            end,
            peak,
        });
        settled = back_in_band;
        n = n.max(end);
    }
    PulseSearch {
        floor,
        polarity,
        threshold,
        largest_excursion,
        pulses,
    }
}

/// Block RMS envelope of `x` about `offset`, in blocks of [`DECAY_BLOCK`] samples.
fn block_rms(x: &[f64], offset: f64) -> Vec<f64> {
    x.chunks(DECAY_BLOCK)
        .map(|b| (b.iter().map(|s| (s - offset).powi(2)).sum::<f64>() / b.len() as f64).sqrt())
        .collect()
}

/// The response's noise floor for the decay test: its RMS (about its mean) before the first
/// hit, when at least [`DECAY_BLOCK`] samples precede it; 0 (unknown: the decay test then uses
/// only the relative level [`DECAY_FRACTION`]) otherwise. Quiet stretches later in the record
/// cannot serve, since there the response may still be ringing from an earlier hit.
///
/// ```
/// use modalkit::frf::segment::response_noise_rms;
/// let x = [1.0, -1.0, 1.0, -1.0, 50.0, -40.0];
/// assert_eq!(response_noise_rms(&x, 4), 0.0); // fewer than DECAY_BLOCK samples before the hit
/// let y: Vec<f64> = (0..100).map(|n| if n % 2 == 0 { 0.5 } else { -0.5 }).collect();
/// assert!((response_noise_rms(&y, 64) - 0.5).abs() < 1e-12);
/// ```
pub fn response_noise_rms(x: &[f64], first_hit: usize) -> f64 {
    match x.get(..first_hit) {
        Some(pre) if pre.len() >= DECAY_BLOCK => {
            let mean = pre.iter().sum::<f64>() / pre.len() as f64;
            (pre.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / pre.len() as f64).sqrt()
        }
        _ => 0.0,
    }
}

/// Where, measured from `from`, a response has decayed after a hit: the first sample of the
/// first block at or after the envelope's peak whose RMS is at most
/// max([`DECAY_FRACTION`] x peak block RMS, [`DECAY_NOISE_MULTIPLE`] x `noise_rms`).
/// `None` when it has not decayed within `x[from..to]`.
///
/// ```
/// use modalkit::frf::segment::decay_sample;
/// // exp(-n/100): falls to 1 % after about 460 samples.
/// let x: Vec<f64> = (0..2000).map(|n| (-(n as f64) / 100.0).exp() * (0.3 * n as f64).sin()).collect();
/// let d = decay_sample(&x, 0, 2000, 0.0).unwrap();
/// assert!(d > 350 && d < 550, "{d}");
/// assert!(decay_sample(&x, 0, 300, 0.0).is_none());
/// ```
pub fn decay_sample(x: &[f64], from: usize, to: usize, noise_rms: f64) -> Option<usize> {
    let to = to.min(x.len());
    let seg = x.get(from..to)?;
    // The mean, not the median: a decaying oscillation is symmetric about its offset, and
    // this runs once per hit and response.
    let offset = seg.iter().sum::<f64>() / seg.len().max(1) as f64;
    let env = block_rms(seg, offset);
    let (peak_block, peak) =
        env.iter().copied().enumerate().fold(
            (0, 0.0f64),
            |acc, (i, v)| if v > acc.1 { (i, v) } else { acc },
        );
    let level = (DECAY_FRACTION * peak).max(DECAY_NOISE_MULTIPLE * noise_rms);
    env.iter()
        .enumerate()
        .skip(peak_block)
        .find(|(_, v)| **v <= level)
        .map(|(i, _)| i * DECAY_BLOCK)
}

/// One hit: its frame in the record and the pulses inside it.
#[derive(Debug, Clone, PartialEq)]
pub struct HitFrame {
    /// First sample of the frame (pre-trigger included).
    pub start: usize,
    /// The pulse that triggered the hit.
    pub pulse: Pulse,
    /// Further pulses inside the frame (a double hit), in record samples.
    pub extra_pulses: Vec<Pulse>,
    /// Samples from the frame start until every response had decayed (measured with automatic
    /// framing only); `None` when not measured or when some response had not decayed before
    /// the next hit or the end of the record.
    pub decayed_after: Option<usize>,
}

/// How to cut a continuous record into hits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Framing {
    /// Frame length in samples; `None` measures it from the responses' decay.
    pub frame_len: Option<usize>,
    /// Pre-trigger samples; `None` uses [`PRETRIGGER_FRACTION`] of the frame.
    pub pretrigger: Option<usize>,
    /// The shortest automatic frame (see [`min_frame_len`]): a response that decays at once
    /// still gets a frame with enough lines, as far as the hit spacing allows.
    pub min_frame_len: usize,
}

/// The shortest frame at `fs`: [`MIN_FRAME_LINES`] lines and [`MIN_FRAME_S`].
pub fn min_frame_len(fs: f64) -> usize {
    (2 * (MIN_FRAME_LINES - 1)).max((MIN_FRAME_S * fs).ceil() as usize)
}

/// The hits of a continuous record and the frame length they share.
#[derive(Debug, Clone, PartialEq)]
pub struct HitLayout {
    /// Samples per frame.
    pub frame_len: usize,
    /// Pre-trigger samples before each pulse.
    pub pretrigger: usize,
    /// One frame per hit.
    pub hits: Vec<HitFrame>,
}

/// Groups the pulses of a continuous record into hits and chooses the frame.
///
/// With a given frame length, any pulse inside a hit's frame is a double hit of it. Without,
/// a pulse that comes before every response has decayed from the previous one is a double hit
/// if it may be a bounce (see [`BOUNCE_GAP_FRACTION`]), and the frame is the longest decay,
/// limited by the spacing of the hits.
/// `responses` are the response channels' samples, `noise` their noise floors
/// ([`response_noise_rms`], 0 when unknown).
pub fn layout_hits(
    pulses: &[Pulse],
    responses: &[&[f64]],
    noise: &[f64],
    record_len: usize,
    framing: Framing,
) -> HitLayout {
    let decay_from = |from: usize, to: usize| -> Option<usize> {
        let mut latest = from;
        for (x, nr) in responses.iter().zip(noise) {
            latest = latest.max(from + decay_sample(x, from, to, *nr)?);
        }
        Some(latest)
    };
    let longest_gap = pulses
        .windows(2)
        .map(|w| w[1].start.saturating_sub(w[0].start))
        .max()
        .unwrap_or(0);
    let may_bounce = |prev: &Pulse, p: &Pulse| {
        pulses.len() < 3
            || (p.start.saturating_sub(prev.start) as f64)
                < BOUNCE_GAP_FRACTION * longest_gap as f64
    };
    // Group pulses into hits.
    let mut groups: Vec<(Pulse, Vec<Pulse>, Option<usize>)> = Vec::new();
    let mut i = 0;
    while let Some(&first) = pulses.get(i) {
        let mut extra = Vec::new();
        i += 1;
        let decayed = match framing.frame_len {
            Some(len) => {
                let pre = framing
                    .pretrigger
                    .unwrap_or_else(|| default_pretrigger(len));
                let frame_end = first.start.saturating_sub(pre) + len;
                while let Some(p) = pulses.get(i).filter(|p| p.start < frame_end) {
                    extra.push(*p);
                    i += 1;
                }
                // With a given frame the decay is judged per frame (after windowing) by the
                // hit checks; no need to measure it here.
                None
            }
            None => {
                let mut last = first;
                loop {
                    let next = pulses.get(i).map_or(record_len, |p| p.start);
                    let d = decay_from(last.start, next);
                    match (d, pulses.get(i)) {
                        (Some(d), _) => break Some(d),
                        (None, None) => break None,
                        // Still ringing, but too far from the last pulse for a bounce: the
                        // next hit of the test (its frame stops at the hit spacing).
                        (None, Some(p)) if !may_bounce(&last, p) => break None,
                        (None, Some(p)) => {
                            extra.push(*p);
                            last = *p;
                            i += 1;
                        }
                    }
                }
            }
        };
        groups.push((first, extra, decayed));
    }
    let frame_len = match framing.frame_len {
        Some(len) => len.max(1),
        None => {
            // Longest decay (from the pulse start), capped by the spacing of the hits.
            let needed = groups
                .iter()
                .map(|(p, _, d)| d.unwrap_or(record_len).saturating_sub(p.start))
                .max()
                .unwrap_or(record_len);
            let spacing = groups
                .windows(2)
                .map(|w| w[1].0.start.saturating_sub(w[0].0.start))
                .min()
                .unwrap_or(usize::MAX);
            // The pre-trigger is a fraction of the frame: len = body / (1 - fraction). Frames
            // of successive hits must not overlap: len <= spacing.
            let mut len =
                ((AUTO_FRAME_DECAY_MULTIPLE * needed as f64 / (1.0 - PRETRIGGER_FRACTION)).ceil()
                    as usize)
                    .max(framing.min_frame_len)
                    .min(spacing)
                    .max(1);
            if let [(only, _, _)] = groups.as_slice() {
                // A single hit: the frame runs to the end of the record (finest resolution,
                // as an analyser's single-shot frame).
                let pre = framing
                    .pretrigger
                    .unwrap_or_else(|| default_pretrigger(record_len))
                    .min(only.start);
                len = (record_len.saturating_sub(only.start) + pre).max(1);
            }
            len
        }
    };
    let pretrigger = framing
        .pretrigger
        .unwrap_or_else(|| default_pretrigger(frame_len))
        .min(frame_len.saturating_sub(1));
    let hits = groups
        .into_iter()
        .map(|(pulse, extra_pulses, decayed)| {
            let start = pulse.start.saturating_sub(pretrigger);
            let decayed_after = decayed
                .map(|d| d.saturating_sub(start))
                .filter(|d| *d <= frame_len);
            HitFrame {
                start,
                pulse,
                extra_pulses,
                decayed_after,
            }
        })
        .collect();
    HitLayout {
        frame_len,
        pretrigger,
        hits,
    }
}

/// [`PRETRIGGER_FRACTION`] of the frame, in samples.
pub fn default_pretrigger(frame_len: usize) -> usize {
    (PRETRIGGER_FRACTION * frame_len as f64).round() as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    fn half_sine(n: usize, width: usize, at: usize, amp: f64, out: &mut [f64]) {
        for k in 0..width {
            if let Some(s) = out.get_mut(at + k) {
                *s += amp * (std::f64::consts::PI * (k as f64 + 0.5) / width as f64).sin();
            }
        }
        let _ = n;
    }

    #[test]
    fn negative_polarity_is_found() {
        let mut f = vec![0.1; 500];
        half_sine(500, 5, 200, -3.0, &mut f);
        let s = find_pulses(&f, TRIGGER_NOISE_MULTIPLE);
        assert_eq!(s.polarity, -1.0);
        assert_eq!(s.pulses.len(), 1);
        assert_eq!(s.pulses[0].peak_index, 202);
    }

    #[test]
    fn flat_channel_has_no_pulse() {
        let s = find_pulses(&[0.0; 100], TRIGGER_NOISE_MULTIPLE);
        assert!(s.pulses.is_empty());
        assert_eq!(s.excursion_in_sigmas(), 0.0);
        assert!(find_pulses(&[], TRIGGER_NOISE_MULTIPLE).pulses.is_empty());
    }

    #[test]
    fn close_pulses_group_as_a_double_hit() {
        // Response decays with time constant 50 samples: 1 % after ~230 samples.
        let n = 4000;
        let mut f = vec![0.0; n];
        let mut x = vec![0.0; n];
        for &(at, amp) in &[(100usize, 1.0), (150, 0.5), (2000, 1.0)] {
            half_sine(n, 4, at, amp, &mut f);
            for (k, s) in x.iter_mut().enumerate().skip(at) {
                let t = (k - at) as f64;
                *s += amp * (-t / 50.0).exp() * (0.5 * t).sin();
            }
        }
        let pulses = find_pulses(&f, TRIGGER_NOISE_MULTIPLE).pulses;
        assert_eq!(pulses.len(), 3);
        let layout = layout_hits(
            &pulses,
            &[&x],
            &[0.0],
            n,
            Framing {
                frame_len: None,
                pretrigger: None,
                min_frame_len: 0,
            },
        );
        assert_eq!(layout.hits.len(), 2);
        assert_eq!(layout.hits[0].extra_pulses.len(), 1);
        assert!(layout.hits[1].extra_pulses.is_empty());
        // The frame covers the decay after the second hit but not past the spacing.
        assert!(
            layout.frame_len > 200 && layout.frame_len < 1950,
            "{}",
            layout.frame_len
        );
        assert!(layout.hits[1].decayed_after.is_some());
    }
}
