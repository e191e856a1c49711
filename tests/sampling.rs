//! Sampling and aliasing: `alias` arithmetic against the textbook (section 7.3.2, corrected per
//! erratum 30), quantization against standard ADC theory, and the quality checks on real and
//! synthesized records.

use std::path::{Path, PathBuf};
use std::process::Command;

use modalkit::io::{ReadOptions, read};
use modalkit::sampling::alias::alias;
use modalkit::sampling::quantization::quantization;
use modalkit::sampling::{CheckConfig, CheckReport, Status, check_recording, codes};
use modalkit::{Channel, Recording, Source};

fn real(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/real")
        .join(path)
}

fn modalkit(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_modalkit"))
        .args(args)
        .output()
        .unwrap()
}

fn json_of(out: &std::process::Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "stdout is not one JSON document ({e}): {}",
            String::from_utf8_lossy(&out.stdout)
        )
    })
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
    let doc = json_of(&out);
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
    let doc = json_of(&out);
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
    assert_eq!(hum[0].values["mains_hz"], 60.0);
    let lines: Vec<f64> = serde_json::from_value(hum[0].values["lines_hz"].clone()).unwrap();
    assert!(lines.iter().any(|f| (f - 120.0).abs() < 1.0), "{lines:?}");
    assert!(hum[0].message.contains("120 Hz (2 x 60)"));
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
    let doc = json_of(&out);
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
