//! Criterion benchmark of the sampling checks on a record shaped like the frf benchmark's
//! (benches/scipy/frf_vs_scipy.py: 9 channels x 1.31 M samples at 51.2 kS/s, 20 hammer hits on
//! modes at 180, 730 and 2100 Hz): `check_recording` on the record in memory, and the same
//! checks streamed from a float32 WAV file while it is read (`CheckStream`).
//!
//! `cargo bench --bench checks`. The figures quoted in docs/sampling.md are CPU time measured
//! with `perf stat` (see there); criterion reports wall time.

use std::f64::consts::PI;
use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use modalkit::io::{self, ReadOptions, WavEncoding};
use modalkit::sampling::{CheckConfig, CheckStream, check_recording};
use modalkit::{Channel, Recording, Source};

const FS: f64 = 51200.0;
const HITS: usize = 20;
const FRAME: usize = 65536;
const OUTPUTS: usize = 8;
const MODES: [(f64, f64); 3] = [(180.0, 0.01), (730.0, 0.008), (2100.0, 0.005)];

/// Cheap deterministic noise in [-0.5, 0.5).
fn noise(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
}

fn record() -> Recording {
    let n = HITS * FRAME + 1000;
    let mut s = 1u64;
    let width = (0.001 * FS) as usize;
    let mut force: Vec<f64> = (0..n).map(|_| 0.003 * noise(&mut s)).collect();
    let mut resp: Vec<Vec<f64>> = (0..OUTPUTS)
        .map(|_| (0..n).map(|_| 0.0015 * noise(&mut s)).collect())
        .collect();
    for h in 0..HITS {
        let at = h * FRAME + 656;
        let amp = 100.0 * (1.0 + 0.1 * (h as f64).sin());
        for k in 0..width {
            force[at + k] += amp * (PI * (k as f64 + 0.5) / width as f64).sin();
        }
        for (o, r) in resp.iter_mut().enumerate() {
            for (k, &(f, z)) in MODES.iter().enumerate() {
                let wn = 2.0 * PI * f;
                let shape = ((o + 1) as f64 * (k + 1) as f64 * 0.3).cos();
                for (i, v) in r[at..(h + 1) * FRAME].iter_mut().enumerate() {
                    let t = i as f64 / FS;
                    *v += amp * 1e-2 * shape * (-z * wn * t).exp() * (wn * t).sin();
                }
            }
        }
    }
    let mut channels = vec![Channel::new("force", "N", force)];
    channels.extend(
        resp.into_iter()
            .enumerate()
            .map(|(o, x)| Channel::new(format!("acc{}", o + 1), "g", x)),
    );
    Recording::new(FS, channels, Source::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn bench_checks(c: &mut Criterion) {
    let rec = record();
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let wav = dir.path().join("hammer.wav");
    io::write_wav(&rec, &wav, WavEncoding::Float32).unwrap_or_else(|e| panic!("{e}"));
    let cfg = CheckConfig::default();
    let mut g = c.benchmark_group("checks");
    g.sample_size(10);
    g.throughput(Throughput::Elements(
        (rec.len() * rec.channels.len()) as u64,
    ));
    g.bench_function("check_recording_9ch_1.31M", |b| {
        b.iter(|| check_recording(black_box(&rec), &cfg, &[]).unwrap_or_else(|e| panic!("{e}")))
    });
    g.bench_function("stream_wav_read_and_check_9ch_1.31M", |b| {
        b.iter(|| {
            let mut src = io::open(&wav, &ReadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
            let mut checks =
                CheckStream::for_stream(src.info(), &cfg).unwrap_or_else(|e| panic!("{e}"));
            let mut block = vec![Vec::new(); src.info().channels.len()];
            while src
                .read_block(&mut block, io::DEFAULT_BLOCK_FRAMES)
                .unwrap_or_else(|e| panic!("{e}"))
                > 0
            {
                checks.push(&block).unwrap_or_else(|e| panic!("{e}"));
            }
            checks
                .finish(&src.warnings())
                .unwrap_or_else(|e| panic!("{e}"))
        })
    });
    g.finish();
}

criterion_group!(benches, bench_checks);
criterion_main!(benches);
