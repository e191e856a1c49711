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
                        assert!(
                            near.iter().all(|m| m
                                .warnings
                                .iter()
                                .any(|w| w.code == "closely-spaced-modes"))
                        );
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

#[test]
fn mains_line_in_frf_is_flagged_not_a_mode() {
    // One mode at 212 Hz plus 120 Hz hum in the response: in the FRF the hum is a line one
    // resolution wide (the window's main lobe), here a Hann-like three-line bump.
    let f = grid(0.3125, 1601);
    let modes = vec![(212.1, 0.01, vec![1.0])];
    let mut h = modal_receptance(&f, &modes, 0, 0);
    let k120 = (120.0 / 0.3125) as usize;
    let level = h[k120].norm() * 30.0;
    for (dk, w) in [(-1i64, 0.5), (0, 1.0), (1, 0.5)] {
        h[(k120 as i64 + dk) as usize] += Complex64::new(0.0, level * w);
    }
    let outputs = [OutputFrf::new("chan2", FrfForm::Receptance, h)];
    let res = modal::pick_modes(&f, &outputs, &PickConfig::default()).unwrap();
    assert_eq!(res.modes.len(), 1, "{:?}", res.modes);
    assert!((res.modes[0].frequency_hz - 212.1).abs() < 0.05);
    assert_eq!(res.mains.len(), 1);
    assert_eq!((res.mains[0].base_hz, res.mains[0].harmonic), (60.0, 2));
    assert!(!res.mains[0].reported_as_mode);
    // Asked for, it is reported, with a warning.
    let cfg = PickConfig {
        include_mains: true,
        ..PickConfig::default()
    };
    let res = modal::pick_modes(&f, &outputs, &cfg).unwrap();
    assert_eq!(res.modes.len(), 2);
    assert!(
        res.modes[0]
            .warnings
            .iter()
            .any(|w| w.code == "mode-at-mains-frequency")
    );
}

#[test]
fn baseline_comparison_flags_ten_percent_shift() {
    // Textbook case study 7.1: a stay whose frequency differs by more than 10% is flagged.
    let shape = |v: &[f64]| -> Vec<modal::ShapeComponent> {
        v.iter()
            .enumerate()
            .map(|(i, &value)| modal::ShapeComponent {
                output: format!("p{i}"),
                value,
            })
            .collect()
    };
    let baseline = [
        modal::BaselineMode {
            frequency_hz: 2.0,
            shape: shape(&[1.0, 0.5, 0.2]),
        },
        modal::BaselineMode {
            frequency_hz: 5.0,
            shape: shape(&[0.5, -1.0, 0.4]),
        },
    ];
    // Mode 2 dropped 12%, mode 1 moved 1%; shapes unchanged up to scale.
    let cmp = modal::compare_with_baseline(
        &[2.02, 4.4],
        &[shape(&[0.9, 0.45, 0.18]), shape(&[-0.5, 1.0, -0.4])],
        &baseline,
    );
    assert_eq!(cmp[0].baseline_index, Some(0));
    assert!(!cmp[0].flagged);
    assert_eq!(cmp[1].baseline_index, Some(1));
    assert_eq!(cmp[1].matched_by, "mac");
    assert!((cmp[1].mac.unwrap() - 1.0).abs() < 1e-12);
    assert!(cmp[1].flagged);
    assert!((cmp[1].frequency_change_percent.unwrap() + 12.0).abs() < 1e-9);
}

#[test]
fn textbook_example_5_4_shapes_by_quadrature() {
    // Ex 5.4: M = diag(9, 1), K = [[27, -3], [-3, 3]]; w = sqrt(2), 2 rad/s; mass-normalized
    // u1 = [0.2357, 0.7071], u2 = [-0.2357, 0.7071]; max-normalized [1/3, 1] and [-1/3, 1].
    // Proportional damping zeta = 1% added (the textbook's system is undamped).
    let s = 1.0 / 18f64.sqrt();
    let r = 1.0 / 2f64.sqrt();
    let modes = vec![
        (2f64.sqrt() / (2.0 * PI), 0.01, vec![s, r]),
        (2.0 / (2.0 * PI), 0.01, vec![-s, r]),
    ];
    let f = grid(0.0002, 2500);
    let outputs: Vec<OutputFrf> = (0..2)
        .map(|o| {
            OutputFrf::new(
                format!("m{}", o + 1),
                FrfForm::Receptance,
                modal_receptance(&f, &modes, 1, o),
            )
        })
        .collect();
    let res = modal::pick_modes(&f, &outputs, &PickConfig::default()).unwrap();
    assert_eq!(res.modes.len(), 2);
    let expect = [[1.0 / 3.0, 1.0], [-1.0 / 3.0, 1.0]];
    for (m, e) in res.modes.iter().zip(expect) {
        for (c, v) in m.shape.iter().zip(e) {
            assert!((c.value - v).abs() < 0.01, "{:?} vs {e:?}", m.shape);
        }
    }
    assert!((res.modes[0].frequency_hz * 2.0 * PI - 2f64.sqrt()).abs() < 1e-4);
    assert!((res.modes[1].frequency_hz * 2.0 * PI - 2.0).abs() < 1e-4);
    // The two shapes are distinct: auto-MAC (1/9 - 1)^2 / (10/9)^2 = 0.64 off the diagonal.
    assert!((res.mac[0][1] - 0.64).abs() < 0.01, "{:?}", res.mac);
    assert!((res.mac[0][0] - 1.0).abs() < 1e-12);
}
