//! One batch interface for cavity solves: N (design, operating point) pairs in, N result
//! rows out, on the CPU (rayon, f64) or on the GPU (f32) behind the same call. The vehicle
//! launch and the sweeps ask this interface for their cavity solves and never know which
//! backend answered.
//!
//! Dependencies run one way: cli → sweep / vehicle → batch → gpu, physics. The GPU solver
//! front ([`GpuSolver`]) and the CPU-vs-GPU comparison ([`validate`]) live here, so `gpu/`
//! is a leaf that knows nothing of jobs or batches.
//!
//! Backend policy (`--backend auto`, docs/gpu.md): a real GPU on a validated backend
//! ([`crate::gpu::GpuContext::auto`]), never a software adapter nor GL; batches of fewer
//! than [`GPU_MIN_BATCH`] jobs go to the CPU path even then (a GPU solve pays a fixed cost
//! per dispatch). `--backend gpu` takes any adapter and sends it every batch.

mod gpu;
pub mod validate;

use crate::design::Design;
use crate::gpu::{GpuContext, GpuError};
use crate::physics::{solve, solve_from, CavityResult, OperatingPoint, SlipGuess, SolverConfig};
pub use gpu::{search_figures, GpuSolver, SearchFigure};
use rayon::prelude::*;

/// Smallest batch `--backend auto` sends to a GPU; smaller ones are solved on the CPU.
///
/// A GPU batch pays a fixed cost (init pass, a submit and a read-back per 8 steps, the
/// row read-back) that a batch of one or two solves does not earn back. Measured with
/// `tcvt info --crossover` on lavapipe, the only adapter lent so far (2-core Xeon shared
/// with other builds, three runs): the GPU took 2.5-2.8× the CPU's time (all threads) for
/// 1 job, 1.5-1.8× for 2, 0.65-0.94× for 4, 0.11-0.55× for 8 and below 0.45× for every
/// larger batch up to 1024; so the GPU is faster from 4 jobs on. A real GPU has a smaller
/// fixed cost and a faster CPU beside it: `scripts/gpu-check.sh` re-measures it there
/// (`crossover`), and so should any change to the CPU solver's speed.
/// [`GPU_MIN_BATCH_ENV`] overrides it.
pub const GPU_MIN_BATCH: usize = 4;

/// Environment variable that overrides [`GPU_MIN_BATCH`] (a whole number of jobs, ≥ 0).
pub const GPU_MIN_BATCH_ENV: &str = "TCVT_GPU_MIN_BATCH";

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
    /// A real GPU (discrete, integrated or virtual; never a software adapter such as
    /// lavapipe, nor GL) when one exists, else the CPU (saying so on stderr). Batches too
    /// small to pay for a GPU dispatch run on the CPU.
    #[default]
    Auto,
    /// Any GPU adapter, software ones included (the GPU tests use lavapipe), or an error.
    Gpu,
    /// The f64 CPU reference path on all threads.
    Cpu,
}

/// Which backend answers: the one a [`Solver`] resolved to, or the one a batch ran on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BackendKind {
    /// The f64 CPU reference path.
    Cpu,
    /// The f32 WGSL path.
    Gpu,
}

impl BackendKind {
    /// "cpu" or "gpu": the `backend` key of the Parquet files' metadata.
    pub fn as_str(self) -> &'static str {
        match self {
            BackendKind::Cpu => "cpu",
            BackendKind::Gpu => "gpu",
        }
    }
}

impl std::fmt::Display for BackendKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    #[error("job {index} names design {design}, but the batch has {designs} designs")]
    BadDesignIndex {
        index: usize,
        design: u32,
        designs: usize,
    },
    #[error("{GPU_MIN_BATCH_ENV} = {value:?}: expected a whole number of jobs in [0, inf)")]
    BadMinBatch { value: String },
    #[error(transparent)]
    Gpu(#[from] GpuError),
}

/// The backend a [`Solver`] resolved to.
#[derive(Debug)]
pub enum Backend {
    Cpu,
    /// The f32 WGSL path on one wgpu adapter.
    Gpu(Box<GpuSolver>),
}

/// A batch cavity solver on one backend.
#[derive(Debug)]
pub struct Solver {
    backend: Backend,
    cfg: SolverConfig,
    /// Batches smaller than this go to the CPU path (0 on an explicit GPU choice).
    gpu_min_batch: usize,
}

/// [`GPU_MIN_BATCH`], or its override from [`GPU_MIN_BATCH_ENV`].
pub fn gpu_min_batch() -> Result<usize, BatchError> {
    match std::env::var(GPU_MIN_BATCH_ENV) {
        Err(_) => Ok(GPU_MIN_BATCH),
        Ok(v) => v.trim().parse().map_err(|_| BatchError::BadMinBatch { value: v }),
    }
}

impl Solver {
    /// The CPU reference solver.
    pub fn cpu() -> Solver {
        Solver {
            backend: Backend::Cpu,
            cfg: SolverConfig::default(),
            gpu_min_batch: 0,
        }
    }

    /// The GPU solver on an already opened context (tests and benches inject their own):
    /// every batch runs on it, whatever its size.
    pub fn gpu(ctx: GpuContext) -> Result<Solver, BatchError> {
        Ok(Solver {
            backend: Backend::Gpu(Box::new(GpuSolver::new(ctx)?)),
            cfg: SolverConfig::default(),
            gpu_min_batch: 0,
        })
    }

    /// Resolve a backend choice. `Auto` takes a real GPU ([`GpuContext::auto`]) with the
    /// small-batch rule ([`gpu_min_batch`]), and otherwise the CPU, saying so on stderr;
    /// `Gpu` takes any adapter ([`GpuContext::new`]) and is an error without one.
    pub fn new(choice: BackendChoice) -> Result<Solver, BatchError> {
        match choice {
            BackendChoice::Cpu => Ok(Solver::cpu()),
            BackendChoice::Gpu => Solver::gpu(GpuContext::new()?),
            BackendChoice::Auto => {
                let min_batch = gpu_min_batch()?;
                match GpuContext::auto().map_err(BatchError::from).and_then(Solver::gpu) {
                    Ok(s) => Ok(s.with_gpu_min_batch(min_batch)),
                    Err(e) => {
                        eprintln!(
                            "tcvt: --backend auto: {e}; using the CPU (f64 reference path, {} threads)",
                            rayon::current_num_threads()
                        );
                        Ok(Solver::cpu())
                    }
                }
            }
        }
    }

    /// The same backend with other solver settings (e.g. [`crate::physics::cavity::Search`]'s
    /// reference search, to count what the old solver took).
    pub fn with_config(mut self, cfg: SolverConfig) -> Solver {
        self.cfg = cfg;
        self
    }

    /// Send batches of fewer than `n` jobs to the CPU path (a GPU solver only).
    pub fn with_gpu_min_batch(mut self, n: usize) -> Solver {
        self.gpu_min_batch = n;
        self
    }

    /// The smallest batch the GPU answers (0 on the CPU backend and on `--backend gpu`).
    pub fn gpu_min_batch(&self) -> usize {
        self.gpu_min_batch
    }

    /// The backend this solver resolved to.
    pub fn backend(&self) -> &Backend {
        &self.backend
    }

    pub fn config(&self) -> &SolverConfig {
        &self.cfg
    }

    /// The backend this solver resolved to, as a kind.
    pub fn kind(&self) -> BackendKind {
        match self.backend {
            Backend::Cpu => BackendKind::Cpu,
            Backend::Gpu(_) => BackendKind::Gpu,
        }
    }

    /// The backend that answers a batch of `jobs` jobs: the CPU below the small-batch rule.
    pub fn kind_for(&self, jobs: usize) -> BackendKind {
        match self.backend {
            Backend::Gpu(_) if jobs >= self.gpu_min_batch => BackendKind::Gpu,
            _ => BackendKind::Cpu,
        }
    }

    /// "cpu" or "gpu" (the Parquet `backend` metadata): [`Solver::kind`] as text.
    pub fn backend_name(&self) -> &'static str {
        self.kind().as_str()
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

    /// Solve every job; results in job order. The design indices are checked here, once,
    /// for either backend.
    pub fn solve(&self, designs: &[Design], jobs: &[Job]) -> Result<Vec<CavityResult>, BatchError> {
        check_jobs(designs, jobs)?;
        match (&self.backend, self.kind_for(jobs.len())) {
            (Backend::Gpu(g), BackendKind::Gpu) => Ok(g.solve(designs, jobs, &self.cfg)?),
            _ => Ok(solve_cpu(designs, jobs, &self.cfg)),
        }
    }

    /// Solve every job from a caller's guess (`guesses[i]` for `jobs[i]`, None: cold; a
    /// shorter slice leaves the rest cold) and return with each result the guess it makes for
    /// a neighbour ([`solve_from`]). Only the CPU path starts from the guesses: the GPU
    /// backend solves as [`Solver::solve`] does and returns no guesses.
    pub fn solve_from(
        &self,
        designs: &[Design],
        jobs: &[Job],
        guesses: &[Option<SlipGuess>],
    ) -> Result<Vec<(CavityResult, Option<SlipGuess>)>, BatchError> {
        check_jobs(designs, jobs)?;
        match (&self.backend, self.kind_for(jobs.len())) {
            (Backend::Gpu(g), BackendKind::Gpu) => Ok(g
                .solve(designs, jobs, &self.cfg)?
                .into_iter()
                .map(|r| (r, None))
                .collect()),
            _ => Ok(solve_cpu_from(designs, jobs, guesses, &self.cfg)),
        }
    }

    /// Solve `jobs` as runs of `chain` consecutive jobs (the last run may be shorter), each
    /// job of a run warm-started from the solutions before it in the run
    /// ([`solve_cpu_chains`]): a map line along its torque axis. Results in job order; the
    /// GPU backend solves as [`Solver::solve`] does.
    pub fn solve_chains(
        &self,
        designs: &[Design],
        jobs: &[Job],
        chain: usize,
    ) -> Result<Vec<CavityResult>, BatchError> {
        check_jobs(designs, jobs)?;
        match (&self.backend, self.kind_for(jobs.len())) {
            (Backend::Gpu(g), BackendKind::Gpu) => Ok(g.solve(designs, jobs, &self.cfg)?),
            _ => Ok(solve_cpu_chains(designs, jobs, chain, &self.cfg)),
        }
    }
}

/// Every job's design index within the design table.
fn check_jobs(designs: &[Design], jobs: &[Job]) -> Result<(), BatchError> {
    for (index, j) in jobs.iter().enumerate() {
        if j.design as usize >= designs.len() {
            return Err(BatchError::BadDesignIndex {
                index,
                design: j.design,
                designs: designs.len(),
            });
        }
    }
    Ok(())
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

/// [`solve_cpu`] from per-job guesses (`guesses[i]` for `jobs[i]`; missing: cold), each result
/// with the guess it makes for a neighbour.
pub fn solve_cpu_from(
    designs: &[Design],
    jobs: &[Job],
    guesses: &[Option<SlipGuess>],
    cfg: &SolverConfig,
) -> Vec<(CavityResult, Option<SlipGuess>)> {
    jobs.par_iter()
        .enumerate()
        .map(|(i, j)| {
            let g = guesses.get(i).copied().flatten();
            solve_from(&designs[j.design as usize], &j.point, cfg, g.as_ref())
        })
        .collect()
}

/// Solve runs of `chain` consecutive jobs (in parallel over the runs), each job from a guess
/// predicted by the run's last two converged solutions ([`predict_along_torque`]). A run's
/// jobs are expected to share a design and to step along one axis (a map line: torque).
pub fn solve_cpu_chains(
    designs: &[Design],
    jobs: &[Job],
    chain: usize,
    cfg: &SolverConfig,
) -> Vec<CavityResult> {
    jobs.par_chunks(chain.max(1))
        .flat_map_iter(|run| {
            let mut last: [Option<(f64, SlipGuess)>; 2] = [None, None];
            run.iter()
                .map(|j| {
                    let t = j.point.input_torque;
                    let guess = predict_along_torque(&last, t);
                    let (r, next) = solve_from(&designs[j.design as usize], &j.point, cfg, guess.as_ref());
                    last = match next {
                        Some(g) => [last[1], Some((t, g))],
                        None => [None, None],
                    };
                    r
                })
                .collect::<Vec<_>>()
        })
        .collect()
}

/// A guess at torque `t` from the solutions `last` (older first, each with its torque) of the
/// same line: the newest one's slips, extrapolated as ln s linear in ln T through the two
/// when both have them positive (the step limited to a factor of 4), with the relative slopes
/// scaled as for a constant elasticity (σ ∝ 1/s). None without a solution.
pub fn predict_along_torque(last: &[Option<(f64, SlipGuess)>; 2], t: f64) -> Option<SlipGuess> {
    let (t2, g2) = last[1]?;
    let mut g = g2;
    if let Some((t1, g1)) = last[0] {
        let (l1, l2, l) = (t1.ln(), t2.ln(), t.ln());
        if t1 > 0.0 && t2 > 0.0 && t > 0.0 && (l2 - l1).abs() > 1e-12 {
            let w = (l - l2) / (l2 - l1);
            let ext = |s1: f64, s2: f64| {
                if s1 > 0.0 && s2 > 0.0 {
                    (w * (s2 / s1).ln()).clamp(-4f64.ln(), 4f64.ln()).exp()
                } else {
                    1.0
                }
            };
            let (fi, fo) = (ext(g1.slip_in, g2.slip_in), ext(g1.slip_out, g2.slip_out));
            g.slip_in *= fi;
            g.slip_out *= fo;
            g.rel_slope_in /= fi;
            g.rel_slope_out /= fo;
        }
    }
    Some(g)
}

/// Mean traction-integral evaluations per solve over `results` (0 for none): the
/// `evaluations_per_solve` figure of a point set.
pub fn evaluations_per_solve(results: &[CavityResult]) -> f64 {
    if results.is_empty() {
        return 0.0;
    }
    results.iter().map(|r| r.evaluations as f64).sum::<f64>() / results.len() as f64
}

/// Mean evaluations per solve on the coarse rule (`SolverConfig::coarse_rule`) over
/// `results` (0 for none).
pub fn coarse_evaluations_per_solve(results: &[CavityResult]) -> f64 {
    if results.is_empty() {
        return 0.0;
    }
    results.iter().map(|r| r.coarse_evaluations as f64).sum::<f64>() / results.len() as f64
}

/// [`evaluations_per_solve`] of `jobs` solved cold on the CPU path (each job on its own,
/// as [`solve_cpu`] does).
pub fn mean_evaluations(designs: &[Design], jobs: &[Job], cfg: &SolverConfig) -> f64 {
    evaluations_per_solve(&solve_cpu(designs, jobs, cfg))
}
