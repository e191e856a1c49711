//! `modalkit oma`: output-only modal analysis (FDD, EFDD, SSI-cov).

use std::path::PathBuf;

use modalkit::commands::oma::{OmaAnalysis, OmaMethod, OmaRequest, run as run_oma};

use super::common::{
    Ctx, Outcome, ReadArgs, command_error, one_of, parse_range, print_json, print_summary,
    print_warnings, write_atomic,
};
use super::spectral_args::SpectralArgs;

/// Operational modal analysis: modes from response-only records (ambient or operating
/// vibration, no force channel).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recording (CSV, WAV, ...): the response channels.
    pub file: Vec<PathBuf>,
    /// fdd: peaks of the first singular value of the spectral matrix (no damping); efdd: FDD
    /// plus damping from each peak's SDOF bell; ssi: covariance-driven stochastic subspace
    /// identification with stabilization and clustering (closely spaced modes).
    #[arg(long, default_value_t = OmaMethod::default(), value_parser = one_of::<OmaMethod>(&["fdd", "efdd", "ssi"]))]
    pub method: OmaMethod,
    /// Channels: names or 1-based numbers, comma-separated, or `all`.
    #[arg(long, value_name = "C[,C...]", default_value = "all")]
    pub channels: String,
    /// Band searched for modes, Hz.
    #[arg(long, value_name = "LO:HI", value_parser = parse_range::<f64>)]
    pub band: Option<(f64, f64)>,
    /// Highest frequency of interest, Hz (the band's top when --band is not given).
    #[arg(long, value_name = "HZ")]
    pub fmax: Option<f64>,
    /// SSI: block rows of the correlation Hankel matrix (default 40).
    #[arg(long, value_name = "N")]
    pub block_rows: Option<usize>,
    /// SSI: model orders LO:HI (default 2:80, even orders).
    #[arg(long, value_name = "LO:HI", value_parser = parse_range::<usize>)]
    pub orders: Option<(usize, usize)>,
    /// SSI: reference channels (1-based among the selected channels, comma-separated; default
    /// all).
    #[arg(long, value_name = "N[,N...]", value_delimiter = ',', value_parser = one_based)]
    pub references: Option<Vec<usize>>,
    #[command(flatten)]
    pub spectral: SpectralArgs,
    #[command(flatten)]
    pub read: ReadArgs,
    /// Print one JSON document on stdout instead of the summary table.
    #[arg(long)]
    pub json: bool,
    /// Write a plot (SVG): the singular values with the modes (fdd, efdd) or the
    /// stabilization diagram over s1 (ssi).
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Replace existing output files.
    #[arg(long)]
    pub force: bool,
}

/// A 1-based channel number as the request's 0-based index.
fn one_based(text: &str) -> Result<usize, String> {
    text.trim()
        .parse::<usize>()
        .ok()
        .filter(|&n| n >= 1)
        .map(|n| n - 1)
        .ok_or_else(|| format!("'{text}' is not a 1-based channel number (e.g. 1,3)"))
}

pub fn run(args: &Args, _ctx: &Ctx) -> anyhow::Result<Outcome> {
    let file = match args.file.as_slice() {
        [one] => one.clone(),
        [] => anyhow::bail!("no recording given\nhint: modalkit oma FILE"),
        _ => anyhow::bail!(
            "oma analyses one recording at a time ({} given)\nhint: put the channels of one \
             test into one file (modalkit convert), or run oma once per file",
            args.file.len()
        ),
    };
    let req = OmaRequest {
        path: file.clone(),
        read: args.read.options()?,
        channels: args.channels.clone(),
        hash: args.json,
        analysis: OmaAnalysis {
            method: args.method,
            band_hz: args.band,
            fmax_hz: args.fmax,
            welch: args.spectral.request(),
            block_rows: args.block_rows,
            orders: args.orders,
            references: args.references.clone(),
        },
    };
    let out = run_oma(&req).map_err(command_error)?;
    if let Some(plot) = &args.plot {
        let svg = out.plot_svg()?;
        write_atomic(
            plot,
            args.force,
            std::slice::from_ref(&file),
            svg.as_bytes(),
        )?;
    }
    if args.json {
        print_json(&out.to_json().map_err(command_error)?)?;
    } else {
        print_summary(&out.summary())?;
        print_warnings(&out.warnings);
    }
    Ok(Outcome::Done)
}
