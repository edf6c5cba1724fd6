// Cavity geometry (Eqs. 2-13 with the corrected root sqrt(R²G − h²)), mirror of
// physics::geometry::cavity_geometry. Contact frames: x = ±Z (rolling), z = −d/R, y = z × x.

struct ContactGeo {
    height: f32,
    px: f32,
    zx: f32,
    phi: f32,
    rx: f32,
    ry: f32,
    sin_delta: f32,
    _pad0: f32,
}

struct GeometryOut {
    status: u32,
    ratio_ideal: f32,
    g: f32,
    _pad0: f32,
    input: ContactGeo,
    output: ContactGeo,
}

// n = R_Y(α)·R_Z(θ)·R_X(β) ŷ (Eq. 10).
fn roller_axis(theta: f32, alpha: f32, beta: f32) -> vec3<f32> {
    let sa = sin(alpha);
    let ca = cos(alpha);
    let st = sin(theta);
    let ct = cos(theta);
    let sb = sin(beta);
    let cb = cos(beta);
    return vec3<f32>(-ca * st * cb + sa * sb, ct * cb, sa * st * cb + ca * sb);
}

// One contact; sigma = +1 input, −1 output. Returns ok = false through `status`.
fn contact_geometry(d: DesignGpu, n: vec3<f32>, g: f32, root: f32, sigma: f32, status: ptr<function, u32>) -> ContactGeo {
    var c: ContactGeo;
    let r = d.cavity_radius;
    let y0 = d.torus_radius;
    let h = d.h;
    let dx = (-h * n.x - sigma * root * n.y) / g;
    let dy = (-h * n.y + sigma * root * n.x) / g;
    let px = dx;
    let py = y0 + dy;
    var on_disk = px < 0.0;
    if (sigma < 0.0) {
        on_disk = px > 0.0;
    }
    if (!on_disk || py <= 0.0) {
        *status = STATUS_INFEASIBLE_GEOMETRY;
        return c;
    }
    let zx = -dx / r;
    let zy = -dy / r;
    let xz = sigma; // x = (0, 0, ±1)
    // y = z × x
    let yx = zy * xz;
    let yy = -zx * xz;
    // roller_dir = n × d / r_R with d = (dx, dy, 0)
    let rdx = -n.z * dy / d.r_r;
    let rdy = n.z * dx / d.r_r;
    let rdz = (n.x * dy - n.y * dx) / d.r_r;
    let phi = atan2(rdx * yx + rdy * yy, rdz * xz);
    let sp = sin(phi);
    let cp = cos(phi);
    let c2 = cp * cp;
    let s2 = sp * sp;
    let ra = d.roller_profile_radius;
    let r_rox = c2 * d.rolling_roller_radius + s2 * ra;
    let r_roy = s2 * d.rolling_roller_radius + c2 * ra;
    // (Y0 − Y)/(R Y) with Y0 − Y = −dy exactly (no cancellation).
    let inv_rx = -dy / (r * py) + 1.0 / r_rox;
    if (inv_rx <= 0.0) {
        *status = STATUS_INFEASIBLE_GEOMETRY;
        return c;
    }
    let inv_ry = -1.0 / r + 1.0 / r_roy;
    if (inv_ry <= 0.0) {
        *status = STATUS_INFEASIBLE_GEOMETRY;
        return c;
    }
    c.height = py;
    c.px = px;
    c.zx = zx;
    c.phi = phi;
    c.rx = 1.0 / inv_rx;
    c.ry = 1.0 / inv_ry;
    c.sin_delta = abs(px) / r;
    return c;
}

fn cavity_geometry(d: DesignGpu, theta: f32, alpha: f32, beta: f32) -> GeometryOut {
    var out: GeometryOut;
    out.status = STATUS_OK;
    if (abs(theta) > d.theta_limit) {
        out.status = STATUS_INFEASIBLE_GEOMETRY;
        return out;
    }
    let r = d.cavity_radius;
    if (d.roller_profile_radius >= r) {
        out.status = STATUS_INFEASIBLE_GEOMETRY;
        return out;
    }
    let n = roller_axis(theta, alpha, beta);
    let g = n.x * n.x + n.y * n.y;
    let disc = r * r * g - d.h * d.h;
    if (disc < 0.0 || g <= 0.0) {
        out.status = STATUS_INFEASIBLE_GEOMETRY;
        return out;
    }
    let root = sqrt(disc);
    var st = STATUS_OK;
    out.input = contact_geometry(d, n, g, root, 1.0, &st);
    if (st == STATUS_OK) {
        out.output = contact_geometry(d, n, g, root, -1.0, &st);
    }
    out.status = st;
    out.g = g;
    if (st == STATUS_OK) {
        out.ratio_ideal = out.input.height / out.output.height;
    }
    return out;
}
