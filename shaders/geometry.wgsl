// Kernel: cavity geometry of each job (mirror of physics::geometry::cavity_geometry).

@group(0) @binding(2) var<storage, read> inputs: array<JobGpu>;
@group(0) @binding(4) var<storage, read_write> outputs: array<GeometryOut>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    load_rule_nodes(lid);
    let i = gid.x;
    if (i >= params.count) {
        return;
    }
    let job = inputs[i];
    outputs[i] = cavity_geometry(designs[job.design], job.theta, job.alpha, job.beta);
}
