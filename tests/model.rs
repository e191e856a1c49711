//! Synthesized records against closed forms, and the `model` / `synth` commands.

mod common;

use std::f64::consts::PI;

use common::{json_ok, modalkit_in};

use modalkit::model::spring_mass_chain;
use modalkit::model::synth::{
    self, Acquisition, DecayRecord, DoubleHit, HammerTest, RandomTest, ResponseKind,
    forced_response, hammer, mdof_decay, random, sdof_decay,
};
use modalkit::model::{FrfForm, Mdof, Sdof, ShapeNormalization};
use modalkit::spectral::{WelchConfig, welch};

fn three_dof() -> Mdof {
    spring_mass_chain(&[1.0, 1.5, 1.0], &[4e4, 3e4, 3e4], None)
        .unwrap()
        .with_modal_damping(&[0.02, 0.03, 0.04])
        .unwrap()
}

/// Interpolated local maxima (parabola through three samples).
fn peaks(x: &[f64], fs: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for i in 1..x.len() - 1 {
        let (a, b, c) = (x[i - 1], x[i], x[i + 1]);
        if b > a && b >= c && b > 0.0 {
            let d = 0.5 * (a - c) / (a - 2.0 * b + c);
            out.push(((i as f64 + d) / fs, b - 0.25 * (a - c) * d));
        }
    }
    out
}

#[test]
fn sdof_decay_peaks_follow_the_exponential_envelope() {
    let (f_n, zeta) = (5.0, 0.02);
    let s = Sdof::from_natural_frequency(f_n, zeta, 2.0).unwrap();
    let fs = 500.0; // 100 samples per cycle
    let rec = sdof_decay(
        &s,
        0.01,
        0.0,
        &DecayRecord {
            kind: ResponseKind::Displacement,
            fs,
            duration_s: 4.0,
        },
        &Acquisition::default(),
        0,
    )
    .unwrap();
    let p = peaks(&rec.recording.channels[0].samples, fs);
    assert!(p.len() >= 15);
    let wn = 2.0 * PI * f_n;
    // Every peak lies on A e^(-zeta w_n t) with one A (peaks sit at a fixed phase of the sine).
    let a0 = p[0].1 * (zeta * wn * p[0].0).exp();
    for (t, v) in &p {
        let env = a0 * (-zeta * wn * t).exp();
        assert!((v - env).abs() < 1e-5 * a0, "peak at {t}: {v} vs {env}");
    }
    // Successive peaks one damped period apart.
    let td = 2.0 * PI / s.omega_d();
    for w in p.windows(2) {
        assert!((w[1].0 - w[0].0 - td).abs() < 1e-5);
    }
}

#[test]
fn mdof_decay_matches_modal_superposition_and_an_independent_integrator() {
    let sys = three_dof();
    let x0 = [0.01, -0.005, 0.002];
    let v0 = [0.0, 0.3, 0.0];
    let fs = 1000.0;
    let rec = mdof_decay(
        &sys,
        &x0,
        &v0,
        &[0, 2],
        &DecayRecord {
            kind: ResponseKind::Displacement,
            fs,
            duration_s: 1.0,
        },
        &Acquisition::default(),
        0,
    )
    .unwrap();
    for i in [0, 17, 333, 999] {
        let x = sys.free_response(&x0, &v0, i as f64 / fs).unwrap();
        assert!((rec.recording.channels[0].samples[i] - x[0]).abs() < 1e-12);
        assert!((rec.recording.channels[1].samples[i] - x[2]).abs() < 1e-12);
    }
    // Non-proportional damping goes through the full state space; check it against RK4.
    let general = spring_mass_chain(&[2.0, 1.0], &[20.0, 10.0], Some(&[0.5, 1.0])).unwrap();
    let rec = mdof_decay(
        &general,
        &[0.01, 0.0],
        &[0.0, 0.0],
        &[0, 1],
        &DecayRecord {
            kind: ResponseKind::Velocity,
            fs: 100.0,
            duration_s: 5.0,
        },
        &Acquisition::default(),
        0,
    )
    .unwrap();
    let (m, c, k) = (
        general.mass().clone(),
        general.damping().clone(),
        general.stiffness().clone(),
    );
    let deriv = |s: &[f64; 4]| -> [f64; 4] {
        let x = [s[0], s[1]];
        let v = [s[2], s[3]];
        let mut a = [0.0; 2];
        for i in 0..2 {
            let f: f64 = (0..2).map(|j| -c[(i, j)] * v[j] - k[(i, j)] * x[j]).sum();
            a[i] = f / m[(i, i)];
        }
        [v[0], v[1], a[0], a[1]]
    };
    let mut s = [0.01, 0.0, 0.0, 0.0];
    let h = 1e-4;
    for step in 0..50_000 {
        if step % 100 == 0 {
            let i = step / 100;
            assert!((rec.recording.channels[0].samples[i] - s[2]).abs() < 1e-10);
            assert!((rec.recording.channels[1].samples[i] - s[3]).abs() < 1e-10);
        }
        let k1 = deriv(&s);
        let add = |a: &[f64; 4], b: &[f64; 4], f: f64| {
            [
                a[0] + f * b[0],
                a[1] + f * b[1],
                a[2] + f * b[2],
                a[3] + f * b[3],
            ]
        };
        let k2 = deriv(&add(&s, &k1, h / 2.0));
        let k3 = deriv(&add(&s, &k2, h / 2.0));
        let k4 = deriv(&add(&s, &k3, h));
        for j in 0..4 {
            s[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
    }
}

/// x(t) = integral of F(tau) h(t - tau) over the pulse, with the analytic half-sine force and
/// the analytic impulse response (composite Simpson, 4000 intervals).
fn convolution(sys: &Mdof, out: usize, inp: usize, start: f64, tp: f64, peak: f64, t: f64) -> f64 {
    let n = 4000;
    let end = (start + tp).min(t);
    if end <= start {
        return 0.0;
    }
    let d = (end - start) / n as f64;
    let f = |tau: f64| {
        peak * (PI * (tau - start) / tp).sin() * sys.impulse_response(out, inp, t - tau).unwrap()
    };
    let mut sum = f(start) + f(end);
    for i in 1..n {
        sum += f(start + i as f64 * d) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    sum * d / 3.0
}

#[test]
fn hammer_response_equals_convolution_of_force_with_impulse_response() {
    let sys = three_dof();
    let fs = 2048.0;
    let test = HammerTest {
        fs,
        excitation_dof: 1,
        response_dofs: vec![0, 1, 2],
        response_kind: ResponseKind::Displacement,
        hits: 2,
        pulse_duration_s: 0.003,
        spacing_s: Some(0.6),
        seed: 7,
        ..HammerTest::default()
    };
    let rec = hammer(&sys, &test).unwrap();
    let hits = &rec.truth.hits;
    assert_eq!(hits.len(), 2);
    let force = &rec.recording.channels[0].samples;
    let scale = rec.recording.channels[2]
        .samples
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    // Samples during the first pulse, just after it, and later (with the second hit's
    // contribution added by superposition).
    for i in [110, 112, 120, 400, 1300, 1500, 2000] {
        let t = i as f64 / fs;
        for (ch, out) in [(1, 0), (2, 1), (3, 2)] {
            let expected: f64 = hits
                .iter()
                .map(|h| convolution(&sys, out, 1, h.start_s, 0.003, h.peak_force_n, t))
                .sum();
            let got = rec.recording.channels[ch].samples[i];
            assert!(
                (got - expected).abs() < 2e-5 * scale,
                "sample {i}, dof {out}: {got} vs {expected}"
            );
        }
    }
    // The force channel is the half-sine at the sample instants.
    let h0 = &hits[0];
    let i = (h0.start_s * fs).ceil() as usize + 2;
    let t = i as f64 / fs;
    assert!((force[i] - h0.peak_force_n * (PI * (t - h0.start_s) / 0.003).sin()).abs() < 1e-9);
}

#[test]
fn forced_response_is_exact_for_piecewise_linear_force() {
    // A triangle pulse is piecewise linear at the samples: compare with its exact convolution.
    let s = Sdof::new(1.0, 400.0, 1.0).unwrap();
    let sys = Mdof::from_sdof(&s);
    let fs = 50.0;
    let mut f = vec![0.0; 200];
    f[1] = 1.0;
    f[2] = 2.0;
    f[3] = 1.0;
    let x = forced_response(&sys, 0, &f, fs, &[0], ResponseKind::Displacement).unwrap();
    // Exact: integral over the triangle (0 -> 2 over 2 samples, back to 0) of F(tau) h(t - tau).
    let n = 20_000;
    for i in [2, 3, 10, 150] {
        let t = i as f64 / fs;
        let end = (4.0 / fs).min(t);
        let d = end / n as f64;
        let force = |tau: f64| {
            let k = tau * fs;
            if k <= 2.0 { k } else { (4.0 - k).max(0.0) }
        };
        let g = |tau: f64| force(tau) * s.impulse_response(t - tau).displacement;
        let mut sum = g(0.0) + g(end);
        for j in 1..n {
            sum += g(j as f64 * d) * if j % 2 == 1 { 4.0 } else { 2.0 };
        }
        let exact = sum * d / 3.0;
        assert!(
            (x[0][i] - exact).abs() < 1e-10,
            "{i}: {} vs {exact}",
            x[0][i]
        );
    }
}

#[test]
fn random_response_psd_is_h_squared_times_force_psd() {
    let sys = spring_mass_chain(&[1.0, 1.0], &[2e4, 2e4], None)
        .unwrap()
        .with_modal_damping(&[0.05])
        .unwrap();
    let fs = 512.0;
    let test = RandomTest {
        fs,
        duration_s: 128.0,
        excitation_dof: 0,
        response_dofs: vec![1],
        response_kind: ResponseKind::Acceleration,
        force_rms_n: 5.0,
        band_hz: [2.0, 200.0],
        seed: 3,
        ..RandomTest::default()
    };
    let rec = random(&sys, &test).unwrap();
    let f = &rec.recording.channels[0].samples;
    let a = &rec.recording.channels[1].samples;
    assert_eq!(rec.recording.channels[1].unit, "m/s^2");
    let nperseg = 4096;
    let cfg = WelchConfig::new(nperseg);
    let gff = welch(f, fs, &cfg).unwrap();
    let gaa = welch(a, fs, &cfg).unwrap();
    let g0 = rec.truth.force_psd_n2_per_hz.unwrap();
    // Averages: K = (N - O) / S segments (Welch, 50 % overlap). For Hann at 50 % overlap the
    // correlation of neighbouring segments is rho = 0.167 (Harris 1978, table of overlap
    // correlation), so each bin's relative variance is (1 + 2 rho^2) / K.
    let k = (f.len() - nperseg / 2) / (nperseg / 2);
    let rho: f64 = 0.167;
    let sigma = ((1.0 + 2.0 * rho * rho) / k as f64).sqrt();
    let mut outside = 0;
    let mut count = 0;
    let mut mean_ratio = 0.0;
    for (i, &fr) in gff.frequency_hz.iter().enumerate() {
        if !(5.0..=195.0).contains(&fr) {
            continue;
        }
        let h = sys.frf(2.0 * PI * fr, 1, 0, FrfForm::Accelerance).unwrap();
        let expected = h.norm_sqr() * g0;
        let ratio = gaa.values[i] / expected;
        mean_ratio += ratio;
        count += 1;
        if (ratio - 1.0).abs() > 2.0 * sigma {
            outside += 1;
        }
    }
    mean_ratio /= count as f64;
    // About 5 % of bins fall outside 2 sigma by chance; allow twice that.
    assert!(
        (outside as f64) < 0.10 * count as f64,
        "{outside} of {count} bins outside 2 sigma ({sigma})"
    );
    assert!(
        (mean_ratio - 1.0).abs() < 0.02,
        "mean G_aa / (|H|^2 G0) = {mean_ratio}"
    );
    let mean_gff: f64 = gff
        .frequency_hz
        .iter()
        .zip(&gff.values)
        .filter(|(fr, _)| (5.0..=195.0).contains(*fr))
        .map(|(_, v)| v / g0)
        .sum::<f64>()
        / count as f64;
    assert!((mean_gff - 1.0).abs() < 0.02, "force PSD level {mean_gff}");
    // Over the whole record (one period of the periodic random force) the response is exactly
    // H(j w) times the force at every line of the band: the DFT ratio equals the analytic FRF.
    let n = f.len();
    let mut planner = realfft::RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(n);
    let spectrum = |x: &[f64]| {
        let mut input = x.to_vec();
        let mut out = fft.make_output_vec();
        fft.process(&mut input, &mut out).unwrap();
        out
    };
    let (fspec, aspec) = (spectrum(f), spectrum(a));
    let df = fs / n as f64;
    let mut lines = 0;
    for k in 0..fspec.len() {
        let fr = k as f64 * df;
        if !(2.5..=199.5).contains(&fr) {
            continue;
        }
        let h = sys.frf(2.0 * PI * fr, 1, 0, FrfForm::Accelerance).unwrap();
        let ratio = aspec[k] / fspec[k];
        assert!(
            (ratio - h).norm() < 1e-8 * h.norm(),
            "line {fr} Hz: {ratio} vs {h}"
        );
        lines += 1;
    }
    assert!(lines > 25_000);
}

#[test]
fn synthesis_is_deterministic_for_a_seed() {
    let sys = three_dof();
    let test = HammerTest {
        hits: 3,
        force: Acquisition {
            noise_rms: 0.5,
            ..Acquisition::default()
        },
        seed: 11,
        ..HammerTest::default()
    };
    let a = hammer(&sys, &test).unwrap();
    let b = hammer(&sys, &test).unwrap();
    assert_eq!(a.recording, b.recording);
    let c = hammer(
        &sys,
        &HammerTest {
            seed: 12,
            ..test.clone()
        },
    )
    .unwrap();
    assert_ne!(
        a.recording.channels[0].samples,
        c.recording.channels[0].samples
    );
    let r = RandomTest {
        duration_s: 4.0,
        ..RandomTest::default()
    };
    assert_eq!(
        random(&sys, &r).unwrap().recording,
        random(&sys, &r).unwrap().recording
    );
}

#[test]
fn hammer_options_double_hit_overload_noise_and_quantization() {
    let sys = three_dof();
    let base = HammerTest {
        hits: 4,
        peak_force_n: 200.0,
        amplitude_variation: 0.3,
        spacing_s: Some(1.0),
        seed: 5,
        ..HammerTest::default()
    };
    let clean = hammer(&sys, &base).unwrap();
    let fs = base.fs;
    // Spacing and random amplitudes.
    let hits = &clean.truth.hits;
    for w in hits.windows(2) {
        let gap = w[1].start_s - w[0].start_s;
        assert!(
            (1.0..=1.0 * (1.0 + base.spacing_jitter)).contains(&gap),
            "gap {gap}"
        );
    }
    assert!(
        hits.iter()
            .all(|h| (140.0..=260.0).contains(&h.peak_force_n))
    );
    assert!(
        hits.windows(2)
            .any(|w| w[0].peak_force_n != w[1].peak_force_n)
    );
    let force = &clean.recording.channels[0].samples;
    let max = force.iter().fold(0.0f64, |m, v| m.max(*v));
    let true_max = hits.iter().map(|h| h.peak_force_n).fold(0.0, f64::max);
    assert!(max <= true_max && max > 0.9 * true_max);

    // Double hit on hit 2: a second pulse 5 ms later, half as strong.
    let dh = hammer(
        &sys,
        &HammerTest {
            double_hit: Some(DoubleHit {
                hit: 2,
                delay_s: 0.005,
                ratio: 0.5,
            }),
            ..base.clone()
        },
    )
    .unwrap();
    let h2 = &dh.truth.hits[2];
    assert_eq!(h2.double_hit_start_s, Some(h2.start_s + 0.005));
    let i2 = ((h2.start_s + 0.005 + 0.001) * fs).round() as usize;
    assert!(dh.recording.channels[0].samples[i2] > 0.4 * h2.peak_force_n);
    assert_eq!(clean.recording.channels[0].samples[i2], 0.0);

    // Overload: the force channel clips at the range, the structure still gets the full force.
    let over = hammer(
        &sys,
        &HammerTest {
            force: Acquisition {
                range: Some(150.0),
                ..Acquisition::default()
            },
            ..base.clone()
        },
    )
    .unwrap();
    let f = &over.recording.channels[0].samples;
    assert!(f.iter().all(|v| v.abs() <= 150.0));
    assert!(f.iter().filter(|v| v.abs() == 150.0).count() > 2);
    assert!(over.truth.hits.iter().any(|h| h.force_clipped));
    assert_eq!(over.recording.channels[1], clean.recording.channels[1]);

    // Noise on the response only (the force stays clean): the H1/H2 bias case.
    let noisy = hammer(
        &sys,
        &HammerTest {
            response: Acquisition {
                noise_rms: 0.01,
                ..Acquisition::default()
            },
            ..base.clone()
        },
    )
    .unwrap();
    assert_eq!(noisy.recording.channels[0], clean.recording.channels[0]);
    let diff: Vec<f64> = noisy.recording.channels[1]
        .samples
        .iter()
        .zip(&clean.recording.channels[1].samples)
        .map(|(a, b)| a - b)
        .collect();
    let rms = (diff.iter().map(|d| d * d).sum::<f64>() / diff.len() as f64).sqrt();
    assert!((rms - 0.01).abs() < 0.0005, "noise rms {rms}");

    // Quantization to 8 bits over the force range: at most 256 distinct codes.
    let q = hammer(
        &sys,
        &HammerTest {
            force: Acquisition {
                range: Some(400.0),
                quantization_bits: Some(8),
                ..Acquisition::default()
            },
            ..base.clone()
        },
    )
    .unwrap();
    let step = 800.0 / 256.0;
    for v in &q.recording.channels[0].samples {
        assert!(((v / step) - (v / step).round()).abs() < 1e-9);
    }
}

#[test]
fn response_units_and_kinds_are_consistent() {
    let sys = three_dof();
    let mk = |kind| {
        hammer(
            &sys,
            &HammerTest {
                hits: 1,
                response_kind: kind,
                spacing_s: Some(0.5),
                ..HammerTest::default()
            },
        )
        .unwrap()
    };
    let d = mk(ResponseKind::Displacement);
    let v = mk(ResponseKind::Velocity);
    let a = mk(ResponseKind::Acceleration);
    assert_eq!(d.recording.channels[1].name, "disp1");
    assert_eq!(v.recording.channels[1].unit, "m/s");
    assert_eq!(a.recording.channels[1].unit, "m/s^2");
    assert_eq!(a.recording.channels[0].unit, "N");
    // Velocity is the derivative of displacement (central differences, well after the pulse).
    let fs = 2048.0;
    let x = &d.recording.channels[1].samples;
    let vv = &v.recording.channels[1].samples;
    let aa = &a.recording.channels[1].samples;
    let scale_v = vv.iter().fold(0.0f64, |m, q| m.max(q.abs()));
    let scale_a = aa.iter().fold(0.0f64, |m, q| m.max(q.abs()));
    for i in [300, 500, 800] {
        let dv = (x[i + 1] - x[i - 1]) * fs / 2.0;
        assert!(
            (dv - vv[i]).abs() < 2e-3 * scale_v,
            "{i}: {dv} vs {}",
            vv[i]
        );
        let da = (vv[i + 1] - vv[i - 1]) * fs / 2.0;
        assert!(
            (da - aa[i]).abs() < 2e-3 * scale_a,
            "{i}: {da} vs {}",
            aa[i]
        );
    }
}

#[test]
fn rigid_body_modes_synthesize_without_nan() {
    let free = spring_mass_chain(&[1.0, 2.0, 1.0], &[1e4, 1e4], None)
        .unwrap()
        .with_modal_damping(&[0.0, 0.02])
        .unwrap();
    let modes = free.modes().unwrap();
    assert!(modes.rigid_body[0] && modes.natural_frequency_hz[0] == 0.0 && modes.zeta[0].is_none());
    assert!(
        modes
            .shape(0, ShapeNormalization::MaxAbs)
            .iter()
            .all(|v| (v - 1.0).abs() < 1e-9)
    );
    let rec = hammer(
        &free,
        &HammerTest {
            hits: 2,
            response_dofs: vec![0, 2],
            ..HammerTest::default()
        },
    )
    .unwrap();
    assert!(
        rec.recording
            .channels
            .iter()
            .all(|c| c.samples.iter().all(|v| v.is_finite()))
    );
    assert!(rec.truth.modes[0].zeta.is_none());
}

#[test]
fn signals_tones_chirp_noise() {
    use synth::signals::SignalSpec;
    let spec = SignalSpec::new(1000.0, 1.0);
    let t = synth::tones(
        &spec,
        &[
            synth::Tone {
                frequency_hz: 50.0,
                amplitude: 2.0,
                phase_rad: 0.0,
            },
            synth::Tone {
                frequency_hz: 120.0,
                amplitude: 0.5,
                phase_rad: 1.0,
            },
        ],
    )
    .unwrap();
    let x = &t.recording.channels[0].samples;
    let i = 123;
    let tt = i as f64 / 1000.0;
    let e = 2.0 * (2.0 * PI * 50.0 * tt).sin() + 0.5 * (2.0 * PI * 120.0 * tt + 1.0).sin();
    assert!((x[i] - e).abs() < 1e-12);
    assert_eq!(t.truth.frequencies_hz, vec![50.0, 120.0]);
    // Linear chirp: instantaneous frequency from zero crossings rises from f0 to f1.
    let c = synth::chirp(
        &SignalSpec::new(1000.0, 10.0),
        1.0,
        20.0,
        1.0,
        synth::Sweep::Linear,
    )
    .unwrap();
    let y = &c.recording.channels[0].samples;
    let big_t = 9.999;
    let phase = |t: f64| 2.0 * PI * (1.0 * t + 0.5 * 19.0 * t * t / big_t);
    assert!((y[5000] - phase(5.0).cos()).abs() < 1e-9);
    // White noise: RMS as asked.
    let w = synth::white_noise(&SignalSpec::new(1000.0, 10.0), 0.3).unwrap();
    let s = &w.recording.channels[0].samples;
    let rms = (s.iter().map(|v| v * v).sum::<f64>() / s.len() as f64).sqrt();
    assert!((rms - 0.3).abs() < 0.01);
    // Band noise has nothing outside its band.
    let b = synth::band_noise(&SignalSpec::new(1000.0, 8.0), 100.0, 200.0, 1.0).unwrap();
    let p = welch(
        &b.recording.channels[0].samples,
        1000.0,
        &WelchConfig::new(1024),
    )
    .unwrap();
    let inband: f64 = p
        .frequency_hz
        .iter()
        .zip(&p.values)
        .filter(|(f, _)| (110.0..190.0).contains(*f))
        .map(|(_, v)| v)
        .sum::<f64>();
    let out: f64 = p
        .frequency_hz
        .iter()
        .zip(&p.values)
        .filter(|(f, _)| !(95.0..205.0).contains(*f))
        .map(|(_, v)| v)
        .sum::<f64>();
    assert!(out < 1e-3 * inband, "out-of-band {out} vs {inband}");
}

// ---- the `model` and `synth` commands ----

#[test]
fn cli_model_sdof_json_fields() {
    let dir = tempfile::tempdir().unwrap();
    let v = json_ok(&modalkit_in(
        &[
            "model",
            "sdof",
            "--mass",
            "49.2e-3",
            "--stiffness",
            "857.8",
            "--damping",
            "7.8",
            "--json",
        ],
        dir.path(),
    ));
    assert_eq!(v["schema_version"], 1);
    assert_eq!(v["command"], "model sdof");
    let s = Sdof::new(49.2e-3, 857.8, 7.8).unwrap();
    assert_eq!(v["natural_frequency_rad_s"].as_f64().unwrap(), s.omega_n());
    assert_eq!(
        v["natural_frequency_hz"].as_f64().unwrap(),
        s.natural_frequency_hz()
    );
    assert_eq!(v["zeta"].as_f64().unwrap(), s.zeta());
    assert_eq!(
        v["critical_damping"].as_f64().unwrap(),
        s.critical_damping()
    );
    assert_eq!(v["damping_coefficient"].as_f64().unwrap(), 7.8);
    assert_eq!(v["damped_frequency_rad_s"].as_f64().unwrap(), s.omega_d());
    assert_eq!(v["damping_case"], "underdamped");
    // --zeta instead of --damping: c = 2 zeta sqrt(k m).
    let v = json_ok(&modalkit_in(
        &[
            "model",
            "sdof",
            "--mass",
            "3",
            "--stiffness",
            "43",
            "--zeta",
            "0.0879100",
            "--json",
        ],
        dir.path(),
    ));
    assert!((v["damping_coefficient"].as_f64().unwrap() - 1.99693).abs() < 1e-4);
    // Overdamped: no log decrement (JSON null, not a bogus number).
    let v = json_ok(&modalkit_in(
        &[
            "model",
            "sdof",
            "--mass",
            "1",
            "--stiffness",
            "1",
            "--zeta",
            "2",
            "--json",
        ],
        dir.path(),
    ));
    assert_eq!(v["damping_case"], "overdamped");
    assert!(v["log_decrement"].is_null());
    assert_eq!(v["damped_frequency_rad_s"], 0.0);
}

#[test]
fn cli_model_mdof_modes_max_normalized() {
    let dir = tempfile::tempdir().unwrap();
    let v = json_ok(&modalkit_in(
        &[
            "model",
            "mdof",
            "--mass",
            "1,0,0;0,3,0;0,0,1",
            "--stiffness",
            "3,-3,0;-3,6,-3;0,-3,3",
            "--json",
        ],
        dir.path(),
    ));
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 3);
    assert_eq!(modes[0]["natural_frequency_rad_s"], 0.0);
    assert!(modes[0]["zeta"].is_null());
    assert_eq!(modes[0]["rigid_body"], true);
    assert!((modes[1]["natural_frequency_rad_s"].as_f64().unwrap() - 3f64.sqrt()).abs() < 1e-12);
    let w3 = modes[2]["natural_frequency_rad_s"].as_f64().unwrap();
    assert!((modes[2]["natural_frequency_hz"].as_f64().unwrap() - w3 / (2.0 * PI)).abs() < 1e-15);
    for m in modes {
        let shape: Vec<f64> = m["shape"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let max = shape.iter().fold(f64::MIN, |a, &b| a.max(b));
        assert!((max - 1.0).abs() < 1e-12, "largest component +1: {shape:?}");
        assert!(shape.iter().all(|x| x.abs() <= 1.0 + 1e-12));
    }
    assert_eq!(modes[1]["shape"][1], 0.0);
    // Damped (Ex 5.10): zeta from the complex poles.
    let v = json_ok(&modalkit_in(
        &[
            "model",
            "mdof",
            "--mass",
            "2,0;0,1",
            "--stiffness",
            "30,-10;-10,10",
            "--damping",
            "1.5,-1;-1,1",
            "--json",
        ],
        dir.path(),
    ));
    assert!((v["modes"][0]["zeta"].as_f64().unwrap() - 0.05535).abs() < 1e-4);
    assert_eq!(v["zeta_method"], "complex_poles");
}

#[test]
fn cli_model_mdof_malformed_matrices_exit_2_with_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    for (mass, stiffness, damping, expect) in [
        ("1,0;0", "1,0;0,1", None, "not square"),
        ("1,0;0,1", "1,2;3,1", None, "not symmetric"),
        ("1,0;0,-1", "1,0;0,1", None, "not positive definite"),
        (
            "1,0;0,1",
            "1,0,0;0,1,0;0,0,1",
            None,
            "3x3 but the mass matrix is 2x2",
        ),
        ("1,x;0,1", "1,0;0,1", None, "'x' is not a number"),
        (
            "1,0;0,1",
            "1,0;0,1",
            Some("1,0;0"),
            "damping matrix is not square",
        ),
        ("1,0;0,1", "-1,0;0,1", None, "not positive semi-definite"),
        ("", "1", None, "empty"),
    ] {
        let mut args = vec!["model", "mdof", "--mass", mass, "--stiffness", stiffness];
        if let Some(d) = damping {
            args.extend(["--damping", d]);
        }
        let out = modalkit_in(&args, dir.path());
        assert_eq!(out.status.code(), Some(2), "{mass} / {stiffness}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("error: "), "{err}");
        assert!(err.contains(expect), "expected '{expect}' in: {err}");
        assert!(err.contains("hint:"), "{err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(out.stdout.is_empty());
    }
}

#[test]
fn cli_synth_writes_csv_and_wav_with_truth() {
    let dir = tempfile::tempdir().unwrap();
    let v = json_ok(&modalkit_in(
        &[
            "synth",
            "hammer",
            "--masses",
            "1,1,1",
            "--springs",
            "1e4,1e4,1e4",
            "--zeta",
            "0.02",
            "--hit",
            "1",
            "--response",
            "1,3",
            "--hits",
            "2",
            "--spacing",
            "1",
            "--fs",
            "1024",
            "--seed",
            "3",
            "-o",
            "h.csv",
            "--json",
        ],
        dir.path(),
    ));
    assert_eq!(v["command"], "synth hammer");
    assert_eq!(v["output"]["format"], "csv");
    assert_eq!(v["truth"]["modes"].as_array().unwrap().len(), 3);
    assert_eq!(v["truth"]["hits"].as_array().unwrap().len(), 2);
    assert_eq!(v["truth"]["response_dofs"], serde_json::json!([1, 3]));
    let text = std::fs::read_to_string(dir.path().join("h.csv")).unwrap();
    assert!(
        text.contains("time[s],force[N],acc1[m/s^2],acc3[m/s^2]"),
        "{}",
        &text[..200]
    );
    // The written file reads back as the recording the library makes.
    let (rec, _) = modalkit::io::read(&dir.path().join("h.csv"), &Default::default()).unwrap();
    let sys = spring_mass_chain(&[1.0, 1.0, 1.0], &[1e4, 1e4, 1e4], None)
        .unwrap()
        .with_modal_damping(&[0.02])
        .unwrap();
    let lib = hammer(
        &sys,
        &HammerTest {
            fs: 1024.0,
            response_dofs: vec![0, 2],
            hits: 2,
            spacing_s: Some(1.0),
            seed: 3,
            ..HammerTest::default()
        },
    )
    .unwrap();
    assert_eq!(rec.len(), lib.recording.len());
    assert_eq!(rec.channels[2].samples, lib.recording.channels[2].samples);

    // WAV: scaled to full scale with the factors reported.
    let v = json_ok(&modalkit_in(
        &[
            "synth",
            "decay",
            "--freq",
            "12",
            "--zeta",
            "0.01",
            "--x0",
            "0.002",
            "--fs",
            "1000",
            "--duration",
            "2",
            "-o",
            "d.wav",
            "--json",
        ],
        dir.path(),
    ));
    assert_eq!(v["output"]["format"], "wav");
    let scale = v["output"]["wav_scale"][0].as_f64().unwrap();
    assert!((scale - 0.002).abs() < 1e-12);
    assert!((v["truth"]["modes"][0]["zeta"].as_f64().unwrap() - 0.01).abs() < 1e-12);
    assert!(dir.path().join("d.wav").exists());

    // Whole or nothing: an existing file is refused, a bad extension too, nothing else written.
    let out = modalkit_in(
        &[
            "synth",
            "tone",
            "--freq",
            "3",
            "--fs",
            "5",
            "--duration",
            "2",
            "-o",
            "d.wav",
        ],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("already exists"));
    let out = modalkit_in(&["synth", "tone", "--freq", "3", "-o", "t.txt"], dir.path());
    assert_eq!(out.status.code(), Some(2));
    assert!(!dir.path().join("t.txt").exists());
    let out = modalkit_in(
        &[
            "synth", "hammer", "--freq", "10", "--hit", "2", "-o", "x.csv",
        ],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("DOFs 1..=1"));
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

/// A band or sweep above Nyquist is refused, naming the flag, with nothing written; a band
/// up to fs/2 and a tone above it (its alias is the point of `synth tone`) are still made.
#[test]
fn cli_synth_refuses_bands_above_nyquist() {
    let dir = tempfile::tempdir().unwrap();
    let refused: [(&[&str], &str); 5] = [
        (&["noise", "--band", "10:900", "--fs", "1000"], "--band"),
        (&["noise", "--band", "600:900", "--fs", "1000"], "--band"),
        (
            &["random", "--freq", "20", "--band", "2:300", "--fs", "512"],
            "--band",
        ),
        (&["chirp", "--f0", "1", "--f1", "60", "--fs", "100"], "--f1"),
        (
            &["chirp", "--f0", "70", "--f1", "10", "--fs", "100"],
            "--f0",
        ),
    ];
    for (i, (args, flag)) in refused.iter().enumerate() {
        let file = format!("r{i}.csv");
        let mut line = vec!["synth"];
        line.extend_from_slice(args);
        line.extend(["--duration", "2", "-o", &file]);
        let out = modalkit_in(&line, dir.path());
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{line:?}: {err}");
        let first = err.lines().next().unwrap_or("");
        assert!(
            first.starts_with("error: ") && first.contains(flag) && first.contains("Nyquist"),
            "{line:?}: {err}"
        );
        assert!(err.contains("hint: "), "{line:?}: {err}");
        assert!(!dir.path().join(&file).exists(), "{line:?} wrote a file");
    }
    for args in [
        &["noise", "--band", "10:500", "--fs", "1000"][..],
        &["tone", "--freq", "3", "--fs", "5"][..],
        &["chirp", "--f0", "1", "--f1", "50", "--fs", "100"][..],
    ] {
        let mut line = vec!["synth"];
        line.extend_from_slice(args);
        line.extend(["--duration", "2", "-o", "ok.csv", "--force"]);
        let out = modalkit_in(&line, dir.path());
        assert!(
            out.status.success(),
            "{line:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
fn cli_synth_help_has_an_example_for_every_kind() {
    let dir = tempfile::tempdir().unwrap();
    for kind in ["tone", "chirp", "noise", "decay", "hammer", "random"] {
        let out = modalkit_in(&["synth", kind, "--help"], dir.path());
        assert!(out.status.success());
        let help = String::from_utf8_lossy(&out.stdout);
        assert!(
            help.contains(&format!("modalkit synth {kind} ")),
            "{kind}: {help}"
        );
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]

    /// Any fixed-free chain: P^T M P = I, P^T K P = diag(w^2), ascending positive frequencies,
    /// reciprocity H_ij = H_ji, and finite hammer responses.
    #[test]
    fn random_chains_give_orthonormal_modes_and_reciprocal_frfs(
        masses in proptest::collection::vec(0.1f64..100.0, 1..6),
        spring_scale in 1e2f64..1e6,
        zeta in 0.0f64..0.2,
    ) {
        let n = masses.len();
        let springs: Vec<f64> = (0..n).map(|i| spring_scale * (1.0 + i as f64)).collect();
        let sys = spring_mass_chain(&masses, &springs, None).unwrap().with_modal_damping(&[zeta]).unwrap();
        let modes = sys.modes().unwrap();
        let p = &modes.mass_normalized;
        let ptmp = p.transpose() * sys.mass() * p;
        let ptkp = p.transpose() * sys.stiffness() * p;
        let kscale = modes.eigenvalues.iter().fold(0.0f64, |m, v| m.max(*v));
        for i in 0..n {
            proptest::prop_assert!(modes.natural_frequency_rad_s[i] > 0.0);
            if i > 0 {
                proptest::prop_assert!(modes.eigenvalues[i] >= modes.eigenvalues[i - 1]);
            }
            for j in 0..n {
                let id = if i == j { 1.0 } else { 0.0 };
                proptest::prop_assert!((ptmp[(i, j)] - id).abs() < 1e-9);
                let lam = if i == j { modes.eigenvalues[i] } else { 0.0 };
                proptest::prop_assert!((ptkp[(i, j)] - lam).abs() < 1e-9 * kscale);
            }
        }
        let w = 0.7 * modes.natural_frequency_rad_s[0];
        let h = sys.frf_matrix(w).unwrap();
        for i in 0..n {
            for j in 0..n {
                proptest::prop_assert!((h[(i, j)] - h[(j, i)]).norm() <= 1e-9 * h[(i, j)].norm().max(1e-30));
            }
        }
        if zeta > 0.01 {
            let rec = hammer(&sys, &HammerTest { hits: 1, fs: 512.0, response_dofs: (0..n).collect(), ..HammerTest::default() });
            if let Ok(rec) = rec {
                proptest::prop_assert!(rec.recording.channels.iter().all(|c| c.samples.iter().all(|v| v.is_finite())));
            }
        }
    }
}
