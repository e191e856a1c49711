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

/// The FRF command on a recording in memory (the bindings' entry point) gives what it gives
/// on the file: the same FRFs, settings and warnings. The example record's structure has its
/// modes at 19.23, 43.30 and 61.24 Hz (data/README): each output's peak lies on one of them.
#[test]
fn frf_in_memory_equals_frf_on_the_file() {
    use modalkit::commands::frf::{FrfParams, FrfRequest, analyse, run};
    use modalkit::frf::OutputSelection;
    let path = common::root().join("data/hammer_3dof.csv");
    let params = FrfParams::new("force", OutputSelection::All);
    let from_file = run(&FrfRequest {
        paths: vec![path.clone()],
        read: Default::default(),
        params: params.clone(),
        hash: true,
    })
    .unwrap();
    let (rec, reader_warnings) =
        modalkit::io::drain(modalkit::io::open(&path, &Default::default()).unwrap()).unwrap();
    let in_memory = analyse(&[rec], &[reader_warnings], &params).unwrap();
    assert_eq!(in_memory.result, from_file.result);
    assert_eq!(in_memory.settings, from_file.settings);
    assert_eq!(in_memory.warnings, from_file.warnings);
    assert!(in_memory.inputs.is_empty());
    assert_eq!(from_file.inputs[0].sha256.len(), 64);
    let df = from_file.result.df_hz();
    for p in from_file.peaks() {
        assert!(
            [19.233, 43.297, 61.240]
                .iter()
                .any(|f| (p.frequency_hz - f).abs() <= df),
            "{p:?}"
        );
    }
    // The document is the serialization of the output: written or as a value, the same
    // fields (the numbers may differ in the last bit once read back from text).
    let mut text = Vec::new();
    from_file.write_json(&mut text).unwrap();
    let written: Value = serde_json::from_slice(&text).unwrap();
    let value = from_file.to_json().unwrap();
    let keys = |v: &Value| v.as_object().unwrap().keys().cloned().collect::<Vec<_>>();
    assert_eq!(keys(&written), keys(&value));
    for k in ["settings", "warnings", "hits", "input"] {
        assert_eq!(written[k], value[k], "{k}");
    }
    assert_eq!(written["settings"]["output"], "all");
    assert_eq!(written["input"]["path"], path.display().to_string());
}

/// The FRF command's refusals name the setting as the request does (the CLI shows flags).
#[test]
fn frf_refusals_name_the_setting() {
    use modalkit::commands::CommandError;
    use modalkit::commands::frf::{FrfParams, FrfWindow, analyse};
    use modalkit::frf::OutputSelection;
    let path = common::root().join("data/hammer_3dof.csv");
    let (rec, _) =
        modalkit::io::drain(modalkit::io::open(&path, &Default::default()).unwrap()).unwrap();
    let recs = [rec];
    let base = FrfParams::new("force", OutputSelection::channels(["acc1"]));
    let setting_of = |p: &FrfParams| match analyse(&recs, &[], p) {
        Err(CommandError::Setting { setting, .. }) => setting,
        other => panic!("{:?}", other.map(|o| o.settings)),
    };
    let mut p = base.clone();
    p.nperseg = Some(1024);
    p.window = Some(FrfWindow::ForceExponential);
    assert_eq!(setting_of(&p), "window");
    let mut p = base.clone();
    p.exponential = Some(0.1);
    assert_eq!(setting_of(&p), "exponential");
    let mut p = base.clone();
    p.trigger = 0.0;
    assert_eq!(setting_of(&p), "trigger");
    let mut p = base;
    p.input = "forc".into();
    let err = analyse(&recs, &[], &p).unwrap_err();
    assert!(err.to_string().contains("unknown channel 'forc'"), "{err}");
    assert!(err.hint().unwrap().contains("numbers count from 1"));
}

/// `modes` in memory: on the recording (the FRF step inside) and on the FRF command's result,
/// the same modes as on the file, and they are the example structure's (data/README.md:
/// 19.2321, 43.2973 and 61.2398 Hz, zeta 0.020, 0.015, 0.010).
#[test]
fn modes_in_memory_equal_modes_on_the_file_and_the_truth() {
    use modalkit::commands::frf::{FrfParams, analyse as frf_analyse};
    use modalkit::commands::modes::{
        ModesFound, ModesMethod, ModesParams, ModesRequest, analyse, analyse_frfs, run,
    };
    use modalkit::frf::OutputSelection;
    let path = common::root().join("data/hammer_3dof.csv");
    let params = ModesParams {
        input: Some("force".into()),
        outputs: Some(OutputSelection::All),
        ..Default::default()
    };
    let from_file = run(&ModesRequest {
        paths: vec![path.clone()],
        read: Default::default(),
        params: params.clone(),
        compare: None,
        hash: false,
    })
    .unwrap();
    let (rec, w) =
        modalkit::io::drain(modalkit::io::open(&path, &Default::default()).unwrap()).unwrap();
    let in_memory = analyse(std::slice::from_ref(&rec), &[w], &params).unwrap();
    assert_eq!(in_memory.to_json().unwrap(), from_file.to_json().unwrap());
    let ModesFound::Peak { result, .. } = &in_memory.found else {
        panic!("peak picking")
    };
    let truth = [(19.2321, 0.020), (43.2973, 0.015), (61.2398, 0.010)];
    assert_eq!(result.modes.len(), 3);
    for (m, (f, z)) in result.modes.iter().zip(truth) {
        assert!(
            (m.frequency_hz - f).abs() < 0.005 * f,
            "{} vs {f}",
            m.frequency_hz
        );
        let zeta = m.zeta.unwrap();
        assert!((zeta - z).abs() < 0.1 * z, "{zeta} vs {z}");
    }
    // From the FRF command's result: LSCF finds the same three modes.
    let frf = frf_analyse(&[rec], &[], &FrfParams::new("force", OutputSelection::All)).unwrap();
    let lscf = ModesParams {
        method: ModesMethod::Lscf,
        ..Default::default()
    };
    let out = analyse_frfs(&[("hammer".into(), frf.result)], &lscf).unwrap();
    let ModesFound::Lscf { result, .. } = &out.found else {
        panic!("lscf")
    };
    assert_eq!(result.modes.len(), 3);
    for (m, (f, z)) in result.modes.iter().zip(truth) {
        assert!(
            (m.frequency_hz - f).abs() < 0.001 * f,
            "{} vs {f}",
            m.frequency_hz
        );
        assert!((m.zeta - z).abs() < 0.05 * z, "{} vs {z}", m.zeta);
    }
    assert_eq!(out.to_json().unwrap()["settings"]["method"], "lscf");
}

/// `modes --json` and report.json's `modes` section: the report's modes step is the modes
/// command's code (`commands::modes::analyse_estimated`), so every mode has the same
/// frequency, damping estimates and shape, to the last bit. The example hammer test
/// (data/README: modes at 19.233, 43.297 and 61.240 Hz) and the real analyser record (the
/// report finds 'chan1' to be the force channel).
#[test]
fn modes_and_report_give_the_same_modes() {
    for (record, input, output) in [
        ("data/hammer_3dof.csv", "force", "all"),
        (
            "tests/data/real/vtb_analyzer_impact/case1_time.csv",
            "chan1",
            "chan2",
        ),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let out_dir = dir.path().join("r");
        let modes = json_of(&[
            "modes", record, "--input", input, "--output", output, "--json", "--quiet",
        ]);
        let report = json_of(&[
            "report",
            record,
            "-o",
            out_dir.to_str().unwrap(),
            "--json",
            "--quiet",
        ]);
        let section = &report["modes"];
        assert_eq!(section["section_status"], "done", "{record}: {section}");
        let (a, b) = (
            modes["modes"].as_array().unwrap(),
            section["modes"].as_array().unwrap(),
        );
        assert!(!a.is_empty());
        assert_eq!(a.len(), b.len(), "{record}: mode count");
        for (m, r) in a.iter().zip(b) {
            for key in [
                "frequency_hz",
                "zeta",
                "zeta_half_power",
                "zeta_fit",
                "zeta_method",
                "method",
                "magnitude",
                "coherence",
                "shape",
                "peak_frequency_hz",
                "prominence_db",
            ] {
                assert_eq!(m[key], r[key], "{record}: {key}");
            }
            assert_eq!(m["half_power"]["zeta"], r["half_power"]["zeta"], "{record}");
        }
        for key in ["mac", "candidates", "mains", "outputs"] {
            assert_eq!(modes[key], section[key], "{record}: {key}");
        }
    }
}

/// The report on a recording in memory (`ReportInput::Recording`) gives what it gives on the
/// file, apart from the provenance: the free decay's damping (data/README: f_n 12.5 Hz, zeta
/// 0.012) and its PSD section are equal, and the in-memory input has no sha256.
#[test]
fn report_in_memory_equals_report_on_the_file() {
    use modalkit::commands::report::{ReportInput, ReportRequest, run};
    let path = common::root().join("data/decay_sdof.csv");
    let request = |input: ReportInput| ReportRequest {
        inputs: vec![input],
        read: Default::default(),
        settings: modalkit::report::Settings::new(),
    };
    let from_file = run(&request(ReportInput::File(path.clone())), &mut |_| {}).unwrap();
    let (recording, _) = modalkit::io::read(&path, &Default::default()).unwrap();
    let in_memory = run(
        &request(ReportInput::Recording {
            name: "decay".into(),
            recording,
        }),
        &mut |_| {},
    )
    .unwrap();
    let (a, b) = (from_file.to_json().unwrap(), in_memory.to_json().unwrap());
    assert_eq!(a["recordings"][0]["damping"], b["recordings"][0]["damping"]);
    assert_eq!(a["recordings"][0]["psd"], b["recordings"][0]["psd"]);
    let d = &a["recordings"][0]["damping"];
    assert!(
        (d["natural_frequency_hz"].as_f64().unwrap() - 12.5).abs() < 1e-3,
        "{d}"
    );
    assert!((d["zeta"].as_f64().unwrap() - 0.012).abs() < 1e-5, "{d}");
    assert_eq!(in_memory.inputs()[0].path, "decay");
    assert!(in_memory.inputs()[0].sha256.is_empty());
    assert_eq!(from_file.inputs()[0].sha256.len(), 64);
}
