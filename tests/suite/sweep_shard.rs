//! `--shard K/N`: shards 1/3, 2/3, 3/3 split the chunks disjointly, and together (plus the
//! final unsharded `--resume` that assembles designs.parquet) equal the one-machine run.

use crate::common;

use common::*;
use std::collections::BTreeSet;
use std::path::Path;

// With a short launch (full load to 100 km/h at dt = 1 s) so launches/ is sharded too.
const SWEEP: &str = r#"
name = "shards"
[vehicle]
launches = ["full_load_100kmh"]
dt = 1.0
[axes]
"geometry.half_cone_angle_deg" = [55.0, 60.0, 65.0]
"lubricant.zeta" = { sample = [0.06, 0.1] }
placement = ["none", "p3_driveshaft"]
[sample]
method = "sobol"
count = 4
seed = 9
[grid]
theta_deg = [-20.0, 0.0, 20.0]
input_torque = [30.0]
input_speed_rpm = [2000.0]
"#;

fn chunk_files(out: &Path) -> BTreeSet<String> {
    folder(out)
        .0
        .into_keys()
        .filter(|k| k.contains("chunk="))
        .collect()
}

#[test]
fn three_shards_equal_the_unsharded_run() {
    let dir = tempfile::tempdir().unwrap();
    let file = write_sweep(dir.path(), "shards.toml", SWEEP);
    let whole = dir.path().join("whole");
    cpu_sweep_ok(&file, &whole, &["--chunk", "5"]);

    // Separate folders: disjoint, and their union is the whole run's chunk set.
    let mut union = BTreeSet::new();
    for k in 1..=3 {
        let o = dir.path().join(format!("part{k}"));
        cpu_sweep_ok(&file, &o, &["--chunk", "5", "--shard", &format!("{k}/3")]);
        assert!(!o.join("designs.parquet").exists(), "a shard does not assemble");
        let files = chunk_files(&o);
        assert!(!files.is_empty());
        for p in &files {
            assert!(union.insert(p.clone()), "{p} written by two shards");
            let (t, _) = &folder(&o).0[p];
            let (u, _) = &folder(&whole).0[p];
            assert_eq!(t, u, "{p}");
        }
    }
    assert_eq!(union, chunk_files(&whole));

    // One shared folder (as a Slurm array writes it), then the assembling resume.
    let shared = dir.path().join("shared");
    for k in [2, 3, 1] {
        cpu_sweep_ok(&file, &shared, &["--chunk", "5", "--shard", &format!("{k}/3")]);
    }
    assert!(!shared.join("designs.parquet").exists());
    cpu_sweep_ok(&file, &shared, &["--resume"]);
    assert_same_folder(&whole, &shared);
}

#[test]
fn a_different_layout_in_the_same_folder_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let file = write_sweep(dir.path(), "shards.toml", SWEEP);
    let o = dir.path().join("o");
    cpu_sweep_ok(&file, &o, &["--chunk", "5", "--shard", "1/3"]);
    let err = cpu_sweep_err(&file, &o, &["--chunk", "4", "--shard", "2/3"]);
    assert!(err.contains("sweep.json") && err.contains("--chunk"), "{err}");
}
