//! The speed bound of `psd` on one core, per stage, for issue 21's profile: the bare Welch
//! loop (realfft, mean removal, periodic Hann, |X|^2 accumulation, data already in memory) in
//! f64 and f32, the library's analyzer on the same data, the WAV decode and the sha256 of the
//! bytes.
//!
//! ```text
//! cargo run --release --example welch_bound [SAMPLES_LOG2]     (default 25: 2^25 samples)
//! ```
//!
//! Each figure is the median of 5 runs on one thread; the load average is printed with them.

use std::time::Instant;

use modalkit::spectral::{Precision, WelchAnalyzer, WelchConfig};
use num_complex::{Complex32, Complex64};
use realfft::RealFftPlanner;
use sha2::{Digest, Sha256};

const NPERSEG: usize = 4096;
const RUNS: usize = 5;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn time(mut f: impl FnMut() -> f64) -> (f64, f64) {
    let mut check = 0.0;
    let t: Vec<f64> = (0..RUNS)
        .map(|_| {
            let t0 = Instant::now();
            check = f();
            t0.elapsed().as_secs_f64()
        })
        .collect();
    (median(t), check)
}

fn hann(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / n as f64).cos())
        .collect()
}

/// The bare loop in f64: returns the sum of the accumulated spectrum (kept so nothing is
/// optimized away).
fn bare_f64(x: &[f64], w: &[f64]) -> f64 {
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(NPERSEG);
    let mut buf = vec![0.0; NPERSEG];
    let mut spec = fft.make_output_vec();
    let mut scratch = fft.make_scratch_vec();
    let mut acc = vec![0.0f64; NPERSEG / 2 + 1];
    let step = NPERSEG / 2;
    let mut start = 0;
    while start + NPERSEG <= x.len() {
        let seg = &x[start..start + NPERSEG];
        let mean = seg.iter().sum::<f64>() / NPERSEG as f64;
        for ((b, &v), &wi) in buf.iter_mut().zip(seg).zip(w) {
            *b = (v - mean) * wi;
        }
        fft.process_with_scratch(&mut buf, &mut spec, &mut scratch)
            .unwrap();
        for (a, c) in acc.iter_mut().zip(&spec) {
            *a += c.norm_sqr();
        }
        start += step;
    }
    acc.iter().sum()
}

/// The bare loop with f32 FFTs (detrend and window in f64, sums in f64).
fn bare_f32(x: &[f64], w: &[f64]) -> f64 {
    let fft = RealFftPlanner::<f32>::new().plan_fft_forward(NPERSEG);
    let mut buf = vec![0.0f32; NPERSEG];
    let mut spec: Vec<Complex32> = fft.make_output_vec();
    let mut scratch = fft.make_scratch_vec();
    let mut acc = vec![0.0f64; NPERSEG / 2 + 1];
    let step = NPERSEG / 2;
    let mut start = 0;
    while start + NPERSEG <= x.len() {
        let seg = &x[start..start + NPERSEG];
        let mean = seg.iter().sum::<f64>() / NPERSEG as f64;
        for ((b, &v), &wi) in buf.iter_mut().zip(seg).zip(w) {
            *b = ((v - mean) * wi) as f32;
        }
        fft.process_with_scratch(&mut buf, &mut spec, &mut scratch)
            .unwrap();
        for (a, c) in acc.iter_mut().zip(&spec) {
            let c = Complex64::new(f64::from(c.re), f64::from(c.im));
            *a += c.norm_sqr();
        }
        start += step;
    }
    acc.iter().sum()
}

fn analyzer(x: &[f64], precision: Precision) -> f64 {
    let mut a = WelchAnalyzer::new(51200.0, 1, &WelchConfig::new(NPERSEG))
        .unwrap()
        .with_precision(precision);
    for block in x.chunks(1 << 16) {
        a.push(block).unwrap();
    }
    a.finish().unwrap().auto[0].iter().sum()
}

fn main() {
    let log2: u32 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(25);
    let n = 1usize << log2;
    // float32-representable noise plus a tone, as the benchmark WAV holds.
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let x: Vec<f64> = (0..n)
        .map(|i| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let u = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            let t = i as f64 / 51200.0;
            (0.3 * (2.0 * std::f64::consts::PI * 1000.0 * t).sin() + 0.35 * u) as f32 as f64
        })
        .collect();
    let bytes: Vec<u8> = x.iter().flat_map(|&v| (v as f32).to_le_bytes()).collect();
    let w = hann(NPERSEG);
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "2^{log2} samples, nperseg {NPERSEG}, Hann, 50 %, one thread, median of {RUNS}; load average {}",
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
    let ms = |s: f64| n as f64 / s / 1e6;
    let (t, _) = time(|| bare_f64(&x, &w));
    println!(
        "bare loop f64          {:8.4} s  {:7.1} Msample/s",
        t,
        ms(t)
    );
    let (t, _) = time(|| bare_f32(&x, &w));
    println!(
        "bare loop f32          {:8.4} s  {:7.1} Msample/s",
        t,
        ms(t)
    );
    let (t, _) = time(|| analyzer(&x, Precision::F64));
    println!(
        "WelchAnalyzer f64      {:8.4} s  {:7.1} Msample/s",
        t,
        ms(t)
    );
    let (t, _) = time(|| analyzer(&x, Precision::F32));
    println!(
        "WelchAnalyzer f32      {:8.4} s  {:7.1} Msample/s",
        t,
        ms(t)
    );
    let (t, _) = time(|| {
        let mut out = Vec::with_capacity(1 << 16);
        let mut s = 0.0;
        for c in bytes.chunks(4 << 16) {
            out.clear();
            out.extend(
                c.chunks_exact(4)
                    .map(|b| f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]]))),
            );
            s += out[0];
        }
        s
    });
    println!(
        "decode f32 -> f64      {:8.4} s  {:7.1} Msample/s",
        t,
        ms(t)
    );
    let (t, _) = time(|| {
        let mut h = Sha256::new();
        h.update(&bytes);
        f64::from(h.finalize()[0])
    });
    println!(
        "sha256 of {} MiB     {:8.4} s  {:7.1} MiB/s",
        bytes.len() >> 20,
        t,
        bytes.len() as f64 / t / (1 << 20) as f64
    );
}
