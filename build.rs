//! Fixes the git revision of the source tree at compile time (`CAMSIM_GIT_REVISION`, read by
//! `io::git_revision`), so a binary reports the commit it was built from wherever it runs, without
//! running git. A build outside a git checkout (a crate tarball) may set `CAMSIM_GIT_REVISION`
//! itself; otherwise the revision is unknown.

use std::path::{Path, PathBuf};
use std::process::Command;

fn git(dir: &Path, args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .arg("-C")
        .arg(dir)
        .args(args)
        .output()
        .ok()?;
    let s = String::from_utf8_lossy(&out.stdout).trim().to_owned();
    (out.status.success() && !s.is_empty()).then_some(s)
}

fn main() {
    println!("cargo:rerun-if-env-changed=CAMSIM_GIT_REVISION");
    if std::env::var_os("CAMSIM_GIT_REVISION").is_some() {
        return;
    }
    let dir = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    let Some(rev) = git(&dir, &["rev-parse", "HEAD"]) else {
        return;
    };
    println!("cargo:rustc-env=CAMSIM_GIT_REVISION={rev}");
    // Rebuild when HEAD moves: a commit or checkout rewrites HEAD, the branch's ref or packed-refs.
    let path = |rel: &str| {
        git(
            &dir,
            &["rev-parse", "--path-format=absolute", "--git-path", rel],
        )
    };
    let mut watched = vec!["HEAD".to_owned(), "packed-refs".to_owned()];
    if let Some(r) = git(&dir, &["symbolic-ref", "-q", "HEAD"]) {
        watched.push(r);
    }
    for rel in watched {
        // A missing path would rerun this script on every build.
        if let Some(p) = path(&rel).filter(|p| Path::new(p).exists()) {
            println!("cargo:rerun-if-changed={p}");
        }
    }
}
