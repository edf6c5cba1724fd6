//! Steady state of one cavity (docs/model.md "Cavity steady state"): given the tilt, the input
//! disk speed and the torque into the cavity, find the input and output slips from
//!
//! 1. the input-disk torque balance: N_rc·[Y_E F_S,E + M_S,E z_E,X] = T (per cavity), a
//!    1-D equation in s_in alone, and
//! 2. the roller's balance about its spin axis n:
//!    r_R (F·t)_E + (h/R) M_E − r_R (F·t)_S − (h/R) M_S − T_BL = 0, with t the roller's
//!    rolling direction; a 1-D equation in s_out once s_in is known.
//!
//! Both are solved by a bracketed Anderson-Björck iteration, the bracket grown from a guess. Statuses, never NaN:
//! `infeasible_geometry`, `no_load`, `gross_slip`, `not_converged`, `ok`, and the hard
//! validity limits of [`super::validity`] checked once at the end.

use super::cam::{bearing_loss_torque, normal_loads};
use super::contact::{hertz, material_modulus, Hertz};
use super::geometry::{cavity_geometry, Attitude, CavityGeometry};
use super::kinematics::{input_contact, output_contact, output_speed, roller_speed, ContactKinematics};
use super::lubricant::film_thickness;
use super::traction::{spin_pole_radius, traction, ContactState, Rule, Traction};
use crate::design::Design;

/// One operating point of a cavity. SI: rad, rad/s, N·m.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OperatingPoint {
    /// Tilt θ [rad] (θ > 0 reduction).
    pub theta: f64,
    /// Misalignment α [rad].
    pub alpha: f64,
    /// Misalignment β [rad].
    pub beta: f64,
    /// Input disk speed ω_E [rad/s], > 0.
    pub input_speed: f64,
    /// Torque into one cavity T [N·m]; negative: reverse power flow (the output disk driving).
    pub input_torque: f64,
}

impl OperatingPoint {
    /// A point of an aligned roller (α = β = 0) at tilt `theta` [rad].
    pub fn aligned(theta: f64, input_speed: f64, input_torque: f64) -> OperatingPoint {
        OperatingPoint {
            theta,
            alpha: 0.0,
            beta: 0.0,
            input_speed,
            input_torque,
        }
    }
}

/// Outcome of a cavity solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
#[repr(u32)]
pub enum Status {
    #[default]
    Ok = 0,
    /// R²G < h², |θ| past the tilt limit, r_a ≥ R, a contact off its disk.
    InfeasibleGeometry = 1,
    /// The traction cannot carry the torque: no root of a balance exists.
    GrossSlip = 2,
    /// No load to transmit: zero torque without preload, or an input torque that does not
    /// even cover the losses (the output would have to drive).
    NoLoad = 3,
    /// The iteration did not converge.
    NotConverged = 4,
    /// Hard validity limits (physics::validity, docs/validity.md): the point lies outside
    /// the model. A contact ellipse not small against its bodies (a/R_x or b/r_a > 0.3).
    HertzGeometry = 5,
    /// p0 above the design's `material.max_hertz_pressure`.
    HertzPressure = 6,
    /// A film thinner than `lubricant.min_film_thickness`.
    FilmThickness = 7,
    /// A ratio above the kinematic ideal one (cr < 0 at α = β = 0; in general
    /// physics::validity::kinematic_slip < 0): the cavity overruns its own kinematics.
    ReverseSlip = 8,
}

impl Status {
    pub const ALL: [Status; 9] = [
        Status::Ok,
        Status::InfeasibleGeometry,
        Status::GrossSlip,
        Status::NoLoad,
        Status::NotConverged,
        Status::HertzGeometry,
        Status::HertzPressure,
        Status::FilmThickness,
        Status::ReverseSlip,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::InfeasibleGeometry => "infeasible_geometry",
            Status::GrossSlip => "gross_slip",
            Status::NoLoad => "no_load",
            Status::NotConverged => "not_converged",
            Status::HertzGeometry => "hertz_geometry",
            Status::HertzPressure => "hertz_pressure",
            Status::FilmThickness => "film_thickness",
            Status::ReverseSlip => "reverse_slip",
        }
    }
}

impl Status {
    /// A hard validity limit of physics::validity (the solve converged, but outside the
    /// model's validity), as opposed to a solver outcome.
    pub fn is_validity_limit(self) -> bool {
        matches!(
            self,
            Status::HertzGeometry | Status::HertzPressure | Status::FilmThickness | Status::ReverseSlip
        )
    }

    /// Every status by name, solver outcomes first: the text of the `status` columns'
    /// descriptions, built from [`Status::ALL`] so a new status cannot go undocumented.
    pub fn legend() -> String {
        let names = |limit: bool| -> Vec<&str> {
            Status::ALL
                .iter()
                .filter(|s| s.is_validity_limit() == limit)
                .map(|s| s.as_str())
                .collect()
        };
        format!(
            "{}, or a hard validity limit: {}",
            names(false).join(", "),
            names(true).join(", ")
        )
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A status code that names no [`Status`] (e.g. a corrupt GPU result row).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("unknown status code {0}")]
pub struct UnknownStatusCode(pub u32);

impl Status {
    /// The status of a `repr(u32)` code, or an error for a code no status has.
    pub fn try_from_code(code: u32) -> Result<Status, UnknownStatusCode> {
        Status::ALL
            .into_iter()
            .find(|s| *s as u32 == code)
            .ok_or(UnknownStatusCode(code))
    }
}

/// One contact of a solved cavity.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct ContactResult {
    /// Normal load Q [N].
    pub normal_load: f64,
    /// Semi-axes along / across rolling [m].
    pub a: f64,
    pub b: f64,
    /// Maximum Hertz pressure [Pa].
    pub p0: f64,
    /// Central film thickness [m].
    pub film_thickness: f64,
    /// Normalised spin-pole radius (< 1: inside the ellipse), capped at 1e6.
    pub spin_pole_r: f64,
    /// Relative motion [m/s, m/s, rad/s].
    pub v_slip: f64,
    pub v_side: f64,
    pub omega_spin: f64,
    /// Traction on the driven body [N, N, N·m].
    pub fx: f64,
    pub fy: f64,
    pub mz: f64,
    /// Contact height Y [m] and misalignment Φ [rad].
    pub height: f64,
    pub phi: f64,
}

/// Loss breakdown of one cavity (all rollers) [W].
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Losses {
    pub slip: f64,
    pub side_slip: f64,
    pub spin: f64,
    pub bearing: f64,
}

impl Losses {
    pub fn total(&self) -> f64 {
        self.slip + self.side_slip + self.spin + self.bearing
    }
}

/// Result of one cavity solve. Per cavity (all N_rc rollers), SI units.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct CavityResult {
    pub status: Status,
    /// ω_out / ω_in.
    pub ratio: f64,
    /// Y_E / Y_S (Eq. 1).
    pub ratio_ideal: f64,
    /// T_out ω_out / (T_in ω_in).
    pub efficiency: f64,
    /// Global slip coefficient 1 − ratio/ratio_ideal.
    pub cr: f64,
    /// Speed slips s_in = 1 − r_R ω_R/(Y_E ω_E), s_out = 1 − Y_S ω_S/(r_R ω_R).
    pub slip_in: f64,
    pub slip_out: f64,
    /// ω_R [rad/s].
    pub roller_speed: f64,
    /// ω_S [rad/s].
    pub output_speed: f64,
    /// Torque into the cavity [N·m] (as computed from the contacts).
    pub input_torque: f64,
    /// Torque delivered by the output disk [N·m].
    pub output_torque: f64,
    /// Input and output power [W].
    pub input_power: f64,
    pub output_power: f64,
    pub losses: Losses,
    pub input: ContactResult,
    pub output: ContactResult,
    /// Traction-integral evaluations the solve used.
    pub evaluations: u32,
    /// Soft validity warnings (physics::validity::warning bits; a list of names in JSON).
    #[serde(serialize_with = "super::validity::serialize_warnings")]
    pub warnings: u32,
}

impl CavityResult {
    fn with_status(status: Status) -> CavityResult {
        CavityResult {
            status,
            ..Default::default()
        }
    }
}

/// Solver settings.
#[derive(Debug, Clone)]
pub struct SolverConfig {
    pub rule: Rule,
    /// Relative tolerance on the balances.
    pub rtol: f64,
    pub max_iter: u32,
}

impl Default for SolverConfig {
    fn default() -> Self {
        SolverConfig {
            rule: Rule::default(),
            rtol: 1e-11,
            max_iter: 80,
        }
    }
}

/// Everything about a contact that does not depend on the slips.
#[derive(Debug, Clone, Copy)]
struct ContactSetup {
    q: f64,
    hertz: Hertz,
    rx: f64,
}

impl ContactSetup {
    fn state(&self, design: &Design, e_prime: f64, kin: &ContactKinematics) -> ContactState {
        let film = film_thickness(
            &design.lubricant,
            kin.mean_speed,
            self.rx,
            self.q,
            e_prime,
            self.hertz.k,
        );
        ContactState {
            a: self.hertz.a,
            b: self.hertz.b,
            p0: self.hertz.p0,
            film,
            v_slip: kin.v_slip,
            v_side: kin.v_side,
            omega_spin: kin.omega_spin,
        }
    }
}

/// Bracketed root of a monotone-increasing `f` on [lo, hi] by Anderson-Björck;
/// `f_lo < 0 < f_hi` must hold. Returns (root, f(root), iterations, converged).
fn anderson_bjorck(
    mut f: impl FnMut(f64) -> f64,
    (mut lo, mut f_lo): (f64, f64),
    (mut hi, mut f_hi): (f64, f64),
    ftol: f64,
    max_iter: u32,
) -> (f64, f64, u32, bool) {
    let mut side = 0i32;
    for it in 0..max_iter {
        let mut x = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
        if !(x > lo && x < hi) {
            x = 0.5 * (lo + hi);
        }
        let fx = f(x);
        if fx.abs() <= ftol || (hi - lo) <= 1e-15 * (1.0 + x.abs()) {
            return (x, fx, it + 1, true);
        }
        if fx < 0.0 {
            if side == -1 {
                let m = 1.0 - fx / f_lo;
                f_hi *= if m > 0.0 { m } else { 0.5 };
            }
            lo = x;
            f_lo = fx;
            side = -1;
        } else {
            if side == 1 {
                let m = 1.0 - fx / f_hi;
                f_lo *= if m > 0.0 { m } else { 0.5 };
            }
            hi = x;
            f_hi = fx;
            side = 1;
        }
    }
    let x = 0.5 * (lo + hi);
    let fx = f(x);
    (x, fx, max_iter + 1, fx.abs() <= 1e3 * ftol)
}

/// Why no bracket was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum BracketError {
    /// f(s_max) < 0: the traction cannot carry the demand (gross slip).
    TooHigh,
    /// f(s_min) ≥ 0: even an overrunning driven body does not bring the balance down.
    TooLow,
}

impl BracketError {
    /// The status of a failed bracket: past the slip in the direction of flow the traction
    /// cannot carry the demand (gross slip); the other way nothing brings the balance down.
    fn status(self, reverse: bool) -> Status {
        match (self, reverse) {
            (BracketError::TooHigh, false) | (BracketError::TooLow, true) => Status::GrossSlip,
            (BracketError::TooLow, false) | (BracketError::TooHigh, true) => Status::NotConverged,
        }
    }
}

type Bracket = ((f64, f64), (f64, f64));

/// Grow a bracket of an increasing `f` from a first guess, the distance from it doubling
/// at each step (up when f(guess) < 0, down otherwise): returns ((lo, f_lo), (hi, f_hi))
/// with f_lo < 0 ≤ f_hi, within [s_min, s_max].
fn bracket(
    mut f: impl FnMut(f64) -> f64,
    guess: f64,
    s_min: f64,
    s_max: f64,
    evals: &mut u32,
) -> Result<Bracket, BracketError> {
    let g = guess.clamp(s_min, s_max);
    let fg = f(g);
    *evals += 1;
    let mut step = g.abs().max(1e-4);
    if fg < 0.0 {
        let (mut lo, mut f_lo) = (g, fg);
        loop {
            let s = (lo + step).min(s_max);
            let fs = f(s);
            *evals += 1;
            if fs >= 0.0 {
                return Ok(((lo, f_lo), (s, fs)));
            }
            if s >= s_max {
                return Err(BracketError::TooHigh);
            }
            lo = s;
            f_lo = fs;
            step *= 2.0;
        }
    }
    let (mut hi, mut f_hi) = (g, fg);
    step *= 0.5;
    loop {
        let s = (hi - step).max(s_min);
        let fs = f(s);
        *evals += 1;
        if fs < 0.0 {
            return Ok(((s, fs), (hi, f_hi)));
        }
        if s <= s_min {
            return Err(BracketError::TooLow);
        }
        hi = s;
        f_hi = fs;
        step *= 2.0;
    }
}

/// First guess of a speed slip: a typical EHD operating slip.
const SLIP_GUESS: f64 = 5e-3;

/// Largest speed slip considered: the roller (or output disk) at rest.
const S_MAX: f64 = 1.0;
/// Most negative slip considered (the driven body overrunning).
const S_MIN: f64 = -1.0;

/// Solve one cavity (f64 CPU reference).
pub fn solve(design: &Design, op: &OperatingPoint, cfg: &SolverConfig) -> CavityResult {
    let att = Attitude {
        theta: op.theta,
        alpha: op.alpha,
        beta: op.beta,
    };
    let geo = match cavity_geometry(design, att) {
        Ok(g) => g,
        Err(_) => return CavityResult::with_status(Status::InfeasibleGeometry),
    };
    let mut res = CavityResult {
        ratio_ideal: geo.ratio_ideal(),
        ..Default::default()
    };
    // A negative torque is reverse power flow (the output disk driving); zero is no load.
    if op.input_torque == 0.0 || op.input_speed <= 0.0 {
        res.status = Status::NoLoad;
        return res;
    }
    let mut res = solve_with_geometry(design, &geo, op, cfg, res);
    super::validity::apply(design, &geo, op, &mut res);
    res
}

fn solve_with_geometry(
    design: &Design,
    geo: &CavityGeometry,
    op: &OperatingPoint,
    cfg: &SolverConfig,
    mut res: CavityResult,
) -> CavityResult {
    let r = design.geometry.cavity_radius;
    let nrc = design.rollers_per_cavity as f64;
    let m = &design.material;
    let e_prime = material_modulus(m);
    let (q_e, q_s) = normal_loads(design, geo, op.input_torque);
    let t_bl = bearing_loss_torque(design, q_e, q_s);
    let setup_e = ContactSetup {
        q: q_e,
        hertz: hertz(q_e, geo.input.rx, geo.input.ry, e_prime),
        rx: geo.input.rx,
    };
    let setup_s = ContactSetup {
        q: q_s,
        hertz: hertz(q_s, geo.output.rx, geo.output.ry, e_prime),
        rx: geo.output.rx,
    };
    let omega_e = op.input_speed;
    let lub = &design.lubricant;
    let rule = &cfg.rule;
    let (cphi_e, sphi_e) = (geo.input.phi.cos(), geo.input.phi.sin());
    let (cphi_s, sphi_s) = (geo.output.phi.cos(), geo.output.phi.sin());
    let h_over_r = geo.h / r;
    let mut evals = 0u32;

    // 1. Input disk torque per roller: Y_E F_S,E + M_S,E z_E,X. In reverse flow (target < 0)
    // the same balances hold with the slips negative: the roller overruns the input disk and
    // the output disk overruns the roller, so each driving surface is the faster one.
    let target = op.input_torque / nrc;
    let reverse = target < 0.0;
    let flow = if reverse { -1.0 } else { 1.0 };
    let y_e = geo.input.height();
    let zex = geo.input.z.x;
    let input_eval = |s: f64| -> (ContactState, Traction) {
        let kin = input_contact(geo, r, omega_e, s);
        let st = setup_e.state(design, e_prime, &kin);
        let tr = traction(lub, &st, rule);
        (st, tr)
    };
    // The last evaluation is kept: the root finder returns the point it evaluated last.
    let mut last_in = (f64::NAN, None);
    let mut f_in = |s: f64| {
        let (st, tr) = input_eval(s);
        last_in = (s, Some((st, tr)));
        y_e * tr.fx + tr.mz * zex - target
    };
    let (lo, hi) = match bracket(&mut f_in, flow * SLIP_GUESS, S_MIN, S_MAX, &mut evals) {
        Ok(b) => b,
        Err(e) => {
            res.status = e.status(reverse);
            res.evaluations = evals;
            return res;
        }
    };
    let (s_in, _, it, ok_in) = anderson_bjorck(&mut f_in, lo, hi, cfg.rtol * target.abs(), cfg.max_iter);
    evals += it;
    let (st_e, tr_e) = match last_in {
        (s, Some(v)) if s == s_in => v,
        _ => {
            evals += 1;
            input_eval(s_in)
        }
    };
    let omega_r = roller_speed(geo, omega_e, s_in);

    // 2. Roller balance about n.
    let drive = geo.r_r * (tr_e.fx * cphi_e + tr_e.fy * sphi_e) + h_over_r * tr_e.mz - t_bl;
    let output_eval = |s: f64| -> (ContactState, Traction) {
        let kin = output_contact(geo, r, omega_r, s);
        let st = setup_s.state(design, e_prime, &kin);
        let tr = traction(lub, &st, rule);
        (st, tr)
    };
    let mut last_out = (f64::NAN, None);
    let mut g_out = |s: f64| {
        let (st, tr) = output_eval(s);
        last_out = (s, Some((st, tr)));
        geo.r_r * (tr.fx * cphi_s + tr.fy * sphi_s) + h_over_r * tr.mz - drive
    };
    let scale = geo.r_r * (tr_e.fx.abs() + tr_e.fy.abs()) + h_over_r * tr_e.mz.abs() + t_bl;
    // Both contacts carry about the same traction: the input slip is the output's best guess.
    let guess_out = if flow * s_in > 1e-4 && flow * s_in < 0.5 {
        s_in
    } else {
        flow * SLIP_GUESS
    };
    let (lo, hi) = match bracket(&mut g_out, guess_out, S_MIN, S_MAX, &mut evals) {
        Ok(b) => b,
        Err(e) => {
            res.status = e.status(reverse);
            res.evaluations = evals;
            return res;
        }
    };
    let (s_out, _, it, ok_out) = anderson_bjorck(&mut g_out, lo, hi, cfg.rtol * scale, cfg.max_iter);
    evals += it;
    let (st_s, tr_s) = match last_out {
        (s, Some(v)) if s == s_out => v,
        _ => {
            evals += 1;
            output_eval(s_out)
        }
    };
    let omega_s = output_speed(geo, omega_r, s_out);

    // Outputs.
    let t_in = nrc * (y_e * tr_e.fx + tr_e.mz * zex);
    let t_out = nrc * (geo.output.height() * tr_s.fx - tr_s.mz * geo.output.z.x);
    let (ls_e, lss_e, lsp_e) = tr_e.dissipation(&st_e);
    let (ls_s, lss_s, lsp_s) = tr_s.dissipation(&st_s);
    res.slip_in = s_in;
    res.slip_out = s_out;
    res.cr = s_in + s_out - s_in * s_out;
    res.ratio = (1.0 - s_in) * (1.0 - s_out) * res.ratio_ideal;
    res.roller_speed = omega_r;
    res.output_speed = omega_s;
    res.input_torque = t_in;
    res.output_torque = t_out;
    res.input_power = t_in * omega_e;
    res.output_power = t_out * omega_s;
    // Power out over power in, in the direction of flow: reversed, the output disk gives
    // −P_out and the input disk receives −P_in.
    res.efficiency = if !reverse && res.input_power > 0.0 {
        res.output_power / res.input_power
    } else if reverse && res.output_power < 0.0 && res.input_power < 0.0 {
        res.input_power / res.output_power
    } else {
        0.0
    };
    res.losses = Losses {
        slip: nrc * (ls_e + ls_s),
        side_slip: nrc * (lss_e + lss_s),
        spin: nrc * (lsp_e + lsp_s),
        bearing: nrc * t_bl * omega_r,
    };
    res.input = contact_result(&setup_e, &st_e, &tr_e, geo.input.height(), geo.input.phi);
    res.output = contact_result(&setup_s, &st_s, &tr_s, geo.output.height(), geo.output.phi);
    res.evaluations = evals;
    res.status = if !(ok_in && ok_out) {
        Status::NotConverged
    } else if flow * res.output_power <= 0.0 {
        Status::NoLoad
    } else {
        Status::Ok
    };
    res
}

fn contact_result(
    setup: &ContactSetup,
    st: &ContactState,
    tr: &Traction,
    height: f64,
    phi: f64,
) -> ContactResult {
    ContactResult {
        normal_load: setup.q,
        a: st.a,
        b: st.b,
        p0: st.p0,
        film_thickness: st.film,
        spin_pole_r: spin_pole_radius(st),
        v_slip: st.v_slip,
        v_side: st.v_side,
        omega_spin: st.omega_spin,
        fx: tr.fx,
        fy: tr.fy,
        mz: tr.mz,
        height,
        phi,
    }
}
