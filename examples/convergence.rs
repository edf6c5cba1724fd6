//! The README's traction-convergence table: error of rule sizes against the converged
//! reference, relative to the traction capacity, for poles across the ellipse.
use tcvt::design::Lubricant;
use tcvt::physics::traction::{
    relative_error, traction, traction_reference, traction_tensor_rule, with_pole_at, ContactState, Rule,
};

fn main() {
    let l = Lubricant::table3();
    let base = ContactState::example();
    let rules = [(16, 8), (32, 12), (48, 16), (64, 24), (96, 24), (128, 32)];
    print!("| pole \\|P\\| | angle |");
    for r in rules {
        print!(" {}×{} |", r.0, r.1);
    }
    println!(" tensor 16×32 |");
    println!("|{}", "---|".repeat(rules.len() + 3));
    for &pr in &[0.0, 0.4, 0.8, 0.9, 0.99, 1.01, 1.1, 2.0, 2.9, 3.1, 10.0] {
        for &ang in &[0.3f64, 1.4] {
            let s = with_pole_at(&base, pr, ang);
            let rf = traction_reference(&l, &s);
            print!("| {pr:.2} | {ang:.1} |");
            for r in rules {
                print!(
                    " {:.1e} |",
                    relative_error(&l, &traction(&l, &s, &Rule::new(r.0, r.1)), &rf, &s)
                );
            }
            println!(
                " {:.1e} |",
                relative_error(&l, &traction_tensor_rule(&l, &s, 16, 32), &rf, &s)
            );
        }
    }
}
