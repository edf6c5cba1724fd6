// Exact Hertz contact in f32, mirror of physics::contact: AGM elliptic integrals and a
// few Newton steps (analytic derivative) from the Hamrock-Dowson guess.

struct HertzOut {
    a: f32,
    b: f32,
    p0: f32,
    k: f32,
}

// K(m), and S = (K − E)/K = Σ-form of the AGM, so that K − E = K·S carries no cancellation.
// Returns vec2(K, S).
fn elliptic_ks(m: f32) -> vec2<f32> {
    var a = 1.0;
    var b = sqrt(max(1.0 - m, 0.0));
    var weight = 1.0;
    var sum = 0.5 * m;
    for (var i = 0; i < 8; i++) {
        let an = 0.5 * (a + b);
        let c = 0.5 * (a - b);
        b = sqrt(a * b);
        a = an;
        sum += weight * c * c;
        weight *= 2.0;
        if (c * c < 1e-16) {
            break;
        }
    }
    return vec2<f32>(PI / (2.0 * a), sum);
}

// Residual k²E − K − α_r (K − E) and its derivative d/dk.
fn ellipticity_residual(k: f32, alpha_r: f32) -> vec2<f32> {
    let m = 1.0 - 1.0 / (k * k);
    let ks = elliptic_ks(m);
    let kk = ks.x;
    let k_minus_e = kk * ks.y;
    let ee = kk - k_minus_e;
    // k²E − K = K (k² (1 − S) − 1) = K (k² m − k² S)  (k² − 1 = k² m)
    let f = kk * k * k * (m - ks.y) - alpha_r * k_minus_e;
    // dK/dm = (E − (1 − m) K) / (2 m (1 − m)), dE/dm = (E − K)/(2m), dm/dk = 2/k³.
    let mm = max(m, 1e-6);
    let dkdm = (ee - (1.0 - mm) * kk) / (2.0 * mm * (1.0 - mm));
    let dedm = -k_minus_e / (2.0 * mm);
    let dmdk = 2.0 / (k * k * k);
    let df = 2.0 * k * ee + (k * k + alpha_r) * dedm * dmdk - (1.0 + alpha_r) * dkdm * dmdk;
    return vec2<f32>(f, df);
}

fn ellipticity_hamrock_dowson(alpha_r: f32) -> f32 {
    return 1.0339 * pow(alpha_r, 0.636);
}

// Exact ellipticity k = b/a ≥ 1 for α_r = R_y/R_x ≥ 1.
fn ellipticity(alpha_r: f32) -> f32 {
    if (alpha_r <= 1.000001) {
        return 1.0;
    }
    var k = max(ellipticity_hamrock_dowson(alpha_r), 1.0001);
    for (var i = 0; i < 8; i++) {
        let fd = ellipticity_residual(k, alpha_r);
        if (!(fd.y > 0.0)) {
            break;
        }
        var next = k - fd.x / fd.y;
        if (!(next > 1.0)) {
            next = 0.5 * (1.0 + k);
        }
        let done = abs(next - k) <= 2e-7 * k;
        k = next;
        if (done) {
            break;
        }
    }
    return k;
}

fn hertz(q: f32, rx: f32, ry: f32, e_prime: f32) -> HertzOut {
    let e_star = 0.5 * e_prime;
    let alpha_r = ry / rx;
    let k = ellipticity(max(alpha_r, 1.0));
    let m = 1.0 - 1.0 / (k * k);
    var ratio = PI / 4.0 * (1.0 + 3.0 * m / 8.0);
    if (m >= 1e-6) {
        let ks = elliptic_ks(m);
        ratio = ks.x * ks.y / m;
    }
    let b = cbrt_pos(3.0 * q * ry * ratio / (PI * e_star));
    let a = b / k;
    var out: HertzOut;
    out.a = a;
    out.b = b;
    out.p0 = 3.0 * q / (2.0 * PI * a * b);
    out.k = k;
    return out;
}
