// The model's validity limits in f32, mirror of physics::validity (docs/validity.md):
// the same thresholds, the same order of the hard limits, the same warning bits.
// Called once, by the cavity kernel's finish pass, on the row cavity_finish made.

const HERTZ_GEOMETRY_SOFT: f32 = 0.1;
const HERTZ_GEOMETRY_HARD: f32 = 0.3;
const LAMBDA_FULL_FILM: f32 = 3.0;
const LAMBDA_BOUNDARY: f32 = 1.0;
const MASSIVE_SLIP_CR: f32 = 0.1;
const SLIP_SIGN_TOL: f32 = 1e-6;

// Warning bits (physics::validity::warning).
const WARN_HERTZ_PRESSURE: u32 = 1u;
const WARN_HERTZ_GEOMETRY: u32 = 2u;
const WARN_MIXED_FILM: u32 = 4u;
const WARN_MASSIVE_SLIP: u32 = 8u;
const WARN_NEGATIVE_SLIP: u32 = 16u;
const WARN_BOUNDARY_FILM: u32 = 32u;

// physics::validity::apply: on a row whose solve made contact loads (not
// infeasible_geometry, not a zero torque or speed), write the contacts' Hertz data from the
// solver's setups, the warnings, and the status of the first hard limit violated (a Hertz
// limit replaces any status, a film or slip limit replaces ok). The limits are written as
// !(inside) so a NaN that reaches them fails them, as on the CPU.
fn validity_apply(d: DesignGpu, res: ptr<function, CavityOut>, st: CavityState) {
    let se = st.ctx.e;
    let ss = st.ctx.s;
    if (!(se.q > 0.0 && ss.q > 0.0)) {
        return;
    }
    (*res).input.normal_load = se.q;
    (*res).input.a = se.a;
    (*res).input.b = se.b;
    (*res).input.p0 = se.p0;
    (*res).output.normal_load = ss.q;
    (*res).output.a = ss.a;
    (*res).output.b = ss.b;
    (*res).output.p0 = ss.p0;
    let ra = d.roller_profile_radius;
    let size = max(max(se.a / se.rx, ss.a / ss.rx), max(se.b / ra, ss.b / ra));
    let p0 = max(se.p0, ss.p0);
    var limit = STATUS_OK;
    if (!(size <= HERTZ_GEOMETRY_HARD)) {
        limit = STATUS_HERTZ_GEOMETRY;
    } else if (!(p0 <= d.max_hertz_pressure)) {
        limit = STATUS_HERTZ_PRESSURE;
    }
    var w = 0u;
    if (p0 > d.fatigue_hertz_pressure) {
        w |= WARN_HERTZ_PRESSURE;
    }
    if (size > HERTZ_GEOMETRY_SOFT) {
        w |= WARN_HERTZ_GEOMETRY;
    }
    if ((*res).status == STATUS_OK) {
        let film = min((*res).input.film_thickness, (*res).output.film_thickness);
        let sigma = d.composite_roughness;
        // Slips in the direction of flow (reverse: input torque < 0, every slip negative).
        var flow = 1.0;
        if ((*res).input_torque < 0.0) {
            flow = -1.0;
        }
        let cr = flow * (*res).cr;
        // physics::validity::kinematic_slip: cr against the ratio at no sliding.
        let pe = (*res).input.phi;
        let ps = (*res).output.phi;
        let sin_e = sin(0.5 * pe);
        let sin_s = sin(0.5 * ps);
        let cos_s = cos(ps);
        let cr_kin = cr * cos(pe) / cos_s + flow * 2.0 * (sin_e * sin_e - sin_s * sin_s) / cos_s;
        let reverse = !(cr_kin >= -SLIP_SIGN_TOL);
        let v_tol = -SLIP_SIGN_TOL * d.r_r * (*res).roller_speed;
        let negative = flow * (*res).slip_in < -SLIP_SIGN_TOL || flow * (*res).slip_out < -SLIP_SIGN_TOL
            || cr < -SLIP_SIGN_TOL || flow * (*res).input.v_slip < v_tol || flow * (*res).output.v_slip < v_tol;
        if (limit == STATUS_OK) {
            if (!(film >= d.min_film_thickness)) {
                limit = STATUS_FILM_THICKNESS;
            } else if (reverse) {
                limit = STATUS_REVERSE_SLIP;
            }
        }
        if (film < LAMBDA_BOUNDARY * sigma) {
            w |= WARN_BOUNDARY_FILM;
        } else if (film < LAMBDA_FULL_FILM * sigma) {
            w |= WARN_MIXED_FILM;
        }
        if (cr > MASSIVE_SLIP_CR) {
            w |= WARN_MASSIVE_SLIP;
        }
        if (!reverse && negative) {
            w |= WARN_NEGATIVE_SLIP;
        }
    }
    (*res).warnings = w;
    if (limit != STATUS_OK) {
        (*res).status = limit;
    }
}
