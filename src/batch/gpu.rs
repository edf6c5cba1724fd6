//! The batch solver's GPU backend: designs and jobs flattened to the kernels' f32 mirrors,
//! the `cavity` kernel dispatched, rows widened back to f64.

use super::Job;
use crate::design::Design;
use crate::gpu::layout::{widen_rows, DesignGpu, JobGpu};
use crate::gpu::{cavity, cavity_at, GpuContext, GpuError, Kernel, KernelPipeline};
use crate::physics::cavity::COARSE_RTOL;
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
        let mut gjobs: Vec<JobGpu> = jobs.iter().map(|j| JobGpu::new(j.design, &j.point)).collect();
        let (dev, q) = (&self.ctx.device, &self.ctx.queue);
        // The CPU's coarse first phase (physics::cavity, SolverConfig::coarse_rule) as a pass
        // of its own: every job solved on the coarse rule to COARSE_RTOL of its load, its
        // slips then the balances' starting points on the solver's rule. A job the coarse
        // pass finds no root for starts cold, as without it.
        let coarse = match (cfg.search, &cfg.coarse_rule) {
            (Search::Newton, Some(rule)) => {
                let ccfg = SolverConfig {
                    rule: rule.clone(),
                    ..cfg.clone()
                };
                let rows = widen_rows(&cavity_at(
                    dev,
                    q,
                    &self.cavity,
                    &table,
                    &gjobs,
                    &ccfg,
                    COARSE_RTOL as f32,
                )?)?;
                for (j, r) in gjobs.iter_mut().zip(&rows) {
                    if has_root(r) {
                        (j.guess_in, j.guess_out) = (r.slip_in as f32, r.slip_out as f32);
                    }
                }
                Some(rows)
            }
            _ => None,
        };
        let mut rows = widen_rows(&cavity(dev, q, &self.cavity, &table, &gjobs, cfg)?)?;
        if let Some(c) = coarse {
            for (r, c) in rows.iter_mut().zip(c) {
                r.coarse_evaluations = c.evaluations;
            }
        }
        Ok(rows)
    }
}

/// A coarse-pass row whose slips are a root of both balances: forward flow, solved (a
/// validity status still has its root), slips finite, nonzero and inside (0, 1).
fn has_root(r: &CavityResult) -> bool {
    let solved = !matches!(
        r.status,
        Status::InfeasibleGeometry | Status::GrossSlip | Status::NoLoad | Status::NotConverged
    );
    let inside = |s: f64| s.is_finite() && s > 0.0 && s < 1.0;
    solved && inside(r.slip_in) && inside(r.slip_out)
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
