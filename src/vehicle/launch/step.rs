//! Closing a step: the torques carried FORWARD through the chain of Table 1 from what the
//! cavity actually delivers, every loss booked as `P_in − P_out` of its stage, so
//! engine + motor = wheels + losses + inertia powers to round-off at every step.
//!
//! A step is closed in one of three ways ([`Mode`]):
//! - `Demand`: the trace's wheel torque is walked back to the cavity (the cavity was solved
//!   for it); motors give `min(available, needed)`, the engine covers the rest upstream.
//! - `FullLoad`: the engine at its full-load torque, the motor at its available torque, the
//!   acceleration follows from the chain forward (the full-load launch, and a trace step the
//!   engine cannot carry).
//! - `Delivered`: the cavity result of the demand solve is kept (it carries nothing when it is
//!   not `ok`), the engine covers what the cavity takes, the motor gives its available torque
//!   and the acceleration follows from what reaches the wheels (a trace step whose cavity
//!   cannot carry its share while the motor is saturated).
//! - `RegenLimited`: a regeneration step through the cavity with the motor at its limit and
//!   the engine motored; the friction brakes take the rest of the braking demand.
//!
//! In a regeneration step ([`Phase::Regen`], `Demand` mode) the braking demand is walked back
//! through the closed clutch into the cavity (reverse flow); the engine, motored at fuel
//! cut-off, gives −T_f and the p1 / p2 motor absorbs the rest.

use super::plan::{fixed_torques, motor_avail, Fixed, Mode, Plan};
use super::LaunchCase;
use crate::physics::Status;
use crate::vehicle::motor::Placement;
use crate::vehicle::road::road_load;
use serde::Serialize;

/// What the powertrain does in a step (docs/model.md, Drive cycles).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// The engine (and motor) drive the wheels through the closed or slipping clutch.
    #[default]
    Drive,
    /// The trace is at rest: the clutch is open, the brakes hold the car, the engine idles
    /// (or is off with stop-start); the cavity is not asked (`no_load`).
    Standstill,
    /// A braking demand at the wheels: the clutch is open, a motor downstream of the CVT
    /// (p3, p4) regenerates within its limits and the battery's, the friction brakes take
    /// the rest; the engine idles; the cavity is not asked (`no_load`).
    Overrun,
    /// A braking demand regenerated through the cavity: the clutch closed, the cavity in
    /// reverse power flow (the output disk driving), the p1 / p2 motor regenerating within
    /// its limits and the battery's, the engine motored at fuel cut-off (no fuel), the
    /// friction brakes taking what the motor cannot.
    Regen,
}

impl Phase {
    pub const ALL: [Phase; 4] = [Phase::Drive, Phase::Standstill, Phase::Overrun, Phase::Regen];

    pub fn as_str(self) -> &'static str {
        match self {
            Phase::Drive => "drive",
            Phase::Standstill => "standstill",
            Phase::Overrun => "overrun",
            Phase::Regen => "regen",
        }
    }

    /// The clutch is closed (or slipping, Eq. 26) and the cavity carries the step's torque.
    pub fn clutch_closed(self) -> bool {
        matches!(self, Phase::Drive | Phase::Regen)
    }
}

/// What limited a step, besides the cavity's own status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum StepStatus {
    #[default]
    Ok,
    /// The trace asked for more than the engine's full-load torque: the step ran the engine
    /// at full load (and the motor at its limit) and the vehicle fell behind the trace.
    EngineOverload,
    /// The engine would turn faster than its maximum speed.
    EngineOverspeed,
    /// The chain could not deliver the wheel torque the trace asks for (the cavity cannot
    /// carry the engine's share, the motor is saturated): the step ran on what reached the
    /// wheels and the vehicle fell behind the trace.
    UnmetDemand,
    /// The per-step iteration hit [`super::MAX_ITERATIONS`].
    NotConverged,
}

impl StepStatus {
    pub const ALL: [StepStatus; 5] = [
        StepStatus::Ok,
        StepStatus::EngineOverload,
        StepStatus::EngineOverspeed,
        StepStatus::UnmetDemand,
        StepStatus::NotConverged,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            StepStatus::Ok => "ok",
            StepStatus::EngineOverload => "engine_overload",
            StepStatus::EngineOverspeed => "engine_overspeed",
            StepStatus::UnmetDemand => "unmet_demand",
            StepStatus::NotConverged => "not_converged",
        }
    }

    /// A step that delivered less than the trace asked for (a hand-over transient or an
    /// underpowered vehicle): the vehicle falls behind the trace.
    pub fn is_limited(self) -> bool {
        matches!(self, StepStatus::EngineOverload | StepStatus::UnmetDemand)
    }
}

/// One row of the time series. SI; shafts numbered as Table 1.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct StepRecord {
    pub time: f64,
    /// Achieved vehicle speed [m/s].
    pub speed: f64,
    /// Speed the trace asks for at this time [m/s] (the full-load launch has no trace: its
    /// own speed).
    pub trace_speed: f64,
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
    /// Wheel torque the trace asked for but the chain did not deliver [N·m] (0 where the
    /// step met the trace; a limited step's shortfall against the trace's demand).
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
    /// Drive, standstill or overrun.
    pub phase: Phase,
    /// The engine runs (false: off by stop-start).
    pub engine_on: bool,
    /// Battery internal power [W] (discharge positive; 0 without a motor) and its loss
    /// P_b − P_motor [W] (≥ 0).
    pub battery_power: f64,
    pub loss_battery: f64,
    /// Mechanical power the motor regenerates [W] (≥ 0).
    pub regen_power: f64,
    /// Battery state of charge [-] (trapezoid rule, within its window).
    pub soc: f64,
    /// Cumulative battery internal energy out [J] (= (SOC_0 − SOC) · capacity).
    pub battery_energy: f64,
    pub cavity_status: Status,
    pub step_status: StepStatus,
    /// Cavity solves (exact model) or map evaluations (map model) in this step.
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

    /// Engine + battery − (wheels + every loss, the battery's included, + inertia powers)
    /// [W]: the same books with the battery's stored power in place of the motor's
    /// mechanical power; zero to round-off.
    pub fn power_residual_electric(&self) -> f64 {
        self.power_residual() + self.battery_power - self.motor_power - self.loss_battery
    }

    /// The largest power in the balance [W] (scale for the residual).
    pub fn power_scale(&self) -> f64 {
        self.engine_power.abs() + self.motor_power.abs() + self.wheel_power.abs()
    }

    /// Trace speed − achieved speed [m/s]: ≥ 0 but for the step after a full-load rerun that
    /// gave more than the trace needed (a p1/p2 motor at its available torque, or the engine's
    /// ratio choice at full load; a p3/p4 motor is held to the trace): measured up to 0.25
    /// km/h ahead on UDDS at 0.05 s (docs/model.md, Trace following).
    pub fn speed_deficit(&self) -> f64 {
        self.trace_speed - self.speed
    }
}

/// The time series of one launch.
#[derive(Debug, Clone, Default)]
pub struct TimeSeries {
    pub steps: Vec<StepRecord>,
}

/// Upstream of the cavity (motor at p2 / p1, input reduction, engine).
struct Upstream {
    w2: f64,
    w3: f64,
    t2: f64,
    t3_in: f64,
    t_eng: f64,
    tm1: f64,
    tm2: f64,
    /// Torque the motor's shaft asked for, where the motor sits upstream (∞: full load).
    needed: f64,
}

/// Downstream of the cavity (output reduction, clutch, motor at p3, driveshaft,
/// differential, motor at p4, brakes).
struct Downstream {
    a: f64,
    dw6: f64,
    t5: f64,
    t6c: f64,
    t6: f64,
    t7: f64,
    t8d: f64,
    t8: f64,
    t9: f64,
    tm3: f64,
    tm4: f64,
    /// Friction brake torque at the wheels [N·m].
    brake: f64,
    /// Torque the motor's shaft asked for, where the motor sits downstream (∞: forward).
    needed: f64,
}

/// Shaft speeds and the torques the cavity delivered.
struct Cavity {
    t3: f64,
    t4: f64,
    w4: f64,
    w5: f64,
}

fn cavity_side(case: &LaunchCase, fx: &Fixed, p: &Plan) -> Cavity {
    let d = &case.vehicle.driveline;
    if p.last.status == Status::Ok {
        let w4 = p.last.output_speed;
        Cavity {
            t3: fx.nc * p.last.input_torque,
            t4: fx.nc * p.last.output_torque,
            w4,
            w5: d.output_reduction_ratio * w4,
        }
    } else {
        Cavity {
            t3: 0.0,
            t4: 0.0,
            w4: p.w5 / d.output_reduction_ratio,
            w5: p.w5,
        }
    }
}

impl Upstream {
    /// The upstream side at engine speed `w2` and CVT input speed `w3` from the torques
    /// [T_2, T_eng, T_m1, T_m2] and the cavity's input torque (shaft 3 takes T_3 − T_m2 from
    /// the input reduction).
    fn of(w2: f64, w3: f64, cav: &Cavity, [t2, t_eng, tm1, tm2]: [f64; 4], needed: f64) -> Upstream {
        Upstream {
            w2,
            w3,
            t2,
            t3_in: cav.t3 - tm2,
            t_eng,
            tm1,
            tm2,
            needed,
        }
    }
}

fn upstream(case: &LaunchCase, fx: &Fixed, p: &Plan, cav: &Cavity, dw_eng: f64) -> Upstream {
    let veh = &case.vehicle;
    let e = &veh.engine;
    let w2 = p.w_eng;
    let w3 = veh.driveline.input_reduction_ratio * w2;
    if matches!(p.mode, Mode::FullLoad | Mode::RegenLimited) {
        let (t_eng, tm1, tm2) = fixed_torques(case, p, w2, w3);
        let t2 = t_eng + tm1 - e.inertia * dw_eng;
        return Upstream::of(w2, w3, cav, [t2, t_eng, tm1, tm2], f64::INFINITY);
    }
    if p.phase == Phase::Regen {
        // Reverse flow: the engine, motored at fuel cut-off, gives −T_f (and its inertia's
        // power); the motor absorbs what the cavity delivers beyond that.
        let t_eng = -e.motoring_torque(w2);
        let (t2, tm1, tm2) = match case.placement {
            Placement::P1Engine => {
                let t2 = fx.ired.backward(cav.t3);
                (t2, t2 + e.inertia * dw_eng - t_eng, 0.0)
            }
            _ => {
                let t2 = t_eng - e.inertia * dw_eng;
                (t2, 0.0, cav.t3 - fx.ired.forward(t2))
            }
        };
        return Upstream::of(w2, w3, cav, [t2, t_eng, tm1, tm2], tm1 + tm2);
    }
    // The engine covers what the cavity takes, after the motor's share (with the clutch open
    // the motor upstream of the CVT idles).
    let drive = p.phase == Phase::Drive;
    let need2 = if drive { cav.t3.max(0.0) } else { 0.0 };
    let tm2 = motor_avail(case, p.limits, Placement::P2CvtInput, w3).min(need2);
    let t2 = fx.ired.backward(cav.t3 - tm2);
    let need1 = if drive {
        (t2 + e.inertia * dw_eng).max(0.0)
    } else {
        0.0
    };
    let tm1 = motor_avail(case, p.limits, Placement::P1Engine, w2).min(need1);
    let needed = match case.placement {
        Placement::P1Engine => need1,
        Placement::P2CvtInput => need2,
        _ => 0.0,
    };
    Upstream::of(w2, w3, cav, [t2, t2 + e.inertia * dw_eng - tm1, tm1, tm2], needed)
}

fn downstream(case: &LaunchCase, fx: &Fixed, p: &Plan, cav: &Cavity) -> Downstream {
    let veh = &case.vehicle;
    let (b, d) = (&veh.body, &veh.driveline);
    let t5 = fx.ored.forward(cav.t4);
    let w6 = p.w6;
    // An open clutch (standstill, overrun) carries nothing and drags nothing.
    let drive = p.phase == Phase::Drive;
    let t6c = if p.phase.clutch_closed() {
        t5 - d.clutch_dissipation * cav.w5
    } else {
        0.0
    };
    if matches!(p.mode, Mode::Demand | Mode::RegenLimited) {
        let need3 = if drive { (p.t6_req - t6c).max(0.0) } else { 0.0 };
        let tm3 = if drive {
            motor_avail(case, p.limits, Placement::P3Driveshaft, w6).min(need3)
        } else {
            p.regen3
        };
        let t6 = t6c + tm3;
        let t7 = fx.shaft.forward(t6) - d.driveshaft_inertia * p.dw6;
        let t8d = fx.diff.forward(t7);
        let need4 = if drive { (p.t8_req - t8d).max(0.0) } else { 0.0 };
        let tm4 = if drive {
            motor_avail(case, p.limits, Placement::P4Wheels, p.w8).min(need4)
        } else {
            p.regen4
        };
        let t8 = t8d + tm4;
        // Regenerating at the motor's limit, the friction brakes take what the chain does
        // not.
        let brake = if p.mode == Mode::RegenLimited {
            (t8 - p.t9_req).max(0.0)
        } else {
            p.t_brake
        };
        return Downstream {
            a: p.a,
            dw6: p.dw6,
            t5,
            t6c,
            t6,
            t7,
            t8d,
            t8,
            t9: t8 - brake,
            tm3,
            tm4,
            brake,
            needed: match case.placement {
                Placement::P3Driveshaft => need3,
                Placement::P4Wheels => need4,
                _ => 0.0,
            },
        };
    }
    // Forward: the motor at its available torque, the acceleration from Eq. 28 with the
    // driveshaft and wheel inertias, through the differential in whichever direction the
    // power flows (ε on forward flow, 1/ε on reverse flow: Stage).
    let (rw, rtd, it) = (b.tire_radius, d.differential_ratio, d.driveshaft_inertia);
    let load = rw * road_load(b, &veh.road, p.v);
    let eps = d.differential_efficiency;
    // The acceleration with the downstream motors at (tm3, tm4), and shaft 6's output x.
    let forward = |tm3: f64, tm4: f64| -> (f64, f64) {
        let x = fx.shaft.forward(t6c + tm3);
        // T_8d = g·T_7 with g = ε/RT_d (T_7 ≥ 0) or 1/(ε RT_d) (T_7 < 0), T_7 = x − I_T a/(r_w
        // RT_d): linear in a on each side, so try forward flow first and take reverse flow
        // if T_7 < 0.
        let accel = |g: f64| -> f64 {
            let m_eff = rw * b.mass + 4.0 * b.wheel_inertia / rw + g * it / (rtd * rw);
            (g * x + tm4 - load) / m_eff
        };
        let mut a = accel(eps / rtd);
        if x - it * a / (rw * rtd) < 0.0 {
            a = accel(1.0 / (eps * rtd));
        }
        if p.v <= 0.0 {
            a = a.max(0.0);
        }
        (a, x)
    };
    let mut tm3 = motor_avail(case, p.limits, Placement::P3Driveshaft, w6);
    let mut tm4 = motor_avail(case, p.limits, Placement::P4Wheels, p.w8);
    let (mut a, mut x) = forward(tm3, tm4);
    if case.profile.is_prescribed() && a > p.a && tm3 + tm4 > 0.0 {
        // A trace step rerun at full load whose downstream motor, at its available torque,
        // would carry the car past the trace (the demand solve had asked less of it): the
        // motor gives what brings the car exactly onto the trace (a grows with its torque;
        // bisection to round-off), so the vehicle never runs ahead.
        let at = |f: f64| forward(f * tm3, f * tm4).0;
        if at(0.0) >= p.a {
            tm3 = 0.0;
            tm4 = 0.0;
        } else {
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if at(mid) > p.a {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            tm3 *= lo;
            tm4 *= lo;
        }
        (a, x) = forward(tm3, tm4);
    }
    let t6 = t6c + tm3;
    let dw6 = a / (rw * rtd);
    let t7 = x - it * dw6;
    let t8d = fx.diff.forward(t7);
    let t8 = t8d + tm4;
    Downstream {
        a,
        dw6,
        t5,
        t6c,
        t6,
        t7,
        t8d,
        t8,
        t9: t8,
        tm3,
        tm4,
        brake: 0.0,
        needed: f64::INFINITY,
    }
}

/// Close a step: carry the torques forward from what the cavity delivers, book every power,
/// set the step status and the cumulative energies. `iteration_tol` is the step iteration's
/// relative tolerance (a wheel-torque deficit below 10× it is convergence noise).
pub(super) fn close_step(
    case: &LaunchCase,
    fx: &Fixed,
    p: &Plan,
    w_eng_prev: f64,
    prev: Option<&StepRecord>,
    iteration_tol: f64,
) -> StepRecord {
    let veh = &case.vehicle;
    let e = &veh.engine;
    let dt = case.dt;
    let dw_eng = (p.w_eng - w_eng_prev) / dt;
    let cav = cavity_side(case, fx, p);
    let up = upstream(case, fx, p, &cav, dw_eng);
    let dn = downstream(case, fx, p, &cav);
    let (w2, w3, w4, w5, w6, w8) = (up.w2, up.w3, cav.w4, cav.w5, p.w6, p.w8);
    let tm = up.tm1 + up.tm2 + dn.tm3 + dn.tm4;
    let w_m = match case.placement {
        Placement::None => 0.0,
        Placement::P1Engine => w2,
        Placement::P2CvtInput => w3,
        Placement::P3Driveshaft => w6,
        Placement::P4Wheels => w8,
    };
    let needed = match case.placement {
        Placement::P1Engine | Placement::P2CvtInput => up.needed,
        Placement::P3Driveshaft | Placement::P4Wheels => dn.needed,
        Placement::None => 0.0,
    };
    let avail = if case.placement == Placement::None {
        0.0
    } else {
        veh.motor.available_torque(w_m)
    };
    let mut rec = StepRecord {
        time: p.time,
        speed: p.v,
        trace_speed: p.v_trace,
        accel: dn.a,
        road_load: road_load(&veh.body, &veh.road, p.v),
        omega: [w2, w3, w4, w5, w6, w6, w8, w8],
        torque: [up.t2, cav.t3, cav.t4, dn.t5, dn.t6, dn.t7, dn.t8, dn.t9],
        theta: p.theta,
        ratio: p.last.ratio,
        ratio_ideal: p.last.ratio_ideal,
        cr: p.last.cr,
        cvt_efficiency: p.last.efficiency,
        cavity_torque: p.t_c,
        // An open clutch slips fully.
        clutch_slip: if !p.phase.clutch_closed() {
            1.0
        } else if w5 > 0.0 {
            1.0 - w6 / w5
        } else {
            0.0
        },
        engine_speed: w2,
        engine_torque: up.t_eng,
        engine_power: up.t_eng * w2,
        engine_full_load_torque: e.full_load_torque_at(w2),
        motor_speed: w_m,
        motor_torque: tm,
        motor_power: tm * w_m,
        motor_available_torque: avail,
        motor_needed_torque: if needed.is_finite() { needed } else { avail },
        motor_alone: case.placement != Placement::None
            && needed.is_finite()
            && needed > 0.0
            && tm >= needed * (1.0 - 1e-12),
        fuel_rate: if p.engine_on {
            e.fuel_rate(w2, up.t_eng)
        } else {
            0.0
        },
        phase: p.phase,
        engine_on: p.engine_on,
        brake_torque: dn.brake,
        wheel_power: dn.t9 * w8,
        wheel_torque_deficit: if case.profile.is_prescribed() {
            p.t9_req - dn.t9
        } else {
            0.0
        },
        cavity_status: p.last.status,
        iterations: p.iterations,
        ..Default::default()
    };
    book_losses(&mut rec, case, &up, &dn, &cav, dw_eng);
    if case.placement != Placement::None {
        rec.battery_power = veh.battery.internal_power(rec.motor_power);
        rec.loss_battery = rec.battery_power - rec.motor_power;
    }
    rec.regen_power = (-rec.motor_power).max(0.0);
    rec.step_status = step_status(case, p, &rec, iteration_tol);
    // Cumulative energies (trapezoid rule).
    if let Some(prev) = prev {
        let tr = |a: f64, b: f64| 0.5 * (a + b) * dt;
        rec.engine_energy = prev.engine_energy + tr(prev.engine_power, rec.engine_power);
        rec.motor_energy = prev.motor_energy + tr(prev.motor_power, rec.motor_power);
        rec.wheel_energy = prev.wheel_energy + tr(prev.wheel_power, rec.wheel_power);
        rec.fuel_mass = prev.fuel_mass + tr(prev.fuel_rate, rec.fuel_rate);
        rec.battery_energy = prev.battery_energy + tr(prev.battery_power, rec.battery_power);
    }
    rec
}

/// A wheel-torque-sized difference below what the step iteration resolves (10× its tolerance,
/// at least 1e-6, relative to the wheel demand) [N·m].
pub(super) fn torque_noise(t9_req: f64, iteration_tol: f64) -> f64 {
    (10.0 * iteration_tol).max(1e-6) * t9_req.abs().max(1.0)
}

/// Every stage's loss `P_in − P_out` and the inertia powers.
fn book_losses(
    rec: &mut StepRecord,
    case: &LaunchCase,
    up: &Upstream,
    dn: &Downstream,
    cav: &Cavity,
    dw_eng: f64,
) {
    let veh = &case.vehicle;
    let (d, e) = (&veh.driveline, &veh.engine);
    let [w2, w3, w4, w5, w6, _, w8, _] = rec.omega;
    rec.inertia_power_engine = e.inertia * dw_eng * w2;
    rec.inertia_power_driveshaft = d.driveshaft_inertia * dn.dw6 * w6;
    rec.loss_input_reduction = up.t2 * w2 - up.t3_in * w3;
    rec.loss_cvt = cav.t3 * w3 - cav.t4 * w4;
    rec.loss_output_reduction = cav.t4 * w4 - dn.t5 * w5;
    rec.loss_clutch = dn.t5 * w5 - dn.t6c * w6;
    rec.loss_driveshaft = dn.t6 * w6 - (dn.t7 + d.driveshaft_inertia * dn.dw6) * w6;
    rec.loss_differential = dn.t7 * w6 - dn.t8d * w8;
    rec.loss_brake = rec.brake_torque * w8;
}

/// The step's status: what limited it (the mode it was closed in says whether the trace was
/// followed), engine speed and torque against the engine's limits, convergence.
fn step_status(case: &LaunchCase, p: &Plan, rec: &StepRecord, iteration_tol: f64) -> StepStatus {
    let e = &case.vehicle.engine;
    let mut s = if !p.converged && p.last.status == Status::Ok {
        StepStatus::NotConverged
    } else {
        StepStatus::Ok
    };
    match p.mode {
        Mode::Demand => {
            // A deficit below what the step iteration resolves is convergence noise, not an
            // unmet demand.
            if rec.wheel_torque_deficit > torque_noise(p.t9_req, iteration_tol) {
                s = StepStatus::UnmetDemand;
            }
        }
        // A trace step closed on what the chain delivers is limited by construction.
        Mode::Delivered => s = StepStatus::UnmetDemand,
        Mode::FullLoad if case.profile.is_prescribed() => s = StepStatus::EngineOverload,
        Mode::FullLoad | Mode::RegenLimited => {}
    }
    if rec.engine_speed > e.max_speed() * (1.0 + 1e-9) {
        s = StepStatus::EngineOverspeed;
    }
    if rec.engine_torque > rec.engine_full_load_torque * (1.0 + 1e-9) + 1e-9 {
        s = StepStatus::EngineOverload;
    }
    s
}
