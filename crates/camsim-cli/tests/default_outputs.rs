//! No command writes into the working directory or over a committed result unless told to
//! (issue 26): `render` and `hash table` need `--out`; `validate`'s default output is
//! `validation/out/` (git-ignored) of its data root, not of the working directory.

use std::path::{Path, PathBuf};
use std::process::Command;

fn tempdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("camsim-defaults-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Exit code and stderr of `camsim args` run in `cwd`.
fn camsim_in(cwd: &Path, args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_camsim"))
        .args(args)
        .current_dir(cwd)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn is_empty(dir: &Path) -> bool {
    std::fs::read_dir(dir).unwrap().next().is_none()
}

#[test]
fn render_and_hash_table_need_out_and_write_nothing_without_it() {
    let cwd = tempdir("out");
    for args in [
        &["render", "--quiet"][..],
        &["hash", "table", "--size", "reduced"],
    ] {
        let (code, err) = camsim_in(&cwd, args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains("--out"), "{args:?}: {err}");
    }
    assert!(
        is_empty(&cwd),
        "something was written into the working directory"
    );
    std::fs::remove_dir_all(&cwd).unwrap();
}

#[test]
fn validate_writes_under_its_data_root_not_the_working_directory() {
    let (cwd, root) = (tempdir("cwd"), tempdir("root"));
    // The optics group reads no stored data, so any folder serves as its root.
    let (code, err) = camsim_in(
        &cwd,
        &[
            "validate",
            "--group",
            "optics",
            "--data-root",
            root.to_str().unwrap(),
        ],
    );
    assert_eq!(code, 0, "{err}");
    assert!(is_empty(&cwd), "validate wrote into the working directory");
    assert!(root.join("validation/out/report.json").is_file());
    std::fs::remove_dir_all(&cwd).unwrap();
    std::fs::remove_dir_all(&root).unwrap();
}
