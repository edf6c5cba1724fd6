//! WGSL sources, composed at load time by string concatenation: every kernel is the shared
//! files (in dependency order) followed by its own file. No preprocessor.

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

/// One compute kernel: its own WGSL file (entry point `main`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Kernel {
    Geometry,
    Hertz,
    Lubricant,
    Traction,
    Cavity,
    /// Transcendental-throughput probe (roofline of `tcvt bench`).
    Roofline,
}

impl Kernel {
    pub const ALL: [Kernel; 6] = [
        Kernel::Geometry,
        Kernel::Hertz,
        Kernel::Lubricant,
        Kernel::Traction,
        Kernel::Cavity,
        Kernel::Roofline,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Kernel::Geometry => "geometry",
            Kernel::Hertz => "hertz",
            Kernel::Lubricant => "lubricant",
            Kernel::Traction => "traction",
            Kernel::Cavity => "cavity",
            Kernel::Roofline => "roofline",
        }
    }

    /// The kernel's own file.
    pub fn own_source(self) -> &'static str {
        match self {
            Kernel::Geometry => include_str!("../../shaders/geometry.wgsl"),
            Kernel::Hertz => include_str!("../../shaders/hertz.wgsl"),
            Kernel::Lubricant => include_str!("../../shaders/lubricant.wgsl"),
            Kernel::Traction => include_str!("../../shaders/traction.wgsl"),
            Kernel::Cavity => include_str!("../../shaders/cavity.wgsl"),
            Kernel::Roofline => include_str!("../../shaders/roofline.wgsl"),
        }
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
        s.push_str(self.name());
        s.push_str(".wgsl ----\n");
        s.push_str(self.own_source());
        s
    }
}
