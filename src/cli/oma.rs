//! `modalkit oma`: output-only modal analysis (FDD, EFDD, SSI-cov).

use std::path::PathBuf;

use modalkit::commands::oma::{OmaAnalysis, OmaMethod, OmaOutput, OmaRequest, run as run_oma};
use modalkit::plot::stabilization::{Background, render_stabilization};
use modalkit::plot::{Axis, Panel, Series, render};

use super::common::{
    Ctx, Outcome, ReadArgs, choice, command_error, parse_range, print_json, print_summary,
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
    #[arg(long, default_value = "efdd", value_parser = choice(&[
        ("fdd", OmaMethod::Fdd),
        ("efdd", OmaMethod::Efdd),
        ("ssi", OmaMethod::Ssi),
    ]))]
    pub method: OmaMethod,
    /// Channels: names or 1-based numbers, comma-separated, or `all`.
    #[arg(long, value_name = "C[,C...]", default_value = "all")]
    pub channels: String,
    /// Band searched for modes, Hz.
    #[arg(long, value_name = "LO:HI", value_parser = parse_range::<f64>)]
    pub band: Option<(f64, f64)>,
    /// Highest frequency of interest, Hz (the band's top when --band is not given).
    #[arg(allow_negative_numbers = true, long, value_name = "HZ")]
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
        let svg = plot_svg(&out)?;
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

fn plot_svg(o: &OmaOutput) -> anyhow::Result<String> {
    let s = &o.singular;
    let modes: Vec<f64> = o.modes.modes.iter().map(|m| m.frequency_hz).collect();
    if let Some(stab) = &o.stabilization {
        let bg = Background {
            label: "s1",
            frequency_hz: &s.frequency_hz,
            values: &s.values[0],
        };
        return Ok(render_stabilization(stab, Some(bg), &modes, 1000, 600)?);
    }
    let mut panel = Panel::new(
        format!(
            "singular values of the spectral matrix ({} channels, nperseg {}, {} averages)",
            o.names.len(),
            o.settings.spectral.nperseg,
            o.settings.spectral.averages
        ),
        Axis::linear("frequency [Hz]"),
        Axis::log("singular value"),
    );
    for (k, sv) in s.values.iter().enumerate().take(3) {
        let (f, v): (Vec<f64>, Vec<f64>) = s
            .frequency_hz
            .iter()
            .zip(sv)
            .filter(|(_, v)| **v > 0.0 && v.is_finite())
            .map(|(f, v)| (*f, *v))
            .unzip();
        panel = panel.with(Series::line(format!("s{}", k + 1), f, v));
    }
    let (mf, mv): (Vec<f64>, Vec<f64>) = o
        .modes
        .modes
        .iter()
        .filter_map(|m| {
            let k = s.frequency_hz.iter().position(|&f| f >= m.frequency_hz)?;
            Some((m.frequency_hz, s.values[0][k]))
        })
        .unzip();
    panel = panel.with(Series::points("modes", mf, mv));
    Ok(render(&[panel], 1000, 500)?)
}
