// Steady state of one cavity in f32, mirror of physics::cavity::solve: s_in on the
// input-disk torque balance, then s_out on the roller balance about its axis, each by the
// safeguarded Newton search of physics::cavity::root_newton on the slip-derivative of
// Eq. 17 (Params::search = SEARCH_NEWTON, forward flow; the step pipeline with WITH_RATE, on
// one rule: the coarse first phase is a dispatch of its own whose slips a job carries in
// JobGpu::guess_in/guess_out, batch::GpuSolver::solve), by the guided search of a cold
// physics::cavity::root_from (SEARCH_GUIDED, forward flow) or by a bracket and
// Anderson-Björck (SEARCH_BRACKETED, and reverse flow). Same statuses as physics::Status.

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
    warnings: u32,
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

// +1 in forward flow, −1 in reverse (input torque < 0: the output disk driving).
fn flow_of(ctx: SolveCtx) -> f32 {
    if (ctx.torque_target < 0.0) {
        return -1.0;
    }
    return 1.0;
}

struct Eval {
    st: TractionState,
    tr: vec3<f32>,
    // d tr / ds (WITH_RATE; 0 otherwise).
    dtr: vec3<f32>,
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

// The contact state (kinematics and film, no integral) of contact `which` (0: input,
// 1: output) at slip s.
fn contact_state_at(d: DesignGpu, ctx: SolveCtx, which: u32, s: f32) -> TractionState {
    var kin: Kin;
    var su: SetupGpu;
    if (which == 0u) {
        su = ctx.e;
        kin = input_contact(su.height, su.zx, su.phi, ctx.r_r, ctx.h, ctx.r, ctx.omega_e, s);
    } else {
        su = ctx.s;
        kin = output_contact(su.height, su.zx, su.phi, ctx.r_r, ctx.h, ctx.r, ctx.omega_r, s);
    }
    return contact_state(d, ctx, su, kin);
}

// The rate per unit slip of contact `which`'s state at slip s (physics::cavity::ContactSetup::
// rate): the kinematics are affine in the slip (shared/kinematics.wgsl), their rates taken
// in closed form, and d ln H = FILM_SPEED_EXPONENT · dV_f/V_f with V_f = u (2 − s)/2.
fn state_rate_at(ctx: SolveCtx, which: u32, s: f32) -> StateRate {
    var r: StateRate;
    r.ln_film = -FILM_SPEED_EXPONENT / (2.0 - s);
    if (which == 0u) {
        let u_disk = ctx.e.height * ctx.omega_e;
        r.v_slip = u_disk * cos(ctx.e.phi);
        r.v_side = u_disk * sin(ctx.e.phi);
        r.omega_spin = ctx.omega_e * ctx.e.height / ctx.r_r * ctx.h / ctx.r;
    } else {
        r.v_slip = ctx.r_r * ctx.omega_r;
        r.v_side = 0.0;
        r.omega_spin = -ctx.omega_r * ctx.r_r / ctx.s.height * ctx.s.zx;
    }
    return r;
}

// which = 0: input contact at slip s; 1: output contact at slip s. With WITH_RATE also the
// traction's slip-derivative.
fn eval_contact(d: DesignGpu, ctx: SolveCtx, which: u32, s: f32) -> Eval {
    var ev: Eval;
    ev.st = contact_state_at(d, ctx, which, s);
    let t = traction_rate(d, ev.st, state_rate_at(ctx, which, s));
    ev.tr = t.t;
    ev.dtr = t.dt;
    return ev;
}

// The part of a balance that a contact's traction makes: input-disk torque (which = 0) or
// roller torque about its axis (which = 1); linear in tr, so also the balance's rate from
// the traction's.
fn balance_part(ctx: SolveCtx, which: u32, tr: vec3<f32>) -> f32 {
    if (which == 0u) {
        return ctx.e.height * tr.x + tr.z * ctx.e.zx;
    }
    return ctx.r_r * (tr.x * cos(ctx.s.phi) + tr.y * sin(ctx.s.phi)) + ctx.h / ctx.r * tr.z;
}

// The balance whose root is the slip, from a contact's traction. Increasing in s.
fn balance_of(ctx: SolveCtx, which: u32, tr: vec3<f32>) -> f32 {
    if (which == 0u) {
        return balance_part(ctx, which, tr) - ctx.torque_target;
    }
    return balance_part(ctx, which, tr) - ctx.drive;
}

const S_MAX: f32 = 1.0;
// First guess of a speed slip: a typical EHD operating slip (physics::cavity::SLIP_GUESS).
const SLIP_GUESS: f32 = 5e-3;
const S_MIN: f32 = -1.0;

// Stages of the root search of one balance. Bracketed (physics::cavity::bracket from a
// guess, then physics::cavity::anderson_bjorck): F0, DOWN, UP, AB, AB_LAST. Guided
// (physics::cavity::root_from): G0 (the guess), then G (the loop, one evaluation a pass).
const STAGE_F0: u32 = 0u;
const STAGE_DOWN: u32 = 1u;
const STAGE_UP: u32 = 2u;
const STAGE_AB: u32 = 3u;
const STAGE_AB_LAST: u32 = 4u;
const STAGE_G0: u32 = 5u;
const STAGE_G: u32 = 6u;
// Newton (physics::cavity::root_newton): one evaluation a pass, from the guess on.
const STAGE_N: u32 = 7u;

// Params::search: which search the balances use (gpu::GpuSearch).
const SEARCH_BRACKETED: u32 = 0u;
const SEARCH_GUIDED: u32 = 1u;
const SEARCH_NEWTON: u32 = 2u;

// "Infinite" step lengths and bracket widths (none known yet).
const UNKNOWN: f32 = 3.0e38;

// Which ends of the guided search's bracket are known (Search::have).
const HAVE_LO: u32 = 1u;
const HAVE_HI: u32 = 2u;

// State of the root search of one balance.
struct Search {
    stage: u32,
    step: f32,
    lo: f32,
    f_lo: f32,
    hi: f32,
    f_hi: f32,
    side: i32,
    iter: u32,
    ftol: f32,
    guess: f32,
    // Guided search only: the slip to evaluate next, the bracket ends known (HAVE_*), the
    // last three points (slip, balance; newest p2) and how many there are, the last two
    // step lengths (Brent's safeguard), the last extrapolation step, and the Newton start.
    x: f32,
    have: u32,
    p0: vec2<f32>,
    p1: vec2<f32>,
    p2: vec2<f32>,
    n_pts: u32,
    steps: vec2<f32>,
    last_step: f32,
    rel_slope: f32,
    offset: f32,
    // Newton search only: the previous point (slip, balance, slope) when n_pts ≥ 1, the
    // bracket's width after each of the last two evaluations, whether the last step was a
    // model step (not a safeguard).
    prev: vec3<f32>,
    widths: vec2<f32>,
    modelled: u32,
}

// A search from a first guess: the bracket grows from it, the distance doubling
// (physics::cavity::bracket).
fn search_start(ftol: f32, guess: f32) -> Search {
    var q: Search;
    q.stage = STAGE_F0;
    q.guess = clamp(guess, S_MIN, S_MAX);
    q.step = max(abs(q.guess), 1e-4);
    q.side = 0;
    q.iter = 0u;
    q.ftol = ftol;
    return q;
}

// A model-step search (guided or Newton) from a first guess: the slip is evaluated at once,
// no points yet; `offset` is the load minus the balance (the target).
fn model_start(ftol: f32, guess: f32, offset: f32, stage: u32) -> Search {
    var q = search_start(ftol, guess);
    q.stage = stage;
    q.x = q.guess;
    q.have = 0u;
    q.n_pts = 0u;
    q.offset = offset;
    return q;
}

// A guided search (physics::cavity::root_from) from a first guess, its first step Newton's
// with the slope rel_slope·(f(guess) + offset) (rel_slope ≤ 0: unknown, then 1/guess).
fn guided_start(ftol: f32, guess: f32, rel_slope: f32, offset: f32) -> Search {
    var q = model_start(ftol, guess, offset, STAGE_G0);
    q.rel_slope = rel_slope;
    return q;
}

// A Newton search (physics::cavity::root_newton) from a first guess, the offset for the
// first step's tanh fit.
fn newton_start(ftol: f32, guess: f32, offset: f32) -> Search {
    var q = model_start(ftol, guess, offset, STAGE_N);
    q.steps = vec2<f32>(UNKNOWN, UNKNOWN);
    q.widths = vec2<f32>(UNKNOWN, UNKNOWN);
    q.modelled = 0u;
    return q;
}

// The slip to evaluate next.
fn search_next(q: Search) -> f32 {
    if (q.stage >= STAGE_G0) {
        return q.x;
    }
    if (q.stage == STAGE_F0) {
        return q.guess;
    } else if (q.stage == STAGE_DOWN) {
        return max(q.hi - q.step, S_MIN);
    } else if (q.stage == STAGE_UP) {
        return min(q.lo + q.step, S_MAX);
    } else if (q.stage == STAGE_AB) {
        var x = (q.lo * q.f_hi - q.hi * q.f_lo) / (q.f_hi - q.f_lo);
        if (!(x > q.lo && x < q.hi)) {
            x = 0.5 * (q.lo + q.hi);
        }
        return x;
    }
    return 0.5 * (q.lo + q.hi);
}

const SEARCH_GOING: u32 = 0u;
const SEARCH_ROOT: u32 = 1u;
const SEARCH_ROOT_UNCONVERGED: u32 = 2u;
const SEARCH_GROSS_SLIP: u32 = 3u;
const SEARCH_TOO_LOW: u32 = 4u;
// Guided only: the root is Search::x, the secant root of the last two evaluations (p1, p2),
// not evaluated (physics::cavity::secant_finish).
const SEARCH_ROOT_BETWEEN: u32 = 5u;
// Newton only: the root is Search::x, a model step from the evaluation just taken (its
// predecessor is Search::prev), not evaluated (physics::cavity::Finish::Taylor).
const SEARCH_ROOT_TAYLOR: u32 = 6u;
// Newton only: the bracket (lo, hi) is narrower than xtol_rel·(1 + |x|); the root is the
// secant root between its ends, not evaluated. At a steep balance with a small slip (slopes
// of 1e4 of the load per unit slip) that width still leaves residuals of 1e-4 of the load
// at either end; the CPU's f64 search never stops there.
const SEARCH_ROOT_BRACKET: u32 = 7u;

// Take the balance value f and its slope df at slip s; returns one of SEARCH_*.
fn search_update(q: ptr<function, Search>, s: f32, f: f32, df: f32) -> u32 {
    let stage = (*q).stage;
    // Only the WITH_RATE pipeline runs the Newton search: elsewhere its code is dead.
    if (WITH_RATE && stage == STAGE_N) {
        return newton_update(q, s, f, df);
    }
    if (stage >= STAGE_G0) {
        return guided_update(q, s, f);
    }
    if (stage == STAGE_F0) {
        if (f >= 0.0) {
            (*q).hi = s;
            (*q).f_hi = f;
            (*q).step *= 0.5;
            (*q).stage = STAGE_DOWN;
        } else {
            (*q).lo = s;
            (*q).f_lo = f;
            (*q).stage = STAGE_UP;
        }
        return SEARCH_GOING;
    }
    if (stage == STAGE_DOWN) {
        if (f < 0.0) {
            (*q).lo = s;
            (*q).f_lo = f;
            (*q).stage = STAGE_AB;
            return SEARCH_GOING;
        }
        if (s <= S_MIN) {
            return SEARCH_TOO_LOW;
        }
        (*q).hi = s;
        (*q).f_hi = f;
        (*q).step *= 2.0;
        return SEARCH_GOING;
    }
    if (stage == STAGE_UP) {
        if (f >= 0.0) {
            (*q).hi = s;
            (*q).f_hi = f;
            (*q).stage = STAGE_AB;
            return SEARCH_GOING;
        }
        if (s >= S_MAX) {
            return SEARCH_GROSS_SLIP;
        }
        (*q).lo = s;
        (*q).f_lo = f;
        (*q).step *= 2.0;
        return SEARCH_GOING;
    }
    if (stage == STAGE_AB) {
        (*q).iter += 1u;
        if (abs(f) <= (*q).ftol || ((*q).hi - (*q).lo) <= params.xtol_rel * (1.0 + abs(s))) {
            return SEARCH_ROOT;
        }
        if (f < 0.0) {
            if ((*q).side == -1) {
                let m = 1.0 - f / (*q).f_lo;
                (*q).f_hi *= select(0.5, m, m > 0.0);
            }
            (*q).lo = s;
            (*q).f_lo = f;
            (*q).side = -1;
        } else {
            if ((*q).side == 1) {
                let m = 1.0 - f / (*q).f_hi;
                (*q).f_lo *= select(0.5, m, m > 0.0);
            }
            (*q).hi = s;
            (*q).f_hi = f;
            (*q).side = 1;
        }
        if ((*q).iter >= params.max_iter) {
            (*q).stage = STAGE_AB_LAST;
        }
        return SEARCH_GOING;
    }
    // STAGE_AB_LAST: the midpoint after max_iter, accepted within 1e3·ftol.
    if (abs(f) <= 1e3 * (*q).ftol) {
        return SEARCH_ROOT;
    }
    return SEARCH_ROOT_UNCONVERGED;
}

// The guided search's bracket: lo has f < 0, hi has f ≥ 0 (root_from's `put`).
fn guided_put(q: ptr<function, Search>, x: f32, fx: f32) {
    if (fx < 0.0) {
        (*q).lo = x;
        (*q).f_lo = fx;
        (*q).have |= HAVE_LO;
    } else {
        (*q).hi = x;
        (*q).f_hi = fx;
        (*q).have |= HAVE_HI;
    }
}

fn guided_push(q: ptr<function, Search>, x: f32, fx: f32) {
    (*q).p0 = (*q).p1;
    (*q).p1 = (*q).p2;
    (*q).p2 = vec2<f32>(x, fx);
    (*q).n_pts = min((*q).n_pts + 1u, 3u);
}

// The slope of a secant through the last two points, or through the bracket's ends when
// those do not give a positive one; 0 when neither does (physics::cavity::secant_slope).
fn secant_slope(q: Search) -> f32 {
    if (q.n_pts >= 2u && q.p2.x != q.p1.x) {
        let s = (q.p2.y - q.p1.y) / (q.p2.x - q.p1.x);
        if (s > 0.0) {
            return s;
        }
    }
    if (q.have == (HAVE_LO | HAVE_HI) && q.hi != q.lo) {
        let s = (q.f_hi - q.f_lo) / (q.hi - q.lo);
        if (s > 0.0) {
            return s;
        }
    }
    return 0.0;
}

// The secant root c of the last two points when the linear interpolant's estimated error
// there is under a tenth of ftol and c lies inside the bracket (where there is one): (c, 1);
// (0, 0) otherwise (physics::cavity::secant_finish).
fn secant_finish(q: Search) -> vec2<f32> {
    let x0 = q.p0.x;
    let x1 = q.p1.x;
    let x2 = q.p2.x;
    let f0 = q.p0.y;
    let f1 = q.p1.y;
    let f2 = q.p2.y;
    if (q.n_pts < 3u || x0 == x1 || x1 == x2 || x0 == x2 || f1 == f2) {
        return vec2<f32>(0.0, 0.0);
    }
    let c = x2 - f2 * (x2 - x1) / (f2 - f1);
    let d2 = ((f2 - f1) / (x2 - x1) - (f1 - f0) / (x1 - x0)) / (x2 - x0);
    let err = abs(d2 * (c - x1) * (c - x2));
    var inside = true;
    if (q.have == (HAVE_LO | HAVE_HI)) {
        inside = c >= min(q.lo, q.hi) && c <= max(q.lo, q.hi);
    }
    if (err <= 0.1 * q.ftol && inside) {
        return vec2<f32>(c, 1.0);
    }
    return vec2<f32>(0.0, 0.0);
}

// Inverse quadratic interpolation through the last three points (the secant through the last
// two when the values are not distinct): (x, 1); (0, 0) when neither is defined
// (physics::cavity::interpolate).
fn interpolate(q: Search) -> vec2<f32> {
    let x0 = q.p0.x;
    let x1 = q.p1.x;
    let x2 = q.p2.x;
    let f0 = q.p0.y;
    let f1 = q.p1.y;
    let f2 = q.p2.y;
    if (q.n_pts >= 3u && f0 != f1 && f0 != f2 && f1 != f2) {
        let c = x0 * f1 * f2 / ((f0 - f1) * (f0 - f2)) + x1 * f0 * f2 / ((f1 - f0) * (f1 - f2))
            + x2 * f0 * f1 / ((f2 - f0) * (f2 - f1));
        return vec2<f32>(c, 1.0);
    }
    if (q.n_pts >= 2u && f1 != f2) {
        return vec2<f32>(x2 - f2 * (x2 - x1) / (f2 - f1), 1.0);
    }
    return vec2<f32>(0.0, 0.0);
}

// One evaluation of the guided search (physics::cavity::root_from): the guess (STAGE_G0,
// then the first, Newton step) or one pass of its loop (STAGE_G). Stops as the bracketed
// search does in f32: |f| ≤ ftol, or a bracket narrower than xtol_rel·(1 + |x|).
// Brent's safeguard (physics::cavity::safeguarded) on the bracket [a, b] (f of opposite
// signs there): the candidate `c` where `usable`, else the secant between the ends; a
// bisection where that leaves the bracket or does not shrink the step to under half the
// one before last (`last_step`).
fn safeguarded(c0: f32, usable: bool, a: f32, fa: f32, b: f32, fb: f32, x: f32, last_step: f32) -> f32 {
    let l = min(a, b);
    let h = max(a, b);
    var c = c0;
    if (!usable || !(c > l && c < h)) {
        c = (a * fb - b * fa) / (fb - fa);
    }
    if (!(c > l && c < h) || abs(c - x) >= 0.5 * last_step) {
        c = 0.5 * (l + h);
    }
    return c;
}

// Not bracketed yet, the search heading `up` (f < 0) from x: the end it reports at the
// slip limits, SEARCH_GOING otherwise.
fn unbracketed_end(up: bool, x: f32) -> u32 {
    if (up && x >= S_MAX) {
        return SEARCH_GROSS_SLIP;
    }
    if (!up && x <= S_MIN) {
        return SEARCH_TOO_LOW;
    }
    return SEARCH_GOING;
}

fn guided_update(q: ptr<function, Search>, x: f32, fx: f32) -> u32 {
    guided_put(q, x, fx);
    guided_push(q, x, fx);
    if (abs(fx) <= (*q).ftol) {
        return SEARCH_ROOT;
    }
    if ((*q).stage == STAGE_G0) {
        // First step: Newton with the relative slope (1/x0 when none is known).
        let x0 = x;
        let f0 = fx;
        let load = f0 + (*q).offset;
        var sigma = 0.0;
        if ((*q).rel_slope > 0.0) {
            sigma = (*q).rel_slope;
        } else if (x0 > 0.0) {
            sigma = 1.0 / x0;
        }
        let slope0 = sigma * load;
        var x1: f32;
        if (slope0 > 0.0) {
            x1 = x0 - f0 / slope0;
        } else if (f0 < 0.0) {
            x1 = x0 + max(abs(x0), 1e-4);
        } else {
            x1 = x0 - max(abs(x0), 1e-4);
        }
        var xn = clamp(x1, S_MIN, S_MAX);
        if (xn == x0) {
            xn = select(S_MIN, S_MAX, f0 < 0.0);
        }
        (*q).last_step = abs(xn - x0);
        (*q).steps = vec2<f32>(3.0e38, (*q).last_step);
        (*q).x = xn;
        (*q).stage = STAGE_G;
        return SEARCH_GOING;
    }
    (*q).iter += 1u;
    let fin = secant_finish(*q);
    if (fin.y != 0.0) {
        (*q).x = fin.x;
        return SEARCH_ROOT_BETWEEN;
    }
    var next: f32;
    if ((*q).have == (HAVE_LO | HAVE_HI)) {
        let a = (*q).lo;
        let fa = (*q).f_lo;
        let b = (*q).hi;
        let fb = (*q).f_hi;
        if (abs(b - a) <= params.xtol_rel * (1.0 + abs(x))) {
            return SEARCH_ROOT;
        }
        let ip = interpolate(*q);
        next = safeguarded(ip.x, ip.y != 0.0, a, fa, b, fb, x, (*q).steps.x);
    } else {
        // Not bracketed: f has one sign at every point so far.
        let up = fx < 0.0;
        let end = unbracketed_end(up, x);
        if (end != SEARCH_GOING) {
            return end;
        }
        let xp = (*q).p1.x;
        let fp = (*q).p1.y;
        var step = 2.0 * (*q).last_step;
        if (x != xp) {
            let sl = (fx - fp) / (x - xp);
            if (sl > 0.0) {
                step = abs(-fx / sl);
            }
        }
        step = max(min(step, 8.0 * (*q).last_step), params.xtol_rel * (1.0 + abs(x)));
        (*q).last_step = step;
        if (up) {
            next = min(x + step, S_MAX);
        } else {
            next = max(x - step, S_MIN);
        }
    }
    (*q).steps = vec2<f32>((*q).steps.y, abs(next - x));
    (*q).x = next;
    if ((*q).iter >= params.max_iter) {
        return SEARCH_ROOT_UNCONVERGED;
    }
    return SEARCH_GOING;
}

// sinh v for v ≥ 0 without cancellation at small v (WGSL's sinh is (eᵛ − e⁻ᵛ)/2).
fn sinh_pos(v: f32) -> f32 {
    let em = expm1_f32(v);
    return 0.5 * (em + em / (em + 1.0));
}

// The first step of a Newton search from x0 with balance f0 and slope d0 > 0, the load
// f0 + offset (physics::cavity::first_step): where the load curve bends down as a traction
// curve does (0 < d0·x0/F0 < 1), the root of the saturating curve F = A tanh(Bs) through the
// origin that matches F0 and its slope at x0; a Newton step otherwise, or where the fit's
// capacity does not reach the target. In f32 the fit starts at r < 1 − 1e-4 (the CPU's
// 1 − 1e-9 rounds to 1; nearer 1 the curve is a line and the fit is Newton's step anyway).
fn first_step(x0: f32, f0: f32, d0: f32, offset: f32) -> f32 {
    let newton = -f0 / d0;
    let load = f0 + offset;
    let r = d0 * x0 / load;
    if (!(x0 > 0.0 && offset > 0.0 && load > 0.0 && r > 1e-6 && r < 1.0 - 1e-4)) {
        return newton;
    }
    // v/sinh(v) = r for v = 2Bx0 > 0: Newton on ln v − ln sinh v = ln r from the small-v
    // expansion (decreasing and convex in v: the iterates approach from below).
    var v = sqrt(6.0 * (1.0 - r));
    let ln_r = log(r);
    for (var it = 0; it < 20; it++) {
        let phi = log(v / sinh_pos(v)) - ln_r;
        // 1/v − coth v: its series below 0.5 (the difference cancels in f32), else with
        // coth v = (e^{2v} + 1)/(e^{2v} − 1).
        let v2 = v * v;
        var dphi = v * (-1.0 / 3.0 + v2 * (1.0 / 45.0 - v2 * (2.0 / 945.0)));
        if (v >= 0.5) {
            let em = expm1_f32(2.0 * v);
            dphi = 1.0 / v - (em + 2.0) / em;
        }
        let dv = -phi / dphi;
        v += dv;
        if (!(v > 0.0) || abs(dv) <= 1e-6 * v) {
            break;
        }
    }
    let u = 0.5 * v;
    if (!(u > 0.0 && u < 40.0)) {
        return newton;
    }
    let e2u = expm1_f32(v);
    let capacity = load * (e2u + 2.0) / e2u;
    let q = offset / capacity;
    if (q >= 1.0) {
        return newton;
    }
    let root = atanh(q) / (u / x0);
    if (abs(root) < UNKNOWN) {
        return root - x0;
    }
    return newton;
}

// The step δ of the quadratic model f + mδ + ½cδ² = 0 nearest to 0 (a Newton step with
// slope m where the model has no real root; physics::cavity::step_quadratic). m > 0.
fn step_quadratic(f: f32, m: f32, c: f32) -> f32 {
    let disc = m * m - 2.0 * c * f;
    if (disc >= 0.0 && abs(c) < UNKNOWN) {
        return -2.0 * f / (m + sqrt(disc));
    }
    return -f / m;
}

// One evaluation (x, f(x), f′(x)) of the Newton search (physics::cavity::root_newton, its
// steps, safeguards and tests; docs/gpu.md): the first step fits a tanh to the load, later
// ones solve the quadratic model through the last two points; unbracketed, a step away from
// the root doubles the last one; bracketed, a step that leaves the bracket or does not halve
// the step before last is regula falsi or bisection, and two evaluations that did not halve
// the bracket bisect it. Stops as the other searches do in f32 (|f| ≤ ftol, a bracket under
// xtol_rel·(1 + |x|)), or without evaluating the next point (SEARCH_ROOT_TAYLOR) when two
// model steps in a row contracted the balance and the next residual, predicted from the last
// contraction and the model slope's mismatch, is under a tenth of ftol.
fn newton_update(q: ptr<function, Search>, x: f32, fx: f32, dx: f32) -> u32 {
    guided_put(q, x, fx);
    // The model's slope at x (consistent with f once two points are known) and its step.
    var m = dx;
    var model = 0.0;
    var have_model = false;
    let has_prev = (*q).n_pts >= 1u;
    let xp = (*q).prev.x;
    let fp = (*q).prev.y;
    let dp = (*q).prev.z;
    if (has_prev && x != xp) {
        let c = (dx - dp) / (x - xp);
        m = (fx - fp) / (x - xp) + 0.5 * (dx - dp);
        if (m > 0.0) {
            model = step_quadratic(fx, m, c);
            have_model = true;
        }
    } else if (!has_prev && dx > 0.0) {
        model = first_step(x, fx, dx, (*q).offset);
        have_model = true;
    }
    if (abs(fx) <= (*q).ftol) {
        return SEARCH_ROOT;
    }
    let newton = x + model;
    let ok = have_model && abs(newton) < UNKNOWN;
    var next: f32;
    if ((*q).have == (HAVE_LO | HAVE_HI)) {
        let a = (*q).lo;
        let fa = (*q).f_lo;
        let b = (*q).hi;
        let fb = (*q).f_hi;
        let l = min(a, b);
        let h = max(a, b);
        if (h - l <= params.xtol_rel * (1.0 + abs(x))) {
            return SEARCH_ROOT_BRACKET;
        }
        let w = h - l;
        if (w > 0.5 * (*q).widths.x) {
            // Two evaluations did not halve the bracket: bisect.
            next = 0.5 * (l + h);
        } else {
            next = safeguarded(newton, ok, a, fa, b, fb, x, (*q).steps.x);
        }
        (*q).widths = vec2<f32>((*q).widths.y, w);
    } else {
        let up = fx < 0.0;
        let end = unbracketed_end(up, x);
        if (end != SEARCH_GOING) {
            return end;
        }
        let towards = ok && select((newton < x), (newton > x), up);
        var c = newton;
        if (!towards) {
            var grow = max(abs(x), 1e-4);
            if ((*q).steps.y < UNKNOWN) {
                grow = 2.0 * (*q).steps.y;
            }
            c = select(x - grow, x + grow, up);
        }
        c = clamp(c, S_MIN, S_MAX);
        if (c == x) {
            c = select(S_MIN, S_MAX, up);
        }
        next = c;
    }
    let is_model = ok && next == newton;
    if (is_model && (*q).modelled != 0u && has_prev) {
        let contraction = abs(fx / fp);
        let eps = abs((m - dx) / m);
        if (contraction < 0.5 && max(contraction * contraction, eps) * abs(fx) <= 0.1 * (*q).ftol) {
            (*q).x = next;
            return SEARCH_ROOT_TAYLOR;
        }
    }
    (*q).steps = vec2<f32>((*q).steps.y, abs(next - x));
    (*q).prev = vec3<f32>(x, fx, dx);
    (*q).n_pts = 1u;
    (*q).modelled = select(0u, 1u, is_model);
    (*q).x = next;
    (*q).iter += 1u;
    if ((*q).iter > params.max_iter) {
        return SEARCH_ROOT_UNCONVERGED;
    }
    return SEARCH_GOING;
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

// Per-job solver state kept in a storage buffer between passes. The solve runs as one
// dispatch of cavity_init, repeated dispatches of cavity_step (one traction evaluation per
// job and pass), and one of cavity_finish (kernel entry `main`). A single-dispatch loop
// over the whole search was tried first: on lavapipe (Mesa 22.3.6) loops that followed it
// ran a single iteration, silently zeroing the output contact's integrals.
struct CavityState {
    ctx: SolveCtx,
    q: Search,
    which: u32,
    status: u32,
    running: u32,
    evals: u32,
    converged: u32,
    s_in: f32,
    s_out: f32,
    t_bl: f32,
    ratio_ideal: f32,
    ev_e: Eval,
    ev_s: Eval,
    // The traction of the last evaluation (the secant finish interpolates from it) and its
    // rate (the Newton search's Taylor finish steps from the last two).
    tr_last: vec3<f32>,
    dtr_last: vec3<f32>,
    // The Newton search's traction at the ends of its bracket (Search::lo, Search::hi).
    tr_lo: vec3<f32>,
    tr_hi: vec3<f32>,
    // The job's output-balance guess (JobGpu::guess_out; 0: none).
    guess_out: f32,
}

fn cavity_init(d: DesignGpu, job: JobGpu) -> CavityState {
    var st: CavityState;
    st.running = 0u;
    st.status = STATUS_OK;
    let geo = cavity_geometry(d, job.theta, job.alpha, job.beta);
    if (geo.status != STATUS_OK) {
        st.status = STATUS_INFEASIBLE_GEOMETRY;
        return st;
    }
    st.ratio_ideal = geo.ratio_ideal;
    // A negative torque is reverse power flow (the output disk driving); zero is no load.
    if (job.input_torque == 0.0 || job.input_speed <= 0.0) {
        st.status = STATUS_NO_LOAD;
        return st;
    }
    let nrc = d.rollers_per_cavity;
    // Loading cam (Eq. 22) and bearing loss (Eq. 23).
    // Bidirectional cam: it clamps on |T| (physics::cam::axial_force).
    let fa = 2.0 * PI * abs(job.input_torque) / d.cam_lead + d.cam_preload;
    let q_e = fa / (nrc * geo.input.sin_delta);
    let q_s = fa / (nrc * geo.output.sin_delta);
    let load = (q_e + q_s) * d.cos_gamma;
    st.t_bl = 0.0;
    if (load > 0.0) {
        st.t_bl = d.bearing_coefficient * pow(load, d.bearing_exponent);
    }
    st.ctx.r = d.cavity_radius;
    st.ctx.h = d.h;
    st.ctx.r_r = d.r_r;
    st.ctx.e_prime = d.e_prime;
    st.ctx.omega_e = job.input_speed;
    st.ctx.torque_target = job.input_torque / nrc;
    st.ctx.e = make_setup(q_e, geo.input, d.e_prime);
    st.ctx.s = make_setup(q_s, geo.output, d.e_prime);
    st.which = 0u;
    // A coarse pass's slips start the balances where the job carries them (forward flow).
    var guess_in = flow_of(st.ctx) * SLIP_GUESS;
    st.guess_out = 0.0;
    if (job.guess_in != 0.0 && st.ctx.torque_target > 0.0) {
        guess_in = job.guess_in;
        st.guess_out = job.guess_out;
    }
    st.q = balance_start(st.ctx, params.ftol_rel * abs(st.ctx.torque_target), guess_in, 0.0, st.ctx.torque_target);
    st.converged = 1u;
    st.evals = 0u;
    st.running = 1u;
    return st;
}

// The search of a balance from its guess: Newton, guided or bracketed (Params::search). As
// on the CPU (physics::cavity::solve_from), reverse flow keeps the bracketed search.
fn balance_start(ctx: SolveCtx, ftol: f32, guess: f32, rel_slope: f32, offset: f32) -> Search {
    if (ctx.torque_target > 0.0) {
        if (params.search == SEARCH_NEWTON) {
            return newton_start(ftol, guess, offset);
        }
        if (params.search == SEARCH_GUIDED) {
            return guided_start(ftol, guess, rel_slope, offset);
        }
    }
    return search_start(ftol, guess);
}

// One traction evaluation of the running search: s_in on the input-disk torque balance
// (which = 0), then s_out on the roller balance about its axis (which = 1).
// The step is in two halves so that little is live across the integral (shaders/cavity.wgsl
// `step_main` evaluates between them; the state is read whole only after the integral): the
// slip to evaluate next, then (cavity_step) the search's update with that evaluation.
fn cavity_step_slip(q: Search) -> f32 {
    return search_next(q);
}

fn cavity_step(d: DesignGpu, st: ptr<function, CavityState>, s_eval: f32, ev_eval: Eval) {
    if ((*st).running == 0u) {
        return;
    }
    let which = (*st).which;
    let ctx = (*st).ctx;
    var q = (*st).q;
    var s = s_eval;
    var ev = ev_eval;
    (*st).evals += 1u;
    let f = balance_of(ctx, which, ev.tr);
    let code = search_update(&q, s, f, balance_part(ctx, which, ev.dtr));
    if (q.stage == STAGE_N) {
        // The bracket's ends as guided_put sets them.
        if (f < 0.0) {
            (*st).tr_lo = ev.tr;
        } else {
            (*st).tr_hi = ev.tr;
        }
    }
    (*st).q = q;
    let tr_prev = (*st).tr_last;
    let dtr_prev = (*st).dtr_last;
    (*st).tr_last = ev.tr;
    (*st).dtr_last = ev.dtr;
    // Past the slip in the direction of flow the traction cannot carry the demand (gross
    // slip); the other way nothing brings the balance down (physics::cavity::BracketError).
    let flow = flow_of(ctx);
    if (code == SEARCH_GROSS_SLIP || code == SEARCH_TOO_LOW) {
        if ((code == SEARCH_GROSS_SLIP) == (flow > 0.0)) {
            (*st).status = STATUS_GROSS_SLIP;
        } else {
            (*st).status = STATUS_NOT_CONVERGED;
        }
        (*st).running = 0u;
    } else if (code != SEARCH_GOING) {
        if (code == SEARCH_ROOT_UNCONVERGED) {
            (*st).converged = 0u;
        }
        if (code == SEARCH_ROOT_BETWEEN) {
            // The secant root of the last two evaluations: the contact state there (no
            // integral), the traction interpolated linearly between them (Recent::recall).
            let a = q.p1.x;
            let b = q.p2.x;
            s = q.x;
            let w = (s - a) / (b - a);
            let tr = tr_prev + w * (ev.tr - tr_prev);
            ev.st = contact_state_at(d, ctx, which, s);
            ev.tr = tr;
        }
        if (code == SEARCH_ROOT_BRACKET) {
            // The secant root between the bracket's ends, the traction interpolated linearly
            // between theirs (as the guided search's secant finish).
            let w = clamp(-q.f_lo / (q.f_hi - q.f_lo), 0.0, 1.0);
            s = q.lo + w * (q.hi - q.lo);
            ev.tr = (*st).tr_lo + w * ((*st).tr_hi - (*st).tr_lo);
            ev.st = contact_state_at(d, ctx, which, s);
        }
        if (code == SEARCH_ROOT_TAYLOR) {
            // A model step from the last evaluation (b) past the one before it (a): the
            // contact state there (no integral), the traction stepped along the rate
            // consistent with the two, the secant plus half the change of their rates
            // (Recent::recall).
            let a = q.prev.x;
            let b = s;
            s = q.x;
            let rate = (ev.tr - tr_prev) / (b - a) + 0.5 * (ev.dtr - dtr_prev);
            ev.tr = ev.tr + rate * (s - b);
            ev.st = contact_state_at(d, ctx, which, s);
        }
        if (which == 0u) {
            (*st).s_in = s;
            (*st).ev_e = ev;
            let omega_r = (1.0 - s) * ctx.omega_e * ctx.e.height / d.r_r;
            let h_over_r = d.h / d.cavity_radius;
            let tr_e = ev.tr;
            let t_bl = (*st).t_bl;
            let drive = d.r_r * (tr_e.x * cos(ctx.e.phi) + tr_e.y * sin(ctx.e.phi)) + h_over_r * tr_e.z - t_bl;
            (*st).ctx.omega_r = omega_r;
            (*st).ctx.drive = drive;
            let scale = d.r_r * (abs(tr_e.x) + abs(tr_e.y)) + h_over_r * abs(tr_e.z) + t_bl;
            (*st).which = 1u;
            // Both contacts carry about the same traction: s_in (and the input balance's
            // relative slope) is the output's best guess.
            var guess = flow * SLIP_GUESS;
            var rel_slope = 0.0;
            if (flow * s > 1e-4 && flow * s < 0.5) {
                guess = s;
                rel_slope = secant_slope(q) / ctx.torque_target;
            }
            if ((*st).guess_out != 0.0) {
                guess = (*st).guess_out;
            }
            (*st).q = balance_start((*st).ctx, params.ftol_rel * scale, guess, rel_slope, drive);
        } else {
            (*st).s_out = s;
            (*st).ev_s = ev;
            (*st).running = 0u;
        }
    }
    if ((*st).running == 1u && (*st).evals >= 2u * (params.max_iter + 80u)) {
        (*st).status = STATUS_NOT_CONVERGED;
        (*st).running = 0u;
    }
}

fn cavity_finish(d: DesignGpu, st: CavityState) -> CavityOut {
    var res: CavityOut;
    res.ratio_ideal = st.ratio_ideal;
    res.evaluations = st.evals;
    res.status = st.status;
    if (st.running != 0u) {
        res.status = STATUS_NOT_CONVERGED;
    }
    if (res.status != STATUS_OK) {
        return res;
    }
    let nrc = d.rollers_per_cavity;
    let ctx = st.ctx;
    let s_in = st.s_in;
    let s_out = st.s_out;
    let ev_e = st.ev_e;
    let ev_s = st.ev_s;
    let tr_e = ev_e.tr;
    let tr_s = ev_s.tr;
    let omega_r = ctx.omega_r;
    let omega_s = (1.0 - s_out) * omega_r * d.r_r / ctx.s.height;
    let t_bl = st.t_bl;
    let t_in = nrc * (ctx.e.height * tr_e.x + tr_e.z * ctx.e.zx);
    let t_out = nrc * (ctx.s.height * tr_s.x - tr_s.z * ctx.s.zx);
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
    // Power out over power in, in the direction of flow.
    let flow = flow_of(ctx);
    res.efficiency = 0.0;
    if (flow > 0.0 && res.input_power > 0.0) {
        res.efficiency = res.output_power / res.input_power;
    } else if (flow < 0.0 && res.output_power < 0.0 && res.input_power < 0.0) {
        res.efficiency = res.input_power / res.output_power;
    }
    res.loss_slip = nrc * (tr_e.x * ev_e.st.v_slip + tr_s.x * ev_s.st.v_slip);
    res.loss_side_slip = nrc * (tr_e.y * ev_e.st.v_side + tr_s.y * ev_s.st.v_side);
    res.loss_spin = nrc * (tr_e.z * ev_e.st.omega_spin + tr_s.z * ev_s.st.omega_spin);
    res.loss_bearing = nrc * t_bl * omega_r;
    res.input = contact_out(ctx.e, ev_e);
    res.output = contact_out(ctx.s, ev_s);
    if (st.converged == 0u) {
        res.status = STATUS_NOT_CONVERGED;
    } else if (flow * res.output_power <= 0.0) {
        res.status = STATUS_NO_LOAD;
    } else {
        res.status = STATUS_OK;
    }
    return res;
}
