//! The paper's section 2 in f64: one module per step, named after the physics.
//!
//! | module | paper |
//! |---|---|
//! | [`geometry`] | Eqs. 1-13: contact points, frames, Φ, principal radii |
//! | [`contact`] | Hertz contact (exact, elliptic integrals), Eq. 21 |
//! | [`lubricant`] | Eqs. 18-20: τ_L, Roelands viscosity, Hamrock-Dowson film |
//! | [`kinematics`] | Eqs. 14-16: slip, side-slip, spin |
//! | [`traction`] | Eq. 17: forces and spin moment, pole-resolving quadrature |
//! | [`traction_simd`], [`simd_math`] | Eq. 17 over f64 SIMD lanes (AVX-512/AVX2/portable) |
//! | [`cam`] | Eqs. 22-23: loading cam (+ preload), bearing loss |
//! | [`cavity`] | steady state of a cavity: slips from the disk and roller balances |
//! | [`validity`] | the model's validity limits: hard statuses and soft warnings (docs/validity.md) |

pub mod cam;
pub mod cavity;
pub mod contact;
pub mod geometry;
pub mod kinematics;
pub mod lubricant;
pub mod simd_math;
pub mod traction;
pub mod traction_simd;
pub mod validity;

pub use cavity::{
    solve, solve_from, CavityResult, ContactResult, Losses, OperatingPoint, Search, SlipGuess, SolverConfig,
    Status,
};
