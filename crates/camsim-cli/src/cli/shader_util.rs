//! Helpers shared by the shader subcommands (`hash`, `grain`, `post`).

use super::CliError;
use camsim::io::{create_dir_all, write_bytes_atomic};
use std::path::Path;

/// Write `text` to `path` atomically, creating the parent folder.
pub(crate) fn write_text(path: &Path, text: &str) -> Result<(), CliError> {
    let runtime = |e: camsim::io::IoError| CliError::Runtime(e.to_string());
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        create_dir_all(dir).map_err(runtime)?;
    }
    write_bytes_atomic(path, text.as_bytes()).map_err(runtime)
}
