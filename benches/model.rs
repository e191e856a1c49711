//! Model benchmarks: the eigen solution of a 200-DOF spring-mass chain (target: well under a
//! second), and hammer-test synthesis throughput.
//!
//! Run: `cargo bench --bench model`.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use modalkit::model::spring_mass_chain;
use modalkit::model::synth::{HammerTest, RandomTest, ResponseKind, hammer, random};

/// DOFs of the eigen benchmark (the target size).
const CHAIN_DOFS: usize = 200;

fn chain(n: usize) -> modalkit::model::Mdof {
    // Varying masses so the problem is not a textbook Toeplitz special case.
    let masses: Vec<f64> = (0..n).map(|i| 1.0 + 0.5 * ((i * 7) % 5) as f64).collect();
    spring_mass_chain(&masses, &vec![1e5; n], None).unwrap()
}

fn eigen(c: &mut Criterion) {
    let sys = chain(CHAIN_DOFS);
    let mut g = c.benchmark_group("mdof_eigen");
    g.sample_size(20);
    g.bench_function("chain_200_dof_modes", |b| {
        b.iter(|| black_box(sys.modes().unwrap()))
    });
    let damped = sys.clone().with_modal_damping(&[0.02]).unwrap();
    g.bench_function("chain_200_dof_modes_modal_damping", |b| {
        b.iter(|| black_box(damped.modes().unwrap()))
    });
    g.finish();
}

fn synthesis(c: &mut Criterion) {
    let sys = chain(10).with_modal_damping(&[0.02]).unwrap();
    let test = HammerTest {
        fs: 2048.0,
        response_dofs: (0..10).collect(),
        response_kind: ResponseKind::Acceleration,
        hits: 5,
        spacing_s: Some(4.0),
        ..HammerTest::default()
    };
    let samples = hammer(&sys, &test).unwrap().recording.len();
    let mut g = c.benchmark_group("synth");
    g.sample_size(10);
    g.throughput(Throughput::Elements((samples * 10) as u64));
    g.bench_function("hammer_10dof_5hits_20s_2048hz", |b| {
        b.iter(|| black_box(hammer(&sys, &test).unwrap()))
    });
    let rt = RandomTest {
        fs: 2048.0,
        duration_s: 60.0,
        response_dofs: (0..10).collect(),
        band_hz: [1.0, 800.0],
        ..RandomTest::default()
    };
    g.throughput(Throughput::Elements((2048 * 60 * 10) as u64));
    g.bench_function("random_10dof_60s_2048hz", |b| {
        b.iter(|| black_box(random(&sys, &rt).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, eigen, synthesis);
criterion_main!(benches);
