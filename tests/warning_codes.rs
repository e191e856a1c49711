//! One warning code, one definition, one line of documentation: scans the library's sources for
//! warning-code definitions (a string literal given to `Warning::new` / `Finding::new`, or a
//! `pub const` whose doc comment calls it a warning code, or a constant in a `codes` module) and
//! checks that no code is defined twice and that docs/json.md's table of codes lists every one,
//! once.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Where a code is defined: file and 1-based line.
type Sites = BTreeMap<String, Vec<String>>;

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("src/ is readable") {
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

/// Every definition of a warning code in one source file.
fn definitions(file: &str, text: &str, sites: &mut Sites) {
    let lines: Vec<&str> = text.lines().collect();
    // Code outside comments, one string with line starts recorded, for calls over lines.
    let mut code = String::new();
    let mut starts = Vec::new();
    for line in &lines {
        starts.push(code.len());
        let t = line.trim_start();
        if !t.starts_with("//") {
            code.push_str(line);
        }
        code.push('\n');
    }
    let line_of = |at: usize| starts.partition_point(|&s| s <= at);
    let mut add = |code: &str, at: usize| {
        sites
            .entry(code.to_string())
            .or_default()
            .push(format!("{file}:{}", line_of(at)));
    };
    for call in ["Warning::new(", "Finding::new("] {
        let mut from = 0;
        while let Some(i) = code[from..].find(call) {
            let at = from + i + call.len();
            if let Some(lit) = leading_literal(&code[at..])
                && is_code(lit)
            {
                let blanks = code[at..].len() - code[at..].trim_start().len();
                add(lit, at + blanks);
            }
            from = at;
        }
    }
    // `pub const NAME: &str = "code";` documented as a warning (or finding) code, or inside
    // a `codes` module.
    let mut in_codes = false;
    for (k, line) in lines.iter().enumerate() {
        let t = line.trim_start();
        if t.starts_with("pub mod codes") {
            in_codes = true;
        } else if in_codes && *line == "}" {
            in_codes = false;
        }
        let Some(rest) = t.strip_prefix("pub const ") else {
            continue;
        };
        let Some((_, value)) = rest.split_once(": &str = ") else {
            continue;
        };
        let Some(lit) = leading_literal(value) else {
            continue;
        };
        let doc: String = lines[..k]
            .iter()
            .rev()
            .take_while(|l| l.trim_start().starts_with("///"))
            .map(|l| l.to_ascii_lowercase())
            .collect();
        let documented = doc.contains("warning") || doc.contains("finding");
        if is_code(lit) && (in_codes || documented) {
            add(lit, starts[k]);
        }
    }
}

/// The codes in docs/json.md's "Warning codes" table (first column), in order.
fn documented_codes(doc: &str) -> Vec<String> {
    let section = doc
        .split("\n## Warning codes")
        .nth(1)
        .expect("docs/json.md has a '## Warning codes' section");
    let section = section.split("\n## ").next().unwrap_or(section);
    section
        .lines()
        .filter_map(|l| {
            let cell = l.strip_prefix("| `")?;
            let code = &cell[..cell.find('`')?];
            is_code(code).then(|| code.to_string())
        })
        .collect()
}

fn library_codes() -> Sites {
    let root = common::root();
    let mut files = Vec::new();
    rust_files(&root.join("src"), &mut files);
    files.sort();
    let mut sites = Sites::new();
    for f in files {
        let text = std::fs::read_to_string(&f).expect("a source file");
        let name = f.strip_prefix(&root).unwrap_or(&f).display().to_string();
        definitions(&name, &text, &mut sites);
    }
    sites
}

#[test]
fn each_warning_code_is_defined_once_and_documented_once() {
    let sites = library_codes();
    assert!(
        sites.len() > 50,
        "the scan found only {} codes: {sites:?}",
        sites.len()
    );
    let twice: Vec<String> = sites
        .iter()
        .filter(|(_, at)| at.len() > 1)
        .map(|(code, at)| format!("{code}: {}", at.join(", ")))
        .collect();
    assert!(
        twice.is_empty(),
        "codes defined in more than one place (give each one `pub const` and use it):\n{}",
        twice.join("\n")
    );
    let doc = std::fs::read_to_string(common::root().join("docs/json.md")).unwrap();
    let listed = documented_codes(&doc);
    let mut seen = BTreeMap::new();
    for code in &listed {
        *seen.entry(code.as_str()).or_insert(0) += 1;
    }
    let repeated: Vec<&str> = seen
        .iter()
        .filter(|(_, n)| **n > 1)
        .map(|(c, _)| *c)
        .collect();
    assert!(
        repeated.is_empty(),
        "docs/json.md lists these codes more than once: {repeated:?}"
    );
    let missing: Vec<String> = sites
        .iter()
        .filter(|(code, _)| !seen.contains_key(code.as_str()))
        .map(|(code, at)| format!("{code} ({})", at[0]))
        .collect();
    assert!(
        missing.is_empty(),
        "codes missing from docs/json.md's table of warning codes:\n{}",
        missing.join("\n")
    );
}

/// The scanner itself: a planted second definition and an undocumented code are found.
#[test]
fn the_scan_finds_planted_duplicates() {
    let src = "\
/// Warning: the thing.
pub const THING: &str = \"the-thing\";
fn f() {
    // Warning::new(\"in-a-comment\", \"ignored\")
    let a = Warning::new(
        \"the-thing\",
        \"again\",
    );
    let b = Warning::new(code, \"not a literal\");
}
pub mod codes {
    pub const PLAIN: &str = \"plain\";
}
pub const PATH: &str = \"not-a-code-doc\";
";
    let mut sites = Sites::new();
    definitions("planted.rs", src, &mut sites);
    assert_eq!(
        sites.keys().map(String::as_str).collect::<Vec<_>>(),
        ["plain", "the-thing"]
    );
    let mut at = sites["the-thing"].clone();
    at.sort();
    assert_eq!(at, ["planted.rs:2", "planted.rs:6"]);
    let doc = "x\n## Warning codes\n\n| code | meaning |\n|---|---|\n| `plain` | p |\n| `the-thing` | t |\n\n## Next\n| `not-here` | n |\n";
    assert_eq!(documented_codes(doc), ["plain", "the-thing"]);
}
