//! `camsim dataset build | merge | verify` end to end: kill and resume, injected I/O failures,
//! shards merged equal to an unsharded build (bitwise, whatever the thread count), verification
//! of corrupted, truncated, deleted, extra and silently swapped files, and bad specs.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

/// 8 tiny items: generator layers, two f-numbers, random focus; every output kind. Static and
/// coarse (the oracle's cost; motion is tested in `dataset::generator`).
pub(crate) const SPEC: &str = r#"{
  "format_version": 1, "name": "test-tiny", "seed": 9, "items": 8,
  "base_scene": {
    "camera": {"resolution_px": [10, 6], "sensor_width_mm": 24, "focal_length_mm": 50,
      "f_number": 2, "focus_distance_m": 2,
      "aperture": {"shape": "polygon", "blades": 5, "rotation_deg": 0},
      "shutter": {"open_s": 0, "close_s": 0.02}},
    "background": [0.02, 0.02, 0.03],
    "render": {"spp": 4}},
  "sweep": {"camera.f_number": [1.4, 4]},
  "random": {"camera.focus_distance_m": {"log_uniform": [1.5, 3]}},
  "generator": {"layers": [1, 2], "depth_over_focus": [0.6, 1.7], "size_over_view": [0.2, 0.6],
    "radiance": [0.05, 1], "checker_probability": 0.3, "checker_cell_over_size": [0.3, 0.5]},
  "outputs": {"oracle": true, "oracle_tolerance": 1e-2, "pinhole": true, "defocus": true}
}"#;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("camsim_dataset_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn spec_file(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("spec.json");
    std::fs::write(&p, text).unwrap();
    p
}

fn camsim(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_camsim"));
    c.args(args).env_remove("CAMSIM_DATASET_FAULT");
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("camsim runs")
}

fn text(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr)
}

fn build(spec: &Path, out: &Path, extra: &[&str], env: &[(&str, &str)]) -> Output {
    let mut args = vec![
        "dataset",
        "build",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    args.extend_from_slice(extra);
    camsim(&args, env)
}

/// Every file under `dir`, relative path → bytes.
fn tree(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(d: &Path, rel: &str, out: &mut BTreeMap<String, Vec<u8>>) {
        for e in std::fs::read_dir(d).unwrap() {
            let e = e.unwrap();
            let name = e.file_name().to_string_lossy().into_owned();
            let r = if rel.is_empty() {
                name
            } else {
                format!("{rel}/{name}")
            };
            if e.file_type().unwrap().is_dir() {
                walk(&e.path(), &r, out);
            } else {
                out.insert(r, std::fs::read(e.path()).unwrap());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, "", &mut out);
    out
}

fn assert_same_tree(a: &Path, b: &Path) {
    let (ta, tb) = (tree(a), tree(b));
    let names = |t: &BTreeMap<String, Vec<u8>>| t.keys().cloned().collect::<Vec<_>>();
    assert_eq!(names(&ta), names(&tb), "{} vs {}", a.display(), b.display());
    for (k, v) in &ta {
        assert!(
            tb[k] == *v,
            "{k} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

/// The uninterrupted reference build (threads 2), shared by the tests.
fn reference() -> &'static Path {
    static REF: OnceLock<PathBuf> = OnceLock::new();
    REF.get_or_init(|| {
        let d = scratch("reference");
        let spec = spec_file(&d, SPEC);
        let out = d.join("out");
        let o = build(&spec, &out, &["--threads", "2"], &[]);
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
        out
    })
}

fn manifest(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap()
}

#[test]
fn reference_build_lists_every_item_once_with_every_output() {
    let m = manifest(reference());
    assert_eq!(m["format_version"], 1);
    assert_eq!(m["complete"], true);
    let items = m["items"].as_array().unwrap();
    let idx: Vec<u64> = items.iter().map(|i| i["index"].as_u64().unwrap()).collect();
    assert_eq!(idx, (0..8).collect::<Vec<_>>());
    let kinds: Vec<&str> = items[0]["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["kind"].as_str().unwrap())
        .collect();
    assert_eq!(
        kinds,
        ["scene", "render", "pinhole", "defocus", "oracle", "preview"]
    );
    for f in items[3]["files"].as_array().unwrap() {
        assert_eq!(f["sha256"].as_str().unwrap().len(), 64);
        let p = reference().join(f["path"].as_str().unwrap());
        assert_eq!(
            std::fs::metadata(p).unwrap().len(),
            f["size_bytes"].as_u64().unwrap()
        );
    }
    assert!(
        m["conventions"]["render"]["coc.px"]
            .as_str()
            .unwrap()
            .contains("signed")
    );
    assert_eq!(items[0]["parameters"]["camera.f_number"], 1.4);
    assert_eq!(items[1]["parameters"]["camera.f_number"], 4);
    assert!(items[1]["git_revision"].is_string() || items[1]["git_revision"].is_null());
}

#[test]
fn killed_mid_item_then_resumed_equals_an_uninterrupted_build() {
    let d = scratch("abort");
    let spec = spec_file(&d, SPEC);
    let out = d.join("out");
    // Abort (no cleanup, like SIGKILL) after item 3 has written 2 of its 6 files.
    let o = build(
        &spec,
        &out,
        &["--threads", "1"],
        &[("CAMSIM_DATASET_FAULT", "abort:3:2")],
    );
    assert_ne!(
        o.status.code(),
        Some(0),
        "the injected abort must kill the build"
    );
    let item3 = out.join("items/000003");
    assert!(item3.join("render.exr").exists(), "item 3 was mid-way");
    assert!(
        !item3.join("item.json").exists(),
        "a half-written item has no entry"
    );
    assert!(!out.join("manifest.json").exists());

    let o = build(&spec, &out, &["--threads", "2"], &[]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let t = text(&o);
    let finished: u64 = t
        .split(" already finished")
        .next()
        .and_then(|s| s.rsplit(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no 'already finished' count in: {t}"));
    assert!((1..8).contains(&finished), "resumed, not rebuilt: {t}");
    assert_same_tree(reference(), &out);

    // A third run finds everything finished and changes nothing.
    let o = build(&spec, &out, &[], &[]);
    assert!(
        text(&o).contains("8 already finished, 0 built"),
        "{}",
        text(&o)
    );
    assert_same_tree(reference(), &out);
}

#[test]
fn sigkilled_build_resumes_to_the_same_bytes() {
    let d = scratch("sigkill");
    let spec = spec_file(&d, SPEC);
    let out = d.join("out");
    let mut child = Command::new(env!("CARGO_BIN_EXE_camsim"))
        .args(["dataset", "build", spec.to_str().unwrap(), "--out"])
        .arg(&out)
        .args(["--threads", "2", "--quiet"])
        .env_remove("CAMSIM_DATASET_FAULT")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Kill it once the first item is committed (or when it is done, on a fast machine).
    let start = std::time::Instant::now();
    while start.elapsed().as_secs() < 60 {
        let done = (0..8)
            .filter(|i| out.join(format!("items/{i:06}/item.json")).exists())
            .count();
        if done >= 1 || child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let _ = child.kill(); // SIGKILL
    let _ = child.wait();
    let o = build(&spec, &out, &[], &[]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_same_tree(reference(), &out);
}

#[test]
fn a_failing_item_is_recorded_the_rest_finish_and_a_rerun_repairs_it() {
    let d = scratch("fail");
    let spec = spec_file(&d, SPEC);
    let out = d.join("out");
    let o = build(&spec, &out, &[], &[("CAMSIM_DATASET_FAULT", "fail:2:1")]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("item 2 failed"), "{}", text(&o));
    let m = manifest(&out);
    assert_eq!(m["items_present"], 7);
    assert_eq!(m["failed"][0]["index"], 2);
    assert!(
        m["failed"][0]["error"]
            .as_str()
            .unwrap()
            .contains("No space left")
    );
    let v = camsim(&["dataset", "verify", out.to_str().unwrap()], &[]);
    assert_eq!(v.status.code(), Some(1));
    assert!(text(&v).contains("failed: item 000002"), "{}", text(&v));

    let o = build(&spec, &out, &[], &[]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_same_tree(reference(), &out);

    // --fail-fast: the first failure stops new items from starting.
    let out2 = d.join("fast");
    let o = build(
        &spec,
        &out2,
        &["--threads", "1", "--fail-fast"],
        &[("CAMSIM_DATASET_FAULT", "fail:0:0")],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o).contains("not started (--fail-fast)"),
        "{}",
        text(&o)
    );
}

#[test]
fn shards_merged_equal_the_unsharded_build_bitwise() {
    let d = scratch("shards");
    let spec = spec_file(&d, SPEC);
    let mut dirs = Vec::new();
    for k in 0..3 {
        let s = d.join(format!("shard-{k}"));
        let o = build(
            &spec,
            &s,
            &["--shard", &format!("{k}/3"), "--threads", "1"],
            &[],
        );
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
        let m = manifest(&s);
        let idx: Vec<u64> = m["items"]
            .as_array()
            .unwrap()
            .iter()
            .map(|i| i["index"].as_u64().unwrap())
            .collect();
        assert_eq!(idx, (k..8).step_by(3).collect::<Vec<_>>());
        dirs.push(s);
    }
    let merged = d.join("merged");
    let mut args = vec!["dataset", "merge"];
    args.extend(dirs.iter().map(|p| p.to_str().unwrap()));
    args.extend(["--out", merged.to_str().unwrap()]);
    let o = camsim(&args, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_same_tree(reference(), &merged);

    // Merging again changes nothing; merging one shard alone is incomplete.
    let o = camsim(&args, &[]);
    assert!(
        text(&o).contains("0 copied, 8 already there"),
        "{}",
        text(&o)
    );
    let partial = d.join("partial");
    let o = camsim(
        &[
            "dataset",
            "merge",
            dirs[0].to_str().unwrap(),
            "--out",
            partial.to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("--allow-partial"));

    // Shards writing into one shared folder; a merge in place writes the full manifest.
    let shared = d.join("shared");
    for k in 0..2 {
        let o = build(&spec, &shared, &["--shard", &format!("{k}/2")], &[]);
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    }
    let o = camsim(
        &[
            "dataset",
            "merge",
            shared.to_str().unwrap(),
            "--out",
            shared.to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_same_tree(reference(), &shared);
}

#[test]
fn exr_bytes_do_not_depend_on_attribute_hash_order() {
    // The exr crate writes custom attributes in HashMap order (random per map); camsim sorts
    // them, so the same image gives the same bytes every time.
    let d = scratch("exr_order");
    let text: BTreeMap<String, String> = (0..16)
        .map(|i| (format!("camsim/attr{i:02}"), format!("value {i}")))
        .collect();
    let header = camsim::io::ExrHeader {
        text,
        ..Default::default()
    };
    let write = |n: usize| {
        let p = d.join(format!("{n}.exr"));
        camsim::io::write_exr_channels(&p, 2, 1, vec![("R", vec![0.5, 1.0])], &header).unwrap();
        std::fs::read(&p).unwrap()
    };
    let first = write(0);
    for n in 1..8 {
        assert!(write(n) == first, "write {n} differs");
    }
    let back = camsim::io::read_exr(&d.join("0.exr")).unwrap();
    assert_eq!(back.text_attributes["camsim/attr07"], "value 7");
    assert_eq!(back.channel("R").unwrap(), [0.5, 1.0]);
}

fn copy_tree(from: &Path, to: &Path) {
    for (rel, bytes) in tree(from) {
        let p = to.join(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, bytes).unwrap();
    }
}

fn verify(dir: &Path, extra: &[&str]) -> (i32, String) {
    let mut args = vec!["dataset", "verify", dir.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = camsim(&args, &[]);
    (o.status.code().unwrap_or(-1), text(&o))
}

#[test]
fn verify_detects_corrupt_truncated_deleted_and_extra_files() {
    let d = scratch("verify");
    let v = d.join("ds");
    copy_tree(reference(), &v);
    let (code, out) = verify(&v, &["--rerender", "2"]);
    assert_eq!(code, 0, "{out}");
    assert!(out.contains("2 re-rendered: clean"), "{out}");

    // Each damage alone is detected, and named.
    type Damage<'a> = (&'a str, &'a dyn Fn(&Path), &'a str);
    let cases: [Damage; 4] = [
        (
            "items/000001/render.exr",
            &|p| {
                let mut b = std::fs::read(p).unwrap();
                let n = b.len() / 2;
                b[n] ^= 0x01;
                std::fs::write(p, b).unwrap();
            },
            "corrupt: items/000001/render.exr: corrupt: sha256",
        ),
        (
            "items/000002/oracle.exr",
            &|p| {
                let b = std::fs::read(p).unwrap();
                std::fs::write(p, &b[..b.len() - 7]).unwrap();
            },
            "items/000002/oracle.exr: ",
        ),
        (
            "items/000003/preview.png",
            &|p| std::fs::remove_file(p).unwrap(),
            "missing: items/000003/preview.png: missing",
        ),
        (
            "items/000004/.render.exr.tmp-1-0",
            &|p| std::fs::write(p, b"half").unwrap(),
            "extra: items/000004/.render.exr.tmp-1-0: not in the manifest (a temp file",
        ),
    ];
    for (rel, damage, expect) in cases {
        let p = v.join(rel);
        let before = std::fs::read(&p).ok();
        damage(&p);
        let (code, out) = verify(&v, &[]);
        assert_eq!(code, 1, "{rel}: {out}");
        assert!(
            out.contains(expect),
            "{rel}: expected `{expect}` in:\n{out}"
        );
        if rel.ends_with("oracle.exr") {
            assert!(out.contains("(truncated)"), "{out}");
        }
        match before {
            Some(b) => std::fs::write(&p, b).unwrap(),
            None => std::fs::remove_file(&p).unwrap(),
        }
        assert_eq!(verify(&v, &[]).0, 0, "restored {rel}");
    }
}

#[test]
fn a_stray_file_in_a_finished_item_is_reported_on_resume_and_removed_on_request() {
    let d = scratch("stray");
    let ds = d.join("ds");
    copy_tree(reference(), &ds);
    let spec = spec_file(&d, SPEC);
    let stray = ds.join("items/000003/notes.txt");
    std::fs::write(&stray, b"mine").unwrap();
    // The resume keeps the finished item (nothing to rebuild) but names the file and the flag.
    let o = build(&spec, &ds, &[], &[]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("items/000003/notes.txt is not a file of its finished item")
            && err.contains("--remove-stray"),
        "{err}"
    );
    assert!(stray.exists(), "kept without --remove-stray");
    assert_eq!(verify(&ds, &[]).0, 1, "verify still reports it");
    // With the flag it goes, and verify is clean again.
    let o = build(&spec, &ds, &["--remove-stray"], &[]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(
        text(&o).contains("removed items/000003/notes.txt"),
        "{}",
        text(&o)
    );
    assert!(!stray.exists());
    let (code, out) = verify(&ds, &[]);
    assert_eq!(code, 0, "{out}");
    // Power twin: a clean resume names nothing.
    let o = build(&spec, &ds, &[], &[]);
    assert!(
        !text(&o).contains("not a file of its finished item"),
        "{}",
        text(&o)
    );
}

#[test]
fn rerender_catches_a_consistently_relabelled_file() {
    // Power twin of --rerender: item 5's render replaced by item 6's, with the entry and the
    // manifest patched to match, passes the checksum pass and must fail the re-render.
    let d = scratch("rerender");
    let v = d.join("ds");
    copy_tree(reference(), &v);
    let (src, dst) = (
        v.join("items/000006/render.exr"),
        v.join("items/000005/render.exr"),
    );
    std::fs::copy(&src, &dst).unwrap();
    let bytes = std::fs::read(&dst).unwrap();
    let sha = camsim::io::sha256_hex(&bytes);
    let patch = |v: &mut serde_json::Value| {
        for f in v["files"].as_array_mut().unwrap() {
            if f["kind"] == "render" {
                f["sha256"] = sha.clone().into();
                f["size_bytes"] = (bytes.len() as u64).into();
            }
        }
    };
    let entry_path = v.join("items/000005/item.json");
    let mut entry: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&entry_path).unwrap()).unwrap();
    patch(&mut entry);
    std::fs::write(&entry_path, serde_json::to_string_pretty(&entry).unwrap()).unwrap();
    let mut m = manifest(&v);
    patch(&mut m["items"][5]);
    std::fs::write(
        v.join("manifest.json"),
        serde_json::to_string_pretty(&m).unwrap(),
    )
    .unwrap();

    let (code, out) = verify(&v, &[]);
    assert_eq!(code, 0, "checksums alone cannot see it: {out}");
    let (code, out) = verify(&v, &["--rerender", "8"]);
    assert_eq!(code, 1, "{out}");
    assert!(
        out.contains("rerender: items/000005/render.exr: re-rendered sha256"),
        "{out}"
    );
}

fn spec_error(body: &str) -> String {
    let d = scratch(&format!("bad_{:x}", camsim::sampling::rng::hash_str(body)));
    let spec = spec_file(&d, body);
    let o = build(&spec, &d.join("out"), &[], &[]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(!d.join("out").exists(), "a bad spec writes nothing");
    text(&o)
}

#[test]
fn bad_specs_get_errors_naming_the_json_path() {
    let unknown = SPEC.replace(
        "\"camera.f_number\": [1.4, 4]",
        "\"camera.fnumber\": [1.4, 4]",
    );
    let e = spec_error(&unknown);
    assert!(
        e.contains(r#"sweep["camera.fnumber"][0]"#) && e.contains("unknown field `fnumber`"),
        "{e}"
    );

    let e = spec_error(&SPEC.replace("[1.4, 4]", "[]"));
    assert!(
        e.contains(r#"sweep["camera.f_number"]: an empty sweep"#),
        "{e}"
    );

    let e = spec_error(&SPEC.replace("\"log_uniform\": [1.5, 3]", "\"log_uniform\": [0.01, 3]"));
    assert!(
        e.contains(r#"random["camera.focus_distance_m"].log_uniform[0]"#)
            && e.contains("must exceed focal length 0.05 m"),
        "{e}"
    );

    let e = spec_error(&SPEC.replace(
        "\"checker_probability\": 0.3",
        "\"shapes\": [\"rectangle\", \"sphere\"]",
    ));
    assert!(
        e.contains("generator.shapes[1]: draws scenes outside the oracle's exact class"),
        "{e}"
    );
    assert_eq!(
        e.matches("outputs.oracle is true").count(),
        1,
        "said twice: {e}"
    );

    let e = spec_error(&SPEC.replace("\"seed\": 9,", "\"seed\": 9, \"colour\": 1,"));
    assert!(e.contains("unknown field `colour`"), "{e}");
}

#[test]
fn a_folder_holding_another_dataset_or_other_files_is_refused() {
    let d = scratch("refuse");
    let other = spec_file(&d, &SPEC.replace("\"seed\": 9", "\"seed\": 10"));
    let out = d.join("taken");
    copy_tree(reference(), &out);
    let before = tree(&out);
    let o = build(&other, &out, &[], &[]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("holds another spec's dataset"),
        "{}",
        text(&o)
    );
    assert!(
        tree(&out) == before,
        "a refused build leaves the folder untouched"
    );

    let foreign = d.join("foreign");
    std::fs::create_dir_all(&foreign).unwrap();
    std::fs::write(foreign.join("thesis.tex"), b"precious").unwrap();
    let o = build(&other, &foreign, &[], &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("holds no camsim dataset"), "{}", text(&o));

    let o = camsim(
        &[
            "dataset",
            "merge",
            reference().to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(
        o.status.code(),
        Some(0),
        "same spec merges fine: {}",
        text(&o)
    );
    let (code, e) = verify(&foreign, &[]);
    assert_eq!(code, 2, "{e}");
}
