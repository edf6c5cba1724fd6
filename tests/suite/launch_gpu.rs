//! A launch on the GPU backend gives the CPU's results within the GPU tolerances.
//! Without an adapter: SKIPPED loudly, or a failure when TCVT_REQUIRE_GPU=1 (tests/suite/common/gpu.rs).

use crate::common;

use common::gpu::context_or_skip as gpu_context;
use common::paper_launches;
use tcvt::batch::Solver;
use tcvt::vehicle::launch::run_launches;

#[test]
fn paper_launches_agree_on_cpu_and_gpu() {
    let Some(ctx) = gpu_context("paper_launches_agree_on_cpu_and_gpu") else {
        return;
    };
    let gpu = Solver::gpu(ctx).expect("GPU solver");
    let cases = paper_launches(0.25);
    let c = run_launches(&Solver::cpu(), &cases).expect("CPU launches");
    let g = run_launches(&gpu, &cases).expect("GPU launches");
    for (a, b) in c.iter().zip(&g) {
        let (a, b) = (&a.summary, &b.summary);
        let name = a.placement.as_str();
        let rel = |x: f64, y: f64| (x - y).abs() / x.abs().max(1.0);
        assert_eq!(a.steps, b.steps, "{name}: steps");
        for (what, x, y) in [
            ("motor_energy_j", a.motor_energy_j, b.motor_energy_j),
            ("engine_energy_j", a.engine_energy_j, b.engine_energy_j),
            ("fuel_g", a.fuel_g, b.fuel_g),
            ("wheel_energy_j", a.wheel_energy_j, b.wheel_energy_j),
        ] {
            assert!(rel(x, y) < 1e-3, "{name}: {what} CPU {x} vs GPU {y}");
        }
        assert_eq!(a.gross_slip_steps, b.gross_slip_steps, "{name}: gross-slip steps");
        assert_eq!(
            a.unmet_demand_steps, b.unmet_demand_steps,
            "{name}: unmet-demand steps"
        );
        if let (Some(x), Some(y)) = (a.cvt_efficiency_mean, b.cvt_efficiency_mean) {
            assert!(
                (x - y).abs() < 1e-4,
                "{name}: mean CVT efficiency CPU {x} vs GPU {y}"
            );
        }
    }
}

/// Launches on maps built by the GPU backend agree with launches on maps built by the CPU
/// (the map's nodes carry the f32 solves' noise; the launch itself runs in f64 on either).
#[test]
fn map_launches_agree_on_gpu_and_cpu_built_maps() {
    use tcvt::vehicle::launch::{build_maps, run_launches_on, CavityModel, LaunchCase};
    let Some(ctx) = gpu_context("map_launches_agree_on_gpu_and_cpu_built_maps") else {
        return;
    };
    let gpu = Solver::gpu(ctx).expect("GPU solver");
    let cpu = Solver::cpu();
    let cases: Vec<_> = paper_launches(0.25)
        .into_iter()
        .map(|c| LaunchCase {
            cavity: CavityModel::Map,
            ..c
        })
        .collect();
    let on = |maps_by: &Solver| {
        let maps = build_maps(maps_by, &cases).expect("maps");
        run_launches_on(&cpu, &cases, maps).expect("launches")
    };
    let (c, g) = (on(&cpu), on(&gpu));
    for (a, b) in c.iter().zip(&g) {
        let (a, b) = (&a.summary, &b.summary);
        let name = a.placement.as_str();
        let rel = |x: f64, y: f64| (x - y).abs() / x.abs().max(1.0);
        assert_eq!(a.steps, b.steps, "{name}: steps");
        assert_eq!(a.status, b.status, "{name}: status");
        for (what, x, y) in [
            ("motor_energy_j", a.motor_energy_j, b.motor_energy_j),
            ("engine_energy_j", a.engine_energy_j, b.engine_energy_j),
            ("loss_energy_j", a.loss_energy_j, b.loss_energy_j),
            ("fuel_g", a.fuel_g, b.fuel_g),
            ("wheel_energy_j", a.wheel_energy_j, b.wheel_energy_j),
        ] {
            assert!(
                rel(x, y) < 1e-3,
                "{name}: {what} CPU-built map {x} vs GPU-built map {y}"
            );
        }
    }
}
