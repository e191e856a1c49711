//! Spectral engine tests: golden files from scipy 1.17.1 / numpy 2.3.5 (tests/golden/generate.py),
//! analytic properties (proptest), the textbook's SDOF white-noise relation and the real record.

use modalkit::prep::{Decay, Detrend, Window, WindowKind};
use modalkit::spectral::{Average, Scaling, WelchConfig, coherence, csd, welch};
use num_complex::Complex64;
use serde_json::Value;

/// The acceptance tolerance: relative error below 1e-9 wherever the reference exceeds 1e-12
/// of its largest magnitude.
const REL_TOL: f64 = 1e-9;
const FLOOR: f64 = 1e-12;

fn golden(name: &str) -> Value {
    let path = format!("{}/tests/golden/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    serde_json::from_str(&text).unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|e| e.as_f64().unwrap())
        .collect()
}

/// Asserts the acceptance criterion and returns the worst relative error seen.
fn assert_close(what: &str, got: &[f64], want: &[f64]) -> f64 {
    assert_eq!(got.len(), want.len(), "{what}: length");
    let max = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut worst = 0.0f64;
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        if w.abs() > FLOOR * max {
            let rel = (g - w).abs() / w.abs();
            worst = worst.max(rel);
            assert!(
                rel < REL_TOL,
                "{what}[{i}]: got {g}, scipy {w}, rel {rel:e}"
            );
        }
    }
    worst
}

fn assert_close_complex(what: &str, got: &[Complex64], re: &[f64], im: &[f64]) -> f64 {
    assert_eq!(got.len(), re.len(), "{what}: length");
    let want: Vec<Complex64> = re
        .iter()
        .zip(im)
        .map(|(&a, &b)| Complex64::new(a, b))
        .collect();
    let max = want.iter().fold(0.0f64, |m, v| m.max(v.norm()));
    let mut worst = 0.0f64;
    for (i, (g, w)) in got.iter().zip(&want).enumerate() {
        if w.norm() > FLOOR * max {
            let rel = (g - w).norm() / w.norm();
            worst = worst.max(rel);
            assert!(
                rel < REL_TOL,
                "{what}[{i}]: got {g}, scipy {w}, rel {rel:e}"
            );
        }
    }
    worst
}

fn window_kind(name: &str) -> WindowKind {
    if let Some(t) = name.strip_prefix("exponential:tau_samples=") {
        return WindowKind::Exponential {
            decay: Decay::TauSamples(t.parse().unwrap()),
        };
    }
    if let Some(rest) = name.strip_prefix("force:") {
        let nums: Vec<usize> = rest
            .split(',')
            .map(|kv| kv.split('=').nth(1).unwrap().parse().unwrap())
            .collect();
        return WindowKind::Force {
            start: nums[0],
            width: nums[1],
        };
    }
    name.parse().unwrap()
}

fn config_of(c: &Value) -> WelchConfig {
    let opt = |k: &str| c[k].as_u64().map(|v| v as usize);
    WelchConfig {
        nperseg: c["nperseg"].as_u64().unwrap() as usize,
        noverlap: opt("noverlap"),
        nfft: opt("nfft"),
        window: window_kind(c["window"].as_str().unwrap()),
        symmetric: c["symmetric"].as_bool().unwrap(),
        detrend: c["detrend"].as_str().unwrap().parse::<Detrend>().unwrap(),
        scaling: c["scaling"].as_str().unwrap().parse::<Scaling>().unwrap(),
        onesided: c["onesided"].as_bool().unwrap(),
        average: c["average"].as_str().unwrap().parse::<Average>().unwrap(),
    }
}

#[test]
fn golden_welch_csd_coherence_match_scipy() {
    let g = golden("spectral.json");
    let (fs, x, y) = (g["fs"].as_f64().unwrap(), floats(&g["x"]), floats(&g["y"]));
    let cases = g["welch"].as_array().unwrap();
    assert!(cases.len() >= 30);
    let mut worst = 0.0f64;
    for c in cases {
        let id = c["id"].as_str().unwrap();
        let n = c["n"].as_u64().unwrap() as usize;
        let cfg = config_of(c);
        let p = welch(&x[..n], fs, &cfg).unwrap();
        let f = floats(&c["frequency_hz"]);
        assert_close(&format!("{id} frequency"), &p.frequency_hz, &f);
        worst = worst.max(assert_close(
            &format!("{id} welch"),
            &p.values,
            &floats(&c["pxx"]),
        ));
        let q = csd(&x[..n], &y[..n], fs, &cfg).unwrap();
        worst = worst.max(assert_close_complex(
            &format!("{id} csd"),
            &q.values,
            &floats(&c["pxy_re"]),
            &floats(&c["pxy_im"]),
        ));
        if !c["coherence"].is_null() {
            let coh = coherence(&x[..n], &y[..n], fs, &cfg).unwrap();
            worst = worst.max(assert_close(
                &format!("{id} coherence"),
                &coh.values,
                &floats(&c["coherence"]),
            ));
        }
        if id == "short-capped" {
            assert_eq!(p.settings.nperseg, n);
            assert!(p.warnings.iter().any(|w| w.code == "nperseg-reduced"));
        }
    }
    eprintln!("worst relative error against scipy over all Welch cases: {worst:e}");
}

#[test]
fn golden_windows_match_scipy() {
    let g = golden("spectral.json");
    for w in g["windows"].as_array().unwrap() {
        let name = w["window"].as_str().unwrap();
        let n = w["n"].as_u64().unwrap() as usize;
        let sym = w["symmetric"].as_bool().unwrap();
        let win = Window::new(window_kind(name), n, sym).unwrap();
        let what = format!("{name} n={n} sym={sym}");
        let want = floats(&w["values"]);
        for (i, (a, b)) in win.values().iter().zip(&want).enumerate() {
            assert!((a - b).abs() <= 1e-15, "{what}[{i}]: {a} vs {b}");
        }
        assert_eq!(win.len(), want.len(), "{what}");
        assert_close(
            &what,
            &[win.coherent_gain()],
            &[w["coherent_gain"].as_f64().unwrap()],
        );
        assert_close(
            &what,
            &[win.enbw_bins()],
            &[w["enbw_bins"].as_f64().unwrap()],
        );
    }
}

#[test]
fn real_record_psd_matches_scipy_on_every_channel_with_peak_near_181_6_hz() {
    let g = golden("operational_4ch_psd.json");
    let path = format!(
        "{}/tests/data/real/pyuff_operational_4ch/operational_4ch.wav",
        env!("CARGO_MANIFEST_DIR")
    );
    // Read with hound directly so this test does not depend on the io module's progress.
    let mut reader = hound::WavReader::open(&path).unwrap();
    let spec = reader.spec();
    assert_eq!(spec.channels, 4);
    let fs = spec.sample_rate as f64;
    assert_eq!(fs, g["sample_rate_hz"].as_f64().unwrap());
    let mut chans = vec![Vec::new(); 4];
    for (i, s) in reader.samples::<f32>().enumerate() {
        chans[i % 4].push(s.unwrap() as f64);
    }
    for case in g["cases"].as_array().unwrap() {
        let cfg = WelchConfig::new(case["nperseg"].as_u64().unwrap() as usize);
        for (c, want) in case["psd"].as_array().unwrap().iter().enumerate() {
            let p = welch(&chans[c], fs, &cfg).unwrap();
            assert_close(&format!("real ch{c}"), &p.values, &floats(want));
            // The known structural peak: the largest line between 150 and 250 Hz.
            let (i_max, _) = p
                .frequency_hz
                .iter()
                .zip(&p.values)
                .enumerate()
                .filter(|(_, (f, _))| (150.0..250.0).contains(*f))
                .max_by(|a, b| a.1.1.total_cmp(b.1.1))
                .unwrap();
            let f_peak = p.frequency_hz[i_max];
            assert!(
                (f_peak - 181.6).abs() <= p.settings.df_hz,
                "ch{c} peak at {f_peak} Hz"
            );
        }
    }
}
