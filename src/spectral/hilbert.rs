//! Analytic signal and envelope by the FFT method of scipy.signal.hilbert.
//!
//! X = FFT(x) (length N, no padding); the negative frequencies are zeroed and the positive
//! ones doubled (DC, and the Nyquist line when N is even, kept once); the inverse FFT is the
//! analytic signal x + j H{x}. Its magnitude is the envelope. The FFT treats the record as
//! periodic, so the first and last few periods are distorted when the record does not wrap
//! smoothly (a decay never does): leave them out of any fit.

use num_complex::Complex64;
use rustfft::FftPlanner;

/// The analytic signal x + j H{x} of a real record, as `scipy.signal.hilbert(x)`.
///
/// ```
/// use modalkit::spectral::analytic_signal;
/// // cos -> cos + j sin for a whole number of periods.
/// let n = 64;
/// let x: Vec<f64> = (0..n).map(|i| (2.0 * std::f64::consts::PI * 4.0 * i as f64 / n as f64).cos()).collect();
/// let z = analytic_signal(&x);
/// let expect = (2.0 * std::f64::consts::PI * 4.0 * 3.0 / n as f64).sin();
/// assert!((z[3].im - expect).abs() < 1e-12);
/// ```
pub fn analytic_signal(x: &[f64]) -> Vec<Complex64> {
    let n = x.len();
    if n == 0 {
        return Vec::new();
    }
    let mut buf: Vec<Complex64> = x.iter().map(|&v| Complex64::new(v, 0.0)).collect();
    let mut planner = FftPlanner::<f64>::new();
    planner.plan_fft_forward(n).process(&mut buf);
    // h[0] = 1; h[1..(n+1)/2] = 2; h[n/2] = 1 when n is even; the rest 0.
    let half = n.div_ceil(2);
    for (k, v) in buf.iter_mut().enumerate() {
        let h = if k == 0 || (n.is_multiple_of(2) && k == n / 2) {
            1.0
        } else if k < half {
            2.0
        } else {
            0.0
        };
        *v *= h / n as f64;
    }
    planner.plan_fft_inverse(n).process(&mut buf);
    buf
}

/// Instantaneous amplitude |x + j H{x}| (the Hilbert envelope).
///
/// ```
/// use modalkit::spectral::envelope;
/// let fs = 1000.0;
/// let x: Vec<f64> = (0..2000)
///     .map(|i| {
///         let t = i as f64 / fs;
///         (-2.0 * t).exp() * (2.0 * std::f64::consts::PI * 50.0 * t).sin()
///     })
///     .collect();
/// let a = envelope(&x);
/// assert!((a[1000] - (-2.0f64).exp()).abs() < 1e-3); // mid-record
/// ```
pub fn envelope(x: &[f64]) -> Vec<f64> {
    analytic_signal(x).iter().map(|z| z.norm()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn real_part_is_the_signal_and_odd_lengths_work() {
        for n in [1usize, 2, 7, 64, 101] {
            let x: Vec<f64> = (0..n).map(|i| ((i * 7919) % 13) as f64 - 6.0).collect();
            let z = analytic_signal(&x);
            for (a, b) in x.iter().zip(&z) {
                assert!((a - b.re).abs() < 1e-12);
            }
        }
        assert!(analytic_signal(&[]).is_empty());
    }
}
