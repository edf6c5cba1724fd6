//! Eq. 17's traction integral over f64 SIMD lanes: the same product rules as
//! [`super::traction::traction_scalar`] (same nodes, weights and per-ray sums), with one
//! *ray* per lane.
//!
//! Each rule is a loop over rays (angle nodes) around a loop over radial nodes, and each ray
//! carries its own set-up (direction, chord, the edge map's Newtonian transition, the pole
//! zone), itself transcendental-heavy. So lanes hold consecutive rays (8 with AVX-512,
//! 4 with AVX2 or the portable lanes): the per-ray set-up is evaluated once per lane, and the
//! radial loop runs with the Gauss-Legendre node t broadcast to all lanes. A ray's radial
//! sum is accumulated node by node in the scalar path's order; only the final sum over rays
//! is regrouped (per lane, then across lanes), so results agree with the scalar path to
//! rounding. Rays past the end of the rule (the last chunk) copy the last ray with weight 0.
//!
//! The integrand τ = τ_L (1 − exp(−x)), x = η|V|/(τ_L H), is evaluated as
//! x = exp(ln η∞ + (1 + p/cp)^z1 ln(η0/η∞)) · |V|/(H τ_L) and τ = −τ_L expm1(−x): two exp,
//! one ln and one expm1 per node (the scalar path's `ln_x > 4` shortcut is not needed:
//! for x > e⁴, 1 − e⁻ˣ rounds to 1 anyway). The vector exp/expm1/ln/sin_cos are in
//! [`super::simd_math`] with their measured error bounds.
//!
//! Dispatch: [`dispatch_level`] picks AVX-512 (F + DQ + FMA), else AVX2 + FMA, else the
//! portable lanes, detected at run time; `TCVT_TRACTION=scalar|avx512|avx2|portable`
//! overrides it (read once per process). [`calls_on_this_thread`] counts which path ran,
//! so tests can assert that the SIMD path was taken.

use super::lubricant::{limiting_shear_stress, ln_viscosity};
use super::simd_math::{self as m, Lanes, Portable};
use super::traction::{
    classify, pole_zone_radius, traction_rate_scalar, traction_scalar, ContactState, RayFan, Rule, RuleKind,
    StateRate, Traction, POLE_ZONE_MIN, WIDTH_FACTOR,
};
use crate::design::Lubricant;
use std::cell::Cell;
use std::f64::consts::{LOG2_E, PI};
use std::sync::OnceLock;

/// An instruction set the SIMD path can run on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// AVX-512F + DQ + FMA, 8 lanes.
    Avx512,
    /// AVX2 + FMA, 4 lanes.
    Avx2,
    /// Four plain f64 lanes: any target.
    Portable,
}

impl Level {
    pub const ALL: [Level; 3] = [Level::Avx512, Level::Avx2, Level::Portable];

    pub fn name(self) -> &'static str {
        match self {
            Level::Avx512 => "avx512",
            Level::Avx2 => "avx2",
            Level::Portable => "portable",
        }
    }

    pub fn lanes(self) -> usize {
        match self {
            Level::Avx512 => 8,
            Level::Avx2 | Level::Portable => 4,
        }
    }

    /// Whether this CPU can run the level.
    pub fn available(self) -> bool {
        match self {
            Level::Portable => true,
            #[cfg(target_arch = "x86_64")]
            Level::Avx512 => {
                is_x86_feature_detected!("avx512f")
                    && is_x86_feature_detected!("avx512dq")
                    && is_x86_feature_detected!("fma")
            }
            #[cfg(target_arch = "x86_64")]
            Level::Avx2 => is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma"),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The widest level this CPU runs.
    pub fn best() -> Level {
        Level::ALL
            .into_iter()
            .find(|l| l.available())
            .unwrap_or(Level::Portable)
    }
}

/// Environment variable that overrides the traction path (tests, benches).
pub const PATH_ENV: &str = "TCVT_TRACTION";

/// The path [`super::traction::traction`] takes: `None` is the scalar reference.
/// The widest available level unless `TCVT_TRACTION` says otherwise.
pub fn dispatch_level() -> Option<Level> {
    static LEVEL: OnceLock<Option<Level>> = OnceLock::new();
    *LEVEL.get_or_init(|| {
        let v = std::env::var(PATH_ENV).unwrap_or_default();
        match v.as_str() {
            "" | "auto" => Some(Level::best()),
            "scalar" => None,
            name => {
                let l = Level::ALL
                    .into_iter()
                    .find(|l| l.name() == name)
                    .unwrap_or_else(|| {
                        panic!("{PATH_ENV}={name}: allowed values are auto, scalar, avx512, avx2, portable")
                    });
                assert!(
                    l.available(),
                    "{PATH_ENV}={name}: this CPU lacks the instruction set"
                );
                Some(l)
            }
        }
    })
}

thread_local! {
    static CALLS: [Cell<u64>; 4] = const { [const { Cell::new(0) }; 4] };
}

fn slot(path: Option<Level>) -> usize {
    match path {
        None => 0,
        Some(Level::Avx512) => 1,
        Some(Level::Avx2) => 2,
        Some(Level::Portable) => 3,
    }
}

/// How many traction integrals this thread has evaluated on `path` (`None` = scalar).
pub fn calls_on_this_thread(path: Option<Level>) -> u64 {
    CALLS.with(|c| c[slot(path)].get())
}

thread_local! {
    static NODES: Cell<u64> = const { Cell::new(0) };
}

/// Quadrature nodes the SIMD path has evaluated on this thread (every panel of every real ray:
/// a pole-zone panel doubles a ray's radial nodes, the band rule has 1.5× of them, a refined
/// rule 2× or 4× the rays), for the nodes/s actually integrated (`tcvt bench`).
pub fn nodes_on_this_thread() -> u64 {
    NODES.with(|c| c.get())
}

#[inline(always)]
fn count_nodes(n: usize) {
    NODES.with(|c| c.set(c.get() + n as u64));
}

fn count(path: Option<Level>) {
    CALLS.with(|c| {
        let c = &c[slot(path)];
        c.set(c.get() + 1)
    });
}

/// [`super::traction::traction`]: the SIMD path at [`dispatch_level`], or the scalar one.
pub fn traction_dispatch(lub: &Lubricant, s: &ContactState, rule: &Rule) -> Traction {
    match dispatch_level() {
        Some(l) => traction_at(l, lub, s, rule).expect("dispatch level is available"),
        None => {
            count(None);
            traction_scalar(lub, s, rule)
        }
    }
}

/// [`super::traction::traction_rate`]: the SIMD path at [`dispatch_level`], or the scalar one.
pub fn traction_rate_dispatch(
    lub: &Lubricant,
    s: &ContactState,
    rate: &StateRate,
    rule: &Rule,
) -> (Traction, Traction) {
    match dispatch_level() {
        Some(l) => traction_rate_at(l, lub, s, rate, rule).expect("dispatch level is available"),
        None => {
            count(None);
            traction_rate_scalar(lub, s, rate, rule)
        }
    }
}

/// Eq. 17 on the SIMD path at `level`; `None` when this CPU lacks it.
pub fn traction_at(level: Level, lub: &Lubricant, s: &ContactState, rule: &Rule) -> Option<Traction> {
    on_level(level, lub, s, None, rule).map(|(t, _)| t)
}

/// Eq. 17 and its rate along `rate` ([`traction_rate_scalar`]) on the SIMD path at `level`;
/// `None` when this CPU lacks it.
pub fn traction_rate_at(
    level: Level,
    lub: &Lubricant,
    s: &ContactState,
    rate: &StateRate,
    rule: &Rule,
) -> Option<(Traction, Traction)> {
    on_level(level, lub, s, Some(rate), rule)
}

/// The kernel at `level`, with the rate sums only where `rate` is given (zero rates otherwise).
fn on_level(
    level: Level,
    lub: &Lubricant,
    s: &ContactState,
    rate: Option<&StateRate>,
    rule: &Rule,
) -> Option<(Traction, Traction)> {
    if !level.available() {
        return None;
    }
    count(Some(level));
    Some(match level {
        Level::Portable => kernel_for::<Portable>(lub, s, rate, rule),
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `available()` checked the CPU features the entry points enable.
        Level::Avx512 => unsafe { entry_avx512(lub, s, rate, rule) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above.
        Level::Avx2 => unsafe { entry_avx2(lub, s, rate, rule) },
        #[cfg(not(target_arch = "x86_64"))]
        _ => unreachable!("only the portable level is available off x86_64"),
    })
}

#[inline(always)]
fn kernel_for<S: Lanes>(
    lub: &Lubricant,
    s: &ContactState,
    rate: Option<&StateRate>,
    rule: &Rule,
) -> (Traction, Traction) {
    match rate {
        Some(r) => kernel::<S, true>(lub, s, r, rule),
        None => kernel::<S, false>(lub, s, &StateRate::default(), rule),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,fma")]
fn entry_avx512(
    lub: &Lubricant,
    s: &ContactState,
    rate: Option<&StateRate>,
    rule: &Rule,
) -> (Traction, Traction) {
    kernel_for::<m::Avx512>(lub, s, rate, rule)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn entry_avx2(
    lub: &Lubricant,
    s: &ContactState,
    rate: Option<&StateRate>,
    rule: &Rule,
) -> (Traction, Traction) {
    kernel_for::<m::Avx2>(lub, s, rate, rule)
}

/// The elementary functions of [`super::simd_math`] on a slice at `level` (for the error
/// test); `false` when this CPU lacks the level.
pub fn elementary_at(level: Level, f: m::on_slices::Func, x: &[f64], out: &mut [f64]) -> bool {
    assert_eq!(x.len(), out.len());
    if !level.available() {
        return false;
    }
    match level {
        Level::Portable => m::on_slices::apply::<Portable>(f, x, out),
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `available()` checked the CPU features.
        Level::Avx512 => unsafe { elem_avx512(f, x, out) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above.
        Level::Avx2 => unsafe { elem_avx2(f, x, out) },
        #[cfg(not(target_arch = "x86_64"))]
        _ => unreachable!(),
    }
    true
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,fma")]
fn elem_avx512(f: m::on_slices::Func, x: &[f64], out: &mut [f64]) {
    m::on_slices::apply::<m::Avx512>(f, x, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn elem_avx2(f: m::on_slices::Func, x: &[f64], out: &mut [f64]) {
    m::on_slices::apply::<m::Avx2>(f, x, out)
}

/// The nodes `benches/numpy_peer.py` evaluates, as (p, |V|, w): the inside rule's edge panel
/// (64 rays × 24 Gauss-Legendre radial nodes, ρ = ρ_max (1 − u²), no edge grading) for
/// [`ContactState::example`] with the pole at |P| = 0.4, angle 1.2, tiled to its 8,192-node
/// block. For the like-for-like integrand figures (`integrand_cpu1` in
/// `benches/traction_simd.rs`, `cpu1_integrand_per_s` in `tcvt bench`).
pub fn peer_nodes() -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let s = ContactState::example();
    let (pole_r, pole_ang) = (0.4f64, 1.2f64);
    let n_angle = 64;
    let (t, w) = super::traction::gauss_legendre_01(24);
    let (up, vp) = (pole_r * pole_ang.cos(), pole_r * pole_ang.sin());
    let one_m_p2 = 1.0 - (up * up + vp * vp);
    let (mut p, mut v, mut wt) = (vec![], vec![], vec![]);
    for k in 0..n_angle {
        let phi = (k as f64 + 0.5) * 2.0 * PI / n_angle as f64;
        let (sn, cs) = phi.sin_cos();
        let pd = up * cs + vp * sn;
        let sq = (pd * pd + one_m_p2).sqrt();
        let rho_max = sq - pd;
        let sp = (s.b * s.b * sn * sn + s.a * s.a * cs * cs).sqrt();
        for (&u, &wu) in t.iter().zip(&w) {
            let rho = rho_max * (1.0 - u * u);
            let root = (rho_max * (2.0 * sq - rho_max * u * u)).max(0.0).sqrt() * u;
            p.push(s.p0 * root);
            v.push(s.omega_spin * sp * rho);
            wt.push(wu * 2.0 * rho_max * u * rho);
        }
    }
    let tile = |x: &[f64]| x.iter().cycle().take(8192).copied().collect::<Vec<f64>>();
    (tile(&p), tile(&v), tile(&wt))
}

/// [`integrand_sum_at`] at [`dispatch_level`], or the scalar shear law where there is none.
pub fn integrand_sum(lub: &Lubricant, film: f64, p: &[f64], v: &[f64], w: &[f64]) -> f64 {
    match dispatch_level() {
        Some(l) => integrand_sum_at(l, lub, film, p, v, w).expect("dispatch level is available"),
        None => (0..p.len())
            .map(|i| w[i] * super::lubricant::shear_stress(lub, p[i], v[i], film))
            .sum(),
    }
}

/// Σ wᵢ τ(pᵢ, |V|ᵢ) over plain slices at `level`, film thickness `film`: the integrand
/// alone, the same work as `benches/numpy_peer.py` times (the integral's nodes, rays and
/// edge maps left out), for the like-for-like comparison in `benches/traction_simd.rs`.
/// `None` when this CPU lacks the level. The slices must have equal lengths.
pub fn integrand_sum_at(
    level: Level,
    lub: &Lubricant,
    film: f64,
    p: &[f64],
    v: &[f64],
    w: &[f64],
) -> Option<f64> {
    assert!(p.len() == v.len() && v.len() == w.len());
    if !level.available() {
        return None;
    }
    let c = Consts::of(lub, film, 0.0);
    Some(match level {
        Level::Portable => integrand_lanes::<Portable>(&c, p, v, w),
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `available()` checked the CPU features.
        Level::Avx512 => unsafe { integrand_avx512(&c, p, v, w) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above.
        Level::Avx2 => unsafe { integrand_avx2(&c, p, v, w) },
        #[cfg(not(target_arch = "x86_64"))]
        _ => unreachable!(),
    })
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,fma")]
fn integrand_avx512(c: &Consts, p: &[f64], v: &[f64], w: &[f64]) -> f64 {
    integrand_lanes::<m::Avx512>(c, p, v, w)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn integrand_avx2(c: &Consts, p: &[f64], v: &[f64], w: &[f64]) -> f64 {
    integrand_lanes::<m::Avx2>(c, p, v, w)
}

#[inline(always)]
fn integrand_lanes<S: Lanes>(c: &Consts, p: &[f64], v: &[f64], w: &[f64]) -> f64 {
    let n = S::N;
    let mut acc = S::splat(0.0);
    let whole = p.len() / n * n;
    for i in (0..whole).step_by(n) {
        let (tau, _) = shear::<S, false>(c, S::load(&p[i..]), S::load(&v[i..]));
        acc = S::fma(S::load(&w[i..]), tau, acc);
    }
    // The tail in one more vector, its unused lanes weighted 0.
    let mut rest = ([0.0; 8], [1.0; 8], [0.0; 8]);
    for (k, i) in (whole..p.len()).enumerate() {
        (rest.0[k], rest.1[k], rest.2[k]) = (p[i], v[i], w[i]);
    }
    let (tau, _) = shear::<S, false>(c, S::load(&rest.0), S::load(&rest.1));
    S::sum(acc) + S::sum(S::load(&rest.2) * tau)
}

// ---------------------------------------------------------------------------------------
// The kernels, generic over lanes; everything below inlines into the entry points.

/// Per-state constants of the fluid and the film.
struct Consts {
    tau_l0: f64,
    zeta: f64,
    inv_cp: f64,
    cp: f64,
    z1: f64,
    inv_z1: f64,
    ln_eta_inf: f64,
    /// ln(η0/η∞)
    big_l: f64,
    film: f64,
    p0: f64,
    /// The base-2 forms of [`shear`]: z1 log₂e, log₂ η∞, log₂(η0/η∞), log₂e/H.
    z1_log2e: f64,
    log2_eta_inf: f64,
    big_l_log2e: f64,
    inv_h_log2e: f64,
}

impl Consts {
    fn new(l: &Lubricant, s: &ContactState) -> Consts {
        Consts::of(l, s.film, s.p0)
    }

    fn of(l: &Lubricant, film: f64, p0: f64) -> Consts {
        let big_l = (l.eta0 / l.eta_inf).ln();
        Consts {
            tau_l0: l.tau_l0,
            zeta: l.zeta,
            inv_cp: 1.0 / l.cp,
            cp: l.cp,
            z1: l.z1,
            inv_z1: 1.0 / l.z1,
            ln_eta_inf: l.eta_inf.ln(),
            big_l,
            film,
            p0,
            z1_log2e: l.z1 * LOG2_E,
            log2_eta_inf: l.eta_inf.log2(),
            big_l_log2e: big_l * LOG2_E,
            inv_h_log2e: LOG2_E / film,
        }
    }
}

#[inline(always)]
fn clamp<S: Lanes>(x: S::V, lo: f64, hi: f64) -> S::V {
    S::min(S::max(x, S::splat(lo)), S::splat(hi))
}

/// τ(p, |V|) of [`super::lubricant::Rheology::shear_stress`], over lanes, and with `D` its
/// rate g = τ_L x e^(−x) of [`super::lubricant::Rheology::shear_stress_rate`] (0 without).
#[inline(always)]
fn shear<S: Lanes, const D: bool>(c: &Consts, p: S::V, v: S::V) -> (S::V, S::V) {
    let zero = S::splat(0.0);
    let tau_l = S::splat(c.tau_l0) + S::splat(c.zeta) * p;
    let valid = S::and(S::gt(v, zero), S::gt(tau_l, zero));
    // In base 2 (log₂e folded into the constants): (1 + p/cp)^z1, log₂ η, e^(−x) = 2^(−x log₂e).
    let pw = m::exp2::<S>(S::splat(c.z1_log2e) * m::ln::<S>(S::splat(1.0) + p * S::splat(c.inv_cp)));
    // Clamped to exp2's domain: a fluid with a tiny cp (a sweep may ask for one) takes
    // log₂ η past 1020 at the peak pressure, where η = 2¹⁰²⁰ limits the film (x ≫ 1) alike.
    let log2_eta = clamp::<S>(
        S::splat(c.log2_eta_inf) + pw * S::splat(c.big_l_log2e),
        -1020.0,
        1020.0,
    );
    let x2 = m::exp2::<S>(log2_eta) * (v * S::splat(c.inv_h_log2e) * S::recip(tau_l));
    // e^(−x) − 1, relative-accurate in the Newtonian limit; e^(−x) is below 2⁻¹⁰⁰⁰ (τ = τ_L
    // to double precision) past the clamp.
    let em = m::exp2m1::<S>(S::max(-x2, S::splat(-1000.0)));
    let tau = S::select(valid, -tau_l * em, zero);
    if !D {
        return (tau, zero);
    }
    // x e^(−x) is 0 once 1 + em rounds to 0 (x may be inf in lanes that are not valid).
    let e = S::splat(1.0) + em;
    let g = tau_l * (x2 * S::splat(std::f64::consts::LN_2)) * e;
    let g = S::select(S::and(valid, S::gt(e, zero)), g, zero);
    (tau, g)
}

/// [`super::lubricant::newtonian_transition`] over lanes: (found, p*, dq/dp).
#[inline(always)]
fn transition<S: Lanes>(c: &Consts, v: S::V) -> (S::M, S::V, S::V) {
    let (zero, one) = (S::splat(0.0), S::splat(1.0));
    let mut ok = S::gt(v, zero);
    let v = S::select(ok, v, one);
    let mut p = zero;
    for _ in 0..3 {
        let tau_l = S::splat(c.tau_l0) + S::splat(c.zeta) * p;
        let z = (m::ln::<S>(tau_l * S::splat(c.film) / v) - S::splat(c.ln_eta_inf)) / S::splat(c.big_l);
        ok = S::and(ok, S::gt(z, one));
        let z = S::select(ok, z, S::splat(2.0));
        p = S::splat(c.cp) * (m::exp::<S>(m::ln::<S>(z) * S::splat(c.inv_z1)) - one);
    }
    let y = one + p / S::splat(c.cp);
    let pw = m::exp::<S>(m::ln::<S>(y) * S::splat(c.z1 - 1.0));
    let dq = S::splat(c.z1 * c.big_l) * pw / S::splat(c.cp)
        - S::splat(c.zeta) / (S::splat(c.tau_l0) + S::splat(c.zeta) * p);
    (ok, S::select(ok, p, zero), S::max(dq, S::splat(1e-30)))
}

/// [`EdgeMap`] with one map per lane.
struct VMap<S: Lanes> {
    u_star: S::V,
    w: S::V,
    mu: S::V,
    /// μ and η times log₂e, for [`m::exp2_pair`].
    mu2: S::V,
    eta2: S::V,
    active: S::M,
}

impl<S: Lanes> VMap<S> {
    #[inline(always)]
    fn sinh(u_star: S::V, w: S::V, active: S::M) -> VMap<S> {
        let a0 = m::asinh::<S>(u_star / w);
        let a1 = m::asinh::<S>((S::splat(1.0) - u_star) / w);
        let mu = S::splat(0.5) * (a0 + a1);
        VMap {
            u_star,
            w,
            mu,
            mu2: mu * S::splat(LOG2_E),
            eta2: S::splat(0.5 * LOG2_E) * (a0 - a1),
            active,
        }
    }

    /// [`EdgeMap::on`] per lane.
    #[inline(always)]
    fn on(c: &Consts, c_edge: S::V, v_edge: S::V, len: S::V) -> VMap<S> {
        let (ok, p_star, dq_dp) = transition::<S>(c, v_edge);
        let scale = S::splat(c.p0) * c_edge * len;
        let u_star = clamp::<S>(p_star / scale, 0.0, 1.0);
        let w = clamp::<S>(S::splat(WIDTH_FACTOR) / (scale * dq_dp), 1e-9, 1.0);
        VMap::sinh(u_star, w, ok)
    }

    /// [`EdgeMap::map`]: u(t), du/dt.
    #[inline(always)]
    fn map(&self, t: S::V) -> (S::V, S::V) {
        let one = S::splat(1.0);
        let arg = self.mu2 * (S::splat(2.0) * t - one) - self.eta2;
        let (e, inv) = m::exp2_pair::<S>(arg);
        let u = clamp::<S>(self.u_star + S::splat(0.5) * self.w * (e - inv), 0.0, 1.0);
        let du = self.w * self.mu * (e + inv);
        (S::select(self.active, u, t), S::select(self.active, du, one))
    }
}

/// Unit-disk accumulators, one per lane.
struct Acc<S: Lanes> {
    fx: S::V,
    fy: S::V,
    mz: S::V,
}

impl<S: Lanes> Acc<S> {
    #[inline(always)]
    fn zero() -> Acc<S> {
        Acc {
            fx: S::splat(0.0),
            fy: S::splat(0.0),
            mz: S::splat(0.0),
        }
    }

    #[inline(always)]
    fn total(&self) -> Traction {
        Traction {
            fx: S::sum(self.fx),
            fy: S::sum(self.fy),
            mz: S::sum(self.mz),
        }
    }
}

/// The scalar path's `RaySums` per lane (the rate sums t0, g0, g1, g2 only with `D`).
#[derive(Clone, Copy)]
struct Sums<S: Lanes> {
    s0: S::V,
    s1: S::V,
    t0: S::V,
    g0: S::V,
    g1: S::V,
    g2: S::V,
}

impl<S: Lanes> Sums<S> {
    #[inline(always)]
    fn zero() -> Sums<S> {
        let z = S::splat(0.0);
        Sums {
            s0: z,
            s1: z,
            t0: z,
            g0: z,
            g1: z,
            g2: z,
        }
    }

    #[inline(always)]
    fn plus<const D: bool>(self, o: Sums<S>) -> Sums<S> {
        let mut r = Sums {
            s0: self.s0 + o.s0,
            s1: self.s1 + o.s1,
            ..self
        };
        if D {
            r.t0 = self.t0 + o.t0;
            r.g0 = self.g0 + o.g0;
            r.g1 = self.g1 + o.g1;
            r.g2 = self.g2 + o.g2;
        }
        r
    }
}

/// Radial nodes per block of [`blocked`].
const BLOCK: usize = 32;

/// The radial loop in three passes per block of up to [`BLOCK`] nodes: `node(k)` gives the
/// (p, |V|) the shear law needs and whatever `take` needs later; then the shear law over the
/// block; then `take` in node order, so sums accumulate exactly as one fused loop would.
/// Split so, each pass is short enough for the out-of-order core to overlap many nodes'
/// dependency chains (fused, the ~230 instructions of one node's ln → exp2 → exp2 → exp2m1
/// chain and its geometry filled the reorder window: 0.4× the speed of the shear law
/// alone).
#[inline(always)]
fn blocked<S: Lanes, const D: bool, X: Copy>(
    c: &Consts,
    n: usize,
    mut node: impl FnMut(usize) -> (S::V, S::V, X),
    mut take: impl FnMut(X, S::V, S::V),
) {
    let mut start = 0;
    while start < n {
        let len = (n - start).min(BLOCK);
        let (p0, v0, x0) = node(start);
        let (mut p, mut v, mut x) = ([p0; BLOCK], [v0; BLOCK], [x0; BLOCK]);
        for k in 1..len {
            (p[k], v[k], x[k]) = node(start + k);
        }
        let zero = S::splat(0.0);
        let (mut tau, mut g) = ([zero; BLOCK], [zero; BLOCK]);
        for k in 0..len {
            (tau[k], g[k]) = shear::<S, D>(c, p[k], v[k]);
        }
        for k in 0..len {
            take(x[k], tau[k], g[k]);
        }
        start += len;
    }
}

/// One pole-ray node's (ρ, w) into its sums, in the scalar path's order.
#[inline(always)]
fn pole_take<S: Lanes, const D: bool>(r: &mut Sums<S>, (rho, wd): (S::V, S::V), tau: S::V, g: S::V) {
    let f = wd * rho * tau;
    r.s0 = r.s0 + f;
    r.s1 = r.s1 + f * rho;
    if D {
        r.t0 = r.t0 + wd * tau;
        let h = wd * g;
        r.g0 = r.g0 + h;
        r.g1 = r.g1 + h * rho;
        r.g2 = r.g2 + h * rho * rho;
    }
}

/// Direction and per-lane geometry of a pole-centred ray.
struct Ray<S: Lanes> {
    sphi: S::V,
    cphi: S::V,
    /// sqrt(b² sin²φ + a² cos²φ)
    sp: S::V,
    wphi: S::V,
}

#[inline(always)]
fn ray_sp<S: Lanes>(s: &ContactState, sphi: S::V, cphi: S::V) -> S::V {
    S::sqrt(S::splat(s.b * s.b) * sphi * sphi + S::splat(s.a * s.a) * cphi * cphi)
}

/// The scalar path's `add_ray`, over lanes (the rate into `dacc` only with `D`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn add_ray<S: Lanes, const D: bool>(
    (acc, dacc): (&mut Acc<S>, &mut Acc<S>),
    s: &ContactState,
    rate: &StateRate,
    up: f64,
    vp: f64,
    r: &Ray<S>,
    q: &Sums<S>,
) {
    let sg = S::splat(s.omega_spin.signum());
    let ex = S::splat(-s.b) * r.sphi / r.sp * sg;
    let ey = S::splat(s.a) * r.cphi / r.sp * sg;
    acc.fx = acc.fx + r.wphi * ex * q.s0;
    acc.fy = acc.fy + r.wphi * ey * q.s0;
    let lever0 = S::splat(s.a * s.a * up) * r.cphi + S::splat(s.b * s.b * vp) * r.sphi;
    acc.mz = acc.mz + r.wphi * sg / r.sp * (lever0 * q.s0 + r.sp * r.sp * q.s1);
    if !D {
        return;
    }
    let c0x = S::splat(rate.v_slip - rate.omega_spin * s.b * vp);
    let c0y = S::splat(rate.v_side + rate.omega_spin * s.a * up);
    let e_c = ex * c0x + ey * c0y;
    let (px, py) = (c0x - e_c * ex, c0y - e_c * ey);
    let spr = S::splat(s.omega_spin.abs()) * r.sp;
    let k = S::splat(rate.omega_spin / s.omega_spin - rate.ln_film);
    let along = e_c * q.g0 / spr + k * q.g1;
    dacc.fx = dacc.fx + r.wphi * (ex * along + px * q.t0 / spr);
    dacc.fy = dacc.fy + r.wphi * (ey * along + py * q.t0 / spr);
    let m0 = S::splat(s.a * up) * py - S::splat(s.b * vp) * px;
    let m1 = S::splat(s.a) * r.cphi * py - S::splat(s.b) * r.sphi * px;
    let spin = sg / r.sp * (lever0 * along + r.sp * r.sp * (e_c * q.g1 / spr + k * q.g2));
    dacc.mz = dacc.mz + r.wphi * (spin + (m0 * q.t0 + m1 * q.s0) / spr);
}

/// Lane buffers for one chunk of rays: `xs[k]`, `ws[k]` for ray indices `start..start + N`,
/// the rays past `n` repeating ray n − 1 with weight 0.
#[inline(always)]
fn chunk<S: Lanes>(start: usize, n: usize, node: impl Fn(usize) -> (f64, f64, f64)) -> (S::V, S::V, S::V) {
    let (mut a, mut b, mut c) = ([0.0; 8], [0.0; 8], [0.0; 8]);
    for l in 0..S::N {
        let k = (start + l).min(n - 1);
        let (x, w, e) = node(k);
        a[l] = x;
        b[l] = if start + l < n { w } else { 0.0 };
        c[l] = e;
    }
    (S::load(&a), S::load(&b), S::load(&c))
}

#[inline(always)]
fn kernel<S: Lanes, const D: bool>(
    lub: &Lubricant,
    s: &ContactState,
    rate: &StateRate,
    rule: &Rule,
) -> (Traction, Traction) {
    let (kind, up, vp) = classify(s);
    let c = Consts::new(lub, s);
    let (t, d) = match kind {
        RuleKind::Rest => return (Traction::default(), Traction::default()),
        RuleKind::Far => far_rule::<S, D>(&c, s, rate, rule),
        RuleKind::Inside => inside_rule::<S, D>(&c, lub, s, rate, rule, up, vp),
        RuleKind::Outside => outside_rule::<S, D>(&c, lub, s, rate, rule, up, vp),
    };
    let ab = s.a * s.b;
    (t.total().scaled(ab), d.total().scaled(ab))
}

#[inline(always)]
fn inside_rule<S: Lanes, const D: bool>(
    c: &Consts,
    lub: &Lubricant,
    s: &ContactState,
    rate: &StateRate,
    rule: &Rule,
    up: f64,
    vp: f64,
) -> (Acc<S>, Acc<S>) {
    let (mut acc, mut dacc) = (Acc::<S>::zero(), Acc::<S>::zero());
    let p2 = up * up + vp * vp;
    let one_m_p2 = 1.0 - p2;
    let speed_scale = s.omega_spin.abs();
    let p_pole = s.p0 * one_m_p2.max(0.0).sqrt();
    let fan = RayFan::new(lub, s, rule, up, vp, true);
    let (rx, rw) = rule.radial(fan.band);
    let phi_c = (-vp).atan2(-up);
    let zone_on = pole_zone_radius(lub, s, p_pole, speed_scale * s.a.min(s.b)) > POLE_ZONE_MIN;
    // ln ρ_zone = zone_c − ln(speed_per_rho), as `pole_zone_radius` groups it.
    let zone_c = (limiting_shear_stress(lub, p_pole) * s.film).ln() - ln_viscosity(lub, p_pole);
    let n_rays = fan.rays.len();
    count_nodes(n_rays * rx.len() * if zone_on { 2 } else { 1 });
    let (zero, one, two) = (S::splat(0.0), S::splat(1.0), S::splat(2.0));
    let mut start = 0;
    while start < n_rays {
        let (off, wphi, _) = chunk::<S>(start, n_rays, |k| (fan.rays[k].0, fan.rays[k].1, 0.0));
        let phi = S::splat(phi_c) + off;
        let (sphi, cphi) = m::sin_cos::<S>(phi);
        let pd = S::splat(up) * cphi + S::splat(vp) * sphi;
        let sq = S::sqrt(pd * pd + S::splat(one_m_p2));
        let rho_max = S::select(S::gt(pd, zero), S::splat(one_m_p2) / (pd + sq), sq - pd);
        let sp = ray_sp::<S>(s, sphi, cphi);
        let spr = S::splat(speed_scale) * sp;
        let mut zone = Sums::<S>::zero();
        let mut u_len = one;
        if zone_on {
            let rho_zone = m::exp::<S>(S::min(S::splat(zone_c) - m::ln::<S>(spr), S::splat(700.0)));
            let rho_a = one / (one / (S::splat(8.0) * rho_zone) + two / rho_max);
            u_len = S::sqrt(one - rho_a / rho_max);
            blocked::<S, D, _>(
                c,
                rx.len(),
                #[inline(always)]
                |k| {
                    let rho = rho_a * S::splat(rx[k]);
                    let root = S::sqrt_fast(S::max((rho_max - rho) * (rho + two * sq - rho_max), zero));
                    (S::splat(c.p0) * root, spr * rho, (rho, S::splat(rw[k]) * rho_a))
                },
                #[inline(always)]
                |x, tau, g| pole_take::<S, D>(&mut zone, x, tau, g),
            );
        }
        let edge = VMap::<S>::on(c, S::sqrt(two * sq * rho_max), spr * rho_max, u_len);
        let mut panel = Sums::<S>::zero();
        blocked::<S, D, _>(
            c,
            rx.len(),
            #[inline(always)]
            |k| {
                let (un, dun) = edge.map(S::splat(rx[k]));
                let (u, du) = (un * u_len, dun * u_len);
                let rho = rho_max * (one - u * u);
                let root = S::sqrt_fast(S::max(rho_max * (two * sq - rho_max * u * u), zero)) * u;
                let wd = S::splat(rw[k]) * du * two * rho_max * u;
                (S::splat(c.p0) * root, spr * rho, (rho, wd))
            },
            #[inline(always)]
            |x, tau, g| pole_take::<S, D>(&mut panel, x, tau, g),
        );
        let ray = Ray { sphi, cphi, sp, wphi };
        add_ray::<S, D>(
            (&mut acc, &mut dacc),
            s,
            rate,
            up,
            vp,
            &ray,
            &zone.plus::<D>(panel),
        );
        start += S::N;
    }
    (acc, dacc)
}

#[inline(always)]
fn outside_rule<S: Lanes, const D: bool>(
    c: &Consts,
    lub: &Lubricant,
    s: &ContactState,
    rate: &StateRate,
    rule: &Rule,
    up: f64,
    vp: f64,
) -> (Acc<S>, Acc<S>) {
    let (mut acc, mut dacc) = (Acc::<S>::zero(), Acc::<S>::zero());
    let pm = (up * up + vp * vp).sqrt();
    let phi0 = (-vp).atan2(-up);
    let speed_scale = s.omega_spin.abs();
    let fan = RayFan::new(lub, s, rule, up, vp, false);
    let (rx, rw) = rule.radial(fan.band);
    let n_rays = fan.rays.len();
    count_nodes(2 * n_rays * rx.len());
    let (zero, one) = (S::splat(0.0), S::splat(1.0));
    let half_pi = S::splat(0.5 * PI);
    let mut start = 0;
    while start < n_rays {
        let (off, wphi, _) = chunk::<S>(start, n_rays, |k| (fan.rays[k].0, fan.rays[k].1, 0.0));
        let (sphi, cphi) = m::sin_cos::<S>(S::splat(phi0) + off);
        let (soff, coff) = m::sin_cos::<S>(off);
        let so = S::splat(pm) * soff;
        let half = S::sqrt(S::max((one - so) * (one + so), zero));
        let mid = S::splat(pm) * coff;
        let sp = ray_sp::<S>(s, sphi, cphi);
        let spr = S::splat(speed_scale) * sp;
        let mut sums = Sums::<S>::zero();
        for end in [-1.0f64, 1.0] {
            let end_half = S::splat(end) * half;
            let rho_edge = mid + end_half;
            let edge = VMap::<S>::on(c, half_pi * half, spr * rho_edge, one);
            let mut half_sums = Sums::<S>::zero();
            blocked::<S, D, _>(
                c,
                rx.len(),
                #[inline(always)]
                |k| {
                    let (u, du) = edge.map(S::splat(rx[k]));
                    let (st, ct) = m::sin_cos::<S>(half_pi * u);
                    let rho = mid + end_half * ct;
                    let wd = S::splat(0.5 * PI * rw[k]) * du * half * st;
                    (S::splat(c.p0) * half * st, spr * rho, (rho, wd))
                },
                #[inline(always)]
                |x, tau, g| pole_take::<S, D>(&mut half_sums, x, tau, g),
            );
            sums = sums.plus::<D>(half_sums);
        }
        let ray = Ray { sphi, cphi, sp, wphi };
        add_ray::<S, D>((&mut acc, &mut dacc), s, rate, up, vp, &ray, &sums);
        start += S::N;
    }
    (acc, dacc)
}

#[inline(always)]
fn far_rule<S: Lanes, const D: bool>(
    c: &Consts,
    s: &ContactState,
    rate: &StateRate,
    rule: &Rule,
) -> (Acc<S>, Acc<S>) {
    let (mut acc, mut dacc) = (Acc::<S>::zero(), Acc::<S>::zero());
    let n_psi = rule.n_angle;
    let wpsi = 2.0 * PI / n_psi as f64;
    let (a, b, w) = (s.a, s.b, s.omega_spin);
    let zero = S::splat(0.0);
    let half_pi = S::splat(0.5 * PI);
    count_nodes(n_psi * rule.radial_x.len());
    let mut start = 0;
    while start < n_psi {
        let (psi, lane_w, _) = chunk::<S>(start, n_psi, |j| (wpsi * (j as f64 + 0.5), 1.0, 0.0));
        let (sps, cps) = m::sin_cos::<S>(psi);
        let vx_e = S::splat(s.v_slip) - S::splat(w * b) * sps;
        let vy_e = S::splat(s.v_side) + S::splat(w * a) * cps;
        let edge = VMap::<S>::on(c, half_pi, S::sqrt(vx_e * vx_e + vy_e * vy_e), S::splat(1.0));
        blocked::<S, D, _>(
            c,
            rule.radial_x.len(),
            #[inline(always)]
            |k| {
                let (u, du) = edge.map(S::splat(rule.radial_x[k]));
                let (root, r) = m::sin_cos::<S>(half_pi * u);
                let x = S::splat(a) * r * cps;
                let y = S::splat(b) * r * sps;
                let vx = S::splat(s.v_slip) - S::splat(w) * y;
                let vy = S::splat(s.v_side) + S::splat(w) * x;
                let speed = S::sqrt_fast(vx * vx + vy * vy);
                let wn = S::splat(wpsi * 0.5 * PI * rule.radial_w[k]) * du * r * root / speed;
                let wn = S::select(S::eq(speed, zero), zero, wn) * lane_w;
                (S::splat(s.p0) * root, speed, (x, y, vx, vy, speed, wn))
            },
            #[inline(always)]
            |(x, y, vx, vy, speed, wn), tau, g| {
                let f = wn * tau;
                acc.fx = acc.fx + f * vx;
                acc.fy = acc.fy + f * vy;
                acc.mz = acc.mz + f * (x * vy - y * vx);
                if D {
                    // As the scalar path's far rule.
                    let dvx = S::splat(rate.v_slip) - S::splat(rate.omega_spin) * y;
                    let dvy = S::splat(rate.v_side) + S::splat(rate.omega_spin) * x;
                    let along = ((g - tau) * (vx * dvx + vy * dvy) / (speed * speed)
                        - g * S::splat(rate.ln_film))
                        * wn;
                    let along = S::select(S::eq(speed, zero), zero, along);
                    let (dtx, dty) = (along * vx + f * dvx, along * vy + f * dvy);
                    dacc.fx = dacc.fx + dtx;
                    dacc.fy = dacc.fy + dty;
                    dacc.mz = dacc.mz + (x * dty - y * dtx);
                }
            },
        );
        start += S::N;
    }
    (acc, dacc)
}
