//! Adapters, the backend policy, and the device context.
//!
//! Two ways to open a device:
//! - [`GpuContext::auto`] (`--backend auto`) takes only a real GPU (discrete, integrated or
//!   virtual) on a backend the tests validate ([`VALIDATED_BACKENDS`]); it never takes a
//!   software adapter (`DeviceType::Cpu`: llvmpipe, lavapipe, SwiftShader), which computes
//!   in f32 on the very cores the f64 CPU path would use (GL's llvmpipe ten times slower
//!   than it), nor GL. [`auto_verdict`] says why for each.
//! - [`GpuContext::new`] (`--backend gpu`, the GPU tests, the benches) takes the best adapter
//!   there is, software ones included (CI's GPU tests run on lavapipe through it).

use super::GpuError;

/// Backends whose adapters `--backend auto` may take: the native ones, which compile the
/// same WGSL through naga to SPIR-V / MSL / HLSL. CI exercises Vulkan (lavapipe); GL
/// (llvmpipe or a GL driver) is in no test and is reachable with `--backend gpu` only.
pub const VALIDATED_BACKENDS: [wgpu::Backend; 3] =
    [wgpu::Backend::Vulkan, wgpu::Backend::Metal, wgpu::Backend::Dx12];

/// Why `--backend auto` takes or leaves an adapter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AutoVerdict {
    /// A real GPU on a validated backend.
    Eligible,
    /// A software rasteriser on the host CPU (`DeviceType::Cpu`).
    Software,
    /// wgpu cannot say what the device is (`DeviceType::Other`).
    UnknownDevice,
    /// A backend outside [`VALIDATED_BACKENDS`] (GL).
    UnvalidatedBackend,
}

impl AutoVerdict {
    pub fn is_eligible(self) -> bool {
        self == AutoVerdict::Eligible
    }

    /// One line for `tcvt info`.
    pub fn reason(self) -> &'static str {
        match self {
            AutoVerdict::Eligible => "a real GPU on a validated backend",
            AutoVerdict::Software => {
                "software adapter on the host CPU (f32 on the same cores; --backend gpu takes it)"
            }
            AutoVerdict::UnknownDevice => "device type unknown to wgpu (--backend gpu takes it)",
            AutoVerdict::UnvalidatedBackend => {
                "backend not validated by the tests (GL; --backend gpu takes it)"
            }
        }
    }
}

/// The policy of `--backend auto` for one adapter.
pub fn auto_verdict(info: &wgpu::AdapterInfo) -> AutoVerdict {
    match info.device_type {
        wgpu::DeviceType::Cpu => AutoVerdict::Software,
        wgpu::DeviceType::Other => AutoVerdict::UnknownDevice,
        wgpu::DeviceType::DiscreteGpu | wgpu::DeviceType::IntegratedGpu | wgpu::DeviceType::VirtualGpu => {
            if VALIDATED_BACKENDS.contains(&info.backend) {
                AutoVerdict::Eligible
            } else {
                AutoVerdict::UnvalidatedBackend
            }
        }
    }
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
    /// Whether `--backend auto` may take it, and why not.
    pub auto: AutoVerdict,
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
            auto: auto_verdict(&info),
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
/// a software adapter (lavapipe, llvmpipe) last. Lower is better.
fn rank(a: &wgpu::Adapter) -> (u32, u32) {
    let info = a.get_info();
    let kind = match info.device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    };
    let backend = if VALIDATED_BACKENDS.contains(&info.backend) {
        0
    } else {
        1
    };
    (kind, backend)
}

/// The index into `adapters` that `--backend gpu` takes: the best one, whatever it is.
pub fn pick(adapters: &[wgpu::Adapter]) -> Option<usize> {
    (0..adapters.len()).min_by_key(|&i| rank(&adapters[i]))
}

/// The index into `adapters` that `--backend auto` takes: the best eligible one, if any.
pub fn pick_auto(adapters: &[wgpu::Adapter]) -> Option<usize> {
    (0..adapters.len())
        .filter(|&i| auto_verdict(&adapters[i].get_info()).is_eligible())
        .min_by_key(|&i| rank(&adapters[i]))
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
    /// `--backend gpu`: the best adapter of any kind ([`pick`]). The native backends (Vulkan,
    /// Metal, DX12) are asked first; GL only when they have no adapter.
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

    /// `--backend auto`: the best eligible adapter ([`pick_auto`]); the error lists every
    /// adapter seen and why it was left. Only the native backends are asked (GL is never
    /// eligible).
    pub fn auto() -> Result<GpuContext, GpuError> {
        let mut all = adapters(&instance_with(wgpu::Backends::PRIMARY));
        let Some(i) = pick_auto(&all) else {
            let seen: Vec<String> = all
                .iter()
                .map(|a| {
                    let info = a.get_info();
                    format!(
                        "{} ({:?}): {}",
                        info.name,
                        info.backend,
                        auto_verdict(&info).reason()
                    )
                })
                .collect();
            return Err(GpuError::NoAdapter(if seen.is_empty() {
                "no adapter on Vulkan, Metal or DX12".into()
            } else {
                format!("no real GPU; {}", seen.join("; "))
            }));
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

#[cfg(test)]
mod tests {
    use super::*;

    fn info(device_type: wgpu::DeviceType, backend: wgpu::Backend) -> wgpu::AdapterInfo {
        wgpu::AdapterInfo::new(device_type, backend)
    }

    #[test]
    fn auto_takes_real_gpus_on_validated_backends_only() {
        use wgpu::{Backend as B, DeviceType as D};
        for d in [D::DiscreteGpu, D::IntegratedGpu, D::VirtualGpu] {
            for b in VALIDATED_BACKENDS {
                assert_eq!(auto_verdict(&info(d, b)), AutoVerdict::Eligible, "{d:?} {b:?}");
            }
            assert_eq!(auto_verdict(&info(d, B::Gl)), AutoVerdict::UnvalidatedBackend);
        }
        // lavapipe, llvmpipe (Vulkan and GL), SwiftShader.
        for b in [B::Vulkan, B::Gl, B::Dx12] {
            assert_eq!(auto_verdict(&info(D::Cpu, b)), AutoVerdict::Software);
        }
        assert_eq!(
            auto_verdict(&info(D::Other, B::Vulkan)),
            AutoVerdict::UnknownDevice
        );
    }
}
