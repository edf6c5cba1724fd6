//! Planning a step: the wheel side (demand from the trace), the clutch (Eq. 26) and the ratio
//! control (engine-speed target, tilt θ), the torque asked of the cavity, and the per-step
//! iteration that matches θ and the cavity torque to what the cavity model answers.
//!
//! The iteration is the same for both cavity models: [`plan_query`] turns the current
//! estimates into an operating point, the model answers it (a batch solve, or the map), and
//! [`absorb`] updates the estimates and says whether the step has converged.

use super::step::Phase;
use super::LaunchCase;
use crate::physics::{CavityResult, OperatingPoint, Status};
use crate::vehicle::battery::PowerLimits;
use crate::vehicle::control::{ideal_ratio, ratio_limits};
use crate::vehicle::driveline::Stage;
use crate::vehicle::engine::OperatingLine;
use crate::vehicle::motor::{rpm_to_rad_s, Placement};
use crate::vehicle::road::wheel_torque;

/// How a step's torques are set (see [`super::step`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Mode {
    /// Meet the trace's demand: the wheel torque is walked back to the cavity.
    #[default]
    Demand,
    /// The engine at full load and the motor at its available torque; the acceleration
    /// follows (the full-load launch, or a trace step the engine cannot carry).
    FullLoad,
    /// Keep the demand solve's cavity result and run on what reaches the wheels (a trace
    /// step whose cavity cannot carry the engine's share while the motor is saturated).
    Delivered,
    /// A regeneration step through the cavity ([`Phase::Regen`]) whose motor would have to
    /// absorb more than it can: the motor at its regenerative limit and the engine motored at
    /// fuel cut-off fix the cavity's (reverse) input torque; the friction brakes take the rest
    /// of the braking demand, so the trace is still met.
    RegenLimited,
}

/// Everything fixed for one case.
pub(super) struct Fixed {
    pub ool: OperatingLine,
    pub rho_min: f64,
    pub theta_lim: f64,
    pub w_idle: f64,
    pub w_pmax: f64,
    pub nc: f64,
    pub ired: Stage,
    pub ored: Stage,
    pub diff: Stage,
    pub shaft: Stage,
}

impl Fixed {
    pub fn new(case: &LaunchCase) -> Fixed {
        let veh = &case.vehicle;
        let d = &veh.driveline;
        let (rho_min, _) = ratio_limits(&case.design).unwrap_or((0.4, 2.5));
        Fixed {
            ool: OperatingLine::new(&veh.engine),
            rho_min,
            theta_lim: case.design.theta_limit(),
            w_idle: veh.engine.idle_speed(),
            w_pmax: veh.engine.max_power().1,
            nc: case.design.cavities as f64,
            ired: Stage {
                ratio: d.input_reduction_ratio,
                efficiency: d.input_reduction_efficiency,
            },
            ored: Stage {
                ratio: d.output_reduction_ratio,
                efficiency: d.output_reduction_efficiency,
            },
            diff: Stage {
                ratio: d.differential_ratio,
                efficiency: d.differential_efficiency,
            },
            shaft: Stage {
                ratio: 1.0,
                efficiency: d.driveshaft_efficiency,
            },
        }
    }
}

/// The per-step iteration state of one case.
#[derive(Debug, Clone, Copy)]
pub(super) struct Plan {
    pub mode: Mode,
    /// Driving, standing still or overrunning (braking with the clutch open).
    pub phase: Phase,
    /// What the battery allows the motor this step (mechanical power at its shaft).
    pub limits: PowerLimits,
    /// Regenerative torques of a p3 / p4 motor in an overrun step [N·m] (≤ 0; 0 otherwise; a
    /// p1 / p2 motor regenerates through the cavity, [`Phase::Regen`]).
    pub regen3: f64,
    pub regen4: f64,
    /// The engine runs (false: stopped by stop-start at standstill).
    pub engine_on: bool,
    pub time: f64,
    /// Speed and acceleration of this step [m/s, m/s²] (the demand's, or the achieved speed
    /// and the forward acceleration).
    pub v: f64,
    pub a: f64,
    /// The trace's speed at this time [m/s].
    pub v_trace: f64,
    /// The trace's own acceleration at this time [m/s²].
    pub a_trace: f64,
    // wheel side
    pub w6: f64,
    pub w8: f64,
    pub dw6: f64,
    pub t9_req: f64,
    pub t_brake: f64,
    pub t8_req: f64,
    pub t6_req: f64,
    // clutch and CVT
    pub locked: bool,
    pub w5: f64,
    pub w_eng: f64,
    pub theta: f64,
    pub clamped: bool,
    pub rho_target: f64,
    pub t4_req: f64,
    pub t_c: f64,
    // estimates carried across iterations and steps
    pub cr_est: f64,
    pub rho_lim_est: f64,
    /// Cavity efficiency of the latest `ok` solve (the first torque guess of a step is the
    /// wanted output torque times the ratio over it).
    pub eff_est: f64,
    pub p_est: f64,
    /// Power the engine's share asks for downstream of the cavity, (T_6 − T_m3 + C ω_5) ω_5 [W].
    pub p_down: f64,
    /// Estimate of p_down / engine steady power, from the previous step.
    pub chain_eff_est: f64,
    pub iterations: u32,
    pub converged: bool,
    pub last: CavityResult,
    pub solved: bool,
    /// Broyden's state of this step's iteration (locked clutch, tilt free, `Demand` mode).
    pub broyden: Option<Broyden>,
}

/// Broyden's method on the two residuals of a step whose clutch is locked and whose tilt is
/// free, f = (ln(ratio / ρ_target), ln(T_out / T_out wanted)) over x = (ln ρ_ideal, ln T_c).
/// It starts from the identity, which is the plain iteration (ρ_ideal = ρ_target / (1 − cr),
/// T_c scaled by wanted / delivered), and learns the coupling: where cr changes steeply with
/// the tilt and the load (light loads near the reduction limit) the plain iteration only
/// converges linearly, or oscillates.
#[derive(Debug, Clone, Copy)]
pub(super) struct Broyden {
    x: [f64; 2],
    f: [f64; 2],
    j: [[f64; 2]; 2],
}

impl Broyden {
    const IDENTITY: [[f64; 2]; 2] = [[1.0, 0.0], [0.0, 1.0]];

    /// Take the residual `f` at `x`.
    fn update(prev: Option<Broyden>, x: [f64; 2], f: [f64; 2]) -> Broyden {
        let mut j = prev.map_or(Self::IDENTITY, |b| b.j);
        if let Some(b) = prev {
            let s = [x[0] - b.x[0], x[1] - b.x[1]];
            let ss = s[0] * s[0] + s[1] * s[1];
            if ss > 1e-30 {
                for (r, row) in j.iter_mut().enumerate() {
                    let js = row[0] * s[0] + row[1] * s[1];
                    let c = (f[r] - b.f[r] - js) / ss;
                    row[0] += c * s[0];
                    row[1] += c * s[1];
                }
            }
        }
        Broyden { x, f, j }
    }

    /// The next iterate: J δ = −f, the step limited to 0.3 in ln ρ and 1 in ln T.
    fn next(&self) -> [f64; 2] {
        let [[a, b], [c, d]] = self.j;
        let det = a * d - b * c;
        let mut dx = if det.abs() > 1e-12 && det.is_finite() {
            [
                (-self.f[0] * d + self.f[1] * b) / det,
                (-self.f[1] * a + self.f[0] * c) / det,
            ]
        } else {
            [-self.f[0], -self.f[1]]
        };
        let scale = (dx[0].abs() / 0.3).max(dx[1].abs()).max(1.0);
        dx[0] /= scale;
        dx[1] /= scale;
        [self.x[0] + dx[0], self.x[1] + dx[1]]
    }
}

impl Plan {
    /// The estimates a launch starts from.
    pub fn initial(fx: &Fixed) -> Plan {
        Plan {
            mode: Mode::Demand,
            phase: Phase::Drive,
            limits: PowerLimits::NONE,
            regen3: 0.0,
            regen4: 0.0,
            engine_on: true,
            time: 0.0,
            v: 0.0,
            a: 0.0,
            v_trace: 0.0,
            a_trace: 0.0,
            w6: 0.0,
            w8: 0.0,
            dw6: 0.0,
            t9_req: 0.0,
            t_brake: 0.0,
            t8_req: 0.0,
            t6_req: 0.0,
            locked: false,
            w5: 0.0,
            w_eng: 0.0,
            theta: 0.0,
            clamped: false,
            rho_target: 0.0,
            t4_req: 0.0,
            t_c: 0.0,
            cr_est: 0.0,
            rho_lim_est: fx.rho_min,
            eff_est: 0.93,
            p_est: 0.0,
            p_down: 0.0,
            chain_eff_est: 0.85,
            iterations: 0,
            converged: false,
            last: CavityResult::default(),
            solved: false,
            broyden: None,
        }
    }

    /// Start a step (or restart one in another mode): the iteration begins afresh, the
    /// estimates carry over.
    pub fn begin(&mut self, mode: Mode) {
        self.mode = mode;
        self.iterations = 0;
        self.converged = false;
        self.solved = false;
        self.broyden = None;
    }
}

/// A motor torque `t` at shaft speed `w` capped to the battery's power `cap` [W].
fn battery_capped(t: f64, cap: f64, w: f64) -> f64 {
    if cap <= 0.0 {
        0.0
    } else if w.abs() > 0.0 {
        t.min(cap / w.abs())
    } else {
        t
    }
}

/// The motor's torque limit at shaft speed `w` where it sits at `p`, within the battery
/// power `cap` [W] (what it may draw driving, or take regenerating), else 0.
fn placed_motor_torque(case: &LaunchCase, p: Placement, w: f64, cap: f64) -> f64 {
    if case.placement == p {
        battery_capped(case.vehicle.motor.available_torque(w), cap, w)
    } else {
        0.0
    }
}

/// The motor's available torque at shaft speed `w` where it sits at `p` (within what the
/// battery lets it draw, `lim.assist`), else 0.
pub(super) fn motor_avail(case: &LaunchCase, lim: PowerLimits, p: Placement, w: f64) -> f64 {
    placed_motor_torque(case, p, w, lim.assist)
}

/// The largest braking torque [N·m, ≥ 0] the motor can regenerate at shaft speed `w` where it
/// sits at `p` (its torque limit, the same as driving, within what the battery can take,
/// `lim.regen`), else 0.
pub(super) fn regen_avail(case: &LaunchCase, lim: PowerLimits, p: Placement, w: f64) -> f64 {
    placed_motor_torque(case, p, w, lim.regen)
}

/// Set the wheel side of the step (speeds from `p.v`, and in `Demand` mode the demand down
/// to shaft 6 and the engine power it asks for).
pub(super) fn wheel_side(case: &LaunchCase, fx: &Fixed, p: &mut Plan) {
    let veh = &case.vehicle;
    let (b, d) = (&veh.body, &veh.driveline);
    p.w8 = p.v / b.tire_radius;
    p.w6 = p.w8 / d.differential_ratio;
    let dw9 = p.a / b.tire_radius;
    p.dw6 = dw9 / d.differential_ratio;
    p.regen3 = 0.0;
    p.regen4 = 0.0;
    p.phase = Phase::Drive;
    p.engine_on = true;
    if p.mode == Mode::Demand {
        // At rest on a trace at rest the brakes hold the car: no torque, no work (rolling
        // resistance and grade do no work at zero speed).
        if case.profile.is_prescribed() && p.v <= 0.0 && p.a <= 0.0 {
            p.phase = Phase::Standstill;
            p.a = 0.0;
            p.dw6 = 0.0;
            p.t9_req = 0.0;
            overrun(case, fx, p);
            return;
        }
        p.t9_req = wheel_torque(b, &veh.road, p.v, p.a);
        // Eq. 25 (erratum): the brakes cover a negative demand, including the driveshaft
        // inertia reflected to the wheels.
        let reflected = d.driveshaft_inertia * d.differential_efficiency * dw9
            / (d.differential_ratio * d.differential_ratio);
        if case.profile.is_prescribed() && p.t9_req + reflected < 0.0 && p.a_trace <= 0.0 {
            // A braking demand of a trace that decelerates (or holds its speed downhill): a
            // motor upstream of the CVT regenerates through the cavity with the clutch closed
            // (reverse power flow); otherwise the clutch opens, a motor downstream of the CVT
            // regenerates, the friction brakes take the rest (docs/model.md, Drive cycles). A
            // step that brakes only to fall back onto an accelerating trace (it ran ahead
            // after a limited step) keeps the launch's Eq. 25 brake with the clutch engaged.
            if regenerates_through_cavity(case, fx, p) {
                p.phase = Phase::Regen;
                p.t_brake = 0.0;
                p.t8_req = p.t9_req;
                let t7 = fx.diff.backward(p.t8_req);
                p.t6_req = fx.shaft.backward(t7 + d.driveshaft_inertia * p.dw6);
                p.p_down = 0.0;
                p.p_est = 0.0;
                return;
            }
            p.phase = Phase::Overrun;
            overrun(case, fx, p);
            return;
        }
        p.t_brake = (-(p.t9_req + reflected)).max(0.0);
        p.t8_req = p.t9_req + p.t_brake;
        let tm4 = motor_avail(case, p.limits, Placement::P4Wheels, p.w8).min(p.t8_req.max(0.0));
        let t7 = fx.diff.backward(p.t8_req - tm4);
        p.t6_req = fx.shaft.backward(t7 + d.driveshaft_inertia * p.dw6);
        // The engine's operating point for this step comes from the power its share asks for
        // downstream of the cavity, over the chain efficiency of the previous step (kept out of
        // the cavity iteration, so the iteration only matches θ and torque).
        let tm3 = motor_avail(case, p.limits, Placement::P3Driveshaft, p.w6).min(p.t6_req.max(0.0));
        p.p_down = ((p.t6_req - tm3).max(0.0) + d.clutch_dissipation * p.w6) * p.w6;
        p.p_est = p.p_down / p.chain_eff_est;
    } else if !case.profile.is_prescribed() {
        p.t9_req = 0.0;
        p.t_brake = 0.0;
        p.t8_req = 0.0;
        p.t6_req = 0.0;
    }
}

/// Whether a braking step is first tried as regeneration through the cavity
/// ([`Phase::Regen`]): a p1 / p2 motor, a battery that takes charge, and a driveshaft fast
/// enough for the clutch to close with the engine at idle (Eq. 26). Whether the motor can
/// take the step's braking is only known once the cavity answers (`CaseRun::shortfall`).
fn regenerates_through_cavity(case: &LaunchCase, fx: &Fixed, p: &Plan) -> bool {
    matches!(case.placement, Placement::P1Engine | Placement::P2CvtInput)
        && p.limits.regen > 0.0
        && p.w6 >= case.vehicle.driveline.rt_adq() * p.rho_lim_est * fx.w_idle
}

/// The engine's and the upstream motors' torques of a step whose input torque is fixed by
/// them: (T_eng, T_m1, T_m2) [N·m] at engine speed `w_eng` and CVT input speed `w_in`. At full
/// load the engine's full-load torque and the motor's available torque; regeneration at the
/// motor's limit (`RegenLimited`) the engine motored at fuel cut-off (−T_f,
/// [`crate::vehicle::engine::EngineData::motoring_torque`]) and the motor at −(its
/// regenerative limit).
pub(super) fn fixed_torques(case: &LaunchCase, p: &Plan, w_eng: f64, w_in: f64) -> (f64, f64, f64) {
    let e = &case.vehicle.engine;
    if p.mode == Mode::RegenLimited {
        (
            -e.motoring_torque(w_eng),
            -regen_avail(case, p.limits, Placement::P1Engine, w_eng),
            -regen_avail(case, p.limits, Placement::P2CvtInput, w_in),
        )
    } else {
        (
            e.full_load_torque_at(w_eng),
            motor_avail(case, p.limits, Placement::P1Engine, w_eng),
            motor_avail(case, p.limits, Placement::P2CvtInput, w_in),
        )
    }
}

/// Turn a regeneration step that the motor cannot take into an overrun step: the clutch
/// opens, the friction brakes take the braking (the motor upstream of the CVT idles).
pub(super) fn coast(case: &LaunchCase, fx: &Fixed, p: &mut Plan, w_eng_prev: f64) {
    p.phase = Phase::Overrun;
    p.mode = Mode::Demand;
    overrun(case, fx, p);
    declutch(case, fx, p, w_eng_prev);
}

/// The wheel side of a standstill or overrun step (clutch open, the engine's share zero): a
/// motor downstream of the CVT regenerates what it can of the braking demand (p3 on the
/// driveshaft, as far as the wheels then need no brake; p4 on the wheel shaft up to what is
/// left), within its torque limit and what the battery takes; the friction brakes (Eq. 25)
/// cover the rest. A motor upstream of the CVT (p1, p2) regenerates through the cavity
/// instead ([`Phase::Regen`]); where it cannot, the friction brakes brake.
fn overrun(case: &LaunchCase, fx: &Fixed, p: &mut Plan) {
    let d = &case.vehicle.driveline;
    p.t6_req = 0.0;
    p.p_down = 0.0;
    p.p_est = 0.0;
    // The most the driveshaft may absorb with the brakes off: T_9 = t9_req exactly.
    let t7_min = fx.diff.backward(p.t9_req);
    let t6_min = fx.shaft.backward(t7_min + d.driveshaft_inertia * p.dw6);
    let r3 = regen_avail(case, p.limits, Placement::P3Driveshaft, p.w6).min((-t6_min).max(0.0));
    p.regen3 = -r3;
    let t7 = fx.shaft.forward(p.regen3) - d.driveshaft_inertia * p.dw6;
    let t8d = fx.diff.forward(t7);
    let r4 = regen_avail(case, p.limits, Placement::P4Wheels, p.w8).min((t8d - p.t9_req).max(0.0));
    p.regen4 = -r4;
    p.t8_req = t8d + p.regen4;
    p.t_brake = (p.t8_req - p.t9_req).max(0.0);
}

/// The clutch open (a standstill or overrun step): the cavity carries nothing and is not
/// asked (its status `no_load`), the tilt rests at the reduction limit, ready to drive off;
/// the engine idles, its speed falling to idle at the ratio control's rate limit, or is off
/// with stop-start at standstill.
pub(super) fn declutch(case: &LaunchCase, fx: &Fixed, p: &mut Plan, w_eng_prev: f64) {
    let e = &case.vehicle.engine;
    p.engine_on = !(p.phase == Phase::Standstill && e.stop_start);
    p.w_eng = if p.engine_on {
        let dw_max = rpm_to_rad_s(e.speed_rate_limit_rpm_per_s) * case.dt;
        (w_eng_prev - dw_max).max(fx.w_idle)
    } else {
        0.0
    };
    p.locked = false;
    p.theta = fx.theta_lim;
    p.clamped = true;
    p.rho_target = p.rho_lim_est;
    p.w5 = case.vehicle.driveline.rt_adq() * p.rho_lim_est * p.w_eng;
    p.t4_req = 0.0;
    p.t_c = 0.0;
    p.last = CavityResult {
        status: Status::NoLoad,
        ..CavityResult::default()
    };
    p.solved = false;
    p.converged = true;
    p.iterations = 0;
}

/// Plan the next cavity query of a case from its current estimates. `theta_for` turns an
/// ideal ratio into a tilt (clamped to ±θ_lim; returns whether it clamped): the geometry's
/// bisection for the exact model, the map's inversion for the map model.
pub(super) fn plan_query(
    case: &LaunchCase,
    fx: &Fixed,
    p: &mut Plan,
    w_eng_prev: f64,
    theta_for: &dyn Fn(f64) -> (f64, bool),
) -> OperatingPoint {
    let veh = &case.vehicle;
    let d = &veh.driveline;
    let rt_adq = d.rt_adq();
    let dt = case.dt;
    // Clutch (Eq. 26) and engine speed (ratio control).
    p.locked = p.w6 >= rt_adq * p.rho_lim_est * fx.w_idle;
    let mut step: Option<[f64; 2]> = None;
    if !p.locked {
        p.theta = fx.theta_lim;
        p.clamped = true;
        p.w_eng = fx.w_idle;
        p.w5 = rt_adq * p.rho_lim_est * fx.w_idle;
        p.rho_target = p.rho_lim_est;
    } else {
        p.w5 = p.w6;
        // Regenerating through the cavity the engine is motored: the ratio control takes it
        // to idle (its lowest friction, and a p1 motor's speed range; docs/model.md).
        let w_des = if p.phase == Phase::Regen {
            fx.w_idle
        } else if case.profile.is_prescribed() {
            fx.ool.speed_for_power(p.p_est)
        } else {
            fx.w_pmax
        }
        .clamp(fx.w_idle, veh.engine.max_speed());
        // Rate limit of the ratio control on the engine-speed target.
        let dw_max = rpm_to_rad_s(veh.engine.speed_rate_limit_rpm_per_s) * dt;
        let w_des = w_des
            .clamp(w_eng_prev - dw_max, w_eng_prev + dw_max)
            .max(fx.w_idle);
        p.rho_target = p.w5 / (rt_adq * w_des);
        let slip = (1.0 - p.cr_est).max(1e-3);
        // The ideal ratio that meets the target with the latest slip, ρ_target / (1 − cr),
        // or Broyden's next iterate once the step has one.
        if p.mode == Mode::Demand {
            step = p.broyden.map(|b| b.next());
        }
        let x = step.map_or((p.rho_target / slip).ln(), |s| s[0]);
        let (theta, clamped) = theta_for(x.exp());
        p.theta = theta;
        p.clamped = clamped;
        p.w_eng = if clamped {
            let rho = ideal_ratio(&case.design, theta).unwrap_or(fx.rho_min) * slip;
            (p.w5 / (rt_adq * rho)).max(fx.w_idle)
        } else {
            w_des
        };
    }
    let w_in = d.input_reduction_ratio * p.w_eng;
    if matches!(p.mode, Mode::FullLoad | Mode::RegenLimited) {
        // The engine's full-load torque and the motor's available torque at p1, p2 drive the
        // cavity; or, regenerating at the motor's limit, they brake it.
        let dw = (p.w_eng - w_eng_prev) / dt;
        let (t_eng, tm1, tm2) = fixed_torques(case, p, p.w_eng, w_in);
        let t2 = t_eng + tm1 - veh.engine.inertia * dw;
        p.t_c = (fx.ired.forward(t2) + tm2) / fx.nc;
    } else {
        let tm3 = motor_avail(case, p.limits, Placement::P3Driveshaft, p.w6).min(p.t6_req.max(0.0));
        let t6c = p.t6_req - tm3;
        let t5 = t6c + d.clutch_dissipation * p.w5;
        p.t4_req = fx.ored.backward(t5);
        let per_cavity = p.t4_req / fx.nc;
        // Reverse flow (regenerating through the cavity): the torques are negative and the
        // input torque is the output's times the ratio times η.
        let sign = if per_cavity < 0.0 { -1.0 } else { 1.0 };
        p.t_c = match step {
            Some(s) if p.locked && !p.clamped => sign * s[1].exp(),
            _ if p.solved && p.last.status == Status::Ok && p.last.output_torque * per_cavity > 0.0 => {
                p.t_c * per_cavity / p.last.output_torque
            }
            _ => {
                // The ratio this query will run at: the target, or the limit's with the
                // latest slip.
                let rho = if p.locked && !p.clamped {
                    p.rho_target
                } else {
                    ideal_ratio(&case.design, p.theta).unwrap_or(fx.rho_min) * (1.0 - p.cr_est).max(1e-3)
                };
                if sign > 0.0 {
                    per_cavity * rho / p.eff_est
                } else {
                    per_cavity * rho * p.eff_est
                }
            }
        };
    }
    OperatingPoint {
        theta: p.theta,
        alpha: 0.0,
        beta: 0.0,
        input_speed: w_in,
        input_torque: p.t_c,
    }
}

/// Take a cavity result into the iteration; returns whether the step has converged.
pub(super) fn absorb(fx: &Fixed, p: &mut Plan, r: CavityResult, tol: f64) -> bool {
    p.last = r;
    p.solved = true;
    p.iterations += 1;
    if r.status != Status::Ok {
        // Nothing to iterate on: the step keeps this status (see the module doc).
        return true;
    }
    let old_cr = p.cr_est;
    p.cr_est = r.cr;
    if r.efficiency > 0.0 {
        p.eff_est = r.efficiency;
    }
    let at_lim = (p.theta - fx.theta_lim).abs() < 1e-12;
    let old_rho_lim = p.rho_lim_est;
    // The reduction limit's ratio of forward flow (Eq. 26's clutch); reversed, the ratio is
    // above the ideal one.
    if at_lim && r.input_torque > 0.0 {
        p.rho_lim_est = r.ratio;
    }
    p.broyden = if p.mode == Mode::Demand
        && p.locked
        && !p.clamped
        && r.ratio > 0.0
        && r.ratio_ideal > 0.0
        && r.output_torque * p.t4_req > 0.0
        && p.t_c * p.t4_req > 0.0
    {
        // In magnitudes: reverse flow has all three torques negative.
        let x = [r.ratio_ideal.ln(), p.t_c.abs().ln()];
        let f = [
            (r.ratio / p.rho_target).ln(),
            (fx.nc * r.output_torque / p.t4_req).ln(),
        ];
        Some(Broyden::update(p.broyden, x, f))
    } else {
        None
    };
    let torque_ok = matches!(p.mode, Mode::FullLoad | Mode::RegenLimited)
        || (fx.nc * r.output_torque - p.t4_req).abs() <= tol * p.t4_req.abs().max(1e-6);
    let ratio_ok = if p.locked && !p.clamped {
        (r.ratio - p.rho_target).abs() <= tol * p.rho_target
    } else {
        (r.cr - old_cr).abs() <= tol && (!at_lim || (r.ratio - old_rho_lim).abs() <= tol * r.ratio)
    };
    torque_ok && ratio_ok
}
