//! LabVIEW Measurement (.lvm) files: the committed files of tests/data/lvm (written by
//! make_lvm.py from analytic functions, so the expected values are recomputed here), every
//! command reading an LVM, `convert` to and from LVM, bad input, and never a panic.

mod common;

use std::path::{Path, PathBuf};

use modalkit::io::{self, ReadOptions};
use serde_json::Value;

fn lvm(name: &str) -> PathBuf {
    common::root().join("tests/data/lvm").join(name)
}

fn read(name: &str) -> (modalkit::Recording, Vec<modalkit::Warning>) {
    io::read(&lvm(name), &ReadOptions::default()).unwrap()
}

// The functions make_lvm.py prints with 6 decimals.
fn force(i: usize) -> f64 {
    10.0 * (0.3 * i as f64).sin()
}

fn acc(i: usize) -> f64 {
    0.5 * (0.45 * i as f64).cos() + 0.01 * (i % 7) as f64
}

/// Values printed with 6 decimals are within half a unit of the last digit.
fn assert_printed(got: &[f64], want: impl Fn(usize) -> f64, what: &str) {
    for (i, g) in got.iter().enumerate() {
        assert!(
            (g - want(i)).abs() <= 5.0e-7 + 1e-12,
            "{what}[{i}]: {g} vs {}",
            want(i)
        );
    }
}

#[test]
fn one_x_column_tab_decimal_point() {
    let (rec, w) = read("one_x_column.lvm");
    assert!(w.is_empty(), "{w:?}");
    assert_eq!(rec.sample_rate_hz, 51200.0);
    assert_eq!(rec.source.format, "lvm");
    assert_eq!(rec.len(), 64);
    let names: Vec<_> = rec.channels.iter().map(|c| c.label()).collect();
    assert_eq!(names, ["Force [N]", "Acceleration [g]"]);
    assert_printed(&rec.channels[0].samples, force, "force");
    assert_printed(&rec.channels[1].samples, acc, "acc");
    let meta = |k: &str| {
        rec.metadata
            .iter()
            .find(|(key, _)| key == k)
            .map(|(_, v)| v.clone())
    };
    assert_eq!(meta("date").as_deref(), Some("2026/12/18"));
    assert_eq!(meta("operator").as_deref(), Some("h16"));
}

#[test]
fn decimal_comma_without_x_values() {
    let (rec, w) = read("decimal_comma_no_x.lvm");
    assert!(w.is_empty(), "{w:?}");
    // Delta_X 3,906250E-5 s.
    assert_eq!(rec.sample_rate_hz, 25600.0);
    assert_eq!(rec.len(), 40);
    // `(Trigger)` is not the unit (Y_Unit_Label is), so it stays in the name; Volts is V.
    assert_eq!(rec.channels[0].name, "Excitation (Trigger)");
    assert_eq!(rec.channels[0].unit, "V");
    assert_eq!(rec.channels[1].unit, "m/s^2");
    assert_printed(&rec.channels[0].samples, force, "force");
    assert_printed(&rec.channels[1].samples, acc, "acc");
}

#[test]
fn one_x_column_per_channel() {
    let (rec, w) = read("multi_x_columns.lvm");
    assert!(w.is_empty(), "{w:?}");
    assert_eq!(rec.sample_rate_hz, 4000.0);
    let names: Vec<_> = rec.channels.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["ax", "ay", "az"]);
    assert!(rec.channels.iter().all(|c| c.unit == "g"));
    assert_printed(&rec.channels[0].samples, acc, "ax");
    assert_printed(&rec.channels[1].samples, |i| -acc(i), "ay");
    // az is printed from 2 acc, so within half a unit of its own last digit.
    assert_printed(&rec.channels[2].samples, |i| 2.0 * acc(i), "az");
}

#[test]
fn ni_rounded_steps_give_51200_over_31() {
    // Delta_X says 0.000605 s (1652.9 Hz) and the stamps step 0.000605 / 0.000606 s; only the
    // span of the 4096 stamps pins the rate: 51200/31 S/s, not 1652 or 1653 Hz.
    let (rec, w) = read("rate_51200_over_31.lvm");
    assert!(w.is_empty(), "{w:?}");
    assert!(
        (rec.sample_rate_hz - 51200.0 / 31.0).abs() < 1e-9,
        "{}",
        rec.sample_rate_hz
    );
    assert_printed(&rec.channels[0].samples, acc, "acc");
    // The CSV reader gives the same rate from the same time column.
    let text = std::fs::read_to_string(lvm("rate_51200_over_31.lvm")).unwrap();
    let mut csv = String::from("time[s],acc[g]\n");
    for l in text
        .lines()
        .skip_while(|l| !l.starts_with("X_Value"))
        .skip(1)
    {
        csv.push_str(&l.replace('\t', ","));
        csv.push('\n');
    }
    let (c, cw) = io::read_bytes(csv.into_bytes(), "ni.csv", &ReadOptions::default()).unwrap();
    assert!(cw.is_empty(), "{cw:?}");
    assert_eq!(c.sample_rate_hz, rec.sample_rate_hz);
}

#[test]
fn whole_hertz_float32_time_still_snaps() {
    // A time column accumulated in float32 at 1280 Hz (like the vtb record) drifts by parts in
    // 1e4 and still reads as 1280 Hz.
    let mut csv = String::from("time[s],a\n");
    let mut t = 0f32;
    for i in 0..4096 {
        csv.push_str(&format!("{t:.8},{}\n", i % 5));
        t += 1.0 / 1280.0;
    }
    let (c, _) = io::read_bytes(csv.into_bytes(), "f32.csv", &ReadOptions::default()).unwrap();
    assert_eq!(c.sample_rate_hz, 1280.0);
}

#[test]
fn two_segments_are_one_record() {
    let (rec, w) = read("two_segments_comma.lvm");
    assert!(w.is_empty(), "{w:?}");
    assert_eq!(rec.sample_rate_hz, 1000.0);
    assert_eq!(rec.len(), 40);
    assert_printed(&rec.channels[0].samples, force, "force");
    assert_printed(&rec.channels[1].samples, acc, "acc");
    // A second segment that does not start where the first ends is joined with a warning.
    let text = std::fs::read_to_string(lvm("two_segments_comma.lvm")).unwrap();
    let moved = text.replace("X0,2.0000000000000000E-02", "X0,5.0000000000000000E-02");
    assert_ne!(moved, text);
    let (_, w) = io::read_bytes(moved.into_bytes(), "m.lvm", &ReadOptions::default()).unwrap();
    assert!(
        w.iter()
            .any(|w| w.code == "lvm-segment-gap" && w.message.contains("30.0 samples")),
        "{w:?}"
    );
    // Segments of other channels cannot be one record.
    let other = text
        .replacen("X_Value,force,acc", "X_Value,force,acc2", 2)
        .replacen("X_Value,force,acc2", "X_Value,force,acc", 1);
    let e = io::read_bytes(other.into_bytes(), "o.lvm", &ReadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("line 44"), "{e}");
}

#[test]
fn empty_channel_comment_column_and_latin1_units() {
    let (rec, w) = read("empty_channel_latin1.lvm");
    assert_eq!(w.len(), 1, "{w:?}");
    assert_eq!(w[0].code, "lvm-empty-channel");
    assert!(w[0].message.contains("Untitled"));
    assert_eq!(rec.sample_rate_hz, 10.0);
    assert_eq!(rec.channels.len(), 2);
    // The heading's `(MPa)` is the unit Y_Unit_Label gives: it leaves the name.
    assert_eq!(rec.channels[0].label(), "Pressure ABS. [MPa]");
    assert_eq!(rec.channels[1].label(), "Temperature [°C]");
    assert_printed(&rec.channels[0].samples, |i| 1.5 + 0.01 * i as f64, "p");
    assert_printed(&rec.channels[1].samples, |i| 20.0 + 0.1 * i as f64, "T");
}

fn lvm_text(delta_x: &str, rows: &[&str], heading: &str) -> String {
    let mut s = String::from(
        "LabVIEW Measurement\t\nWriter_Version\t2\nSeparator\tTab\nDecimal_Separator\t.\nX_Columns\tNo\n***End_of_Header***\t\n\t\nChannels\t1\t\nSamples\t3\t\nY_Unit_Label\tg\t\nX_Dimension\tTime\t\nX0\t0.0E+0\t\n",
    );
    s.push_str(&format!(
        "Delta_X\t{delta_x}\t\n***End_of_Header***\t\t\n{heading}\n"
    ));
    for r in rows {
        s.push_str(r);
        s.push('\n');
    }
    s
}

/// The library names the setting (`` `fs` ``); the CLI shows its flag in the warning, on stderr
/// and in `--json` alike.
#[test]
fn cli_shows_the_rate_warning_with_its_flag() {
    let dir = tempfile::tempdir().unwrap();
    let text = lvm_text("0.000605", &["\t1", "\t2", "\t3"], "X_Value\ta\tComment");
    std::fs::write(dir.path().join("c.lvm"), text).unwrap();
    let out = common::modalkit_in(&["info", "c.lvm"], dir.path());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("warning: lvm-rate-imprecise:") && err.contains("pass --fs HZ"),
        "{err}"
    );
    let out = common::modalkit_in(&["info", "c.lvm", "--json"], dir.path());
    let doc = common::json_ok(&out);
    let w = &doc["warnings"][0];
    assert_eq!(w["code"], "lvm-rate-imprecise");
    let message = w["message"].as_str().unwrap();
    assert!(
        message.contains("pass --fs HZ") && !message.contains('`'),
        "{message}"
    );
}

#[test]
fn coarse_delta_x_without_stamps_is_said() {
    let text = lvm_text("0.000605", &["\t1", "\t2", "\t3"], "X_Value\ta\tComment");
    let (rec, w) = io::read_bytes(text.into_bytes(), "c.lvm", &ReadOptions::default()).unwrap();
    assert_eq!(rec.sample_rate_hz, 1653.0);
    assert!(
        w.iter()
            .any(|w| w.code == "lvm-rate-imprecise" && w.message.contains("`fs`")),
        "{w:?}"
    );
    // --fs settles it, without a warning about the rate.
    let text = lvm_text("0.000605", &["\t1", "\t2", "\t3"], "X_Value\ta\tComment");
    let opts = ReadOptions {
        fs: Some(51200.0 / 31.0),
        ..ReadOptions::default()
    };
    let (rec, _) = io::read_bytes(text.into_bytes(), "c.lvm", &opts).unwrap();
    assert_eq!(rec.sample_rate_hz, 51200.0 / 31.0);
}

fn run_err(name: &str, text: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join(name);
    std::fs::write(&p, text).unwrap();
    let out = common::modalkit(&["info", p.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2), "{name}");
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(err.contains("error:") && err.contains("hint:"), "{err}");
    err
}

#[test]
fn bad_input_names_the_line_and_exits_2() {
    let e = run_err(
        "text.lvm",
        &lvm_text("0.001", &["\t1", "\tabc", "\t3"], "X_Value\ta\tComment"),
    );
    assert!(
        e.contains("line 17, column 2 ('a'): 'abc' is not a number"),
        "{e}"
    );
    let e = run_err(
        "zero.lvm",
        &lvm_text("0.000000", &["\t1"], "X_Value\ta\tComment"),
    );
    assert!(e.contains("line 13") && e.contains("Delta_X"), "{e}");
    let e = run_err(
        "nodx.lvm",
        &lvm_text("", &["\t1", "\t2"], "X_Value\ta\tComment"),
    );
    assert!(e.contains("no sample rate") && e.contains("--fs"), "{e}");
    let e = run_err(
        "noheading.lvm",
        &lvm_text("0.001", &["\t1", "\t2"], "\t0.5"),
    );
    assert!(e.contains("line 15") && e.contains("heading row"), "{e}");
    let e = run_err(
        "hole.lvm",
        &lvm_text(
            "0.001",
            &["\t1\t1", "\t2", "\t3\t3"],
            "X_Value\ta\tb\tComment",
        ),
    );
    assert!(e.contains("line 17, column 3 ('b')"), "{e}");
    let e = run_err(
        "truncated.lvm",
        "LabVIEW Measurement\t\nSeparator\tTab\nDecimal_Separator\t.\n",
    );
    assert!(e.contains("line 3") && e.contains("End_of_Header"), "{e}");
    let e = run_err(
        "seg.lvm",
        "LabVIEW Measurement\t\n***End_of_Header***\t\nChannels\t1\nDelta_X\t0.1\n",
    );
    assert!(e.contains("line 3") && e.contains("segment header"), "{e}");
    let e = run_err("other.lvm", "time,a\n0,1\n");
    assert!(
        e.contains("line 1") && e.contains("LabVIEW Measurement"),
        "{e}"
    );
    let e = run_err(
        "sep.lvm",
        "LabVIEW Measurement\t\nSeparator\tSemicolon\n***End_of_Header***\t\n",
    );
    assert!(e.contains("line 2") && e.contains("Separator"), "{e}");
}

fn ok(args: &[&str]) -> std::process::Output {
    let out = common::modalkit(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn convert_to_and_from_lvm_keeps_names_units_rate_and_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let src = common::example("hammer_3dof.csv");
    let (orig, _) = io::read(&src, &ReadOptions::default()).unwrap();
    let l = dir.path().join("h.lvm");
    ok(&["convert", s(&src), s(&l)]);
    let (rec, w) = io::read(&l, &ReadOptions::default()).unwrap();
    assert!(w.is_empty(), "{w:?}");
    assert_eq!(rec.sample_rate_hz, orig.sample_rate_hz);
    for (a, b) in rec.channels.iter().zip(&orig.channels) {
        assert_eq!(a.label(), b.label());
        // Shortest round-trip numbers: exactly the same f64 values.
        assert_eq!(a.samples, b.samples);
    }
    // LVM -> UFF (binary, double) -> LVM -> CSV: still the same numbers.
    let u = dir.path().join("h.uff");
    let l2 = dir.path().join("h2.lvm");
    let c = dir.path().join("h2.csv");
    ok(&["convert", s(&l), s(&u), "--uff-binary"]);
    ok(&["convert", s(&u), s(&l2)]);
    ok(&["convert", s(&l2), s(&c)]);
    let (back, _) = io::read(&c, &ReadOptions::default()).unwrap();
    assert_eq!(back.sample_rate_hz, orig.sample_rate_hz);
    for (a, b) in back.channels.iter().zip(&orig.channels) {
        assert_eq!(a.label(), b.label());
        assert_eq!(a.samples, b.samples);
    }
    // An existing output is not replaced without --force.
    let out = common::modalkit(&["convert", s(&src), s(&l)]);
    assert_eq!(out.status.code(), Some(2));
    ok(&["convert", s(&src), s(&l), "--force"]);
}

#[test]
fn every_command_reads_lvm() {
    let dir = tempfile::tempdir().unwrap();
    let json = |args: &[&str]| -> Value {
        let mut a = args.to_vec();
        a.push("--json");
        let mut v: Value = serde_json::from_slice(&ok(&a).stdout).unwrap();
        // The input (path, hash) and the format it was read as differ; nothing else may.
        v.as_object_mut().unwrap().remove("input");
        v.as_object_mut().unwrap().remove("inputs");
        if let Some(settings) = v.get_mut("settings").and_then(Value::as_object_mut) {
            settings.remove("format");
        }
        if let Some(hits) = v.get_mut("hits").and_then(Value::as_array_mut) {
            for h in hits {
                h.as_object_mut().unwrap().remove("source");
            }
        }
        v
    };
    for (file, cmd) in [
        ("hammer_3dof.csv", &["info"][..]),
        ("hammer_3dof.csv", &["psd", "--channel", "2"][..]),
        ("hammer_3dof.csv", &["check"][..]),
        (
            "hammer_3dof.csv",
            &["frf", "--input", "1", "--output", "2,3"][..],
        ),
        ("decay_sdof.csv", &["damping"][..]),
    ] {
        let src = common::example(file);
        let l = dir.path().join(file.replace(".csv", ".lvm"));
        if !l.exists() {
            ok(&["convert", s(&src), s(&l)]);
        }
        let mut a = cmd.to_vec();
        a.insert(1, s(&l));
        let mut from_lvm = json(&a);
        a[1] = s(&src);
        let mut from_csv = json(&a);
        if cmd[0] == "info" {
            // Format, description, metadata and settings say lvm or csv; the numbers may not
            // differ.
            assert_eq!(from_lvm["format"], "lvm");
            let keep = |v: &Value| {
                [
                    "channels",
                    "sample_rate_hz",
                    "samples",
                    "duration_s",
                    "warnings",
                ]
                .map(|k| v[k].clone())
            };
            (from_lvm, from_csv) = (
                Value::from(keep(&from_lvm).to_vec()),
                Value::from(keep(&from_csv).to_vec()),
            );
        }
        assert_eq!(from_lvm, from_csv, "{cmd:?}");
    }
    let rep = dir.path().join("rep");
    ok(&[
        "report",
        s(&dir.path().join("hammer_3dof.lvm")),
        "-o",
        s(&rep),
    ]);
    let doc: Value =
        serde_json::from_slice(&std::fs::read(rep.join("report.json")).unwrap()).unwrap();
    // The recording and its channel summary both say LVM (the summary once said CSV).
    assert_eq!(doc["recordings"][0]["format"], "lvm");
    assert_eq!(doc["recordings"][0]["channels"]["format"], "lvm");
}

// ---------------------------------------------------------------------------------------------
// Property tests: any bytes give a result or an error, never a panic.

mod props {
    use super::*;

    fn seeds() -> Vec<Vec<u8>> {
        let mut v: Vec<Vec<u8>> = [
            "one_x_column.lvm",
            "decimal_comma_no_x.lvm",
            "multi_x_columns.lvm",
            "two_segments_comma.lvm",
            "empty_channel_latin1.lvm",
        ]
        .iter()
        .map(|n| std::fs::read(lvm(n)).unwrap())
        .collect();
        v.push(
            lvm_text(
                "0.000605",
                &["\t1\t1", "\t2\t2", "\t3\t3"],
                "X_Value\ta\tb\tComment",
            )
            .into_bytes(),
        );
        v
    }

    fn no_panic(bytes: &[u8]) {
        let _ = io::lvm::parse(bytes, "p.lvm", None);
        let _ = io::lvm::parse(bytes, "p.lvm", Some(1000.0));
    }

    fn run(cases: u32) {
        common::bytes::never_panics(
            &seeds(),
            b"\t\n,.-E0*",
            b"LabVIEW Measurement\t\n",
            cases,
            no_panic,
        );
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
