//! tcvt's integration tests, one binary: each file is a module, as it was a test target of
//! its own before. One binary links wgpu, arrow and parquet once instead of 33 times, which
//! keeps a clean `cargo test` to about 1 GB of target/ and saves the links.
//!
//! Pick a file's tests with its module path: `cargo test --test suite traction_simd::`.

mod common;

mod cavity;
mod cluster;
mod cycles;
mod drive_cycles;
mod fuzz;
mod geometry;
mod gpu_vs_cpu;
mod hertz;
mod integrity;
mod launch_cli;
mod launch_errors;
mod launch_gpu;
mod launch_map;
mod launch_paper;
mod launch_profiles;
mod module_deps;
mod output_columns;
mod plot_figures;
mod report_browser;
mod reverse_flow;
mod shaders_naga;
mod solver_equivalence;
mod spec_fields;
mod sweep_errors;
mod sweep_interop;
mod sweep_launches;
mod sweep_memory;
mod sweep_parquet;
mod sweep_resume;
mod sweep_shard;
mod traction;
mod traction_simd;
mod validity;
