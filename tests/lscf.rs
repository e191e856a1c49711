//! Multi-mode fitting (LSCF + stabilization + clustering + LSFD) on FRF sets synthesized from
//! the models module, with and without noise, and against peak picking on a close pair.

use std::f64::consts::PI;

use modalkit::modal::fit::{FitConfig, FitResult, fit_modes};
use modalkit::modal::lscf::FrfRows;
use modalkit::modal::{self, FrfForm, ModalFrf, PickConfig, mac};
use modalkit::model::Mdof;
use nalgebra::DMatrix;
use num_complex::Complex64;
use rand_core::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// A system with unit mass matrix and the given natural frequencies (Hz), shapes the columns
/// of a fixed orthogonal matrix, and modal damping.
fn system(freqs: &[f64], zetas: &[f64]) -> Mdof {
    let n = freqs.len();
    // Orthogonal Q from a QR of a fixed well-conditioned matrix.
    let a = DMatrix::from_fn(n, n, |i, j| {
        1.0 + ((i * 7 + j * 3) % 5) as f64 * 0.3 + if i == j { 1.0 } else { 0.0 }
    });
    let q = a.qr().q();
    let lam = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
        n,
        freqs.iter().map(|f| (2.0 * PI * f).powi(2)),
    ));
    let k = &q * lam * q.transpose();
    let k = (&k + k.transpose()) * 0.5;
    Mdof::new(DMatrix::identity(n, n), k, None)
        .unwrap()
        .with_modal_damping(zetas)
        .unwrap()
}

struct Set {
    f: Vec<f64>,
    rows: Vec<Vec<Complex64>>,
    names: Vec<String>,
    truth_f: Vec<f64>,
    truth_zeta: Vec<f64>,
    truth_shapes: Vec<Vec<f64>>,
}

/// Accelerances of every DOF to a force at DOF 0, on 0..fmax with `df`, with complex Gaussian
/// noise of `noise` times |H| on every line.
fn frf_set(sys: &Mdof, df: f64, fmax: f64, noise: f64, seed: u64) -> Set {
    let modes = sys.modes().unwrap();
    let n = sys.dofs();
    let f: Vec<f64> = (0..=(fmax / df).round() as usize)
        .map(|k| k as f64 * df)
        .collect();
    let mut rng = Pcg64::seed_from_u64(seed);
    let rows: Vec<Vec<Complex64>> = (0..n)
        .map(|o| {
            f.iter()
                .map(|&fk| {
                    let h = sys.frf(2.0 * PI * fk, o, 0, FrfForm::Accelerance).unwrap();
                    h + Complex64::new(gauss(&mut rng), gauss(&mut rng)) * (noise * h.norm())
                })
                .collect()
        })
        .collect();
    Set {
        f,
        rows,
        names: (0..n).map(|o| format!("x{}", o + 1)).collect(),
        truth_f: modes.natural_frequency_hz.clone(),
        truth_zeta: modes.zeta.iter().map(|z| z.unwrap()).collect(),
        truth_shapes: (0..n)
            .map(|r| modes.mass_normalized.column(r).iter().copied().collect())
            .collect(),
    }
}

fn gauss(rng: &mut Pcg64) -> f64 {
    let u1 = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 + f64::EPSILON;
    let u2 = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

fn fit(set: &Set, band: (f64, f64)) -> FitResult {
    let frf = FrfRows {
        frequency_hz: &set.f,
        rows: &set.rows,
        references: 1,
        weights: None,
    };
    let config = FitConfig {
        band_hz: Some(band),
        orders: (2, 40),
        driving_point: Some((0, 0)),
        ..Default::default()
    };
    fit_modes(&frf, FrfForm::Accelerance, &set.names, &config).unwrap()
}

fn check(set: &Set, res: &FitResult, zeta_tol: f64) {
    let found: Vec<(f64, f64)> = res.modes.iter().map(|m| (m.frequency_hz, m.zeta)).collect();
    assert_eq!(
        res.modes.len(),
        set.truth_f.len(),
        "modes found {found:?}, truth {:?}",
        set.truth_f
    );
    for (r, m) in res.modes.iter().enumerate() {
        let (ft, zt) = (set.truth_f[r], set.truth_zeta[r]);
        eprintln!(
            "mode {r}: f {:.5} (truth {ft:.5}, rel err {:.1e}), zeta {:.5} (truth {zt}, rel err {:.1e}), cluster {}, mpc {:.4}",
            m.frequency_hz,
            m.frequency_hz / ft - 1.0,
            m.zeta,
            m.zeta / zt - 1.0,
            m.cluster_size,
            m.mpc
        );
        assert!(
            (m.frequency_hz / ft - 1.0).abs() < 1e-3,
            "mode {r}: f {} vs {ft}",
            m.frequency_hz
        );
        assert!(
            (m.zeta / zt - 1.0).abs() < zeta_tol,
            "mode {r}: zeta {} vs {zt}",
            m.zeta
        );
        let shape: Vec<f64> = m.shape.iter().map(|c| c.value).collect();
        let mac_value = mac(&shape, &set.truth_shapes[r]).unwrap();
        assert!(mac_value > 0.99, "mode {r}: MAC {mac_value}");
        assert!(m.mpc > 0.99, "mode {r}: MPC {}", m.mpc);
        assert!(m.cluster_size > 5);
    }
}

#[test]
fn three_separated_modes() {
    let sys = system(&[40.0, 95.0, 160.0], &[0.02, 0.015, 0.01]);
    let set = frf_set(&sys, 0.25, 250.0, 0.0, 1);
    let res = fit(&set, (10.0, 240.0));
    check(&set, &res, 0.05);
    // Noise-free data: the LSFD synthesis reproduces every FRF.
    assert!(
        res.fit_error_percent.iter().all(|e| *e < 1.0),
        "{:?}",
        res.fit_error_percent
    );
    // Modal scaling at the driving point: modal mass 1 for the mass-normalized truth scaled to
    // max |phi| = 1, i.e. 1 / max|phi|^2.
    for (r, m) in res.modes.iter().enumerate() {
        let pmax = set.truth_shapes[r]
            .iter()
            .fold(0.0_f64, |a, v| a.max(v.abs()));
        let expected = 1.0 / (pmax * pmax);
        let got = m.modal_mass.unwrap();
        assert!(
            (got / expected - 1.0).abs() < 0.02,
            "mode {r}: modal mass {got} vs {expected}"
        );
    }
}

#[test]
fn close_pair_half_a_percent_apart_and_peak_picking_fails() {
    let sys = system(&[100.0, 100.5, 180.0], &[0.01, 0.01, 0.01]);
    let set = frf_set(&sys, 0.05, 250.0, 0.0, 2);
    let res = fit(&set, (60.0, 240.0));
    check(&set, &res, 0.05);
    // Peak picking reads one peak off the pair.
    let outs: Vec<ModalFrf> = set
        .rows
        .iter()
        .zip(&set.names)
        .map(|(h, n)| ModalFrf::new(n.clone(), FrfForm::Accelerance, h.clone()))
        .collect();
    let cfg = PickConfig {
        fmin_hz: Some(60.0),
        fmax_hz: Some(240.0),
        ..Default::default()
    };
    let picked = modal::pick_modes(&set.f, &outs, &cfg).unwrap();
    let near_pair = picked
        .modes
        .iter()
        .filter(|m| (m.frequency_hz - 100.25).abs() < 2.0)
        .count();
    assert!(
        near_pair < 2,
        "peak picking separated the pair: {near_pair}"
    );
}

#[test]
fn heavily_damped_mode_between_two_light_ones() {
    let sys = system(&[80.0, 100.0, 120.0], &[0.01, 0.08, 0.01]);
    let set = frf_set(&sys, 0.1, 250.0, 0.0, 3);
    let res = fit(&set, (40.0, 200.0));
    check(&set, &res, 0.05);
}

#[test]
fn half_percent_noise() {
    let sys = system(&[40.0, 95.0, 160.0], &[0.02, 0.015, 0.01]);
    let set = frf_set(&sys, 0.25, 250.0, 0.005, 4);
    let res = fit(&set, (10.0, 240.0));
    check(&set, &res, 0.10);
}

/// sdypy-EMA 0.31.0's LSCF poles and LSFD residues on the same FRFs
/// (tests/golden/generate_lscf.py).
#[test]
fn poles_and_residues_agree_with_sdypy_ema() {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/lscf_sdypy.json"),
    )
    .unwrap();
    let golden: serde_json::Value = serde_json::from_str(&text).unwrap();
    let nums = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let orders: Vec<usize> = nums(&golden["orders"])
        .iter()
        .map(|&o| o as usize)
        .collect();
    for case in golden["cases"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let f = nums(&case["frequency_hz"]);
        let rows: Vec<Vec<Complex64>> = case["frf_re"]
            .as_array()
            .unwrap()
            .iter()
            .zip(case["frf_im"].as_array().unwrap())
            .map(|(re, im)| {
                nums(re)
                    .into_iter()
                    .zip(nums(im))
                    .map(|(a, b)| Complex64::new(a, b))
                    .collect()
            })
            .collect();
        let band = nums(&case["band_hz"]);
        let frf = FrfRows {
            frequency_hz: &f,
            rows: &rows,
            references: 1,
            weights: None,
        };
        let res = modalkit::modal::lscf::lscf(
            &frf,
            &modalkit::modal::lscf::LscfConfig {
                band_hz: Some((band[0], band[1])),
                orders: orders.clone(),
            },
        )
        .unwrap();
        let dt = case["sampling_time_s"].as_f64().unwrap();
        assert!((res.sampling_time_s / dt - 1.0).abs() < 1e-12);
        let truth_f = nums(&case["truth"]["frequency_hz"]);
        let truth_z = nums(&case["truth"]["zeta"]);
        // Compared strictly: every pole of the low orders (6, 10: at most the true model order
        // plus a little), and at every order the poles of the true modes. Above the true order
        // the noise-free normal matrix is rank deficient and the extra (computational) poles
        // are set by round-off, different in any two implementations: only counted.
        let (mut worst_f, mut worst_z, mut compared, mut extra) = (0.0_f64, 0.0_f64, 0, 0);
        let mut narrow_checked = 0;
        for set in &res.orders {
            let g = &case["poles"][set.order.to_string()];
            for (re, im) in nums(&g["re"]).into_iter().zip(nums(&g["im"])) {
                let p = modalkit::modal::Pole::from_lambda(Complex64::new(re, im), None);
                if im <= 0.0 || p.zeta <= 0.0 || p.zeta > 0.2 {
                    continue;
                }
                if p.frequency_hz < band[0] || p.frequency_hz > band[1] {
                    continue;
                }
                let physical = truth_f.iter().zip(&truth_z).any(|(f, z)| {
                    (p.frequency_hz / f - 1.0).abs() < 0.01 && (p.zeta / z - 1.0).abs() < 0.5
                });
                if set.order > 10 && !physical {
                    extra += 1;
                    continue;
                }
                // On the narrow bands (close_pair 80..150 Hz, damped_between 50..160 Hz) the
                // basis Gram matrix R is ill-conditioned beyond order ~6, and sdypy inverts it
                // explicitly (np.linalg.inv) where modalkit factors it (Cholesky): there the
                // poles agree at order 6 only, and from order 20 (where both models are
                // converged) modalkit's must be at least as close to the true poles as sdypy's
                // or within 1e-5 of them (the note gives the figures).
                let narrow = band[0] > 0.2 * band[1];
                if narrow && set.order > 6 {
                    if physical && set.order >= 20 {
                        let q = set
                            .poles
                            .iter()
                            .min_by(|a, b| {
                                (a.lambda - p.lambda)
                                    .norm()
                                    .total_cmp(&(b.lambda - p.lambda).norm())
                            })
                            .unwrap();
                        let err = |x: f64| {
                            truth_f
                                .iter()
                                .map(|f| (x / f - 1.0).abs())
                                .fold(f64::INFINITY, f64::min)
                        };
                        assert!(
                            err(q.frequency_hz) <= err(p.frequency_hz).max(1e-5),
                            "{name} order {}: modalkit {} Hz, sdypy {} Hz",
                            set.order,
                            q.frequency_hz,
                            p.frequency_hz
                        );
                        narrow_checked += 1;
                    }
                    continue;
                }
                let q = set
                    .poles
                    .iter()
                    .min_by(|a, b| {
                        (a.lambda - p.lambda)
                            .norm()
                            .total_cmp(&(b.lambda - p.lambda).norm())
                    })
                    .unwrap();
                if std::env::var("LSCF_DEBUG").is_ok() {
                    eprintln!(
                        "{name} order {}: sdypy {:.6} {:.6} ours {:.6} {:.6}",
                        set.order, p.frequency_hz, p.zeta, q.frequency_hz, q.zeta
                    );
                }
                worst_f = worst_f.max((q.frequency_hz / p.frequency_hz - 1.0).abs());
                worst_z = worst_z.max((q.zeta / p.zeta - 1.0).abs());
                compared += 1;
            }
        }
        eprintln!(
            "{name}: {compared} poles compared, worst rel f {worst_f:.1e}, worst rel zeta \
             {worst_z:.1e}; {narrow_checked} checked against the truth; {extra} computational \
             poles above order 10 not compared"
        );
        assert!(compared + narrow_checked >= 6);
        assert!(
            worst_f < 1e-6,
            "{name}: frequency differs by {worst_f:e} (relative)"
        );
        assert!(
            worst_z < 1e-4,
            "{name}: damping differs by {worst_z:e} (relative)"
        );
        // LSFD residues for sdypy's chosen poles.
        let l = &case["lsfd"];
        let lambdas: Vec<Complex64> = nums(&l["poles_re"])
            .into_iter()
            .zip(nums(&l["poles_im"]))
            .map(|(a, b)| Complex64::new(a, b))
            .collect();
        let fit = modalkit::modal::lsfd::lsfd(&frf, FrfForm::Accelerance, &lambdas, None).unwrap();
        let (mut worst_r, mut scale) = (0.0_f64, 0.0_f64);
        for (row, (re, im)) in l["residue_re"]
            .as_array()
            .unwrap()
            .iter()
            .zip(l["residue_im"].as_array().unwrap())
            .enumerate()
        {
            for (r, (a, b)) in nums(re).into_iter().zip(nums(im)).enumerate() {
                let theirs = Complex64::new(a, b);
                scale = scale.max(theirs.norm());
                worst_r = worst_r.max((fit.residues[r][row] - theirs).norm());
            }
        }
        eprintln!(
            "{name}: worst residue difference {:.1e} of the largest",
            worst_r / scale
        );
        assert!(
            worst_r < 1e-6 * scale,
            "{name}: residues differ by {worst_r:e}"
        );
    }
}

mod common;

/// The real analyser impact record (vibration_toolbox case1, one hammer, one response): the
/// LSCF fit over 20..600 Hz finds the published 212.09 Hz mode (circle fit of the analyser FRF,
/// 212.0925 Hz) within 0.1 Hz, every mode it reports is a cluster stable over at least 40 % of
/// the orders, and the stabilization diagram is written.
#[test]
fn real_vtb_case1_lscf_finds_212_hz() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("stab.svg");
    let file = common::vtb("case1_time.csv");
    let out = common::modalkit(&[
        "modes",
        file.to_str().unwrap(),
        "--input",
        "chan1",
        "--output",
        "chan2",
        "--method",
        "lscf",
        "--band",
        "20:600",
        "--orders",
        "2:60",
        "--stabilization",
        svg.to_str().unwrap(),
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let modes = doc["modes"].as_array().unwrap();
    let freqs: Vec<f64> = modes
        .iter()
        .map(|m| m["frequency_hz"].as_f64().unwrap())
        .collect();
    eprintln!("case1 LSCF modes {freqs:?}");
    assert!(
        freqs.iter().any(|f| (f - 212.0925).abs() < 0.1),
        "no mode within 0.1 Hz of 212.09 Hz: {freqs:?}"
    );
    let orders = doc["stabilization"]["orders"].as_array().unwrap().len();
    for m in modes {
        assert!(m["cluster_size"].as_u64().unwrap() as f64 >= 0.4 * orders as f64);
        assert!(m["zeta"].as_f64().unwrap() > 0.0 && m["zeta"].as_f64().unwrap() < 0.05);
        for key in ["mpc", "mpd", "shape", "frequency_spread_hz", "zeta_spread"] {
            assert!(!m[key].is_null(), "{key} missing");
        }
    }
    assert!(doc["candidates"].is_array());
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("Stabilization diagram") && text.contains("model order"));
}
