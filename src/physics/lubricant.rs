//! Traction fluid: limiting shear stress (Eq. 18), Roelands viscosity (Eq. 19, corrected),
//! Hamrock-Dowson central film thickness (Eq. 20, with Hamrock's k ≥ 1) and the EHD shear
//! rheology of Eq. 17's integrand.

use crate::design::Lubricant;

/// Eq. 18: τ_L = τ_L0 + ζ p [Pa].
pub fn limiting_shear_stress(l: &Lubricant, p: f64) -> f64 {
    l.tau_l0 + l.zeta * p
}

/// ln η of the Roelands law (Eq. 19 as corrected in docs/model.md, "Traction fluid"):
/// η = η∞ (η0/η∞)^((1 + p/cp)^z1), evaluated in log form since η reaches 1e9-1e14 Pa·s.
pub fn ln_viscosity(l: &Lubricant, p: f64) -> f64 {
    l.eta_inf.ln() + (1.0 + p / l.cp).powf(l.z1) * (l.eta0 / l.eta_inf).ln()
}

/// Roelands viscosity η(p) [Pa·s] (may be astronomically large; prefer [`ln_viscosity`]).
pub fn viscosity(l: &Lubricant, p: f64) -> f64 {
    ln_viscosity(l, p).exp()
}

/// Roelands pressure-viscosity coefficient α = (z1/cp)·ln(η0/η∞) [1/Pa] (Eq. 20).
pub fn pressure_viscosity_coefficient(l: &Lubricant) -> f64 {
    l.z1 / l.cp * (l.eta0 / l.eta_inf).ln()
}

/// The exponent of the mean speed in Eq. 20's film thickness (H ∝ |V_f|^0.67).
pub const FILM_SPEED_EXPONENT: f64 = 0.67;

/// Eq. 20: Hamrock-Dowson central film thickness H_c [m] for hard EHL.
/// `vf` = mean of the two surface speeds [m/s], `rx` rolling-direction equivalent radius [m],
/// `q` normal load [N], `e_prime` Eq. 21's modulus [Pa], `k` = D_y/D_x ≥ 1.
pub fn film_thickness(l: &Lubricant, vf: f64, rx: f64, q: f64, e_prime: f64, k: f64) -> f64 {
    let u = vf.abs() * l.eta0 / (e_prime * rx);
    let g = e_prime * pressure_viscosity_coefficient(l);
    let w = q / (e_prime * rx * rx);
    2.69 * rx * u.powf(FILM_SPEED_EXPONENT) * g.powf(0.53) * w.powf(-0.067) * (1.0 - 0.61 * (-0.73 * k).exp())
}

/// The shear stress magnitude of Eq. 17's integrand, τ = τ_L (1 − exp(−η|V|/(τ_L H)))
/// [Pa], for a point with pressure `p`, |V_rel| = `v` and film `h`. Evaluated in log form
/// so an η of 1e14 Pa·s neither overflows nor loses the Newtonian limit τ → η|V|/H.
pub fn shear_stress(l: &Lubricant, p: f64, v: f64, h: f64) -> f64 {
    let tau_l = limiting_shear_stress(l, p);
    if v <= 0.0 || tau_l <= 0.0 {
        return 0.0;
    }
    let ln_x = ln_viscosity(l, p) + v.ln() - (tau_l * h).ln();
    if ln_x > 4.0 {
        // exp(−x) < 1e-23: saturated.
        tau_l
    } else {
        -tau_l * (-ln_x.exp()).exp_m1()
    }
}

/// [`shear_stress`] with the fluid's logarithms precomputed, for the quadrature's inner loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rheology {
    tau_l0: f64,
    zeta: f64,
    inv_cp: f64,
    z1: f64,
    ln_eta_inf: f64,
    /// ln(η0/η∞)
    big_l: f64,
}

impl Rheology {
    pub fn new(l: &Lubricant) -> Rheology {
        Rheology {
            tau_l0: l.tau_l0,
            zeta: l.zeta,
            inv_cp: 1.0 / l.cp,
            z1: l.z1,
            ln_eta_inf: l.eta_inf.ln(),
            big_l: (l.eta0 / l.eta_inf).ln(),
        }
    }

    /// τ = τ_L (1 − exp(−η|V|/(τ_L H))), as [`shear_stress`], with `inv_h` = 1/H.
    #[inline]
    pub fn shear_stress(&self, p: f64, v: f64, inv_h: f64) -> f64 {
        self.shear_stress_rate(p, v, inv_h).0
    }

    /// τ and g = ∂τ/∂ln|V| = τ_L x e^(−x) (= −∂τ/∂ln H), x = η|V|/(τ_L H): the shear
    /// stress and its rate for [`crate::physics::traction::traction_rate`]. g comes from the
    /// same expm1 as τ (e^(−x) = 1 + expm1(−x)), and is 0 where τ is saturated.
    #[inline]
    pub fn shear_stress_rate(&self, p: f64, v: f64, inv_h: f64) -> (f64, f64) {
        let tau_l = self.tau_l0 + self.zeta * p;
        if v <= 0.0 || tau_l <= 0.0 {
            return (0.0, 0.0);
        }
        let ln_x =
            self.ln_eta_inf + (1.0 + p * self.inv_cp).powf(self.z1) * self.big_l + (v * inv_h / tau_l).ln();
        if ln_x > 4.0 {
            (tau_l, 0.0)
        } else {
            let x = ln_x.exp();
            let em = (-x).exp_m1();
            (-tau_l * em, tau_l * x * (1.0 + em))
        }
    }
}

/// Where the film turns from Newtonian to limiting-shear: the pressure p* at which
/// x = η(p)|V|/(τ_L(p) H) = 1 for sliding speed `v` and film `h`, and the slope
/// dq/dp of q = ln x there [1/Pa]. `None` when x ≥ 1 already at p = 0 (no Newtonian edge).
/// The traction quadrature grades its radial nodes around this ring.
pub fn newtonian_transition(l: &Lubricant, v: f64, h: f64) -> Option<(f64, f64)> {
    if v <= 0.0 {
        return None;
    }
    let big_l = (l.eta0 / l.eta_inf).ln();
    let mut p = 0.0f64;
    for _ in 0..3 {
        let z = ((limiting_shear_stress(l, p) * h / v).ln() - l.eta_inf.ln()) / big_l;
        if z <= 1.0 {
            return None;
        }
        p = l.cp * (z.powf(1.0 / l.z1) - 1.0);
    }
    let dq = l.z1 * big_l * (1.0 + p / l.cp).powf(l.z1 - 1.0) / l.cp - l.zeta / limiting_shear_stress(l, p);
    Some((p, dq.max(1e-30)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roelands_at_atmospheric_pressure_is_eta0() {
        let l = Lubricant::table3();
        assert!((viscosity(&l, 0.0) - l.eta0).abs() < 1e-15);
        // Above 2 GPa η reaches 1e9 Pa·s and more.
        assert!(viscosity(&l, 2.0e9) > 1e9);
    }

    #[test]
    fn transition_pressure_gives_unit_x() {
        let l = Lubricant::table3();
        let (v, h) = (0.1, 3.5e-7);
        let (p, _) = newtonian_transition(&l, v, h).unwrap();
        let ln_x = ln_viscosity(&l, p) + v.ln() - (limiting_shear_stress(&l, p) * h).ln();
        // Three fixed-point steps: an estimate for node placement, good to a hundredth of
        // the ring's width (ln x = ±1).
        assert!(ln_x.abs() < 0.02, "ln x = {ln_x} at p* = {p}");
    }

    #[test]
    fn precomputed_rheology_matches_the_reference() {
        let l = Lubricant::table3();
        let r = Rheology::new(&l);
        for &p in &[0.0, 1e8, 5e8, 1e9, 2e9, 3e9] {
            for &v in &[1e-9, 1e-4, 1e-2, 1.0] {
                let a = shear_stress(&l, p, v, 3e-7);
                let b = r.shear_stress(p, v, 1.0 / 3e-7);
                assert!(
                    (a - b).abs() <= 1e-12 * a.abs().max(1.0),
                    "p={p} v={v}: {a} vs {b}"
                );
            }
        }
    }

    #[test]
    fn shear_stress_limits() {
        let l = Lubricant::table3();
        let h = 1e-7;
        // Newtonian limit at small |V|: τ → η|V|/H.
        let v = 1e-9;
        let tau = shear_stress(&l, 0.0, v, h);
        let newton = l.eta0 * v / h;
        assert!((tau - newton).abs() < 1e-6 * newton, "{tau} vs {newton}");
        // Saturated at high pressure.
        let p = 2.0e9;
        assert_eq!(shear_stress(&l, p, 0.1, h), limiting_shear_stress(&l, p));
    }
}
