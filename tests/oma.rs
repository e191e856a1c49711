//! Operational modal analysis against a synthesized ambient test with known modes (5-storey
//! shear building, white-noise forces at every floor, 1 % sensor noise) and the real
//! 4-channel operational record.

use modalkit::modal::mac;
use modalkit::modal::{ClusterConfig, StabilizationConfig};
use modalkit::model::shear_building;
use modalkit::model::synth::{AmbientTest, HarmonicForce, ResponseKind, Synthesized, ambient};
use modalkit::oma::efdd::{EfddConfig, efdd};
use modalkit::oma::fdd::{FddConfig, fdd, spectral_matrix};
use modalkit::oma::harmonics::window_half_power_width_hz;
use modalkit::oma::select;
use modalkit::oma::ssi::{SsiConfig, ssi_cov};
use modalkit::prep::{Window, WindowKind};
use modalkit::spectral::WelchConfig;

/// Spring stiffness / mass of a uniform 5-mass chain fixed at one end (a shear-building
/// topology) with w_r = 2 sqrt(k/m) sin((2r - 1) pi / 22): modes at 25, 73, 115, 148 and
/// 169 Hz, a lab-scale frame. (A building-scale version with the first mode at 2 Hz gives,
/// over six seeds, an SSI frequency scatter of about 0.25 % for that mode from 10 minutes:
/// the scatter of any estimator falls as 1 / sqrt(cycles recorded), so 0.2 % at 3 sigma needs
/// a few times more cycles than 1200; see docs/oma.md.)
const K_OVER_M: f64 = 304_600.0;
const ZETA: f64 = 0.015;
const FS: f64 = 1000.0;

/// The ambient test: 5 masses, every one measured (acceleration), `duration_s` at 1 kHz,
/// 1 % sensor noise, optional harmonic forces.
fn building(duration_s: f64, harmonics: Vec<HarmonicForce>, seed: u64) -> Synthesized {
    let m = vec![1.0; 5];
    let k = vec![K_OVER_M; 5];
    let sys = shear_building(&m, &k, None)
        .unwrap()
        .with_modal_damping(&[ZETA])
        .unwrap();
    let test = AmbientTest {
        fs: FS,
        duration_s,
        response_dofs: (0..5).collect(),
        response_kind: ResponseKind::Acceleration,
        force_rms_n: 1.0,
        band_hz: [0.0, FS / 2.0],
        sensor_noise_ratio: 0.01,
        harmonics,
        seed,
    };
    ambient(&sys, &test).unwrap()
}

fn channels(s: &Synthesized) -> (Vec<&[f64]>, Vec<String>) {
    let x = s
        .recording
        .channels
        .iter()
        .map(|c| &c.samples[..])
        .collect();
    let names = s
        .recording
        .channels
        .iter()
        .map(|c| c.name.clone())
        .collect();
    (x, names)
}

fn welch() -> WelchConfig {
    WelchConfig::new(4096)
}

#[test]
fn fdd_and_efdd_find_the_five_modes_of_a_ten_minute_ambient_test() {
    let s = building(600.0, Vec::new(), 11);
    let (x, names) = channels(&s);
    let g = spectral_matrix(&x, FS, &welch()).unwrap();
    let res = fdd(&g, &names, &FddConfig::default()).unwrap();
    let truth = &s.truth.modes;
    let e = efdd(&res, &g.settings, &EfddConfig::default()).unwrap();
    for m in &res.modes {
        eprintln!(
            "FDD {:.4} Hz prom {:.1} dB s2 {:.1} dB",
            m.frequency_hz, m.prominence_db, m.s2_db
        );
    }
    for m in &e.modes {
        eprintln!(
            "EFDD {:.4} Hz zeta {:.5} bell {:?} ({} lines) fit {:?} s, {} peaks, r2 {:.4}",
            m.frequency_hz, m.zeta, m.bell_hz, m.bell_lines, m.fit_range_s, m.peaks_used, m.fit_r2
        );
    }
    for t in truth {
        eprintln!("true {:.4} Hz", t.natural_frequency_hz);
    }
    assert_eq!(
        res.modes.len(),
        5,
        "{:?}",
        res.modes.iter().map(|m| m.frequency_hz).collect::<Vec<_>>()
    );
    for (m, t) in res.modes.iter().zip(truth) {
        let err = (m.frequency_hz - t.natural_frequency_hz).abs() / t.natural_frequency_hz;
        assert!(
            err < 0.005,
            "FDD {} Hz vs {} Hz",
            m.frequency_hz,
            t.natural_frequency_hz
        );
        let shape: Vec<f64> = m.shape.iter().map(|c| c.value).collect();
        let mac = mac(&shape, &t.shape).unwrap();
        assert!(mac > 0.99, "FDD MAC {mac} at {} Hz", t.natural_frequency_hz);
    }
    assert_eq!(e.modes.len(), 5, "rejected: {:?}", e.rejected);
    for (m, t) in e.modes.iter().zip(truth) {
        let zeta = t.zeta.unwrap();
        let err = (m.zeta - zeta).abs() / zeta;
        assert!(
            err < 0.25,
            "EFDD zeta {} vs {zeta} at {} Hz",
            m.zeta,
            t.natural_frequency_hz
        );
        let ferr = (m.frequency_hz - t.natural_frequency_hz).abs() / t.natural_frequency_hz;
        assert!(
            ferr < 0.005,
            "EFDD {} Hz vs {} Hz",
            m.frequency_hz,
            t.natural_frequency_hz
        );
    }
}

#[test]
fn ssi_cov_with_stabilization_and_clustering_finds_the_five_modes() {
    let s = building(600.0, Vec::new(), 12);
    let (x, names) = channels(&s);
    let cfg = SsiConfig::default();
    assert_eq!((cfg.block_rows, cfg.orders), (40, (2, 80)));
    let res = ssi_cov(&x, FS, &cfg).unwrap();
    let sel = select::from_ssi(
        &res,
        &names,
        &StabilizationConfig::default(),
        &ClusterConfig::default(),
    );
    for m in &sel.modes.modes {
        eprintln!(
            "SSI {:.4} Hz zeta {:.5} mpc {:.4}",
            m.frequency_hz,
            m.zeta.unwrap(),
            m.mpc
        );
    }
    for c in &sel.modes.candidates {
        eprintln!("candidate {:.4} Hz: {}", c.frequency_hz, c.reason);
    }
    assert_eq!(sel.modes.modes.len(), 5);
    for (m, t) in sel.modes.modes.iter().zip(&s.truth.modes) {
        let ferr = (m.frequency_hz - t.natural_frequency_hz).abs() / t.natural_frequency_hz;
        assert!(
            ferr < 0.002,
            "SSI {} Hz vs {}",
            m.frequency_hz,
            t.natural_frequency_hz
        );
        let zerr = (m.zeta.unwrap() - ZETA).abs() / ZETA;
        assert!(
            zerr < 0.15,
            "SSI zeta {:?} at {} Hz",
            m.zeta,
            m.frequency_hz
        );
        let shape: Vec<f64> = m.shape.iter().map(|c| c.value).collect();
        assert!(mac(&shape, &t.shape).unwrap() > 0.99);
    }
}

/// A rotating-machine line at 95 Hz, between the second (73 Hz) and third (115 Hz) modes.
const TONE_HZ: f64 = 95.0;

fn with_tone(seed: u64) -> Synthesized {
    building(
        600.0,
        vec![HarmonicForce {
            dof: 2,
            frequency_hz: TONE_HZ,
            amplitude_n: 2.0,
            phase_rad: 0.3,
        }],
        seed,
    )
}

#[test]
fn a_harmonic_between_two_modes_is_flagged_not_reported_by_fdd_and_efdd() {
    let s = with_tone(13);
    let (x, names) = channels(&s);
    let g = spectral_matrix(&x, FS, &welch()).unwrap();
    let res = fdd(&g, &names, &FddConfig::default()).unwrap();
    // The line is a clear peak of s1 ...
    assert!(
        res.modes
            .iter()
            .any(|m| (m.frequency_hz - TONE_HZ).abs() < 0.5)
    );
    let width = window_half_power_width_hz(&Window::periodic(WindowKind::Hann, 4096).unwrap(), FS);
    let e = efdd(&res, &g.settings, &EfddConfig::default()).unwrap();
    for m in &res.modes {
        let hp = modalkit::damping::half_power_at(
            &res.singular.frequency_hz,
            &res.singular.values[0],
            m.index,
            modalkit::damping::SpectrumKind::Power,
        );
        eprintln!(
            "FDD {:.3} Hz mpc {:.5} width {:?} window {width}",
            m.frequency_hz,
            m.mpc,
            hp.map(|h| h.bandwidth_hz)
        );
    }
    for m in &e.modes {
        eprintln!("EFDD {:.3} Hz zeta {:.5}", m.frequency_hz, m.zeta);
    }
    for (label, out) in [
        ("fdd", select::from_fdd(&res, width)),
        ("efdd", select::from_efdd(&res, &e, width)),
    ] {
        // ... but not a mode: a candidate flagged as a harmonic, with a warning.
        assert!(
            out.modes
                .iter()
                .all(|m| (m.frequency_hz - TONE_HZ).abs() > 1.0),
            "{label}: {:?}",
            out.modes.iter().map(|m| m.frequency_hz).collect::<Vec<_>>()
        );
        assert!(
            out.candidates
                .iter()
                .any(|c| (c.frequency_hz - TONE_HZ).abs() < 0.5 && c.reason.starts_with("harmonic")),
            "{label}: {:?}",
            out.candidates
        );
        assert!(out.warnings.iter().any(|w| w.code == "oma-harmonic"));
        assert_eq!(out.modes.len(), 5, "{label}");
    }
}

#[test]
fn a_harmonic_between_two_modes_is_flagged_not_reported_by_ssi() {
    let s = with_tone(14);
    let (x, names) = channels(&s);
    let res = ssi_cov(&x, FS, &SsiConfig::default()).unwrap();
    let sel = select::from_ssi(
        &res,
        &names,
        &StabilizationConfig::default(),
        &ClusterConfig::default(),
    );
    for m in &sel.modes.modes {
        eprintln!(
            "SSI {:.4} Hz zeta {:.5} mpc {:.4}",
            m.frequency_hz,
            m.zeta.unwrap(),
            m.mpc
        );
    }
    for c in &sel.modes.candidates {
        eprintln!("candidate {:.4} Hz: {}", c.frequency_hz, c.reason);
    }
    assert!(
        sel.modes
            .modes
            .iter()
            .all(|m| (m.frequency_hz - TONE_HZ).abs() > 1.0)
    );
    assert!(
        sel.modes
            .candidates
            .iter()
            .any(|c| (c.frequency_hz - TONE_HZ).abs() < 0.1 && c.reason.starts_with("harmonic"))
    );
    assert_eq!(sel.modes.modes.len(), 5);
}

mod common;

fn oma_json(args: &[&str]) -> serde_json::Value {
    let out = common::modalkit(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON document")
}

fn mode_freqs(doc: &serde_json::Value) -> Vec<f64> {
    doc["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["frequency_hz"].as_f64().unwrap())
        .collect()
}

fn golden() -> serde_json::Value {
    let text =
        std::fs::read_to_string(common::root().join("tests/golden/oma_pyoma2.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

const SYNTH: &str = "tests/data/synth/ambient_5dof_500hz.wav";
const REAL: &str = "tests/data/real/pyuff_operational_4ch/operational_4ch.wav";

#[test]
fn oma_command_fdd_and_ssi_agree_on_the_synthesized_record_and_with_pyoma2() {
    let fdd = oma_json(&[
        "oma",
        SYNTH,
        "--method",
        "fdd",
        "--nperseg",
        "2048",
        "--json",
    ]);
    let ssi = oma_json(&["oma", SYNTH, "--method", "ssi", "--json"]);
    assert_eq!(fdd["command"], "oma");
    assert!(fdd["modes"][0]["zeta"].is_null());
    assert!(ssi["modes"][0]["zeta"].as_f64().unwrap() > 0.0);
    assert_eq!(ssi["settings"]["ssi"]["block_rows"], 40);
    assert!(ssi["modes"][0]["shape"][0]["output"].is_string());
    let (ff, fs) = (mode_freqs(&fdd), mode_freqs(&ssi));
    let g = golden();
    let truth: Vec<f64> = g["synthesized"]["true_frequency_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let near = |list: &[f64], f: f64| {
        list.iter()
            .copied()
            .min_by(|a, b| (a - f).abs().total_cmp(&(b - f).abs()))
    };
    for &t in &truth {
        let a = near(&ff, t).unwrap();
        let b = near(&fs, t).unwrap();
        // FDD and SSI agree with each other (and with the model) to 0.5 %.
        assert!((a / b - 1.0).abs() < 0.005, "FDD {a} vs SSI {b}");
        assert!((b / t - 1.0).abs() < 0.005, "SSI {b} vs true {t}");
    }
    // pyOMA2's FDD returns the nearest spectral line (no interpolation): agreement to 0.5 %
    // or half of its line spacing, whichever is larger.
    let df = 500.0 / 2048.0;
    for v in g["synthesized"]["fdd"]["frequency_hz"].as_array().unwrap() {
        let p = v.as_f64().unwrap();
        let a = near(&ff, p).unwrap();
        assert!(
            (a - p).abs() <= (0.005 * p).max(0.5 * df + 1e-9),
            "pyOMA2 FDD {p} vs {a}"
        );
    }
    for v in g["synthesized"]["ssi"]["frequency_hz"].as_array().unwrap() {
        let p = v.as_f64().unwrap();
        let b = near(&fs, p).unwrap();
        assert!((b / p - 1.0).abs() < 0.005, "pyOMA2 SSI {p} vs {b}");
    }
}

#[test]
fn oma_command_on_the_real_operational_record() {
    let fdd = oma_json(&[
        "oma",
        REAL,
        "--method",
        "fdd",
        "--nperseg",
        "4096",
        "--json",
    ]);
    let ssi = oma_json(&["oma", REAL, "--method", "ssi", "--json"]);
    let g = golden();
    // pyOMA2's SSI finds one line stable over its orders, near 182.3 Hz; modalkit's FDD and
    // SSI (default settings: 40 block rows, orders 2..80) both report a mode there, within
    // 0.5 % of pyOMA2's and of each other. Its damping is tiny (0.06 %): it is stable over the
    // orders only because damping is compared relative to at least 0.5 % (docs/oma.md).
    let ff = mode_freqs(&fdd);
    let fs = mode_freqs(&ssi);
    for v in g["real"]["ssi"]["frequency_hz"].as_array().unwrap() {
        let p = v.as_f64().unwrap();
        let a = ff.iter().copied().find(|&a| (a / p - 1.0).abs() < 0.005);
        let b = fs.iter().copied().find(|&b| (b / p - 1.0).abs() < 0.005);
        let (Some(a), Some(b)) = (a, b) else {
            panic!("pyOMA2 SSI {p}: FDD {ff:?}, SSI {fs:?}");
        };
        assert!((a / b - 1.0).abs() < 0.005, "FDD {a} vs SSI {b}");
    }
    let z = ssi["modes"][0]["zeta"].as_f64().unwrap();
    assert!(z > 0.0 && z < 0.002, "{z}");
    // The 100 Hz harmonics are mains lines, not modes.
    assert!(
        ff.iter()
            .all(|&f| (f - 100.0).abs() > 1.0 && (f - 300.0).abs() > 1.0)
    );
}

#[test]
fn oma_command_refuses_bad_settings_with_a_hint() {
    let out = common::modalkit(&["oma", SYNTH, "--method", "ssi", "--block-rows", "1"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("error:") && err.contains("hint:"), "{err}");
    let out = common::modalkit(&["oma", SYNTH, "--orders", "80"]);
    assert_eq!(out.status.code(), Some(2));
}
