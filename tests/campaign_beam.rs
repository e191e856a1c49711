//! `modalkit campaign` on a free-free beam (the case): a steel bar hung on soft springs,
//! 15 points, roving hammer with 3 hits per point and noise, one of the two fixed accelerometers
//! mounted upside down; then a roving-response test of the same beam. The truth is the beam
//! model's own eigen-solution (src/model/beam.rs, itself checked against the analytic
//! free-free frequencies).

mod common;

use std::path::Path;

use modalkit::model::Beam;
use modalkit::model::synth::{Acquisition, HammerTest, RovingHammerTest, hammer, roving_hammer};
use modalkit::model::{Mdof, ShapeNormalization};
use serde_json::Value;

use common::{mac, run_campaign, write_csv};

/// 1.4 m steel flat bar 50 x 10 mm (EI = 875 N m^2, 3.925 kg/m), nodes every 0.1 m, hung on
/// 1 kN/m springs at its ends (bounce and pitch near 3 and 5 Hz). Bending modes near 27, 75,
/// 147, 243 and 362 Hz.
const BEAM: Beam = Beam {
    length_m: 1.4,
    flexural_rigidity: 875.0,
    mass_per_length: 3.925,
    elements: 14,
    suspension_n_per_m: 1000.0,
};
/// The two suspension modes, then the bending modes (the last value repeats).
const ZETAS: [f64; 7] = [0.1, 0.1, 0.02, 0.015, 0.01, 0.01, 0.01];
const POINTS: usize = 15;
/// The fixed accelerometers: node 1, at a free end where no bending mode has a node (as
/// described), and node 12 (mounted upside down).
const GOOD: usize = 1;
const REVERSED: usize = 12;

fn beam() -> Mdof {
    BEAM.model().unwrap().with_modal_damping(&ZETAS).unwrap()
}

fn dof(node: usize) -> usize {
    Beam::transverse_dof(node - 1)
}

/// Channel name the synthesis gives the response at `node`.
fn acc(node: usize) -> String {
    format!("acc{}", dof(node) + 1)
}

/// A steel tip: 1.5 ms pulses (exciting to about 600 Hz) sampled at 8192 Hz, so that a pulse
/// spans 12 samples (the synthesized force channel is point-sampled, without the anti-alias
/// filter a DAQ has: a pulse of 3 samples at 2048 Hz gave FRF errors of 5 to 10 %);
/// force noise 0.05 N, response noise 0.02 m/s^2, 16-bit quantization.
fn hammer_base(response_dofs: Vec<usize>) -> HammerTest {
    HammerTest {
        fs: 8192.0,
        response_dofs,
        hits: 3,
        peak_force_n: 150.0,
        pulse_duration_s: 0.0015,
        force: Acquisition {
            noise_rms: 0.05,
            range: None,
            quantization_bits: Some(16),
        },
        response: Acquisition {
            noise_rms: 0.02,
            range: None,
            quantization_bits: Some(16),
        },
        seed: 2026,
        ..HammerTest::default()
    }
}

fn geometry() -> String {
    let nodes: Vec<String> = (1..=POINTS)
        .map(|n| format!("[{n}, {:.1}, 0.0, 0.0]", (n - 1) as f64 * 0.1))
        .collect();
    let line: Vec<String> = (1..=POINTS).map(|n| n.to_string()).collect();
    format!(
        "[geometry]\nnodes = [{}]\nlines = [[{}]]\n\n",
        nodes.join(", "),
        line.join(", ")
    )
}

fn header() -> String {
    format!(
        "[test]\nname = \"free-free beam\"\n\n[frf]\nframe = 2.0\nband = [15.0, 420.0]\n\n{}",
        geometry()
    )
}

/// The five bending modes: frequency, shape at the 15 nodes, and the modal mass of that shape
/// scaled to max |value| = 1.
fn truth() -> Vec<(f64, Vec<f64>, f64)> {
    let modes = beam().modes().unwrap();
    assert!(modes.natural_frequency_hz[1] < 10.0 && modes.natural_frequency_hz[2] > 20.0);
    (2..7)
        .map(|r| {
            let p = modes.shape(r, ShapeNormalization::Mass);
            let w: Vec<f64> = (1..=POINTS).map(|n| p[dof(n)]).collect();
            let wmax = w.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            (
                modes.natural_frequency_hz[r],
                w.iter().map(|v| v / wmax).collect(),
                1.0 / (wmax * wmax),
            )
        })
        .collect()
}

fn shape_at_nodes(mode: &Value) -> Vec<f64> {
    (1..=POINTS)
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

/// Checks the five modes against the model; returns their shapes.
fn assert_bending_modes(doc: &Value, modal_mass: bool) -> Vec<Vec<f64>> {
    let modes = doc["modes"].as_array().unwrap();
    let summary: Vec<_> = modes.iter().map(|m| m["frequency_hz"].clone()).collect();
    assert_eq!(modes.len(), 5, "{summary:?}");
    let mut shapes = Vec::new();
    for (m, (f, shape, mass)) in modes.iter().zip(truth()) {
        let fm = m["frequency_hz"].as_f64().unwrap();
        assert!((fm / f - 1.0).abs() < 0.002, "{fm} Hz against {f} Hz");
        let v = shape_at_nodes(m);
        let mac = mac(&v, &shape);
        assert!(mac > 0.99, "MAC {mac} at {f} Hz");
        if modal_mass {
            let mm = m["modal_mass_kg"].as_f64().expect("a modal mass");
            assert!(
                (mm / mass - 1.0).abs() < 0.05,
                "{mm} kg against {mass} kg at {f} Hz"
            );
        }
        shapes.push(v);
    }
    shapes
}

fn roving_hammer_doc(dir: &Path) -> Value {
    let test = RovingHammerTest {
        points: (1..=POINTS).map(dof).collect(),
        base: hammer_base(vec![dof(GOOD), dof(REVERSED)]),
    };
    for (i, s) in roving_hammer(&beam(), &test)
        .unwrap()
        .into_iter()
        .enumerate()
    {
        let mut rec = s.recording;
        // The accelerometer at node 12 is mounted upside down: it reads -Z.
        let name = acc(REVERSED);
        let ch = rec.channels.iter_mut().find(|c| c.name == name).unwrap();
        ch.samples.iter_mut().for_each(|v| *v = -*v);
        write_csv(&rec, &dir.join(format!("p{:02}.csv", i + 1)));
    }
    let mut t = header();
    for p in 1..=POINTS {
        t.push_str(&format!(
            "[[measurement]]\nfile = \"p{p:02}.csv\"\n\
             reference = {{ channel = \"force\", node = {p}, direction = \"+Z\" }}\n\
             responses = [{{ channel = \"{}\", node = {GOOD}, direction = \"+Z\" }}, \
             {{ channel = \"{}\", node = {REVERSED}, direction = \"+Z\" }}]\n\n",
            acc(GOOD),
            acc(REVERSED)
        ));
    }
    run_campaign(dir, &t, "out")
}

/// The beam: the first five bending modes within 0.2 %, MAC > 0.99, modal masses within
/// 5 % (the driving point at node 1 is measured), and the upside-down sensor found and named.
/// Then roving response on the same beam (hammer fixed at node 1, a sensor at every node):
/// the same modes and shapes.
#[test]
fn free_free_beam_roving_hammer_and_roving_response_agree_with_the_model() {
    let dir = tempfile::tempdir().unwrap();
    if let Some(keep) = std::env::var_os("KEEP_BEAM") {
        std::fs::create_dir_all(&keep).unwrap();
        let _ = roving_hammer_doc(Path::new(&keep));
    }
    let doc = roving_hammer_doc(dir.path());
    assert_eq!(doc["fit"]["rows_are"], "references");
    let hammer_shapes = assert_bending_modes(&doc, true);

    let checks = doc["checks"].as_array().unwrap();
    let phase = checks
        .iter()
        .find(|c| c["code"] == "driving-point-phase")
        .unwrap_or_else(|| panic!("the reversed sensor is not found: {checks:#?}"));
    assert_eq!(phase["node"], REVERSED);
    assert_eq!(phase["measurement"], "p12.csv");
    assert_eq!(phase["severity"], "error");
    let good = checks
        .iter()
        .find(|c| c["code"] == "driving-point" && c["node"] == GOOD)
        .expect("the good driving point");
    assert_eq!(good["severity"], "info");
    // The band fitted (15..420 Hz) lies inside what the hits excite (about 680 Hz): no
    // bandwidth warning.
    assert!(
        !checks.iter().any(|c| c["code"] == "hit-bandwidth"),
        "{checks:#?}"
    );
    assert!(
        !checks.iter().any(|c| c["code"] == "frequency-shift"),
        "{checks:#?}"
    );
    let rec = checks
        .iter()
        .find(|c| c["code"] == "reciprocity")
        .expect("a reciprocity check");
    assert_eq!(rec["severity"], "warning", "{rec}");

    // Roving response: one record, the hammer at node 1, an accelerometer at every node.
    let rdir = tempfile::tempdir().unwrap();
    let mut t = hammer_base((1..=POINTS).map(dof).collect());
    t.excitation_dof = dof(GOOD);
    let s = hammer(&beam(), &t).unwrap();
    write_csv(&s.recording, &rdir.path().join("all.csv"));
    let responses: Vec<String> = (1..=POINTS)
        .map(|n| {
            format!(
                "{{ channel = \"{}\", node = {n}, direction = \"+Z\" }}",
                acc(n)
            )
        })
        .collect();
    let toml = format!(
        "{}[[measurement]]\nfile = \"all.csv\"\n\
         reference = {{ channel = \"force\", node = {GOOD}, direction = \"+Z\" }}\n\
         responses = [{}]\n",
        header(),
        responses.join(", ")
    );
    let rdoc = run_campaign(rdir.path(), &toml, "out");
    assert_eq!(rdoc["fit"]["rows_are"], "responses");
    let response_shapes = assert_bending_modes(&rdoc, true);
    for (r, (a, b)) in hammer_shapes.iter().zip(&response_shapes).enumerate() {
        let m = mac(a, b);
        assert!(m > 0.995, "mode {r}: MAC {m} between the two tests");
        let fa = doc["modes"][r]["frequency_hz"].as_f64().unwrap();
        let fb = rdoc["modes"][r]["frequency_hz"].as_f64().unwrap();
        assert!((fa / fb - 1.0).abs() < 0.002, "{fa} against {fb}");
    }
}

/// The values of a UFF 55 mode at `node`: its three translations (global axes).
fn uff_translations(n: &modalkit::io::uff::NodalData, node: i64) -> [f64; 3] {
    let k = n.nodes.iter().position(|&id| id == node).expect("the node");
    let v = &n.values[k * n.values_per_node..];
    [v[0].re, v[1].re, v[2].re]
}

/// Local coordinate systems (docs/campaign.md): the accelerometer at node 12 of the roving-
/// hammer test reads global -Z (mounted upside down, as above). Described truthfully this time,
/// in a csys of node 12 turned 90 degrees about global Y (local x = global -Z, so the sensor
/// reads local +X, and the hammer at node 12, hitting global +Z, is local -X), the campaign
/// takes it in: no driving-point failure, the pair (1, 12) reciprocal, and the shapes in global
/// axes (`global` at node 12 in report.json, the drawing and modes.uff) are the model's, node 12
/// included.
#[test]
fn a_sensor_described_in_a_rotated_csys_gives_the_same_global_shapes() {
    let dir = tempfile::tempdir().unwrap();
    let test = RovingHammerTest {
        points: (1..=POINTS).map(dof).collect(),
        base: hammer_base(vec![dof(GOOD), dof(REVERSED)]),
    };
    for (i, s) in roving_hammer(&beam(), &test)
        .unwrap()
        .into_iter()
        .enumerate()
    {
        let mut rec = s.recording;
        let name = acc(REVERSED);
        let ch = rec.channels.iter_mut().find(|c| c.name == name).unwrap();
        ch.samples.iter_mut().for_each(|v| *v = -*v);
        write_csv(&rec, &dir.path().join(format!("p{:02}.csv", i + 1)));
    }
    let nodes: Vec<String> = (1..=POINTS)
        .map(|n| {
            let csys = if n == REVERSED { ", 1" } else { "" };
            format!("[{n}, {:.1}, 0.0, 0.0{csys}]", (n - 1) as f64 * 0.1)
        })
        .collect();
    let line: Vec<String> = (1..=POINTS).map(|n| n.to_string()).collect();
    let mut t = format!(
        "[test]\nname = \"free-free beam, csys\"\n\n[frf]\nframe = 2.0\nband = [15.0, 420.0]\n\n\
         [geometry]\ncsys = [{{ id = 1, axes = [[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]] }}]\n\
         nodes = [{}]\nlines = [[{}]]\n\n",
        nodes.join(", "),
        line.join(", ")
    );
    for p in 1..=POINTS {
        let hammer = if p == REVERSED { "-X" } else { "+Z" };
        t.push_str(&format!(
            "[[measurement]]\nfile = \"p{p:02}.csv\"\n\
             reference = {{ channel = \"force\", node = {p}, direction = \"{hammer}\" }}\n\
             responses = [{{ channel = \"{}\", node = {GOOD}, direction = \"+Z\" }}, \
             {{ channel = \"{}\", node = {REVERSED}, direction = \"+X\" }}]\n\n",
            acc(GOOD),
            acc(REVERSED)
        ));
    }
    let doc = run_campaign(dir.path(), &t, "out");
    let checks = doc["checks"].as_array().unwrap();
    for code in ["driving-point-phase", "left-out"] {
        assert!(
            !checks.iter().any(|c| c["code"] == code),
            "{code}: {checks:#?}"
        );
    }
    let rec: Vec<_> = checks
        .iter()
        .filter(|c| c["code"] == "reciprocity")
        .collect();
    assert_eq!(rec.len(), 1, "{rec:#?}");
    assert_eq!(rec[0]["severity"], "info", "{}", rec[0]);
    assert_eq!(
        doc["geometry"]["csys"][0]["nodes"],
        serde_json::json!([REVERSED])
    );
    // Global Z at every node: `value` along +Z, and at node 12 the `global` vector's Z.
    let global_z = |m: &Value| -> Vec<f64> {
        (1..=POINTS)
            .map(|n| {
                let s = m["shape"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .find(|s| s["node"] == n)
                    .unwrap_or_else(|| panic!("no value at node {n}"));
                if n == REVERSED {
                    assert_eq!(s["direction"], "+X");
                    let g = s["global"].as_array().expect("a global vector at node 12");
                    let v = s["value"].as_f64().unwrap();
                    assert!(g[0].as_f64().unwrap().abs() < 1e-12);
                    assert!((g[2].as_f64().unwrap() + v).abs() < 1e-12, "{s}");
                    g[2].as_f64().unwrap()
                } else {
                    assert_eq!(s["direction"], "+Z");
                    assert!(s.get("global").is_none());
                    s["value"].as_f64().unwrap()
                }
            })
            .collect()
    };
    let modes = doc["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 5, "{modes:#?}");
    let bytes = std::fs::read(dir.path().join("out/modes.uff")).unwrap();
    let uff = modalkit::io::uff::parse(&bytes, "modes.uff", &Default::default()).unwrap();
    assert!(uff.geometry().nodes.iter().all(|n| n.disp_cs == 0));
    let shapes: Vec<_> = uff
        .datasets
        .iter()
        .filter_map(|d| match &d.data {
            modalkit::io::uff::DatasetData::NodalData(n) => Some(n),
            _ => None,
        })
        .collect();
    assert_eq!(shapes.len(), 5);
    for ((m, (f, shape, mass)), n) in modes.iter().zip(truth()).zip(&shapes) {
        let fm = m["frequency_hz"].as_f64().unwrap();
        assert!((fm / f - 1.0).abs() < 0.002, "{fm} Hz against {f} Hz");
        let z = global_z(m);
        let mac = mac(&z, &shape);
        assert!(mac > 0.99, "MAC {mac} at {f} Hz");
        let mm = m["modal_mass_kg"].as_f64().expect("a modal mass");
        assert!((mm / mass - 1.0).abs() < 0.05, "{mm} kg against {mass} kg");
        // modes.uff: global translations, node 12's value on Z (to the file's 5 digits).
        for node in 1..=POINTS {
            let t = uff_translations(n, node as i64);
            assert!(t[0].abs() < 1e-9 && t[1].abs() < 1e-9, "{t:?}");
            assert!(
                (t[2] - z[node - 1]).abs() < 1e-4,
                "node {node}: {t:?} against {}",
                z[node - 1]
            );
        }
    }
}
