//! OMA benchmarks on the real 4-channel operational record (222,400 samples per channel at
//! 3200 Hz): SSI-cov with 40 block rows and orders 2..80 (poles, stabilization and clustering,
//! the settings `benches/oma_vs_pyoma2.py` gives pyOMA2), its parts (correlations, the
//! Hankel SVD, the order sweep), the streamed correlations of the report, and FDD (spectral
//! matrix and singular values).
//!
//! Run: `cargo bench --bench oma`, then `/work/venv/bin/python benches/oma_vs_pyoma2.py`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use modalkit::modal::{ClusterConfig, PickConfig, StabilizationConfig};
use modalkit::oma::correlation::CorrelationStream;
use modalkit::oma::fdd::{FddConfig, fdd, spectral_matrix};
use modalkit::oma::select::from_ssi;
use modalkit::oma::ssi::{SsiConfig, correlations, from_hankel, hankel, ssi_cov};
use modalkit::spectral::WelchConfig;

const REAL: &str = "tests/data/real/pyuff_operational_4ch/operational_4ch.wav";

fn record() -> (Vec<Vec<f64>>, f64, Vec<String>) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(REAL);
    let (rec, _) = modalkit::io::read(&path, &Default::default()).expect("the real record");
    let names = rec.channels.iter().map(|c| c.name.clone()).collect();
    let fs = rec.sample_rate_hz;
    (
        rec.channels.into_iter().map(|c| c.samples).collect(),
        fs,
        names,
    )
}

fn bench(c: &mut Criterion) {
    let (x, fs, names) = record();
    let cfg = SsiConfig::default();
    assert_eq!((cfg.block_rows, cfg.orders), (40, (2, 80)));
    let mut g = c.benchmark_group("oma");
    g.sample_size(10);
    g.bench_function(
        "ssi_cov_real_4ch_222400_br40_orders_2_80_with_selection",
        |b| {
            b.iter(|| {
                let res = ssi_cov(&x, fs, &cfg).unwrap();
                black_box(from_ssi(
                    &res,
                    &names,
                    &StabilizationConfig::default(),
                    &ClusterConfig::default(),
                ))
            })
        },
    );
    let refs: Vec<usize> = (0..x.len()).collect();
    g.bench_function("ssi_part_correlations_fft", |b| {
        b.iter(|| black_box(correlations(&x, &refs, 2 * cfg.block_rows).unwrap()))
    });
    g.bench_function("ssi_part_correlations_streamed", |b| {
        b.iter(|| {
            let mut s = CorrelationStream::new(x.len(), &refs, 2 * cfg.block_rows).unwrap();
            for start in (0..x[0].len()).step_by(1 << 14) {
                let end = (start + (1 << 14)).min(x[0].len());
                let blocks: Vec<&[f64]> = x.iter().map(|c| &c[start..end]).collect();
                s.push(&blocks).unwrap();
            }
            black_box(s.finish().unwrap())
        })
    });
    let corr = correlations(&x, &refs, 2 * cfg.block_rows).unwrap();
    let h = hankel(&corr, x.len(), refs.len(), cfg.block_rows);
    g.bench_function("ssi_part_hankel_svd_160x160_nalgebra", |b| {
        b.iter(|| black_box(h.clone().svd(true, false)))
    });
    g.bench_function("ssi_part_svd_and_order_sweep", |b| {
        b.iter(|| {
            black_box(
                from_hankel(
                    &h,
                    x.len(),
                    cfg.block_rows,
                    fs,
                    &cfg,
                    refs.clone(),
                    x[0].len(),
                )
                .unwrap(),
            )
        })
    });
    g.bench_function("fdd_real_4ch_nperseg_16384", |b| {
        b.iter(|| {
            let m = spectral_matrix(&x, fs, &WelchConfig::new(16384)).unwrap();
            black_box(
                fdd(
                    &m,
                    &names,
                    &FddConfig {
                        peaks: PickConfig::default(),
                    },
                )
                .unwrap(),
            )
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
