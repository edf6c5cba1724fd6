//! A half-toroidal cavity design: geometry, materials, traction fluid, loading cam.
//!
//! Everything here is SI (m, Pa, Pa·s, N, rad). The TOML form names a unit in the field
//! wherever it is not SI (`half_cone_angle_deg`, `theta_limit_deg`). The built-in default is
//! the paper's Table 3 (Carbone et al. 2004 at 99 °C).
//!
//! Two levels of checking, on purpose:
//! - [`Design::validate`] rejects input that is not a design at all (negative lengths,
//!   Poisson ratio ≥ 0.5, NaN, ...) with an error naming the field, value and allowed range.
//! - Designs that are well-formed but physically infeasible (r_a ≥ R, a roller rim that
//!   misses the torus, ...) are *results*: the cavity solve reports `infeasible_geometry`.

use crate::fields::fmt_num;
use crate::fields::{self, real, whole, Bounds, Config, ConfigError, Field, Origin};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Which radius Eq. 6 uses for the roller's normal curvature along the rolling direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum RollerRollingRadius {
    /// Meusnier's theorem: the contact normal meets the roller axis at c, so the normal
    /// radius of curvature along the rim is the cavity radius R (docs/model.md; default).
    #[default]
    Exact,
    /// The paper's Eq. 6 as printed: r_R = sqrt(R² − h²).
    Paper,
}

impl RollerRollingRadius {
    pub fn as_str(self) -> &'static str {
        match self {
            RollerRollingRadius::Exact => "exact",
            RollerRollingRadius::Paper => "paper",
        }
    }
}

impl std::str::FromStr for RollerRollingRadius {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "exact" => Ok(Self::Exact),
            "paper" => Ok(Self::Paper),
            other => Err(format!(
                "roller_rolling_radius = {other:?}: allowed values are \"exact\", \"paper\""
            )),
        }
    }
}

/// Cavity geometry (Fig. 1, Table 3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    /// Cavity radius R [m].
    pub cavity_radius: f64,
    /// Torus radius Y0 [m]: distance of the cavity centre c from the disk axis.
    pub torus_radius: f64,
    /// Half-cone angle γ [deg] (TOML), h = R cos γ, r_R = R sin γ.
    pub half_cone_angle_deg: f64,
    /// Roller profile (crown) radius r_a [m].
    pub roller_profile_radius: f64,
    /// Largest admissible tilt |θ| [deg]; the paper's ratio limits 0.4328 / 2.3103 sit at
    /// ±33.52° for Table 3.
    pub theta_limit_deg: f64,
    /// Eq. 6 reading, see [`RollerRollingRadius`].
    #[serde(default)]
    pub roller_rolling_radius: RollerRollingRadius,
}

/// Elastic properties of disks and rollers (same steel by default).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Young's modulus of the disks [Pa].
    pub disk_youngs_modulus: f64,
    /// Poisson ratio of the disks [-].
    pub disk_poisson: f64,
    /// Young's modulus of the rollers [Pa].
    pub roller_youngs_modulus: f64,
    /// Poisson ratio of the rollers [-].
    pub roller_poisson: f64,
    /// Largest admissible Hertz pressure p0 [Pa]: above it a point is `hertz_pressure`
    /// (docs/validity.md; default 4.0 GPa, the ISO 76 static capacity of roller contacts).
    #[serde(default = "Material::default_max_hertz_pressure")]
    pub max_hertz_pressure: f64,
    /// Hertz pressure p0 above which a point carries the `hertz_pressure` warning [Pa]
    /// (default 2.7 GPa, the full-load design pressure of a production half-toroidal CVT).
    #[serde(default = "Material::default_fatigue_hertz_pressure")]
    pub fatigue_hertz_pressure: f64,
    /// RMS roughness Rq of the disks' traction surfaces [m] (default 0.05 µm, superfinished).
    #[serde(default = "Material::default_roughness")]
    pub disk_roughness: f64,
    /// RMS roughness Rq of the rollers' traction surfaces [m] (default 0.05 µm).
    #[serde(default = "Material::default_roughness")]
    pub roller_roughness: f64,
}

impl Material {
    fn default_max_hertz_pressure() -> f64 {
        4.0e9
    }
    fn default_fatigue_hertz_pressure() -> f64 {
        2.7e9
    }
    fn default_roughness() -> f64 {
        0.05e-6
    }
}

/// Traction fluid (Eqs. 18-20, Table 3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lubricant {
    /// Absolute viscosity at atmospheric pressure η0 [Pa·s].
    pub eta0: f64,
    /// Roelands pole viscosity η∞ [Pa·s].
    pub eta_inf: f64,
    /// Roelands pole pressure constant cp [Pa].
    pub cp: f64,
    /// Roelands viscosity-pressure index z1 [-].
    pub z1: f64,
    /// Limiting shear stress at atmospheric pressure τ_L0 [Pa].
    pub tau_l0: f64,
    /// Limiting shear stress pressure coefficient ζ = ∂τ_L/∂p [-].
    pub zeta: f64,
    /// Thinnest film the continuum EHD model (Eqs. 17-20) is trusted for [m]: below it a
    /// point is `film_thickness` (docs/validity.md; default 10 nm).
    #[serde(default = "Lubricant::default_min_film_thickness")]
    pub min_film_thickness: f64,
}

/// Loading cam (Eq. 22) with optional constant preload (the conical disc spring).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cam {
    /// Cam lead L_c [m per revolution].
    pub lead: f64,
    /// Constant axial preload added to the cam force F_a [N].
    #[serde(default)]
    pub preload: f64,
}

/// Power-roller thrust bearing loss (Eq. 23): T_BL = c·[(Q_E + Q_S) cos γ]^e, Q in N, T in N·m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bearing {
    /// Coefficient c [N·m / N^e].
    pub coefficient: f64,
    /// Exponent e [-].
    pub exponent: f64,
}

/// One T-CVT design.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Design {
    pub geometry: Geometry,
    pub material: Material,
    pub lubricant: Lubricant,
    pub cam: Cam,
    pub bearing: Bearing,
    /// Rollers per cavity N_rc.
    pub rollers_per_cavity: u32,
    /// Cavities N_c in parallel.
    pub cavities: u32,
}

impl Default for Design {
    /// The paper's Table 3.
    fn default() -> Self {
        Design {
            geometry: Geometry {
                cavity_radius: 0.040,
                torus_radius: 0.065,
                half_cone_angle_deg: 60.0,
                roller_profile_radius: 0.032,
                theta_limit_deg: 33.52,
                roller_rolling_radius: RollerRollingRadius::Exact,
            },
            material: Material {
                disk_youngs_modulus: 210e9,
                disk_poisson: 0.3,
                roller_youngs_modulus: 210e9,
                roller_poisson: 0.3,
                max_hertz_pressure: Material::default_max_hertz_pressure(),
                fatigue_hertz_pressure: Material::default_fatigue_hertz_pressure(),
                disk_roughness: Material::default_roughness(),
                roller_roughness: Material::default_roughness(),
            },
            lubricant: Lubricant::table3(),
            cam: Cam {
                lead: 0.017241,
                preload: 0.0,
            },
            bearing: Bearing {
                coefficient: 4.6e-5,
                exponent: 1.03,
            },
            rollers_per_cavity: 2,
            cavities: 2,
        }
    }
}

impl Lubricant {
    /// Table 3's fluid at 99 °C (Carbone et al. 2004), η∞ in Pa·s (erratum in docs/model.md).
    pub fn table3() -> Self {
        Lubricant {
            eta0: 3.25e-3,
            eta_inf: 6.31e-5,
            cp: 1.96e8,
            z1: 0.85,
            tau_l0: 0.02e9,
            zeta: 0.085,
            min_film_thickness: Self::default_min_film_thickness(),
        }
    }

    fn default_min_film_thickness() -> f64 {
        10e-9
    }

    /// Named fluid presets, for sweeps and the CLI. `table3` is the paper's; the others are
    /// plausible traction/mineral fluids at ~100 °C built from the same Roelands form, for
    /// comparative studies (not fitted to a datasheet).
    pub fn preset(name: &str) -> Option<Self> {
        let base = Self::table3();
        match name {
            "table3" => Some(base),
            "traction_fluid_80c" => Some(Lubricant {
                eta0: 8.0e-3,
                tau_l0: 0.025e9,
                zeta: 0.09,
                ..base
            }),
            "mineral_oil_100c" => Some(Lubricant {
                eta0: 5.0e-3,
                z1: 0.68,
                tau_l0: 0.01e9,
                zeta: 0.06,
                ..base
            }),
            "thin_fluid_120c" => Some(Lubricant {
                eta0: 2.0e-3,
                tau_l0: 0.015e9,
                zeta: 0.075,
                ..base
            }),
            _ => None,
        }
    }

    pub const PRESETS: &'static [&'static str] = &[
        "table3",
        "traction_fluid_80c",
        "mineral_oil_100c",
        "thin_fluid_120c",
    ];
}

/// A design file that cannot be read or accepted (the shared loader's error).
pub type DesignError = ConfigError;

/// The registry of every numeric design field, by its TOML path: unit, admissible range and
/// why (see [`crate::fields`]). Validation, sweep axes, the designs table's columns and the
/// design id all read this list. Bounds admit what is a design at all; designs that are
/// well-formed but infeasible (r_a ≥ R, ...) are results (`infeasible_geometry`).
pub const RANGES: &[Field<Design>] = &[
    real!(geometry.cavity_radius, "m", Bounds::closed(0.005, 0.5),
        "R from a 5 mm micro drive to 0.5 m, past the largest half-toroidal units (R ≈ 0.1 m); Table 3: 40 mm"),
    real!(geometry.torus_radius, "m", Bounds::closed(0.005, 1.0),
        "Y0 as R, scaled by Table 3's Y0/R ≈ 1.6 with room; Y0 > R is the solve's feasibility check"),
    real!(geometry.half_cone_angle_deg, "deg", Bounds::closed(20.0, 85.0),
        "γ sets h = R cos γ: below 20° the roller rim meets the disk axis, above 85° the disks flatten; Table 3: 60°"),
    real!(geometry.roller_profile_radius, "m", Bounds::closed(1e-3, 1.0),
        "r_a ≥ 1 mm (a fifth of the smallest R): below, a needle contact whose Hertz ellipse is not small against \
         the bodies (1e-9 m gave p0 = 3e14 Pa); r_a < R is the solve's feasibility check; Table 3: 32 mm"),
    real!(geometry.theta_limit_deg, "deg", Bounds::open_lo(0.0, 80.0),
        "a positive tilt range; at 80° the roller axis nears the disk axis; Table 3: 33.52° (ratios 0.4328-2.3103)"),
    real!(material.disk_youngs_modulus, "Pa", Bounds::closed(1e9, 1e12),
        "from stiff polymers (~1-3 GPa) to 1 TPa (tungsten carbide 0.6 TPa); steel 210 GPa"),
    real!(material.disk_poisson, "-", Bounds::open_hi(0.0, 0.5),
        "isotropic solids without auxetics, below the incompressible 0.5; steel 0.3"),
    real!(material.roller_youngs_modulus, "Pa", Bounds::closed(1e9, 1e12),
        "from stiff polymers (~1-3 GPa) to 1 TPa (tungsten carbide 0.6 TPa); steel 210 GPa"),
    real!(material.roller_poisson, "-", Bounds::open_hi(0.0, 0.5),
        "isotropic solids without auxetics, below the incompressible 0.5; steel 0.3"),
    real!(lubricant.eta0, "Pa·s", Bounds::closed(1e-5, 10.0),
        "from a gas (air 1.8e-5 Pa·s) to a cold heavy gear oil (~10 Pa·s); Table 3: 3.25 mPa·s"),
    real!(lubricant.eta_inf, "Pa·s", Bounds::closed(1e-7, 1.0),
        "Roelands' pole viscosity is 6.31e-5 Pa·s; must also stay below η0 (cross-field rule)"),
    real!(lubricant.cp, "Pa", Bounds::closed(1e6, 1e10),
        "about two decades around Roelands' pole pressure 1.96e8 Pa"),
    real!(lubricant.z1, "-", Bounds::closed(0.1, 2.0),
        "Roelands' pressure-viscosity index is 0.4-1.1 for mineral and traction oils; Table 3: 0.85"),
    real!(lubricant.tau_l0, "Pa", Bounds::closed(1e5, 1e9),
        "limiting shear stress at ambient pressure, ~2e7 Pa for traction fluids; 1 GPa is steel's shear strength"),
    real!(lubricant.zeta, "-", Bounds::closed(0.0, 0.5),
        "∂τ_L/∂p is 0.03-0.1 for traction fluids; 0.5 is past any measured fluid"),
    real!(cam.lead, "m", Bounds::closed(1e-4, 1.0),
        "per revolution: 0.1 mm (extreme clamping) to 1 m (almost none); Table 3: 17.2 mm"),
    real!(cam.preload, "N", Bounds::closed(0.0, 1e6),
        "disc-spring preload from none to 1 MN (far past any cavity's clamping)"),
    real!(bearing.coefficient, "N·m/N^e", Bounds::closed(0.0, 1e-2),
        "Eq. 23's c from a lossless bearing to 200× Table 3's 4.6e-5"),
    real!(bearing.exponent, "-", Bounds::closed(0.5, 2.0),
        "rolling-bearing friction grows with load to a power of 0.5-2; Table 3: 1.03"),
    whole!(rollers_per_cavity, "-", Bounds::closed(1.0, 4.0),
        "half-toroidal CVTs run 2 or 3 rollers per cavity; 4 is the most that fit around the disks"),
    whole!(cavities, "-", Bounds::closed(1.0, 4.0),
        "one or two cavities in production (double cavity); up to 4 for studies"),
    // Validity limits (docs/validity.md).
    real!(material.max_hertz_pressure, "Pa", Bounds::closed(0.1e9, 10e9),
        "the hard Hertz limit, from polymer-like contacts to ceramics; traction drives are designed to 2.5-4 GPa; default 4 GPa (ISO 76 static capacity of roller contacts)"),
    real!(material.fatigue_hertz_pressure, "Pa", Bounds::closed(0.1e9, 10e9),
        "the soft (rolling-fatigue) Hertz limit, a warning above it; default 2.7 GPa (full-load design pressure of a production half-toroidal CVT)"),
    real!(material.disk_roughness, "m", Bounds::closed(0.0, 5e-6),
        "Rq from ideally smooth (0: λ not checked) to a rough-turned 5 µm; ground and superfinished disks ~0.05 µm"),
    real!(material.roller_roughness, "m", Bounds::closed(0.0, 5e-6),
        "Rq as the disk's; default 0.05 µm"),
    real!(lubricant.min_film_thickness, "m", Bounds::closed(0.0, 1e-6),
        "the hard minimum central film, from none (0: not checked) to 1 µm; default 10 nm"),
];

/// The registry entry of a field by its TOML path.
pub fn range_of(field: &str) -> Option<&'static Field<Design>> {
    fields::find(RANGES, field)
}

impl Config for Design {
    fn fields() -> &'static [Field<Design>] {
        RANGES
    }

    /// η∞ < η0 (Eq. 18's Roelands form needs the pole below the atmospheric viscosity).
    fn check(&self, at: &Origin) -> Result<(), ConfigError> {
        let l = &self.lubricant;
        if l.eta_inf >= l.eta0 {
            return Err(at.out_of(
                "lubricant.eta_inf",
                l.eta_inf,
                format!("(0, eta0 = {}) Pa·s", fmt_num(l.eta0)),
            ));
        }
        Ok(())
    }
}

impl Design {
    /// Half-cone angle γ [rad].
    pub fn gamma(&self) -> f64 {
        self.geometry.half_cone_angle_deg.to_radians()
    }

    /// Largest admissible |θ| [rad].
    pub fn theta_limit(&self) -> f64 {
        self.geometry.theta_limit_deg.to_radians()
    }

    /// Value of a numeric field by its TOML path (the inverse of [`Design::set_field`]).
    pub fn field(&self, path: &str) -> Option<f64> {
        range_of(path).map(|f| (f.get)(self))
    }

    /// Set a numeric field by its TOML path; `false` if there is no such field.
    /// Integer fields are rounded.
    pub fn set_field(&mut self, path: &str, v: f64) -> bool {
        range_of(path).map(|f| (f.set)(self, v)).is_some()
    }

    /// Check every field against [`RANGES`]; `origin` names the file (or "built-in").
    pub fn validate(&self, origin: &str) -> Result<(), DesignError> {
        fields::validate(self, &Origin::named(origin))
    }

    /// Parse and validate a design from TOML text.
    pub fn from_toml_str(text: &str, origin: &Path) -> Result<Design, DesignError> {
        fields::parse(text, &origin.display().to_string())
    }

    /// Load and validate a design file.
    pub fn load(path: &Path) -> Result<Design, DesignError> {
        fields::load(path)
    }

    /// The design as TOML (what `tcvt` writes next to its outputs, and a template to copy).
    pub fn to_toml_string(&self) -> String {
        toml::to_string_pretty(self).expect("a design always serialises")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_round_trips() {
        let d = Design::default();
        d.validate("built-in").unwrap();
        let text = d.to_toml_string();
        let back = Design::from_toml_str(&text, Path::new("x.toml")).unwrap();
        assert_eq!(d, back);
    }

    #[test]
    fn out_of_range_names_file_field_and_range() {
        let mut d = Design::default();
        d.material.disk_poisson = 0.6;
        let text = d.to_toml_string();
        let err = Design::from_toml_str(&text, Path::new("bad.toml"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("bad.toml"), "{err}");
        assert!(err.contains("material.disk_poisson"), "{err}");
        assert!(err.contains("[0, 0.5)"), "{err}");
    }

    #[test]
    fn unknown_field_is_rejected_with_its_name() {
        let text = Design::default()
            .to_toml_string()
            .replace("cavities = 2", "cavities = 2\ncavitees = 3");
        let err = Design::from_toml_str(&text, Path::new("typo.toml"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("typo.toml") && err.contains("cavitees"), "{err}");
    }

    #[test]
    fn every_range_field_is_settable() {
        for r in RANGES {
            let mut d = Design::default();
            assert!(d.set_field(r.field, 1.0), "{}", r.field);
            assert_eq!(d.field(r.field), Some(1.0), "{}", r.field);
        }
    }
}
