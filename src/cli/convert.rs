//! `modalkit convert IN OUT`: time data between CSV, WAV, UFF 58/58b and LVM, FRFs
//! between the FRF CSV of `modalkit frf --out` and UFF 58. The format of OUT comes from its
//! extension; names, units, node/direction and sample rate are kept.

use std::path::PathBuf;

use modalkit::commands::convert::{self, ConvertFormat, ConvertRequest, Converted};
use modalkit::io::uff::write::WriteOptions;

use super::common::{Outcome, ReadArgs, command_error, print_warnings, write_atomic};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Input: CSV, WAV, UFF (58/58b time responses or FRFs), LVM, or an FRF CSV.
    pub input: PathBuf,
    /// Output: `.csv`, `.wav` (float32), `.lvm` (LabVIEW Measurement) or `.uff`/`.unv` (ASCII 58
    /// unless --uff-binary).
    pub output: PathBuf,
    /// Write UFF as binary 58b (little endian) instead of ASCII 58.
    #[arg(long)]
    pub uff_binary: bool,
    /// Write UFF values in single precision (E13.5 / float32) instead of double.
    #[arg(long)]
    pub uff_single: bool,
    /// Replace an existing output file.
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub read: ReadArgs,
}

pub fn run(args: &Args, _ctx: &super::common::Ctx) -> anyhow::Result<Outcome> {
    let format = ConvertFormat::from_path(&args.output).map_err(command_error)?;
    let req = ConvertRequest {
        input: args.input.clone(),
        format,
        read: args.read.options()?,
        uff: WriteOptions {
            binary: args.uff_binary,
            double: !args.uff_single,
        },
    };
    let out = convert::run(&req).map_err(command_error)?;
    print_warnings(&out.warnings);
    write_atomic(
        &args.output,
        args.force,
        std::slice::from_ref(&args.input),
        &out.bytes,
    )?;
    match out.converted {
        Converted::Frf { outputs, lines } => eprintln!(
            "wrote {outputs} FRF(s) on {lines} lines to {}",
            args.output.display()
        ),
        Converted::Time {
            channels,
            samples,
            sample_rate_hz,
        } => eprintln!(
            "wrote {channels} channel(s), {samples} samples at {sample_rate_hz} Hz to {}",
            args.output.display()
        ),
    }
    Ok(Outcome::Done)
}
