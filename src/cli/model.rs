//! `modalkit model`: analytic SDOF/MDOF natural frequencies, damping and mode shapes.

use modalkit::commands::model::{MdofRequest, SdofRequest, mdof as run_mdof, sdof as run_sdof};

use super::common::{Ctx, Outcome, command_error, print_json, print_summary};

#[derive(Debug, clap::Subcommand)]
pub enum Command {
    /// Single degree of freedom m x'' + c x' + k x = F: natural and damped frequency, period,
    /// critical damping, damping ratio and case, log decrement, FRF peak.
    #[command(after_long_help = "Examples:\n  \
        modalkit model sdof --mass 49.2e-3 --stiffness 857.8 --damping 7.8\n  \
        modalkit model sdof --mass 3 --stiffness 43 --zeta 0.0879 --json")]
    Sdof(ModelArgs<SdofRequest>),
    /// Lumped MDOF system M x'' + C x' + K x = F: natural frequencies, modal damping and mode
    /// shapes (generalized eigenproblem K u = w^2 M u by Cholesky; shapes scaled so the largest
    /// component is +1).
    #[command(
        after_long_help = "Matrices are rows separated by ';', entries by ','.\n\n\
        Examples:\n  \
        modalkit model mdof --mass \"9,0;0,1\" --stiffness \"27,-3;-3,3\"\n  \
        modalkit model mdof --mass \"2,0;0,1\" --stiffness \"30,-10;-10,10\" --damping \"1.5,-1;-1,1\" --json\n  \
        modalkit model mdof --mass \"1,0;0,1\" --stiffness \"2,-1;-1,2\" --zeta 0.02"
    )]
    Mdof(ModelArgs<MdofRequest>),
}

/// A model's flags: its request, then `--json`.
#[derive(Debug, clap::Args)]
pub struct ModelArgs<R: clap::Args> {
    #[command(flatten)]
    pub request: R,
    /// Print one JSON document on stdout instead of the text.
    #[arg(long)]
    pub json: bool,
}

pub fn run(command: &Command, _ctx: &Ctx) -> anyhow::Result<Outcome> {
    match command {
        Command::Sdof(a) => sdof(a),
        Command::Mdof(a) => mdof(a),
    }
}

fn sdof(args: &ModelArgs<SdofRequest>) -> anyhow::Result<Outcome> {
    let out = run_sdof(&args.request).map_err(command_error)?;
    if args.json {
        print_json(out.to_json().map_err(command_error)?)?;
        return Ok(Outcome::Done);
    }
    print_summary(&out.summary())?;
    Ok(Outcome::Done)
}

fn mdof(args: &ModelArgs<MdofRequest>) -> anyhow::Result<Outcome> {
    let result = run_mdof(&args.request).map_err(command_error)?;
    if args.json {
        print_json(result.to_json().map_err(command_error)?)?;
        return Ok(Outcome::Done);
    }
    print_summary(&result.summary())?;
    Ok(Outcome::Done)
}
