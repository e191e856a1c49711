//! The command layer seen from its front ends: `modalkit psd` and `modalkit report` compute
//! one PSD with one default nperseg.

mod common;

use serde_json::Value;

fn json_of(args: &[&str]) -> Value {
    let out = common::modalkit(args);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap_or(f64::NAN))
        .collect()
}

/// Largest relative difference between two equally long arrays (NaN where either is NaN).
fn max_rel_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs() / x.abs().max(y.abs()).max(f64::MIN_POSITIVE))
        .fold(0.0, f64::max)
}

fn psd_equals_report_psd(record: &str) {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("r");
    // The report's PSD is double precision; psd's default would be single for a float32 WAV.
    let psd = json_of(&["psd", record, "--json", "--quiet", "--precision", "f64"]);
    let report = json_of(&[
        "report",
        record,
        "-o",
        out_dir.to_str().unwrap(),
        "--json",
        "--quiet",
    ]);
    let section = &report["recordings"][0]["psd"];
    assert_eq!(section["section_status"], "done", "{section}");
    for key in [
        "nperseg", "noverlap", "nfft", "averages", "window", "detrend",
    ] {
        assert_eq!(
            psd["settings"][key], section["settings"][key],
            "{record}: settings.{key}"
        );
    }
    assert_eq!(
        max_rel_diff(
            &numbers(&psd["frequency_hz"]),
            &numbers(&section["frequency_hz"])
        ),
        0.0
    );
    let channels = psd["channels"].as_array().unwrap();
    assert_eq!(
        channels.len(),
        section["channels"].as_array().unwrap().len()
    );
    for (c, r) in channels.iter().zip(section["channels"].as_array().unwrap()) {
        assert_eq!(c["name"], r["name"]);
        assert_eq!(c["unit"], r["unit"]);
        // The same segments averaged in the same order: equal to the last bit in practice;
        // 1e-12 leaves room for a different summation order only.
        let d = max_rel_diff(&numbers(&c["psd"]), &numbers(&r["psd"]));
        assert!(
            d <= 1e-12,
            "{record} {}: max relative difference {d:e}",
            c["name"]
        );
    }
}

#[test]
fn psd_and_report_give_the_same_psd_on_the_analyser_record() {
    // 4096 samples: default nperseg 256 for both (the report used to take 512).
    psd_equals_report_psd("tests/data/real/vtb_analyzer_impact/case1_time.csv");
}

#[test]
fn psd_and_report_give_the_same_psd_on_the_long_operational_record() {
    // 222 400 samples, streamed by the report: default nperseg 16384 for both (the report
    // used to take 8192).
    psd_equals_report_psd("tests/data/real/pyuff_operational_4ch/operational_4ch.wav");
}
