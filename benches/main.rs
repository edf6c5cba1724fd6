//! CPU benchmarks: traction integrals and cavity solves per second, one thread and all
//! threads. `tcvt bench` prints the same figures side by side with the GPU in one run.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use std::hint::black_box;
use tcvt::batch::{solve_cpu, solve_cpu_serial, Job};
use tcvt::design::{Design, Lubricant};
use tcvt::physics::traction::{traction, with_pole_at, ContactState, Rule};
use tcvt::physics::{OperatingPoint, SolverConfig};

fn state() -> ContactState {
    // The pole inside, at |P| = 0.4: normal operation.
    with_pole_at(&ContactState::example(), 0.4, 1.2)
}

fn jobs(n: usize) -> Vec<Job> {
    (0..n)
        .map(|i| {
            let f = i as f64 / n as f64;
            Job {
                design: 0,
                point: OperatingPoint {
                    theta: (-30.0 + 60.0 * f).to_radians(),
                    input_speed: 150.0 + 400.0 * f,
                    input_torque: 20.0 + 150.0 * ((i * 7919) % n) as f64 / n as f64,
                    ..Default::default()
                },
            }
        })
        .collect()
}

fn bench_traction(c: &mut Criterion) {
    let lub = Lubricant::table3();
    let rule = Rule::default();
    let s = state();
    let mut g = c.benchmark_group("traction_integral");
    g.throughput(Throughput::Elements(1));
    g.bench_function(format!("cpu1_{}nodes", rule.nodes()), |b| {
        b.iter(|| traction(&lub, black_box(&s), &rule))
    });
    g.finish();
}

fn bench_solves(c: &mut Criterion) {
    let designs = [Design::default()];
    let cfg = SolverConfig::default();
    let batch = jobs(64);
    let mut g = c.benchmark_group("cavity_solve");
    g.sample_size(10);
    g.throughput(Throughput::Elements(batch.len() as u64));
    g.bench_function("cpu1", |b| {
        b.iter_batched(
            || batch.clone(),
            |j| solve_cpu_serial(&designs, &j, &cfg),
            BatchSize::SmallInput,
        )
    });
    g.bench_function(format!("cpu_all_{}threads", rayon::current_num_threads()), |b| {
        b.iter_batched(
            || batch.clone(),
            |j| solve_cpu(&designs, &j, &cfg),
            BatchSize::SmallInput,
        )
    });
    g.finish();
}

criterion_group!(benches, bench_traction, bench_solves);
criterion_main!(benches);
