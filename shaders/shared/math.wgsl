// Small f32 helpers with no f64 anywhere.

// exp(y) − 1 without cancellation: Taylor series for |y| < 0.5 (truncation < 3e-10
// relative), exp(y) − 1 beyond (|result| ≥ 0.39 there, so exp's rounding stays relative).
fn expm1_f32(y: f32) -> f32 {
    if (abs(y) < 0.5) {
        var term = y;
        var sum = y;
        for (var n = 2.0; n <= 10.0; n += 1.0) {
            term = term * y / n;
            sum += term;
        }
        return sum;
    }
    return exp(y) - 1.0;
}

// 1 − cos φ without cancellation.
fn one_minus_cos(phi: f32) -> f32 {
    let s = sin(0.5 * phi);
    return 2.0 * s * s;
}

// Real cube root of x ≥ 0.
fn cbrt_pos(x: f32) -> f32 {
    if (x <= 0.0) {
        return 0.0;
    }
    return pow(x, 1.0 / 3.0);
}
