//! Memory is bounded by the chunk, not the sweep: the peak RSS of a sweep ten times larger
//! stays within 1.5× of the smaller one's (max RSS of each child from wait4).

use crate::common;

use common::*;
use std::path::Path;
use std::process::Stdio;

fn sweep_text(count: usize) -> String {
    format!(
        r#"
name = "memory"
[axes]
"cam.preload" = {{ linear = [0.0, 1000.0], count = {count} }}
[grid]
theta_deg = [-10.0, 10.0]
input_torque = [30.0]
input_speed_rpm = [2000.0]
"#
    )
}

/// Run the sweep in a child and return its peak resident set size [kB]. The child is
/// reaped by `wait4` (which also returns its resource usage), not by `Child::wait`.
#[allow(clippy::zombie_processes)]
fn max_rss_kb(file: &Path, out: &Path) -> i64 {
    let child = cpu_sweep(file, out, &["--chunk", "8"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut status = 0;
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let pid = unsafe { libc::wait4(child.id() as libc::pid_t, &mut status, 0, &mut usage) };
    assert_eq!(pid, child.id() as libc::pid_t);
    assert!(
        libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0,
        "sweep failed"
    );
    usage.ru_maxrss
}

#[test]
fn ten_times_the_designs_within_one_and_a_half_times_the_memory() {
    let dir = tempfile::tempdir().unwrap();
    let small = write_sweep(dir.path(), "small.toml", &sweep_text(40));
    let large = write_sweep(dir.path(), "large.toml", &sweep_text(400));
    let rss_small = max_rss_kb(&small, &dir.path().join("small"));
    let rss_large = max_rss_kb(&large, &dir.path().join("large"));
    let rows = tcvt::output::read_batches(&dir.path().join("large/designs.parquet")).unwrap();
    assert_eq!(rows.iter().map(|b| b.num_rows()).sum::<usize>(), 400);
    eprintln!("max RSS: {rss_small} kB (40 designs), {rss_large} kB (400 designs)");
    assert!(
        (rss_large as f64) <= 1.5 * rss_small as f64,
        "{rss_large} kB vs {rss_small} kB"
    );
}
