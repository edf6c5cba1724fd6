//! One batch interface for cavity solves: N (design, operating point) pairs in, N result
//! rows out, on the CPU (rayon, f64) now and on the GPU (f32) behind the same call.

use crate::design::Design;
use crate::physics::{solve, CavityResult, OperatingPoint, SolverConfig};
use rayon::prelude::*;

/// One job of a batch: an index into the batch's design table and an operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Job {
    pub design: u32,
    pub point: OperatingPoint,
}

/// Solve every job on the CPU reference path, in parallel over all rayon threads.
pub fn solve_cpu(designs: &[Design], jobs: &[Job], cfg: &SolverConfig) -> Vec<CavityResult> {
    jobs.par_iter()
        .map(|j| solve(&designs[j.design as usize], &j.point, cfg))
        .collect()
}

/// Solve every job on the CPU on the calling thread only.
pub fn solve_cpu_serial(designs: &[Design], jobs: &[Job], cfg: &SolverConfig) -> Vec<CavityResult> {
    jobs.iter()
        .map(|j| solve(&designs[j.design as usize], &j.point, cfg))
        .collect()
}
