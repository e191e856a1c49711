//! `modalkit convert IN OUT`: time data between CSV, WAV, UFF 58/58b and LVM, FRFs
//! between the FRF CSV of `modalkit frf --out` and UFF 58. The format of OUT comes from its
//! extension; names, units, node/direction and sample rate are kept.

use std::path::PathBuf;

use modalkit::frf::FrfResult;
use modalkit::io::uff::{self, write::WriteOptions};
use modalkit::io::{self, WavEncoding};

use super::common::{HintExt, Outcome, ReadArgs, is_uff_path, load, with_io_hint, write_atomic};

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

fn ext(p: &std::path::Path) -> String {
    p.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default()
}

pub fn run(args: &Args, _ctx: &super::common::Ctx) -> anyhow::Result<Outcome> {
    let opts = WriteOptions {
        binary: args.uff_binary,
        double: !args.uff_single,
    };
    let inputs = [args.input.clone()];
    let out_ext = ext(&args.output);
    if !matches!(
        out_ext.as_str(),
        "csv" | "wav" | "lvm" | "uff" | "unv" | "uf"
    ) {
        return Err(anyhow::anyhow!(
            "cannot tell the output format of '{}' from its extension",
            args.output.display()
        ))
        .hint("name the output .csv, .wav, .lvm or .uff");
    }
    // FRFs: an FRF CSV in, or a UFF file holding FRFs and no time data.
    if let Some(frf) = frf_input(args)? {
        let bytes = if is_uff_path(&args.output) {
            let mut b = Vec::new();
            uff::write::write_frf(&frf, frf.settings.estimator, None, &opts, &mut b)
                .map_err(with_io_hint)?;
            b
        } else if out_ext == "csv" {
            frf.to_csv().into_bytes()
        } else {
            return Err(anyhow::anyhow!("FRFs cannot be written as WAV or LVM"))
                .hint("name the output .csv or .uff");
        };
        write_atomic(&args.output, args.force, &inputs, &bytes)?;
        eprintln!(
            "wrote {} FRF(s) on {} lines to {}",
            frf.outputs.len(),
            frf.frequency_hz.len(),
            args.output.display()
        );
        return Ok(Outcome::Done);
    }
    let (rec, warnings, _) = load(&args.input, &args.read, false)?;
    super::common::print_warnings(&warnings);
    match out_ext.as_str() {
        "wav" => {
            if args.output.exists() && !args.force {
                return Err(anyhow::anyhow!(
                    "'{}' already exists",
                    args.output.display()
                ))
                .hint("choose another name, or pass --force to replace it");
            }
            io::write_wav(&rec, &args.output, WavEncoding::Float32).map_err(with_io_hint)?;
        }
        "csv" => {
            let mut b = Vec::new();
            io::write_csv(&rec, &mut b).map_err(with_io_hint)?;
            write_atomic(&args.output, args.force, &inputs, &b)?;
        }
        "lvm" => {
            let mut b = Vec::new();
            io::write_lvm(&rec, &mut b).map_err(with_io_hint)?;
            write_atomic(&args.output, args.force, &inputs, &b)?;
        }
        _ => {
            let mut b = Vec::new();
            uff::write::write_recording(&rec, &opts, &mut b).map_err(with_io_hint)?;
            write_atomic(&args.output, args.force, &inputs, &b)?;
        }
    }
    eprintln!(
        "wrote {} channel(s), {} samples at {} Hz to {}",
        rec.channels.len(),
        rec.len(),
        rec.sample_rate_hz,
        args.output.display()
    );
    Ok(Outcome::Done)
}

/// The FRFs of the input, when it is an FRF CSV or a UFF file with FRFs and no time data.
fn frf_input(args: &Args) -> anyhow::Result<Option<FrfResult>> {
    if is_uff_path(&args.input) {
        let name = args.input.display().to_string();
        let bytes = std::fs::read(&args.input)
            .map_err(|source| io::IoError::Io {
                path: name.clone(),
                source,
            })
            .map_err(with_io_hint)?;
        let opts = args.read.options()?;
        let file = uff::parse(&bytes, &name, &opts.uff).map_err(with_io_hint)?;
        let time = file.functions().any(|(f, _)| f.function_type == 1);
        let frf = file.functions().any(|(f, _)| f.function_type == 4);
        if frf && !time {
            return Ok(Some(file.frf_result(&name).map_err(with_io_hint)?));
        }
        return Ok(None);
    }
    if ext(&args.input) == "csv" {
        use std::io::BufRead;
        let f = std::fs::File::open(&args.input)?;
        let mut first = String::new();
        std::io::BufReader::new(f).read_line(&mut first)?;
        if first.trim_start().starts_with("# modalkit: frf") {
            return Ok(Some(
                FrfResult::read_csv(&args.input).map_err(anyhow::Error::new)?,
            ));
        }
    }
    Ok(None)
}
