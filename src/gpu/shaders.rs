//! The kernel registry and the WGSL sources, composed at load time by string
//! concatenation: every kernel is the shared files (in dependency order) followed by its own
//! file. No preprocessor.
//!
//! Adding a kernel is one line in [`kernels!`] below (name, file, entry points, passes, the
//! WGSL element types of its inputs and outputs) plus its WGSL file; the host's pipelines,
//! labels, bind group and `tests/suite/shaders_naga.rs` all read this one table.

/// Shared files, in the order they are concatenated.
pub const SHARED: &[(&str, &str)] = &[
    (
        "shared/types.wgsl",
        include_str!("../../shaders/shared/types.wgsl"),
    ),
    ("shared/math.wgsl", include_str!("../../shaders/shared/math.wgsl")),
    (
        "shared/geometry.wgsl",
        include_str!("../../shaders/shared/geometry.wgsl"),
    ),
    (
        "shared/contact.wgsl",
        include_str!("../../shaders/shared/contact.wgsl"),
    ),
    (
        "shared/lubricant.wgsl",
        include_str!("../../shaders/shared/lubricant.wgsl"),
    ),
    (
        "shared/kinematics.wgsl",
        include_str!("../../shaders/shared/kinematics.wgsl"),
    ),
    (
        "shared/traction.wgsl",
        include_str!("../../shaders/shared/traction.wgsl"),
    ),
    (
        "shared/cavity.wgsl",
        include_str!("../../shaders/shared/cavity.wgsl"),
    ),
    (
        "shared/validity.wgsl",
        include_str!("../../shaders/shared/validity.wgsl"),
    ),
    (
        "shared/bindings.wgsl",
        include_str!("../../shaders/shared/bindings.wgsl"),
    ),
];

/// The extra passes of a multi-pass kernel: `init` once, then `step` until no job is
/// running (the host reads the running count back), then the kernel's `entry`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PassSpec {
    pub init: &'static str,
    pub step: &'static str,
    /// WGSL struct of one job's state between passes (binding 5 holds an array of it).
    pub state: &'static str,
}

/// One registered kernel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct KernelSpec {
    pub kernel: Kernel,
    /// Name (pipeline labels, error messages); the file is `shaders/<name>.wgsl`.
    pub name: &'static str,
    /// Path of its own file, relative to the repository root.
    pub file: &'static str,
    /// Its own WGSL text.
    pub source: &'static str,
    /// The entry point that writes the outputs (binding 4).
    pub entry: &'static str,
    pub passes: Option<PassSpec>,
    /// WGSL element type of the inputs (binding 2, `array<input>`).
    pub input: &'static str,
    /// WGSL element type of the outputs (binding 4, `array<output>`).
    pub output: &'static str,
}

impl KernelSpec {
    /// Every compute entry point of the kernel, in dispatch order.
    pub fn entry_points(&self) -> Vec<&'static str> {
        match &self.passes {
            Some(p) => vec![p.init, p.step, self.entry],
            None => vec![self.entry],
        }
    }
}

macro_rules! kernels {
    ($( $(#[$m:meta])* $variant:ident: $name:literal, entry $entry:literal,
        passes $passes:expr, in $input:literal, out $output:literal; )*) => {
        /// One compute kernel (see [`KERNELS`]).
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum Kernel {
            $($(#[$m])* $variant),*
        }

        impl Kernel {
            /// Every kernel, in registry order.
            pub const ALL: &[Kernel] = &[$(Kernel::$variant),*];
        }

        /// The registry: one row per kernel, in [`Kernel`] order.
        pub const KERNELS: &[KernelSpec] = &[$(
            KernelSpec {
                kernel: Kernel::$variant,
                name: $name,
                file: concat!("shaders/", $name, ".wgsl"),
                source: include_str!(concat!("../../shaders/", $name, ".wgsl")),
                entry: $entry,
                passes: $passes,
                input: $input,
                output: $output,
            }
        ),*];
    };
}

/// The cavity solve's passes (lavapipe mis-runs one dispatch holding the whole root
/// search: see docs/gpu.md).
const CAVITY_PASSES: Option<PassSpec> = Some(PassSpec {
    init: "init_main",
    step: "step_main",
    state: "CavityState",
});

kernels! {
    Geometry: "geometry", entry "main", passes None, in "JobGpu", out "GeometryOut";
    Hertz: "hertz", entry "main", passes None, in "HertzIn", out "HertzOut";
    Lubricant: "lubricant", entry "main", passes None, in "LubricantIn", out "LubricantOut";
    Traction: "traction", entry "main", passes None, in "TractionIn", out "TractionOut";
    Cavity: "cavity", entry "main", passes CAVITY_PASSES, in "JobGpu", out "CavityOut";
    /// Transcendental-throughput probe (roofline of `tcvt bench`).
    Roofline: "roofline", entry "main", passes None, in "f32", out "f32";
}

impl Kernel {
    /// This kernel's registry row.
    pub fn spec(self) -> &'static KernelSpec {
        // The macro emits the variants and the rows in the same order.
        &KERNELS[self as usize]
    }

    pub fn name(self) -> &'static str {
        self.spec().name
    }

    /// The kernel's own file.
    pub fn own_source(self) -> &'static str {
        self.spec().source
    }

    /// The full WGSL module of this kernel.
    pub fn source(self) -> String {
        let mut s = String::new();
        for (name, text) in SHARED {
            s.push_str("// ---- ");
            s.push_str(name);
            s.push_str(" ----\n");
            s.push_str(text);
            s.push('\n');
        }
        s.push_str("// ---- ");
        s.push_str(self.spec().file);
        s.push_str(" ----\n");
        s.push_str(self.own_source());
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn registry_rows_follow_the_enum() {
        for (i, spec) in KERNELS.iter().enumerate() {
            assert_eq!(spec.kernel as usize, i, "{}", spec.name);
            assert_eq!(spec.kernel.spec().name, spec.name);
        }
    }
}
