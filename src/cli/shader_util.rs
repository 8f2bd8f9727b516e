//! Helpers shared by the shader subcommands (`hash`, `grain`, `post`).

use super::CliError;
use crate::io::write_atomic;
use std::io::Write;
use std::path::Path;

/// Write `text` to `path` atomically, creating the parent folder.
pub(crate) fn write_text(path: &Path, text: &str) -> Result<(), CliError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| CliError::Runtime(format!("{}: {e}", dir.display())))?;
    }
    write_atomic(path, |w| {
        w.write_all(text.as_bytes())
            .map_err(|e| crate::io::IoError::Io {
                path: path.display().to_string(),
                source: e,
            })
    })
    .map_err(|e| CliError::Runtime(e.to_string()))
}
