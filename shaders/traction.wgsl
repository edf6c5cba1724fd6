// Kernel: one traction integral per invocation (mirror of physics::traction::traction).

struct TractionIn {
    design: u32,
    a: f32,
    b: f32,
    p0: f32,
    film: f32,
    v_slip: f32,
    v_side: f32,
    omega_spin: f32,
}

struct TractionOut {
    fx: f32,
    fy: f32,
    mz: f32,
    kind: u32,
}

@group(0) @binding(2) var<storage, read> inputs: array<TractionIn>;
@group(0) @binding(4) var<storage, read_write> outputs: array<TractionOut>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    load_rule_nodes(lid);
    let i = gid.x;
    if (i >= params.count) {
        return;
    }
    let x = inputs[i];
    var s: TractionState;
    s.a = x.a;
    s.b = x.b;
    s.p0 = x.p0;
    s.film = x.film;
    s.v_slip = x.v_slip;
    s.v_side = x.v_side;
    s.omega_spin = x.omega_spin;
    let t = traction(designs[x.design], s);
    var o: TractionOut;
    o.fx = t.x;
    o.fy = t.y;
    o.mz = t.z;
    o.kind = classify(s).kind;
    outputs[i] = o;
}
