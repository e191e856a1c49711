//! Multi-mode fitting (LSCF + stabilization + clustering + LSFD) on FRF sets synthesized from
//! the models module, with and without noise, and against peak picking on a close pair.

use std::f64::consts::PI;

use modalkit::modal::fit::{FitConfig, FitResult, fit_modes};
use modalkit::modal::lscf::FrfRows;
use modalkit::modal::{self, FrfForm, OutputFrf, PickConfig, mac};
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
    let outs: Vec<OutputFrf> = set
        .rows
        .iter()
        .zip(&set.names)
        .map(|(h, n)| OutputFrf::new(n.clone(), FrfForm::Accelerance, h.clone()))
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
