//! Never lose work: a sweep killed mid-run (SIGKILL) or interrupted (SIGINT, as Ctrl-C)
//! and then resumed gives the same tables as an uninterrupted run; SIGINT leaves only
//! complete files behind.

use crate::common;

use common::*;
use std::path::Path;
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

const SWEEP: &str = SIXTY_CHUNKS;

fn spawn(file: &Path, out: &Path) -> Child {
    sweep_cmd(file, out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Wait until `n` chunks are complete (their designs file exists), or the child exits.
fn wait_for_chunks(child: &mut Child, out: &Path, n: u64) {
    let deadline = Instant::now() + Duration::from_secs(300);
    loop {
        let done = (0..n).all(|c| out.join(format!("designs/chunk={c:06}/part-0.parquet")).exists());
        if done || child.try_wait().unwrap().is_some() {
            return;
        }
        assert!(Instant::now() < deadline, "the sweep never wrote {n} chunks");
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn resume(file: &Path, out: &Path) {
    cpu_sweep_ok(file, out, &["--resume"]);
}

#[test]
fn killed_or_interrupted_then_resumed_equals_a_clean_run() {
    let dir = tempfile::tempdir().unwrap();
    let file = write_sweep(dir.path(), "resume.toml", SWEEP);

    let clean = dir.path().join("clean");
    cpu_sweep_ok(&file, &clean, &["--chunk", "1"]);
    assert!(clean.join("designs.parquet").exists());
    assert!(tmp_files(&clean).is_empty());

    // SIGKILL: nothing runs on the way out; the resume removes any *.tmp and finishes.
    let killed = dir.path().join("killed");
    let mut child = spawn(&file, &killed);
    wait_for_chunks(&mut child, &killed, 3);
    child.kill().unwrap();
    let status = child.wait().unwrap();
    if status.success() {
        eprintln!("note: the sweep finished before the kill; resume is then a no-op");
    } else {
        assert!(
            !killed.join("designs.parquet").exists(),
            "killed before assembling"
        );
    }
    // Rerunning without --resume refuses to overwrite finished chunks.
    let again = cpu_sweep_err(&file, &killed, &[]);
    assert!(again.contains("--resume"), "{again}");
    resume(&file, &killed);
    assert!(tmp_files(&killed).is_empty(), "{:?}", tmp_files(&killed));
    assert_same_folder(&clean, &killed);

    // SIGINT (Ctrl-C): the run stops after the chunk in flight, exits 130 and leaves only
    // complete files.
    let interrupted = dir.path().join("interrupted");
    let mut child = spawn(&file, &interrupted);
    wait_for_chunks(&mut child, &interrupted, 3);
    unsafe {
        libc::kill(child.id() as libc::pid_t, libc::SIGINT);
    }
    let out = child.wait_with_output().unwrap();
    if out.status.success() {
        eprintln!("note: the sweep finished before the interrupt");
    } else {
        assert_eq!(
            out.status.code(),
            Some(130),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(String::from_utf8_lossy(&out.stderr).contains("interrupted"));
        assert!(
            tmp_files(&interrupted).is_empty(),
            "{:?}",
            tmp_files(&interrupted)
        );
        // Every chunk present is complete: maps file iff designs file.
        for c in 0..60 {
            let m = interrupted
                .join(format!("maps/chunk={c:06}/part-0.parquet"))
                .exists();
            let d = interrupted
                .join(format!("designs/chunk={c:06}/part-0.parquet"))
                .exists();
            assert_eq!(m, d, "chunk {c}");
        }
    }
    resume(&file, &interrupted);
    assert_same_folder(&clean, &interrupted);
}
