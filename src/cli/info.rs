//! `tcvt info`: the adapters wgpu sees and which one `--backend auto` picks.

use anyhow::Result;
use clap::Args;
use tcvt::gpu::{adapters, instance, pick, AdapterSummary};

#[derive(Debug, Args)]
pub struct InfoArgs {
    /// Print one JSON object instead of the human listing.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: InfoArgs) -> Result<()> {
    let inst = instance();
    let all = adapters(&inst);
    let summaries: Vec<AdapterSummary> = all.iter().map(AdapterSummary::of).collect();
    let chosen = pick(&all);
    if args.json {
        let v = serde_json::json!({
            "adapters": summaries,
            "auto_picks": chosen.map(|i| summaries[i].name.clone()),
            "auto_backend": if chosen.is_some() { "gpu" } else { "cpu" },
            "cpu_threads": rayon::current_num_threads(),
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    if summaries.is_empty() {
        println!("wgpu sees no adapter (install a Vulkan driver, e.g. mesa-vulkan-drivers for lavapipe)");
    }
    for (i, s) in summaries.iter().enumerate() {
        let mark = if Some(i) == chosen {
            "  <- auto picks this one"
        } else {
            ""
        };
        println!("[{i}] {}{mark}", s.name);
        println!(
            "    backend {}  type {}  driver {} {}",
            s.backend, s.device_type, s.driver, s.driver_info
        );
        println!(
            "    max_storage_buffer_binding_size {} B  max_buffer_size {} B",
            s.max_storage_buffer_binding_size, s.max_buffer_size
        );
        println!(
            "    max_compute_workgroups_per_dimension {}  max_compute_invocations_per_workgroup {}  shader_f64 {}",
            s.max_compute_workgroups_per_dimension, s.max_compute_invocations_per_workgroup, s.shader_f64
        );
    }
    match chosen {
        Some(i) => println!("--backend auto -> gpu on [{i}] {}", summaries[i].name),
        None => println!(
            "--backend auto -> cpu (f64 reference, {} threads)",
            rayon::current_num_threads()
        ),
    }
    Ok(())
}
