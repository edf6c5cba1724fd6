use anyhow::{bail, Result};
use clap::Args;
#[derive(Debug, Args)]
pub struct BenchArgs {
    #[arg(long)]
    pub json: bool,
}
pub fn run(_a: BenchArgs) -> Result<()> {
    bail!("temporary")
}
