//! `modalkit modes`: modal parameters by peak picking or LSCF, from raw recordings (the FRF
//! step runs first) or from FRF files written by `modalkit frf --out`. Flags ->
//! [`ModesRequest`], then the table, the JSON document and files.

use std::path::PathBuf;

use anyhow::{Context, bail};

use modalkit::commands::modes::{ModesParams, ModesRequest};

use super::common::{
    Ctx, Outcome, ReadArgs, command_error, print_json, print_summary, print_warnings, write_atomic,
};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recordings (CSV/WAV: one continuous hammer record, or one file per hit), or FRF CSVs
    /// written by `modalkit frf --out` (detected from their header).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Peak-picking, LSCF and FRF settings (boxed: the flag set is large).
    #[command(flatten)]
    pub params: Box<ModesParams>,
    /// Baseline result (`modalkit modes --json` output) to compare with: MAC and frequency shift
    /// per mode; shifts beyond 10% are flagged.
    #[arg(long, value_name = "FILE.json")]
    pub compare: Option<PathBuf>,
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
    /// LSCF: write the stabilization diagram as SVG.
    #[arg(long, value_name = "FILE.svg")]
    pub stabilization: Option<PathBuf>,
    /// Replace an existing plot or output file.
    #[arg(long)]
    pub force: bool,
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
        params: (*args.params).clone(),
        compare: args.compare.clone(),
        hash: args.json,
    };
    let out = modalkit::commands::modes::run(&req).map_err(command_error)?;
    if let Some(path) = &args.out {
        let bytes = out.to_uff().map_err(command_error)?;
        write_atomic(path, args.force, &args.files, &bytes)?;
    }
    if let Some(path) = &args.stabilization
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
        print_json(out.to_json().map_err(command_error)?)?;
    } else {
        print_summary(&out.summary())?;
        print_warnings(&out.warnings);
    }
    Ok(Outcome::Done)
}
