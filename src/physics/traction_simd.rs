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
    classify, pole_zone_radius, traction_scalar, ContactState, RayFan, Rule, RuleKind, Traction,
    POLE_ZONE_MIN, WIDTH_FACTOR,
};
use crate::design::Lubricant;
use std::cell::Cell;
use std::f64::consts::PI;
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

/// Eq. 17 on the SIMD path at `level`; `None` when this CPU lacks it.
pub fn traction_at(level: Level, lub: &Lubricant, s: &ContactState, rule: &Rule) -> Option<Traction> {
    if !level.available() {
        return None;
    }
    count(Some(level));
    Some(match level {
        Level::Portable => kernel::<Portable>(lub, s, rule),
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `available()` checked the CPU features the entry points enable.
        Level::Avx512 => unsafe { entry_avx512(lub, s, rule) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above.
        Level::Avx2 => unsafe { entry_avx2(lub, s, rule) },
        #[cfg(not(target_arch = "x86_64"))]
        _ => unreachable!("only the portable level is available off x86_64"),
    })
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,fma")]
fn entry_avx512(lub: &Lubricant, s: &ContactState, rule: &Rule) -> Traction {
    kernel::<m::Avx512>(lub, s, rule)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn entry_avx2(lub: &Lubricant, s: &ContactState, rule: &Rule) -> Traction {
    kernel::<m::Avx2>(lub, s, rule)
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
    inv_h: f64,
    p0: f64,
}

impl Consts {
    fn new(l: &Lubricant, s: &ContactState) -> Consts {
        Consts {
            tau_l0: l.tau_l0,
            zeta: l.zeta,
            inv_cp: 1.0 / l.cp,
            cp: l.cp,
            z1: l.z1,
            inv_z1: 1.0 / l.z1,
            ln_eta_inf: l.eta_inf.ln(),
            big_l: (l.eta0 / l.eta_inf).ln(),
            film: s.film,
            inv_h: 1.0 / s.film,
            p0: s.p0,
        }
    }
}

#[inline(always)]
fn clamp<S: Lanes>(x: S::V, lo: f64, hi: f64) -> S::V {
    S::min(S::max(x, S::splat(lo)), S::splat(hi))
}

/// τ(p, |V|) of [`super::lubricant::Rheology::shear_stress`], over lanes.
#[inline(always)]
fn shear<S: Lanes>(c: &Consts, p: S::V, v: S::V) -> S::V {
    let zero = S::splat(0.0);
    let tau_l = S::splat(c.tau_l0) + S::splat(c.zeta) * p;
    let valid = S::and(S::gt(v, zero), S::gt(tau_l, zero));
    let pw = m::exp::<S>(S::splat(c.z1) * m::ln::<S>(S::splat(1.0) + p * S::splat(c.inv_cp)));
    let ln_eta = S::splat(c.ln_eta_inf) + pw * S::splat(c.big_l);
    let x = m::exp::<S>(ln_eta) * (v * S::splat(c.inv_h) * S::recip(tau_l));
    let tau = -tau_l * m::expm1::<S>(-x);
    S::select(valid, tau, zero)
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
    eta: S::V,
    active: S::M,
}

impl<S: Lanes> VMap<S> {
    #[inline(always)]
    fn sinh(u_star: S::V, w: S::V, active: S::M) -> VMap<S> {
        let a0 = m::asinh::<S>(u_star / w);
        let a1 = m::asinh::<S>((S::splat(1.0) - u_star) / w);
        VMap {
            u_star,
            w,
            mu: S::splat(0.5) * (a0 + a1),
            eta: S::splat(0.5) * (a0 - a1),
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
        let arg = self.mu * (S::splat(2.0) * t - one) - self.eta;
        let (e, inv) = m::exp_pair::<S>(arg);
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

/// One node of a pole-centred ray: s0 += wd·ρ·τ, s1 += wd·ρ²·τ.
#[inline(always)]
fn pole_node<S: Lanes>(c: &Consts, spr: S::V, rho: S::V, wd: S::V, root: S::V, s0: &mut S::V, s1: &mut S::V) {
    let tau = shear::<S>(c, S::splat(c.p0) * root, spr * rho);
    let f = wd * rho * tau;
    *s0 = *s0 + f;
    *s1 = *s1 + f * rho;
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

/// The scalar path's `add_ray`, over lanes.
#[inline(always)]
fn add_ray<S: Lanes>(acc: &mut Acc<S>, s: &ContactState, up: f64, vp: f64, r: &Ray<S>, s0: S::V, s1: S::V) {
    let sg = S::splat(s.omega_spin.signum());
    let dx = S::splat(-s.b) * r.sphi / r.sp * sg;
    let dy = S::splat(s.a) * r.cphi / r.sp * sg;
    acc.fx = acc.fx + r.wphi * dx * s0;
    acc.fy = acc.fy + r.wphi * dy * s0;
    let lever0 = S::splat(s.a * s.a * up) * r.cphi + S::splat(s.b * s.b * vp) * r.sphi;
    acc.mz = acc.mz + r.wphi * sg / r.sp * (lever0 * s0 + r.sp * r.sp * s1);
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
fn kernel<S: Lanes>(lub: &Lubricant, s: &ContactState, rule: &Rule) -> Traction {
    let (kind, up, vp) = classify(s);
    let c = Consts::new(lub, s);
    let t = match kind {
        RuleKind::Rest => return Traction::default(),
        RuleKind::Far => far_rule::<S>(&c, s, rule),
        RuleKind::Inside => inside_rule::<S>(&c, lub, s, rule, up, vp),
        RuleKind::Outside => outside_rule::<S>(&c, lub, s, rule, up, vp),
    };
    let ab = s.a * s.b;
    Traction {
        fx: ab * t.fx,
        fy: ab * t.fy,
        mz: ab * t.mz,
    }
}

#[inline(always)]
fn inside_rule<S: Lanes>(
    c: &Consts,
    lub: &Lubricant,
    s: &ContactState,
    rule: &Rule,
    up: f64,
    vp: f64,
) -> Traction {
    let mut acc = Acc::<S>::zero();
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
        let (mut s0, mut s1) = (zero, zero);
        let mut u_len = one;
        if zone_on {
            let rho_zone = m::exp::<S>(S::min(S::splat(zone_c) - m::ln::<S>(spr), S::splat(700.0)));
            let rho_a = one / (one / (S::splat(8.0) * rho_zone) + two / rho_max);
            u_len = S::sqrt(one - rho_a / rho_max);
            for (&t, &w) in rx.iter().zip(rw) {
                let rho = rho_a * S::splat(t);
                let root = S::sqrt_fast(S::max((rho_max - rho) * (rho + two * sq - rho_max), zero));
                pole_node::<S>(c, spr, rho, S::splat(w) * rho_a, root, &mut s0, &mut s1);
            }
        }
        let edge = VMap::<S>::on(c, S::sqrt(two * sq * rho_max), spr * rho_max, u_len);
        let (mut b0, mut b1) = (zero, zero);
        for (&t, &w) in rx.iter().zip(rw) {
            let (un, dun) = edge.map(S::splat(t));
            let (u, du) = (un * u_len, dun * u_len);
            let rho = rho_max * (one - u * u);
            let root = S::sqrt_fast(S::max(rho_max * (two * sq - rho_max * u * u), zero)) * u;
            let wd = S::splat(w) * du * two * rho_max * u;
            pole_node::<S>(c, spr, rho, wd, root, &mut b0, &mut b1);
        }
        let ray = Ray { sphi, cphi, sp, wphi };
        add_ray(&mut acc, s, up, vp, &ray, s0 + b0, s1 + b1);
        start += S::N;
    }
    acc.total()
}

#[inline(always)]
fn outside_rule<S: Lanes>(
    c: &Consts,
    lub: &Lubricant,
    s: &ContactState,
    rule: &Rule,
    up: f64,
    vp: f64,
) -> Traction {
    let mut acc = Acc::<S>::zero();
    let pm = (up * up + vp * vp).sqrt();
    let phi0 = (-vp).atan2(-up);
    let speed_scale = s.omega_spin.abs();
    let fan = RayFan::new(lub, s, rule, up, vp, false);
    let (rx, rw) = rule.radial(fan.band);
    let n_rays = fan.rays.len();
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
        let (mut s0, mut s1) = (zero, zero);
        for end in [-1.0f64, 1.0] {
            let end_half = S::splat(end) * half;
            let rho_edge = mid + end_half;
            let edge = VMap::<S>::on(c, half_pi * half, spr * rho_edge, one);
            let (mut a0, mut a1) = (zero, zero);
            for (&t, &w) in rx.iter().zip(rw) {
                let (u, du) = edge.map(S::splat(t));
                let (st, ct) = m::sin_cos::<S>(half_pi * u);
                let rho = mid + end_half * ct;
                let wd = S::splat(0.5 * PI * w) * du * half * st;
                pole_node::<S>(c, spr, rho, wd, half * st, &mut a0, &mut a1);
            }
            s0 = s0 + a0;
            s1 = s1 + a1;
        }
        let ray = Ray { sphi, cphi, sp, wphi };
        add_ray(&mut acc, s, up, vp, &ray, s0, s1);
        start += S::N;
    }
    acc.total()
}

#[inline(always)]
fn far_rule<S: Lanes>(c: &Consts, s: &ContactState, rule: &Rule) -> Traction {
    let mut acc = Acc::<S>::zero();
    let n_psi = rule.n_angle;
    let wpsi = 2.0 * PI / n_psi as f64;
    let (a, b, w) = (s.a, s.b, s.omega_spin);
    let zero = S::splat(0.0);
    let half_pi = S::splat(0.5 * PI);
    let mut start = 0;
    while start < n_psi {
        let (psi, lane_w, _) = chunk::<S>(start, n_psi, |j| (wpsi * (j as f64 + 0.5), 1.0, 0.0));
        let (sps, cps) = m::sin_cos::<S>(psi);
        let vx_e = S::splat(s.v_slip) - S::splat(w * b) * sps;
        let vy_e = S::splat(s.v_side) + S::splat(w * a) * cps;
        let edge = VMap::<S>::on(c, half_pi, S::sqrt(vx_e * vx_e + vy_e * vy_e), S::splat(1.0));
        for (&t, &wt) in rule.radial_x.iter().zip(&rule.radial_w) {
            let (u, du) = edge.map(S::splat(t));
            let (root, r) = m::sin_cos::<S>(half_pi * u);
            let x = S::splat(a) * r * cps;
            let y = S::splat(b) * r * sps;
            let vx = S::splat(s.v_slip) - S::splat(w) * y;
            let vy = S::splat(s.v_side) + S::splat(w) * x;
            let speed = S::sqrt_fast(vx * vx + vy * vy);
            let tau = shear::<S>(c, S::splat(s.p0) * root, speed);
            let f = S::splat(wpsi * 0.5 * PI * wt) * du * r * root * tau / speed;
            let f = S::select(S::eq(speed, zero), zero, f) * lane_w;
            acc.fx = acc.fx + f * vx;
            acc.fy = acc.fy + f * vy;
            acc.mz = acc.mz + f * (x * vy - y * vx);
        }
        start += S::N;
    }
    acc.total()
}
