//! The checks in one streaming pass: [`CheckStream`] takes the blocks a
//! [`FrameSource`](crate::io::FrameSource) produces and keeps, per channel, only running sums,
//! the state of the extremes, a bounded median estimate and the check spectrum's accumulators,
//! so memory does not grow with the record. [`check_recording`](super::check_recording) pushes a
//! whole [`Recording`](crate::Recording) through the same code.
//!
//! What is exact and what is estimated (the same whatever the block sizes):
//!
//! - min, max, mean, standard deviation, the dead-channel test, flat runs at the extremes and
//!   samples at the sensor range: exact.
//! - the trend: a least-squares line through all samples (merged block by block), exact.
//! - the median (offset check, and which extreme is an excursion for clipping): exact up to
//!   [`MEDIAN_EXACT_SAMPLES`] samples per channel; beyond, from a histogram of
//!   [`MEDIAN_HISTOGRAM_BINS`] bins that widens (merging neighbour bins) when a sample falls
//!   outside it, interpolated within the bin: off by at most 1/[`MEDIAN_HISTOGRAM_BINS`] of the
//!   histogram's range, which is at most twice the channel's span (one sample of each pair is
//!   counted, see `Grid::add`).
//! - the pile-up test for clipping: the [`PILE_UP_KEEP`] values nearest each extreme are kept,
//!   which decides the test exactly unless more than that many samples sit exactly at the
//!   extreme with as many again just inside it (then the count inside is a lower bound).

use super::SamplingError;
use super::checks::{
    AppliedCheckSettings, ChannelMeasures, ChannelStats, CheckConfig, CheckReport, ClipSide,
    Severity, Status, channel_findings, check_band, check_reader,
};
use super::spectra::CheckSpectra;
use super::thresholds::{self, CLIP_MIN_RUN, SENSOR_RANGE_CLIP_FRACTION, TREND_BLOCKS};
use crate::io::{DEFAULT_BLOCK_FRAMES, StreamInfo};
use crate::stats::median_in_place;
use crate::{Recording, Warning};

/// Samples per channel kept for an exact median; longer channels use the histogram.
pub const MEDIAN_EXACT_SAMPLES: usize = 1 << 16;
/// Bins of the median histogram (resolution: 1/4096 of its range).
pub const MEDIAN_HISTOGRAM_BINS: usize = 4096;
/// Values kept next to each extreme for the pile-up test of clipping.
pub const PILE_UP_KEEP: usize = 512;
/// Samples scanned together: the extremes' state is only touched in chunks that reach them.
const CHUNK: usize = 64;
/// Independent accumulators in the summing loops (lets the compiler vectorize them; four keep
/// the three sums in SSE2 registers without spills).
const LANES: usize = 4;

/// One extreme of a channel, tracked on `sign * x` so that the same code serves the maximum
/// (`sign = 1`) and the minimum (`sign = -1`).
#[derive(Debug, Clone)]
struct Extreme {
    sign: f64,
    /// The extreme so far (signed).
    level: f64,
    /// Samples exactly at it.
    at: u64,
    /// Current run at it, longest run, and samples in finished runs of at least CLIP_MIN_RUN.
    run: u64,
    longest: u64,
    stuck: u64,
    /// Largest signed value below `level` (the nearest other value inside).
    below: f64,
    /// Signed values below `level` above `floor`: they include the PILE_UP_KEEP largest
    /// (pruned to those when twice as many have collected).
    near: Vec<f64>,
    floor: f64,
}

impl Extreme {
    fn new(sign: f64) -> Self {
        Extreme {
            sign,
            level: f64::NEG_INFINITY,
            at: 0,
            run: 0,
            longest: 0,
            stuck: 0,
            below: f64::NEG_INFINITY,
            near: Vec::new(),
            floor: f64::NEG_INFINITY,
        }
    }

    fn end_run(&mut self) {
        if self.run >= CLIP_MIN_RUN as u64 {
            self.stuck += self.run;
        }
        self.run = 0;
    }

    fn keep(&mut self, v: f64) {
        if v > self.floor {
            self.near.push(v);
            if self.near.len() >= 2 * PILE_UP_KEEP {
                // Keep the PILE_UP_KEEP largest; what is not above the smallest of them can go.
                let cut = self.near.len() - PILE_UP_KEEP;
                self.near.select_nth_unstable_by(cut, f64::total_cmp);
                self.near.drain(..cut);
                self.floor = self.near.iter().copied().fold(f64::INFINITY, f64::min);
            }
        }
    }

    #[inline]
    fn sample(&mut self, v: f64) {
        if v > self.level {
            let (old, old_at) = (self.level, self.at);
            self.level = v;
            self.at = 1;
            self.run = 1;
            self.longest = 1;
            self.stuck = 0;
            if old.is_finite() {
                self.below = old;
                for _ in 0..old_at.min(PILE_UP_KEEP as u64) {
                    self.keep(old);
                }
            }
        } else if v == self.level {
            self.at += 1;
            self.run += 1;
            self.longest = self.longest.max(self.run);
        } else {
            self.end_run();
            if v > self.below {
                self.below = v;
            }
            self.keep(v);
        }
    }

    /// A chunk whose largest signed value is `top`.
    fn chunk(&mut self, x: &[f64], top: f64) {
        if top < self.level {
            // Nothing reaches the extreme: a run at it ends here.
            self.end_run();
            if top > self.below {
                self.below = top;
            }
            if top > self.floor {
                for &raw in x {
                    self.keep(self.sign * raw);
                }
            }
            return;
        }
        for &raw in x {
            self.sample(self.sign * raw);
        }
    }

    /// The extreme as the checks see it, for a channel of `span` (max - min).
    fn side(&mut self, span: f64) -> ClipSide {
        self.end_run();
        ClipSide {
            level: self.sign * self.level,
            stuck: self.stuck as usize,
            longest_run: self.longest as usize,
            pile_up: self.pile_up(span),
        }
    }

    /// Samples exactly at the extreme when they pile up there: at least `CLIP_MIN_SAMPLES`
    /// and more than in the band just inside it (`CLIP_INSIDE_BAND` of the span, and at least
    /// two gaps to the next value, i.e. two converter steps). A clean signal thins out toward
    /// its extreme; a clipped one collects there, even when each excursion is one sample long.
    fn pile_up(&self, span: f64) -> Option<usize> {
        if self.at < thresholds::CLIP_MIN_SAMPLES as u64 {
            return None;
        }
        let gap = self.level - self.below;
        let width = (thresholds::CLIP_INSIDE_BAND * span).max(2.0 * gap);
        // Exact when nothing inside the band was pruned; otherwise a lower bound (at least
        // PILE_UP_KEEP), which still decides the test unless more samples than that sit at the
        // extreme.
        let inside = self
            .near
            .iter()
            .filter(|&&v| {
                let d = self.level - v;
                d > 0.0 && d <= width
            })
            .count() as u64;
        (self.at > inside).then_some(self.at as usize)
    }
}

/// Counts of samples on a grid of [`MEDIAN_HISTOGRAM_BINS`] equal bins that widens (by
/// powers of two, merging neighbour bins) to hold every sample: the whole channel's counts
/// and the current trend block's, on the same grid.
#[derive(Debug, Clone)]
struct Grid {
    lo: f64,
    width: f64,
    /// The first grid's lower edge and bin width; the grid is always that one widened by
    /// `factor` (a power of two) with its edge moved down by `shift` first-grid bins (a
    /// multiple of `factor`), the smallest such that holds every sample so far. The layout so
    /// depends only on the samples' range, not on how they came in blocks, and every bin
    /// before a widening lies inside one bin after it (counts merge exactly).
    lo0: f64,
    width0: f64,
    factor: f64,
    shift: f64,
    channel: Vec<u64>,
    /// The current block's counts, in [`GRID_WAYS`] interleaved copies (sample i counts into
    /// copy i mod GRID_WAYS: consecutive samples in the same bin do not wait on each other).
    block: Vec<Vec<u64>>,
    block_n: u64,
}

/// Interleaved copies of the block counts.
const GRID_WAYS: usize = 4;
/// 1.5 x 2^52: adding it to a float in [0, 2^51) leaves the float rounded to an integer in the
/// low bits of the mantissa.
const ROUNDING_MAGIC: f64 = 6_755_399_441_055_744.0;

impl Grid {
    fn new(min: f64, max: f64) -> Self {
        let span = max - min;
        let width = if span > 0.0 {
            // A little room so that `max` falls inside the last bin.
            span * (1.0 + 1e-9) / MEDIAN_HISTOGRAM_BINS as f64
        } else {
            (min.abs() * 1e-9).max(f64::MIN_POSITIVE) / MEDIAN_HISTOGRAM_BINS as f64
        };
        Grid {
            lo: min,
            width,
            lo0: min,
            width0: width,
            factor: 1.0,
            shift: 0.0,
            channel: vec![0; MEDIAN_HISTOGRAM_BINS],
            block: vec![vec![0; MEDIAN_HISTOGRAM_BINS]; GRID_WAYS],
            block_n: 0,
        }
    }

    fn hi(&self) -> f64 {
        self.lo + self.width * MEDIAN_HISTOGRAM_BINS as f64
    }

    /// Widens the grid until `[min, max]` fits.
    fn cover(&mut self, min: f64, max: f64) {
        if min >= self.lo && max < self.hi() {
            return;
        }
        let (min, max) = (min.min(self.lo), max.max(self.hi()));
        let bins = MEDIAN_HISTOGRAM_BINS as f64;
        let below = ((self.lo0 - min) / self.width0).max(0.0);
        let mut factor = self.factor;
        let mut shift;
        loop {
            shift = (below / factor).ceil() * factor;
            let hi = self.lo0 + (bins * factor - shift) * self.width0;
            if hi > max || !factor.is_finite() {
                break;
            }
            factor *= 2.0;
        }
        let (old_factor, old_shift) = (self.factor, self.shift);
        for counts in std::iter::once(&mut self.channel).chain(self.block.iter_mut()) {
            let mut merged = vec![0; MEDIAN_HISTOGRAM_BINS];
            for (i, &c) in counts.iter().enumerate() {
                if c > 0 {
                    let j = ((i as f64 * old_factor - old_shift + shift) / factor).floor();
                    merged[(j.max(0.0) as usize).min(MEDIAN_HISTOGRAM_BINS - 1)] += c;
                }
            }
            *counts = merged;
        }
        self.factor = factor;
        self.shift = shift;
        self.lo = self.lo0 - shift * self.width0;
        self.width = self.width0 * factor;
    }

    /// Counts `x` (whose extremes are `min`, `max`) into the current block.
    /// Counts every other sample of `x` (which starts at absolute index `start`): one of each
    /// pair, the same one for all pairs of an aligned run of [`CHUNK`] samples and chosen
    /// pseudo-randomly per run, so that no tone (not even one at exactly fs/2) can line up with
    /// the choice. Half the samples estimate the median to well within the bin width of long
    /// channels, at half the cost of this, the checks' busiest loop.
    fn add(&mut self, x: &[f64], start: u64, min: f64, max: f64) {
        self.cover(min, max);
        let inv = 1.0 / self.width;
        let last = MEDIAN_HISTOGRAM_BINS - 1;
        let lo = self.lo;
        let top = last as f64;
        // floor((v - lo) / width) kept in 0..=last, by rounding t - 1/2 with the 1.5 x 2^52
        // trick (the integer lands in the low mantissa bits): a saturating float-to-int cast
        // costs several times as much, and this loop runs on every sample.
        let bin = |v: f64| {
            let t = ((v - lo) * inv - 0.5).clamp(0.0, top);
            ((t + ROUNDING_MAGIC).to_bits() & 0xffff_ffff) as usize
        };
        let [a, b, c, d] = &mut self.block[..] else {
            return;
        };
        // The bins of a run first (a loop that vectorizes), then the counts.
        let mut bins = [0usize; CHUNK];
        let (mut i, mut at) = (0, start);
        let run = CHUNK as u64;
        while i < x.len() {
            let len = ((run - at % run) as usize).min(x.len() - i);
            let piece = &x[i..i + len];
            // Odd or even samples of this run, from a hash of its number (splitmix64's
            // multiplier; the top bit is well mixed).
            let parity = ((at / run).wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 63) as usize;
            let first = (parity + 2 - (at % 2) as usize) % 2;
            let mut n = 0;
            for (slot, &v) in bins.iter_mut().zip(piece.iter().skip(first).step_by(2)) {
                *slot = bin(v);
                n += 1;
            }
            i += len;
            at += len as u64;
            self.block_n += n as u64;
            let bins = &bins[..n];
            let quads = bins.chunks_exact(GRID_WAYS);
            let rest = quads.remainder();
            for q in quads {
                a[q[0]] += 1;
                b[q[1]] += 1;
                c[q[2]] += 1;
                d[q[3]] += 1;
            }
            for &k in rest {
                a[k] += 1;
            }
        }
    }

    /// The median of `counts` (of `n` samples), interpolated within its bin.
    fn median_of(&self, counts: &[u64], n: u64) -> f64 {
        let target = n as f64 / 2.0;
        let mut below = 0.0;
        for (k, &c) in counts.iter().enumerate() {
            let c = c as f64;
            if c > 0.0 && below + c >= target {
                let within = ((target - below) / c).clamp(0.0, 1.0);
                return self.lo + self.width * (k as f64 + within);
            }
            below += c;
        }
        self.lo
    }

    /// Ends the current block: its median, and its counts moved to the channel's.
    fn end_block(&mut self) -> f64 {
        let mut merged = vec![0u64; MEDIAN_HISTOGRAM_BINS];
        for way in &mut self.block {
            for (m, b) in merged.iter_mut().zip(way.iter_mut()) {
                *m += *b;
                *b = 0;
            }
        }
        let m = self.median_of(&merged, self.block_n);
        for (c, b) in self.channel.iter_mut().zip(&merged) {
            *c += *b;
        }
        self.block_n = 0;
        m
    }
}

/// Weighted least-squares line through points (t, m).
#[derive(Debug, Clone, Default)]
struct LineFit {
    sw: f64,
    swt: f64,
    swm: f64,
    swtt: f64,
    swtm: f64,
}

impl LineFit {
    fn add(&mut self, t: f64, m: f64, w: f64) {
        self.sw += w;
        self.swt += w * t;
        self.swm += w * m;
        self.swtt += w * t * t;
        self.swtm += w * t * m;
    }

    /// (intercept, slope); a flat line through the mean with fewer than two distinct t.
    fn line(&self) -> (f64, f64) {
        if self.sw <= 0.0 {
            return (0.0, 0.0);
        }
        let (tm, mm) = (self.swt / self.sw, self.swm / self.sw);
        let sxx = self.swtt - self.swt * tm;
        let sxy = self.swtm - self.swt * mm;
        let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
        (mm - slope * tm, slope)
    }
}

/// The median of a channel and the medians of its trend blocks: exact while the channel is
/// short (every sample kept), from the [`Grid`] when long.
#[derive(Debug, Clone)]
struct Medians {
    /// Every sample, while there are at most MEDIAN_EXACT_SAMPLES.
    exact: Option<Vec<f64>>,
    grid: Option<Grid>,
    /// Trend block length in histogram mode.
    block_len: u64,
    /// Samples counted so far (histogram mode) and where the current block started.
    n: u64,
    block_start: u64,
    fit: LineFit,
}

/// Median of a slice (copied; the slice is left as it is).
fn exact_median(x: &[f64]) -> f64 {
    let mut v = x.to_vec();
    median_in_place(&mut v).unwrap_or(0.0)
}

impl Medians {
    fn new() -> Self {
        Medians {
            exact: Some(Vec::new()),
            grid: None,
            block_len: 0,
            n: 0,
            block_start: 0,
            fit: LineFit::default(),
        }
    }

    fn add(&mut self, x: &[f64], min: f64, max: f64, expected_len: Option<usize>) {
        let mut x = x;
        if let Some(buf) = &mut self.exact {
            // Exactly the first MEDIAN_EXACT_SAMPLES are kept, whatever the block sizes.
            let room = MEDIAN_EXACT_SAMPLES - buf.len();
            let (kept, rest) = x.split_at(room.min(x.len()));
            buf.extend_from_slice(kept);
            if rest.is_empty() {
                return;
            }
            x = rest;
            // Too long to keep: switch to the histogram, replaying what was kept.
            let buf = std::mem::take(buf);
            self.exact = None;
            let (lo, hi) = min_max(&buf);
            self.grid = Some(Grid::new(lo, hi));
            self.block_len = expected_len
                .map(|n| (n / TREND_BLOCKS) as u64)
                .filter(|&b| b > 0)
                .unwrap_or((MEDIAN_EXACT_SAMPLES / TREND_BLOCKS) as u64);
            self.count(&buf, lo, hi, true);
        }
        self.count(x, min, max, false);
    }

    /// Counts `x` block by block; with `exact_blocks`, blocks held whole in `x` get their
    /// exact median.
    fn count(&mut self, x: &[f64], min: f64, max: f64, exact_blocks: bool) {
        let Some(grid) = &mut self.grid else {
            return;
        };
        let mut pos = 0;
        while pos < x.len() {
            let in_block = self.n - self.block_start;
            let take = ((self.block_len - in_block) as usize).min(x.len() - pos);
            let piece = &x[pos..pos + take];
            // The piece's own range: the grid at a block's end then depends only on the
            // samples up to there.
            let (lo, hi) = if take == x.len() {
                (min, max)
            } else {
                min_max(piece)
            };
            grid.add(piece, self.n, lo, hi);
            pos += take;
            self.n += take as u64;
            if self.n - self.block_start == self.block_len {
                let binned = grid.end_block();
                let m = if exact_blocks && in_block == 0 {
                    exact_median(piece)
                } else {
                    binned
                };
                let t = 0.5 * (self.block_start + self.n - 1) as f64;
                self.fit.add(t, m, self.block_len as f64);
                self.block_start = self.n;
            }
        }
    }

    /// The channel's median and the trend line `(intercept, slope)` through the block medians.
    fn finish(&mut self) -> (f64, (f64, f64)) {
        if let Some(buf) = &self.exact {
            let n = buf.len();
            let block = n / TREND_BLOCKS;
            let mut fit = LineFit::default();
            if block > 0 {
                for b in 0..TREND_BLOCKS {
                    let start = b * block;
                    let end = if b + 1 == TREND_BLOCKS {
                        n
                    } else {
                        start + block
                    };
                    let m = exact_median(buf.get(start..end).unwrap_or(&[]));
                    fit.add(0.5 * (start + end - 1) as f64, m, (end - start) as f64);
                }
            }
            return (exact_median(buf), fit.line());
        }
        let Some(grid) = &mut self.grid else {
            return (0.0, (0.0, 0.0));
        };
        if grid.block_n > 0 {
            let w = grid.block_n as f64;
            let m = grid.end_block();
            self.fit
                .add(0.5 * (self.block_start + self.n - 1) as f64, m, w);
        }
        let counted = grid.channel.iter().sum();
        let median = grid.median_of(&grid.channel, counted);
        (median, self.fit.line())
    }
}

/// Sums of one block, shifted by a reference value `r` (the channel's first sample) so that a
/// large offset does not cost precision: sum of `x - r`, of its square, and of `j (x - r)`
/// with `j` the index within the block. Independent lanes let the compiler vectorize it.
fn block_sums(x: &[f64], r: f64) -> (f64, f64, f64) {
    let mut s1 = [0.0; LANES];
    let mut s2 = [0.0; LANES];
    let mut sj = [0.0; LANES];
    let mut j = [0.0; LANES];
    for (l, v) in j.iter_mut().enumerate() {
        *v = l as f64;
    }
    let chunks = x.chunks_exact(LANES);
    let rest = chunks.remainder();
    for c in chunks {
        for l in 0..LANES {
            let d = c[l] - r;
            s1[l] += d;
            s2[l] += d * d;
            sj[l] += j[l] * d;
            j[l] += LANES as f64;
        }
    }
    let base = (x.len() - rest.len()) as f64;
    let (mut a, mut b, mut c) = (
        s1.iter().sum::<f64>(),
        s2.iter().sum::<f64>(),
        sj.iter().sum::<f64>(),
    );
    for (k, &v) in rest.iter().enumerate() {
        let d = v - r;
        a += d;
        b += d * d;
        c += (base + k as f64) * d;
    }
    (a, b, c)
}

/// Smallest and largest value of a chunk.
fn min_max(x: &[f64]) -> (f64, f64) {
    let mut lo = [f64::INFINITY; LANES];
    let mut hi = [f64::NEG_INFINITY; LANES];
    let chunks = x.chunks_exact(LANES);
    let rest = chunks.remainder();
    for c in chunks {
        for l in 0..LANES {
            lo[l] = if c[l] < lo[l] { c[l] } else { lo[l] };
            hi[l] = if c[l] > hi[l] { c[l] } else { hi[l] };
        }
    }
    let mut a = lo.iter().copied().fold(f64::INFINITY, f64::min);
    let mut b = hi.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    for &v in rest {
        a = a.min(v);
        b = b.max(v);
    }
    (a, b)
}

/// Running statistics of one channel.
#[derive(Debug, Clone)]
struct ChannelState {
    name: String,
    /// Index of the channel in the pushed blocks.
    index: usize,
    n: u64,
    min: f64,
    max: f64,
    /// Reference value the sums are shifted by (the first sample).
    reference: f64,
    /// Mean of `x - reference` and of the sample index; co-moments (Chan et al. merging).
    mean_x: f64,
    mean_t: f64,
    m2_x: f64,
    m2_t: f64,
    c_tx: f64,
    high: Extreme,
    low: Extreme,
    over_range: u64,
    medians: Medians,
    /// The encoding's digital full scale (integer WAV), when the reader knows it.
    full_scale: Option<(f64, f64)>,
}

impl ChannelState {
    fn new(name: String, index: usize) -> Self {
        ChannelState {
            full_scale: None,
            name,
            index,
            n: 0,
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
            reference: 0.0,
            mean_x: 0.0,
            mean_t: 0.0,
            m2_x: 0.0,
            m2_t: 0.0,
            c_tx: 0.0,
            high: Extreme::new(1.0),
            low: Extreme::new(-1.0),
            over_range: 0,
            medians: Medians::new(),
        }
    }

    /// Adds a block; `Err(i)` when sample `i` of it is not a finite number (the state is then
    /// not to be used any more).
    fn push(
        &mut self,
        x: &[f64],
        range_limit: Option<f64>,
        expected_len: Option<usize>,
    ) -> Result<(), usize> {
        let Some(&first) = x.first() else {
            return Ok(());
        };
        if self.n == 0 {
            self.reference = first;
        }
        let (s1, s2, sj) = block_sums(x, self.reference);
        // A NaN or infinity makes the sum of squares non-finite (so can an overflow: then the
        // scan finds nothing and the block counts).
        if !s2.is_finite()
            && let Some(i) = x.iter().position(|v| !v.is_finite())
        {
            return Err(i);
        }
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for c in x.chunks(CHUNK) {
            let (a, b) = min_max(c);
            lo = lo.min(a);
            hi = hi.max(b);
            self.high.chunk(c, b);
            self.low.chunk(c, -a);
            if let Some(limit) = range_limit
                && (b >= limit || -a >= limit)
            {
                self.over_range += c.iter().filter(|v| v.abs() >= limit).count() as u64;
            }
        }
        // Moments of the block, merged into the running ones (Chan et al.).
        let len = x.len() as f64;
        let mean_b = s1 / len;
        let m2_b = (s2 - s1 * mean_b).max(0.0);
        let tj = 0.5 * (len - 1.0);
        let c_b = sj - tj * s1;
        let m2t_b = len * (len * len - 1.0) / 12.0;
        let t_b = self.n as f64 + tj;
        let n_a = self.n as f64;
        let n = n_a + len;
        let (dx, dt) = (mean_b - self.mean_x, t_b - self.mean_t);
        let w = n_a * len / n;
        self.m2_x += m2_b + dx * dx * w;
        self.m2_t += m2t_b + dt * dt * w;
        self.c_tx += c_b + dx * dt * w;
        self.mean_x += dx * len / n;
        self.mean_t += dt * len / n;
        self.min = self.min.min(lo);
        self.max = self.max.max(hi);
        self.medians.add(x, lo, hi, expected_len);
        self.n += x.len() as u64;
        Ok(())
    }

    fn summary(&mut self) -> ChannelStats {
        let n = self.n;
        if n == 0 {
            return ChannelStats::empty();
        }
        let nf = n as f64;
        let span = self.max - self.min;
        let (median, (a, b)) = self.medians.finish();
        let mean = self.reference + self.mean_x;
        // Mean square about the line a + b t, from the moments: the spread about the means
        // plus the line's miss of the centroid.
        let miss = mean - a - b * self.mean_t;
        let resid_var =
            ((self.m2_x - 2.0 * b * self.c_tx + b * b * self.m2_t) / nf + miss * miss).max(0.0);
        ChannelStats {
            n: n as usize,
            min: self.min,
            max: self.max,
            mean,
            std: (self.m2_x / nf).sqrt(),
            median,
            slope: b,
            resid_std: resid_var.sqrt(),
            high: self.high.side(span),
            low: self.low.side(span),
            over_range: self.over_range as usize,
            full_scale: self.full_scale,
        }
    }
}

/// How the check spectrum is being computed.
enum Spectrum {
    /// The record is too short (as announced) for spectral checks.
    Off,
    /// The length is not known yet: blocks are kept until it is long enough to fix nperseg
    /// ([`CheckSpectra::settled_len`]: twice the longest fine segment).
    Pending(Vec<Vec<f64>>),
    Running(Box<CheckSpectra>),
}

/// The sampling checks of one record, fed block by block.
///
/// ```
/// use modalkit::sampling::{CheckConfig, CheckStream, Status, check_recording};
/// use modalkit::{Channel, Recording, Source};
/// let fs = 1000.0;
/// let x: Vec<f64> = (0..8000).map(|n| (2.0 * std::f64::consts::PI * 5.0 * n as f64 / fs).sin()).collect();
/// let mut stream = CheckStream::new(fs, &["acc"], &CheckConfig::default(), Some(x.len())).unwrap();
/// for block in x.chunks(1000) {
///     stream.push(&[block]).unwrap();
/// }
/// let report = stream.finish(&[]).unwrap();
/// assert_eq!(report.status, Status::Ok, "{:?}", report.findings);
/// // The same as checking the whole recording at once (to rounding: sums are merged per block).
/// let rec = Recording::new(fs, vec![Channel::new("acc", "g", x)], Source::default()).unwrap();
/// let whole = check_recording(&rec, &CheckConfig::default(), &[]).unwrap();
/// assert_eq!(whole.findings, report.findings);
/// assert_eq!(whole.settings, report.settings);
/// let (a, b) = (whole.measures[0].trend_ratio.unwrap(), report.measures[0].trend_ratio.unwrap());
/// assert!((a - b).abs() < 1e-12);
/// ```
pub struct CheckStream {
    fs: f64,
    cfg: CheckConfig,
    channel_count: usize,
    channels: Vec<ChannelState>,
    expected_len: Option<usize>,
    samples: u64,
    spectrum: Spectrum,
    range_limit: Option<f64>,
}

impl CheckStream {
    /// A checker for a record at `fs` with these channel names (every channel of the blocks
    /// that will be pushed; `cfg.channels` chooses which are checked). `expected_len` is the
    /// record's length in samples when known (a WAV header, a recording in memory): it fixes the
    /// check spectrum's segment length up front. Without it, blocks are held until the record
    /// is long enough to fix it (twice the longest fine segment, about
    /// 2 fs / `SPECTRAL_TARGET_DF_HZ` samples), or until the end.
    pub fn new<S: AsRef<str>>(
        fs: f64,
        names: &[S],
        cfg: &CheckConfig,
        expected_len: Option<usize>,
    ) -> Result<Self, SamplingError> {
        if !(fs.is_finite() && fs > 0.0) {
            return Err(SamplingError::BadSampleRate(fs));
        }
        if let Some(f) = cfg.max_freq_hz
            && !(f.is_finite() && f > 0.0)
        {
            return Err(SamplingError::BadMaxFreq(f));
        }
        if let Some(r) = cfg.sensor_range
            && !(r.is_finite() && r > 0.0)
        {
            return Err(SamplingError::BadSensorRange(r));
        }
        let count = names.len();
        let indices: Vec<usize> = match &cfg.channels {
            Some(list) => {
                if let Some(&index) = list.iter().find(|&&i| i >= count) {
                    return Err(SamplingError::BadChannel { index, count });
                }
                list.clone()
            }
            None => (0..count).collect(),
        };
        let channels = indices
            .iter()
            .map(|&i| ChannelState::new(names[i].as_ref().to_string(), i))
            .collect();
        let mut s = CheckStream {
            fs,
            cfg: cfg.clone(),
            channel_count: count,
            channels,
            expected_len,
            samples: 0,
            spectrum: Spectrum::Pending(vec![Vec::new(); indices.len()]),
            range_limit: cfg.sensor_range.map(|r| SENSOR_RANGE_CLIP_FRACTION * r),
        };
        if let Some(n) = expected_len {
            s.start_spectrum(n)?;
        }
        Ok(s)
    }

    /// A checker for a stream opened with [`crate::io::open`]: its channel names, sample rate
    /// and (WAV) length.
    ///
    /// ```
    /// use modalkit::io::{self, ReadOptions};
    /// use modalkit::sampling::{CheckConfig, CheckStream};
    /// let dir = tempfile::tempdir().unwrap();
    /// let path = dir.path().join("x.csv");
    /// std::fs::write(&path, "t,a[g]\n0,1\n0.5,1\n1,1\n").unwrap();
    /// let mut src = io::open(&path, &ReadOptions::default()).unwrap();
    /// let mut checks = CheckStream::for_stream(src.info(), &CheckConfig::default()).unwrap();
    /// let mut block = vec![Vec::new(); src.info().channels.len()];
    /// while src.read_block(&mut block, io::DEFAULT_BLOCK_FRAMES).unwrap() > 0 {
    ///     checks.push(&block).unwrap();
    /// }
    /// let report = checks.finish(&src.warnings()).unwrap();
    /// assert!(report.with_code("dead-channel").next().is_some());
    /// ```
    pub fn for_stream(info: &StreamInfo, cfg: &CheckConfig) -> Result<Self, SamplingError> {
        let names: Vec<&str> = info.channels.iter().map(|c| c.name.as_str()).collect();
        let len = info.frames_hint.and_then(|n| usize::try_from(n).ok());
        let mut s = CheckStream::new(info.sample_rate_hz, &names, cfg, len)?;
        // Where the encoding's full scale is known, clipping is judged against it.
        for ch in &mut s.channels {
            ch.full_scale = info.channels.get(ch.index).and_then(|c| c.full_scale);
        }
        Ok(s)
    }

    /// Samples per channel pushed so far.
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// Starts the check spectra for a record of `n` samples, with the blocks held so far.
    fn start_spectrum(&mut self, n: usize) -> Result<(), SamplingError> {
        let pending = std::mem::replace(&mut self.spectrum, Spectrum::Off);
        let Some(mut spectra) = CheckSpectra::new(self.fs, self.channels.len(), n)? else {
            return Ok(());
        };
        if let Spectrum::Pending(held) = pending
            && held.first().is_some_and(|h| !h.is_empty())
        {
            spectra.push(&held)?;
        }
        self.spectrum = Spectrum::Running(Box::new(spectra));
        Ok(())
    }

    /// Pushes one block: a slice per channel of the stream (all channels, equally long).
    pub fn push<S: AsRef<[f64]>>(&mut self, block: &[S]) -> Result<(), SamplingError> {
        if block.len() != self.channel_count {
            return Err(SamplingError::BlockShape(format!(
                "{} channels in the block, {} expected",
                block.len(),
                self.channel_count
            )));
        }
        let len = block.first().map_or(0, |b| b.as_ref().len());
        for (c, b) in block.iter().enumerate() {
            let b = b.as_ref();
            if b.len() != len {
                return Err(SamplingError::BlockShape(format!(
                    "channel {} has {} samples in the block, channel 1 has {len}",
                    c + 1,
                    b.len()
                )));
            }
        }
        if len == 0 {
            return Ok(());
        }
        for ch in &mut self.channels {
            ch.push(
                block[ch.index].as_ref(),
                self.range_limit,
                self.expected_len,
            )
            .map_err(|i| SamplingError::NotFinite {
                channel: ch.name.clone(),
                index: self.samples + i as u64,
            })?;
        }
        self.samples += len as u64;
        match &mut self.spectrum {
            Spectrum::Off => {}
            Spectrum::Running(a) => {
                let blocks: Vec<&[f64]> = self
                    .channels
                    .iter()
                    .map(|c| block[c.index].as_ref())
                    .collect();
                a.push(&blocks)?;
            }
            Spectrum::Pending(held) => {
                for (h, c) in held.iter_mut().zip(&self.channels) {
                    h.extend_from_slice(block[c.index].as_ref());
                }
                // Long enough that the segment length cannot change any more.
                let enough = CheckSpectra::settled_len(self.fs);
                if held.first().map_or(0, Vec::len) >= enough {
                    let n = self.samples as usize;
                    self.start_spectrum(n)?;
                }
            }
        }
        Ok(())
    }

    /// The findings, once every block is in. `reader_warnings` are the reader's warnings (its
    /// non-uniform-sampling ones become findings).
    pub fn finish(mut self, reader_warnings: &[Warning]) -> Result<CheckReport, SamplingError> {
        if matches!(self.spectrum, Spectrum::Pending(_)) {
            let n = self.samples as usize;
            self.start_spectrum(n)?;
        }
        let fs = self.fs;
        let cfg = &self.cfg;
        let mut findings = Vec::new();
        if let Some(f_max) = cfg.max_freq_hz {
            findings.extend(check_band(f_max, fs, cfg.time_domain));
        }
        findings.extend(check_reader(reader_warnings));
        let finished = match std::mem::replace(&mut self.spectrum, Spectrum::Off) {
            Spectrum::Running(a) => a.finish()?,
            _ => None,
        };
        let (spectra, spectrum_used) = match finished {
            Some((spectra, settings)) => (spectra, Some(settings)),
            None => (Vec::new(), None),
        };
        let mut measures = Vec::with_capacity(self.channels.len());
        for (k, ch) in self.channels.iter_mut().enumerate() {
            let summary = ch.summary();
            let mut m = ChannelMeasures {
                channel: ch.name.clone(),
                ..ChannelMeasures::default()
            };
            findings.extend(channel_findings(
                &ch.name,
                &summary,
                spectra.get(k),
                fs,
                cfg.sensor_range,
                &mut m,
            ));
            measures.push(m);
        }
        let status = match findings.iter().map(|f| f.severity).max() {
            Some(Severity::Error) => Status::Error,
            Some(Severity::Warning) => Status::Warning,
            _ => Status::Ok,
        };
        Ok(CheckReport {
            sample_rate_hz: fs,
            nyquist_hz: fs / 2.0,
            status,
            findings,
            channels: self.channels.iter().map(|c| c.name.clone()).collect(),
            measures,
            settings: AppliedCheckSettings {
                max_freq_hz: cfg.max_freq_hz,
                sensor_range: cfg.sensor_range,
                time_domain: cfg.time_domain,
                spectrum: spectrum_used,
                thresholds: thresholds::Thresholds::used(),
            },
        })
    }
}

/// Runs every check on `rec` (the channels in `cfg.channels`, or all). `reader_warnings` are
/// the warnings `io::read` returned; the non-uniform-sampling ones become findings.
///
/// ```
/// use modalkit::sampling::{check_recording, CheckConfig, Status};
/// use modalkit::{Channel, Recording, Source};
/// // 120 Hz at 200 S/s, analysed up to 150 Hz: fs is too low.
/// let x: Vec<f64> = (0..2000).map(|n| (2.0 * std::f64::consts::PI * 120.0 * n as f64 / 200.0).sin()).collect();
/// let rec = Recording::new(200.0, vec![Channel::new("acc", "g", x)], Source::default()).unwrap();
/// let cfg = CheckConfig { max_freq_hz: Some(150.0), ..CheckConfig::default() };
/// let report = check_recording(&rec, &cfg, &[]).unwrap();
/// assert_eq!(report.status, Status::Error);
/// assert!(report.with_code("fs-too-low").next().is_some());
/// ```
pub fn check_recording(
    rec: &Recording,
    cfg: &CheckConfig,
    reader_warnings: &[Warning],
) -> Result<CheckReport, SamplingError> {
    let names: Vec<&str> = rec.channels.iter().map(|c| c.name.as_str()).collect();
    let mut stream = CheckStream::new(rec.sample_rate_hz, &names, cfg, Some(rec.len()))?;
    let n = rec.len();
    let mut start = 0;
    while start < n {
        let end = (start + DEFAULT_BLOCK_FRAMES).min(n);
        let block: Vec<&[f64]> = rec
            .channels
            .iter()
            .map(|c| c.samples.get(start..end).unwrap_or(&[]))
            .collect();
        stream.push(&block)?;
        start = end;
    }
    stream.finish(reader_warnings)
}

#[cfg(test)]
mod tests {
    use super::super::spectra::wanted_nperseg;
    use super::*;

    #[test]
    fn state_stays_bounded_on_a_long_stream() {
        let fs = 1000.0;
        let mut s = CheckStream::new(fs, &["x"], &CheckConfig::default(), None).unwrap();
        // A growing oscillation: every block brings new extremes and new values near them.
        let block: Vec<f64> = (0..10_000).map(|i| (0.37 * i as f64).sin()).collect();
        for k in 0..40 {
            let scaled: Vec<f64> = block.iter().map(|v| v * (1.0 + k as f64)).collect();
            s.push(&[scaled]).unwrap();
        }
        let ch = &s.channels[0];
        assert!(ch.medians.exact.is_none());
        assert!(ch.high.near.len() < 2 * PILE_UP_KEEP);
        assert!(ch.low.near.len() < 2 * PILE_UP_KEEP);
        assert!(matches!(s.spectrum, Spectrum::Running(_)));
        let report = s.finish(&[]).unwrap();
        assert_eq!(
            report.settings.spectrum.unwrap().nperseg,
            wanted_nperseg(fs)
        );
    }

    #[test]
    fn extremes_count_runs_and_pile_ups_like_a_full_scan() {
        // Flat tops at +1 (runs of 4) and single samples at -1 piling up (one sample just
        // inside, within 1% of the span).
        let mut x = vec![-0.995];
        for k in 0..50 {
            x.extend_from_slice(&[0.0, 0.5, 1.0, 1.0, 1.0, 1.0, 0.5, 0.0, -0.3]);
            if k % 5 == 0 {
                x.push(-1.0);
            }
        }
        let mut hi = Extreme::new(1.0);
        let mut lo = Extreme::new(-1.0);
        for c in x.chunks(CHUNK) {
            let (a, b) = min_max(c);
            hi.chunk(c, b);
            lo.chunk(c, -a);
        }
        let top = hi.side(2.0);
        assert_eq!((top.level, top.stuck, top.longest_run), (1.0, 200, 4));
        let bottom = lo.side(2.0);
        assert_eq!(
            (bottom.level, bottom.stuck, bottom.longest_run),
            (-1.0, 0, 1)
        );
        assert_eq!(bottom.pile_up, Some(10));
    }

    #[test]
    fn the_grid_widens_without_losing_counts() {
        let mut g = Grid::new(0.0, 1.0);
        // Pairs of equal values: whichever of each pair is counted, the counts are the same.
        g.add(&[0.1, 0.1, 0.2, 0.2, 0.9, 0.9], 0, 0.1, 0.9);
        g.add(&[-5.0, -5.0, 40.0, 40.0], 6, -5.0, 40.0);
        assert!(g.lo <= -5.0 && g.hi() > 40.0);
        assert_eq!(g.block.iter().flatten().sum::<u64>(), 5);
        assert_eq!(g.block_n, 5);
        let m = g.end_block();
        assert!((m - 0.2).abs() <= 2.0 * g.width, "{m}");
    }
}
