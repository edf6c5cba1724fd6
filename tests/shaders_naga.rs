//! Every WGSL kernel parsed and validated by naga (no GPU needed), and every Rust Pod
//! mirror checked against naga's layout of the WGSL struct of the same name.

use naga::valid::{Capabilities, ValidationFlags, Validator};
use std::collections::HashSet;
use tcvt::gpu::layout::all_layouts;
use tcvt::gpu::Kernel;

fn parse(kernel: Kernel) -> naga::Module {
    let src = kernel.source();
    match naga::front::wgsl::parse_str(&src) {
        Ok(m) => m,
        Err(e) => panic!("{}: {}", kernel.name(), e.emit_to_string(&src)),
    }
}

#[test]
fn every_kernel_parses_and_validates() {
    for kernel in Kernel::ALL {
        let module = parse(kernel);
        let mut v = Validator::new(ValidationFlags::all(), Capabilities::empty());
        if let Err(e) = v.validate(&module) {
            panic!("{}: {}", kernel.name(), e.emit_to_string(&kernel.source()));
        }
        // One compute entry point `main`, workgroup size 64 (what the Rust side dispatches).
        let ep = module
            .entry_points
            .iter()
            .find(|e| e.name == "main")
            .unwrap_or_else(|| panic!("{}: no entry point main", kernel.name()));
        assert_eq!(ep.stage, naga::ShaderStage::Compute, "{}", kernel.name());
        assert_eq!(
            ep.workgroup_size,
            [tcvt::gpu::WORKGROUP_SIZE, 1, 1],
            "{}",
            kernel.name()
        );
    }
}

#[test]
fn no_f64_in_any_shader() {
    for kernel in Kernel::ALL {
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
    for kernel in Kernel::ALL {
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
