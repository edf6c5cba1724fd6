//! Design-space sweeps: a TOML sweep file ([`spec`]) → designs generated lazily by index
//! ([`generate`]: product of axes, Latin hypercube or Sobol samples) → the chunked runner
//! ([`runner`]: shards, resume, atomic files; the folder's [`layout`], [`lock`] and
//! [`manifest`]s) → Parquet tables with units ([`tables`]); [`collect`] unites finished
//! shards into one dataset.
//! Every cavity solve goes through [`crate::batch::Solver`], so the sweep runs on whichever
//! backend the user picked.

pub mod collect;
pub mod generate;
pub mod layout;
pub mod lock;
pub mod manifest;
pub mod runner;
pub mod spec;
pub mod tables;

pub use generate::{id_hex, Generated, PointSpec};
pub use layout::{Layout, Shard};
pub use runner::{run, Progress, Report, RunOptions, RunSummary, SweepError};
pub use spec::{Placement, Powertrain, SpecError, SweepSpec};

/// The built-in sweep `tcvt sweep` runs without a file: the paper's three placements
/// (none, p4_wheels, p3_driveshaft) on Table 3 plus a small geometry study around it.
pub const DEFAULT_SWEEP: &str = include_str!("../../sweeps/default.toml");

/// The built-in sweep, parsed.
pub fn default_spec() -> Result<SweepSpec, SpecError> {
    SweepSpec::parse(
        DEFAULT_SWEEP,
        "built-in default sweep (sweeps/default.toml)",
        None,
    )
}

#[cfg(test)]
mod tests {
    #[test]
    fn default_sweep_parses() {
        let s = super::default_spec().unwrap();
        assert!(s.total >= 3);
    }
}
