//! Print the traction-integral error of rule sizes against the converged reference.
use tcvt::design::Lubricant;
use tcvt::physics::traction::{traction, traction_reference, traction_tensor_rule, ContactState, Rule};

fn err(
    t: &tcvt::physics::traction::Traction,
    r: &tcvt::physics::traction::Traction,
    s: &ContactState,
) -> f64 {
    let l = Lubricant::table3();
    let fscale = tcvt::physics::traction::traction_capacity(&l, s);
    let ef = ((t.fx - r.fx).powi(2) + (t.fy - r.fy).powi(2)).sqrt() / fscale;
    let em = (t.mz - r.mz).abs() / (fscale * s.b.max(s.a));
    ef.max(em)
}

fn main() {
    let l = Lubricant::table3();
    let base = ContactState {
        a: 0.9e-3,
        b: 2.8e-3,
        p0: 2.0e9,
        film: 3.5e-7,
        v_slip: 0.0,
        v_side: 0.0,
        omega_spin: 65.0,
    };
    let mut cases = vec![];
    for &pr in &[0.0, 0.4, 0.9, 0.99, 1.01, 1.1, 2.0, 2.9, 3.1, 10.0] {
        for &ang in &[0.3f64, 1.4] {
            let (up, vp) = (pr * ang.cos(), pr * ang.sin());
            let w = base.omega_spin;
            cases.push(ContactState {
                v_slip: vp * w * base.b,
                v_side: -up * w * base.a,
                ..base
            });
        }
    }
    let rules = [
        (16, 8),
        (32, 12),
        (48, 16),
        (64, 16),
        (64, 24),
        (96, 24),
        (128, 32),
    ];
    print!("{:>6} {:>5}", "|P|", "ang");
    for r in rules {
        print!(" {:>9}", format!("{}x{}", r.0, r.1));
    }
    println!(" {:>9}", "tens16x32");
    for s in &cases {
        let rf = traction_reference(&l, s);
        let pr = ((s.v_side / s.a).powi(2) + (s.v_slip / s.b).powi(2)).sqrt() / s.omega_spin;
        print!("{:>6.2} {:>5.2}", pr, (s.v_slip / s.b).atan2(-s.v_side / s.a));
        for r in rules {
            let t = traction(&l, s, &Rule::new(r.0, r.1));
            print!(" {:>9.2e}", err(&t, &rf, s));
        }
        let t = traction_tensor_rule(&l, s, 16, 32);
        println!(" {:>9.2e}", err(&t, &rf, s));
    }
}
