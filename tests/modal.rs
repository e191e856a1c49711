//! Peak picking against analytic FRFs, synthesized hammer tests and a real impact record.

mod common;

use std::f64::consts::PI;

use common::modalkit_in;

use modalkit::frf;
use modalkit::modal::{self, FrfForm, ModalFrf, PickConfig};
use modalkit::model::synth::{Acquisition, HammerTest, hammer};
use modalkit::model::{shear_building, spring_mass_chain};
use num_complex::Complex64;
use rand_core::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// Receptance H_jk(w) = sum_r phi_jr phi_kr / (w_r^2 - w^2 + 2 j zeta_r w_r w) of a system
/// given by its mass-normalized modes (modal superposition, textbook 5.8).
fn modal_receptance(
    f_hz: &[f64],
    modes: &[(f64, f64, Vec<f64>)],
    input: usize,
    output: usize,
) -> Vec<Complex64> {
    f_hz.iter()
        .map(|&f| {
            let w = 2.0 * PI * f;
            modes
                .iter()
                .map(|(fr, z, phi)| {
                    let wr = 2.0 * PI * fr;
                    Complex64::new(phi[output] * phi[input], 0.0)
                        / Complex64::new(wr * wr - w * w, 2.0 * z * wr * w)
                })
                .sum()
        })
        .collect()
}

fn grid(df: f64, n: usize) -> Vec<f64> {
    (0..n).map(|k| k as f64 * df).collect()
}

/// Complex Gaussian noise of relative size `rel` of each FRF's median magnitude.
fn add_noise(h: &mut [Complex64], rel: f64, rng: &mut Pcg64) {
    let mut mags: Vec<f64> = h.iter().map(|v| v.norm()).collect();
    mags.sort_by(|a, b| a.total_cmp(b));
    let scale = rel * mags[mags.len() / 2];
    for v in h.iter_mut() {
        *v += Complex64::new(gauss(rng), gauss(rng)) * scale;
    }
}

fn gauss(rng: &mut Pcg64) -> f64 {
    // Box-Muller from two uniforms in (0, 1].
    let u1 = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 + f64::EPSILON;
    let u2 = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

fn to_accelerance(f: &[f64], h: Vec<Complex64>) -> Vec<Complex64> {
    f.iter()
        .zip(h)
        .map(|(&f, v)| v * -(2.0 * PI * f).powi(2))
        .collect()
}

#[test]
fn analytic_three_modes_with_noise() {
    let modes = vec![
        (12.0, 0.02, vec![0.3, 0.6, 0.8]),
        (31.0, 0.015, vec![0.7, 0.3, -0.6]),
        (47.0, 0.01, vec![0.6, -0.7, 0.3]),
    ];
    let f = grid(0.02, 3000);
    let mut rng = Pcg64::seed_from_u64(7);
    let outputs: Vec<ModalFrf> = (0..3)
        .map(|o| {
            let mut h = to_accelerance(&f, modal_receptance(&f, &modes, 0, o));
            add_noise(&mut h, 0.01, &mut rng);
            ModalFrf::new(format!("x{}", o + 1), FrfForm::Accelerance, h)
        })
        .collect();
    let res = modal::pick_modes(&f, &outputs, &PickConfig::default()).unwrap();
    for m in &res.modes {
        eprintln!(
            "{:.4} {:?} zeta {:?} fit {:?} {:?} {:?}",
            m.frequency_hz, m.method, m.zeta, m.zeta_fit, m.shape, m.warnings
        );
    }
    assert_eq!(res.modes.len(), 3);
    for (m, (fr, z, phi)) in res.modes.iter().zip(&modes) {
        assert!(
            (m.frequency_hz - fr).abs() / fr < 1e-3,
            "{} vs {fr}",
            m.frequency_hz
        );
        let zh = m.zeta.unwrap();
        assert!((zh - z).abs() / z < 0.1, "zeta {zh} vs {z}");
        let shape: Vec<f64> = m.shape.iter().map(|c| c.value).collect();
        let mac = modal::mac(&shape, phi).unwrap();
        assert!(mac > 0.99, "MAC {mac}");
    }
}

/// Codes that say a peak may hold more than one mode.
const MERGE_WARNINGS: [&str; 3] = [
    "possible-merged-modes",
    "shape-changes-across-peak",
    "sdof-fit-poor",
];

#[test]
fn close_modes_one_percent_apart_are_resolved_or_warned() {
    let f = grid(0.05, 4000);
    let mut rng = Pcg64::seed_from_u64(11);
    for zeta in [0.001, 0.002, 0.005, 0.01, 0.02] {
        for n_out in [1usize, 2, 3] {
            let modes = vec![
                (100.0, zeta, vec![0.6, 0.8, 0.5]),
                (101.0, zeta, vec![0.7, -0.4, 0.6]),
            ];
            let outputs: Vec<ModalFrf> = (0..n_out)
                .map(|o| {
                    let mut h = to_accelerance(&f, modal_receptance(&f, &modes, 0, o));
                    add_noise(&mut h, 0.002, &mut rng);
                    ModalFrf::new(format!("x{}", o + 1), FrfForm::Accelerance, h)
                })
                .collect();
            let res = modal::pick_modes(&f, &outputs, &PickConfig::default()).unwrap();
            let near: Vec<_> = res
                .modes
                .iter()
                .filter(|m| (m.frequency_hz - 100.5).abs() < 5.0)
                .collect();
            let codes: Vec<&str> = near
                .iter()
                .flat_map(|m| m.warnings.iter().map(|w| w.code.as_str()))
                .chain(res.warnings.iter().map(|w| w.code.as_str()))
                .collect();
            eprintln!(
                "zeta {zeta} outputs {n_out}: {:?} {codes:?}",
                near.iter().map(|m| m.frequency_hz).collect::<Vec<_>>()
            );
            match near.len() {
                2 => {
                    // Resolved. Within 3 half-power bandwidths the pair must also be flagged.
                    let bandwidths = 1.0 / (2.0 * zeta * 100.5);
                    if bandwidths < 2.8 {
                        assert!(
                            near.iter().all(|m| m
                                .warnings
                                .iter()
                                .any(|w| w.code == "closely-spaced-modes"))
                        );
                    }
                    assert!((near[0].frequency_hz - 100.0).abs() < 0.1);
                    assert!((near[1].frequency_hz - 101.0).abs() < 0.1);
                }
                1 => assert!(
                    codes.iter().any(|c| MERGE_WARNINGS.contains(c)),
                    "zeta {zeta}, {n_out} outputs: one mode without a merge warning: {codes:?}"
                ),
                k => panic!("zeta {zeta}, {n_out} outputs: {k} modes near 100.5 Hz"),
            }
        }
    }
}

#[test]
fn mains_line_in_frf_is_flagged_not_a_mode() {
    // One mode at 212 Hz plus 120 Hz hum in the response: in the FRF the hum is a line one
    // resolution wide (the window's main lobe), here a Hann-like three-line bump.
    let f = grid(0.3125, 1601);
    let modes = vec![(212.1, 0.01, vec![1.0])];
    let mut h = modal_receptance(&f, &modes, 0, 0);
    let k120 = (120.0 / 0.3125) as usize;
    let level = h[k120].norm() * 30.0;
    for (dk, w) in [(-1i64, 0.5), (0, 1.0), (1, 0.5)] {
        h[(k120 as i64 + dk) as usize] += Complex64::new(0.0, level * w);
    }
    let outputs = [ModalFrf::new("chan2", FrfForm::Receptance, h)];
    let res = modal::pick_modes(&f, &outputs, &PickConfig::default()).unwrap();
    assert_eq!(res.modes.len(), 1, "{:?}", res.modes);
    assert!((res.modes[0].frequency_hz - 212.1).abs() < 0.05);
    assert_eq!(res.mains.len(), 1);
    assert_eq!((res.mains[0].base_hz, res.mains[0].harmonic), (60.0, 2));
    assert!(!res.mains[0].reported_as_mode);
    // Asked for, it is reported, with a warning.
    let cfg = PickConfig {
        include_mains: true,
        ..PickConfig::default()
    };
    let res = modal::pick_modes(&f, &outputs, &cfg).unwrap();
    assert_eq!(res.modes.len(), 2);
    assert!(
        res.modes[0]
            .warnings
            .iter()
            .any(|w| w.code == "mode-at-mains-frequency")
    );
}

#[test]
fn baseline_comparison_flags_ten_percent_shift() {
    // Textbook case study 7.1: a stay whose frequency differs by more than 10% is flagged.
    let shape = |v: &[f64]| -> Vec<modal::ShapeComponent> {
        v.iter()
            .enumerate()
            .map(|(i, &value)| modal::ShapeComponent {
                output: format!("p{i}"),
                value,
            })
            .collect()
    };
    let baseline = [
        modal::BaselineMode {
            frequency_hz: 2.0,
            shape: shape(&[1.0, 0.5, 0.2]),
        },
        modal::BaselineMode {
            frequency_hz: 5.0,
            shape: shape(&[0.5, -1.0, 0.4]),
        },
    ];
    // Mode 2 dropped 12%, mode 1 moved 1%; shapes unchanged up to scale.
    let cmp = modal::compare_with_baseline(
        &[2.02, 4.4],
        &[shape(&[0.9, 0.45, 0.18]), shape(&[-0.5, 1.0, -0.4])],
        &baseline,
    );
    assert_eq!(cmp[0].baseline_index, Some(0));
    assert!(!cmp[0].flagged);
    assert_eq!(cmp[1].baseline_index, Some(1));
    assert_eq!(cmp[1].matched_by, "mac");
    assert!((cmp[1].mac.unwrap() - 1.0).abs() < 1e-12);
    assert!(cmp[1].flagged);
    assert!((cmp[1].frequency_change_percent.unwrap() + 12.0).abs() < 1e-9);
}

#[test]
fn textbook_example_5_4_shapes_by_quadrature() {
    // Ex 5.4: M = diag(9, 1), K = [[27, -3], [-3, 3]]; w = sqrt(2), 2 rad/s; mass-normalized
    // u1 = [0.2357, 0.7071], u2 = [-0.2357, 0.7071]; max-normalized [1/3, 1] and [-1/3, 1].
    // Proportional damping zeta = 1% added (the textbook's system is undamped).
    let s = 1.0 / 18f64.sqrt();
    let r = 1.0 / 2f64.sqrt();
    let modes = vec![
        (2f64.sqrt() / (2.0 * PI), 0.01, vec![s, r]),
        (2.0 / (2.0 * PI), 0.01, vec![-s, r]),
    ];
    let f = grid(0.0002, 2500);
    let outputs: Vec<ModalFrf> = (0..2)
        .map(|o| {
            ModalFrf::new(
                format!("m{}", o + 1),
                FrfForm::Receptance,
                modal_receptance(&f, &modes, 1, o),
            )
        })
        .collect();
    let res = modal::pick_modes(&f, &outputs, &PickConfig::default()).unwrap();
    assert_eq!(res.modes.len(), 2);
    let expect = [[1.0 / 3.0, 1.0], [-1.0 / 3.0, 1.0]];
    for (m, e) in res.modes.iter().zip(expect) {
        for (c, v) in m.shape.iter().zip(e) {
            assert!((c.value - v).abs() < 0.01, "{:?} vs {e:?}", m.shape);
        }
    }
    assert!((res.modes[0].frequency_hz * 2.0 * PI - 2f64.sqrt()).abs() < 1e-4);
    assert!((res.modes[1].frequency_hz * 2.0 * PI - 2.0).abs() < 1e-4);
    // The two shapes are distinct: auto-MAC (1/9 - 1)^2 / (10/9)^2 = 0.64 off the diagonal.
    assert!((res.mac[0][1] - 0.64).abs() < 0.01, "{:?}", res.mac);
    assert!((res.mac[0][0] - 1.0).abs() < 1e-12);
}

/// A synthesized hammer test (model::synth) through the FRF step and peak picking, checked
/// against the analytic modes: every mode found, no extra ones, f_n within 0.1%, zeta within
/// 10% where at least 3 lines fall in the half-power band, MAC > 0.99.
fn hammer_case(system: &modalkit::model::Mdof, test: &HammerTest, frame_s: f64) {
    let synth = hammer(system, test).unwrap();
    let outputs: Vec<String> = synth.recording.channels[1..]
        .iter()
        .map(|c| c.name.clone())
        .collect();
    let mut cfg = frf::FrfConfig::new(
        "force",
        frf::OutputSelection::channels(outputs.iter().cloned()),
    );
    cfg.frame_s = Some(frame_s);
    let res = frf::estimate(&synth.recording, &cfg).unwrap();
    assert_eq!(res.averages, test.hits);
    let frfs: Vec<ModalFrf> = res
        .outputs
        .iter()
        .map(|o| {
            ModalFrf::new(o.name.clone(), o.form.unwrap(), o.h1.clone())
                .with_coherence(o.coherence.clone())
        })
        .collect();
    let picked = modal::pick_modes(&res.frequency_hz, &frfs, &PickConfig::default()).unwrap();
    let truth = &synth.truth.modes;
    eprintln!("rejected {:?} mains {:?}", picked.rejected, picked.mains);
    for m in &picked.modes {
        eprintln!(
            "{:.4} Hz zeta {:?} fit {:?} lines {:?} coh {:?} {:?}",
            m.frequency_hz,
            m.zeta,
            m.zeta_fit,
            m.half_power.as_ref().map(|h| h.lines_in_band),
            m.coherence,
            m.warnings.iter().map(|w| &w.code).collect::<Vec<_>>()
        );
    }
    assert_eq!(
        picked.modes.len(),
        truth.len(),
        "found {:?}, true {:?}",
        picked
            .modes
            .iter()
            .map(|m| m.frequency_hz)
            .collect::<Vec<_>>(),
        truth
            .iter()
            .map(|m| m.natural_frequency_hz)
            .collect::<Vec<_>>()
    );
    let mut zeta_checked = 0;
    for (m, t) in picked.modes.iter().zip(truth) {
        let rel = (m.frequency_hz - t.natural_frequency_hz).abs() / t.natural_frequency_hz;
        assert!(
            rel < 1e-3,
            "f {} vs {}",
            m.frequency_hz,
            t.natural_frequency_hz
        );
        let shape: Vec<f64> = m.shape.iter().map(|c| c.value).collect();
        let true_shape: Vec<f64> = test.response_dofs.iter().map(|&d| t.shape[d]).collect();
        let mac = modal::mac(&shape, &true_shape).unwrap();
        assert!(mac > 0.99, "MAC {mac} at {} Hz", t.natural_frequency_hz);
        if let Some(hp) = &m.half_power
            && hp.lines_in_band >= modalkit::damping::half_power::MIN_LINES_IN_BAND
        {
            let (z, zt) = (m.zeta.unwrap(), t.zeta.unwrap());
            assert!(
                (z - zt).abs() / zt < 0.1,
                "zeta {z} vs {zt} at {} Hz",
                m.frequency_hz
            );
            zeta_checked += 1;
        }
    }
    assert!(
        zeta_checked > 0,
        "no mode had enough lines for the damping check"
    );
}

/// Sensor noise of `rms` in the channel's unit.
fn noise(rms: f64) -> Acquisition {
    Acquisition {
        noise_rms: rms,
        ..Acquisition::default()
    }
}

/// m = 1 kg, k = 2e5 N/m, fixed-free: f_n = 31.7, 88.8, 128.3 Hz; zeta = 2% each.
fn three_dof_chain() -> modalkit::model::Mdof {
    spring_mass_chain(&[1.0, 1.0, 1.0], &[2e5, 2e5, 2e5], None)
        .unwrap()
        .with_modal_damping(&[0.02, 0.02, 0.02])
        .unwrap()
}

#[test]
fn hammer_three_dof_chain_with_noise() {
    let system = three_dof_chain();
    let test = HammerTest {
        fs: 1024.0,
        excitation_dof: 0,
        response_dofs: vec![0, 1, 2],
        hits: 5,
        spacing_s: Some(4.0),
        response: noise(0.05),
        force: noise(0.05),
        seed: 3,
        ..HammerTest::default()
    };
    hammer_case(&system, &test, 4.0);
}

#[test]
fn hammer_five_storey_shear_building_with_noise() {
    // Equal storeys, sqrt(k/m) = 2 pi 25 rad/s: f_r = 50 sin((2r-1) pi / 22) Hz = 7.11, 20.77,
    // 32.75, 42.07, 47.98 Hz; zeta = 2% each. The hammer hits floor 2, where every mode's
    // peak stands at least 6.9 dB above its troughs in the indicator (at the top floor, mode 5
    // has only 0.28 of its largest amplitude and its peak barely shows beside mode 4's).
    let m = 1000.0;
    let k = m * (2.0 * PI * 25.0f64).powi(2);
    let system = shear_building(&[m; 5], &[k; 5], None)
        .unwrap()
        .with_modal_damping(&[0.02; 5])
        .unwrap();
    let test = HammerTest {
        fs: 256.0,
        excitation_dof: 1,
        response_dofs: vec![0, 1, 2, 3, 4],
        hits: 4,
        peak_force_n: 2000.0,
        pulse_duration_s: 0.01,
        spacing_s: Some(12.0),
        response: noise(0.002),
        force: noise(0.5),
        seed: 5,
        ..HammerTest::default()
    };
    hammer_case(&system, &test, 12.0);
}

fn vtb_case1() -> String {
    format!(
        "{}/tests/data/real/vtb_analyzer_impact/case1_time.csv",
        env!("CARGO_MANIFEST_DIR")
    )
}

/// The published single-mode circle fit of the case1 analyser FRF (vibration_toolbox docs,
/// bins 500-1000): 212.0925 Hz.
const VTB_CASE1_CIRCLE_FIT_HZ: f64 = 212.0925;

#[test]
fn real_vtb_case1_mode_near_212_hz_and_120_hz_mains() {
    let dir = tempfile::tempdir().unwrap();
    let file = vtb_case1();
    let out = modalkit_in(
        &[
            "modes", &file, "--input", "chan1", "--output", "chan2", "--json",
        ],
        dir.path(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["schema_version"], 1);
    assert_eq!(doc["command"], "modes");
    let modes = doc["modes"].as_array().unwrap();
    let freqs: Vec<f64> = modes
        .iter()
        .map(|m| m["frequency_hz"].as_f64().unwrap())
        .collect();
    // Within a sixth of a line (df = 0.3125 Hz) of the published circle fit.
    let near = freqs
        .iter()
        .find(|f| (*f - VTB_CASE1_CIRCLE_FIT_HZ).abs() < 0.05)
        .unwrap_or_else(|| panic!("no mode near 212.09 Hz in {freqs:?}"));
    eprintln!("case1 mode {near} Hz (published {VTB_CASE1_CIRCLE_FIT_HZ})");
    for m in modes {
        for key in [
            "frequency_hz",
            "zeta",
            "method",
            "magnitude",
            "coherence",
            "shape",
        ] {
            assert!(m.get(key).is_some(), "mode lacks {key}");
        }
    }
    assert!(freqs.iter().all(|f| (f - 120.0).abs() > 1.0), "{freqs:?}");
    let mains = doc["mains"].as_array().unwrap();
    assert!(
        mains.iter().any(
            |l| (l["frequency_hz"].as_f64().unwrap() - 120.0).abs() < 0.5
                && l["base_hz"] == 60.0
                && l["harmonic"] == 2
                && l["reported_as_mode"] == false
        ),
        "{mains:?}"
    );
    assert!(
        doc["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w["code"] == "mains-line")
    );
    assert!(doc["mac"].is_array());
}

#[test]
fn cli_on_frf_csv_matches_library_and_compares_with_baseline() {
    let dir = tempfile::tempdir().unwrap();
    let system = three_dof_chain();
    let test = HammerTest {
        fs: 1024.0,
        response_dofs: vec![0, 1, 2],
        hits: 3,
        spacing_s: Some(4.0),
        seed: 9,
        ..HammerTest::default()
    };
    let synth = hammer(&system, &test).unwrap();
    let mut cfg = frf::FrfConfig::new("force", frf::OutputSelection::All);
    cfg.frame_s = Some(4.0);
    let res = frf::estimate(&synth.recording, &cfg).unwrap();
    let csv = dir.path().join("chain.frf.csv");
    std::fs::write(&csv, res.to_csv()).unwrap();
    let out = modalkit_in(
        &["modes", "chain.frf.csv", "--json", "--plot", "modes.svg"],
        dir.path(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["settings"]["source"], "frf-csv");
    let modes = doc["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 3);
    for (m, t) in modes.iter().zip(&synth.truth.modes) {
        let f = m["frequency_hz"].as_f64().unwrap();
        assert!((f - t.natural_frequency_hz).abs() / t.natural_frequency_hz < 1e-3);
        assert_eq!(m["shape"].as_array().unwrap().len(), 3);
    }
    let mac = doc["mac"].as_array().unwrap();
    assert!((mac[0][0].as_f64().unwrap() - 1.0).abs() < 1e-12);
    assert!(mac[0][1].as_f64().unwrap() < 0.2, "{mac:?}");
    let svg = std::fs::read_to_string(dir.path().join("modes.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("mode 3"));
    // The result as a baseline for itself: no shift, MAC 1, nothing flagged.
    std::fs::write(dir.path().join("base.json"), &out.stdout).unwrap();
    let out = modalkit_in(
        &["modes", "chain.frf.csv", "--json", "--compare", "base.json"],
        dir.path(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for c in doc["comparison"].as_array().unwrap() {
        assert_eq!(c["flagged"], false);
        assert!(c["frequency_shift_hz"].as_f64().unwrap().abs() < 1e-12);
        assert!((c["mac"].as_f64().unwrap() - 1.0).abs() < 1e-12);
    }
    // The plot is not overwritten without --force.
    let out = modalkit_in(
        &["modes", "chain.frf.csv", "--plot", "modes.svg"],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn cli_errors_say_what_and_hint() {
    let dir = tempfile::tempdir().unwrap();
    let file = vtb_case1();
    // Recordings need the channels.
    let out = modalkit_in(&["modes", &file], dir.path());
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.starts_with("error: ") && err.contains("hint: "),
        "{err}"
    );
    // An unknown channel lists the channels there are.
    let out = modalkit_in(
        &["modes", &file, "--input", "chan1", "--output", "acc9"],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("chan2"), "{err}");
    assert!(!err.contains("panicked"));
    // Inverted range.
    let out = modalkit_in(
        &[
            "modes", &file, "--input", "chan1", "--output", "chan2", "--fmin", "300", "--fmax",
            "100",
        ],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(2));
    // A baseline that is not a modes result.
    std::fs::write(dir.path().join("bad.json"), "{\"x\": 1}").unwrap();
    let out = modalkit_in(
        &[
            "modes",
            &file,
            "--input",
            "chan1",
            "--output",
            "chan2",
            "--compare",
            "bad.json",
        ],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("modes"));
}

#[test]
fn detection_limits_are_reported_not_silent() {
    let modes = vec![
        (12.0, 0.02, vec![0.3, 0.6, 0.8]),
        (31.0, 0.015, vec![0.7, 0.3, -0.6]),
        (47.0, 0.01, vec![0.6, -0.7, 0.3]),
    ];
    let f = grid(0.02, 3000);
    let outputs: Vec<ModalFrf> = (0..3)
        .map(|o| {
            ModalFrf::new(
                format!("x{o}"),
                FrfForm::Receptance,
                modal_receptance(&f, &modes, 0, o),
            )
        })
        .collect();
    // --max-modes 2: the two most prominent stay, the third is listed with its reason.
    let cfg = PickConfig {
        max_modes: Some(2),
        ..PickConfig::default()
    };
    let res = modal::pick_modes(&f, &outputs, &cfg).unwrap();
    assert_eq!(res.modes.len(), 2);
    assert_eq!(res.rejected.len(), 1);
    assert!(res.warnings.iter().any(|w| w.code == "max-modes-reached"));
    // A minimum separation wider than the mode spacing drops the weaker peak, with a warning.
    let cfg = PickConfig {
        min_separation_hz: Some(25.0),
        ..PickConfig::default()
    };
    let res = modal::pick_modes(&f, &outputs, &cfg).unwrap();
    assert!(res.modes.len() < 3);
    assert!(res.warnings.iter().any(|w| w.code == "peak-dropped-close"));
    // Low coherence at a peak rejects it.
    let low: Vec<ModalFrf> = outputs
        .iter()
        .map(|o| {
            let g = f
                .iter()
                .map(|&x| if (x - 31.0).abs() < 1.0 { 0.3 } else { 0.99 })
                .collect();
            o.clone().with_coherence(g)
        })
        .collect();
    let res = modal::pick_modes(&f, &low, &PickConfig::default()).unwrap();
    assert_eq!(res.modes.len(), 2);
    assert!(res.rejected.iter().any(|r| r.reason.contains("coherence")));
    // The frequency range limits the search.
    let cfg = PickConfig {
        fmin_hz: Some(20.0),
        fmax_hz: Some(40.0),
        ..PickConfig::default()
    };
    let res = modal::pick_modes(&f, &outputs, &cfg).unwrap();
    assert_eq!(res.modes.len(), 1);
    assert!((res.modes[0].frequency_hz - 31.0).abs() < 0.01);
    // Bad input is an error, not a panic.
    let short = [ModalFrf::new(
        "x",
        FrfForm::Receptance,
        vec![Complex64::new(1.0, 0.0); 2],
    )];
    assert!(modal::pick_modes(&f, &short, &PickConfig::default()).is_err());
    assert!(modal::pick_modes(&f, &[], &PickConfig::default()).is_err());
}
