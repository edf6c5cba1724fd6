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
use tcvt::physics::traction::{gauss_legendre_01, traction_scalar, with_pole_at, ContactState, Rule};
use tcvt::physics::traction_simd::{integrand_sum_at, traction_at, Level};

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

/// `benches/numpy_peer.py`'s nodes, (p, |V|, w) of the inside rule's edge panel for
/// ContactState::example() with the pole at |P| = 0.4, tiled to its 8192-node block.
fn numpy_peer_nodes() -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let s = ContactState::example();
    let (pole_r, pole_ang) = (0.4f64, 1.2f64);
    let (n_angle, omega) = (64, 65.0);
    let (t, w) = gauss_legendre_01(24);
    let (up, vp) = (pole_r * pole_ang.cos(), pole_r * pole_ang.sin());
    let one_m_p2 = 1.0 - (up * up + vp * vp);
    let (mut p, mut v, mut wt) = (vec![], vec![], vec![]);
    for k in 0..n_angle {
        let phi = (k as f64 + 0.5) * 2.0 * std::f64::consts::PI / n_angle as f64;
        let (sn, cs) = phi.sin_cos();
        let pd = up * cs + vp * sn;
        let sq = (pd * pd + one_m_p2).sqrt();
        let rho_max = sq - pd;
        let sp = (s.b * s.b * sn * sn + s.a * s.a * cs * cs).sqrt();
        for (&u, &wu) in t.iter().zip(&w) {
            let rho = rho_max * (1.0 - u * u);
            let root = (rho_max * (2.0 * sq - rho_max * u * u)).max(0.0).sqrt() * u;
            p.push(s.p0 * root);
            v.push(omega * sp * rho);
            wt.push(wu * 2.0 * rho_max * u * rho);
        }
    }
    let tile = |x: &[f64]| x.iter().cycle().take(8192).copied().collect::<Vec<f64>>();
    (tile(&p), tile(&v), tile(&wt))
}

/// The integrand alone over prepared nodes: the work `benches/numpy_peer.py` times (run the
/// two back to back: `python3 benches/numpy_peer.py; cargo bench --bench traction_simd integrand`).
fn bench_integrand(c: &mut Criterion) {
    let lub = Lubricant::table3();
    let film = ContactState::example().film;
    let (p, v, w) = numpy_peer_nodes();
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
