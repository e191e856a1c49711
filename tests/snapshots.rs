//! JSON snapshots of every command on the example data (`data/`) and the real records
//! (`tests/data/real/`): the `--json` document of each case in [`CASES`] is compared with
//! `tests/snapshots/<case>.json`.
//!
//! What is compared, and how exactly:
//! - `sha256` and `modalkit_version` values are masked (`"<masked>"`); the temporary folder a
//!   case writes into is replaced by `<tmp>` wherever it appears.
//! - Every string, boolean, null and the structure (keys, array lengths) must be equal.
//! - Single numbers must agree to 1e-15 relative (a few ulps: only the last bit that
//!   serde_json's float parser may round differently when it reads a rewritten number).
//! - Arrays of more than [`DIGEST_OVER`] scalars are stored as a digest (length, an FNV-1a hash
//!   of every element's JSON text, and first/last/min/max/sum/sum of squares so a failure says
//!   how much changed). The hash makes these comparisons exact: one changed bit in one element
//!   fails the test.
//!
//! Refreshing a snapshot deliberately (a change that is meant to change a command's output):
//!
//! ```text
//! UPDATE_SNAPSHOTS=1 cargo test --test snapshots
//! git diff tests/snapshots/      # read what changed, and say why in the commit message
//! ```
//!
//! `UPDATE_SNAPSHOTS=1` rewrites every snapshot from the current output (and creates missing
//! ones); `UPDATE_SNAPSHOTS=psd_vtb,frf_hammer` rewrites only the named cases. A case whose
//! snapshot file is missing fails without it.

mod common;

use serde_json::{Map, Value, json};
use std::path::PathBuf;

/// Arrays with more scalar elements than this are stored as a digest.
const DIGEST_OVER: usize = 64;
/// Relative tolerance for single numbers (see the module docs).
const REL_TOL: f64 = 1e-15;

const VTB: &str = "tests/data/real/vtb_analyzer_impact";
const OP: &str = "tests/data/real/pyuff_operational_4ch/operational_4ch.wav";

/// (case name, command line). `{tmp}` is a fresh temporary folder for files a case writes.
/// Paths are relative to the crate root, where the binary runs.
const CASES: &[(&str, &str)] = &[
    // info
    ("info_example_vtb_csv", "info data/vtb_impact_case1.csv"),
    (
        "info_example_vtb_wav",
        "info data/vtb_impact_case1.wav --names chan1,chan2 --units V,V",
    ),
    ("info_example_hammer", "info data/hammer_3dof.csv"),
    ("info_example_decay", "info data/decay_sdof.csv"),
    ("info_real_vtb_case2_wav", "info {VTB}/case2_time.wav"),
    ("info_real_operational", "info {OP}"),
    // psd
    ("psd_example_vtb", "psd data/vtb_impact_case1.csv"),
    (
        "psd_example_hammer_cross",
        "psd data/hammer_3dof.csv --cross",
    ),
    (
        "psd_example_decay_median",
        "psd data/decay_sdof.csv --average median --window flattop --scaling spectrum",
    ),
    (
        "psd_real_vtb_case2",
        "psd {VTB}/case2_time.csv --nperseg 512 --detrend linear",
    ),
    ("psd_real_operational", "psd {OP}"),
    // autocorr
    ("autocorr_example_decay", "autocorr data/decay_sdof.csv"),
    (
        "autocorr_example_vtb_coeff",
        "autocorr data/vtb_impact_case1.csv --normalization coeff --max-lag 0.5",
    ),
    (
        "autocorr_real_operational",
        "autocorr {OP} --channel 1,3 --normalization unbiased --max-lag 0.2",
    ),
    // spectrogram
    (
        "spectrogram_example_vtb",
        "spectrogram data/vtb_impact_case1.csv --channel 2",
    ),
    (
        "spectrogram_example_hammer",
        "spectrogram data/hammer_3dof.csv --channel acc1 --nperseg 256",
    ),
    (
        "spectrogram_real_operational",
        "spectrogram {OP} --channel 2 --nperseg 4096",
    ),
    // check
    ("check_example_vtb", "check data/vtb_impact_case1.csv"),
    ("check_example_hammer", "check data/hammer_3dof.csv"),
    (
        "check_example_decay",
        "check data/decay_sdof.csv --time-domain",
    ),
    ("check_real_vtb_case2", "check {VTB}/case2_time.wav"),
    ("check_real_operational", "check {OP}"),
    (
        "check_real_operational_maxfreq",
        "check {OP} --max-freq 1500 --sensor-range 50",
    ),
    // alias
    ("alias_900_at_1000", "alias --freq 900 --fs 1000"),
    (
        "alias_below_nyquist_bits",
        "alias --freq 120 --fs 1000 --bits 16 --full-scale 10",
    ),
    // frf
    (
        "frf_example_hammer",
        "frf data/hammer_3dof.csv --input force --output all",
    ),
    (
        "frf_example_hammer_h2_exp",
        "frf data/hammer_3dof.csv --input force --output acc1,acc3 --estimator h2 --window force-exponential",
    ),
    (
        "frf_example_hammer_mobility",
        "frf data/hammer_3dof.csv --input force --output acc2 --form mobility --modes-hz 19,43,61,300",
    ),
    (
        "frf_example_vtb",
        "frf data/vtb_impact_case1.csv --input chan1 --output chan2",
    ),
    (
        "frf_real_vtb_case1_wav",
        "frf {VTB}/case1_time.wav --input 1 --output 2",
    ),
    (
        "frf_example_hammer_random",
        "frf data/hammer_3dof.csv --input force --output acc1 --nperseg 1024",
    ),
    // damping
    ("damping_example_decay", "damping data/decay_sdof.csv"),
    (
        "damping_example_decay_mass",
        "damping data/decay_sdof.csv --mass 2 --stiffness 80000 --cycles 5",
    ),
    (
        "damping_example_hammer_band",
        "damping data/hammer_3dof.csv --channel acc1 --start 0.21 --end 2.8 --band 15:25",
    ),
    (
        "damping_example_hammer_all_modes",
        "damping data/hammer_3dof.csv --channel acc1 --start 0.21 --end 2.8 --all-modes",
    ),
    (
        "damping_real_vtb",
        "damping {VTB}/case1_time.csv --channel chan2",
    ),
    // oma (the Python bindings' oma is compared with these)
    ("oma_real_operational_ssi", "oma {OP} --method ssi"),
    (
        "oma_real_operational_efdd",
        "oma {OP} --nperseg 4096 --band 20:1000",
    ),
    // modes
    (
        "modes_example_hammer",
        "modes data/hammer_3dof.csv --input force --output all",
    ),
    (
        "modes_example_hammer_sum",
        "modes data/hammer_3dof.csv --input force --output acc1,acc2 --indicator sum --fmax 100 --max-modes 2",
    ),
    (
        "modes_example_vtb",
        "modes data/vtb_impact_case1.csv --input chan1 --output chan2",
    ),
    (
        "modes_real_vtb_case1_wav",
        "modes {VTB}/case1_time.wav --input 1 --output 2 --window force-exponential",
    ),
    (
        "modes_example_hammer_lscf",
        "modes data/hammer_3dof.csv --input force --output all --method lscf",
    ),
    (
        "modes_uff_frf",
        "modes tests/data/uff/written_by_modalkit/frf_ascii_double.uff",
    ),
    (
        "modes_uff_frf_lscf",
        "modes tests/data/uff/written_by_modalkit/frf_ascii_double.uff --method lscf --orders 2:20",
    ),
    // model
    (
        "model_sdof",
        "model sdof --mass 2 --stiffness 80000 --zeta 0.02",
    ),
    (
        "model_sdof_damping",
        "model sdof --mass 1 --stiffness 1000 --damping 3",
    ),
    (
        "model_mdof",
        "model mdof --mass 2,0;0,1 --stiffness 3000,-1000;-1000,1000 --zeta 0.01,0.02",
    ),
    (
        "model_mdof_damping",
        "model mdof --mass 1,0,0;0,1,0;0,0,1 --stiffness 2,-1,0;-1,2,-1;0,-1,1 --damping 0.1,0,0;0,0.1,0;0,0,0.1",
    ),
    // synth
    (
        "synth_tone",
        "synth tone --freq 10,25 --amplitude 1,0.5 --duration 1 --fs 200 -o {tmp}/tone.csv",
    ),
    (
        "synth_chirp",
        "synth chirp --f0 1 --f1 50 --duration 2 --fs 500 --sweep log -o {tmp}/chirp.wav",
    ),
    (
        "synth_noise",
        "synth noise --rms 0.5 --band 10:40 --duration 1 --fs 200 --seed 7 -o {tmp}/noise.csv",
    ),
    (
        "synth_decay",
        "synth decay --freq 12 --zeta 0.03 --duration 2 --fs 400 --noise 0.001 -o {tmp}/decay.csv",
    ),
    (
        "synth_hammer",
        "synth hammer --masses 2,1.5,1 --springs 120000,80000,50000 --zeta 0.02,0.015,0.01 --hits 3 --double-hit 2:0.008:0.6 --fs 1024 -o {tmp}/hammer.csv",
    ),
    (
        "synth_random",
        "synth random --masses 1,1 --springs 10000,10000 --zeta 0.02 --duration 4 --fs 512 -o {tmp}/random.wav",
    ),
    (
        "synth_tone_phase_bits",
        "synth tone --freq 5,12 --phase 90 --fs 50 --duration 0.5 --bits 12 --noise 0.01 --name v --unit V -o {tmp}/t.csv",
    ),
    (
        "synth_chirp_linear_int16",
        "synth chirp --f0 2 --f1 20 --duration 1 --fs 100 --encoding int16 -o {tmp}/c.wav",
    ),
    (
        "synth_noise_white_float32",
        "synth noise --rms 2 --duration 0.5 --fs 100 --encoding float32 --name acc --unit g -o {tmp}/w.wav",
    ),
    (
        "synth_decay_velocity",
        "synth decay --freq 5 --zeta 0.05 --mass 2 --x0 0 --v0 0.1 --kind velocity --duration 1 --fs 100 -o {tmp}/d.csv",
    ),
    (
        "synth_hammer_sdof_wav",
        "synth hammer --freq 20 --zeta 0.01 --hits 2 --spacing 1.5 --force-range 90 --response-range 50 --kind velocity --force-noise 0.01 --response-noise 0.001 --bits 16 --variation 0 --pulse 0.003 --fs 256 -o {tmp}/h.wav",
    ),
    (
        "synth_random_band",
        "synth random --masses 1,1 --springs 10000,10000,10000 --zeta 0.02,0.03 --hit 2 --response 1 --kind displacement --band 5:60 --force-rms 3 --duration 2 --fs 256 -o {tmp}/r.csv",
    ),
    // report (report.json on stdout)
    ("report_example", "report -o {tmp}/report --json"),
    (
        "report_real_vtb_case1",
        "report {VTB}/case1_time.csv -o {tmp}/report --json",
    ),
    (
        "report_real_operational",
        "report {OP} -o {tmp}/report --json",
    ),
];

#[test]
fn every_command_json_equals_its_snapshot() {
    let update = std::env::var("UPDATE_SNAPSHOTS").ok();
    let wants_update = |case: &str| match update.as_deref() {
        None | Some("") | Some("0") => false,
        Some("1") => true,
        Some(list) => list.split(',').any(|c| c.trim() == case),
    };
    let dir = snapshot_dir();
    let mut failures = Vec::new();
    for (case, line) in CASES {
        let got = match run_case(line) {
            Ok(v) => v,
            Err(e) => {
                failures.push(format!("{case}: {e}"));
                continue;
            }
        };
        let path = dir.join(format!("{case}.json"));
        if wants_update(case) {
            let text = serde_json::to_string_pretty(&got).unwrap() + "\n";
            std::fs::write(&path, text).unwrap();
            continue;
        }
        let want: Value = match std::fs::read_to_string(&path) {
            Ok(text) => serde_json::from_str(&text).unwrap(),
            Err(_) => {
                failures.push(format!(
                    "{case}: no snapshot {} (run with UPDATE_SNAPSHOTS={case} to create it)",
                    path.display()
                ));
                continue;
            }
        };
        let mut diffs = Vec::new();
        compare(&want, &got, String::from("$"), &mut diffs);
        if !diffs.is_empty() {
            let n = diffs.len();
            diffs.truncate(20);
            failures.push(format!(
                "{case} ({line}): {n} difference(s)\n    {}",
                diffs.join("\n    ")
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} snapshot(s) differ (UPDATE_SNAPSHOTS=1 refreshes them; see tests/snapshots.rs):\n{}",
        failures.len(),
        CASES.len(),
        failures.join("\n")
    );
}

#[test]
fn every_snapshot_file_has_a_case() {
    let names: Vec<String> = std::fs::read_dir(snapshot_dir())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter_map(|e| e.file_name().into_string().ok())
        .filter_map(|n| n.strip_suffix(".json").map(str::to_owned))
        .collect();
    for name in &names {
        assert!(
            CASES.iter().any(|(c, _)| c == name),
            "tests/snapshots/{name}.json has no case in tests/snapshots.rs: delete it"
        );
    }
}

fn snapshot_dir() -> PathBuf {
    common::root().join("tests/snapshots")
}

/// Runs one case and returns its masked, digested JSON.
fn run_case(line: &str) -> Result<Value, String> {
    let tmp = tempfile::tempdir().unwrap();
    let tmp_str = tmp.path().to_str().unwrap().to_owned();
    let args: Vec<String> = line
        .split_whitespace()
        .map(|a| {
            a.replace("{VTB}", VTB)
                .replace("{OP}", OP)
                .replace("{tmp}", &tmp_str)
        })
        .collect();
    let mut argv: Vec<&str> = args.iter().map(String::as_str).collect();
    if !argv.contains(&"--json") {
        argv.push("--json");
    }
    argv.push("--quiet");
    let out = common::modalkit_in(&argv, &common::root());
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    if out.status.code() != Some(0) {
        return Err(format!(
            "exit {:?}\n{}",
            out.status.code(),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let stdout = stdout.replace(&tmp_str, "<tmp>");
    let value: Value = serde_json::from_str(&stdout)
        .map_err(|e| format!("stdout is not one JSON document: {e}"))?;
    Ok(normalize(value))
}

/// Masks volatile fields and replaces long scalar arrays by digests.
fn normalize(value: Value) -> Value {
    match value {
        Value::Object(map) => {
            let mut out = Map::new();
            for (k, v) in map {
                let v = if k == "sha256" || k == "modalkit_version" {
                    Value::String("<masked>".into())
                } else {
                    normalize(v)
                };
                out.insert(k, v);
            }
            Value::Object(out)
        }
        Value::Array(items) => {
            let scalar = items
                .iter()
                .all(|v| !matches!(v, Value::Array(_) | Value::Object(_)));
            if scalar && items.len() > DIGEST_OVER {
                digest(&items)
            } else {
                Value::Array(items.into_iter().map(normalize).collect())
            }
        }
        other => other,
    }
}

fn digest(items: &[Value]) -> Value {
    // FNV-1a over the JSON text of each element, separated by ','.
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for (i, v) in items.iter().enumerate() {
        if i > 0 {
            hash = fnv(hash, b",");
        }
        hash = fnv(hash, serde_json::to_string(v).unwrap().as_bytes());
    }
    let nums: Vec<f64> = items.iter().filter_map(Value::as_f64).collect();
    let (mut min, mut max, mut sum, mut sum_sq) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0.0);
    for &x in &nums {
        min = min.min(x);
        max = max.max(x);
        sum += x;
        sum_sq += x * x;
    }
    let stat = |x: f64| {
        if nums.is_empty() {
            Value::Null
        } else {
            json!(x)
        }
    };
    json!({ "array_digest": {
        "len": items.len(),
        "fnv1a64": format!("{hash:016x}"),
        "numbers": nums.len(),
        "first": &items[..4],
        "last": &items[items.len() - 4..],
        "min": stat(min),
        "max": stat(max),
        "sum": stat(sum),
        "sum_sq": stat(sum_sq),
    }})
}

fn fnv(mut hash: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        hash ^= u64::from(b);
        hash = hash.wrapping_mul(0x0100_0000_01b3);
    }
    hash
}

fn compare(want: &Value, got: &Value, at: String, diffs: &mut Vec<String>) {
    match (want, got) {
        (Value::Object(w), Value::Object(g)) => {
            for (k, wv) in w {
                match g.get(k) {
                    Some(gv) => compare(wv, gv, format!("{at}.{k}"), diffs),
                    None => diffs.push(format!("{at}.{k}: missing")),
                }
            }
            for k in g.keys().filter(|k| !w.contains_key(*k)) {
                diffs.push(format!("{at}.{k}: new field"));
            }
        }
        (Value::Array(w), Value::Array(g)) => {
            if w.len() != g.len() {
                diffs.push(format!("{at}: length {} -> {}", w.len(), g.len()));
            }
            for (i, (wv, gv)) in w.iter().zip(g).enumerate() {
                compare(wv, gv, format!("{at}[{i}]"), diffs);
            }
        }
        (Value::Number(w), Value::Number(g)) => {
            let (w, g) = (w.as_f64().unwrap(), g.as_f64().unwrap());
            let close = (w - g).abs() <= REL_TOL * w.abs().max(g.abs());
            if !close {
                diffs.push(format!("{at}: {w:e} -> {g:e}"));
            }
        }
        _ => {
            if want != got {
                diffs.push(format!("{at}: {want} -> {got}"));
            }
        }
    }
}
