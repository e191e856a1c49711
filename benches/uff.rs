//! UFF reader benchmarks: a binary 58b file of 4 x 2^22 single-precision samples (the issue's
//! size, 64 MiB of data) and an ASCII 58 file of 4 x 2^18 samples (E13.5), parsed from memory
//! into a `UffFile` and then a `Recording`. Throughput is in bytes of file.
//!
//! `benches/uff_vs_pyuff.py` times pyuff on the same ASCII file (written to /tmp by
//! `examples/uff_read_time.rs --write`).

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};

use modalkit::io::uff::{self, ParseOptions, write};
use modalkit::{Channel, Recording, Source};

fn recording(n: usize) -> Recording {
    let channels = (0..4)
        .map(|c| {
            let s = (0..n)
                .map(|i| ((i as f64) * 0.001 * (c + 1) as f64).sin() * 3.0 + 0.1 * c as f64)
                .collect();
            Channel::new(format!("acc{c}"), "m/s^2", s)
        })
        .collect();
    Recording::new(51_200.0, channels, Source::default()).unwrap()
}

fn file(n: usize, binary: bool) -> Vec<u8> {
    let mut b = Vec::new();
    let opts = write::WriteOptions {
        binary,
        double: false,
    };
    write::write_recording(&recording(n), &opts, &mut b).unwrap();
    b
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("uff");
    g.sample_size(10).measurement_time(Duration::from_secs(8));
    let bin = file(1 << 22, true);
    g.throughput(Throughput::Bytes(bin.len() as u64));
    g.bench_function("58b_single_4x2^22_to_recording", |b| {
        b.iter(|| {
            let f = uff::parse(black_box(&bin), "b.uff", &ParseOptions::default()).unwrap();
            black_box(f.into_recording("b.uff").unwrap());
        })
    });
    drop(bin);
    let ascii = file(1 << 18, false);
    g.throughput(Throughput::Bytes(ascii.len() as u64));
    g.bench_function("58_ascii_single_4x2^18_to_recording", |b| {
        b.iter(|| {
            let f = uff::parse(black_box(&ascii), "a.uff", &ParseOptions::default()).unwrap();
            black_box(f.into_recording("a.uff").unwrap());
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
