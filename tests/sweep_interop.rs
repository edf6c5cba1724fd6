//! pyarrow, polars and DuckDB read a sweep's output (tests/interop/read_back.py). Runs when
//! `TCVT_PYTHON` names a Python with those three packages (.ci/run sets it up); without it
//! the test says it skipped and passes.

mod common;

use common::*;

#[test]
fn python_readers_read_the_default_sweep() {
    let Ok(python) = std::env::var("TCVT_PYTHON") else {
        eprintln!("skipped: TCVT_PYTHON is not set (a Python with pyarrow, polars, duckdb)");
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("default");
    sweep_ok(&["-o", out.to_str().unwrap(), "--backend", "cpu", "--chunk", "10"]);
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/interop/read_back.py");
    let r = std::process::Command::new(&python)
        .arg(&script)
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        r.status.success(),
        "{python} {}: {}\n{}",
        script.display(),
        String::from_utf8_lossy(&r.stdout),
        String::from_utf8_lossy(&r.stderr)
    );
    assert!(String::from_utf8_lossy(&r.stdout).contains("read_back: ok"));
}
