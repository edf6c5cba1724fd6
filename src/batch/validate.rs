//! GPU-vs-CPU agreement: random points across the design space and operating range, and
//! a comparison of the two backends' rows with the GPU path's tolerances. Used by
//! `tcvt validate` and `tests/suite/gpu_vs_cpu.rs`.
//!
//! The comparison runs in phases: statuses (agreement, and whether a disagreement sits at a
//! status boundary), then for each point both backends solve `ok` the outputs that are
//! ill-conditioned at the f32 path's noise (judged on the CPU alone), then the worst
//! deviation of every compared output ([`Compared`]: a name, how to read it from a row, and
//! its [`Allowance`]), then the verdict.

use super::Job;
use crate::design::{Design, Lubricant};
use crate::physics::{solve, CavityResult, OperatingPoint, SolverConfig, Status};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// Total slip above which a point counts as massive slip: the model's own validity warning
/// (physics::validity, isothermal model stretched). A massive-slip point whose ratio is
/// ill-conditioned (judged on the CPU alone, as every point) is counted apart
/// (`Report::massive_slip_ratio_set_aside`, not under `ill_conditioned_fraction`): the f32
/// traction noise moves those slips past the ratio's 1e-5 wherever the traction curve is
/// flat, and that is most of the population (docs/gpu.md). The worst ratio deviation over
/// every massive-slip point is reported as `ratio (massive slip)`.
pub const MASSIVE_SLIP: f64 = crate::physics::validity::MASSIVE_SLIP;

/// Default [`Tolerances::noise_delta`]: the GPU traction kernel's error in the balances at the
/// CPU's converged contact states, rounded up (see docs/gpu.md, "Validation").
pub const NOISE_DELTA: f64 = 3e-5;

/// The film-thickness law's speed exponent, H ∝ (η0 u)^0.67 (physics::lubricant::film_thickness;
/// a unit test below holds [`traction_scaled`] to it).
const FILM_SPEED_EXPONENT: f64 = 0.67;

/// `design` with its fluid's shear stress τ = τ_L (1 − exp(−η|V|/(τ_L H))) multiplied by `f`
/// at every contact state: τ_L0 and ζ × f, and η0, η∞ × f^(1/0.33), which moves the film H
/// by f^(0.67/0.33) and so leaves η|V|/(τ_L H), the pressure-viscosity coefficient and every
/// quadrature node where they were. Both contacts' F_x, F_y and M_z come out × f at the same
/// slips and loads: the f64 stand-in for an f32 traction error of relative size f − 1.
pub fn traction_scaled(design: &Design, f: f64) -> Design {
    let mut d = *design;
    let k = f.powf(1.0 / (1.0 - FILM_SPEED_EXPONENT));
    let l = &mut d.lubricant;
    l.tau_l0 *= f;
    l.zeta *= f;
    l.eta0 *= k;
    l.eta_inf *= k;
    d
}

/// Tolerances: efficiency absolute, ratio relative, cr and slips absolute + relative.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Tolerances {
    pub efficiency_abs: f64,
    pub ratio_rel: f64,
    pub slip_abs: f64,
    pub slip_rel: f64,
    /// Largest fraction of points allowed to disagree in status because they sit at a
    /// status boundary.
    pub boundary_fraction: f64,
    /// Relative input perturbation that defines "at a status boundary": the CPU's own status
    /// changes when torque, speed or tilt move by this much.
    pub boundary_delta: f64,
    /// The f32 traction kernel's error level at a solution, relative to the balances it
    /// enters: the GPU kernel fed the CPU's own converged contact states errs by up to this
    /// in Y_E F_x + M_z z_E,X over T/N_rc (input balance) and, at 99.9 % of the states, in
    /// the output balance over the drive (measured by `examples/gpu_ratio_error.rs` on
    /// `tcvt validate`'s points; figures in docs/gpu.md). The conditioning of every point both backends solve `ok` is judged from the
    /// f64 side alone, before the GPU's answer is read: the CPU solves it again with the
    /// fluid's shear stress scaled by 1 ± noise_delta at every state ([`traction_scaled`]:
    /// both contacts' F_x, F_y, M_z × (1 ± noise_delta) at unchanged loads and nodes). An
    /// output that moves past its allowance there (or a point whose status changes there) is
    /// ill-conditioned for that output: counted and reported, left out of that output's
    /// worst-case gate, bounded by `ill_conditioned_fraction`. The set-aside population is
    /// the same whatever the GPU answers.
    pub noise_delta: f64,
    /// Largest fraction of ill-conditioned points allowed.
    pub ill_conditioned_fraction: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            efficiency_abs: 1e-4,
            ratio_rel: 1e-5,
            slip_abs: 1e-5,
            slip_rel: 1e-3,
            boundary_fraction: 0.01,
            boundary_delta: 1e-4,
            noise_delta: NOISE_DELTA,
            ill_conditioned_fraction: 0.05,
        }
    }
}

/// A draw of `n` random jobs over `n/4 + 1` random designs (every design used by several
/// jobs, so batches mix designs). Field ranges (all inside `design::RANGES`):
/// R ∈ [0.02, 0.08] m, Y0/R ∈ [1.3, 2.2], γ ∈ [45, 70]°, r_a/R ∈ [0.6, 0.95],
/// θ_lim ∈ [25, 40]°, E ∈ [150, 250] GPa, ν ∈ [0.25, 0.32], one of the fluid presets with
/// η0 ×[0.7, 1.4], τ_L0 ×[0.8, 1.25], ζ ∈ [0.06, 0.1], cam lead ∈ [0.01, 0.03] m,
/// preload 0 (half the designs) or ∈ [0, 2000] N, bearing c ∈ [0, 1e-4], e ∈ [0.9, 1.2],
/// N_rc ∈ {2, 3}. Operating range: θ ∈ ±1.05 θ_lim (a few % past the limit on purpose),
/// α, β ∈ ±0.2°, ω_E ∈ [50, 600] rad/s, T = 0 for 3 % of the jobs, else log-uniform in
/// [1, 400] N·m (high torques on small cavities give gross slip).
pub fn random_jobs(n: usize, seed: u64) -> (Vec<Design>, Vec<Job>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n_designs = n / 4 + 1;
    let mut designs = Vec::with_capacity(n_designs);
    for _ in 0..n_designs {
        let mut d = Design::default();
        let g = &mut d.geometry;
        g.cavity_radius = rng.random_range(0.02..0.08);
        g.torus_radius = g.cavity_radius * rng.random_range(1.3..2.2);
        g.half_cone_angle_deg = rng.random_range(45.0..70.0);
        g.roller_profile_radius = g.cavity_radius * rng.random_range(0.6..0.95);
        g.theta_limit_deg = rng.random_range(25.0..40.0);
        let m = &mut d.material;
        m.disk_youngs_modulus = rng.random_range(150e9..250e9);
        m.roller_youngs_modulus = rng.random_range(150e9..250e9);
        m.disk_poisson = rng.random_range(0.25..0.32);
        m.roller_poisson = rng.random_range(0.25..0.32);
        let preset = Lubricant::PRESETS[rng.random_range(0..Lubricant::PRESETS.len())];
        let mut l = Lubricant::preset(preset).unwrap_or_else(Lubricant::table3);
        l.eta0 *= rng.random_range(0.7..1.4);
        l.tau_l0 *= rng.random_range(0.8..1.25);
        l.zeta = rng.random_range(0.06..0.1);
        d.lubricant = l;
        d.cam.lead = rng.random_range(0.01..0.03);
        d.cam.preload = if rng.random_bool(0.5) {
            0.0
        } else {
            rng.random_range(0.0..2000.0)
        };
        d.bearing.coefficient = rng.random_range(0.0..1e-4);
        d.bearing.exponent = rng.random_range(0.9..1.2);
        d.rollers_per_cavity = rng.random_range(2..=3);
        designs.push(d);
    }
    let mut jobs = Vec::with_capacity(n);
    for i in 0..n {
        let di = (i % n_designs) as u32;
        let d = &designs[di as usize];
        let lim = d.theta_limit();
        let torque = if rng.random_bool(0.03) {
            0.0
        } else {
            (rng.random_range(0.0f64..(400.0f64).ln())).exp()
        };
        let deg = std::f64::consts::PI / 180.0;
        jobs.push(Job {
            design: di,
            point: OperatingPoint {
                theta: rng.random_range(-1.05..1.05) * lim,
                alpha: rng.random_range(-0.2..0.2) * deg,
                beta: rng.random_range(-0.2..0.2) * deg,
                input_speed: rng.random_range(50.0..600.0),
                input_torque: torque,
            },
        });
    }
    (designs, jobs)
}

/// Worst deviation of one output over the points where both backends say `ok`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Worst {
    pub output: &'static str,
    /// Largest |gpu − cpu|.
    pub max_abs: f64,
    /// Largest |gpu − cpu| / |cpu| (cpu ≠ 0).
    pub max_rel: f64,
    /// Largest deviation over its allowance (≤ 1 passes); null for informational outputs.
    pub max_over_tolerance: Option<f64>,
    /// Job index of the largest deviation over allowance (or of max_rel when informational).
    pub worst_index: Option<usize>,
    pub cpu_at_worst: f64,
    pub gpu_at_worst: f64,
}

/// One status disagreement.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Disagreement {
    pub index: usize,
    pub cpu: Status,
    pub gpu: Status,
    /// The CPU's own status changes under a `boundary_delta` perturbation of the inputs.
    pub at_boundary: bool,
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct Report {
    pub points: usize,
    pub tolerances: Tolerances,
    /// CPU status histogram, in `Status::ALL` order.
    pub cpu_status_counts: [usize; Status::ALL.len()],
    pub gpu_status_counts: [usize; Status::ALL.len()],
    pub both_ok: usize,
    pub status_agree: usize,
    pub boundary_disagreements: usize,
    pub real_disagreements: usize,
    pub disagreements: Vec<Disagreement>,
    /// Points both backends solve `ok` whose outputs are ill-conditioned at f32 noise
    /// (see `Tolerances::noise_delta`), with the outputs concerned.
    pub ill_conditioned: Vec<(usize, Vec<&'static str>)>,
    /// Both-ok points in massive slip (CPU |cr| > [`MASSIVE_SLIP`]).
    pub massive_slip: usize,
    /// Of those, the points whose ratio is ill-conditioned: left out of the ratio's gate,
    /// not in `ill_conditioned` (unless another output is) nor under its bound.
    pub massive_slip_ratio_set_aside: usize,
    /// Mean traction-integral evaluations per solve over every point, as each backend counts
    /// them (`CavityResult::evaluations`).
    pub cpu_evaluations_per_solve: f64,
    /// Each backend's evaluations per solve on the coarse rule (the Newton search's first
    /// phase; on the GPU its own pass).
    pub cpu_coarse_evaluations_per_solve: f64,
    pub gpu_evaluations_per_solve: f64,
    pub gpu_coarse_evaluations_per_solve: f64,
    pub worst: Vec<Worst>,
    pub pass: bool,
    /// Why it failed, one line per reason.
    pub failures: Vec<String>,
}

fn status_index(s: Status) -> usize {
    s as u32 as usize
}

/// Does the CPU's status change when the inputs move by `delta` (relative)?
fn at_boundary(design: &Design, op: &OperatingPoint, cfg: &SolverConfig, delta: f64, base: Status) -> bool {
    let mut variants = Vec::new();
    for f in [1.0 - delta, 1.0 + delta] {
        variants.push(OperatingPoint {
            input_torque: op.input_torque * f,
            ..*op
        });
        variants.push(OperatingPoint {
            input_speed: op.input_speed * f,
            ..*op
        });
        variants.push(OperatingPoint {
            theta: op.theta * f,
            ..*op
        });
    }
    // f32 rounding of the design constants also moves the geometry limits; a tilt at the
    // limit is a boundary by construction.
    let lim = design.theta_limit();
    if (op.theta.abs() - lim).abs() <= delta * lim {
        return true;
    }
    variants.iter().any(|v| solve(design, v, cfg).status != base)
}

/// How far an output may deviate between the backends.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Allowance {
    /// |gpu − cpu| ≤ the value.
    Absolute(f64),
    /// |gpu − cpu| ≤ the value × |cpu|.
    Relative(f64),
    /// |gpu − cpu| ≤ abs + rel × |cpu|.
    AbsRel { abs: f64, rel: f64 },
    /// Reported, not gated.
    Informational,
}

impl Allowance {
    pub fn is_gated(self) -> bool {
        self != Allowance::Informational
    }

    /// Is |gpu − cpu| past the allowance? (A NaN deviation is not: the worst-case gate
    /// counts it as infinite instead.)
    pub fn exceeded(self, cpu: f64, gpu: f64) -> bool {
        let d = (gpu - cpu).abs();
        match self {
            Allowance::Absolute(a) => d > a,
            Allowance::Relative(r) => d > r * cpu.abs(),
            Allowance::AbsRel { abs, rel } => d > abs + rel * cpu.abs(),
            Allowance::Informational => false,
        }
    }

    /// The deviation `d` (relative deviation `rel`) over the allowance; `None` when
    /// informational.
    fn over(self, cpu: f64, d: f64, rel: f64) -> Option<f64> {
        match self {
            Allowance::Absolute(a) => Some(d / a),
            Allowance::Relative(r) => Some(rel / r),
            Allowance::AbsRel { abs, rel: r } => Some(d / (abs + r * cpu.abs())),
            Allowance::Informational => None,
        }
    }
}

/// One output the comparison reads from both backends' rows, with its allowance.
#[derive(Debug, Clone, Copy)]
pub struct Compared {
    pub output: &'static str,
    pub value: fn(&CavityResult) -> f64,
    pub allowance: Allowance,
}

impl Tolerances {
    /// Every compared output, in report order; the gated ones come first.
    pub fn compared(&self) -> [Compared; 11] {
        let slip = Allowance::AbsRel {
            abs: self.slip_abs,
            rel: self.slip_rel,
        };
        let info = Allowance::Informational;
        let c = |output, value: fn(&CavityResult) -> f64, allowance| Compared {
            output,
            value,
            allowance,
        };
        [
            c(
                "efficiency",
                |r| r.efficiency,
                Allowance::Absolute(self.efficiency_abs),
            ),
            c("ratio", |r| r.ratio, Allowance::Relative(self.ratio_rel)),
            c("cr", |r| r.cr, slip),
            c("slip_in", |r| r.slip_in, slip),
            c("slip_out", |r| r.slip_out, slip),
            c("ratio_ideal", |r| r.ratio_ideal, info),
            c("output_torque", |r| r.output_torque, info),
            c("loss_total", |r| r.losses.total(), info),
            c("input.p0", |r| r.input.p0, info),
            c("input.film_thickness", |r| r.input.film_thickness, info),
            c("output.spin_pole_r", |r| r.output.spin_pole_r, info),
        ]
    }
}

/// The running worst deviation of one compared output.
struct Acc {
    compared: Compared,
    max_abs: f64,
    max_rel: f64,
    max_over: f64,
    worst: Option<usize>,
    at: (f64, f64),
}

impl Acc {
    fn new(compared: Compared) -> Acc {
        Acc {
            compared,
            max_abs: 0.0,
            max_rel: 0.0,
            max_over: 0.0,
            worst: None,
            at: (0.0, 0.0),
        }
    }

    fn add(&mut self, i: usize, cpu: &CavityResult, gpu: &CavityResult) {
        let (cpu, gpu) = ((self.compared.value)(cpu), (self.compared.value)(gpu));
        let d = (gpu - cpu).abs();
        let d = if d.is_nan() { f64::INFINITY } else { d };
        let rel = if cpu != 0.0 {
            d / cpu.abs()
        } else if d == 0.0 {
            0.0
        } else {
            f64::INFINITY
        };
        self.max_abs = self.max_abs.max(d);
        let allowance = self.compared.allowance;
        if rel > self.max_rel {
            self.max_rel = rel;
            if !allowance.is_gated() {
                self.worst = Some(i);
                self.at = (cpu, gpu);
            }
        }
        let Some(over) = allowance.over(cpu, d, rel) else {
            return;
        };
        if over > self.max_over || self.worst.is_none() {
            self.max_over = over;
            self.worst = Some(i);
            self.at = (cpu, gpu);
        }
    }

    fn finish(self) -> Worst {
        Worst {
            output: self.compared.output,
            max_abs: self.max_abs,
            max_rel: self.max_rel,
            max_over_tolerance: self.compared.allowance.is_gated().then_some(self.max_over),
            worst_index: self.worst,
            cpu_at_worst: self.at.0,
            gpu_at_worst: self.at.1,
        }
    }
}

/// What a comparison reads: both backends' rows of the same jobs.
struct Inputs<'a> {
    designs: &'a [Design],
    jobs: &'a [Job],
    cpu: &'a [CavityResult],
    gpu: &'a [CavityResult],
    cfg: &'a SolverConfig,
    tol: &'a Tolerances,
}

/// Phase 1: status histograms, agreements, and every disagreement with whether the CPU's
/// own status changes nearby.
struct Statuses {
    cpu_counts: [usize; Status::ALL.len()],
    gpu_counts: [usize; Status::ALL.len()],
    agree: usize,
    /// Indices where both backends say `ok`.
    both_ok: Vec<usize>,
    disagreements: Vec<Disagreement>,
}

fn statuses(inp: &Inputs) -> Statuses {
    let mut st = Statuses {
        cpu_counts: [0; Status::ALL.len()],
        gpu_counts: [0; Status::ALL.len()],
        agree: 0,
        both_ok: Vec::new(),
        disagreements: Vec::new(),
    };
    for (i, (c, g)) in inp.cpu.iter().zip(inp.gpu).enumerate() {
        st.cpu_counts[status_index(c.status)] += 1;
        st.gpu_counts[status_index(g.status)] += 1;
        if c.status != g.status {
            let j = &inp.jobs[i];
            let d = &inp.designs[j.design as usize];
            st.disagreements.push(Disagreement {
                index: i,
                cpu: c.status,
                gpu: g.status,
                at_boundary: at_boundary(d, &j.point, inp.cfg, inp.tol.boundary_delta, c.status),
            });
            continue;
        }
        st.agree += 1;
        if c.status == Status::Ok {
            st.both_ok.push(i);
        }
    }
    st
}

/// Phase 2, for point `i` that both backends solve `ok`, from the f64 side alone: the gated
/// outputs that are ill-conditioned at the f32 path's noise — the CPU's own output moves past
/// its allowance when the fluid's shear stress is scaled by 1 ± `noise_delta`
/// ([`traction_scaled`]; every gated output when the CPU's status changes there). Empty: the point is well-conditioned for every output. The GPU's
/// row is not read, so the set-aside population does not depend on what the GPU answers.
fn ill_conditioned(inp: &Inputs, compared: &[Compared], i: usize) -> Vec<&'static str> {
    let (c, job) = (&inp.cpu[i], &inp.jobs[i]);
    let mut ill: Vec<&'static str> = Vec::new();
    for f in [1.0 - inp.tol.noise_delta, 1.0 + inp.tol.noise_delta] {
        let design = traction_scaled(&inp.designs[job.design as usize], f);
        let p = solve(&design, &job.point, inp.cfg);
        for k in compared.iter().filter(|k| k.allowance.is_gated()) {
            if (p.status != Status::Ok || k.allowance.exceeded((k.value)(c), (k.value)(&p)))
                && !ill.contains(&k.output)
            {
                ill.push(k.output);
            }
        }
    }
    ill
}

/// Phase 4: why the comparison fails, one line per reason (empty: it passes).
fn failures(
    worst: &[Worst],
    boundary: usize,
    real: usize,
    ill_conditioned: usize,
    both_ok: usize,
    points: usize,
    tol: &Tolerances,
) -> Vec<String> {
    let mut failures = Vec::new();
    for w in worst {
        if let Some(o) = w.max_over_tolerance {
            if o > 1.0 {
                failures.push(format!(
                    "{}: worst deviation {:.3}× its tolerance at job {:?} (cpu {:e}, gpu {:e})",
                    w.output, o, w.worst_index, w.cpu_at_worst, w.gpu_at_worst
                ));
            }
        }
    }
    if real > 0 {
        failures.push(format!(
            "{real} status disagreements away from any status boundary"
        ));
    }
    if (boundary as f64) > tol.boundary_fraction * points as f64 {
        failures.push(format!(
            "{boundary} boundary disagreements exceed {:.2}% of {points} points",
            100.0 * tol.boundary_fraction,
        ));
    }
    if (ill_conditioned as f64) > tol.ill_conditioned_fraction * points as f64 {
        failures.push(format!(
            "{ill_conditioned} ill-conditioned points exceed {:.2}% of {points} points",
            100.0 * tol.ill_conditioned_fraction,
        ));
    }
    if both_ok == 0 && points > 0 {
        failures.push("no point solved ok on both backends: nothing was compared".into());
    }
    failures
}

/// Compare the two backends' rows.
pub fn compare(
    designs: &[Design],
    jobs: &[Job],
    cpu: &[CavityResult],
    gpu: &[CavityResult],
    cfg: &SolverConfig,
    tol: &Tolerances,
) -> Report {
    let inp = Inputs {
        designs,
        jobs,
        cpu,
        gpu,
        cfg,
        tol,
    };
    let st = statuses(&inp);
    let compared = tol.compared();
    // Phase 3: the worst deviation of every output over the both-ok points; a gated output
    // skips the points ill-conditioned for it, an informational one those ill-conditioned
    // for any output.
    let mut accs: Vec<Acc> = compared.iter().copied().map(Acc::new).collect();
    let conditioning: Vec<Vec<&'static str>> = st
        .both_ok
        .par_iter()
        .map(|&i| ill_conditioned(&inp, &compared, i))
        .collect();
    let mut massive = Acc::new(Compared {
        output: "ratio (massive slip)",
        value: |r| r.ratio,
        allowance: Allowance::Informational,
    });
    let (mut massive_slip, mut massive_slip_ratio_set_aside) = (0, 0);
    let mut ill = Vec::new();
    for (&i, mut outputs) in st.both_ok.iter().zip(conditioning) {
        // A massive-slip point's ill-conditioned ratio is counted apart.
        let mut ratio_set_aside = false;
        if cpu[i].cr.abs() > MASSIVE_SLIP {
            massive_slip += 1;
            massive.add(i, &cpu[i], &gpu[i]);
            ratio_set_aside = outputs.contains(&"ratio");
            massive_slip_ratio_set_aside += usize::from(ratio_set_aside);
            outputs.retain(|o| *o != "ratio");
        }
        for acc in &mut accs {
            let skip = if acc.compared.allowance.is_gated() {
                outputs.contains(&acc.compared.output) || (ratio_set_aside && acc.compared.output == "ratio")
            } else {
                !outputs.is_empty()
            };
            if !skip {
                acc.add(i, &cpu[i], &gpu[i]);
            }
        }
        if !outputs.is_empty() {
            ill.push((i, outputs));
        }
    }
    let mut worst: Vec<Worst> = accs.into_iter().map(Acc::finish).collect();
    worst.insert(2, massive.finish());
    let boundary = st.disagreements.iter().filter(|d| d.at_boundary).count();
    let real = st.disagreements.len() - boundary;
    let both_ok = st.both_ok.len();
    let failures = failures(&worst, boundary, real, ill.len(), both_ok, cpu.len(), tol);
    Report {
        points: cpu.len(),
        tolerances: *tol,
        cpu_status_counts: st.cpu_counts,
        gpu_status_counts: st.gpu_counts,
        both_ok,
        status_agree: st.agree,
        boundary_disagreements: boundary,
        real_disagreements: real,
        disagreements: st.disagreements,
        ill_conditioned: ill,
        massive_slip,
        massive_slip_ratio_set_aside,
        cpu_evaluations_per_solve: super::evaluations_per_solve(cpu),
        cpu_coarse_evaluations_per_solve: super::coarse_evaluations_per_solve(cpu),
        gpu_evaluations_per_solve: super::evaluations_per_solve(gpu),
        gpu_coarse_evaluations_per_solve: super::coarse_evaluations_per_solve(gpu),
        worst,
        pass: failures.is_empty(),
        failures,
    }
}

impl Report {
    /// Human summary.
    pub fn summary(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let names = Status::ALL.map(Status::as_str);
        let _ = writeln!(
            s,
            "points {}  both ok {}  status agree {}",
            self.points, self.both_ok, self.status_agree
        );
        let hist = |c: &[usize; Status::ALL.len()]| {
            names
                .iter()
                .zip(c)
                .map(|(n, v)| format!("{n} {v}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let _ = writeln!(s, "cpu statuses: {}", hist(&self.cpu_status_counts));
        let _ = writeln!(s, "gpu statuses: {}", hist(&self.gpu_status_counts));
        let _ = writeln!(
            s,
            "status disagreements: {} at a status boundary, {} elsewhere",
            self.boundary_disagreements, self.real_disagreements
        );
        for d in self.disagreements.iter().take(10) {
            let _ = writeln!(
                s,
                "  job {}: cpu {} gpu {}{}",
                d.index,
                d.cpu,
                d.gpu,
                if d.at_boundary { " (boundary)" } else { "" }
            );
        }
        let _ = writeln!(
            s,
            "ill-conditioned at f32 noise, judged on the CPU alone (its output moves past its tolerance, or its status changes, with the fluid's shear stress ×(1 ± {:e})): {}",
            self.tolerances.noise_delta,
            self.ill_conditioned.len()
        );
        for (i, outs) in self.ill_conditioned.iter().take(10) {
            let _ = writeln!(s, "  job {i}: {}", outs.join(", "));
        }
        let _ = writeln!(
            s,
            "massive slip (CPU |cr| > {MASSIVE_SLIP}, the model's validity warning): {}, of which {} with an ill-conditioned ratio (set aside for the ratio, not counted above)",
            self.massive_slip, self.massive_slip_ratio_set_aside
        );
        let _ = writeln!(
            s,
            "traction evaluations per solve: cpu {:.2} (and {:.2} on the coarse rule), gpu {:.2} (and {:.2})",
            self.cpu_evaluations_per_solve,
            self.cpu_coarse_evaluations_per_solve,
            self.gpu_evaluations_per_solve,
            self.gpu_coarse_evaluations_per_solve
        );
        let _ = writeln!(
            s,
            "worst over the both-ok points (each output without its ill-conditioned ones):"
        );
        let _ = writeln!(
            s,
            "{:<22} {:>12} {:>12} {:>12}  worst job",
            "output", "max |d|", "max rel", "/ tol"
        );
        for w in &self.worst {
            let over = w
                .max_over_tolerance
                .map_or("-".to_string(), |o| format!("{o:.3}"));
            let _ = writeln!(
                s,
                "{:<22} {:>12.3e} {:>12.3e} {:>12}  {:?} (cpu {:.9e}, gpu {:.9e})",
                w.output, w.max_abs, w.max_rel, over, w.worst_index, w.cpu_at_worst, w.gpu_at_worst
            );
        }
        let _ = writeln!(s, "{}", if self.pass { "PASS" } else { "FAIL" });
        for f in &self.failures {
            let _ = writeln!(s, "  {f}");
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::lubricant::{film_thickness, shear_stress};

    #[test]
    fn traction_scaled_multiplies_the_shear_stress_at_the_scaled_film() {
        let d = Design::default();
        let f = 1.0 + 3e-5;
        let s = traction_scaled(&d, f);
        let (l, m) = (&d.lubricant, &s.lubricant);
        for &(vf, rx, q) in &[(5.0, 0.01, 3e3), (40.0, 0.02, 2e4)] {
            let h = film_thickness(l, vf, rx, q, 2.2e11, 4.0);
            let hs = film_thickness(m, vf, rx, q, 2.2e11, 4.0);
            for &p in &[0.0, 5e8, 1.5e9, 2.5e9] {
                for &v in &[1e-6, 1e-3, 0.1, 3.0] {
                    let (t, ts) = (shear_stress(l, p, v, h), shear_stress(m, p, v, hs));
                    assert!((ts / t - f).abs() < 1e-12, "p {p} v {v}: {} vs {f}", ts / t);
                }
            }
        }
    }
}
