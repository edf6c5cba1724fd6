//! The SIMD traction path against the scalar reference: within 1e-12 of the traction
//! capacity on the convergence states and on random contact states in all three pole
//! cases, at every lane width this CPU runs; the vector exp/expm1/ln/sin/cos error bounds
//! over the arguments the integrand sees. Every test first asserts that `traction()`
//! really takes the widest SIMD path the CPU has (so none can pass scalar against scalar).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tcvt::design::Lubricant;
use tcvt::physics::simd_math::on_slices::Func;
use tcvt::physics::traction::{
    classify, relative_error, traction, traction_rate_scalar, traction_scalar, with_pole_at, ContactState,
    Rule, RuleKind, StateRate, Traction,
};
use tcvt::physics::traction_simd::{
    calls_on_this_thread, dispatch_level, elementary_at, traction_at, traction_rate_at, Level, PATH_ENV,
};

/// The level this CPU should get, by our own feature check.
fn expected_level() -> Level {
    #[cfg(target_arch = "x86_64")]
    {
        if is_x86_feature_detected!("avx512f")
            && is_x86_feature_detected!("avx512dq")
            && is_x86_feature_detected!("fma")
        {
            return Level::Avx512;
        }
        if is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
            return Level::Avx2;
        }
    }
    Level::Portable
}

/// Asserts that `traction()` dispatches to the widest SIMD level and that it ran there.
fn assert_simd_path_taken() -> Level {
    let want = expected_level();
    assert_eq!(
        Level::best(),
        want,
        "run-time detection disagrees with the CPU flags"
    );
    assert_eq!(
        dispatch_level(),
        Some(want),
        "traction() does not take the {} path (is {PATH_ENV} set?)",
        want.name()
    );
    let before = calls_on_this_thread(Some(want));
    let scalar_before = calls_on_this_thread(None);
    let s = with_pole_at(&ContactState::example(), 0.4, 1.2);
    let t = traction(&Lubricant::table3(), &s, &Rule::new(8, 4));
    assert!(t.fx.is_finite());
    assert_eq!(
        calls_on_this_thread(Some(want)),
        before + 1,
        "the SIMD path did not run"
    );
    assert_eq!(calls_on_this_thread(None), scalar_before, "the scalar path ran");
    want
}

fn available_levels() -> Vec<Level> {
    Level::ALL.into_iter().filter(|l| l.available()).collect()
}

/// A slip rate that moves every part of the state (the cavity's balances move them all).
fn some_rate(s: &ContactState) -> StateRate {
    StateRate {
        v_slip: 0.7 * s.omega_spin.abs() * s.b,
        v_side: -0.4 * s.omega_spin.abs() * s.a,
        omega_spin: 0.3 * s.omega_spin,
        ln_film: -0.5,
    }
}

/// The error of a rate against the scalar one, relative to the scalar rate's size (forces,
/// and the moment over max(a, b)).
fn rate_error(d: &Traction, r: &Traction, s: &ContactState) -> f64 {
    let lever = s.a.max(s.b);
    let size = (r.fx.abs() + r.fy.abs() + r.mz.abs() / lever).max(f64::MIN_POSITIVE);
    ((d.fx - r.fx).abs() + (d.fy - r.fy).abs() + (d.mz - r.mz).abs() / lever) / size
}

/// Worst SIMD-vs-scalar error over `states` at every available level: the integral relative
/// to capacity, and its slip rate (`traction_rate_at` along [`some_rate`]) relative to the
/// rate's size.
fn worst_agreement(lub: &Lubricant, states: &[ContactState], rule: &Rule) -> (f64, Level, usize) {
    let mut worst = (0.0f64, Level::Portable, 0);
    for level in available_levels() {
        for (i, s) in states.iter().enumerate() {
            let r = traction_scalar(lub, s, rule);
            let t = traction_at(level, lub, s, rule).unwrap();
            let rate = some_rate(s);
            let (tr, dr) = traction_rate_scalar(lub, s, &rate, rule);
            let (tl, dl) = traction_rate_at(level, lub, s, &rate, rule).unwrap();
            assert_eq!(
                (tr, tl),
                (r, t),
                "{level:?} state {i}: the rate paths change the integral"
            );
            let e = relative_error(lub, &t, &r, s).max(rate_error(&dl, &dr, s));
            assert!(e.is_finite(), "{level:?} state {i}: {t:?} vs {r:?}");
            if e > worst.0 {
                worst = (e, level, i);
            }
        }
    }
    worst
}

#[test]
fn simd_matches_scalar_on_the_convergence_states() {
    assert_simd_path_taken();
    let lub = Lubricant::table3();
    let base = ContactState::example();
    let mut states = vec![];
    for &pr in &[0.0, 0.2, 0.4, 0.6, 0.8, 0.9, 0.99, 1.05, 1.3, 2.0, 2.9, 3.5, 10.0] {
        for &ang in &[0.3f64, 1.4, 2.5, -2.0] {
            states.push(with_pole_at(&base, pr, ang));
        }
    }
    // No relative motion, and no spin (the far rule with ω = 0).
    states.push(ContactState {
        omega_spin: 0.0,
        ..base
    });
    states.push(ContactState {
        omega_spin: 0.0,
        v_slip: 0.3,
        v_side: -0.1,
        ..base
    });
    let (e, level, i) = worst_agreement(&lub, &states, &Rule::default());
    assert!(e <= 1e-12, "{level:?} state {i} ({:?}): {e:.3e}", states[i]);
    eprintln!("worst SIMD-vs-scalar {e:.2e} ({level:?}, state {i})");
}

/// A random contact state with the pole in the given case.
fn random_state(rng: &mut ChaCha8Rng, kind: RuleKind) -> ContactState {
    let base = ContactState {
        a: rng.random_range(0.2e-3..2.0e-3),
        b: rng.random_range(0.5e-3..5.0e-3),
        p0: rng.random_range(0.3e9..3.5e9),
        film: 10f64.powf(rng.random_range(-8.0..-5.7)),
        v_slip: 0.0,
        v_side: 0.0,
        omega_spin: rng.random_range(1.0..400.0) * if rng.random_bool(0.5) { 1.0 } else { -1.0 },
    };
    let radius = match kind {
        RuleKind::Inside => rng.random_range(0.0..0.9999),
        RuleKind::Outside => rng.random_range(1.0..2.999),
        _ => 10f64.powf(rng.random_range(0.48..3.0)),
    };
    with_pole_at(
        &base,
        radius,
        rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
    )
}

#[test]
fn simd_matches_scalar_on_random_states_in_all_three_cases() {
    assert_simd_path_taken();
    let lub = Lubricant::table3();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    // Coarse rules (odd ray counts leave a part-filled last chunk) keep it fast in debug;
    // the default rule on a slice of them.
    let rules = [Rule::new(20, 10), Rule::new(13, 7)];
    for kind in [RuleKind::Inside, RuleKind::Outside, RuleKind::Far] {
        let states: Vec<ContactState> = (0..700).map(|_| random_state(&mut rng, kind)).collect();
        assert!(states.iter().all(|s| classify(s).0 == kind));
        let mut worst = 0.0f64;
        for (k, rule) in rules.iter().enumerate() {
            let part: Vec<_> = states.iter().skip(k).step_by(2).copied().collect();
            let (e, level, i) = worst_agreement(&lub, &part, rule);
            worst = worst.max(e);
            assert!(
                e <= 1e-12,
                "{kind:?} {level:?} {}x{} state {:?}: {e:.3e}",
                rule.n_angle,
                rule.n_radial,
                part[i]
            );
        }
        let some: Vec<_> = states.iter().step_by(35).copied().collect();
        let (e, level, i) = worst_agreement(&lub, &some, &Rule::default());
        assert!(
            e <= 1e-12,
            "{kind:?} {level:?} default rule state {:?}: {e:.3e}",
            some[i]
        );
        eprintln!("{kind:?}: worst SIMD-vs-scalar {:.2e}", worst.max(e));
    }
}

/// Distance in units in the last place of `r`.
fn ulps(x: f64, r: f64) -> f64 {
    if x == r {
        return 0.0;
    }
    let a = r.abs();
    let ulp = f64::from_bits(a.to_bits() + 1) - a;
    (x - r).abs() / ulp
}

/// Error measures: ulps of the reference, absolute, absolute over max(1, |reference|).
fn abs_err(y: f64, r: f64) -> f64 {
    (y - r).abs()
}
fn scaled_err(y: f64, r: f64) -> f64 {
    (y - r).abs() / r.abs().max(1.0)
}

/// Max error (by `measure`) of `f` at every available level.
fn max_err(f: Func, xs: &[f64], reference: impl Fn(f64) -> f64, measure: fn(f64, f64) -> f64) -> f64 {
    let mut out = vec![0.0; xs.len()];
    let mut worst = 0.0f64;
    for level in available_levels() {
        assert!(elementary_at(level, f, xs, &mut out));
        for (&x, &y) in xs.iter().zip(&out) {
            let r = reference(x);
            let e = measure(y, r);
            assert!(e.is_finite(), "{f:?} {level:?} at {x:e}: {y:e} vs {r:e}");
            worst = worst.max(e);
        }
    }
    worst
}

fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo + (hi - lo) * (i as f64 + 0.5) / n as f64)
        .collect()
}

fn logspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    linspace(lo.log10(), hi.log10(), n)
        .into_iter()
        .map(|e| 10f64.powf(e))
        .collect()
}

/// The argument ranges (docs/model.md, traction section): ln of 1 + p/cp ∈ [1, 30] and of
/// the transition's τ_L H/|V| and the pole zone's ratios (1e-30..1e30); exp of z1 ln(1 + p/cp),
/// of ln η (≤ 60) and of the edge map's ±asinh(1e9) ≈ ±22, all within ±60; expm1 of −x,
/// x = η|V|/(τ_L H) from 1e-300 to 60 (saturated beyond); sin/cos of ray angles within ±4π.
#[test]
fn elementary_functions_within_their_bounds_over_the_integrands_arguments() {
    assert_simd_path_taken();
    let n = 40_000;
    let mut x = linspace(-60.0, 60.0, n);
    x.extend(linspace(-708.0, 709.0, n / 4));
    let e_exp = max_err(Func::Exp, &x, f64::exp, ulps);
    // exp2 of z1 log₂e ln(1 + p/cp) ∈ [0, 5], of log₂ η ∈ [−20, 90] and of −x log₂e, x up to
    // its clamp at 1000: its whole domain ±1020 sampled too.
    let mut x = linspace(-100.0, 100.0, n);
    x.extend(linspace(-1020.0, 1020.0, n / 4));
    let e_exp2 = max_err(Func::Exp2, &x, f64::exp2, ulps);
    // The edge map's pair at a = ±asinh(1e9) log₂e ≈ ±31 at most.
    let x = linspace(-32.0, 32.0, n);
    let e_pair = max_err(Func::Exp2PairUp, &x, f64::exp2, ulps).max(max_err(
        Func::Exp2PairDown,
        &x,
        |a| (-a).exp2(),
        ulps,
    ));
    // exp2m1 of −x log₂e: from −1000 (the clamp) to −1e-300, and positive arguments too.
    let mut x: Vec<f64> = logspace(1e-300, 1000.0, n).into_iter().map(|v| -v).collect();
    x.extend(logspace(1e-300, 1000.0, n / 4));
    // The reference: expm1(a ln2) where the rounding of a ln2 is below an ulp, 2ᵃ − 1 beyond.
    let reference = |a: f64| {
        if a.abs() < 1.0 {
            (a * std::f64::consts::LN_2).exp_m1()
        } else {
            a.exp2() - 1.0
        }
    };
    let e_exp2m1 = max_err(Func::Exp2m1, &x, reference, ulps);
    let mut x: Vec<f64> = logspace(1e-300, 60.0, n).into_iter().map(|v| -v).collect();
    x.extend(logspace(1e-300, 700.0, n / 4));
    let e_expm1 = max_err(Func::Expm1, &x, f64::exp_m1, ulps);
    let mut x = linspace(0.5, 64.0, n);
    x.extend(logspace(1e-300, 1e300, n));
    let e_ln = max_err(Func::Ln, &x, f64::ln, ulps);
    let mut x = linspace(-4.0 * std::f64::consts::PI, 4.0 * std::f64::consts::PI, n);
    x.extend(linspace(0.0, std::f64::consts::FRAC_PI_2, n / 4));
    // Relative ulps away from the zeros; absolute error everywhere.
    let away: Vec<f64> = x
        .iter()
        .copied()
        .filter(|v| v.sin().abs() > 1e-3 && v.cos().abs() > 1e-3)
        .collect();
    let e_sin = max_err(Func::Sin, &away, f64::sin, ulps);
    let e_cos = max_err(Func::Cos, &away, f64::cos, ulps);
    let a_sin = max_err(Func::Sin, &x, f64::sin, abs_err);
    let a_cos = max_err(Func::Cos, &x, f64::cos, abs_err);
    // asinh(u*/w), asinh((1 − u*)/w) of the edge map, w ≥ 1e-9: error / max(1, asinh x).
    let mut x = logspace(1e-12, 1e9, n / 4);
    x.push(0.0);
    let a_asinh = max_err(Func::Asinh, &x, f64::asinh, scaled_err);
    eprintln!(
        "max ulps vs libm: exp {e_exp}, exp2 {e_exp2}, exp2_pair {e_pair}, exp2m1 {e_exp2m1}, expm1 {e_expm1}, ln {e_ln}, sin {e_sin}, cos {e_cos}; \
         abs: sin {a_sin:.1e}, cos {a_cos:.1e}, asinh/max(1, asinh) {a_asinh:.1e}"
    );
    assert!(e_exp <= 2.0, "exp: {e_exp} ulps");
    assert!(e_exp2 <= 2.0, "exp2: {e_exp2} ulps");
    assert!(e_exp2m1 <= 2.0, "exp2m1: {e_exp2m1} ulps");
    assert!(e_pair <= 2.0, "exp2_pair: {e_pair} ulps");
    assert!(e_expm1 <= 2.0, "expm1: {e_expm1} ulps");
    assert!(e_ln <= 2.0, "ln: {e_ln} ulps");
    assert!(e_sin <= 2.0 && e_cos <= 2.0, "sin {e_sin}, cos {e_cos} ulps");
    assert!(
        a_sin <= 2.3e-16 && a_cos <= 2.3e-16,
        "sin {a_sin:e}, cos {a_cos:e} absolute"
    );
    assert!(a_asinh <= 4.5e-16, "asinh: {a_asinh:e} of max(1, asinh x)");
}

/// The SIMD path's node count (`tcvt bench`'s nodes evaluated/s): the far rule evaluates
/// n_angle × n_radial nodes, the outside rule two half-chords of radial nodes per ray.
#[test]
fn node_count_follows_the_rule() {
    assert_simd_path_taken();
    let lub = Lubricant::table3();
    let rule = Rule::new(64, 24);
    let count = |s: &ContactState| {
        let before = tcvt::physics::traction_simd::nodes_on_this_thread();
        traction(&lub, s, &rule);
        tcvt::physics::traction_simd::nodes_on_this_thread() - before
    };
    let base = ContactState::example();
    assert_eq!(count(&with_pole_at(&base, 10.0, 0.3)), 64 * 24);
    let outside = with_pole_at(&base, 2.0, 0.3);
    assert_eq!(classify(&outside).0, RuleKind::Outside);
    assert_eq!(count(&outside), 2 * 64 * 24);
}

/// The bare integrand of `tcvt bench`'s `cpu1_integrand_per_s` (numpy_peer.py's work) at
/// every level against the scalar shear law on the same nodes, and the tail of a slice
/// that is not a whole number of lanes.
#[test]
fn integrand_sum_matches_the_scalar_shear_law() {
    assert_simd_path_taken();
    let lub = Lubricant::table3();
    let film = ContactState::example().film;
    let (p, v, w) = tcvt::physics::traction_simd::peer_nodes();
    for n in [p.len(), 8_191, 5] {
        let want: f64 = (0..n)
            .map(|i| w[i] * tcvt::physics::lubricant::shear_stress(&lub, p[i], v[i], film))
            .sum();
        for level in available_levels() {
            let got =
                tcvt::physics::traction_simd::integrand_sum_at(level, &lub, film, &p[..n], &v[..n], &w[..n])
                    .unwrap();
            let e = ((got - want) / want).abs();
            assert!(e <= 1e-13, "{level:?}, {n} nodes: {got} vs {want} ({e:.2e})");
        }
    }
}

/// A fluid with a tiny pressure-viscosity constant (cp = 1.1 MPa, as a fuzzed sweep asked
/// for) takes log₂ η far past exp2's domain at Hertz pressures: the SIMD path clamps it
/// (η = 2¹⁰²⁰ limits the film as any larger η would) and stays finite and equal to the
/// scalar path, the slip rate included.
#[test]
fn a_tiny_cp_stays_finite_and_matches_the_scalar_path() {
    assert_simd_path_taken();
    let lub = Lubricant {
        cp: 1.1e6,
        ..Lubricant::table3()
    };
    let base = ContactState::example();
    let states: Vec<ContactState> = [(0.4, 1.2), (0.95, -0.7), (1.3, 2.1), (5.0, 0.4)]
        .iter()
        .map(|&(r, a)| with_pole_at(&base, r, a))
        .collect();
    let (e, level, i) = worst_agreement(&lub, &states, &Rule::new(20, 10));
    assert!(e <= 1e-12, "{level:?} state {i}: {e:.3e}");
}
