//! The spectrum of a decay record, the modes seen in it, and peak detection that survives
//! noise: one peak per half cycle, alternating positive and negative, each refined by a local
//! least-squares sinusoid fit.

use crate::prep::{Detrend, WindowKind};
use crate::spectral::{Scaling, WelchConfig, welch};

use super::DampingError;
use super::half_power::parabolic_peak;

/// Longest single FFT segment for the mode spectrum; longer records are Welch-averaged.
/// (2^20 samples: 8 MB of f64, seconds of CPU at most.)
const MAX_SPECTRUM_SEGMENT: usize = 1 << 20;
/// Zero padding factor of the mode spectrum, so peak frequencies interpolate well.
const SPECTRUM_PADDING: usize = 4;
/// A mode is a local maximum over +-this many resolution cells (1 / segment duration). A
/// truncated decay's rectangular-window sidelobes are 1 cell apart and fall away from the main
/// lobe, so none of them is the largest within 3 cells.
const MODE_NEIGHBOURHOOD_CELLS: f64 = 3.0;
/// A mode stands at least this far (dB, power) above the median level of the spectrum.
pub const MODE_MIN_ABOVE_FLOOR_DB: f64 = 20.0;
/// A mode rises at least this far (dB) above the higher of the two valleys that separate it
/// from higher parts of the spectrum (its topographic prominence): a noise bump on the flank
/// of a strong mode does not. Two modes 1 Hz apart at zeta = 0.02 near 10 Hz still have about
/// 11 dB between them.
pub const MODE_MIN_PROMINENCE_DB: f64 = 10.0;
/// Modes more than this far (dB) below the strongest are not listed.
pub const MODE_DYNAMIC_RANGE_DB: f64 = 40.0;
/// Frequencies below this many resolution cells are the record's trend, not a mode.
const MODE_MIN_CELLS: f64 = 3.0;

/// The power spectrum of a decay record used to find its modes.
#[derive(Debug, Clone, PartialEq)]
pub struct DecaySpectrum {
    /// Frequency lines, Hz.
    pub frequency_hz: Vec<f64>,
    /// Power spectrum (scaling `spectrum`, unit^2), linear trend removed.
    pub values: Vec<f64>,
    /// True resolution 1 / (segment duration), Hz (the lines are closer: zero padding).
    pub resolution_hz: f64,
    /// Median level (a floor for the mode search).
    pub median_level: f64,
    /// Rectangular window on one segment (the decay is not tapered away), or Hann with
    /// averaging for very long records.
    pub window: &'static str,
}

/// One mode seen in the spectrum.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, schemars::JsonSchema)]
pub struct SpectralMode {
    /// Peak frequency interpolated between lines, Hz.
    pub frequency_hz: f64,
    /// Level relative to the strongest mode, dB (0 for the strongest).
    pub level_db: f64,
    /// Level above the spectrum's median, dB.
    pub above_floor_db: f64,
}

/// Power spectrum of `x` for finding modes: one rectangular-window segment over the whole
/// record (zero-padded x4, linear trend removed), or Hann-windowed Welch averaging when the
/// record is longer than 2^20 samples.
pub fn decay_spectrum(x: &[f64], fs: f64) -> Result<DecaySpectrum, DampingError> {
    spectrum(x, fs, false)
}

/// [`decay_spectrum`] with the last half of the record tapered to zero (a half cosine) after
/// the linear trend is removed: a decay starts abruptly but should not end abruptly, and a
/// record cut off before the decay died out would otherwise add rectangular-window sidelobes
/// that look like weak modes.
pub fn mode_search_spectrum(x: &[f64], fs: f64) -> Result<DecaySpectrum, DampingError> {
    spectrum(x, fs, true)
}

fn spectrum(x: &[f64], fs: f64, end_taper: bool) -> Result<DecaySpectrum, DampingError> {
    let n = x.len();
    let tapered: Vec<f64>;
    let x = if end_taper && n <= MAX_SPECTRUM_SEGMENT {
        let mut y = crate::prep::detrend(x, Detrend::Linear);
        let start = n / 2;
        let len = (n - start).max(1) as f64;
        for (i, v) in y.iter_mut().enumerate().skip(start) {
            let u = (i - start) as f64 / len;
            *v *= 0.5 * (1.0 + (std::f64::consts::PI * u).cos());
        }
        tapered = y;
        &tapered[..]
    } else {
        x
    };
    let (nperseg, window, name) = if n <= MAX_SPECTRUM_SEGMENT {
        (n, WindowKind::Rect, "rect, one segment")
    } else {
        (
            MAX_SPECTRUM_SEGMENT,
            WindowKind::Hann,
            "hann, welch-averaged",
        )
    };
    let mut cfg = WelchConfig::new(nperseg);
    cfg.window = window;
    cfg.detrend = Detrend::Linear;
    cfg.scaling = Scaling::Spectrum;
    cfg.nfft = Some(nperseg.next_power_of_two() * SPECTRUM_PADDING);
    if end_taper && n <= MAX_SPECTRUM_SEGMENT {
        cfg.detrend = Detrend::None;
    }
    let psd = welch(x, fs, &cfg).map_err(|e| DampingError::BadInput(e.to_string()))?;
    let mut sorted = psd.values.clone();
    let mid = sorted.len() / 2;
    let median_level = if sorted.is_empty() {
        0.0
    } else {
        *sorted.select_nth_unstable_by(mid, f64::total_cmp).1
    };
    Ok(DecaySpectrum {
        frequency_hz: psd.frequency_hz,
        values: psd.values,
        resolution_hz: fs / nperseg as f64,
        median_level,
        window: name,
    })
}

/// Ratio of v[k] to the higher of its two key valleys: on each side, the lowest value before
/// the spectrum rises above v[k] again (or ends).
fn prominence(v: &[f64], k: usize) -> f64 {
    let side_min = |range: &mut dyn Iterator<Item = usize>| -> f64 {
        let mut m = v[k];
        for j in range {
            if v[j] > v[k] {
                break;
            }
            m = m.min(v[j]);
        }
        m
    };
    let left = side_min(&mut (0..k).rev());
    let right = side_min(&mut (k + 1..v.len()));
    let saddle = left.max(right).max(f64::MIN_POSITIVE);
    v[k] / saddle
}

/// Interpolated frequency and level of the local maximum at line `k`.
fn interpolated(spec: &DecaySpectrum, k: usize) -> (f64, f64) {
    let v = &spec.values;
    if k == 0 || k + 1 >= v.len() {
        return (spec.frequency_hz[k], v[k]);
    }
    let (p, level) = parabolic_peak(v[k - 1], v[k], v[k + 1]);
    let df = spec.frequency_hz[1] - spec.frequency_hz[0];
    (spec.frequency_hz[k] + p * df, level)
}

/// The modes seen in a decay spectrum, in order of frequency. The dominant one is the highest
/// line above the lowest 3 resolution cells, provided it is a local maximum over +-3 cells
/// (otherwise the record does not oscillate and the list is empty). Further modes are local
/// maxima over +-3 cells, at least 20 dB above the median level, with a prominence of at least
/// 10 dB, and within 40 dB of the dominant one.
///
/// ```
/// use modalkit::damping::peaks::{mode_search_spectrum, modes_in_spectrum};
/// let fs = 1000.0;
/// let x: Vec<f64> = (0..4000)
///     .map(|i| {
///         let t = i as f64 / fs;
///         let w = 2.0 * std::f64::consts::PI;
///         (-0.5 * t).exp() * (w * 20.0 * t).sin() + 0.3 * (-1.0 * t).exp() * (w * 75.0 * t).sin()
///     })
///     .collect();
/// let modes = modes_in_spectrum(&mode_search_spectrum(&x, fs).unwrap());
/// assert_eq!(modes.len(), 2);
/// assert!((modes[0].frequency_hz - 20.0).abs() < 0.05 && modes[0].level_db == 0.0);
/// assert!((modes[1].frequency_hz - 75.0).abs() < 0.05);
/// ```
pub fn modes_in_spectrum(spec: &DecaySpectrum) -> Vec<SpectralMode> {
    let v = &spec.values;
    if v.len() < 3 {
        return Vec::new();
    }
    let df = spec.frequency_hz[1] - spec.frequency_hz[0];
    let half_width = ((MODE_NEIGHBOURHOOD_CELLS * spec.resolution_hz / df).ceil() as usize).max(1);
    let first = ((MODE_MIN_CELLS * spec.resolution_hz / df).ceil() as usize).max(1);
    if first + 1 >= v.len() {
        return Vec::new();
    }
    let is_local_max = |k: usize| {
        let lo = k.saturating_sub(half_width);
        let hi = (k + half_width).min(v.len() - 1);
        // Strict maximum over the neighbourhood (ties go to the first line).
        (lo..=hi).all(|j| j == k || v[j] < v[k] || (v[j] == v[k] && j > k))
    };
    // The dominant mode: the highest line above the trend region, if it is a local maximum
    // (a non-oscillating decay's spectrum falls from DC, so its highest line is the first).
    let Some(dominant) = (first..v.len() - 1).max_by(|&a, &b| v[a].total_cmp(&v[b])) else {
        return Vec::new();
    };
    if !is_local_max(dominant) || v[dominant] <= 0.0 {
        return Vec::new();
    }
    let strongest = interpolated(spec, dominant).1;
    let floor = spec.median_level.max(f64::MIN_POSITIVE);
    let min_level = (floor * 10f64.powf(MODE_MIN_ABOVE_FLOOR_DB / 10.0))
        .max(strongest * 10f64.powf(-MODE_DYNAMIC_RANGE_DB / 10.0));
    let min_prominence = 10f64.powf(MODE_MIN_PROMINENCE_DB / 10.0);
    let mut found: Vec<(f64, f64)> = Vec::new();
    for k in first..v.len() - 1 {
        let accept = k == dominant
            || (v[k] >= min_level && is_local_max(k) && prominence(v, k) >= min_prominence);
        if accept {
            found.push(interpolated(spec, k));
        }
    }
    found
        .into_iter()
        .map(|(f, level)| SpectralMode {
            frequency_hz: f,
            level_db: 10.0 * (level / strongest).log10(),
            above_floor_db: 10.0 * (level / floor).log10(),
        })
        .collect()
}

/// One peak (or trough) of a decay record.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, schemars::JsonSchema)]
pub struct Peak {
    /// Time of the extremum of the locally fitted sinusoid, s from the first sample.
    pub time_s: f64,
    /// Signed peak value: the local sinusoid's amplitude, with the sign of the extremum.
    pub value: f64,
    /// Standard deviation of `value` per unit noise standard deviation (from the local fit's
    /// design); multiply by the noise level to get the peak's uncertainty.
    #[serde(skip)]
    pub unit_sigma: f64,
    /// Sample index nearest the peak.
    #[serde(skip)]
    pub index: usize,
    /// Half cycles since the first peak of the walk (consecutive peaks differ by 1; a gap
    /// means a half cycle without a peak of the expected sign).
    #[serde(skip)]
    pub half_cycle: usize,
}

/// Local fit of e^(-alpha u) (a cos(w u) + b sin(w u)) over samples centre-hw..=centre+hw
/// (u from the centre); None when the window leaves the record.
fn local_fit(x: &[f64], fs: f64, omega: f64, alpha: f64, centre: usize, hw: usize) -> Option<Peak> {
    if centre < hw || centre + hw >= x.len() {
        return None;
    }
    let (mut scc, mut scs, mut sss, mut sxc, mut sxs) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (j, &xj) in x.iter().enumerate().take(centre + hw + 1).skip(centre - hw) {
        let u = (j as f64 - centre as f64) / fs;
        let e = (-alpha * u).exp();
        let (s, c) = (omega * u).sin_cos();
        let (s, c) = (e * s, e * c);
        scc += c * c;
        scs += c * s;
        sss += s * s;
        sxc += xj * c;
        sxs += xj * s;
    }
    let det = scc * sss - scs * scs;
    if det.abs() < 1e-12 * (scc * sss).max(f64::MIN_POSITIVE) {
        return None;
    }
    let (i11, i12, i22) = (sss / det, -scs / det, scc / det);
    let a = i11 * sxc + i12 * sxs;
    let b = i12 * sxc + i22 * sxs;
    let r = a.hypot(b);
    if r == 0.0 {
        return None;
    }
    let sign = if x[centre] >= 0.0 { 1.0 } else { -1.0 };
    // Extremum of a cos + b sin with the sign of the sample: phase of (sign a, sign b).
    let theta = (sign * b).atan2(sign * a);
    let mut offset = theta / omega;
    let half_window = hw as f64 / fs;
    if offset.abs() > half_window {
        offset = 0.0;
    }
    let (ga, gb) = (a / r, b / r);
    let unit_var = ga * ga * i11 + 2.0 * ga * gb * i12 + gb * gb * i22;
    // The envelope at the extremum's time.
    let decay = (-alpha * offset).exp();
    Some(Peak {
        time_s: centre as f64 / fs + offset,
        value: sign * r * decay,
        unit_sigma: unit_var.max(0.0).sqrt() * decay,
        index: centre,
        half_cycle: 0,
    })
}

/// Index of the largest `sign * x[j]` for j in lo..hi (clamped to the record).
fn extremum(x: &[f64], lo: usize, hi: usize, sign: f64) -> Option<usize> {
    let hi = hi.min(x.len());
    (lo..hi).max_by(|&i, &j| (sign * x[i]).total_cmp(&(sign * x[j])))
}

/// Peaks of a decay record with damped frequency near `f_d`: from the largest |x| in
/// `from..to` (sample indices), one extremum per half period, alternating in sign, to the end
/// of the record.
/// Each is refined by a least-squares fit of e^(-alpha u) (a cos + b sin) at f_d over +-1/4
/// period (so the peak value averages the noise of the samples around it, neighbouring peaks
/// use disjoint samples, and with the right alpha the value is exact at any sampling phase,
/// even at a few samples per cycle). `alpha` (1/s) is the decay rate, 0 when not yet known.
///
/// ```
/// use modalkit::damping::peaks::detect_peaks;
/// let fs = 500.0;
/// let x: Vec<f64> = (0..2000)
///     .map(|i| {
///         let t = i as f64 / fs;
///         (-0.4 * t).exp() * (2.0 * std::f64::consts::PI * 5.0 * t + 0.4).cos()
///     })
///     .collect();
/// let p = detect_peaks(&x, fs, 5.0, 0.4, 0, x.len());
/// assert!((p[3].value.abs() - (-0.4 * p[3].time_s).exp()).abs() < 1e-9);
/// assert!(p.len() >= 38);
/// assert!(p.windows(2).all(|w| w[0].value * w[1].value < 0.0)); // alternating
/// assert!(p.windows(2).all(|w| ((w[1].time_s - w[0].time_s) - 0.1).abs() < 1e-3));
/// ```
pub fn detect_peaks(x: &[f64], fs: f64, f_d: f64, alpha: f64, from: usize, to: usize) -> Vec<Peak> {
    let to = to.min(x.len());
    if from >= to || f_d.is_nan() || f_d <= 0.0 {
        return Vec::new();
    }
    let omega = 2.0 * std::f64::consts::PI * f_d;
    let half = fs / (2.0 * f_d); // samples per half period
    let hw = ((half / 2.0).floor() as usize).max(1);
    let search = ((half / 2.0).round() as usize).max(1);
    let Some(first) = extremum(
        &x.iter().map(|v| v.abs()).collect::<Vec<_>>(),
        from,
        to,
        1.0,
    ) else {
        return Vec::new();
    };
    let mut peaks = Vec::new();
    let mut centre = first;
    // A peak whose fit window leaves the record is skipped, but the walk goes on.
    let mut last_time = centre as f64 / fs;
    if let Some(p) = local_fit(x, fs, omega, alpha, centre, hw) {
        last_time = p.time_s;
        peaks.push(p);
    }
    let mut sign = if x[centre] >= 0.0 { 1.0 } else { -1.0 };
    let mut half_cycle = 0usize;
    loop {
        sign = -sign;
        half_cycle += 1;
        let predicted = ((last_time * fs) + half).round();
        if predicted < 0.0 {
            break;
        }
        let predicted = predicted as usize;
        let lo = predicted.saturating_sub(search).max(centre + 1);
        let hi = predicted + search + 1;
        if lo >= x.len() {
            break;
        }
        let Some(next) = extremum(x, lo, hi, sign) else {
            break;
        };
        centre = next;
        match local_fit(x, fs, omega, alpha, centre, hw) {
            Some(mut p) if p.value * sign > 0.0 => {
                last_time = p.time_s;
                p.half_cycle = half_cycle;
                peaks.push(p);
            }
            _ => {
                // A window at the edge, or noise without a peak of the expected sign: keep the
                // rhythm from the prediction.
                last_time = predicted as f64 / fs;
                if centre + hw >= x.len() {
                    break;
                }
            }
        }
    }
    peaks
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn local_fit_is_exact_for_a_pure_sinusoid_at_few_samples_per_cycle() {
        // 5 samples per cycle: a 3-point parabola would be 5 % off; the sinusoid fit is exact.
        let fs = 100.0;
        let f = 20.0;
        let x: Vec<f64> = (0..200)
            .map(|i| 2.0 * (2.0 * std::f64::consts::PI * f * i as f64 / fs + 0.7).cos())
            .collect();
        // Constant amplitude: the walk starts at the largest sample and goes to the end.
        let p = detect_peaks(&x, fs, f, 0.0, 0, 10);
        assert!(p.len() > 70, "{}", p.len());
        for q in &p {
            assert!((q.value.abs() - 2.0).abs() < 1e-9, "{}", q.value);
        }
    }

    #[test]
    fn no_modes_in_a_smooth_exponential() {
        let fs = 100.0;
        let x: Vec<f64> = (0..1000).map(|i| (-(i as f64) / fs).exp()).collect();
        assert!(modes_in_spectrum(&decay_spectrum(&x, fs).unwrap()).is_empty());
        assert!(modes_in_spectrum(&mode_search_spectrum(&x, fs).unwrap()).is_empty());
    }
}
