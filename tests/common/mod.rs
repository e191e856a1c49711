//! Helpers shared by the integration tests (`mod common;` in a test file).
//!
//! Not every test file uses every helper.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub mod bytes;

/// The crate's root directory (where `data/` and `tests/data/` are).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A file under `tests/data/real/vtb_analyzer_impact/`.
pub fn vtb(name: &str) -> PathBuf {
    root()
        .join("tests/data/real/vtb_analyzer_impact")
        .join(name)
}

/// A file under the example data folder `data/`.
pub fn example(name: &str) -> PathBuf {
    root().join("data").join(name)
}

/// Runs the `modalkit` binary with `args` in `dir` and returns its output.
pub fn modalkit_in(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_modalkit"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the modalkit binary runs")
}

/// Runs the `modalkit` binary with `args` in the crate root.
pub fn modalkit(args: &[&str]) -> Output {
    modalkit_in(args, &root())
}

/// The exit code, stdout and stderr of a run (-1 when it ended by a signal).
pub fn outcome(out: &Output) -> (i32, String, String) {
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Stdout of a run as its one JSON document, whatever the exit code (`--strict` runs end 1).
pub fn json_doc(out: &Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "stdout is not one JSON document ({e}): {}",
            String::from_utf8_lossy(&out.stdout)
        )
    })
}

/// Stdout of a run that must have succeeded, as its one JSON document.
pub fn json_ok(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    json_doc(out)
}

/// A golden file under `tests/golden/` (written by the committed generator scripts).
pub fn golden(name: &str) -> serde_json::Value {
    let path = root().join("tests/golden").join(name);
    serde_json::from_str(&std::fs::read_to_string(&path).expect("the golden file is committed"))
        .expect("the golden file is JSON")
}

/// A JSON array of numbers as floats.
pub fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

/// Writes a recording as the CSV modalkit writes (the tests' synthesized records on disk).
pub fn write_csv(rec: &modalkit::Recording, path: &Path) {
    let mut f = std::fs::File::create(path).expect("a file in the test's folder");
    modalkit::io::write_csv(rec, &mut f).expect("the CSV is written");
}

/// MAC of two real shapes, (a.b)^2 / (a.a b.b): written out here so that tests do not check
/// the library's shapes with the library's own MAC.
pub fn mac(a: &[f64], b: &[f64]) -> f64 {
    let ab: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
    let aa: f64 = a.iter().map(|x| x * x).sum();
    let bb: f64 = b.iter().map(|x| x * x).sum();
    ab * ab / (aa * bb)
}

/// Writes `toml` as `test.toml` in `dir`, runs `campaign test.toml -o OUT --json` there, checks
/// that it succeeded and that stdout equals the folder's report.json, and returns the document.
pub fn run_campaign(dir: &Path, toml: &str, out: &str) -> serde_json::Value {
    std::fs::write(dir.join("test.toml"), toml).unwrap();
    let o = modalkit_in(&["campaign", "test.toml", "-o", out, "--json"], dir);
    assert!(
        o.status.success(),
        "campaign failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let saved: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join(out).join("report.json")).unwrap()).unwrap();
    assert_eq!(doc, saved, "stdout and report.json differ");
    doc
}
