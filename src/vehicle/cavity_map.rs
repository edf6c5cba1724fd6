//! The cavity map: a design's cavity, solved once over a grid of operating points, as the
//! vehicle's cavity model (`--cavity map`). A launch step interpolates the ratio, the
//! efficiency and the slip cr from it and inverts it for the tilt θ and the input torque with
//! no solver call. docs/model.md ("Cavity map") has the grid, its interpolation error, its
//! error against the exact model and its cost.
//!
//! # Grid
//! - **Ratio axis** `u = ln ρ_ideal` over the design's ratio range ([`N_RATIO`] nodes,
//!   stretched toward the tilt limits; θ of every node by the geometry, Eq. 1). The ratio
//!   control asks for an ideal ratio, so the cell is found in O(1) and θ follows from a
//!   Newton step on the geometry (to round-off, like the exact model's bisection).
//! - **Speed axis** `ln ω_in` ([`N_SPEED`] nodes), engine idle to maximum speed through the
//!   input reduction.
//! - **Torque axis** per (θ, ω) line, [`N_TORQUE`] nodes uniform in ln T from that line's
//!   **boundary** `T_lo` (the lightest load the cavity still carries: below it the solver
//!   finds `gross_slip`, or `no_load` with a preload; the foot of the highest `ok` run where
//!   a heavy-load gross slip ends it below `T_max`) to `T_max`. The boundary is located by
//!   a bracketing search of [`BOUNDARY_ROUNDS`] batch solves (all lines of all designs in
//!   each); the Hertz validity limit per tilt from the cam load alone ([`Line::hertz_limit`]).
//!
//! # Interpolation
//! Along a line in the node index: ln q (q = T_in η = T_out · ratio) by monotone cubic
//! Hermite (PCHIP, Fritsch-Carlson), cr as asinh(cr / 1e-3) by cubic Hermite with centred
//! slopes; Catmull-Rom across the ratio axis, linear in ln ω, the boundary bilinear in
//! ln T_lo. q grows with the input torque at every node and between them, so the torque
//! inversion of a step (find T_in for a wanted T_out) has one root. From them:
//! ratio = (1 − cr) ρ_ideal, T_out = q / ratio, η = q / T_in, ω_out = ratio ω_in.
//!
//! # Sign
//! The torque axis is signed: a map holds one graded branch per sign of the input torque.
//! The driving branch (T > 0) is always built; the **reverse branch** (T < 0: the output
//! disk drives, docs/model.md "Reverse power flow") where the request asks for it
//! ([`MapRequest::reverse`]: a p1/p2 motor regenerating through the cavity on a trace that
//! brakes). It is the same grid solved at −T, with its own boundaries, and interpolated in
//! the magnitudes: |T| on the torque axis, q = |T_out| · ratio = |T_in| / η (power out over
//! power in along the flow, so q still grows with |T|), and cr (negative: the ratio is above
//! the ideal one) through the same odd asinh transform. Its lines are solved in the same
//! batch calls as the driving ones.

use crate::batch::{BatchError, Job, Solver};
use crate::design::Design;
use crate::output::{Column, OutputError, Rows, Table, TableWriter};
use crate::physics::{CavityResult, OperatingPoint, Status};
use crate::vehicle::control::{ideal_ratio, ratio_limits, theta_for_ideal_ratio};
use crate::vehicle::launch::LaunchCase;
use crate::vehicle::motor::Placement;
use std::path::Path;
use std::sync::OnceLock;

/// Nodes on the ratio axis.
pub const N_RATIO: usize = 17;
/// Stretch of the ratio axis: node spacing at the ends (1 − A) times the uniform one (the
/// slip changes fastest near the tilt limits).
const STRETCH: f64 = 0.6;

/// Ratio-axis coordinate: index fraction x ∈ [0, 1] → fraction of the u range.
fn stretch(x: f64) -> f64 {
    x - STRETCH * (2.0 * std::f64::consts::PI * x).sin() / (2.0 * std::f64::consts::PI)
}

/// The inverse of [`stretch`] (Newton; the map is monotone with slope ≥ 1 − A).
fn unstretch(y: f64) -> f64 {
    let y = y.clamp(0.0, 1.0);
    let mut x = y;
    for _ in 0..20 {
        let g = stretch(x) - y;
        if g.abs() < 1e-15 {
            break;
        }
        let dg = 1.0 - STRETCH * (2.0 * std::f64::consts::PI * x).cos();
        x = (x - g / dg).clamp(0.0, 1.0);
    }
    x
}
/// Nodes on the speed axis.
pub const N_SPEED: usize = 6;
/// Nodes on each line's torque axis (the boundary is the first).
pub const N_TORQUE: usize = 16;
/// Probes of the boundary search: the first round spans [T_max·[`FLOOR`], T_max], each later
/// round probes inside the bracket the previous one left.
pub const BOUNDARY_PROBES: [usize; BOUNDARY_ROUNDS] = [8, 6, 6];
/// Batch solves that locate the boundaries.
pub const BOUNDARY_ROUNDS: usize = 3;
/// Lightest load the map resolves, as a fraction of T_max (below it a line that is `ok` all
/// the way down keeps its lightest node's values).
pub const FLOOR: f64 = 1e-4;
/// Margin of T_max over the most the powertrain can put into one cavity.
const TORQUE_MARGIN: f64 = 1.25;

/// What a map must cover: a design and the range of its operating points. Two launches on
/// the same design and powertrain ask for the same map (the request depends on the case
/// alone, so a map and everything run on it reproduce whatever batch the launch ran in).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapRequest {
    pub design: Design,
    /// Input-disk speed range [rad/s].
    pub speed_min: f64,
    pub speed_max: f64,
    /// Largest torque into one cavity [N·m] (the reverse branch reaches −torque_max).
    pub torque_max: f64,
    /// Build the reverse-flow branch too (T < 0).
    pub reverse: bool,
}

impl MapRequest {
    /// The range a launch can reach: the input disk between engine idle and maximum speed,
    /// the torque up to the engine's full-load torque plus a motor on the crank or on the CVT
    /// input at its limit, all through the input reduction, with a margin, rounded up to a
    /// step of 2^(1/4).
    pub fn for_case(case: &LaunchCase) -> MapRequest {
        let veh = &case.vehicle;
        let (d, e, m) = (&veh.driveline, &veh.engine, &veh.motor);
        let rt_e = d.input_reduction_ratio;
        let t_eng = e.full_load_torque.iter().copied().fold(0.0, f64::max);
        let (tm1, tm2) = match case.placement {
            Placement::P1Engine => (m.available_torque(e.idle_speed()), 0.0),
            Placement::P2CvtInput => (0.0, m.available_torque(rt_e * e.idle_speed())),
            _ => (0.0, 0.0),
        };
        let t3 = d.input_reduction_efficiency * (t_eng + tm1) / rt_e + tm2;
        let t = TORQUE_MARGIN * t3 / case.design.cavities as f64;
        MapRequest {
            design: case.design,
            speed_min: rt_e * e.idle_speed(),
            speed_max: rt_e * e.max_speed(),
            torque_max: 2f64.powf((4.0 * t.log2()).ceil() / 4.0),
            reverse: regenerates_through_cavity(case),
        }
    }
}

/// Whether a case drives the cavity in reverse flow: a motor upstream of the CVT (p1, p2)
/// regenerates through it on a trace that brakes (docs/model.md, Drive cycles).
pub fn regenerates_through_cavity(case: &LaunchCase) -> bool {
    matches!(case.placement, Placement::P1Engine | Placement::P2CvtInput) && case.profile.brakes()
}

/// One (θ, ω) line of the map.
#[derive(Debug, Clone, Copy)]
pub struct Line {
    pub theta: f64,
    pub ratio_ideal: f64,
    pub input_speed: f64,
    /// The boundary torque T_lo [N·m]: the lightest load of the line that is `ok` (of its
    /// highest `ok` run, where a heavy-load gross slip ends the run below T_max; negative
    /// on the reverse branch).
    pub boundary_torque: f64,
    /// Status below the boundary (gross_slip, no_load; ok where the line is ok down to
    /// T_max·[`FLOOR`]).
    pub below: Status,
    /// The line is not `ok` at any torque (e.g. infeasible geometry, or gross slip up to the
    /// Hertz limit): its status below the Hertz limit ([`CavityMap::eval`] answers the limit
    /// from [`Line::hertz_limit`] on).
    pub never: Option<Status>,
    /// The lightest torque past a Hertz hard limit at this tilt [N·m] and that limit's status
    /// (`hertz_geometry` or `hertz_pressure`, docs/validity.md); None: none below
    /// [`HERTZ_SEARCH_MAX`] × T_max. It depends on the cam load and the tilt alone, so it is
    /// found without the solver and [`CavityMap::eval`] answers it at the query's torque.
    pub hertz_limit: Option<(f64, Status)>,
}

/// How far above T_max [`Line::hertz_limit`] is searched (an interpolation anchor for the
/// lines next to one whose limit lies inside the map).
pub const HERTZ_SEARCH_MAX: f64 = 16.0;

/// The lightest torque into one cavity at tilt `theta` past a Hertz hard limit, within
/// [`FLOOR`]·`t_max` .. [`HERTZ_SEARCH_MAX`]·`t_max` (bisection in ln T to 1e-6: p0 and the
/// contact size grow with the cam load).
fn hertz_limit(design: &Design, theta: f64, t_max: f64) -> Option<(f64, Status)> {
    use crate::physics::geometry::{cavity_geometry, Attitude};
    use crate::physics::validity::{check, contact_sizes};
    let geo = cavity_geometry(
        design,
        Attitude {
            theta,
            alpha: 0.0,
            beta: 0.0,
        },
    )
    .ok()?;
    let limit = |t: f64| check(design, &contact_sizes(design, &geo, t), None).limit;
    let (mut lo, mut hi) = ((t_max * FLOOR).ln(), (t_max * HERTZ_SEARCH_MAX).ln());
    let status = limit(hi.exp())?;
    if limit(lo.exp()).is_some() {
        return Some((lo.exp(), status));
    }
    while hi - lo > 1e-6 {
        let mid = 0.5 * (lo + hi);
        if limit(mid.exp()).is_some() {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some((hi.exp(), limit(hi.exp()).unwrap_or(status)))
}

/// A Hertz hard limit (the map answers it from [`Line::hertz_limit`], not from the nodes).
fn is_hertz(s: Status) -> bool {
    matches!(s, Status::HertzGeometry | Status::HertzPressure)
}

/// Whether a node's numbers are a solved state: `ok`, or past a Hertz limit with the slip
/// solve completed (the solver keeps the numbers; docs/validity.md).
fn usable(status: Status, cr: f64, efficiency: f64, ratio: f64) -> bool {
    status == Status::Ok || (is_hertz(status) && cr.is_finite() && efficiency > 0.0 && ratio > 0.0)
}

/// One node of the map: a solved operating point.
#[derive(Debug, Clone, Copy)]
pub struct Node {
    pub input_torque: f64,
    pub status: Status,
    pub cr: f64,
    pub efficiency: f64,
    pub ratio: f64,
    pub output_torque: f64,
}

/// Interpolation data of a node: cr (as [`to_slip`]) and ln q with their slopes per unit of
/// the node index (cubic from centred differences for cr; monotone PCHIP for ln q).
#[derive(Debug, Clone, Copy, Default)]
struct Hermite {
    lcr: f64,
    dlcr: f64,
    lq: f64,
    dlq: f64,
}

/// A design's cavity map (see the module doc).
#[derive(Debug, Clone)]
pub struct CavityMap {
    design: Design,
    u0: f64,
    du: f64,
    rho_min: f64,
    rho_max: f64,
    theta_lim: f64,
    /// θ at the ratio nodes (decreasing: θ > 0 is reduction).
    theta: Vec<f64>,
    lw0: f64,
    dlw: f64,
    torque_max: f64,
    ln_torque_max: f64,
    lines: Vec<Line>,
    /// ln T_lo of every line (the blend uses it).
    ln_lo: Vec<f64>,
    nodes: Vec<Node>,
    herm: Vec<Hermite>,
    solves: u64,
    /// Traction evaluations of those solves (CPU backend; the GPU reports its own count),
    /// and those on the coarse rule (a cold Newton search's first phase, a quarter each).
    evaluations: u64,
    coarse_evaluations: u64,
    /// +1 on the driving branch, −1 on the reverse branch (its lines, nodes and Hermite data
    /// are of the solves at −T; see the module doc).
    sign: f64,
    /// The reverse-flow branch (T < 0), where it was asked for.
    reverse: Option<Box<CavityMap>>,
}

/// Per-line boundary search state.
#[derive(Debug, Clone, Copy)]
struct Bracket {
    /// Lower end (not ok) and upper end (ok) [N·m].
    lo: f64,
    hi: f64,
    below: Status,
    never: Option<Status>,
    /// The line is ok down to the floor.
    ok_to_floor: bool,
}

/// Axes of one map.
#[derive(Clone)]
struct Axes {
    u0: f64,
    du: f64,
    theta: Vec<f64>,
    rho: Vec<f64>,
    lw0: f64,
    dlw: f64,
}

impl Axes {
    fn new(r: &MapRequest) -> Axes {
        let (rho_min, rho_max) = ratio_limits(&r.design).unwrap_or((0.4, 2.5));
        let (u0, u1) = (rho_min.ln(), rho_max.ln());
        let du = u1 - u0;
        let lim = r.design.theta_limit();
        let mut theta = Vec::with_capacity(N_RATIO);
        let mut rho = Vec::with_capacity(N_RATIO);
        for i in 0..N_RATIO {
            let (t, rr) = match i {
                0 => (lim, rho_min),
                _ if i == N_RATIO - 1 => (-lim, rho_max),
                _ => {
                    let rr = (u0 + du * stretch(i as f64 / (N_RATIO - 1) as f64)).exp();
                    (theta_for_ideal_ratio(&r.design, rr).0, rr)
                }
            };
            theta.push(t);
            rho.push(rr);
        }
        let (lw0, lw1) = (r.speed_min.ln(), r.speed_max.max(r.speed_min * 1.001).ln());
        Axes {
            u0,
            du,
            theta,
            rho,
            lw0,
            dlw: (lw1 - lw0) / (N_SPEED - 1) as f64,
        }
    }

    fn speed(&self, j: usize) -> f64 {
        (self.lw0 + self.dlw * j as f64).exp()
    }
}

/// Whether the map's lines are solved as warm-started chains ([`Solver::solve_chains`]).
/// On since the traction quadrature's weak band was closed (issue 9): before, a balance
/// there could have several roots within the quadrature's error and a chain landed on
/// another one than the cold search (6 of 2,000 points, ratio up to 5.6e-5 off); now chained
/// and cold solves agree to 1e-10 (tests/suite/solver_equivalence.rs).
const WARM_LINES: bool = true;

/// Solve runs of `chain` jobs (one line each), chained when [`WARM_LINES`] is on.
fn solve_lines(
    solver: &Solver,
    designs: &[Design],
    jobs: &[Job],
    chain: usize,
) -> Result<Vec<CavityResult>, BatchError> {
    if WARM_LINES {
        solver.solve_chains(designs, jobs, chain)
    } else {
        solver.solve(designs, jobs)
    }
}

/// The line index of (ratio node i, speed node j).
fn line_index(i: usize, j: usize) -> usize {
    i * N_SPEED + j
}

impl CavityMap {
    /// Build the maps of `requests`: [`BOUNDARY_ROUNDS`] batch solves locate the boundaries,
    /// then ONE batch solve fills every node of every map. Each call holds the jobs of all the
    /// requests and both their branches (what a GPU needs).
    pub fn build_all(solver: &Solver, requests: &[MapRequest]) -> Result<Vec<CavityMap>, BatchError> {
        let designs: Vec<Design> = requests.iter().map(|r| r.design).collect();
        let axes: Vec<Axes> = requests.iter().map(Axes::new).collect();
        // Every branch to build: (request, sign of the torque).
        let branches: Vec<(usize, f64)> = requests
            .iter()
            .enumerate()
            .flat_map(|(m, r)| std::iter::once((m, 1.0)).chain(r.reverse.then_some((m, -1.0))))
            .collect();
        let n_lines = N_RATIO * N_SPEED;
        let mut solves = vec![0u64; branches.len()];
        let mut evaluations = vec![(0u64, 0u64); branches.len()];
        let point = |(m, sign): (usize, f64), l: usize, t: f64| OperatingPoint {
            theta: axes[m].theta[l / N_SPEED],
            alpha: 0.0,
            beta: 0.0,
            input_speed: axes[m].speed(l % N_SPEED),
            input_torque: sign * t,
        };
        // 1. The boundaries (magnitudes of the torque).
        let mut brackets: Vec<Vec<Bracket>> = branches
            .iter()
            .map(|&(m, _)| {
                let r = &requests[m];
                vec![
                    Bracket {
                        lo: r.torque_max * FLOOR,
                        hi: r.torque_max,
                        below: Status::Ok,
                        never: None,
                        ok_to_floor: false,
                    };
                    n_lines
                ]
            })
            .collect();
        for (round, &k) in BOUNDARY_PROBES.iter().enumerate() {
            let mut jobs = Vec::new();
            let mut probes: Vec<(usize, usize, Vec<f64>)> = Vec::new();
            for (bi, br) in brackets.iter().enumerate() {
                let (m, _) = branches[bi];
                for (l, b) in br.iter().enumerate() {
                    if b.never.is_some() || b.ok_to_floor {
                        continue;
                    }
                    // Round 0 probes both ends too; later rounds probe inside the bracket.
                    let ts: Vec<f64> = if round == 0 {
                        (0..k)
                            .map(|p| b.lo * (b.hi / b.lo).powf(p as f64 / (k - 1) as f64))
                            .collect()
                    } else {
                        (1..=k)
                            .map(|p| b.lo * (b.hi / b.lo).powf(p as f64 / (k + 1) as f64))
                            .collect()
                    };
                    for &t in &ts {
                        jobs.push(Job {
                            design: m as u32,
                            point: point(branches[bi], l, t),
                        });
                    }
                    solves[bi] += ts.len() as u64;
                    probes.push((bi, l, ts));
                }
            }
            if jobs.is_empty() {
                break;
            }
            // Every line of a round has `k` probes, in rising torque: one warm-started chain
            // per line from round 1 on.
            // Round 0's probes span the whole torque range (a factor 1/FLOOR in k steps): too
            // far apart for a chain's extrapolated guess, which took 14.9 evaluations per `ok`
            // probe there against a cold solve's 12; later rounds' probes sit closer.
            let res = if round == 0 {
                solver.solve(&designs, &jobs)?
            } else {
                solve_lines(solver, &designs, &jobs, k)?
            };
            let mut at = 0;
            for (m, l, ts) in probes {
                for r in &res[at..at + ts.len()] {
                    evaluations[m].0 += r.evaluations as u64;
                    evaluations[m].1 += r.coarse_evaluations as u64;
                }
                let st: Vec<Status> = res[at..at + ts.len()].iter().map(|r| r.status).collect();
                at += ts.len();
                narrow(&mut brackets[m][l], &ts, &st, round == 0);
            }
        }
        // 2. The nodes, all maps in one call.
        let mut jobs = Vec::with_capacity(branches.len() * n_lines * N_TORQUE);
        for (bi, br) in brackets.iter().enumerate() {
            let (m, _) = branches[bi];
            for (l, b) in br.iter().enumerate() {
                for t in node_torques(b.hi, requests[m].torque_max) {
                    jobs.push(Job {
                        design: m as u32,
                        point: point(branches[bi], l, t),
                    });
                }
            }
            solves[bi] += (n_lines * N_TORQUE) as u64;
        }
        // Each line's nodes in rising torque: one warm-started chain per line.
        let res = solve_lines(solver, &designs, &jobs, N_TORQUE)?;
        let per = n_lines * N_TORQUE;
        let mut built: Vec<CavityMap> = branches
            .iter()
            .zip(&brackets)
            .enumerate()
            .map(|(bi, (&(m, sign), br))| {
                let rows = &res[bi * per..(bi + 1) * per];
                let mut evals = evaluations[bi];
                for x in rows {
                    evals.0 += x.evaluations as u64;
                    evals.1 += x.coarse_evaluations as u64;
                }
                CavityMap::assemble(&requests[m], axes[m].clone(), br, rows, (solves[bi], evals), sign)
            })
            .collect();
        // A reverse branch follows its driving one: hang it on it (its solves counted there).
        let mut maps: Vec<CavityMap> = Vec::with_capacity(requests.len());
        for (map, &(_, sign)) in built.drain(..).zip(&branches) {
            if sign > 0.0 {
                maps.push(map);
            } else if let Some(fwd) = maps.last_mut() {
                fwd.solves += map.solves;
                fwd.evaluations += map.evaluations;
                fwd.coarse_evaluations += map.coarse_evaluations;
                fwd.reverse = Some(Box::new(map));
            }
        }
        Ok(maps)
    }

    fn assemble(
        r: &MapRequest,
        a: Axes,
        br: &[Bracket],
        res: &[CavityResult],
        (solves, (evaluations, coarse_evaluations)): (u64, (u64, u64)),
        sign: f64,
    ) -> CavityMap {
        let n_lines = N_RATIO * N_SPEED;
        let mut lines = Vec::with_capacity(n_lines);
        let mut nodes = Vec::with_capacity(n_lines * N_TORQUE);
        let mut herm = Vec::with_capacity(n_lines * N_TORQUE);
        let hertz: Vec<Option<(f64, Status)>> = (0..N_RATIO)
            .map(|i| hertz_limit(&r.design, a.theta[i], r.torque_max).map(|(t, st)| (sign * t, st)))
            .collect();
        for (l, b) in br.iter().enumerate() {
            let (i, j) = (l / N_SPEED, l % N_SPEED);
            let row = &res[l * N_TORQUE..(l + 1) * N_TORQUE];
            let ts = node_torques(b.hi, r.torque_max);
            let mut never = b.never;
            if never.is_none() && row.iter().all(|x| !usable(x.status, x.cr, x.efficiency, x.ratio)) {
                never = Some(row[0].status);
            }
            lines.push(Line {
                theta: a.theta[i],
                ratio_ideal: a.rho[i],
                input_speed: a.speed(j),
                boundary_torque: sign * b.hi,
                below: b.below,
                never,
                hertz_limit: hertz[i],
            });
            for (x, &t) in row.iter().zip(&ts) {
                nodes.push(Node {
                    input_torque: sign * t,
                    status: x.status,
                    cr: x.cr,
                    efficiency: x.efficiency,
                    ratio: x.ratio,
                    output_torque: x.output_torque,
                });
            }
            herm.extend(line_hermite(row, sign));
        }
        let ln_lo = lines.iter().map(|l| l.boundary_torque.abs().ln()).collect();
        CavityMap {
            design: r.design,
            u0: a.u0,
            du: a.du,
            rho_min: a.rho[0],
            rho_max: a.rho[N_RATIO - 1],
            theta_lim: r.design.theta_limit(),
            theta: a.theta,
            lw0: a.lw0,
            dlw: a.dlw,
            torque_max: r.torque_max,
            ln_torque_max: r.torque_max.ln(),
            lines,
            ln_lo,
            nodes,
            herm,
            solves,
            evaluations,
            coarse_evaluations,
            sign,
            reverse: None,
        }
    }

    /// Fractional node index on the ratio axis of u = ln ρ_ideal.
    fn ratio_coordinate(&self, u: f64) -> f64 {
        unstretch((u - self.u0) / self.du) * (N_RATIO - 1) as f64
    }

    /// u of ratio node i.
    fn u_node(&self, i: usize) -> f64 {
        self.u0 + self.du * stretch(i as f64 / (N_RATIO - 1) as f64)
    }

    /// The design the map is of.
    pub fn design(&self) -> &Design {
        &self.design
    }

    /// Cavity solves that built the map (boundary search and nodes).
    pub fn solves(&self) -> u64 {
        self.solves
    }

    /// Traction-integral evaluations of [`CavityMap::solves`] (as the backend counts them).
    pub fn evaluations(&self) -> u64 {
        self.evaluations
    }

    /// Evaluations on the coarse rule of [`CavityMap::solves`] (CPU backend).
    pub fn coarse_evaluations(&self) -> u64 {
        self.coarse_evaluations
    }

    /// The largest torque into one cavity the map covers [N·m] (beyond it the efficiency
    /// and slip of T_max are kept).
    pub fn torque_max(&self) -> f64 {
        self.torque_max
    }

    /// The map's lines (ratio-major, then speed).
    pub fn lines(&self) -> &[Line] {
        &self.lines
    }

    /// The nodes of line `l`, lightest load first.
    pub fn line_nodes(&self, l: usize) -> &[Node] {
        &self.nodes[l * N_TORQUE..(l + 1) * N_TORQUE]
    }

    /// Tilt θ [rad] whose ideal ratio is `rho`, clamped to ±θ_lim; returns (θ, clamped). The
    /// same answer as [`theta_for_ideal_ratio`] (to round-off), from the map's θ nodes and
    /// Newton steps on the geometry instead of a bisection.
    pub fn theta_for_ideal_ratio(&self, rho: f64) -> (f64, bool) {
        if rho.is_nan() || rho <= self.rho_min {
            return (self.theta_lim, true);
        }
        if rho >= self.rho_max {
            return (-self.theta_lim, true);
        }
        let u = rho.ln();
        let x = self.ratio_coordinate(u);
        let i = (x.floor() as usize).min(N_RATIO - 2);
        let f = x - i as f64;
        let (t_hi, t_lo) = (self.theta[i], self.theta[i + 1]);
        // θ(u) is nearly linear in a cell: the chord is the start and its slope the Newton
        // derivative, dθ/du.
        let slope = (t_lo - t_hi) / (self.u_node(i + 1) - self.u_node(i));
        let mut th = t_hi + f * (t_lo - t_hi);
        for _ in 0..8 {
            let Some(r) = ideal_ratio(&self.design, th) else {
                break;
            };
            let g = r.ln() - u;
            if g.abs() <= 1e-15 {
                break;
            }
            th = (th - g * slope).clamp(t_lo, t_hi);
        }
        (th, false)
    }

    /// Answer an operating point from the map: status, ratios, cr, efficiency, torques and
    /// the output speed (the fields a launch step reads; the contact details stay zero). A
    /// negative input torque is answered by the reverse branch (`no_load` where the map has
    /// none, as the solver answered before reverse flow).
    pub fn eval(&self, op: &OperatingPoint) -> CavityResult {
        match &self.reverse {
            Some(rev) if op.input_torque < 0.0 => rev.eval_branch(op),
            _ => self.eval_branch(op),
        }
    }

    /// Whether the map has the reverse-flow branch.
    pub fn has_reverse(&self) -> bool {
        self.reverse.is_some()
    }

    /// The reverse-flow branch (its lines and nodes are the solves at T < 0).
    pub fn reverse_branch(&self) -> Option<&CavityMap> {
        self.reverse.as_deref()
    }

    /// [`CavityMap::eval`] on this branch: the torque axis is `sign` × the input torque.
    fn eval_branch(&self, op: &OperatingPoint) -> CavityResult {
        let Some(rho) = ideal_ratio(&self.design, op.theta) else {
            return CavityResult {
                status: Status::InfeasibleGeometry,
                ..Default::default()
            };
        };
        if op.theta.abs() > self.theta_lim * (1.0 + 1e-12) {
            return CavityResult {
                status: Status::InfeasibleGeometry,
                ..Default::default()
            };
        }
        let mut res = CavityResult {
            ratio_ideal: rho,
            ..Default::default()
        };
        let t = self.sign * op.input_torque;
        if t <= 0.0 || op.input_speed <= 0.0 {
            res.status = Status::NoLoad;
            return res;
        }
        // Cell in (u, ln ω).
        let cell = |x: f64, n: usize| -> (usize, f64) {
            let x = x.clamp(0.0, (n - 1) as f64);
            let i = (x.floor() as usize).min(n - 2);
            (i, x - i as f64)
        };
        let (i, fu) = cell(self.ratio_coordinate(rho.ln()), N_RATIO);
        let (j, fw) = cell((op.input_speed.ln() - self.lw0) / self.dlw, N_SPEED);
        let lt = t.ln();
        // The Hertz hard limits first: past them the solver answers the limit whatever the
        // slip solve found (gross slip included; physics::validity::apply). The limit torque
        // is interpolated linearly in ln T over the cell's two tilts (it does not depend on
        // the speed).
        let ln_hertz = |ii: usize| {
            self.lines[line_index(ii, 0)]
                .hertz_limit
                .map_or(self.ln_torque_max + HERTZ_SEARCH_MAX.ln(), |(t, _)| t.abs().ln())
        };
        let ln_h = (1.0 - fu) * ln_hertz(i) + fu * ln_hertz(i + 1);
        if lt >= ln_h {
            let side = if fu < 0.5 { [i, i + 1] } else { [i + 1, i] };
            res.status = side
                .iter()
                .find_map(|&ii| self.lines[line_index(ii, 0)].hertz_limit.map(|(_, st)| st))
                .unwrap_or(Status::HertzPressure);
            return res;
        }
        // The boundary and the status below it: bilinear in ln T_lo over the cell's corners.
        let corners = [
            (line_index(i, j), (1.0 - fu) * (1.0 - fw)),
            (line_index(i, j + 1), (1.0 - fu) * fw),
            (line_index(i + 1, j), fu * (1.0 - fw)),
            (line_index(i + 1, j + 1), fu * fw),
        ];
        let mut ln_lo = 0.0;
        let mut heaviest = corners[0];
        for &(l, w) in &corners {
            if w <= 0.0 {
                continue;
            }
            if let Some(s) = self.lines[l].never {
                res.status = s;
                return res;
            }
            ln_lo += w * self.ln_lo[l];
            if w > heaviest.1 {
                heaviest = (l, w);
            }
        }
        if lt < ln_lo - 1e-12 && self.lines[heaviest.0].below != Status::Ok {
            res.status = self.lines[heaviest.0].below;
            return res;
        }
        // Every line at the query torque on its own axis, then cubic in u (Catmull-Rom over
        // four ratio nodes; linear in the first and last cell and wherever an outer line is
        // below its boundary) and linear in ln ω.
        let first = if i == 0 { 1 } else { 0 };
        let last = if i + 2 >= N_RATIO { 3 } else { 4 };
        let mut vals = [[(0.0, 0.0); 2]; 4];
        let mut cubic = true;
        for (a, row) in vals.iter_mut().enumerate().take(last).skip(first) {
            let ii = i + a - 1;
            let inner = a == 1 || a == 2;
            for (b, v) in row.iter_mut().enumerate() {
                let l = line_index(ii, j + b);
                match self.line_at(l, lt) {
                    LineValue::At(cr, eta) => *v = (cr, eta),
                    LineValue::Clamped(cr, eta) => {
                        *v = (cr, eta);
                        if !inner {
                            cubic = false;
                        }
                    }
                    LineValue::NotOk(st) => {
                        if inner && ((b == 0 && fw < 1.0) || (b == 1 && fw > 0.0)) {
                            res.status = st;
                            return res;
                        }
                        cubic = false;
                    }
                }
            }
        }
        let blend_w = |a: usize| -> (f64, f64) {
            let [(c0, q0), (c1, q1)] = vals[a];
            (c0 + fw * (c1 - c0), q0 + fw * (q1 - q0))
        };
        let (p1, p2) = (blend_w(1), blend_w(2));
        let (cr, q) = if cubic && N_RATIO >= 3 {
            // At the ends of the axis the outer value is the quadratic extrapolation of the
            // three nearest nodes.
            let p0 = if first == 1 {
                let p3 = blend_w(3);
                (3.0 * (p1.0 - p2.0) + p3.0, 3.0 * (p1.1 - p2.1) + p3.1)
            } else {
                blend_w(0)
            };
            let p3 = if last == 3 {
                let p0 = blend_w(0);
                (3.0 * (p2.0 - p1.0) + p0.0, 3.0 * (p2.1 - p1.1) + p0.1)
            } else {
                blend_w(3)
            };
            (
                catmull_rom(p0.0, p1.0, p2.0, p3.0, fu),
                catmull_rom(p0.1, p1.1, p2.1, p3.1, fu),
            )
        } else {
            (p1.0 + fu * (p2.0 - p1.0), p1.1 + fu * (p2.1 - p1.1))
        };
        let cr = cr.min(1.0);
        let ratio = (1.0 - cr) * rho;
        res.status = Status::Ok;
        res.cr = cr;
        res.ratio = ratio;
        // q is power out over the input speed along the flow: T_in η forward, |T_in| / η
        // reversed.
        let sign = self.sign;
        res.input_torque = sign * t;
        res.efficiency = if sign > 0.0 { q / t } else { t / q };
        res.output_torque = sign * q / ratio;
        res.output_speed = ratio * op.input_speed;
        res.input_power = sign * t * op.input_speed;
        res.output_power = sign * q * op.input_speed;
        res
    }
}

/// A line's value at a torque.
enum LineValue {
    /// (cr, q = T η) between the line's boundary and T_max.
    At(f64, f64),
    /// Below the boundary or above T_max: the end node's cr and efficiency.
    Clamped(f64, f64),
    /// The line, or the node next to the torque, is not ok.
    NotOk(Status),
}

impl CavityMap {
    /// Line `l` at ln T = `lt`: cubic Hermite in ln T of ln cr and ln q.
    fn line_at(&self, l: usize, lt: f64) -> LineValue {
        if let Some(s) = self.lines[l].never {
            return LineValue::NotOk(s);
        }
        let span = self.ln_torque_max - self.ln_lo[l];
        let last = (N_TORQUE - 1) as f64;
        let x_raw = if span > 0.0 {
            (lt - self.ln_lo[l]) / span * last
        } else {
            0.0
        };
        let x = x_raw.clamp(0.0, last);
        let k = (x.floor() as usize).min(N_TORQUE - 2);
        let base = l * N_TORQUE + k;
        // The status of the nearer node (a film or slip limit between two nodes is placed
        // half-way); the numbers interpolate through both (an unusable node holds its
        // neighbours' values).
        let nd = &self.nodes[if x - (k as f64) < 0.5 { base } else { base + 1 }];
        if !usable(nd.status, nd.cr, nd.efficiency, nd.ratio) {
            return LineValue::NotOk(nd.status);
        }
        let (h00, h10, h01, h11) = hermite_basis(x - k as f64);
        let (a, b) = (&self.herm[base], &self.herm[base + 1]);
        let lcr = h00 * a.lcr + h10 * a.dlcr + h01 * b.lcr + h11 * b.dlcr;
        let lq = h00 * a.lq + h10 * a.dlq + h01 * b.lq + h11 * b.dlq;
        // Outside the axis the end node's efficiency is kept: q scales with the torque.
        let lq = lq + (x_raw - x) * span / last;
        if x_raw == x {
            LineValue::At(from_slip(lcr), lq.exp())
        } else {
            LineValue::Clamped(from_slip(lcr), lq.exp())
        }
    }
}

/// Catmull-Rom cubic through four equally spaced values at f = 0 (p1) .. 1 (p2).
fn catmull_rom(p0: f64, p1: f64, p2: f64, p3: f64, f: f64) -> f64 {
    let (m1, m2) = (0.5 * (p2 - p0), 0.5 * (p3 - p1));
    let (h00, h10, h01, h11) = hermite_basis(f);
    h00 * p1 + h10 * m1 + h01 * p2 + h11 * m2
}

/// The node torques of a line with boundary `lo`.
fn node_torques(lo: f64, hi: f64) -> Vec<f64> {
    let r = (hi / lo).max(1.0);
    (0..N_TORQUE)
        .map(|k| {
            if k == 0 {
                lo
            } else {
                lo * r.powf(k as f64 / (N_TORQUE - 1) as f64)
            }
        })
        .collect()
}

/// A status past one of the model's validity limits (docs/validity.md) that can lie above the
/// light-load boundary: the Hertz limits grow with the cam load, a ratio above the kinematic
/// one comes with heavy loads in overdrive, a film too thin with low speeds. Such nodes keep
/// their status (the map answers it, as the exact model does) but do not move the boundary.
fn heavy_side(s: Status) -> bool {
    matches!(
        s,
        Status::HertzGeometry | Status::HertzPressure | Status::FilmThickness | Status::ReverseSlip
    )
}

/// Narrow a line's boundary bracket from the statuses `st` at probe torques `ts`
/// (increasing). The boundary is the lightest probe above which every probe is `ok` (or
/// past a heavy-load validity limit, [`heavy_side`]); a line with no `ok` probe at all is
/// `never`.
fn narrow(b: &mut Bracket, ts: &[f64], st: &[Status], first: bool) {
    let n = ts.len();
    let mut first_ok = n;
    while first_ok > 0 && (st[first_ok - 1] == Status::Ok || heavy_side(st[first_ok - 1])) {
        first_ok -= 1;
    }
    // The boundary node itself is `ok`: a limit probe just above the light-load side (a film
    // too thin on an output disk that barely turns at massive slip) stays below it.
    while first_ok < n && st[first_ok] != Status::Ok {
        first_ok += 1;
    }
    if first && first_ok == n {
        // No `ok` run up to T_max: the contacts may still carry a band of loads below a
        // heavy-load gross slip (near the reduction limit of a large cavity, light loads slip
        // for want of clamping and heavy ones for want of traction). The boundary is then
        // the foot of the highest `ok` run; the nodes above the band answer their own
        // status (`line_at`: the nearer node's).
        if let Some(top) = st.iter().rposition(|&s| s == Status::Ok) {
            first_ok = top;
            while first_ok > 0 && (st[first_ok - 1] == Status::Ok || heavy_side(st[first_ok - 1])) {
                first_ok -= 1;
            }
            while st[first_ok] != Status::Ok {
                first_ok += 1;
            }
        }
    }
    if first && first_ok == n {
        // Not ok even at T_max: the line's status is its light-load one (gross_slip at a
        // tilt whose contacts cannot carry the cam's load without sliding), the heaviest
        // probe's that is not a Hertz limit. The Hertz limits come from the tilt alone
        // ([`Line::hertz_limit`]): [`CavityMap::eval`] answers them from their torque on
        // and this status below it, as the solver does.
        b.never = Some(
            st.iter()
                .rev()
                .copied()
                .find(|&s| !is_hertz(s))
                .unwrap_or(st[n - 1]),
        );
        return;
    }
    if first {
        if first_ok == 0 {
            b.ok_to_floor = true;
            b.hi = ts[0];
            return;
        }
        b.lo = ts[first_ok - 1];
        b.hi = ts[first_ok];
        b.below = st[first_ok - 1];
        return;
    }
    // Inside (lo, hi): lo is not ok, hi is.
    if first_ok < n {
        b.hi = ts[first_ok];
    }
    if first_ok > 0 {
        b.lo = ts[first_ok - 1];
        b.below = st[first_ok - 1];
    }
}

/// Cubic Hermite basis on [0, 1].
fn hermite_basis(h: f64) -> (f64, f64, f64, f64) {
    let h2 = h * h;
    let h3 = h2 * h;
    (
        2.0 * h3 - 3.0 * h2 + 1.0,
        h3 - 2.0 * h2 + h,
        -2.0 * h3 + 3.0 * h2,
        h3 - h2,
    )
}

/// Fritsch-Carlson slopes of `y` on a unit-spaced grid: monotone data give a monotone
/// interpolant.
fn pchip_slopes(y: &[f64]) -> Vec<f64> {
    let n = y.len();
    let delta: Vec<f64> = y.windows(2).map(|w| w[1] - w[0]).collect();
    let mut d = vec![0.0; n];
    for k in 1..n - 1 {
        let (a, b) = (delta[k - 1], delta[k]);
        d[k] = if a * b <= 0.0 {
            0.0
        } else {
            // Harmonic mean (equal spacing).
            2.0 * a * b / (a + b)
        };
    }
    // Ends: one-sided three-point, limited to keep the shape.
    let end = |d0: f64, d1: f64| -> f64 {
        let s = (3.0 * d0 - d1) / 2.0;
        if s * d0 <= 0.0 {
            0.0
        } else if d0 * d1 <= 0.0 && s.abs() > 3.0 * d0.abs() {
            3.0 * d0
        } else {
            s
        }
    };
    if n >= 3 {
        d[0] = end(delta[0], delta[1]);
        d[n - 1] = end(delta[n - 2], delta[n - 3]);
    } else {
        d[0] = delta[0];
        d[n - 1] = delta[0];
    }
    d
}

/// Slip scale of the cr transform [-]: logarithmic above it, linear through zero below.
const CR_SCALE: f64 = 1e-3;

/// The interpolated form of cr, asinh(cr / [`CR_SCALE`]): ln-like where cr falls as a power
/// of the load (light loads), linear where cr passes near zero (heavy loads in overdrive on
/// some geometries).
fn to_slip(cr: f64) -> f64 {
    (cr / CR_SCALE).asinh()
}

fn from_slip(s: f64) -> f64 {
    CR_SCALE * s.sinh()
}

/// Slopes of `y` on a unit-spaced grid from centred differences (one-sided second order at
/// the ends): the cubic Hermite interpolant is third-order accurate, not shape-preserving.
fn centred_slopes(y: &[f64]) -> Vec<f64> {
    let n = y.len();
    if n < 3 {
        let d = y[n - 1] - y[0];
        return vec![d / (n - 1).max(1) as f64; n];
    }
    (0..n)
        .map(|k| match k {
            0 => (-3.0 * y[0] + 4.0 * y[1] - y[2]) / 2.0,
            _ if k == n - 1 => (3.0 * y[n - 1] - 4.0 * y[n - 2] + y[n - 3]) / 2.0,
            _ => (y[k + 1] - y[k - 1]) / 2.0,
        })
        .collect()
}

/// The Hermite data of one line (`sign` −1: the reverse branch, q = |T_in| / η). Nodes that
/// are not usable (rare: above the boundary; past a Hertz limit the solved numbers are used)
/// take the values of their neighbours for the slopes; [`CavityMap::eval`] reports their
/// status.
fn line_hermite(row: &[CavityResult], sign: f64) -> Vec<Hermite> {
    let n = row.len();
    let good = |r: &CavityResult| usable(r.status, r.cr, r.efficiency, r.ratio);
    let ok: Vec<usize> = (0..n).filter(|&k| good(&row[k])).collect();
    let value = |f: &dyn Fn(&CavityResult) -> f64| -> Vec<f64> {
        (0..n)
            .map(|k| {
                if good(&row[k]) {
                    return f(&row[k]);
                }
                // Linear between the nearest ok neighbours (or the nearest one).
                let lo = ok.iter().rev().find(|&&m| m < k);
                let hi = ok.iter().find(|&&m| m > k);
                match (lo, hi) {
                    (Some(&a), Some(&b)) => {
                        let w = (k - a) as f64 / (b - a) as f64;
                        (1.0 - w) * f(&row[a]) + w * f(&row[b])
                    }
                    (Some(&a), None) => f(&row[a]),
                    (None, Some(&b)) => f(&row[b]),
                    (None, None) => 0.0,
                }
            })
            .collect()
    };
    let lcr = value(&|r| to_slip(r.cr));
    let lq = value(&|r| {
        let q = if sign > 0.0 {
            r.input_torque * r.efficiency
        } else {
            -r.input_torque / r.efficiency
        };
        q.max(1e-300).ln()
    });
    let (dlcr, dlq) = (centred_slopes(&lcr), pchip_slopes(&lq));
    (0..n)
        .map(|k| Hermite {
            lcr: lcr[k],
            dlcr: dlcr[k],
            lq: lq[k],
            dlq: dlq[k],
        })
        .collect()
}

/// Rows of a map table: one node each ([`map_node_columns`]).
pub struct MapNodes;

/// What one node row is read from: the node, its line and its indices.
pub struct NodeRow<'a> {
    pub ratio_node: u32,
    pub speed_node: u32,
    pub load_node: u32,
    pub line: &'a Line,
    pub node: &'a Node,
}

impl Rows for MapNodes {
    type Row<'r> = NodeRow<'r>;
}

/// This table's columns (`NodeColumn::num` for the f64 ones, most are).
type NodeColumn = Column<MapNodes>;

/// The columns of one map node, each with the accessor that reads it (nested after key
/// columns in the sweep's `vehicle_maps`).
pub fn map_node_columns() -> Vec<Column<MapNodes>> {
    vec![
        Column::u32(
            "ratio_node",
            "-",
            "index on the ratio axis (0: +theta_lim)",
            |r: &NodeRow| r.ratio_node,
        ),
        Column::u32(
            "speed_node",
            "-",
            "index on the input-speed axis",
            |r: &NodeRow| r.speed_node,
        ),
        Column::u32(
            "load_node",
            "-",
            "index on the line's input-torque (load) axis (0: the boundary)",
            |r: &NodeRow| r.load_node,
        ),
        NodeColumn::num("theta", "rad", "roller tilt", |r| r.line.theta),
        NodeColumn::num("theta_deg", "deg", "roller tilt", |r| r.line.theta.to_degrees()),
        NodeColumn::num("ratio_ideal", "-", "ideal ratio Y_E/Y_S (Eq. 1)", |r| {
            r.line.ratio_ideal
        }),
        NodeColumn::num("input_speed", "rad/s", "input disk speed", |r| r.line.input_speed),
        NodeColumn::num(
            "input_torque",
            "N·m",
            "torque into ONE cavity (negative: the reverse-flow branch)",
            |r| r.node.input_torque,
        ),
        NodeColumn::num(
            "boundary_torque",
            "N·m",
            "lightest load the line carries (its first node)",
            |r| r.line.boundary_torque,
        ),
        Column::opt_f64(
            "hertz_limit_torque",
            "N·m",
            "lightest torque into one cavity past a Hertz hard limit at this tilt (null: none)",
            |r: &NodeRow| r.line.hertz_limit.map(|(t, _)| t),
        ),
        Column::str(
            "below_status",
            "",
            "status below the boundary: gross_slip, no_load (ok: ok down to the floor)",
            |r: &NodeRow| r.line.never.unwrap_or(r.line.below).as_str().into(),
        ),
        Column::str("status", "", "solve status of the node", |r: &NodeRow| {
            r.node.status.as_str().into()
        }),
        NodeColumn::num("cr", "-", "global slip coefficient", |r| r.node.cr),
        NodeColumn::num("efficiency", "-", "T_out omega_out / (T_in omega_in)", |r| {
            r.node.efficiency
        }),
        NodeColumn::num("ratio", "-", "omega_out / omega_in (with slip)", |r| r.node.ratio),
        NodeColumn::num(
            "output_torque",
            "N·m",
            "torque of the output disk of ONE cavity",
            |r| r.node.output_torque,
        ),
    ]
}

/// The map table of `tcvt accel` (`cavity_map.parquet`; built once per process).
pub fn cavity_map_columns() -> &'static Table<MapNodes> {
    static TABLE: OnceLock<Table<MapNodes>> = OnceLock::new();
    TABLE.get_or_init(|| Table::new(map_node_columns()))
}

impl CavityMap {
    /// Every node of the map as a row, line by line (ratio node, then speed node), each line
    /// from its boundary up; the reverse branch's after the driving one's (their torques
    /// negative).
    pub fn node_rows(&self) -> impl Iterator<Item = NodeRow<'_>> + '_ {
        self.branch_rows()
            .chain(self.reverse.iter().flat_map(|r| r.branch_rows()))
    }

    fn branch_rows(&self) -> impl Iterator<Item = NodeRow<'_>> + '_ {
        self.lines().iter().enumerate().flat_map(move |(l, line)| {
            self.line_nodes(l)
                .iter()
                .enumerate()
                .map(move |(k, node)| NodeRow {
                    ratio_node: (l / N_SPEED) as u32,
                    speed_node: (l % N_SPEED) as u32,
                    load_node: k as u32,
                    line,
                    node,
                })
        })
    }
}

/// Write a map as its own Parquet file (zstd, units metadata, atomic rename).
pub fn write_map(path: &Path, map: &CavityMap, meta: &[(String, String)]) -> Result<u64, OutputError> {
    let mut w = TableWriter::create(path, cavity_map_columns(), meta)?;
    for r in map.node_rows() {
        w.push(&r);
    }
    w.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::OnceLock;

    /// The map of the paper's design and default vehicle with the motor on the CVT input,
    /// both branches (a p2 vehicle on a braking trace), built once.
    fn map() -> &'static CavityMap {
        static CELL: OnceLock<CavityMap> = OnceLock::new();
        CELL.get_or_init(|| {
            let mut req = MapRequest::for_case(&LaunchCase::paper(Placement::P2CvtInput));
            assert!(!req.reverse, "the paper's launch never brakes");
            req.reverse = true;
            CavityMap::build_all(&Solver::cpu(), &[req]).unwrap().remove(0)
        })
    }

    /// The reverse branch at its own nodes returns what the solver found there, with the
    /// signs of reverse flow; between them it follows the solver within the map's error.
    #[test]
    fn reverse_branch_reproduces_the_solver() {
        let m = map();
        let rev = m.reverse_branch().expect("asked for");
        assert!(m.solves() > rev.solves());
        for line in rev.lines() {
            assert!(line.boundary_torque < 0.0 || line.never.is_some());
        }
        let mut checked = 0;
        for (l, n, r) in at_ok_nodes(m, rev, 5) {
            assert_eq!(r.status, Status::Ok);
            assert!(n.input_torque < 0.0 && r.output_torque < 0.0 && r.input_power < 0.0);
            assert!(
                r.efficiency > 0.0 && r.efficiency < 1.0,
                "line {l}: η {}",
                r.efficiency
            );
            assert!(r.cr < 0.0 && r.ratio > r.ratio_ideal, "line {l}: cr {}", r.cr);
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1e-3);
            assert!(close(r.cr, n.cr), "line {l}: cr {} vs {}", r.cr, n.cr);
            assert!(close(r.efficiency, n.efficiency), "line {l}");
            assert!(close(r.ratio, n.ratio), "line {l}");
            assert!(close(r.output_torque, n.output_torque), "line {l}");
            checked += 1;
        }
        assert!(checked > 50, "{checked} reverse nodes checked");
        // Between the nodes (mid-cell in tilt, speed and load) against exact solves.
        let d = *m.design();
        let lim = d.theta_limit();
        let mut ops = Vec::new();
        for k in 0..40 {
            let f = (k as f64 + 0.5) / 40.0;
            ops.push(OperatingPoint {
                theta: lim * (1.0 - 2.0 * ((f * 7.3) % 1.0)),
                input_speed: 70.0 + 400.0 * ((f * 3.7) % 1.0),
                input_torque: -m.torque_max() * (0.05 + 0.6 * f),
                ..Default::default()
            });
        }
        let jobs: Vec<Job> = ops.iter().map(|&point| Job { design: 0, point }).collect();
        let exact = Solver::cpu().solve(&[d], &jobs).unwrap();
        let mut both_ok = 0;
        for (op, x) in ops.iter().zip(&exact) {
            let r = m.eval(op);
            if x.status != Status::Ok || r.status != Status::Ok {
                continue;
            }
            both_ok += 1;
            // The forward branch's error bands (docs/model.md, Cavity map): below 3 % slip
            // tight; above it (heavy reverse loads next to the reduction limit, cr −6 to −8 %
            // there) the slip changes steeply and the map is looser.
            let (eta_tol, cr_tol, t_tol) = if x.cr.abs() < 0.03 {
                (3e-4, 3e-2, 1e-3)
            } else {
                (5e-3, 0.15, 1.5e-2)
            };
            assert!(
                (r.efficiency - x.efficiency).abs() < eta_tol,
                "{op:?}: η {} vs {}",
                r.efficiency,
                x.efficiency
            );
            assert!(
                (r.cr - x.cr).abs() <= cr_tol * x.cr.abs() + 1e-5,
                "{op:?}: cr {} vs {}",
                r.cr,
                x.cr
            );
            assert!((r.output_torque / x.output_torque - 1.0).abs() < t_tol, "{op:?}");
        }
        assert!(both_ok >= 30, "{both_ok} of 40 mid-cell points ok on both");
    }

    #[test]
    fn pchip_keeps_monotone_data_monotone() {
        let y = [0.0, 0.1, 0.1, 0.5, 3.0, 3.1, 10.0];
        let d = pchip_slopes(&y);
        for k in 0..y.len() - 1 {
            let mut last = y[k];
            for m in 1..=50 {
                let (h00, h10, h01, h11) = hermite_basis(m as f64 / 50.0);
                let v = h00 * y[k] + h10 * d[k] + h01 * y[k + 1] + h11 * d[k + 1];
                assert!(v >= last - 1e-12, "cell {k}: {v} after {last}");
                last = v;
            }
            assert!((last - y[k + 1]).abs() < 1e-12);
        }
    }

    #[test]
    fn tilt_inversion_matches_the_geometry() {
        let m = map();
        let d = Design::default();
        for rho in [0.44, 0.6, 0.9999, 1.0, 1.3, 2.0, 2.3] {
            let (a, ca) = m.theta_for_ideal_ratio(rho);
            let (b, cb) = theta_for_ideal_ratio(&d, rho);
            assert_eq!(ca, cb);
            assert!((a - b).abs() < 1e-12, "rho {rho}: {a} vs {b}");
            assert!((ideal_ratio(&d, a).unwrap() / rho - 1.0).abs() < 1e-14);
        }
        assert_eq!(m.theta_for_ideal_ratio(0.1), theta_for_ideal_ratio(&d, 0.1));
        assert_eq!(m.theta_for_ideal_ratio(9.0), theta_for_ideal_ratio(&d, 9.0));
    }

    /// `m.eval` at the `ok` nodes of every `step`-th line of `branch` (`m` or its reverse
    /// branch): (line, node, answer).
    fn at_ok_nodes<'a>(
        m: &CavityMap,
        branch: &'a CavityMap,
        step: usize,
    ) -> Vec<(usize, &'a Node, CavityResult)> {
        let mut out = Vec::new();
        for (l, line) in branch.lines().iter().enumerate().step_by(step) {
            for n in branch.line_nodes(l).iter().filter(|n| n.status == Status::Ok) {
                let r = m.eval(&OperatingPoint {
                    theta: line.theta,
                    input_speed: line.input_speed,
                    input_torque: n.input_torque,
                    ..Default::default()
                });
                out.push((l, n, r));
            }
        }
        out
    }

    /// At its nodes the map returns what the solver found there.
    #[test]
    fn eval_reproduces_the_nodes() {
        let m = map();
        for (l, n, r) in at_ok_nodes(m, m, 7) {
            assert_eq!(r.status, Status::Ok);
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1e-3);
            assert!(close(r.cr, n.cr), "line {l}: cr {} vs {}", r.cr, n.cr);
            assert!(close(r.efficiency, n.efficiency), "line {l}");
            assert!(close(r.ratio, n.ratio), "line {l}");
            assert!(close(r.output_torque, n.output_torque), "line {l}");
        }
    }

    /// Below its boundary the map answers the solver's status there; the output torque grows
    /// with the input torque everywhere in between nodes (the inversion is well posed).
    #[test]
    fn boundary_and_monotone_torque() {
        let m = map();
        let lim = Design::default().theta_limit();
        for theta in [lim, 0.3 * lim, -0.7 * lim] {
            for w in [70.0, 200.0, 450.0] {
                let op = |t: f64| OperatingPoint {
                    theta,
                    input_speed: w,
                    input_torque: t,
                    ..Default::default()
                };
                let mut last = 0.0;
                let mut seen_ok = false;
                let mut past_hertz = false;
                for k in 0..400 {
                    let t = 0.05 * (m.torque_max() / 0.05).powf(k as f64 / 399.0);
                    let r = m.eval(&op(t));
                    // Past a Hertz limit (heavy loads at the tilt limits): the limit's
                    // status, from the line's limit torque on, up to T_max.
                    let hertz = hertz_limit(m.design(), theta, m.torque_max());
                    if r.status != Status::Ok && seen_ok {
                        let (t_h, st) = hertz.unwrap_or_else(|| {
                            panic!("θ {theta} ω {w}: {} at {t} N·m above the boundary", r.status)
                        });
                        assert_eq!(r.status, st, "θ {theta} ω {w} at {t} N·m");
                        assert!(
                            t >= t_h * (1.0 - 1e-9),
                            "θ {theta} ω {w}: {st} at {t} < {t_h} N·m"
                        );
                        past_hertz = true;
                        continue;
                    }
                    // Below the boundary: gross slip or no load; at the boundary the slip is
                    // massive and the output disk barely turns, so its film may be below the
                    // model's minimum (film_thickness, docs/validity.md).
                    if r.status != Status::Ok {
                        assert!(
                            matches!(
                                r.status,
                                Status::GrossSlip | Status::NoLoad | Status::FilmThickness
                            ),
                            "θ {theta} ω {w}: {} at {t} N·m below the boundary",
                            r.status
                        );
                        continue;
                    }
                    assert!(
                        !past_hertz,
                        "θ {theta} ω {w}: ok again at {t} N·m past the Hertz limit"
                    );
                    seen_ok = true;
                    let q = r.output_torque * r.ratio;
                    assert!(q >= last, "θ {theta} ω {w}: T_out·ratio falls at {t} N·m");
                    last = q;
                }
                assert!(seen_ok);
            }
        }
    }
}
