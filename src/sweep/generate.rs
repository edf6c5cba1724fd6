//! Designs by index, lazily: design `i` of a sweep is computed from `i` alone (mixed-radix
//! digits over the discrete axes, plus a sample index), so nothing proportional to the
//! sweep size is ever held in memory.
//!
//! Index layout: `i = sample_index · discrete_count + discrete_index`; within the discrete
//! index the last axis varies fastest (powertrain axes are last, so designs sharing a
//! cavity sit next to each other and their maps are solved once per chunk).
//!
//! Samplers (both deterministic in `(seed, index, dimension)`):
//! - Latin hypercube: dimension d's stratum of sample j is a keyed pseudo-random
//!   permutation of 0..N (a 4-round Feistel network with cycle walking, O(1) memory),
//!   jittered uniformly inside the stratum.
//! - Sobol: Owen-scrambled Sobol (Burley 2020, the `sobol_burley` crate), ≤ 2^16 points.

use super::spec::{Angle, Powertrain, SampleMethod, SweepSpec, Target, Values};
use crate::design::{Design, Lubricant, RANGES};
use crate::vehicle::control::theta_for_ideal_ratio;

/// One generated design of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Generated {
    /// Index in the sweep, 0-based.
    pub index: u64,
    pub design: Design,
    pub powertrain: Powertrain,
    /// The lubricant preset the fluid started from: the `lubricant` axis's value, else the
    /// base's preset ("custom" when the base fluid is not a preset). Any `lubricant.*` axis
    /// then changes fields of it.
    pub lubricant_preset: &'static str,
    /// Stable id of every parameter (cavity + powertrain).
    pub design_id: u64,
    /// Stable id of the cavity parameters only (what the maps depend on).
    pub cavity_id: u64,
}

/// One map point of a design: θ is `None` when a `ratio` target cannot be reached within
/// the design's tilt limit (the row gets status `infeasible_geometry`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointSpec {
    pub theta: Option<f64>,
    /// The grid's target ideal ratio (ratio grids), NaN for θ grids.
    pub ratio_target: f64,
    pub input_torque: f64,
    pub input_speed: f64,
}

fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn unit(u: u64) -> f64 {
    (u >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A keyed bijection of 0..n (Feistel network on the next even power of two, cycle walking).
pub fn permute(i: u64, n: u64, key: u64) -> u64 {
    debug_assert!(i < n);
    if n <= 1 {
        return 0;
    }
    let mut bits = 64 - (n - 1).leading_zeros();
    bits += bits % 2;
    let half = bits / 2;
    let mask = (1u64 << half) - 1;
    let mut x = i;
    loop {
        let (mut l, mut r) = (x >> half, x & mask);
        for round in 0..4u64 {
            let f = splitmix64(r ^ key.wrapping_mul(0x2545_F491_4F6C_DD1D) ^ (round << 60)) & mask;
            let t = l ^ f;
            l = r;
            r = t;
        }
        x = (l << half) | r;
        if x < n {
            return x;
        }
    }
}

/// The sampler's coordinate in [0, 1) of sample `j`, dimension `d`.
pub fn sample_unit(method: SampleMethod, j: u64, n: u64, d: u32, seed: u64) -> f64 {
    match method {
        SampleMethod::LatinHypercube => {
            let key = splitmix64(seed ^ splitmix64(d as u64 + 1));
            let stratum = permute(j, n, key);
            let jitter = unit(splitmix64(key ^ splitmix64(j.wrapping_add(0x51_7CC1))));
            (stratum as f64 + jitter) / n as f64
        }
        SampleMethod::Sobol => {
            let s = sobol_burley::sample(j as u32, d, (seed as u32) ^ ((seed >> 32) as u32));
            (s as f64).min(1.0 - f64::EPSILON)
        }
    }
}

/// FNV-1a 64 over bytes (stable across platforms and releases).
fn fnv1a(h: &mut u64, bytes: &[u8]) {
    for b in bytes {
        *h ^= *b as u64;
        *h = h.wrapping_mul(0x0000_0100_0000_01B3);
    }
}

const FNV_OFFSET: u64 = 0xCBF2_9CE4_8422_2325;

/// Id of the cavity parameters: every numeric design field (by path, exact bits) and the
/// Eq. 6 option.
pub fn cavity_id(d: &Design) -> u64 {
    let mut h = FNV_OFFSET;
    for r in RANGES {
        fnv1a(&mut h, r.field.as_bytes());
        fnv1a(&mut h, &(r.get)(d).to_bits().to_le_bytes());
    }
    fnv1a(&mut h, d.geometry.roller_rolling_radius.as_str().as_bytes());
    h
}

/// Id of a full design: the cavity id plus the powertrain parameters.
pub fn design_id(cavity: u64, pt: &Powertrain) -> u64 {
    let mut h = FNV_OFFSET;
    fnv1a(&mut h, &cavity.to_le_bytes());
    for (k, v) in [
        ("motor.power", pt.motor_power),
        ("motor.max_speed", pt.motor_max_speed),
        ("motor.lambda", pt.motor_lambda),
    ] {
        fnv1a(&mut h, k.as_bytes());
        fnv1a(&mut h, &v.to_bits().to_le_bytes());
    }
    fnv1a(&mut h, pt.placement.as_str().as_bytes());
    h
}

/// The id as it appears in the tables: 16 lowercase hex digits.
pub fn id_hex(id: u64) -> String {
    format!("{id:016x}")
}

/// The preset name a fluid equals exactly, or "custom".
pub fn lubricant_name(l: &Lubricant) -> &'static str {
    Lubricant::PRESETS
        .iter()
        .find(|n| Lubricant::preset(n).as_ref() == Some(l))
        .copied()
        .unwrap_or("custom")
}

/// θ [rad] at which the ideal ratio Y_E/Y_S equals `target` (α = β = 0), within the tilt
/// limit: the ratio control's inversion ([`theta_for_ideal_ratio`]); None where the target
/// lies outside the design's ratio limits.
pub fn theta_for_ratio(d: &Design, target: f64) -> Option<f64> {
    match theta_for_ideal_ratio(d, target) {
        (theta, false) => Some(theta),
        (_, true) => None,
    }
}

impl SweepSpec {
    /// Design `index` (0 ≤ index < total).
    pub fn design(&self, index: u64) -> Generated {
        let mut design = self.base;
        let mut pt = self.base_powertrain;
        let mut lubricant_preset = lubricant_name(&self.base.lubricant);
        let sample_index = index / self.discrete_count;
        let mut rest = index % self.discrete_count;
        // Digits, last axis fastest.
        let mut digits = vec![0usize; self.axes.len()];
        for (k, a) in self.axes.iter().enumerate().rev() {
            let n = a.values.len() as u64;
            digits[k] = (rest % n) as usize;
            rest /= n;
        }
        // Labels first (presets before fields: the axes are sorted so), then numbers.
        for (a, &k) in self.axes.iter().zip(&digits) {
            if let Values::Label(v) = &a.values {
                a.target.set_label(&mut design, &mut pt, &v[k]);
                if a.target == Target::Lubricant {
                    if let Some(p) = Lubricant::PRESETS.iter().find(|p| **p == v[k]) {
                        lubricant_preset = p;
                    }
                }
            }
        }
        for (a, &k) in self.axes.iter().zip(&digits) {
            if let Values::Num(v) = &a.values {
                a.target.set_num(&mut design, &mut pt, v[k]);
            }
        }
        if let Some(s) = self.sample {
            for (d, ax) in self.sampled.iter().enumerate() {
                let u = sample_unit(s.method, sample_index, s.count, d as u32, s.seed);
                let mut v = if ax.log {
                    (ax.lo.ln() + u * (ax.hi.ln() - ax.lo.ln())).exp()
                } else {
                    ax.lo + u * (ax.hi - ax.lo)
                };
                v = v.clamp(ax.lo, ax.hi);
                if ax.integer {
                    v = v.round();
                }
                ax.target.set_num(&mut design, &mut pt, v);
            }
        }
        let cavity = cavity_id(&design);
        Generated {
            index,
            design,
            powertrain: pt,
            lubricant_preset,
            design_id: design_id(cavity, &pt),
            cavity_id: cavity,
        }
    }

    /// The map points of one design, in grid order (tilt, torque, speed; speed fastest).
    pub fn points(&self, d: &Design) -> Vec<PointSpec> {
        let mut out = Vec::with_capacity(self.grid.points());
        let angles: Vec<(Option<f64>, f64)> = match &self.grid.angle {
            Angle::Theta(v) => v.iter().map(|t| (Some(*t), f64::NAN)).collect(),
            Angle::Ratio(v) => v.iter().map(|r| (theta_for_ratio(d, *r), *r)).collect(),
        };
        for (theta, ratio_target) in angles {
            for &input_torque in &self.grid.torques {
                for &input_speed in &self.grid.speeds {
                    out.push(PointSpec {
                        theta,
                        ratio_target,
                        input_torque,
                        input_speed,
                    });
                }
            }
        }
        out
    }
}

#[cfg(test)]
/// cavity_id of `Design::default()` (Table 3) as of this format; change only on purpose.
const PINNED_TABLE3_CAVITY_ID: &str = "29e7dbcc953e39e5";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permutation_is_a_bijection() {
        for n in [1u64, 2, 3, 7, 64, 1000] {
            let mut seen = vec![false; n as usize];
            for i in 0..n {
                let p = permute(i, n, 42) as usize;
                assert!(!seen[p]);
                seen[p] = true;
            }
        }
    }

    #[test]
    fn lhs_fills_every_stratum_once() {
        let n = 100;
        for d in 0..3 {
            let mut seen = vec![false; n as usize];
            for j in 0..n {
                let u = sample_unit(SampleMethod::LatinHypercube, j, n, d, 7);
                assert!((0.0..1.0).contains(&u));
                let s = (u * n as f64) as usize;
                assert!(!seen[s]);
                seen[s] = true;
            }
        }
    }

    #[test]
    fn theta_for_ratio_inverts_the_ideal_ratio() {
        use crate::physics::geometry::{contact_heights, Attitude};
        let d = Design::default();
        let th = theta_for_ratio(&d, 1.0).unwrap();
        assert!(th.abs() < 1e-12, "{th}");
        let th = theta_for_ratio(&d, 0.6).unwrap();
        let (ye, ys) = contact_heights(
            &d,
            Attitude {
                theta: th,
                alpha: 0.0,
                beta: 0.0,
            },
        )
        .unwrap();
        assert!((ye / ys - 0.6).abs() < 1e-12);
        assert!(theta_for_ratio(&d, 0.1).is_none());
    }

    #[test]
    fn ratio_grids_become_tilts_per_design() {
        let text = "[grid]\nratio = [0.5, 1.0, 2.0, 50.0]\ninput_torque = [30.0]\ninput_speed = [200.0]\n";
        let spec = SweepSpec::parse(text, "r.toml", None).unwrap();
        let pts = spec.points(&spec.design(0).design);
        assert_eq!(pts.len(), 4);
        assert!(pts[0].theta.unwrap() > 0.0, "ratio < 1 is reduction, θ > 0");
        assert!(pts[1].theta.unwrap().abs() < 1e-12);
        assert!(pts[2].theta.unwrap() < 0.0);
        assert!(pts[3].theta.is_none(), "50 is beyond the tilt limit");
        assert_eq!(pts[3].ratio_target, 50.0);
    }

    #[test]
    fn table3_id_is_pinned() {
        // design_id is part of the output format: a change here breaks joins with old runs.
        let c = cavity_id(&Design::default());
        assert_eq!(id_hex(c), format!("{c:016x}"));
        assert_eq!(id_hex(c), PINNED_TABLE3_CAVITY_ID);
    }

    #[test]
    fn ids_are_stable_and_distinguish_fields() {
        let d = Design::default();
        let a = cavity_id(&d);
        let mut e = d;
        e.cam.preload = 1.0;
        assert_ne!(a, cavity_id(&e));
        let pt = Powertrain::default();
        let mut q = pt;
        q.placement = super::super::spec::Placement::P4Wheels;
        assert_ne!(design_id(a, &pt), design_id(a, &q));
        assert_eq!(id_hex(a).len(), 16);
    }
}
