//! The one bind-group layout of every kernel, as a table: the host builds its
//! `wgpu::BindGroupLayout` and each chunk's bind group from [`BINDINGS`], and
//! `tests/suite/shaders_naga.rs` checks every kernel's WGSL declarations (group, binding, address
//! space and access, element type) against the same table and the layout entries it makes.
//!
//! shaders/shared/bindings.wgsl declares bindings 0, 1 and 3 for every kernel; each kernel's
//! own file declares 2 (inputs) and 4 (outputs), and a multi-pass kernel 5 and 6.

use super::layout::Params;
use super::shaders::KernelSpec;

/// The bind group every kernel uses.
pub const GROUP: u32 = 0;

/// What a binding holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot {
    /// The dispatch's [`Params`].
    Params,
    /// The chunk's design table, `array<DesignGpu>`.
    Designs,
    /// The kernel's inputs, `array<KernelSpec::input>`.
    Inputs,
    /// The quadrature nodes, `array<f32>`.
    Rule,
    /// The kernel's outputs, `array<KernelSpec::output>`.
    Outputs,
    /// A multi-pass kernel's per-job state, `array<PassSpec::state>`.
    State,
    /// A multi-pass kernel's count of running jobs, `atomic<u32>`.
    Running,
}

/// How the shader may touch a binding.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Access {
    Uniform,
    /// `var<storage, read>`.
    Read,
    /// `var<storage, read_write>`.
    ReadWrite,
}

/// One entry of the layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Binding {
    pub binding: u32,
    pub slot: Slot,
    pub access: Access,
}

/// The layout, in binding order.
pub const BINDINGS: [Binding; 7] = [
    Binding {
        binding: 0,
        slot: Slot::Params,
        access: Access::Uniform,
    },
    Binding {
        binding: 1,
        slot: Slot::Designs,
        access: Access::Read,
    },
    Binding {
        binding: 2,
        slot: Slot::Inputs,
        access: Access::Read,
    },
    Binding {
        binding: 3,
        slot: Slot::Rule,
        access: Access::Read,
    },
    Binding {
        binding: 4,
        slot: Slot::Outputs,
        access: Access::ReadWrite,
    },
    Binding {
        binding: 5,
        slot: Slot::State,
        access: Access::ReadWrite,
    },
    Binding {
        binding: 6,
        slot: Slot::Running,
        access: Access::ReadWrite,
    },
];

impl Binding {
    /// The WGSL type `kernel` declares for this binding, or `None` where the kernel does not
    /// declare it (single-pass kernels have no state nor running count).
    pub fn wgsl_type(&self, kernel: &KernelSpec) -> Option<String> {
        let array = |t: &str| format!("array<{t}>");
        match self.slot {
            Slot::Params => Some("Params".into()),
            Slot::Designs => Some(array("DesignGpu")),
            Slot::Inputs => Some(array(kernel.input)),
            Slot::Rule => Some(array("f32")),
            Slot::Outputs => Some(array(kernel.output)),
            Slot::State => kernel.passes.map(|p| array(p.state)),
            Slot::Running => kernel.passes.map(|_| "atomic<u32>".into()),
        }
    }

    /// The `wgpu` layout entry the host builds for it.
    pub fn layout_entry(&self) -> wgpu::BindGroupLayoutEntry {
        let ty = match self.access {
            Access::Uniform => wgpu::BufferBindingType::Uniform,
            Access::Read => wgpu::BufferBindingType::Storage { read_only: true },
            Access::ReadWrite => wgpu::BufferBindingType::Storage { read_only: false },
        };
        let min_binding_size = match self.slot {
            Slot::Params => wgpu::BufferSize::new(std::mem::size_of::<Params>() as u64),
            _ => None,
        };
        wgpu::BindGroupLayoutEntry {
            binding: self.binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty,
                has_dynamic_offset: false,
                min_binding_size,
            },
            count: None,
        }
    }
}

/// The layout entries of [`BINDINGS`], as the host passes them to wgpu.
pub fn layout_entries() -> Vec<wgpu::BindGroupLayoutEntry> {
    BINDINGS.iter().map(Binding::layout_entry).collect()
}

/// The one explicit bind-group layout of every kernel.
pub fn bind_group_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("tcvt kernel bindings"),
        entries: &layout_entries(),
    })
}
