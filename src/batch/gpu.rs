//! The batch solver's GPU backend: designs and jobs flattened to the kernels' f32 mirrors,
//! the `cavity` kernel dispatched, rows widened back to f64.

use super::Job;
use crate::design::Design;
use crate::gpu::layout::{widen_rows, DesignGpu, JobGpu};
use crate::gpu::{cavity, GpuContext, GpuError, Kernel, KernelPipeline};
use crate::physics::{CavityResult, SolverConfig};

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
