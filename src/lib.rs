//! tcvt: a GPU-accelerated design-space explorer for hybrid powertrains built around a
//! half-toroidal CVT (Raizer, Dedini et al., *Performance of hybrid vehicles equipped with
//! toroidal CVT*; corrections and decisions in docs/model.md).
//!
//! SI units everywhere inside: m, N, Pa, Pa·s, rad, rad/s, N·m, W, J, s.

pub mod batch;
pub mod design;
pub mod fields;
pub mod gpu;
pub mod output;
pub mod physics;
pub mod plot;
pub mod report;
pub mod sweep;
pub mod units;
pub mod vehicle;

pub use design::Design;
pub use physics::{CavityResult, OperatingPoint, Status};
