//! Traction nodes per second on one thread: the scalar reference against the SIMD path at
//! every lane width this CPU runs, in one run, over the three pole cases.
//!
//!     cargo bench --bench traction_simd
//!
//! `benches/numpy_peer.py` evaluates the same integrand with numpy for comparison.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use tcvt::design::Lubricant;
use tcvt::physics::lubricant::shear_stress;
use tcvt::physics::traction::{traction_scalar, with_pole_at, ContactState, Rule};
use tcvt::physics::traction_simd::{integrand_sum_at, peer_nodes, traction_at, Level};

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

/// The integrand alone over prepared nodes: the work `benches/numpy_peer.py` times (run the
/// two back to back: `python3 benches/numpy_peer.py; cargo bench --bench traction_simd integrand`).
fn bench_integrand(c: &mut Criterion) {
    let lub = Lubricant::table3();
    let film = ContactState::example().film;
    let (p, v, w) = peer_nodes();
    let mut g = c.benchmark_group("integrand_cpu1");
    g.throughput(Throughput::Elements(p.len() as u64));
    g.bench_function("scalar", |b| {
        b.iter(|| {
            let (p, v, w) = (black_box(&p), black_box(&v), black_box(&w));
            (0..p.len())
                .map(|i| w[i] * shear_stress(&lub, p[i], v[i], film))
                .sum::<f64>()
        })
    });
    for level in Level::ALL.into_iter().filter(|l| l.available()) {
        g.bench_function(level.name(), |b| {
            b.iter(|| integrand_sum_at(level, &lub, film, black_box(&p), black_box(&v), black_box(&w)))
        });
    }
    g.finish();
}

criterion_group!(benches, bench_nodes, bench_integrand);
criterion_main!(benches);
