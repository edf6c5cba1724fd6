use std::time::Instant;
use tcvt::design::{Design, Lubricant};
use tcvt::physics::traction::{traction, with_pole_at, ContactState, Rule};
use tcvt::physics::{solve, OperatingPoint, SolverConfig};
fn main() {
    let l = Lubricant::table3();
    let s = with_pole_at(&ContactState::example(), 0.4, 1.2);
    let rule = Rule::default();
    let n = 2000;
    let t0 = Instant::now();
    let mut acc = 0.0;
    for i in 0..n {
        let mut st = s;
        st.v_slip *= 1.0 + i as f64 * 1e-6;
        acc += traction(&l, &st, &rule).fx;
    }
    let dt = t0.elapsed().as_secs_f64() / n as f64;
    println!(
        "integral {:.1} us, {:.1} ns/node ({acc:.3})",
        dt * 1e6,
        dt * 1e9 / rule.nodes() as f64
    );
    let d = Design::default();
    let cfg = SolverConfig::default();
    let t0 = Instant::now();
    let m = 200;
    let mut ev = 0;
    for i in 0..m {
        let r = solve(
            &d,
            &OperatingPoint {
                theta: 0.3 * (i as f64 / m as f64 - 0.5),
                input_speed: 300.0,
                input_torque: 20.0 + i as f64,
                ..Default::default()
            },
            &cfg,
        );
        ev += r.evaluations;
    }
    let dt = t0.elapsed().as_secs_f64() / m as f64;
    println!("solve {:.2} ms, {:.1} evals", dt * 1e3, ev as f64 / m as f64);
}
