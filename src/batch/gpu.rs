//! The batch solver's GPU backend: designs and jobs flattened to the kernels' f32 mirrors,
//! the `cavity` kernel dispatched, rows widened back to f64.

use super::Job;
use crate::design::Design;
use crate::gpu::layout::{widen_rows, DesignGpu, JobGpu};
use crate::gpu::{cavity, GpuContext, GpuError, Kernel, KernelPipeline};
use crate::physics::{CavityResult, Search, SolverConfig, Status};

/// A device plus the compiled cavity kernel.
#[derive(Debug)]
pub struct GpuSolver {
    pub ctx: GpuContext,
    pub cavity: KernelPipeline,
}

impl GpuSolver {
    pub fn new(ctx: GpuContext) -> Result<GpuSolver, GpuError> {
        let cavity = KernelPipeline::new(&ctx.device, Kernel::Cavity)?;
        Ok(GpuSolver { ctx, cavity })
    }

    /// Solve every job; rows widened to f64, in job order. A design index outside
    /// `designs` is a [`GpuError::BadDesignIndex`], an unknown status code in a row read
    /// back a [`GpuError::BadStatus`].
    pub fn solve(
        &self,
        designs: &[Design],
        jobs: &[Job],
        cfg: &SolverConfig,
    ) -> Result<Vec<CavityResult>, GpuError> {
        let table: Vec<DesignGpu> = designs.iter().map(DesignGpu::from_design).collect();
        let gjobs: Vec<JobGpu> = jobs.iter().map(|j| JobGpu::new(j.design, &j.point)).collect();
        let raw = cavity(
            &self.ctx.device,
            &self.ctx.queue,
            &self.cavity,
            &table,
            &gjobs,
            cfg,
        )?;
        widen_rows(&raw)
    }
}

/// One GPU root search timed on a batch ([`search_figures`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SearchFigure {
    pub search: Search,
    /// Cavity solves per second: the batch over the fastest of the timed runs (rows read
    /// back included).
    pub solves_per_s: f64,
    /// Mean traction evaluations per solve over the batch (every status).
    pub evaluations_per_solve: f64,
    /// Mean over the batch's `ok` rows.
    pub evaluations_per_ok_solve: f64,
}

/// Time `jobs` on the GPU with each of `searches` (`cfg` otherwise), in one run: one
/// warm-up solve of each, then `runs` rounds that solve the batch once with each search in
/// turn, each search's figure its fastest round (the figures of `tcvt bench` for the GPU's
/// searches: guided against Newton).
pub fn search_figures(
    solver: &GpuSolver,
    designs: &[Design],
    jobs: &[Job],
    cfg: &SolverConfig,
    searches: &[Search],
    runs: usize,
) -> Result<Vec<SearchFigure>, GpuError> {
    let cfgs: Vec<SolverConfig> = searches
        .iter()
        .map(|&search| SolverConfig {
            search,
            ..cfg.clone()
        })
        .collect();
    let mut rows = Vec::with_capacity(cfgs.len());
    for c in &cfgs {
        rows.push(solver.solve(designs, jobs, c)?);
    }
    let mut best = vec![f64::INFINITY; cfgs.len()];
    for _ in 0..runs.max(1) {
        for (c, b) in cfgs.iter().zip(&mut best) {
            let t = std::time::Instant::now();
            std::hint::black_box(solver.solve(designs, jobs, c)?);
            *b = b.min(t.elapsed().as_secs_f64());
        }
    }
    Ok(searches
        .iter()
        .zip(rows.iter().zip(best))
        .map(|(&search, (r, t))| {
            let ok: Vec<CavityResult> = r.iter().filter(|r| r.status == Status::Ok).copied().collect();
            SearchFigure {
                search,
                solves_per_s: jobs.len() as f64 / t,
                evaluations_per_solve: super::evaluations_per_solve(r),
                evaluations_per_ok_solve: super::evaluations_per_solve(&ok),
            }
        })
        .collect())
}
