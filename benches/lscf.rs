//! LSCF benchmark: poles and stabilization at orders 2, 4, .., 100 on 8 FRFs x 4000 lines (the
//! issue's target size), the same FRFs and orders as `benches/lscf_sdypy.py` times in
//! sdypy-EMA's `get_poles`.
//!
//! Run: `cargo bench --bench lscf`. The ratio against sdypy-EMA comes from
//! `benches/lscf_vs_sdypy.py` (paired runs of examples/lscf_speed.rs and benches/lscf_sdypy.py).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use modalkit::modal::lscf::{FrfRows, LscfConfig, lscf};
use modalkit::modal::{StabilizationConfig, stabilize};

#[path = "support/lscf_frfs.rs"]
mod lscf_frfs;
use lscf_frfs::frfs;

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
