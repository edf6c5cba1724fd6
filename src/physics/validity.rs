//! The model's validity limits (docs/validity.md): what a cavity solve must satisfy for
//! its numbers to be a result of the model, checked once at the end of every solve.
//!
//! - **Hard limits** give a status naming the limit, the first violated one in this order:
//!   [`Status::HertzGeometry`] and [`Status::HertzPressure`] (on the Hertz contacts, known
//!   before any slip is solved: they replace any status, `gross_slip` included), then
//!   [`Status::FilmThickness`] and [`Status::ReverseSlip`] (on a solve that ended `ok`). Past them an assumption the model rests on is broken (the
//!   Hertz half-space, the elastic range of the steel, a full EHD film, a ratio that creep
//!   can only lower).
//! - **Soft warnings** ([`warning`] bits, the row's `warnings` mask) flag points still inside
//!   the model but outside the range it is accurate for or the hardware is designed for
//!   (fatigue pressure, a contact no longer small, a mixed or boundary film by the film
//!   parameter λ, massive slip, a negative slip at one contact).
//!
//! The GPU applies the same checks in f32 at the end of its finish pass
//! (`shaders/shared/validity.wgsl`: same thresholds, order and bits, on the same solver
//! quantities), so the backends agree except where a value sits within f32 noise of a
//! threshold.

use super::cam::normal_loads;
use super::cavity::{CavityResult, OperatingPoint, Status};
use super::contact::{hertz, material_modulus};
use super::geometry::CavityGeometry;
use crate::design::Design;

/// Contact semi-axis over the radius it must be small against (a/R_x along rolling, b/r_a
/// across) above which Hertz's small-contact assumption is stretched: soft warning.
pub const HERTZ_GEOMETRY_SOFT: f64 = 0.1;
/// ... above which the contact is no longer small against its bodies: hard limit.
pub const HERTZ_GEOMETRY_HARD: f64 = 0.3;
/// Film parameter λ = h_c/σ below which asperities interact (mixed film): soft warning.
pub const LAMBDA_FULL_FILM: f64 = 3.0;
/// ... below which asperity contact carries much of the load (boundary film): soft warning
/// too (docs/validity.md: the traction stays of the model's order, the life does not).
pub const LAMBDA_BOUNDARY: f64 = 1.0;
/// Global slip cr above which the isothermal film model no longer holds: soft warning.
pub const MASSIVE_SLIP: f64 = 0.1;
/// Slips (and sliding speeds over the roller's surface speed) more negative than this
/// count as negative. Above the f32 path's slip resolution (~1e-7), so both backends agree
/// on the sign of any slip that is really negative.
pub const SLIP_SIGN_TOL: f64 = 1e-6;

/// Soft warning bits of a row's `warnings` mask (u32).
pub mod warning {
    /// p0 above the design's `material.fatigue_hertz_pressure`.
    pub const HERTZ_PRESSURE: u32 = 1 << 0;
    /// a/R_x or b/r_a above [`super::HERTZ_GEOMETRY_SOFT`].
    pub const HERTZ_GEOMETRY: u32 = 1 << 1;
    /// Film parameter λ = h_c/σ in [[`super::LAMBDA_BOUNDARY`], [`super::LAMBDA_FULL_FILM`])
    /// (mixed film).
    pub const MIXED_FILM: u32 = 1 << 2;
    /// cr above [`super::MASSIVE_SLIP`] (isothermal model stretched).
    pub const MASSIVE_SLIP: u32 = 1 << 3;
    /// s_in, s_out, cr or a contact's V_slip below zero (beyond [`super::SLIP_SIGN_TOL`])
    /// while the cavity's ratio stays below its kinematic ideal (see
    /// [`super::kinematic_slip`]): one contact overruns and passes its torque on through its
    /// spin moment, or a misaligned roller's slips are negative by kinematics alone.
    pub const NEGATIVE_SLIP: u32 = 1 << 4;
    /// Film parameter λ = h_c/σ below [`super::LAMBDA_BOUNDARY`] (boundary film).
    pub const BOUNDARY_FILM: u32 = 1 << 5;

    /// Every bit with its name, in bit order.
    pub const ALL: [(u32, &str); 6] = [
        (HERTZ_PRESSURE, "hertz_pressure"),
        (HERTZ_GEOMETRY, "hertz_geometry"),
        (MIXED_FILM, "mixed_film"),
        (MASSIVE_SLIP, "massive_slip"),
        (NEGATIVE_SLIP, "negative_slip"),
        (BOUNDARY_FILM, "boundary_film"),
    ];

    /// "1 hertz_pressure, 2 hertz_geometry, ...": every bit's value and name, for column
    /// descriptions.
    pub fn legend() -> String {
        ALL.iter()
            .map(|(bit, name)| format!("{bit} {name}"))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The names of the bits set in `mask`, in bit order (unknown bits are ignored).
    pub fn names(mask: u32) -> Vec<&'static str> {
        ALL.iter()
            .filter(|(b, _)| mask & b != 0)
            .map(|(_, n)| *n)
            .collect()
    }
}

/// Serialise a warnings mask as the list of its names (`tcvt point --json`).
pub fn serialize_warnings<S: serde::Serializer>(mask: &u32, s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeSeq;
    let names = warning::names(*mask);
    let mut seq = s.serialize_seq(Some(names.len()))?;
    for n in names {
        seq.serialize_element(n)?;
    }
    seq.end()
}

/// Outcome of the checks on one cavity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Verdict {
    /// The first hard limit violated, as its status; `None` if none is.
    pub limit: Option<Status>,
    /// Soft warning bits ([`warning`]).
    pub warnings: u32,
}

/// The slip-independent Hertz contact of one side: what the Hertz limits need.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactSize {
    /// Normal load Q [N].
    pub q: f64,
    /// Semi-axes along / across rolling [m].
    pub a: f64,
    pub b: f64,
    /// Maximum Hertz pressure [Pa].
    pub p0: f64,
    /// Equivalent rolling-direction radius R_x [m].
    pub rx: f64,
}

/// The input and output contacts' Hertz solutions under the cam load of `torque` [N·m],
/// exactly as the solve makes them (Eq. 22, Hertz, Eq. 21).
pub fn contact_sizes(design: &Design, geo: &CavityGeometry, torque: f64) -> [ContactSize; 2] {
    let m = &design.material;
    let e_prime = material_modulus(m);
    let (q_e, q_s) = normal_loads(design, geo, torque);
    let size = |q: f64, rx: f64, ry: f64| {
        let h = hertz(q, rx, ry, e_prime);
        ContactSize {
            q,
            a: h.a,
            b: h.b,
            p0: h.p0,
            rx,
        }
    };
    [
        size(q_e, geo.input.rx, geo.input.ry),
        size(q_s, geo.output.rx, geo.output.ry),
    ]
}

/// Composite RMS roughness σ = sqrt(σ_disk² + σ_roller²) [m] of a design.
pub fn composite_roughness(design: &Design) -> f64 {
    let m = &design.material;
    m.disk_roughness.hypot(m.roller_roughness)
}

/// Film parameter λ = h/σ of a film `h` [m] on a design's surfaces (∞ for ideally smooth
/// surfaces, σ = 0).
pub fn film_parameter(design: &Design, h: f64) -> f64 {
    let sigma = composite_roughness(design);
    if sigma > 0.0 {
        h / sigma
    } else {
        f64::INFINITY
    }
}

/// The global slip against the kinematic (no-sliding) ratio of a possibly misaligned
/// roller: cr_kin = 1 − ratio / (ratio_ideal · cos Φ_S / cos Φ_E).
///
/// With V_slip = u_E (s_in cos Φ_E + 1 − cos Φ_E) and u_R (s_out − 1 + cos Φ_S) (Eqs. 15-16)
/// both contacts stop sliding along rolling at ratio = ratio_ideal · cos Φ_S / cos Φ_E, the
/// largest ratio a cavity driven by forward creep can deliver; at α = β = 0 cr_kin = cr.
/// Written as cr·c + (1 − c), c = cos Φ_E / cos Φ_S, with 1 − cos Φ = 2 sin²(Φ/2), so that
/// nothing cancels at small Φ.
pub fn kinematic_slip(r: &CavityResult) -> f64 {
    let omc = |phi: f64| 2.0 * (0.5 * phi).sin().powi(2);
    let cos_s = r.output.phi.cos();
    let c = r.input.phi.cos() / cos_s;
    r.cr * c + (omc(r.input.phi) - omc(r.output.phi)) / cos_s
}

/// `v > limit`, or NaN: a hard limit is broken unless the value is provably inside it.
fn above(v: f64, limit: f64) -> bool {
    v.is_nan() || v > limit
}

/// `v < limit`, or NaN.
fn below(v: f64, limit: f64) -> bool {
    v.is_nan() || v < limit
}

/// Largest (`larger`) or smallest of `acc` and `v`, a NaN winning so it fails every limit.
fn worse(acc: f64, v: f64, larger: bool) -> f64 {
    if acc.is_nan() || !(v.is_nan() || (v > acc) == larger) {
        acc
    } else {
        v
    }
}

/// Check a cavity: the Hertz limits on its two contacts (`sizes`, known before any slip is
/// solved), and, when the solve ended `ok` (`solved`), the film and slip limits on its
/// result. Pure comparisons, so the WGSL mirror is exact up to its f32 inputs.
pub fn check(design: &Design, sizes: &[ContactSize; 2], solved: Option<&CavityResult>) -> Verdict {
    let m = &design.material;
    let ra = design.geometry.roller_profile_radius;
    let (mut size, mut p0) = (0.0f64, 0.0f64);
    for c in sizes {
        size = worse(worse(size, c.a / c.rx, true), c.b / ra, true);
        p0 = worse(p0, c.p0, true);
    }
    let mut limit = if above(size, HERTZ_GEOMETRY_HARD) {
        Some(Status::HertzGeometry)
    } else if above(p0, m.max_hertz_pressure) {
        Some(Status::HertzPressure)
    } else {
        None
    };
    let mut w = 0u32;
    if p0 > m.fatigue_hertz_pressure {
        w |= warning::HERTZ_PRESSURE;
    }
    if size > HERTZ_GEOMETRY_SOFT {
        w |= warning::HERTZ_GEOMETRY;
    }
    if let Some(r) = solved {
        let film = worse(r.input.film_thickness, r.output.film_thickness, false);
        // λ < limit written as h < limit·σ, so σ = 0 (ideally smooth) never divides.
        let sigma = composite_roughness(design);
        // Slips are measured in the direction of flow: reversed (the output disk driving,
        // input torque < 0) every slip of a creeping cavity is negative.
        let flow = if r.input_torque < 0.0 { -1.0 } else { 1.0 };
        let reverse = below(flow * kinematic_slip(r), -SLIP_SIGN_TOL);
        if limit.is_none() {
            limit = if below(film, design.lubricant.min_film_thickness) {
                Some(Status::FilmThickness)
            } else if reverse {
                Some(Status::ReverseSlip)
            } else {
                None
            };
        }
        if film < LAMBDA_BOUNDARY * sigma {
            w |= warning::BOUNDARY_FILM;
        } else if film < LAMBDA_FULL_FILM * sigma {
            w |= warning::MIXED_FILM;
        }
        if flow * r.cr > MASSIVE_SLIP {
            w |= warning::MASSIVE_SLIP;
        }
        // One contact sliding backwards (V_slip < 0 relative to the roller's surface speed),
        // or a speed slip below zero, while the cavity as a whole does not overrun.
        let u = design.geometry.cavity_radius * design.gamma().sin() * r.roller_speed;
        let negative = [r.slip_in, r.slip_out, r.cr]
            .iter()
            .any(|s| flow * s < -SLIP_SIGN_TOL)
            || [r.input.v_slip, r.output.v_slip]
                .iter()
                .any(|v| flow * v < -SLIP_SIGN_TOL * u);
        if !reverse && negative {
            w |= warning::NEGATIVE_SLIP;
        }
    }
    Verdict { limit, warnings: w }
}

/// The one call at the end of `physics::cavity::solve`, on every result that has contact
/// loads (all but `infeasible_geometry` and a zero torque or speed): writes the contacts'
/// Hertz data (a no-op after a completed solve; it fills them after a gross slip), the
/// warnings, and the status of the first hard limit violated. A Hertz limit replaces any
/// status (outside it neither `ok` nor `gross_slip` is a result of the model); the film and
/// slip limits replace `ok`.
pub fn apply(design: &Design, geo: &CavityGeometry, op: &OperatingPoint, res: &mut CavityResult) {
    let sizes = contact_sizes(design, geo, op.input_torque);
    for (c, s) in [(&mut res.input, &sizes[0]), (&mut res.output, &sizes[1])] {
        c.normal_load = s.q;
        c.a = s.a;
        c.b = s.b;
        c.p0 = s.p0;
    }
    let solved = (res.status == Status::Ok).then_some(&*res);
    let v = check(design, &sizes, solved);
    res.warnings = v.warnings;
    if let Some(s) = v.limit {
        res.status = s;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_warning_legend_lists_every_bit_with_its_value() {
        assert_eq!(
            warning::legend(),
            "1 hertz_pressure, 2 hertz_geometry, 4 mixed_film, 8 massive_slip, 16 negative_slip, \
             32 boundary_film"
        );
    }

    #[test]
    fn the_status_legend_lists_solver_outcomes_then_validity_limits() {
        assert_eq!(
            Status::legend(),
            "ok, infeasible_geometry, gross_slip, no_load, not_converged, or a hard validity \
             limit: hertz_geometry, hertz_pressure, film_thickness, reverse_slip"
        );
        for s in Status::ALL {
            assert_eq!(
                s.is_validity_limit(),
                s as u32 >= Status::HertzGeometry as u32,
                "{s}"
            );
        }
    }

    /// A Table 3 contact well inside every limit: 2 GPa, a = 0.9 mm, b = 2.8 mm, 0.35 µm.
    fn inside() -> (Design, [ContactSize; 2], CavityResult) {
        let d = Design::default();
        let c = ContactSize {
            q: 1e4,
            a: 0.9e-3,
            b: 2.8e-3,
            p0: 2.0e9,
            rx: 0.02,
        };
        let mut r = CavityResult {
            status: Status::Ok,
            cr: 0.01,
            slip_in: 0.005,
            slip_out: 0.005,
            roller_speed: SURFACE_SPEED / (d.geometry.cavity_radius * d.gamma().sin()),
            ..Default::default()
        };
        for c in [&mut r.input, &mut r.output] {
            c.film_thickness = 0.35e-6;
            c.v_slip = 0.005 * SURFACE_SPEED;
        }
        (d, [c, c], r)
    }

    /// The roller's surface speed r_R ω_R of [`inside`] [m/s].
    const SURFACE_SPEED: f64 = 10.0;

    fn set_cr(r: &mut CavityResult) {
        r.cr = r.slip_in + r.slip_out - r.slip_in * r.slip_out;
    }

    #[test]
    fn a_point_inside_every_limit_is_clean() {
        let (d, s, r) = inside();
        assert_eq!(check(&d, &s, Some(&r)), Verdict::default());
    }

    #[test]
    fn each_hard_limit_names_itself() {
        let (d, base_s, base_r) = inside();
        let ra = d.geometry.roller_profile_radius;
        let mut s = base_s;
        s[1].b = 0.31 * ra;
        assert_eq!(check(&d, &s, None).limit, Some(Status::HertzGeometry));
        let mut s = base_s;
        s[0].a = 0.31 * s[0].rx;
        assert_eq!(check(&d, &s, None).limit, Some(Status::HertzGeometry));
        let mut s = base_s;
        s[0].p0 = 1.01 * d.material.max_hertz_pressure;
        assert_eq!(check(&d, &s, None).limit, Some(Status::HertzPressure));
        let mut r = base_r;
        r.output.film_thickness = 0.99 * d.lubricant.min_film_thickness;
        assert_eq!(check(&d, &base_s, Some(&r)).limit, Some(Status::FilmThickness));
        let mut r = base_r;
        r.slip_out = -0.02;
        r.output.v_slip = -0.02 * SURFACE_SPEED;
        set_cr(&mut r);
        assert_eq!(check(&d, &base_s, Some(&r)).limit, Some(Status::ReverseSlip));
        // Misaligned: cr > 0, yet above the kinematic ratio (Φ_S lowers it).
        let mut r = base_r;
        r.output.phi = 0.02;
        r.cr = 1e-4;
        assert!(kinematic_slip(&r) < -SLIP_SIGN_TOL, "{}", kinematic_slip(&r));
        assert_eq!(check(&d, &base_s, Some(&r)).limit, Some(Status::ReverseSlip));
    }

    #[test]
    fn film_and_slip_are_only_judged_on_a_finished_solve() {
        let (d, s, mut r) = inside();
        r.input.film_thickness = 0.0;
        r.cr = -1.0;
        assert_eq!(check(&d, &s, Some(&r)).limit, Some(Status::FilmThickness));
        assert_eq!(check(&d, &s, None), Verdict::default());
    }

    #[test]
    fn each_soft_warning_sets_its_bit_only() {
        type Edit = fn(&Design, &mut [ContactSize; 2], &mut CavityResult);
        let (d, base_s, base_r) = inside();
        let cases: [(u32, Edit); 6] = [
            (warning::HERTZ_PRESSURE, |d, s, _| {
                s[0].p0 = 0.5 * (d.material.fatigue_hertz_pressure + d.material.max_hertz_pressure)
            }),
            (warning::HERTZ_GEOMETRY, |d, s, _| {
                s[1].b = 0.2 * d.geometry.roller_profile_radius
            }),
            (warning::MIXED_FILM, |d, _, r| {
                r.output.film_thickness = 2.0 * composite_roughness(d)
            }),
            (warning::BOUNDARY_FILM, |d, _, r| {
                r.input.film_thickness = 0.99 * composite_roughness(d)
            }),
            (warning::MASSIVE_SLIP, |_, _, r| r.cr = 0.2),
            // One contact sliding backwards while the cavity slips forwards.
            (warning::NEGATIVE_SLIP, |_, _, r| {
                r.slip_out = -0.001;
                r.output.v_slip = -0.001 * SURFACE_SPEED;
                set_cr(r);
            }),
        ];
        for (bit, f) in cases {
            let (mut s, mut r) = (base_s, base_r);
            f(&d, &mut s, &mut r);
            let v = check(&d, &s, Some(&r));
            assert_eq!(
                v,
                Verdict {
                    limit: None,
                    warnings: bit
                },
                "{:?}",
                warning::names(bit)
            );
        }
    }

    #[test]
    fn hard_limits_come_in_their_documented_order() {
        let (d, mut s, mut r) = inside();
        s[0].b = 0.5 * d.geometry.roller_profile_radius;
        s[0].p0 = 2.0 * d.material.max_hertz_pressure;
        r.input.film_thickness = 1e-10;
        r.cr = -0.1;
        assert_eq!(check(&d, &s, Some(&r)).limit, Some(Status::HertzGeometry));
        s[0].b = 2.8e-3;
        assert_eq!(check(&d, &s, Some(&r)).limit, Some(Status::HertzPressure));
        s[0].p0 = 2.0e9;
        assert_eq!(check(&d, &s, Some(&r)).limit, Some(Status::FilmThickness));
        r.input.film_thickness = 0.35e-6;
        assert_eq!(check(&d, &s, Some(&r)).limit, Some(Status::ReverseSlip));
    }

    #[test]
    fn kinematic_slip_is_cr_when_aligned_and_vanishes_with_sliding() {
        let (_, _, mut r) = inside();
        assert_eq!(kinematic_slip(&r), r.cr);
        // A misaligned roller at zero sliding on both contacts (Eqs. 15-16): s_in cos Φ_E =
        // cos Φ_E − 1, s_out = 1 − cos Φ_S.
        let (pe, ps) = (0.03f64, 0.01f64);
        r.input.phi = pe;
        r.output.phi = ps;
        r.slip_in = 1.0 - 1.0 / pe.cos();
        r.slip_out = 1.0 - ps.cos();
        set_cr(&mut r);
        assert!(r.cr < -1e-4, "cr {} is negative by kinematics alone", r.cr);
        assert!(kinematic_slip(&r).abs() < 1e-15, "{}", kinematic_slip(&r));
    }

    #[test]
    fn nan_outputs_are_never_inside_the_limits() {
        let (d, mut s, mut r) = inside();
        s[1].p0 = f64::NAN;
        assert_eq!(check(&d, &s, None).limit, Some(Status::HertzPressure));
        s[1].p0 = 2.0e9;
        s[0].a = f64::NAN;
        assert_eq!(check(&d, &s, None).limit, Some(Status::HertzGeometry));
        s[0].a = 0.9e-3;
        r.output.film_thickness = f64::NAN;
        assert_eq!(check(&d, &s, Some(&r)).limit, Some(Status::FilmThickness));
        r.output.film_thickness = 0.35e-6;
        r.cr = f64::NAN;
        assert_eq!(check(&d, &s, Some(&r)).limit, Some(Status::ReverseSlip));
    }

    #[test]
    fn smooth_surfaces_switch_the_film_parameter_off() {
        let (mut d, s, mut r) = inside();
        d.material.disk_roughness = 0.0;
        d.material.roller_roughness = 0.0;
        r.input.film_thickness = 2.0 * d.lubricant.min_film_thickness;
        assert_eq!(check(&d, &s, Some(&r)), Verdict::default());
        assert_eq!(film_parameter(&d, 1e-9), f64::INFINITY);
    }

    #[test]
    fn warning_names_follow_the_bits() {
        assert_eq!(
            warning::names(warning::MIXED_FILM | warning::HERTZ_PRESSURE),
            ["hertz_pressure", "mixed_film"]
        );
        let all = warning::ALL.iter().fold(0, |m, (b, _)| m | b);
        assert_eq!(all.count_ones() as usize, warning::ALL.len());
    }
}
