//! `tcvt design`: print a design file (TOML, SI units) to copy and edit.

use super::print_stdout;
use anyhow::{bail, Result};
use clap::Args;
use std::path::PathBuf;
use tcvt::design::{Design, Lubricant};

#[derive(Debug, Args)]
pub struct DesignArgs {
    /// Start from this design file instead of the paper's Table 3 (validated first).
    #[arg(long)]
    pub from: Option<PathBuf>,
    /// Replace the traction fluid by a named preset (table3, traction_fluid_80c, mineral_oil_100c, thin_fluid_120c).
    #[arg(long)]
    pub lubricant: Option<String>,
}

pub fn run(args: DesignArgs) -> Result<()> {
    let mut d = match &args.from {
        Some(p) => Design::load(p)?,
        None => Design::default(),
    };
    if let Some(name) = &args.lubricant {
        match Lubricant::preset(name) {
            Some(l) => d.lubricant = l,
            None => bail!(
                "--lubricant {name:?}: allowed presets are {}",
                Lubricant::PRESETS.join(", ")
            ),
        }
    }
    print_stdout(&format!(
        "# tcvt design — SI units: m, Pa, Pa·s, N; angles in degrees where the field says _deg.\n\
         # cam.lead in m per revolution; bearing loss T = coefficient·[(Q_E+Q_S)cos γ]^exponent (Eq. 23).\n{}",
        d.to_toml_string()
    ))
}
