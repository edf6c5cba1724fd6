//! The launch: a batch of vehicles (each its own design, placement, profile, step and cavity
//! model) advanced in lockstep. On the exact cavity model every iteration of every step makes
//! ONE [`Solver::solve`] call for all of them, so a GPU backend gets many jobs per call; on the
//! map model ([`crate::vehicle::cavity_map`]) the maps of all the batch's designs are built in
//! one batch solve up front and the steps make no solver call at all.
//!
//! # Model of one step (backward-facing, quasi-static; [`plan`], [`step`])
//! With a speed trace (the paper's profile or a CSV table) the wheel torque follows from
//! Eq. 28, the brake from Eq. 25, and the chain of Table 1 is walked back to the engine. The
//! motor at its shaft gives `min(available, needed)`; everything upstream of the motor covers
//! the rest. The clutch follows Eq. 26 (with the cavity's actual ratio at its reduction limit)
//! and Eq. 36; the cavity model answers operating points while the tilt θ (ratio control,
//! [`super::control`]) and the cavity input torque are iterated until the actual cavity ratio
//! meets the engine-speed target and the cavity output torque meets the demand (relative
//! 1e-9). With the full-load profile the engine gives its full-load torque at the speed of
//! maximum power (or less while the CVT is at its reduction limit), the motor its available
//! torque, and the acceleration follows from the chain forward (explicit Euler in speed).
//!
//! After the solves, the torques are carried FORWARD through the chain from what the cavity
//! actually delivers, so every loss is `P_in − P_out` of its stage and the power balance
//! engine + motor = wheels + losses + inertia powers closes to round-off at every step.
//!
//! # When the powertrain cannot deliver the trace ([`trace`])
//! A step whose demand needs more than the engine's full-load torque is run again with the
//! engine at full load and the motor at its limit (`engine_overload`); a step whose cavity
//! cannot carry the engine's share (`gross_slip`, `no_load`, …: the cavity then carries
//! nothing, the clutch drags, Eq. 36) while the motor is saturated runs on what reaches the
//! wheels (`unmet_demand`). Either way the acceleration follows from what was delivered, the
//! vehicle falls behind the trace and catches up as soon as it can. The summary reports the
//! trace miss (FASTSim's measures and tolerances) and calls the launch `ok` within them.
//! Cavity results that are not `ok` are kept in the time series as they are and left out of
//! the cr / efficiency statistics.

pub mod plan;
pub mod step;
pub mod summary;
pub mod trace;

pub use step::{Phase, StepRecord, StepStatus, TimeSeries};
pub use summary::{compare_halving, summarize, LaunchStatus, LaunchSummary, LimitedRun, Range, StepHalving};
pub use trace::{TRACE_MISS_DIST_TOL, TRACE_MISS_SPEED_TOL_MPS};

use super::battery::{BatteryState, PowerLimits};
use super::cavity_map::{CavityMap, MapRequest};
use super::control::ratio_limits;
use super::motor::{rad_s_to_rpm, Placement};
use super::profile::Profile;
use super::{Vehicle, VehicleError};
use crate::batch::{Job, Solver};
use crate::design::Design;
use crate::physics::SlipGuess;
use plan::{absorb, coast, declutch, plan_query, regen_avail, wheel_side, Fixed, Mode, Plan};
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use trace::TraceState;

/// Largest ratio-control / torque iterations per step.
pub const MAX_ITERATIONS: u32 = 20;
/// Relative tolerance of the per-step iteration (torque and ratio) on the f64 CPU backend
/// and on the map.
pub const ITERATION_RTOL: f64 = 1e-9;
/// The same on an f32 GPU backend: its cavity solves carry ~1e-6 relative noise, so 1e-9 is
/// never reached there (every step would run [`MAX_ITERATIONS`] and end `not_converged`).
/// 1e-5 matches the GPU's validated tolerances (ratio 1e-5 relative, cr 1e-5).
pub const ITERATION_RTOL_F32: f64 = 1e-5;

/// The per-step iteration tolerance of the exact model for the backend that answers the
/// solves.
pub fn iteration_rtol(solver: &Solver) -> f64 {
    match solver.backend_name() {
        "gpu" => ITERATION_RTOL_F32,
        _ => ITERATION_RTOL,
    }
}

/// Which model answers the cavity's operating points during a launch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash, clap::ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CavityModel {
    /// A batch solve for every iteration of every step (about six per step): the paper's
    /// reproduction and the check of the map.
    #[default]
    Exact,
    /// The design's cavity map, built once per design (all the batch's designs in one batch
    /// solve); each step interpolates and inverts it with no solver call.
    Map,
}

impl CavityModel {
    pub fn as_str(self) -> &'static str {
        match self {
            CavityModel::Exact => "exact",
            CavityModel::Map => "map",
        }
    }
}

impl std::fmt::Display for CavityModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The named launches: `tcvt accel --profile paper|full-load` and a sweep's
/// `[vehicle] launches = ["paper_25s", "full_load_100kmh"]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LaunchName {
    /// The paper's launch: 0 → 27.8 m/s in 25 s at constant acceleration.
    Paper25s,
    /// Full load from rest to 100 km/h (at most 60 s).
    FullLoad100kmh,
}

impl LaunchName {
    pub const ALL: [LaunchName; 2] = [LaunchName::Paper25s, LaunchName::FullLoad100kmh];

    /// The name in sweep files and output tables.
    pub fn as_str(self) -> &'static str {
        match self {
            LaunchName::Paper25s => "paper_25s",
            LaunchName::FullLoad100kmh => "full_load_100kmh",
        }
    }

    pub fn profile(self) -> Profile {
        match self {
            LaunchName::Paper25s => Profile::paper(),
            LaunchName::FullLoad100kmh => Profile::full_load(),
        }
    }
}

impl std::str::FromStr for LaunchName {
    type Err = String;
    /// The table names, and `paper`, `full-load` / `full_load` as `tcvt accel` spells them.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "paper_25s" | "paper" => Ok(LaunchName::Paper25s),
            "full_load_100kmh" | "full-load" | "full_load" => Ok(LaunchName::FullLoad100kmh),
            _ => Err(format!(
                "unknown launch {s:?}: allowed values are paper_25s (paper), full_load_100kmh (full-load)"
            )),
        }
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
    /// The cavity model the vehicle runs on.
    pub cavity: CavityModel,
}

impl LaunchCase {
    /// The paper's launch of the default vehicle and design at a placement, dt = 0.05 s, on
    /// the exact cavity model.
    pub fn paper(placement: Placement) -> LaunchCase {
        LaunchCase {
            vehicle: Vehicle::default(),
            design: Design::default(),
            placement,
            profile: Profile::paper(),
            dt: 0.05,
            cavity: CavityModel::Exact,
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

/// The result of one launch.
#[derive(Debug, Clone)]
pub struct LaunchOutcome {
    pub summary: LaunchSummary,
    pub series: TimeSeries,
    /// The cavity map the vehicle ran on (shared by the batch's launches on the same design;
    /// None on the exact model).
    pub map: Option<Arc<CavityMap>>,
    /// Traction-integral evaluations of the steps' cavity solves (exact model, CPU backend;
    /// `summary.cavity_solves` counts the solves).
    pub cavity_evaluations: u64,
}

struct CaseRun {
    fixed: Fixed,
    plan: Plan,
    trace: TraceState,
    n: usize,
    w_eng_prev: f64,
    done: bool,
    series: TimeSeries,
    solves: u64,
    /// Traction evaluations of those solves (CPU backend; 0 on the GPU).
    evaluations: u64,
    /// The latest converged cavity solution: the next solve's first guess (the previous
    /// iteration of this step, or the previous step).
    warm: Option<SlipGuess>,
    map: Option<Arc<CavityMap>>,
    battery: BatteryState,
    /// The engine ran in the last step (false: off by stop-start).
    engine_was_on: bool,
}

impl CaseRun {
    fn new(case: &LaunchCase, map: Option<Arc<CavityMap>>) -> CaseRun {
        let fixed = Fixed::new(case);
        let plan = Plan::initial(&fixed);
        CaseRun {
            plan,
            trace: TraceState::start(),
            n: 0,
            w_eng_prev: fixed.w_idle,
            fixed,
            done: false,
            series: TimeSeries::default(),
            solves: 0,
            evaluations: 0,
            warm: None,
            map,
            battery: BatteryState::start(&case.vehicle.battery),
            engine_was_on: true,
        }
    }

    /// Start the next step: its demand from the trace (or the full-load launch's own speed).
    fn begin_step(&mut self, case: &LaunchCase) {
        let t = self.n as f64 * case.dt;
        let dm = self.trace.demand(&case.profile, t, case.dt);
        let p = &mut self.plan;
        p.time = t;
        p.v = dm.v;
        p.a = dm.a;
        p.v_trace = dm.v_trace;
        p.a_trace = dm.a_trace;
        p.begin(if case.profile.is_prescribed() {
            Mode::Demand
        } else {
            Mode::FullLoad
        });
        p.limits = if case.placement == Placement::None {
            PowerLimits::NONE
        } else {
            self.battery.limits(&case.vehicle.battery, case.dt)
        };
        wheel_side(case, &self.fixed, p);
        // Stop-start: an engine that was off restarts at idle (the starter's spin-up is not
        // in the books).
        let engine_on = !(p.phase == Phase::Standstill && case.vehicle.engine.stop_start);
        if engine_on && !self.engine_was_on {
            self.w_eng_prev = self.fixed.w_idle;
        }
    }

    /// Iterate the step on the map (no solver call).
    fn iterate_on_map(&mut self, case: &LaunchCase, map: &CavityMap, tol: f64) {
        let theta_for = |rho: f64| map.theta_for_ideal_ratio(rho);
        for _ in 0..MAX_ITERATIONS {
            let op = plan_query(case, &self.fixed, &mut self.plan, self.w_eng_prev, &theta_for);
            let res = map.eval(&op);
            if absorb(&self.fixed, &mut self.plan, res, tol) {
                self.plan.converged = true;
                break;
            }
        }
    }

    fn close(&self, case: &LaunchCase, tol: f64) -> StepRecord {
        step::close_step(
            case,
            &self.fixed,
            &self.plan,
            self.w_eng_prev,
            self.series.steps.last(),
            tol,
        )
    }

    /// How a trace step closed in `Demand` mode must be rerun, if the powertrain could not
    /// deliver it: with the engine at full load, or on what the chain delivered; a
    /// regeneration step the motor cannot take all of at its limit, or not at all with the
    /// clutch open.
    fn shortfall(&self, case: &LaunchCase, rec: &StepRecord, tol: f64) -> Option<Rerun> {
        if self.plan.mode != Mode::Demand || !case.profile.is_prescribed() {
            return None;
        }
        if self.plan.phase == Phase::Regen {
            // The cavity cannot carry the reversed demand or only in massive slip (past the
            // isothermal film model's soft limit, docs/validity.md), the engine's drag and
            // the losses alone brake harder than asked (the motor would drive), or the motor
            // has nothing to give at its speed: coast with the clutch open. A motor asked for
            // more than its limit regenerates at it, the brakes taking the rest.
            let cap = regen_avail(case, self.plan.limits, case.placement, rec.motor_speed);
            if !cavity_carries_regen(rec) || rec.motor_torque >= 0.0 || cap <= 0.0 {
                return Some(Rerun::Coast);
            }
            return (rec.motor_torque < -cap * (1.0 + 1e-12)).then_some(Rerun::Solve(Mode::RegenLimited));
        }
        if rec.engine_torque > rec.engine_full_load_torque * (1.0 + 1e-9) + 1e-9 {
            return Some(Rerun::Solve(Mode::FullLoad));
        }
        // The demand asks the cavity for a torque past its Hertz limits (docs/validity.md):
        // outside the model, not a state the powertrain can run in. Rerun at the engine's
        // full load, as for an engine that cannot carry its share (a catch-up after the
        // motor's cut-off asks for more than either can give).
        if matches!(
            rec.cavity_status,
            crate::physics::Status::HertzPressure | crate::physics::Status::HertzGeometry
        ) {
            return Some(Rerun::Solve(Mode::FullLoad));
        }
        let noise = step::torque_noise(self.plan.t9_req, tol);
        (rec.wheel_torque_deficit > noise).then_some(Rerun::Close(Mode::Delivered))
    }

    /// Close the step again after a rerun: a regeneration step at the motor's limit whose
    /// cavity cannot carry it (or only in massive slip) coasts instead.
    fn close_rerun(&mut self, case: &LaunchCase, tol: f64) -> StepRecord {
        let rec = self.close(case, tol);
        if self.plan.phase == Phase::Regen && !cavity_carries_regen(&rec) {
            coast(case, &self.fixed, &mut self.plan, self.w_eng_prev);
            return self.close(case, tol);
        }
        rec
    }

    /// Append a closed step and advance the speed along (or behind) the trace.
    fn commit(&mut self, case: &LaunchCase, mut rec: StepRecord) {
        rec.soc = self
            .battery
            .advance(&case.vehicle.battery, rec.battery_power, case.dt);
        self.engine_was_on = rec.engine_on;
        self.w_eng_prev = rec.engine_speed;
        let p = &mut self.plan;
        let limited = matches!(p.mode, Mode::FullLoad | Mode::Delivered) && case.profile.is_prescribed();
        // The chain-efficiency estimate learns from steps that met their demand only (a
        // limited step's delivered power is not what its demand asked for).
        let p_ss = rec.engine_power - rec.inertia_power_engine;
        if p.mode == Mode::Demand && p_ss > 100.0 && p.p_down > 0.0 {
            p.chain_eff_est = (p.p_down / p_ss).clamp(0.05, 20.0);
        }
        self.series.steps.push(rec);
        self.n += 1;
        self.trace
            .advance(&case.profile, rec.speed, rec.accel, case.dt, limited);
        let t = rec.time;
        self.done = match &case.profile {
            Profile::FullLoad {
                target_speed,
                max_duration,
            } => rec.speed >= *target_speed || t + case.dt > *max_duration + 1e-9,
            p => self.n as f64 * case.dt > p.duration() + 1e-9,
        };
    }
}

/// How a closed step is run again ([`CaseRun::shortfall`]).
enum Rerun {
    /// In this mode, with new cavity solves.
    Solve(Mode),
    /// In this mode on the cavity result it has.
    Close(Mode),
    /// With the clutch open (a regeneration step the motor cannot take).
    Coast,
}

/// Whether each exact-model solve starts from the case's latest converged solution (the
/// previous iteration of the step, or the previous step). On: the paper's three launches take
/// 5.2 evaluations per solve instead of 15.7 (examples/evaluations.rs), with summaries within
/// 1e-11 of the cold solves and the same statuses; tests/suite/launch_paper.rs, launch_map.rs and
/// validity.rs hold them as before. The map's lines are chained as well
/// (`cavity_map::WARM_LINES`) since the traction quadrature's weak band was closed.
const WARM_STARTS: bool = true;

/// Iterate the steps of the cases `which` to convergence: map cases on their map, exact cases
/// together, one batch solve per iteration.
fn iterate(
    solver: &Solver,
    designs: &[Design],
    cases: &[LaunchCase],
    runs: &mut [CaseRun],
    which: &[usize],
    tol_exact: f64,
) -> Result<(), VehicleError> {
    let mut pending = Vec::with_capacity(which.len());
    for &i in which {
        let r = &mut runs[i];
        if !r.plan.phase.clutch_closed() {
            // The clutch is open: no cavity solve, no map look-up.
            declutch(&cases[i], &r.fixed, &mut r.plan, r.w_eng_prev);
            continue;
        }
        match runs[i].map.clone() {
            Some(map) => runs[i].iterate_on_map(&cases[i], &map, ITERATION_RTOL),
            None => pending.push(i),
        }
    }
    for _ in 0..MAX_ITERATIONS {
        if pending.is_empty() {
            break;
        }
        let mut jobs = Vec::with_capacity(pending.len());
        let guesses: Vec<Option<SlipGuess>> = if WARM_STARTS {
            // The previous step's or iteration's solution: near (no coarse phase).
            pending
                .iter()
                .map(|&i| runs[i].warm.map(|g| SlipGuess { near: true, ..g }))
                .collect()
        } else {
            Vec::new()
        };
        for &i in &pending {
            let r = &mut runs[i];
            let design = &cases[i].design;
            let theta_for = |rho: f64| super::control::theta_for_ideal_ratio(design, rho);
            let op = plan_query(&cases[i], &r.fixed, &mut r.plan, r.w_eng_prev, &theta_for);
            jobs.push(Job {
                design: i as u32,
                point: op,
            });
        }
        let results = solver.solve_from(designs, &jobs, &guesses)?;
        let mut still = Vec::with_capacity(pending.len());
        for (&i, (res, next)) in pending.iter().zip(results) {
            let r = &mut runs[i];
            r.solves += 1;
            r.evaluations += res.evaluations as u64;
            // Warm starts are of forward solves (reverse flow is always bracketed).
            if next.is_some() && res.input_torque > 0.0 {
                r.warm = next;
            }
            if absorb(&r.fixed, &mut r.plan, res, tol_exact) {
                r.plan.converged = true;
            } else {
                still.push(i);
            }
        }
        pending = still;
    }
    Ok(())
}

/// Build the maps the map cases run on, in case order (None for exact cases): one map per
/// distinct request (design and powertrain range, [`MapRequest::for_case`]), all of them in
/// the same batch solves ([`CavityMap::build_all`]).
pub fn build_maps(
    solver: &Solver,
    cases: &[LaunchCase],
) -> Result<Vec<Option<Arc<CavityMap>>>, VehicleError> {
    let mut requests: Vec<MapRequest> = Vec::new();
    let mut which: Vec<Option<usize>> = Vec::with_capacity(cases.len());
    for c in cases {
        if c.cavity != CavityModel::Map {
            which.push(None);
            continue;
        }
        let r = MapRequest::for_case(c);
        match requests.iter().position(|q| *q == r) {
            Some(k) => which.push(Some(k)),
            None => {
                requests.push(r);
                which.push(Some(requests.len() - 1));
            }
        }
    }
    if requests.is_empty() {
        return Ok(vec![None; cases.len()]);
    }
    let maps: Vec<Arc<CavityMap>> = CavityMap::build_all(solver, &requests)?
        .into_iter()
        .map(Arc::new)
        .collect();
    Ok(which.into_iter().map(|k| k.map(|k| maps[k].clone())).collect())
}

/// Run a batch of launches in lockstep. On the exact model each iteration of each step is ONE
/// call of `solver.solve` with one job per unfinished launch; the map cases' maps are built
/// first (all designs in the same batch solves). Results in case order.
pub fn run_launches(solver: &Solver, cases: &[LaunchCase]) -> Result<Vec<LaunchOutcome>, VehicleError> {
    for (i, c) in cases.iter().enumerate() {
        c.validate(i)?;
    }
    let maps = build_maps(solver, cases)?;
    run_launches_on(solver, cases, maps)
}

/// [`run_launches`] on maps already built ([`build_maps`]; `maps[i]` for `cases[i]`, None for
/// the exact model).
pub fn run_launches_on(
    solver: &Solver,
    cases: &[LaunchCase],
    maps: Vec<Option<Arc<CavityMap>>>,
) -> Result<Vec<LaunchOutcome>, VehicleError> {
    for (i, (c, m)) in cases.iter().zip(&maps).enumerate() {
        c.validate(i)?;
        if (c.cavity == CavityModel::Map) != m.is_some() {
            return Err(VehicleError::Profile(format!(
                "launch case {i}: cavity model {} but {} map",
                c.cavity,
                if m.is_some() { "a" } else { "no" }
            )));
        }
    }
    // Map cases make no solver call, so nothing ties them together: each runs on its own, in
    // parallel over the thread pool (the same numbers as in lockstep, bit for bit), and the
    // exact cases in one lockstep batch.
    let (on_map, exact): (Vec<usize>, Vec<usize>) = (0..cases.len()).partition(|&i| maps[i].is_some());
    if on_map.len() + usize::from(!exact.is_empty()) <= 1 {
        return run_lockstep(solver, cases, maps);
    }
    use rayon::prelude::*;
    let mut out: Vec<Option<LaunchOutcome>> = (0..cases.len()).map(|_| None).collect();
    let alone: Vec<Result<Vec<LaunchOutcome>, VehicleError>> = on_map
        .par_iter()
        .map(|&i| run_lockstep(solver, std::slice::from_ref(&cases[i]), vec![maps[i].clone()]))
        .collect();
    for (&i, o) in on_map.iter().zip(alone) {
        out[i] = o?.pop();
    }
    if !exact.is_empty() {
        let ex_cases: Vec<LaunchCase> = exact.iter().map(|&i| cases[i].clone()).collect();
        let ex = run_lockstep(solver, &ex_cases, vec![None; exact.len()])?;
        for (&i, o) in exact.iter().zip(ex) {
            out[i] = Some(o);
        }
    }
    Ok(out.into_iter().map(|o| o.expect("every case ran")).collect())
}

/// Run a batch of cases in lockstep (validated, `maps[i]` for `cases[i]`): one batch solve per
/// iteration of the exact cases' steps.
fn run_lockstep(
    solver: &Solver,
    cases: &[LaunchCase],
    maps: Vec<Option<Arc<CavityMap>>>,
) -> Result<Vec<LaunchOutcome>, VehicleError> {
    let designs: Vec<Design> = cases.iter().map(|c| c.design).collect();
    let mut runs: Vec<CaseRun> = cases.iter().zip(maps).map(|(c, m)| CaseRun::new(c, m)).collect();
    let tol = iteration_rtol(solver);
    loop {
        let mut active: Vec<usize> = Vec::new();
        for (i, (c, r)) in cases.iter().zip(runs.iter_mut()).enumerate() {
            if !r.done {
                r.begin_step(c);
                active.push(i);
            }
        }
        if active.is_empty() {
            break;
        }
        iterate(solver, &designs, cases, &mut runs, &active, tol)?;
        // Close the steps; a trace step the powertrain cannot deliver runs again on what it
        // can (the engine at full load: another round of solves; or on what the chain
        // delivered: no solve).
        let mut rerun = Vec::new();
        for &i in &active {
            let (c, r) = (&cases[i], &mut runs[i]);
            let rec = r.close(c, case_tol(c, tol));
            match r.shortfall(c, &rec, case_tol(c, tol)) {
                Some(Rerun::Solve(mode)) => {
                    r.plan.begin(mode);
                    rerun.push(i);
                }
                Some(Rerun::Close(mode)) => {
                    r.plan.mode = mode;
                    let rec = r.close(c, case_tol(c, tol));
                    r.commit(c, rec);
                }
                Some(Rerun::Coast) => {
                    coast(c, &r.fixed, &mut r.plan, r.w_eng_prev);
                    let rec = r.close(c, case_tol(c, tol));
                    r.commit(c, rec);
                }
                None => r.commit(c, rec),
            }
        }
        if !rerun.is_empty() {
            iterate(solver, &designs, cases, &mut runs, &rerun, tol)?;
            for &i in &rerun {
                let rec = runs[i].close_rerun(&cases[i], case_tol(&cases[i], tol));
                runs[i].commit(&cases[i], rec);
            }
        }
    }
    Ok(cases
        .iter()
        .zip(runs)
        .map(|(c, r)| {
            let map_solves = r.map.as_ref().map_or(0, |m| m.solves());
            LaunchOutcome {
                summary: summarize(c, &r.series, r.solves, map_solves),
                series: r.series,
                map: r.map,
                cavity_evaluations: r.evaluations,
            }
        })
        .collect())
}

/// The step iteration's tolerance of a case: the backend's on the exact model, f64's on the
/// map.
fn case_tol(case: &LaunchCase, tol_exact: f64) -> f64 {
    match case.cavity {
        CavityModel::Exact => tol_exact,
        CavityModel::Map => ITERATION_RTOL,
    }
}

/// What one launch costs on its cavity model (`tcvt bench`, benches/vehicle.rs).
#[derive(Debug, Clone, Serialize)]
pub struct LaunchCost {
    pub cavity_model: CavityModel,
    pub steps: usize,
    /// Time stepping the launch [s] (on the map: with the map already built) and per step
    /// [µs].
    pub step_seconds: f64,
    pub us_per_step: f64,
    /// Cavity solves during the steps (0 on the map) and their traction evaluations (CPU).
    pub cavity_solves: u64,
    pub cavity_evaluations: u64,
    /// Building the map [s] and its cavity solves (0 on the exact model).
    pub map_seconds: f64,
    pub map_solves: u64,
}

/// Run `case` once and time its parts: the map build (map model) and the steps. Runs on the
/// calling thread, except for the batch solves, which use the solver's threads (install a
/// one-thread rayon pool for one-thread figures).
pub fn launch_cost(solver: &Solver, case: &LaunchCase) -> Result<LaunchCost, VehicleError> {
    let cases = std::slice::from_ref(case);
    case.validate(0)?;
    let t = std::time::Instant::now();
    let maps = build_maps(solver, cases)?;
    let map_seconds = t.elapsed().as_secs_f64();
    let map_solves = maps[0].as_ref().map_or(0, |m| m.solves());
    let t = std::time::Instant::now();
    let out = run_launches_on(solver, cases, maps)?;
    let step_seconds = t.elapsed().as_secs_f64();
    let s = &out[0].summary;
    Ok(LaunchCost {
        cavity_model: case.cavity,
        steps: s.steps,
        step_seconds,
        us_per_step: 1e6 * step_seconds / s.steps.max(1) as f64,
        cavity_solves: s.cavity_solves,
        cavity_evaluations: out[0].cavity_evaluations,
        map_seconds: if case.cavity == CavityModel::Map {
            map_seconds
        } else {
            0.0
        },
        map_solves,
    })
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

/// Whether a regeneration step's cavity carries the reversed demand: `ok`, and not in massive
/// slip (past the isothermal film model's soft limit, docs/validity.md). Where it does not,
/// the step coasts with the clutch open.
fn cavity_carries_regen(rec: &StepRecord) -> bool {
    rec.cavity_status == crate::physics::Status::Ok && -rec.cr <= crate::physics::validity::MASSIVE_SLIP
}
