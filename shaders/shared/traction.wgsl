// Eq. 17 in f32: the three-case pole-resolving quadrature of physics::traction
// (inside / outside / far), same node counts. Reads the Gauss-Legendre nodes and weights
// on [0, 1] from `rule_nodes` (filled by the CPU in f64 and rounded) and the node counts
// from `params`; both are declared in shared/bindings.wgsl (read through the workgroup
// copy `wg_nodes`).
// rule_nodes layout: radial_x[n_radial], radial_w[n_radial], angle_x[n_angle], angle_w[n_angle],
// half_x[n_half], half_w[n_half] (n_half = n_angle / 2, the inside rule's half-fans),
// quarter_x[n_quarter], quarter_w[n_quarter] (n_angle / 4, the band rule's angular panels),
// band_x[n_band], band_w[n_band] (1.5 · n_radial, the band rule's radial nodes); then, with
// params.refine, the angular sets (angle, half, quarter: x then w each) of the 2x and of the
// 4x rule, the rays of the pole rules at elongated contacts (Rule::finer, Rule::for_contact).

// Elongation max(a, b)/min(a, b) from which the pole rules take the 2x and the 4x rays
// (physics::traction::ELONGATION_REFINE).
const ELONGATION_REFINE_2: f32 = 4.0;
const ELONGATION_REFINE_4: f32 = 8.0;

const FAR_POLE: f32 = 3.0;
const RULE_REST: u32 = 0u;
const RULE_INSIDE: u32 = 1u;
const RULE_OUTSIDE: u32 = 2u;
const RULE_FAR: u32 = 3u;

struct TractionState {
    a: f32,
    b: f32,
    p0: f32,
    film: f32,
    v_slip: f32,
    v_side: f32,
    omega_spin: f32,
}

// The slip-derivative of Eq. 17 on the same nodes (physics::traction::traction_rate): set on
// the cavity kernel's Newton step pipeline only (gpu::KernelPipeline, `step_rate`). Off, every
// rate sum below is dead code the compiler drops, and the integral costs what it did.
override WITH_RATE: bool = false;

// The contact state's rate per unit slip (physics::traction::StateRate): the kinematics'
// and d ln H (the film follows the mean speed, Eq. 20).
struct StateRate {
    v_slip: f32,
    v_side: f32,
    omega_spin: f32,
    ln_film: f32,
}

// Eq. 17's (F_x, F_y, M_z) and, with WITH_RATE, their rate along a StateRate (else 0).
struct TractionRate {
    t: vec3<f32>,
    dt: vec3<f32>,
}

// The sums along one pole-centred ray (physics::traction::RaySums), as values (the node loops
// hold plain vectors, as the integral without the rate did): (Σ wρτ, Σ wρ²τ) for the traction, and with WITH_RATE (Σ wτ, Σ wg, Σ wgρ,
// Σ wgρ²) for its rate (g = ∂τ/∂ln|V|). One node: (ρ, weight·dρ/dt) with (τ, g) at it.
// (τ, g) at a node with WITH_RATE, (τ, 0) without: the plain integral keeps shear_stress.
fn shear_tau(d: DesignGpu, p: f32, v: f32, h: f32) -> vec2<f32> {
    if (WITH_RATE) {
        return shear_stress_rate(d, p, v, h);
    }
    return vec2<f32>(shear_stress(d, p, v, h), 0.0);
}

fn node_sums(wd: f32, rho: f32, tg: vec2<f32>) -> vec2<f32> {
    let f = wd * rho * tg.x;
    return vec2<f32>(f, f * rho);
}

fn node_rate_sums(wd: f32, rho: f32, tg: vec2<f32>) -> vec4<f32> {
    let h = wd * tg.y;
    return vec4<f32>(wd * tg.x, h, h * rho, h * rho * rho);
}

fn node_radial_x(i: u32) -> f32 {
    return wg_nodes[i];
}
fn node_radial_w(i: u32) -> f32 {
    return wg_nodes[params.n_radial + i];
}
fn node_angle_x(i: u32) -> f32 {
    return wg_nodes[2u * params.n_radial + i];
}
fn node_angle_w(i: u32) -> f32 {
    return wg_nodes[2u * params.n_radial + params.n_angle + i];
}
fn node_half_x(i: u32) -> f32 {
    return wg_nodes[2u * params.n_radial + 2u * params.n_angle + i];
}
fn node_half_w(i: u32) -> f32 {
    return wg_nodes[2u * params.n_radial + 2u * params.n_angle + params.n_half + i];
}
fn quarter_base() -> u32 {
    return 2u * params.n_radial + 2u * params.n_angle + 2u * params.n_half;
}
// The angular set of refinement level `level` (0: the rule's own, 1: 2x, 2: 4x): where its
// angle, half and quarter nodes start, and how many each has.
fn level_base(level: u32) -> u32 {
    let own = 2u * params.n_angle + 2u * params.n_half + 2u * params.n_quarter;
    let finer = quarter_base() + 2u * params.n_quarter + 2u * params.n_band;
    if (level == 1u) {
        return finer;
    }
    return finer + 2u * own;
}
fn level_n_angle(level: u32) -> u32 {
    return params.n_angle << level;
}
fn level_n_half(level: u32) -> u32 {
    return params.n_half << level;
}
fn level_n_quarter(level: u32) -> u32 {
    return params.n_quarter << level;
}
fn fan_angle_x(level: u32, i: u32) -> f32 {
    if (level == 0u) {
        return node_angle_x(i);
    }
    return wg_nodes[level_base(level) + i];
}
fn fan_angle_w(level: u32, i: u32) -> f32 {
    if (level == 0u) {
        return node_angle_w(i);
    }
    return wg_nodes[level_base(level) + level_n_angle(level) + i];
}
fn fan_half_x(level: u32, i: u32) -> f32 {
    if (level == 0u) {
        return node_half_x(i);
    }
    return wg_nodes[level_base(level) + 2u * level_n_angle(level) + i];
}
fn fan_half_w(level: u32, i: u32) -> f32 {
    if (level == 0u) {
        return node_half_w(i);
    }
    return wg_nodes[level_base(level) + 2u * level_n_angle(level) + level_n_half(level) + i];
}
fn fan_quarter_x(level: u32, i: u32) -> f32 {
    if (level == 0u) {
        return wg_nodes[quarter_base() + i];
    }
    return wg_nodes[level_base(level) + 2u * level_n_angle(level) + 2u * level_n_half(level) + i];
}
fn fan_quarter_w(level: u32, i: u32) -> f32 {
    if (level == 0u) {
        return wg_nodes[quarter_base() + params.n_quarter + i];
    }
    return wg_nodes[level_base(level) + 2u * level_n_angle(level) + 2u * level_n_half(level) + level_n_quarter(level) + i];
}
// The radial nodes a ray takes: the rule's, or the band rule's (Rule::radial).
fn ray_radial_x(band: bool, i: u32) -> f32 {
    if (band) {
        return wg_nodes[quarter_base() + 2u * params.n_quarter + i];
    }
    return wg_nodes[i];
}
fn ray_radial_w(band: bool, i: u32) -> f32 {
    if (band) {
        return wg_nodes[quarter_base() + 2u * params.n_quarter + params.n_band + i];
    }
    return wg_nodes[params.n_radial + i];
}
fn ray_radial_n(band: bool) -> u32 {
    return select(params.n_radial, params.n_band, band);
}

// Rule kind and the pole (u_p, v_p) in unit-disk coordinates.
struct Classified {
    kind: u32,
    up: f32,
    vp: f32,
}

fn classify(s: TractionState) -> Classified {
    var c: Classified;
    let su = s.v_side / s.a;
    let sv = s.v_slip / s.b;
    let w = s.omega_spin;
    c.up = 0.0;
    c.vp = 0.0;
    if (w == 0.0 && su == 0.0 && sv == 0.0) {
        c.kind = RULE_REST;
        return c;
    }
    if (su * su + sv * sv >= FAR_POLE * FAR_POLE * w * w) {
        c.kind = RULE_FAR;
        return c;
    }
    c.up = -su / w;
    c.vp = sv / w;
    if (c.up * c.up + c.vp * c.vp < 1.0) {
        c.kind = RULE_INSIDE;
    } else {
        c.kind = RULE_OUTSIDE;
    }
    return c;
}

// Normalised spin-pole radius, capped at 1e6.
fn spin_pole_radius(s: TractionState) -> f32 {
    let su = s.v_side / s.a;
    let sv = s.v_slip / s.b;
    let num = sqrt(su * su + sv * sv);
    let w = abs(s.omega_spin);
    if (num >= 1e6 * w) {
        return 1e6;
    }
    return num / w;
}

// sqrt(b² sin²φ + a² cos²φ): a unit-disk step's physical length in direction φ
// (physics::traction::ray_scale).
fn ray_scale(s: TractionState, sphi: f32, cphi: f32) -> f32 {
    return sqrt(s.b * s.b * sphi * sphi + s.a * s.a * cphi * cphi);
}

// Add one ray's contribution in direction φ (weight wphi) to the unit-disk integrals and,
// with WITH_RATE, their rates (physics::traction::add_ray).
fn add_ray(acc: TractionRate, s: TractionState, rate: StateRate, up: f32, vp: f32, cphi: f32, sphi: f32, wphi: f32, sv: vec2<f32>, gv: vec4<f32>) -> TractionRate {
    let a = s.a;
    let b = s.b;
    let sg = select(-1.0, 1.0, s.omega_spin >= 0.0);
    let sp = ray_scale(s, sphi, cphi);
    let dx = -b * sphi / sp * sg;
    let dy = a * cphi / sp * sg;
    let lever0 = a * a * up * cphi + b * b * vp * sphi;
    var out = acc;
    out.t += vec3<f32>(wphi * dx * sv.x, wphi * dy * sv.x, wphi * sg / sp * (lever0 * sv.x + sp * sp * sv.y));
    if (WITH_RATE) {
        // δV = c₀ + ρ δω sp sgn(ω) ê along the ray.
        let c0x = rate.v_slip - rate.omega_spin * b * vp;
        let c0y = rate.v_side + rate.omega_spin * a * up;
        let e_c = dx * c0x + dy * c0y;
        let px = c0x - e_c * dx;
        let py = c0y - e_c * dy;
        let spr = abs(s.omega_spin) * sp;
        let k = rate.omega_spin / s.omega_spin - rate.ln_film;
        // gv = (Σ wτ, Σ wg, Σ wgρ, Σ wgρ²).
        let along = e_c * gv.y / spr + k * gv.z;
        let m0 = a * up * py - b * vp * px;
        let m1 = a * cphi * py - b * sphi * px;
        out.dt += wphi * vec3<f32>(
            dx * along + px * gv.x / spr,
            dy * along + py * gv.x / spr,
            sg / sp * (lever0 * along + sp * sp * (e_c * gv.z / spr + k * gv.w)) + (m0 * gv.x + m1 * sv.x) / spr,
        );
    }
    return out;
}

// Radial grading around the Newtonian-to-limiting-shear ring (physics::traction::EdgeMap):
// u = u* + w sinh(μ(2t − 1) − η) clusters Gauss-Legendre nodes at u* with width w.
struct EdgeMap {
    u_star: f32,
    w: f32,
    mu: f32,
    eta: f32,
    is_active: u32,
}

fn edge_identity() -> EdgeMap {
    var m: EdgeMap;
    m.u_star = 0.0;
    m.w = 1.0;
    m.mu = 0.0;
    m.eta = 0.0;
    m.is_active = 0u;
    return m;
}

fn edge_sinh(u_star: f32, w: f32) -> EdgeMap {
    let a0 = asinh(u_star / w);
    let a1 = asinh((1.0 - u_star) / w);
    var m: EdgeMap;
    m.u_star = u_star;
    m.w = w;
    m.mu = 0.5 * (a0 + a1);
    m.eta = 0.5 * (a0 - a1);
    m.is_active = 1u;
    return m;
}

// EdgeMap::on: the map for a ray whose edge slides at v_edge, sqrt(1 − r²) ≈ c_edge·u,
// over u ∈ [0, len].
fn edge_on(d: DesignGpu, s: TractionState, c_edge: f32, v_edge: f32, len: f32) -> EdgeMap {
    let tr = newtonian_transition(d, v_edge, s.film);
    if (tr.exists == 0u) {
        return edge_identity();
    }
    let scale = s.p0 * c_edge * len;
    // Clamped rather than switched off past the ray's end (continuous from ray to ray).
    let u_star = clamp(tr.p_star / scale, 0.0, 1.0);
    return edge_sinh(u_star, clamp(1.0 / (scale * tr.dq_dp), 1e-9, 1.0));
}

// u(t) and du/dt.
fn edge_map(m: EdgeMap, t: f32) -> vec2<f32> {
    if (m.is_active == 0u) {
        return vec2<f32>(t, 1.0);
    }
    let arg = m.mu * (2.0 * t - 1.0) - m.eta;
    return vec2<f32>(clamp(m.u_star + m.w * sinh(arg), 0.0, 1.0), 2.0 * m.w * m.mu * cosh(arg));
}

// Radius of the Newtonian zone around the pole (physics::traction::pole_zone_radius);
// the exp is capped at e^80 (f32), where the f64 path caps at e^700: both mean "huge".
fn pole_zone_radius(d: DesignGpu, s: TractionState, p_pole: f32, speed_per_rho: f32) -> f32 {
    let ln_r = log(limiting_shear_stress(d, p_pole) * s.film) - ln_viscosity(d, p_pole) - log(speed_per_rho);
    return exp(min(ln_r, 80.0));
}

const POLE_ZONE_MIN: f32 = 1e-4;
const ANGLE_WIDTH: f32 = 3.0;


// physics::traction::BAND_WIDTH [rad].
const BAND_WIDTH: f32 = 0.4;
const NO_EDGE: f32 = 1e30;

// physics::traction::core_radius: (r_c, radial width) of the limiting-shear core at speed v.
fn core_radius(d: DesignGpu, s: TractionState, v: f32) -> vec2<f32> {
    if (v <= 0.0) {
        return vec2<f32>(0.0, NO_EDGE);
    }
    let tr = newtonian_transition(d, v, s.film);
    if (tr.exists == 0u) {
        return vec2<f32>(1.0, NO_EDGE);
    }
    if (tr.p_star >= s.p0) {
        return vec2<f32>(0.0, NO_EDGE);
    }
    let q = tr.p_star / s.p0;
    let rc = sqrt((1.0 - q) * (1.0 + q));
    return vec2<f32>(rc, 1.0 / tr.dq_dp * q / (s.p0 * max(rc, 1e-12)));
}

fn ray_sp_at(s: TractionState, phi_far: f32, side: f32, beta: f32) -> f32 {
    let phi = phi_far + side * beta;
    return ray_scale(s, sin(phi), cos(phi));
}

fn tangent_speed(s: TractionState, pm: f32, sp: f32, r: f32) -> f32 {
    return abs(s.omega_spin) * sp * sqrt(max(pm * pm - r * r, 0.0));
}

fn core_g(d: DesignGpu, s: TractionState, pm: f32, sp: f32, r: f32) -> f32 {
    return r - core_radius(d, s, tangent_speed(s, pm, sp, r)).x;
}

// physics::traction::TANGENT_SECANT_STEPS, SKIP_FACTOR, OUTSIDE_BAND_MAX.
const TANGENT_SECANT_STEPS: i32 = 3;
const SKIP_FACTOR: f32 = 8.0;
const OUTSIDE_BAND_MAX: f32 = 1.05;

// One side's second pass of physics::traction::core_tangents: secant steps from r1 with sp at
// that side's first tangent; (β_c, w_β).
fn core_side(d: DesignGpu, s: TractionState, pm: f32, sp: f32, r1: f32) -> vec2<f32> {
    var ra = r1;
    var ga = core_g(d, s, pm, sp, ra);
    var rb = max(r1 * (1.0 - 1e-3), 0.0);
    var gb = core_g(d, s, pm, sp, rb);
    for (var it = 0; it < TANGENT_SECANT_STEPS; it++) {
        if (gb == ga) {
            break;
        }
        let rc = clamp(rb - gb * (rb - ra) / (gb - ga), 0.0, pm);
        ra = rb;
        ga = gb;
        rb = rc;
        gb = core_g(d, s, pm, sp, rb);
    }
    if (rb >= pm) {
        return vec2<f32>(0.5 * PI, NO_EDGE);
    }
    return vec2<f32>(asin(rb / pm), core_radius(d, s, tangent_speed(s, pm, sp, rb)).y / sqrt(pm * pm - rb * rb));
}

// physics::traction::core_tangents: (β_c, w_β) of side −1 in .xy, of side +1 in .zw.
fn core_tangents(d: DesignGpu, s: TractionState, up: f32, vp: f32, skip_above: f32) -> vec4<f32> {
    let pm = sqrt(up * up + vp * vp);
    let none = vec4<f32>(0.5 * PI, NO_EDGE, 0.5 * PI, NO_EDGE);
    if (pm == 0.0) {
        return none;
    }
    let phi_far = atan2(-vp, -up);
    let sp1 = ray_sp_at(s, phi_far, 1.0, 0.5 * PI);
    var lo = 0.0;
    var hi = pm;
    var glo = core_g(d, s, pm, sp1, 0.0);
    var ghi = pm;
    if (glo >= 0.0) {
        return vec4<f32>(0.0, NO_EDGE, 0.0, NO_EDGE);
    }
    // Anderson-Björck to |g| ≤ 1e-6 |P| (physics::cavity::anderson_bjorck, as the CPU).
    var last = 0;
    var r1 = 0.5 * pm;
    for (var it = 0; it < 100; it++) {
        var r = (lo * ghi - hi * glo) / (ghi - glo);
        if (!(r > lo && r < hi)) {
            r = 0.5 * (lo + hi);
        }
        let g = core_g(d, s, pm, sp1, r);
        r1 = r;
        if (abs(g) <= 1e-6 * pm || hi - lo <= 1.2e-7 * (1.0 + r)) {
            break;
        }
        if (g < 0.0) {
            if (last < 0) {
                let m = 1.0 - g / glo;
                ghi *= select(0.5, m, m > 0.0);
            }
            lo = r;
            glo = g;
            last = -1;
        } else {
            if (last > 0) {
                let m = 1.0 - g / ghi;
                glo *= select(0.5, m, m > 0.0);
            }
            hi = r;
            ghi = g;
            last = 1;
        }
    }
    if (r1 >= pm || core_radius(d, s, tangent_speed(s, pm, sp1, r1)).y / sqrt(pm * pm - r1 * r1) > skip_above) {
        return none;
    }
    let beta1 = asin(min(r1 / pm, 1.0));
    let t0 = core_side(d, s, pm, ray_sp_at(s, phi_far, -1.0, beta1), r1);
    let t1 = core_side(d, s, pm, ray_sp_at(s, phi_far, 1.0, beta1), r1);
    return vec4<f32>(t0, t1);
}

// physics::traction::RayFan, ray by ray: the default fan or the band rule.
struct Fan {
    band: bool,
    inside: bool,
    n_rays: u32,
    // The angular set's refinement level (Rule::for_contact).
    level: u32,
    // Default inside fan's angular map; the band rule's maps per side.
    amap: EdgeMap,
    end: f32,
    bc: vec2<f32>,
    bmap0: EdgeMap,
    bmap1: EdgeMap,
}

fn make_fan(d: DesignGpu, s: TractionState, up: f32, vp: f32, inside: bool) -> Fan {
    var f: Fan;
    let pm = sqrt(up * up + vp * vp);
    f.inside = inside;
    f.level = 0u;
    if (params.refine != 0u) {
        let e = max(s.a, s.b) / min(s.a, s.b);
        if (e >= ELONGATION_REFINE_4) {
            f.level = 2u;
        } else if (e >= ELONGATION_REFINE_2) {
            f.level = 1u;
        }
    }
    f.end = PI;
    if (!inside) {
        f.end = asin(min(1.0 / pm, 1.0));
    }
    var tt = vec4<f32>(0.5 * PI, NO_EDGE, 0.5 * PI, NO_EDGE);
    if (inside || pm < OUTSIDE_BAND_MAX) {
        tt = core_tangents(d, s, up, vp, SKIP_FACTOR * BAND_WIDTH);
    }
    let t0 = tt.xy;
    let t1 = tt.zw;
    f.band = (t0.y < BAND_WIDTH && t0.x < f.end) || (t1.y < BAND_WIDTH && t1.x < f.end);
    f.bc = vec2<f32>(min(t0.x, f.end), min(t1.x, f.end));
    f.bmap0 = edge_sinh(0.0, clamp(t0.y / max(f.end - f.bc.x, 1e-30), 1e-9, 1.0));
    f.bmap1 = edge_sinh(0.0, clamp(t1.y / max(f.end - f.bc.y, 1e-30), 1e-9, 1.0));
    f.amap = edge_sinh(0.0, min(ANGLE_WIDTH * sqrt(2.0 * (1.0 - pm)) / PI, 1.0));
    if (f.band) {
        f.n_rays = 4u * level_n_quarter(f.level);
    } else if (inside) {
        f.n_rays = 2u * level_n_half(f.level);
    } else {
        f.n_rays = level_n_angle(f.level);
    }
    return f;
}

// Ray k's offset from the direction to the centre and its angular weight.
fn fan_ray(f: Fan, k: u32) -> vec2<f32> {
    if (f.band) {
        let nq = level_n_quarter(f.level);
        let side_i = k / (2u * nq);
        let side = select(1.0, -1.0, side_i == 0u);
        let rem = k % (2u * nq);
        let j = rem % nq;
        let t = fan_quarter_x(f.level, j);
        let w = fan_quarter_w(f.level, j);
        var bc = f.bc.y;
        var bmap = f.bmap1;
        if (side_i == 0u) {
            bc = f.bc.x;
            bmap = f.bmap0;
        }
        if (rem < nq) {
            return vec2<f32>(side * bc * sin(0.5 * PI * t), w * bc * 0.5 * PI * cos(0.5 * PI * t));
        }
        let span = f.end - bc;
        let vm = edge_map(bmap, t);
        var b = vm.x;
        var db = vm.y;
        if (!f.inside) {
            b = sin(0.5 * PI * vm.x);
            db = 0.5 * PI * cos(0.5 * PI * vm.x) * vm.y;
        }
        return vec2<f32>(side * (bc + span * b), w * span * db);
    }
    if (f.inside) {
        let nh = level_n_half(f.level);
        let side = select(1.0, -1.0, k < nh);
        let ua = edge_map(f.amap, fan_half_x(f.level, k % nh));
        return vec2<f32>(side * PI * (ua.x - 1.0), PI * fan_half_w(f.level, k % nh) * ua.y);
    }
    let chi = PI * (fan_angle_x(f.level, k) - 0.5);
    return vec2<f32>(f.end * sin(chi), PI * fan_angle_w(f.level, k) * f.end * cos(chi));
}

fn pole_rule_inside(d: DesignGpu, s: TractionState, rate: StateRate, up: f32, vp: f32) -> TractionRate {
    var acc = TractionRate(vec3<f32>(0.0), vec3<f32>(0.0));
    let p2 = up * up + vp * vp;
    let one_m_p2 = 1.0 - p2;
    let speed_scale = abs(s.omega_spin);
    let p_pole = s.p0 * sqrt(max(one_m_p2, 0.0));
    let fan = make_fan(d, s, up, vp, true);
    let nr = ray_radial_n(fan.band);
    let phi_c = atan2(-vp, -up);
    // The pole-zone panel is switched on per state (physics::traction, `zone_on`).
    let zone_on = pole_zone_radius(d, s, p_pole, speed_scale * min(s.a, s.b)) > POLE_ZONE_MIN;
    for (var k = 0u; k < fan.n_rays; k++) {
        let ray = fan_ray(fan, k);
        let phi = phi_c + ray.x;
        let wphi = ray.y;
        let sphi = sin(phi);
        let cphi = cos(phi);
        let pd = up * cphi + vp * sphi;
        let sq = sqrt(pd * pd + one_m_p2);
        var rho_max = sq - pd;
        if (pd > 0.0) {
            rho_max = one_m_p2 / (pd + sq);
        }
        let sp = ray_scale(s, sphi, cphi);
        let speed_per_rho = speed_scale * sp;
        // Panel A: the Newtonian zone around the pole.
        let rho_zone = pole_zone_radius(d, s, p_pole, speed_per_rho);
        var sv = vec2<f32>(0.0);
        var gv = vec4<f32>(0.0);
        var u_len = 1.0;
        if (zone_on) {
            // A smooth min(8 ρ_zone, ρ_max / 2).
            let rho_a = 1.0 / (1.0 / (8.0 * rho_zone) + 2.0 / rho_max);
            u_len = sqrt(1.0 - rho_a / rho_max);
            for (var i = 0u; i < nr; i++) {
                let rho = rho_a * ray_radial_x(fan.band, i);
                let root = sqrt(max((rho_max - rho) * (rho + 2.0 * sq - rho_max), 0.0));
                let tg = shear_tau(d, s.p0 * root, speed_per_rho * rho, s.film);
                let wd = ray_radial_w(fan.band, i) * rho_a;
                sv += node_sums(wd, rho, tg);
                if (WITH_RATE) {
                    gv += node_rate_sums(wd, rho, tg);
                }
            }
        }
        // Panel B: ρ = ρ_max (1 − u²), u ∈ [0, u_len], graded at the edge ring.
        let edge = edge_on(d, s, sqrt(2.0 * sq * rho_max), speed_per_rho * rho_max, u_len);
        for (var i = 0u; i < nr; i++) {
            let un = edge_map(edge, ray_radial_x(fan.band, i));
            let u = un.x * u_len;
            let du = un.y * u_len;
            let rho = rho_max * (1.0 - u * u);
            let root = sqrt(max(rho_max * (2.0 * sq - rho_max * u * u), 0.0)) * u;
            let wd = ray_radial_w(fan.band, i) * du * 2.0 * rho_max * u;
            let tg = shear_tau(d, s.p0 * root, speed_per_rho * rho, s.film);
            sv += node_sums(wd, rho, tg);
            if (WITH_RATE) {
                gv += node_rate_sums(wd, rho, tg);
            }
        }
        acc = add_ray(acc, s, rate, up, vp, cphi, sphi, wphi, sv, gv);
    }
    return acc;
}

fn pole_rule_outside(d: DesignGpu, s: TractionState, rate: StateRate, up: f32, vp: f32) -> TractionRate {
    var acc = TractionRate(vec3<f32>(0.0), vec3<f32>(0.0));
    let pm = sqrt(up * up + vp * vp);
    let phi0 = atan2(-vp, -up);
    let speed_scale = abs(s.omega_spin);
    let fan = make_fan(d, s, up, vp, false);
    let nr = ray_radial_n(fan.band);
    for (var c = 0u; c < fan.n_rays; c++) {
        let ray = fan_ray(fan, c);
        let off = ray.x;
        let wphi = ray.y;
        let phi = phi0 + off;
        let sphi = sin(phi);
        let cphi = cos(phi);
        let so = pm * sin(off);
        let half_len = sqrt(max((1.0 - so) * (1.0 + so), 0.0));
        let mid = pm * cos(off);
        let sp = ray_scale(s, sphi, cphi);
        let speed_per_rho = speed_scale * sp;
        var sv = vec2<f32>(0.0);
        var gv = vec4<f32>(0.0);
        // The chord in two halves, each from its own edge.
        for (var end_i = 0u; end_i < 2u; end_i++) {
            let end_sign = select(1.0, -1.0, end_i == 0u);
            let rho_edge = mid + end_sign * half_len;
            let edge = edge_on(d, s, 0.5 * PI * half_len, speed_per_rho * rho_edge, 1.0);
            for (var i = 0u; i < nr; i++) {
                let um = edge_map(edge, ray_radial_x(fan.band, i));
                let th = 0.5 * PI * um.x;
                let st = sin(th);
                let ct = cos(th);
                let rho = mid + end_sign * half_len * ct;
                let wd = 0.5 * PI * ray_radial_w(fan.band, i) * um.y * half_len * st;
                let tg = shear_tau(d, s.p0 * half_len * st, speed_per_rho * rho, s.film);
                sv += node_sums(wd, rho, tg);
                if (WITH_RATE) {
                    gv += node_rate_sums(wd, rho, tg);
                }
            }
        }
        acc = add_ray(acc, s, rate, up, vp, cphi, sphi, wphi, sv, gv);
    }
    return acc;
}

// The far rule sums each ray's nodes on their own, then the rays: one running f32 sum over
// all n_angle × n_radial nodes lost ~sqrt(n) ulp of the total (at the converged states of
// `tcvt validate`'s points: |ΔF_x/F_x| up to 5.6e-5 with the single sum, 1.2e-5 so; a
// compensated sum over the rays on top changed no digit; docs/gpu.md, "Item 3's margin").
fn far_rule(d: DesignGpu, s: TractionState, rate: StateRate) -> TractionRate {
    var acc = vec3<f32>(0.0);
    var dacc = vec3<f32>(0.0);
    let n_psi = params.n_angle;
    let wpsi = 2.0 * PI / f32(n_psi);
    let a = s.a;
    let b = s.b;
    let w = s.omega_spin;
    for (var j = 0u; j < n_psi; j++) {
        let psi = wpsi * (f32(j) + 0.5);
        let sps = sin(psi);
        let cps = cos(psi);
        let vx_e = s.v_slip - w * b * sps;
        let vy_e = s.v_side + w * a * cps;
        let edge = edge_on(d, s, 0.5 * PI, sqrt(vx_e * vx_e + vy_e * vy_e), 1.0);
        var part = vec3<f32>(0.0);
        var dpart = vec3<f32>(0.0);
        for (var i = 0u; i < params.n_radial; i++) {
            // r = cos(πu/2), sqrt(1 − r²) = sin(πu/2): u = 0 at the edge.
            let um = edge_map(edge, node_radial_x(i));
            let th = 0.5 * PI * um.x;
            let root = sin(th);
            let r = cos(th);
            let x = a * r * cps;
            let y = b * r * sps;
            let vx = s.v_slip - w * y;
            let vy = s.v_side + w * x;
            let speed = sqrt(vx * vx + vy * vy);
            // (no `continue`: see the note on loops in shared/cavity.wgsl)
            if (speed > 0.0) {
                let tg = shear_tau(d, s.p0 * root, speed, s.film);
                let tau = tg.x;
                let f = wpsi * 0.5 * PI * node_radial_w(i) * um.y * r * root * tau / speed;
                part += vec3<f32>(f * vx, f * vy, f * (x * vy - y * vx));
                if (WITH_RATE) {
                    // Node by node, as physics::traction::far_rule: d(τ V/|V|).
                    let wn = wpsi * 0.5 * PI * node_radial_w(i) * um.y * r * root / speed;
                    let dvx = rate.v_slip - rate.omega_spin * y;
                    let dvy = rate.v_side + rate.omega_spin * x;
                    let along = ((tg.y - tau) * (vx * dvx + vy * dvy) / (speed * speed) - tg.y * rate.ln_film) * wn;
                    let dtx = along * vx + f * dvx;
                    let dty = along * vy + f * dvy;
                    dpart += vec3<f32>(dtx, dty, x * dty - y * dtx);
                }
            }
        }
        acc += part;
        dacc += dpart;
    }
    return TractionRate(acc, dacc);
}

// F_S, F_SS, M_S on the driven body (vec3(fx, fy, mz)).
fn traction(d: DesignGpu, s: TractionState) -> vec3<f32> {
    return traction_rate(d, s, StateRate(0.0, 0.0, 0.0, 0.0)).t;
}

// traction() and, with WITH_RATE, its rate along `rate` (physics::traction::traction_rate;
// 0 without WITH_RATE).
fn traction_rate(d: DesignGpu, s: TractionState, rate: StateRate) -> TractionRate {
    let c = classify(s);
    var t = TractionRate(vec3<f32>(0.0), vec3<f32>(0.0));
    if (c.kind == RULE_REST) {
        return t;
    } else if (c.kind == RULE_FAR) {
        t = far_rule(d, s, rate);
    } else if (c.kind == RULE_INSIDE) {
        t = pole_rule_inside(d, s, rate, c.up, c.vp);
    } else {
        t = pole_rule_outside(d, s, rate, c.up, c.vp);
    }
    let ab = s.a * s.b;
    return TractionRate(t.t * ab, t.dt * ab);
}
