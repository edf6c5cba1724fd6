// Kernel: the full steady-state solve of one cavity per invocation
// (mirror of physics::cavity::solve).

@group(0) @binding(2) var<storage, read> inputs: array<JobGpu>;
@group(0) @binding(4) var<storage, read_write> outputs: array<CavityOut>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.count) {
        return;
    }
    let job = inputs[i];
    outputs[i] = solve_cavity(designs[job.design], job);
}
