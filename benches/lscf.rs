//! LSCF benchmark: poles and stabilization at orders 2, 4, .., 100 on 8 FRFs x 4000 lines (the
//! issue's target size), the same FRFs and orders as `benches/lscf_sdypy.py` times in
//! sdypy-EMA's `get_poles`.
//!
//! Run: `cargo bench --bench lscf`, then `/work/venv/bin/python benches/lscf_sdypy.py`.

use std::f64::consts::PI;
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use modalkit::modal::lscf::{FrfRows, LscfConfig, lscf};
use modalkit::modal::{StabilizationConfig, stabilize};
use num_complex::Complex64;

/// Ten modes, eight outputs, receptance to a force at output 0; lines 0, 0.25, .., 999.75 Hz.
/// `benches/lscf_sdypy.py` builds the same values.
fn frfs() -> (Vec<f64>, Vec<Vec<Complex64>>) {
    let f: Vec<f64> = (0..4000).map(|k| k as f64 * 0.25).collect();
    let rows = (0..8)
        .map(|o| {
            f.iter()
                .map(|&fk| {
                    let w = 2.0 * PI * fk;
                    (0..10)
                        .map(|r| {
                            let fr = 60.0 + 90.0 * r as f64;
                            let (wr, z) = (2.0 * PI * fr, 0.01 + 0.002 * r as f64);
                            let phi = |i: usize| (((i + 1) * (r + 1)) as f64 * PI / 9.0).sin();
                            Complex64::new(phi(o) * phi(0), 0.0)
                                / Complex64::new(wr * wr - w * w, 2.0 * z * wr * w)
                        })
                        .sum()
                })
                .collect()
        })
        .collect();
    (f, rows)
}

fn bench(c: &mut Criterion) {
    let (f, rows) = frfs();
    let frf = FrfRows {
        frequency_hz: &f,
        rows: &rows,
        references: 1,
        weights: None,
    };
    let config = LscfConfig {
        band_hz: None,
        orders: (2..=100).step_by(2).collect(),
    };
    let mut g = c.benchmark_group("lscf");
    g.sample_size(10);
    g.bench_function("orders_2_100_8frf_4000lines_poles_and_stabilization", |b| {
        b.iter(|| {
            let res = lscf(&frf, &config).unwrap();
            black_box(stabilize(&res.orders, &StabilizationConfig::default()))
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
