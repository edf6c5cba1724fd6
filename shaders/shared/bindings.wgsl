// Bindings shared by every kernel (one explicit bind-group layout on the Rust side,
// src/gpu/mod.rs). Each kernel file declares binding 2 (its inputs) and 4 (its outputs).

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> designs: array<DesignGpu>;
@group(0) @binding(3) var<storage, read> rule_nodes: array<f32>;

// Largest quadrature rule a kernel takes (2·n_radial + 2·n_angle + 2·n_half + 2·n_quarter +
// 2·n_band floats); the host checks it (gpu::MAX_RULE_NODES).
const MAX_RULE_NODES: u32 = 2048u;

// The quadrature nodes, copied once per workgroup from `rule_nodes` into shared memory
// (every integral reads each node many times). Every kernel that integrates calls
// load_rule_nodes(local_invocation_index) first, in uniform control flow.
var<workgroup> wg_nodes: array<f32, 2048>;

fn load_rule_nodes(lid: u32) {
    let n = min(arrayLength(&rule_nodes), MAX_RULE_NODES);
    for (var k = lid; k < n; k += 64u) {
        wg_nodes[k] = rule_nodes[k];
    }
    workgroupBarrier();
}
