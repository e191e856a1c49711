//! `modalkit campaign`: synthesized campaigns on spring-mass chains with known modes (roving
//! hammer, roving response, two-shaker MIMO), the example campaign with its planted faults, bad
//! test descriptions, the folder's files read back, and the page in a browser.

mod common;

use std::path::Path;

use modalkit::model::spring_mass_chain;
use modalkit::model::synth::{
    Acquisition, HammerTest, ResponseKind, RovingHammerTest, SignalSpec, forced_response, hammer,
    roving_hammer, white_noise,
};
use modalkit::model::{FrfForm, Mdof, ShapeNormalization};
use modalkit::{Channel, Recording, Source};
use serde_json::Value;

use common::{mac, modalkit_in, root, run_campaign, write_csv};

const MASSES: [f64; 5] = [1.2, 1.0, 1.0, 0.8, 0.6];
const SPRINGS: [f64; 5] = [6.0e4, 5.0e4, 4.0e4, 3.0e4, 2.0e4];
const ZETAS: [f64; 5] = [0.04, 0.03, 0.03, 0.025, 0.025];

fn chain() -> Mdof {
    spring_mass_chain(&MASSES, &SPRINGS, None)
        .unwrap()
        .with_modal_damping(&ZETAS)
        .unwrap()
}

/// Hammer tests with realistic acquisition: 8 ms pulses (a soft tip, exciting to about
/// 120 Hz, below the 256 Hz Nyquist frequency), force noise 0.02 N, response noise
/// 0.01 m/s^2, 16-bit quantization, peak forces varying by 20 %.
fn hammer_base(response_dofs: Vec<usize>) -> HammerTest {
    HammerTest {
        fs: 512.0,
        response_dofs,
        hits: 3,
        peak_force_n: 80.0,
        pulse_duration_s: 0.008,
        force: Acquisition {
            noise_rms: 0.02,
            range: None,
            quantization_bits: Some(16),
        },
        response: Acquisition {
            noise_rms: 0.01,
            range: None,
            quantization_bits: Some(16),
        },
        seed: 77,
        ..HammerTest::default()
    }
}

const GEOMETRY: &str = "[geometry]\nnodes = [[6, 0.0, 0.0, 0.0], [1, 0.2, 0.0, 0.0], \
    [2, 0.4, 0.0, 0.0], [3, 0.6, 0.0, 0.0], [4, 0.8, 0.0, 0.0], [5, 1.0, 0.0, 0.0]]\n\
    lines = [[6, 1, 2, 3, 4, 5]]\n\n";

/// Writes a roving-hammer campaign (accelerometers on nodes 5 and 3) into `dir`.
fn roving_hammer_files(dir: &Path) {
    let test = RovingHammerTest {
        points: (0..5).collect(),
        base: hammer_base(vec![4, 2]),
    };
    for (i, s) in roving_hammer(&chain(), &test).unwrap().iter().enumerate() {
        write_csv(&s.recording, &dir.join(format!("p{}.csv", i + 1)));
    }
}

fn roving_hammer_toml(responses: &str) -> String {
    // One frame for every file (without it the first file's measured frame is used, which
    // may be longer than another file's hit spacing).
    let mut t = format!("[test]\nname = \"chain\"\n\n[frf]\nframe = 2.0\n\n{GEOMETRY}");
    for p in 1..=5 {
        t.push_str(&format!(
            "[[measurement]]\nfile = \"p{p}.csv\"\n\
             reference = {{ channel = \"force\", node = {p}, direction = \"+Z\" }}\n\
             responses = [{responses}]\n\n"
        ));
    }
    t
}

/// The model's modes: frequency, max-normalized shape over nodes 1..5, modal mass for it.
fn truth() -> Vec<(f64, Vec<f64>, f64)> {
    let modes = chain().modes().unwrap();
    (0..5)
        .map(|r| {
            let p = modes.shape(r, ShapeNormalization::Mass);
            let pmax = p.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            (
                modes.natural_frequency_hz[r],
                modes.shape(r, ShapeNormalization::MaxAbs),
                1.0 / (pmax * pmax),
            )
        })
        .collect()
}

/// Shape values of a mode at nodes 1..5 (+Z).
fn shape_at_nodes(mode: &Value) -> Vec<f64> {
    (1..=5)
        .map(|n| {
            mode["shape"]
                .as_array()
                .unwrap()
                .iter()
                .find(|s| s["node"] == n && s["direction"] == "+Z")
                .unwrap_or_else(|| panic!("no value at node {n}"))["value"]
                .as_f64()
                .unwrap()
        })
        .collect()
}

fn assert_modes_match(doc: &Value, modal_mass_tolerance: Option<f64>) {
    let modes = doc["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 5, "{modes:#?}");
    for (m, (f, shape, mass)) in modes.iter().zip(truth()) {
        let fm = m["frequency_hz"].as_f64().unwrap();
        assert!((fm / f - 1.0).abs() < 0.005, "{fm} Hz against {f} Hz");
        let v = shape_at_nodes(m);
        assert!(v.iter().fold(0.0f64, |a, x| a.max(x.abs())) == 1.0);
        let mac = mac(&v, &shape);
        assert!(mac > 0.99, "MAC {mac} at {f} Hz");
        if let Some(tol) = modal_mass_tolerance {
            let mm = m["modal_mass_kg"].as_f64().expect("a modal mass");
            assert!(
                (mm / mass - 1.0).abs() < tol,
                "{mm} kg against {mass} kg at {f} Hz"
            );
        }
    }
}

/// Roving hammer over 5 points, 3 hits each, the accelerometer at node 5 (a driving point at
/// point 5): modes within 0.5 % of the model, MAC > 0.99, modal mass within 5 %.
#[test]
fn roving_hammer_gives_the_models_modes_and_modal_masses() {
    let dir = tempfile::tempdir().unwrap();
    roving_hammer_files(dir.path());
    let doc = run_campaign(
        dir.path(),
        &roving_hammer_toml("{ channel = \"acc5\", node = 5, direction = \"+Z\" }"),
        "out",
    );
    assert_eq!(doc["command"], "campaign");
    // The default band stops where the hits stop exciting: no bandwidth warning.
    assert!(
        !doc["checks"]
            .as_array()
            .unwrap()
            .iter()
            .any(|c| c["code"] == "hit-bandwidth")
    );
    // Clean points: no mode moves from one point to another.
    assert!(
        !doc["checks"]
            .as_array()
            .unwrap()
            .iter()
            .any(|c| c["code"] == "frequency-shift"),
        "{:#?}",
        doc["checks"]
    );
    assert_eq!(doc["fit"]["method"], "lscf");
    assert_eq!(doc["fit"]["rows_are"], "references");
    assert_eq!(doc["fit"]["driving_point"], "5+Z");
    assert_modes_match(&doc, Some(0.05));
    // The driving point passes its phase check; every check has the contract's fields.
    let checks = doc["checks"].as_array().unwrap();
    let dp = checks
        .iter()
        .find(|c| c["code"] == "driving-point")
        .unwrap();
    assert_eq!(dp["severity"], "info");
    assert_eq!(dp["node"], 5);
    assert_eq!(dp["measurement"], "p5.csv");
    for c in checks {
        for k in ["code", "severity", "message", "node", "measurement"] {
            assert!(c.get(k).is_some(), "{c} lacks {k}");
        }
    }
    // The folder holds everything, and modes.uff reads back to the same shapes and geometry.
    let out = dir.path().join("out");
    for f in [
        "report.html",
        "report.json",
        "report.md",
        "frf.uff",
        "modes.uff",
        "mode01_shape.svg",
        "mode05_shape.svg",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let bytes = std::fs::read(out.join("modes.uff")).unwrap();
    let uff = modalkit::io::uff::parse(&bytes, "modes.uff", &Default::default()).unwrap();
    let g = uff.geometry();
    assert_eq!(g.nodes.len(), 6);
    assert_eq!(g.lines.len(), 1);
    let shapes: Vec<_> = uff
        .datasets
        .iter()
        .filter_map(|d| match &d.data {
            modalkit::io::uff::DatasetData::NodalData(n) => Some(n),
            _ => None,
        })
        .collect();
    assert_eq!(shapes.len(), 5);
    let m1 = &doc["modes"][0];
    assert!((shapes[0].frequency_hz() / m1["frequency_hz"].as_f64().unwrap() - 1.0).abs() < 1e-4);
    let frf = std::fs::read(out.join("frf.uff")).unwrap();
    let frf = modalkit::io::uff::parse(&frf, "frf.uff", &Default::default()).unwrap();
    assert_eq!(frf.functions().count(), 5);
}

/// Two accelerometers (nodes 3 and 5): two fixed references for the fit, and H(3, 5) against
/// H(5, 3) is reciprocal within noise.
#[test]
fn two_fixed_sensors_are_reciprocal_and_give_the_same_modes() {
    let dir = tempfile::tempdir().unwrap();
    roving_hammer_files(dir.path());
    let doc = run_campaign(
        dir.path(),
        &roving_hammer_toml(
            "{ channel = \"acc5\", node = 5, direction = \"+Z\" }, \
             { channel = \"acc3\", node = 3, direction = \"+Z\" }",
        ),
        "out",
    );
    assert_eq!(doc["fit"]["columns"].as_array().unwrap().len(), 2);
    assert_modes_match(&doc, None);
    let rec = doc["checks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["code"] == "reciprocity")
        .expect("a reciprocity check");
    assert_eq!(rec["severity"], "info", "{rec}");
}

/// Roving response: the hammer fixed at node 5, accelerometers on every node in one record.
/// Same modes and shapes as the roving-hammer test (reciprocity).
#[test]
fn roving_response_gives_the_same_modes_as_roving_hammer() {
    let dir = tempfile::tempdir().unwrap();
    let mut t = hammer_base(vec![0, 1, 2, 3, 4]);
    t.excitation_dof = 4;
    let s = hammer(&chain(), &t).unwrap();
    write_csv(&s.recording, &dir.path().join("all.csv"));
    let responses: Vec<String> = (1..=5)
        .map(|n| format!("{{ channel = \"acc{n}\", node = {n}, direction = \"+Z\" }}"))
        .collect();
    let toml = format!(
        "{GEOMETRY}[[measurement]]\nfile = \"all.csv\"\n\
         reference = {{ channel = \"force\", node = 5, direction = \"+Z\" }}\n\
         responses = [{}]\n",
        responses.join(", ")
    );
    let doc = run_campaign(dir.path(), &toml, "out");
    assert_eq!(doc["fit"]["rows_are"], "responses");
    assert_modes_match(&doc, Some(0.05));
}

/// White noise, N(0, sigma^2), from the crate's generator.
fn noise(seed: u64, n: usize, sigma: f64) -> Vec<f64> {
    let mut spec = SignalSpec::new(512.0, n as f64 / 512.0);
    spec.seed = seed;
    let mut x = white_noise(&spec, sigma).unwrap().recording.channels[0]
        .samples
        .clone();
    x.resize(n, 0.0);
    x
}

fn chain4() -> Mdof {
    spring_mass_chain(&[1.0, 1.5, 1.0, 0.8], &[4.0e4, 3.0e4, 3.0e4, 2.0e4], None)
        .unwrap()
        .with_modal_damping(&[0.03])
        .unwrap()
}

/// Two shakers (DOFs 1 and 3) driven by independent random signals on a 4-DOF chain: the
/// responses are the superposition of each input's forced response.
fn mimo_record(correlated: bool) -> Recording {
    let sys = chain4();
    let fs = 512.0;
    let n = 512 * 120;
    let f1 = noise(11, n, 10.0);
    let f2 = if correlated {
        f1.iter().map(|v| 0.5 * v).collect()
    } else {
        noise(12, n, 10.0)
    };
    let outs = [0, 1, 2, 3];
    let a = forced_response(&sys, 0, &f1, fs, &outs, ResponseKind::Acceleration).unwrap();
    let b = forced_response(&sys, 2, &f2, fs, &outs, ResponseKind::Acceleration).unwrap();
    let mut channels = vec![
        Channel::new("shaker1", "N", f1),
        Channel::new("shaker2", "N", f2),
    ];
    for (k, (x, y)) in a.iter().zip(&b).enumerate() {
        let e = noise(20 + k as u64, n, 0.01);
        channels.push(Channel::new(
            format!("acc{}", k + 1),
            "m/s^2",
            x.iter()
                .zip(y)
                .zip(e)
                .map(|((u, v), w)| u + v + w)
                .collect(),
        ));
    }
    Recording::new(fs, channels, Source::default()).unwrap()
}

/// MIMO H1 of the library against the model's analytic accelerance matrix: on the lines of
/// 5..120 Hz where |H| is within 20 dB of its peak, 95 % within 10 % and the median within 3 % (the bias left is the Hann window's leakage
/// at the peaks and the simulation's sampling).
#[test]
fn mimo_h1_equals_the_analytic_frf_matrix() {
    let rec = mimo_record(false);
    let ch = |i: usize| rec.channels[i].samples.as_slice();
    let r = modalkit::frf::mimo::estimate_mimo(
        &[ch(0), ch(1)],
        &[ch(2), ch(3), ch(4), ch(5)],
        rec.sample_rate_hz,
        // df = 0.125 Hz, several lines per half-power band: little Hann leakage at the peaks.
        &modalkit::frf::mimo::MimoConfig::new(4096),
    )
    .unwrap();
    assert!(r.warnings.is_empty());
    let sys = chain4();
    for (o, outputs) in r.h.iter().enumerate() {
        for (j, input) in [0usize, 2].iter().enumerate() {
            let lines: Vec<(usize, num_complex::Complex64)> = r
                .frequency_hz
                .iter()
                .enumerate()
                .filter(|(_, f)| (5.0..=120.0).contains(*f))
                .map(|(k, &f)| {
                    let w = 2.0 * std::f64::consts::PI * f;
                    (k, sys.frf(w, o, *input, FrfForm::Accelerance).unwrap())
                })
                .collect();
            // Relative to the FRF's level around its modes (lines within 20 dB of its peak),
            // so an antiresonance's near-zero does not dominate.
            let peak = lines.iter().map(|(_, t)| t.norm()).fold(0.0, f64::max);
            let mut errs: Vec<f64> = lines
                .iter()
                .filter(|(_, t)| t.norm() >= 0.1 * peak)
                .map(|&(k, t)| (outputs[j][k] - t).norm() / t.norm())
                .collect();
            errs.sort_by(f64::total_cmp);
            let median = errs[errs.len() / 2];
            let p95 = errs[errs.len() * 95 / 100];
            eprintln!(
                "H{}{}: median {median:.4}, p95 {p95:.4} over {} lines",
                o + 1,
                j + 1,
                errs.len()
            );
            assert!(
                median < 0.03 && p95 < 0.1,
                "H{}{}: median {median}, p95 {p95}",
                o + 1,
                j + 1
            );
        }
    }
    assert!(r.multiple_coherence[0][400] > 0.95);
}

fn mimo_toml() -> String {
    "[frf]\nnperseg = 1024\n\n[[measurement]]\nfile = \"mimo.csv\"\n\
     references = [{ channel = \"shaker1\", node = 1, direction = \"+Z\" }, \
     { channel = \"shaker2\", node = 3, direction = \"+Z\" }]\n\
     responses = [{ channel = \"acc1\", node = 1, direction = \"+Z\" }, \
     { channel = \"acc2\", node = 2, direction = \"+Z\" }, \
     { channel = \"acc3\", node = 3, direction = \"+Z\" }, \
     { channel = \"acc4\", node = 4, direction = \"+Z\" }]\n"
        .to_string()
}

/// The two-shaker test through the command: the model's four modes; fully correlated drives
/// give the `mimo-correlated-inputs` warning.
#[test]
fn mimo_campaign_finds_the_modes_and_warns_on_correlated_inputs() {
    let dir = tempfile::tempdir().unwrap();
    write_csv(&mimo_record(false), &dir.path().join("mimo.csv"));
    let doc = run_campaign(dir.path(), &mimo_toml(), "out");
    let modes = chain4().modes().unwrap();
    let found = doc["modes"].as_array().unwrap();
    assert_eq!(found.len(), 4, "{found:#?}");
    for (m, f) in found.iter().zip(&modes.natural_frequency_hz) {
        assert!((m["frequency_hz"].as_f64().unwrap() / f - 1.0).abs() < 0.005);
    }
    assert!(found[0]["modal_mass_kg"].is_number());
    assert!(
        !doc["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w["code"] == "mimo-correlated-inputs")
    );
    write_csv(&mimo_record(true), &dir.path().join("mimo.csv"));
    let doc = run_campaign(dir.path(), &mimo_toml(), "out2");
    assert!(
        doc["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w["code"] == "mimo-correlated-inputs"),
        "{}",
        doc["warnings"]
    );
}

/// The committed example (data/campaign, examples/make_campaign.rs): a roving-hammer test of a
/// free-free beam. truth.json holds the beam model's own modes (`model::beam`, its eigen-
/// solution): the four bending modes in the fitted band within 0.2 % in frequency, MAC > 0.99 at
/// the 11 nodes, modal masses within 5 % (the driving point at node 1 is measured). The double
/// hit on point 6 is rejected; the upside-down acc11 is found (named by node, file and channel),
/// its FRFs left out, and the pair H(1, 11) / H(11, 1) is not reciprocal, with its figure.
#[test]
fn example_campaign_finds_its_planted_faults() {
    let work = tempfile::tempdir().unwrap();
    let toml = root().join("data/campaign/test.toml");
    let o = modalkit_in(
        &["report", toml.to_str().unwrap(), "-o", "rep", "--json"],
        work.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: Value = serde_json::from_slice(&o.stdout).unwrap();
    let truth: Value =
        serde_json::from_slice(&std::fs::read(root().join("data/campaign/truth.json")).unwrap())
            .unwrap();
    let true_modes = truth["modes"].as_array().unwrap();
    assert_eq!(true_modes.len(), 4);
    let modes = doc["modes"].as_array().unwrap();
    assert_eq!(modes.len(), true_modes.len(), "{modes:#?}");
    for (m, t) in modes.iter().zip(true_modes) {
        let (f, ft) = (
            m["frequency_hz"].as_f64().unwrap(),
            t["frequency_hz"].as_f64().unwrap(),
        );
        assert!((f / ft - 1.0).abs() < 0.002, "{f} against {ft}");
        let shape: Vec<f64> = t["shape_at_nodes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert_eq!(shape.len(), 11);
        let got: Vec<f64> = (1..=11)
            .map(|n| {
                m["shape"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .find(|s| s["node"] == n && s["direction"] == "+Z")
                    .unwrap_or_else(|| panic!("no value at node {n}"))["value"]
                    .as_f64()
                    .unwrap()
            })
            .collect();
        let mac = mac(&got, &shape);
        assert!(mac > 0.99, "MAC {mac} at {ft} Hz");
        let (mm, mt) = (
            m["modal_mass_kg"].as_f64().expect("a modal mass"),
            t["modal_mass_kg"].as_f64().unwrap(),
        );
        assert!((mm / mt - 1.0).abs() < 0.05, "{mm} kg against {mt} kg");
    }
    let checks = doc["checks"].as_array().unwrap();
    let reversed = checks
        .iter()
        .find(|c| c["code"] == "driving-point-phase")
        .expect("the reversed sensor is found");
    assert_eq!(reversed["node"], 11);
    assert_eq!(reversed["measurement"], "point11.csv");
    assert!(reversed["message"].as_str().unwrap().contains("acc11"));
    assert!(checks.iter().any(|c| c["code"] == "left-out"));
    let rejected = checks
        .iter()
        .find(|c| c["code"] == "hits-rejected")
        .expect("the double hit is rejected");
    assert_eq!(rejected["measurement"], "point06.csv");
    assert!(rejected["message"].as_str().unwrap().contains("double-hit"));
    assert_eq!(
        checks
            .iter()
            .filter(|c| c["code"] == "hits-rejected")
            .count(),
        1,
        "{checks:#?}"
    );
    let reciprocity: Vec<_> = checks
        .iter()
        .filter(|c| c["code"] == "reciprocity")
        .collect();
    assert_eq!(reciprocity.len(), 1, "{reciprocity:#?}");
    assert_eq!(reciprocity[0]["severity"], "warning");
    // Its figure: in the folder, listed in `files`, and on the page.
    let rep = work.path().join("rep");
    let svg = std::fs::read_to_string(rep.join("reciprocity01.svg")).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.contains("H(1+Z, 11+Z)") && svg.contains("H(11+Z, 1+Z)")
    );
    assert!(
        doc["files"]
            .as_array()
            .unwrap()
            .iter()
            .any(|f| f == "reciprocity01.svg")
    );
    let html = std::fs::read_to_string(rep.join("report.html")).unwrap();
    assert!(html.contains("id=\"reciprocity\"") && html.contains("reciprocity01.svg"));
}

/// The example campaign's modes.uff read back in pyuff (tests/golden/generate_campaign_uff.py,
/// run on the committed copy tests/data/campaign/modes.uff): modalkit reads the same file to
/// the same nodes, trace lines and shapes as pyuff did, and a fresh run of the campaign gives
/// report.json shapes and geometry equal to pyuff's (to the file's 6 digits, with room for
/// rounding-level changes of the fit: 1e-4 relative in frequency, 2e-3 in a shape value).
#[test]
fn campaign_uff_export_reads_back_in_pyuff() {
    let golden: Value = serde_json::from_slice(
        &std::fs::read(root().join("tests/golden/campaign_uff.json")).unwrap(),
    )
    .unwrap();
    let nums = |v: &Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let ints = |v: &Value| -> Vec<i64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_i64().unwrap())
            .collect()
    };
    let gn = &golden["nodes"];
    let (ids, x, y, z) = (
        ints(&gn["ids"]),
        nums(&gn["x"]),
        nums(&gn["y"]),
        nums(&gn["z"]),
    );
    let pyuff_modes = golden["modes"].as_array().unwrap();

    // 1. modalkit's reader on the committed file: what pyuff read.
    let bytes = std::fs::read(root().join("tests/data/campaign/modes.uff")).unwrap();
    let uff = modalkit::io::uff::parse(&bytes, "modes.uff", &Default::default()).unwrap();
    let g = uff.geometry();
    assert_eq!(g.nodes.iter().map(|n| n.id).collect::<Vec<_>>(), ids);
    for (k, n) in g.nodes.iter().enumerate() {
        assert_eq!(n.xyz, [x[k], y[k], z[k]], "node {}", n.id);
        assert_eq!((n.def_cs, n.disp_cs), (0, 0));
    }
    let lines: Vec<Vec<i64>> = golden["trace_lines"]
        .as_array()
        .unwrap()
        .iter()
        .map(&ints)
        .collect();
    assert_eq!(
        g.lines.iter().map(|l| l.nodes.clone()).collect::<Vec<_>>(),
        lines
    );
    let shapes: Vec<_> = uff
        .datasets
        .iter()
        .filter_map(|d| match &d.data {
            modalkit::io::uff::DatasetData::NodalData(n) => Some(n),
            _ => None,
        })
        .collect();
    assert_eq!(shapes.len(), pyuff_modes.len());
    for (n, p) in shapes.iter().zip(pyuff_modes) {
        assert_eq!(n.frequency_hz(), p["frequency_hz"].as_f64().unwrap());
        assert_eq!(n.zeta(), p["zeta"].as_f64().unwrap());
        assert_eq!(n.modal_mass(), p["modal_mass"].as_f64());
        assert_eq!(n.nodes, ints(&p["node_nums"]));
        let (r1, r2, r3) = (nums(&p["r1"]), nums(&p["r2"]), nums(&p["r3"]));
        for k in 0..n.nodes.len() {
            let v = &n.values[k * n.values_per_node..];
            assert_eq!([v[0].re, v[1].re, v[2].re], [r1[k], r2[k], r3[k]]);
        }
    }

    // 2. A fresh run: report.json's shapes and geometry are what pyuff read from the export.
    let work = tempfile::tempdir().unwrap();
    let toml = root().join("data/campaign/test.toml");
    let o = modalkit_in(
        &["campaign", toml.to_str().unwrap(), "-o", "out", "--json"],
        work.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: Value = serde_json::from_slice(&o.stdout).unwrap();
    let nodes = doc["geometry"]["nodes"].as_array().unwrap();
    assert_eq!(nodes.len(), ids.len());
    for (k, n) in nodes.iter().enumerate() {
        let n = nums(n);
        assert_eq!(n[0] as i64, ids[k]);
        for (a, b) in n[1..].iter().zip([x[k], y[k], z[k]]) {
            assert!((a - b).abs() < 1e-9, "node {}: {a} against {b}", ids[k]);
        }
    }
    let modes = doc["modes"].as_array().unwrap();
    assert_eq!(modes.len(), pyuff_modes.len());
    for (m, p) in modes.iter().zip(pyuff_modes) {
        let (f, fp) = (
            m["frequency_hz"].as_f64().unwrap(),
            p["frequency_hz"].as_f64().unwrap(),
        );
        assert!((f / fp - 1.0).abs() < 1e-4, "{f} against {fp}");
        let node_nums = ints(&p["node_nums"]);
        let (r1, r2, r3) = (nums(&p["r1"]), nums(&p["r2"]), nums(&p["r3"]));
        for s in m["shape"].as_array().unwrap() {
            let k = node_nums
                .iter()
                .position(|&id| id == s["node"].as_i64().unwrap())
                .expect("every shape node is in the export");
            let v = s["value"].as_f64().unwrap();
            let got = match s["direction"].as_str().unwrap() {
                "+X" => r1[k],
                "+Y" => r2[k],
                _ => r3[k],
            };
            assert!(
                (got - v).abs() < 2e-3,
                "node {}: pyuff {got} against {v}",
                s["node"]
            );
        }
    }
}

/// One valid one-hit-per-file measurement and a description around it.
fn bad_case(toml: &str, files: &[(&str, f64)]) -> (String, i32) {
    let dir = tempfile::tempdir().unwrap();
    for &(name, fs) in files {
        let mut t = hammer_base(vec![4]);
        t.fs = fs;
        t.hits = 1;
        let s = hammer(&chain(), &t).unwrap();
        write_csv(&s.recording, &dir.path().join(name));
    }
    std::fs::write(dir.path().join("t.toml"), toml).unwrap();
    let o = modalkit_in(&["campaign", "t.toml", "-o", "out"], dir.path());
    assert!(
        !dir.path().join("out").exists(),
        "nothing is written on an error"
    );
    (
        String::from_utf8_lossy(&o.stderr).to_string(),
        o.status.code().unwrap_or(-1),
    )
}

/// A description, its files (name, sample rate) and the text the error must hold.
type BadCase<'a> = (String, Vec<(&'a str, f64)>, &'a str);

const ONE: &str = "[geometry]\nnodes = [[1, 0.0, 0.0, 0.0], [5, 1.0, 0.0, 0.0]]\n\n";

#[test]
fn bad_descriptions_are_errors_naming_the_line_or_file() {
    let m = |file: &str, node: i64, dir: &str, chan: &str| {
        format!(
            "[[measurement]]\nfile = \"{file}\"\n\
             reference = {{ channel = \"force\", node = 1, direction = \"+Z\" }}\n\
             responses = [{{ channel = \"{chan}\", node = {node}, direction = \"{dir}\" }}]\n"
        )
    };
    let csys = |axes: &str, node5: &str| {
        format!(
            "[geometry]\ncsys = [{{ id = 1, axes = {axes} }}]\n\
             nodes = [[1, 0.0, 0.0, 0.0], {node5}]\n\n"
        )
    };
    let cases: Vec<BadCase> = vec![
        (
            format!(
                "{}{}",
                csys(
                    "[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.5, 1.0]]",
                    "[5, 1.0, 0.0, 0.0, 1]"
                ),
                m("a.csv", 5, "+Z", "acc5")
            ),
            vec![("a.csv", 512.0)],
            "line 2: [geometry] csys 1: the axes are not unit vectors at right angles",
        ),
        (
            format!(
                "{}{}",
                csys(
                    "[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]]",
                    "[5, 1.0, 0.0, 0.0, 1]"
                ),
                m("a.csv", 5, "+Z", "acc5")
            ),
            vec![("a.csv", 512.0)],
            "line 2: [geometry] csys 1: the axes are left-handed",
        ),
        (
            format!(
                "{}{}",
                csys(
                    "[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]",
                    "[5, 1.0, 0.0, 0.0, 2]"
                ),
                m("a.csv", 5, "+Z", "acc5")
            ),
            vec![("a.csv", 512.0)],
            "line 3: [geometry] node 5: csys 2 is not defined in [geometry] csys",
        ),
        (
            format!("{ONE}{}", m("a.csv", 9, "+Z", "acc5")),
            vec![("a.csv", 512.0)],
            "line 7: measurement 1 (a.csv): node 9 is not defined",
        ),
        (
            format!("{ONE}{}", m("a.csv", 5, "+W", "acc5")),
            vec![("a.csv", 512.0)],
            "line 7: measurement 1 (a.csv): direction '+W' is not one of +X -X +Y -Y +Z -Z",
        ),
        (
            format!(
                "{ONE}{}\n{}",
                m("a.csv", 5, "+Z", "acc5"),
                m("a.csv", 5, "+Z", "acc5")
            ),
            vec![("a.csv", 512.0)],
            "line 10: measurement 2: the file",
        ),
        (
            format!("{ONE}{}", m("a.csv", 5, "+Z", "acc9")),
            vec![("a.csv", 512.0)],
            "channel 'acc9' not found",
        ),
        (
            format!(
                "{ONE}{}\n{}",
                m("a.csv", 5, "+Z", "acc5"),
                m("b.csv", 5, "+Z", "acc5")
            ),
            vec![("a.csv", 512.0), ("b.csv", 1024.0)],
            "sampled at 1024 Hz, but the campaign's first file at 512 Hz",
        ),
        (
            format!(
                "{ONE}[[measurement]]\nfile = \"a.csv\"\nresponses = [{{ channel = \"acc5\", node = 5, direction = \"+Z\" }}]\n"
            ),
            vec![("a.csv", 512.0)],
            "line 5: measurement 1 (a.csv) has no reference",
        ),
        (
            format!("{ONE}[[measurement]\nfile = 3\n"),
            vec![],
            "t.toml, line 4:",
        ),
        (
            format!("{ONE}{}", m("missing*.csv", 5, "+Z", "acc5")),
            vec![],
            "no file matches 'missing*.csv'",
        ),
    ];
    for (toml, files, expected) in cases {
        let (stderr, code) = bad_case(&toml, &files);
        assert_eq!(code, 2, "{toml}\n{stderr}");
        assert!(stderr.starts_with("error: "), "{stderr}");
        assert!(
            stderr.contains(expected),
            "expected '{expected}' in:\n{stderr}"
        );
        assert!(stderr.contains("hint: "), "{stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}

/// The page in headless Chromium: the animated shape drawings and the AutoMAC are there.
#[test]
fn campaign_page_shows_the_animated_shapes_in_a_browser() {
    let chrome = ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .find_map(|n| {
            std::env::var_os("PATH").and_then(|p| {
                std::env::split_paths(&p)
                    .map(|d| d.join(n))
                    .find(|c| c.is_file())
            })
        });
    let Some(chrome) = chrome else {
        eprintln!("\n*** campaign browser test: NO CHROMIUM ON PATH: it did NOT run ***\n");
        assert!(
            std::env::var_os("CI").is_none(),
            "chromium is required in CI (CI=true) but is not installed"
        );
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    roving_hammer_files(dir.path());
    run_campaign(
        dir.path(),
        &roving_hammer_toml("{ channel = \"acc5\", node = 5, direction = \"+Z\" }"),
        "out",
    );
    let page = dir.path().join("out/report.html");
    let o = std::process::Command::new(chrome)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            &format!("--user-data-dir={}", dir.path().join("profile").display()),
            "--dump-dom",
            &format!("file://{}", page.display()),
        ])
        .output()
        .unwrap();
    let dom = String::from_utf8_lossy(&o.stdout);
    assert_eq!(dom.matches("class=\"mode-shape\"").count(), 5, "{dom}");
    assert!(dom.contains("<animate"));
    assert!(dom.contains("id=\"mac\""));
    assert!(dom.contains("class=\"undeformed\"") && dom.contains("class=\"deformed\""));
}

/// Rewrites every roving-hammer file in `dir` with `edit` applied to its recording.
fn edit_files(dir: &Path, edit: impl Fn(&mut Recording)) {
    let test = RovingHammerTest {
        points: (0..5).collect(),
        base: hammer_base(vec![4, 2]),
    };
    for (i, s) in roving_hammer(&chain(), &test)
        .unwrap()
        .into_iter()
        .enumerate()
    {
        let mut rec = s.recording;
        edit(&mut rec);
        write_csv(&rec, &dir.join(format!("p{}.csv", i + 1)));
    }
}

/// Force in mV from a 2.25 mV/N hammer, acc5 in V from a 10.2 mV/(m/s^2) accelerometer, node
/// coordinates in mm: the same modes and modal masses as the SI record, and the geometry in m.
#[test]
fn volt_records_with_sensors_and_mm_coordinates_give_the_same_modes() {
    let dir = tempfile::tempdir().unwrap();
    edit_files(dir.path(), |rec| {
        for ch in &mut rec.channels {
            let (scale, unit) = match ch.name.as_str() {
                "force" => (2.25, "mV"),
                "acc5" => (10.2e-3, "V"),
                _ => continue,
            };
            ch.samples.iter_mut().for_each(|v| *v *= scale);
            ch.unit = unit.into();
        }
    });
    let geometry_mm = GEOMETRY
        .replace("0.2, 0.0", "200.0, 0.0")
        .replace("0.4, 0.0", "400.0, 0.0")
        .replace("0.6, 0.0", "600.0, 0.0")
        .replace("0.8, 0.0", "800.0, 0.0")
        .replace("1.0, 0.0, 0.0]", "1000.0, 0.0, 0.0]");
    let mut t = format!(
        "[test]\nname = \"volts\"\n\n[units]\nlength = \"mm\"\n\n\
         [sensors.hammer]\nsensitivity = 2.25\nunit = \"N\"\n\n\
         [sensors.acc]\nsensitivity = 10.2\nunit = \"m/s^2\"\n\n\
         [frf]\nframe = 2.0\n\n{geometry_mm}"
    );
    for p in 1..=5 {
        t.push_str(&format!(
            "[[measurement]]\nfile = \"p{p}.csv\"\n\
             reference = {{ channel = \"force\", node = {p}, direction = \"+Z\", sensor = \"hammer\" }}\n\
             responses = [{{ channel = \"acc5\", node = 5, direction = \"+Z\", sensor = \"acc\" }}]\n\n"
        ));
    }
    let doc = run_campaign(dir.path(), &t, "out");
    assert_modes_match(&doc, Some(0.05));
    let geometry = doc["geometry"].to_string();
    assert!(
        geometry.contains("0.2") && !geometry.contains("200"),
        "coordinates not in m: {geometry}"
    );
    // No unit was assumed: every channel had one.
    assert!(
        !doc["checks"]
            .as_array()
            .unwrap()
            .iter()
            .any(|c| c["code"] == "unit-assumed")
    );
}

/// A channel written without a unit is taken as SI, and the campaign says so.
#[test]
fn a_channel_without_a_unit_is_taken_as_si_and_said() {
    let dir = tempfile::tempdir().unwrap();
    edit_files(dir.path(), |rec| {
        for ch in rec.channels.iter_mut().filter(|c| c.name == "acc5") {
            ch.unit = String::new();
        }
    });
    let doc = run_campaign(
        dir.path(),
        &roving_hammer_toml("{ channel = \"acc5\", node = 5, direction = \"+Z\" }"),
        "out",
    );
    assert_modes_match(&doc, Some(0.05));
    let assumed: Vec<&Value> = doc["checks"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["code"] == "unit-assumed")
        .collect();
    assert_eq!(assumed.len(), 5, "{assumed:#?}");
    assert_eq!(assumed[0]["severity"], "warning");
    assert!(assumed[0]["message"].as_str().unwrap().contains("m/s^2"));
}

/// One hit per file, a glob per point: three files per point give three averages.
#[test]
fn a_glob_of_one_hit_files_is_one_measurement_with_one_average_per_file() {
    let dir = tempfile::tempdir().unwrap();
    for p in 0..5 {
        for k in 0..3 {
            let mut t = hammer_base(vec![4]);
            t.excitation_dof = p;
            t.hits = 1;
            t.seed = 100 + 10 * p as u64 + k;
            let s = hammer(&chain(), &t).unwrap();
            write_csv(
                &s.recording,
                &dir.path().join(format!("p{}_{k}.csv", p + 1)),
            );
        }
    }
    let mut t = format!("[test]\nname = \"glob\"\n\n[frf]\nframe = 2.0\n\n{GEOMETRY}");
    for p in 1..=5 {
        t.push_str(&format!(
            "[[measurement]]\nfile = \"p{p}_*.csv\"\n\
             reference = {{ channel = \"force\", node = {p}, direction = \"+Z\" }}\n\
             responses = [{{ channel = \"acc5\", node = 5, direction = \"+Z\" }}]\n\n"
        ));
    }
    let doc = run_campaign(dir.path(), &t, "out");
    assert_modes_match(&doc, Some(0.05));
    for row in doc["frf_matrix"].as_array().unwrap() {
        assert_eq!(row["averages"], 3, "{row}");
    }
    // Every matched file is an input with its sha256 (the TOML first).
    assert_eq!(doc["input"].as_array().unwrap().len(), 1 + 15);
}

/// Point 5 measured again from another file: the later one is named and left out; a point
/// whose response is only noise has low coherence and is left out too, never averaged in.
#[test]
fn measured_twice_and_low_coherence_are_named_and_left_out() {
    let dir = tempfile::tempdir().unwrap();
    edit_files(dir.path(), |_| {});
    std::fs::copy(dir.path().join("p5.csv"), dir.path().join("p5_again.csv")).unwrap();
    // p3: the accelerometer cable picked up noise only (the sensor came loose).
    let mut rec = modalkit::io::read(&dir.path().join("p3.csv"), &Default::default())
        .unwrap()
        .0;
    let n = rec.channels[0].samples.len();
    let noise = noise(99, n, 1.0);
    for ch in rec.channels.iter_mut().filter(|c| c.name == "acc5") {
        ch.samples = noise.clone();
    }
    write_csv(&rec, &dir.path().join("p3.csv"));
    let mut t = roving_hammer_toml("{ channel = \"acc5\", node = 5, direction = \"+Z\" }");
    t.push_str(
        "[[measurement]]\nfile = \"p5_again.csv\"\n\
         reference = { channel = \"force\", node = 5, direction = \"+Z\" }\n\
         responses = [{ channel = \"acc5\", node = 5, direction = \"+Z\" }]\n",
    );
    let doc = run_campaign(dir.path(), &t, "out");
    let checks = doc["checks"].as_array().unwrap();
    let twice = checks
        .iter()
        .find(|c| c["code"] == "measured-twice")
        .expect("measured-twice");
    assert_eq!(twice["measurement"], "p5_again.csv");
    let low = checks
        .iter()
        .find(|c| c["code"] == "low-coherence")
        .unwrap_or_else(|| panic!("low-coherence: {checks:#?}"));
    assert_eq!(low["measurement"], "p3.csv");
    assert!(low["message"].as_str().unwrap().contains("left out"));
    // The fit goes on without them: the model's five modes.
    let modes = doc["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 5);
    for (m, (f, _, _)) in modes.iter().zip(truth()) {
        let fm = m["frequency_hz"].as_f64().unwrap();
        assert!((fm / f - 1.0).abs() < 0.005, "{fm} against {f}");
    }
}

/// Point 2's record comes from the chain with 25 % more mass at node 2 (a heavy sensor or a
/// loose fixture there): its peaks move, and the consistency check names that point; the clean
/// points raise nothing.
#[test]
fn a_point_whose_modes_shift_is_named_by_the_frequency_check() {
    let dir = tempfile::tempdir().unwrap();
    edit_files(dir.path(), |_| {});
    let mut masses = MASSES;
    masses[1] *= 1.25;
    let loaded = spring_mass_chain(&masses, &SPRINGS, None)
        .unwrap()
        .with_modal_damping(&ZETAS)
        .unwrap();
    let mut t = hammer_base(vec![4, 2]);
    t.excitation_dof = 1;
    t.seed = 78;
    let s = hammer(&loaded, &t).unwrap();
    write_csv(&s.recording, &dir.path().join("p2.csv"));
    let doc = run_campaign(
        dir.path(),
        &roving_hammer_toml("{ channel = \"acc5\", node = 5, direction = \"+Z\" }"),
        "out",
    );
    let shifts: Vec<&Value> = doc["checks"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["code"] == "frequency-shift")
        .collect();
    assert!(
        !shifts.is_empty(),
        "the shifted point is not found: {:#?} {:#?}",
        doc["checks"],
        doc["modes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| (m["frequency_hz"].clone(), m["zeta"].clone()))
            .collect::<Vec<_>>()
    );
    for c in &shifts {
        assert_eq!(c["measurement"], "p2.csv", "{c}");
        assert_eq!(c["node"], 2);
    }
}

/// A campaign over the real analyser impact record (vibration_toolbox case1: one hammer hit,
/// one response, raw volts with unknown sensitivities, a frame the response has not decayed
/// in). Only the frequency and damping are asserted, as the volts' scale is unknown: the
/// published 212.09 Hz mode (the analyser FRF's circle fit, 212.0925 Hz) within 0.1 Hz, and
/// the record's real shortcomings named by the checks.
#[test]
fn real_vtb_case1_campaign_finds_212_hz() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        common::vtb("case1_time.csv"),
        dir.path().join("case1_time.csv"),
    )
    .unwrap();
    let toml = r#"
[test]
name = "vtb case1, one point"

[geometry]
nodes = [[1, 0.0, 0.0, 0.0], [2, 0.1, 0.0, 0.0]]

[sensors.hammer]
sensitivity = 1000.0
unit = "N"

[sensors.acc]
sensitivity = 1000.0
unit = "m/s^2"

[frf]
band = [20.0, 600.0]

[[measurement]]
file = "case1_time.csv"
reference = { channel = "chan1", node = 1, direction = "+Z", sensor = "hammer" }
responses = [{ channel = "chan2", node = 2, direction = "+Z", sensor = "acc" }]
"#;
    let doc = run_campaign(dir.path(), toml, "out");
    let modes = doc["modes"].as_array().unwrap();
    let m = modes
        .iter()
        .find(|m| (m["frequency_hz"].as_f64().unwrap() - 212.0925).abs() < 0.1)
        .unwrap_or_else(|| panic!("no mode within 0.1 Hz of 212.09 Hz: {modes:#?}"));
    let zeta = m["zeta"].as_f64().unwrap();
    assert!(zeta > 0.0 && zeta < 0.01, "zeta {zeta}");
    let codes: Vec<&str> = doc["checks"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|c| c["code"].as_str())
        .collect();
    for code in [
        "response-not-decayed",
        "coherence-one-average",
        "no-driving-point",
    ] {
        assert!(codes.contains(&code), "{code} missing: {codes:?}");
    }
}
