//! Trace following as vehicle simulators do it (FASTSim's "trace miss" is the model: the
//! vehicle aims at the trace's speed at the end of every step; where the powertrain cannot
//! deliver that, the step runs on what it can deliver and the vehicle falls behind; it
//! catches up, at the powertrain's limit, as soon as it can).
//!
//! A step on the trace takes the trace's own speed and acceleration at its time (so a launch
//! that never falls behind is exactly today's prescribed-speed launch, with zero miss). A
//! step behind the trace starts from the achieved speed and asks for the acceleration that
//! would bring it back onto the trace at the end of the step. After a limited step the speed
//! integrates forward (explicit Euler) with the acceleration delivered.
//!
//! The miss is reported as FASTSim reports it: the largest speed deficit, the distance
//! deficit as a fraction of the trace's distance, and here also the number of steps behind.
//! A launch is `ok` while both stay within FASTSim's default tolerances,
//! [`TRACE_MISS_SPEED_TOL_MPS`] and [`TRACE_MISS_DIST_TOL`].

use crate::vehicle::profile::Profile;

/// Largest speed deficit a launch may have and still be `ok` [m/s] (FASTSim's default
/// `trace_miss_speed_mps_tol`, 1 m/s = 3.6 km/h).
pub const TRACE_MISS_SPEED_TOL_MPS: f64 = 1.0;
/// Largest distance deficit a launch may have and still be `ok`, as a fraction of the
/// trace's distance (FASTSim's default `trace_miss_dist_tol`).
pub const TRACE_MISS_DIST_TOL: f64 = 1e-3;

/// Where a case stands against its trace between steps.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct TraceState {
    /// Achieved speed at the start of the next step [m/s].
    pub v: f64,
    /// The vehicle is on the trace (its speed is the trace's).
    pub on_trace: bool,
}

/// What a step asks for.
#[derive(Debug, Clone, Copy)]
pub(super) struct StepDemand {
    /// Speed of the step [m/s].
    pub v: f64,
    /// Acceleration asked for [m/s²] (0 for the full-load launch: it computes its own).
    pub a: f64,
    /// The trace's speed at this time [m/s] (the full-load launch: its own speed).
    pub v_trace: f64,
    /// The trace's own acceleration at this time [m/s²] (0 for the full-load launch).
    pub a_trace: f64,
}

impl TraceState {
    pub fn start() -> TraceState {
        TraceState {
            v: 0.0,
            on_trace: true,
        }
    }

    /// The demand of the step at time `t` with step `dt`.
    pub fn demand(&self, profile: &Profile, t: f64, dt: f64) -> StepDemand {
        if !profile.is_prescribed() {
            return StepDemand {
                v: self.v,
                a: 0.0,
                v_trace: self.v,
                a_trace: 0.0,
            };
        }
        let (v_tr, a_tr) = profile.speed_accel(t);
        if self.on_trace {
            return StepDemand {
                v: v_tr,
                a: a_tr,
                v_trace: v_tr,
                a_trace: a_tr,
            };
        }
        let (v_next, _) = profile.speed_accel(t + dt);
        StepDemand {
            v: self.v,
            a: (v_next - self.v) / dt,
            v_trace: v_tr,
            a_trace: a_tr,
        }
    }

    /// After a step at speed `v` with acceleration `a` that was (`limited`) or was not held
    /// back by the powertrain.
    pub fn advance(&mut self, profile: &Profile, v: f64, a: f64, dt: f64, limited: bool) {
        if !profile.is_prescribed() {
            self.v = (v + a * dt).max(0.0);
            return;
        }
        if limited {
            self.v = (v + a * dt).max(0.0);
            self.on_trace = false;
        } else {
            // Met its demand: on the trace at the end of the step (a step behind asked for
            // exactly the acceleration that brings it back).
            self.on_trace = true;
        }
    }
}

/// The trace miss of a time series: (largest speed deficit [m/s], distance deficit fraction,
/// steps behind).
pub(super) fn trace_miss(steps: &[super::StepRecord], dt: f64) -> (f64, f64, usize) {
    let worst = steps.iter().map(|r| r.speed_deficit()).fold(0.0, f64::max);
    let behind = steps.iter().filter(|r| r.speed_deficit() > 1e-12).count();
    let (mut d_trace, mut d_ach) = (0.0, 0.0);
    for w in steps.windows(2) {
        d_trace += 0.5 * (w[0].trace_speed + w[1].trace_speed) * dt;
        d_ach += 0.5 * (w[0].speed + w[1].speed) * dt;
    }
    let frac = if d_trace > 0.0 {
        (d_trace - d_ach).abs() / d_trace
    } else {
        0.0
    };
    (worst, frac, behind)
}
