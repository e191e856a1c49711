//! Sampling and aliasing: `alias` arithmetic against the textbook (section 7.3.2, corrected per
//! erratum 30), quantization against standard ADC theory, and the quality checks on real and
//! synthesized records.

mod common;

use std::path::{Path, PathBuf};

use modalkit::io::{ReadOptions, read};
use modalkit::sampling::alias;
use modalkit::sampling::quantization;
use modalkit::sampling::{
    CheckConfig, CheckReport, Finding, FindingValues, MainsValues, NearNyquistValues, Status,
    check_recording, codes, thresholds,
};
use modalkit::{Channel, Recording, Source};

use common::{json_doc, modalkit};

/// The values of a `mains-hum` finding.
fn mains_values(f: &Finding) -> &MainsValues {
    match &f.values {
        FindingValues::Mains(v) => v,
        other => panic!("{}: not mains-hum values: {other:?}", f.code),
    }
}

/// The values of an `energy-near-nyquist` finding.
fn nyquist_values(f: &Finding) -> &NearNyquistValues {
    match &f.values {
        FindingValues::NearNyquist(v) => v,
        other => panic!("{}: not energy-near-nyquist values: {other:?}", f.code),
    }
}

fn real(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/real")
        .join(path)
}

fn codes_of(report: &CheckReport) -> Vec<&str> {
    report.findings.iter().map(|f| f.code.as_str()).collect()
}

// --- alias arithmetic -------------------------------------------------------------------------

#[test]
fn textbook_7_3_2_three_hz_at_five_sps_appears_at_two_hz() {
    let a = alias(3.0, 5.0).unwrap();
    assert_eq!(a.alias_hz, 2.0);
    assert_eq!(a.nyquist_hz, 2.5);
    assert!(a.aliased);
    assert!(a.explanation().contains("3 Hz appears at 2 Hz"));
}

#[test]
fn seven_hz_at_five_sps_also_appears_at_two_hz() {
    // Derived in textbook-oracles.md: f_a = |7 - 5 round(7/5)| = 2.
    let a = alias(7.0, 5.0).unwrap();
    assert_eq!(a.alias_hz, 2.0);
    assert!(a.aliased && !a.inverted);
}

#[test]
fn exactly_nyquist_is_flagged_as_aliased() {
    // Erratum 30: Shannon needs fs > 2 f strictly; f = fs/2 can give all-zero samples.
    let a = alias(2.5, 5.0).unwrap();
    assert!(a.aliased && a.at_nyquist);
    assert_eq!(a.alias_hz, 2.5);
    let just_below = alias(2.5 - 1e-6, 5.0).unwrap();
    assert!(!just_below.aliased);
    // The sine samples really are all zero.
    let zeros = (0..20).all(|n| {
        (2.0 * std::f64::consts::PI * 2.5 * n as f64 / 5.0)
            .sin()
            .abs()
            < 1e-12
    });
    assert!(zeros);
}

#[test]
fn dc_and_multiples_of_fs_appear_at_zero() {
    let dc = alias(0.0, 5.0).unwrap();
    assert_eq!(dc.alias_hz, 0.0);
    assert!(!dc.aliased);
    for k in 1..=4 {
        let a = alias(5.0 * k as f64, 5.0).unwrap();
        assert_eq!(a.alias_hz, 0.0, "{k} fs");
        assert!(a.aliased);
    }
    assert!(
        alias(10.0, 5.0)
            .unwrap()
            .explanation()
            .contains("0 Hz (DC)")
    );
}

#[test]
fn alias_matches_sampled_phase_for_many_tones() {
    // The apparent frequency is the one whose samples are identical: check by sampling.
    let fs = 48.0;
    for i in 0..400 {
        let f = 0.37 * i as f64;
        let a = alias(f, fs).unwrap();
        let m = a.nearest_multiple as f64;
        let signed = f - m * fs;
        assert!((signed.abs() - a.alias_hz).abs() < 1e-9);
        for n in 0..16 {
            let t = n as f64 / fs;
            let x = (2.0 * std::f64::consts::PI * f * t).cos();
            let y = (2.0 * std::f64::consts::PI * a.alias_hz * t).cos();
            assert!((x - y).abs() < 1e-6, "f {f}, n {n}");
        }
        assert!(a.alias_hz <= fs / 2.0);
    }
}

#[test]
fn quantization_step_of_a_16_bit_plus_minus_5_volt_converter() {
    let q = quantization(16, 5.0).unwrap();
    // 10 V range over 2^16 = 65536 codes.
    assert_eq!(q.levels, 65536.0);
    assert!((q.step - 152.587890625e-6).abs() < 1e-15);
    assert!((q.noise_rms - q.step / 12f64.sqrt()).abs() < 1e-18);
    assert!((q.snr_db - 98.09).abs() < 0.01);
}

// --- CLI ----------------------------------------------------------------------------------------

#[test]
fn cli_alias_json_has_contract_fields_for_one_and_several_tones() {
    let out = modalkit(&["alias", "--freq", "3", "--fs", "5", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc = json_doc(&out);
    assert_eq!(doc["schema_version"], 1);
    assert_eq!(doc["command"], "alias");
    assert_eq!(doc["frequency_hz"], 3.0);
    assert_eq!(doc["sample_rate_hz"], 5.0);
    assert_eq!(doc["nyquist_hz"], 2.5);
    assert_eq!(doc["alias_hz"], 2.0);
    assert_eq!(doc["aliased"], true);
    assert!(doc["warnings"].is_array());

    let out = modalkit(&[
        "alias",
        "--freq",
        "3",
        "--freq",
        "7,2.5",
        "--fs",
        "5",
        "--bits",
        "16",
        "--full-scale",
        "5",
        "--json",
    ]);
    let doc = json_doc(&out);
    assert_eq!(doc["frequency_hz"], 3.0);
    let tones = doc["tones"].as_array().unwrap();
    assert_eq!(tones.len(), 3);
    assert_eq!(tones[1]["alias_hz"], 2.0);
    assert_eq!(tones[2]["at_nyquist"], true);
    assert!((doc["quantization"]["step"].as_f64().unwrap() - 10.0 / 65536.0).abs() < 1e-15);
}

#[test]
fn cli_alias_plot_and_errors() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("alias.svg");
    let out = modalkit(&[
        "alias",
        "--freq",
        "3",
        "--fs",
        "5",
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("3 Hz sampled at 5 S/s appears at 2 Hz"));
    // Refuses to overwrite without --force.
    let again = modalkit(&[
        "alias",
        "--freq",
        "3",
        "--fs",
        "5",
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(again.status.code(), Some(2));
    let bad = modalkit(&["alias", "--freq", "3", "--fs", "0"]);
    assert_eq!(bad.status.code(), Some(2));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.starts_with("error: ") && err.contains("hint: "),
        "{err}"
    );
    let bad = modalkit(&["alias", "--freq", "-3", "--fs", "5"]);
    assert_eq!(bad.status.code(), Some(2));
}

// --- checks on the real impact record -----------------------------------------------------------

#[test]
fn real_case1_120_hz_line_is_reported_as_mains_hum() {
    let (rec, warnings) = read(
        &real("vtb_analyzer_impact/case1_time.csv"),
        &ReadOptions::default(),
    )
    .unwrap();
    let report = check_recording(&rec, &CheckConfig::default(), &warnings).unwrap();
    let hum: Vec<_> = report.with_code(codes::MAINS_HUM).collect();
    assert_eq!(hum.len(), 1, "{:?}", codes_of(&report));
    assert_eq!(hum[0].channel.as_deref(), Some("chan2"));
    assert_eq!(mains_values(hum[0]).mains_hz, Some(60.0));
    let lines = &mains_values(hum[0]).lines_hz;
    assert!(lines.iter().any(|f| (f - 120.0).abs() < 1.0), "{lines:?}");
    assert!(
        hum[0].message.contains(" Hz (2 x 60)"),
        "{}",
        hum[0].message
    );
    // The analyser's band is 0-500 Hz at 1280 S/s: not aliased.
    assert_eq!(report.with_code(codes::ENERGY_NEAR_NYQUIST).count(), 0);
    assert_eq!(report.nyquist_hz, 640.0);
}

#[test]
fn cli_check_json_and_strict_exit_code() {
    let file = real("vtb_analyzer_impact/case1_time.csv");
    let out = modalkit(&["check", file.to_str().unwrap(), "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc = json_doc(&out);
    assert_eq!(doc["command"], "check");
    assert_eq!(doc["nyquist_hz"], 640.0);
    assert_eq!(doc["status"], "warning");
    let findings = doc["findings"].as_array().unwrap();
    assert!(findings.iter().all(|f| f["code"].is_string()
        && f["severity"].is_string()
        && f["message"].is_string()
        && f["hint"].is_string()));
    assert!(findings.iter().any(|f| f["code"] == "mains-hum"));
    assert!(
        doc["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w["code"] == "mains-hum")
    );
    assert!(doc["input"]["sha256"].is_string());

    let strict = modalkit(&["check", file.to_str().unwrap(), "--strict"]);
    assert_eq!(strict.status.code(), Some(1));
    let text = String::from_utf8_lossy(&strict.stdout);
    assert!(
        text.contains("status: warning") && text.contains("what to do:"),
        "{text}"
    );

    let unknown = modalkit(&["check", file.to_str().unwrap(), "--channel", "acc9"]);
    assert_eq!(unknown.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&unknown.stderr).contains("chan1, chan2"));
}

#[test]
fn fs_too_low_is_an_error_at_and_above_nyquist() {
    let fs = 200.0;
    let x: Vec<f64> = (0..2000)
        .map(|n| (2.0 * std::f64::consts::PI * 30.0 * n as f64 / fs).sin())
        .collect();
    let rec = Recording::new(fs, vec![Channel::new("acc", "g", x)], Source::default()).unwrap();
    for (f_max, status) in [
        (50.0, Status::Ok),
        (90.0, Status::Warning),
        (100.0, Status::Error),
    ] {
        let cfg = CheckConfig {
            max_freq_hz: Some(f_max),
            ..CheckConfig::default()
        };
        let report = check_recording(&rec, &cfg, &[]).unwrap();
        assert_eq!(report.status, status, "{f_max} Hz: {:?}", report.findings);
    }
}

// --- clean synthesized records ------------------------------------------------------------------

use modalkit::model::spring_mass_chain;
use modalkit::model::synth::{Acquisition, HammerTest, RandomTest, hammer, random};
use rand_core::{Rng as _, SeedableRng};

/// Seeded uniform numbers in [0, 1) for choosing test systems.
struct Rng(rand_pcg::Pcg64);

impl Rng {
    fn new(seed: u64) -> Rng {
        Rng(rand_pcg::Pcg64::seed_from_u64(seed))
    }
    fn uniform(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}
use modalkit::model::Mdof;
use modalkit::model::synth::ResponseKind;

/// Anti-alias practice: analysers record fs = 2.56 x the band.
const BAND_OVER_FS: f64 = 1.0 / 2.56;

/// An n-DOF chain whose highest mode is at `f_top` Hz, damped `zeta` in every mode.
fn chain(n: usize, f_top: f64, zeta: f64) -> Mdof {
    let masses = vec![1.0; n];
    let springs = vec![1.0e4; n];
    let sys = spring_mass_chain(&masses, &springs, None).unwrap();
    let f_max = sys
        .modes()
        .unwrap()
        .natural_frequency_hz
        .iter()
        .copied()
        .fold(0.0, f64::max);
    let scale = (f_top / f_max).powi(2);
    let springs: Vec<f64> = springs.iter().map(|k| k * scale).collect();
    spring_mass_chain(&masses, &springs, None)
        .unwrap()
        .with_modal_damping(&[zeta])
        .unwrap()
}

/// Clean records: random responses (and hammer tests) of SDOF/MDOF systems at several fs,
/// band-limited to fs/2.56 as through an anti-alias filter, with a little sensor noise and
/// 16- or 24-bit quantization.
fn clean_records() -> Vec<(String, Recording)> {
    let mut out = Vec::new();
    let mut rng = Rng::new(20261213);
    let kinds = [
        ResponseKind::Acceleration,
        ResponseKind::Velocity,
        ResponseKind::Displacement,
    ];
    for (i, fs) in [256.0, 1000.0, 2048.0, 5120.0, 12800.0]
        .into_iter()
        .enumerate()
    {
        for dofs in [1usize, 2, 3] {
            let band = BAND_OVER_FS * fs;
            let f_top = band * (0.3 + 0.6 * rng.uniform());
            let zeta = 0.01 + 0.04 * rng.uniform();
            let sys = chain(dofs, f_top, zeta);
            let kind = kinds[(i + dofs) % 3];
            let duration_s = (65536.0 / fs).min(16.0);
            let base = RandomTest {
                fs,
                duration_s,
                response_dofs: (0..dofs).collect(),
                response_kind: kind,
                band_hz: [0.0, band],
                seed: (i * 10 + dofs) as u64,
                ..RandomTest::default()
            };
            let plain = random(&sys, &base).unwrap();
            let rms = |c: usize| {
                let x = &plain.recording.channels[c].samples;
                (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
            };
            let bits = if dofs % 2 == 0 { 16 } else { 24 };
            let noisy = RandomTest {
                force: Acquisition {
                    noise_rms: 1e-3 * rms(0),
                    range: None,
                    quantization_bits: Some(bits),
                },
                response: Acquisition {
                    noise_rms: 1e-3 * rms(1),
                    range: None,
                    quantization_bits: Some(bits),
                },
                ..base.clone()
            };
            let rec = random(&sys, &noisy).unwrap().recording;
            out.push((
                format!("random {dofs}-dof {kind:?} fs {fs} f_top {f_top:.1} zeta {zeta:.3}"),
                rec,
            ));
            let test = HammerTest {
                fs,
                response_dofs: (0..dofs).collect(),
                response_kind: kind,
                hits: 3,
                pulse_duration_s: (8.0 / fs).max(0.001),
                seed: (i * 10 + dofs) as u64,
                ..HammerTest::default()
            };
            if let Ok(s) = hammer(&sys, &test) {
                out.push((
                    format!("hammer {dofs}-dof {kind:?} fs {fs} f_top {f_top:.1} zeta {zeta:.3}"),
                    s.recording,
                ));
            }
        }
    }
    out
}

/// False alarms: every clean record must come out `ok`, with no finding at all.
#[test]
fn clean_synthesized_records_raise_no_false_alarms() {
    let records = clean_records();
    assert!(records.len() >= 25, "{} records", records.len());
    let mut alarms = Vec::new();
    for (name, rec) in &records {
        let report = check_recording(rec, &CheckConfig::default(), &[]).unwrap();
        if report.status != Status::Ok || !report.findings.is_empty() {
            alarms.push(format!("{name}: {:?}", codes_of(&report)));
        }
        // And comfortably so: measured ratios far from the thresholds.
        for m in &report.measures {
            assert!(
                m.offset_ratio.unwrap() < 0.2 * thresholds::DC_OFFSET_RATIO,
                "{name} {m:?}"
            );
            assert!(
                m.trend_ratio.unwrap() < 0.5 * thresholds::TREND_RATIO,
                "{name} {m:?}"
            );
            assert!(
                m.top_band_share.unwrap() < 0.1 * thresholds::TOP_BAND_SHARE_MAX,
                "{name} {m:?}"
            );
        }
    }
    assert!(
        alarms.is_empty(),
        "{} of {} clean records raised findings:\n{}",
        alarms.len(),
        records.len(),
        alarms.join("\n")
    );
}

// --- every finding: triggered by a corrupted record, not by the clean one -----------------------

/// A well-sampled random test: 2-DOF chain, acceleration, force band-limited to fs/2.56,
/// 8 s at 2048 S/s, sensor noise 0.1% of rms, 24-bit.
fn clean() -> Recording {
    let fs = 2048.0;
    let sys = chain(2, 300.0, 0.02);
    let test = RandomTest {
        fs,
        duration_s: 8.0,
        response_dofs: vec![0, 1],
        band_hz: [0.0, BAND_OVER_FS * fs],
        seed: 7,
        ..RandomTest::default()
    };
    random(&sys, &test).unwrap().recording
}

fn std_of(x: &[f64]) -> f64 {
    let m = x.iter().sum::<f64>() / x.len() as f64;
    (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / x.len() as f64).sqrt()
}

fn has(report: &CheckReport, code: &str, channel: Option<&str>) -> bool {
    report
        .with_code(code)
        .any(|f| channel.is_none() || f.channel.as_deref() == channel)
}

fn check(rec: &Recording) -> CheckReport {
    check_recording(rec, &CheckConfig::default(), &[]).unwrap()
}

#[test]
fn the_clean_reference_record_is_ok() {
    let report = check(&clean());
    assert_eq!(report.status, Status::Ok, "{:?}", report.findings);
    assert!(report.findings.is_empty());
}

#[test]
fn dead_channel_flat_signal() {
    let mut rec = clean();
    let n = rec.len();
    rec.channels[2].samples = vec![0.013; n];
    let report = check(&rec);
    assert!(has(&report, codes::DEAD_CHANNEL, Some("acc2")));
    assert_eq!(report.status, Status::Error);
    assert!(!has(&report, codes::DEAD_CHANNEL, Some("acc1")));
    // Nearly constant: microvolt wiggles on a 2.5 V offset.
    rec.channels[2].samples = (0..n).map(|i| 2.5 + 1e-7 * (i as f64).sin()).collect();
    assert!(has(&check(&rec), codes::DEAD_CHANNEL, Some("acc2")));
    // Against a sensor range: a few counts of noise on a +-50 unit sensor.
    let mut quiet = clean();
    quiet.channels[2]
        .samples
        .iter_mut()
        .for_each(|v| *v *= 1e-9);
    let cfg = CheckConfig {
        sensor_range: Some(50.0),
        ..CheckConfig::default()
    };
    assert!(has(
        &check_recording(&quiet, &cfg, &[]).unwrap(),
        codes::DEAD_CHANNEL,
        Some("acc2")
    ));
    assert!(!has(
        &check_recording(&clean(), &cfg, &[]).unwrap(),
        codes::DEAD_CHANNEL,
        None
    ));
}

#[test]
fn clipping_flat_tops_and_sensor_range() {
    let fs = 2048.0;
    let sys = chain(2, 300.0, 0.02);
    let peak = clean().channels[1]
        .samples
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let test = RandomTest {
        fs,
        duration_s: 8.0,
        response_dofs: vec![0, 1],
        band_hz: [0.0, BAND_OVER_FS * fs],
        seed: 7,
        response: Acquisition {
            noise_rms: 0.0,
            range: Some(0.6 * peak),
            quantization_bits: None,
        },
        ..RandomTest::default()
    };
    let clipped = random(&sys, &test).unwrap().recording;
    let report = check(&clipped);
    assert!(
        has(&report, codes::CLIPPING, Some("acc1")),
        "{:?}",
        codes_of(&report)
    );
    assert!(!has(&check(&clean()), codes::CLIPPING, None));
    // With sensor noise after the saturation there are no exact flat tops; the sensor range
    // still tells.
    let noisy = RandomTest {
        response: Acquisition {
            noise_rms: 1e-3 * peak,
            range: Some(0.6 * peak),
            quantization_bits: None,
        },
        ..test
    };
    let clipped = random(&sys, &noisy).unwrap().recording;
    let cfg = CheckConfig {
        sensor_range: Some(0.6 * peak),
        channels: Some(vec![1]),
        ..CheckConfig::default()
    };
    assert!(has(
        &check_recording(&clipped, &cfg, &[]).unwrap(),
        codes::CLIPPING,
        Some("acc1")
    ));
    let roomy = CheckConfig {
        sensor_range: Some(2.0 * peak),
        ..cfg
    };
    assert!(!has(
        &check_recording(&clean(), &roomy, &[]).unwrap(),
        codes::CLIPPING,
        None
    ));
}

#[test]
fn dc_offset() {
    let mut rec = clean();
    let s = std_of(&rec.channels[1].samples);
    rec.channels[1]
        .samples
        .iter_mut()
        .for_each(|v| *v += 2.0 * s);
    let report = check(&rec);
    assert!(
        has(&report, codes::DC_OFFSET, Some("acc1")),
        "{:?}",
        codes_of(&report)
    );
    assert!(!has(&report, codes::TREND, None));
    let f = report.with_code(codes::DC_OFFSET).next().unwrap();
    let FindingValues::Offset(v) = &f.values else {
        panic!("{:?}", f.values)
    };
    assert!((v.ratio - 2.0).abs() < 0.1, "{v:?}");
}

#[test]
fn trend_linear_drift() {
    let mut rec = clean();
    let s = std_of(&rec.channels[1].samples);
    let n = rec.len() as f64;
    for (i, v) in rec.channels[1].samples.iter_mut().enumerate() {
        *v += 2.0 * s * i as f64 / n;
    }
    let report = check(&rec);
    assert!(
        has(&report, codes::TREND, Some("acc1")),
        "{:?}",
        codes_of(&report)
    );
    let f = report.with_code(codes::TREND).next().unwrap();
    let FindingValues::Trend(v) = &f.values else {
        panic!("{:?}", f.values)
    };
    assert!((v.ratio - 2.0).abs() < 0.2, "{v:?}");
}

#[test]
fn non_uniform_sampling_from_the_reader() {
    let dir = tempfile::tempdir().unwrap();
    let rec = clean();
    let fs = rec.sample_rate_hz;
    let x = &rec.channels[1].samples[..4096];
    let mut rng = Rng::new(3);
    let write = |path: &Path, jitter: f64, rng: &mut Rng| {
        let mut text = String::from("time[s],acc1[m/s^2]\n");
        for (n, v) in x.iter().enumerate() {
            let t = (n as f64 + jitter * (rng.uniform() - 0.5)) / fs;
            text.push_str(&format!("{t:.9},{v}\n"));
        }
        std::fs::write(path, text).unwrap();
    };
    let uniform = dir.path().join("uniform.csv");
    let jittered = dir.path().join("jittered.csv");
    write(&uniform, 0.0, &mut rng);
    write(&jittered, 0.2, &mut rng);
    for (path, expect) in [(&uniform, false), (&jittered, true)] {
        let (rec, warnings) = read(path, &ReadOptions::default()).unwrap();
        let report = check_recording(&rec, &CheckConfig::default(), &warnings).unwrap();
        assert_eq!(
            has(&report, codes::NON_UNIFORM_SAMPLING, None),
            expect,
            "{path:?}: {:?} / reader {warnings:?}",
            codes_of(&report)
        );
        // The reader's warning is passed on once, not twice.
        let all = modalkit::sampling::combined_warnings(&warnings, &report);
        assert!(
            all.iter()
                .filter(|w| w.code == "non-uniform-sampling")
                .count()
                <= 1
        );
    }
}

#[test]
fn few_samples_per_cycle_for_time_domain_work() {
    let rec = clean();
    let fs = rec.sample_rate_hz;
    let cfg = |f: f64| CheckConfig {
        max_freq_hz: Some(f),
        time_domain: true,
        ..CheckConfig::default()
    };
    let report = check_recording(&rec, &cfg(fs / 5.0), &[]).unwrap();
    assert!(has(&report, codes::FEW_SAMPLES_PER_CYCLE, None));
    assert_eq!(report.status, Status::Warning);
    let report = check_recording(&rec, &cfg(fs / 20.0), &[]).unwrap();
    assert!(report.findings.is_empty(), "{:?}", report.findings);
    // For spectra it is only information.
    let spectra = CheckConfig {
        time_domain: false,
        ..cfg(fs / 5.0)
    };
    let report = check_recording(&rec, &spectra, &[]).unwrap();
    assert_eq!(report.status, Status::Ok);
    assert!(has(&report, codes::FEW_SAMPLES_PER_CYCLE, None));
}

#[test]
fn energy_near_nyquist_white_noise_rising_spectrum_and_a_line() {
    use modalkit::model::synth::{SignalSpec, white_noise};
    // White noise up to fs/2: a fifth of the power in the top fifth of the band, but all of
    // it at the level of the middle of the band. A flat floor is no evidence of aliasing
    // (issue 13): nothing stands above it near fs/2.
    let noise = white_noise(&SignalSpec::new(2048.0, 8.0), 1.0)
        .unwrap()
        .recording;
    let report = check(&noise);
    assert!(
        !has(&report, codes::ENERGY_NEAR_NYQUIST, None),
        "{:?}",
        report.findings
    );
    assert!((report.measures[0].top_band_share.unwrap() - 0.2).abs() < 0.02);
    // Differentiated noise rises toward fs/2 (by 1.6 dB): the spectrum is not falling.
    let x = &noise.channels[0].samples;
    let rising: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let rising = Recording::new(
        2048.0,
        vec![Channel::new("d", "", rising)],
        Source::default(),
    )
    .unwrap();
    let f = check(&rising)
        .with_code(codes::ENERGY_NEAR_NYQUIST)
        .next()
        .cloned()
        .expect("rising");
    assert!(nyquist_values(&f).not_falling, "{:?}", f.values);
    // A clean record plus a narrow line at 0.45 fs holding a few % of the power.
    let mut rec = clean();
    let s = std_of(&rec.channels[1].samples);
    for (i, v) in rec.channels[1].samples.iter_mut().enumerate() {
        *v += 0.3 * s * (2.0 * std::f64::consts::PI * 0.45 * i as f64).sin();
    }
    let report = check(&rec);
    let f = report
        .with_code(codes::ENERGY_NEAR_NYQUIST)
        .next()
        .expect("line");
    let lines = &nyquist_values(f).lines_hz;
    assert!(
        lines.iter().any(|l| (l - 0.45 * 2048.0).abs() < 1.0),
        "{lines:?}"
    );
    assert!(f.message.contains("anti-alias") || f.hint.contains("anti-alias"));
    assert!(f.hint.contains("no processing after sampling can undo it"));
    assert!(!has(&check(&clean()), codes::ENERGY_NEAR_NYQUIST, None));
}

#[test]
fn mains_hum_lines_and_which_harmonics() {
    let mut rec = clean();
    let fs = rec.sample_rate_hz;
    let s = std_of(&rec.channels[2].samples);
    for (i, v) in rec.channels[2].samples.iter_mut().enumerate() {
        let t = i as f64 / fs;
        *v += 0.05 * s * (2.0 * std::f64::consts::PI * 50.0 * t).sin()
            + 0.2 * s * (2.0 * std::f64::consts::PI * 150.0 * t + 0.4).sin();
    }
    let report = check(&rec);
    let hum: Vec<_> = report.with_code(codes::MAINS_HUM).collect();
    assert_eq!(hum.len(), 1, "{:?}", codes_of(&report));
    assert_eq!(hum[0].channel.as_deref(), Some("acc2"));
    assert_eq!(mains_values(hum[0]).mains_hz, Some(50.0));
    assert_eq!(mains_values(hum[0]).harmonics, [1, 3]);
    assert!(!has(&check(&clean()), codes::MAINS_HUM, None));
}

/// The aliasing demonstration: 100, 120 and 150 Hz sampled at 3200 S/s, then every 16th
/// sample kept (200 S/s) without an anti-alias filter. 150 Hz folds to 50 Hz, 120 Hz to 80 Hz,
/// and 100 Hz sits exactly at the new Nyquist frequency.
fn decimated_multisine() -> Recording {
    use modalkit::model::synth::{SignalSpec, Tone, tones};
    let spec = SignalSpec {
        name: "acc".into(),
        unit: "g".into(),
        ..SignalSpec::new(3200.0, 10.0)
    };
    let list = [(100.0, 0.7), (120.0, 1.9), (150.0, 2.6)].map(|(f, phase)| Tone {
        frequency_hz: f,
        amplitude: 1.0,
        phase_rad: phase,
    });
    let fine = tones(&spec, &list).unwrap().recording;
    let x: Vec<f64> = fine.channels[0]
        .samples
        .iter()
        .step_by(16)
        .copied()
        .collect();
    Recording::new(200.0, vec![Channel::new("acc", "g", x)], Source::default()).unwrap()
}

#[test]
fn decimated_multisine_shows_energy_at_nyquist_and_fs_too_low() {
    let rec = decimated_multisine();
    let report = check(&rec);
    let f = report
        .with_code(codes::ENERGY_NEAR_NYQUIST)
        .next()
        .expect("aliased record");
    let lines = &nyquist_values(f).lines_hz;
    assert!(lines.iter().any(|l| (l - 100.0).abs() < 0.5), "{lines:?}");
    assert!(nyquist_values(f).top_band_share > thresholds::TOP_BAND_SHARE_MAX);
    let cfg = CheckConfig {
        max_freq_hz: Some(150.0),
        ..CheckConfig::default()
    };
    let report = check_recording(&rec, &cfg, &[]).unwrap();
    let too_low = report
        .with_code(codes::FS_TOO_LOW)
        .next()
        .expect("fs too low");
    assert_eq!(too_low.severity, modalkit::sampling::Severity::Error);
    assert!(
        too_low.message.contains("would appear at 50 Hz"),
        "{}",
        too_low.message
    );
    assert_eq!(report.status, Status::Error);

    // The same through the CLI on a CSV file.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("decimated.csv");
    let mut file = std::fs::File::create(&path).unwrap();
    modalkit::io::write_csv(&rec, &mut file).unwrap();
    drop(file);
    let out = modalkit(&[
        "check",
        path.to_str().unwrap(),
        "--max-freq",
        "150",
        "--json",
        "--strict",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let doc = json_doc(&out);
    assert_eq!(doc["status"], "error");
    assert_eq!(doc["nyquist_hz"], 100.0);
    let codes: Vec<&str> = doc["findings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["code"].as_str().unwrap())
        .collect();
    assert!(
        codes.contains(&"fs-too-low") && codes.contains(&"energy-near-nyquist"),
        "{codes:?}"
    );
}

// --- the streaming checker ----------------------------------------------------------------------

use modalkit::sampling::CheckStream;

/// Pushes `rec` through a [`CheckStream`] in blocks of `block` samples.
fn streamed(rec: &Recording, cfg: &CheckConfig, block: usize, known_len: bool) -> CheckReport {
    let names: Vec<&str> = rec.channels.iter().map(|c| c.name.as_str()).collect();
    let len = known_len.then_some(rec.len());
    let mut s = CheckStream::new(rec.sample_rate_hz, &names, cfg, len).unwrap();
    let mut start = 0;
    while start < rec.len() {
        let end = (start + block).min(rec.len());
        let b: Vec<&[f64]> = rec
            .channels
            .iter()
            .map(|c| &c.samples[start..end])
            .collect();
        s.push(&b).unwrap();
        start = end;
    }
    s.finish(&[]).unwrap()
}

/// Same findings (codes, channels, severities), same spectrum settings and the same measures
/// to rounding.
fn assert_same(a: &CheckReport, b: &CheckReport, what: &str) {
    let key = |r: &CheckReport| -> Vec<(String, Option<String>, String)> {
        r.findings
            .iter()
            .map(|f| {
                (
                    f.code.clone(),
                    f.channel.clone(),
                    format!("{:?}", f.severity),
                )
            })
            .collect()
    };
    assert_eq!(key(a), key(b), "{what}");
    assert_eq!(a.settings.spectrum, b.settings.spectrum, "{what}");
    let close = |x: Option<f64>, y: Option<f64>| match (x, y) {
        (Some(x), Some(y)) => (x - y).abs() <= 1e-9 * x.abs().max(y.abs()).max(1e-12),
        (None, None) => true,
        _ => false,
    };
    for (m, n) in a.measures.iter().zip(&b.measures) {
        assert!(
            close(m.offset_ratio, n.offset_ratio)
                && close(m.trend_ratio, n.trend_ratio)
                && close(m.top_band_share, n.top_band_share)
                && close(m.edge_level_db, n.edge_level_db),
            "{what}: {m:?} vs {n:?}"
        );
    }
}

/// A corrupted copy of the clean record with something for every per-channel check: an offset
/// on acc1, flat tops on acc2, hum on force.
fn corrupted() -> Recording {
    let mut rec = clean();
    let fs = rec.sample_rate_hz;
    let s = std_of(&rec.channels[1].samples);
    rec.channels[1]
        .samples
        .iter_mut()
        .for_each(|v| *v += 2.0 * s);
    let peak = 0.5
        * rec.channels[2]
            .samples
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
    rec.channels[2]
        .samples
        .iter_mut()
        .for_each(|v| *v = v.clamp(-peak, peak));
    let s0 = std_of(&rec.channels[0].samples);
    for (i, v) in rec.channels[0].samples.iter_mut().enumerate() {
        *v += 0.2 * s0 * (2.0 * std::f64::consts::PI * 60.0 * i as f64 / fs).sin();
    }
    rec
}

#[test]
fn streaming_in_any_blocks_gives_the_whole_record_findings() {
    let rec = corrupted();
    let whole = check(&rec);
    for code in [codes::DC_OFFSET, codes::CLIPPING, codes::MAINS_HUM] {
        assert!(has(&whole, code, None), "{code}: {:?}", codes_of(&whole));
    }
    let cfg = CheckConfig::default();
    for block in [1, 7, 1000, 4097, rec.len()] {
        assert_same(
            &streamed(&rec, &cfg, block, true),
            &whole,
            &format!("block {block}"),
        );
        // Without the length up front (a CSV stream) the result is the same.
        assert_same(
            &streamed(&rec, &cfg, block, false),
            &whole,
            &format!("block {block}, length unknown"),
        );
    }
}

#[test]
fn streaming_a_wav_file_matches_reading_it_whole() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("rec.wav");
    modalkit::io::write_wav(&corrupted(), &path, modalkit::io::WavEncoding::Float32).unwrap();
    let (rec, warnings) = read(&path, &ReadOptions::default()).unwrap();
    let whole = check_recording(&rec, &CheckConfig::default(), &warnings).unwrap();
    let mut src = modalkit::io::open(&path, &ReadOptions::default()).unwrap();
    let mut s = CheckStream::for_stream(src.info(), &CheckConfig::default()).unwrap();
    let mut block = vec![Vec::new(); src.info().channels.len()];
    while src.read_block(&mut block, 3000).unwrap() > 0 {
        s.push(&block).unwrap();
    }
    let report = s.finish(&src.warnings()).unwrap();
    assert_same(&report, &whole, "wav stream");
    assert!(has(
        &report,
        codes::CLIPPING,
        Some(report.channels[2].as_str())
    ));
}

/// Beyond `MEDIAN_EXACT_SAMPLES` the medians come from a histogram: the offset and trend
/// ratios stay within the histogram's resolution of the exact ones (computed here by sorting).
#[test]
fn long_records_use_binned_medians_close_to_the_exact_ones() {
    use modalkit::sampling::{MEDIAN_EXACT_SAMPLES, MEDIAN_HISTOGRAM_BINS};
    let fs = 2048.0;
    let sys = chain(2, 300.0, 0.02);
    let test = RandomTest {
        fs,
        duration_s: 80.0,
        response_dofs: vec![0],
        band_hz: [0.0, BAND_OVER_FS * fs],
        seed: 11,
        ..RandomTest::default()
    };
    let mut rec = random(&sys, &test).unwrap().recording;
    let n = rec.len();
    assert!(n > 2 * MEDIAN_EXACT_SAMPLES);
    let x = &mut rec.channels[1].samples;
    let s = std_of(x);
    for (i, v) in x.iter_mut().enumerate() {
        *v += 1.5 * s + 1.0 * s * i as f64 / n as f64;
    }
    let x = rec.channels[1].samples.clone();
    let mut sorted = x.clone();
    sorted.sort_by(f64::total_cmp);
    let median = 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
    let span = sorted[n - 1] - sorted[0];
    let report = check_recording(&rec, &CheckConfig::default(), &[]).unwrap();
    let m = &report.measures[1];
    let exact_ratio = median.abs() / std_of(&x);
    let tol = 2.0 * span / MEDIAN_HISTOGRAM_BINS as f64 / std_of(&x);
    assert!(
        (m.offset_ratio.unwrap() - exact_ratio).abs() <= tol,
        "{m:?} vs exact {exact_ratio} (tolerance {tol})"
    );
    // The drift of one standard deviation over the record, seen through the binned block
    // medians.
    assert!((m.trend_ratio.unwrap() - 1.0).abs() < 0.15, "{m:?}");
    assert!(has(&report, codes::TREND, Some("acc1")));
}

#[test]
fn streaming_rejects_bad_blocks_and_samples() {
    let cfg = CheckConfig::default();
    let mut s = CheckStream::new(100.0, &["a", "b"], &cfg, None).unwrap();
    assert!(s.push(&[vec![0.0; 3]]).is_err());
    assert!(s.push(&[vec![0.0; 3], vec![0.0; 2]]).is_err());
    let err = s.push(&[vec![0.0, f64::NAN], vec![0.0; 2]]).unwrap_err();
    assert!(err.to_string().contains("'a'"), "{err}");
    assert!(CheckStream::new(0.0, &["a"], &cfg, None).is_err());
    let bad = CheckConfig {
        channels: Some(vec![2]),
        ..CheckConfig::default()
    };
    assert!(CheckStream::new(100.0, &["a", "b"], &bad, None).is_err());
}

// --- mains hum must be steady: a struck mode on a mains harmonic is not hum -------------------

/// 20 s at `fs` of noise plus, when `hits` is given, a 180 Hz mode (damping `zeta`) struck at
/// those times, plus steady sines `(f, amplitude)`.
fn ringing(fs: f64, hits: &[f64], zeta: f64, steady: &[(f64, f64)], seed: u64) -> Recording {
    use std::f64::consts::PI;
    let n = (20.0 * fs) as usize;
    let mut rng = Rng::new(seed);
    let wn = 2.0 * PI * 180.0;
    let x: Vec<f64> = (0..n)
        .map(|i| {
            let t = i as f64 / fs;
            let mut v = 1e-3 * (rng.uniform() - 0.5);
            for &h in hits {
                if t >= h {
                    let tt = t - h;
                    v += (-zeta * wn * tt).exp() * (wn * tt).sin();
                }
            }
            for &(f, a) in steady {
                v += a * (2.0 * PI * f * t).sin();
            }
            v
        })
        .collect();
    Recording::new(fs, vec![Channel::new("acc", "g", x)], Source::default()).unwrap()
}

/// The frf benchmark's situation: hits every 1.28 s on a mode at 180 Hz (3 x 60 Hz). The
/// regular hits make the response a comb of narrow lines, one of them at 179.7 Hz, that
/// used to be reported as 60 Hz hum. At 12.8 kS/s the fine spectrum is decimated by 4.
#[test]
fn a_struck_180_hz_mode_is_not_mains_hum_but_a_steady_line_is() {
    let fs = 12800.0;
    let hits: Vec<f64> = (0..15).map(|h| 0.3 + 1.28 * h as f64).collect();
    let struck = check(&ringing(fs, &hits, 0.01, &[], 1));
    assert_eq!(struck.settings.spectrum.as_ref().unwrap().decimation, 4);
    assert!(
        !has(&struck, codes::MAINS_HUM, None),
        "{:?}",
        struck.findings
    );
    // Lighter damping and irregular hits: the mode itself is as narrow as a line.
    let irregular = [0.5, 2.9, 4.1, 7.7, 9.0, 12.6, 15.3, 17.8];
    let light = check(&ringing(fs, &irregular, 0.001, &[], 2));
    assert!(!has(&light, codes::MAINS_HUM, None), "{:?}", light.findings);
    // A steady line at 180 Hz, far weaker than the mode, is hum; so is 120 Hz hum on top of
    // the struck mode, which alone is reported.
    let line = check(&ringing(fs, &[], 0.01, &[(180.0, 0.01)], 3));
    let hum: Vec<_> = line.with_code(codes::MAINS_HUM).collect();
    assert_eq!(hum.len(), 1, "{:?}", line.findings);
    assert_eq!(mains_values(hum[0]).harmonics, [3]);
    let fluctuation = mains_values(hum[0]).fluctuation[0].unwrap();
    assert!(fluctuation < 3.0, "{fluctuation}");
    let both = check(&ringing(fs, &hits, 0.01, &[(120.0, 0.01)], 4));
    let hum: Vec<_> = both.with_code(codes::MAINS_HUM).collect();
    assert_eq!(hum.len(), 1, "{:?}", both.findings);
    assert_eq!(mains_values(hum[0]).harmonics, [2]);
}

/// Above 6.4 kS/s the fine spectrum is decimated and the band spectrum is separate: streaming
/// in odd blocks, with or without the length up front, still gives the whole record's result.
#[test]
fn streaming_a_decimated_record_gives_the_whole_record_findings() {
    let hits: Vec<f64> = (0..15).map(|h| 0.3 + 1.28 * h as f64).collect();
    let rec = ringing(12800.0, &hits, 0.01, &[(120.0, 0.01)], 5);
    let whole = check(&rec);
    assert!(has(&whole, codes::MAINS_HUM, None), "{:?}", whole.findings);
    let cfg = CheckConfig::default();
    for block in [3001, 65536] {
        assert_same(
            &streamed(&rec, &cfg, block, true),
            &whole,
            &format!("block {block}"),
        );
        // Without the length, a record this long (over 65536 samples) fits its trend line
        // through blocks of 8192 samples instead of eighths: the same findings, and a trend
        // ratio as far from the threshold.
        let unknown = streamed(&rec, &cfg, block, false);
        assert_eq!(unknown.findings, whole.findings);
        assert_eq!(unknown.settings, whole.settings);
        let (a, b) = (
            unknown.measures[0].trend_ratio.unwrap(),
            whole.measures[0].trend_ratio.unwrap(),
        );
        assert!((a - b).abs() < 0.01 * thresholds::TREND_RATIO, "{a} vs {b}");
    }
}
