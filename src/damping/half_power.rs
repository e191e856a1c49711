//! Half-power bandwidth damping on an FRF magnitude or PSD peak.
//!
//! f1 and f2 are where the spectrum falls to half power on either side of the peak
//! (|H| = |H|peak / sqrt(2) for a magnitude, P = Ppeak / 2 for a power spectrum), interpolated
//! linearly between the lines that straddle the threshold; zeta = (f2 - f1) / (2 f_r) with f_r
//! the peak frequency interpolated between lines (a parabola through the top three lines). The
//! estimate is biased when fewer than [`MIN_LINES_IN_BAND`] lines fall between f1 and f2, and
//! the result then carries a warning.

use crate::Warning;

use super::DampingError;

/// Fewer lines than this inside f2 - f1 make the half-power estimate biased (project
/// conventions, "Half-power": "biased when fewer than about 3 lines fall inside f2 - f1").
pub const MIN_LINES_IN_BAND: usize = 3;

/// What the values of the spectrum are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum SpectrumKind {
    /// An amplitude such as |H(f)| or a linear spectrum: half power is peak / sqrt(2).
    Magnitude,
    /// A power quantity such as a PSD or |H(f)|^2: half power is peak / 2.
    Power,
}

impl SpectrumKind {
    fn half_power_ratio(self) -> f64 {
        match self {
            SpectrumKind::Magnitude => std::f64::consts::FRAC_1_SQRT_2,
            SpectrumKind::Power => 0.5,
        }
    }
}

/// A half-power (-3 dB) bandwidth damping estimate.
#[derive(Debug, Clone, PartialEq, serde::Serialize, schemars::JsonSchema)]
pub struct HalfPower {
    /// Whether the input was a magnitude or a power spectrum.
    pub kind: SpectrumKind,
    /// Index of the highest line of the peak.
    pub peak_index: usize,
    /// Peak (resonance) frequency f_r, interpolated between lines, Hz.
    pub peak_frequency_hz: f64,
    /// Peak value, interpolated between lines (same unit as the input).
    pub peak_value: f64,
    /// The half-power level: peak / sqrt(2) (magnitude) or peak / 2 (power).
    pub threshold: f64,
    /// Lower half-power frequency, Hz.
    pub f1_hz: f64,
    /// Upper half-power frequency, Hz.
    pub f2_hz: f64,
    /// f2 - f1, Hz.
    pub bandwidth_hz: f64,
    /// zeta = (f2 - f1) / (2 f_r).
    pub zeta: f64,
    /// Spectral lines strictly between f1 and f2.
    pub lines_in_band: usize,
    /// Line spacing near the peak, Hz.
    pub df_hz: f64,
    /// `half-power-few-lines` when fewer than [`MIN_LINES_IN_BAND`] lines are in the band.
    pub warnings: Vec<Warning>,
}

/// Half-power damping of the highest peak of a spectrum, optionally searched only inside
/// `band_hz = (lo, hi)`. The half-power points may lie outside the band (the band only chooses
/// the peak).
///
/// ```
/// use modalkit::damping::{SpectrumKind, half_power};
/// // |H| of an SDOF receptance (f_n = 10 Hz, zeta = 0.02) on a 0.01 Hz grid.
/// let (f_n, zeta) = (10.0_f64, 0.02_f64);
/// let f: Vec<f64> = (0..2000).map(|i| i as f64 * 0.01).collect();
/// let h: Vec<f64> = f
///     .iter()
///     .map(|&fi| {
///         let r = fi / f_n;
///         1.0 / ((1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2)).sqrt()
///     })
///     .collect();
/// let hp = half_power(&f, &h, SpectrumKind::Magnitude, None).unwrap();
/// assert!((hp.zeta - zeta).abs() < 0.001);
/// assert!(hp.warnings.is_empty());
/// ```
pub fn half_power(
    frequency_hz: &[f64],
    values: &[f64],
    kind: SpectrumKind,
    band_hz: Option<(f64, f64)>,
) -> Result<HalfPower, DampingError> {
    check_spectrum(frequency_hz, values)?;
    let (lo, hi) = band_hz.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
    if band_hz.is_some() && lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less) {
        return Err(DampingError::BadInput(format!(
            "the search band must have LO < HI, got {lo}:{hi}"
        )));
    }
    let peak_index = frequency_hz
        .iter()
        .zip(values)
        .enumerate()
        .filter(|(_, (f, _))| **f >= lo && **f <= hi)
        .max_by(|a, b| a.1.1.total_cmp(b.1.1))
        .map(|(i, _)| i)
        .ok_or_else(|| {
            DampingError::BadInput(format!(
                "no spectral line lies inside the band {lo}:{hi} Hz"
            ))
        })?;
    half_power_at_checked(frequency_hz, values, peak_index, kind)
}

/// Half-power damping of the peak at line `peak_index` (e.g. a peak the caller picked).
///
/// ```
/// use modalkit::damping::{SpectrumKind, half_power_at};
/// let f = [0.0, 1.0, 2.0, 3.0, 4.0];
/// let p = [0.1, 0.4, 1.0, 0.4, 0.1];
/// let hp = half_power_at(&f, &p, 2, SpectrumKind::Power).unwrap();
/// assert!((hp.f1_hz - (1.0 + 1.0 / 6.0)).abs() < 1e-12); // 0.5 between 0.4 and 1.0
/// assert_eq!(hp.warnings[0].code, "half-power-few-lines");
/// ```
pub fn half_power_at(
    frequency_hz: &[f64],
    values: &[f64],
    peak_index: usize,
    kind: SpectrumKind,
) -> Result<HalfPower, DampingError> {
    check_spectrum(frequency_hz, values)?;
    if peak_index >= values.len() {
        return Err(DampingError::BadInput(format!(
            "peak index {peak_index} is outside the spectrum of {} lines",
            values.len()
        )));
    }
    half_power_at_checked(frequency_hz, values, peak_index, kind)
}

fn check_spectrum(frequency_hz: &[f64], values: &[f64]) -> Result<(), DampingError> {
    if frequency_hz.len() != values.len() {
        return Err(DampingError::BadInput(format!(
            "{} frequencies but {} spectrum values",
            frequency_hz.len(),
            values.len()
        )));
    }
    if values.len() < 3 {
        return Err(DampingError::BadInput(format!(
            "a half-power estimate needs at least 3 spectral lines, got {}",
            values.len()
        )));
    }
    if let Some(index) = frequency_hz.iter().position(|f| !f.is_finite()) {
        return Err(DampingError::NonFinite {
            what: "frequency",
            index,
        });
    }
    if let Some(index) = values.iter().position(|v| !v.is_finite()) {
        return Err(DampingError::NonFinite {
            what: "spectrum",
            index,
        });
    }
    if let Some(i) = frequency_hz.windows(2).position(|w| w[1] <= w[0]) {
        return Err(DampingError::BadInput(format!(
            "frequencies must increase; line {} ({} Hz) is not above line {} ({} Hz)",
            i + 1,
            frequency_hz[i + 1],
            i,
            frequency_hz[i]
        )));
    }
    if let Some(i) = values.iter().position(|v| *v < 0.0) {
        return Err(DampingError::BadInput(format!(
            "spectrum values must be magnitudes or powers (>= 0); line {i} is {}",
            values[i]
        )));
    }
    Ok(())
}

/// Interpolated peak: a parabola through the top line and its neighbours. Returns the offset
/// in lines (within +-0.5) and the value at the vertex.
pub(crate) fn parabolic_peak(y_left: f64, y_mid: f64, y_right: f64) -> (f64, f64) {
    let denom = y_left - 2.0 * y_mid + y_right;
    if denom >= 0.0 || !denom.is_finite() {
        return (0.0, y_mid);
    }
    let p = (0.5 * (y_left - y_right) / denom).clamp(-0.5, 0.5);
    let value = y_mid - 0.25 * (y_left - y_right) * p;
    (p, value.max(y_mid))
}

fn half_power_at_checked(
    f: &[f64],
    v: &[f64],
    k: usize,
    kind: SpectrumKind,
) -> Result<HalfPower, DampingError> {
    let last = v.len() - 1;
    if k == 0 || k == last {
        return Err(DampingError::HalfPowerOutside {
            side: if k == 0 { "below" } else { "above" },
            peak_hz: f[k],
            edge_hz: f[k],
        });
    }
    let (p, peak_value) = parabolic_peak(v[k - 1], v[k], v[k + 1]);
    let peak_frequency_hz = if p >= 0.0 {
        f[k] + p * (f[k + 1] - f[k])
    } else {
        f[k] + p * (f[k] - f[k - 1])
    };
    if peak_value <= 0.0 {
        return Err(DampingError::BadInput(
            "the spectrum is zero at its peak".into(),
        ));
    }
    let threshold = peak_value * kind.half_power_ratio();
    // Walk outwards to the first line below the threshold on each side.
    let below_left = (0..k).rev().find(|&j| v[j] < threshold);
    let below_right = (k + 1..=last).find(|&j| v[j] < threshold);
    let (Some(jl), Some(jr)) = (below_left, below_right) else {
        let side = if below_left.is_none() {
            "below"
        } else {
            "above"
        };
        let edge_hz = if below_left.is_none() { f[0] } else { f[last] };
        return Err(DampingError::HalfPowerOutside {
            side,
            peak_hz: peak_frequency_hz,
            edge_hz,
        });
    };
    let cross = |a: usize, b: usize| -> f64 {
        // Linear interpolation of the threshold crossing between lines a and b.
        let t = (threshold - v[a]) / (v[b] - v[a]);
        f[a] + t * (f[b] - f[a])
    };
    let f1_hz = cross(jl, jl + 1);
    let f2_hz = cross(jr, jr - 1);
    let bandwidth_hz = f2_hz - f1_hz;
    let zeta = bandwidth_hz / (2.0 * peak_frequency_hz);
    let lines_in_band = f.iter().filter(|&&fi| fi > f1_hz && fi < f2_hz).count();
    let df_hz = 0.5 * (f[k + 1] - f[k - 1]);
    let mut warnings = Vec::new();
    if lines_in_band < MIN_LINES_IN_BAND {
        warnings.push(Warning::new(
            super::codes::HALF_POWER_FEW_LINES,
            format!(
                "only {lines_in_band} spectral line(s) fall inside the half-power band \
                 {f1_hz:.6}..{f2_hz:.6} Hz (line spacing {df_hz:.6} Hz): the half-power zeta \
                 {zeta:.6} is biased; use a finer frequency resolution (longer segments), or a \
                 fit (the SDOF fit of an FRF peak, the log decrement of a free decay)"
            ),
        ));
    }
    Ok(HalfPower {
        kind,
        peak_index: k,
        peak_frequency_hz,
        peak_value,
        threshold,
        f1_hz,
        f2_hz,
        bandwidth_hz,
        zeta,
        lines_in_band,
        df_hz,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// |H| of a receptance-normalized SDOF, r = f / f_n (textbook eq 3.89).
    fn sdof_magnitude(f: &[f64], f_n: f64, zeta: f64) -> Vec<f64> {
        f.iter()
            .map(|&fi| {
                let r = fi / f_n;
                1.0 / ((1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2)).sqrt()
            })
            .collect()
    }

    #[test]
    fn sdof_half_power_matches_zeta_over_a_range() {
        for &zeta in &[0.002, 0.01, 0.05, 0.1] {
            let f_n = 50.0;
            // At least ~20 lines in the band.
            let df = 2.0 * zeta * f_n / 20.0;
            let f: Vec<f64> = (0..((2.0 * f_n / df) as usize))
                .map(|i| i as f64 * df)
                .collect();
            let h = sdof_magnitude(&f, f_n, zeta);
            let hp = half_power(&f, &h, SpectrumKind::Magnitude, None).unwrap();
            // The -3 dB points of an SDOF are at r^2 = 1 - 2 zeta^2 -+ 2 zeta sqrt(1 - zeta^2),
            // so (f2 - f1) / (2 f_r) equals zeta only to first order (2 % high at zeta = 0.1).
            let s = 2.0 * zeta * (1.0 - zeta * zeta).sqrt();
            let (f1, f2) = (
                f_n * (1.0 - 2.0 * zeta * zeta - s).sqrt(),
                f_n * (1.0 - 2.0 * zeta * zeta + s).sqrt(),
            );
            let expected = (f2 - f1) / (2.0 * f_n * (1.0 - 2.0 * zeta * zeta).sqrt());
            assert!(
                (hp.zeta - expected).abs() / zeta < 2e-3,
                "zeta {zeta}: {}",
                hp.zeta
            );
            assert!(
                (hp.zeta - zeta).abs() / zeta < 0.025,
                "zeta {zeta}: {}",
                hp.zeta
            );
            assert!((hp.peak_frequency_hz - f_n * (1.0 - 2.0 * zeta * zeta).sqrt()).abs() < df);
            assert!(hp.lines_in_band >= 19);
            assert!(hp.warnings.is_empty());
            // The same peak as power (|H|^2) gives the same band.
            let p: Vec<f64> = h.iter().map(|x| x * x).collect();
            let hp2 = half_power(&f, &p, SpectrumKind::Power, None).unwrap();
            assert!((hp2.zeta - hp.zeta).abs() / zeta < 0.01);
        }
    }

    #[test]
    fn exact_half_power_points_of_the_sdof_power_response() {
        // |H|^2 = 1/((1 - r^2)^2 + (2 zeta r)^2) falls to half its peak exactly at
        // r^2 = 1 - 2 zeta^2 +- 2 zeta sqrt(1 - zeta^2).
        let (f_n, zeta) = (20.0, 0.05);
        let df = 0.001;
        let f: Vec<f64> = (0..40000).map(|i| i as f64 * df).collect();
        let h = sdof_magnitude(&f, f_n, zeta);
        let hp = half_power(&f, &h, SpectrumKind::Magnitude, None).unwrap();
        let s = 2.0 * zeta * (1.0 - zeta * zeta).sqrt();
        let f1 = f_n * (1.0 - 2.0 * zeta * zeta - s).sqrt();
        let f2 = f_n * (1.0 - 2.0 * zeta * zeta + s).sqrt();
        assert!((hp.f1_hz - f1).abs() < 1e-4, "{} vs {f1}", hp.f1_hz);
        assert!((hp.f2_hz - f2).abs() < 1e-4, "{} vs {f2}", hp.f2_hz);
    }

    #[test]
    fn band_chooses_the_peak_and_few_lines_warn() {
        let f: Vec<f64> = (0..400).map(|i| i as f64 * 0.5).collect();
        let a = sdof_magnitude(&f, 30.0, 0.05);
        let b = sdof_magnitude(&f, 120.0, 0.002);
        let h: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x + 0.5 * y).collect();
        // Globally the sharp 120 Hz peak is highest; the band picks the 30 Hz one.
        let hp = half_power(&f, &h, SpectrumKind::Magnitude, Some((10.0, 60.0))).unwrap();
        assert!((hp.peak_frequency_hz - 30.0).abs() < 0.5);
        let sharp = half_power(&f, &h, SpectrumKind::Magnitude, Some((100.0, 140.0))).unwrap();
        assert!(sharp.lines_in_band < MIN_LINES_IN_BAND);
        assert_eq!(
            sharp.warnings[0].code,
            crate::damping::codes::HALF_POWER_FEW_LINES
        );
    }

    #[test]
    fn errors_instead_of_numbers() {
        let f = [0.0, 1.0, 2.0, 3.0];
        assert!(matches!(
            half_power(&f, &[4.0, 3.0, 2.0, 1.0], SpectrumKind::Power, None),
            Err(DampingError::HalfPowerOutside { .. })
        ));
        assert!(matches!(
            half_power(&f, &[1.0, 3.0, 2.9, 2.8], SpectrumKind::Power, None),
            Err(DampingError::HalfPowerOutside { side: "above", .. })
        ));
        assert!(half_power(&f, &[1.0, 2.0], SpectrumKind::Power, None).is_err());
        assert!(matches!(
            half_power(&f, &[1.0, f64::NAN, 1.0, 1.0], SpectrumKind::Power, None),
            Err(DampingError::NonFinite { index: 1, .. })
        ));
        assert!(
            half_power(
                &[0.0, 2.0, 1.0],
                &[0.0, 1.0, 0.0],
                SpectrumKind::Power,
                None
            )
            .is_err()
        );
        assert!(
            half_power(
                &f,
                &[0.0, 1.0, 0.1, 0.0],
                SpectrumKind::Power,
                Some((5.0, 6.0))
            )
            .is_err()
        );
        assert!(half_power_at(&f, &[0.0, 1.0, 0.1, 0.0], 9, SpectrumKind::Power).is_err());
    }
}
