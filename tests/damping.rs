//! Damping identification, zero-phase filters and the Hilbert transform: scipy golden files,
//! textbook examples, synthesized decays with known damping, and the `damping` command.

mod common;

use modalkit::prep::{BandKind, butterworth, sosfilt, sosfiltfilt};
use modalkit::spectral::analytic_signal;
use serde_json::Value;

use common::{floats, modalkit};

fn golden() -> Value {
    common::golden("damping_filters.json")
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn butterworth_filters_match_scipy_sosfilt_and_sosfiltfilt() {
    let g = golden();
    let fs = g["fs_hz"].as_f64().unwrap();
    let x = floats(&g["x"]);
    let peak = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for case in g["filters"].as_array().unwrap() {
        let order = case["order"].as_u64().unwrap() as usize;
        let kind = match case["btype"].as_str().unwrap() {
            "bandpass" => {
                let w = floats(&case["wn_hz"]);
                BandKind::Bandpass {
                    low_hz: w[0],
                    high_hz: w[1],
                }
            }
            "lowpass" => BandKind::Lowpass {
                cutoff_hz: case["wn_hz"].as_f64().unwrap(),
            },
            _ => BandKind::Highpass {
                cutoff_hz: case["wn_hz"].as_f64().unwrap(),
            },
        };
        let sos = butterworth(order, kind, fs).unwrap();
        // Same transfer function, possibly grouped into sections differently: agreement to
        // rounding, relative to the signal's size.
        let d1 = max_abs_diff(&sosfilt(&sos, &x), &floats(&case["sosfilt"]));
        let d2 = max_abs_diff(
            &sosfiltfilt(&sos, &x).unwrap(),
            &floats(&case["sosfiltfilt"]),
        );
        assert!(
            d1 < 1e-10 * peak,
            "{kind:?} order {order}: sosfilt differs by {d1}"
        );
        assert!(
            d2 < 1e-10 * peak,
            "{kind:?} order {order}: sosfiltfilt differs by {d2}"
        );
    }
}

#[test]
fn hilbert_matches_scipy_for_even_and_odd_lengths() {
    let g = golden();
    let x = floats(&g["x"]);
    for case in g["hilbert"].as_array().unwrap() {
        let n = case["n"].as_u64().unwrap() as usize;
        let z = analytic_signal(&x[..n]);
        let re: Vec<f64> = z.iter().map(|c| c.re).collect();
        let im: Vec<f64> = z.iter().map(|c| c.im).collect();
        assert!(max_abs_diff(&re, &floats(&case["re"])) < 1e-12, "n = {n}");
        assert!(max_abs_diff(&im, &floats(&case["im"])) < 1e-12, "n = {n}");
    }
}

// ---------------------------------------------------------------------------------------------
// Decay analysis against synthesized decays (model::synth closed-form free responses).

use modalkit::damping::decay::{DecayAnalysis, Estimate};
use modalkit::damping::{
    DampingError, DecayConfig, analyse_decay, damping_coefficient, zeta_from_log_decrement,
};
use modalkit::model::Sdof;
use modalkit::model::synth::{Acquisition, DecayRecord, ResponseKind, sdof_decay};

/// A displacement free decay of an SDOF (f_n, zeta) from x0 with v0, white noise of RMS
/// `noise`, sampled at fs for `duration_s`; seeded.
#[allow(clippy::too_many_arguments)]
fn decay(
    f_n: f64,
    zeta: f64,
    x0: f64,
    v0: f64,
    fs: f64,
    duration_s: f64,
    noise: f64,
    seed: u64,
) -> Vec<f64> {
    let s = Sdof::from_natural_frequency(f_n, zeta, 1.0).unwrap();
    let acq = Acquisition {
        noise_rms: noise,
        ..Default::default()
    };
    sdof_decay(
        &s,
        x0,
        v0,
        &DecayRecord {
            kind: ResponseKind::Displacement,
            fs,
            duration_s,
        },
        &acq,
        seed,
    )
    .unwrap()
    .recording
    .channels
    .remove(0)
    .samples
}

/// Noise RMS for an SNR in dB relative to the initial RMS (A / sqrt 2) of amplitude `amp`.
fn noise_for(amp: f64, snr_db: f64) -> f64 {
    amp / 2f64.sqrt() / 10f64.powf(snr_db / 20.0)
}

fn add_offset_and_drift(x: &mut [f64], offset: f64, drift_total: f64) {
    let n = x.len() as f64;
    for (i, v) in x.iter_mut().enumerate() {
        *v += offset + drift_total * i as f64 / n;
    }
}

#[test]
fn textbook_example_2_9_log_decrement() {
    // Oracle (errata-corrected): delta = 0.554502 (printed 0.554), zeta = 0.0879100
    // (0.0879), c = 1.99693 kg/s (2.0) with m = 3 kg, k = 43 N/m. Peak times give T_d = 5/3 s.
    let zeta_true = zeta_from_log_decrement((9.5f64 / 1.8).ln() / 3.0);
    let f_d = 0.6;
    let f_n = f_d / (1.0 - zeta_true * zeta_true).sqrt();
    let alpha = zeta_true * 2.0 * std::f64::consts::PI * f_n;
    // Trough -9.5 mm at t = 1 s: start 1.5 periods earlier at a crest (v0 = 0 gives a crest at 0
    // up to the small damped shift).
    let x0 = 9.5e-3 * (alpha * 1.0).exp();
    let fs = 100.0;
    let x = decay(f_n, zeta_true, x0, 0.0, fs, 20.0, 5e-6, 29);
    let r = analyse_decay(&x, fs, &DecayConfig::default()).unwrap();
    assert!(
        (r.log_decrement - 0.554502).abs() < 0.0005,
        "delta {}",
        r.log_decrement
    );
    assert!((r.zeta - 0.0879100).abs() < 0.00005, "zeta {}", r.zeta);
    let c = damping_coefficient(r.zeta, 3.0, 43.0).unwrap();
    assert!((c - 1.99693).abs() < 0.05, "c {c}");
    assert!((r.damped_frequency_hz - f_d).abs() < 1e-3);
    // The n-cycle form over the same peaks, on noisy data, also rounds to the printed value.
    let n = r.n_peak.as_ref().unwrap();
    assert!(
        (n.log_decrement - 0.554502).abs() < 0.005,
        "{}",
        n.log_decrement
    );
}

#[test]
fn textbook_example_2_10_torsional_damping() {
    // Oracle: delta = 0.300993 (0.301), zeta = 0.0478497 (0.0479), w_n = 8.16497 rad/s
    // (8.16), c_theta = 9.37658 N m s/rad (9.38) with J = 12 kg m^2, k_theta = 800 N m/rad.
    let (j, k_theta) = (12.0f64, 800.0f64);
    let zeta_true = zeta_from_log_decrement((0.06f64 / 0.018).ln() / 4.0);
    let w_n = (k_theta / j).sqrt();
    let f_n = w_n / (2.0 * std::f64::consts::PI);
    let fs = 200.0;
    let x = decay(f_n, zeta_true, 0.06, 0.0, fs, 12.0, 2e-5, 210);
    let r = analyse_decay(&x, fs, &DecayConfig::default()).unwrap();
    assert!(
        (r.log_decrement - 0.300993).abs() < 0.0005,
        "delta {}",
        r.log_decrement
    );
    assert!((r.zeta - 0.0478497).abs() < 0.00005, "zeta {}", r.zeta);
    let w = 2.0 * std::f64::consts::PI * r.natural_frequency_hz;
    assert!((w - 8.16497).abs() < 0.005, "w_n {w}");
    let c = damping_coefficient(r.zeta, j, k_theta).unwrap();
    assert!((c - 9.37658).abs() < 0.005, "c_theta {c}");
}

/// Relative error of zeta, and whether the 95 % interval holds the truth.
fn check(r: &DecayAnalysis, zeta: f64) -> (f64, bool) {
    (
        (r.zeta - zeta).abs() / zeta,
        r.zeta_ci95[0] <= zeta && zeta <= r.zeta_ci95[1],
    )
}

/// The grid: f_n from 1 Hz to 0.2 fs (5 samples per cycle) at fs = 200 Hz, zeta 0.0005 to
/// 0.2, SNR 60 to 20 dB, a DC offset of half the amplitude and a drift of 0.2 over the record;
/// the records are long enough to decay by 60 dB, between 20 and 300 cycles. Asserts 5 % at
/// 40 dB and above (10 % at 30 dB and 20 % at 20 dB as guards; refusals allowed below 40 dB);
/// returns the worst relative error per SNR level and the interval coverage.
fn grid(seeds: &[u64]) -> ([f64; 4], usize, usize) {
    let fs = 200.0;
    let mut worst = [0.0f64; 4];
    let (mut covered, mut analysed, mut time_fits) = (0, 0, 0);
    let snrs = [60.0, 40.0, 30.0, 20.0];
    for &f_n in &[1.0, 10.0, 0.2 * fs] {
        for &zeta in &[0.0005, 0.005, 0.05, 0.2] {
            for (level, &snr) in snrs.iter().enumerate() {
                let alpha = zeta * 2.0 * std::f64::consts::PI * f_n;
                let duration = (1000f64.ln() / alpha).clamp(20.0 / f_n, 300.0 / f_n);
                for &seed in seeds {
                    let mut x = decay(f_n, zeta, 1.0, 0.3, fs, duration, noise_for(1.0, snr), seed);
                    add_offset_and_drift(&mut x, 0.5, 0.2);
                    let cell = format!("f_n {f_n} zeta {zeta} snr {snr} seed {seed}");
                    let r = match analyse_decay(&x, fs, &DecayConfig::default()) {
                        Ok(r) => r,
                        // Below 40 dB a heavily damped mode may leave fewer than 3 peaks above
                        // the noise: a clear refusal, not a number.
                        Err(DampingError::TooFewPeaks { .. }) if snr < 40.0 => continue,
                        Err(e) => panic!("{cell}: {e}"),
                    };
                    let (err, inside) = check(&r, zeta);
                    analysed += 1;
                    covered += usize::from(inside);
                    time_fits += usize::from(r.estimate == Estimate::TimeDomainFit);
                    // The criterion at 40 dB and above; below it, a guard against gross errors.
                    let tol = match snr {
                        s if s >= 40.0 => 0.05,
                        s if s >= 30.0 => 0.10,
                        _ => 0.20,
                    };
                    assert!(err < tol, "{cell}: zeta {} ({err})", r.zeta);
                    assert!(
                        (r.natural_frequency_hz - f_n).abs() / f_n < 0.01,
                        "{cell}: f_n {}",
                        r.natural_frequency_hz
                    );
                    worst[level] = worst[level].max(err);
                }
            }
        }
    }
    eprintln!(
        "worst relative error of zeta at {snrs:?} dB: {worst:?}; 95 % interval held the truth \
         in {covered} of {analysed} records; zeta from the time-domain fit in {time_fits}"
    );
    (worst, covered, analysed)
}

#[test]
fn grid_of_decays_with_offset_and_drift_within_5_percent_at_40_db_and_above() {
    let (worst, _, _) = grid(&[5, 6, 7]);
    assert!(worst[0] > 0.0);
}

/// The longer run quoted in docs/damping.md (10 seeds per cell, about a minute):
/// `cargo test --test damping -- --ignored --nocapture grid_ten_seeds`.
#[test]
#[ignore]
fn grid_ten_seeds_per_cell() {
    let (worst, covered, analysed) = grid(&(0..10).collect::<Vec<u64>>());
    assert!(worst[1] < 0.05);
    assert!(covered as f64 > 0.9 * analysed as f64);
}

#[test]
fn confidence_interval_covers_the_truth_about_95_percent_of_the_time() {
    let (fs, f_n, zeta) = (200.0, 10.0, 0.02);
    let reps = 200;
    let mut covered = 0;
    for seed in 0..reps {
        let x = decay(
            f_n,
            zeta,
            1.0,
            0.0,
            fs,
            3.0,
            noise_for(1.0, 40.0),
            1000 + seed,
        );
        let r = analyse_decay(&x, fs, &DecayConfig::default()).unwrap();
        if check(&r, zeta).1 {
            covered += 1;
        }
    }
    let coverage = covered as f64 / reps as f64;
    eprintln!("95 % interval held the truth in {covered} of {reps} records");
    // Binomial(200, 0.95) has a standard deviation of 1.5 %.
    assert!((0.90..=0.99).contains(&coverage), "coverage {coverage}");
}

#[test]
fn confidence_interval_of_a_band_passed_mode_covers_the_truth_about_95_percent_of_the_time() {
    // Band-passed noise is coloured: the interval must use the noise level at the mode (the
    // band-pass's noise bandwidth), not the residual's average level.
    let (fs, f_n, zeta) = (500.0, 10.0, 0.01);
    let other = decay(37.0, 0.02, 0.6, 0.0, fs, 6.0, 0.0, 4);
    let cfg = DecayConfig {
        band_hz: Some((5.0, 20.0)),
        ..DecayConfig::default()
    };
    let reps = 200;
    let mut covered = 0;
    for seed in 0..reps {
        let a = decay(
            f_n,
            zeta,
            1.0,
            0.0,
            fs,
            6.0,
            noise_for(1.0, 40.0),
            7000 + seed,
        );
        let x: Vec<f64> = a.iter().zip(&other).map(|(p, q)| p + q).collect();
        let r = analyse_decay(&x, fs, &cfg).unwrap();
        assert!(r.time_fit.as_ref().unwrap().noise_variance_factor > 5.0);
        if check(&r, zeta).1 {
            covered += 1;
        }
    }
    eprintln!("band-passed: 95 % interval held the truth in {covered} of {reps} records");
    let coverage = covered as f64 / reps as f64;
    assert!((0.90..=0.99).contains(&coverage), "coverage {coverage}");
}

#[test]
fn two_mode_decay_band_isolates_each_mode() {
    let fs = 500.0;
    let a = decay(10.0, 0.01, 1.0, 0.0, fs, 10.0, noise_for(1.0, 50.0), 3);
    let b = decay(37.0, 0.02, 0.6, 0.0, fs, 10.0, 0.0, 4);
    let x: Vec<f64> = a.iter().zip(&b).map(|(p, q)| p + q).collect();
    let cfg = DecayConfig {
        band_hz: Some((25.0, 60.0)),
        ..DecayConfig::default()
    };
    let r = analyse_decay(&x, fs, &cfg).unwrap();
    assert!(check(&r, 0.02).0 < 0.05, "zeta {}", r.zeta);
    assert!((r.natural_frequency_hz - 37.0).abs() < 0.05);
    // Without a band: both modes listed, the dominant one analysed in an automatic band.
    let r = analyse_decay(&x, fs, &DecayConfig::default()).unwrap();
    assert_eq!(r.modes_seen.len(), 2, "{:?}", r.modes_seen);
    assert!(r.warnings.iter().any(|w| w.code == "several-modes"));
    assert!((r.natural_frequency_hz - 10.0).abs() < 0.05);
    assert!(check(&r, 0.01).0 < 0.05, "zeta {}", r.zeta);
    let (modes, all) =
        modalkit::damping::analyse_all_modes(&x, fs, &DecayConfig::default()).unwrap();
    assert_eq!(modes.len(), 2);
    let zetas: Vec<f64> = all.iter().map(|r| r.as_ref().unwrap().zeta).collect();
    assert!(
        (zetas[0] - 0.01).abs() / 0.01 < 0.05 && (zetas[1] - 0.02).abs() / 0.02 < 0.05,
        "{zetas:?}"
    );
}

#[test]
fn overdamped_critical_and_too_few_peaks_are_errors_not_numbers() {
    let fs = 200.0;
    for zeta in [1.0, 1.5, 3.0] {
        let x = decay(5.0, zeta, 1.0, 0.0, fs, 4.0, 1e-4, 8);
        let e = analyse_decay(&x, fs, &DecayConfig::default()).unwrap_err();
        assert!(
            matches!(e, DampingError::NotOscillating { .. }),
            "zeta {zeta}: {e}"
        );
        assert!(e.to_string().contains("overdamped or critically damped"));
    }
    // Heavily damped and noisy: only a couple of peaks clear the noise.
    let x = decay(5.0, 0.3, 1.0, 0.0, fs, 4.0, noise_for(1.0, 15.0), 9);
    let e = analyse_decay(&x, fs, &DecayConfig::default()).unwrap_err();
    assert!(
        matches!(
            e,
            DampingError::TooFewPeaks { .. } | DampingError::NotOscillating { .. }
        ),
        "{e}"
    );
    // A fit window of one cycle.
    let x = decay(5.0, 0.01, 1.0, 0.0, fs, 4.0, 1e-4, 10);
    let cfg = DecayConfig {
        start_s: Some(1.0),
        end_s: Some(1.15),
        ..DecayConfig::default()
    };
    let r = analyse_decay(&x, fs, &cfg);
    assert!(
        matches!(
            r,
            Err(DampingError::TooFewPeaks { .. } | DampingError::NotOscillating { .. })
        ),
        "{:?}",
        r.map(|a| a.peaks_used)
    );
}

#[test]
fn exponential_window_damping_is_removed_and_stated() {
    let (fs, f_n, zeta, tau) = (500.0, 20.0, 0.005, 1.0);
    let mut x = decay(f_n, zeta, 1.0, 0.0, fs, 4.0, noise_for(1.0, 60.0), 12);
    for (i, v) in x.iter_mut().enumerate() {
        *v *= (-(i as f64 / fs) / tau).exp();
    }
    let raw = analyse_decay(&x, fs, &DecayConfig::default()).unwrap();
    let added = 1.0 / (tau * 2.0 * std::f64::consts::PI * f_n);
    assert!((raw.zeta - (zeta + added)).abs() / (zeta + added) < 0.02);
    let cfg = DecayConfig {
        exponential_window_tau_s: Some(tau),
        ..DecayConfig::default()
    };
    let r = analyse_decay(&x, fs, &cfg).unwrap();
    assert!(check(&r, zeta).0 < 0.05, "zeta {}", r.zeta);
    assert!(
        r.warnings
            .iter()
            .any(|w| w.code == "exponential-window-corrected")
    );
}

#[test]
fn a_drifting_frequency_falls_back_to_the_ln_peak_fit_and_says_so() {
    // A viscous envelope (zeta w_n = 0.5 1/s) under a frequency that drifts from 40 Hz by 1 %
    // over the record (as a warming structure's might): one constant-frequency sinusoid no
    // longer fits the samples, but the peaks still fall on the envelope.
    let fs = 1000.0;
    let (f0, alpha, drift_hz_per_s) = (40.0, 0.5, 0.05);
    let x: Vec<f64> = (0..8000)
        .map(|i| {
            let t = i as f64 / fs;
            let phase = 2.0 * std::f64::consts::PI * (f0 * t + 0.5 * drift_hz_per_s * t * t);
            (-alpha * t).exp() * phase.cos()
        })
        .collect();
    let r = analyse_decay(&x, fs, &DecayConfig::default()).unwrap();
    assert_eq!(r.estimate, Estimate::LogDecrementFit);
    assert!(r.warnings.iter().any(|w| w.code == "estimates-disagree"));
    assert!(r.method.starts_with("log decrement"), "{}", r.method);
    // The ln|peak| fit's decay rate is the envelope's.
    assert!((r.fit.decay_rate_per_s - alpha).abs() / alpha < 0.01);
    assert_eq!(r.zeta, r.fit.zeta);
}

#[test]
fn amplitude_dependent_damping_is_reported() {
    // Envelope decays at alpha1 for 3 s, then at 3 alpha1 (damping that grows at small
    // amplitude), 40 Hz, high SNR.
    let fs = 1000.0;
    let (f, a1) = (40.0, 0.5);
    let x: Vec<f64> = (0..8000)
        .map(|i| {
            let t = i as f64 / fs;
            let ln_env = if t < 3.0 {
                -a1 * t
            } else {
                -a1 * 3.0 - 3.0 * a1 * (t - 3.0)
            };
            ln_env.exp() * (2.0 * std::f64::consts::PI * f * t).sin()
        })
        .collect();
    let r = analyse_decay(&x, fs, &DecayConfig::default()).unwrap();
    let a = r.amplitude_dependence.as_ref().unwrap();
    assert!(a.changes, "{}", a.statement);
    assert!(
        r.warnings
            .iter()
            .any(|w| w.code == "amplitude-dependent-damping")
    );
    // A viscous decay of the same kind is not flagged.
    let y = decay(f, 0.004, 1.0, 0.0, fs, 8.0, noise_for(1.0, 50.0), 13);
    let r = analyse_decay(&y, fs, &DecayConfig::default()).unwrap();
    assert!(!r.amplitude_dependence.as_ref().unwrap().changes);
}

// ---------------------------------------------------------------------------------------------
// The command.

fn write_decay_csv(dir: &std::path::Path, name: &str, fs: f64, x: &[f64]) -> std::path::PathBuf {
    let mut s = String::from("time [s],disp [m]\n");
    for (i, v) in x.iter().enumerate() {
        s.push_str(&format!("{},{}\n", i as f64 / fs, v));
    }
    let p = dir.join(name);
    std::fs::write(&p, s).unwrap();
    p
}

/// A free decay multiplied by the exponential window exp(-t / tau), as an impact test's
/// frames are.
fn exponentially_windowed(x: &mut [f64], fs: f64, tau: f64) {
    for (i, v) in x.iter_mut().enumerate() {
        *v *= (-(i as f64 / fs) / tau).exp();
    }
}

#[test]
fn cli_exponential_window_from_flag_and_from_metadata_is_removed() {
    let dir = tempfile::tempdir().unwrap();
    let (fs, f_n, zeta, tau) = (1000.0, 15.0, 0.004, 0.8);
    let mut x = decay(f_n, zeta, 1.0, 0.0, fs, 5.0, noise_for(1.0, 50.0), 41);
    exponentially_windowed(&mut x, fs, tau);
    let zeta_added = 1.0 / (tau * 2.0 * std::f64::consts::PI * f_n);
    let plain = write_decay_csv(dir.path(), "windowed.csv", fs, &x);
    // The same record with the window declared in the CSV metadata.
    let text = std::fs::read_to_string(&plain).unwrap();
    let tagged = dir.path().join("tagged.csv");
    std::fs::write(
        &tagged,
        format!("# exponential_window_tau_s: {tau}\n{text}"),
    )
    .unwrap();
    let tau_text = tau.to_string();
    for (args, source) in [
        (
            vec![
                "damping",
                plain.to_str().unwrap(),
                "--exponential-tau",
                &tau_text,
                "--json",
            ],
            "--exp-window-tau",
        ),
        (
            vec!["damping", tagged.to_str().unwrap(), "--json"],
            "metadata 'exponential_window_tau_s'",
        ),
    ] {
        let out = modalkit(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
        let w = &doc["exponential_window"];
        let measured = w["zeta_measured"].as_f64().unwrap();
        let added = w["zeta_added"].as_f64().unwrap();
        let corrected = doc["zeta"].as_f64().unwrap();
        // The windowed record decays at zeta + 1/(tau w_n).
        assert!(
            (measured - (zeta + zeta_added)).abs() / (zeta + zeta_added) < 0.02,
            "{measured}"
        );
        assert!((added - zeta_added).abs() / zeta_added < 0.01, "{added}");
        assert!((w["zeta"].as_f64().unwrap() - corrected).abs() < 1e-15);
        assert!((corrected - zeta).abs() / zeta < 0.05, "{corrected}");
        let ci = &doc["zeta_ci95"];
        assert!(ci[0].as_f64().unwrap() <= corrected && corrected <= ci[1].as_f64().unwrap());
        assert_eq!(doc["settings"]["exp_window_tau_source"], source);
        assert!(
            doc["warnings"]
                .as_array()
                .unwrap()
                .iter()
                .any(|w| w["code"] == "exponential-window-corrected")
        );
    }
    // Without the declaration the window's damping is measured as the structure's.
    let out = modalkit(&["damping", plain.to_str().unwrap(), "--json"]);
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(doc["exponential_window"].is_null());
    assert!((doc["zeta"].as_f64().unwrap() - (zeta + zeta_added)).abs() / zeta < 0.05);
    // A window much shorter than the decay leaves nothing to recover; a bad tau is refused.
    let out = modalkit(&[
        "damping",
        plain.to_str().unwrap(),
        "--exponential-tau",
        "0.01",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("hint:"));
    let out = modalkit(&[
        "damping",
        plain.to_str().unwrap(),
        "--exponential-tau",
        "-1",
    ]);
    assert_eq!(out.status.code(), Some(2));
    // A negative value after a space gets the same message as with `=` (not clap's `-- -1`).
    let joined = modalkit(&["damping", plain.to_str().unwrap(), "--exponential-tau=-1"]);
    assert_eq!(out.stderr, joined.stderr);
    assert!(!String::from_utf8_lossy(&out.stderr).contains("-- -1"));
    for (flag, other) in [("--mass", "--stiffness"), ("--stiffness", "--mass")] {
        let spaced = modalkit(&["damping", plain.to_str().unwrap(), flag, "-1", other, "43"]);
        let joined = modalkit(&[
            "damping",
            plain.to_str().unwrap(),
            &format!("{flag}=-1"),
            other,
            "43",
        ]);
        assert_eq!(spaced.status.code(), Some(2), "{flag}");
        assert_eq!(spaced.stderr, joined.stderr, "{flag}");
        let err = String::from_utf8_lossy(&spaced.stderr);
        assert!(err.contains("error:") && !err.contains("-- -1"), "{err}");
    }
}

#[test]
fn cli_damping_json_fields_plot_and_errors() {
    let dir = tempfile::tempdir().unwrap();
    let fs = 100.0;
    let zeta_true = zeta_from_log_decrement((9.5f64 / 1.8).ln() / 3.0);
    let f_n = 0.6 / (1.0 - zeta_true * zeta_true).sqrt();
    let x = decay(f_n, zeta_true, 0.016, 0.0, fs, 20.0, 2e-5, 31);
    let csv = write_decay_csv(dir.path(), "ex29.csv", fs, &x);
    let svg = dir.path().join("decay.svg");
    let out = modalkit(&[
        "damping",
        csv.to_str().unwrap(),
        "--channel",
        "disp",
        "--mass",
        "3",
        "--stiffness",
        "43",
        "--json",
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    for field in [
        "natural_frequency_hz",
        "damped_frequency_hz",
        "log_decrement",
        "zeta",
        "zeta_ci95",
        "fit_r2",
        "method",
        "peaks_used",
        "envelope",
        "band",
        "damping_coefficient",
        "half_power",
        "warnings",
        "settings",
        "input",
    ] {
        assert!(doc.get(field).is_some(), "missing {field}");
    }
    assert_eq!(doc["command"], "damping");
    assert!((doc["zeta"].as_f64().unwrap() - 0.0879100).abs() < 0.0005);
    assert!((doc["damping_coefficient"].as_f64().unwrap() - 1.99693).abs() < 0.05);
    assert!(doc["peaks_used"][0]["time_s"].is_number());
    assert!(doc["envelope"]["zeta"].is_number());
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.contains("peaks used"));
    // Human-readable summary.
    let out = modalkit(&["damping", csv.to_str().unwrap()]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("zeta"));
    // An overdamped record: exit 2, a message and a hint, no number.
    let od = decay(5.0, 2.0, 1.0, 0.0, 200.0, 4.0, 1e-4, 32);
    let csv = write_decay_csv(dir.path(), "over.csv", 200.0, &od);
    let out = modalkit(&["damping", csv.to_str().unwrap(), "--json"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("error:") && err.contains("overdamped") && err.contains("hint:"),
        "{err}"
    );
    assert!(out.stdout.is_empty());
    // Bad flags.
    let out = modalkit(&["damping", csv.to_str().unwrap(), "--band", "12:8"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("hint:"));
    let out = modalkit(&["damping", csv.to_str().unwrap(), "--mass", "3"]);
    assert_eq!(out.status.code(), Some(2));
}
