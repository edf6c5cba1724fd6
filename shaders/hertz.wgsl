// Kernel: exact Hertz contact (mirror of physics::contact::hertz).

struct HertzIn {
    q: f32,
    rx: f32,
    ry: f32,
    e_prime: f32,
}

@group(0) @binding(2) var<storage, read> inputs: array<HertzIn>;
@group(0) @binding(4) var<storage, read_write> outputs: array<HertzOut>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    load_rule_nodes(lid);
    let i = gid.x;
    if (i >= params.count) {
        return;
    }
    let x = inputs[i];
    outputs[i] = hertz(x.q, x.rx, x.ry, x.e_prime);
}
