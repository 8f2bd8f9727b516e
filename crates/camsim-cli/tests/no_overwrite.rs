//! "No command ever overwrites a file it did not create": an output replaces an existing file
//! only when camsim wrote it (a marked EXR or PNG, a text file of the same kind), or with
//! `--force`. Refused writes leave the file untouched and exit non-zero naming the path.

use crate::cli_common;
use cli_common::{camsim_out_err as camsim, tmp_in};
use std::path::Path;

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

const SCENE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/scenes/oracle_occlusion.json"
);
const MITSUBA: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/mitsuba/mitsuba_dof_layers.exr"
);

fn render_to(out: &Path, extra: &[&str]) -> (i32, String) {
    let mut args = vec!["render", SCENE, "--out", s(out), "--spp", "4", "--quiet"];
    args.extend_from_slice(extra);
    let (code, _, err) = camsim(&args);
    (code, err)
}

#[test]
fn a_render_replaces_its_own_output_but_not_another_renderers_exr() {
    let out = tmp_in("no_overwrite", "again.exr");
    assert_eq!(render_to(&out, &[]).0, 0);
    let (code, err) = render_to(&out, &[]);
    assert_eq!(code, 0, "camsim's own render is replaced: {err}");

    let foreign = tmp_in("no_overwrite", "mitsuba.exr");
    std::fs::copy(MITSUBA, &foreign).unwrap();
    let before = std::fs::read(&foreign).unwrap();
    let (code, err) = render_to(&foreign, &[]);
    assert_ne!(code, 0);
    assert!(
        err.contains("camsim did not write") && err.contains("--force"),
        "{err}"
    );
    assert_eq!(
        std::fs::read(&foreign).unwrap(),
        before,
        "the file is untouched"
    );
    let (code, err) = render_to(&foreign, &["--force"]);
    assert_eq!(code, 0, "--force replaces it: {err}");
    assert_ne!(std::fs::read(&foreign).unwrap(), before);
}

#[test]
fn a_png_preview_never_replaces_a_png_camsim_did_not_write() {
    let out = tmp_in("no_overwrite", "photo.exr");
    let photo = out.with_extension("png");
    // A valid 1 x 1 grey PNG with no Software chunk (IHDR, IDAT, IEND), as a camera might write.
    let bytes: &[u8] = &[
        0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44,
        0x52, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x01, 0x08, 0x00, 0x00, 0x00, 0x00, 0x3a,
        0x7e, 0x9b, 0x55, 0x00, 0x00, 0x00, 0x0a, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9c, 0x63, 0xe0,
        0x04, 0x00, 0x00, 0x0b, 0x00, 0x0a, 0xc3, 0x2b, 0xee, 0x92, 0x00, 0x00, 0x00, 0x00, 0x49,
        0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82,
    ];
    std::fs::write(&photo, bytes).unwrap();
    let (code, err) = render_to(&out, &[]);
    assert_ne!(code, 0);
    assert!(err.contains("a PNG image camsim did not write"), "{err}");
    assert_eq!(std::fs::read(&photo).unwrap(), bytes);
}

#[test]
fn a_text_output_replaces_only_a_file_of_its_own_kind() {
    let out = tmp_in("no_overwrite", "times.csv");
    let shutter = |extra: &[&str]| {
        let mut args = vec![
            "sample",
            "shutter",
            "--open-s",
            "0",
            "--close-s",
            "0.01",
            "--n",
            "4",
            "--out",
            s(&out),
        ];
        args.extend_from_slice(extra);
        camsim(&args)
    };
    std::fs::write(&out, "my notes\n").unwrap();
    let (code, _, err) = shutter(&[]);
    assert_ne!(code, 0);
    assert!(err.contains("first line"), "{err}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "my notes\n");
    let (code, _, err) = shutter(&["--force"]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = shutter(&["--seed", "3"]);
    assert_eq!(code, 0, "its own earlier output is replaced: {err}");

    // validate --out over a folder whose report.json is someone's other JSON.
    let dir = tmp_in("no_overwrite_validate", "x");
    let dir = dir.parent().unwrap();
    std::fs::write(dir.join("report.json"), r#"{"mine": true}"#).unwrap();
    let (code, _, err) = camsim(&["validate", "--group", "optics", "--out", s(dir)]);
    assert_ne!(code, 0);
    assert!(err.contains("report.json"), "{err}");
    assert_eq!(
        std::fs::read_to_string(dir.join("report.json")).unwrap(),
        r#"{"mine": true}"#
    );
}
