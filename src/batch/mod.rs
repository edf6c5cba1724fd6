//! One batch interface for cavity solves: N (design, operating point) pairs in, N result
//! rows out, on the CPU (rayon, f64) or on the GPU (f32) behind the same call. The vehicle
//! launch and the sweeps ask this interface for their cavity solves and never know which
//! backend answered.

use crate::design::Design;
use crate::gpu::{GpuContext, GpuError, GpuSolver};
use crate::physics::{solve, CavityResult, OperatingPoint, SolverConfig};
use rayon::prelude::*;

/// One job of a batch: an index into the batch's design table and an operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Job {
    pub design: u32,
    pub point: OperatingPoint,
}

/// Which backend a batch runs on, as the user asks for it (`--backend`).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum BackendChoice {
    /// A GPU adapter when one exists, else the CPU (saying so on stderr).
    #[default]
    Auto,
    /// A GPU adapter, or an error.
    Gpu,
    /// The f64 CPU reference path on all threads.
    Cpu,
}

#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    #[error("--backend gpu: no GPU adapter found ({0})")]
    NoAdapter(String),
    #[error("job {index} names design {design}, but the batch has {designs} designs")]
    BadDesignIndex {
        index: usize,
        design: u32,
        designs: usize,
    },
    #[error("GPU: {0}")]
    Gpu(String),
}

/// The backend a [`Solver`] resolved to.
#[derive(Debug)]
pub enum Backend {
    Cpu,
    /// The f32 WGSL path on one wgpu adapter.
    Gpu(Box<GpuSolver>),
}

impl From<GpuError> for BatchError {
    fn from(e: GpuError) -> Self {
        match e {
            GpuError::NoAdapter(m) => BatchError::NoAdapter(m),
            other => BatchError::Gpu(other.to_string()),
        }
    }
}

/// A batch cavity solver on one backend.
#[derive(Debug)]
pub struct Solver {
    backend: Backend,
    cfg: SolverConfig,
}

impl Solver {
    /// The CPU reference solver.
    pub fn cpu() -> Solver {
        Solver {
            backend: Backend::Cpu,
            cfg: SolverConfig::default(),
        }
    }

    /// The GPU solver on an already opened context (tests and benches inject their own).
    pub fn gpu(ctx: GpuContext) -> Result<Solver, BatchError> {
        Ok(Solver {
            backend: Backend::Gpu(Box::new(GpuSolver::new(ctx)?)),
            cfg: SolverConfig::default(),
        })
    }

    /// Resolve a backend choice. `Auto` takes the best GPU adapter wgpu sees (a real GPU
    /// first, a software adapter such as lavapipe last), and otherwise falls back to the CPU
    /// and says so on stderr; `Gpu` without an adapter is an error.
    pub fn new(choice: BackendChoice) -> Result<Solver, BatchError> {
        match choice {
            BackendChoice::Cpu => Ok(Solver::cpu()),
            BackendChoice::Gpu => Solver::gpu(GpuContext::new()?),
            BackendChoice::Auto => match GpuContext::new().map_err(BatchError::from).and_then(Solver::gpu) {
                Ok(s) => Ok(s),
                Err(e) => {
                    eprintln!(
                        "tcvt: WARNING: no usable GPU ({e}); falling back to the CPU (f64 reference path, {} threads)",
                        rayon::current_num_threads()
                    );
                    Ok(Solver::cpu())
                }
            },
        }
    }

    /// The backend this solver resolved to.
    pub fn backend(&self) -> &Backend {
        &self.backend
    }

    pub fn config(&self) -> &SolverConfig {
        &self.cfg
    }

    /// "cpu" or "gpu".
    pub fn backend_name(&self) -> &'static str {
        match self.backend {
            Backend::Cpu => "cpu",
            Backend::Gpu(_) => "gpu",
        }
    }

    /// A human name of the device: the adapter's name, or the CPU's thread count.
    pub fn device_name(&self) -> String {
        match &self.backend {
            Backend::Cpu => format!("CPU f64 reference, {} threads", rayon::current_num_threads()),
            Backend::Gpu(g) => format!(
                "{} ({}, {}) f32",
                g.ctx.summary.name, g.ctx.summary.backend, g.ctx.summary.device_type
            ),
        }
    }

    /// Solve every job; results in job order.
    pub fn solve(&self, designs: &[Design], jobs: &[Job]) -> Result<Vec<CavityResult>, BatchError> {
        for (index, j) in jobs.iter().enumerate() {
            if j.design as usize >= designs.len() {
                return Err(BatchError::BadDesignIndex {
                    index,
                    design: j.design,
                    designs: designs.len(),
                });
            }
        }
        match &self.backend {
            Backend::Cpu => Ok(solve_cpu(designs, jobs, &self.cfg)),
            Backend::Gpu(g) => Ok(g.solve(designs, jobs, &self.cfg)?),
        }
    }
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
