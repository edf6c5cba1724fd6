// Small f32 helpers with no f64 anywhere.

// exp(y) − 1 without cancellation: Taylor series to y¹⁰/10! for |y| < 0.5 (truncation
// < 3e-10 relative), in Horner form; exp(y) − 1 beyond (|result| ≥ 0.39 there, so exp's
// rounding stays relative). Written as a loop over the terms it made the traction integral
// 1.4x slower on lavapipe (its only transcendental-free hot spot; docs/gpu.md).
fn expm1_f32(y: f32) -> f32 {
    if (abs(y) < 0.5) {
        let t = 1.0 + y / 10.0;
        let t9 = 1.0 + y / 9.0 * t;
        let t8 = 1.0 + y / 8.0 * t9;
        let t7 = 1.0 + y / 7.0 * t8;
        let t6 = 1.0 + y / 6.0 * t7;
        let t5 = 1.0 + y / 5.0 * t6;
        let t4 = 1.0 + y / 4.0 * t5;
        let t3 = 1.0 + y / 3.0 * t4;
        let t2 = 1.0 + y / 2.0 * t3;
        return y * t2;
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
