//! The bad-input table (issue 22 D): hostile CLI flags, scene fields, EXR files and dataset
//! specs, each with the exact message camsim answers with (exit 2, nothing written). The same
//! table is `docs/bad-inputs.md`, checked here row by row so the two cannot drift.
//! `CAMSIM_BAD_INPUT_RECORD=1` prints every actual message instead of asserting (to update).

use crate::cli_common;
use cli_common::camsim_out_err as camsim;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// A fixture written before the table runs.
struct Fixture {
    dir: PathBuf,
}

impl Fixture {
    fn new() -> Self {
        let dir = std::env::temp_dir().join(format!("camsim-bad-inputs-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let f = Self { dir };
        f.write_scenes();
        f.write_exrs();
        f.write_specs();
        f
    }

    fn base_scene() -> Value {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut v: Value = serde_json::from_str(
            &std::fs::read_to_string(root.join("../../data/scenes/demo.json")).unwrap(),
        )
        .unwrap();
        v["camera"]["resolution_px"] = json!([24, 16]);
        v["render"]["spp"] = json!(4);
        v
    }

    /// `demo.json` at 24 × 16 px with one field replaced (a JSON pointer), or deleted (`null`
    /// with `delete`).
    fn scene_with(&self, name: &str, pointer: &str, value: Value) {
        let mut v = Self::base_scene();
        *v.pointer_mut(pointer)
            .unwrap_or_else(|| panic!("{pointer}")) = value;
        std::fs::write(self.dir.join(name), v.to_string()).unwrap();
    }

    fn write_scenes(&self) {
        std::fs::write(self.dir.join("ok.json"), Self::base_scene().to_string()).unwrap();
        self.scene_with("res0.json", "/camera/resolution_px", json!([0, 16]));
        self.scene_with("res_huge.json", "/camera/resolution_px", json!([20000, 16]));
        self.scene_with("big.json", "/camera/resolution_px", json!([16384, 16384]));
        self.scene_with("big8k.json", "/camera/resolution_px", json!([8192, 8192]));
        self.scene_with("fnum.json", "/camera/f_number", json!(-1.0));
        self.scene_with("focus0.json", "/camera/focus_distance_m", json!(0.0));
        self.scene_with("spp0.json", "/render/spp", json!(0));
        self.scene_with("blades.json", "/camera/aperture/blades", json!(2));
        self.scene_with("shutter.json", "/camera/shutter/close_s", json!(-1.0));
        self.scene_with("shape.json", "/objects/1/type", json!("torus"));
        self.scene_with("radius.json", "/objects/1/radius_m", json!(-0.03));
        self.scene_with("emission.json", "/objects/1/emission", json!([1, 2]));
        self.scene_with("version.json", "/version", json!(99));
        let mut unknown = Self::base_scene();
        unknown["camera"]["focal_mm"] = json!(50);
        std::fs::write(self.dir.join("unknown.json"), unknown.to_string()).unwrap();
        std::fs::write(
            self.dir.join("truncated.json"),
            "{\"version\": 2, \"camera\": {",
        )
        .unwrap();
        std::fs::write(self.dir.join("empty.json"), "").unwrap();
    }

    fn exr(&self, name: &str, channels: &[&str], poison: Option<(&str, f32)>) -> Vec<u8> {
        let (w, h) = (8usize, 4usize);
        let planes = channels
            .iter()
            .map(|c| {
                let mut d = vec![if *c == "Z" { 2.0 } else { 0.5 }; w * h];
                if let Some((pc, v)) = poison
                    && pc == *c
                {
                    d[w + 3] = v; // pixel (3, 1)
                }
                (*c, d)
            })
            .collect();
        let p = self.dir.join(name);
        camsim::io::write_exr_channels(&p, w, h, planes, &camsim::io::ExrHeader::default())
            .unwrap();
        std::fs::read(p).unwrap()
    }

    fn write_exrs(&self) {
        let full = ["R", "G", "B", "Z", "forward.u", "forward.v", "coc.px"];
        let ok = self.exr("ok.exr", &full, None);
        self.exr("rgba.exr", &["R", "G", "B", "A"], None);
        self.exr("nan_r.exr", &full, Some(("R", f32::NAN)));
        self.exr("inf_g.exr", &full, Some(("G", f32::INFINITY)));
        self.exr("neg_z.exr", &full, Some(("Z", -1.0)));
        self.exr("nan_u.exr", &full, Some(("forward.u", f32::NAN)));
        std::fs::write(self.dir.join("truncated.exr"), &ok[..ok.len() / 2]).unwrap();
        std::fs::write(self.dir.join("text.exr"), "not an EXR\n").unwrap();
        std::fs::write(self.dir.join("zero.exr"), "").unwrap();
        let mut huge = ok.clone();
        let key = b"dataWindow\0box2i\0";
        let at = huge.windows(key.len()).position(|w| w == key).unwrap() + key.len() + 4;
        for (k, v) in [0i32, 0, (1 << 30) - 3, 3].into_iter().enumerate() {
            huge[at + 4 * k..at + 4 * k + 4].copy_from_slice(&v.to_le_bytes());
        }
        std::fs::write(self.dir.join("huge.exr"), huge).unwrap();
    }

    fn spec_with(&self, name: &str, edit: impl FnOnce(&mut Value)) {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut v: Value = serde_json::from_str(
            &std::fs::read_to_string(root.join("../../data/datasets/tiny.json")).unwrap(),
        )
        .unwrap();
        edit(&mut v);
        std::fs::write(self.dir.join(name), v.to_string()).unwrap();
    }

    fn write_specs(&self) {
        self.spec_with("items0.json", |v| v["items"] = json!(0));
        self.spec_with("items_huge.json", |v| v["items"] = json!(1u64 << 40));
        self.spec_with("items_2m.json", |v| v["items"] = json!(1u64 << 21));
        self.spec_with("sweep.json", |v| {
            v["sweep"] = json!({ "camera.focal_mm": [1, 2] })
        });
        self.spec_with("random.json", |v| {
            v["random"] = json!({ "camera.focus_distance_m": { "log_uniform": [3.0, -1.0] } });
        });
        self.spec_with("format.json", |v| v["format_version"] = json!(7));
        std::fs::write(self.dir.join("spec_text.json"), "items: 4").unwrap();
    }
}

/// (what is hostile, the command with `{D}` for the fixture folder, the message on stderr).
const TABLE: &[(&str, &str, &str)] = include!("bad_inputs_table.in");

#[test]
fn every_hostile_input_gets_its_exact_message() {
    let f = Fixture::new();
    let d = f.dir.display().to_string();
    let record = std::env::var_os("CAMSIM_BAD_INPUT_RECORD").is_some();
    let doc = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/bad-inputs.md"),
    )
    .unwrap_or_default();
    assert!(TABLE.len() >= 40, "{} rows", TABLE.len());
    let mut failures = Vec::new();
    for (what, cmd, message) in TABLE {
        let line = cmd.replace("{D}", &d);
        let args: Vec<&str> = line.split_whitespace().collect();
        let (code, _, err) = camsim(&args);
        let err = err.replace(&d, "{D}");
        if record {
            println!(
                "(\"{what}\", \"{cmd}\", {:?}),",
                err.trim_end().trim_start_matches("camsim: ")
            );
            continue;
        }
        if code != 2 || !err.contains(message) || err.contains("panicked") {
            failures.push(format!(
                "{what}: camsim {cmd}: exit {code}\n  want: {message}\n  got:  {err}"
            ));
        }
        if !doc.contains(&message.replace('|', "\\|")) {
            failures.push(format!("{what}: docs/bad-inputs.md lacks `{message}`"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    let _ = std::fs::remove_dir_all(&f.dir);
}
