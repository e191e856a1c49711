//! Read-stage benchmarks: streaming a 4-channel, 10-million-frame 24-bit WAV and a
//! 1-million-row CSV (time + 4 channels), as raw blocks and as the one-pass `info` summary,
//! plus hound's own sample iterator on the same WAV for comparison.
//!
//! The input files are generated on first use into `target/bench-data/` (not committed) and
//! kept, so the peak-memory check of `modalkit info` can run on the same files:
//!
//! ```text
//! cargo bench --bench read
//! /usr/bin/time -v target/release/modalkit info target/bench-data/pcm24-4ch-10M.wav
//! ```

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};

use modalkit::io::{self, DEFAULT_BLOCK_FRAMES, ReadOptions};
use modalkit::{Channel, Recording, Source};

/// The issue's sizes: 10 million frames of 4 channels at 24 bits, and 1 million CSV rows.
const WAV_FRAMES: usize = 10_000_000;
const WAV_CHANNELS: usize = 4;
const CSV_ROWS: usize = 1_000_000;
const SAMPLE_RATE_HZ: u32 = 51_200;

fn bench_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/bench-data");
    std::fs::create_dir_all(&dir).expect("create target/bench-data");
    dir
}

/// Deterministic test signal: a few tones per channel plus LCG noise, well inside full scale.
fn signal(c: usize, k: usize, state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6_364_136_223_846_793_005)
        .wrapping_add(1_442_695_040_888_963_407);
    let noise = ((*state >> 40) as f64 / (1u64 << 24) as f64) - 0.5;
    let t = k as f64 / f64::from(SAMPLE_RATE_HZ);
    0.4 * (2.0 * std::f64::consts::PI * (50.0 + 37.0 * c as f64) * t).sin() + 0.1 * noise
}

fn wav_file() -> PathBuf {
    let path = bench_dir().join("pcm24-4ch-10M.wav");
    if path.exists() {
        return path;
    }
    let spec = hound::WavSpec {
        channels: WAV_CHANNELS as u16,
        sample_rate: SAMPLE_RATE_HZ,
        bits_per_sample: 24,
        sample_format: hound::SampleFormat::Int,
    };
    let tmp = path.with_extension("tmp");
    let mut w = hound::WavWriter::create(&tmp, spec).expect("create bench WAV");
    let mut state = 1u64;
    let full = f64::from(1u32 << 23);
    for k in 0..WAV_FRAMES {
        for c in 0..WAV_CHANNELS {
            let code = (signal(c, k, &mut state) * full).round() as i32;
            w.write_sample(code).expect("write bench WAV");
        }
    }
    w.finalize().expect("finalize bench WAV");
    std::fs::rename(&tmp, &path).expect("rename bench WAV");
    path
}

fn csv_file() -> PathBuf {
    let path = bench_dir().join("4ch-1M-rows.csv");
    if path.exists() {
        return path;
    }
    let mut state = 7u64;
    let channels = (0..WAV_CHANNELS)
        .map(|c| {
            let samples = (0..CSV_ROWS).map(|k| signal(c, k, &mut state)).collect();
            Channel::new(format!("acc{}", c + 1), "g", samples)
        })
        .collect();
    let rec = Recording::new(f64::from(SAMPLE_RATE_HZ), channels, Source::default())
        .expect("bench recording");
    let tmp = path.with_extension("tmp");
    let mut file = std::fs::File::create(&tmp).expect("create bench CSV");
    io::write_csv(&rec, &mut file).expect("write bench CSV");
    std::fs::rename(&tmp, &path).expect("rename bench CSV");
    path
}

/// Streams every block and touches the samples; returns the frame count.
fn stream(path: &Path) -> u64 {
    let mut src = io::open(path, &ReadOptions::default()).expect("open");
    let mut block = vec![Vec::new(); src.info().channels.len()];
    let mut frames = 0u64;
    let mut acc = 0.0;
    loop {
        let n = src
            .read_block(&mut block, DEFAULT_BLOCK_FRAMES)
            .expect("read");
        if n == 0 {
            break;
        }
        frames += n as u64;
        acc += block[0][n - 1];
    }
    black_box(acc);
    frames
}

fn summarize(path: &Path) -> u64 {
    let mut src = io::open(path, &ReadOptions::default()).expect("open");
    io::summarize(src.as_mut()).expect("summarize").samples
}

/// hound's sample iterator into per-channel f64 blocks: what the fast path replaces.
fn hound_iter(path: &Path) -> u64 {
    let mut r = hound::WavReader::open(path).expect("hound open");
    let nch = usize::from(r.spec().channels);
    let k = 1.0 / f64::from(1u32 << 23);
    let mut block: Vec<Vec<f64>> = vec![Vec::with_capacity(DEFAULT_BLOCK_FRAMES); nch];
    let mut frames = 0u64;
    let mut acc = 0.0;
    for (i, s) in r.samples::<i32>().enumerate() {
        let c = i % nch;
        block[c].push(f64::from(s.expect("hound sample")) * k);
        if c + 1 == nch {
            frames += 1;
            if block[0].len() == DEFAULT_BLOCK_FRAMES {
                acc += block[0][0];
                block.iter_mut().for_each(Vec::clear);
            }
        }
    }
    black_box(acc);
    frames
}

fn read_benches(c: &mut Criterion) {
    let wav = wav_file();
    let csv = csv_file();
    assert_eq!(stream(&wav), WAV_FRAMES as u64);
    assert_eq!(stream(&csv), CSV_ROWS as u64);

    let mut g = c.benchmark_group("wav_pcm24_4ch_10M_frames");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(20))
        .throughput(Throughput::Elements(WAV_FRAMES as u64));
    g.bench_function("stream_blocks", |b| b.iter(|| stream(&wav)));
    g.bench_function("summarize_info", |b| b.iter(|| summarize(&wav)));
    g.bench_function("hound_sample_iterator", |b| b.iter(|| hound_iter(&wav)));
    g.finish();

    let mut g = c.benchmark_group("csv_4ch_1M_rows");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(20))
        .throughput(Throughput::Elements(CSV_ROWS as u64));
    g.bench_function("stream_blocks", |b| b.iter(|| stream(&csv)));
    g.bench_function("summarize_info", |b| b.iter(|| summarize(&csv)));
    g.finish();
}

criterion_group!(benches, read_benches);
criterion_main!(benches);
