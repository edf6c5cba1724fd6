// Eq. 17 in f32: the three-case pole-resolving quadrature of physics::traction
// (inside / outside / far), same node counts. Reads the Gauss-Legendre nodes and weights
// on [0, 1] from `rule_nodes` (filled by the CPU in f64 and rounded) and the node counts
// from `params`; both are declared in shared/bindings.wgsl.
// rule_nodes layout: radial_x[n_radial], radial_w[n_radial], angle_x[n_angle], angle_w[n_angle].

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

fn node_radial_x(i: u32) -> f32 {
    return rule_nodes[i];
}
fn node_radial_w(i: u32) -> f32 {
    return rule_nodes[params.n_radial + i];
}
fn node_angle_x(i: u32) -> f32 {
    return rule_nodes[2u * params.n_radial + i];
}
fn node_angle_w(i: u32) -> f32 {
    return rule_nodes[2u * params.n_radial + params.n_angle + i];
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

fn add_ray(acc: vec3<f32>, s: TractionState, up: f32, vp: f32, cphi: f32, sphi: f32, wphi: f32, s0: f32, s1: f32) -> vec3<f32> {
    let a = s.a;
    let b = s.b;
    let sg = select(-1.0, 1.0, s.omega_spin >= 0.0);
    let sp = sqrt(b * b * sphi * sphi + a * a * cphi * cphi);
    let dx = -b * sphi / sp * sg;
    let dy = a * cphi / sp * sg;
    let lever0 = a * a * up * cphi + b * b * vp * sphi;
    return acc + vec3<f32>(wphi * dx * s0, wphi * dy * s0, wphi * sg / sp * (lever0 * s0 + sp * sp * s1));
}

fn pole_rule_inside(d: DesignGpu, s: TractionState, up: f32, vp: f32) -> vec3<f32> {
    var acc = vec3<f32>(0.0);
    let n_phi = params.n_angle;
    let wphi = 2.0 * PI / f32(n_phi);
    let one_m_p2 = 1.0 - (up * up + vp * vp);
    let speed_scale = abs(s.omega_spin);
    for (var j = 0u; j < n_phi; j++) {
        let phi = wphi * (f32(j) + 0.5);
        let sphi = sin(phi);
        let cphi = cos(phi);
        let pd = up * cphi + vp * sphi;
        let sq = sqrt(pd * pd + one_m_p2);
        var rho_max = sq - pd;
        if (pd > 0.0) {
            rho_max = one_m_p2 / (pd + sq);
        }
        let sp = sqrt(s.b * s.b * sphi * sphi + s.a * s.a * cphi * cphi);
        let speed_per_rho = speed_scale * sp;
        var s0 = 0.0;
        var s1 = 0.0;
        for (var i = 0u; i < params.n_radial; i++) {
            let t = node_radial_x(i);
            let w = node_radial_w(i);
            let rho = rho_max * (1.0 - t * t);
            let root = sqrt(max(rho_max * (2.0 * sq - rho_max * t * t), 0.0)) * t;
            let wd = w * 2.0 * rho_max * t;
            let tau = shear_stress(d, s.p0 * root, speed_per_rho * rho, s.film);
            let f = wd * rho * tau;
            s0 += f;
            s1 += f * rho;
        }
        acc = add_ray(acc, s, up, vp, cphi, sphi, wphi, s0, s1);
    }
    return acc;
}

fn pole_rule_outside(d: DesignGpu, s: TractionState, up: f32, vp: f32) -> vec3<f32> {
    var acc = vec3<f32>(0.0);
    let pm = sqrt(up * up + vp * vp);
    let phi0 = atan2(-vp, -up);
    let delta = asin(min(1.0 / pm, 1.0));
    let speed_scale = abs(s.omega_spin);
    for (var c = 0u; c < params.n_angle; c++) {
        let tc = node_angle_x(c);
        let wc = node_angle_w(c);
        let chi = PI * (tc - 0.5);
        let off = delta * sin(chi);
        let wphi = PI * wc * delta * cos(chi);
        let phi = phi0 + off;
        let sphi = sin(phi);
        let cphi = cos(phi);
        let so = pm * sin(off);
        let half_len = sqrt(max((1.0 - so) * (1.0 + so), 0.0));
        let mid = pm * cos(off);
        let sp = sqrt(s.b * s.b * sphi * sphi + s.a * s.a * cphi * cphi);
        let speed_per_rho = speed_scale * sp;
        var s0 = 0.0;
        var s1 = 0.0;
        for (var i = 0u; i < params.n_radial; i++) {
            let th = PI * node_radial_x(i);
            let st = sin(th);
            let ct = cos(th);
            let rho = mid - half_len * ct;
            let wd = PI * node_radial_w(i) * half_len * st;
            let tau = shear_stress(d, s.p0 * half_len * st, speed_per_rho * rho, s.film);
            let f = wd * rho * tau;
            s0 += f;
            s1 += f * rho;
        }
        acc = add_ray(acc, s, up, vp, cphi, sphi, wphi, s0, s1);
    }
    return acc;
}

fn far_rule(d: DesignGpu, s: TractionState) -> vec3<f32> {
    var acc = vec3<f32>(0.0);
    let n_psi = params.n_angle;
    let wpsi = 2.0 * PI / f32(n_psi);
    let a = s.a;
    let b = s.b;
    let w = s.omega_spin;
    for (var j = 0u; j < n_psi; j++) {
        let psi = wpsi * (f32(j) + 0.5);
        let sps = sin(psi);
        let cps = cos(psi);
        for (var i = 0u; i < params.n_radial; i++) {
            let th = 0.5 * PI * node_radial_x(i);
            let r = sin(th);
            let root = cos(th);
            let x = a * r * cps;
            let y = b * r * sps;
            let vx = s.v_slip - w * y;
            let vy = s.v_side + w * x;
            let speed = sqrt(vx * vx + vy * vy);
            if (speed == 0.0) {
                continue;
            }
            let tau = shear_stress(d, s.p0 * root, speed, s.film);
            let f = wpsi * 0.5 * PI * node_radial_w(i) * r * root * tau / speed;
            acc += vec3<f32>(f * vx, f * vy, f * (x * vy - y * vx));
        }
    }
    return acc;
}

// F_S, F_SS, M_S on the driven body (vec3(fx, fy, mz)).
fn traction(d: DesignGpu, s: TractionState) -> vec3<f32> {
    let c = classify(s);
    var t = vec3<f32>(0.0);
    if (c.kind == RULE_REST) {
        return t;
    } else if (c.kind == RULE_FAR) {
        t = far_rule(d, s);
    } else if (c.kind == RULE_INSIDE) {
        t = pole_rule_inside(d, s, c.up, c.vp);
    } else {
        t = pole_rule_outside(d, s, c.up, c.vp);
    }
    return t * (s.a * s.b);
}
