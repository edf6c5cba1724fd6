// Traction fluid in f32, mirror of physics::lubricant. Roelands in log form; the only exp
// taken of a log-viscosity is guarded (ln_x ≤ 4 in shear_stress, ≤ 80 in viscosity_guarded).

fn limiting_shear_stress(d: DesignGpu, p: f32) -> f32 {
    return d.tau_l0 + d.zeta * p;
}

// ln η = ln η∞ + (1 + p/cp)^z1 · ln(η0/η∞)
fn ln_viscosity(d: DesignGpu, p: f32) -> f32 {
    return d.ln_eta_inf + pow(1.0 + p / d.cp, d.z1) * d.ln_eta_ratio;
}

// η with the exp overflow guarded (f32 max ≈ 3.4e38 = e^88.7).
fn viscosity_guarded(d: DesignGpu, p: f32) -> f32 {
    return exp(min(ln_viscosity(d, p), 80.0));
}

// H ∝ |V_f|^0.67 (physics::lubricant::FILM_SPEED_EXPONENT, Eq. 20).
const FILM_SPEED_EXPONENT: f32 = 0.67;

fn film_thickness(d: DesignGpu, vf: f32, rx: f32, q: f32, e_prime: f32, k: f32) -> f32 {
    let u = abs(vf) * d.eta0 / (e_prime * rx);
    let g = e_prime * d.pressure_viscosity;
    let w = q / (e_prime * rx * rx);
    return 2.69 * rx * pow(u, FILM_SPEED_EXPONENT) * pow(g, 0.53) * pow(w, -0.067) * (1.0 - 0.61 * exp(-0.73 * k));
}

// τ = τ_L (1 − exp(−η|V|/(τ_L H))) in log form.
fn shear_stress(d: DesignGpu, p: f32, v: f32, h: f32) -> f32 {
    let tau_l = limiting_shear_stress(d, p);
    if (v <= 0.0 || tau_l <= 0.0) {
        return 0.0;
    }
    let ln_x = ln_viscosity(d, p) + log(v) - log(tau_l * h);
    if (ln_x > 4.0) {
        return tau_l;
    }
    return -tau_l * expm1_f32(-exp(ln_x));
}

// (τ, g) with g = ∂τ/∂ln|V| = τ_L x e^(−x) (= −∂τ/∂ln H), x = η|V|/(τ_L H), from the same
// expm1 as τ; 0 where τ is saturated (physics::lubricant::Rheology::shear_stress_rate).
// shear_stress stays a function of its own: on lavapipe the plain integral built on this
// one ran 1.6x slower, even with g unused.
fn shear_stress_rate(d: DesignGpu, p: f32, v: f32, h: f32) -> vec2<f32> {
    let tau_l = limiting_shear_stress(d, p);
    if (v <= 0.0 || tau_l <= 0.0) {
        return vec2<f32>(0.0, 0.0);
    }
    let ln_x = ln_viscosity(d, p) + log(v) - log(tau_l * h);
    if (ln_x > 4.0) {
        return vec2<f32>(tau_l, 0.0);
    }
    let x = exp(ln_x);
    let em = expm1_f32(-x);
    return vec2<f32>(-tau_l * em, tau_l * x * (1.0 + em));
}

// Where the film turns from Newtonian to limiting shear (physics::lubricant::newtonian_transition):
// p* with η(p)|V|/(τ_L(p) H) = 1, and dq/dp of q = ln x there.
struct Transition {
    exists: u32,
    p_star: f32,
    dq_dp: f32,
}

fn newtonian_transition(d: DesignGpu, v: f32, h: f32) -> Transition {
    var t: Transition;
    t.exists = 0u;
    t.p_star = 0.0;
    t.dq_dp = 0.0;
    if (v <= 0.0) {
        return t;
    }
    let big_l = d.ln_eta_ratio;
    var p = 0.0;
    for (var i = 0; i < 3; i++) {
        let z = (log(limiting_shear_stress(d, p) * h / v) - d.ln_eta_inf) / big_l;
        if (z <= 1.0) {
            return t;
        }
        p = d.cp * (pow(z, 1.0 / d.z1) - 1.0);
    }
    let dq = d.z1 * big_l * pow(1.0 + p / d.cp, d.z1 - 1.0) / d.cp - d.zeta / limiting_shear_stress(d, p);
    t.exists = 1u;
    t.p_star = p;
    t.dq_dp = max(dq, 1e-30);
    return t;
}
