//! `modalkit modes`: modal parameters by peak picking or LSCF, from raw recordings (the FRF
//! step runs first) or from FRF files written by `modalkit frf --out`. Flags ->
//! [`ModesRequest`], then the table, the JSON document and files.

use std::path::PathBuf;

use anyhow::{Context, bail};

use modalkit::commands::modes::{ModesMethod, ModesParams, ModesRequest};
use modalkit::frf::{Estimator, ImpactWindow, OutputSelection};
use modalkit::modal::{self, Indicator};

use super::common::{
    Ctx, Outcome, ReadArgs, command_error, one_of, parse_range, parsed, print_json, print_summary,
    print_warnings, write_atomic,
};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recordings (CSV/WAV: one continuous hammer record, or one file per hit), or FRF CSVs
    /// written by `modalkit frf --out` (detected from their header).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Force (input) channel: name or 1-based number. Required for recordings.
    #[arg(long, value_name = "C")]
    pub input: Option<String>,
    /// Response channels, comma-separated (`all`: every channel but the input). Required for
    /// recordings; for an FRF CSV it selects outputs (default: all).
    #[arg(long, value_name = "C[,C...]", value_parser = parsed::<OutputSelection>)]
    pub output: Option<OutputSelection>,
    /// Peak-picking and FRF options (boxed: the flag set is large).
    #[command(flatten)]
    pub opts: Box<Options>,
    #[command(flatten)]
    pub read: ReadArgs,
    /// Print one JSON document on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Write a plot (FRF with the modes marked, and the mode shapes) as SVG.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Write the modes as UFF (`.uff`/`.unv`): 151, 164 and one dataset 55 (normal mode:
    /// frequency, damping ratio, shape) per mode; outputs named `... NODE+DIR` (read from UFF)
    /// keep their node and direction, others become nodes 1, 2, ... in +Z.
    #[arg(long, value_name = "FILE.uff")]
    pub out: Option<PathBuf>,
    /// Replace an existing plot or output file.
    #[arg(long)]
    pub force: bool,
}

/// The options of `modalkit modes` beyond the inputs and outputs.
#[derive(Debug, clap::Args)]
pub struct Options {
    /// Lowest frequency searched, Hz (default: the first line above 0 Hz).
    #[arg(long, value_name = "HZ")]
    pub fmin: Option<f64>,
    /// Highest frequency searched, Hz (default: the last line).
    #[arg(long, value_name = "HZ")]
    pub fmax: Option<f64>,
    /// Report at most N modes (the most prominent peaks).
    #[arg(long, value_name = "N")]
    pub max_modes: Option<usize>,
    /// Report peaks on mains lines (50/60 Hz and harmonics) as modes, with a warning.
    #[arg(long)]
    pub include_mains: bool,
    /// Mains base frequencies whose harmonics are flagged, Hz.
    #[arg(long, value_name = "HZ[,HZ]", value_delimiter = ',', default_values_t = modal::peaks::DEFAULT_MAINS_HZ)]
    pub mains_hz: Vec<f64>,
    /// Baseline result (`modalkit modes --json` output) to compare with: MAC and frequency shift
    /// per mode; shifts beyond 10% are flagged.
    #[arg(long, value_name = "FILE.json")]
    pub compare: Option<PathBuf>,
    /// Minimum peak prominence, dB.
    #[arg(long, value_name = "DB", default_value_t = modal::DEFAULT_MIN_PROMINENCE_DB)]
    pub min_prominence: f64,
    /// A peak must stand this many times the local noise (dB rms line-to-line scatter) above
    /// its base.
    #[arg(long, value_name = "X", default_value_t = modal::DEFAULT_NOISE_FACTOR)]
    pub noise_factor: f64,
    /// Coherence required at a peak (ignored with a single average).
    #[arg(long, value_name = "G", default_value_t = modal::DEFAULT_MIN_COHERENCE)]
    pub min_coherence: f64,
    /// Minimum separation between peaks, Hz (default: 3 frequency lines).
    #[arg(long, value_name = "HZ")]
    pub min_separation: Option<f64>,
    /// Peak indicator over outputs: `svd` (first singular value; outputs share units) or `sum`
    /// (sum of each output's magnitude over its maximum).
    #[arg(long, default_value = "svd", value_parser = one_of::<Indicator>(&["svd", "sum"]))]
    pub indicator: Indicator,
    /// FRF estimator for recordings.
    #[arg(long, default_value_t = ModesParams::default().estimator, value_parser = one_of::<Estimator>(&["h1", "h2"]))]
    pub estimator: Estimator,
    /// Impact window for recordings: `none`, `force-exponential` (damping corrected) or `hann`.
    #[arg(long, default_value_t = ModesParams::default().window, value_parser = one_of::<ImpactWindow>(&["none", "force-exponential", "hann"]))]
    pub window: ImpactWindow,
    /// `peak` (peak picking, the textbook's method) or `lscf` (multi-mode fit over model
    /// orders with a stabilization diagram and automatic pole selection).
    #[arg(long, default_value_t = ModesParams::default().method, value_parser = one_of::<ModesMethod>(&["peak", "lscf"]))]
    pub method: ModesMethod,
    /// LSCF: lowest and highest model order (every second order is analysed).
    #[arg(long, value_name = "LO:HI", value_parser = parse_range::<usize>)]
    pub orders: Option<(usize, usize)>,
    /// LSCF: band fitted, Hz (default: --fmin/--fmax, else every line above 0 Hz).
    #[arg(long, value_name = "LO:HI", value_parser = parse_range::<f64>)]
    pub band: Option<(f64, f64)>,
    /// LSCF: write the stabilization diagram as SVG.
    #[arg(long, value_name = "FILE.svg")]
    pub stabilization: Option<PathBuf>,
    /// LSCF: choose the stable poles nearest these frequencies instead of the automatic choice.
    #[arg(long, value_name = "HZ[,HZ]", value_delimiter = ',')]
    pub select: Option<Vec<f64>>,
    /// LSCF: list every pole of every order in the JSON (`poles`).
    #[arg(long)]
    pub poles: bool,
    /// LSCF stabilization: relative frequency tolerance between orders.
    #[arg(long, value_name = "X", default_value_t = modal::stabilization::DEFAULT_FREQ_TOL)]
    pub freq_tol: f64,
    /// LSCF stabilization: relative damping tolerance between orders.
    #[arg(long, value_name = "X", default_value_t = modal::stabilization::DEFAULT_ZETA_TOL)]
    pub zeta_tol: f64,
    /// LSCF stabilization: tolerance on 1 - MAC of the participation vectors.
    #[arg(long, value_name = "X", default_value_t = modal::stabilization::DEFAULT_MAC_TOL)]
    pub mac_tol: f64,
}

/// The request's settings from the flags.
fn params(args: &Args) -> ModesParams {
    let o = &args.opts;
    ModesParams {
        input: args.input.clone(),
        outputs: args.output.clone(),
        estimator: o.estimator,
        window: o.window,
        method: o.method,
        fmin: o.fmin,
        fmax: o.fmax,
        max_modes: o.max_modes,
        include_mains: o.include_mains,
        mains_hz: o.mains_hz.clone(),
        min_prominence: o.min_prominence,
        noise_factor: o.noise_factor,
        min_coherence: o.min_coherence,
        min_separation: o.min_separation,
        indicator: o.indicator,
        compare: None,
        orders: o.orders,
        band: o.band,
        select: o.select.clone(),
        poles: o.poles,
        freq_tol: o.freq_tol,
        zeta_tol: o.zeta_tol,
        mac_tol: o.mac_tol,
    }
}

pub fn run(args: &Args, _ctx: &Ctx) -> anyhow::Result<Outcome> {
    if let Some(out) = &args.out
        && !super::common::is_uff_path(out)
    {
        bail!(
            "--out writes UFF; name the file .uff or .unv, not '{}'",
            out.display()
        );
    }
    let req = ModesRequest {
        paths: args.files.clone(),
        read: args.read.options()?,
        params: params(args),
        compare: args.opts.compare.clone(),
        hash: args.json,
    };
    let out = modalkit::commands::modes::run(&req).map_err(command_error)?;
    if let Some(path) = &args.out {
        let bytes = out.to_uff().map_err(command_error)?;
        write_atomic(path, args.force, &args.files, &bytes)?;
    }
    if let Some(path) = &args.opts.stabilization
        && let Some(svg) = out
            .stabilization_svg()
            .context("cannot draw the stabilization diagram")?
    {
        write_atomic(path, args.force, &args.files, svg.as_bytes())?;
    }
    if let Some(path) = &args.plot
        && let Some(svg) = out.plot_svg().context("cannot draw the modes plot")?
    {
        write_atomic(path, args.force, &args.files, svg.as_bytes())?;
    }
    if args.json {
        print_json(&out.to_json().map_err(command_error)?)?;
    } else {
        print_summary(&out.summary())?;
        print_warnings(&out.warnings);
    }
    Ok(Outcome::Done)
}
