//! Eq. 17's integrals: the default rule against a converged reference, with the spin pole
//! inside, near and outside the ellipse, and far away; a plain tensor rule fails the same bar.

use tcvt::design::Lubricant;
use tcvt::physics::traction::{
    classify, relative_error, traction, traction_capacity, traction_reference, traction_tensor_rule,
    with_pole_at, ContactState, Rule, RuleKind, Traction,
};

/// Error relative to the traction capacity ∫τ_L dA (forces) and capacity·max(a, b) (moment).
fn rel_err(t: &Traction, r: &Traction, s: &ContactState) -> f64 {
    relative_error(&Lubricant::table3(), t, r, s)
}

/// Contact states of Table 3 at 2 GPa with the pole at |P| and angle `ang` in the
/// unit-disk coordinates.
fn states(radii: &[f64]) -> Vec<ContactState> {
    let base = ContactState::example();
    let mut out = vec![];
    for &pr in radii {
        for &ang in &[0.3f64, 1.4, 2.5, -2.0] {
            out.push(with_pole_at(&base, pr, ang));
        }
    }
    out
}

#[test]
fn default_rule_within_1e5_of_converged_reference() {
    let l = Lubricant::table3();
    let rule = Rule::default();
    let mut kinds = std::collections::HashSet::new();
    let mut worst = (0.0f64, 0.0f64);
    for s in states(&[0.0, 0.2, 0.4, 0.6, 0.8, 1.05, 1.3, 2.0, 2.9, 3.5, 10.0]) {
        kinds.insert(format!("{:?}", classify(&s).0));
        let e = rel_err(&traction(&l, &s, &rule), &traction_reference(&l, &s), &s);
        let pr = ((s.v_side / s.a).powi(2) + (s.v_slip / s.b).powi(2)).sqrt() / s.omega_spin;
        if e > worst.0 {
            worst = (e, pr);
        }
        assert!(e <= 1e-5, "|P| = {pr:.3}: relative error {e:.3e}");
    }
    assert_eq!(
        kinds.len(),
        3,
        "inside, outside and far rules all exercised: {kinds:?}"
    );
    eprintln!("worst relative error {:.3e} at |P| = {:.3}", worst.0, worst.1);
}

#[test]
fn plain_tensor_rule_fails_the_same_bar() {
    let l = Lubricant::table3();
    let mut worst = 0.0f64;
    for s in states(&[0.2, 0.4, 0.6]) {
        assert_eq!(classify(&s).0, RuleKind::Inside);
        let e = rel_err(
            &traction_tensor_rule(&l, &s, 16, 32),
            &traction_reference(&l, &s),
            &s,
        );
        worst = worst.max(e);
    }
    assert!(
        worst > 1e-4,
        "a 16x32 tensor rule should miss 1e-5 by far, got {worst:e}"
    );
}

#[test]
fn reference_is_converged() {
    // The reference rule agrees with a rule twice as fine in each direction.
    let l = Lubricant::table3();
    for s in states(&[0.4, 1.3, 5.0]) {
        let r = traction_reference(&l, &s);
        let finer = traction(&l, &s, &Rule::new(2048, 512));
        assert!(rel_err(&r, &finer, &s) < 1e-8);
    }
}

#[test]
fn symmetric_spin_gives_no_net_force() {
    // Pole at the centre: pure spin, the forces cancel and only the spin moment remains.
    let l = Lubricant::table3();
    let s = states(&[0.0])[0];
    let t = traction(&l, &s, &Rule::default());
    let cap = traction_capacity(&l, &s);
    assert!(t.fx.abs() < 1e-9 * cap && t.fy.abs() < 1e-9 * cap);
    assert!(t.mz > 0.0, "spin moment follows ω_spin > 0");
}
