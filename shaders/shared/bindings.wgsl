// Bindings shared by every kernel (one explicit bind-group layout on the Rust side,
// src/gpu/mod.rs). Each kernel file declares binding 2 (its inputs) and 4 (its outputs).

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> designs: array<DesignGpu>;
@group(0) @binding(3) var<storage, read> rule_nodes: array<f32>;
