//! pyarrow, polars and DuckDB read a sweep's output and a `tcvt collect` of its shards
//! (tests/interop/read_back.py). Runs when
//! `TCVT_PYTHON` names a Python with those three packages (.ci/run sets it up); without it
//! the test says it skipped and passes.

use crate::common;

use common::*;
use std::path::Path;

/// Run read_back.py on `out`.
fn read_back(python: &str, out: &Path) {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/interop/read_back.py");
    let r = std::process::Command::new(python)
        .arg(&script)
        .arg(out)
        .output()
        .unwrap();
    assert!(
        r.status.success(),
        "{python} {} {}: {}\n{}",
        script.display(),
        out.display(),
        String::from_utf8_lossy(&r.stdout),
        String::from_utf8_lossy(&r.stderr)
    );
    assert!(String::from_utf8_lossy(&r.stdout).contains("read_back: ok"));
}

#[test]
fn python_readers_read_the_default_sweep() {
    let Ok(python) = std::env::var("TCVT_PYTHON") else {
        eprintln!("skipped: TCVT_PYTHON is not set (a Python with pyarrow, polars, duckdb)");
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("default");
    sweep_ok(&["-o", out.to_str().unwrap(), "--backend", "cpu", "--chunk", "10"]);
    read_back(&python, &out);

    // The same sweep as two shards united by `tcvt collect`: one table per kind again.
    let shards: Vec<_> = (1..=2).map(|k| dir.path().join(format!("shard{k}"))).collect();
    for (k, o) in shards.iter().enumerate() {
        let shard = format!("{}/2", k + 1);
        sweep_ok(&[
            "-o",
            o.to_str().unwrap(),
            "--backend",
            "cpu",
            "--chunk",
            "10",
            "--shard",
            &shard,
        ]);
    }
    let collected = dir.path().join("collected");
    let mut c = tcvt();
    c.arg("collect").arg(&collected).args(&shards);
    run_ok(c);
    read_back(&python, &collected);
}
