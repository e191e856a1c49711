//! The speed bound of `frf` on one core, per stage, for issue 21's profile: the bare per-hit
//! loop (one realfft per channel per hit, G_ff, G_xx and G_fx summed, data already in memory)
//! in f64 and f32, the library's impact estimate on the same record (one thread), the WAV read,
//! the sampling checks the command runs, and the sha256 of the file.
//!
//! ```text
//! /work/venv/bin/python benches/scipy/frf_vs_scipy.py --wav /tmp/modalkit-bench/frf20.wav
//! cargo run --release --example frf_bound [WAV]    (default /tmp/modalkit-bench/frf20.wav)
//! ```
//!
//! The WAV is frf_vs_scipy.py's record: 1 force + 8 responses, 20 hits, one frame of 65536
//! samples per hit starting at a multiple of the frame. Each figure is the median of 5 runs on
//! one thread; the load average is printed with them.

use std::time::Instant;

use modalkit::frf::{self, FrfConfig, OutputSelection};
use modalkit::io::{self, ReadOptions};
use modalkit::sampling::{CheckConfig, check_recording};
use modalkit::spectral::Precision;
use num_complex::{Complex32, Complex64};
use realfft::RealFftPlanner;
use sha2::{Digest, Sha256};

const FRAME: usize = 65536;
const HITS: usize = 20;
const PRE: f64 = 655.0;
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

/// The bare loop in f64: every channel's frame of every hit copied into the FFT buffer,
/// transformed, and summed against the force (channel 0). Returns a sum of the results.
fn bare_f64(ch: &[&[f64]]) -> f64 {
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(FRAME);
    let mut buf = vec![0.0; FRAME];
    let mut force = fft.make_output_vec();
    let mut spec = fft.make_output_vec();
    let mut scratch = fft.make_scratch_vec();
    let nb = FRAME / 2 + 1;
    let mut gff = vec![0.0f64; nb];
    let mut gxx = vec![vec![0.0f64; nb]; ch.len() - 1];
    let mut gfx = vec![vec![Complex64::default(); nb]; ch.len() - 1];
    for h in 0..HITS {
        let s = h * FRAME;
        buf.copy_from_slice(&ch[0][s..s + FRAME]);
        let _ = fft.process_with_scratch(&mut buf, &mut force, &mut scratch);
        for (g, f) in gff.iter_mut().zip(&force) {
            *g += f.norm_sqr();
        }
        for (j, x) in ch[1..].iter().enumerate() {
            buf.copy_from_slice(&x[s..s + FRAME]);
            let _ = fft.process_with_scratch(&mut buf, &mut spec, &mut scratch);
            for (((gx, gc), f), r) in gxx[j].iter_mut().zip(&mut gfx[j]).zip(&force).zip(&spec) {
                *gx += r.norm_sqr();
                *gc += f.conj() * r;
            }
        }
    }
    gff.iter().sum::<f64>()
        + gxx.iter().flatten().sum::<f64>()
        + gfx.iter().flatten().map(|c| c.re).sum::<f64>()
}

/// The bare loop with f32 FFTs (samples rounded while copied, spectra widened into f64 sums).
fn bare_f32(ch: &[&[f64]]) -> f64 {
    let fft = RealFftPlanner::<f32>::new().plan_fft_forward(FRAME);
    let mut buf = vec![0.0f32; FRAME];
    let mut force = fft.make_output_vec();
    let mut spec = fft.make_output_vec();
    let mut scratch = fft.make_scratch_vec();
    let nb = FRAME / 2 + 1;
    let mut gff = vec![0.0f64; nb];
    let mut gxx = vec![vec![0.0f64; nb]; ch.len() - 1];
    let mut gfx = vec![vec![Complex64::default(); nb]; ch.len() - 1];
    let wide = |c: &Complex32| Complex64::new(f64::from(c.re), f64::from(c.im));
    for h in 0..HITS {
        let s = h * FRAME;
        for (b, v) in buf.iter_mut().zip(&ch[0][s..s + FRAME]) {
            *b = *v as f32;
        }
        let _ = fft.process_with_scratch(&mut buf, &mut force, &mut scratch);
        for (g, f) in gff.iter_mut().zip(&force) {
            *g += wide(f).norm_sqr();
        }
        for (j, x) in ch[1..].iter().enumerate() {
            for (b, v) in buf.iter_mut().zip(&x[s..s + FRAME]) {
                *b = *v as f32;
            }
            let _ = fft.process_with_scratch(&mut buf, &mut spec, &mut scratch);
            for (((gx, gc), f), r) in gxx[j].iter_mut().zip(&mut gfx[j]).zip(&force).zip(&spec) {
                let (f, r) = (wide(f), wide(r));
                *gx += r.norm_sqr();
                *gc += f.conj() * r;
            }
        }
    }
    gff.iter().sum::<f64>()
        + gxx.iter().flatten().sum::<f64>()
        + gfx.iter().flatten().map(|c| c.re).sum::<f64>()
}

fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "/tmp/modalkit-bench/frf20.wav".into());
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "{path}: {HITS} hits x {FRAME} samples, one thread, median of {RUNS}; load average {}",
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
    let opts = ReadOptions::default();
    let (t_read, _) = time(|| io::read(path.as_ref(), &opts).unwrap().0.len() as f64);
    let rec = io::read(path.as_ref(), &opts).unwrap().0;
    let ch: Vec<&[f64]> = rec.channels.iter().map(|c| c.samples.as_slice()).collect();
    let ffts = HITS * ch.len();
    let (t64, _) = time(|| bare_f64(&ch));
    let (t32, _) = time(|| bare_f32(&ch));
    let mut cfg = FrfConfig::new("1", OutputSelection::All);
    cfg.frame_s = Some(FRAME as f64 / rec.sample_rate_hz);
    cfg.pretrigger_s = Some(PRE / rec.sample_rate_hz);
    cfg.threads = Some(1);
    let (e64, _) = time(|| frf::estimate(&rec, &cfg).unwrap().averages as f64);
    cfg.precision = Precision::F32;
    let (e32, _) = time(|| frf::estimate(&rec, &cfg).unwrap().averages as f64);
    let checks = CheckConfig::default();
    let (t_checks, _) = time(|| check_recording(&rec, &checks, &[]).unwrap().channels.len() as f64);
    let bytes = std::fs::read(&path).unwrap();
    let (t_sha, _) = time(|| f64::from(Sha256::digest(&bytes)[0]));
    let ms = |t: f64| 1e3 * t;
    println!("bare loop f64 ({ffts} FFTs + sums)   {:8.1} ms", ms(t64));
    println!("bare loop f32                       {:8.1} ms", ms(t32));
    println!("frf::estimate f64 (1 thread)        {:8.1} ms", ms(e64));
    println!("frf::estimate f32 (1 thread)        {:8.1} ms", ms(e32));
    println!("io::read of the WAV (decode to f64) {:8.1} ms", ms(t_read));
    println!(
        "sampling checks, all channels       {:8.1} ms",
        ms(t_checks)
    );
    println!(
        "sha256 of {:.1} MB                  {:8.1} ms",
        bytes.len() as f64 / 1e6,
        ms(t_sha)
    );
}
