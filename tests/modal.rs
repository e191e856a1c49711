//! Peak picking against analytic FRFs, synthesized hammer tests and a real impact record.

use std::f64::consts::PI;

use modalkit::modal::{self, FrfForm, OutputFrf, PickConfig};
use num_complex::Complex64;
use rand_core::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// Receptance H_jk(w) = sum_r phi_jr phi_kr / (w_r^2 - w^2 + 2 j zeta_r w_r w) of a system
/// given by its mass-normalized modes (modal superposition, textbook 5.8).
fn modal_receptance(
    f_hz: &[f64],
    modes: &[(f64, f64, Vec<f64>)],
    input: usize,
    output: usize,
) -> Vec<Complex64> {
    f_hz.iter()
        .map(|&f| {
            let w = 2.0 * PI * f;
            modes
                .iter()
                .map(|(fr, z, phi)| {
                    let wr = 2.0 * PI * fr;
                    Complex64::new(phi[output] * phi[input], 0.0)
                        / Complex64::new(wr * wr - w * w, 2.0 * z * wr * w)
                })
                .sum()
        })
        .collect()
}

fn grid(df: f64, n: usize) -> Vec<f64> {
    (0..n).map(|k| k as f64 * df).collect()
}

/// Complex Gaussian noise of relative size `rel` of each FRF's median magnitude.
fn add_noise(h: &mut [Complex64], rel: f64, rng: &mut Pcg64) {
    let mut mags: Vec<f64> = h.iter().map(|v| v.norm()).collect();
    mags.sort_by(|a, b| a.total_cmp(b));
    let scale = rel * mags[mags.len() / 2];
    for v in h.iter_mut() {
        *v += Complex64::new(gauss(rng), gauss(rng)) * scale;
    }
}

fn gauss(rng: &mut Pcg64) -> f64 {
    // Box-Muller from two uniforms in (0, 1].
    let u1 = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 + f64::EPSILON;
    let u2 = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

fn to_accelerance(f: &[f64], h: Vec<Complex64>) -> Vec<Complex64> {
    f.iter()
        .zip(h)
        .map(|(&f, v)| v * -(2.0 * PI * f).powi(2))
        .collect()
}

#[test]
fn analytic_three_modes_with_noise() {
    let modes = vec![
        (12.0, 0.02, vec![0.3, 0.6, 0.8]),
        (31.0, 0.015, vec![0.7, 0.3, -0.6]),
        (47.0, 0.01, vec![0.6, -0.7, 0.3]),
    ];
    let f = grid(0.02, 3000);
    let mut rng = Pcg64::seed_from_u64(7);
    let outputs: Vec<OutputFrf> = (0..3)
        .map(|o| {
            let mut h = to_accelerance(&f, modal_receptance(&f, &modes, 0, o));
            add_noise(&mut h, 0.01, &mut rng);
            OutputFrf::new(format!("x{}", o + 1), FrfForm::Accelerance, h)
        })
        .collect();
    let res = modal::pick_modes(&f, &outputs, &PickConfig::default()).unwrap();
    for m in &res.modes {
        eprintln!(
            "{:.4} {:?} zeta {:?} fit {:?} {:?} {:?}",
            m.frequency_hz, m.method, m.zeta, m.zeta_fit, m.shape, m.warnings
        );
    }
    assert_eq!(res.modes.len(), 3);
    for (m, (fr, z, phi)) in res.modes.iter().zip(&modes) {
        assert!(
            (m.frequency_hz - fr).abs() / fr < 1e-3,
            "{} vs {fr}",
            m.frequency_hz
        );
        let zh = m.zeta.unwrap();
        assert!((zh - z).abs() / z < 0.1, "zeta {zh} vs {z}");
        let shape: Vec<f64> = m.shape.iter().map(|c| c.value).collect();
        let mac = modal::mac(&shape, phi).unwrap();
        assert!(mac > 0.99, "MAC {mac}");
    }
}

/// Codes that say a peak may hold more than one mode.
const MERGE_WARNINGS: [&str; 3] = [
    "possible-merged-modes",
    "shape-changes-across-peak",
    "sdof-fit-poor",
];

#[test]
fn close_modes_one_percent_apart_are_resolved_or_warned() {
    let f = grid(0.05, 4000);
    let mut rng = Pcg64::seed_from_u64(11);
    for zeta in [0.001, 0.002, 0.005, 0.01, 0.02] {
        for n_out in [1usize, 2, 3] {
            let modes = vec![
                (100.0, zeta, vec![0.6, 0.8, 0.5]),
                (101.0, zeta, vec![0.7, -0.4, 0.6]),
            ];
            let outputs: Vec<OutputFrf> = (0..n_out)
                .map(|o| {
                    let mut h = to_accelerance(&f, modal_receptance(&f, &modes, 0, o));
                    add_noise(&mut h, 0.002, &mut rng);
                    OutputFrf::new(format!("x{}", o + 1), FrfForm::Accelerance, h)
                })
                .collect();
            let res = modal::pick_modes(&f, &outputs, &PickConfig::default()).unwrap();
            let near: Vec<_> = res
                .modes
                .iter()
                .filter(|m| (m.frequency_hz - 100.5).abs() < 5.0)
                .collect();
            let codes: Vec<&str> = near
                .iter()
                .flat_map(|m| m.warnings.iter().map(|w| w.code.as_str()))
                .chain(res.warnings.iter().map(|w| w.code.as_str()))
                .collect();
            eprintln!(
                "zeta {zeta} outputs {n_out}: {:?} {codes:?}",
                near.iter().map(|m| m.frequency_hz).collect::<Vec<_>>()
            );
            match near.len() {
                2 => {
                    // Resolved. Within 3 half-power bandwidths the pair must also be flagged.
                    let bandwidths = 1.0 / (2.0 * zeta * 100.5);
                    if bandwidths < 2.8 {
                        assert!(near.iter().all(|m| m
                            .warnings
                            .iter()
                            .any(|w| w.code == "closely-spaced-modes")));
                    }
                    assert!((near[0].frequency_hz - 100.0).abs() < 0.1);
                    assert!((near[1].frequency_hz - 101.0).abs() < 0.1);
                }
                1 => assert!(
                    codes.iter().any(|c| MERGE_WARNINGS.contains(c)),
                    "zeta {zeta}, {n_out} outputs: one mode without a merge warning: {codes:?}"
                ),
                k => panic!("zeta {zeta}, {n_out} outputs: {k} modes near 100.5 Hz"),
            }
        }
    }
}
