//! `tcvt info`: the adapters wgpu sees, for each why `--backend auto` takes it or not, the
//! one `--backend gpu` takes, and the small-batch rule; `--crossover` measures the batch
//! size from which the GPU beats the CPU path (what [`GPU_MIN_BATCH`] is set from).

use anyhow::{Context, Result};
use clap::Args;
use std::time::Instant;
use tcvt::batch::{gpu_min_batch, solve_cpu, Job, Solver, GPU_MIN_BATCH, GPU_MIN_BATCH_ENV};
use tcvt::design::Design;
use tcvt::gpu::{adapters, instance, pick, pick_auto, AdapterSummary, GpuContext};
use tcvt::physics::OperatingPoint;

#[derive(Debug, Args)]
pub struct InfoArgs {
    /// Print one JSON object instead of the human listing.
    #[arg(long)]
    pub json: bool,
    /// Also time batches of 1, 2, 4, … 1024 cavity solves on the CPU (all threads) and on
    /// the adapter `--backend gpu` takes, and report the smallest batch from which the GPU
    /// is faster at every larger size (a few seconds to a minute).
    #[arg(long)]
    pub crossover: bool,
}

/// Operating points of the default design across its ratio range (all solve `ok`).
fn crossover_jobs(n: usize) -> Vec<Job> {
    (0..n)
        .map(|i| {
            let f = (i as f64 + 0.5) / n as f64;
            Job {
                design: 0,
                point: OperatingPoint {
                    theta: (f - 0.5) * 0.9,
                    alpha: 0.0,
                    beta: 0.0,
                    input_speed: 100.0 + 400.0 * ((i * 37) % 101) as f64 / 100.0,
                    input_torque: 20.0 + 100.0 * ((i * 53) % 103) as f64 / 102.0,
                },
            }
        })
        .collect()
}

/// Seconds per call of `f`, repeated for at least `budget` seconds (and 3 calls).
fn seconds_per_call(budget: f64, mut f: impl FnMut() -> Result<()>) -> Result<f64> {
    let t = Instant::now();
    let mut calls = 0u32;
    while calls < 3 || t.elapsed().as_secs_f64() < budget {
        f()?;
        calls += 1;
    }
    Ok(t.elapsed().as_secs_f64() / calls as f64)
}

/// One batch size of the crossover: seconds per batch on each backend.
#[derive(Debug, serde::Serialize)]
struct Crossover {
    jobs: usize,
    cpu_seconds: f64,
    gpu_seconds: f64,
}

/// Time every batch size on both backends; the adapter's name and the rows.
fn measure_crossover() -> Result<(String, Vec<Crossover>)> {
    let ctx = GpuContext::new().context("--crossover needs a GPU adapter (any: lavapipe will do)")?;
    let gpu = Solver::gpu(ctx)?;
    let cfg = gpu.config().clone();
    let designs = [Design::default()];
    gpu.solve(&designs, &crossover_jobs(64))?; // warm-up: pipelines, first buffers
    let mut rows = Vec::new();
    for k in 0..=10 {
        let jobs = crossover_jobs(1 << k);
        let cpu_seconds = seconds_per_call(0.3, || {
            std::hint::black_box(solve_cpu(&designs, &jobs, &cfg));
            Ok(())
        })?;
        let gpu_seconds = seconds_per_call(0.3, || {
            std::hint::black_box(gpu.solve(&designs, &jobs)?);
            Ok(())
        })?;
        rows.push(Crossover {
            jobs: jobs.len(),
            cpu_seconds,
            gpu_seconds,
        });
    }
    Ok((gpu.device_name(), rows))
}

/// The smallest measured batch from which the GPU is faster at every larger size.
fn crossover_at(rows: &[Crossover]) -> Option<usize> {
    let mut at = None;
    for r in rows.iter().rev() {
        if r.gpu_seconds < r.cpu_seconds {
            at = Some(r.jobs);
        } else {
            break;
        }
    }
    at
}

pub fn run(args: InfoArgs) -> Result<()> {
    let inst = instance();
    let all = adapters(&inst);
    let summaries: Vec<AdapterSummary> = all.iter().map(AdapterSummary::of).collect();
    let auto = pick_auto(&all);
    let gpu = pick(&all);
    let min_batch = gpu_min_batch()?;
    let threads = rayon::current_num_threads();
    if args.json {
        let listed: Vec<serde_json::Value> = summaries
            .iter()
            .map(|s| {
                let mut v = serde_json::to_value(s).unwrap_or_default();
                v["auto_reason"] = s.auto.reason().into();
                v
            })
            .collect();
        let mut v = serde_json::json!({
            "adapters": listed,
            "auto_picks": auto.map(|i| summaries[i].name.clone()),
            "auto_backend": if auto.is_some() { "gpu" } else { "cpu" },
            "gpu_picks": gpu.map(|i| summaries[i].name.clone()),
            "gpu_min_batch": min_batch,
            "gpu_min_batch_default": GPU_MIN_BATCH,
            "gpu_min_batch_env": GPU_MIN_BATCH_ENV,
            "cpu_threads": threads,
        });
        if args.crossover {
            let (device, rows) = measure_crossover()?;
            v["crossover"] = serde_json::json!({
                "device": device,
                "gpu_faster_from_jobs": crossover_at(&rows),
                "sizes": rows,
            });
        }
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    if summaries.is_empty() {
        println!("wgpu sees no adapter (install a Vulkan driver, e.g. mesa-vulkan-drivers for lavapipe)");
    }
    for (i, s) in summaries.iter().enumerate() {
        let mark = match (Some(i) == auto, Some(i) == gpu) {
            (true, true) => "  <- auto and gpu pick this one",
            (true, false) => "  <- auto picks this one",
            (false, true) => "  <- --backend gpu picks this one",
            (false, false) => "",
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
        let verdict = if s.auto.is_eligible() {
            "eligible"
        } else {
            "not taken"
        };
        println!("    auto: {verdict}: {}", s.auto.reason());
    }
    match auto {
        Some(i) => println!(
            "--backend auto -> gpu on [{i}] {}; batches under {min_batch} jobs on the CPU \
             ({GPU_MIN_BATCH_ENV}, default {GPU_MIN_BATCH})",
            summaries[i].name
        ),
        None => println!(
            "--backend auto -> cpu (f64 reference, {threads} threads): no real GPU \
             (on one, batches under {min_batch} jobs would still run on the CPU: {GPU_MIN_BATCH_ENV}, \
             default {GPU_MIN_BATCH})"
        ),
    }
    match gpu {
        Some(i) => println!("--backend gpu  -> [{i}] {}, every batch", summaries[i].name),
        None => println!("--backend gpu  -> error (no adapter)"),
    }
    if args.crossover {
        let (device, rows) = measure_crossover()?;
        println!("crossover on {device} (seconds per batch; CPU on {threads} threads):");
        println!("{:>6} {:>12} {:>12} {:>8}", "jobs", "cpu s", "gpu s", "gpu/cpu");
        for r in &rows {
            println!(
                "{:>6} {:>12.3e} {:>12.3e} {:>8.3}",
                r.jobs,
                r.cpu_seconds,
                r.gpu_seconds,
                r.gpu_seconds / r.cpu_seconds
            );
        }
        match crossover_at(&rows) {
            Some(n) => println!("the GPU is faster from {n} jobs on (every larger size measured)"),
            None => println!("the GPU is not faster at the largest size measured"),
        }
    }
    Ok(())
}
