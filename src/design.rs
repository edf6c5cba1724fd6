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

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Which radius Eq. 6 uses for the roller's normal curvature along the rolling direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum RollerRollingRadius {
    /// Meusnier's theorem: the contact normal meets the roller axis at c, so the normal
    /// radius of curvature along the rim is the cavity radius R (MODEL.md; default).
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
    /// Table 3's fluid at 99 °C (Carbone et al. 2004), η∞ in Pa·s (MODEL.md erratum).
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

/// A field that failed validation.
#[derive(Debug, thiserror::Error)]
pub enum DesignError {
    #[error("{file}: cannot read: {source}")]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}: {source}")]
    Parse {
        file: PathBuf,
        #[source]
        source: toml::de::Error,
    },
    #[error("{file}: field `{field}` = {value}: allowed range {range}")]
    OutOfRange {
        file: String,
        field: &'static str,
        value: String,
        range: String,
    },
}

/// One admissible range, used by validation, the property tests and sweep bounds.
#[derive(Debug, Clone, Copy)]
pub struct FieldRange {
    pub field: &'static str,
    pub unit: &'static str,
    /// Inclusive lower bound unless `lo_open`.
    pub lo: f64,
    pub lo_open: bool,
    /// Inclusive upper bound unless `hi_open`.
    pub hi: f64,
    pub hi_open: bool,
}

impl FieldRange {
    const fn closed(field: &'static str, unit: &'static str, lo: f64, hi: f64) -> Self {
        FieldRange {
            field,
            unit,
            lo,
            lo_open: false,
            hi,
            hi_open: false,
        }
    }
    const fn open_lo(field: &'static str, unit: &'static str, lo: f64, hi: f64) -> Self {
        FieldRange {
            field,
            unit,
            lo,
            lo_open: true,
            hi,
            hi_open: false,
        }
    }
    const fn open_hi(field: &'static str, unit: &'static str, lo: f64, hi: f64) -> Self {
        FieldRange {
            field,
            unit,
            lo,
            lo_open: false,
            hi,
            hi_open: true,
        }
    }

    pub fn contains(&self, v: f64) -> bool {
        if !v.is_finite() {
            return false;
        }
        let lo_ok = if self.lo_open { v > self.lo } else { v >= self.lo };
        let hi_ok = if self.hi_open { v < self.hi } else { v <= self.hi };
        lo_ok && hi_ok
    }

    pub fn describe(&self) -> String {
        format!(
            "{}{}, {}{} {}",
            if self.lo_open { "(" } else { "[" },
            self.lo,
            self.hi,
            if self.hi_open { ")" } else { "]" },
            self.unit
        )
    }
}

/// The admissible ranges of every numeric design field, by its TOML path.
pub const RANGES: &[FieldRange] = &[
    FieldRange::closed("geometry.cavity_radius", "m", 0.005, 0.5),
    FieldRange::closed("geometry.torus_radius", "m", 0.005, 1.0),
    FieldRange::closed("geometry.half_cone_angle_deg", "deg", 20.0, 85.0),
    FieldRange::open_lo("geometry.roller_profile_radius", "m", 0.0, 1.0),
    FieldRange::open_lo("geometry.theta_limit_deg", "deg", 0.0, 80.0),
    FieldRange::closed("material.disk_youngs_modulus", "Pa", 1e9, 1e12),
    FieldRange::open_hi("material.disk_poisson", "-", 0.0, 0.5),
    FieldRange::closed("material.roller_youngs_modulus", "Pa", 1e9, 1e12),
    FieldRange::open_hi("material.roller_poisson", "-", 0.0, 0.5),
    FieldRange::closed("lubricant.eta0", "Pa·s", 1e-5, 10.0),
    FieldRange::closed("lubricant.eta_inf", "Pa·s", 1e-7, 1.0),
    FieldRange::closed("lubricant.cp", "Pa", 1e6, 1e10),
    FieldRange::closed("lubricant.z1", "-", 0.1, 2.0),
    FieldRange::closed("lubricant.tau_l0", "Pa", 1e5, 1e9),
    FieldRange::closed("lubricant.zeta", "-", 0.0, 0.5),
    FieldRange::closed("cam.lead", "m", 1e-4, 1.0),
    FieldRange::closed("cam.preload", "N", 0.0, 1e6),
    FieldRange::closed("bearing.coefficient", "N·m/N^e", 0.0, 1e-2),
    FieldRange::closed("bearing.exponent", "-", 0.5, 2.0),
    FieldRange::closed("rollers_per_cavity", "-", 1.0, 4.0),
    FieldRange::closed("cavities", "-", 1.0, 4.0),
    // Validity limits (docs/validity.md): pressures from polymer-like to ceramic contacts,
    // roughness from ideally smooth (0: λ not checked) to a rough-turned 5 µm Rq, minimum
    // film from none (0: not checked) to 1 µm.
    FieldRange::closed("material.max_hertz_pressure", "Pa", 0.1e9, 10e9),
    FieldRange::closed("material.fatigue_hertz_pressure", "Pa", 0.1e9, 10e9),
    FieldRange::closed("material.disk_roughness", "m", 0.0, 5e-6),
    FieldRange::closed("material.roller_roughness", "m", 0.0, 5e-6),
    FieldRange::closed("lubricant.min_film_thickness", "m", 0.0, 1e-6),
];

/// The range of one field by its TOML path.
pub fn range_of(field: &str) -> Option<&'static FieldRange> {
    RANGES.iter().find(|r| r.field == field)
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
        let g = &self.geometry;
        let m = &self.material;
        let l = &self.lubricant;
        Some(match path {
            "geometry.cavity_radius" => g.cavity_radius,
            "geometry.torus_radius" => g.torus_radius,
            "geometry.half_cone_angle_deg" => g.half_cone_angle_deg,
            "geometry.roller_profile_radius" => g.roller_profile_radius,
            "geometry.theta_limit_deg" => g.theta_limit_deg,
            "material.disk_youngs_modulus" => m.disk_youngs_modulus,
            "material.disk_poisson" => m.disk_poisson,
            "material.roller_youngs_modulus" => m.roller_youngs_modulus,
            "material.roller_poisson" => m.roller_poisson,
            "lubricant.eta0" => l.eta0,
            "lubricant.eta_inf" => l.eta_inf,
            "lubricant.cp" => l.cp,
            "lubricant.z1" => l.z1,
            "lubricant.tau_l0" => l.tau_l0,
            "lubricant.zeta" => l.zeta,
            "cam.lead" => self.cam.lead,
            "cam.preload" => self.cam.preload,
            "bearing.coefficient" => self.bearing.coefficient,
            "bearing.exponent" => self.bearing.exponent,
            "rollers_per_cavity" => self.rollers_per_cavity as f64,
            "cavities" => self.cavities as f64,
            "material.max_hertz_pressure" => m.max_hertz_pressure,
            "material.fatigue_hertz_pressure" => m.fatigue_hertz_pressure,
            "material.disk_roughness" => m.disk_roughness,
            "material.roller_roughness" => m.roller_roughness,
            "lubricant.min_film_thickness" => l.min_film_thickness,
            _ => return None,
        })
    }

    /// Set a numeric field by its TOML path; `false` if there is no such field.
    /// Integer fields are rounded.
    pub fn set_field(&mut self, path: &str, v: f64) -> bool {
        let g = &mut self.geometry;
        let m = &mut self.material;
        let l = &mut self.lubricant;
        match path {
            "geometry.cavity_radius" => g.cavity_radius = v,
            "geometry.torus_radius" => g.torus_radius = v,
            "geometry.half_cone_angle_deg" => g.half_cone_angle_deg = v,
            "geometry.roller_profile_radius" => g.roller_profile_radius = v,
            "geometry.theta_limit_deg" => g.theta_limit_deg = v,
            "material.disk_youngs_modulus" => m.disk_youngs_modulus = v,
            "material.disk_poisson" => m.disk_poisson = v,
            "material.roller_youngs_modulus" => m.roller_youngs_modulus = v,
            "material.roller_poisson" => m.roller_poisson = v,
            "lubricant.eta0" => l.eta0 = v,
            "lubricant.eta_inf" => l.eta_inf = v,
            "lubricant.cp" => l.cp = v,
            "lubricant.z1" => l.z1 = v,
            "lubricant.tau_l0" => l.tau_l0 = v,
            "lubricant.zeta" => l.zeta = v,
            "cam.lead" => self.cam.lead = v,
            "cam.preload" => self.cam.preload = v,
            "bearing.coefficient" => self.bearing.coefficient = v,
            "bearing.exponent" => self.bearing.exponent = v,
            "rollers_per_cavity" => self.rollers_per_cavity = v.round().max(0.0) as u32,
            "cavities" => self.cavities = v.round().max(0.0) as u32,
            "material.max_hertz_pressure" => m.max_hertz_pressure = v,
            "material.fatigue_hertz_pressure" => m.fatigue_hertz_pressure = v,
            "material.disk_roughness" => m.disk_roughness = v,
            "material.roller_roughness" => m.roller_roughness = v,
            "lubricant.min_film_thickness" => l.min_film_thickness = v,
            _ => return false,
        }
        true
    }

    /// Check every field against [`RANGES`]; `origin` names the file (or "built-in").
    pub fn validate(&self, origin: &str) -> Result<(), DesignError> {
        for r in RANGES {
            let v = self.field(r.field).expect("every range names a field");
            if !r.contains(v) {
                return Err(DesignError::OutOfRange {
                    file: origin.to_string(),
                    field: r.field,
                    value: format!("{v}"),
                    range: r.describe(),
                });
            }
        }
        if self.lubricant.eta_inf >= self.lubricant.eta0 {
            return Err(DesignError::OutOfRange {
                file: origin.to_string(),
                field: "lubricant.eta_inf",
                value: format!("{}", self.lubricant.eta_inf),
                range: format!("(0, eta0 = {}) Pa·s", self.lubricant.eta0),
            });
        }
        Ok(())
    }

    /// Parse and validate a design from TOML text.
    pub fn from_toml_str(text: &str, origin: &Path) -> Result<Design, DesignError> {
        let d: Design = toml::from_str(text).map_err(|e| DesignError::Parse {
            file: origin.to_path_buf(),
            source: e,
        })?;
        d.validate(&origin.display().to_string())?;
        Ok(d)
    }

    /// Load and validate a design file.
    pub fn load(path: &Path) -> Result<Design, DesignError> {
        let text = std::fs::read_to_string(path).map_err(|e| DesignError::Io {
            file: path.to_path_buf(),
            source: e,
        })?;
        Self::from_toml_str(&text, path)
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
