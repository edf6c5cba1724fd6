//! The summary of a launch (the paper's figures of merit, energies, statuses, the trace miss)
//! and the change of the summary when the time step is halved.

use super::step::{Phase, StepRecord, StepStatus, TimeSeries};
use super::trace::{trace_miss, TRACE_MISS_DIST_TOL, TRACE_MISS_SPEED_TOL_MPS};
use super::{CavityModel, LaunchCase};
use crate::physics::Status;
use crate::units::{kmh_to_m_s, m_s_to_kmh, rad_s_to_rpm};
use crate::vehicle::motor::Placement;
use crate::vehicle::profile::KMH_100;
use serde::Serialize;

/// Density of gasoline [kg/L] that turns fuel mass into volume: 745 kg/m³, inside EN 228's
/// 720-775 kg/m³ at 15 °C and the value usually taken for E5/E10 pump gasoline (the engine's
/// fuel map is in g/s of gasoline).
pub const GASOLINE_DENSITY_KG_PER_L: f64 = 0.745;
/// Litres in a US gallon (exact: 231 in³).
pub const LITRES_PER_US_GALLON: f64 = 3.785_411_784;
/// CO2 from burning gasoline [g per US gallon]: the US EPA's 8,887 g/gal ("Greenhouse Gas
/// Emissions from a Typical Passenger Vehicle", EPA-420-F-18-008).
pub const CO2_G_PER_US_GALLON: f64 = 8887.0;
/// The same per litre [g/L] (8,887 / 3.785411784 = 2,347.7 g/L).
pub const CO2_G_PER_LITRE: f64 = CO2_G_PER_US_GALLON / LITRES_PER_US_GALLON;

/// How a launch brakes (docs/model.md, Drive cycles).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Regeneration {
    /// The motor sits downstream of the CVT (p3, p4): it regenerates, within its torque
    /// limit and what the battery takes; the friction brakes take the rest.
    Motor,
    /// The motor sits upstream of the CVT (p1, p2): it regenerates through the cavity in
    /// reverse power flow with the clutch closed and the engine motored at fuel cut-off,
    /// within its limits and the battery's; the friction brakes take the rest (and all of it
    /// where the clutch cannot close, docs/model.md, Drive cycles).
    ThroughCavity,
    /// No motor: friction brakes only.
    NoMotor,
}

impl Regeneration {
    pub fn of(p: Placement) -> Regeneration {
        match p {
            Placement::P3Driveshaft | Placement::P4Wheels => Regeneration::Motor,
            Placement::P1Engine | Placement::P2CvtInput => Regeneration::ThroughCavity,
            Placement::None => Regeneration::NoMotor,
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Regeneration::Motor => "motor",
            Regeneration::ThroughCavity => "through_cavity",
            Regeneration::NoMotor => "no_motor",
        }
    }
}

/// What a launch burns and stores: the drive-cycle figures (any prescribed or full-load
/// launch has them; they matter for cycles). SI but for the units the names say.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct CycleResults {
    /// Distance driven [km] (trapezoid rule on the achieved speed).
    pub distance_km: f64,
    /// Fuel volume per distance [L/100 km] at [`GASOLINE_DENSITY_KG_PER_L`] (null: no
    /// distance).
    pub fuel_l_per_100km: Option<f64>,
    /// CO2 per distance [g/km] at [`CO2_G_PER_LITRE`] (null: no distance).
    pub co2_g_per_km: Option<f64>,
    /// Change of the battery's state of charge over the launch [-], reported next to the
    /// fuel and never converted into it (negative: the battery was drawn down).
    pub delta_soc: f64,
    pub soc_initial: f64,
    pub soc_final: f64,
    /// Lowest and highest state of charge over the launch [-].
    pub soc_range: Range,
    /// Battery internal energy discharged and stored (regenerated) [J].
    pub battery_energy_out_j: f64,
    pub battery_energy_in_j: f64,
    /// Battery (motor, inverter, cells) losses [J].
    pub battery_loss_j: f64,
    /// Mechanical energy the motor regenerated at its shaft [J] and the friction brakes
    /// dissipated [J].
    pub regen_energy_j: f64,
    pub brake_energy_j: f64,
    /// How the vehicle brakes: motor (p3, p4, downstream of the CVT), through_cavity (p1, p2:
    /// reverse power flow through the cavity), no_motor.
    pub regeneration: Regeneration,
    /// Time in each phase [s] (steps × dt) and with the engine off (stop-start).
    pub standstill_time_s: f64,
    pub overrun_time_s: f64,
    /// Time regenerating through the cavity (phase `regen`) [s].
    pub regen_time_s: f64,
    pub engine_off_time_s: f64,
    /// Time the cavity was in gross (mass) slip [s] (steps × dt).
    pub gross_slip_time_s: f64,
    /// Fuel burnt while the engine idles with the clutch open (standstill and overrun) [g].
    pub idle_fuel_g: f64,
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

/// The launch's verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LaunchStatus {
    /// The trace miss stays within [`TRACE_MISS_SPEED_TOL_MPS`] and [`TRACE_MISS_DIST_TOL`]
    /// and the engine never overspeeds.
    Ok,
    /// The vehicle fell further behind its trace than the tolerances allow.
    TraceMiss,
    /// Some step has the engine above its maximum speed.
    EngineOverspeed,
}

impl LaunchStatus {
    pub fn as_str(self) -> &'static str {
        match self {
            LaunchStatus::Ok => "ok",
            LaunchStatus::TraceMiss => "trace_miss",
            LaunchStatus::EngineOverspeed => "engine_overspeed",
        }
    }
}

/// A run of consecutive limited steps (the powertrain delivered less than the trace asked
/// for): a hand-over transient, or an underpowered vehicle.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct LimitedRun {
    pub from_s: f64,
    pub to_s: f64,
    pub from_kmh: f64,
    pub to_kmh: f64,
    pub steps: usize,
    /// What limited the first step of the run.
    pub limit: StepStatus,
}

/// The summary of one launch. SI, plus km/h and rpm where the field says so.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct LaunchSummary {
    pub placement: Placement,
    pub profile: &'static str,
    /// The cavity model the vehicle ran on.
    pub cavity_model: CavityModel,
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
    /// Time to 100 km/h [s] (null where the launch never gets there).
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
    /// Steps the engine could not carry (run at full load, behind the trace).
    pub engine_overload_steps: usize,
    pub engine_overspeed_steps: usize,
    /// Steps whose demand the chain could not deliver (run on what it delivered).
    pub unmet_demand_steps: usize,
    pub not_converged_steps: usize,
    /// Every step met the trace's demand: no overload, overspeed or unmet demand.
    pub feasible: bool,
    /// Largest trace speed − achieved speed [km/h] (0: the trace was met throughout).
    pub trace_miss_speed_kmh: f64,
    /// |trace distance − achieved distance| / trace distance [-].
    pub trace_miss_distance_fraction: f64,
    /// Steps that start behind the trace.
    pub steps_behind: usize,
    /// The runs of limited steps (hand-overs), in time order.
    pub limited_runs: Vec<LimitedRun>,
    /// ok, trace_miss (beyond the tolerances), engine_overspeed.
    pub status: LaunchStatus,
    pub max_engine_power_w: f64,
    /// Cavity solves during the launch (0 on the map model).
    pub cavity_solves: u64,
    /// Cavity solves that built the map this launch ran on (shared by every launch on the
    /// same design in the batch; 0 on the exact model).
    pub map_solves: u64,
    /// Fuel economy, CO2, battery and braking over the launch (docs/model.md, Drive cycles);
    /// flattened into the summary's JSON.
    #[serde(flatten)]
    pub cycle: CycleResults,
}

impl LaunchSummary {
    /// The launch is `ok` (see [`LaunchStatus::Ok`]).
    pub fn ok(&self) -> bool {
        self.status == LaunchStatus::Ok
    }
}

/// Linear interpolation of `y` where `x` crosses `x0` between two points.
fn cross(x_a: f64, x_b: f64, x0: f64, y_a: f64, y_b: f64) -> f64 {
    if (x_b - x_a).abs() < 1e-300 {
        return y_a;
    }
    let f = ((x0 - x_a) / (x_b - x_a)).clamp(0.0, 1.0);
    y_a + f * (y_b - y_a)
}

/// Speed [km/h] above which the motor gives no more torque.
fn motor_active_until(s: &[StepRecord], motor_max: f64) -> Option<f64> {
    s.iter().rposition(|r| r.motor_torque > 1e-9).map(|j| {
        if j + 1 < s.len() && s[j].motor_speed <= motor_max && s[j + 1].motor_speed > motor_max {
            m_s_to_kmh(cross(
                s[j].motor_speed,
                s[j + 1].motor_speed,
                motor_max,
                s[j].speed,
                s[j + 1].speed,
            ))
        } else {
            m_s_to_kmh(s[j].speed)
        }
    })
}

/// The end of the first run of `motor_alone` steps: (speed [km/h], motor speed [rpm]).
fn motor_alone_until(s: &[StepRecord], motor_max: f64) -> Option<(f64, f64)> {
    let first = s.iter().position(|r| r.motor_alone)?;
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
    Some((m_s_to_kmh(v), rad_s_to_rpm(w)))
}

/// The runs of consecutive limited steps.
fn limited_runs(s: &[StepRecord]) -> Vec<LimitedRun> {
    let mut runs: Vec<LimitedRun> = Vec::new();
    let mut prev_limited = false;
    for r in s {
        let lim = r.step_status.is_limited();
        if lim {
            match runs.last_mut() {
                Some(run) if prev_limited => {
                    run.to_s = r.time;
                    run.to_kmh = m_s_to_kmh(r.speed);
                    run.steps += 1;
                }
                _ => runs.push(LimitedRun {
                    from_s: r.time,
                    to_s: r.time,
                    from_kmh: m_s_to_kmh(r.speed),
                    to_kmh: m_s_to_kmh(r.speed),
                    steps: 1,
                    limit: r.step_status,
                }),
            }
        }
        prev_limited = lim;
    }
    runs
}

/// Summarize a time series. `solves` are the launch's own cavity solves, `map_solves` those
/// of the map it ran on.
pub fn summarize(case: &LaunchCase, ts: &TimeSeries, solves: u64, map_solves: u64) -> LaunchSummary {
    let s = &ts.steps;
    let last = s.last().copied().unwrap_or_default();
    let motor_max = case.vehicle.motor.max_speed();
    let alone_until = motor_alone_until(s, motor_max);
    let ok = |r: &&StepRecord| r.cavity_status == Status::Ok;
    let cr = range_of(s.iter().filter(ok).map(|r| r.cr));
    let cr_alone = range_of(s.iter().filter(ok).filter(|r| r.motor_alone).map(|r| r.cr));
    let alone_end = alone_until.map(|(v, _)| kmh_to_m_s(v));
    let cr_after = alone_end.and_then(|v_end| {
        range_of(
            s.iter()
                .filter(ok)
                .filter(|r| r.speed > v_end && !r.motor_alone)
                .map(|r| r.cr),
        )
    });
    // CVT energy efficiency over ok steps (rectangle rule on the steps' powers), each step's
    // power in and out along its flow (reversed, the output disk gives and the input disk
    // takes).
    let (mut e_in, mut e_out) = (0.0, 0.0);
    for r in s.iter().filter(ok) {
        let (p3, p4) = (r.torque[1] * r.omega[1], r.torque[2] * r.omega[2]);
        if p3 >= 0.0 {
            e_in += p3;
            e_out += p4;
        } else {
            e_in -= p4;
            e_out -= p3;
        }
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
    let cycle = cycle_results(case, s);
    let overload = count(&|r| r.step_status == StepStatus::EngineOverload);
    let overspeed = count(&|r| r.step_status == StepStatus::EngineOverspeed);
    let unmet = count(&|r| r.step_status == StepStatus::UnmetDemand);
    let (miss_speed, miss_dist, behind) = trace_miss(s, dt);
    let status = if overspeed > 0 {
        LaunchStatus::EngineOverspeed
    } else if miss_speed > TRACE_MISS_SPEED_TOL_MPS || miss_dist > TRACE_MISS_DIST_TOL {
        LaunchStatus::TraceMiss
    } else {
        LaunchStatus::Ok
    };
    LaunchSummary {
        placement: case.placement,
        profile: case.profile.name(),
        cavity_model: case.cavity,
        dt_s: dt,
        steps: s.len(),
        duration_s: last.time,
        final_speed_kmh: m_s_to_kmh(last.speed),
        motor_energy_j: last.motor_energy,
        motor_active_until_kmh: motor_active_until(s, motor_max),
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
        cavity_not_ok_steps: count(&|r| r.phase.clutch_closed() && r.cavity_status != Status::Ok),
        engine_overload_steps: overload,
        engine_overspeed_steps: overspeed,
        unmet_demand_steps: unmet,
        not_converged_steps: count(&|r| r.step_status == StepStatus::NotConverged),
        feasible: overload + overspeed + unmet == 0,
        trace_miss_speed_kmh: m_s_to_kmh(miss_speed),
        trace_miss_distance_fraction: miss_dist,
        steps_behind: behind,
        limited_runs: limited_runs(s),
        status,
        max_engine_power_w: s.iter().map(|r| r.engine_power).fold(0.0, f64::max),
        cavity_solves: solves,
        map_solves,
        cycle,
    }
}

/// The drive-cycle figures of a time series.
fn cycle_results(case: &LaunchCase, s: &[StepRecord]) -> CycleResults {
    let b = &case.vehicle.battery;
    let dt = case.dt;
    // Trapezoid rule over the steps, as the summary's other energies.
    let integ = |f: &dyn Fn(&StepRecord) -> f64| -> f64 {
        s.windows(2).map(|w| 0.5 * (f(&w[0]) + f(&w[1])) * dt).sum()
    };
    let last = s.last().copied().unwrap_or_default();
    let distance = integ(&|r| r.speed);
    let litres = last.fuel_mass * 1e-3 / GASOLINE_DENSITY_KG_PER_L;
    let km = distance * 1e-3;
    let soc_initial = s.first().map_or(b.soc_initial, |r| r.soc);
    let soc_final = s.last().map_or(b.soc_initial, |r| r.soc);
    let time = |f: &dyn Fn(&StepRecord) -> bool| s.iter().filter(|r| f(r)).count() as f64 * dt;
    CycleResults {
        distance_km: km,
        fuel_l_per_100km: (km > 0.0).then(|| 100.0 * litres / km),
        co2_g_per_km: (km > 0.0).then(|| litres * CO2_G_PER_LITRE / km),
        delta_soc: soc_final - soc_initial,
        soc_initial,
        soc_final,
        soc_range: range_of(s.iter().map(|r| r.soc)).unwrap_or(Range {
            min: soc_initial,
            max: soc_initial,
        }),
        battery_energy_out_j: integ(&|r| r.battery_power.max(0.0)),
        battery_energy_in_j: integ(&|r| (-r.battery_power).max(0.0)),
        battery_loss_j: integ(&|r| r.loss_battery),
        regen_energy_j: integ(&|r| r.regen_power),
        brake_energy_j: integ(&|r| r.loss_brake),
        regeneration: Regeneration::of(case.placement),
        standstill_time_s: time(&|r| r.phase == Phase::Standstill),
        overrun_time_s: time(&|r| r.phase == Phase::Overrun),
        regen_time_s: time(&|r| r.phase == Phase::Regen),
        engine_off_time_s: time(&|r| !r.engine_on),
        gross_slip_time_s: time(&|r| r.cavity_status == Status::GrossSlip),
        idle_fuel_g: integ(&|r| if r.phase == Phase::Drive { 0.0 } else { r.fuel_rate }),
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
