//! The traction quadrature across the spin pole's radius, on four contact states (Table 3
//! at 2 GPa; 1.2 GPa with fast spin; 2.6 GPa with a thin film and slow spin; 0.8 GPa with a
//! thick film and fast spin), six pole angles each: the worst error of the default rule
//! (64 × 24) against the converged reference, relative to the traction capacity, and which
//! states took the band rule (docs/model.md, "Traction integrals").
//! `cargo run --release --example weak_band [-- scalar]`
use tcvt::design::Lubricant;
use tcvt::physics::traction::{
    classify, relative_error, traction, traction_reference, traction_scalar, with_pole_at, ContactState,
    RayFan, Rule, RuleKind,
};

fn main() {
    let scalar = std::env::args().any(|a| a == "scalar");
    let l = Lubricant::table3();
    let rule = Rule::default();
    let base = ContactState::example();
    let bases = [
        base,
        ContactState {
            p0: 1.2e9,
            omega_spin: 200.0,
            ..base
        },
        ContactState {
            p0: 2.6e9,
            omega_spin: 20.0,
            film: 1e-7,
            ..base
        },
        ContactState {
            p0: 0.8e9,
            omega_spin: 400.0,
            film: 5e-7,
            ..base
        },
    ];
    let radii = [
        0.0, 0.3, 0.5, 0.6, 0.7, 0.75, 0.8, 0.84, 0.86, 0.88, 0.9, 0.95, 0.98, 0.99, 0.995, 0.999, 0.9999,
        1.0001, 1.001, 1.01, 1.02, 1.05, 1.1, 1.3, 2.0, 2.9,
    ];
    println!("| \\|P\\| | worst error (4 states x 6 angles) | band rule |");
    println!("|---|---|---|");
    let mut worst_all = 0.0f64;
    for &pr in &radii {
        let (mut worst, mut band) = (0.0f64, 0);
        for b in &bases {
            for k in 0..6 {
                let ang = k as f64 * std::f64::consts::PI / 3.0 + 0.05 + 0.3 * (k % 2) as f64;
                let s = with_pole_at(b, pr, ang);
                let t = if scalar {
                    traction_scalar(&l, &s, &rule)
                } else {
                    traction(&l, &s, &rule)
                };
                worst = worst.max(relative_error(&l, &t, &traction_reference(&l, &s), &s));
                let (kind, up, vp) = classify(&s);
                if kind != RuleKind::Far && RayFan::new(&l, &s, &rule, up, vp, kind == RuleKind::Inside).band
                {
                    band += 1;
                }
            }
        }
        worst_all = worst_all.max(worst);
        println!("| {pr} | {worst:.1e} | {band}/24 |");
    }
    println!("worst over all: {worst_all:.2e}");
}
