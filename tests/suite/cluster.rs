//! Sweeps on a cluster's own scheduler: `--shard auto` under each array-job convention
//! (Slurm, Kubernetes Indexed Jobs, AWS Batch), N processes with the environment a
//! scheduler would set, then `tcvt collect`, which must equal the one-machine run row for
//! row; collect refuses a missing or foreign shard by name; a finished shard's rerun is a
//! no-op. And progress on stderr: a bar on a terminal, lines in a log, nothing with --quiet.

use crate::common;

use common::*;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

// With a short launch so launches/ is sharded and collected too; 8 designs in chunks of 2
// → 4 chunks over 3 shards (one shard gets two).
const SWEEP: &str = r#"
name = "cluster"
[vehicle]
launches = ["full_load_100kmh"]
dt = 1.0
[axes]
"geometry.half_cone_angle_deg" = [55.0, 65.0]
"cam.preload" = [0.0, 300.0]
placement = ["none", "p3_driveshaft"]
[grid]
theta_deg = [-20.0, 20.0]
input_torque = [30.0]
input_speed_rpm = [2000.0]
"#;

const SCHEDULER_VARS: &[&str] = &[
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_MIN",
    "SLURM_ARRAY_TASK_MAX",
    "SLURM_ARRAY_TASK_STEP",
    "SLURM_ARRAY_TASK_COUNT",
    "SLURM_ARRAY_JOB_ID",
    "JOB_COMPLETION_INDEX",
    "AWS_BATCH_JOB_ARRAY_INDEX",
    "AWS_BATCH_JOB_ARRAY_SIZE",
];

/// `tcvt sweep FILE -o OUT --backend cpu --chunk 2 --shard auto EXTRA` with exactly `env`
/// of the schedulers' variables.
fn task(file: &Path, out: &Path, env: &[(&str, String)], extra: &[&str]) -> Command {
    let mut c = cpu_sweep(file, out, &["--chunk", "2", "--shard", "auto"]);
    c.args(extra);
    for v in SCHEDULER_VARS {
        c.env_remove(v);
    }
    for (k, v) in env {
        c.env(k, v);
    }
    c
}

/// Run the tasks at once (as an array job does) and insist each succeeds; their stderr.
fn run_all(tasks: Vec<Command>) -> Vec<String> {
    let children: Vec<_> = tasks
        .into_iter()
        .map(|mut c| c.stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap())
        .collect();
    children
        .into_iter()
        .map(|ch| {
            let o = ch.wait_with_output().unwrap();
            let err = String::from_utf8_lossy(&o.stderr).into_owned();
            assert!(o.status.success(), "{err}");
            err
        })
        .collect()
}

fn collect_ok(out: &Path, dirs: &[PathBuf]) -> String {
    let mut c = tcvt();
    c.arg("collect").arg(out).args(dirs);
    String::from_utf8_lossy(&run_ok(c).stderr).into_owned()
}

fn collect_err(out: &Path, dirs: &[PathBuf]) -> String {
    let mut c = tcvt();
    c.arg("collect").arg(out).args(dirs);
    run_err(c)
}

#[test]
fn each_scheduler_convention_collected_equals_the_one_machine_run() {
    let dir = tempfile::tempdir().unwrap();
    let file = write_sweep(dir.path(), "cluster.toml", SWEEP);
    let whole = dir.path().join("whole");
    cpu_sweep_ok(&file, &whole, &["--chunk", "2"]);

    // Slurm: `sbatch --array=10-12`, one folder per task.
    let slurm: Vec<PathBuf> = (10..=12)
        .map(|id| dir.path().join(format!("slurm/task-{id}")))
        .collect();
    let tasks = slurm
        .iter()
        .zip(10..=12)
        .map(|(o, id)| {
            let env = [
                ("SLURM_ARRAY_TASK_ID", id.to_string()),
                ("SLURM_ARRAY_TASK_MIN", "10".into()),
                ("SLURM_ARRAY_TASK_MAX", "12".into()),
                ("SLURM_ARRAY_TASK_COUNT", "3".into()),
                ("SLURM_ARRAY_JOB_ID", "4242".into()),
            ];
            task(&file, o, &env, &[])
        })
        .collect();
    let errs = run_all(tasks);
    for (k, e) in errs.iter().enumerate() {
        assert!(
            e.contains(&format!(
                "--shard auto: shard {}/3 from Slurm: SLURM_ARRAY_TASK_ID={}",
                k + 1,
                k + 10
            )),
            "{e}"
        );
    }
    let out = dir.path().join("slurm/collected");
    collect_ok(&out, &slurm);
    assert_same_folder(&whole, &out);

    // Kubernetes Indexed Job (completions 3): every pod into one shared volume.
    let shared = dir.path().join("k8s/shared");
    let tasks = (0..3)
        .map(|i| {
            task(
                &file,
                &shared,
                &[("JOB_COMPLETION_INDEX", i.to_string())],
                &["--shards", "3"],
            )
        })
        .collect();
    let errs = run_all(tasks);
    for (i, e) in errs.iter().enumerate() {
        assert!(
            e.contains(&format!(
                "shard {}/3 from Kubernetes Indexed Job: JOB_COMPLETION_INDEX={i}",
                i + 1
            )),
            "{e}"
        );
    }
    let out = dir.path().join("k8s/collected");
    collect_ok(&out, std::slice::from_ref(&shared));
    assert_same_folder(&whole, &out);

    // AWS Batch array job of size 3, one folder per child job.
    let aws: Vec<PathBuf> = (0..3).map(|i| dir.path().join(format!("aws/{i}"))).collect();
    let tasks = aws
        .iter()
        .enumerate()
        .map(|(i, o)| {
            let env = [
                ("AWS_BATCH_JOB_ARRAY_INDEX", i.to_string()),
                ("AWS_BATCH_JOB_ARRAY_SIZE", "3".into()),
            ];
            task(&file, o, &env, &[])
        })
        .collect();
    let errs = run_all(tasks);
    for (i, e) in errs.iter().enumerate() {
        assert!(e.contains(&format!("shard {}/3 from AWS Batch", i + 1)), "{e}");
    }
    let out = dir.path().join("aws/collected");
    collect_ok(&out, &aws);
    assert_same_folder(&whole, &out);
    // A second collect is a no-op.
    assert!(collect_ok(&out, &aws).contains("nothing to do"));

    // Without any scheduler variable, auto says what it looked for.
    let err = run_err(task(&file, &dir.path().join("none"), &[], &[]));
    assert!(
        err.contains("SLURM_ARRAY_TASK_ID") && err.contains("JOB_COMPLETION_INDEX"),
        "{err}"
    );
}

#[test]
fn collect_refuses_missing_foreign_and_unfinished_shards_and_reruns_are_no_ops() {
    let dir = tempfile::tempdir().unwrap();
    let file = write_sweep(dir.path(), "cluster.toml", SWEEP);
    let shards: Vec<PathBuf> = (1..=3).map(|k| dir.path().join(format!("s{k}"))).collect();
    for (k, o) in shards.iter().enumerate() {
        cpu_sweep_ok(&file, o, &["--chunk", "2", "--shard", &format!("{}/3", k + 1)]);
    }
    // A finished shard's rerun (a requeued array task): nothing is rewritten.
    let part = shards[1].join("maps/chunk=000001/part-0.parquet");
    let before = std::fs::metadata(&part).unwrap().modified().unwrap();
    let o = cpu_sweep_ok(&file, &shards[1], &["--chunk", "2", "--shard", "2/3"]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("already complete"));
    assert_eq!(std::fs::metadata(&part).unwrap().modified().unwrap(), before);

    // Missing shard 2/3.
    let out = dir.path().join("out");
    let err = collect_err(&out, &[shards[0].clone(), shards[2].clone()]);
    assert!(
        err.contains("shard 2/3") && err.contains("_SUCCESS-shard-2-of-3") && err.contains("missing"),
        "{err}"
    );
    assert!(!out.join("designs.parquet").exists());

    // A shard of another sweep (one axis value changed).
    let other = write_sweep(dir.path(), "other.toml", &SWEEP.replace("300.0", "400.0"));
    let foreign = dir.path().join("foreign2");
    cpu_sweep_ok(&other, &foreign, &["--chunk", "2", "--shard", "2/3"]);
    let err = collect_err(&out, &[shards[0].clone(), foreign.clone(), shards[2].clone()]);
    assert!(
        err.contains("foreign2")
            && err.contains("another sweep")
            && err.contains("sweep file's text changed"),
        "{err}"
    );

    // A shard that has not finished (no success manifest).
    std::fs::remove_file(shards[2].join("_SUCCESS-shard-3-of-3")).unwrap();
    let err = collect_err(&out, &shards);
    assert!(err.contains("s3") && err.contains("has not finished"), "{err}");
    // Its rerun with --resume completes it (its chunks are complete: only the marker).
    cpu_sweep_ok(&file, &shards[2], &["--shard", "3/3", "--resume"]);
    collect_ok(&out, &shards);
    assert_eq!(rows(&out.join("designs.parquet")), 8);
}

// --- progress -------------------------------------------------------------------------

#[test]
fn progress_lines_in_a_log_and_nothing_with_quiet() {
    let dir = tempfile::tempdir().unwrap();
    let file = write_sweep(dir.path(), "cluster.toml", SWEEP);
    let o = cpu_sweep_ok(&file, &dir.path().join("a"), &["--chunk", "2"]);
    let err = String::from_utf8_lossy(&o.stderr);
    let last = err
        .lines()
        .find(|l| l.starts_with("tcvt sweep: chunk 4/4"))
        .unwrap_or_else(|| panic!("{err}"));
    for part in ["designs 8/8", "designs/s", "solves/s", "ETA done"] {
        assert!(last.contains(part), "{last}");
    }
    assert!(
        !err.contains('\r') && !err.contains('\x1b'),
        "no terminal codes in a log: {err:?}"
    );
    let o = cpu_sweep_ok(&file, &dir.path().join("b"), &["--chunk", "2", "--quiet"]);
    assert!(o.stderr.is_empty(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// A pseudo-terminal: (master, the slave's path).
fn openpty() -> (std::fs::File, PathBuf) {
    use std::os::fd::FromRawFd;
    // SAFETY: plain libc calls on a descriptor we own; ptsname_r writes within buf.
    unsafe {
        let m = libc::posix_openpt(libc::O_RDWR | libc::O_NOCTTY);
        assert!(m >= 0, "posix_openpt");
        assert_eq!(libc::grantpt(m), 0);
        assert_eq!(libc::unlockpt(m), 0);
        let mut buf = [0 as libc::c_char; 128];
        assert_eq!(libc::ptsname_r(m, buf.as_mut_ptr(), buf.len()), 0);
        let name = std::ffi::CStr::from_ptr(buf.as_ptr())
            .to_string_lossy()
            .into_owned();
        (std::fs::File::from_raw_fd(m), PathBuf::from(name))
    }
}

#[test]
fn progress_bar_on_a_terminal() {
    use std::io::Read;
    let dir = tempfile::tempdir().unwrap();
    let file = write_sweep(dir.path(), "cluster.toml", SWEEP);
    let (mut master, slave) = openpty();
    let tty = std::fs::File::options()
        .read(true)
        .write(true)
        .open(&slave)
        .unwrap();
    let mut c = cpu_sweep(&file, &dir.path().join("a"), &["--chunk", "2"]);
    c.stdout(Stdio::null()).stderr(tty);
    let mut child = c.spawn().unwrap();
    drop(c); // our copy of the slave: the master reads EOF (EIO) once the child exits
    let reader = std::thread::spawn(move || {
        let mut seen = Vec::new();
        let mut buf = [0u8; 4096];
        while let Ok(n) = master.read(&mut buf) {
            if n == 0 {
                break;
            }
            seen.extend_from_slice(&buf[..n]);
        }
        String::from_utf8_lossy(&seen).into_owned()
    });
    assert!(child.wait().unwrap().success());
    let screen = reader.join().unwrap();
    assert!(
        screen.contains("\r\x1b[2K["),
        "a bar redrawn in place: {screen:?}"
    );
    for part in ["designs/s", "solves/s", "ETA", "chunk 4/4"] {
        assert!(screen.contains(part), "{part}: {screen:?}");
    }
}
