//! One writer per shard of a sweep folder: `DIR/.tcvt-lock-K-of-N`, held with `flock` for
//! the whole run and removed at its end.
//!
//! A run refuses to start while another live run holds a lock whose chunks may overlap its
//! own (every pair except different shards of the same count). The kernel drops a `flock`
//! when its process dies, so a lock file left by a killed run (SIGKILL, a second Ctrl-C,
//! a crashed node) is recognised as stale and taken over, saying so. On a file system
//! without `flock` the lock falls back to the recorded process: a dead PID on this host
//! is stale; a lock from another host is honoured (its message says which file to delete
//! if that run is gone).

use super::layout::Shard;
use super::runner::SweepError;
use serde::{Deserialize, Serialize};
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, Write};
use std::os::unix::fs::MetadataExt;
use std::os::unix::io::AsRawFd;
use std::path::{Path, PathBuf};

const PREFIX: &str = ".tcvt-lock-";

/// Who holds a lock (the file's contents).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Holder {
    pub pid: u32,
    pub host: String,
    pub shard: String,
    /// Seconds since the Unix epoch when the lock was taken.
    pub since_unix_s: u64,
}

impl std::fmt::Display for Holder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "pid {} on host {}, shard {}", self.pid, self.host, self.shard)
    }
}

/// The lock of one shard on one folder; released (and its file removed) on drop.
#[derive(Debug)]
pub struct FolderLock {
    path: PathBuf,
    _file: File,
}

/// The host name (`gethostname`), or "unknown".
pub fn hostname() -> String {
    let mut buf = [0u8; 256];
    // SAFETY: buf is writable for its length; gethostname NUL-terminates within it.
    let r = unsafe { libc::gethostname(buf.as_mut_ptr() as *mut libc::c_char, buf.len()) };
    if r != 0 {
        return "unknown".into();
    }
    let n = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
    String::from_utf8_lossy(&buf[..n]).into_owned()
}

/// Whether process `pid` exists on this host.
pub fn pid_alive(pid: u32) -> bool {
    if pid == 0 || pid > i32::MAX as u32 {
        return false;
    }
    // SAFETY: signal 0 only checks for existence and permission.
    let r = unsafe { libc::kill(pid as libc::pid_t, 0) };
    r == 0 || std::io::Error::last_os_error().raw_os_error() != Some(libc::ESRCH)
}

enum Try {
    Locked,
    Busy,
    /// flock is not available on this file system.
    Unsupported,
}

fn try_flock(f: &File) -> std::io::Result<Try> {
    // SAFETY: a valid open descriptor.
    let r = unsafe { libc::flock(f.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) };
    if r == 0 {
        return Ok(Try::Locked);
    }
    let e = std::io::Error::last_os_error();
    match e.raw_os_error() {
        Some(libc::EWOULDBLOCK) => Ok(Try::Busy),
        Some(libc::ENOLCK) | Some(libc::EOPNOTSUPP) | Some(libc::EINVAL) => Ok(Try::Unsupported),
        _ => Err(e),
    }
}

fn read_holder(f: &mut File) -> Option<Holder> {
    let mut s = String::new();
    f.rewind().ok()?;
    f.read_to_string(&mut s).ok()?;
    serde_json::from_str(&s).ok()
}

/// Whether the holder recorded in a lock file that cannot be flocked still runs.
fn holder_alive(h: &Option<Holder>, host: &str) -> bool {
    match h {
        Some(h) if h.host == host => h.pid != std::process::id() && pid_alive(h.pid),
        Some(_) => true,
        None => false,
    }
}

fn locked_error(path: &Path, holder: Option<Holder>, host: &str) -> SweepError {
    let who = holder
        .as_ref()
        .map_or("another tcvt sweep".to_string(), |h| h.to_string());
    let hint = match &holder {
        Some(h) if h.host != host => format!(
            "; if that run is dead (it was on another host, so tcvt cannot check), delete {}",
            path.display()
        ),
        _ => String::new(),
    };
    SweepError::Locked {
        path: path.to_path_buf(),
        message: format!(
            "the folder is being written by {who}; wait for it to finish, or use another folder{hint}"
        ),
    }
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> SweepError + '_ {
    move |e| SweepError::Io {
        path: path.to_path_buf(),
        source: e,
    }
}

impl FolderLock {
    /// Take shard `shard`'s lock on `dir` (which must exist). `note` receives what a
    /// reader of stderr should know (a stale lock taken over).
    pub fn acquire(dir: &Path, shard: Shard, note: &mut dyn FnMut(String)) -> Result<FolderLock, SweepError> {
        let host = hostname();
        let path = dir.join(format!("{PREFIX}{}", shard.file_tag()));
        let me = Holder {
            pid: std::process::id(),
            host: host.clone(),
            shard: shard.to_string(),
            since_unix_s: std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs()),
        };
        let mut file = loop {
            let mut f = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(io(&path))?;
            let previous = read_holder(&mut f);
            match try_flock(&f).map_err(io(&path))? {
                Try::Busy => return Err(locked_error(&path, previous, &host)),
                Try::Unsupported if holder_alive(&previous, &host) => {
                    return Err(locked_error(&path, previous, &host))
                }
                Try::Locked | Try::Unsupported => {}
            }
            // The file may have been removed (released) between open and flock: then this
            // descriptor locks an orphan; start again on the path's file.
            let same = match (f.metadata(), std::fs::metadata(&path)) {
                (Ok(a), Ok(b)) => a.ino() == b.ino() && a.dev() == b.dev(),
                _ => false,
            };
            if !same {
                continue;
            }
            // Re-read under the lock: what a dead holder left.
            if let Some(h) = read_holder(&mut f) {
                note(format!(
                    "taking over the stale lock {} of {h} (that run is no longer running)",
                    path.display()
                ));
            }
            break f;
        };
        file.set_len(0).map_err(io(&path))?;
        file.rewind().map_err(io(&path))?;
        file.write_all(serde_json::to_string(&me).expect("plain data").as_bytes())
            .map_err(io(&path))?;
        file.flush().map_err(io(&path))?;
        let lock = FolderLock { path, _file: file };
        // Other shards' locks whose chunks may overlap ours.
        let entries = std::fs::read_dir(dir).map_err(io(dir))?;
        for e in entries {
            let e = e.map_err(io(dir))?;
            let name = e.file_name().to_string_lossy().into_owned();
            let Some(tag) = name.strip_prefix(PREFIX) else {
                continue;
            };
            let other_path = e.path();
            if other_path == lock.path {
                continue;
            }
            if Shard::from_file_tag(tag).is_some_and(|o| o.disjoint(&shard)) {
                continue;
            }
            let Ok(mut f) = OpenOptions::new().read(true).write(true).open(&other_path) else {
                continue; // released meanwhile
            };
            let holder = read_holder(&mut f);
            match try_flock(&f).map_err(io(&other_path))? {
                Try::Busy => return Err(locked_error(&other_path, holder, &host)),
                Try::Unsupported if holder_alive(&holder, &host) => {
                    return Err(locked_error(&other_path, holder, &host))
                }
                Try::Locked | Try::Unsupported => {
                    // Nobody holds it: a stale lock of an overlapping shard.
                    let who = holder.map_or("an unknown run".into(), |h| h.to_string());
                    note(format!(
                        "removing the stale lock {} of {who} (that run is no longer running)",
                        other_path.display()
                    ));
                    let _ = std::fs::remove_file(&other_path);
                }
            }
        }
        Ok(lock)
    }

    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for FolderLock {
    /// Remove the file while still holding the lock, so nobody locks an orphan unseen.
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn second_writer_refused_disjoint_shards_allowed_stale_taken_over() {
        let dir = tempfile::tempdir().unwrap();
        let mut notes = Vec::new();
        let mut note = |s: String| notes.push(s);
        let a = FolderLock::acquire(dir.path(), "1/2".parse().unwrap(), &mut note).unwrap();
        // flock locks belong to the open file description: a second open in this process
        // conflicts just as another process would.
        let e = FolderLock::acquire(dir.path(), "1/2".parse().unwrap(), &mut note).unwrap_err();
        assert!(e.to_string().contains("being written by pid"), "{e}");
        let e = FolderLock::acquire(dir.path(), Shard::default(), &mut note).unwrap_err();
        assert!(e.to_string().contains("shard 1/2"), "{e}");
        let b = FolderLock::acquire(dir.path(), "2/2".parse().unwrap(), &mut note).unwrap();
        drop((a, b));
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "locks removed");
        // A lock file nobody holds, left by a dead process.
        let dead = Holder {
            pid: 999_999_999,
            host: hostname(),
            shard: "1/1".into(),
            since_unix_s: 0,
        };
        std::fs::write(
            dir.path().join(".tcvt-lock-1-of-1"),
            serde_json::to_string(&dead).unwrap(),
        )
        .unwrap();
        let c = FolderLock::acquire(dir.path(), Shard::default(), &mut note).unwrap();
        drop(c);
        assert!(
            notes
                .iter()
                .any(|n| n.contains("stale") && n.contains("999999999")),
            "{notes:?}"
        );
    }
}
