//! No two files of one module import each other: for every file under `src/`, the `use
//! super::x` / `use crate::a::b` / `use self::x` paths that lead to a sibling file (another
//! child module of the same parent) are collected, and any pair of siblings that import each
//! other fails the test. A path written out in an expression (`super::stream::EXCERPT_S`)
//! is an edge too. Imports of the parent module's own items (`use super::Settings`, an item of
//! mod.rs) are not edges, nor is anything inside a `#[cfg(test)] mod tests { .. }` block, a
//! comment or a string.
//!
//! Two files that share types break the cycle by giving the shared types a file of their own.
//!
//! Also: one name for one thing. No two `pub struct` / `pub enum` / `pub type` / `pub trait`
//! in `src/` share a name (outside `src/cli/`, whose per-command clap `Args` are private to the
//! binary), read with the same comment, string and test-block stripping.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Pairs known to import each other (none: the sampling pairs were broken when their shared
/// thresholds and types got files of their own). A pair listed here must still be a cycle.
const KNOWN: &[(&str, &str)] = &[];

#[test]
fn no_two_sibling_files_import_each_other() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    collect_rs(&root.join("src"), &mut files);
    assert!(files.len() > 50, "src/ has {} .rs files", files.len());
    let sources: Vec<(String, String)> = files
        .iter()
        .map(|f| {
            let rel = f
                .strip_prefix(&root)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            (rel, std::fs::read_to_string(f).unwrap())
        })
        .collect();
    let cycles = two_cycles(&sources);
    let known: BTreeSet<(String, String)> = KNOWN
        .iter()
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .collect();
    let new: Vec<String> = cycles
        .iter()
        .filter(|c| !known.contains(*c))
        .map(|(a, b)| format!("{a} <-> {b}"))
        .collect();
    let fixed: Vec<String> = known
        .iter()
        .filter(|c| !cycles.contains(*c))
        .map(|(a, b)| format!("{a} <-> {b}"))
        .collect();
    assert!(
        new.is_empty(),
        "these files import each other (give the shared types a file of their own):\n  {}",
        new.join("\n  ")
    );
    assert!(
        fixed.is_empty(),
        "no longer a cycle; remove from KNOWN:\n  {}",
        fixed.join("\n  ")
    );
}

#[test]
fn planted_cycles_are_found() {
    let src = |path: &str, text: &str| (path.to_string(), text.to_string());
    let sources = vec![
        src("src/lib.rs", "pub mod m;\npub mod top;\n"),
        src("src/top.rs", "use crate::m::a::Thing;\n"),
        src(
            "src/m/mod.rs",
            "mod a;\nmod b;\nmod c;\nmod d;\nmod e;\nmod f;\npub struct Shared;\n",
        ),
        // e <-> f through a path written out in an expression; a string names none.
        src(
            "src/m/e.rs",
            "pub const H: f64 = 1.0;\nfn g() -> f64 { let _ = \"crate::m::c::Q\"; super::f::G }\n",
        ),
        src("src/m/f.rs", "use super::e::H;\npub const G: f64 = H;\n"),
        // a <-> b through `super::` in a group, and `crate::` with a rename.
        src(
            "src/m/a.rs",
            "use super::{Shared, b::{self as bee}};\npub struct Thing;\n",
        ),
        src("src/m/b.rs", "pub(crate) use crate::m::a::Thing as T;\n"),
        // c -> d only; d's import of c is in its test block or a comment.
        src("src/m/c.rs", "use super::d::X;\n"),
        src(
            "src/m/d.rs",
            "// use super::c::Y;\npub struct X;\n#[cfg(test)]\nmod tests {\n    use super::super::c::Y;\n    fn f() { if true { } }\n}\n",
        ),
    ];
    let cycles = two_cycles(&sources);
    assert_eq!(
        cycles,
        BTreeSet::from([
            ("src/m/a.rs".to_string(), "src/m/b.rs".to_string()),
            ("src/m/e.rs".to_string(), "src/m/f.rs".to_string()),
        ])
    );
    // Nested paths resolve (`super::super`), and an edge to the parent's own item is none.
    let edges = edges_of(
        "src/m/d.rs",
        "use super::super::top::Z;\nuse super::Shared;\n",
    );
    assert_eq!(
        edges,
        vec![vec!["crate", "top", "Z"], vec!["crate", "m", "Shared"]]
    );
}

#[test]
fn no_two_public_types_share_a_name() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    collect_rs(&root.join("src"), &mut files);
    let sources: Vec<(String, String)> = files
        .iter()
        .map(|f| {
            let rel = f
                .strip_prefix(&root)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            (rel, std::fs::read_to_string(f).unwrap())
        })
        .collect();
    let all: usize = sources.iter().map(|(p, t)| public_types(p, t).len()).sum();
    assert!(
        all > 200,
        "only {all} public types found: the scanner is broken"
    );
    let dup: Vec<String> = shared_names(&sources)
        .iter()
        .map(|(name, files)| format!("{name}: {}", files.join(", ")))
        .collect();
    assert!(
        dup.is_empty(),
        "public types with the same name (give each its own name from the field):\n  {}",
        dup.join("\n  ")
    );
}

#[test]
fn planted_shared_names_are_found() {
    let src = |path: &str, text: &str| (path.to_string(), text.to_string());
    let sources = vec![
        src(
            "src/a.rs",
            "pub struct Mode {\n    pub x: f64,\n}\npub enum Severity { Info }\npub(crate) struct Inner;\n\
             pub type Doc<'a> = Env<'a>;\npub trait Fit {}\n",
        ),
        // Every kind counts, generics and all; pub(crate), comments, strings and tests do not.
        src(
            "src/b/mod.rs",
            "pub struct Mode<T>(T);\n/// pub enum Doc {}\n// pub trait Inner {}\n\
             pub(crate) struct Inner;\nconst S: &str = \"pub struct Severity\";\n\
             pub type Doc = u8;\npub  trait\n Fit: Clone {}\n\
             #[cfg(test)]\nmod tests {\n    pub struct Severity;\n}\n",
        ),
        // The CLI's per-command clap types are the binary's own.
        src("src/cli/psd.rs", "pub struct Mode;\npub struct Args;\n"),
        src("src/cli/frf.rs", "pub struct Args;\n"),
        // A re-export is the same type, not a second one.
        src("src/c.rs", "pub use crate::a::Severity;\npub mod Mode {}\n"),
    ];
    assert_eq!(
        public_types("src/a.rs", &sources[0].1),
        vec!["Mode", "Severity", "Doc", "Fit"]
    );
    let shared = shared_names(&sources);
    let names: Vec<&str> = shared.keys().map(|k| k.as_str()).collect();
    assert_eq!(names, vec!["Doc", "Fit", "Mode"]);
    assert_eq!(shared["Mode"], vec!["src/a.rs", "src/b/mod.rs"]);
}

/// Names given to public types in more than one place, with the files (outside `src/cli/`).
fn shared_names(sources: &[(String, String)]) -> BTreeMap<String, Vec<String>> {
    let mut by_name: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for (path, text) in sources {
        if path.starts_with("src/cli/") {
            continue;
        }
        for name in public_types(path, text) {
            by_name.entry(name).or_default().push(path.clone());
        }
    }
    by_name.retain(|_, files| files.len() > 1);
    by_name
}

/// The names of a file's `pub struct`, `pub enum`, `pub type` and `pub trait` items (plain
/// `pub`, not `pub(crate)`), outside comments, strings and `#[cfg(test)] mod` blocks.
fn public_types(_path: &str, text: &str) -> Vec<String> {
    let code = strip_strings(&strip_tests(&strip_comments(text)));
    let words: Vec<&str> = code
        .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == '('))
        .filter(|w| !w.is_empty())
        .collect();
    let mut out = Vec::new();
    for w in words.windows(3) {
        if w[0] == "pub" && ["struct", "enum", "type", "trait"].contains(&w[1]) {
            let name: String = w[2]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                out.push(name);
            }
        }
    }
    out
}

/// Every `.rs` file under `dir`.
fn collect_rs(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir).unwrap().flatten().collect();
    entries.sort_by_key(|e| e.path());
    for e in entries {
        let p = e.path();
        if p.is_dir() {
            collect_rs(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The module path of a file under `src/`: `src/lib.rs` -> `crate`, `src/a/mod.rs` and
/// `src/a.rs` -> `crate::a`, `src/a/b.rs` -> `crate::a::b`. `None` for the binary's files.
fn module_of(path: &str) -> Option<Vec<String>> {
    let rel = path.strip_prefix("src/")?.strip_suffix(".rs")?;
    let mut parts: Vec<String> = rel.split('/').map(str::to_string).collect();
    if parts.first().is_some_and(|p| p == "main" || p == "bin") {
        return None;
    }
    if parts.last().is_some_and(|p| p == "mod" || p == "lib") {
        parts.pop();
    }
    let mut m = vec!["crate".to_string()];
    m.extend(parts);
    Some(m)
}

/// The pairs (sorted, each once) of sibling files that import each other.
fn two_cycles(sources: &[(String, String)]) -> BTreeSet<(String, String)> {
    let by_module: BTreeMap<Vec<String>, &str> = sources
        .iter()
        .filter_map(|(p, _)| module_of(p).map(|m| (m, p.as_str())))
        .collect();
    let mut edges: BTreeSet<(String, String)> = BTreeSet::new();
    for (path, text) in sources {
        let Some(me) = module_of(path) else { continue };
        if me.len() < 2 {
            continue;
        }
        let parent = &me[..me.len() - 1];
        for target in edges_of(path, text) {
            // The sibling is the parent's child module the path goes through.
            if target.len() > parent.len() && target.starts_with(parent) {
                let mut sibling = parent.to_vec();
                sibling.push(target[parent.len()].clone());
                if sibling != me
                    && let Some(file) = by_module.get(&sibling)
                {
                    edges.insert((path.clone(), file.to_string()));
                }
            }
        }
    }
    edges
        .iter()
        .filter(|(a, b)| a < b && edges.contains(&(b.clone(), a.clone())))
        .cloned()
        .collect()
}

/// The absolute paths (`crate::...`) of a file's `use` declarations that start with `crate`,
/// `super` or `self`, outside comments and `#[cfg(test)] mod` blocks.
fn edges_of(path: &str, text: &str) -> Vec<Vec<String>> {
    let Some(me) = module_of(path) else {
        return Vec::new();
    };
    let code = strip_tests(&strip_comments(text));
    let mut out = Vec::new();
    let code = strip_strings(&code);
    for decl in use_declarations(&code) {
        for p in expand(&decl) {
            if p.first()
                .is_some_and(|f| ["crate", "self", "super"].contains(&f.as_str()))
            {
                out.push(resolve(&me, &p));
            }
        }
    }
    for p in inline_paths(&code) {
        out.push(resolve(&me, &p));
    }
    out
}

/// `segments` (starting `crate`, `self` or `super`) as an absolute module path seen from `me`.
fn resolve(me: &[String], segments: &[String]) -> Vec<String> {
    let mut abs: Vec<String> = match segments[0].as_str() {
        "crate" => vec!["crate".into()],
        "self" => me.to_vec(),
        _ => me[..me.len().saturating_sub(1)].to_vec(),
    };
    for s in &segments[1..] {
        if s == "super" {
            abs.pop();
        } else if s != "self" {
            abs.push(s.clone());
        }
    }
    abs
}

/// Paths written out in the code, outside `use` declarations (`super::stream::EXCERPT_S`,
/// `crate::report::escape::html(..)`): each `crate::`/`super::` followed by its identifiers.
fn inline_paths(code: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let b = code.as_bytes();
    let ident = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    let mut i = 0;
    while i < b.len() {
        let starts = [&b"crate::"[..], b"super::"]
            .iter()
            .any(|p| b[i..].starts_with(p))
            && (i == 0 || !(ident(b[i - 1]) || b[i - 1] == b':'));
        if !starts {
            i += 1;
            continue;
        }
        // Skip a `use` declaration: it was read whole already.
        let line_start = code[..i].rfind(['\n', ';', '{', '}']).map_or(0, |k| k + 1);
        let head = code[line_start..i].trim_start();
        let in_use = head.starts_with("use ")
            || head.starts_with("pub use ")
            || head.starts_with("pub(crate) use ")
            || head.starts_with("pub(super) use ");
        let mut segs = Vec::new();
        let mut j = i;
        loop {
            let start = j;
            while j < b.len() && ident(b[j]) {
                j += 1;
            }
            if j == start {
                break;
            }
            segs.push(code[start..j].to_string());
            if b[j..].starts_with(b"::") {
                j += 2;
            } else {
                break;
            }
        }
        if !in_use && segs.len() > 1 {
            out.push(segs);
        }
        i = j.max(i + 1);
    }
    out
}

/// The code with the insides of string and char literals blanked.
fn strip_strings(code: &str) -> String {
    let mut out = String::with_capacity(code.len());
    let mut in_str = false;
    let mut escaped = false;
    let mut prev = ' ';
    for c in code.chars() {
        let after_quote = std::mem::replace(&mut prev, c) == '\'';
        if in_str {
            if escaped {
                escaped = false;
            } else if c == '\\' {
                escaped = true;
            } else if c == '"' {
                in_str = false;
                out.push('"');
            }
            continue;
        }
        // `'"'` is a char, not the start of a string.
        if c == '"' && !after_quote {
            in_str = true;
        }
        out.push(c);
    }
    out
}

/// The text with `//` and `/* */` comments removed (string literals kept as they are, so a
/// `//` inside one is not taken for a comment).
fn strip_comments(text: &str) -> String {
    let b = text.as_bytes();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'"' {
            let start = i;
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            i = (i + 1).min(b.len());
            out.push_str(&text[start..i]);
        } else if text[i..].starts_with("//") {
            i = text[i..].find('\n').map_or(b.len(), |n| i + n);
        } else if text[i..].starts_with("/*") {
            i = text[i + 2..].find("*/").map_or(b.len(), |n| i + 2 + n + 2);
        } else {
            let c = text[i..].chars().next().unwrap();
            out.push(c);
            i += c.len_utf8();
        }
    }
    out
}

/// The text without its `#[cfg(test)] mod NAME { .. }` blocks.
fn strip_tests(code: &str) -> String {
    let mut out = String::new();
    let mut rest = code;
    while let Some(at) = rest.find("#[cfg(test)]") {
        out.push_str(&rest[..at]);
        let after = rest[at + "#[cfg(test)]".len()..].trim_start();
        let is_mod = after.starts_with("mod ") || after.starts_with("pub mod ");
        match (is_mod, after.find(['{', ';'])) {
            (true, Some(open)) if after.as_bytes()[open] == b'{' => {
                let mut depth = 0usize;
                let mut end = after.len();
                for (k, c) in after[open..].char_indices() {
                    match c {
                        '{' => depth += 1,
                        '}' => {
                            depth -= 1;
                            if depth == 0 {
                                end = open + k + 1;
                                break;
                            }
                        }
                        _ => {}
                    }
                }
                rest = &after[end..];
            }
            _ => {
                out.push_str("#[cfg(test)]");
                rest = &rest[at + "#[cfg(test)]".len()..];
            }
        }
    }
    out.push_str(rest);
    out
}

/// The trees of every `use` declaration (`use` to `;`, without the keyword).
fn use_declarations(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    let b = code.as_bytes();
    let mut from = 0;
    while let Some(at) = code[from..].find("use ") {
        let start = from + at;
        from = start + 4;
        // `use` as a whole word at the start of a statement (after `pub`, `pub(crate)`, ...).
        let before = code[..start].trim_end();
        let word_start =
            start == 0 || !(b[start - 1].is_ascii_alphanumeric() || b[start - 1] == b'_');
        let statement_start = before.is_empty()
            || before.ends_with([';', '{', '}', ']'])
            || before.ends_with("pub")
            || before.ends_with(')');
        if !word_start || !statement_start {
            continue;
        }
        if let Some(end) = code[from..].find(';') {
            out.push(normalize(&code[from..from + end]));
            from += end;
        }
    }
    out
}

/// A use tree with one space between words and none around `::`, braces and commas.
fn normalize(tree: &str) -> String {
    let mut t = tree.split_whitespace().collect::<Vec<_>>().join(" ");
    for p in ["::", "{", "}", ","] {
        t = t.replace(&format!(" {p}"), p).replace(&format!("{p} "), p);
    }
    t
}

/// A use tree (normalized) expanded into its paths, each as its segments; renames
/// (`as`) and globs (`*`) end a path.
fn expand(tree: &str) -> Vec<Vec<String>> {
    fn go(tree: &str, prefix: &[String], out: &mut Vec<Vec<String>>) {
        let tree = tree.trim_start_matches("::");
        if let Some(open) = tree.find('{') {
            let mut base = prefix.to_vec();
            base.extend(segments(&tree[..open]));
            let close = tree.rfind('}').filter(|&c| c > open).unwrap_or(tree.len());
            let inner = &tree[open + 1..close];
            for part in split_top(inner) {
                go(part, &base, out);
            }
        } else {
            let mut p = prefix.to_vec();
            p.extend(segments(tree));
            if !p.is_empty() {
                out.push(p);
            }
        }
    }
    let mut out = Vec::new();
    go(tree, &[], &mut out);
    out
}

/// `a::b::c as d` -> `[a, b, c]`.
fn segments(path: &str) -> Vec<String> {
    path.split("::")
        .map(|s| s.split(" as ").next().unwrap_or(s).trim())
        .filter(|s| !s.is_empty() && *s != "*")
        .map(str::to_string)
        .collect()
}

/// The parts of a `{a, b::{c, d}}` group's inside at its top level.
fn split_top(inner: &str) -> Vec<&str> {
    let mut parts = Vec::new();
    let mut depth = 0usize;
    let mut start = 0;
    for (i, c) in inner.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth = depth.saturating_sub(1),
            ',' if depth == 0 => {
                parts.push(&inner[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    parts.push(&inner[start..]);
    parts.into_iter().filter(|p| !p.is_empty()).collect()
}
