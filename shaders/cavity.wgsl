// Kernel: the full steady-state solve of one cavity per invocation, in passes
// (mirror of physics::cavity::solve): `init_main` once, `step_main` until no job is
// running (the host reads `running_count` back), then `main` writes the result rows,
// checked against the model's validity limits (shared/validity.wgsl).

@group(0) @binding(2) var<storage, read> inputs: array<JobGpu>;
@group(0) @binding(4) var<storage, read_write> outputs: array<CavityOut>;
@group(0) @binding(5) var<storage, read_write> state: array<CavityState>;
@group(0) @binding(6) var<storage, read_write> running_count: atomic<u32>;

@compute @workgroup_size(64)
fn init_main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.count) {
        return;
    }
    let job = inputs[i];
    state[i] = cavity_init(designs[job.design], job);
}

@compute @workgroup_size(64)
fn step_main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    load_rule_nodes(lid);
    let i = gid.x;
    if (i >= params.count) {
        return;
    }
    if (state[i].running == 0u) {
        return;
    }
    // The integral first, with only the context, the balance and the slip live across it;
    // the whole state is read after it (shared/cavity.wgsl, cavity_step).
    let d = designs[inputs[i].design];
    let s = cavity_step_slip(state[i].q);
    let ev = eval_contact(d, state[i].ctx, state[i].which, s);
    var st = state[i];
    cavity_step(d, &st, s, ev);
    state[i] = st;
    if (st.running != 0u) {
        atomicAdd(&running_count, 1u);
    }
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.count) {
        return;
    }
    let d = designs[inputs[i].design];
    let st = state[i];
    var res = cavity_finish(d, st);
    validity_apply(d, &res, st);
    outputs[i] = res;
}
