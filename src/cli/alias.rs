//! `modalkit alias`: where a tone appears after sampling, and why.

use std::path::PathBuf;

use anyhow::Context;
use modalkit::commands::alias::{AliasRequest, run as run_alias};

use super::common::{Ctx, Outcome, command_error, print_json, print_summary, write_atomic};

/// Apparent frequency of tones after sampling (aliasing), with a plain explanation; optionally
/// the quantization of an N-bit converter.
///
/// A tone at f sampled at fs appears at f_a = |f - fs round(f / fs)|, between 0 and the Nyquist
/// frequency fs/2. A tone at or above fs/2 is aliased (exactly fs/2 included: sampling at
/// exactly twice a frequency can give all-zero samples).
///
/// JSON: the top-level `frequency_hz`, `alias_hz`, `aliased`, ... describe the first (or only)
/// --freq; `tones` lists every --freq in the order given.
#[derive(Debug, clap::Args)]
#[command(after_long_help = "Examples:\n  modalkit alias --freq 3 --fs 5\n  \
    modalkit alias --freq 100,120,150 --fs 200 --plot folding.svg\n  \
    modalkit alias --freq 1000 --fs 51200 --bits 24 --full-scale 10")]
pub struct Args {
    /// Tone frequency in Hz; repeat the flag or give a comma-separated list for several.
    #[arg(long, value_name = "HZ", required = true, value_delimiter = ',')]
    pub freq: Vec<f64>,
    #[command(flatten)]
    pub sampling: AliasRequest,
    /// Write an SVG: each tone (up to 4), its samples and the alias through them, and the
    /// folding diagram.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Replace an existing --plot file.
    #[arg(long)]
    pub force: bool,
    /// Print one JSON document on stdout instead of the text.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &Args, _ctx: &Ctx) -> anyhow::Result<Outcome> {
    let out = run_alias(&AliasRequest {
        freq_hz: args.freq.clone(),
        plot: args.plot.as_ref().map(|p| p.display().to_string()),
        ..args.sampling.clone()
    })
    .map_err(command_error)?;
    if let Some(path) = &args.plot {
        let svg = out.plot_svg().context("cannot draw the alias plot")?;
        write_atomic(path, args.force, &[], svg.as_bytes())?;
    }
    if args.json {
        print_json(out.to_json().map_err(command_error)?)?;
    } else {
        let mut text = out.summary();
        if let Some(path) = &args.plot {
            text.push_str(&format!("\nplot written to {}\n", path.display()));
        }
        print_summary(&text)?;
    }
    Ok(Outcome::Done)
}
