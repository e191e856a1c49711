//! UFF reader and writer: against pyuff (golden, tests/golden/generate_uff.py), against the real
//! 58b record's WAV conversion, on lenient and bad input of our own making, and property tests.

mod common;

use common::modalkit;

use std::path::{Path, PathBuf};

use modalkit::Recording;
use modalkit::frf::{Estimator, FrfResult};
use modalkit::geometry::{Geometry, ModeSet, NodalMode, Node, NodeShape, TraceLine};
use modalkit::io::uff::{self, DatasetData, Function, Ordinate, ParseOptions, UffFile, write};
use modalkit::io::{self, IoError, ReadOptions};
use num_complex::Complex64;
use serde_json::Value;

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(rel)
}

fn golden() -> Value {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/uff.json");
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn parse_file(p: &Path) -> UffFile {
    let bytes = std::fs::read(p).unwrap();
    uff::parse(&bytes, &p.display().to_string(), &ParseOptions::default())
        .unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn nums(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn close(a: f64, b: f64, rel: f64, what: &str) {
    let tol = rel * a.abs().max(b.abs()) + 1e-300;
    assert!((a - b).abs() <= tol, "{what}: {a} vs {b} (rel {rel})");
}

fn re_im(f: &Function) -> (Vec<f64>, Vec<f64>) {
    match &f.values {
        Ordinate::Real(v) => (v.clone(), vec![0.0; v.len()]),
        Ordinate::Complex(v) => (
            v.iter().map(|z| z.re).collect(),
            v.iter().map(|z| z.im).collect(),
        ),
    }
}

/// A 58 function against pyuff's description of it: header fields and the sampled values (to
/// `rel`), the sums (to `rel` scaled by the count).
fn check_function(f: &Function, g: &Value, rel: f64, what: &str) {
    assert_eq!(f.function_type, g["func_type"].as_i64().unwrap(), "{what}");
    assert_eq!(f.response.node, g["rsp_node"].as_i64().unwrap(), "{what}");
    assert_eq!(
        f.response.direction,
        g["rsp_dir"].as_i64().unwrap(),
        "{what}"
    );
    assert_eq!(f.reference.node, g["ref_node"].as_i64().unwrap(), "{what}");
    assert_eq!(
        f.reference.direction,
        g["ref_dir"].as_i64().unwrap(),
        "{what}"
    );
    assert_eq!(
        f.ordinate_type,
        g["ord_data_type"].as_i64().unwrap(),
        "{what}"
    );
    assert_eq!(
        f.even,
        g["abscissa_spacing"].as_i64().unwrap() == 1,
        "{what}"
    );
    assert_eq!(f.id[0], g["id1"].as_str().unwrap(), "{what}");
    assert_eq!(
        f.response.entity,
        g["rsp_ent_name"].as_str().unwrap(),
        "{what}"
    );
    assert_eq!(
        f.ordinate.unit,
        g["ordinate_axis_units_lab"].as_str().unwrap(),
        "{what}"
    );
    assert_eq!(
        f.ordinate.data_type,
        g["ordinate_spec_data_type"].as_i64().unwrap(),
        "{what}"
    );
    let d = &g["data"];
    assert_eq!(f.len() as u64, d["n"].as_u64().unwrap(), "{what}");
    let (re, im) = re_im(f);
    let idx: Vec<usize> = d["indices"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i.as_u64().unwrap() as usize)
        .collect();
    let gre = nums(&d["re"]);
    for (k, &i) in idx.iter().enumerate() {
        close(re[i], gre[k], rel, &format!("{what} re[{i}]"));
    }
    if let Some(gim) = d.get("im") {
        let gim = nums(gim);
        for (k, &i) in idx.iter().enumerate() {
            close(im[i], gim[k], rel, &format!("{what} im[{i}]"));
        }
    }
    let sum: f64 = re.iter().sum();
    let scale: f64 = re.iter().map(|x| x.abs()).sum::<f64>().max(1e-300);
    assert!(
        (sum - d["sum_re"].as_f64().unwrap()).abs() <= rel.max(1e-12) * scale,
        "{what} sum {sum} vs {}",
        d["sum_re"]
    );
    let x = &g["x"];
    let gx = nums(&x["re"]);
    for (k, &i) in idx.iter().enumerate() {
        close(
            f.abscissa_at(i),
            gx[k],
            rel.max(1e-12),
            &format!("{what} x[{i}]"),
        );
    }
}

/// Every dataset of a file against pyuff's list of them.
fn check_file(file: &UffFile, g: &Value, rel: f64, what: &str) {
    let g = g.as_array().unwrap();
    assert_eq!(file.datasets.len(), g.len(), "{what}: dataset count");
    for (k, (d, gd)) in file.datasets.iter().zip(g).enumerate() {
        let what = format!("{what} dataset #{k} ({})", d.number);
        assert_eq!(d.number as i64, gd["type"].as_i64().unwrap(), "{what}");
        match &d.data {
            DatasetData::Function(f) => check_function(f, gd, rel, &what),
            DatasetData::Nodes(n) => {
                let ids = nums(&gd["node_nums"]);
                assert_eq!(n.len(), ids.len(), "{what}");
                for (i, node) in n.iter().enumerate() {
                    assert_eq!(node.id as f64, ids[i], "{what}");
                    assert_eq!(node.def_cs as f64, nums(&gd["def_cs"])[i], "{what}");
                    assert_eq!(node.disp_cs as f64, nums(&gd["disp_cs"])[i], "{what}");
                    for (c, key) in ["x", "y", "z"].iter().enumerate() {
                        close(node.xyz[c], nums(&gd[*key])[i], 1e-12, &what);
                    }
                }
            }
            DatasetData::CoordinateSystems(cs) => {
                let o = nums(&gd["ref_o"]);
                let xp = nums(&gd["x_point"]);
                assert_eq!(cs.len(), nums(&gd["cs_num"]).len(), "{what}");
                for (i, c) in cs.iter().enumerate() {
                    assert_eq!(c.id as f64, nums(&gd["cs_num"])[i], "{what}");
                    assert_eq!(c.name, gd["cs_name"][i].as_str().unwrap(), "{what}");
                    let dx: Vec<f64> = (0..3).map(|k| xp[3 * i + k] - o[3 * i + k]).collect();
                    let n = dx.iter().map(|v| v * v).sum::<f64>().sqrt();
                    for k in 0..3 {
                        close(c.origin[k], o[3 * i + k], 1e-12, &what);
                        assert!((c.axes[0][k] - dx[k] / n).abs() < 1e-9, "{what} x axis");
                    }
                }
            }
            DatasetData::TraceLine(t) => {
                assert_eq!(t.id, gd["trace_num"].as_i64().unwrap(), "{what}");
                assert_eq!(t.label, gd["id"].as_str().unwrap(), "{what}");
                let n = gd["n_nodes"].as_u64().unwrap() as usize;
                let gn = nums(&gd["nodes"]);
                assert_eq!(t.nodes.len(), n, "{what}");
                for (a, b) in t.nodes.iter().zip(&gn) {
                    assert_eq!(*a as f64, *b, "{what}");
                }
            }
            DatasetData::NodalData(m) => {
                assert_eq!(
                    m.analysis_type,
                    gd["analysis_type"].as_i64().unwrap(),
                    "{what}"
                );
                assert_eq!(m.mode_number(), gd["mode_n"].as_i64().unwrap(), "{what}");
                if let Some(f) = gd.get("freq") {
                    close(m.frequency_hz(), f.as_f64().unwrap(), 1e-12, &what);
                    close(
                        m.zeta(),
                        gd["modal_damp_vis"].as_f64().unwrap(),
                        1e-12,
                        &what,
                    );
                }
                if let Some(e) = gd.get("eig_re") {
                    close(m.reals[0], e.as_f64().unwrap(), 1e-12, &what);
                    close(m.reals[1], gd["eig_im"].as_f64().unwrap(), 1e-12, &what);
                }
                let ids = nums(&gd["node_nums"]);
                assert_eq!(m.nodes.len(), ids.len(), "{what}");
                for (i, _) in ids.iter().enumerate() {
                    for (k, r) in ["r1", "r2", "r3"].iter().enumerate() {
                        let v = m.values[i * m.values_per_node + k];
                        close(v.re, nums(&gd[format!("{r}_re")])[i], 1e-12, &what);
                        close(v.im, nums(&gd[format!("{r}_im")])[i], 1e-12, &what);
                    }
                }
            }
            DatasetData::Header(h) => {
                assert_eq!(h.model_name, gd["model_name"].as_str().unwrap(), "{what}");
                assert_eq!(h.program, gd["program"].as_str().unwrap(), "{what}");
            }
            DatasetData::Units(u) => {
                assert_eq!(u.code, gd["units_code"].as_i64().unwrap(), "{what}");
                assert_eq!(u.description, gd["units_description"].as_str().unwrap());
                close(u.length, gd["length"].as_f64().unwrap(), 1e-15, &what);
                close(u.force, gd["force"].as_f64().unwrap(), 1e-15, &what);
                close(
                    u.temperature_offset,
                    gd["temp_offset"].as_f64().unwrap(),
                    1e-15,
                    &what,
                );
            }
            DatasetData::Elements(_) => panic!("{what}: no elements expected"),
        }
    }
}

#[test]
fn files_from_other_software_read_as_pyuff_reads_them() {
    let g = golden();
    for (name, sets) in g["read_by_pyuff"].as_object().unwrap() {
        let p = if name == "operational_4ch.uff" {
            data("real/pyuff_operational_4ch/operational_4ch.uff")
        } else {
            data(&format!("uff/pyuff_samples/{name}"))
        };
        let f = parse_file(&p);
        // Same text, same float parse: equal to the last bit (sums to rounding).
        check_file(&f, sets, 1e-15, name);
    }
}

#[test]
fn ascii_and_binary_copies_of_the_sample_agree_to_ascii_precision() {
    let a = parse_file(&data("uff/pyuff_samples/Sample_UFF58_ascii.uff"));
    let b = parse_file(&data("uff/pyuff_samples/Sample_UFF58b_bin.uff"));
    let (ra, wa) = a.recording("a").unwrap();
    let (rb, _) = b.recording("b").unwrap();
    assert!(wa.is_empty(), "{wa:?}");
    assert_eq!(ra.sample_rate_hz, 65536.0);
    assert_eq!(rb.sample_rate_hz, 65536.0);
    assert_eq!(ra.channels[0].name, rb.channels[0].name);
    assert_eq!(ra.channels[0].unit, "Pa");
    let (x, y) = (&ra.channels[0].samples, &rb.channels[0].samples);
    assert_eq!(x.len(), 79292);
    assert_eq!(x.len(), y.len());
    for (i, (p, q)) in x.iter().zip(y).enumerate() {
        // E13.5: 6 significant digits, half a unit in the last one.
        assert!(
            (p - q).abs() <= 5.0e-6 * q.abs() + 1e-12,
            "sample {i}: {p} vs {q}"
        );
    }
}

#[test]
fn real_58b_record_reads_as_its_wav_conversion() {
    let (u, w) = io::read(
        &data("real/pyuff_operational_4ch/operational_4ch.uff"),
        &ReadOptions::default(),
    )
    .unwrap();
    assert!(w.is_empty(), "{w:?}");
    let (wav, _) = io::read(
        &data("real/pyuff_operational_4ch/operational_4ch.wav"),
        &ReadOptions::default(),
    )
    .unwrap();
    assert_eq!(u.sample_rate_hz, 3200.0);
    assert_eq!(u.sample_rate_hz, wav.sample_rate_hz);
    assert_eq!(u.channels.len(), 4);
    assert_eq!(u.len(), 222_400);
    let meta: Value = serde_json::from_str(
        &std::fs::read_to_string(data("real/pyuff_operational_4ch/meta.json")).unwrap(),
    )
    .unwrap();
    for (k, ch) in u.channels.iter().enumerate() {
        // "MPS set1 Dof1 / node 1 dir 3 (1+Z)" in meta.json: ID line + node/direction.
        let m = meta["channels"][k].as_str().unwrap();
        let id = m.split(" / ").next().unwrap();
        assert!(ch.name.starts_with(id), "{} vs {m}", ch.name);
        assert!(
            ch.name.ends_with(&format!("{}+Z", [1, 2, 3, 1][k])),
            "{}",
            ch.name
        );
        assert_eq!(ch.unit, "m/s^2");
        assert_eq!(ch.samples, wav.channels[k].samples, "channel {k}");
    }
    // Dof1 and Dof4 share node 1 +Z but stay two channels with different names.
    assert_ne!(u.channels[0].name, u.channels[3].name);
    // The CSV conversion of ../shared/data (numpy, 9 significant digits: every float32 exactly)
    // agrees too; its first 2000 rows are committed.
    let (csv, _) = io::read(
        &data("real/pyuff_operational_4ch/operational_4ch_head.csv"),
        &ReadOptions::default(),
    )
    .unwrap();
    assert_eq!(csv.sample_rate_hz, u.sample_rate_hz);
    assert_eq!(csv.len(), 2000);
    for (k, (c, ch)) in csv.channels.iter().zip(&u.channels).enumerate() {
        assert_eq!(c.unit, ch.unit);
        assert!(
            c.name
                .starts_with(&format!("Dof{}_node{}", k + 1, [1, 2, 3, 1][k]))
        );
        for (i, (a, b)) in c.samples.iter().zip(&ch.samples).enumerate() {
            assert_eq!(*a as f32, *b as f32, "channel {k} sample {i}");
        }
    }
}

#[test]
fn info_lists_datasets_and_report_runs_on_the_real_uff() {
    let p = data("real/pyuff_operational_4ch/operational_4ch.uff");
    let out = modalkit(&["info", "--json", p.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["sample_rate_hz"], 3200.0);
    let ds = doc["datasets"].as_array().unwrap();
    assert_eq!(ds.len(), 4);
    assert_eq!(ds[0]["number"], 58);
    assert_eq!(ds[0]["type"], "time response");
    assert!(
        ds[3]["name"]
            .as_str()
            .unwrap()
            .starts_with("MPS set1 Dof4 1+Z")
    );
    let dir = tempfile::tempdir().unwrap();
    let rep = dir.path().join("rep");
    let out = modalkit(&["report", p.to_str().unwrap(), "-o", rep.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(rep.join("report.json")).unwrap()).unwrap();
    assert!(json.to_string().contains("MPS set1 Dof1 1+Z"));
    // A bad file: exit 2, error naming dataset and line, a hint.
    let bad = dir.path().join("bad.uff");
    std::fs::write(&bad, good_58().replace("1.00000E-03", "0.00000E+00")).unwrap();
    let out = modalkit(&["info", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("error:") && err.contains("dataset 58") && err.contains("line 9"),
        "{err}"
    );
    assert!(err.contains("hint:"), "{err}");
}

fn close_given(f: &Function, given: &Value, rel: f64, what: &str) {
    let (re, im) = re_im(f);
    let gre = nums(&given["data_re"]);
    let gim = nums(&given["data_im"]);
    let scale = gre.iter().chain(&gim).fold(0.0f64, |m, v| m.max(v.abs()));
    assert_eq!(re.len(), gre.len(), "{what}");
    for i in 0..re.len() {
        // Relative to each value, with a floor at the record's scale for values near 0
        // (single precision's 6 digits of a tiny value among large ones).
        let tol = |v: f64| rel * v.abs().max(1e-9 * scale) + 1e-300;
        assert!(
            (re[i] - gre[i]).abs() <= tol(gre[i]),
            "{what} re[{i}]: {} vs {}",
            re[i],
            gre[i]
        );
        if !gim.is_empty() {
            assert!((im[i] - gim[i]).abs() <= tol(gim[i]), "{what} im[{i}]");
        }
    }
    let gx = nums(&given["x"]);
    for (i, x) in gx.iter().enumerate() {
        close(f.abscissa_at(i), *x, 5e-6, &format!("{what} x[{i}]"));
    }
}

#[test]
fn files_pyuff_wrote_read_to_the_values_pyuff_wrote() {
    let g = golden();
    let written = g["written_by_pyuff"].as_object().unwrap();
    assert!(written.len() >= 11);
    for (name, rec) in written {
        let f = parse_file(&data(&format!("uff/written_by_pyuff/{name}")));
        check_file(&f, &rec["read_back"], 1e-15, name);
        for (d, given) in f.datasets.iter().zip(rec["given"].as_array().unwrap()) {
            if let DatasetData::Function(func) = &d.data {
                // ASCII single: E13.5 (6 digits); ASCII double: E20.11 (12 digits); binary
                // double: exact.
                // (1e-15: serde_json's float parse may be one ulp off.)
                let rel = if d.binary {
                    1e-15
                } else if func.single_precision() {
                    5.0e-6
                } else {
                    5.0e-12
                };
                close_given(func, given, rel, name);
            }
        }
    }
    // The geometry file: 164 in mm makes the geometry metres.
    let f = parse_file(&data("uff/written_by_pyuff/geometry_modes.uff"));
    let geo = f.geometry();
    assert_eq!(geo.nodes.len(), 4);
    close(geo.nodes[1].xyz[0], 0.1e-3, 1e-12, "mm -> m");
    assert_eq!(geo.lines[0].segments(), vec![(1, 2), (2, 3)]);
    let modes = f.mode_set();
    assert_eq!(modes.modes.len(), 2);
    close(modes.modes[0].frequency_hz, 12.5, 1e-12, "f1");
    close(modes.modes[0].zeta, 0.02, 1e-12, "zeta1");
    assert_eq!(modes.modes[0].modal_mass, Some(0.75));
    // Complex mode 2 from its eigenvalue (printed to 6 digits).
    close(modes.modes[1].frequency_hz, 31.0, 1e-5, "f2");
    close(modes.modes[1].zeta, 0.02, 1e-4, "zeta2");
    assert!(modes.modes[1].complex);
}

// ---------------------------------------------------------------------------------------------
// Files modalkit writes, read by pyuff (the golden script records what it found).

fn sample_recording() -> Recording {
    let n = 41;
    let a: Vec<f64> = (0..n)
        .map(|i| (i as f64 * 0.37).sin() * 2.5 + 1e-4 * i as f64)
        .collect();
    let b: Vec<f64> = (0..n).map(|i| ((i * i) % 17) as f64 - 8.125).collect();
    let mut rec = Recording::new(
        256.0,
        vec![
            modalkit::Channel::new("force", "N", a),
            modalkit::Channel::new("acc tip", "m/s^2", b),
        ],
        modalkit::Source::default(),
    )
    .unwrap();
    rec.metadata
        .push(("dof.acc tip".into(), "node 7 -Y".into()));
    rec
}

fn sample_frf() -> FrfResult {
    let mut r = FrfResult::example();
    let n = 33;
    r.frequency_hz = (0..n).map(|i| i as f64 * 2.0).collect();
    r.sample_rate_hz = 128.0;
    r.settings.nfft = 64;
    r.averages = 5;
    let wn = 2.0 * std::f64::consts::PI * 22.0;
    let h: Vec<Complex64> = r
        .frequency_hz
        .iter()
        .map(|f| {
            let w = 2.0 * std::f64::consts::PI * f;
            -w * w / Complex64::new(wn * wn - w * w, 2.0 * 0.02 * wn * w)
        })
        .collect();
    let o = &mut r.outputs[0];
    o.h1 = h.clone();
    o.h2 = h;
    o.coherence = (0..n).map(|i| 0.5 + 0.5 * (i as f64 / n as f64)).collect();
    o.random_error = None;
    r
}

fn sample_modes() -> (ModeSet, Geometry) {
    let shape = |v: [f64; 3]| -> Vec<NodeShape> {
        (1..=3)
            .map(|n| NodeShape {
                node: n,
                values: (0..3)
                    .map(|k| Complex64::new(v[k] * n as f64, 0.0))
                    .collect(),
            })
            .collect()
    };
    let modes = ModeSet {
        modes: vec![
            NodalMode {
                number: 1,
                frequency_hz: 21.875,
                zeta: 0.0125,
                modal_mass: None,
                shape: shape([0.0, 0.0, 1.0]),
                complex: false,
                label: "mode 1".into(),
            },
            NodalMode {
                number: 2,
                frequency_hz: 64.5,
                zeta: 0.031,
                modal_mass: Some(2.5),
                shape: shape([0.5, 0.0, -0.25]),
                complex: false,
                label: "mode 2".into(),
            },
        ],
    };
    let geo = Geometry {
        nodes: (1..=3)
            .map(|i| Node {
                id: i,
                def_cs: 0,
                disp_cs: 0,
                color: 1,
                xyz: [0.1 * i as f64, 0.0, 0.0],
            })
            .collect(),
        lines: vec![TraceLine {
            id: 1,
            color: 1,
            label: "beam".into(),
            nodes: vec![1, 2, 3],
        }],
        ..Geometry::default()
    };
    (modes, geo)
}

/// The files the golden script reads with pyuff: (name, bytes).
fn modalkit_written() -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let rec = sample_recording();
    for (binary, double) in [(false, true), (false, false), (true, true), (true, false)] {
        let opts = write::WriteOptions { binary, double };
        let mut b = Vec::new();
        write::write_recording(&rec, &opts, &mut b).unwrap();
        out.push((
            format!(
                "time_{}_{}.uff",
                if binary { "binary" } else { "ascii" },
                if double { "double" } else { "single" }
            ),
            b,
        ));
        let mut b = Vec::new();
        write::write_frf(&sample_frf(), Estimator::H1, None, &opts, &mut b).unwrap();
        out.push((
            format!(
                "frf_{}_{}.uff",
                if binary { "binary" } else { "ascii" },
                if double { "double" } else { "single" }
            ),
            b,
        ));
    }
    let (modes, geo) = sample_modes();
    let mut b = Vec::new();
    write::write_modes(&modes, Some(&geo), &mut b).unwrap();
    out.push(("modes_geometry.uff".into(), b));
    out
}

/// Writes tests/data/uff/written_by_modalkit/ (then run tests/golden/generate_uff.py).
#[test]
#[ignore]
fn regenerate_modalkit_written_files() {
    let dir = data("uff/written_by_modalkit");
    std::fs::create_dir_all(&dir).unwrap();
    for (name, bytes) in modalkit_written() {
        std::fs::write(dir.join(name), bytes).unwrap();
    }
}

#[test]
fn modalkit_files_are_read_by_pyuff_to_the_values_written() {
    let g = golden();
    let by_pyuff = g["modalkit_read_by_pyuff"].as_object().unwrap();
    let files = modalkit_written();
    assert_eq!(by_pyuff.len(), files.len(), "regenerate the golden file");
    let rec = sample_recording();
    let frf = sample_frf();
    for (name, bytes) in &files {
        // The committed file is what the writer writes today (so pyuff's record is about it).
        let committed = std::fs::read(data(&format!("uff/written_by_modalkit/{name}"))).unwrap();
        assert!(
            committed == *bytes,
            "{name} changed: regenerate and rerun the golden script"
        );
        let sets = by_pyuff[name].as_array().unwrap();
        let single = name.contains("single");
        let rel = if single && name.contains("ascii") {
            5e-6
        } else if single {
            6e-8
        } else if name.contains("ascii") {
            5e-12
        } else {
            1e-15
        };
        let funcs: Vec<&Value> = sets.iter().filter(|s| s["type"] == 58).collect();
        if name.starts_with("time") {
            assert_eq!(sets[0]["type"], 151);
            assert_eq!(sets[1]["type"], 164);
            assert_eq!(funcs.len(), 2);
            for (k, f) in funcs.iter().enumerate() {
                assert_eq!(f["func_type"], 1);
                assert_eq!(f["id1"].as_str().unwrap(), rec.channels[k].name);
                assert_eq!(
                    f["ordinate_axis_units_lab"].as_str().unwrap(),
                    rec.channels[k].unit
                );
                close(f["abscissa_inc"].as_f64().unwrap(), 1.0 / 256.0, 5e-6, name);
                let d = &f["data"];
                for (j, i) in d["indices"].as_array().unwrap().iter().enumerate() {
                    let i = i.as_u64().unwrap() as usize;
                    let want = rec.channels[k].samples[i];
                    let got = d["re"][j].as_f64().unwrap();
                    assert!(
                        (got - want).abs() <= rel * want.abs() + 1e-12,
                        "{name} [{i}]"
                    );
                }
            }
            assert_eq!(funcs[1]["rsp_node"], 7);
            assert_eq!(funcs[1]["rsp_dir"], -2);
        } else if name.starts_with("frf") {
            assert_eq!(funcs.len(), 2);
            assert_eq!(funcs[0]["func_type"], 4);
            assert_eq!(funcs[1]["func_type"], 6);
            assert_eq!(funcs[0]["orddenom_axis_units_lab"], "N");
            let d = &funcs[0]["data"];
            for (j, i) in d["indices"].as_array().unwrap().iter().enumerate() {
                let i = i.as_u64().unwrap() as usize;
                let want = frf.outputs[0].h1[i];
                let got =
                    Complex64::new(d["re"][j].as_f64().unwrap(), d["im"][j].as_f64().unwrap());
                assert!(
                    (got - want).norm() <= rel * 2.0 * want.norm() + 1e-12,
                    "{name} [{i}]"
                );
            }
            let c = &funcs[1]["data"];
            for (j, i) in c["indices"].as_array().unwrap().iter().enumerate() {
                let i = i.as_u64().unwrap() as usize;
                let want = frf.outputs[0].coherence[i];
                close(c["re"][j].as_f64().unwrap(), want, rel, name);
            }
        } else {
            let types: Vec<i64> = sets.iter().map(|s| s["type"].as_i64().unwrap()).collect();
            assert_eq!(types, vec![151, 164, 15, 82, 55, 55]);
            let (modes, _) = sample_modes();
            for (k, m) in modes.modes.iter().enumerate() {
                let s = &sets[4 + k];
                close(s["freq"].as_f64().unwrap(), m.frequency_hz, 5e-6, name);
                close(s["modal_damp_vis"].as_f64().unwrap(), m.zeta, 5e-6, name);
                let r3 = nums(&s["r3_re"]);
                for (i, ns) in m.shape.iter().enumerate() {
                    close(r3[i], ns.values[2].re, 5e-6, name);
                }
            }
            assert_eq!(nums(&sets[3]["nodes"]), vec![1.0, 2.0, 3.0]);
        }
    }
}

#[test]
fn modalkit_files_read_back_by_modalkit() {
    for (name, bytes) in modalkit_written() {
        let f = uff::parse(&bytes, &name, &ParseOptions::default()).unwrap();
        assert!(f.warnings.is_empty(), "{name}: {:?}", f.warnings);
        if name.starts_with("time") {
            let (r, _) = f.recording(&name).unwrap();
            let want = sample_recording();
            assert_eq!(r.sample_rate_hz, 256.0, "{name}");
            assert_eq!(r.channels[0].name, "force");
            assert_eq!(r.channels[1].name, "acc tip");
            assert_eq!(r.channels[1].unit, "m/s^2");
            let rel = if name.contains("double") { 5e-12 } else { 5e-6 };
            for (a, b) in r.channels.iter().zip(&want.channels) {
                for (x, y) in a.samples.iter().zip(&b.samples) {
                    assert!((x - y).abs() <= rel * y.abs() + 1e-12, "{name}: {x} vs {y}");
                }
            }
        } else if name.starts_with("frf") {
            let r = f.frf_result(&name).unwrap();
            let want = sample_frf();
            assert_eq!(r.input_name, "force");
            assert_eq!(r.input_unit, "N");
            assert_eq!(r.outputs[0].name, "acc1");
            assert_eq!(r.averages, 5);
            assert_eq!(r.frequency_hz.len(), 33);
            assert!((r.sample_rate_hz - 128.0).abs() < 1e-9);
            for (a, b) in r.outputs[0].h1.iter().zip(&want.outputs[0].h1) {
                assert!((a - b).norm() <= 1e-5 * b.norm() + 1e-12, "{name}");
            }
        } else {
            let m = f.mode_set();
            assert_eq!(m.modes.len(), 2);
            assert_eq!(f.geometry().nodes.len(), 3);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Lenient input (committed files of our own making, tests/data/uff/lenient/).

fn lenient(name: &str) -> UffFile {
    parse_file(&data(&format!("uff/lenient/{name}")))
}

fn only_function(f: &UffFile) -> &Function {
    let fs: Vec<&Function> = f.functions().map(|(f, _)| f).collect();
    assert_eq!(fs.len(), 1);
    fs[0]
}

#[test]
fn lenient_values_run_together() {
    let f = lenient("run_together.uff");
    let (re, _) = re_im(only_function(&f));
    assert_eq!(re, vec![-1.5e-2, -2.25e-2, 1.0e3, 4.0, -5.0e-7, 6.0, 7.0]);
}

#[test]
fn lenient_fortran_d_exponents() {
    let f = lenient("d_exponents.uff");
    let (re, _) = re_im(only_function(&f));
    assert_eq!(re, vec![1.5e2, -2.5e-1, 3.0, 4.0e10]);
    let u = f.units();
    assert_eq!(u.code, 5);
    assert_eq!(u.length, 1000.0);
}

#[test]
fn lenient_crlf_line_ends() {
    let f = lenient("crlf.uff");
    let func = only_function(&f);
    assert_eq!(func.id[0], "crlf record");
    let (re, _) = re_im(func);
    assert_eq!(re, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]);
}

#[test]
fn lenient_non_ascii_id_lines() {
    let f = lenient("non_ascii_id.uff");
    let func = only_function(&f);
    // Latin-1 bytes (0xB5 micro, 0xFC u-umlaut) and UTF-8 both survive.
    assert_eq!(func.id[0], "Beschleunigung \u{fc}ber Tr\u{e4}ger");
    assert_eq!(func.id[1], "\u{b5}m/s\u{b2} sensor");
    let (rec, _) = f.recording("x").unwrap();
    assert!(rec.channels[0].name.starts_with("Beschleunigung"));
}

#[test]
fn lenient_short_last_lines() {
    let f = lenient("short_last_line.uff");
    let func = only_function(&f);
    assert_eq!(func.len(), 8);
    let (re, im) = re_im(func);
    assert_eq!(re[7], 15.0);
    assert_eq!(im[7], -16.0);
}

#[test]
fn lenient_unknown_datasets_are_skipped_with_a_warning() {
    let f = lenient("unknown_dataset.uff");
    assert_eq!(f.functions().count(), 1);
    let w: Vec<&str> = f.warnings.iter().map(|w| w.message.as_str()).collect();
    assert_eq!(f.warnings.len(), 2, "{w:?}");
    assert!(
        w[0].contains("dataset 2414") && w[0].contains("line 1"),
        "{w:?}"
    );
    assert!(
        w[1].contains("dataset 1858") && w[1].contains("line 22"),
        "{w:?}"
    );
    assert!(f.warnings.iter().all(|w| w.code == "uff-unknown-dataset"));
}

// ---------------------------------------------------------------------------------------------
// Bad input: errors naming dataset and line (or byte offset).

fn good_58() -> String {
    let mut s = String::from("    -1\n    58\nbad test\nNONE\nNONE\nNONE\nNONE\n");
    s.push_str(
        "    1         0    0         0 NONE               1   3 NONE               0   0\n",
    );
    s.push_str("         4         4         1  0.00000E+00  1.00000E-03  0.00000E+00\n");
    s.push_str("        17    0    0    0 Time                 s                   \n");
    s.push_str("        12    0    0    0 Acceleration         m/s^2               \n");
    s.push_str("         0    0    0    0 NONE                 NONE                \n");
    s.push_str("         0    0    0    0 NONE                 NONE                \n");
    s.push_str("  1.00000000000E+00  2.00000000000E+00  3.00000000000E+00  4.00000000000E+00\n");
    s.push_str("    -1\n");
    s
}

fn parse_err(bytes: &[u8]) -> String {
    let e = uff::parse(bytes, "bad.uff", &ParseOptions::default()).unwrap_err();
    assert!(
        matches!(e, IoError::Line { .. } | IoError::Invalid { .. }),
        "{e:?}"
    );
    assert!(e.hint().is_some(), "{e}");
    e.to_string()
}

#[test]
fn good_58_parses() {
    let f = uff::parse(good_58().as_bytes(), "ok.uff", &ParseOptions::default()).unwrap();
    let (rec, _) = f.recording("ok.uff").unwrap();
    assert_eq!(rec.sample_rate_hz, 1000.0);
    assert_eq!(rec.channels[0].samples, vec![1.0, 2.0, 3.0, 4.0]);
    assert_eq!(rec.channels[0].name, "bad test 1+Z");
}

#[test]
fn truncated_dataset_is_an_error_naming_dataset_and_line() {
    let s = good_58().replace(
        "  1.00000000000E+00  2.00000000000E+00  3.00000000000E+00  4.00000000000E+00\n",
        "  1.00000000000E+00  2.00000000000E+00\n",
    );
    let m = parse_err(s.as_bytes());
    assert!(
        m.contains("dataset 58") && m.contains("line 14") && m.contains("truncated"),
        "{m}"
    );
    // Cut off in the middle: no closing delimiter.
    let cut = &good_58()[..good_58().len() - 20];
    let m = parse_err(cut.as_bytes());
    assert!(m.contains("dataset 58") && m.contains("-1"), "{m}");
}

#[test]
fn missing_delimiter_is_an_error() {
    // Two datasets, the first without its closing -1: the second's lines are extra data.
    let g = good_58();
    let first = g.trim_end_matches("    -1\n");
    let s = format!("{first}{g}");
    let m = parse_err(s.as_bytes());
    assert!(m.contains("dataset 58") && m.contains("delimiter"), "{m}");
}

#[test]
fn text_in_a_number_field_is_an_error_naming_line_and_column() {
    let s = good_58().replace(
        "         4         4         1",
        "         4      four         1",
    );
    let m = parse_err(s.as_bytes());
    assert!(
        m.contains("dataset 58") && m.contains("line 9") && m.contains("column 11"),
        "{m}"
    );
    assert!(m.contains("four"), "{m}");
}

#[test]
fn zero_abscissa_increment_is_an_error() {
    let s = good_58().replace("1.00000E-03", "0.00000E+00");
    let m = parse_err(s.as_bytes());
    assert!(
        m.contains("dataset 58") && m.contains("line 9") && m.contains("increment"),
        "{m}"
    );
}

fn good_58b() -> Vec<u8> {
    let rec = sample_recording();
    let mut b = Vec::new();
    write::write_recording(
        &rec,
        &write::WriteOptions {
            binary: true,
            double: true,
        },
        &mut b,
    )
    .unwrap();
    b
}

#[test]
fn binary_byte_count_past_the_end_is_an_error_with_byte_offset() {
    let b = good_58b();
    let text = String::from_utf8_lossy(&b).to_string();
    let pos = text.find("         328").expect("byte count field");
    let mut bad = b.clone();
    bad[pos..pos + 12].copy_from_slice(b"    99999999");
    let m = parse_err(&bad);
    assert!(
        m.contains("dataset 58") && m.contains("byte offset") && m.contains("runs past the end"),
        "{m}"
    );
    // Truncated binary data.
    let cut = &b[..b.len() - 200];
    let m = parse_err(cut);
    assert!(m.contains("dataset 58") && m.contains("byte offset"), "{m}");
}

#[test]
fn big_endian_58b_is_read() {
    let mut s = String::from(
        "    -1\n    58b     2     2          11          16     0     0           0           0\nbe\nNONE\nNONE\nNONE\nNONE\n",
    );
    s.push_str(
        "    1         0    0         0 NONE               1   3 NONE               0   0\n",
    );
    s.push_str("         4         2         1  0.00000E+00  5.00000E-01  0.00000E+00\n");
    for _ in 0..4 {
        s.push_str("         0    0    0    0 NONE                 NONE                \n");
    }
    let mut b = s.into_bytes();
    b.extend_from_slice(&1.25f64.to_be_bytes());
    b.extend_from_slice(&(-3.5f64).to_be_bytes());
    b.extend_from_slice(b"    -1\n");
    let f = uff::parse(&b, "be.uff", &ParseOptions::default()).unwrap();
    let (r, _) = f.recording("be.uff").unwrap();
    assert_eq!(r.channels[0].samples, vec![1.25, -3.5]);
    assert_eq!(r.sample_rate_hz, 2.0);
}

#[test]
fn skip_bad_datasets_keeps_the_good_ones_with_a_warning() {
    let bad = good_58().replace(
        "         4         4         1",
        "         4      four         1",
    );
    let s = format!("{bad}{}", good_58());
    let f = uff::parse(
        s.as_bytes(),
        "mixed.uff",
        &ParseOptions {
            skip_bad_datasets: true,
        },
    )
    .unwrap();
    assert_eq!(f.functions().count(), 1);
    assert_eq!(f.warnings.len(), 1);
    assert_eq!(f.warnings[0].code, "uff-dataset-skipped");
    assert!(f.warnings[0].message.contains("line 1"));
}

// ---------------------------------------------------------------------------------------------
// Property tests: any bytes give a result or an error, never a panic.

mod props {
    use super::*;

    fn seeds() -> Vec<Vec<u8>> {
        let mut v = vec![good_58().into_bytes(), good_58b()];
        for (_, b) in modalkit_written().into_iter().take(3) {
            v.push(b);
        }
        v.push(std::fs::read(data("uff/written_by_pyuff/geometry_modes.uff")).unwrap());
        v
    }

    fn no_panic(bytes: &[u8]) {
        for skip in [false, true] {
            if let Ok(f) = uff::parse(
                bytes,
                "p.uff",
                &ParseOptions {
                    skip_bad_datasets: skip,
                },
            ) {
                let _ = f.recording("p.uff");
                let _ = f.frf_result("p.uff");
                let _ = f.geometry();
                let _ = f.mode_set();
            }
        }
    }

    fn run(cases: u32) {
        common::bytes::never_panics(&seeds(), b"", b"    -1\n    58b", cases, no_panic);
    }

    #[test]
    fn random_and_mutated_bytes_never_panic() {
        run(2000);
    }

    #[test]
    #[ignore]
    fn random_and_mutated_bytes_never_panic_long() {
        run(100_000);
    }
}

#[test]
fn frf_out_uff_feeds_modes_with_the_same_modes() {
    let dir = tempfile::tempdir().unwrap();
    let rec = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/hammer_3dof.csv");
    let (a_uff, a_csv) = (dir.path().join("a.uff"), dir.path().join("a.csv"));
    for out in [&a_uff, &a_csv] {
        let o = modalkit(&[
            "frf",
            rec.to_str().unwrap(),
            "--input",
            "1",
            "--output",
            "2",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let modes = |p: &Path| -> Value {
        let o = modalkit(&["modes", "--json", p.to_str().unwrap()]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let (u, c) = (modes(&a_uff), modes(&a_csv));
    let (mu, mc) = (
        u["modes"].as_array().unwrap(),
        c["modes"].as_array().unwrap(),
    );
    assert_eq!(mu.len(), 3);
    assert_eq!(mu.len(), mc.len());
    for (a, b) in mu.iter().zip(mc) {
        // Record 7 holds the line spacing as E13.5 (6 digits), so lines and modes agree to
        // about 1e-6 relative, far below their uncertainty.
        close(
            a["frequency_hz"].as_f64().unwrap(),
            b["frequency_hz"].as_f64().unwrap(),
            1e-5,
            "f",
        );
        close(
            a["zeta"].as_f64().unwrap(),
            b["zeta"].as_f64().unwrap(),
            1e-4,
            "zeta",
        );
    }
    // `modes --out FILE.uff`: one dataset 55 per mode, frequency, damping and shape as reported
    // (peak picking and LSCF).
    for method in ["peak", "lscf"] {
        let m_uff = dir.path().join(format!("modes_{method}.uff"));
        let o = modalkit(&[
            "modes",
            "--json",
            a_uff.to_str().unwrap(),
            "--method",
            method,
            "--out",
            m_uff.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let doc: Value = serde_json::from_slice(&o.stdout).unwrap();
        let set = parse_file(&m_uff).mode_set();
        let reported = doc["modes"].as_array().unwrap();
        assert!(!reported.is_empty(), "{method}");
        assert_eq!(set.modes.len(), reported.len(), "{method}");
        for (m, r) in set.modes.iter().zip(reported) {
            close(
                m.frequency_hz,
                r["frequency_hz"].as_f64().unwrap(),
                5e-6,
                "f",
            );
            close(m.zeta, r["zeta"].as_f64().unwrap(), 5e-6, "zeta");
            let shape = r["shape"].as_array().unwrap();
            assert_eq!(m.shape.len(), shape.len());
            // Peak picking gives real shapes (normal modes, analysis type 2); LSCF's are complex
            // and written as complex modes (type 3), with the complex values reported.
            assert_eq!(m.complex, method == "lscf", "{method}");
            for (k, (n, c)) in m.shape.iter().zip(shape).enumerate() {
                // Outputs without a node in their name are nodes 1, 2, ... in +Z.
                assert_eq!(n.node, k as i64 + 1);
                let (re, im) = if m.complex {
                    let z = &c["complex"];
                    (z["re"].as_f64().unwrap(), z["im"].as_f64().unwrap())
                } else {
                    (c["value"].as_f64().unwrap(), 0.0)
                };
                let tol = 5e-6 * re.hypot(im) + 1e-12;
                assert!((n.values[2].re - re).abs() <= tol, "{re}");
                assert!((n.values[2].im - im).abs() <= tol, "{im}");
            }
        }
    }
    // pyuff-written FRFs feed modes too.
    let p = data("uff/written_by_pyuff/frf_ascii_double.uff");
    let m = modes(&p);
    let f = m["modes"][0]["frequency_hz"].as_f64().unwrap();
    assert!((f - 40.0).abs() < 2.5, "{f}");
}

#[test]
fn convert_csv_to_uff_and_back_keeps_the_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/hammer_3dof.csv");
    let (orig, _) = io::read(&src, &ReadOptions::default()).unwrap();
    for (flags, rel) in [
        (&[][..], 5e-12),
        (&["--uff-binary"][..], 0.0),
        (&["--uff-single"][..], 5e-6),
        (&["--uff-binary", "--uff-single"][..], 6e-8),
    ] {
        let u = dir.path().join(format!("x{}.uff", flags.join("")));
        let c = dir.path().join(format!("x{}.csv", flags.join("")));
        let mut args = vec!["convert", src.to_str().unwrap(), u.to_str().unwrap()];
        args.extend_from_slice(flags);
        let o = modalkit(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let o = modalkit(&["convert", u.to_str().unwrap(), c.to_str().unwrap()]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let (back, _) = io::read(&c, &ReadOptions::default()).unwrap();
        assert_eq!(back.sample_rate_hz, orig.sample_rate_hz, "{flags:?}");
        assert_eq!(back.channels.len(), orig.channels.len());
        for (a, b) in back.channels.iter().zip(&orig.channels) {
            assert_eq!(a.name, b.name);
            assert_eq!(a.unit, b.unit);
            for (x, y) in a.samples.iter().zip(&b.samples) {
                assert!(
                    (x - y).abs() <= rel * y.abs() + 1e-300,
                    "{flags:?}: {x} vs {y}"
                );
            }
        }
    }
    // FRF CSV <-> UFF 58.
    let frf_csv = dir.path().join("h.csv");
    let o = modalkit(&[
        "frf",
        src.to_str().unwrap(),
        "--input",
        "1",
        "--output",
        "2,3",
        "--out",
        frf_csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let frf_uff = dir.path().join("h.uff");
    let o = modalkit(&[
        "convert",
        frf_csv.to_str().unwrap(),
        frf_uff.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let back = dir.path().join("h2.csv");
    let o = modalkit(&["convert", frf_uff.to_str().unwrap(), back.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let a = FrfResult::read_csv(&frf_csv).unwrap();
    let b = FrfResult::read_csv(&back).unwrap();
    assert_eq!(a.outputs.len(), 2);
    assert_eq!(b.outputs.len(), 2);
    assert_eq!(a.input_name, b.input_name);
    for (x, y) in a.outputs.iter().zip(&b.outputs) {
        assert_eq!(x.name, y.name);
        for (p, q) in x.h1.iter().zip(&y.h1) {
            assert!((p - q).norm() <= 5e-12 * p.norm() * 2.0 + 1e-300);
        }
    }
}
