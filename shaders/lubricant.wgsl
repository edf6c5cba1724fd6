// Kernel: Roelands viscosity (log form), limiting shear stress, shear stress and
// film thickness (mirror of physics::lubricant).

struct LubricantIn {
    design: u32,
    p: f32,
    v: f32,
    h: f32,
    vf: f32,
    rx: f32,
    q: f32,
    k: f32,
}

struct LubricantOut {
    ln_viscosity: f32,
    viscosity: f32,
    limiting_shear_stress: f32,
    shear_stress: f32,
    film_thickness: f32,
    _pad0: f32,
    _pad1: f32,
    _pad2: f32,
}

@group(0) @binding(2) var<storage, read> inputs: array<LubricantIn>;
@group(0) @binding(4) var<storage, read_write> outputs: array<LubricantOut>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    load_rule_nodes(lid);
    let i = gid.x;
    if (i >= params.count) {
        return;
    }
    let x = inputs[i];
    let d = designs[x.design];
    var o: LubricantOut;
    o.ln_viscosity = ln_viscosity(d, x.p);
    o.viscosity = viscosity_guarded(d, x.p);
    o.limiting_shear_stress = limiting_shear_stress(d, x.p);
    o.shear_stress = shear_stress(d, x.p, x.v, x.h);
    o.film_thickness = film_thickness(d, x.vf, x.rx, x.q, d.e_prime, x.k);
    outputs[i] = o;
}
