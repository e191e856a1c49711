//! Criterion benchmark of the sampling checks on a record shaped like the frf benchmark's
//! (benches/scipy/frf_vs_scipy.py: 9 channels x 1.31 M samples at 51.2 kS/s, 20 hammer hits on
//! modes at 180, 730 and 2100 Hz): `check_recording` on the record in memory, and the same
//! checks streamed from a float32 WAV file while it is read (`CheckStream`).
//!
//! `cargo bench --bench checks`. The figures quoted in docs/sampling.md are CPU time measured
//! with `perf stat` (see there); criterion reports wall time.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use modalkit::io::{self, ReadOptions, WavEncoding};
use modalkit::sampling::{CheckConfig, CheckStream, check_recording};
#[path = "support/hammer_record.rs"]
mod hammer_record;
use hammer_record::record;

fn bench_checks(c: &mut Criterion) {
    let rec = record("g");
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
