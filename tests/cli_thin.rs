//! The command-line program only translates (issue 15): src/cli reaches the library through
//! the command layer and the front-end helpers, never an analysis module, and stays small.
//!
//! A reviewer's check made a test: every `modalkit::` path in src/cli (outside its unit tests)
//! starts with one of [`ALLOWED`], and the CLI's lines stay within [`MAX_LINES`].

use std::path::Path;

mod common;

/// What the CLI may name, and why.
const ALLOWED: [(&str, &str); 11] = [
    ("commands", "requests in, outputs out: every command's work"),
    (
        "text",
        "the outputs' text summaries and their printing macros",
    ),
    (
        "output",
        "writing files whole or not at all, and removing them on a signal",
    ),
    ("progress", "installing the terminal progress reporter"),
    (
        "io::ReadOptions",
        "the reader settings every file-reading command flattens",
    ),
    ("io::Format", "the reader's `--format` values"),
    (
        "io::uff::",
        "whether an output path is UFF, and the UFF reader's settings",
    ),
    (
        "io::WavEncoding",
        "synth's `--encoding` values (the file written is the CLI's)",
    ),
    (
        "report::Settings",
        "the report command's settings, flattened as its flags",
    ),
    (
        "report::Report",
        "the report document, whose texts the CLI shows with its flags",
    ),
    ("Warning", "printing warnings on stderr"),
];

/// About a third of the 5,450 lines src/cli held when issue 15 was filed (1,870 lines, 34 %,
/// when this test was written).
const MAX_LINES: usize = 1_900;

fn cli_sources() -> Vec<(String, String)> {
    let dir = common::root().join("src/cli");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "rs"))
        .collect();
    files.sort();
    files
        .iter()
        .map(|p| (name(p), std::fs::read_to_string(p).unwrap()))
        .collect()
}

fn name(p: &Path) -> String {
    p.file_name().unwrap().to_string_lossy().into_owned()
}

/// The code before the unit tests (`#[cfg(test)]` is last in every CLI file).
fn without_tests(text: &str) -> &str {
    text.split("#[cfg(test)]").next().unwrap_or(text)
}

/// Every `modalkit::...` path in `code`, one level of use-tree braces expanded
/// (`modalkit::io::{Format, uff}` is `io::Format` and `io::uff`).
fn library_paths(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (at, _) in code.match_indices("modalkit::") {
        let rest = &code[at + "modalkit::".len()..];
        let end = rest
            .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
            .unwrap_or(rest.len());
        let prefix = &rest[..end];
        match rest[end..].strip_prefix('{') {
            Some(inner) => {
                let close = inner.find('}').unwrap_or(inner.len());
                for item in inner[..close].split(',') {
                    let item = item.split(" as ").next().unwrap_or("").trim();
                    match item {
                        "" => {}
                        "self" => out.push(prefix.trim_end_matches(':').to_string()),
                        _ => out.push(format!("{prefix}{item}")),
                    }
                }
            }
            None => out.push(prefix.to_string()),
        }
    }
    out
}

fn allowed(path: &str) -> bool {
    ALLOWED.iter().any(|(prefix, _)| {
        path == *prefix || path.starts_with(&format!("{prefix}::")) || {
            prefix.ends_with("::") && path.starts_with(prefix)
        }
    })
}

#[test]
fn the_cli_reaches_the_library_through_the_command_layer() {
    let mut wrong = Vec::new();
    for (file, text) in cli_sources() {
        for path in library_paths(without_tests(&text)) {
            if !allowed(&path) {
                wrong.push(format!("src/cli/{file}: modalkit::{path}"));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "the CLI calls the library beside the command layer (move the work into \
         src/commands, or add the path to ALLOWED with its reason):\n{}",
        wrong.join("\n")
    );
}

#[test]
fn the_cli_stays_small() {
    let lines: usize = cli_sources().iter().map(|(_, t)| t.lines().count()).sum();
    assert!(
        lines <= MAX_LINES,
        "src/cli has {lines} lines, more than {MAX_LINES}: does the new code decide something \
         the command layer should?"
    );
}

#[test]
fn the_scanner_finds_paths() {
    let code = "use modalkit::{commands::psd, plot::frf::render};\n\
                use modalkit::io::{self as io, Format};\nlet x = modalkit::spectral::welch(a);";
    assert_eq!(
        library_paths(code),
        [
            "commands::psd",
            "plot::frf::render",
            "io",
            "io::Format",
            "spectral::welch"
        ]
    );
    assert!(allowed("commands::psd::run"));
    assert!(allowed("io::uff::is_uff_path"));
    assert!(!allowed("io::csv::open"));
    assert!(!allowed("plot::frf::render"));
    assert!(!allowed("textual"));
}
