//! Criterion benchmarks of the spectral engine (library only; the end-to-end comparison with
//! scipy is benches/scipy/psd_vs_scipy.sh). Throughput is reported in samples per second.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use modalkit::spectral::{
    CorrelationConfig, Precision, WelchAnalyzer, WelchConfig, autocorrelation, spectrogram, welch,
};

/// Deterministic test signal (a tone plus a cheap pseudo-random sequence), no I/O.
fn signal(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
    (0..n)
        .map(|i| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let noise = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            (0.01 * i as f64).sin() + noise
        })
        .collect()
}

fn bench_welch(c: &mut Criterion) {
    let n = 1 << 20;
    let x = signal(n, 1);
    let mut g = c.benchmark_group("welch");
    g.throughput(Throughput::Elements(n as u64));
    for nperseg in [1024usize, 4096, 16384] {
        let cfg = WelchConfig::new(nperseg);
        g.bench_with_input(BenchmarkId::new("hann_50pct", nperseg), &cfg, |b, cfg| {
            b.iter(|| welch(black_box(&x), 51200.0, cfg).unwrap())
        });
    }
    g.finish();
}

/// One pass over 4 channels for all 4 auto and 6 cross spectra, against 1 channel.
fn bench_csd_matrix(c: &mut Criterion) {
    let n = 1 << 20;
    let chans: Vec<Vec<f64>> = (0..4).map(|k| signal(n, k + 10)).collect();
    let cfg = WelchConfig::new(4096);
    let mut g = c.benchmark_group("csd_matrix");
    g.throughput(Throughput::Elements(n as u64));
    g.bench_function("1ch_psd", |b| {
        b.iter(|| {
            let mut a = WelchAnalyzer::new(51200.0, 1, &cfg).unwrap();
            a.push(black_box(&chans[0])).unwrap();
            a.finish().unwrap()
        })
    });
    g.bench_function("4ch_all_pairs", |b| {
        b.iter(|| {
            let mut a = WelchAnalyzer::new(51200.0, 4, &cfg)
                .unwrap()
                .with_all_pairs()
                .unwrap();
            a.push_channels(black_box(&chans)).unwrap();
            a.finish().unwrap()
        })
    });
    g.finish();
}

fn bench_streaming_blocks(c: &mut Criterion) {
    let n = 1 << 20;
    let x = signal(n, 3);
    let cfg = WelchConfig::new(4096);
    let mut g = c.benchmark_group("welch_streaming");
    g.throughput(Throughput::Elements(n as u64));
    for block in [1000usize, 65536] {
        g.bench_with_input(BenchmarkId::new("block", block), &block, |b, &block| {
            b.iter(|| {
                let mut a = WelchAnalyzer::new(51200.0, 1, &cfg).unwrap();
                for chunk in x.chunks(block) {
                    a.push(black_box(chunk)).unwrap();
                }
                a.finish().unwrap()
            })
        });
    }
    // The same stream with the segments transformed on 2 threads (as `modalkit psd` does).
    g.bench_function("block_65536_threads_2", |b| {
        b.iter(|| {
            let mut a = WelchAnalyzer::new(51200.0, 1, &cfg)
                .unwrap()
                .with_threads(2);
            for chunk in x.chunks(65536) {
                a.push(black_box(chunk)).unwrap();
            }
            a.finish().unwrap()
        })
    });
    // Single precision on one thread: two segments per complex FFT (float32 input's path).
    g.bench_function("block_65536_f32", |b| {
        b.iter(|| {
            let mut a = WelchAnalyzer::new(51200.0, 1, &cfg)
                .unwrap()
                .with_precision(Precision::F32);
            for chunk in x.chunks(65536) {
                a.push(black_box(chunk)).unwrap();
            }
            a.finish().unwrap()
        })
    });
    g.finish();
}

fn bench_correlation_and_spectrogram(c: &mut Criterion) {
    let n = 1 << 18;
    let x = signal(n, 4);
    let mut g = c.benchmark_group("other");
    g.throughput(Throughput::Elements(n as u64));
    g.bench_function("autocorrelation_full", |b| {
        b.iter(|| autocorrelation(black_box(&x), 51200.0, &CorrelationConfig::default()).unwrap())
    });
    g.bench_function("spectrogram_1024", |b| {
        b.iter(|| spectrogram(black_box(&x), 51200.0, &WelchConfig::new(1024)).unwrap())
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench_welch, bench_csd_matrix, bench_streaming_blocks, bench_correlation_and_spectrogram
}
criterion_main!(benches);
