//! `modalkit frf`.

use super::common::{Ctx, Outcome};

#[derive(Debug, clap::Args)]
pub struct Args {}

pub fn run(_args: &Args, _ctx: &Ctx) -> anyhow::Result<Outcome> {
    anyhow::bail!("'modalkit frf' is not implemented yet")
}
