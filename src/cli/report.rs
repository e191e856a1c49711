//! `modalkit report`.

use super::common::{Ctx, Outcome};

#[derive(Debug, clap::Args)]
pub struct Args {}

pub fn run(_args: &Args, _ctx: &Ctx) -> anyhow::Result<Outcome> {
    anyhow::bail!("'modalkit report' is not implemented yet")
}
