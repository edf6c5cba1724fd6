//! Criterion group for the GPU path: traction integrals and cavity solves (the default
//! Newton search and the guided one) on the adapter
//! `--backend gpu` takes (any adapter, lavapipe included), and cavity solves by batch size
//! on both backends (the small-batch rule, `tcvt::batch::GPU_MIN_BATCH`; `tcvt info
//! --crossover` measures the same without criterion). Without an adapter it prints a SKIPPED
//! line and measures nothing (the CPU groups live in benches/main.rs).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use tcvt::batch::{solve_cpu, Job, Solver};
use tcvt::design::Design;
use tcvt::gpu::layout::{DesignGpu, TractionIn};
use tcvt::gpu::{GpuContext, Kernel, KernelPipeline};
use tcvt::physics::traction::Rule;
use tcvt::physics::{OperatingPoint, Search, SolverConfig};

fn jobs(n: usize) -> Vec<Job> {
    (0..n)
        .map(|i| Job {
            design: 0,
            point: OperatingPoint {
                theta: -0.45 + 0.9 * (i as f64 / n as f64),
                alpha: 0.0,
                beta: 0.0,
                input_speed: 100.0 + (i % 400) as f64,
                input_torque: 20.0 + (i % 100) as f64,
            },
        })
        .collect()
}

fn gpu(c: &mut Criterion) {
    let ctx = match GpuContext::new() {
        Ok(c) => c,
        Err(e) => {
            eprintln!("*** SKIPPED gpu benches: {e} ***");
            return;
        }
    };
    let name = ctx.summary.name.clone();
    let design = Design::default();
    let table = vec![DesignGpu::from_design(&design)];
    let rule = Rule::default();
    let kp = match KernelPipeline::new(&ctx.device, Kernel::Traction) {
        Ok(k) => k,
        Err(e) => {
            eprintln!("*** SKIPPED gpu benches: {e} ***");
            return;
        }
    };
    let n = 4096usize;
    let inputs: Vec<TractionIn> = (0..n)
        .map(|i| TractionIn {
            design: 0,
            a: 8.9e-4,
            b: 2.8e-3,
            p0: 1.98e9,
            film: 3.6e-7,
            v_slip: 0.05 + 1e-5 * i as f32,
            v_side: 0.0,
            omega_spin: -120.0,
        })
        .collect();
    let mut g = c.benchmark_group(format!("gpu [{name}]"));
    g.sample_size(10);
    g.throughput(Throughput::Elements(n as u64));
    g.bench_function("traction integrals (64x24 rule)", |b| {
        b.iter(|| tcvt::gpu::traction_with(&ctx.device, &ctx.queue, &kp, &table, &inputs, &rule))
    });
    let solver = match Solver::gpu(ctx) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("*** SKIPPED gpu solve bench: {e} ***");
            return;
        }
    };
    let js = jobs(1024);
    let designs = [design];
    g.throughput(Throughput::Elements(js.len() as u64));
    g.bench_function("cavity solves", |b| b.iter(|| solver.solve(&designs, &js)));
    // The default (Newton, with the slip rate) against the derivative-free guided search.
    let solver = solver.with_config(SolverConfig {
        search: Search::Guided,
        ..Default::default()
    });
    g.bench_function("cavity solves, guided search", |b| {
        b.iter(|| solver.solve(&designs, &js))
    });
    let solver = solver.with_config(SolverConfig::default());
    g.finish();

    let mut g = c.benchmark_group(format!("crossover [{name}]"));
    g.sample_size(10);
    let cfg = solver.config().clone();
    for n in [1usize, 4, 16, 64, 256] {
        let js = jobs(n);
        g.throughput(Throughput::Elements(n as u64));
        g.bench_function(format!("cpu all threads, {n} jobs"), |b| {
            b.iter(|| solve_cpu(&designs, &js, &cfg))
        });
        g.bench_function(format!("gpu, {n} jobs"), |b| {
            b.iter(|| solver.solve(&designs, &js))
        });
    }
    g.finish();
}

criterion_group!(benches, gpu);
criterion_main!(benches);
