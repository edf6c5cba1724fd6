//! Sweeps that cannot lose or mix data, and output streams that end as other tools do:
//! each test reproduces one defect of the hostile-user review (D1-D7) and checks the fix.

use crate::common;

use common::*;
use std::fs::File;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use tcvt::design::Design;

/// 12 designs of one point each over a base design read from `base.toml`.
const SWEEP: &str = r#"
name = "integrity"
base_file = "base.toml"
[axes]
"cam.preload" = { linear = [0.0, 900.0], count = 12 }
[grid]
theta_deg = [0.0]
input_torque = [30.0]
input_speed_rpm = [2000.0]
"#;

/// The sweep file and its base design (τ_L0 = `tau_l0`) in `dir`.
fn setup(dir: &Path, tau_l0: f64) -> std::path::PathBuf {
    write_base(dir, tau_l0);
    write_sweep(dir, "integrity.toml", SWEEP)
}

fn write_base(dir: &Path, tau_l0: f64) {
    let mut d = Design::default();
    d.lubricant.tau_l0 = tau_l0;
    std::fs::write(dir.join("base.toml"), d.to_toml_string()).unwrap();
}

/// The write end of a pipe whose read end is already closed: every write gets EPIPE.
fn closed_pipe() -> Stdio {
    let (r, w) = std::io::pipe().unwrap();
    drop(r);
    w.into()
}

fn dev_full() -> Stdio {
    File::options().write(true).open("/dev/full").unwrap().into()
}

/// Run with stdout (or stderr) replaced; (exit code, stderr).
fn run_with(mut c: Command) -> (Option<i32>, String) {
    let out = c.stdin(Stdio::null()).output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn d1_closed_stdout_ends_quietly_and_a_full_disk_is_an_error() {
    for args in [
        &["point"][..],
        &["point", "--json"],
        &["design"],
        &["sweep", "--print-default"],
        // println! in a verb not converted: the panic net in main.
        &["sweep", "--dry-run", "--backend", "cpu"],
    ] {
        let mut c = tcvt();
        c.args(args).stdout(closed_pipe());
        let (code, err) = run_with(c);
        assert_eq!(code, Some(0), "tcvt {args:?} | head -0: {err}");
        assert!(err.is_empty(), "tcvt {args:?} | head -0 said: {err}");

        let mut c = tcvt();
        c.args(args).stdout(dev_full());
        let (code, err) = run_with(c);
        assert_eq!(code, Some(1), "tcvt {args:?} > /dev/full: {err}");
        assert!(
            err.contains("stdout") && err.contains("No space left on device") && !err.contains("panicked"),
            "tcvt {args:?} > /dev/full: {err}"
        );
    }
}

#[test]
fn d1_a_sweep_whose_stderr_goes_away_still_writes_its_tables() {
    let dir = tempfile::tempdir().unwrap();
    let file = setup(dir.path(), 2e7);
    let out = dir.path().join("out");
    let mut c = cpu_sweep(&file, &out, &["--chunk", "3"]);
    c.stderr(closed_pipe()).stdout(closed_pipe());
    let status = c.status().unwrap();
    assert_eq!(status.code(), Some(0), "{status}");
    assert_eq!(rows(&out.join("designs.parquet")), 12);
    assert!(out.join("_SUCCESS").is_file());
    assert!(tmp_files(&out).is_empty());
}

/// τ_L0 of every row of designs.parquet.
fn tau_l0s(out: &Path) -> Vec<String> {
    let t = table(&read(&out.join("designs.parquet")));
    let i = t.columns.iter().position(|c| c == "lubricant_tau_l0").unwrap();
    t.rows.iter().map(|r| r[i].clone()).collect()
}

#[test]
fn d2_d3_resume_refuses_changed_inputs_naming_them() {
    let dir = tempfile::tempdir().unwrap();
    let file = setup(dir.path(), 2e7);
    let out = dir.path().join("out");
    // Half the sweep, then a changed base design.
    cpu_sweep_ok(&file, &out, &["--chunk", "3", "--limit", "6"]);
    let before = folder(&out);
    write_base(dir.path(), 4e7);
    let err = cpu_sweep_err(&file, &out, &["--resume", "--limit", "6"]);
    assert!(err.contains("sweep.json") && err.contains("base design"), "{err}");
    assert!(
        !err.contains("sweep file's text"),
        "only the base design changed: {err}"
    );
    // A changed sweep text and --limit are named too.
    write_base(dir.path(), 2e7);
    let edited = write_sweep(dir.path(), "integrity.toml", &SWEEP.replace("900.0", "800.0"));
    let err = cpu_sweep_err(&edited, &out, &["--resume", "--limit", "6"]);
    assert!(err.contains("sweep file's text"), "{err}");
    let file = write_sweep(dir.path(), "integrity.toml", SWEEP);
    let err = cpu_sweep_err(&file, &out, &["--resume"]);
    assert!(err.contains("designs 6 → 12"), "{err}");
    assert_eq!(folder(&out), before, "refusals change nothing");
    let vals = tau_l0s(&out);
    assert!(vals.iter().all(|v| *v == vals[0]) && vals.len() == 6, "{vals:?}");

    // Another backend (and precision): refused before any chunk is mixed in.
    let o = tcvt()
        .arg("sweep")
        .arg(&file)
        .arg("-o")
        .arg(&out)
        .args(["--backend", "gpu", "--resume", "--limit", "6"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    if err.contains("choosing the backend") && std::env::var("TCVT_REQUIRE_GPU").is_err() {
        eprintln!("skipped the --backend gpu half: no GPU adapter ({err})");
    } else {
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(
            err.contains("backend cpu → gpu") && err.contains("precision f64 → f32"),
            "{err}"
        );
        assert_eq!(folder(&out), before);
    }
}

#[test]
fn d4_a_chunk_is_complete_only_when_its_manifest_matches() {
    let dir = tempfile::tempdir().unwrap();
    let file = setup(dir.path(), 2e7);
    let clean = dir.path().join("clean");
    cpu_sweep_ok(&file, &clean, &["--chunk", "2"]);
    let copy = |name: &str| {
        let d = dir.path().join(name);
        cpu_sweep_ok(&file, &d, &["--chunk", "2"]);
        d
    };

    // sweep.json deleted: nothing counts as complete; refused, naming it.
    let d = copy("no_layout");
    std::fs::remove_file(d.join("sweep.json")).unwrap();
    let err = cpu_sweep_err(&file, &d, &["--resume", "--chunk", "1"]);
    assert!(err.contains("sweep.json") && err.contains("chunk files"), "{err}");

    // A chunk manifest deleted: that chunk (and only it) runs again.
    let d = copy("no_manifest");
    std::fs::remove_file(d.join("_chunks/chunk=000004.json")).unwrap();
    let o = cpu_sweep_ok(&file, &d, &["--resume"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("2 designs solved (10 skipped as complete)"), "{err}");
    assert_same_folder(&clean, &d);

    // A damaged file (a 4-byte designs file, a truncated maps file) under a manifest.
    let d = copy("damaged");
    std::fs::write(d.join("designs/chunk=000000/part-0.parquet"), b"PAR1").unwrap();
    let maps = d.join("maps/chunk=000003/part-0.parquet");
    let bytes = std::fs::read(&maps).unwrap();
    std::fs::write(&maps, &bytes[..bytes.len() / 2]).unwrap();
    let o = cpu_sweep_ok(&file, &d, &["--resume"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("no longer describes the folder"), "{err}");
    assert!(
        err.contains("chunk 0 is not complete") && err.contains("chunk 3 is not complete"),
        "{err}"
    );
    assert!(err.contains("4 designs solved (8 skipped as complete)"), "{err}");
    assert_same_folder(&clean, &d);
}

fn wait_for(what: &str, child: &mut Child, done: impl Fn() -> bool) {
    let deadline = Instant::now() + Duration::from_secs(300);
    while !done() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the sweep ended before {what}"
        );
        assert!(Instant::now() < deadline, "never saw {what}");
        std::thread::sleep(Duration::from_millis(2));
    }
}

#[test]
fn d5_a_second_writer_is_refused_and_a_stale_lock_taken_over() {
    let dir = tempfile::tempdir().unwrap();
    let file = write_sweep(dir.path(), "slow.toml", SIXTY_CHUNKS);
    let clean = dir.path().join("clean");
    cpu_sweep_ok(&file, &clean, &["--chunk", "1"]);

    let out = dir.path().join("out");
    let mut first = sweep_cmd(&file, &out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let lock = out.join(".tcvt-lock-1-of-1");
    wait_for("the lock", &mut first, || {
        std::fs::read_to_string(&lock).is_ok_and(|s| s.contains("pid"))
    });
    for extra in [&["--resume"][..], &[], &["--shard", "2/3"]] {
        let mut c = sweep_cmd(&file, &out);
        c.args(extra);
        let err = run_err(c);
        assert!(
            err.contains(&format!("being written by pid {}", first.id()))
                && err.contains(".tcvt-lock-1-of-1"),
            "{extra:?}: {err}"
        );
    }
    assert!(first.wait().unwrap().success());
    assert_same_folder(&clean, &out);

    // A lock left by a dead process on this host: taken over, saying so.
    let mut gone = Command::new("true").spawn().unwrap();
    let pid = gone.id();
    gone.wait().unwrap();
    let stale = dir.path().join("stale");
    std::fs::create_dir(&stale).unwrap();
    let host = tcvt::sweep::lock::hostname();
    std::fs::write(
        stale.join(".tcvt-lock-1-of-1"),
        format!(r#"{{"pid":{pid},"host":"{host}","shard":"1/1","since_unix_s":0}}"#),
    )
    .unwrap();
    let o = cpu_sweep_ok(&file, &stale, &["--chunk", "1"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("stale lock") && err.contains(&format!("pid {pid}")),
        "{err}"
    );
    assert_same_folder(&clean, &stale);
}

/// Run the sweep with file writes limited to `limit` bytes (RLIMIT_FSIZE, SIGXFSZ
/// ignored: writes past it fail with EFBIG, as a full disk fails them with ENOSPC).
fn sweep_with_file_limit(file: &Path, out: &Path, limit: u64) -> (Option<i32>, String) {
    use std::os::unix::process::CommandExt;
    let mut c = cpu_sweep(file, out, &["--chunk", "3"]);
    // SAFETY: only async-signal-safe calls between fork and exec.
    unsafe {
        c.pre_exec(move || {
            libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
            let r = libc::rlimit {
                rlim_cur: limit,
                rlim_max: limit,
            };
            if libc::setrlimit(libc::RLIMIT_FSIZE, &r) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    run_with(c)
}

#[test]
fn d6_no_temporary_survives_a_failed_write_or_a_killed_run() {
    let dir = tempfile::tempdir().unwrap();
    // 48 designs: the assembled designs.parquet (its row groups up to 8,192 rows) must
    // outgrow the largest chunk file for the second limit to fail in the assembly.
    write_base(dir.path(), 2e7);
    let file = write_sweep(
        dir.path(),
        "integrity.toml",
        &SWEEP.replace("count = 12", "count = 48"),
    );
    let clean = dir.path().join("clean");
    cpu_sweep_ok(&file, &clean, &["--chunk", "3"]);
    let biggest_chunk_file = folder(&clean)
        .0
        .keys()
        .filter(|k| k.contains("chunk="))
        .map(|k| std::fs::metadata(clean.join(k)).unwrap().len())
        .max()
        .unwrap();
    let assembled = std::fs::metadata(clean.join("designs.parquet")).unwrap().len();
    assert!(
        assembled > biggest_chunk_file + 1000,
        "{assembled} vs {biggest_chunk_file}"
    );
    // Fails in the first chunk, then (room for the chunks) in the assembly.
    for (k, limit) in [4096, biggest_chunk_file + 512].into_iter().enumerate() {
        let out = dir.path().join(format!("full{k}"));
        let (code, err) = sweep_with_file_limit(&file, &out, limit);
        assert_eq!(code, Some(1), "limit {limit}: {err}");
        assert!(
            err.contains("File too large") && !err.contains("panicked"),
            "{err}"
        );
        assert!(tmp_files(&out).is_empty(), "limit {limit}: {:?}", tmp_files(&out));
        assert!(!out.join("designs.parquet").exists());
        // What a kill during the assembly leaves; the resume removes it and finishes.
        std::fs::write(out.join("designs.parquet.tmp"), b"partial").unwrap();
        std::fs::create_dir_all(out.join("maps/chunk=000001")).unwrap();
        std::fs::write(out.join("maps/chunk=000001/part-0.parquet.tmp"), b"partial").unwrap();
        cpu_sweep_ok(&file, &out, &["--resume"]);
        assert!(tmp_files(&out).is_empty(), "{:?}", tmp_files(&out));
        assert_same_folder(&clean, &out);
    }
}

#[test]
fn d7_accel_dt_has_the_sweeps_bounds() {
    for dt in ["1e-300", "0.0005", "2", "NaN"] {
        let mut c = tcvt();
        c.args([
            "accel",
            "--dt",
            dt,
            "--backend",
            "cpu",
            "--no-plots",
            "--no-halving",
            "-o",
        ])
        .arg(std::env::temp_dir().join("tcvt-d7-never-written"));
        let t = Instant::now();
        let err = run_err(c);
        assert!(t.elapsed() < Duration::from_secs(60));
        assert!(
            err.contains("--dt") && err.contains("[0.001, 1] s"),
            "{dt}: {err}"
        );
    }
    let text = "[vehicle]\nlaunches = [\"paper_25s\"]\ndt = 1e-300\n";
    let e = tcvt::sweep::SweepSpec::parse(text, "dt.toml", None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("[0.001, 1] s"), "{e}");
}

#[test]
fn rerunning_a_finished_sweep_is_a_no_op() {
    let dir = tempfile::tempdir().unwrap();
    let file = setup(dir.path(), 2e7);
    let out = dir.path().join("out");
    cpu_sweep_ok(&file, &out, &["--chunk", "4"]);
    let mtime = |p: &str| std::fs::metadata(out.join(p)).unwrap().modified().unwrap();
    let before = (
        mtime("designs.parquet"),
        mtime("maps/chunk=000001/part-0.parquet"),
    );
    for extra in [&[][..], &["--resume"]] {
        let o = cpu_sweep_ok(&file, &out, extra);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains("already complete") && err.contains("nothing to do"),
            "{err}"
        );
    }
    assert_eq!(
        before,
        (
            mtime("designs.parquet"),
            mtime("maps/chunk=000001/part-0.parquet")
        )
    );
}
