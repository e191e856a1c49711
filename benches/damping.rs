//! Damping benchmark: the whole free-decay analysis (`damping::analyse_decay`: mode spectrum,
//! baseline, peaks, ln|peak| fit, time-domain least-squares fit, Hilbert envelope, amplitude
//! table, half-power) on a realistic record: an accelerometer ringing down at 23.4 Hz with
//! zeta = 0.012, 10 s at 10 kHz (100 000 samples), about 37 dB SNR, with an offset and a drift;
//! also with a band-pass around the mode (`--band`). No speed target in the issue: measured.
//!
//! Run: `cargo bench --bench damping`. The same record for the command:
//! `modalkit synth decay --freq 23.4 --zeta 0.012 --kind acceleration --noise 0.3 --fs 10000
//! --duration 10 --seed 3 --out decay_10k.csv`, then `modalkit damping decay_10k.csv --json`.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use modalkit::damping::{DecayConfig, analyse_decay};
use modalkit::model::Sdof;
use modalkit::model::synth::{Acquisition, DecayRecord, ResponseKind, sdof_decay};

/// Sample rate and duration of the benchmark record.
const FS: f64 = 10_000.0;
const DURATION_S: f64 = 10.0;

fn record() -> Vec<f64> {
    let s = Sdof::from_natural_frequency(23.4, 0.012, 1.0).unwrap();
    let acq = Acquisition {
        noise_rms: 0.3,
        ..Default::default()
    };
    let mut x = sdof_decay(
        &s,
        1e-3,
        0.0,
        &DecayRecord {
            kind: ResponseKind::Acceleration,
            fs: FS,
            duration_s: DURATION_S,
        },
        &acq,
        3,
    )
    .unwrap()
    .recording
    .channels
    .remove(0)
    .samples;
    // An accelerometer's offset and a slow thermal drift.
    let n = x.len() as f64;
    for (i, v) in x.iter_mut().enumerate() {
        *v += 0.8 + 0.5 * i as f64 / n;
    }
    x
}

fn decay(c: &mut Criterion) {
    let x = record();
    let mut g = c.benchmark_group("damping_decay");
    g.sample_size(10);
    g.throughput(Throughput::Elements(x.len() as u64));
    g.bench_function("analyse_decay_10s_10khz", |b| {
        b.iter(|| black_box(analyse_decay(black_box(&x), FS, &DecayConfig::default()).unwrap()))
    });
    let band = DecayConfig {
        band_hz: Some((15.0, 35.0)),
        ..DecayConfig::default()
    };
    g.bench_function("analyse_decay_10s_10khz_band", |b| {
        b.iter(|| black_box(analyse_decay(black_box(&x), FS, &band).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, decay);
criterion_main!(benches);
