//! Criterion benchmark of the FRF stage (library only, in memory): H1, H2 and coherence for
//! 1 force + 8 responses, 20 hits of 65536 samples each, hits found on the force channel and
//! every hit checked, with the threads available and on one thread; then writing the result as
//! CSV (`--out`) and JSON (`--json`, to memory). The same job in scipy (and end to end through
//! `modalkit frf` on a WAV file) is benches/scipy/frf_vs_scipy.py. Throughput: samples (all
//! channels) per second for the estimate, numbers per second for the outputs.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use modalkit::frf::{self, FrfConfig, estimate};
#[path = "support/hammer_record.rs"]
mod hammer_record;
use hammer_record::{FRAME, FS, HITS, PRE, record};

fn bench_impact(c: &mut Criterion) {
    let rec = record("m/s^2");
    let mut cfg = FrfConfig::new("force", frf::OutputSelection::All);
    cfg.frame_s = Some(FRAME as f64 / FS);
    cfg.pretrigger_s = Some(PRE as f64 / FS);
    let r = estimate(&rec, &cfg).expect("the bench record has 20 clean hits");
    assert_eq!(r.averages, HITS, "{:?}", r.hits);
    let mut g = c.benchmark_group("frf_impact");
    g.sample_size(10);
    g.throughput(Throughput::Elements(
        (rec.len() * rec.channels.len()) as u64,
    ));
    // Threads as available (2 on the team machine), then forced onto one for the comparison.
    g.bench_function("h1_1force_8resp_20hits_64k", |b| {
        b.iter(|| estimate(black_box(&rec), &cfg).expect("estimate"))
    });
    let mut serial = cfg.clone();
    serial.threads = Some(1);
    g.bench_function("h1_1force_8resp_20hits_64k_1thread", |b| {
        b.iter(|| estimate(black_box(&rec), &serial).expect("estimate"))
    });
    g.finish();

    // Writing the result: 32769 lines x (1 + 8 x 6) numbers.
    let mut g = c.benchmark_group("frf_output");
    g.sample_size(10);
    g.throughput(Throughput::Elements(
        (r.frequency_hz.len() * (1 + 6 * r.outputs.len())) as u64,
    ));
    g.bench_function("csv_8_outputs_32769_lines", |b| {
        b.iter(|| black_box(&r).to_csv())
    });
    g.bench_function("json_8_outputs_32769_lines", |b| {
        b.iter(|| {
            let mut out = Vec::new();
            serde_json::to_writer_pretty(&mut out, &black_box(&r).json_fields())
                .expect("JSON to memory");
            out
        })
    });
    g.finish();
}

criterion_group!(benches, bench_impact);
criterion_main!(benches);
