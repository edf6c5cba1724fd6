//! The command line's verbs, one module each. `anyhow` lives here and in main.rs only.

pub mod accel;
pub mod design;
pub mod point;
pub mod sweep;
