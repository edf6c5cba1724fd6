// Kernel: transcendental-throughput probe for the roofline estimate of `tcvt bench`.
// Each invocation runs ROOFLINE_ITERS dependent-free pairs of log2/exp2 on 4 lanes of
// independent chains (8 transcendentals per iteration), so the adapter's exp/log rate
// is measured, not guessed.

const ROOFLINE_ITERS: u32 = 256u;

@group(0) @binding(2) var<storage, read> inputs: array<f32>;
@group(0) @binding(4) var<storage, read_write> outputs: array<f32>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.count) {
        return;
    }
    var x = vec4<f32>(inputs[i], inputs[i] + 0.25, inputs[i] + 0.5, inputs[i] + 0.75);
    for (var k = 0u; k < ROOFLINE_ITERS; k++) {
        x = exp2(log2(x + 1.5) * 0.999);
    }
    outputs[i] = x.x + x.y + x.z + x.w;
}
