//! The traction integral of Eq. 17 (with docs/model.md's corrected spin-moment row): the
//! tangential forces F_S (rolling), F_SS (side) and the spin moment M_S that the driving
//! surface exerts on the driven one through the EHD film, for Hertzian pressure
//! p = p0 sqrt(1 − r²) over the contact ellipse (x = a r cos ψ, y = b r sin ψ).
//!
//! The shear direction jumps at the spin pole, where V_rel = 0:
//! x_p = −V_side/ω_spin, y_p = V_slip/ω_spin. In the unit-disk coordinates
//! (u, v) = (x/a, y/b) the pole is P = (x_p/a, y_p/b) and V_rel is a pure rotation about it:
//! V_rel = ω_spin·(−b (v − v_p), a (u − u_p)). Three product rules, one per case, each
//! smooth in its variables so Gauss-Legendre / trapezoid converge geometrically:
//!
//! - **inside** (|P| < 1): polar coordinates (ρ, φ) centred on the pole; the ray from P
//!   in direction φ leaves the disk at ρ_max(φ). ρ = ρ_max (1 − u²) makes the pressure's
//!   square-root edge smooth. Rays in two halves around the direction of the nearest edge
//!   point, Gauss-Legendre graded towards it (sinh map, width sqrt(2(1 − |P|))). Where the
//!   pole sits at low pressure its Newtonian zone (|V| → 0) gets a panel of its own.
//! - **outside** (1 ≤ |P| < [`FAR_POLE`]): the same pole-centred polar coordinates over
//!   the cone of rays that meet the disk, φ = φ0 + Δ sin χ, ρ = mid − half·cos ϑ, each
//!   chord in two halves from its two edges; Gauss-Legendre in χ and ϑ.
//! - **far** (|P| ≥ [`FAR_POLE`], or no spin): the ellipse's own polar coordinates with
//!   r = cos(πu/2); midpoint rule in ψ, Gauss-Legendre in u.
//!
//! The inside and outside rules take their ray directions from [`RayFan`]: the default fan,
//! or, with the pole near the edge where rays graze the film's limiting-shear core, the band
//! rule (angular panels at the core tangent, 1.5× the radial nodes).
//!
//! In every rule the radial nodes are graded (sinh map, [`EdgeMap`]) around the thin ring
//! near the edge where the film turns from Newtonian to limiting shear: Roelands η is
//! doubly exponential in p, so that ring is a near-step that a plain rule cannot resolve.
//! Errors are measured relative to the traction capacity ∫τ_L dA ([`traction_capacity`]);
//! the README gives the measured table.

use super::lubricant::{limiting_shear_stress, ln_viscosity, newtonian_transition, Rheology};
use crate::design::Lubricant;
use std::f64::consts::PI;

/// Pole radius (in ellipse-normalised units) beyond which the far rule is used.
pub const FAR_POLE: f64 = 3.0;

/// State of one contact for the traction integral.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactState {
    /// Semi-axis along rolling [m].
    pub a: f64,
    /// Semi-axis across rolling [m].
    pub b: f64,
    /// Maximum Hertz pressure [Pa].
    pub p0: f64,
    /// Film thickness H (uniform, the central value of Eq. 20) [m].
    pub film: f64,
    /// V_slip [m/s].
    pub v_slip: f64,
    /// V_side-slip [m/s].
    pub v_side: f64,
    /// ω_spin [rad/s].
    pub omega_spin: f64,
}

impl ContactState {
    /// A Table 3 contact near 2 GPa (a = 0.9 mm, b = 2.8 mm, H = 0.35 µm, ω_spin = 65 rad/s)
    /// with the pole at the centre: the base of the convergence tests, table and benches.
    pub fn example() -> ContactState {
        ContactState {
            a: 0.9e-3,
            b: 2.8e-3,
            p0: 2.0e9,
            film: 3.5e-7,
            v_slip: 0.0,
            v_side: 0.0,
            omega_spin: 65.0,
        }
    }
}

/// Forces and spin moment on the driven body, in the contact frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Traction {
    /// F_S along rolling [N].
    pub fx: f64,
    /// F_SS across rolling [N].
    pub fy: f64,
    /// M_S about the contact normal, taken at the ellipse centre [N·m].
    pub mz: f64,
}

impl Traction {
    /// Every component times `k`.
    pub fn scaled(&self, k: f64) -> Traction {
        Traction {
            fx: k * self.fx,
            fy: k * self.fy,
            mz: k * self.mz,
        }
    }

    /// Power dissipated in the film: F_S V_slip + F_SS V_side + M_S ω_spin [W]
    /// (exact for Eq. 14's linear velocity field). Returned as (slip, side, spin).
    pub fn dissipation(&self, s: &ContactState) -> (f64, f64, f64) {
        (self.fx * s.v_slip, self.fy * s.v_side, self.mz * s.omega_spin)
    }
}

/// The rate of change of a contact state along a path, per unit of its parameter (a cavity
/// balance's speed slip): V_slip, V_side and ω_spin (affine in a slip) and ln H (the film
/// follows the mean speed). The Hertz ellipse and pressure stay fixed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StateRate {
    /// dV_slip/ds [m/s].
    pub v_slip: f64,
    /// dV_side/ds [m/s].
    pub v_side: f64,
    /// dω_spin/ds [rad/s].
    pub omega_spin: f64,
    /// d ln H/ds [1].
    pub ln_film: f64,
}

/// Which product rule a state falls in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RuleKind {
    Inside,
    Outside,
    Far,
    /// No relative motion at all: zero traction.
    Rest,
}

/// Gauss-Legendre nodes and weights on [0, 1].
pub fn gauss_legendre_01(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n {
        // Newton on P_n from Chebyshev's guess.
        let mut z = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let mut p1 = 1.0;
            let mut p2 = 0.0;
            for j in 0..n {
                let p3 = p2;
                p2 = p1;
                p1 = ((2 * j + 1) as f64 * z * p2 - j as f64 * p3) / (j + 1) as f64;
            }
            dp = n as f64 * (z * p1 - p2) / (z * z - 1.0);
            let z1 = z;
            z = z1 - p1 / dp;
            if (z - z1).abs() < 1e-16 {
                break;
            }
        }
        x[i] = 0.5 * (1.0 - z);
        w[i] = 1.0 / ((1.0 - z * z) * dp * dp);
    }
    (x, w)
}

/// A quadrature rule: `n_angle` × `n_radial` nodes in each of the three cases.
#[derive(Debug, Clone, PartialEq)]
pub struct Rule {
    pub n_angle: usize,
    pub n_radial: usize,
    /// Gauss-Legendre on [0, 1] with `n_radial` nodes.
    pub radial_x: Vec<f64>,
    pub radial_w: Vec<f64>,
    /// Gauss-Legendre on [0, 1] with `n_angle` nodes (the outside rule's χ).
    pub angle_x: Vec<f64>,
    pub angle_w: Vec<f64>,
    /// Gauss-Legendre on [0, 1] with `n_angle / 2` nodes (each half of the inside rule).
    pub half_angle_x: Vec<f64>,
    pub half_angle_w: Vec<f64>,
    /// Gauss-Legendre on [0, 1] with `n_angle / 4` nodes (each angular panel of the band
    /// rule, [`RayFan`]).
    pub quarter_angle_x: Vec<f64>,
    pub quarter_angle_w: Vec<f64>,
    /// Gauss-Legendre on [0, 1] with [`band_radial_nodes`] nodes (the band rule's radial
    /// panels).
    pub band_radial_x: Vec<f64>,
    pub band_radial_w: Vec<f64>,
    /// [`BAND_WIDTH`]; 0 keeps the default fan everywhere ([`Rule::without_band`], CPU only:
    /// the kernels take [`BAND_WIDTH`]).
    pub band_width: f64,
    /// The same rule with 2× and 4× `n_angle`, for the pole rules' rays at elongated contacts
    /// ([`Rule::with_elongation_refinement`], [`Rule::for_contact`]; the default rule has
    /// them, and the GPU kernel mirrors them); None: `n_angle` at every contact.
    pub finer: Option<Box<[Rule; 2]>>,
}

/// Elongation max(a, b)/min(a, b) from which [`Rule::for_contact`] takes 2× the angular
/// nodes, and from which 4×. Measured (`examples/elongation_scan.rs`, 300 random states with
/// the pole at 0.5 ≤ |P| < 1.05): the default 64 angles meet 1e-5 of the capacity below an
/// elongation of 4 (worst 7.7e-6) and miss it past it (4-6: 6.9e-5, 6-8: 3.4e-4, 8-12: 2.1e-3,
/// 12-20: 2.8e-3); 128 angles are within 2.8e-6 up to 8, 256 within 1.7e-6 up to 20.
pub const ELONGATION_REFINE: [f64; 2] = [4.0, 8.0];

impl Rule {
    pub fn new(n_angle: usize, n_radial: usize) -> Rule {
        let (radial_x, radial_w) = gauss_legendre_01(n_radial);
        let (angle_x, angle_w) = gauss_legendre_01(n_angle);
        let (half_angle_x, half_angle_w) = gauss_legendre_01((n_angle / 2).max(1));
        let (quarter_angle_x, quarter_angle_w) = gauss_legendre_01((n_angle / 4).max(1));
        let (band_radial_x, band_radial_w) = gauss_legendre_01(band_radial_nodes(n_radial));
        Rule {
            n_angle,
            n_radial,
            radial_x,
            radial_w,
            angle_x,
            angle_w,
            half_angle_x,
            half_angle_w,
            quarter_angle_x,
            quarter_angle_w,
            band_radial_x,
            band_radial_w,
            band_width: BAND_WIDTH,
            finer: None,
        }
    }

    /// This rule, refined in angle at elongated contacts: the pole rules' rays at 2× or 4×
    /// `n_angle` from the elongations of [`ELONGATION_REFINE`] (their radial nodes are this
    /// rule's; the far rule keeps its own). [`Rule::default`] is refined; the WGSL kernel
    /// carries the finer sets in its node buffer (`gpu::rule_nodes`, `Params::refine`).
    pub fn with_elongation_refinement(self) -> Rule {
        // The WGSL kernel finds the finer sets' counts as 2^k × this rule's.
        assert!(
            self.n_angle.is_multiple_of(4),
            "an angularly refined rule needs n_angle divisible by 4, not {}",
            self.n_angle
        );
        let finer = [2, 4].map(|k| Rule {
            band_width: self.band_width,
            ..Rule::new(k * self.n_angle, self.n_radial)
        });
        Rule {
            finer: Some(Box::new(finer)),
            ..self
        }
    }

    /// The rule whose angular nodes the pole rules take at contact `s`: this one, or a
    /// finer one at an elongated contact where this rule has [`Rule::finer`].
    pub fn for_contact(&self, s: &ContactState) -> &Rule {
        let Some(finer) = &self.finer else {
            return self;
        };
        let e = s.a.max(s.b) / s.a.min(s.b);
        if e >= ELONGATION_REFINE[1] {
            &finer[1]
        } else if e >= ELONGATION_REFINE[0] {
            &finer[0]
        } else {
            self
        }
    }

    /// The rule without its band rule: the default fan at every pole, as before issue 9.
    /// An independent reference for the band rule's tests (converged at high node counts).
    pub fn without_band(n_angle: usize, n_radial: usize) -> Rule {
        Rule {
            band_width: 0.0,
            ..Rule::new(n_angle, n_radial)
        }
    }

    /// The radial nodes and weights a fan's rays use.
    pub fn radial(&self, band: bool) -> (&[f64], &[f64]) {
        if band {
            (&self.band_radial_x, &self.band_radial_w)
        } else {
            (&self.radial_x, &self.radial_w)
        }
    }

    /// Nodes per integral.
    pub fn nodes(&self) -> usize {
        self.n_angle * self.n_radial
    }
}

/// The default rule (nodes chosen by the convergence test, see README).
pub const DEFAULT_N_ANGLE: usize = 64;
pub const DEFAULT_N_RADIAL: usize = 24;

impl Default for Rule {
    /// 64 × 24, refined in angle at elongated contacts ([`Rule::with_elongation_refinement`]).
    fn default() -> Self {
        Rule::new(DEFAULT_N_ANGLE, DEFAULT_N_RADIAL).with_elongation_refinement()
    }
}

/// The pole in unit-disk coordinates and the rule that applies.
pub fn classify(s: &ContactState) -> (RuleKind, f64, f64) {
    let su = s.v_side / s.a;
    let sv = s.v_slip / s.b;
    let w = s.omega_spin;
    if w == 0.0 && su == 0.0 && sv == 0.0 {
        return (RuleKind::Rest, 0.0, 0.0);
    }
    if su * su + sv * sv >= FAR_POLE * FAR_POLE * w * w {
        return (RuleKind::Far, 0.0, 0.0);
    }
    let up = -su / w;
    let vp = sv / w;
    if up * up + vp * vp < 1.0 {
        (RuleKind::Inside, up, vp)
    } else {
        (RuleKind::Outside, up, vp)
    }
}

/// Normalised spin-pole radius |P| = sqrt((x_p/a)² + (y_p/b)²), capped at 1e6
/// (no spin: the pole is at infinity).
pub fn spin_pole_radius(s: &ContactState) -> f64 {
    let su = s.v_side / s.a;
    let sv = s.v_slip / s.b;
    let num = (su * su + sv * sv).sqrt();
    let w = s.omega_spin.abs();
    if num >= 1e6 * w {
        1e6
    } else {
        num / w
    }
}

/// Eq. 17: F_S, F_SS and M_S for one contact. Evaluated over SIMD lanes
/// ([`super::traction_simd`]: AVX-512 / AVX2 / portable, picked at run time) with the same
/// rule as [`traction_scalar`], which it matches to rounding; `TCVT_TRACTION=scalar` forces
/// the scalar reference.
pub fn traction(lub: &Lubricant, s: &ContactState, rule: &Rule) -> Traction {
    super::traction_simd::traction_dispatch(lub, s, rule)
}

/// Eq. 17 one node at a time: the reference the SIMD path is tested against.
pub fn traction_scalar(lub: &Lubricant, s: &ContactState, rule: &Rule) -> Traction {
    traction_rate_scalar(lub, s, &StateRate::default(), rule).0
}

/// Eq. 17 and its derivative along `rate` ([`traction_rate_scalar`] over SIMD lanes, as
/// [`traction`] is): (F_S, F_SS, M_S) and d(F_S, F_SS, M_S)/ds. The derivative is the
/// integral of the integrand's derivative on the same nodes (the nodes' own motion with the
/// state is left out), so it is the exact integral's derivative to about the quadrature's
/// accuracy; the cavity's Newton search ([`super::cavity`]) uses it for its steps only and
/// terminates on the balances themselves.
pub fn traction_rate(
    lub: &Lubricant,
    s: &ContactState,
    rate: &StateRate,
    rule: &Rule,
) -> (Traction, Traction) {
    super::traction_simd::traction_rate_dispatch(lub, s, rate, rule)
}

/// [`traction_rate`] one node at a time: the reference.
///
/// Along a ray from the pole the shear direction ê is fixed and |V| = |ω| sp ρ, so with
/// g = ∂τ/∂ln|V| = τ_L x e^(−x) (= −∂τ/∂ln H) the integrand's rate is
/// d(τ ê) = g (ê·δV/|V| − δ ln H) ê + (τ/|V|)(δV − (ê·δV) ê), and δV = c₀ + ρ δω sp ê·sgn ω
/// on the ray: the rates need four more ray sums (Σ wτ, Σ wg, Σ wgρ, Σ wgρ²) and no
/// further transcendental. The far rule takes the same rate node by node.
pub fn traction_rate_scalar(
    lub: &Lubricant,
    s: &ContactState,
    rate: &StateRate,
    rule: &Rule,
) -> (Traction, Traction) {
    let (kind, up, vp) = classify(s);
    let (t, d) = match kind {
        RuleKind::Rest => return (Traction::default(), Traction::default()),
        RuleKind::Far => far_rule(lub, s, rate, rule),
        RuleKind::Inside => pole_rule_inside(lub, s, rate, rule, up, vp),
        RuleKind::Outside => pole_rule_outside(lub, s, rate, rule, up, vp),
    };
    let ab = s.a * s.b;
    (t.scaled(ab), d.scaled(ab))
}

/// Radial grading around the Newtonian-to-limiting-shear ring near the ellipse edge.
///
/// On every ray the radial variable u ∈ [0, 1] starts at the pressure edge (u = 0) where
/// sqrt(1 − r²) ≈ c_edge·u. The film turns from Newtonian to limiting shear within a thin
/// ring at p ≈ p* (Roelands η is doubly exponential in p), i.e. at u* = p*/(p0 c_edge),
/// over a width w ≈ 1/(p0 c_edge dq/dp). A plain Gauss-Legendre rule misses that step and
/// converges only algebraically; the sinh map u = u* + w sinh(μξ − η) of Johnston &
/// Elliott clusters the nodes there and restores fast convergence.
/// Width of the graded ring in units of 1/(dq/dp) (q = ln of the Newtonian/limiting ratio).
pub const WIDTH_FACTOR: f64 = 1.0;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgeMap {
    pub(crate) u_star: f64,
    pub(crate) w: f64,
    pub(crate) mu: f64,
    pub(crate) eta: f64,
    pub(crate) active: bool,
}

impl EdgeMap {
    /// Identity map (no Newtonian ring inside the ray).
    pub const IDENTITY: EdgeMap = EdgeMap {
        u_star: 0.0,
        w: 1.0,
        mu: 0.0,
        eta: 0.0,
        active: false,
    };

    /// The map for a ray whose edge has sliding speed `v_edge` and slope `c_edge`
    /// (sqrt(1 − r²) ≈ c_edge·u), over u ∈ [0, 1].
    pub fn new(lub: &Lubricant, s: &ContactState, c_edge: f64, v_edge: f64) -> EdgeMap {
        Self::on(lub, s, c_edge, v_edge, 1.0)
    }

    /// As [`EdgeMap::new`] over u ∈ [0, len] (the map's output is divided back by `len`).
    pub fn on(lub: &Lubricant, s: &ContactState, c_edge: f64, v_edge: f64, len: f64) -> EdgeMap {
        let Some((p_star, dq_dp)) = newtonian_transition(lub, v_edge, s.film) else {
            return EdgeMap::IDENTITY;
        };
        let scale = s.p0 * c_edge * len;
        // Clamped rather than switched off when the ring lies past the ray's end, so the
        // map (and the discrete error) moves continuously from ray to ray.
        let u_star = (p_star / scale).clamp(0.0, 1.0);
        EdgeMap::sinh(u_star, (WIDTH_FACTOR / (scale * dq_dp)).clamp(1e-9, 1.0))
    }

    /// The sinh map of [0, 1] clustering nodes at `u_star` ∈ [0, 1] with width `w`.
    pub fn sinh(u_star: f64, w: f64) -> EdgeMap {
        let a0 = (u_star / w).asinh();
        let a1 = ((1.0 - u_star) / w).asinh();
        EdgeMap {
            u_star,
            w,
            mu: 0.5 * (a0 + a1),
            eta: 0.5 * (a0 - a1),
            active: true,
        }
    }

    /// u(t) and du/dt for a Gauss-Legendre node t ∈ [0, 1].
    #[inline]
    pub fn map(&self, t: f64) -> (f64, f64) {
        if !self.active {
            return (t, 1.0);
        }
        let arg = self.mu * (2.0 * t - 1.0) - self.eta;
        // sinh and cosh from one exp.
        let e = arg.exp();
        let inv = 1.0 / e;
        (
            (self.u_star + 0.5 * self.w * (e - inv)).clamp(0.0, 1.0),
            self.w * self.mu * (e + inv),
        )
    }
}

/// The sums along one pole-centred ray (weights w·dρ/dt·ρ, the polar area element):
/// Σ wρτ and Σ wρ²τ for the traction, Σ wτ, Σ wg, Σ wgρ and Σ wgρ² for its rate
/// (g = ∂τ/∂ln|V|, see [`traction_rate_scalar`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct RaySums {
    pub s0: f64,
    pub s1: f64,
    pub t0: f64,
    pub g0: f64,
    pub g1: f64,
    pub g2: f64,
}

impl std::ops::AddAssign for RaySums {
    fn add_assign(&mut self, o: RaySums) {
        self.s0 += o.s0;
        self.s1 += o.s1;
        self.t0 += o.t0;
        self.g0 += o.g0;
        self.g1 += o.g1;
        self.g2 += o.g2;
    }
}

/// [`RaySums`] along one pole-centred ray. `nodes` yields (ρ, weight·dρ/dt, sqrt(1 − r²)).
#[inline]
fn pole_ray_sums(
    lub: &Lubricant,
    s: &ContactState,
    speed_per_rho: f64,
    nodes: impl Iterator<Item = (f64, f64, f64)>,
) -> RaySums {
    let rh = Rheology::new(lub);
    let inv_h = 1.0 / s.film;
    let mut r = RaySums::default();
    for (rho, wd, root) in nodes {
        let p = s.p0 * root;
        let (tau, g) = rh.shear_stress_rate(p, speed_per_rho * rho, inv_h);
        let f = wd * rho * tau;
        r.s0 += f;
        r.s1 += f * rho;
        r.t0 += wd * tau;
        let h = wd * g;
        r.g0 += h;
        r.g1 += h * rho;
        r.g2 += h * rho * rho;
    }
    r
}

/// Add one ray's contribution in direction φ (weight `wphi`) to the unit-disk integrals
/// `acc` and their rates `dacc` ([`traction_rate_scalar`]).
#[inline]
#[allow(clippy::too_many_arguments)]
fn add_ray(
    (acc, dacc): (&mut Traction, &mut Traction),
    s: &ContactState,
    rate: &StateRate,
    up: f64,
    vp: f64,
    cphi: f64,
    sphi: f64,
    wphi: f64,
    r: &RaySums,
) {
    let (a, b) = (s.a, s.b);
    let sg = s.omega_spin.signum();
    let sp = ray_scale(s, sphi, cphi);
    let (ex, ey) = (-b * sphi / sp * sg, a * cphi / sp * sg);
    acc.fx += wphi * ex * r.s0;
    acc.fy += wphi * ey * r.s0;
    // x τ_y − y τ_x with x = a(u_p + ρ cos φ), y = b(v_p + ρ sin φ).
    let lever0 = a * a * up * cphi + b * b * vp * sphi;
    acc.mz += wphi * sg / sp * (lever0 * r.s0 + sp * sp * r.s1);
    // The rate: δV = c₀ + ρ δω sp sgn(ω) ê along the ray.
    let c0x = rate.v_slip - rate.omega_spin * b * vp;
    let c0y = rate.v_side + rate.omega_spin * a * up;
    let e_c = ex * c0x + ey * c0y;
    let (px, py) = (c0x - e_c * ex, c0y - e_c * ey);
    let spr = s.omega_spin.abs() * sp;
    let k = rate.omega_spin / s.omega_spin - rate.ln_film;
    let along = e_c * r.g0 / spr + k * r.g1;
    dacc.fx += wphi * (ex * along + px * r.t0 / spr);
    dacc.fy += wphi * (ey * along + py * r.t0 / spr);
    let m0 = a * up * py - b * vp * px;
    let m1 = a * cphi * py - b * sphi * px;
    dacc.mz += wphi
        * (sg / sp * (lever0 * along + sp * sp * (e_c * r.g1 / spr + k * r.g2))
            + (m0 * r.t0 + m1 * r.s0) / spr);
}

/// Radius (unit-disk units) of the Newtonian zone around the pole, where |V| → 0:
/// η(p_pole)|ω| s ρ / (τ_L H) = 1.
#[inline]
pub(crate) fn pole_zone_radius(lub: &Lubricant, s: &ContactState, p_pole: f64, speed_per_rho: f64) -> f64 {
    let ln_r =
        (limiting_shear_stress(lub, p_pole) * s.film).ln() - ln_viscosity(lub, p_pole) - speed_per_rho.ln();
    ln_r.min(700.0).exp()
}

/// Pole zones smaller than this fraction of the ray are left to the edge-graded panel.
pub const POLE_ZONE_MIN: f64 = 1e-4;

/// Angular grading width of the inside rule, in units of sqrt(2(1 − |P|)).
pub const ANGLE_WIDTH: f64 = 3.0;

/// The band rule's radial nodes: 1.5 × the rule's `n_radial` (36 for the default 24; 48
/// measured no better, 24 misses 1e-5 on the rays that cross the core in a short chord).
pub fn band_radial_nodes(n_radial: usize) -> usize {
    (3 * n_radial).div_ceil(2)
}

/// Angular width [rad] of the core edge (see [`core_tangents`]) under which a pole state takes
/// the band rule. Measured (`examples/weak_band.rs`): above it the default fan is within
/// 1.5e-6 of the capacity, below it the band rule is the more accurate of the two.
pub const BAND_WIDTH: f64 = 0.4;

/// Pole radius up to which an outside pole may take the band rule. Further out the disk's
/// own tangent (where the default fan's sine map clusters its rays) and the core's come
/// together and the default fan is within 2e-6 of the capacity (`examples/weak_band.rs`);
/// the band rule there would double the cost of every such integral for nothing.
pub const OUTSIDE_BAND_MAX: f64 = 1.05;

/// Where rays from a pole outside the film's limiting-shear core graze that core.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoreTangent {
    /// Angle β_c [rad] between the direction from the pole to the centre and the ray that
    /// touches the core (π/2 when the pole sits inside the core).
    pub beta: f64,
    /// Angular width w_β [rad] over which the ray sums turn from limiting to Newtonian
    /// around β_c (infinite when there is no core edge).
    pub width: f64,
}

impl CoreTangent {
    /// No ray grazes a core edge (the pole inside the core, or not looked for).
    pub const NONE: CoreTangent = CoreTangent {
        beta: 0.5 * PI,
        width: f64::INFINITY,
    };
}

/// sqrt(b² sin²φ + a² cos²φ): the physical length of a unit-disk step in direction φ, the
/// factor that turns |ω_spin|·ρ into a ray's sliding speed.
#[inline]
fn ray_scale(s: &ContactState, sphi: f64, cphi: f64) -> f64 {
    (s.b * s.b * sphi * sphi + s.a * s.a * cphi * cphi).sqrt()
}

/// Radius r_c(V) of the limiting-shear core seen at sliding speed `v`: the Hertz ring where
/// x = η|V|/(τ_L H) = 1 ([`newtonian_transition`]), and the radial width of the transition.
/// 0 when the film is Newtonian at the peak pressure, 1 when it limits even at p = 0.
fn core_radius(lub: &Lubricant, s: &ContactState, v: f64) -> (f64, f64) {
    if v <= 0.0 {
        return (0.0, f64::INFINITY);
    }
    match newtonian_transition(lub, v, s.film) {
        None => (1.0, f64::INFINITY),
        Some((p_star, _)) if p_star >= s.p0 => (0.0, f64::INFINITY),
        Some((p_star, dq_dp)) => {
            let q = p_star / s.p0;
            let rc = ((1.0 - q) * (1.0 + q)).sqrt();
            // Δr = Δp |dr/dp|, p = p0 sqrt(1 − r²), Δp = WIDTH_FACTOR / (dq/dp).
            (rc, WIDTH_FACTOR / dq_dp * q / (s.p0 * rc.max(1e-12)))
        }
    }
}

/// The core tangents on both sides (side −1, side +1) of the direction from the pole
/// (unit-disk coordinates (up, vp)) to the centre. The core's radius depends on the sliding
/// speed, and that on the distance from the pole: at the tangent point, at distance
/// L = sqrt(|P|² − r²), V = |ω| sp L, so r solves g(r) = r − r_c(V(r)) = 0. With the
/// direction factor sp frozen, g increases strictly on [0, |P|] and its root is unique, so
/// the tangent moves smoothly with the state (a node placement must: letting sp follow the
/// root's own direction makes g non-monotone, and the root found then jumps between paths).
/// Two passes: sp perpendicular to the centre line (the same on both sides), the cavity
/// solver's Anderson-Björck to |g| ≤ 1e-6 |P| (g' ≥ 1, so r within that); then, per side, sp at that tangent and [`TANGENT_SECANT_STEPS`] secant steps from
/// the first root (a fixed count: smooth in the state, and converged far below what a node
/// placement needs). Where the first pass's width exceeds `skip_above` (deep inside the
/// core, where no ray grazes it sharply) both sides are reported without an edge and the
/// second pass is skipped: the band rule never applies there (`RayFan::new` passes
/// [`SKIP_FACTOR`] × its band width; the second pass moves the width by far less).
pub fn core_tangents(
    lub: &Lubricant,
    s: &ContactState,
    up: f64,
    vp: f64,
    skip_above: f64,
) -> [CoreTangent; 2] {
    let pm = (up * up + vp * vp).sqrt();
    if pm == 0.0 {
        return [CoreTangent::NONE; 2];
    }
    let phi_far = (-vp).atan2(-up);
    let w = s.omega_spin.abs();
    let sp_at = |phi: f64| {
        let (sphi, cphi) = phi.sin_cos();
        ray_scale(s, sphi, cphi)
    };
    let speed = |sp: f64, r: f64| w * sp * (pm * pm - r * r).max(0.0).sqrt();
    let g = |sp: f64, r: f64| r - core_radius(lub, s, speed(sp, r)).0;
    // Pass 1 on [0, |P|] (g(|P|) = |P| > 0).
    let sp1 = sp_at(phi_far + 0.5 * PI);
    let g0 = g(sp1, 0.0);
    if g0 >= 0.0 {
        // No core: Newtonian everywhere at these speeds.
        return [CoreTangent {
            beta: 0.0,
            width: f64::INFINITY,
        }; 2];
    }
    let (r1, ..) = super::cavity::anderson_bjorck(|r| g(sp1, r), (0.0, g0), (pm, pm), 1e-6 * pm, 100);
    if r1 >= pm || core_radius(lub, s, speed(sp1, r1)).1 / (pm * pm - r1 * r1).sqrt() > skip_above {
        return [CoreTangent::NONE; 2];
    }
    let beta1 = (r1 / pm).min(1.0).asin();
    [-1.0, 1.0].map(|side| {
        // Pass 2: secant steps from r1 with sp at this side's first tangent.
        let sp = sp_at(phi_far + side * beta1);
        let (mut ra, mut ga) = (r1, g(sp, r1));
        let mut rb = (r1 * (1.0 - 1e-3)).max(0.0);
        let mut gb = g(sp, rb);
        for _ in 0..TANGENT_SECANT_STEPS {
            if gb == ga {
                break;
            }
            let rc = (rb - gb * (rb - ra) / (gb - ga)).clamp(0.0, pm);
            (ra, ga) = (rb, gb);
            rb = rc;
            gb = g(sp, rb);
        }
        let r = rb;
        if r >= pm {
            return CoreTangent::NONE;
        }
        CoreTangent {
            beta: (r / pm).asin(),
            width: core_radius(lub, s, speed(sp, r)).1 / (pm * pm - r * r).sqrt(),
        }
    })
}

/// Secant steps of [`core_tangents`]' second pass.
pub const TANGENT_SECANT_STEPS: usize = 3;

/// [`core_tangents`] skips its second pass where the first pass's width exceeds this many
/// band widths.
pub const SKIP_FACTOR: f64 = 8.0;

/// The angular nodes of a pole-centred rule: ray directions as offsets from the direction
/// φ_c from the pole to the ellipse centre, with their weights, and which radial nodes the
/// rays take.
///
/// - **Default fan.** Inside: two halves φ_c ± π(1 − u) around the nearest edge point
///   (`n_angle / 2` nodes each, sinh-graded towards it, width [`ANGLE_WIDTH`]·sqrt(2(1 − |P|))).
///   Outside: φ_c + δ sin χ over the cone of rays that meet the disk (δ = asin(1/|P|),
///   `n_angle` nodes).
/// - **Band rule** (the weak band, issue 9). When the pole lies outside the film's
///   limiting-shear core (near the edge the pressure is low and the film Newtonian), the rays
///   that graze the core mark a near-jump of the ray sums in angle: a square-root chord
///   (∝ sqrt(β_c − β)) softened over w_β. The default fan puts few nodes there and misses
///   the capacity by up to 2e-3 with the pole just inside the edge. Where w_β <
///   [`BAND_WIDTH`] on either side, each side takes two panels of `n_angle / 4` nodes:
///   [0, β_c] as β = β_c sin(πt/2) (which removes the square root), and [β_c, β_end]
///   sinh-graded towards β_c at width w_β (β_end = π inside; δ outside, with the same sine
///   map at δ for the disk's own tangent). The rays that cross the core only in a short
///   chord need 1.5× the radial nodes ([`band_radial_nodes`]).
#[derive(Debug, Clone, PartialEq)]
pub struct RayFan {
    /// Ray offsets from φ_c [rad] and their angular weights.
    pub rays: Vec<(f64, f64)>,
    /// The band rule (and its radial nodes) applies.
    pub band: bool,
}

impl RayFan {
    pub fn new(lub: &Lubricant, s: &ContactState, rule: &Rule, up: f64, vp: f64, inside: bool) -> RayFan {
        // The angular nodes: finer at an elongated contact where the rule is refined.
        let rule = rule.for_contact(s);
        let pm = (up * up + vp * vp).sqrt();
        let end = if inside { PI } else { (1.0 / pm).min(1.0).asin() };
        let tangents = if inside || pm < OUTSIDE_BAND_MAX {
            core_tangents(lub, s, up, vp, SKIP_FACTOR * rule.band_width)
        } else {
            [CoreTangent::NONE; 2]
        };
        let band = tangents.iter().any(|c| c.width < rule.band_width && c.beta < end);
        let mut rays = Vec::with_capacity(rule.n_angle);
        if band {
            for (side, c) in [-1.0, 1.0].into_iter().zip(tangents) {
                let bc = c.beta.min(end);
                let span = end - bc;
                for (&t, &w) in rule.quarter_angle_x.iter().zip(&rule.quarter_angle_w) {
                    let (sn, cs) = (0.5 * PI * t).sin_cos();
                    rays.push((side * bc * sn, w * bc * 0.5 * PI * cs));
                }
                let map = EdgeMap::sinh(0.0, (c.width / span.max(1e-300)).clamp(1e-9, 1.0));
                for (&t, &w) in rule.quarter_angle_x.iter().zip(&rule.quarter_angle_w) {
                    let (v, dv) = map.map(t);
                    let (b, db) = if inside {
                        (v, dv)
                    } else {
                        let (sn, cs) = (0.5 * PI * v).sin_cos();
                        (sn, 0.5 * PI * cs * dv)
                    };
                    rays.push((side * (bc + span * b), w * span * db));
                }
            }
        } else if inside {
            let amap = EdgeMap::sinh(0.0, (ANGLE_WIDTH * (2.0 * (1.0 - pm)).sqrt() / PI).min(1.0));
            for side in [-1.0f64, 1.0] {
                for (&ta, &wa) in rule.half_angle_x.iter().zip(&rule.half_angle_w) {
                    let (ua, dua) = amap.map(ta);
                    rays.push((side * PI * (ua - 1.0), PI * wa * dua));
                }
            }
        } else {
            for (&tc, &wc) in rule.angle_x.iter().zip(&rule.angle_w) {
                let (schi, cchi) = (PI * (tc - 0.5)).sin_cos();
                rays.push((end * schi, PI * wc * end * cchi));
            }
        }
        RayFan { rays, band }
    }
}

fn pole_rule_inside(
    lub: &Lubricant,
    s: &ContactState,
    rate: &StateRate,
    rule: &Rule,
    up: f64,
    vp: f64,
) -> (Traction, Traction) {
    let (mut acc, mut dacc) = (Traction::default(), Traction::default());
    let p2 = up * up + vp * vp;
    let one_m_p2 = 1.0 - p2;
    let speed_scale = s.omega_spin.abs();
    let p_pole = s.p0 * one_m_p2.max(0.0).sqrt();
    // The rays' directions (the default fan, or the band rule near the edge): [`RayFan`].
    let fan = RayFan::new(lub, s, rule, up, vp, true);
    let (rx, rw) = rule.radial(fan.band);
    let phi_c = (-vp).atan2(-up);
    // The pole-zone panel is switched on per state (not per ray, which would put a kink in
    // the angular integrand): on when the largest zone, at the slowest direction, matters.
    let zone_on = pole_zone_radius(lub, s, p_pole, speed_scale * s.a.min(s.b)) > POLE_ZONE_MIN;
    for &(off, wphi) in &fan.rays {
        let phi = phi_c + off;
        let (sphi, cphi) = phi.sin_cos();
        let pd = up * cphi + vp * sphi;
        let sq = (pd * pd + one_m_p2).sqrt();
        // ρ_max = −pd + sq without cancellation.
        let rho_max = if pd > 0.0 { one_m_p2 / (pd + sq) } else { sq - pd };
        let sp = ray_scale(s, sphi, cphi);
        let speed_per_rho = speed_scale * sp;
        // Panel A: the Newtonian zone around the pole, ρ ∈ [0, ρ_a], when it matters.
        let rho_zone = pole_zone_radius(lub, s, p_pole, speed_per_rho);
        let mut sums = RaySums::default();
        let mut u_len = 1.0;
        if zone_on {
            // A smooth min(8 ρ_zone, ρ_max / 2), so the panel moves smoothly with φ.
            let rho_a = 1.0 / (1.0 / (8.0 * rho_zone) + 2.0 / rho_max);
            u_len = (1.0 - rho_a / rho_max).sqrt();
            let nodes = rx.iter().zip(rw).map(|(&t, &w)| {
                let rho = rho_a * t;
                let root = ((rho_max - rho) * (rho + 2.0 * sq - rho_max)).max(0.0).sqrt();
                (rho, w * rho_a, root)
            });
            sums = pole_ray_sums(lub, s, speed_per_rho, nodes);
        }
        // Panel B: ρ = ρ_max (1 − u²), u ∈ [0, u_len], graded at the edge ring;
        // 1 − r² = (ρ_max − ρ)(ρ − ρ_min) = ρ_max u² (2 sq − ρ_max u²).
        let edge = EdgeMap::on(
            lub,
            s,
            (2.0 * sq * rho_max).sqrt(),
            speed_per_rho * rho_max,
            u_len,
        );
        let nodes = rx.iter().zip(rw).map(|(&t, &w)| {
            let (un, dun) = edge.map(t);
            let (u, du) = (un * u_len, dun * u_len);
            let rho = rho_max * (1.0 - u * u);
            let root = (rho_max * (2.0 * sq - rho_max * u * u)).max(0.0).sqrt() * u;
            (rho, w * du * 2.0 * rho_max * u, root)
        });
        sums += pole_ray_sums(lub, s, speed_per_rho, nodes);
        add_ray((&mut acc, &mut dacc), s, rate, up, vp, cphi, sphi, wphi, &sums);
    }
    (acc, dacc)
}

fn pole_rule_outside(
    lub: &Lubricant,
    s: &ContactState,
    rate: &StateRate,
    rule: &Rule,
    up: f64,
    vp: f64,
) -> (Traction, Traction) {
    let (mut acc, mut dacc) = (Traction::default(), Traction::default());
    let pm = (up * up + vp * vp).sqrt();
    let phi0 = (-vp).atan2(-up);
    let speed_scale = s.omega_spin.abs();
    let fan = RayFan::new(lub, s, rule, up, vp, false);
    let (rx, rw) = rule.radial(fan.band);
    for &(off, wphi) in &fan.rays {
        let phi = phi0 + off;
        let (sphi, cphi) = phi.sin_cos();
        let so = pm * off.sin();
        let half = ((1.0 - so) * (1.0 + so)).max(0.0).sqrt();
        let mid = pm * off.cos();
        let sp = ray_scale(s, sphi, cphi);
        let speed_per_rho = speed_scale * sp;
        // The chord ρ = mid − half cos ϑ, ϑ ∈ [0, π], in two halves each starting at its
        // edge: ϑ = (π/2) u (near end) and ϑ = π − (π/2) u (far end); sqrt(1 − r²) = half sin ϑ.
        let mut sums = RaySums::default();
        for end in [-1.0f64, 1.0] {
            let rho_edge = mid + end * half;
            let edge = EdgeMap::new(lub, s, 0.5 * PI * half, speed_per_rho * rho_edge);
            let nodes = rx.iter().zip(rw).map(|(&t, &w)| {
                let (u, du) = edge.map(t);
                let (st, ct) = (0.5 * PI * u).sin_cos();
                let rho = mid + end * half * ct;
                (rho, 0.5 * PI * w * du * half * st, half * st)
            });
            sums += pole_ray_sums(lub, s, speed_per_rho, nodes);
        }
        add_ray((&mut acc, &mut dacc), s, rate, up, vp, cphi, sphi, wphi, &sums);
    }
    (acc, dacc)
}

fn far_rule(lub: &Lubricant, s: &ContactState, rate: &StateRate, rule: &Rule) -> (Traction, Traction) {
    let (mut acc, mut dacc) = (Traction::default(), Traction::default());
    let n_psi = rule.n_angle;
    let wpsi = 2.0 * PI / n_psi as f64;
    let (a, b, w) = (s.a, s.b, s.omega_spin);
    let rh = Rheology::new(lub);
    let inv_h = 1.0 / s.film;
    for j in 0..n_psi {
        let psi = wpsi * (j as f64 + 0.5);
        let (sps, cps) = psi.sin_cos();
        // Edge point of this ray and its sliding speed.
        let (vx_e, vy_e) = (s.v_slip - w * b * sps, s.v_side + w * a * cps);
        let edge = EdgeMap::new(lub, s, 0.5 * PI, (vx_e * vx_e + vy_e * vy_e).sqrt());
        for (&t, &wt) in rule.radial_x.iter().zip(&rule.radial_w) {
            // r = cos(πu/2), sqrt(1 − r²) = sin(πu/2): u = 0 at the edge.
            let (u, du) = edge.map(t);
            let (root, r) = (0.5 * PI * u).sin_cos();
            let x = a * r * cps;
            let y = b * r * sps;
            let vx = s.v_slip - w * y;
            let vy = s.v_side + w * x;
            let speed = (vx * vx + vy * vy).sqrt();
            if speed == 0.0 {
                continue;
            }
            let (tau, g) = rh.shear_stress_rate(s.p0 * root, speed, inv_h);
            // du dv = r dr dψ, dr = −(π/2) sin(πu/2) du
            let wn = wpsi * 0.5 * PI * wt * du * r * root / speed;
            let f = wn * tau;
            acc.fx += f * vx;
            acc.fy += f * vy;
            acc.mz += f * (x * vy - y * vx);
            // d(τ V/|V|) = (g − τ)(V·δV/|V|²) V/|V|·… : see `traction_rate_scalar`.
            let (dvx, dvy) = (
                rate.v_slip - rate.omega_spin * y,
                rate.v_side + rate.omega_spin * x,
            );
            let along = ((g - tau) * (vx * dvx + vy * dvy) / (speed * speed) - g * rate.ln_film) * wn;
            let (dtx, dty) = (along * vx + f * dvx, along * vy + f * dvy);
            dacc.fx += dtx;
            dacc.fy += dty;
            dacc.mz += x * dty - y * dtx;
        }
    }
    (acc, dacc)
}

/// The traction capacity ∫ τ_L(p) dA = π a b (τ_L0 + (2/3) ζ p0) [N]: the force if the
/// whole film sheared at its limit in one direction. The scale of traction errors.
pub fn traction_capacity(lub: &Lubricant, s: &ContactState) -> f64 {
    PI * s.a * s.b * (lub.tau_l0 + 2.0 / 3.0 * lub.zeta * s.p0)
}

/// Error of `t` against a reference `r`, relative to the traction capacity (forces) and
/// capacity·max(a, b) (spin moment); the measure the convergence tests and README use.
pub fn relative_error(lub: &Lubricant, t: &Traction, r: &Traction, s: &ContactState) -> f64 {
    let cap = traction_capacity(lub, s);
    let ef = ((t.fx - r.fx).powi(2) + (t.fy - r.fy).powi(2)).sqrt() / cap;
    let em = (t.mz - r.mz).abs() / (cap * s.a.max(s.b));
    ef.max(em)
}

/// Copies of `base` with the spin pole moved to unit-disk radius `radius` at angle `angle`
/// (radians from the rolling axis), keeping ω_spin: the states of the convergence tests.
pub fn with_pole_at(base: &ContactState, radius: f64, angle: f64) -> ContactState {
    let (up, vp) = (radius * angle.cos(), radius * angle.sin());
    let w = base.omega_spin;
    ContactState {
        v_slip: vp * w * base.b,
        v_side: -up * w * base.a,
        ..*base
    }
}

/// A converged reference for tests and error estimates: the same rule family at
/// `n_angle` × `n_radial` = 1024 × 256 by default, or any finer pair.
pub fn traction_reference(lub: &Lubricant, s: &ContactState) -> Traction {
    traction(lub, s, &Rule::new(1024, 256))
}

/// Brute-force Eq. 17 on a plain tensor rule (Gauss-Legendre in r, uniform in ψ), as the
/// paper writes it: converges only like 1/N when the pole is inside. For comparison.
pub fn traction_tensor_rule(lub: &Lubricant, s: &ContactState, n_r: usize, n_psi: usize) -> Traction {
    let (xr, wr) = gauss_legendre_01(n_r);
    let mut acc = Traction::default();
    let wpsi = 2.0 * PI / n_psi as f64;
    let (a, b, w) = (s.a, s.b, s.omega_spin);
    for j in 0..n_psi {
        let psi = wpsi * (j as f64 + 0.5);
        let (sps, cps) = psi.sin_cos();
        for (&r, &wt) in xr.iter().zip(&wr) {
            let x = a * r * cps;
            let y = b * r * sps;
            let vx = s.v_slip - w * y;
            let vy = s.v_side + w * x;
            let speed = (vx * vx + vy * vy).sqrt();
            if speed == 0.0 {
                continue;
            }
            let p = s.p0 * (1.0 - r * r).max(0.0).sqrt();
            let tau = super::lubricant::shear_stress(lub, p, speed, s.film);
            let f = wpsi * wt * r * tau / speed;
            acc.fx += f * vx;
            acc.fy += f * vy;
            acc.mz += f * (x * vy - y * vx);
        }
    }
    let ab = a * b;
    Traction {
        fx: ab * acc.fx,
        fy: ab * acc.fy,
        mz: ab * acc.mz,
    }
}
