//! `modalkit damping`: damping from a free-decay record (log decrement with a 95 % interval,
//! Hilbert envelope, amplitude dependence, half-power on the record's spectrum).

use std::path::PathBuf;

use modalkit::commands::damping::{DampingParams, DampingRequest, Physical, run as run_damping};

use super::common::{
    Ctx, Outcome, ReadArgs, command_error, flagify, print_json, print_summary, print_warnings,
    write_atomic,
};

/// Damping of a free decay: logarithmic decrement (least-squares fit of ln|peak| over all
/// usable peaks, with R^2 and a 95 % interval for zeta), the textbook's n-cycle form, the
/// Hilbert envelope as a second estimate, zeta over successive windows (amplitude
/// dependence) and the half-power width of the record's own spectrum.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recording (CSV, WAV, UFF 58/58b or LVM) of a free decay.
    pub file: PathBuf,
    /// The channel, band, fit window and exponential-window settings.
    #[command(flatten)]
    pub params: DampingParams,
    // Mass and stiffness, or inertia and torsional stiffness: the CLI's side of
    // `DampingParams::physical`, which `Physical::from_parts` checks as a pair.
    /// Mass m, kg (with --stiffness: report c = 2 zeta sqrt(k m)).
    #[arg(long, value_name = "KG")]
    pub mass: Option<f64>,
    /// Stiffness k, N/m (with --mass).
    #[arg(long, value_name = "N_PER_M")]
    pub stiffness: Option<f64>,
    /// Torsional: moment of inertia J, kg m^2 (with --torsional-stiffness: c_theta = 2 zeta J w_n).
    #[arg(long, value_name = "KG_M2")]
    pub inertia: Option<f64>,
    /// Torsional stiffness k_theta, N m/rad (with --inertia).
    #[arg(long, value_name = "NM_PER_RAD")]
    pub torsional_stiffness: Option<f64>,
    #[command(flatten)]
    pub read: ReadArgs,
    /// Print one JSON document on stdout instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Write a plot (SVG): the record, the peaks used and the fitted envelope.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Replace an existing plot file.
    #[arg(long)]
    pub force: bool,
}

pub fn run(args: &Args, _ctx: &Ctx) -> anyhow::Result<Outcome> {
    let read = args.read.options()?;
    let params = DampingParams {
        physical: Physical::from_parts(
            args.mass,
            args.stiffness,
            args.inertia,
            args.torsional_stiffness,
        )
        .map_err(command_error)?,
        ..args.params.clone()
    };
    let req = DampingRequest {
        path: args.file.clone(),
        read,
        params,
        hash: args.json,
    };
    let mut out = run_damping(&req).map_err(command_error)?;
    if let Some(path) = &args.plot {
        let svg = out.plot_svg()?;
        write_atomic(
            path,
            args.force,
            std::slice::from_ref(&args.file),
            svg.as_bytes(),
        )?;
    }
    if args.json {
        out.settings.exp_window_tau_source = out
            .settings
            .exp_window_tau_source
            .map(|s| flagify(&s).trim_matches('`').to_string());
        print_json(out.to_json().map_err(command_error)?)?;
    } else {
        print_warnings(&out.warnings);
        print_summary(&out.summary())?;
    }
    Ok(Outcome::Done)
}
