//! Narrow spectral lines in a PSD: a peak well above the local background and no wider than a
//! window main lobe. Used by the mains-hum and near-Nyquist checks.

use super::thresholds::{
    LINE_BACKGROUND_BINS, LINE_GUARD_BINS, LINE_MAX_WIDTH_BINS, LINE_POWER_HALF_WIDTH_BINS,
    LINE_PROMINENCE,
};

/// One peak of a PSD, measured.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Line {
    pub index: usize,
    /// Interpolated between bins.
    pub frequency_hz: f64,
    /// Peak over the median of the neighbouring bins (outside the guard bins).
    pub prominence: f64,
    /// Contiguous bins at or above half the peak.
    pub width_bins: usize,
    /// Power above the background in the main lobe, in signal units squared.
    pub power: f64,
}

impl Line {
    /// Prominent and narrow enough to be a line rather than a resonance or noise.
    pub fn is_line(&self) -> bool {
        self.prominence >= LINE_PROMINENCE && self.width_bins <= LINE_MAX_WIDTH_BINS
    }
}

/// Median of `p` over the bins `LINE_GUARD_BINS + 1 ..= LINE_GUARD_BINS + LINE_BACKGROUND_BINS`
/// away from `k` on either side (bin 0, DC, is left out).
fn background(p: &[f64], k: usize) -> Option<f64> {
    let mut v = Vec::with_capacity(2 * LINE_BACKGROUND_BINS);
    for d in (LINE_GUARD_BINS + 1)..=(LINE_GUARD_BINS + LINE_BACKGROUND_BINS) {
        if k >= d && k - d >= 1 {
            v.push(p[k - d]);
        }
        if let Some(x) = p.get(k + d) {
            v.push(*x);
        }
    }
    crate::stats::median_in_place(&mut v)
}

/// Measures the peak at bin `k` (which must be inside `p`).
pub(crate) fn measure(p: &[f64], df: f64, k: usize) -> Option<Line> {
    let peak = *p.get(k)?;
    let bg = background(p, k)?;
    let mut width = 1;
    let mut j = k;
    while j > 1 && p[j - 1] >= 0.5 * peak {
        width += 1;
        j -= 1;
    }
    let mut j = k;
    while j + 1 < p.len() && p[j + 1] >= 0.5 * peak {
        width += 1;
        j += 1;
    }
    let lo = k.saturating_sub(LINE_POWER_HALF_WIDTH_BINS).max(1);
    let hi = (k + LINE_POWER_HALF_WIDTH_BINS).min(p.len() - 1);
    let power = p[lo..=hi].iter().map(|x| (x - bg).max(0.0)).sum::<f64>() * df;
    // Peak position between bins: a parabola through the log of the three bins around it
    // (exact for a Gaussian lobe; within a few hundredths of a bin for a Hann main lobe).
    let mut offset = 0.0;
    if k >= 1 && k + 1 < p.len() && p[k - 1] > 0.0 && peak > 0.0 && p[k + 1] > 0.0 {
        let (a, b, c) = (p[k - 1].ln(), peak.ln(), p[k + 1].ln());
        let curvature = a - 2.0 * b + c;
        if curvature < 0.0 {
            offset = (0.5 * (a - c) / curvature).clamp(-0.5, 0.5);
        }
    }
    let prominence = if bg > 0.0 {
        peak / bg
    } else if peak > 0.0 {
        f64::INFINITY
    } else {
        0.0
    };
    Some(Line {
        index: k,
        frequency_hz: (k as f64 + offset) * df,
        prominence,
        width_bins: width,
        power,
    })
}

/// Index of the largest bin in `lo..=hi` (clamped to `p`), if any.
pub(crate) fn strongest(p: &[f64], lo: usize, hi: usize) -> Option<usize> {
    let hi = hi.min(p.len().checked_sub(1)?);
    (lo..=hi).max_by(|&a, &b| p[a].total_cmp(&p[b]))
}

/// Bins in `lo..=hi` that are at least as large as both neighbours (an end bin counts when it
/// is at least as large as its one neighbour).
pub(crate) fn local_maxima(p: &[f64], lo: usize, hi: usize) -> Vec<usize> {
    let Some(last) = p.len().checked_sub(1) else {
        return Vec::new();
    };
    let hi = hi.min(last);
    (lo.max(1)..=hi)
        .filter(|&k| p[k] >= p[k - 1] && (k == last || p[k] > p[k + 1]))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bin_centred_tone_is_a_line_and_a_broad_hump_is_not() {
        let mut p = vec![1.0; 200];
        // Hann main lobe of a tone on bin 50: 1/4, 1, 1/4 relative.
        p[49] += 25.0;
        p[50] += 100.0;
        p[51] += 25.0;
        let line = measure(&p, 0.5, 50).unwrap();
        assert!(line.is_line(), "{line:?}");
        assert_eq!(line.width_bins, 1);
        assert!((line.power - 150.0 * 0.5).abs() < 1e-9);
        // A resonance 12 bins wide at half power.
        for (k, x) in p.iter_mut().enumerate() {
            let d = (k as f64 - 120.0) / 6.0;
            *x += 100.0 / (1.0 + d * d);
        }
        let hump = measure(&p, 0.5, 120).unwrap();
        assert!(!hump.is_line(), "{hump:?}");
    }

    #[test]
    fn maxima_include_the_last_bin() {
        let p = [0.0, 1.0, 3.0, 2.0, 4.0];
        assert_eq!(local_maxima(&p, 0, 10), vec![2, 4]);
        assert_eq!(strongest(&p, 1, 3), Some(2));
        assert_eq!(strongest(&[], 0, 3), None);
    }
}
