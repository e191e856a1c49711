//! FRF estimation: real analyser records, synthesized hammer and shaker tests with analytic
//! answers, scipy golden files, and the `modalkit frf` command.

mod common;

use std::path::Path;

use modalkit::frf::{self, FrfConfig, FrfError, FrfResult};
use modalkit::io::{self, ReadOptions};
use modalkit::{Channel, Recording, Source};
use num_complex::Complex64;

use common::{floats, modalkit_in, vtb};

fn golden() -> serde_json::Value {
    common::golden("frf_random.json")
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
    let text = std::fs::read_to_string(vtb(name)).unwrap();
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
    let rec = read(&vtb("case1_time.csv"));
    let r = frf::estimate(
        &rec,
        &FrfConfig::new("chan1", frf::OutputSelection::channels(["chan2"])),
    )
    .unwrap();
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
    let rec = read(&vtb("case2_time.csv"));
    let err = frf::estimate(
        &rec,
        &FrfConfig::new("chan1", frf::OutputSelection::channels(["chan2"])),
    )
    .unwrap_err();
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
    let cfg = FrfConfig::new("force", frf::OutputSelection::channels(["x1", "x2"]));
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
    let r = frf::estimate(
        &rec,
        &FrfConfig::new("force", frf::OutputSelection::channels(["x1", "x2"])),
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("frf.csv");
    std::fs::write(&p, r.to_csv()).unwrap();
    let back = FrfResult::read_csv(&p).unwrap();
    assert_eq!(back.frequency_hz, r.frequency_hz);
    assert_eq!(back.outputs.len(), 2);
    assert_eq!(back.averages, 2);
    let same = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .all(|(x, y)| x == y || (x.is_nan() && y.is_nan()))
    };
    assert!(same(&back.outputs[1].coherence, &r.outputs[1].coherence));
    assert_eq!(back.outputs[0].form, Some(frf::FrfForm::Receptance));
}

#[test]
fn random_h1_h2_coherence_equal_scipy_csd_over_welch() {
    let g = golden();
    let fs = g["sample_rate_hz"].as_f64().unwrap();
    let rec = Recording::new(
        fs,
        vec![
            Channel::new("force", "N", floats(&g["force"])),
            Channel::new("x1", "m", floats(&g["x1"])),
            Channel::new("x2", "m", floats(&g["x2"])),
        ],
        Source::default(),
    )
    .unwrap();
    let s = &g["settings"];
    let mut welch = modalkit::spectral::WelchConfig::new(s["nperseg"].as_u64().unwrap() as usize);
    welch.noverlap = Some(s["noverlap"].as_u64().unwrap() as usize);
    let mut cfg = FrfConfig::new("force", frf::OutputSelection::channels(["x1", "x2"]));
    cfg.welch = Some(welch);
    let r = frf::estimate(&rec, &cfg).unwrap();
    assert_eq!(r.settings.excitation, frf::Excitation::Random);
    assert_eq!(r.averages, (4096 - 128) / 128);
    assert_eq!(r.frequency_hz, floats(&g["frequency_hz"]));
    let close = |a: f64, b: f64, scale: f64| (a - b).abs() <= 1e-9 * scale;
    for (o, go) in r.outputs.iter().zip(g["outputs"].as_array().unwrap()) {
        assert_eq!(o.name, go["name"].as_str().unwrap());
        let (h1r, h1i) = (floats(&go["h1_re"]), floats(&go["h1_im"]));
        let (h2r, h2i) = (floats(&go["h2_re"]), floats(&go["h2_im"]));
        let coh = floats(&go["coherence"]);
        for i in 0..r.frequency_hz.len() {
            let s1 = h1r[i].hypot(h1i[i]);
            assert!(
                close(o.h1[i].re, h1r[i], s1) && close(o.h1[i].im, h1i[i], s1),
                "H1 line {i}"
            );
            let s2 = h2r[i].hypot(h2i[i]);
            assert!(
                close(o.h2[i].re, h2r[i], s2) && close(o.h2[i].im, h2i[i], s2),
                "H2 line {i}"
            );
            assert!((o.coherence[i] - coh[i]).abs() < 1e-9, "coherence line {i}");
        }
    }
    // The pure delay: phase -2 pi f d / fs (not +), at lines the noise leaves alone.
    let d = g["delay_samples"].as_f64().unwrap();
    let x1 = &r.outputs[0];
    for (i, f) in r.frequency_hz.iter().enumerate().skip(1).take(60) {
        let want = -2.0 * std::f64::consts::PI * f * d / fs;
        let err = (x1.h1[i] * Complex64::from_polar(1.0, -want)).arg();
        assert!(
            err.abs() < 0.05,
            "{f} Hz: phase {} vs {want}",
            x1.h1[i].arg()
        );
        assert!(x1.coherence[i] > 0.9);
    }
}

use modalkit::model::spring_mass_chain;
use modalkit::model::synth::{self, Acquisition, DoubleHit, HammerTest, ResponseKind};
use modalkit::model::{FrfForm, Mdof};

/// The 3-DOF chain of the hammer and random tests: modes near 18, 50 and 73 Hz.
fn three_dof() -> Mdof {
    spring_mass_chain(&[1.0, 1.0, 1.0], &[4e4, 4e4, 4e4], None)
        .unwrap()
        .with_modal_damping(&[0.02, 0.02, 0.02])
        .unwrap()
}

fn hammer_test(force_range: Option<f64>, double_hit: usize) -> synth::Synthesized {
    let sys = three_dof();
    let test = HammerTest {
        fs: 2048.0,
        excitation_dof: 0,
        response_dofs: vec![0, 1, 2],
        response_kind: ResponseKind::Acceleration,
        hits: 5,
        peak_force_n: 100.0,
        amplitude_variation: 0.2,
        // A 5 ms half-sine: -10 dB near 200 Hz and -50 dB near fs, so the sampled force is
        // (almost) free of aliasing even without an anti-alias filter in the synthesis.
        pulse_duration_s: 0.005,
        double_hit: Some(DoubleHit {
            hit: double_hit,
            delay_s: 0.05,
            ratio: 0.4,
        }),
        force: Acquisition {
            noise_rms: 0.02,
            range: force_range,
            quantization_bits: None,
        },
        response: Acquisition {
            noise_rms: 0.01,
            range: None,
            quantization_bits: None,
        },
        // 5 s between hits: the 14 Hz mode (zeta 0.02) has decayed by 80 dB.
        spacing_s: Some(5.0),
        seed: 7,
        ..HammerTest::default()
    };
    synth::hammer(&sys, &test).unwrap()
}

#[test]
fn hammer_3dof_rejects_double_and_overloaded_hits_and_matches_the_analytic_frf() {
    // Clip exactly one hit: a range between the largest and second largest peak.
    let clean = hammer_test(None, 1);
    let fs = clean.recording.sample_rate_hz;
    let force = &clean.recording.channels[0].samples;
    let mut peaks: Vec<f64> = clean
        .truth
        .hits
        .iter()
        .map(|h| {
            let i0 = (h.start_s * fs) as usize;
            force[i0..i0 + 8].iter().copied().fold(0.0, f64::max)
        })
        .collect();
    let largest = (0..5)
        .max_by(|&a, &b| peaks[a].total_cmp(&peaks[b]))
        .unwrap();
    // The peaks do not depend on which hit bounces: pick one that is not the clipped one.
    let double = if largest == 1 { 2 } else { 1 };
    peaks.sort_by(f64::total_cmp);
    let range = 0.5 * (peaks[3] + peaks[4]);
    let s = hammer_test(Some(range), double);
    let clipped: Vec<usize> = (0..5).filter(|&i| s.truth.hits[i].force_clipped).collect();
    assert_eq!(clipped.len(), 1);
    assert_eq!(clipped[0], largest);

    // The noise added after clipping hides the flat top of a 10-sample pulse: the overload is
    // found from the hammer's declared range, as the sensor's data sheet gives it.
    let mut cfg = FrfConfig::new(
        "force",
        frf::OutputSelection::channels(["acc1", "acc2", "acc3"]),
    );
    cfg.force_range = Some(range);
    let r = frf::estimate(&s.recording, &cfg).unwrap();
    assert_eq!(r.hits.len(), 5, "{:#?}", r.hits);
    for (i, h) in r.hits.iter().enumerate() {
        let truth = &s.truth.hits[i];
        assert!(
            (h.start_s - truth.start_s).abs() < 0.05,
            "hit {i} at {}",
            h.start_s
        );
        let want = if i == double {
            "double-hit"
        } else if i == clipped[0] {
            "overload"
        } else {
            "ok"
        };
        assert_eq!(h.reason, want, "hit {i}: {}", h.detail);
        assert_eq!(h.accepted, want == "ok");
    }
    assert_eq!(r.averages, 3);
    assert!(r.warnings.iter().any(|w| w.code == "hits-rejected"));
    // The averaged H1 matches the analytic accelerance within the stated random error, across
    // the band the hits excite (between 10 Hz and the -10 dB bandwidth; below 10 Hz the tiny
    // accelerance is swamped by the small aliased part of the force).
    let band = r.excited_band_hz();
    assert!(
        band > 150.0,
        "a 5 ms half-sine excites past 150 Hz, got {band}"
    );
    let sys = three_dof();
    let (mut lines, mut within_2, mut within_4) = (0, 0, 0);
    for (j, o) in r.outputs.iter().enumerate() {
        assert_eq!(o.form, Some(FrfForm::Accelerance));
        let err = o.random_error.as_ref().unwrap();
        for (i, f) in r.frequency_hz.iter().enumerate() {
            if *f < 10.0 || *f > band.min(150.0) {
                continue;
            }
            let w = 2.0 * std::f64::consts::PI * f;
            let h = sys.frf(w, j, 0, FrfForm::Accelerance).unwrap();
            let rel = (o.h1[i].norm() / h.norm() - 1.0).abs();
            lines += 1;
            within_2 += usize::from(rel <= 2.0 * err[i]);
            within_4 += usize::from(rel <= 4.0 * err[i] + 1e-3);
        }
    }
    let (p2, p4) = (
        within_2 as f64 / lines as f64,
        within_4 as f64 / lines as f64,
    );
    // For Gaussian errors 95 % fall within 2 e. Bendat and Piersol's e assumes many averages
    // and uses the true coherence; with 3 hits the estimated coherence is biased high, so e is
    // somewhat optimistic where the response is near the noise (acc3 above 100 Hz).
    assert!(
        p2 > 0.8 && p4 > 0.97,
        "{lines} lines: {p2} within 2 e, {p4} within 4 e"
    );
}

/// A shaker test on the 3-DOF chain: white force in 0..fs/2, responses at DOFs 1 and 3.
fn shaker_test(
    force_noise: f64,
    response_noise: f64,
    duration_s: f64,
    nperseg: usize,
) -> (synth::Synthesized, FrfResult) {
    let test = synth::RandomTest {
        fs: 512.0,
        duration_s,
        excitation_dof: 0,
        response_dofs: vec![0, 2],
        response_kind: ResponseKind::Acceleration,
        force_rms_n: 10.0,
        band_hz: [0.0, 256.0],
        force: Acquisition {
            noise_rms: force_noise,
            ..Acquisition::default()
        },
        response: Acquisition {
            noise_rms: response_noise,
            ..Acquisition::default()
        },
        seed: 11,
    };
    let s = synth::random(&three_dof(), &test).unwrap();
    let mut cfg = FrfConfig::new("force", frf::OutputSelection::channels(["acc1", "acc3"]));
    cfg.welch = Some(modalkit::spectral::WelchConfig::new(nperseg));
    let r = frf::estimate(&s.recording, &cfg).unwrap();
    (s, r)
}

/// Median over lines in [lo, hi] Hz of |H_est| / |H_true| for output `j` (DOF `dof`).
fn median_ratio(r: &FrfResult, j: usize, dof: usize, h2: bool, lo: f64, hi: f64) -> f64 {
    let sys = three_dof();
    let o = &r.outputs[j];
    let mut v: Vec<f64> = r
        .frequency_hz
        .iter()
        .enumerate()
        .filter(|(_, f)| **f >= lo && **f <= hi)
        .map(|(i, f)| {
            let h = sys
                .frf(2.0 * std::f64::consts::PI * f, dof, 0, FrfForm::Accelerance)
                .unwrap();
            (if h2 { o.h2[i] } else { o.h1[i] }).norm() / h.norm()
        })
        .collect();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[test]
fn shaker_h1_matches_the_analytic_frf_with_coherence_near_one() {
    // 8 s segments (df = 0.125 Hz) resolve the 14 Hz mode's half-power band of 0.57 Hz.
    let (_, r) = shaker_test(0.0, 1e-3, 128.0, 4096);
    assert_eq!(r.settings.excitation, frf::Excitation::Random);
    assert_eq!(r.averages, 31);
    let sys = three_dof();
    let (mut lines, mut within, mut coherent) = (0, 0, 0);
    for (j, dof) in [(0usize, 0usize), (1, 2)] {
        let o = &r.outputs[j];
        let err = o.random_error.as_ref().unwrap();
        for (i, f) in r.frequency_hz.iter().enumerate() {
            if *f < 5.0 || *f > 120.0 {
                continue;
            }
            let h = sys
                .frf(2.0 * std::f64::consts::PI * f, dof, 0, FrfForm::Accelerance)
                .unwrap();
            let e = (o.h1[i] - h).norm() / h.norm();
            lines += 1;
            within += usize::from(e <= 3.0 * err[i] + 0.005);
            coherent += usize::from(o.coherence[i] > 0.98);
            // Hann-windowed segments smear sharp peaks and notches (bias ~ (B_e / B_r)^2 / 3
            // at a resonance, B_e = 0.19 Hz, B_r = 2 zeta f_n >= 0.57 Hz: 3.6 %) and lower the
            // coherence there: bounded everywhere by 8 % and 0.9.
            assert!(e < 0.08, "output {j} at {f} Hz: {e}");
            assert!(
                o.coherence[i] > 0.9,
                "output {j} at {f} Hz: coherence {}",
                o.coherence[i]
            );
        }
    }
    let (p_within, p_coherent) = (within as f64 / lines as f64, coherent as f64 / lines as f64);
    assert!(
        p_within > 0.95,
        "{p_within} of {lines} lines within 3 e + 0.5 %"
    );
    assert!(
        p_coherent > 0.9,
        "{p_coherent} of {lines} lines with coherence > 0.98"
    );
}

#[test]
fn output_noise_biases_h2_and_input_noise_biases_h1() {
    // The driving-point accelerance (acc1) tends to 1/m = 1 above the modes, so between 100 and
    // 250 Hz the response is as large as the force: 10 m/s^2 rms over the band.
    // Output noise of 5 m/s^2 rms: H1 = G_fx / G_ff is untouched (the noise is uncorrelated
    // with f), H2 = G_xx / conj(G_fx) grows by 1 + G_nn / G_vv, about 1.25 there.
    let (_, out_noise) = shaker_test(0.0, 5.0, 64.0, 1024);
    let h1 = median_ratio(&out_noise, 0, 0, false, 100.0, 250.0);
    let h2 = median_ratio(&out_noise, 0, 0, true, 100.0, 250.0);
    assert!((h1 - 1.0).abs() < 0.02, "H1 with output noise: {h1}");
    assert!(h2 > 1.15, "H2 with output noise: {h2}");
    // Input noise of 5 N rms on a 10 N white force: G_ff grows by 25 %, so |H1| = |H| / 1.25
    // everywhere, while H2 = G_xx / conj(G_fx) does not see it.
    let (_, in_noise) = shaker_test(5.0, 0.0, 64.0, 1024);
    let h1 = median_ratio(&in_noise, 0, 0, false, 100.0, 250.0);
    let h2 = median_ratio(&in_noise, 0, 0, true, 100.0, 250.0);
    assert!((h1 - 1.0 / 1.25).abs() < 0.02, "H1 with input noise: {h1}");
    assert!((h2 - 1.0).abs() < 0.02, "H2 with input noise: {h2}");
}

#[test]
fn cli_frf_json_csv_and_plot_on_the_analyser_record() {
    let dir = tempfile::tempdir().unwrap();
    let case1 = vtb("case1_time.csv");
    let out = modalkit_in(
        &[
            "frf",
            case1.to_str().unwrap(),
            "--input",
            "chan1",
            "--output",
            "chan2",
            "--json",
            "--out",
            "h.csv",
            "--plot",
            "h.svg",
        ],
        dir.path(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["command"], "frf");
    assert_eq!(doc["schema_version"], 1);
    assert_eq!(doc["averages"], 1);
    let f = doc["frequency_hz"].as_array().unwrap();
    let frf0 = &doc["frf"][0];
    assert_eq!(frf0["output"], "chan2");
    assert_eq!(frf0["h1"]["re"].as_array().unwrap().len(), f.len());
    assert_eq!(frf0["coherence"].as_array().unwrap().len(), f.len());
    let hit = &doc["hits"][0];
    for k in [
        "source",
        "start_s",
        "peak_force",
        "pulse_width_s",
        "bandwidth_hz",
        "accepted",
        "reason",
    ] {
        assert!(hit.get(k).is_some(), "hits[0].{k}");
    }
    // The response rings on to the end of the 3.2 s record: flagged, not hidden.
    assert_eq!(hit["reason"], "response-not-decayed");
    let codes: Vec<&str> = doc["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w["code"].as_str().unwrap())
        .collect();
    assert!(codes.contains(&"coherence-one-average"), "{codes:?}");
    assert!(codes.contains(&"response-not-decayed"), "{codes:?}");
    assert_eq!(doc["settings"]["window"], "none");
    // CSV text does not say how many bits its samples hold: `--precision auto` is f64.
    assert_eq!(doc["settings"]["precision"], "f64");
    // The CSV reads back (as `modalkit modes` does) with the same lines.
    let back = FrfResult::read_csv(&dir.path().join("h.csv")).unwrap();
    assert_eq!(back.frequency_hz.len(), f.len());
    assert_eq!(back.outputs[0].name, "chan2");
    let svg = std::fs::read_to_string(dir.path().join("h.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("coherence"));
}

#[test]
fn cli_frf_says_no_impact_on_case2_with_exit_code_2() {
    let dir = tempfile::tempdir().unwrap();
    let case2 = vtb("case2_time.csv");
    let out = modalkit_in(
        &[
            "frf",
            case2.to_str().unwrap(),
            "--input",
            "chan1",
            "--output",
            "chan2",
            "--json",
        ],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty(), "nothing on stdout for an error");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.starts_with("error: no impact found on force channel 'chan1'"),
        "{err}"
    );
    assert!(err.contains("hint:"), "{err}");
}

#[test]
fn cli_frf_exponential_window_is_recorded_for_damping_correction() {
    let dir = tempfile::tempdir().unwrap();
    let case1 = vtb("case1_time.csv");
    let out = modalkit_in(
        &[
            "frf",
            case1.to_str().unwrap(),
            "--input",
            "1",
            "--output",
            "2",
            "--window",
            "force-exponential",
            "--exponential",
            "0.05",
            "--json",
        ],
        dir.path(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let tau = doc["exponential_window"]["tau_s"].as_f64().unwrap();
    // w[L-1] = 0.05 over 4096 samples at 1280 Hz: tau = (4095 / 1280) / ln(20).
    assert!((tau - 4095.0 / 1280.0 / 20f64.ln()).abs() < 1e-12, "{tau}");
    assert_eq!(
        doc["hits"][0]["reason"], "ok",
        "the window makes the response decay"
    );
    // Bad combinations are usage errors.
    let bad = modalkit_in(
        &[
            "frf",
            case1.to_str().unwrap(),
            "--input",
            "1",
            "--output",
            "2",
            "--exponential",
            "0.05",
        ],
        dir.path(),
    );
    assert_eq!(bad.status.code(), Some(2));
}

/// Textbook Example 4.2 (double hammer impact), with the errata: impulses of 0.2 N s at t = 0
/// and 0.1 N s at t = 0.1 s on m = 1 kg, c = 0.5 kg/s, k = 4 N/m. The response is eq. 4.55
/// (oracle: x(0.5 s) = 0.106979 m); the force is two 5 ms half-sines of those areas.
#[test]
fn textbook_example_4_2_double_hit_is_rejected() {
    let (m, c, k) = (1.0f64, 0.5f64, 4.0f64);
    let wn = (k / m).sqrt();
    let zeta = c / (2.0 * (k * m).sqrt());
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let g = |t: f64| {
        if t < 0.0 {
            0.0
        } else {
            (-zeta * wn * t).exp() * (wd * t).sin() / (m * wd)
        }
    };
    let x = |t: f64| 0.2 * g(t) + 0.1 * g(t - 0.1);
    assert!(
        (x(0.5) - 0.106979).abs() < 1e-6,
        "eq. 4.55 at 0.5 s: {}",
        x(0.5)
    );
    let fs = 1000.0;
    let (t0, n) = (0.5, 20_000);
    let width = 5;
    let mut force = vec![0.0; n];
    for (at_s, area) in [(0.0, 0.2), (0.1, 0.1)] {
        let at = ((t0 + at_s) * fs) as usize;
        // A half-sine of duration T has area 2 A T / pi.
        let amp = area * std::f64::consts::PI / (2.0 * width as f64 / fs);
        for j in 0..width {
            force[at + j] = amp * (std::f64::consts::PI * (j as f64 + 0.5) / width as f64).sin();
        }
    }
    let disp: Vec<f64> = (0..n).map(|i| x(i as f64 / fs - t0)).collect();
    let rec = Recording::new(
        fs,
        vec![
            Channel::new("force", "N", force),
            Channel::new("x", "m", disp),
        ],
        Source::default(),
    )
    .unwrap();
    match frf::estimate(
        &rec,
        &FrfConfig::new("force", frf::OutputSelection::channels(["x"])),
    ) {
        Err(FrfError::NoUsableHit { hits, .. }) => {
            assert_eq!(hits.len(), 1, "the second impact belongs to the first hit");
            assert_eq!(hits[0].reason, "double-hit");
            assert!(hits[0].detail.contains("50 %"), "{}", hits[0].detail);
            assert!(hits[0].detail.contains("0.1000 s"), "{}", hits[0].detail);
        }
        other => panic!("expected the double hit to be rejected, got {other:?}"),
    }
}

/// Every number of an FRF result as bits (NaN included), for exact comparisons.
fn result_bits(r: &FrfResult) -> Vec<u64> {
    let mut bits: Vec<u64> = r.frequency_hz.iter().map(|f| f.to_bits()).collect();
    for o in &r.outputs {
        for h in o.h1.iter().chain(&o.h2) {
            bits.extend([h.re.to_bits(), h.im.to_bits()]);
        }
        bits.extend(o.coherence.iter().map(|g| g.to_bits()));
        bits.extend(o.random_error.iter().flatten().map(|e| e.to_bits()));
    }
    bits
}

#[test]
fn impact_result_is_bit_identical_on_any_number_of_threads() {
    let s = hammer_test(None, 4);
    let mut cfg = FrfConfig::new(
        "force",
        frf::OutputSelection::channels(["acc1", "acc2", "acc3"]),
    );
    // A response range only the loudest hit reaches: its overload is found while the responses
    // are summed, which then start over without it.
    let peak = s.recording.channels[1]
        .samples
        .iter()
        .fold(0.0f64, |a, v| a.max(v.abs()));
    cfg.response_range = Some(peak);
    let mut runs = Vec::new();
    for threads in [1, 2, 3] {
        cfg.threads = Some(threads);
        runs.push(frf::estimate(&s.recording, &cfg).unwrap());
    }
    let reasons: Vec<&str> = runs[0].hits.iter().map(|h| h.reason.as_str()).collect();
    assert_eq!(
        reasons.iter().filter(|r| **r == "overload").count(),
        1,
        "{reasons:?}"
    );
    assert!(
        runs[0]
            .hits
            .iter()
            .any(|h| h.detail.contains("response 'acc1'"))
    );
    assert_eq!(reasons.iter().filter(|r| **r == "double-hit").count(), 1);
    assert_eq!(runs[0].averages, 3);
    for r in &runs[1..] {
        assert_eq!(r.hits, runs[0].hits);
        assert_eq!(r.averages, runs[0].averages);
        assert_eq!(result_bits(r), result_bits(&runs[0]));
    }
}

/// Lines of `r`'s first-output H1 between 10 Hz and the hits' bandwidth (capped at 150 Hz) that
/// lie within 2 and 4 random errors of the analytic FRF of `form`: (lines, within 2, within 4).
fn within_random_error(r: &FrfResult, form: FrfForm) -> (usize, usize, usize) {
    let band = r.excited_band_hz().min(150.0);
    let sys = three_dof();
    let (mut lines, mut within_2, mut within_4) = (0, 0, 0);
    for (j, o) in r.outputs.iter().enumerate() {
        let err = o.random_error.as_ref().unwrap();
        for (i, f) in r.frequency_hz.iter().enumerate() {
            if *f < 10.0 || *f > band {
                continue;
            }
            let h = sys.frf(2.0 * std::f64::consts::PI * f, j, 0, form).unwrap();
            let rel = (o.h1[i].norm() / h.norm() - 1.0).abs();
            lines += 1;
            within_2 += usize::from(rel <= 2.0 * err[i]);
            within_4 += usize::from(rel <= 4.0 * err[i] + 1e-3);
        }
    }
    (lines, within_2, within_4)
}

#[test]
fn accelerance_converts_to_the_analytic_receptance_and_mobility() {
    let s = hammer_test(None, 1);
    let r = frf::estimate(
        &s.recording,
        &FrfConfig::new(
            "force",
            frf::OutputSelection::channels(["acc1", "acc2", "acc3"]),
        ),
    )
    .unwrap();
    let x = r.to_form(FrfForm::Receptance).unwrap();
    let v = r.to_form(FrfForm::Mobility).unwrap();
    for (o, (ox, ov)) in r.outputs.iter().zip(x.outputs.iter().zip(&v.outputs)) {
        assert_eq!(ox.form, Some(FrfForm::Receptance));
        assert_eq!((ox.unit.as_str(), ox.frf_unit.as_str()), ("m", "m/N"));
        assert_eq!(ov.frf_unit, "(m/s)/N");
        assert_eq!(ox.coherence, o.coherence);
        assert!(
            ox.h1[0].re.is_nan(),
            "0 Hz has no receptance from accelerance"
        );
        for (i, f) in r.frequency_hz.iter().enumerate().skip(1) {
            // Accelerance = -w^2 receptance = j w mobility.
            let w = 2.0 * std::f64::consts::PI * f;
            let want_x = o.h1[i] / -(w * w);
            let want_v = o.h1[i] / Complex64::new(0.0, w);
            assert!(
                (ox.h1[i] - want_x).norm() <= 1e-12 * want_x.norm(),
                "line {i}"
            );
            assert!(
                (ov.h1[i] - want_v).norm() <= 1e-12 * want_v.norm(),
                "line {i}"
            );
            assert!((ox.h2[i] - o.h2[i] / -(w * w)).norm() <= 1e-12 * ox.h2[i].norm());
        }
    }
    // And the converted H1 agrees with the analytic receptance as the measured H1 with the
    // analytic accelerance: the same share of lines within the stated random error.
    let (lines, a2, a4) = within_random_error(&r, FrfForm::Accelerance);
    let (lines_x, x2, x4) = within_random_error(&x, FrfForm::Receptance);
    assert_eq!(lines, lines_x);
    assert!(lines > 100, "{lines}");
    assert!((a2 as i64 - x2 as i64).abs() <= 2 && (a4 as i64 - x4 as i64).abs() <= 2);
    assert!(x2 as f64 > 0.8 * lines as f64 && x4 as f64 > 0.97 * lines as f64);
    // Already in that form: unchanged. Not a motion unit: an error that says so.
    assert_eq!(r.to_form(FrfForm::Accelerance).unwrap(), r);
    let mut volts = r.clone();
    volts.outputs[0].unit = "V".into();
    volts.outputs[0].form = None;
    let err = volts.to_form(FrfForm::Receptance).unwrap_err().to_string();
    assert!(err.contains("'V' is not a motion unit"), "{err}");
}

#[test]
fn cli_frf_form_flag_converts_and_states_the_form() {
    let dir = tempfile::tempdir().unwrap();
    let s = hammer_test(None, 1);
    let path = dir.path().join("hammer.csv");
    let mut file = std::fs::File::create(&path).unwrap();
    io::write_csv(&s.recording, &mut file).unwrap();
    drop(file);
    let run = |extra: &[&str]| -> serde_json::Value {
        let mut args = vec![
            "frf",
            path.to_str().unwrap(),
            "--input",
            "force",
            "--output",
            "acc1,acc2",
            "--json",
        ];
        args.extend_from_slice(extra);
        let out = modalkit_in(&args, dir.path());
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let measured = run(&[]);
    let receptance = run(&["--form", "receptance", "--out", "x.csv"]);
    // The envelope's input is the file read (with its sha256); the force channel is apart.
    assert_eq!(measured["input"]["sha256"].as_str().unwrap().len(), 64);
    assert_eq!(measured["input_channel"]["name"], "force");
    assert_eq!(measured["frf"][0]["form"], "accelerance");
    assert_eq!(measured["settings"]["form"], "measured");
    assert_eq!(receptance["settings"]["form"], "receptance");
    let (a, x) = (&measured["frf"][1], &receptance["frf"][1]);
    assert_eq!(x["form"], "receptance");
    assert_eq!(x["unit"], "m/N");
    let f = receptance["frequency_hz"].as_array().unwrap();
    for i in [5, 50, 200] {
        let w = 2.0 * std::f64::consts::PI * f[i].as_f64().unwrap();
        let re = |d: &serde_json::Value| d["h1"]["re"][i].as_f64().unwrap();
        assert!(
            (re(x) + re(a) / (w * w)).abs() <= 1e-12 * re(x).abs(),
            "line {i}"
        );
    }
    // The CSV states the form too, and reads back as receptance.
    let back = FrfResult::read_csv(&dir.path().join("x.csv")).unwrap();
    assert_eq!(back.outputs[1].form, Some(FrfForm::Receptance));
    assert_eq!(back.outputs[1].frf_unit, "m/N");
}

/// Over the lines between `lo` and `hi` Hz, every output: the largest |a - b| / |b| of H1,
/// and the largest |a - b| relative to the output's largest |b| there.
fn worst_h1_relative(a: &FrfResult, b: &FrfResult, lo: f64, hi: f64) -> (f64, f64) {
    let (mut worst, mut worst_of_peak) = (0.0f64, 0.0f64);
    let band = |f: &f64| *f >= lo && *f <= hi;
    for (oa, ob) in a.outputs.iter().zip(&b.outputs) {
        let lines = || b.frequency_hz.iter().enumerate().filter(|(_, f)| band(f));
        let peak = lines().map(|(i, _)| ob.h1[i].norm()).fold(0.0, f64::max);
        for (i, _) in lines() {
            let d = (oa.h1[i] - ob.h1[i]).norm();
            worst = worst.max(d / ob.h1[i].norm());
            worst_of_peak = worst_of_peak.max(d / peak);
        }
    }
    (worst, worst_of_peak)
}

/// The hit logs agree, the bandwidths (from each pulse's spectrum) within `tol` relative.
fn same_hit_log(a: &FrfResult, b: &FrfResult, tol: f64) {
    assert_eq!(a.hits.len(), b.hits.len());
    for (x, y) in a.hits.iter().zip(&b.hits) {
        assert_eq!(
            (x.accepted, &x.reason, &x.detail),
            (y.accepted, &y.reason, &y.detail)
        );
        assert_eq!((x.start_s, x.peak_force), (y.start_s, y.peak_force));
        assert!(
            (x.bandwidth_hz - y.bandwidth_hz).abs() <= tol * y.bandwidth_hz.abs(),
            "{} against {} Hz",
            x.bandwidth_hz,
            y.bandwidth_hz
        );
    }
}

#[test]
fn f32_ffts_agree_with_f64_on_a_noisy_hammer_test_and_keep_the_hit_log() {
    // Single-precision FFTs (what `--precision auto` runs on float32 and 16/24-bit WAV
    // input): the same hits, checks and averages; over the excited band H1 within 1e-3 of
    // the f64 result line by line (the deepest antiresonances are the worst lines) and within
    // 1e-5 of each output's peak |H1|.
    let s = hammer_test(None, 2);
    let mut cfg = FrfConfig::new(
        "force",
        frf::OutputSelection::channels(["acc1", "acc2", "acc3"]),
    );
    let double = frf::estimate(&s.recording, &cfg).unwrap();
    cfg.precision = modalkit::spectral::Precision::F32;
    let single = frf::estimate(&s.recording, &cfg).unwrap();
    same_hit_log(&single, &double, 1e-6);
    let reasons =
        |r: &FrfResult| -> Vec<String> { r.hits.iter().map(|h| h.reason.clone()).collect() };
    assert_eq!(single.averages, double.averages);
    assert_eq!(double.averages, 4, "{:?}", reasons(&double));
    assert_ne!(
        result_bits(&single),
        result_bits(&double),
        "f32 FFTs were not used"
    );
    let band = double.excited_band_hz().min(150.0);
    let (worst, of_peak) = worst_h1_relative(&single, &double, 10.0, band);
    assert!(
        worst < 1e-3 && of_peak < 1e-5,
        "worst H1 difference {worst:e} relative, {of_peak:e} of the peak"
    );
    for (a, b) in single.outputs.iter().zip(&double.outputs) {
        for (i, f) in double.frequency_hz.iter().enumerate() {
            if *f >= 10.0 && *f <= band {
                assert!((a.coherence[i] - b.coherence[i]).abs() < 1e-4, "{f} Hz");
            }
        }
    }
}

#[test]
fn f32_ffts_find_the_same_peak_on_the_real_analyser_record() {
    // The real hammer record (analyser export, one hit, response ringing to the record's
    // end): single-precision FFTs put the 212 Hz peak on the same line, at the same
    // interpolated frequency within 1e-6 Hz, with H1 within 1e-4 (relative) around it; the
    // pulse's bandwidth in the hit log agrees within 1e-6.
    let rec = read(&vtb("case1_time.csv"));
    let mut cfg = FrfConfig::new("chan1", frf::OutputSelection::channels(["chan2"]));
    let double = frf::estimate(&rec, &cfg).unwrap();
    cfg.precision = modalkit::spectral::Precision::F32;
    let single = frf::estimate(&rec, &cfg).unwrap();
    same_hit_log(&single, &double, 1e-6);
    let f = &double.frequency_hz;
    let (hd, hs) = (&double.outputs[0].h1, &single.outputs[0].h1);
    let i = peak_in(f, hd, 150.0, 300.0);
    assert_eq!(peak_in(f, hs, 150.0, 300.0), i);
    let (pd, ps) = (
        interpolated_peak_hz(f, hd, i),
        interpolated_peak_hz(f, hs, i),
    );
    assert!((pd - 212.0).abs() < 1.0, "peak at {pd} Hz");
    assert!((pd - ps).abs() < 1e-6, "{pd} against {ps} Hz");
    let (worst, of_peak) = worst_h1_relative(&single, &double, f[i] - 20.0, f[i] + 20.0);
    assert!(
        worst < 1e-4 && of_peak < 1e-5,
        "worst H1 difference {worst:e} relative, {of_peak:e} of the peak"
    );
}
