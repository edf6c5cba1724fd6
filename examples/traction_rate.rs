//! Traction nodes per second on one thread, scalar against every SIMD level this CPU runs,
//! per pole case, measured in one run (wall clock and the thread's CPU time, so a loaded
//! machine still gives a fair ratio):
//!
//!     cargo run --release --example traction_rate [seconds per figure, default 1]

use tcvt::design::Lubricant;
use tcvt::physics::traction::{traction_scalar, with_pole_at, ContactState, Rule};
use tcvt::physics::traction_simd::{traction_at, Level};

fn thread_cpu_s() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid timespec out-pointer.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

fn rate(seconds: f64, nodes: usize, mut f: impl FnMut()) -> (f64, f64) {
    f();
    let (w0, c0) = (std::time::Instant::now(), thread_cpu_s());
    let mut n = 0usize;
    while w0.elapsed().as_secs_f64() < seconds {
        f();
        n += nodes;
    }
    (
        n as f64 / w0.elapsed().as_secs_f64(),
        n as f64 / (thread_cpu_s() - c0),
    )
}

fn main() {
    let seconds: f64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1.0);
    let lub = Lubricant::table3();
    let rule = Rule::default();
    let base = ContactState::example();
    let cases = [
        ("inside 0.4", vec![with_pole_at(&base, 0.4, 1.2)]),
        ("inside 0.9", vec![with_pole_at(&base, 0.9, -0.7)]),
        ("outside 1.3", vec![with_pole_at(&base, 1.3, 2.1)]),
        ("far 5", vec![with_pole_at(&base, 5.0, 0.4)]),
    ];
    println!("M nodes/s, one thread: wall (thread CPU time)");
    for (name, states) in &cases {
        let nodes = rule.nodes() * states.len();
        let (w, c) = rate(seconds, nodes, || {
            for s in states {
                std::hint::black_box(traction_scalar(&lub, std::hint::black_box(s), &rule));
            }
        });
        print!("{name:12} scalar {:6.1} ({:6.1})", w / 1e6, c / 1e6);
        for level in Level::ALL.into_iter().filter(|l| l.available()) {
            let (w2, c2) = rate(seconds, nodes, || {
                for s in states {
                    std::hint::black_box(traction_at(level, &lub, std::hint::black_box(s), &rule));
                }
            });
            print!(
                "  {} {:6.1} ({:6.1}) x{:.1}",
                level.name(),
                w2 / 1e6,
                c2 / 1e6,
                c2 / c
            );
        }
        println!();
    }
}
