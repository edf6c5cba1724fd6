//! `#[repr(C)]` bytemuck mirrors of the WGSL structs. Only 4-byte scalars, with explicit
//! padding to a multiple of 16 bytes; `tests/suite/shaders_naga.rs` checks every size and field
//! offset against naga's layout of the WGSL struct of the same name.

use super::GpuError;
use crate::design::{Design, RollerRollingRadius};
use crate::physics::contact::material_modulus;
use crate::physics::lubricant::pressure_viscosity_coefficient;
use crate::physics::validity::composite_roughness;
use crate::physics::{CavityResult, ContactResult, Losses, OperatingPoint, Status};

/// The WGSL name of a type the host puts in a buffer (checked against the kernel
/// registry's input and output types at dispatch).
pub trait WgslType: bytemuck::Pod {
    const WGSL_NAME: &'static str;
}

impl WgslType for f32 {
    const WGSL_NAME: &'static str = "f32";
}

/// Field names and byte offsets of a mirrored struct, for the layout test.
pub trait GpuLayout: WgslType {
    fn field_offsets() -> Vec<(&'static str, usize)>;
}

/// An input row that names a design: its index into the dispatch's design table. The
/// dispatch checks every index against the table (the one check of the GPU path) and,
/// for a chunk that binds only the designs it uses, rewrites it.
pub trait DesignIndexed: Copy {
    fn design_index(&self) -> Option<u32>;
    fn with_design_index(self, design: u32) -> Self;
}

macro_rules! design_indexed {
    (with $($t:ty),*) => {$(
        impl DesignIndexed for $t {
            fn design_index(&self) -> Option<u32> {
                Some(self.design)
            }
            fn with_design_index(self, design: u32) -> Self {
                Self { design, ..self }
            }
        }
    )*};
    (without $($t:ty),*) => {$(
        impl DesignIndexed for $t {
            fn design_index(&self) -> Option<u32> {
                None
            }
            fn with_design_index(self, _: u32) -> Self {
                self
            }
        }
    )*};
}

macro_rules! gpu_struct {
    ($(#[$m:meta])* $name:ident { $($(#[$fm:meta])* $f:ident : $t:ty),* $(,)? }) => {
        $(#[$m])*
        #[repr(C)]
        #[derive(Debug, Clone, Copy, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
        pub struct $name {
            $($(#[$fm])* pub $f: $t),*
        }
        impl WgslType for $name {
            const WGSL_NAME: &'static str = stringify!($name);
        }
        impl GpuLayout for $name {
            fn field_offsets() -> Vec<(&'static str, usize)> {
                vec![$((stringify!($f), std::mem::offset_of!($name, $f))),*]
            }
        }
    };
}

gpu_struct!(
    /// One design flattened to f32, with derived constants computed in f64.
    DesignGpu {
        cavity_radius: f32,
        torus_radius: f32,
        /// h = R cos γ.
        h: f32,
        /// r_R = R sin γ.
        r_r: f32,
        roller_profile_radius: f32,
        /// Eq. 6's roller rolling radius (R or r_R).
        rolling_roller_radius: f32,
        theta_limit: f32,
        e_prime: f32,
        eta0: f32,
        ln_eta_inf: f32,
        ln_eta_ratio: f32,
        cp: f32,
        z1: f32,
        tau_l0: f32,
        zeta: f32,
        pressure_viscosity: f32,
        cam_lead: f32,
        cam_preload: f32,
        bearing_coefficient: f32,
        bearing_exponent: f32,
        rollers_per_cavity: f32,
        cos_gamma: f32,
        /// Validity limits (physics::validity): p0 hard limit and warning threshold [Pa],
        /// composite roughness σ [m], minimum film [m].
        max_hertz_pressure: f32,
        fatigue_hertz_pressure: f32,
        composite_roughness: f32,
        min_film_thickness: f32,
        _pad0: f32,
        _pad1: f32,
    }
);

gpu_struct!(
    /// One operating point; `design` indexes the dispatch's design table.
    JobGpu {
        design: u32,
        theta: f32,
        alpha: f32,
        beta: f32,
        input_speed: f32,
        input_torque: f32,
        /// The balances' starting slips from a coarse pass (input, output contact); 0 for
        /// none.
        guess_in: f32,
        guess_out: f32,
    }
);

gpu_struct!(
    /// Per-dispatch parameters (uniform).
    Params {
        count: u32,
        n_angle: u32,
        n_radial: u32,
        max_iter: u32,
        ftol_rel: f32,
        xtol_rel: f32,
        /// Nodes of each half-fan of the inside rule (n_angle / 2, at least 1).
        n_half: u32,
        /// The balances' root search (`GpuSearch` as u32; shared/cavity.wgsl SEARCH_*).
        search: u32,
        /// Nodes of each angular panel of the band rule (n_angle / 4, at least 1).
        n_quarter: u32,
        /// Radial nodes of the band rule (`physics::traction::band_radial_nodes`: 1.5 · n_radial).
        n_band: u32,
        /// 1 where the rule refines its rays at elongated contacts (`Rule::finer`).
        refine: u32,
        _pad1: u32,
    }
);

gpu_struct!(ContactGeo {
    height: f32,
    px: f32,
    zx: f32,
    phi: f32,
    rx: f32,
    ry: f32,
    sin_delta: f32,
    _pad0: f32,
});

gpu_struct!(GeometryOut {
    status: u32,
    ratio_ideal: f32,
    g: f32,
    _pad0: f32,
    input: ContactGeo,
    output: ContactGeo,
});

gpu_struct!(HertzIn {
    q: f32,
    rx: f32,
    ry: f32,
    e_prime: f32,
});

gpu_struct!(HertzOut {
    a: f32,
    b: f32,
    p0: f32,
    k: f32,
});

gpu_struct!(LubricantIn {
    design: u32,
    p: f32,
    v: f32,
    h: f32,
    vf: f32,
    rx: f32,
    q: f32,
    k: f32,
});

gpu_struct!(LubricantOut {
    ln_viscosity: f32,
    viscosity: f32,
    limiting_shear_stress: f32,
    shear_stress: f32,
    film_thickness: f32,
    _pad0: f32,
    _pad1: f32,
    _pad2: f32,
});

gpu_struct!(TractionIn {
    design: u32,
    a: f32,
    b: f32,
    p0: f32,
    film: f32,
    v_slip: f32,
    v_side: f32,
    omega_spin: f32,
});

impl TractionIn {
    /// The f32 input of one traction integral of design `design` in `state`.
    pub fn from_state(design: u32, s: &crate::physics::traction::ContactState) -> TractionIn {
        TractionIn {
            design,
            a: s.a as f32,
            b: s.b as f32,
            p0: s.p0 as f32,
            film: s.film as f32,
            v_slip: s.v_slip as f32,
            v_side: s.v_side as f32,
            omega_spin: s.omega_spin as f32,
        }
    }
}

gpu_struct!(TractionOut {
    fx: f32,
    fy: f32,
    mz: f32,
    /// 0 rest, 1 inside, 2 outside, 3 far.
    kind: u32,
});

gpu_struct!(ContactOut {
    normal_load: f32,
    a: f32,
    b: f32,
    p0: f32,
    film_thickness: f32,
    spin_pole_r: f32,
    v_slip: f32,
    v_side: f32,
    omega_spin: f32,
    fx: f32,
    fy: f32,
    mz: f32,
    height: f32,
    phi: f32,
    _pad0: f32,
    _pad1: f32,
});

gpu_struct!(CavityOut {
    status: u32,
    evaluations: u32,
    ratio: f32,
    ratio_ideal: f32,
    efficiency: f32,
    cr: f32,
    slip_in: f32,
    slip_out: f32,
    roller_speed: f32,
    output_speed: f32,
    input_torque: f32,
    output_torque: f32,
    input_power: f32,
    output_power: f32,
    loss_slip: f32,
    loss_side_slip: f32,
    loss_spin: f32,
    loss_bearing: f32,
    /// Soft validity warnings (physics::validity::warning bits).
    warnings: u32,
    _pad1: f32,
    input: ContactOut,
    output: ContactOut,
});

design_indexed!(with JobGpu, LubricantIn, TractionIn);
design_indexed!(without HertzIn, f32);

impl DesignGpu {
    /// Flatten a design; derived constants in f64, then rounded once.
    pub fn from_design(d: &Design) -> DesignGpu {
        let g = &d.geometry;
        let m = &d.material;
        let l = &d.lubricant;
        let gamma = d.gamma();
        let r = g.cavity_radius;
        let r_r = r * gamma.sin();
        let rolling = match g.roller_rolling_radius {
            RollerRollingRadius::Exact => r,
            RollerRollingRadius::Paper => r_r,
        };
        DesignGpu {
            cavity_radius: r as f32,
            torus_radius: g.torus_radius as f32,
            h: (r * gamma.cos()) as f32,
            r_r: r_r as f32,
            roller_profile_radius: g.roller_profile_radius as f32,
            rolling_roller_radius: rolling as f32,
            theta_limit: d.theta_limit() as f32,
            e_prime: material_modulus(m) as f32,
            eta0: l.eta0 as f32,
            ln_eta_inf: l.eta_inf.ln() as f32,
            ln_eta_ratio: (l.eta0 / l.eta_inf).ln() as f32,
            cp: l.cp as f32,
            z1: l.z1 as f32,
            tau_l0: l.tau_l0 as f32,
            zeta: l.zeta as f32,
            pressure_viscosity: pressure_viscosity_coefficient(l) as f32,
            cam_lead: d.cam.lead as f32,
            cam_preload: d.cam.preload as f32,
            bearing_coefficient: d.bearing.coefficient as f32,
            bearing_exponent: d.bearing.exponent as f32,
            rollers_per_cavity: d.rollers_per_cavity as f32,
            cos_gamma: gamma.cos() as f32,
            max_hertz_pressure: m.max_hertz_pressure as f32,
            fatigue_hertz_pressure: m.fatigue_hertz_pressure as f32,
            composite_roughness: composite_roughness(d) as f32,
            min_film_thickness: l.min_film_thickness as f32,
            _pad0: 0.0,
            _pad1: 0.0,
        }
    }
}

impl JobGpu {
    pub fn new(design: u32, op: &OperatingPoint) -> JobGpu {
        JobGpu {
            design,
            theta: op.theta as f32,
            alpha: op.alpha as f32,
            beta: op.beta as f32,
            input_speed: op.input_speed as f32,
            input_torque: op.input_torque as f32,
            guess_in: 0.0,
            guess_out: 0.0,
        }
    }
}

impl ContactOut {
    fn widen(&self) -> ContactResult {
        ContactResult {
            normal_load: self.normal_load as f64,
            a: self.a as f64,
            b: self.b as f64,
            p0: self.p0 as f64,
            film_thickness: self.film_thickness as f64,
            spin_pole_r: self.spin_pole_r as f64,
            v_slip: self.v_slip as f64,
            v_side: self.v_side as f64,
            omega_spin: self.omega_spin as f64,
            fx: self.fx as f64,
            fy: self.fy as f64,
            mz: self.mz as f64,
            height: self.height as f64,
            phi: self.phi as f64,
        }
    }
}

impl CavityOut {
    /// The f32 result widened to the CPU's result row; a status code that names no
    /// [`Status`] (a corrupt row) is an error, never a silent `not_converged`.
    pub fn widen(&self) -> Result<CavityResult, crate::physics::cavity::UnknownStatusCode> {
        Ok(CavityResult {
            status: Status::try_from_code(self.status)?,
            ratio: self.ratio as f64,
            ratio_ideal: self.ratio_ideal as f64,
            efficiency: self.efficiency as f64,
            cr: self.cr as f64,
            slip_in: self.slip_in as f64,
            slip_out: self.slip_out as f64,
            roller_speed: self.roller_speed as f64,
            output_speed: self.output_speed as f64,
            input_torque: self.input_torque as f64,
            output_torque: self.output_torque as f64,
            input_power: self.input_power as f64,
            output_power: self.output_power as f64,
            losses: Losses {
                slip: self.loss_slip as f64,
                side_slip: self.loss_side_slip as f64,
                spin: self.loss_spin as f64,
                bearing: self.loss_bearing as f64,
            },
            input: self.input.widen(),
            output: self.output.widen(),
            evaluations: self.evaluations,
            coarse_evaluations: 0,
            warnings: self.warnings,
        })
    }
}

/// Rows read back from the cavity kernel widened to f64, in order; the first row with an
/// unknown status code is a [`GpuError::BadStatus`].
pub fn widen_rows(rows: &[CavityOut]) -> Result<Vec<CavityResult>, GpuError> {
    rows.iter()
        .enumerate()
        .map(|(index, r)| r.widen().map_err(|e| GpuError::BadStatus { index, code: e.0 }))
        .collect()
}

/// A mirrored struct's (WGSL name, size, field offsets).
pub type LayoutInfo = (&'static str, usize, Vec<(&'static str, usize)>);

/// Every mirrored struct, for the layout test.
pub fn all_layouts() -> Vec<LayoutInfo> {
    fn one<T: GpuLayout>() -> LayoutInfo {
        (T::WGSL_NAME, std::mem::size_of::<T>(), T::field_offsets())
    }
    vec![
        one::<DesignGpu>(),
        one::<JobGpu>(),
        one::<Params>(),
        one::<ContactGeo>(),
        one::<GeometryOut>(),
        one::<HertzIn>(),
        one::<HertzOut>(),
        one::<LubricantIn>(),
        one::<LubricantOut>(),
        one::<TractionIn>(),
        one::<TractionOut>(),
        one::<ContactOut>(),
        one::<CavityOut>(),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_status_code_widens_and_an_unknown_one_is_an_error() {
        for s in Status::ALL {
            let row = CavityOut {
                status: s as u32,
                ..Default::default()
            };
            assert_eq!(row.widen().map(|r| r.status), Ok(s));
        }
        let mut rows = vec![CavityOut::default(); 3];
        rows[2].status = Status::ALL.len() as u32;
        match widen_rows(&rows) {
            Err(GpuError::BadStatus { index: 2, code }) => assert_eq!(code, Status::ALL.len() as u32),
            other => panic!("expected BadStatus at row 2, got {other:?}"),
        }
        rows[2].status = u32::MAX;
        assert!(widen_rows(&rows).is_err());
        rows[2].status = 0;
        assert_eq!(widen_rows(&rows).map(|r| r.len()).ok(), Some(3));
    }
}
