//! Helpers shared by the integration tests (`mod common;` in a test file).
//!
//! Not every test file uses every helper.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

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
