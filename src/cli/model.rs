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
    Sdof(SdofArgs),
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
    Mdof(MdofArgs),
}

#[derive(Debug, clap::Args)]
pub struct SdofArgs {
    /// Mass m in kg.
    #[arg(long, value_name = "KG")]
    pub mass: f64,
    /// Stiffness k in N/m.
    #[arg(long, value_name = "N_PER_M")]
    pub stiffness: f64,
    /// Viscous damping coefficient c in kg/s (N s/m). Default 0.
    #[arg(long, value_name = "C", conflicts_with = "zeta")]
    pub damping: Option<f64>,
    /// Damping ratio zeta = c / (2 sqrt(k m)) instead of --damping.
    #[arg(long, value_name = "Z")]
    pub zeta: Option<f64>,
    /// Print one JSON document on stdout instead of the text.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, clap::Args)]
pub struct MdofArgs {
    /// Mass matrix M in kg: rows separated by ';', entries by ',' (e.g. "2,0;0,1").
    #[arg(long, value_name = "M11,M12;M21,M22", allow_hyphen_values = true)]
    pub mass: String,
    /// Stiffness matrix K in N/m, same layout.
    #[arg(long, value_name = "K11,K12;K21,K22", allow_hyphen_values = true)]
    pub stiffness: String,
    /// Damping matrix C in kg/s, same layout (general viscous damping allowed).
    #[arg(
        long,
        value_name = "C11,C12;C21,C22",
        allow_hyphen_values = true,
        conflicts_with = "zeta"
    )]
    pub damping: Option<String>,
    /// Modal damping ratios instead of --damping, one per mode in order of frequency (the last
    /// repeats), e.g. 0.02 or 0.01,0.02,0.03.
    #[arg(long, value_name = "Z1,Z2,...", value_delimiter = ',')]
    pub zeta: Option<Vec<f64>>,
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

fn sdof(args: &SdofArgs) -> anyhow::Result<Outcome> {
    let out = run_sdof(&SdofRequest {
        mass_kg: args.mass,
        stiffness_n_per_m: args.stiffness,
        damping_kg_per_s: args.damping,
        zeta: args.zeta,
    })
    .map_err(command_error)?;
    if args.json {
        print_json(&out.to_json().map_err(command_error)?)?;
        return Ok(Outcome::Done);
    }
    print_summary(&out.summary())?;
    Ok(Outcome::Done)
}

fn mdof(args: &MdofArgs) -> anyhow::Result<Outcome> {
    let result = run_mdof(&MdofRequest {
        mass: args.mass.clone(),
        stiffness: args.stiffness.clone(),
        damping: args.damping.clone(),
        zeta: args.zeta.clone(),
    })
    .map_err(command_error)?;
    if args.json {
        print_json(&result.to_json().map_err(command_error)?)?;
        return Ok(Outcome::Done);
    }
    print_summary(&result.summary())?;
    Ok(Outcome::Done)
}
