//! Eq. 17's integrals: the default rule against a converged reference, with the spin pole
//! inside, near and outside the ellipse, and far away; a plain tensor rule fails the same bar.

use tcvt::design::Lubricant;
use tcvt::physics::traction::{
    classify, relative_error, traction, traction_capacity, traction_rate, traction_reference,
    traction_tensor_rule, with_pole_at, ContactState, Rule, RuleKind, StateRate, Traction,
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

/// The weak band (issue 9): with the spin pole just inside or just outside the edge, the
/// rays that graze the film's limiting-shear core made the default fan miss the capacity by
/// up to 2e-3. The band rule (`RayFan`) takes those states; over |P| ∈ [0.8, 1.05], on two
/// contact states, it holds the 1e-5 the rest of the disk meets, against a reference that is
/// itself checked against the rule without the band rule at high node counts (an
/// independent family there, converged geometrically).
#[test]
fn weak_band_within_1e5_of_an_independent_reference() {
    let l = Lubricant::table3();
    let rule = Rule::default();
    let base = ContactState::example();
    let fast = ContactState {
        p0: 1.2e9,
        omega_spin: 200.0,
        ..base
    };
    let radii = [
        0.8, 0.85, 0.9, 0.95, 0.98, 0.99, 0.995, 0.999, 0.9999, 1.0, 1.0001, 1.001, 1.01, 1.02, 1.05,
    ];
    let (mut worst, mut worst_ref, mut band, mut n) = (0.0f64, 0.0f64, 0, 0);
    for b in [base, fast] {
        for &pr in &radii {
            for &ang in &[0.3f64, 1.62, 2.5, -2.0] {
                let s = with_pole_at(&b, pr, ang);
                let (kind, up, vp) = classify(&s);
                let fan =
                    tcvt::physics::traction::RayFan::new(&l, &s, &rule, up, vp, kind == RuleKind::Inside);
                band += fan.band as usize;
                n += 1;
                let rf = traction_reference(&l, &s);
                let e = rel_err(&traction(&l, &s, &rule), &rf, &s);
                assert!(e <= 1e-5, "|P| = {pr}, angle {ang}: relative error {e:.3e}");
                worst = worst.max(e);
                if [0.8, 0.9, 0.99, 0.999, 1.0, 1.01, 1.05].contains(&pr) {
                    // The old family at 1024 × 256 per state is converged to far below 1e-5.
                    let indep = traction(&l, &s, &Rule::without_band(1024, 256));
                    let er = rel_err(&rf, &indep, &s);
                    assert!(er <= 1e-8, "|P| = {pr}, angle {ang}: references {er:.3e} apart");
                    worst_ref = worst_ref.max(er);
                }
            }
        }
    }
    assert!(band * 2 > n, "the band rule took {band} of {n} states");
    // The default fan alone misses the bar in the band (what the band rule is for).
    let s = with_pole_at(&base, 0.99, 1.62);
    let old = rel_err(
        &traction(&l, &s, &Rule::without_band(64, 24)),
        &traction_reference(&l, &s),
        &s,
    );
    assert!(old > 1e-4, "default fan at |P| = 0.99: {old:.3e}");
    eprintln!("weak band: worst {worst:.2e}, references within {worst_ref:.2e}, band rule on {band}/{n}");
}

/// The state `t` along `rate` from `s` (the film follows exp(t·d ln H)).
fn along(s: &ContactState, r: &StateRate, t: f64) -> ContactState {
    ContactState {
        v_slip: s.v_slip + t * r.v_slip,
        v_side: s.v_side + t * r.v_side,
        omega_spin: s.omega_spin + t * r.omega_spin,
        film: s.film * (t * r.ln_film).exp(),
        ..*s
    }
}

/// The slip rate of Eq. 17 (the Newton search's slope) against central differences of the
/// integral itself, in every rule (pole inside, at the edge, outside, far) and along each
/// part of a state's rate alone (so that a wrong term cannot hide behind another): within
/// 2e-3 of the rate's own size. The rule's nodes move with the state and the rate leaves
/// that motion out; measured up to 6e-4 (2026-12-21), mostly ~1e-5.
#[test]
fn slip_rate_matches_finite_differences_of_the_integral() {
    let lub = Lubricant::table3();
    let rule = Rule::default();
    let rates = [
        StateRate {
            v_slip: 0.1,
            ..Default::default()
        },
        StateRate {
            v_side: 0.1,
            ..Default::default()
        },
        StateRate {
            omega_spin: 30.0,
            ..Default::default()
        },
        StateRate {
            ln_film: 1.0,
            ..Default::default()
        },
        StateRate {
            v_slip: 0.05,
            v_side: -0.02,
            omega_spin: 10.0,
            ln_film: 0.3,
        },
    ];
    let mut worst = (0.0f64, String::new());
    let mut kinds = std::collections::HashSet::new();
    for s in states(&[0.0, 0.5, 0.9, 0.99, 1.02, 1.5, 2.5, 20.0]) {
        kinds.insert(format!("{:?}", classify(&s).0));
        for r in &rates {
            let (t, d) = traction_rate(&lub, &s, r, &rule);
            assert_eq!(
                t,
                traction(&lub, &s, &rule),
                "the rate path's traction is the plain one"
            );
            let h = 1e-4;
            let (p, m) = (
                traction(&lub, &along(&s, r, h), &rule),
                traction(&lub, &along(&s, r, -h), &rule),
            );
            let fd = Traction {
                fx: (p.fx - m.fx) / (2.0 * h),
                fy: (p.fy - m.fy) / (2.0 * h),
                mz: (p.mz - m.mz) / (2.0 * h),
            };
            let lever = s.a.max(s.b);
            let size = fd.fx.abs() + fd.fy.abs() + fd.mz.abs() / lever;
            let e = ((d.fx - fd.fx).abs() + (d.fy - fd.fy).abs() + (d.mz - fd.mz).abs() / lever) / size;
            assert!(
                size > 1e-6 * traction_capacity(&lub, &s),
                "a rate with no effect tests nothing"
            );
            if e > worst.0 {
                worst = (e, format!("{s:?} along {r:?}: {d:?} vs {fd:?}"));
            }
        }
    }
    assert_eq!(kinds.len(), 3, "inside, outside and far rules: {kinds:?}");
    eprintln!("worst slip-rate error against finite differences {:.2e}", worst.0);
    assert!(worst.0 <= 2e-3, "{:.2e}: {}", worst.0, worst.1);
}

/// Elongated contacts (max(a, b)/min(a, b) ≥ 4: 28 % of the admissible design space's contacts,
/// `examples/elongation_scan.rs`) need more rays than the default 64: there the default rule
/// misses 1e-5 of the capacity, and the angularly refined rule (`Rule::with_elongation_refinement`,
/// 2× from 4, 4× from 8; the default since 2026-12-21, on both backends) meets it. Poles near and in the weak
/// band, against the other rule family at 1024 × 256.
#[test]
fn elongated_contacts_need_the_angular_refinement() {
    let lub = Lubricant::table3();
    let rule = Rule::new(64, 24);
    let refined = Rule::default();
    assert!(refined.finer.is_some(), "the default rule is refined");
    let reference = Rule::without_band(1024, 256);
    let (mut worst_default, mut worst_refined) = (0.0f64, (0.0f64, String::new()));
    for &elongation in &[5.0, 7.0, 10.0, 15.0] {
        let base = ContactState {
            b: 0.8e-3 * elongation,
            a: 0.8e-3,
            p0: 1.2e9,
            film: 6e-7,
            ..ContactState::example()
        };
        for &(pr, ang) in &[(0.6, 0.5), (0.85, 2.0), (0.95, -1.0), (1.02, 1.0)] {
            let s = with_pole_at(&base, pr, ang);
            assert_ne!(classify(&s).0, RuleKind::Far);
            let r = traction(&lub, &s, &reference);
            worst_default = worst_default.max(rel_err(&traction(&lub, &s, &rule), &r, &s));
            let e = rel_err(&traction(&lub, &s, &refined), &r, &s);
            if e > worst_refined.0 {
                worst_refined = (e, format!("elongation {elongation}, |P| {pr}, angle {ang}"));
            }
        }
    }
    eprintln!(
        "elongated contacts: default rule {worst_default:.2e}, refined {:.2e}",
        worst_refined.0
    );
    assert!(
        worst_default > 1e-5,
        "the default rule meets 1e-5 here after all ({worst_default:.2e})"
    );
    assert!(
        worst_refined.0 <= 1e-5,
        "{:.2e} at {}",
        worst_refined.0,
        worst_refined.1
    );
    // Below the first threshold the refinement is the rule itself.
    let round = with_pole_at(&ContactState::example(), 0.9, 1.0);
    assert_eq!(traction(&lub, &round, &refined), traction(&lub, &round, &rule));
}
