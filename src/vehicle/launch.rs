//! The launch: a batch of vehicles (each its own design, placement, profile and step) advanced
//! in lockstep, every iteration of every step making ONE [`Solver::solve`] call for all of
//! them, so a GPU backend gets many jobs per call.
//!
//! # Model of one step (backward-facing, quasi-static)
//! With the speed prescribed (paper or CSV profile) the wheel torque follows from Eq. 28, the
//! brake from Eq. 25, and the chain of Table 1 is walked back to the engine. The motor at its
//! shaft gives `min(available, needed)`; everything upstream of the motor covers the rest.
//! The clutch follows Eq. 26 (with the cavity's actual ratio at its reduction limit) and
//! Eq. 36; the cavity is solved by the batch solver, iterating the tilt θ (ratio control,
//! [`super::control`]) and the cavity input torque until the actual cavity ratio meets the
//! engine-speed target and the cavity output torque meets the demand (relative 1e-9).
//! With the full-load profile the engine gives its full-load torque at the speed of maximum
//! power (or less while the CVT is at its reduction limit), the motor its available torque,
//! and the acceleration follows from the chain forward (explicit Euler in speed).
//!
//! After the solves, the torques are carried FORWARD through the chain from what the cavity
//! actually delivers, so every loss is `P_in − P_out` of its stage and the power balance
//! engine + motor = wheels + losses + inertia powers closes to round-off at every step.
//!
//! # When the cavity cannot carry the torque
//! A `gross_slip` (or `no_load`, `not_converged`, `infeasible_geometry`) cavity result is kept
//! in the time series as it is (the solver's zeros, its status). The step then treats the
//! cavity as carrying nothing: the clutch drags (Eq. 36), a motor downstream of the cavity
//! covers what it can of the shortfall, and any demand left uncovered is reported as
//! `wheel_torque_deficit` and makes the step `unmet_demand`. Nothing is hidden: such steps are
//! counted in the summary (`gross_slip_steps`, `unmet_demand_steps`) and excluded from the
//! cr / efficiency statistics.

use super::control::{ideal_ratio, ratio_limits, theta_for_ideal_ratio};
use super::driveline::Stage;
use super::engine::OperatingLine;
use super::motor::{rad_s_to_rpm, Placement};
use super::profile::{Profile, KMH_100};
use super::road::{road_load, wheel_torque};
use super::{Vehicle, VehicleError};
use crate::batch::{Job, Solver};
use crate::design::Design;
use crate::physics::{CavityResult, OperatingPoint, Status};
use serde::Serialize;

/// Largest ratio-control / torque iterations per step.
pub const MAX_ITERATIONS: u32 = 20;
/// Relative tolerance of the per-step iteration (torque and ratio) on the f64 CPU backend.
pub const ITERATION_RTOL: f64 = 1e-9;
/// The same on an f32 GPU backend: its cavity solves carry ~1e-6 relative noise, so 1e-9 is
/// never reached there (every step would run [`MAX_ITERATIONS`] and end `not_converged`).
/// 1e-5 matches the GPU's validated tolerances (ratio 1e-5 relative, cr 1e-5).
pub const ITERATION_RTOL_F32: f64 = 1e-5;

/// The per-step iteration tolerance for the backend that answers the solves.
pub fn iteration_rtol(solver: &Solver) -> f64 {
    match solver.backend_name() {
        "gpu" => ITERATION_RTOL_F32,
        _ => ITERATION_RTOL,
    }
}

/// One launch to simulate.
#[derive(Debug, Clone)]
pub struct LaunchCase {
    pub vehicle: Vehicle,
    pub design: Design,
    pub placement: Placement,
    pub profile: Profile,
    /// Time step [s].
    pub dt: f64,
}

impl LaunchCase {
    /// The paper's launch of the default vehicle and design at a placement, dt = 0.05 s.
    pub fn paper(placement: Placement) -> LaunchCase {
        LaunchCase {
            vehicle: Vehicle::default(),
            design: Design::default(),
            placement,
            profile: Profile::paper(),
            dt: 0.05,
        }
    }

    /// Reject what cannot be simulated (with the field and the allowed range).
    pub fn validate(&self, case: usize) -> Result<(), VehicleError> {
        self.vehicle.validate("vehicle")?;
        self.design
            .validate("design")
            .map_err(|source| VehicleError::Design { case, source })?;
        self.profile.validate()?;
        if !(self.dt.is_finite() && self.dt > 0.0 && self.dt <= 1.0) {
            return Err(VehicleError::BadStep(self.dt));
        }
        // A motor whose shaft never turns slower than the motor's maximum speed never runs.
        let e = &self.vehicle.engine;
        let shaft_min = match self.placement {
            Placement::P1Engine => Some(e.idle_speed()),
            Placement::P2CvtInput => Some(e.idle_speed() * self.vehicle.driveline.input_reduction_ratio),
            _ => None,
        };
        if let Some(w) = shaft_min {
            if w > self.vehicle.motor.max_speed() {
                return Err(VehicleError::MotorNeverRuns {
                    placement: self.placement,
                    motor_max_rpm: self.vehicle.motor.max_speed_rpm,
                    shaft_min_rpm: rad_s_to_rpm(w),
                });
            }
        }
        if ratio_limits(&self.design).is_none() {
            return Err(VehicleError::Profile(
                "the design's geometry has no contact at its tilt limits (ratio limits undefined)".into(),
            ));
        }
        Ok(())
    }
}

/// What limited a step, besides the cavity's own status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum StepStatus {
    #[default]
    Ok,
    /// The engine would need more than its full-load torque (the profile is infeasible).
    EngineOverload,
    /// The engine would turn faster than its maximum speed.
    EngineOverspeed,
    /// The chain could not deliver the wheel torque the profile asks for (cavity gross slip).
    UnmetDemand,
    /// The per-step iteration hit [`MAX_ITERATIONS`].
    NotConverged,
}

impl StepStatus {
    pub fn as_str(self) -> &'static str {
        match self {
            StepStatus::Ok => "ok",
            StepStatus::EngineOverload => "engine_overload",
            StepStatus::EngineOverspeed => "engine_overspeed",
            StepStatus::UnmetDemand => "unmet_demand",
            StepStatus::NotConverged => "not_converged",
        }
    }
}

/// One row of the time series. SI; shafts numbered as Table 1.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct StepRecord {
    pub time: f64,
    pub speed: f64,
    pub accel: f64,
    pub road_load: f64,
    /// Shaft speeds ω_2..ω_9 [rad/s] (ω_7 = ω_6, ω_9 = ω_8).
    pub omega: [f64; 8],
    /// Shaft torques T_2..T_9 [N·m] as Table 1 defines them (T_3 into the cavities, T_6 into
    /// the driveshaft, including the motor where it sits).
    pub torque: [f64; 8],
    pub theta: f64,
    pub ratio: f64,
    pub ratio_ideal: f64,
    pub cr: f64,
    pub cvt_efficiency: f64,
    /// Torque into ONE cavity [N·m] (what its cam sees).
    pub cavity_torque: f64,
    pub clutch_slip: f64,
    pub engine_speed: f64,
    pub engine_torque: f64,
    pub engine_power: f64,
    pub engine_full_load_torque: f64,
    pub motor_speed: f64,
    pub motor_torque: f64,
    pub motor_power: f64,
    pub motor_available_torque: f64,
    /// Torque the motor's shaft asked for [N·m] (the motor gave min(available, this)).
    pub motor_needed_torque: f64,
    pub fuel_rate: f64,
    pub brake_torque: f64,
    pub wheel_power: f64,
    pub wheel_torque_deficit: f64,
    /// Losses [W]: input reduction, cavities, output reduction, clutch, driveshaft,
    /// differential, brakes.
    pub loss_input_reduction: f64,
    pub loss_cvt: f64,
    pub loss_output_reduction: f64,
    pub loss_clutch: f64,
    pub loss_driveshaft: f64,
    pub loss_differential: f64,
    pub loss_brake: f64,
    /// Power into the engine and driveshaft inertias [W].
    pub inertia_power_engine: f64,
    pub inertia_power_driveshaft: f64,
    /// Cumulative energies [J].
    pub engine_energy: f64,
    pub motor_energy: f64,
    pub wheel_energy: f64,
    pub fuel_mass: f64,
    pub cavity_status: Status,
    pub step_status: StepStatus,
    pub iterations: u32,
    /// The motor covers all its shaft asks for (it carries the car alone when downstream of
    /// the cavity).
    pub motor_alone: bool,
}

impl StepRecord {
    /// Engine + motor − (wheels + every loss + inertia powers) [W]: zero to round-off.
    pub fn power_residual(&self) -> f64 {
        self.engine_power + self.motor_power
            - (self.wheel_power
                + self.loss_input_reduction
                + self.loss_cvt
                + self.loss_output_reduction
                + self.loss_clutch
                + self.loss_driveshaft
                + self.loss_differential
                + self.loss_brake
                + self.inertia_power_engine
                + self.inertia_power_driveshaft)
    }

    /// The largest power in the balance [W] (scale for the residual).
    pub fn power_scale(&self) -> f64 {
        self.engine_power.abs() + self.motor_power.abs() + self.wheel_power.abs()
    }
}

/// The time series of one launch.
#[derive(Debug, Clone, Default)]
pub struct TimeSeries {
    pub steps: Vec<StepRecord>,
}

/// Min and max of a quantity over some steps (None where no step qualifies).
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Range {
    pub min: f64,
    pub max: f64,
}

fn range_of(it: impl Iterator<Item = f64>) -> Option<Range> {
    let mut r: Option<Range> = None;
    for v in it {
        r = Some(match r {
            None => Range { min: v, max: v },
            Some(r) => Range {
                min: r.min.min(v),
                max: r.max.max(v),
            },
        });
    }
    r
}

/// The summary of one launch. SI, plus km/h and rpm where the field says so.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct LaunchSummary {
    pub placement: Placement,
    pub profile: &'static str,
    pub dt_s: f64,
    pub steps: usize,
    pub duration_s: f64,
    pub final_speed_kmh: f64,
    /// Mechanical energy the motor delivered [J].
    pub motor_energy_j: f64,
    /// Highest speed at which the motor still gives torque [km/h] (null: never).
    pub motor_active_until_kmh: Option<f64>,
    /// Speed up to which the motor covers everything its shaft asks for [km/h] (null: never).
    pub motor_alone_until_kmh: Option<f64>,
    /// The motor's shaft speed there [rpm].
    pub motor_alone_until_rpm: Option<f64>,
    /// Global slip cr over the steps whose cavity solve is `ok` (null: none).
    pub cr_min: Option<f64>,
    pub cr_max: Option<f64>,
    /// cr range while the motor carries the car alone / after, over `ok` steps.
    pub cr_motor_alone: Option<Range>,
    pub cr_after_motor_alone: Option<Range>,
    /// Energy efficiency of the cavities over the launch, ∫P_out dt / ∫P_in dt, `ok` steps.
    pub cvt_efficiency_mean: Option<f64>,
    /// Mechanical energy the engine delivered at its crank [J].
    pub engine_energy_j: f64,
    pub fuel_g: f64,
    /// Time to 100 km/h [s] (null where the profile never gets there).
    pub time_to_100_kmh_s: Option<f64>,
    /// Work at the wheels ∫T_9 ω_9 dt [J].
    pub wheel_energy_j: f64,
    /// Energy lost in the chain [J] (reductions, cavities, clutch, driveshaft, differential,
    /// brakes) and put into the engine and driveshaft inertias [J].
    pub loss_energy_j: f64,
    pub inertia_energy_j: f64,
    /// engine + motor − wheels − losses − inertia energy [J] (round-off).
    pub energy_residual_j: f64,
    pub gross_slip_steps: usize,
    /// Steps whose cavity solve is anything but `ok`.
    pub cavity_not_ok_steps: usize,
    pub engine_overload_steps: usize,
    pub engine_overspeed_steps: usize,
    pub unmet_demand_steps: usize,
    pub not_converged_steps: usize,
    /// No overload, overspeed or unmet demand.
    pub feasible: bool,
    pub max_engine_power_w: f64,
    pub cavity_solves: u64,
}

/// The result of one launch.
#[derive(Debug, Clone)]
pub struct LaunchOutcome {
    pub summary: LaunchSummary,
    pub series: TimeSeries,
}

/// Everything fixed for one case.
struct Fixed {
    ool: OperatingLine,
    rho_min: f64,
    theta_lim: f64,
    w_idle: f64,
    w_pmax: f64,
    nc: f64,
    ired: Stage,
    ored: Stage,
    diff: Stage,
    shaft: Stage,
}

/// The per-step iteration state of one case.
#[derive(Debug, Clone, Copy, Default)]
struct Plan {
    v: f64,
    a: f64,
    // wheel side
    w6: f64,
    w8: f64,
    dw6: f64,
    t9_req: f64,
    t_brake: f64,
    t8_req: f64,
    t6_req: f64,
    // clutch and CVT
    locked: bool,
    w5: f64,
    w_eng: f64,
    theta: f64,
    clamped: bool,
    rho_target: f64,
    t4_req: f64,
    t_c: f64,
    // estimates carried across iterations and steps
    cr_est: f64,
    rho_lim_est: f64,
    torque_ratio_est: f64,
    p_est: f64,
    /// Power the engine's share asks for downstream of the cavity, (T_6 − T_m3 + C ω_5) ω_5 [W].
    p_down: f64,
    /// Estimate of p_down / engine steady power, from the previous step.
    chain_eff_est: f64,
    iterations: u32,
    converged: bool,
    last: CavityResult,
    solved: bool,
}

struct CaseRun {
    fixed: Fixed,
    plan: Plan,
    n: usize,
    t: f64,
    v: f64,
    w_eng_prev: f64,
    done: bool,
    series: TimeSeries,
    solves: u64,
}

impl CaseRun {
    fn new(case: &LaunchCase) -> CaseRun {
        let veh = &case.vehicle;
        let d = &veh.driveline;
        let (rho_min, _) = ratio_limits(&case.design).unwrap_or((0.4, 2.5));
        let w_idle = veh.engine.idle_speed();
        let fixed = Fixed {
            ool: OperatingLine::new(&veh.engine),
            rho_min,
            theta_lim: case.design.theta_limit(),
            w_idle,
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
        };
        let plan = Plan {
            cr_est: 0.0,
            rho_lim_est: rho_min,
            torque_ratio_est: 0.93 / rho_min,
            chain_eff_est: 0.85,
            ..Default::default()
        };
        CaseRun {
            fixed,
            plan,
            n: 0,
            t: 0.0,
            v: 0.0,
            w_eng_prev: w_idle,
            done: false,
            series: TimeSeries::default(),
            solves: 0,
        }
    }
}

fn motor_avail(case: &LaunchCase, p: Placement, w: f64) -> f64 {
    if case.placement == p {
        case.vehicle.motor.available_torque(w)
    } else {
        0.0
    }
}

/// Set the wheel side of the step (speed, acceleration, demand down to shaft 6).
fn wheel_side(case: &LaunchCase, fx: &Fixed, p: &mut Plan) {
    let veh = &case.vehicle;
    let (b, d) = (&veh.body, &veh.driveline);
    p.w8 = p.v / b.tire_radius;
    p.w6 = p.w8 / d.differential_ratio;
    let dw9 = p.a / b.tire_radius;
    p.dw6 = dw9 / d.differential_ratio;
    if case.profile.is_prescribed() {
        p.t9_req = wheel_torque(b, &veh.road, p.v, p.a);
        // Eq. 25 (erratum): the brakes cover a negative demand, including the driveshaft
        // inertia reflected to the wheels.
        let reflected = d.driveshaft_inertia * d.differential_efficiency * dw9
            / (d.differential_ratio * d.differential_ratio);
        p.t_brake = (-(p.t9_req + reflected)).max(0.0);
        p.t8_req = p.t9_req + p.t_brake;
        let tm4 = motor_avail(case, Placement::P4Wheels, p.w8).min(p.t8_req.max(0.0));
        let t7 = fx.diff.backward(p.t8_req - tm4);
        p.t6_req = fx.shaft.backward(t7 + d.driveshaft_inertia * p.dw6);
        // The engine's operating point for this step comes from the power its share asks for
        // downstream of the cavity, over the chain efficiency of the previous step (kept out of
        // the cavity iteration, so the iteration only matches θ and torque).
        let tm3 = motor_avail(case, Placement::P3Driveshaft, p.w6).min(p.t6_req.max(0.0));
        p.p_down = ((p.t6_req - tm3).max(0.0) + d.clutch_dissipation * p.w6) * p.w6;
        p.p_est = p.p_down / p.chain_eff_est;
    } else {
        p.t9_req = 0.0;
        p.t_brake = 0.0;
        p.t8_req = 0.0;
        p.t6_req = 0.0;
    }
}

/// Plan the next cavity solve of a case from its current estimates.
fn plan_solve(case: &LaunchCase, fx: &Fixed, p: &mut Plan, w_eng_prev: f64, dt: f64) -> OperatingPoint {
    let veh = &case.vehicle;
    let d = &veh.driveline;
    let rt_adq = d.rt_adq();
    let design = &case.design;
    // Clutch (Eq. 26) and engine speed (ratio control).
    p.locked = p.w6 >= rt_adq * p.rho_lim_est * fx.w_idle;
    if !p.locked {
        p.theta = fx.theta_lim;
        p.clamped = true;
        p.w_eng = fx.w_idle;
        p.w5 = rt_adq * p.rho_lim_est * fx.w_idle;
        p.rho_target = p.rho_lim_est;
    } else {
        p.w5 = p.w6;
        let w_des = if case.profile.is_prescribed() {
            fx.ool.speed_for_power(p.p_est)
        } else {
            fx.w_pmax
        }
        .clamp(fx.w_idle, veh.engine.max_speed());
        // Rate limit of the ratio control on the engine-speed target.
        let dw_max = super::motor::rpm_to_rad_s(veh.engine.speed_rate_limit_rpm_per_s) * dt;
        let w_des = w_des
            .clamp(w_eng_prev - dw_max, w_eng_prev + dw_max)
            .max(fx.w_idle);
        p.rho_target = p.w5 / (rt_adq * w_des);
        let slip = (1.0 - p.cr_est).max(1e-3);
        let (theta, clamped) = theta_for_ideal_ratio(design, p.rho_target / slip);
        p.theta = theta;
        p.clamped = clamped;
        p.w_eng = if clamped {
            let rho = ideal_ratio(design, theta).unwrap_or(fx.rho_min) * slip;
            (p.w5 / (rt_adq * rho)).max(fx.w_idle)
        } else {
            w_des
        };
    }
    let w_in = d.input_reduction_ratio * p.w_eng;
    if case.profile.is_prescribed() {
        let tm3 = motor_avail(case, Placement::P3Driveshaft, p.w6).min(p.t6_req.max(0.0));
        let t6c = p.t6_req - tm3;
        let t5 = t6c + d.clutch_dissipation * p.w5;
        p.t4_req = fx.ored.backward(t5);
        let per_cavity = p.t4_req / fx.nc;
        p.t_c = if p.solved && p.last.status == Status::Ok && p.last.output_torque > 0.0 {
            p.t_c * per_cavity / p.last.output_torque
        } else {
            per_cavity / p.torque_ratio_est
        };
    } else {
        // Full load: the engine's full-load torque (and the motor's available torque at p1,
        // p2) drive the cavity.
        let e = &veh.engine;
        let dw = (p.w_eng - w_eng_prev) / dt;
        let t_eng = e.full_load_torque_at(p.w_eng);
        let tm1 = motor_avail(case, Placement::P1Engine, p.w_eng);
        let t2 = t_eng + tm1 - e.inertia * dw;
        let tm2 = motor_avail(case, Placement::P2CvtInput, w_in);
        p.t_c = (fx.ired.forward(t2) + tm2) / fx.nc;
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
fn absorb(case: &LaunchCase, fx: &Fixed, p: &mut Plan, r: CavityResult, tol: f64) -> bool {
    p.last = r;
    p.solved = true;
    p.iterations += 1;
    if r.status != Status::Ok {
        // Nothing to iterate on: the step keeps this status (see the module doc).
        return true;
    }
    let old_cr = p.cr_est;
    p.cr_est = r.cr;
    if r.input_torque > 0.0 {
        p.torque_ratio_est = r.output_torque / r.input_torque;
    }
    let at_lim = (p.theta - fx.theta_lim).abs() < 1e-12;
    let old_rho_lim = p.rho_lim_est;
    if at_lim {
        p.rho_lim_est = r.ratio;
    }
    let torque_ok = !case.profile.is_prescribed()
        || (fx.nc * r.output_torque - p.t4_req).abs() <= tol * p.t4_req.abs().max(1e-6);
    let ratio_ok = if p.locked && !p.clamped {
        (r.ratio - p.rho_target).abs() <= tol * p.rho_target
    } else {
        (r.cr - old_cr).abs() <= tol && (!at_lim || (r.ratio - old_rho_lim).abs() <= tol * r.ratio)
    };
    torque_ok && ratio_ok
}

/// Close a step: carry the torques forward from what the cavity delivers, book every power.
fn finish_step(
    case: &LaunchCase,
    fx: &Fixed,
    p: &Plan,
    time: f64,
    w_eng_prev: f64,
    prev: Option<&StepRecord>,
    iteration_tol: f64,
) -> StepRecord {
    let veh = &case.vehicle;
    let (b, d, e) = (&veh.body, &veh.driveline, &veh.engine);
    let dt = case.dt;
    let ok = p.last.status == Status::Ok;
    let w_eng = p.w_eng;
    let w2 = w_eng;
    let w3 = d.input_reduction_ratio * w2;
    let dw_eng = (w_eng - w_eng_prev) / dt;
    let (t3, t4, w4, w5) = if ok {
        let w4 = p.last.output_speed;
        (
            fx.nc * p.last.input_torque,
            fx.nc * p.last.output_torque,
            w4,
            d.output_reduction_ratio * w4,
        )
    } else {
        (0.0, 0.0, p.w5 / d.output_reduction_ratio, p.w5)
    };
    let mut rec = StepRecord {
        time,
        speed: p.v,
        road_load: road_load(b, &veh.road, p.v),
        theta: p.theta,
        ratio: p.last.ratio,
        ratio_ideal: p.last.ratio_ideal,
        cr: p.last.cr,
        cvt_efficiency: p.last.efficiency,
        cavity_torque: p.t_c,
        cavity_status: p.last.status,
        iterations: p.iterations,
        ..Default::default()
    };
    // Upstream of the cavity: motor at p2 / p1, input reduction, engine.
    let (tm1, tm2, t2, t_eng, needed_up);
    if case.profile.is_prescribed() {
        let need2 = t3.max(0.0);
        tm2 = motor_avail(case, Placement::P2CvtInput, w3).min(need2);
        t2 = fx.ired.backward(t3 - tm2);
        let need1 = (t2 + e.inertia * dw_eng).max(0.0);
        tm1 = motor_avail(case, Placement::P1Engine, w2).min(need1);
        t_eng = t2 + e.inertia * dw_eng - tm1;
        needed_up = match case.placement {
            Placement::P1Engine => need1,
            Placement::P2CvtInput => need2,
            _ => 0.0,
        };
    } else {
        t_eng = e.full_load_torque_at(w2);
        tm1 = motor_avail(case, Placement::P1Engine, w2);
        t2 = t_eng + tm1 - e.inertia * dw_eng;
        tm2 = motor_avail(case, Placement::P2CvtInput, w3);
        needed_up = f64::INFINITY;
    }
    let t3_in = t3 - tm2;
    // Downstream: output reduction, clutch, motor at p3, driveshaft, differential, motor at p4.
    let t5 = fx.ored.forward(t4);
    let w6 = p.w6;
    let t6c = t5 - d.clutch_dissipation * w5;
    let (a, dw6, tm3, tm4, t6, t7, t8d, t8, t9, needed_down);
    if case.profile.is_prescribed() {
        a = p.a;
        dw6 = p.dw6;
        let need3 = (p.t6_req - t6c).max(0.0);
        tm3 = motor_avail(case, Placement::P3Driveshaft, w6).min(need3);
        t6 = t6c + tm3;
        t7 = fx.shaft.forward(t6) - d.driveshaft_inertia * dw6;
        t8d = fx.diff.forward(t7);
        let need4 = (p.t8_req - t8d).max(0.0);
        tm4 = motor_avail(case, Placement::P4Wheels, p.w8).min(need4);
        t8 = t8d + tm4;
        t9 = t8 - p.t_brake;
        needed_down = match case.placement {
            Placement::P3Driveshaft => need3,
            Placement::P4Wheels => need4,
            _ => 0.0,
        };
    } else {
        tm3 = motor_avail(case, Placement::P3Driveshaft, w6);
        t6 = t6c + tm3;
        let x = fx.shaft.forward(t6);
        tm4 = motor_avail(case, Placement::P4Wheels, p.w8);
        let (rw, rtd, ed, it) = (
            b.tire_radius,
            d.differential_ratio,
            d.differential_efficiency,
            d.driveshaft_inertia,
        );
        let m_eff = rw * b.mass + 4.0 * b.wheel_inertia / rw + ed * it / (rtd * rtd * rw);
        let mut acc = (ed * x / rtd + tm4 - rw * road_load(b, &veh.road, p.v)) / m_eff;
        if p.v <= 0.0 {
            acc = acc.max(0.0);
        }
        a = acc;
        dw6 = a / (rw * rtd);
        t7 = x - it * dw6;
        t8d = fx.diff.forward(t7);
        t8 = t8d + tm4;
        t9 = t8;
        needed_down = f64::INFINITY;
    }
    let tm = tm1 + tm2 + tm3 + tm4;
    let w_m = match case.placement {
        Placement::None => 0.0,
        Placement::P1Engine => w2,
        Placement::P2CvtInput => w3,
        Placement::P3Driveshaft => w6,
        Placement::P4Wheels => p.w8,
    };
    let needed = match case.placement {
        Placement::P1Engine | Placement::P2CvtInput => needed_up,
        Placement::P3Driveshaft | Placement::P4Wheels => needed_down,
        Placement::None => 0.0,
    };
    let avail = if case.placement == Placement::None {
        0.0
    } else {
        veh.motor.available_torque(w_m)
    };
    rec.accel = a;
    rec.omega = [w2, w3, w4, w5, w6, w6, p.w8, p.w8];
    rec.torque = [t2, t3, t4, t5, t6, t7, t8, t9];
    rec.clutch_slip = if w5 > 0.0 { 1.0 - w6 / w5 } else { 0.0 };
    rec.engine_speed = w2;
    rec.engine_torque = t_eng;
    rec.engine_power = t_eng * w2;
    rec.engine_full_load_torque = e.full_load_torque_at(w2);
    rec.motor_speed = w_m;
    rec.motor_torque = tm;
    rec.motor_power = tm * w_m;
    rec.motor_available_torque = avail;
    rec.motor_needed_torque = if needed.is_finite() { needed } else { avail };
    rec.motor_alone = case.placement != Placement::None
        && needed.is_finite()
        && needed > 0.0
        && tm >= needed * (1.0 - 1e-12);
    rec.fuel_rate = e.fuel_rate(w2, t_eng);
    rec.brake_torque = p.t_brake;
    rec.wheel_power = t9 * p.w8;
    rec.wheel_torque_deficit = if case.profile.is_prescribed() {
        p.t9_req - t9
    } else {
        0.0
    };
    rec.inertia_power_engine = e.inertia * dw_eng * w2;
    rec.inertia_power_driveshaft = d.driveshaft_inertia * dw6 * w6;
    rec.loss_input_reduction = t2 * w2 - t3_in * w3;
    rec.loss_cvt = t3 * w3 - t4 * w4;
    rec.loss_output_reduction = t4 * w4 - t5 * w5;
    rec.loss_clutch = t5 * w5 - t6c * w6;
    rec.loss_driveshaft = t6 * w6 - (t7 + d.driveshaft_inertia * dw6) * w6;
    rec.loss_differential = t7 * w6 - t8d * p.w8;
    rec.loss_brake = p.t_brake * p.w8;
    rec.step_status = if !p.converged && ok {
        StepStatus::NotConverged
    } else {
        StepStatus::Ok
    };
    // A deficit below what the step iteration resolves (10× its tolerance, at least 1e-6)
    // is convergence noise, not an unmet demand.
    let tol = (10.0 * iteration_tol).max(1e-6) * p.t9_req.abs().max(1.0);
    if rec.wheel_torque_deficit > tol {
        rec.step_status = StepStatus::UnmetDemand;
    }
    if w2 > e.max_speed() * (1.0 + 1e-9) {
        rec.step_status = StepStatus::EngineOverspeed;
    }
    if t_eng > rec.engine_full_load_torque * (1.0 + 1e-9) + 1e-9 {
        rec.step_status = StepStatus::EngineOverload;
    }
    // Cumulative energies (trapezoid rule).
    if let Some(prev) = prev {
        let tr = |a: f64, b: f64| 0.5 * (a + b) * dt;
        rec.engine_energy = prev.engine_energy + tr(prev.engine_power, rec.engine_power);
        rec.motor_energy = prev.motor_energy + tr(prev.motor_power, rec.motor_power);
        rec.wheel_energy = prev.wheel_energy + tr(prev.wheel_power, rec.wheel_power);
        rec.fuel_mass = prev.fuel_mass + tr(prev.fuel_rate, rec.fuel_rate);
    }
    rec
}

/// Run a batch of launches in lockstep. Each iteration of each step is ONE call of
/// `solver.solve` with one job per unfinished launch. Results in case order.
pub fn run_launches(solver: &Solver, cases: &[LaunchCase]) -> Result<Vec<LaunchOutcome>, VehicleError> {
    for (i, c) in cases.iter().enumerate() {
        c.validate(i)?;
    }
    let designs: Vec<Design> = cases.iter().map(|c| c.design).collect();
    let mut runs: Vec<CaseRun> = cases.iter().map(CaseRun::new).collect();
    let tol = iteration_rtol(solver);
    loop {
        // Start a step for every unfinished case.
        let mut active: Vec<usize> = Vec::new();
        for (i, (c, r)) in cases.iter().zip(runs.iter_mut()).enumerate() {
            if r.done {
                continue;
            }
            r.t = r.n as f64 * c.dt;
            let (v, a) = if c.profile.is_prescribed() {
                c.profile.speed_accel(r.t)
            } else {
                (r.v, 0.0)
            };
            let p = &mut r.plan;
            p.v = v;
            p.a = a;
            p.iterations = 0;
            p.converged = false;
            p.solved = false;
            wheel_side(c, &r.fixed, p);
            active.push(i);
        }
        if active.is_empty() {
            break;
        }
        // Iterate the cavity solves of all active cases together.
        let mut pending = active.clone();
        for _ in 0..MAX_ITERATIONS {
            if pending.is_empty() {
                break;
            }
            let mut jobs = Vec::with_capacity(pending.len());
            for &i in &pending {
                let r = &mut runs[i];
                let w_prev = r.w_eng_prev;
                let op = plan_solve(&cases[i], &r.fixed, &mut r.plan, w_prev, cases[i].dt);
                jobs.push(Job {
                    design: i as u32,
                    point: op,
                });
            }
            let results = solver.solve(&designs, &jobs)?;
            let mut still = Vec::with_capacity(pending.len());
            for (&i, res) in pending.iter().zip(results) {
                let r = &mut runs[i];
                r.solves += 1;
                if absorb(&cases[i], &r.fixed, &mut r.plan, res, tol) {
                    r.plan.converged = true;
                } else {
                    still.push(i);
                }
            }
            pending = still;
        }
        // Close the step.
        for &i in &active {
            let c = &cases[i];
            let r = &mut runs[i];
            let rec = finish_step(
                c,
                &r.fixed,
                &r.plan,
                r.t,
                r.w_eng_prev,
                r.series.steps.last(),
                tol,
            );
            r.w_eng_prev = rec.engine_speed;
            let p_ss = rec.engine_power - rec.inertia_power_engine;
            if p_ss > 100.0 && r.plan.p_down > 0.0 {
                r.plan.chain_eff_est = (r.plan.p_down / p_ss).clamp(0.05, 20.0);
            }
            r.series.steps.push(rec);
            r.n += 1;
            match &c.profile {
                Profile::FullLoad {
                    target_speed,
                    max_duration,
                } => {
                    r.v = (r.v + rec.accel * c.dt).max(0.0);
                    if rec.speed >= *target_speed || r.t + c.dt > *max_duration + 1e-9 {
                        r.done = true;
                    }
                }
                p => {
                    if r.n as f64 * c.dt > p.duration() + 1e-9 {
                        r.done = true;
                    }
                }
            }
        }
    }
    Ok(cases
        .iter()
        .zip(runs)
        .map(|(c, r)| LaunchOutcome {
            summary: summarize(c, &r.series, r.solves),
            series: r.series,
        })
        .collect())
}

/// Linear interpolation of `y` where `x` crosses `x0` between two points.
fn cross(x_a: f64, x_b: f64, x0: f64, y_a: f64, y_b: f64) -> f64 {
    if (x_b - x_a).abs() < 1e-300 {
        return y_a;
    }
    let f = ((x0 - x_a) / (x_b - x_a)).clamp(0.0, 1.0);
    y_a + f * (y_b - y_a)
}

/// Summarize a time series.
pub fn summarize(case: &LaunchCase, ts: &TimeSeries, solves: u64) -> LaunchSummary {
    let s = &ts.steps;
    let kmh = 3.6;
    let last = s.last().copied().unwrap_or_default();
    let motor_max = case.vehicle.motor.max_speed();
    // Motor active until.
    let motor_active_until_kmh = s.iter().rposition(|r| r.motor_torque > 1e-9).map(|j| {
        if j + 1 < s.len() && s[j].motor_speed <= motor_max && s[j + 1].motor_speed > motor_max {
            cross(
                s[j].motor_speed,
                s[j + 1].motor_speed,
                motor_max,
                s[j].speed,
                s[j + 1].speed,
            ) * kmh
        } else {
            s[j].speed * kmh
        }
    });
    // Motor alone until: the end of the first run of `motor_alone` steps.
    let mut alone_until = None;
    if let Some(first) = s.iter().position(|r| r.motor_alone) {
        let j = s[first..]
            .iter()
            .position(|r| !r.motor_alone)
            .map_or(s.len() - 1, |k| first + k - 1);
        let (v, w) = if j + 1 < s.len() {
            let (a, b) = (&s[j], &s[j + 1]);
            if a.motor_speed <= motor_max && b.motor_speed > motor_max {
                (
                    cross(a.motor_speed, b.motor_speed, motor_max, a.speed, b.speed),
                    motor_max,
                )
            } else {
                let (ma, mb) = (
                    a.motor_available_torque - a.motor_needed_torque,
                    b.motor_available_torque - b.motor_needed_torque,
                );
                (
                    cross(ma, mb, 0.0, a.speed, b.speed),
                    cross(ma, mb, 0.0, a.motor_speed, b.motor_speed),
                )
            }
        } else {
            (s[j].speed, s[j].motor_speed)
        };
        alone_until = Some((v * kmh, rad_s_to_rpm(w)));
    }
    let ok = |r: &&StepRecord| r.cavity_status == Status::Ok;
    let cr = range_of(s.iter().filter(ok).map(|r| r.cr));
    let cr_alone = range_of(s.iter().filter(ok).filter(|r| r.motor_alone).map(|r| r.cr));
    let alone_end = alone_until.map(|(v, _)| v / kmh);
    let cr_after = alone_end.and_then(|v_end| {
        range_of(
            s.iter()
                .filter(ok)
                .filter(|r| r.speed > v_end && !r.motor_alone)
                .map(|r| r.cr),
        )
    });
    // CVT energy efficiency over ok steps (rectangle rule on the steps' powers).
    let (mut e_in, mut e_out) = (0.0, 0.0);
    for r in s.iter().filter(ok) {
        e_in += r.torque[1] * r.omega[1];
        e_out += r.torque[2] * r.omega[2];
    }
    let time_to_100 = s
        .windows(2)
        .find(|w| w[0].speed < KMH_100 && w[1].speed >= KMH_100)
        .map(|w| cross(w[0].speed, w[1].speed, KMH_100, w[0].time, w[1].time));
    let dt = case.dt;
    let integ = |f: &dyn Fn(&StepRecord) -> f64| -> f64 {
        s.windows(2).map(|w| 0.5 * (f(&w[0]) + f(&w[1])) * dt).sum()
    };
    let loss = integ(&|r| {
        r.loss_input_reduction
            + r.loss_cvt
            + r.loss_output_reduction
            + r.loss_clutch
            + r.loss_driveshaft
            + r.loss_differential
            + r.loss_brake
    });
    let inertia = integ(&|r| r.inertia_power_engine + r.inertia_power_driveshaft);
    let count = |f: &dyn Fn(&StepRecord) -> bool| s.iter().filter(|r| f(r)).count();
    let overload = count(&|r| r.step_status == StepStatus::EngineOverload);
    let overspeed = count(&|r| r.step_status == StepStatus::EngineOverspeed);
    let unmet = count(&|r| r.step_status == StepStatus::UnmetDemand);
    LaunchSummary {
        placement: case.placement,
        profile: case.profile.name(),
        dt_s: dt,
        steps: s.len(),
        duration_s: last.time,
        final_speed_kmh: last.speed * kmh,
        motor_energy_j: last.motor_energy,
        motor_active_until_kmh,
        motor_alone_until_kmh: alone_until.map(|x| x.0),
        motor_alone_until_rpm: alone_until.map(|x| x.1),
        cr_min: cr.map(|r| r.min),
        cr_max: cr.map(|r| r.max),
        cr_motor_alone: cr_alone,
        cr_after_motor_alone: cr_after,
        cvt_efficiency_mean: if e_in > 0.0 { Some(e_out / e_in) } else { None },
        engine_energy_j: last.engine_energy,
        fuel_g: last.fuel_mass,
        time_to_100_kmh_s: time_to_100,
        wheel_energy_j: last.wheel_energy,
        loss_energy_j: loss,
        inertia_energy_j: inertia,
        energy_residual_j: last.engine_energy + last.motor_energy - last.wheel_energy - loss - inertia,
        gross_slip_steps: count(&|r| r.cavity_status == Status::GrossSlip),
        cavity_not_ok_steps: count(&|r| r.cavity_status != Status::Ok),
        engine_overload_steps: overload,
        engine_overspeed_steps: overspeed,
        unmet_demand_steps: unmet,
        not_converged_steps: count(&|r| r.step_status == StepStatus::NotConverged),
        feasible: overload + overspeed + unmet == 0,
        max_engine_power_w: s.iter().map(|r| r.engine_power).fold(0.0, f64::max),
        cavity_solves: solves,
    }
}

/// The change of a launch summary when the time step is halved.
#[derive(Debug, Clone, Serialize)]
pub struct StepHalving {
    pub dt_s: f64,
    pub dt_half_s: f64,
    /// (metric, value at dt, value at dt/2, relative change) for every numeric summary
    /// metric that both runs have.
    pub metrics: Vec<(String, f64, f64, f64)>,
    /// The largest relative change over the metrics.
    pub max_relative_change: f64,
}

fn metrics_of(s: &LaunchSummary) -> Vec<(&'static str, Option<f64>)> {
    vec![
        ("motor_energy_j", Some(s.motor_energy_j)),
        ("motor_active_until_kmh", s.motor_active_until_kmh),
        ("motor_alone_until_kmh", s.motor_alone_until_kmh),
        ("motor_alone_until_rpm", s.motor_alone_until_rpm),
        ("cr_min", s.cr_min),
        ("cr_max", s.cr_max),
        ("cvt_efficiency_mean", s.cvt_efficiency_mean),
        ("engine_energy_j", Some(s.engine_energy_j)),
        ("fuel_g", Some(s.fuel_g)),
        ("time_to_100_kmh_s", s.time_to_100_kmh_s),
        ("wheel_energy_j", Some(s.wheel_energy_j)),
    ]
}

/// Compare two summaries of the same launch at dt and dt/2.
pub fn compare_halving(coarse: &LaunchSummary, fine: &LaunchSummary) -> StepHalving {
    let mut metrics = Vec::new();
    let mut worst: f64 = 0.0;
    for ((name, a), (_, b)) in metrics_of(coarse).into_iter().zip(metrics_of(fine)) {
        if let (Some(a), Some(b)) = (a, b) {
            let rel = if a == b {
                0.0
            } else {
                (b - a).abs() / a.abs().max(b.abs()).max(1e-12)
            };
            worst = worst.max(rel);
            metrics.push((name.to_string(), a, b, rel));
        }
    }
    StepHalving {
        dt_s: coarse.dt_s,
        dt_half_s: fine.dt_s,
        metrics,
        max_relative_change: worst,
    }
}

/// Run every case at its dt and at dt/2 (all in one lockstep batch) and report the change.
/// Returns the outcomes at dt and the halving reports, in case order.
pub fn step_halving(
    solver: &Solver,
    cases: &[LaunchCase],
) -> Result<(Vec<LaunchOutcome>, Vec<StepHalving>), VehicleError> {
    let mut all: Vec<LaunchCase> = cases.to_vec();
    all.extend(cases.iter().map(|c| LaunchCase {
        dt: c.dt / 2.0,
        ..c.clone()
    }));
    let mut out = run_launches(solver, &all)?;
    let fine = out.split_off(cases.len());
    let reports = out
        .iter()
        .zip(&fine)
        .map(|(a, b)| compare_halving(&a.summary, &b.summary))
        .collect();
    Ok((out, reports))
}
