//! Whether an output path lands on an input file: the guard behind "no command ever overwrites
//! one of its inputs". The atomic writer renames its temp file over the target, so an output
//! that resolves to an input would silently replace it.

use std::path::{Path, PathBuf};

/// `path` with symlinks and `..` resolved: the file itself if it exists, else its resolved
/// parent joined with its name (an output usually does not exist yet).
fn resolved(path: &Path) -> Option<PathBuf> {
    if let Ok(p) = path.canonicalize() {
        return Some(p);
    }
    let name = path.file_name()?;
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    parent.canonicalize().ok().map(|p| p.join(name))
}

/// Whether `a` and `b` name the same file: on Unix, when both exist, the same device and inode
/// (which also catches hard links and symlinks); otherwise the same resolved path.
#[must_use]
pub(crate) fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
    }
    matches!((resolved(a), resolved(b)), (Some(x), Some(y)) if x == y)
}

/// The first of `inputs` that writing `output` would overwrite, if any.
#[must_use]
pub fn overwritten_input<'a>(output: &Path, inputs: &[&'a Path]) -> Option<&'a Path> {
    inputs.iter().copied().find(|i| same_file(output, i))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_output_is_caught_through_a_symlink_a_dot_dot_and_a_hard_link() {
        let dir = std::env::temp_dir().join(format!("camsim-paths-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        let input = dir.join("scene.json");
        std::fs::write(&input, "{}").unwrap();
        let inputs = [input.as_path()];
        assert!(overwritten_input(&input, &inputs).is_some());
        assert!(overwritten_input(&dir.join("sub/../scene.json"), &inputs).is_some());
        #[cfg(unix)]
        {
            let link = dir.join("link.json");
            let _ = std::fs::remove_file(&link);
            std::os::unix::fs::symlink(&input, &link).unwrap();
            assert!(overwritten_input(&link, &inputs).is_some());
            let hard = dir.join("hard.json");
            let _ = std::fs::remove_file(&hard);
            std::fs::hard_link(&input, &hard).unwrap();
            assert!(overwritten_input(&hard, &inputs).is_some());
        }
        // Power twin: a sibling that does not exist yet, and one that does, are not the input.
        assert!(overwritten_input(&dir.join("scene.exr.json"), &inputs).is_none());
        std::fs::write(dir.join("other.json"), "{}").unwrap();
        assert!(overwritten_input(&dir.join("other.json"), &inputs).is_none());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
