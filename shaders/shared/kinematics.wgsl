// Slip, side-slip and spin (Eqs. 14-16), mirror of physics::kinematics, parametrised by
// the speed slips so V_slip carries no cancellation.

struct Kin {
    v_slip: f32,
    v_side: f32,
    omega_spin: f32,
    mean_speed: f32,
}

// Input contact: the disk drives the roller.
fn input_contact(y_e: f32, zex: f32, phi: f32, r_r: f32, h: f32, r: f32, omega_e: f32, s_in: f32) -> Kin {
    let u_disk = y_e * omega_e;
    let u_roller = (1.0 - s_in) * u_disk;
    let omega_r = (1.0 - s_in) * omega_e * y_e / r_r;
    var k: Kin;
    k.v_slip = u_disk * (s_in * cos(phi) + one_minus_cos(phi));
    k.v_side = -u_roller * sin(phi);
    k.omega_spin = omega_e * zex - omega_r * h / r;
    k.mean_speed = 0.5 * (u_disk + u_roller);
    return k;
}

// Output contact: the roller drives the disk.
fn output_contact(y_s: f32, zsx: f32, phi: f32, r_r: f32, h: f32, r: f32, omega_r: f32, s_out: f32) -> Kin {
    let u_roller = r_r * omega_r;
    let u_disk = (1.0 - s_out) * u_roller;
    let omega_s = (1.0 - s_out) * omega_r * r_r / y_s;
    var k: Kin;
    k.v_slip = u_roller * (s_out - one_minus_cos(phi));
    k.v_side = u_roller * sin(phi);
    k.omega_spin = omega_r * h / r + omega_s * zsx;
    k.mean_speed = 0.5 * (u_disk + u_roller);
    return k;
}
