//! Atomic file writes: a temp file in the target's directory, fsync, then rename over the target.
//! A failed write removes the temp file and leaves any previous file untouched; a successful one
//! removes the temp files an interrupted run left for the same file (`stale_temps`). Under
//! [`ReplacePolicy::OnlyCamsimFiles`] an existing file camsim did not write is never replaced.

use super::IoError;
use super::provenance::{ReplacePolicy, replace_policy, why_not_replaceable};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

static COUNTER: AtomicU64 = AtomicU64::new(0);

fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".to_owned());
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    path.with_file_name(format!(".{name}.tmp-{}-{n}", std::process::id()))
}

/// Write `path` atomically: `fill` writes the contents to a buffered temp file beside it, which
/// is then renamed onto `path`. If `fill` fails, the temp file is removed and `path` is not touched.
pub fn write_atomic<F>(path: &Path, fill: F) -> Result<(), IoError>
where
    F: FnOnce(&mut BufWriter<File>) -> Result<(), IoError>,
{
    let io_err = |source| IoError::Io {
        path: path.display().to_string(),
        source,
    };
    let tmp = temp_path(path);
    let result = (|| {
        let mut w = BufWriter::new(File::create(&tmp).map_err(io_err)?);
        fill(&mut w)?;
        let file = w.into_inner().map_err(|e| io_err(e.into_error()))?;
        file.sync_all().map_err(io_err)?;
        drop(file);
        refuse_foreign(path, &tmp)?;
        std::fs::rename(&tmp, path).map_err(io_err)
    })();
    match result {
        Ok(()) => super::stale_temps::remove_stale_temps(path),
        Err(_) => {
            let _ = std::fs::remove_file(&tmp);
        }
    }
    result
}

/// Under [`ReplacePolicy::OnlyCamsimFiles`], refuse to rename over a file camsim did not write.
fn refuse_foreign(path: &Path, tmp: &Path) -> Result<(), IoError> {
    if replace_policy() == ReplacePolicy::Always {
        return Ok(());
    }
    match why_not_replaceable(path, tmp) {
        None => Ok(()),
        Some(what) => Err(IoError::WouldReplace {
            path: path.display().to_string(),
            what,
        }),
    }
}

/// Write `bytes` to `path` atomically (see [`write_atomic`]).
pub fn write_bytes_atomic(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    write_atomic(path, |w| {
        w.write_all(bytes).map_err(|source| IoError::Io {
            path: path.display().to_string(),
            source,
        })
    })
}

/// Create `dir` and its parents if missing (the folder that atomic writes then fill).
pub fn create_dir_all(dir: &Path) -> Result<(), IoError> {
    std::fs::create_dir_all(dir).map_err(|source| IoError::Io {
        path: dir.display().to_string(),
        source,
    })
}
