//! FRF estimation: real analyser records, synthesized hammer and shaker tests with analytic
//! answers, scipy golden files, and the `modalkit frf` command.

use std::path::{Path, PathBuf};

use modalkit::frf::{self, FrfConfig, FrfError, FrfResult};
use modalkit::io::{self, ReadOptions};
use modalkit::{Channel, Recording, Source};
use num_complex::Complex64;

fn real(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/real/vtb_analyzer_impact")
        .join(name)
}

fn read(path: &Path) -> Recording {
    io::read(path, &ReadOptions::default()).unwrap().0
}

/// Index of the largest |H| with frequency in [lo, hi].
fn peak_in(f: &[f64], h: &[Complex64], lo: f64, hi: f64) -> usize {
    (0..f.len())
        .filter(|&i| f[i] >= lo && f[i] <= hi && h[i].norm().is_finite())
        .max_by(|&a, &b| h[a].norm().total_cmp(&h[b].norm()))
        .unwrap()
}

/// Peak frequency interpolated with a parabola through the log magnitudes of three lines.
fn interpolated_peak_hz(f: &[f64], h: &[Complex64], i: usize) -> f64 {
    let (a, b, c) = (h[i - 1].norm().ln(), h[i].norm().ln(), h[i + 1].norm().ln());
    let p = 0.5 * (a - c) / (a - 2.0 * b + c);
    f[i] + p * (f[1] - f[0])
}

/// The analyser's own FRF from `caseN_analyzer_spectra.csv` (frequency, H re, H im).
fn analyzer_frf(name: &str) -> (Vec<f64>, Vec<Complex64>) {
    let text = std::fs::read_to_string(real(name)).unwrap();
    let mut f = Vec::new();
    let mut h = Vec::new();
    for line in text.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        f.push(v[0]);
        h.push(Complex64::new(v[1], v[2]));
    }
    (f, h)
}

#[test]
fn vtb_case1_peaks_agree_with_the_analyser() {
    let rec = read(&real("case1_time.csv"));
    let r = frf::estimate(&rec, &FrfConfig::new("chan1", "chan2")).unwrap();
    assert_eq!(r.averages, 1);
    assert_eq!(r.hits.len(), 1);
    assert!(r.hits[0].accepted);
    // One hit: the coherence says nothing and the result says so.
    assert!(!r.coherence_informative());
    assert!(r.warnings.iter().any(|w| w.code == "coherence-one-average"));
    assert!(r.outputs[0].random_error.is_none());
    let (fa, ha) = analyzer_frf("case1_analyzer_spectra.csv");
    let h = &r.outputs[0].h1;
    // Same frame length as the analyser: df = 1280 / 4096 = 0.3125 Hz.
    assert!((r.df_hz() - (fa[1] - fa[0])).abs() < 1e-9);
    for (lo, hi, expect) in [(20.0, 50.0, 34.06), (150.0, 250.0, 212.1)] {
        let i = peak_in(&r.frequency_hz, h, lo, hi);
        let j = peak_in(&fa, &ha, lo, hi);
        assert_eq!(r.frequency_hz[i], fa[j], "peak line in {lo}..{hi} Hz");
        let fp = interpolated_peak_hz(&r.frequency_hz, h, i);
        assert!(
            (fp - expect).abs() < 0.1,
            "interpolated peak {fp} vs {expect}"
        );
        // Phase at the peak agrees with the analyser's within 5 degrees.
        let dphi = (h[i] / ha[j]).arg().to_degrees();
        assert!(dphi.abs() < 5.0, "phase differs by {dphi} deg");
    }
}

#[test]
fn vtb_case2_reports_no_impact() {
    let rec = read(&real("case2_time.csv"));
    let err = frf::estimate(&rec, &FrfConfig::new("chan1", "chan2")).unwrap_err();
    match &err {
        FrfError::NoImpact {
            excursion_sigmas,
            threshold_sigmas,
            ..
        } => assert!(excursion_sigmas < threshold_sigmas),
        other => panic!("expected NoImpact, got {other:?}"),
    }
    assert!(err.to_string().contains("no impact found"), "{err}");
}

/// A damped single mode's impulse response (unit impulse, receptance units).
fn sdof_ir(fn_hz: f64, zeta: f64, m: f64, t: f64) -> f64 {
    let wn = 2.0 * std::f64::consts::PI * fn_hz;
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    (-zeta * wn * t).exp() * (wd * t).sin() / (m * wd)
}

/// A continuous record of half-sine hits on two SDOF "responses" (direct convolution).
fn continuous_hits(fs: f64, n: usize, hits: &[(usize, f64)]) -> Recording {
    let width = 6;
    let mut f = vec![0.0; n];
    for &(at, amp) in hits {
        for k in 0..width {
            f[at + k] += amp * (std::f64::consts::PI * (k as f64 + 0.5) / width as f64).sin();
        }
    }
    let ir1: Vec<f64> = (0..n)
        .map(|k| sdof_ir(40.0, 0.02, 1.0, k as f64 / fs) / fs)
        .collect();
    let ir2: Vec<f64> = (0..n)
        .map(|k| sdof_ir(95.0, 0.03, 2.0, k as f64 / fs) / fs)
        .collect();
    let conv = |ir: &[f64]| -> Vec<f64> {
        let mut y = vec![0.0; n];
        for (i, fi) in f.iter().enumerate().filter(|(_, v)| **v != 0.0) {
            for (k, h) in ir.iter().enumerate().take(n - i) {
                y[i + k] += fi * h;
            }
        }
        y
    };
    let (x1, x2) = (conv(&ir1), conv(&ir2));
    Recording::new(
        fs,
        vec![
            Channel::new("force", "N", f.clone()),
            Channel::new("x1", "m", x1),
            Channel::new("x2", "m", x2),
        ],
        Source::default(),
    )
    .unwrap()
}

#[test]
fn continuous_record_equals_the_same_hits_in_separate_files() {
    let fs = 1000.0;
    let rec = continuous_hits(fs, 12_000, &[(1000, 10.0), (4000, 8.0), (7500, 12.0)]);
    let cfg = FrfConfig::new("force", "x1,x2");
    let joined = frf::estimate(&rec, &cfg).unwrap();
    assert_eq!(joined.averages, 3);
    let frame = joined.settings.frame_len;
    // Cut the same frames into separate recordings, one hit each.
    let files: Vec<Recording> = joined
        .hits
        .iter()
        .map(|h| {
            let start = (h.start_s * fs).round() as usize;
            let chans = rec
                .channels
                .iter()
                .map(|c| Channel::new(&c.name, &c.unit, c.samples[start..start + frame].to_vec()))
                .collect();
            Recording::new(fs, chans, Source::default()).unwrap()
        })
        .collect();
    let split = frf::estimate_hits(&files, &cfg).unwrap();
    assert_eq!(split.averages, 3);
    assert_eq!(split.frequency_hz, joined.frequency_hz);
    for (a, b) in joined.outputs.iter().zip(&split.outputs) {
        for (x, y) in a.h1.iter().zip(&b.h1) {
            assert!((x - y).norm() <= 1e-12 * x.norm().max(1e-30), "{x} vs {y}");
        }
        for (x, y) in a.coherence.iter().zip(&b.coherence) {
            assert!((x - y).abs() < 1e-12);
        }
    }
    // And both match the FRF of the sampled system (the DTFT of the sampled impulse response,
    // in closed form) where the force has energy.
    let (fn_hz, zeta) = (40.0, 0.02);
    let wn = 2.0 * std::f64::consts::PI * fn_hz;
    let wd = wn * (1.0f64 - zeta * zeta).sqrt();
    let (r, theta) = ((-zeta * wn / fs).exp(), wd / fs);
    for (i, f) in joined
        .frequency_hz
        .iter()
        .enumerate()
        .filter(|(_, f)| **f > 2.0 && **f < 150.0)
    {
        let zi = Complex64::from_polar(1.0, -2.0 * std::f64::consts::PI * f / fs);
        let h = (r * theta.sin() * zi / (1.0 - 2.0 * r * theta.cos() * zi + r * r * zi * zi))
            / (wd * fs);
        let e = (joined.outputs[0].h1[i] - h).norm() / h.norm();
        // The automatic frame ends where the response has decayed to 1 % (-40 dB): the
        // truncated tail costs about that much near the resonance.
        assert!(e < 0.02, "{f} Hz: relative error {e}");
    }
}

#[test]
fn frf_csv_round_trip_through_a_file() {
    let rec = continuous_hits(1000.0, 6000, &[(500, 5.0), (3000, 5.0)]);
    let r = frf::estimate(&rec, &FrfConfig::new("force", "x1,x2")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("frf.csv");
    std::fs::write(&p, r.to_csv()).unwrap();
    let back = FrfResult::read_csv(&p).unwrap();
    assert_eq!(back.frequency_hz, r.frequency_hz);
    assert_eq!(back.outputs.len(), 2);
    assert_eq!(back.averages, 2);
    assert_eq!(back.outputs[1].coherence, r.outputs[1].coherence);
    assert_eq!(back.outputs[0].form, frf::FrfForm::Receptance);
}
