//! Running the built `camsim` binary as a user would, shared by the CLI tests.
#![allow(dead_code)]

use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

/// Run `camsim args`, feeding `stdin` (or nothing: stdin closed) and capturing both streams.
pub fn run(args: &[&str], stdin: Option<&str>) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_camsim"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("camsim runs");
    let mut pipe = child.stdin.take().unwrap();
    if let Some(text) = stdin {
        // The command may exit on bad flags before reading stdin: a broken pipe is fine.
        let _ = pipe.write_all(text.as_bytes());
    }
    drop(pipe);
    child.wait_with_output().expect("camsim exits")
}

/// The exit code (−1 if killed by a signal).
pub fn code(out: &Output) -> i32 {
    out.status.code().unwrap_or(-1)
}

/// Exit code, stdout and stderr of `camsim args`.
pub fn camsim_out_err(args: &[&str]) -> (i32, String, String) {
    let out = run(args, None);
    (
        code(&out),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Exit code and stdout followed by stderr of `camsim args`.
pub fn camsim_text(args: &[&str]) -> (i32, String) {
    let (code, out, err) = camsim_out_err(args);
    (code, out + &err)
}

/// `name` in a per-process temp folder for `tag` (created if missing).
pub fn tmp_in(tag: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("camsim_{tag}_{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// `camsim args` (fed `stdin`) refuses its input: exit code 2, and stderr contains `needle` (the
/// flag, field or line it names).
pub fn assert_rejects(args: &[&str], stdin: Option<&str>, needle: &str) {
    let out = run(args, stdin);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(code(&out), 2, "camsim {}: {err}", args.join(" "));
    assert!(
        err.contains(needle),
        "camsim {}: no `{needle}` in: {err}",
        args.join(" ")
    );
}

/// `oracle_polygon_near` at 16 × 12 px with its f-number divided by `aperture_scale` (the
/// judges' end-to-end scene: small, closed-form oracle, a polygon bokeh), written to
/// `tmp_in(group, name)`.
pub fn polygon_near_scene(group: &str, aperture_scale: f64, name: &str) -> PathBuf {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/scenes/oracle_polygon_near.json"
    );
    let mut j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    j["camera"]["resolution_px"] = serde_json::json!([16, 12]);
    let f = j["camera"]["f_number"].as_f64().unwrap();
    j["camera"]["f_number"] = serde_json::json!(f / aperture_scale);
    let p = tmp_in(group, name);
    std::fs::write(&p, j.to_string()).unwrap();
    p
}
