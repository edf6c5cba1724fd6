//! Traction nodes per second on one thread: the scalar reference against the SIMD path at
//! every lane width this CPU runs, in one run, over the three pole cases.
//!
//!     cargo bench --bench traction_simd
//!
//! `benches/numpy_peer.py` evaluates the same integrand with numpy for comparison.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use tcvt::design::Lubricant;
use tcvt::physics::traction::{traction_scalar, with_pole_at, ContactState, Rule};
use tcvt::physics::traction_simd::{traction_at, Level};

/// Pole inside (|P| = 0.4, 0.9), outside (1.3) and far (5): the rules the solver meets.
fn states() -> Vec<ContactState> {
    let base = ContactState::example();
    [(0.4, 1.2), (0.9, -0.7), (1.3, 2.1), (5.0, 0.4)]
        .iter()
        .map(|&(r, a)| with_pole_at(&base, r, a))
        .collect()
}

fn bench_nodes(c: &mut Criterion) {
    let lub = Lubricant::table3();
    let rule = Rule::default();
    let states = states();
    let mut g = c.benchmark_group("traction_nodes_cpu1");
    g.throughput(Throughput::Elements((rule.nodes() * states.len()) as u64));
    g.bench_function("scalar", |b| {
        b.iter(|| {
            for s in &states {
                black_box(traction_scalar(&lub, black_box(s), &rule));
            }
        })
    });
    for level in Level::ALL.into_iter().filter(|l| l.available()) {
        g.bench_function(level.name(), |b| {
            b.iter(|| {
                for s in &states {
                    black_box(traction_at(level, &lub, black_box(s), &rule));
                }
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench_nodes);
criterion_main!(benches);
