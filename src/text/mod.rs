//! Plain-text summaries of the commands' outputs: the tables `modalkit` prints on stdout, the
//! same for every front end. Each output type of [`crate::commands`] has a `summary()` (those
//! whose text names the input file or the folder written take it as an argument):
//!
//! ```
//! use modalkit::commands::model::{SdofRequest, sdof};
//! let out = sdof(&SdofRequest {
//!     mass_kg: 2.0,
//!     stiffness_n_per_m: 80_000.0,
//!     damping_kg_per_s: None,
//!     zeta: Some(0.02),
//! })
//! .unwrap();
//! let text = out.summary();
//! assert!(text.starts_with("natural frequency"));
//! assert!(text.contains("damping ratio zeta"));
//! ```
//!
//! A text that names a setting names it as the library's warnings do, in backticks
//! (`` `nperseg` ``); each front end shows it its own way (the CLI as `--nperseg`, Python as the
//! keyword).

/// Appends a line to a `String` of text.
macro_rules! outln {
    ($o:expr) => {
        $o.push('\n')
    };
    ($o:expr, $($t:tt)*) => {{
        use std::fmt::Write as _;
        let _ = writeln!($o, $($t)*);
    }};
}

/// Appends text to a `String` (see `outln!`).
macro_rules! out {
    ($o:expr, $($t:tt)*) => {{
        use std::fmt::Write as _;
        let _ = write!($o, $($t)*);
    }};
}

mod alias;
mod autocorr;
mod campaign;
mod check;
mod damping;
mod frf;
mod info;
mod model;
mod modes;
mod oma;
mod psd;
mod report;
mod settings;
mod spectrogram;
mod synth;

pub use check::check_thresholds;
pub use settings::{TEXT_KEYS, rename_settings, rewrite_document_texts, rewrite_entry_texts};

/// Longest channel name or unit shown in a table cell, in characters: a name of any length is
/// kept whole in JSON and CSV, but a wider cell is cut (a name of 65,536 characters and more
/// would not even format).
pub const MAX_CELL_CHARS: usize = 40;

/// A text table: columns as wide as their widest cell, two spaces apart, the first `left`
/// columns left-aligned and the others right-aligned, no trailing blanks.
///
/// ```
/// let rows = vec![["acc1".to_string(), "0.5".to_string()]];
/// let t = modalkit::text::table(&["channel", "rms"], &rows, 1);
/// assert_eq!(t, "channel  rms\nacc1     0.5\n");
/// ```
pub fn table<R: AsRef<[String]>>(header: &[&str], rows: &[R], left: usize) -> String {
    let mut widths: Vec<usize> = header.iter().map(|h| h.chars().count()).collect();
    for r in rows {
        for (w, cell) in widths.iter_mut().zip(r.as_ref()) {
            *w = (*w).max(cell.chars().count());
        }
    }
    let line = |cells: &mut dyn Iterator<Item = &str>| {
        let parts: Vec<String> = cells
            .zip(&widths)
            .enumerate()
            .map(|(i, (c, w))| {
                if i < left {
                    format!("{c:<w$}")
                } else {
                    format!("{c:>w$}")
                }
            })
            .collect();
        let mut l = parts.join("  ").trim_end().to_string();
        l.push('\n');
        l
    };
    let mut out = line(&mut header.iter().copied());
    for r in rows {
        out.push_str(&line(&mut r.as_ref().iter().map(String::as_str)));
    }
    out
}

/// `s` cut to [`MAX_CELL_CHARS`] characters, the cut marked with `...`.
pub fn cut_cell(s: &str) -> String {
    cut_chars(s, MAX_CELL_CHARS)
}

/// `s` cut to at most `max` characters (the last three `...` when cut).
///
/// ```
/// assert_eq!(modalkit::text::cut_chars("accelerometer", 8), "accel...");
/// assert_eq!(modalkit::text::cut_chars("acc1", 8), "acc1");
/// ```
pub fn cut_chars(s: &str, max: usize) -> String {
    if s.chars().count() <= max {
        return s.to_string();
    }
    let mut cut: String = s.chars().take(max.saturating_sub(3)).collect();
    cut.push_str("...");
    cut
}

/// `v` with `p` decimals, or `-` when there is none.
fn opt(v: Option<f64>, p: usize) -> String {
    v.map_or("-".to_string(), |x| format!("{x:.p$}"))
}
