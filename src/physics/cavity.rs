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
use super::kinematics::{
    input_contact, input_contact_rate, output_contact, output_contact_rate, output_speed, roller_speed,
    ContactKinematics,
};
use super::lubricant::{film_thickness, FILM_SPEED_EXPONENT};
use super::traction::{spin_pole_radius, traction, traction_rate, ContactState, Rule, StateRate, Traction};
use crate::design::{Design, Lubricant};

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

impl ContactResult {
    /// The contact state of this solution (the traction integral's input).
    pub fn state(&self) -> ContactState {
        ContactState {
            a: self.a,
            b: self.b,
            p0: self.p0,
            film: self.film_thickness,
            v_slip: self.v_slip,
            v_side: self.v_side,
            omega_spin: self.omega_spin,
        }
    }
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
    /// Traction-integral evaluations the solve used, on the solver's rule.
    pub evaluations: u32,
    /// Evaluations on the coarse rule (a cold Newton search's first phase,
    /// `SolverConfig::coarse_rule`), each a quarter of one on the default rule.
    pub coarse_evaluations: u32,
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
    /// How the balances are searched (the default; the bracketed one is the reference).
    pub search: Search,
    /// The rule on which a cold Newton search first locates each balance's root (to
    /// [`COARSE_RTOL`] of its load), so that the search on `rule` starts close to it: the
    /// default [`COARSE_RULE`] costs a quarter of an integral on the default rule. None: the
    /// search starts on `rule` from the built-in guesses. It moves only the start: the root is
    /// `rule`'s to `rtol` (tests/suite/solver_equivalence.rs).
    pub coarse_rule: Option<Rule>,
}

/// The default coarse rule (`SolverConfig::coarse_rule`): 32 × 12 = 384 nodes, within
/// 5.3e-4 of the traction capacity on the convergence states (README), against 1536 nodes.
pub const COARSE_RULE: (usize, usize) = (32, 12);

/// The residual, relative to the load, to which a cold Newton search solves a balance on
/// the coarse rule before it goes on on the solver's rule.
pub const COARSE_RTOL: f64 = 1e-4;

impl Default for SolverConfig {
    fn default() -> Self {
        SolverConfig {
            rule: Rule::default(),
            rtol: 1e-11,
            max_iter: 80,
            search: Search::default(),
            coarse_rule: Some(Rule::new(COARSE_RULE.0, COARSE_RULE.1)),
        }
    }
}

/// The 1-D root search of the two balances (docs/model.md "Cavity steady state").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Search {
    /// Newton steps with the balances' slip-derivative, Eq. 17's integrand differentiated on
    /// the same nodes (`traction::traction_rate`), safeguarded by a bracket, from a guess (the
    /// caller's, or the built-in ones for a cold solve); see [`root_newton`]. The CPU's
    /// default since issue 9's item 2; the GPU kernel's too since item 3
    /// (`gpu::GpuSearch::Newton`, in f32; its coarse first phase a batch pass of its own,
    /// `batch::GpuSolver::solve`).
    #[default]
    Newton,
    /// From a guess (the caller's, or the built-in ones for a cold solve), Newton start,
    /// secant extrapolation, then inverse quadratic interpolation safeguarded by a bracket.
    /// Cold solves took the bracketed path until the traction quadrature's weak band was
    /// closed (issue 9): inside it a balance wiggled at ~1e-3 of the capacity and had several
    /// roots within that error, which another search path could pick. Derivative-free;
    /// the GPU kernel mirrors it too (`gpu::GpuSearch::Guided`).
    Guided,
    /// The search before issue 9: a bracket grown by doubling from fixed guesses, then
    /// Anderson-Björck; guesses are ignored. The reference the guided search is held to
    /// (tests/suite/solver_equivalence.rs) and the "before" of its evaluation counts.
    Bracketed,
}

/// Everything about a contact that does not depend on the slips.
#[derive(Debug, Clone, Copy)]
struct ContactSetup {
    q: f64,
    hertz: Hertz,
    rx: f64,
}

impl ContactSetup {
    /// The contact state's rate per unit slip for kinematics `kin` changing at `dkin`
    /// (the film follows the mean speed as H ∝ |V_f|^0.67, Eq. 20).
    fn rate(&self, kin: &ContactKinematics, dkin: &ContactKinematics) -> StateRate {
        StateRate {
            v_slip: dkin.v_slip,
            v_side: dkin.v_side,
            omega_spin: dkin.omega_spin,
            ln_film: FILM_SPEED_EXPONENT * dkin.mean_speed / kin.mean_speed,
        }
    }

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
/// `f_lo < 0 < f_hi` must hold. Returns (root, f(root), iterations, converged). Also the
/// first pass of the traction quadrature's core tangent (`traction::core_tangents`).
pub(super) fn anderson_bjorck(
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

/// A first guess for a warm-started solve ([`solve_from`]): the slips of a neighbouring solution
/// (the next torque node of a map line, the previous launch step or iteration) and, where known,
/// the relative slopes of its two balances.
///
/// `rel_slope_in` = (dT/ds_in)/T at the solution, with T the input torque per roller, and
/// `rel_slope_out` the same for the roller balance (slope over the driving torque): slopes
/// relative to the load scale with it, so a neighbour at another torque still predicts the
/// first step well. NaN (or ≤ 0) means unknown; the solver then assumes T ∝ s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlipGuess {
    pub slip_in: f64,
    pub slip_out: f64,
    pub rel_slope_in: f64,
    pub rel_slope_out: f64,
    /// The guess is the same point's a small step away (a launch's previous step or
    /// iteration): the Newton search starts on the solver's rule at once. Otherwise (a map
    /// line's next torque node, any other neighbour) it first locates the root on the coarse
    /// rule from the guess, as a cold solve does: from a neighbour 1.25× the torque away that
    /// took 5.9 evaluations per solve against 3.7 and 5.8 coarse ones cold
    /// (tests/suite/solver_equivalence.rs).
    pub near: bool,
}

impl SlipGuess {
    /// A guess of slips alone (slopes unknown).
    pub fn slips(slip_in: f64, slip_out: f64) -> SlipGuess {
        SlipGuess {
            slip_in,
            slip_out,
            rel_slope_in: f64::NAN,
            rel_slope_out: f64::NAN,
            near: false,
        }
    }

    /// The slips of a solved cavity (slopes unknown); None unless it is `ok`.
    pub fn from_result(r: &CavityResult) -> Option<SlipGuess> {
        (r.status == Status::Ok).then(|| SlipGuess::slips(r.slip_in, r.slip_out))
    }
}

/// Outcome of a 1-D root search (one balance solved): the root (the point evaluated last, or
/// see `finish`), the evaluations it took, whether it met the tolerance and the local slope
/// (a secant through the two points nearest the root; NaN when unknown, as after the
/// bracketed search).
#[derive(Debug, Clone, Copy)]
struct Root {
    x: f64,
    evals: u32,
    converged: bool,
    slope: f64,
    /// How x was reached: evaluated, or not (see [`Finish`]).
    finish: Finish,
}

/// Where a root search's last point comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Finish {
    /// x was evaluated.
    Evaluated,
    /// x is the secant root of the evaluations at these two slips, where the balance's
    /// linear interpolant is zero and its estimated error is under a tenth of the tolerance
    /// ([`secant_finish`]).
    Secant(f64, f64),
    /// x is a model step from the evaluation at this slip (the newest; the one before it
    /// gives the model its slope), whose predicted residual is under a tenth of the
    /// tolerance ([`root_newton`]).
    Taylor(f64),
}

/// Root of an increasing `f` on [s_min, s_max] from a guess, derivative-free, safeguarded by a
/// bracket (docs/model.md "Cavity steady state"):
///
/// - the first step is a Newton step with the slope `rel_slope · (f(x0) + offset)` (a slope
///   relative to the load `f + offset`; with none known, `1/x0`: the load proportional to the
///   slip), clamped to [s_min, s_max];
/// - until the root is bracketed, secant extrapolation through the last two points, each step
///   at most 8× the previous one and never shorter than the previous (doubling when the
///   secant slope is not positive); reaching s_max with f < 0 is gross slip, s_min with
///   f ≥ 0 is no root below;
/// - once bracketed, inverse quadratic interpolation through the last three points (secant
///   through the last two when IQI is not defined), kept strictly inside the bracket and
///   nudged a little past the root estimate so that the bracket closes from both sides;
///   bisection when the bracket did not halve over three steps.
///
/// It stops as [`anderson_bjorck`] does: |f| ≤ ftol, or a bracket narrower than
/// 1e-15 (1 + |x|); `max_iter` evaluations at most after the first.
#[allow(clippy::too_many_arguments)]
fn root_from(
    mut f: impl FnMut(f64) -> f64,
    guess: f64,
    rel_slope: f64,
    offset: f64,
    s_min: f64,
    s_max: f64,
    ftol: f64,
    max_iter: u32,
) -> Result<Root, BracketError> {
    let mut evals = 0u32;
    let mut eval = |x: f64, evals: &mut u32| {
        *evals += 1;
        f(x)
    };
    let x0 = guess.clamp(s_min, s_max);
    let f0 = eval(x0, &mut evals);
    // The bracket: lo has f < 0, hi has f ≥ 0.
    let mut lo: Option<(f64, f64)> = None;
    let mut hi: Option<(f64, f64)> = None;
    let put = |x: f64, fx: f64, lo: &mut Option<(f64, f64)>, hi: &mut Option<(f64, f64)>| {
        if fx < 0.0 {
            *lo = Some((x, fx));
        } else {
            *hi = Some((x, fx));
        }
    };
    put(x0, f0, &mut lo, &mut hi);
    let done = |fx: f64| fx.abs() <= ftol;
    if done(f0) {
        return Ok(Root {
            x: x0,
            evals,
            converged: true,
            slope: f64::NAN,
            finish: Finish::Evaluated,
        });
    }
    // Recent points, newest last.
    let mut pts: [(f64, f64); 3] = [(f64::NAN, f64::NAN), (f64::NAN, f64::NAN), (x0, f0)];
    let push = |pts: &mut [(f64, f64); 3], p: (f64, f64)| {
        pts[0] = pts[1];
        pts[1] = pts[2];
        pts[2] = p;
    };
    // First step: Newton with the relative slope.
    let load = f0 + offset;
    let sigma = if rel_slope > 0.0 && rel_slope.is_finite() {
        rel_slope
    } else if x0 > 0.0 {
        1.0 / x0
    } else {
        f64::NAN
    };
    let slope0 = sigma * load;
    let mut x1 = if slope0 > 0.0 && slope0.is_finite() {
        x0 - f0 / slope0
    } else if f0 < 0.0 {
        x0 + x0.abs().max(1e-4)
    } else {
        x0 - x0.abs().max(1e-4)
    };
    if !x1.is_finite() {
        x1 = if f0 < 0.0 { s_max } else { s_min };
    }
    let mut x = x1.clamp(s_min, s_max);
    if x == x0 {
        x = if f0 < 0.0 { s_max } else { s_min };
    }
    let mut last_step = (x - x0).abs();
    // Step lengths: the last one and the one before (Brent's safeguard).
    let mut steps = [f64::INFINITY, last_step];
    for _ in 0..max_iter {
        let fx = eval(x, &mut evals);
        put(x, fx, &mut lo, &mut hi);
        push(&mut pts, (x, fx));
        let slope = secant_slope(&pts, lo, hi);
        if done(fx) {
            return Ok(Root {
                x,
                evals,
                converged: true,
                slope,
                finish: Finish::Evaluated,
            });
        }
        if let Some(c) = secant_finish(&pts, ftol, lo, hi) {
            return Ok(Root {
                x: c,
                evals,
                converged: true,
                slope,
                finish: Finish::Secant(pts[1].0, pts[2].0),
            });
        }
        let next = match (lo, hi) {
            (Some((a, fa)), Some((b, fb))) => {
                let w = (b - a).abs();
                if w <= 1e-15 * (1.0 + x.abs()) {
                    return Ok(Root {
                        x,
                        evals,
                        converged: true,
                        slope,
                        finish: Finish::Evaluated,
                    });
                }
                safeguarded(interpolate(&pts), x, (a, fa), (b, fb), steps[0])
            }
            _ => {
                // Not bracketed: f has one sign at every point so far.
                let up = fx < 0.0;
                at_bound(up, x, s_min, s_max)?;
                let (xp, fp) = pts[1];
                let s = (fx - fp) / (x - xp);
                let mut step = if s > 0.0 && s.is_finite() {
                    (-fx / s).abs()
                } else {
                    2.0 * last_step
                };
                step = step.min(8.0 * last_step).max(1e-15 * (1.0 + x.abs()));
                last_step = step;
                if up {
                    (x + step).min(s_max)
                } else {
                    (x - step).max(s_min)
                }
            }
        };
        steps = [steps[1], (next - x).abs()];
        x = next;
    }
    Ok(Root {
        x,
        evals,
        converged: false,
        slope: f64::NAN,
        finish: Finish::Evaluated,
    })
}

/// Brent's safeguard of a bracketed step from x to `c`: regula falsi through the bracket's
/// ends (a, f_a), (b, f_b) where c leaves the bracket, bisection where that leaves it too
/// or where the step is not under half `step_before_last`.
fn safeguarded(c: f64, x: f64, (a, fa): (f64, f64), (b, fb): (f64, f64), step_before_last: f64) -> f64 {
    let (l, h) = (a.min(b), a.max(b));
    let mut c = c;
    if !(c > l && c < h) {
        c = (a * fb - b * fa) / (fb - fa);
    }
    if !(c > l && c < h) || (c - x).abs() >= 0.5 * step_before_last {
        c = 0.5 * (l + h);
    }
    c
}

/// An unbracketed search at a bound of the slip with the balance still of one sign (`up`:
/// negative): gross slip at s_max, no root below at s_min.
fn at_bound(up: bool, x: f64, s_min: f64, s_max: f64) -> Result<(), BracketError> {
    if up && x >= s_max {
        Err(BracketError::TooHigh)
    } else if !up && x <= s_min {
        Err(BracketError::TooLow)
    } else {
        Ok(())
    }
}

/// The secant root c of the last two points when the balance there is known without
/// evaluating it: the linear interpolant through them is zero at c, and its error
/// |f[x0, x1, x2]·(c − x1)(c − x2)| (the second divided difference of the last three points
/// standing in for f''/2) is at most a tenth of `ftol`. c must lie inside the bracket, where
/// there is one. None otherwise.
fn secant_finish(
    pts: &[(f64, f64); 3],
    ftol: f64,
    lo: Option<(f64, f64)>,
    hi: Option<(f64, f64)>,
) -> Option<f64> {
    let [(x0, f0), (x1, f1), (x2, f2)] = *pts;
    if !(x0.is_finite() && x1.is_finite()) || x0 == x1 || x1 == x2 || x0 == x2 || f1 == f2 {
        return None;
    }
    let c = x2 - f2 * (x2 - x1) / (f2 - f1);
    let d2 = ((f2 - f1) / (x2 - x1) - (f1 - f0) / (x1 - x0)) / (x2 - x0);
    let err = (d2 * (c - x1) * (c - x2)).abs();
    let inside = match (lo, hi) {
        (Some((a, _)), Some((b, _))) => c >= a.min(b) && c <= a.max(b),
        _ => true,
    };
    (c.is_finite() && err.is_finite() && err <= 0.1 * ftol && inside).then_some(c)
}

/// Inverse quadratic interpolation through three points (secant through the last two when the
/// values are not distinct); NaN when neither is defined.
fn interpolate(pts: &[(f64, f64); 3]) -> f64 {
    let [(x0, f0), (x1, f1), (x2, f2)] = *pts;
    if x0.is_finite() && f0 != f1 && f0 != f2 && f1 != f2 {
        x0 * f1 * f2 / ((f0 - f1) * (f0 - f2))
            + x1 * f0 * f2 / ((f1 - f0) * (f1 - f2))
            + x2 * f0 * f1 / ((f2 - f0) * (f2 - f1))
    } else if f1 != f2 && x1.is_finite() {
        x2 - f2 * (x2 - x1) / (f2 - f1)
    } else {
        f64::NAN
    }
}

/// The slope of a secant through the last two points (the two nearest the root once it
/// converges), or through the bracket's ends when those two do not give a positive slope.
fn secant_slope(pts: &[(f64, f64); 3], lo: Option<(f64, f64)>, hi: Option<(f64, f64)>) -> f64 {
    let slope = |(a, fa): (f64, f64), (b, fb): (f64, f64)| {
        let s = (fb - fa) / (b - a);
        (s > 0.0 && s.is_finite()).then_some(s)
    };
    slope(pts[1], pts[2])
        .or_else(|| lo.zip(hi).and_then(|(l, h)| slope(l, h)))
        .unwrap_or(f64::NAN)
}

/// Root of an increasing `f` on [s_min, s_max] by Newton-type steps, `f` returning the
/// balance and its slope (docs/model.md "Cavity steady state"), safeguarded by a bracket.
///
/// The slope is Eq. 17's integrand differentiated on the quadrature's nodes, which misses
/// the nodes' own motion with the slip: it is off by a smooth relative bias, measured up to
/// 1e-2 on some components (tests/suite/traction.rs). So only the first step is a plain Newton step;
/// from the second on, the step solves the quadratic model f + mδ + ½cδ² = 0 through the last
/// two points, with the curvature c from their two slopes and the slope m = S + ½c·Δ from the
/// secant S through them (Δ the distance between them): both cancel a bias that the two
/// slopes share, and m is consistent with the balance itself.
///
/// - Until the root is bracketed, a step that would move away from it (or no positive slope)
///   doubles the last step instead; reaching s_max with f < 0 is gross slip, s_min with
///   f ≥ 0 is no root below.
/// - Once bracketed, a step that leaves the bracket, or does not shrink the step to under
///   half the one before last, becomes regula falsi or bisection (Brent's safeguard).
/// - It stops on |f| ≤ ftol or a bracket narrower than 1e-15 (1 + |x|), as the other searches
///   do, or without evaluating the next point (a [`Finish::Taylor`]) when two model steps in
///   a row have contracted the balance and the next residual, predicted as |f|²/|f_prev|
///   (the last contraction again), is under a tenth of `ftol`. `max_iter` evaluations at most
///   after the first.
fn root_newton(
    mut f: impl FnMut(f64) -> (f64, f64),
    guess: f64,
    offset: f64,
    s_min: f64,
    s_max: f64,
    ftol: f64,
    max_iter: u32,
) -> Result<Root, BracketError> {
    let mut x = guess.clamp(s_min, s_max);
    let (mut fx, mut dx) = f(x);
    let mut evals = 1u32;
    // The bracket: lo has f < 0, hi has f ≥ 0.
    let mut lo: Option<(f64, f64)> = None;
    let mut hi: Option<(f64, f64)> = None;
    let root = |x: f64, evals: u32, converged: bool, slope: f64, finish: Finish| Root {
        x,
        evals,
        converged,
        slope: if slope > 0.0 { slope } else { f64::NAN },
        finish,
    };
    // The previous point (x, f, f′), the last two step lengths, and whether the last step
    // was a model step (not a safeguard).
    let mut prev: Option<(f64, f64, f64)> = None;
    let mut steps = [f64::INFINITY, f64::INFINITY];
    // The bracket's width after each of the last two evaluations.
    let mut widths = [f64::INFINITY, f64::INFINITY];
    let mut modelled = false;
    for _ in 0..=max_iter {
        if fx < 0.0 {
            lo = Some((x, fx));
        } else {
            hi = Some((x, fx));
        }
        // The model's slope at x (consistent with f once two points are known).
        let (m, model) = match prev {
            Some((xp, fp, dp)) => {
                let c = (dx - dp) / (x - xp);
                let m = (fx - fp) / (x - xp) + 0.5 * (dx - dp);
                (m, step_quadratic(fx, m, c))
            }
            None => (dx, first_step(x, fx, dx, offset)),
        };
        if fx.abs() <= ftol {
            return Ok(root(x, evals, true, m, Finish::Evaluated));
        }
        let newton = if model.is_finite() && m > 0.0 {
            x + model
        } else {
            f64::NAN
        };
        let next = match (lo, hi) {
            (Some((a, fa)), Some((b, fb))) => {
                let (l, h) = (a.min(b), a.max(b));
                if h - l <= 1e-15 * (1.0 + x.abs()) {
                    return Ok(root(x, evals, true, m, Finish::Evaluated));
                }
                let w = h - l;
                let c = if w > 0.5 * widths[0] {
                    // Two evaluations did not halve the bracket (regula falsi stalls at a
                    // jump of the balance, where the quadrature switches rules): bisect.
                    0.5 * (l + h)
                } else {
                    safeguarded(newton, x, (a, fa), (b, fb), steps[0])
                };
                widths = [widths[1], w];
                c
            }
            _ => {
                let up = fx < 0.0;
                at_bound(up, x, s_min, s_max)?;
                let towards = if up { newton > x } else { newton < x };
                let c = if towards {
                    newton
                } else {
                    let grow = if steps[1].is_finite() {
                        2.0 * steps[1]
                    } else {
                        x.abs().max(1e-4)
                    };
                    if up {
                        x + grow
                    } else {
                        x - grow
                    }
                };
                let c = c.clamp(s_min, s_max);
                if c == x {
                    if up {
                        s_max
                    } else {
                        s_min
                    }
                } else {
                    c
                }
            }
        };
        let is_model = next == newton;
        if let (true, true, Some((_, fp, _))) = (is_model, modelled, prev) {
            let contraction = (fx / fp).abs();
            let eps = ((m - dx) / m).abs();
            if contraction < 0.5 && (contraction * contraction).max(eps) * fx.abs() <= 0.1 * ftol {
                return Ok(root(next, evals, true, m, Finish::Taylor(x)));
            }
        }
        steps = [steps[1], (next - x).abs()];
        prev = Some((x, fx, dx));
        modelled = is_model;
        x = next;
        (fx, dx) = f(x);
        evals += 1;
    }
    Ok(root(x, evals, false, dx, Finish::Evaluated))
}

/// The first step of [`root_newton`] from x0 > 0 with balance f0 and slope d0, the load
/// there being F0 = f0 + offset and the target `offset` (forward flow): where the load
/// curve bends down as a traction curve does (0 < d0·x0/F0 < 1), the root of the saturating
/// curve F = A tanh(Bs) through the origin that matches F0 and its slope at x0; a Newton step
/// otherwise, or where the fit's capacity A does not reach the target. A Newton step from
/// below on a curve that saturates falls short by about the curvature, which cost cold
/// solves two or three more evaluations.
fn first_step(x0: f64, f0: f64, d0: f64, offset: f64) -> f64 {
    let newton = -f0 / d0;
    let load = f0 + offset;
    let r = d0 * x0 / load;
    if !(x0 > 0.0 && offset > 0.0 && load > 0.0 && r > 1e-6 && r < 1.0 - 1e-9) {
        return newton;
    }
    // v/sinh(v) = r for v = 2Bx0 > 0: Newton on ln v − ln sinh v = ln r, from the small-v
    // expansion (decreasing and convex in v, so the iterates approach from below).
    let mut v = (6.0 * (1.0 - r)).sqrt();
    for _ in 0..20 {
        let phi = v.ln() - v.sinh().ln() - r.ln();
        let dphi = 1.0 / v - 1.0 / v.tanh();
        let dv = -phi / dphi;
        v += dv;
        if v.is_nan() || v <= 0.0 || dv.abs() <= 1e-12 * v {
            break;
        }
    }
    let u = 0.5 * v;
    if !(u > 0.0 && u.is_finite()) {
        return newton;
    }
    let capacity = load / u.tanh();
    let q = offset / capacity;
    if q >= 1.0 {
        return newton;
    }
    let root = q.atanh() / (u / x0);
    if root.is_finite() {
        root - x0
    } else {
        newton
    }
}

/// The step δ of the quadratic model f + mδ + ½cδ² = 0 nearest to 0 (a Newton step with
/// slope m where the model has no real root).
fn step_quadratic(f: f64, m: f64, c: f64) -> f64 {
    let disc = m * m - 2.0 * c * f;
    if disc >= 0.0 && c.is_finite() {
        // −2f / (m + sgn(m)·sqrt(disc)), free of cancellation.
        -2.0 * f / (m + m.signum() * disc.sqrt())
    } else {
        -f / m
    }
}

/// First guess of a speed slip: a typical EHD operating slip.
const SLIP_GUESS: f64 = 5e-3;

/// Largest speed slip considered: the roller (or output disk) at rest.
const S_MAX: f64 = 1.0;
/// Most negative slip considered (the driven body overrunning).
const S_MIN: f64 = -1.0;

/// Solve one cavity (f64 CPU reference), cold: [`solve_from`] without a guess (the default
/// [`Search::Guided`] from its built-in guesses).
pub fn solve(design: &Design, op: &OperatingPoint, cfg: &SolverConfig) -> CavityResult {
    solve_from(design, op, cfg, None).0
}

/// Solve one cavity from a caller's guess (a neighbouring solution; None: cold, the same as
/// [`solve`]). Also returns the guess this solution makes for a neighbour (its slips and the
/// balances' relative slopes), None unless it converged.
///
/// The guess only moves where the root search starts: the answer is the same root to the
/// solver's tolerance (tests/suite/solver_equivalence.rs).
pub fn solve_from(
    design: &Design,
    op: &OperatingPoint,
    cfg: &SolverConfig,
    guess: Option<&SlipGuess>,
) -> (CavityResult, Option<SlipGuess>) {
    // Reverse flow (input torque < 0) keeps the bracketed search: the guided one's gross-slip
    // test is written for forward flow.
    let method = match (cfg.search, guess) {
        _ if op.input_torque < 0.0 => Method::Bracketed,
        (Search::Newton, g) => Method::Newton(g.copied()),
        (Search::Guided, g) => Method::Fast(g.copied()),
        (Search::Bracketed, _) => Method::Bracketed,
    };
    solve_method(design, op, cfg, method)
}

/// [`solve`] with [`Search::Bracketed`] whatever `cfg.search` says: the solver before the
/// guided search (issue 9), kept as its reference (tests/suite/solver_equivalence.rs).
pub fn solve_bracketed(design: &Design, op: &OperatingPoint, cfg: &SolverConfig) -> CavityResult {
    solve_method(design, op, cfg, Method::Bracketed).0
}

/// How the two 1-D balances are solved.
#[derive(Debug, Clone, Copy)]
enum Method {
    /// `bracket` + `anderson_bjorck` from fixed guesses (the reference).
    Bracketed,
    /// `root_from`, from a caller's guess or the built-in ones.
    Fast(Option<SlipGuess>),
    /// `root_newton`, from a caller's guess or the built-in ones.
    Newton(Option<SlipGuess>),
}

impl Method {
    fn guess(self) -> Option<SlipGuess> {
        match self {
            Method::Fast(g) | Method::Newton(g) => g,
            Method::Bracketed => None,
        }
    }
}

fn solve_method(
    design: &Design,
    op: &OperatingPoint,
    cfg: &SolverConfig,
    method: Method,
) -> (CavityResult, Option<SlipGuess>) {
    let att = Attitude {
        theta: op.theta,
        alpha: op.alpha,
        beta: op.beta,
    };
    let geo = match cavity_geometry(design, att) {
        Ok(g) => g,
        Err(_) => return (CavityResult::with_status(Status::InfeasibleGeometry), None),
    };
    let mut res = CavityResult {
        ratio_ideal: geo.ratio_ideal(),
        ..Default::default()
    };
    // A negative torque is reverse power flow (the output disk driving); zero is no load.
    if op.input_torque == 0.0 || op.input_speed <= 0.0 {
        res.status = Status::NoLoad;
        return (res, None);
    }
    let (mut res, next) = solve_with_geometry(design, &geo, op, cfg, method, res);
    super::validity::apply(design, &geo, op, &mut res);
    (res, next)
}

/// Solve one increasing balance by `method`: `f(s, with_slope)` returns the balance and,
/// when asked (the Newton search), its slope d/ds (else anything); its load is `f + offset`.
#[allow(clippy::too_many_arguments)]
fn balance(
    mut f: impl FnMut(f64, bool, bool) -> (f64, f64),
    method: Method,
    guess: f64,
    rel_slope: f64,
    offset: f64,
    ftol: f64,
    cfg: &SolverConfig,
) -> Result<Root, (BracketError, u32)> {
    let mut evals = 0;
    let mut value = |s: f64| {
        evals += 1;
        f(s, false, false).0
    };
    match method {
        Method::Bracketed => {
            let mut n = 0;
            let (lo, hi) = bracket(&mut value, guess, S_MIN, S_MAX, &mut n).map_err(|e| (e, n))?;
            let (s, _, it, converged) = anderson_bjorck(&mut value, lo, hi, ftol, cfg.max_iter);
            Ok(Root {
                x: s,
                evals: n + it,
                converged,
                slope: f64::NAN,
                finish: Finish::Evaluated,
            })
        }
        Method::Fast(_) => {
            let r = root_from(
                &mut value,
                guess,
                rel_slope,
                offset,
                S_MIN,
                S_MAX,
                ftol,
                cfg.max_iter,
            );
            r.map_err(|e| (e, evals))
        }
        Method::Newton(g) => {
            let mut start = guess;
            // A search that is cold, or starts from a guess not near, first finds the root of
            // the balance on the coarse rule, to COARSE_RTOL of the load: the start of the
            // search on the rule itself.
            if cfg.coarse_rule.is_some() && !g.is_some_and(|g| g.near) {
                let r = root_newton(
                    |s| f(s, true, true),
                    guess,
                    offset,
                    S_MIN,
                    S_MAX,
                    (COARSE_RTOL * offset.abs()).max(ftol),
                    cfg.max_iter,
                );
                match r {
                    Ok(r) => start = r.x,
                    Err(BracketError::TooHigh) => start = S_MAX,
                    Err(_) => {}
                }
            }
            let mut n = 0;
            let r = root_newton(
                |s| {
                    n += 1;
                    f(s, true, false)
                },
                start,
                offset,
                S_MIN,
                S_MAX,
                ftol,
                cfg.max_iter,
            );
            r.map_err(|e| (e, n))
        }
    }
}

fn solve_with_geometry(
    design: &Design,
    geo: &CavityGeometry,
    op: &OperatingPoint,
    cfg: &SolverConfig,
    method: Method,
    mut res: CavityResult,
) -> (CavityResult, Option<SlipGuess>) {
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
    let coarse_evals = std::cell::Cell::new(0u32);

    // 1. Input disk torque per roller: Y_E F_S,E + M_S,E z_E,X. In reverse flow (target < 0)
    // the same balances hold with the slips negative: the roller overruns the input disk and
    // the output disk overruns the roller, so each driving surface is the faster one.
    let target = op.input_torque / nrc;
    let reverse = target < 0.0;
    let flow = if reverse { -1.0 } else { 1.0 };
    let y_e = geo.input.height();
    let zex = geo.input.z.x;
    let state_e = |s: f64| setup_e.state(design, e_prime, &input_contact(geo, r, omega_e, s));
    // The kinematics are affine in the slip: their rate is one constant per balance.
    let dkin_e = input_contact_rate(geo, r, omega_e);
    let rate_e = |s: f64| setup_e.rate(&input_contact(geo, r, omega_e, s), &dkin_e);
    let input_eval = |s: f64| -> (ContactState, Traction) {
        let st = state_e(s);
        (st, traction(lub, &st, rule))
    };
    // The last evaluations are kept: the root finder returns the point it evaluated last, or
    // one it reached from the last two without evaluating.
    let mut last_in = Recent::default();
    let mut f_in = |s: f64, with_slope: bool, coarse: bool| {
        let (tr, dtr) = last_in.evaluate(
            cfg,
            lub,
            (s, state_e(s)),
            with_slope.then(|| rate_e(s)),
            coarse.then_some(&coarse_evals),
        );
        (y_e * tr.fx + tr.mz * zex - target, y_e * dtr.fx + dtr.mz * zex)
    };
    let warm = method.guess();
    let (guess_in, sigma_in) = warm.map_or((flow * SLIP_GUESS, f64::NAN), |g| (g.slip_in, g.rel_slope_in));
    let root_in = match balance(
        &mut f_in,
        method,
        guess_in,
        sigma_in,
        target,
        cfg.rtol * target.abs(),
        cfg,
    ) {
        Ok(b) => b,
        Err((e, n)) => {
            res.status = e.status(reverse);
            res.evaluations = evals + n;
            res.coarse_evaluations = coarse_evals.get();
            return (res, None);
        }
    };
    let (s_in, ok_in) = (root_in.x, root_in.converged);
    evals += root_in.evals;
    let (st_e, tr_e) = last_in.recall(&root_in, state_e, input_eval, &mut evals);
    let omega_r = roller_speed(geo, omega_e, s_in);

    // 2. Roller balance about n.
    let drive = geo.r_r * (tr_e.fx * cphi_e + tr_e.fy * sphi_e) + h_over_r * tr_e.mz - t_bl;
    let state_s = |s: f64| setup_s.state(design, e_prime, &output_contact(geo, r, omega_r, s));
    // The kinematics are affine in the slip: their rate is one constant per balance.
    let dkin_s = output_contact_rate(geo, r, omega_r);
    let rate_s = |s: f64| setup_s.rate(&output_contact(geo, r, omega_r, s), &dkin_s);
    let output_eval = |s: f64| -> (ContactState, Traction) {
        let st = state_s(s);
        (st, traction(lub, &st, rule))
    };
    let mut last_out = Recent::default();
    let mut g_out = |s: f64, with_slope: bool, coarse: bool| {
        let (tr, dtr) = last_out.evaluate(
            cfg,
            lub,
            (s, state_s(s)),
            with_slope.then(|| rate_s(s)),
            coarse.then_some(&coarse_evals),
        );
        let roll = |t: &Traction| geo.r_r * (t.fx * cphi_s + t.fy * sphi_s) + h_over_r * t.mz;
        (roll(&tr) - drive, roll(&dtr))
    };
    let scale = geo.r_r * (tr_e.fx.abs() + tr_e.fy.abs()) + h_over_r * tr_e.mz.abs() + t_bl;
    // Both contacts carry about the same traction: the input slip (and the input balance's
    // relative slope) is the output's best guess, unless the caller has a better one.
    let (guess_out, sigma_out) = match warm {
        Some(g) => (g.slip_out, g.rel_slope_out),
        None if flow * s_in > 1e-4 && flow * s_in < 0.5 => (s_in, root_in.slope / target),
        None => (flow * SLIP_GUESS, f64::NAN),
    };
    let root_out = match balance(
        &mut g_out,
        method,
        guess_out,
        sigma_out,
        drive,
        cfg.rtol * scale,
        cfg,
    ) {
        Ok(b) => b,
        Err((e, n)) => {
            res.status = e.status(reverse);
            res.evaluations = evals + n;
            res.coarse_evaluations = coarse_evals.get();
            return (res, None);
        }
    };
    let (s_out, ok_out) = (root_out.x, root_out.converged);
    evals += root_out.evals;
    let (st_s, tr_s) = last_out.recall(&root_out, state_s, output_eval, &mut evals);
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
    res.coarse_evaluations = coarse_evals.get();
    res.status = if !(ok_in && ok_out) {
        Status::NotConverged
    } else if flow * res.output_power <= 0.0 {
        Status::NoLoad
    } else {
        Status::Ok
    };
    let next = (ok_in && ok_out).then(|| SlipGuess {
        slip_in: s_in,
        slip_out: s_out,
        rel_slope_in: root_in.slope / target,
        rel_slope_out: if drive > 0.0 {
            root_out.slope / drive
        } else {
            f64::NAN
        },
        near: false,
    });
    (res, next)
}

/// The last two traction evaluations of a balance (slip, traction, its rate), newest last.
#[derive(Debug, Clone, Copy)]
struct Recent([(f64, Traction, Traction); 2]);

impl Default for Recent {
    fn default() -> Self {
        Recent([(f64::NAN, Traction::default(), Traction::default()); 2])
    }
}

impl Recent {
    fn push(&mut self, s: f64, tr: Traction, dtr: Traction) {
        self.0 = [self.0[1], (s, tr, dtr)];
    }

    /// Eq. 17 at a balance's slip s and state, and its rate along `rate` where one is given
    /// (zero otherwise): on the solver's rule, kept; or, with `coarse` (its counter), on the
    /// coarse rule, counted and not kept (a root is never recalled from it).
    fn evaluate(
        &mut self,
        cfg: &SolverConfig,
        lub: &Lubricant,
        (s, st): (f64, ContactState),
        rate: Option<StateRate>,
        coarse: Option<&std::cell::Cell<u32>>,
    ) -> (Traction, Traction) {
        let rule = match (coarse, &cfg.coarse_rule) {
            (Some(_), Some(r)) => r,
            _ => &cfg.rule,
        };
        let out = match rate {
            Some(r) => traction_rate(lub, &st, &r, rule),
            None => (traction(lub, &st, rule), Traction::default()),
        };
        match coarse {
            Some(n) => n.set(n.get() + 1),
            None => self.push(s, out.0, out.1),
        }
        out
    }

    fn get(&self, s: f64) -> Option<(Traction, Traction)> {
        self.0
            .iter()
            .rev()
            .find(|(x, ..)| *x == s)
            .map(|(_, t, d)| (*t, *d))
    }

    /// The contact state and traction at a balance's root: the evaluation there; where the
    /// root is a secant finish ([`secant_finish`]), the traction interpolated linearly
    /// between the two evaluations; where it is a Newton finish ([`root_newton`]), the
    /// traction stepped along its rate from the last evaluation (the state itself evaluated at
    /// the root: it takes no integral); a fresh evaluation (counted) where none is at hand.
    fn recall(
        &self,
        root: &Root,
        state: impl Fn(f64) -> ContactState,
        eval: impl Fn(f64) -> (ContactState, Traction),
        evals: &mut u32,
    ) -> (ContactState, Traction) {
        let s = root.x;
        let line = |t: Traction, d: Traction, k: f64| Traction {
            fx: t.fx + k * d.fx,
            fy: t.fy + k * d.fy,
            mz: t.mz + k * d.mz,
        };
        match root.finish {
            Finish::Secant(a, b) => {
                if let (Some((ta, _)), Some((tb, _))) = (self.get(a), self.get(b)) {
                    let diff = Traction {
                        fx: tb.fx - ta.fx,
                        fy: tb.fy - ta.fy,
                        mz: tb.mz - ta.mz,
                    };
                    return (state(s), line(ta, diff, (s - a) / (b - a)));
                }
            }
            Finish::Taylor(b) => {
                // Along the rate consistent with the last two evaluations, as the search's
                // model slope: the secant plus half the change of their rates.
                let [(a, ta, da), (xb, tb, db)] = self.0;
                if xb == b && a.is_finite() && a != b {
                    let k = 1.0 / (b - a);
                    let rate = Traction {
                        fx: (tb.fx - ta.fx) * k + 0.5 * (db.fx - da.fx),
                        fy: (tb.fy - ta.fy) * k + 0.5 * (db.fy - da.fy),
                        mz: (tb.mz - ta.mz) * k + 0.5 * (db.mz - da.mz),
                    };
                    return (state(s), line(tb, rate, s - b));
                }
            }
            Finish::Evaluated => {
                if let Some((tr, _)) = self.get(s) {
                    return (state(s), tr);
                }
            }
        }
        *evals += 1;
        eval(s)
    }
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
