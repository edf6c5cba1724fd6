//! The combustion engine from a data file: full-load torque curve, idle speed ω_fun, maximum
//! speed, inertia and a fuel-rate map, with its optimal operating line (the ratio control's
//! target). The paper gives no engine; the default is documented in `data/vehicle.toml`.

use crate::units::{rad_s_to_rpm, rpm_to_rad_s};
use serde::{Deserialize, Serialize};

/// Engine data as in the vehicle TOML `[engine]` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EngineData {
    /// Equivalent engine inertia I_eng [kg·m²] (Eq. 44).
    pub inertia: f64,
    /// Idle speed ω_fun [rpm] (Eq. 26).
    pub idle_speed_rpm: f64,
    /// Maximum speed [rpm].
    pub max_speed_rpm: f64,
    /// Largest rate of change of the engine-speed target the ratio control asks for
    /// [rpm/s] (a CVT controller moves the engine along its operating line at a finite rate;
    /// without a limit a step change of power would ask for an infinite engine acceleration).
    pub speed_rate_limit_rpm_per_s: f64,
    /// Full-load curve speeds [rpm], increasing.
    pub full_load_speed_rpm: Vec<f64>,
    /// Full-load brake torque at those speeds [N·m].
    pub full_load_torque: Vec<f64>,
    /// Fuel-map speeds [rpm], increasing.
    pub fuel_map_speed_rpm: Vec<f64>,
    /// Fuel-map brake torques [N·m], increasing from 0.
    pub fuel_map_torque: Vec<f64>,
    /// Fuel rate [g/s], one row per speed, one column per torque.
    pub fuel_map_g_per_s: Vec<Vec<f64>>,
    /// Stop-start: the engine is off (no fuel) while the vehicle stands still, instead of
    /// idling; it restarts at idle speed when the vehicle moves off (the starter's spin-up is
    /// not in the energy books). Optional, default false.
    #[serde(default)]
    pub stop_start: bool,
}

/// Linear interpolation in an increasing table, clamped at the ends.
pub(crate) fn interp(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let n = xs.len();
    if n == 0 {
        return 0.0;
    }
    if x <= xs[0] {
        return ys[0];
    }
    if x >= xs[n - 1] {
        return ys[n - 1];
    }
    let i = xs.partition_point(|&v| v <= x).clamp(1, n - 1);
    let f = (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
    ys[i - 1] + f * (ys[i] - ys[i - 1])
}

impl EngineData {
    pub fn idle_speed(&self) -> f64 {
        rpm_to_rad_s(self.idle_speed_rpm)
    }

    pub fn max_speed(&self) -> f64 {
        rpm_to_rad_s(self.max_speed_rpm)
    }

    /// Full-load torque [N·m] at `omega` [rad/s]; zero outside [first speed, max speed].
    pub fn full_load_torque_at(&self, omega: f64) -> f64 {
        let rpm = rad_s_to_rpm(omega);
        let lo = self.full_load_speed_rpm.first().copied().unwrap_or(0.0);
        if rpm < lo * (1.0 - 1e-9) || rpm > self.max_speed_rpm * (1.0 + 1e-9) {
            return 0.0;
        }
        interp(&self.full_load_speed_rpm, &self.full_load_torque, rpm)
    }

    /// Fuel rate [g/s] at `omega` [rad/s] and brake torque `torque` [N·m] (bilinear,
    /// clamped to the map; a negative torque, engine braking, is fuel cut: 0). Interpolates
    /// the two speed rows around `omega` only (no allocation: it runs every vehicle step).
    pub fn fuel_rate(&self, omega: f64, torque: f64) -> f64 {
        if torque < 0.0 {
            return 0.0;
        }
        let rpm = rad_s_to_rpm(omega);
        let (xs, rows) = (&self.fuel_map_speed_rpm, &self.fuel_map_g_per_s);
        let n = xs.len();
        let row = |i: usize| interp(&self.fuel_map_torque, &rows[i], torque);
        if n == 0 {
            return 0.0;
        }
        if rpm <= xs[0] {
            return row(0);
        }
        if rpm >= xs[n - 1] {
            return row(n - 1);
        }
        // The same cell and weight as `interp` over the speed column.
        let i = xs.partition_point(|&v| v <= rpm).clamp(1, n - 1);
        let f = (rpm - xs[i - 1]) / (xs[i] - xs[i - 1]);
        let (a, b) = (row(i - 1), row(i));
        a + f * (b - a)
    }

    /// Friction torque of the engine motored at fuel cut-off [N·m, ≥ 0] at `omega` [rad/s]:
    /// the Willans line of the fuel map (fuel rate linear in brake torque) through its two
    /// lightest torque columns, extrapolated to zero fuel, T_f = f(T_0) / (df/dT) − T_0. The
    /// default engine's map is built on a Willans line, so this returns its friction torque
    /// 10 + 0.0025 rpm exactly (docs/model.md, Drive cycles).
    pub fn motoring_torque(&self, omega: f64) -> f64 {
        let ts = &self.fuel_map_torque;
        if ts.len() < 2 {
            return 0.0;
        }
        let (t0, t1) = (ts[0], ts[1]);
        let (f0, f1) = (self.fuel_rate(omega, t0), self.fuel_rate(omega, t1));
        let slope = (f1 - f0) / (t1 - t0);
        if slope > 0.0 {
            (f0 / slope - t0).max(0.0)
        } else {
            0.0
        }
    }

    /// Largest power on the full-load curve [W] and its speed [rad/s].
    pub fn max_power(&self) -> (f64, f64) {
        let mut best = (0.0, self.idle_speed());
        let (lo, hi) = (self.idle_speed(), self.max_speed());
        for k in 0..=2000 {
            let w = lo + (hi - lo) * k as f64 / 2000.0;
            let p = self.full_load_torque_at(w) * w;
            if p > best.0 {
                best = (p, w);
            }
        }
        best
    }
}

/// The engine's optimal operating line: for each power, the speed of least fuel rate with the
/// torque on or under the full-load curve. Tabulated once per engine.
#[derive(Debug, Clone)]
pub struct OperatingLine {
    powers: Vec<f64>,
    speeds: Vec<f64>,
}

impl OperatingLine {
    /// Tabulate over 200 power levels from 0 to the full-load maximum and 400 speeds from idle
    /// to the maximum speed.
    pub fn new(e: &EngineData) -> OperatingLine {
        let (p_max, w_pmax) = e.max_power();
        let (lo, hi) = (e.idle_speed(), e.max_speed());
        let n_w = 400;
        let n_p = 200;
        let mut powers = Vec::with_capacity(n_p + 1);
        let mut speeds = Vec::with_capacity(n_p + 1);
        let mut last = lo;
        for k in 0..=n_p {
            let p = p_max * k as f64 / n_p as f64;
            let mut best = (f64::INFINITY, w_pmax);
            for j in 0..=n_w {
                let w = lo + (hi - lo) * j as f64 / n_w as f64;
                let t = p / w;
                if t > e.full_load_torque_at(w) {
                    continue;
                }
                let f = e.fuel_rate(w, t);
                if f < best.0 {
                    best = (f, w);
                }
            }
            // Keep the line monotone (a CVT controller should not lower the speed for more power).
            let w = if k == n_p { w_pmax } else { best.1.max(last) };
            last = w;
            powers.push(p);
            speeds.push(w);
        }
        OperatingLine { powers, speeds }
    }

    /// Target engine speed [rad/s] for a power [W] (clamped to the table).
    pub fn speed_for_power(&self, p: f64) -> f64 {
        interp(&self.powers, &self.speeds, p.max(0.0))
    }

    /// The tabulated (power [W], speed [rad/s]) pairs.
    pub fn points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.powers.iter().copied().zip(self.speeds.iter().copied())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_engine_is_sane() {
        let e = crate::vehicle::Vehicle::default().engine;
        let (p, w) = e.max_power();
        assert!(p > 75e3 && p < 85e3, "{p}");
        assert!((rad_s_to_rpm(w) - 6000.0).abs() < 100.0);
        // Fuel rate grows with torque and speed.
        assert!(e.fuel_rate(300.0, 100.0) > e.fuel_rate(300.0, 50.0));
        assert!(e.fuel_rate(400.0, 50.0) > e.fuel_rate(300.0, 50.0));
        let ool = OperatingLine::new(&e);
        let w_lo = ool.speed_for_power(5e3);
        let w_hi = ool.speed_for_power(60e3);
        assert!(w_lo >= e.idle_speed() && w_hi > w_lo);
        assert!(60e3 / w_hi <= e.full_load_torque_at(w_hi) + 1e-9);
    }

    /// The default map is a Willans line with friction torque 10 + 0.0025 rpm (data/vehicle.toml):
    /// the motoring torque recovers it at the map's speeds (to the map's 4 printed digits).
    #[test]
    fn motoring_torque_is_the_willans_friction() {
        let e = crate::vehicle::Vehicle::default().engine;
        for rpm in [800.0, 2000.0, 3500.0, 6500.0] {
            let t = e.motoring_torque(rpm_to_rad_s(rpm));
            let want = 10.0 + 0.0025 * rpm;
            assert!((t - want).abs() < 0.02 * want, "{rpm} rpm: {t} vs {want}");
        }
    }
}
