//! Vehicle launch benchmarks on one thread: µs per vehicle step on the cavity map and on the
//! exact cavity model, the cost of building one design's map, and a whole WLTC drive cycle
//! on a ready map (CPU backend).
//! `cargo bench --bench vehicle`; `tcvt bench` reports the same through
//! [`tcvt::vehicle::launch::launch_cost`].

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use tcvt::batch::Solver;
use tcvt::vehicle::cavity_map::{CavityMap, MapRequest};
use tcvt::vehicle::launch::{build_maps, launch_cost, run_launches_on, CavityModel, LaunchCase};
use tcvt::vehicle::{Placement, Profile};

/// The paper's case c (motor on the driveshaft: motor-alone, hand-over and engine phases)
/// at dt 0.05 s: 501 steps.
fn case(cavity: CavityModel) -> LaunchCase {
    LaunchCase {
        cavity,
        ..LaunchCase::paper(Placement::P3Driveshaft)
    }
}

fn one_thread() -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a one-thread pool")
}

fn bench_steps(c: &mut Criterion) {
    let pool = one_thread();
    let solver = Solver::cpu();
    // One figure of each, as `tcvt bench` prints them.
    pool.install(|| {
        for k in [case(CavityModel::Map), case(CavityModel::Exact)] {
            let cost = launch_cost(&solver, &k).expect("the launch runs");
            eprintln!(
                "{}: {} steps, {:.1} µs/step, map {:.2} s ({} solves)",
                cost.cavity_model, cost.steps, cost.us_per_step, cost.map_seconds, cost.map_solves
            );
        }
    });
    let mut g = c.benchmark_group("launch_step");
    g.sample_size(10);
    let map_case = case(CavityModel::Map);
    let maps = pool.install(|| build_maps(&solver, std::slice::from_ref(&map_case)).unwrap());
    g.throughput(Throughput::Elements(501));
    g.bench_function("map_cpu1", |b| {
        b.iter(|| {
            pool.install(|| {
                run_launches_on(&solver, std::slice::from_ref(black_box(&map_case)), maps.clone()).unwrap()
            })
        })
    });
    // The whole launch on the exact model too (about 6 solves per step over its phases).
    let exact = case(CavityModel::Exact);
    g.throughput(Throughput::Elements(501));
    g.bench_function("exact_cpu1", |b| {
        b.iter(|| {
            pool.install(|| {
                run_launches_on(&solver, std::slice::from_ref(black_box(&exact)), vec![None]).unwrap()
            })
        })
    });
    g.finish();
}

fn bench_map_build(c: &mut Criterion) {
    let pool = one_thread();
    let solver = Solver::cpu();
    let req = MapRequest::for_case(&case(CavityModel::Map));
    let mut g = c.benchmark_group("cavity_map");
    g.sample_size(10);
    g.throughput(Throughput::Elements(1));
    g.bench_function("build_cpu1", |b| {
        b.iter(|| {
            pool.install(|| CavityMap::build_all(&solver, std::slice::from_ref(black_box(&req))).unwrap())
        })
    });
    g.finish();
}

/// A whole WLTC class 3b (1,800 s at its own 1 s step: 1,801 steps) on a ready map, one
/// thread, for each placement downstream of the CVT and none (issue 12: ≤ 50 ms).
fn bench_cycles(c: &mut Criterion) {
    let pool = one_thread();
    let solver = Solver::cpu();
    let wltc = |placement| LaunchCase {
        profile: Profile::cycle("wltc_3b").expect("a shipped cycle"),
        dt: 1.0,
        ..LaunchCase {
            cavity: CavityModel::Map,
            ..LaunchCase::paper(placement)
        }
    };
    let mut g = c.benchmark_group("drive_cycle");
    g.sample_size(10);
    for placement in [Placement::None, Placement::P3Driveshaft, Placement::P4Wheels] {
        let k = wltc(placement);
        let maps = pool.install(|| build_maps(&solver, std::slice::from_ref(&k)).unwrap());
        g.throughput(Throughput::Elements(1801));
        g.bench_function(format!("wltc_3b_map_cpu1_{placement}"), |b| {
            b.iter(|| {
                pool.install(|| {
                    run_launches_on(&solver, std::slice::from_ref(black_box(&k)), maps.clone()).unwrap()
                })
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench_steps, bench_map_build, bench_cycles);
criterion_main!(benches);
