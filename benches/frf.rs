//! Criterion benchmark of the FRF stage (library only, in memory): H1, H2 and coherence for
//! 1 force + 8 responses, 20 hits of 65536 samples each, hits found on the force channel and
//! every hit checked, with the threads available and on one thread; then writing the result as
//! CSV (`--out`) and JSON (`--json`, to memory). The same job in scipy (and end to end through
//! `modalkit frf` on a WAV file) is benches/scipy/frf_vs_scipy.py. Throughput: samples (all
//! channels) per second for the estimate, numbers per second for the outputs.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use modalkit::frf::{FrfConfig, estimate};
use modalkit::{Channel, Recording, Source};

const FS: f64 = 51200.0;
const HITS: usize = 20;
const FRAME: usize = 65536;
const OUTPUTS: usize = 8;
/// 1 % pre-trigger, modalkit's default.
const PRE: usize = 655;
/// (natural frequency Hz, zeta) of the three modes in every response.
const MODES: [(f64, f64); 3] = [(180.0, 0.01), (730.0, 0.008), (2100.0, 0.005)];

/// Cheap deterministic noise in [-0.5, 0.5).
fn noise(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
}

/// The record of frf_vs_scipy.py: half-sine hits of 1 ms, three decaying modes per response.
fn record() -> Recording {
    let n = HITS * FRAME + 1000;
    let mut state = 1u64;
    let mut force: Vec<f64> = (0..n).map(|_| 0.003 * noise(&mut state)).collect();
    let mut resp: Vec<Vec<f64>> = (0..OUTPUTS)
        .map(|_| (0..n).map(|_| 0.0015 * noise(&mut state)).collect())
        .collect();
    let width = (0.001 * FS) as usize;
    for h in 0..HITS {
        let at = h * FRAME + PRE + 1;
        let amp = 100.0 * (1.0 + 0.1 * (h as f64).sin());
        for k in 0..width {
            force[at + k] += amp * (std::f64::consts::PI * (k as f64 + 0.5) / width as f64).sin();
        }
        for (o, x) in resp.iter_mut().enumerate() {
            for (i, v) in x.iter_mut().enumerate().take((h + 1) * FRAME).skip(at) {
                let t = (i - at) as f64 / FS;
                for (m, (f_n, zeta)) in MODES.iter().enumerate() {
                    let wn = 2.0 * std::f64::consts::PI * f_n;
                    let shape = ((o + 1) as f64 * (m + 1) as f64 * 0.3).cos();
                    *v += amp * 1e-2 * shape * (-zeta * wn * t).exp() * (wn * t).sin();
                }
            }
        }
    }
    let mut channels = vec![Channel::new("force", "N", force)];
    channels.extend(
        resp.into_iter()
            .enumerate()
            .map(|(o, x)| Channel::new(format!("acc{}", o + 1), "m/s^2", x)),
    );
    Recording::new(FS, channels, Source::default()).expect("equal channel lengths")
}

fn bench_impact(c: &mut Criterion) {
    let rec = record();
    let mut cfg = FrfConfig::new("force", "all");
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
