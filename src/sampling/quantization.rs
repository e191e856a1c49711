//! Quantization of an ideal N-bit analogue-to-digital converter.
//!
//! The textbook (section 7.3.1) only says that more bits represent the signal more accurately;
//! the figures here are standard ADC theory: a converter spanning `-FS..+FS` with `N` bits has
//! `2^N` codes, a step (one LSB) of `q = 2 FS / 2^N`, a quantization error uniform in `+-q/2`
//! with rms `q / sqrt(12)`, and for a full-scale sine an ideal signal-to-quantization-noise ratio
//! of `20 log10(sqrt(1.5) 2^N)`, i.e. `6.02 N + 1.76 dB`.

use serde::Serialize;

use super::SamplingError;

/// Most bits accepted: beyond this the step is below f64 resolution of typical full scales and
/// no real converter comes close (the best audio/vibration ADCs give about 24 usable bits).
pub const MAX_BITS: u32 = 48;

/// Ideal quantization of an N-bit converter spanning `-full_scale..+full_scale`.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Quantization {
    /// Word length N, bits.
    pub bits: u32,
    /// Peak of the input range: the converter spans `-full_scale..+full_scale`.
    pub full_scale: f64,
    /// `2 full_scale`.
    pub range: f64,
    /// Number of codes, `2^bits`.
    pub levels: f64,
    /// One LSB, `range / 2^bits`, in the unit of `full_scale`.
    pub step: f64,
    /// Largest error of rounding to a code, `step / 2`.
    pub max_error: f64,
    /// rms quantization noise, `step / sqrt(12)`.
    pub noise_rms: f64,
    /// Ideal SNR for a full-scale sine, `20 log10(sqrt(1.5) 2^bits)` = `6.02 bits + 1.76` dB.
    pub snr_db: f64,
}

/// Step, noise and ideal SNR of an N-bit converter of full scale `+-full_scale`.
///
/// ```
/// // A 16-bit +-5 V converter: 10 V / 65536 codes = 152.6 microvolt per step.
/// let q = modalkit::sampling::quantization(16, 5.0).unwrap();
/// assert!((q.step - 10.0 / 65536.0).abs() < 1e-15);
/// assert!((q.snr_db - 98.09).abs() < 0.01); // 6.02 x 16 + 1.76, to rounding
/// ```
pub fn quantization(bits: u32, full_scale: f64) -> Result<Quantization, SamplingError> {
    if bits == 0 || bits > MAX_BITS {
        return Err(SamplingError::BadBits(bits));
    }
    if !(full_scale.is_finite() && full_scale > 0.0) {
        return Err(SamplingError::BadFullScale(full_scale));
    }
    let levels = 2f64.powi(bits as i32);
    let range = 2.0 * full_scale;
    let step = range / levels;
    // Full-scale sine: rms FS/sqrt(2); noise rms q/sqrt(12) = 2 FS / (2^N sqrt(12)).
    let snr_db = 20.0 * (1.5f64.sqrt() * levels).log10();
    Ok(Quantization {
        bits,
        full_scale,
        range,
        levels,
        step,
        max_error: step / 2.0,
        noise_rms: step / 12f64.sqrt(),
        snr_db,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn snr_rule_of_thumb_holds_for_common_word_lengths() {
        for bits in [8, 12, 16, 24] {
            let q = quantization(bits, 1.0).unwrap();
            // 6.02 and 1.76 are rounded; they agree to 0.01 dB per bit.
            assert!((q.snr_db - (6.02 * bits as f64 + 1.76)).abs() < 0.01 * bits as f64);
            let sine_rms = q.full_scale / 2f64.sqrt();
            assert!((20.0 * (sine_rms / q.noise_rms).log10() - q.snr_db).abs() < 1e-9);
        }
    }

    #[test]
    fn rejects_bad_settings() {
        assert!(quantization(0, 5.0).is_err());
        assert!(quantization(64, 5.0).is_err());
        assert!(quantization(16, 0.0).is_err());
        assert!(quantization(16, f64::NAN).is_err());
    }
}
