// Steady state of one cavity in f32, mirror of physics::cavity::solve: bracket and
// Anderson-Björck on s_in (input-disk torque balance), then on s_out (roller balance
// about its axis). Same statuses as physics::Status.

struct ContactOut {
    normal_load: f32,
    a: f32,
    b: f32,
    p0: f32,
    film_thickness: f32,
    spin_pole_r: f32,
    v_slip: f32,
    v_side: f32,
    omega_spin: f32,
    fx: f32,
    fy: f32,
    mz: f32,
    height: f32,
    phi: f32,
    _pad0: f32,
    _pad1: f32,
}

struct CavityOut {
    status: u32,
    evaluations: u32,
    ratio: f32,
    ratio_ideal: f32,
    efficiency: f32,
    cr: f32,
    slip_in: f32,
    slip_out: f32,
    roller_speed: f32,
    output_speed: f32,
    input_torque: f32,
    output_torque: f32,
    input_power: f32,
    output_power: f32,
    loss_slip: f32,
    loss_side_slip: f32,
    loss_spin: f32,
    loss_bearing: f32,
    _pad0: f32,
    _pad1: f32,
    input: ContactOut,
    output: ContactOut,
}

// Slip-independent data of one contact.
struct SetupGpu {
    q: f32,
    a: f32,
    b: f32,
    p0: f32,
    k: f32,
    rx: f32,
    height: f32,
    zx: f32,
    phi: f32,
}

struct SolveCtx {
    r: f32,
    h: f32,
    r_r: f32,
    e_prime: f32,
    omega_e: f32,
    omega_r: f32,
    torque_target: f32,
    drive: f32,
    e: SetupGpu,
    s: SetupGpu,
}

struct Eval {
    st: TractionState,
    tr: vec3<f32>,
}

fn contact_state(d: DesignGpu, ctx: SolveCtx, su: SetupGpu, kin: Kin) -> TractionState {
    var st: TractionState;
    st.a = su.a;
    st.b = su.b;
    st.p0 = su.p0;
    st.film = film_thickness(d, kin.mean_speed, su.rx, su.q, ctx.e_prime, su.k);
    st.v_slip = kin.v_slip;
    st.v_side = kin.v_side;
    st.omega_spin = kin.omega_spin;
    return st;
}

// which = 0: input contact at slip s; 1: output contact at slip s.
fn eval_contact(d: DesignGpu, ctx: SolveCtx, which: u32, s: f32) -> Eval {
    var kin: Kin;
    var su: SetupGpu;
    if (which == 0u) {
        su = ctx.e;
        kin = input_contact(su.height, su.zx, su.phi, ctx.r_r, ctx.h, ctx.r, ctx.omega_e, s);
    } else {
        su = ctx.s;
        kin = output_contact(su.height, su.zx, su.phi, ctx.r_r, ctx.h, ctx.r, ctx.omega_r, s);
    }
    var ev: Eval;
    ev.st = contact_state(d, ctx, su, kin);
    ev.tr = traction(d, ev.st);
    return ev;
}

// The balance whose root is the slip: input-disk torque (which = 0) or roller torque
// about its axis (which = 1). Increasing in s.
fn balance(d: DesignGpu, ctx: SolveCtx, which: u32, s: f32) -> f32 {
    let tr = eval_contact(d, ctx, which, s).tr;
    if (which == 0u) {
        return ctx.e.height * tr.x + tr.z * ctx.e.zx - ctx.torque_target;
    }
    return ctx.r_r * (tr.x * cos(ctx.s.phi) + tr.y * sin(ctx.s.phi)) + ctx.h / ctx.r * tr.z - ctx.drive;
}

struct BracketOut {
    status: u32,
    lo: f32,
    f_lo: f32,
    hi: f32,
    f_hi: f32,
    evals: u32,
}

const S_MAX: f32 = 1.0;
const S_MIN: f32 = -1.0;

// Grow a bracket from s = 0 outward by steps ×4 from 1e-4 (physics::cavity::bracket).
fn bracket(d: DesignGpu, ctx: SolveCtx, which: u32) -> BracketOut {
    var out: BracketOut;
    out.status = STATUS_OK;
    let f0 = balance(d, ctx, which, 0.0);
    out.evals = 1u;
    var step = 1e-4;
    if (f0 >= 0.0) {
        out.hi = 0.0;
        out.f_hi = f0;
        for (var it = 0; it < 64; it++) {
            let s = max(-step, S_MIN);
            let fs = balance(d, ctx, which, s);
            out.evals += 1u;
            if (fs < 0.0) {
                out.lo = s;
                out.f_lo = fs;
                return out;
            }
            if (s <= S_MIN) {
                out.status = STATUS_NOT_CONVERGED;
                return out;
            }
            out.hi = s;
            out.f_hi = fs;
            step *= 4.0;
        }
        out.status = STATUS_NOT_CONVERGED;
        return out;
    }
    out.lo = 0.0;
    out.f_lo = f0;
    for (var it = 0; it < 64; it++) {
        let s = min(step, S_MAX);
        let fs = balance(d, ctx, which, s);
        out.evals += 1u;
        if (fs >= 0.0) {
            out.hi = s;
            out.f_hi = fs;
            return out;
        }
        if (s >= S_MAX) {
            out.status = STATUS_GROSS_SLIP;
            return out;
        }
        out.lo = s;
        out.f_lo = fs;
        step *= 4.0;
    }
    out.status = STATUS_GROSS_SLIP;
    return out;
}

struct RootOut {
    x: f32,
    iters: u32,
    converged: bool,
}

// Anderson-Björck on [lo, hi] (physics::cavity::anderson_bjorck) with f32 tolerances:
// |f| ≤ ftol, or the bracket shrunk to xtol_rel·(1 + |x|).
fn anderson_bjorck(d: DesignGpu, ctx: SolveCtx, which: u32, b: BracketOut, ftol: f32) -> RootOut {
    var lo = b.lo;
    var f_lo = b.f_lo;
    var hi = b.hi;
    var f_hi = b.f_hi;
    var side = 0;
    var out: RootOut;
    for (var it = 0u; it < params.max_iter; it++) {
        var x = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
        if (!(x > lo && x < hi)) {
            x = 0.5 * (lo + hi);
        }
        let fx = balance(d, ctx, which, x);
        if (abs(fx) <= ftol || (hi - lo) <= params.xtol_rel * (1.0 + abs(x))) {
            out.x = x;
            out.iters = it + 1u;
            out.converged = true;
            return out;
        }
        if (fx < 0.0) {
            if (side == -1) {
                let m = 1.0 - fx / f_lo;
                f_hi *= select(0.5, m, m > 0.0);
            }
            lo = x;
            f_lo = fx;
            side = -1;
        } else {
            if (side == 1) {
                let m = 1.0 - fx / f_hi;
                f_lo *= select(0.5, m, m > 0.0);
            }
            hi = x;
            f_hi = fx;
            side = 1;
        }
    }
    out.x = 0.5 * (lo + hi);
    let fx = balance(d, ctx, which, out.x);
    out.iters = params.max_iter + 1u;
    out.converged = abs(fx) <= 1e3 * ftol;
    return out;
}

fn contact_out(su: SetupGpu, ev: Eval) -> ContactOut {
    var c: ContactOut;
    c.normal_load = su.q;
    c.a = ev.st.a;
    c.b = ev.st.b;
    c.p0 = ev.st.p0;
    c.film_thickness = ev.st.film;
    c.spin_pole_r = spin_pole_radius(ev.st);
    c.v_slip = ev.st.v_slip;
    c.v_side = ev.st.v_side;
    c.omega_spin = ev.st.omega_spin;
    c.fx = ev.tr.x;
    c.fy = ev.tr.y;
    c.mz = ev.tr.z;
    c.height = su.height;
    c.phi = su.phi;
    return c;
}

fn make_setup(q: f32, g: ContactGeo, e_prime: f32) -> SetupGpu {
    var su: SetupGpu;
    let hz = hertz(q, g.rx, g.ry, e_prime);
    su.q = q;
    su.a = hz.a;
    su.b = hz.b;
    su.p0 = hz.p0;
    su.k = hz.k;
    su.rx = g.rx;
    su.height = g.height;
    su.zx = g.zx;
    su.phi = g.phi;
    return su;
}

fn solve_cavity(d: DesignGpu, job: JobGpu) -> CavityOut {
    var res: CavityOut;
    let geo = cavity_geometry(d, job.theta, job.alpha, job.beta);
    if (geo.status != STATUS_OK) {
        res.status = STATUS_INFEASIBLE_GEOMETRY;
        return res;
    }
    res.ratio_ideal = geo.ratio_ideal;
    if (job.input_torque <= 0.0 || job.input_speed <= 0.0) {
        res.status = STATUS_NO_LOAD;
        return res;
    }
    let nrc = d.rollers_per_cavity;
    // Loading cam (Eq. 22) and bearing loss (Eq. 23).
    let fa = 2.0 * PI * job.input_torque / d.cam_lead + d.cam_preload;
    let q_e = fa / (nrc * geo.input.sin_delta);
    let q_s = fa / (nrc * geo.output.sin_delta);
    let load = (q_e + q_s) * d.cos_gamma;
    var t_bl = 0.0;
    if (load > 0.0) {
        t_bl = d.bearing_coefficient * pow(load, d.bearing_exponent);
    }
    var ctx: SolveCtx;
    ctx.r = d.cavity_radius;
    ctx.h = d.h;
    ctx.r_r = d.r_r;
    ctx.e_prime = d.e_prime;
    ctx.omega_e = job.input_speed;
    ctx.torque_target = job.input_torque / nrc;
    ctx.e = make_setup(q_e, geo.input, d.e_prime);
    ctx.s = make_setup(q_s, geo.output, d.e_prime);
    var evals = 0u;

    // 1. Input-disk torque balance in s_in.
    let b_in = bracket(d, ctx, 0u);
    evals += b_in.evals;
    if (b_in.status != STATUS_OK) {
        res.status = b_in.status;
        res.evaluations = evals;
        return res;
    }
    let r_in = anderson_bjorck(d, ctx, 0u, b_in, params.ftol_rel * ctx.torque_target);
    evals += r_in.iters;
    let s_in = r_in.x;
    let ev_e = eval_contact(d, ctx, 0u, s_in);
    evals += 1u;
    let omega_r = (1.0 - s_in) * ctx.omega_e * geo.input.height / d.r_r;
    ctx.omega_r = omega_r;

    // 2. Roller balance about its axis in s_out.
    let h_over_r = d.h / d.cavity_radius;
    let tr_e = ev_e.tr;
    ctx.drive = d.r_r * (tr_e.x * cos(geo.input.phi) + tr_e.y * sin(geo.input.phi)) + h_over_r * tr_e.z - t_bl;
    let scale = d.r_r * (abs(tr_e.x) + abs(tr_e.y)) + h_over_r * abs(tr_e.z) + t_bl;
    let b_out = bracket(d, ctx, 1u);
    evals += b_out.evals;
    if (b_out.status != STATUS_OK) {
        res.status = b_out.status;
        res.evaluations = evals;
        return res;
    }
    let r_out = anderson_bjorck(d, ctx, 1u, b_out, params.ftol_rel * scale);
    evals += r_out.iters;
    let s_out = r_out.x;
    let ev_s = eval_contact(d, ctx, 1u, s_out);
    evals += 1u;
    let omega_s = (1.0 - s_out) * omega_r * d.r_r / geo.output.height;
    let tr_s = ev_s.tr;

    let t_in = nrc * (geo.input.height * tr_e.x + tr_e.z * geo.input.zx);
    let t_out = nrc * (geo.output.height * tr_s.x - tr_s.z * geo.output.zx);
    res.slip_in = s_in;
    res.slip_out = s_out;
    res.cr = s_in + s_out - s_in * s_out;
    res.ratio = (1.0 - s_in) * (1.0 - s_out) * res.ratio_ideal;
    res.roller_speed = omega_r;
    res.output_speed = omega_s;
    res.input_torque = t_in;
    res.output_torque = t_out;
    res.input_power = t_in * ctx.omega_e;
    res.output_power = t_out * omega_s;
    res.efficiency = 0.0;
    if (res.input_power > 0.0) {
        res.efficiency = res.output_power / res.input_power;
    }
    res.loss_slip = nrc * (tr_e.x * ev_e.st.v_slip + tr_s.x * ev_s.st.v_slip);
    res.loss_side_slip = nrc * (tr_e.y * ev_e.st.v_side + tr_s.y * ev_s.st.v_side);
    res.loss_spin = nrc * (tr_e.z * ev_e.st.omega_spin + tr_s.z * ev_s.st.omega_spin);
    res.loss_bearing = nrc * t_bl * omega_r;
    res.input = contact_out(ctx.e, ev_e);
    res.output = contact_out(ctx.s, ev_s);
    res.evaluations = evals;
    if (!(r_in.converged && r_out.converged)) {
        res.status = STATUS_NOT_CONVERGED;
    } else if (res.output_power <= 0.0) {
        res.status = STATUS_NO_LOAD;
    } else {
        res.status = STATUS_OK;
    }
    return res;
}
