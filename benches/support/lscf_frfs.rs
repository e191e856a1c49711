//! The FRFs of the LSCF speed benchmarks (benches/lscf.rs, examples/lscf_speed.rs, and
//! benches/lscf_sdypy.py builds the same values): ten modes, eight outputs, receptance to a
//! force at output 0; lines 0, 0.25, .., 999.75 Hz. Included with `#[path]`.

use std::f64::consts::PI;

use num_complex::Complex64;

pub fn frfs() -> (Vec<f64>, Vec<Vec<Complex64>>) {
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
