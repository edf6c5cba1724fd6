//! The f32 GPU path: wgpu context, one explicit bind-group layout shared by every kernel,
//! chunked dispatch, and one function per kernel taking `&wgpu::Device, &wgpu::Queue`
//! (tests inject their own device).
//!
//! Bindings of every kernel (shaders/shared/bindings.wgsl + the kernel's own file):
//! 0 uniform `Params`, 1 storage `array<DesignGpu>`, 2 storage inputs, 3 storage
//! `array<f32>` quadrature nodes, 4 storage read-write outputs.
//!
//! A batch is split into chunks of at most [`GpuLimits::chunk_len`] items, so the device
//! memory a call holds is bounded by the chunk (inputs, outputs, staging, the chunk's own
//! design table), never by N.

pub mod layout;
pub mod shaders;
pub mod validate;

use crate::batch::Job;
use crate::design::Design;
use crate::physics::traction::Rule;
use crate::physics::{CavityResult, SolverConfig};
use layout::{
    CavityOut, DesignGpu, GeometryOut, HertzIn, HertzOut, JobGpu, LubricantIn, LubricantOut, Params,
    TractionIn, TractionOut,
};
pub use shaders::Kernel;
use std::collections::HashMap;

/// Workgroup size of every kernel (`@workgroup_size(64)`).
pub const WORKGROUP_SIZE: u32 = 64;
/// Largest chunk a dispatch takes, whatever the adapter allows (bounds memory and the
/// length of one dispatch on slow adapters).
pub const MAX_CHUNK: usize = 1 << 16;
/// Largest quadrature rule the kernels take: 2·n_radial + 2·n_angle + 2·(n_angle/2) floats
/// (shaders/shared/bindings.wgsl, `MAX_RULE_NODES`).
pub const MAX_RULE_NODES: usize = 1024;
/// f32 tolerances of the root finder: |balance| ≤ FTOL_REL·scale, or a bracket of
/// XTOL_REL·(1 + |s|).
pub const FTOL_REL: f32 = 1e-7;
pub const XTOL_REL: f32 = 1.2e-7;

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
    #[error("job {index} names design {design}, but there are {designs} designs")]
    BadDesignIndex {
        index: usize,
        design: u32,
        designs: usize,
    },
}

/// What `tcvt info` prints about an adapter.
#[derive(Debug, Clone, serde::Serialize)]
pub struct AdapterSummary {
    pub name: String,
    pub backend: String,
    pub device_type: String,
    pub driver: String,
    pub driver_info: String,
    pub max_storage_buffer_binding_size: u64,
    pub max_buffer_size: u64,
    pub max_compute_workgroups_per_dimension: u32,
    pub max_compute_invocations_per_workgroup: u32,
    pub shader_f64: bool,
}

impl AdapterSummary {
    pub fn of(adapter: &wgpu::Adapter) -> AdapterSummary {
        let info = adapter.get_info();
        let limits = adapter.limits();
        AdapterSummary {
            name: info.name.clone(),
            backend: format!("{:?}", info.backend),
            device_type: format!("{:?}", info.device_type),
            driver: info.driver.clone(),
            driver_info: info.driver_info.clone(),
            max_storage_buffer_binding_size: limits.max_storage_buffer_binding_size,
            max_buffer_size: limits.max_buffer_size,
            max_compute_workgroups_per_dimension: limits.max_compute_workgroups_per_dimension,
            max_compute_invocations_per_workgroup: limits.max_compute_invocations_per_workgroup,
            shader_f64: adapter.features().contains(wgpu::Features::SHADER_F64),
        }
    }
}

/// A wgpu instance over `backends`, without a display.
pub fn instance_with(backends: wgpu::Backends) -> wgpu::Instance {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
    desc.backends = backends;
    wgpu::Instance::new(desc)
}

/// A wgpu instance over every backend this build has (what `tcvt info` lists).
pub fn instance() -> wgpu::Instance {
    instance_with(wgpu::Backends::all())
}

/// Every adapter an instance sees.
pub fn adapters(instance: &wgpu::Instance) -> Vec<wgpu::Adapter> {
    pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()))
}

/// Preference order: a real GPU (discrete, integrated, virtual) on a native backend first,
/// a software adapter (lavapipe, llvmpipe) last but still accepted. Lower is better.
fn rank(a: &wgpu::Adapter) -> (u32, u32) {
    let info = a.get_info();
    let kind = match info.device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    };
    let backend = match info.backend {
        wgpu::Backend::Vulkan | wgpu::Backend::Metal | wgpu::Backend::Dx12 => 0,
        _ => 1,
    };
    (kind, backend)
}

/// The index into `adapters` that `--backend auto` picks, if any.
pub fn pick(adapters: &[wgpu::Adapter]) -> Option<usize> {
    (0..adapters.len()).min_by_key(|&i| rank(&adapters[i]))
}

/// A device and queue on the chosen adapter, requested with the adapter's own limits.
#[derive(Debug)]
pub struct GpuContext {
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub summary: AdapterSummary,
}

impl GpuContext {
    /// Pick the best adapter ([`pick`]) and open a device on it. The native backends
    /// (Vulkan, Metal, DX12) are asked first; GL only when they have no adapter.
    pub fn new() -> Result<GpuContext, GpuError> {
        let mut all = adapters(&instance_with(wgpu::Backends::PRIMARY));
        if all.is_empty() {
            all = adapters(&instance_with(wgpu::Backends::SECONDARY));
        }
        let Some(i) = pick(&all) else {
            return Err(GpuError::NoAdapter(
                "no adapter on any backend; install a Vulkan driver, e.g. mesa-vulkan-drivers".into(),
            ));
        };
        let adapter = all.swap_remove(i);
        GpuContext::on(adapter)
    }

    /// Open a device on `adapter` with the adapter's limits.
    pub fn on(adapter: wgpu::Adapter) -> Result<GpuContext, GpuError> {
        let summary = AdapterSummary::of(&adapter);
        let desc = wgpu::DeviceDescriptor {
            label: Some("tcvt"),
            required_features: wgpu::Features::empty(),
            required_limits: adapter.limits(),
            ..Default::default()
        };
        let (device, queue) =
            pollster::block_on(adapter.request_device(&desc)).map_err(|source| GpuError::RequestDevice {
                adapter: summary.name.clone(),
                source,
            })?;
        Ok(GpuContext {
            adapter,
            device,
            queue,
            summary,
        })
    }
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

fn storage_entry(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// The one explicit bind-group layout of every kernel.
pub fn bind_group_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("tcvt kernel bindings"),
        entries: &[
            wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(std::mem::size_of::<Params>() as u64),
                },
                count: None,
            },
            storage_entry(1, true),
            storage_entry(2, true),
            storage_entry(3, true),
            storage_entry(4, false),
            storage_entry(5, false),
            storage_entry(6, false),
        ],
    })
}

/// A compiled kernel with its layout. Multi-pass kernels (the cavity solve) also carry
/// their `init_main` / `step_main` pipelines and the byte size of one job's state.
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
    /// Size of the WGSL `CavityState` (naga's layout) [bytes].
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
    /// Compile `kernel` on `device`; validation errors come back as [`GpuError::Pipeline`].
    pub fn new(device: &wgpu::Device, kernel: Kernel) -> Result<KernelPipeline, GpuError> {
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let source = kernel.source();
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(kernel.name()),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let layout = bind_group_layout(device);
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(kernel.name()),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let make = |entry: &str| {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(kernel.name()),
                layout: Some(&pipeline_layout),
                module: &module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            })
        };
        let pipeline = make("main");
        let passes = if kernel == Kernel::Cavity {
            Some(Passes {
                init: make("init_main"),
                step: make("step_main"),
                state_bytes: wgsl_struct_size(kernel, "CavityState")?,
            })
        } else {
            None
        };
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Pipeline {
                kernel: kernel.name(),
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

/// The quadrature nodes of `rule` in the layout of shaders/shared/traction.wgsl.
pub fn rule_nodes(rule: &Rule) -> Vec<f32> {
    rule.radial_x
        .iter()
        .chain(&rule.radial_w)
        .chain(&rule.angle_x)
        .chain(&rule.angle_w)
        .chain(&rule.half_angle_x)
        .chain(&rule.half_angle_w)
        .map(|&v| v as f32)
        .collect()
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
        _pad0: 0,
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

/// Device buffers of one chunk, reused across the chunks of a call.
struct ChunkBuffers {
    params: wgpu::Buffer,
    designs: wgpu::Buffer,
    inputs: wgpu::Buffer,
    rule: wgpu::Buffer,
    outputs: wgpu::Buffer,
    staging: wgpu::Buffer,
    active: wgpu::Buffer,
    active_staging: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

impl ChunkBuffers {
    fn new(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        design_bytes: u64,
        input_bytes: u64,
        rule_bytes: u64,
        output_bytes: u64,
        state_bytes: u64,
    ) -> ChunkBuffers {
        use wgpu::BufferUsages as U;
        let params = buffer(
            device,
            "params",
            std::mem::size_of::<Params>() as u64,
            U::UNIFORM | U::COPY_DST,
        );
        let designs = buffer(device, "designs", design_bytes, U::STORAGE | U::COPY_DST);
        let inputs = buffer(device, "inputs", input_bytes, U::STORAGE | U::COPY_DST);
        let rule = buffer(device, "rule nodes", rule_bytes, U::STORAGE | U::COPY_DST);
        let outputs = buffer(device, "outputs", output_bytes, U::STORAGE | U::COPY_SRC);
        let staging = buffer(device, "staging", output_bytes, U::MAP_READ | U::COPY_DST);
        let state = buffer(device, "solver state", state_bytes, U::STORAGE);
        let active = buffer(device, "active count", 16, U::STORAGE | U::COPY_DST | U::COPY_SRC);
        let active_staging = buffer(device, "active staging", 16, U::MAP_READ | U::COPY_DST);
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("tcvt chunk"),
            layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: params.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: designs.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: inputs.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: rule.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: outputs.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 5,
                    resource: state.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 6,
                    resource: active.as_entire_binding(),
                },
            ],
        });
        ChunkBuffers {
            params,
            designs,
            inputs,
            rule,
            outputs,
            staging,
            active,
            active_staging,
            bind_group,
        }
    }
}

/// Run `kp` over `inputs` in chunks. `chunk_designs` gives, for a chunk of inputs, the
/// design table that chunk binds and the inputs rewritten to index into it.
fn dispatch<I: bytemuck::Pod, O: bytemuck::Pod>(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    kp: &KernelPipeline,
    base: Params,
    rule: &[f32],
    inputs: &[I],
    mut chunk_designs: impl FnMut(&[I]) -> ChunkTable<I>,
) -> Result<Vec<O>, GpuError> {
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
        let (designs, part_inputs) = chunk_designs(part)?;
        let design_bytes = std::mem::size_of_val(designs.as_slice()) as u64;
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
                (designs_cap * std::mem::size_of::<DesignGpu>()) as u64,
                (n_first * std::mem::size_of::<I>()) as u64,
                rule_bytes,
                (n_first * std::mem::size_of::<O>()) as u64,
                (n_first * state_bytes) as u64,
            );
            queue.write_buffer(&b.rule, 0, bytemuck::cast_slice(rule));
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
        queue.write_buffer(&bufs.params, 0, bytemuck::bytes_of(&p));
        if !designs.is_empty() {
            queue.write_buffer(&bufs.designs, 0, bytemuck::cast_slice(&designs));
        }
        queue.write_buffer(&bufs.inputs, 0, bytemuck::cast_slice(&part_inputs));
        let out_bytes = (n * std::mem::size_of::<O>()) as u64;
        let groups = (n as u32).div_ceil(WORKGROUP_SIZE);
        if let Some(passes) = &kp.passes {
            run_passes(device, queue, bufs, passes, groups, base.max_iter)?;
        }
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some(kp.kernel.name()),
        });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(kp.kernel.name()),
                timestamp_writes: None,
            });
            pass.set_pipeline(&kp.pipeline);
            pass.set_bind_group(0, &bufs.bind_group, &[]);
            pass.dispatch_workgroups(groups, 1, 1);
        }
        enc.copy_buffer_to_buffer(&bufs.outputs, 0, &bufs.staging, 0, out_bytes);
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

/// `init_main` once, then `step_main` in groups of [`STEPS_PER_SUBMIT`] until no job of the
/// chunk is running (or the evaluation cap of the search is reached).
fn run_passes(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    bufs: &ChunkBuffers,
    passes: &Passes,
    groups: u32,
    max_iter: u32,
) -> Result<(), GpuError> {
    let one = |enc: &mut wgpu::CommandEncoder, p: &wgpu::ComputePipeline| {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("cavity pass"),
            timestamp_writes: None,
        });
        pass.set_pipeline(p);
        pass.set_bind_group(0, &bufs.bind_group, &[]);
        pass.dispatch_workgroups(groups, 1, 1);
    };
    let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("init") });
    one(&mut enc, &passes.init);
    queue.submit(Some(enc.finish()));
    // The shader stops a search after 2·(max_iter + 80) evaluations; one more group ends it.
    let max_groups = (2 * (max_iter + 80)).div_ceil(STEPS_PER_SUBMIT) + 1;
    for _ in 0..max_groups {
        queue.write_buffer(&bufs.active, 0, &[0u8; 16]);
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("steps") });
        for _ in 0..STEPS_PER_SUBMIT {
            one(&mut enc, &passes.step);
        }
        enc.copy_buffer_to_buffer(&bufs.active, 0, &bufs.active_staging, 0, 16);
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

/// A chunk's design table and its inputs re-indexed into it.
type ChunkTable<I> = Result<(Vec<DesignGpu>, Vec<I>), GpuError>;

/// Bind the whole design table for every chunk (small tables: the per-kernel tests).
fn whole_table<I: Copy>(designs: &[DesignGpu]) -> impl FnMut(&[I]) -> ChunkTable<I> + '_ {
    move |part: &[I]| Ok((designs.to_vec(), part.to_vec()))
}

fn check_design_indices(jobs: &[JobGpu], designs: usize) -> Result<(), GpuError> {
    for (index, j) in jobs.iter().enumerate() {
        if j.design as usize >= designs {
            return Err(GpuError::BadDesignIndex {
                index,
                design: j.design,
                designs,
            });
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
    check_design_indices(jobs, designs.len())?;
    let kp = KernelPipeline::new(device, Kernel::Geometry)?;
    let base = params(&SolverConfig::default());
    dispatch(device, queue, &kp, base, &[0.0], jobs, whole_table(designs))
}

/// Kernel `hertz`: exact Hertz contact of each input.
pub fn hertz(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    inputs: &[HertzIn],
) -> Result<Vec<HertzOut>, GpuError> {
    let kp = KernelPipeline::new(device, Kernel::Hertz)?;
    let base = params(&SolverConfig::default());
    let none: &[DesignGpu] = &[];
    dispatch(device, queue, &kp, base, &[0.0], inputs, whole_table(none))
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
    dispatch(device, queue, &kp, base, &[0.0], inputs, whole_table(designs))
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
    dispatch(
        device,
        queue,
        kp,
        params(&cfg),
        &rule_nodes(rule),
        inputs,
        whole_table(designs),
    )
}

/// Kernel `cavity`: the full solve of each job, raw f32 rows. Each chunk binds only the
/// designs its jobs use (remapped), so memory is bounded by the chunk for any mix of designs.
pub fn cavity(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    kp: &KernelPipeline,
    designs: &[DesignGpu],
    jobs: &[JobGpu],
    cfg: &SolverConfig,
) -> Result<Vec<CavityOut>, GpuError> {
    check_design_indices(jobs, designs.len())?;
    let remap = |part: &[JobGpu]| -> ChunkTable<JobGpu> {
        let mut index: HashMap<u32, u32> = HashMap::new();
        let mut table = Vec::new();
        let mut out = Vec::with_capacity(part.len());
        for j in part {
            let local = *index.entry(j.design).or_insert_with(|| {
                table.push(designs[j.design as usize]);
                (table.len() - 1) as u32
            });
            out.push(JobGpu { design: local, ..*j });
        }
        Ok((table, out))
    };
    dispatch(
        device,
        queue,
        kp,
        params(cfg),
        &rule_nodes(&cfg.rule),
        jobs,
        remap,
    )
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
    let none: &[DesignGpu] = &[];
    dispatch(
        device,
        queue,
        kp,
        params(&SolverConfig::default()),
        &[0.0],
        &inputs,
        whole_table(none),
    )
}

/// The batch solver's GPU backend: a device plus the compiled cavity kernel.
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

    /// Solve every job; rows widened to f64, in job order.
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
        Ok(raw.iter().map(CavityOut::widen).collect())
    }
}
