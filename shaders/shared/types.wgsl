// Shared structs and constants of every tcvt kernel (f32 mirror of the CPU f64 path).
// The Rust side mirrors each struct in src/gpu/layout.rs (#[repr(C)] bytemuck Pod); the
// test tests/shaders_naga.rs checks sizes and field offsets against naga's layout.

const PI: f32 = 3.14159265358979;

// Status codes, identical to physics::Status.
const STATUS_OK: u32 = 0u;
const STATUS_INFEASIBLE_GEOMETRY: u32 = 1u;
const STATUS_GROSS_SLIP: u32 = 2u;
const STATUS_NO_LOAD: u32 = 3u;
const STATUS_NOT_CONVERGED: u32 = 4u;
// Hard validity limits (physics::validity, shared/validity.wgsl).
const STATUS_HERTZ_GEOMETRY: u32 = 5u;
const STATUS_HERTZ_PRESSURE: u32 = 6u;
const STATUS_FILM_THICKNESS: u32 = 7u;
const STATUS_REVERSE_SLIP: u32 = 8u;

// One design, flattened to f32. Derived constants (h, r_R, E', logs of the Roelands
// viscosities) are computed once on the CPU in f64 (src/gpu/layout.rs, DesignGpu::from_design).
struct DesignGpu {
    cavity_radius: f32,
    torus_radius: f32,
    h: f32,
    r_r: f32,
    roller_profile_radius: f32,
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
    max_hertz_pressure: f32,
    fatigue_hertz_pressure: f32,
    composite_roughness: f32,
    min_film_thickness: f32,
    _pad0: f32,
    _pad1: f32,
}

// One cavity operating point (design index into the chunk's design table).
struct JobGpu {
    design: u32,
    theta: f32,
    alpha: f32,
    beta: f32,
    input_speed: f32,
    input_torque: f32,
    // The balances' starting slips (input, output contact) from a coarse pass, 0 for none
    // (GpuSolver::solve's coarse first phase; the cavity kernel reads them).
    guess_in: f32,
    guess_out: f32,
}

// Per-dispatch parameters.
struct Params {
    count: u32,
    n_angle: u32,
    n_radial: u32,
    max_iter: u32,
    ftol_rel: f32,
    xtol_rel: f32,
    n_half: u32,
    // The balances' root search: SEARCH_BRACKETED or SEARCH_GUIDED (shared/cavity.wgsl).
    search: u32,
    n_quarter: u32,
    n_band: u32,
    // 1: the pole rules' rays refined at elongated contacts (Rule::finer; the node buffer
    // then carries the 2x and 4x angular sets), 0: not.
    refine: u32,
    _pad1: u32,
}
