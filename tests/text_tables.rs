//! The text tables the CLI prints are locked byte for byte: each case's stdout (without
//! `--json`) on the example data must equal its file in tests/text/. The same files are what
//! the Python package's `Result.summary()` is checked against (python/tests/test_summary.py),
//! so the library's `modalkit::text`, the CLI and Python cannot drift apart silently.
//! `UPDATE_TEXT=case1,case2 cargo test --test text_tables` rewrites the named files (`1`: all),
//! only for a change of the text that is meant.

mod common;

/// Case name (the file tests/text/NAME.txt) and the command line, run in the crate root.
const CASES: &[(&str, &str)] = &[
    ("psd_example_vtb", "psd data/vtb_impact_case1.csv"),
    (
        "frf_example_hammer",
        "frf data/hammer_3dof.csv --input force --output all",
    ),
    (
        "modes_example_hammer",
        "modes data/hammer_3dof.csv --input force --output all",
    ),
    ("damping_example_decay", "damping data/decay_sdof.csv"),
    (
        "check_example_decay",
        "check data/decay_sdof.csv --time-domain",
    ),
    ("autocorr_example_decay", "autocorr data/decay_sdof.csv"),
    (
        "alias_below_nyquist_bits",
        "alias --freq 120 --fs 1000 --bits 16 --full-scale 10",
    ),
];

#[test]
fn text_tables_equal_their_files() {
    let update = std::env::var("UPDATE_TEXT").ok();
    let wants_update = |case: &str| match update.as_deref() {
        None | Some("") | Some("0") => false,
        Some("1") => true,
        Some(list) => list.split(',').any(|c| c.trim() == case),
    };
    let dir = common::root().join("tests/text");
    let mut failures = Vec::new();
    for (case, line) in CASES {
        let args: Vec<&str> = line.split_whitespace().collect();
        let out = common::modalkit(&args);
        let (code, stdout, stderr) = common::outcome(&out);
        assert_eq!(code, 0, "{case}: `modalkit {line}` failed: {stderr}");
        let path = dir.join(format!("{case}.txt"));
        if wants_update(case) {
            std::fs::write(&path, &out.stdout).expect("tests/text is writable");
            continue;
        }
        let want = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("{}: {e} (UPDATE_TEXT={case} writes it)", path.display()));
        if stdout != want {
            failures.push(format!(
                "{case}: `modalkit {line}` printed\n{stdout}\ninstead of {}:\n{want}",
                path.display()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn every_text_file_has_a_case() {
    let dir = common::root().join("tests/text");
    for entry in std::fs::read_dir(&dir).expect("tests/text exists") {
        let name = entry.expect("a directory entry").file_name();
        let name = name.to_string_lossy();
        let case = name.strip_suffix(".txt").unwrap_or(&name);
        assert!(
            CASES.iter().any(|(c, _)| *c == case),
            "tests/text/{name} has no case in tests/text_tables.rs"
        );
    }
}
