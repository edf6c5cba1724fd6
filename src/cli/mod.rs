//! The command line's verbs, one module each. `anyhow` lives here and in main.rs only.

pub mod accel;
pub mod bench;
pub mod design;
pub mod info;
pub mod plot;
pub mod point;
pub mod report;
pub mod sweep;
pub mod validate;
