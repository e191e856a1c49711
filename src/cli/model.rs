//! `modalkit model`.

use super::common::{Ctx, Outcome};

#[derive(Debug, clap::Subcommand)]
pub enum Command {}

pub fn run(_command: &Command, _ctx: &Ctx) -> anyhow::Result<Outcome> {
    anyhow::bail!("'modalkit model' is not implemented yet")
}
