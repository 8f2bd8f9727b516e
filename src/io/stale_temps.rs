//! Removing the temp files that an interrupted camsim left beside its outputs. The atomic writer
//! names its temp file `.NAME.tmp-PID-N` (process id, per-process counter) beside `NAME`; a kill
//! between creating it and the rename leaves it there. When a later run has written `NAME` whole,
//! it removes such files for that `NAME` only, and only if they are regular files (not links or
//! folders) whose writer is gone: its process is not alive, or the file is older than
//! [`STALE_AGE`] (the pid may since have been reused). Nothing else is ever touched.
//!
//! A folder is listed once per process (the first write into it), so writing many files into one
//! folder stays linear; a temp file that a concurrent process leaves after that listing is left
//! for the next run.

use std::collections::HashMap;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, SystemTime};

/// A temp file older than this is stale even if a process of its pid is alive: no single write
/// of camsim's takes a day, so that process is another one that reused the pid.
pub(crate) const STALE_AGE: Duration = Duration::from_secs(24 * 3600);

/// Per folder: the temp-named files found when it was first listed, by the output they belong to.
type Listing = HashMap<OsString, Vec<(PathBuf, u32)>>;

static LISTINGS: Mutex<Option<HashMap<PathBuf, Listing>>> = Mutex::new(None);

/// `NAME` and the pid if `file_name` is exactly `.NAME.tmp-PID-N` (decimal PID and N).
pub(crate) fn parse_temp_name(file_name: &str) -> Option<(&str, u32)> {
    let (rest, n) = file_name.rsplit_once('-')?;
    let (rest, pid) = rest.rsplit_once('-')?;
    let name = rest.strip_prefix('.')?.strip_suffix(".tmp")?;
    let decimal = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    if name.is_empty() || !decimal(n) || !decimal(pid) {
        return None;
    }
    Some((name, pid.parse().ok()?))
}

fn list(dir: &Path) -> Listing {
    let mut out = Listing::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return out;
    };
    for e in entries.flatten() {
        let file_name = e.file_name();
        if let Some((name, pid)) = file_name.to_str().and_then(parse_temp_name) {
            out.entry(OsString::from(name))
                .or_default()
                .push((e.path(), pid));
        }
    }
    out
}

/// Whether a process with this pid exists (on non-Unix: assumed alive, so only age counts).
fn process_alive(pid: u32) -> bool {
    #[cfg(unix)]
    {
        let Ok(pid) = libc::pid_t::try_from(pid) else {
            return false;
        };
        // Signal 0 checks existence only; EPERM means it exists under another user.
        // SAFETY: kill with signal 0 sends nothing and has no memory effects.
        let r = unsafe { libc::kill(pid, 0) };
        r == 0 || std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM)
    }
    #[cfg(not(unix))]
    {
        let _ = pid;
        true
    }
}

/// Whether the temp file at `path`, written by `pid`, is stale (see the module docs).
fn is_stale(path: &Path, pid: u32, now: SystemTime) -> bool {
    let Ok(meta) = std::fs::symlink_metadata(path) else {
        return false;
    };
    if !meta.file_type().is_file() || pid == std::process::id() {
        return false;
    }
    let old = meta
        .modified()
        .ok()
        .and_then(|m| now.duration_since(m).ok())
        .is_some_and(|age| age > STALE_AGE);
    old || !process_alive(pid)
}

/// Remove the stale temp files of the output `path` (which has just been written whole).
/// Best effort: a file that cannot be removed is left.
pub(crate) fn remove_stale_temps(path: &Path) {
    let (Some(dir), Some(name)) = (path.parent(), path.file_name()) else {
        return;
    };
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    let candidates = {
        let mut guard = LISTINGS.lock().unwrap_or_else(|e| e.into_inner());
        let listings = guard.get_or_insert_with(HashMap::new);
        let listing = listings
            .entry(dir.to_path_buf())
            .or_insert_with(|| list(dir));
        listing.remove(name).unwrap_or_default()
    };
    let now = SystemTime::now();
    for (temp, pid) in candidates {
        if is_stale(&temp, pid, now) {
            let _ = std::fs::remove_file(&temp);
        }
    }
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;
    use crate::io::write_bytes_atomic;

    fn scratch(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("camsim-stale-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// A pid that no process has: one of a child that has exited and been reaped.
    fn dead_pid() -> u32 {
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let pid = child.id();
        child.wait().unwrap();
        assert!(!process_alive(pid), "pid {pid} reused at once");
        pid
    }

    #[test]
    fn only_the_exact_temp_pattern_parses() {
        assert_eq!(parse_temp_name(".r.exr.tmp-123-4"), Some(("r.exr", 123)));
        assert_eq!(parse_temp_name(".a.tmp-b.tmp-7-0"), Some(("a.tmp-b", 7)));
        for not_ours in [
            "r.exr.tmp-123-4",
            ".r.exr.tmp-123-",
            ".r.exr.tmp--4",
            ".r.exr.tmp-12a-4",
            ".r.exr.tmp-123-4x",
            ".r.exr.tmp-123",
            "..tmp-1-2",
            ".r.exr.temp-1-2",
            ".r.exr.tmp-99999999999-1",
        ] {
            assert_eq!(parse_temp_name(not_ours), None, "{not_ours}");
        }
    }

    #[test]
    fn a_rewrite_removes_only_its_own_outputs_stale_temp_files() {
        let d = scratch("rewrite");
        let dead = dead_pid();
        let me = std::process::id();
        let old = SystemTime::now() - STALE_AGE - Duration::from_secs(60);
        let put = |name: &str| {
            let p = d.join(name);
            std::fs::write(&p, b"partial").unwrap();
            p
        };
        let stale_dead = put(&format!(".out.exr.tmp-{dead}-3"));
        // A live pid (this process's parent) but a day old: the pid was reused.
        let parent = std::os::unix::process::parent_id();
        let stale_old = put(&format!(".out.exr.tmp-{parent}-0"));
        std::fs::File::options()
            .write(true)
            .open(&stale_old)
            .unwrap()
            .set_modified(old)
            .unwrap();
        let keep = [
            put(&format!(".out.exr.tmp-{parent}-1")), // live writer, recent
            // This process's own (a counter its writer never reaches: a small one could be the
            // very temp file the write below creates and renames, in a process of many tests).
            put(&format!(".out.exr.tmp-{me}-999999999")),
            put(&format!(".other.exr.tmp-{dead}-3")), // another output
            put(&format!("out.exr.tmp-{dead}-3")),    // not the pattern (no dot)
            put(&format!(".out.exr.tmp-{dead}-3.bak")),
            put("out.exr.bak"),
        ];
        let dir_named_like_a_temp = d.join(format!(".out.exr.tmp-{dead}-5"));
        std::fs::create_dir(&dir_named_like_a_temp).unwrap();
        #[cfg(unix)]
        let link = {
            let l = d.join(format!(".out.exr.tmp-{dead}-6"));
            std::os::unix::fs::symlink(&keep[5], &l).unwrap();
            l
        };
        write_bytes_atomic(&d.join("out.exr"), b"whole").unwrap();
        assert_eq!(std::fs::read(d.join("out.exr")).unwrap(), b"whole");
        assert!(!stale_dead.exists(), "the dead writer's temp file is left");
        assert!(!stale_old.exists(), "the day-old temp file is left");
        for k in &keep {
            assert!(k.exists(), "{} was removed", k.display());
        }
        assert!(dir_named_like_a_temp.is_dir());
        #[cfg(unix)]
        assert!(
            std::fs::symlink_metadata(&link).is_ok(),
            "the link was removed"
        );
        let _ = std::fs::remove_dir_all(&d);
    }
}
