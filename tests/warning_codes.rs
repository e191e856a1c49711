//! One warning code, one constant, one line of documentation. Scans the library's sources:
//!
//! - every code is a `pub const NAME: &str = "code";` in a module's `codes.rs` (`frf::codes`,
//!   `io::codes`, ...), defined once, and nowhere else;
//! - no warning, finding or check is built with a string literal for its code, no code (or
//!   hit-log reason) is set or compared with a literal: the sites name the constant;
//! - docs/json.md's table of codes lists every code once, with its constant's path;
//! - a code is built at one site (one text), unless [`SEVERAL_SITES`] says why it has more.

mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Codes built at more than one site, and why their texts differ (different conditions under
/// one code, not the same condition in other words). A code not listed here must be built at
/// one site: give a condition said in two places one function (as `spectral::nperseg_reduced`).
const SEVERAL_SITES: &[(&str, &str)] = &[
    (
        "CLIPPING",
        "flat tops, and samples at the given sensor range: two tests",
    ),
    (
        "CLOSELY_SPACED_MODES",
        "the same text, pushed on both modes of the pair",
    ),
    ("DEAD_CHANNEL", "a channel without samples, and a flat one"),
    (
        "FEW_SAMPLES_PER_CYCLE",
        "the check's finding (band edge) and damping's (the mode analysed, its peak fits)",
    ),
    (
        "FREQUENCY_SHIFT",
        "against a baseline (modes --compare), and against the other points (campaign)",
    ),
    (
        "FS_TOO_LOW",
        "band at fs/2 (error), band in the anti-alias roll-off (warning)",
    ),
    (
        "HALF_POWER_FEW_LINES",
        "lines of an FRF's band, and resolution cells of a decay record's spectrum",
    ),
    (
        "HITS_REJECTED",
        "the FRF's warning, and the campaign check that replaces it, with reasons and times",
    ),
    (
        "HIT_BANDWIDTH",
        "the FRF's text, and the report's, reworded against the modes it found",
    ),
    (
        "NO_MODAL_FIT",
        "no complete FRF set, non-finite FRFs, and both fits failing: three causes",
    ),
    (
        "NO_MODES",
        "peak picking found no peak, LSCF no stable pole cluster",
    ),
    (
        "NON_UNIFORM_SAMPLING",
        "the CSV reader's time column, the UFF reader's abscissa, the check's finding",
    ),
    (
        "UFF_BYTE_COUNT",
        "the data read by the count, or up to the delimiter when the count overruns it",
    ),
    (
        "UFF_DATASET_SKIPPED",
        "a dataset whose opening delimiter is missing, and one that fails to read",
    ),
];

/// Where a code is defined or used: `file:line`.
type Sites = BTreeMap<String, Vec<String>>;

/// What the scan of the sources found.
#[derive(Default)]
struct Scan {
    /// Code -> (constant's path, `file:line`) of each definition in a `codes.rs`.
    defined: BTreeMap<String, Vec<(String, String)>>,
    /// Code -> `file:line` of a code-like `pub const` documented as a warning outside a
    /// `codes.rs`.
    stray: Sites,
    /// `file:line: code` of each string literal at a construction or comparison site.
    literals: Vec<String>,
    /// Constant name -> `file:line` of each site that builds a warning with it.
    built: Sites,
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("the directory is readable") {
        let path = entry.expect("a directory entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// A warning code: lower-case words joined by `-` (`fs-override`, `clipping`).
fn is_code(text: &str) -> bool {
    !text.is_empty()
        && text.split('-').all(|w| {
            !w.is_empty()
                && w.chars()
                    .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit())
        })
        && text.starts_with(|c: char| c.is_ascii_lowercase())
}

/// The string literal at the start of `text` (after blanks), if it is one.
fn leading_literal(text: &str) -> Option<&str> {
    let rest = text.trim_start().strip_prefix('"')?;
    let end = rest.find('"')?;
    Some(&rest[..end])
}

/// The constant name at the start of `text` (after blanks) when it is a path through a
/// `codes` module (`codes::X`, `super::codes::X`, `crate::io::codes::X`).
fn leading_constant(text: &str) -> Option<&str> {
    let t = text.trim_start();
    let len = t
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == ':'))
        .unwrap_or(t.len());
    let path = &t[..len];
    let name = path.strip_prefix("codes::").or_else(|| {
        let at = path.find("::codes::")?;
        Some(&path[at + "::codes::".len()..])
    })?;
    (!name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_'))
    .then_some(name)
}

/// `src/frf/codes.rs` -> `frf::codes`.
fn module_path(file: &str) -> String {
    file.trim_start_matches("src/")
        .trim_end_matches(".rs")
        .replace('/', "::")
}

/// The source outside comment lines, as one string, and the offset where each line starts.
fn code_text(text: &str) -> (String, Vec<usize>) {
    let mut code = String::new();
    let mut starts = Vec::new();
    for line in text.lines() {
        starts.push(code.len());
        if !line.trim_start().starts_with("//") {
            code.push_str(line);
        }
        code.push('\n');
    }
    (code, starts)
}

/// Scans one source file (`file` is its path from the crate root, e.g. `src/io/codes.rs`).
fn scan_file(file: &str, text: &str, scan: &mut Scan) {
    let lines: Vec<&str> = text.lines().collect();
    let (code, starts) = code_text(text);
    let at_line = |at: usize| format!("{file}:{}", starts.partition_point(|&s| s <= at));
    let in_codes = file.ends_with("/codes.rs");
    for (k, line) in lines.iter().enumerate() {
        let t = line.trim_start();
        let Some(rest) = t.strip_prefix("pub const ") else {
            continue;
        };
        let Some((name, value)) = rest.split_once(": &str = ") else {
            continue;
        };
        let Some(lit) = leading_literal(value).filter(|l| is_code(l)) else {
            continue;
        };
        let site = format!("{file}:{}", k + 1);
        if in_codes {
            let path = format!("{}::{name}", module_path(file));
            scan.defined
                .entry(lit.to_string())
                .or_default()
                .push((path, site));
        } else {
            let doc: String = lines[..k]
                .iter()
                .rev()
                .take_while(|l| l.trim_start().starts_with("///"))
                .map(|l| l.to_ascii_lowercase())
                .collect();
            if doc.contains("warning") || doc.contains("finding") || doc.contains("code") {
                scan.stray.entry(lit.to_string()).or_default().push(site);
            }
        }
    }
    if in_codes {
        return;
    }
    let builders = ["Warning::new(", "Finding::new(", "Check::new("];
    let comparisons = [
        ".code == ",
        ".code != ",
        ".code.as_str() == ",
        "code: ",
        "with_code(",
        ".reason == ",
        ".reason != ",
        ".reason = ",
        "reason: ",
    ];
    for needle in builders.iter().chain(&comparisons) {
        let mut from = 0;
        while let Some(i) = code[from..].find(needle) {
            let at = from + i + needle.len();
            let blanks = code[at..].len() - code[at..].trim_start().len();
            if let Some(lit) = leading_literal(&code[at..]).filter(|l| is_code(l)) {
                scan.literals
                    .push(format!("{}: {needle}\"{lit}\"", at_line(at + blanks)));
            } else if builders.contains(needle)
                && let Some(name) = leading_constant(&code[at..])
            {
                scan.built
                    .entry(name.to_string())
                    .or_default()
                    .push(at_line(at + blanks));
            }
            from = at;
        }
    }
}

/// The rows of docs/json.md's "Warning codes" table: (code, constant's path), in order.
fn documented_codes(doc: &str) -> Vec<(String, String)> {
    let section = doc
        .split("\n## Warning codes")
        .nth(1)
        .expect("docs/json.md has a '## Warning codes' section");
    let section = section.split("\n## ").next().unwrap_or(section);
    section
        .lines()
        .filter_map(|l| {
            let mut cells = l.strip_prefix('|')?.split('|').map(str::trim);
            let code = cells.next()?.strip_prefix('`')?.strip_suffix('`')?;
            let path = cells.next()?.strip_prefix('`')?.strip_suffix('`')?;
            is_code(code).then(|| (code.to_string(), path.to_string()))
        })
        .collect()
}

fn scan_sources() -> Scan {
    let root = common::root();
    let mut files = Vec::new();
    rust_files(&root.join("src"), &mut files);
    if root.join("python/src").is_dir() {
        rust_files(&root.join("python/src"), &mut files);
    }
    files.sort();
    let mut scan = Scan::default();
    for f in files {
        let text = std::fs::read_to_string(&f).expect("a source file");
        let name = f.strip_prefix(&root).unwrap_or(&f).display().to_string();
        scan_file(&name, &text, &mut scan);
    }
    scan
}

/// The failures of one scan against the docs table, one line each (empty when all is well).
fn problems(scan: &Scan, documented: &[(String, String)]) -> Vec<String> {
    let mut out = Vec::new();
    for (code, defs) in &scan.defined {
        if defs.len() > 1 {
            let at: Vec<String> = defs.iter().map(|(p, s)| format!("{p} ({s})")).collect();
            out.push(format!(
                "`{code}` is defined more than once: {}",
                at.join(", ")
            ));
        }
    }
    let mut names = BTreeMap::new();
    for (path, _) in scan.defined.values().flatten() {
        let name = path.rsplit("::").next().unwrap_or(path);
        *names.entry(name.to_string()).or_insert(0) += 1;
    }
    for (name, n) in &names {
        if *n > 1 {
            out.push(format!(
                "the constant name {name} is used in {n} codes modules"
            ));
        }
    }
    for (code, at) in &scan.stray {
        out.push(format!(
            "`{code}` is defined outside a codes.rs ({}): move it into its module's codes.rs",
            at.join(", ")
        ));
    }
    for site in &scan.literals {
        out.push(format!(
            "a literal code at {site}: use the codes:: constant"
        ));
    }
    let mut seen: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
    for (code, path) in documented {
        seen.entry(code).or_default().push(path);
    }
    for (code, paths) in &seen {
        if paths.len() > 1 {
            out.push(format!("docs/json.md lists `{code}` {} times", paths.len()));
        }
        match scan.defined.get(*code) {
            None => out.push(format!(
                "docs/json.md lists `{code}`, which no codes.rs defines"
            )),
            Some(defs) if defs.iter().all(|(p, _)| p != paths[0]) => out.push(format!(
                "docs/json.md gives `{code}` the constant `{}`; it is `{}`",
                paths[0], defs[0].0
            )),
            Some(_) => {}
        }
    }
    for (code, defs) in &scan.defined {
        if !seen.contains_key(code.as_str()) {
            out.push(format!(
                "`{code}` ({}, {}) is missing from docs/json.md's table of warning codes",
                defs[0].0, defs[0].1
            ));
        }
    }
    let listed: BTreeSet<&str> = SEVERAL_SITES.iter().map(|(n, _)| *n).collect();
    for (name, at) in &scan.built {
        if at.len() > 1 && !listed.contains(name.as_str()) {
            out.push(format!(
                "{name} is built at {} sites ({}): one function for its one text, or say why in \
                 SEVERAL_SITES",
                at.len(),
                at.join(", ")
            ));
        }
    }
    for name in listed {
        if scan.built.get(name).is_none_or(|at| at.len() < 2) {
            out.push(format!(
                "SEVERAL_SITES lists {name}, built at one site or none"
            ));
        }
    }
    out
}

#[test]
fn each_warning_code_is_one_constant_used_everywhere_and_documented_once() {
    let scan = scan_sources();
    assert!(
        scan.defined.len() > 90,
        "the scan found only {} codes: {:?}",
        scan.defined.len(),
        scan.defined.keys()
    );
    let doc = std::fs::read_to_string(common::root().join("docs/json.md")).unwrap();
    let found = problems(&scan, &documented_codes(&doc));
    assert!(found.is_empty(), "{}", found.join("\n"));
}

/// The scanner itself, on planted files: a code defined twice, a code defined outside a
/// codes.rs, literals at construction and comparison sites (not in comments), a code built at
/// two sites, and a docs table that misses one code and misnames another's constant.
#[test]
fn the_scan_finds_planted_faults() {
    let codes_a = "\
//! Codes.
/// The thing.
pub const THING: &str = \"the-thing\";
/// Another.
pub const OTHER: &str = \"other\";
pub use crate::b::codes::TWICE;
";
    let codes_b = "\
/// Again.
pub const AGAIN: &str = \"the-thing\";
/// Built twice.
pub const TWICE: &str = \"twice\";
";
    let user = "\
/// Warning: stray.
pub const STRAY: &str = \"stray-code\";
pub const PATH: &str = \"not-a-code-doc\";
fn f() {
    // Warning::new(\"in-a-comment\", \"ignored\")
    let a = Warning::new(
        \"literal\",
        \"over lines\",
    );
    let b = Warning::new(code, \"not a literal\");
    let c = Warning::new(super::codes::TWICE, \"one\");
    let d = Check::new(crate::b::codes::TWICE, Severity::Info, \"two\".into(), None, None);
    let e = Finding::new(codes::OTHER, Severity::Info, None, m, h, v);
    if w.code == \"compared\" || w.code != codes::OTHER {}
    let cand = Candidate { code: \"candidate\".into() };
    report.with_code(\"looked-up\");
    hit.reason = \"hit-reason\".into();
    let r = Rejected { reason: \"a sentence, not a code\".into() };
}
";
    let mut scan = Scan::default();
    scan_file("src/a/codes.rs", codes_a, &mut scan);
    scan_file("src/b/codes.rs", codes_b, &mut scan);
    scan_file("src/a/user.rs", user, &mut scan);
    assert_eq!(
        scan.defined.keys().map(String::as_str).collect::<Vec<_>>(),
        ["other", "the-thing", "twice"]
    );
    assert_eq!(
        scan.defined["the-thing"],
        [
            (
                "a::codes::THING".to_string(),
                "src/a/codes.rs:3".to_string()
            ),
            (
                "b::codes::AGAIN".to_string(),
                "src/b/codes.rs:2".to_string()
            ),
        ]
    );
    assert_eq!(scan.stray.keys().collect::<Vec<_>>(), ["stray-code"]);
    assert_eq!(
        scan.literals,
        [
            "src/a/user.rs:7: Warning::new(\"literal\"",
            "src/a/user.rs:14: .code == \"compared\"",
            "src/a/user.rs:15: code: \"candidate\"",
            "src/a/user.rs:16: with_code(\"looked-up\"",
            "src/a/user.rs:17: .reason = \"hit-reason\"",
        ]
    );
    assert_eq!(
        scan.built["TWICE"],
        ["src/a/user.rs:11", "src/a/user.rs:12"]
    );
    assert_eq!(scan.built["OTHER"], ["src/a/user.rs:13"]);

    let doc = "x\n## Warning codes\n\n| code | constant | meaning |\n|---|---|---|\n\
               | `the-thing` | `a::codes::THING` | t |\n| `other` | `a::codes::WRONG` | o |\n\n\
               ## Next\n| `twice` | `b::codes::TWICE` | n |\n";
    let listed = documented_codes(doc);
    assert_eq!(
        listed,
        [
            ("the-thing".to_string(), "a::codes::THING".to_string()),
            ("other".to_string(), "a::codes::WRONG".to_string()),
        ]
    );
    let found = problems(&scan, &listed);
    let expect = [
        "`the-thing` is defined more than once",
        "`stray-code` is defined outside a codes.rs",
        "a literal code at src/a/user.rs:7",
        "a literal code at src/a/user.rs:16",
        "docs/json.md gives `other` the constant `a::codes::WRONG`; it is `a::codes::OTHER`",
        "`twice` (b::codes::TWICE, src/b/codes.rs:4) is missing from docs/json.md",
        "TWICE is built at 2 sites",
    ];
    for e in expect {
        assert!(
            found.iter().any(|f| f.contains(e)),
            "expected a problem containing {e:?} in:\n{}",
            found.join("\n")
        );
    }
}
