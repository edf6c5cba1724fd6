//! The f32 GPU path, a leaf of the crate (it knows designs and physics, never the batch,
//! the sweeps or the vehicle): adapters and the backend policy ([`adapter`]), the kernel
//! registry ([`shaders::KERNELS`]), one explicit bind-group layout shared by every kernel
//! ([`bindings::BINDINGS`]), `Pod` mirrors of the WGSL structs ([`layout`]), chunked
//! dispatch, and one function per kernel taking `&wgpu::Device, &wgpu::Queue` (tests inject
//! their own device). The batch solver's GPU backend lives in `crate::batch`.
//!
//! A batch is split into chunks of at most [`GpuLimits::chunk_len`] items, so the device
//! memory a call holds is bounded by the chunk (inputs, outputs, staging, the chunk's own
//! design table), never by N.

pub mod adapter;
pub mod bindings;
pub mod layout;
pub mod shaders;

use crate::physics::traction::Rule;
use crate::physics::{Search, SolverConfig};
pub use adapter::{
    adapters, auto_verdict, instance, instance_with, pick, pick_auto, AdapterSummary, AutoVerdict,
    GpuContext, VALIDATED_BACKENDS,
};
use bindings::{Slot, BINDINGS};
use layout::{
    CavityOut, DesignGpu, DesignIndexed, GeometryOut, HertzIn, HertzOut, JobGpu, LubricantIn, LubricantOut,
    Params, TractionIn, TractionOut, WgslType,
};
pub use shaders::{Kernel, KernelSpec, KERNELS};
use std::borrow::Cow;
use std::collections::HashMap;

/// Workgroup size of every kernel (`@workgroup_size(64)`).
pub const WORKGROUP_SIZE: u32 = 64;
/// Largest chunk a dispatch takes, whatever the adapter allows (bounds memory and the
/// length of one dispatch on slow adapters).
pub const MAX_CHUNK: usize = 1 << 16;
/// Largest quadrature rule the kernels take: 2·n_radial + 2·n_angle + 2·(n_angle/2) +
/// 2·(n_angle/4) + 2·(3/2)·n_radial floats
/// (shaders/shared/bindings.wgsl, `MAX_RULE_NODES`).
pub const MAX_RULE_NODES: usize = 2048;
/// f32 tolerances of the root finder: |balance| ≤ FTOL_REL·scale, or a bracket of
/// XTOL_REL·(1 + |s|).
pub const FTOL_REL: f32 = 1e-7;
pub const XTOL_REL: f32 = 1.2e-7;

/// The root search of the cavity kernel's two balances (`Params::search`,
/// shaders/shared/cavity.wgsl `SEARCH_*`). The GPU takes no caller's guess: every solve is
/// cold, from the built-in guesses of `physics::cavity::solve_from`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum GpuSearch {
    /// A bracket grown by doubling from the guess, then Anderson-Björck (the search before
    /// issue 9; the CPU's `Search::Bracketed`).
    Bracketed = 0,
    /// The cold guided search of `physics::cavity::root_from` (Newton start, secant
    /// extrapolation, inverse quadratic interpolation with Brent's safeguard, secant finish)
    /// in forward flow; reverse flow stays bracketed, as on the CPU.
    Guided = 1,
    /// The cold safeguarded Newton search of `physics::cavity::root_newton` on the traction's
    /// slip-derivative (`physics::traction::traction_rate` in WGSL, the step pipeline compiled
    /// with `WITH_RATE`), in forward flow, from the slips a job carries
    /// (`JobGpu::guess_in`/`guess_out`: `batch::GpuSolver::solve` runs the CPU's coarse first
    /// phase as a pass of its own) or else the built-in guesses; reverse flow stays
    /// bracketed, as on the CPU.
    Newton = 2,
}

impl GpuSearch {
    /// The kernel's search for a solver configuration, the CPU's cold path
    /// (`physics::cavity::solve_from` without a guess; docs/gpu.md).
    pub fn of(search: Search) -> GpuSearch {
        match search {
            Search::Newton => GpuSearch::Newton,
            Search::Guided => GpuSearch::Guided,
            Search::Bracketed => GpuSearch::Bracketed,
        }
    }
}

/// The WGSL pipeline-overridable constant that turns the traction's slip-derivative on
/// (shaders/shared/traction.wgsl); off, the integral costs what it did before.
pub const WITH_RATE: &str = "WITH_RATE";

#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    #[error("no GPU adapter found (wgpu saw: {0})")]
    NoAdapter(String),
    #[error("requesting a device on {adapter}: {source}")]
    RequestDevice {
        adapter: String,
        #[source]
        source: wgpu::RequestDeviceError,
    },
    #[error("kernel {kernel}: {message}")]
    Pipeline { kernel: &'static str, message: String },
    #[error("reading results back: {0}")]
    Readback(String),
    #[error("{0}")]
    TooLarge(String),
    #[error("input {index} names design {design}, but the dispatch binds {designs} designs")]
    BadDesignIndex {
        index: usize,
        design: u32,
        designs: usize,
    },
    #[error("result row {index}: unknown status code {code} (a corrupt read-back)")]
    BadStatus { index: usize, code: u32 },
}

/// Chunk sizing from the device's limits.
#[derive(Debug, Clone, Copy)]
pub struct GpuLimits {
    pub max_storage_buffer_binding_size: u64,
    pub max_compute_workgroups_per_dimension: u32,
}

impl GpuLimits {
    pub fn of(device: &wgpu::Device) -> GpuLimits {
        let l = device.limits();
        GpuLimits {
            max_storage_buffer_binding_size: l.max_storage_buffer_binding_size,
            max_compute_workgroups_per_dimension: l.max_compute_workgroups_per_dimension,
        }
    }

    /// Largest chunk whose biggest per-item buffer (`item_bytes`) fits one binding and whose
    /// dispatch fits one dimension of workgroups.
    pub fn chunk_len(&self, item_bytes: usize) -> usize {
        let by_binding = (self.max_storage_buffer_binding_size / item_bytes.max(1) as u64) as usize;
        let by_groups = self.max_compute_workgroups_per_dimension as usize * WORKGROUP_SIZE as usize;
        by_binding.min(by_groups).clamp(1, MAX_CHUNK)
    }
}

/// A compiled kernel with its layout: the pipeline of its registry `entry` and, for a
/// multi-pass kernel (the cavity solve), the `init` / `step` pipelines and the byte size of
/// one job's state.
#[derive(Debug)]
pub struct KernelPipeline {
    pub kernel: Kernel,
    pub layout: wgpu::BindGroupLayout,
    pub pipeline: wgpu::ComputePipeline,
    pub passes: Option<Passes>,
}

/// The extra pipelines of a multi-pass kernel.
#[derive(Debug)]
pub struct Passes {
    pub init: wgpu::ComputePipeline,
    pub step: wgpu::ComputePipeline,
    /// `step` compiled with [`WITH_RATE`] on (the Newton search's pass).
    pub step_rate: wgpu::ComputePipeline,
    /// Size of the WGSL state struct (naga's layout) [bytes].
    pub state_bytes: usize,
}

/// Byte size of a WGSL struct of `kernel` by naga's layout.
pub fn wgsl_struct_size(kernel: Kernel, name: &str) -> Result<usize, GpuError> {
    let err = |m: String| GpuError::Pipeline {
        kernel: kernel.name(),
        message: m,
    };
    let module = naga::front::wgsl::parse_str(&kernel.source()).map_err(|e| err(e.to_string()))?;
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).map_err(|e| err(e.to_string()))?;
    let size = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .map(|(h, _)| layouter[h].size as usize);
    size.ok_or_else(|| err(format!("no struct {name}")))
}

impl KernelPipeline {
    /// Compile `kernel` on `device` from its registry row; validation errors come back as
    /// [`GpuError::Pipeline`].
    pub fn new(device: &wgpu::Device, kernel: Kernel) -> Result<KernelPipeline, GpuError> {
        let spec = kernel.spec();
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let source = kernel.source();
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(spec.name),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let layout = bindings::bind_group_layout(device);
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(spec.name),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let make_with = |entry: &str, constants: &[(&str, f64)]| {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(spec.name),
                layout: Some(&pipeline_layout),
                module: &module,
                entry_point: Some(entry),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants,
                    ..Default::default()
                },
                cache: None,
            })
        };
        let make = |entry: &str| make_with(entry, &[]);
        let pipeline = make(spec.entry);
        let passes = match &spec.passes {
            Some(p) => Some(Passes {
                init: make(p.init),
                step: make(p.step),
                step_rate: make_with(p.step, &[(WITH_RATE, 1.0)]),
                state_bytes: wgsl_struct_size(kernel, p.state)?,
            }),
            None => None,
        };
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Pipeline {
                kernel: spec.name,
                message: e.to_string(),
            });
        }
        Ok(KernelPipeline {
            kernel,
            layout,
            pipeline,
            passes,
        })
    }
}

/// The quadrature nodes of `rule` in the layout of shaders/shared/traction.wgsl: then, where
/// the rule refines its rays at elongated contacts (`Rule::finer`), the angular sets of the
/// 2× and 4× rules (their angle, half and quarter nodes and weights).
pub fn rule_nodes(rule: &Rule) -> Vec<f32> {
    let angular = |r: &Rule| -> Vec<f64> {
        [
            &r.angle_x,
            &r.angle_w,
            &r.half_angle_x,
            &r.half_angle_w,
            &r.quarter_angle_x,
            &r.quarter_angle_w,
        ]
        .into_iter()
        .flatten()
        .copied()
        .collect()
    };
    let mut v: Vec<f64> = rule.radial_x.iter().chain(&rule.radial_w).copied().collect();
    v.extend(angular(rule));
    v.extend(rule.band_radial_x.iter().chain(&rule.band_radial_w));
    for r in rule.finer.iter().flat_map(|f| f.iter()) {
        v.extend(angular(r));
    }
    v.into_iter().map(|x| x as f32).collect()
}

/// Parameters of a dispatch (count is filled per chunk).
pub fn params(cfg: &SolverConfig) -> Params {
    Params {
        count: 0,
        n_angle: cfg.rule.n_angle as u32,
        n_radial: cfg.rule.n_radial as u32,
        max_iter: cfg.max_iter,
        ftol_rel: FTOL_REL,
        xtol_rel: XTOL_REL,
        n_half: cfg.rule.half_angle_x.len() as u32,
        search: GpuSearch::of(cfg.search) as u32,
        n_quarter: cfg.rule.quarter_angle_x.len() as u32,
        n_band: cfg.rule.band_radial_x.len() as u32,
        refine: cfg.rule.finer.is_some() as u32,
        _pad1: 0,
    }
}

fn buffer(device: &wgpu::Device, label: &str, size: u64, usage: wgpu::BufferUsages) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: size.max(16).next_multiple_of(16),
        usage,
        mapped_at_creation: false,
    })
}

/// Byte sizes of one chunk's buffers.
struct ChunkSizes {
    designs: u64,
    inputs: u64,
    rule: u64,
    outputs: u64,
    state: u64,
}

/// The buffers of one chunk that the kernels bind, one per [`Slot`].
struct Bound {
    params: wgpu::Buffer,
    designs: wgpu::Buffer,
    inputs: wgpu::Buffer,
    rule: wgpu::Buffer,
    outputs: wgpu::Buffer,
    state: wgpu::Buffer,
    active: wgpu::Buffer,
}

impl Bound {
    fn get(&self, slot: Slot) -> &wgpu::Buffer {
        match slot {
            Slot::Params => &self.params,
            Slot::Designs => &self.designs,
            Slot::Inputs => &self.inputs,
            Slot::Rule => &self.rule,
            Slot::Outputs => &self.outputs,
            Slot::State => &self.state,
            Slot::Running => &self.active,
        }
    }
}

/// Device buffers of one chunk, reused across the chunks of a call: the bound ones, their
/// bind group (built from [`BINDINGS`]) and the two staging buffers of the read-backs.
struct ChunkBuffers {
    bound: Bound,
    staging: wgpu::Buffer,
    active_staging: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

impl ChunkBuffers {
    fn new(device: &wgpu::Device, layout: &wgpu::BindGroupLayout, size: ChunkSizes) -> ChunkBuffers {
        use wgpu::BufferUsages as U;
        let bound = Bound {
            params: buffer(
                device,
                "params",
                std::mem::size_of::<Params>() as u64,
                U::UNIFORM | U::COPY_DST,
            ),
            designs: buffer(device, "designs", size.designs, U::STORAGE | U::COPY_DST),
            inputs: buffer(device, "inputs", size.inputs, U::STORAGE | U::COPY_DST),
            rule: buffer(device, "rule nodes", size.rule, U::STORAGE | U::COPY_DST),
            outputs: buffer(device, "outputs", size.outputs, U::STORAGE | U::COPY_SRC),
            state: buffer(device, "solver state", size.state, U::STORAGE),
            active: buffer(device, "active count", 16, U::STORAGE | U::COPY_DST | U::COPY_SRC),
        };
        let entries: Vec<wgpu::BindGroupEntry> = BINDINGS
            .iter()
            .map(|b| wgpu::BindGroupEntry {
                binding: b.binding,
                resource: bound.get(b.slot).as_entire_binding(),
            })
            .collect();
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("tcvt chunk"),
            layout,
            entries: &entries,
        });
        ChunkBuffers {
            staging: buffer(device, "staging", size.outputs, U::MAP_READ | U::COPY_DST),
            active_staging: buffer(device, "active staging", 16, U::MAP_READ | U::COPY_DST),
            bound,
            bind_group,
        }
    }
}

/// A dispatch's design table and how its chunks bind it.
#[derive(Debug, Clone, Copy)]
enum Table<'a> {
    /// The whole table for every chunk (small tables: the per-kernel tests).
    Whole(&'a [DesignGpu]),
    /// Each chunk binds only the designs its inputs name, re-indexed: memory bounded by the
    /// chunk for any mix of designs.
    PerChunk(&'a [DesignGpu]),
}

impl<'a> Table<'a> {
    fn designs(self) -> &'a [DesignGpu] {
        match self {
            Table::Whole(d) | Table::PerChunk(d) => d,
        }
    }
}

/// The one check of the GPU path that every input's design index lies in the table.
fn check_design_indices<I: DesignIndexed>(inputs: &[I], designs: usize) -> Result<(), GpuError> {
    for (index, j) in inputs.iter().enumerate() {
        if let Some(design) = j.design_index() {
            if design as usize >= designs {
                return Err(GpuError::BadDesignIndex {
                    index,
                    design,
                    designs,
                });
            }
        }
    }
    Ok(())
}

/// The design table one chunk binds and its inputs indexing into it.
fn chunk_table<'a, I: DesignIndexed>(
    table: Table<'a>,
    part: &'a [I],
) -> (Cow<'a, [DesignGpu]>, Cow<'a, [I]>) {
    match table {
        Table::Whole(designs) => (Cow::Borrowed(designs), Cow::Borrowed(part)),
        Table::PerChunk(designs) => {
            let mut index: HashMap<u32, u32> = HashMap::new();
            let mut local_table = Vec::new();
            let mut out = Vec::with_capacity(part.len());
            for j in part {
                let Some(d) = j.design_index() else {
                    out.push(*j);
                    continue;
                };
                let local = *index.entry(d).or_insert_with(|| {
                    local_table.push(designs[d as usize]);
                    (local_table.len() - 1) as u32
                });
                out.push(j.with_design_index(local));
            }
            (Cow::Owned(local_table), Cow::Owned(out))
        }
    }
}

/// Run `kp` over `inputs` in chunks, binding the design table as `table` says. The input and
/// output types must be the kernel's registry types.
fn dispatch<I: WgslType + DesignIndexed, O: WgslType>(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    kp: &KernelPipeline,
    base: Params,
    rule: &[f32],
    table: Table,
    inputs: &[I],
) -> Result<Vec<O>, GpuError> {
    let spec = kp.kernel.spec();
    if I::WGSL_NAME != spec.input || O::WGSL_NAME != spec.output {
        return Err(GpuError::Pipeline {
            kernel: spec.name,
            message: format!(
                "host buffers {} -> {} but the registry says {} -> {}",
                I::WGSL_NAME,
                O::WGSL_NAME,
                spec.input,
                spec.output
            ),
        });
    }
    check_design_indices(inputs, table.designs().len())?;
    let limits = GpuLimits::of(device);
    let state_bytes = kp.passes.as_ref().map_or(0, |p| p.state_bytes);
    let item = std::mem::size_of::<I>()
        .max(std::mem::size_of::<O>())
        .max(std::mem::size_of::<DesignGpu>())
        .max(state_bytes);
    let chunk = limits.chunk_len(item);
    if rule.len() > MAX_RULE_NODES {
        return Err(GpuError::TooLarge(format!(
            "quadrature rule of {} nodes and weights exceeds the kernels' {MAX_RULE_NODES}",
            rule.len()
        )));
    }
    let rule_bytes = std::mem::size_of_val(rule) as u64;
    if rule_bytes > limits.max_storage_buffer_binding_size {
        return Err(GpuError::TooLarge(format!(
            "quadrature rule of {rule_bytes} bytes exceeds the adapter's storage binding limit"
        )));
    }
    let mut out: Vec<O> = Vec::with_capacity(inputs.len());
    if inputs.is_empty() {
        return Ok(out);
    }
    let n_first = chunk.min(inputs.len());
    let mut designs_cap = 0usize;
    let mut bufs: Option<ChunkBuffers> = None;
    for part in inputs.chunks(chunk) {
        let (designs, part_inputs) = chunk_table(table, part);
        let design_bytes = std::mem::size_of_val(designs.as_ref()) as u64;
        if design_bytes > limits.max_storage_buffer_binding_size {
            return Err(GpuError::TooLarge(format!(
                "a chunk binds {} designs ({design_bytes} bytes), over the adapter's storage binding limit",
                designs.len()
            )));
        }
        // (Re)build the chunk's buffers on the first chunk, or when its design table grew;
        // a remapped table never exceeds the chunk length, so memory stays bounded.
        if bufs.is_none() || designs.len() > designs_cap {
            designs_cap = designs.len().max(1);
            let b = ChunkBuffers::new(
                device,
                &kp.layout,
                ChunkSizes {
                    designs: (designs_cap * std::mem::size_of::<DesignGpu>()) as u64,
                    inputs: (n_first * std::mem::size_of::<I>()) as u64,
                    rule: rule_bytes,
                    outputs: (n_first * std::mem::size_of::<O>()) as u64,
                    state: (n_first * state_bytes) as u64,
                },
            );
            queue.write_buffer(&b.bound.rule, 0, bytemuck::cast_slice(rule));
            bufs = Some(b);
        }
        let Some(bufs) = bufs.as_ref() else {
            return Err(GpuError::Readback("chunk buffers missing".into()));
        };
        let n = part_inputs.len();
        let p = Params {
            count: n as u32,
            ..base
        };
        queue.write_buffer(&bufs.bound.params, 0, bytemuck::bytes_of(&p));
        if !designs.is_empty() {
            queue.write_buffer(&bufs.bound.designs, 0, bytemuck::cast_slice(designs.as_ref()));
        }
        queue.write_buffer(&bufs.bound.inputs, 0, bytemuck::cast_slice(part_inputs.as_ref()));
        let out_bytes = (n * std::mem::size_of::<O>()) as u64;
        let groups = (n as u32).div_ceil(WORKGROUP_SIZE);
        if let Some(passes) = &kp.passes {
            // The Newton search integrates the slip-derivative too (WITH_RATE).
            let step = if base.search == GpuSearch::Newton as u32 {
                &passes.step_rate
            } else {
                &passes.step
            };
            run_passes(device, queue, bufs, (&passes.init, step), groups, base.max_iter)?;
        }
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some(spec.name),
        });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(spec.name),
                timestamp_writes: None,
            });
            pass.set_pipeline(&kp.pipeline);
            pass.set_bind_group(bindings::GROUP, &bufs.bind_group, &[]);
            pass.dispatch_workgroups(groups, 1, 1);
        }
        enc.copy_buffer_to_buffer(&bufs.bound.outputs, 0, &bufs.staging, 0, out_bytes);
        queue.submit(Some(enc.finish()));
        read_back(device, &bufs.staging, out_bytes, |bytes| {
            out.extend_from_slice(bytemuck::cast_slice::<u8, O>(bytes))
        })?;
    }
    Ok(out)
}

/// Map `buf[0..bytes]`, hand the bytes to `f`, unmap.
fn read_back(
    device: &wgpu::Device,
    buf: &wgpu::Buffer,
    bytes: u64,
    f: impl FnOnce(&[u8]),
) -> Result<(), GpuError> {
    let slice = buf.slice(0..bytes);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| GpuError::Readback(e.to_string()))?;
    rx.recv()
        .map_err(|e| GpuError::Readback(e.to_string()))?
        .map_err(|e| GpuError::Readback(e.to_string()))?;
    {
        let view = slice
            .get_mapped_range()
            .map_err(|e| GpuError::Readback(e.to_string()))?;
        f(&view);
    }
    buf.unmap();
    Ok(())
}

/// Steps per submit of a multi-pass kernel before the host reads the running count back.
pub const STEPS_PER_SUBMIT: u32 = 8;

/// `init` once, then `step` in groups of [`STEPS_PER_SUBMIT`] until no job of the chunk is
/// running (or the evaluation cap of the search is reached).
fn run_passes(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    bufs: &ChunkBuffers,
    (init, step): (&wgpu::ComputePipeline, &wgpu::ComputePipeline),
    groups: u32,
    max_iter: u32,
) -> Result<(), GpuError> {
    let one = |enc: &mut wgpu::CommandEncoder, p: &wgpu::ComputePipeline| {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("cavity pass"),
            timestamp_writes: None,
        });
        pass.set_pipeline(p);
        pass.set_bind_group(bindings::GROUP, &bufs.bind_group, &[]);
        pass.dispatch_workgroups(groups, 1, 1);
    };
    let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("init") });
    one(&mut enc, init);
    queue.submit(Some(enc.finish()));
    // The shader stops a search after 2·(max_iter + 80) evaluations; one more group ends it.
    let max_groups = (2 * (max_iter + 80)).div_ceil(STEPS_PER_SUBMIT) + 1;
    for _ in 0..max_groups {
        queue.write_buffer(&bufs.bound.active, 0, &[0u8; 16]);
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("steps") });
        for _ in 0..STEPS_PER_SUBMIT {
            one(&mut enc, step);
        }
        enc.copy_buffer_to_buffer(&bufs.bound.active, 0, &bufs.active_staging, 0, 16);
        queue.submit(Some(enc.finish()));
        let mut running = 0u32;
        read_back(device, &bufs.active_staging, 16, |b| {
            running = bytemuck::cast_slice::<u8, u32>(b)[0];
        })?;
        if running == 0 {
            break;
        }
    }
    Ok(())
}

/// Kernel `geometry`: cavity geometry of each job.
pub fn geometry(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    designs: &[DesignGpu],
    jobs: &[JobGpu],
) -> Result<Vec<GeometryOut>, GpuError> {
    let kp = KernelPipeline::new(device, Kernel::Geometry)?;
    let base = params(&SolverConfig::default());
    dispatch(device, queue, &kp, base, &[0.0], Table::Whole(designs), jobs)
}

/// Kernel `hertz`: exact Hertz contact of each input.
pub fn hertz(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    inputs: &[HertzIn],
) -> Result<Vec<HertzOut>, GpuError> {
    let kp = KernelPipeline::new(device, Kernel::Hertz)?;
    let base = params(&SolverConfig::default());
    dispatch(device, queue, &kp, base, &[0.0], Table::Whole(&[]), inputs)
}

/// Kernel `lubricant`: Roelands, τ_L, τ and film thickness of each input.
pub fn lubricant(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    designs: &[DesignGpu],
    inputs: &[LubricantIn],
) -> Result<Vec<LubricantOut>, GpuError> {
    let kp = KernelPipeline::new(device, Kernel::Lubricant)?;
    let base = params(&SolverConfig::default());
    dispatch(device, queue, &kp, base, &[0.0], Table::Whole(designs), inputs)
}

/// Kernel `traction`: one Eq. 17 integral per input with `rule`.
pub fn traction(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    designs: &[DesignGpu],
    inputs: &[TractionIn],
    rule: &Rule,
) -> Result<Vec<TractionOut>, GpuError> {
    let kp = KernelPipeline::new(device, Kernel::Traction)?;
    traction_with(device, queue, &kp, designs, inputs, rule)
}

/// [`traction`] with a pipeline compiled once (benchmarks).
pub fn traction_with(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    kp: &KernelPipeline,
    designs: &[DesignGpu],
    inputs: &[TractionIn],
    rule: &Rule,
) -> Result<Vec<TractionOut>, GpuError> {
    let cfg = SolverConfig {
        rule: rule.clone(),
        ..Default::default()
    };
    let nodes = rule_nodes(rule);
    dispatch(
        device,
        queue,
        kp,
        params(&cfg),
        &nodes,
        Table::Whole(designs),
        inputs,
    )
}

/// Kernel `cavity`: the full solve of each job, raw f32 rows (widen them with
/// [`layout::widen_rows`]). Each chunk binds only the designs its jobs use.
pub fn cavity(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    kp: &KernelPipeline,
    designs: &[DesignGpu],
    jobs: &[JobGpu],
    cfg: &SolverConfig,
) -> Result<Vec<CavityOut>, GpuError> {
    cavity_at(device, queue, kp, designs, jobs, cfg, FTOL_REL)
}

/// [`cavity`] to a balance residual of `ftol_rel` of its scale instead of [`FTOL_REL`] (the
/// coarse first phase's [`crate::physics::cavity::COARSE_RTOL`]).
pub fn cavity_at(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    kp: &KernelPipeline,
    designs: &[DesignGpu],
    jobs: &[JobGpu],
    cfg: &SolverConfig,
    ftol_rel: f32,
) -> Result<Vec<CavityOut>, GpuError> {
    let nodes = rule_nodes(&cfg.rule);
    let p = Params {
        ftol_rel,
        ..params(cfg)
    };
    dispatch(device, queue, kp, p, &nodes, Table::PerChunk(designs), jobs)
}

/// Transcendentals per invocation of the roofline kernel (256 iterations × 4 lanes × 2).
pub const ROOFLINE_TRANSCENDENTALS_PER_ITEM: f64 = 256.0 * 4.0 * 2.0;

/// Kernel `roofline`: run the exp2/log2 probe on `n` items; returns the outputs (so the
/// work cannot be optimised away).
pub fn roofline(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    kp: &KernelPipeline,
    n: usize,
) -> Result<Vec<f32>, GpuError> {
    let inputs: Vec<f32> = (0..n).map(|i| (i % 97) as f32 * 0.01).collect();
    let base = params(&SolverConfig::default());
    dispatch(device, queue, kp, base, &[0.0], Table::Whole(&[]), &inputs)
}
