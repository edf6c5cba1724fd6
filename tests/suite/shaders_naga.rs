//! Every WGSL kernel of the registry parsed and validated by naga (no GPU needed), its
//! entry points and bindings checked against the registry row and the bind-group layout the
//! host builds (as vello reads its bindings from naga), and every Rust Pod mirror checked
//! against naga's layout of the WGSL struct of the same name.

use naga::valid::{Capabilities, ValidationFlags, Validator};
use std::collections::{BTreeMap, HashSet};
use tcvt::gpu::bindings::{layout_entries, BINDINGS, GROUP};
use tcvt::gpu::layout::all_layouts;
use tcvt::gpu::{Kernel, KERNELS};

fn parse(kernel: Kernel) -> naga::Module {
    let src = kernel.source();
    match naga::front::wgsl::parse_str(&src) {
        Ok(m) => m,
        Err(e) => panic!("{}: {}", kernel.name(), e.emit_to_string(&src)),
    }
}

#[test]
fn every_kernel_parses_and_validates() {
    for &kernel in Kernel::ALL {
        let module = parse(kernel);
        let mut v = Validator::new(ValidationFlags::all(), Capabilities::empty());
        if let Err(e) = v.validate(&module) {
            panic!("{}: {}", kernel.name(), e.emit_to_string(&kernel.source()));
        }
        // Exactly the registry's compute entry points (`main`, and a multi-pass kernel's
        // `init_main` / `step_main`), workgroup size 64 (what the Rust side dispatches).
        let spec = kernel.spec();
        let mut wgsl: Vec<&str> = module.entry_points.iter().map(|e| e.name.as_str()).collect();
        let mut registry = spec.entry_points();
        wgsl.sort();
        registry.sort();
        assert_eq!(wgsl, registry, "{}: entry points (WGSL vs registry)", spec.name);
        for ep in &module.entry_points {
            assert_eq!(ep.stage, naga::ShaderStage::Compute, "{} {}", spec.name, ep.name);
            assert_eq!(
                ep.workgroup_size,
                [tcvt::gpu::WORKGROUP_SIZE, 1, 1],
                "{} {}",
                spec.name,
                ep.name
            );
        }
    }
}

#[test]
fn registry_names_every_kernel_file_once() {
    let mut files: Vec<String> = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/shaders"))
        .expect("shaders/")
        .filter_map(|e| {
            let p = e.ok()?.path();
            let name = p.file_name()?.to_str()?.to_string();
            name.ends_with(".wgsl").then(|| format!("shaders/{name}"))
        })
        .collect();
    files.sort();
    let mut registered: Vec<String> = KERNELS.iter().map(|k| k.file.to_string()).collect();
    registered.sort();
    assert_eq!(files, registered, "shaders/*.wgsl vs the kernel registry");
    for k in KERNELS {
        let on_disk = std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(k.file))
            .expect("kernel file");
        assert_eq!(on_disk, k.source, "{}: registry source is not {}", k.name, k.file);
    }
}

/// A naga type as WGSL spells it (the forms the bindings use).
fn type_name(module: &naga::Module, ty: naga::Handle<naga::Type>) -> String {
    let t = &module.types[ty];
    if let Some(name) = &t.name {
        return name.clone();
    }
    let scalar = |s: naga::Scalar| match (s.kind, s.width) {
        (naga::ScalarKind::Float, 4) => "f32".to_string(),
        (naga::ScalarKind::Uint, 4) => "u32".to_string(),
        (naga::ScalarKind::Sint, 4) => "i32".to_string(),
        other => format!("{other:?}"),
    };
    match t.inner {
        naga::TypeInner::Scalar(s) => scalar(s),
        naga::TypeInner::Atomic(s) => format!("atomic<{}>", scalar(s)),
        naga::TypeInner::Array { base, .. } => format!("array<{}>", type_name(module, base)),
        ref other => format!("{other:?}"),
    }
}

/// What the host's layout entry says a binding is: (uniform?, read-only?).
fn host_kind(e: &wgpu::BindGroupLayoutEntry) -> (bool, bool) {
    match e.ty {
        wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            ..
        } => (true, true),
        wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            ..
        } => (false, read_only),
        ref other => panic!("binding {}: not a buffer: {other:?}", e.binding),
    }
}

#[test]
fn every_kernel_binding_matches_the_host_layout() {
    let entries = layout_entries();
    assert_eq!(entries.len(), BINDINGS.len());
    for &kernel in Kernel::ALL {
        let spec = kernel.spec();
        let module = parse(kernel);
        let mut layouter = naga::proc::Layouter::default();
        layouter.update(module.to_ctx()).expect("layout");
        // What the WGSL declares: binding -> (uniform?, read-only?, type).
        let mut wgsl: BTreeMap<u32, (bool, bool, String)> = BTreeMap::new();
        for (_, g) in module.global_variables.iter() {
            let Some(rb) = &g.binding else { continue };
            let name = g.name.as_deref().unwrap_or("?");
            assert_eq!(rb.group, GROUP, "{}: {name} in group {}", spec.name, rb.group);
            let (uniform, read_only) = match g.space {
                naga::AddressSpace::Uniform => (true, true),
                naga::AddressSpace::Storage { access } => {
                    assert!(
                        access.contains(naga::StorageAccess::LOAD),
                        "{}: {name}",
                        spec.name
                    );
                    (false, !access.contains(naga::StorageAccess::STORE))
                }
                other => panic!("{}: {name}: address space {other:?}", spec.name),
            };
            let ty = type_name(&module, g.ty);
            let dup = wgsl.insert(rb.binding, (uniform, read_only, ty));
            assert!(
                dup.is_none(),
                "{}: binding {} declared twice",
                spec.name,
                rb.binding
            );
            // The uniform's minimum binding size is the WGSL struct's size.
            if uniform {
                let e = entries.iter().find(|e| e.binding == rb.binding).expect("entry");
                let wgpu::BindingType::Buffer { min_binding_size, .. } = e.ty else {
                    unreachable!()
                };
                assert_eq!(
                    min_binding_size.map(|s| s.get()),
                    Some(layouter[g.ty].size as u64),
                    "{}: {name}: min_binding_size vs WGSL size",
                    spec.name
                );
            }
        }
        // What the host expects of this kernel, from the binding table and the registry row,
        // and what the layout entries it builds say.
        let mut host: BTreeMap<u32, (bool, bool, String)> = BTreeMap::new();
        for b in &BINDINGS {
            let Some(ty) = b.wgsl_type(spec) else { continue };
            let e = entries
                .iter()
                .find(|e| e.binding == b.binding)
                .unwrap_or_else(|| panic!("binding {} has no layout entry", b.binding));
            assert!(
                e.visibility.contains(wgpu::ShaderStages::COMPUTE),
                "binding {}",
                b.binding
            );
            let (uniform, read_only) = host_kind(e);
            host.insert(b.binding, (uniform, read_only, ty));
        }
        assert_eq!(
            wgsl, host,
            "{}: bindings (uniform?, read-only?, type) in WGSL vs the host's layout",
            spec.name
        );
    }
}

#[test]
fn no_f64_in_any_shader() {
    for &kernel in Kernel::ALL {
        let module = parse(kernel);
        for (_, ty) in module.types.iter() {
            if let naga::TypeInner::Scalar(s) | naga::TypeInner::Vector { scalar: s, .. } = ty.inner {
                assert!(
                    !(s.kind == naga::ScalarKind::Float && s.width == 8),
                    "{}: f64 type {:?}",
                    kernel.name(),
                    ty.name
                );
            }
        }
    }
}

#[test]
fn pod_mirrors_match_naga_layouts() {
    let mirrors = all_layouts();
    let mut checked = HashSet::new();
    for &kernel in Kernel::ALL {
        let module = parse(kernel);
        let mut layouter = naga::proc::Layouter::default();
        layouter.update(module.to_ctx()).expect("layout");
        for (handle, ty) in module.types.iter() {
            let naga::TypeInner::Struct { ref members, span } = ty.inner else {
                continue;
            };
            let Some(name) = ty.name.as_deref() else { continue };
            // Structs that never cross the host boundary have no mirror.
            let internal = [
                "TractionState",
                "Classified",
                "Kin",
                "SetupGpu",
                "SolveCtx",
                "Eval",
                "Search",
                "CavityState",
                "EdgeMap",
                "Transition",
                "Fan",
                "StateRate",
                "TractionRate",
                "RaySums",
            ];
            if internal.contains(&name) {
                continue;
            }
            let Some((_, size, fields)) = mirrors.iter().find(|(n, _, _)| *n == name) else {
                panic!(
                    "{}: WGSL struct {name} has no Rust mirror in gpu::layout",
                    kernel.name()
                );
            };
            assert_eq!(layouter[handle].size, span);
            assert_eq!(span as usize, *size, "{name}: WGSL size {span} vs Rust {size}");
            assert_eq!(size % 16, 0, "{name}: size {size} not padded to 16 bytes");
            let wgsl: Vec<(String, u32)> = members
                .iter()
                .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
                .collect();
            let rust: Vec<(String, u32)> = fields.iter().map(|(n, o)| (n.to_string(), *o as u32)).collect();
            assert_eq!(wgsl, rust, "{name}: field names/offsets differ (WGSL vs Rust)");
            checked.insert(name.to_string());
        }
    }
    for (name, _, _) in &mirrors {
        assert!(
            checked.contains(*name),
            "Rust mirror {name} matches no WGSL struct"
        );
    }
}
