//! The dataset spec as written: serde types that mirror the JSON, and loading with JSON-path errors.
//!
//! ```json
//! {
//!   "format_version": 1,
//!   "name": "dof-pairs",
//!   "seed": 7,
//!   "items": 64,
//!   "base_scene_file": "../scenes/oracle_occlusion.json",
//!   "sweep":  { "camera.f_number": [1.4, 2.8] },
//!   "random": { "camera.focus_distance_m": { "log_uniform": [0.8, 1.5] } },
//!   "generator": { "layers": [1, 3], "depth_over_focus": [0.5, 2.0], "size_over_view": [0.2, 0.6],
//!                  "radiance": [0.05, 1.0] },
//!   "outputs": { "oracle": true, "pinhole": true, "defocus": true }
//! }
//! ```
//! Every field's unit, default and range is in `docs/datasets.md`.

use super::DatasetError;
use camsim::io::sha256_hex;
use camsim::scene::SceneFile;
use serde::de::{MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use serde_json::Value;
use std::path::Path;

/// The spec format this crate reads and writes.
pub const SPEC_FORMAT_VERSION: u32 = 1;

/// Upper bound on the number of items of one dataset.
pub const MAX_ITEMS: u64 = 100_000_000;

/// The most items a build plans and checks without `allow_large`: 2²⁰ (planning every item
/// takes seconds at this size and minutes at [`MAX_ITEMS`]).
pub const MAX_CHECKED_ITEMS: u64 = 1 << 20;

/// The most camera samples (Σ width × height × spp over its items) one shard renders without
/// `allow_large`: 2⁴⁰, about two hours at 150 M samples/s.
pub const MAX_SHARD_CAMERA_SAMPLES: u64 = 1 << 40;

/// A dataset spec. Construct it with [`DatasetSpec::load`] or [`DatasetSpec::from_json_str`]
/// (which resolve `base_scene_file` and check every range); the fields mirror the JSON.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DatasetSpec {
    /// Spec format version; must be [`SPEC_FORMAT_VERSION`] (1).
    pub format_version: u32,
    /// A label for people, copied into the manifest; default empty.
    #[serde(default)]
    pub name: String,
    /// Master seed of every random draw and of the per-item render seeds; any u64, default 0.
    #[serde(default)]
    pub seed: u64,
    /// Number of items, `1..=1e8`; default the number of sweep combinations (1 without sweeps).
    /// Item `i` takes sweep combination `i mod combinations`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub items: Option<u64>,
    /// The base scene, inline, in the scene-file format (`docs/scene-format.md`). Give this or
    /// `base_scene_file`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_scene: Option<Value>,
    /// Path of the base scene file, relative to the spec file's folder. Resolved on load: the
    /// stored (resolved) spec holds the scene inline.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_scene_file: Option<String>,
    /// Frame rate for `shutter_angle_deg`, frames per second, > 0; default 24.
    #[serde(default = "default_fps")]
    pub frame_rate_fps: f64,
    /// Render seed of each item: `per_item` (default; a hash of `seed` and the item index) or
    /// `scene` (the base scene's `render.seed` for every item, unless a parameter sets it).
    #[serde(default)]
    pub render_seed: RenderSeed,
    /// Parameter sweeps: parameter → list of values. Items cycle through the Cartesian product,
    /// the first-listed parameter varying slowest.
    #[serde(default, skip_serializing_if = "ParamMap::is_empty")]
    pub sweep: ParamMap<Vec<Value>>,
    /// Seeded random draws: parameter → distribution, one independent draw per item.
    #[serde(default, skip_serializing_if = "ParamMap::is_empty")]
    pub random: ParamMap<Distribution>,
    /// The random layered-scene generator; its objects are appended to the base scene's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub generator: Option<GeneratorSpec>,
    /// Which files each item gets.
    #[serde(default)]
    pub outputs: OutputsSpec,
}

fn default_fps() -> f64 {
    24.0
}

/// Where each item's render seed comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RenderSeed {
    /// `hash(seed, item index)`: independent noise per item.
    #[default]
    PerItem,
    /// The base scene's `render.seed`.
    Scene,
}

/// A JSON object read in document order (sweep order defines item order).
#[derive(Debug, Clone, PartialEq)]
pub struct ParamMap<T>(pub Vec<(String, T)>);

impl<T> Default for ParamMap<T> {
    fn default() -> Self {
        Self(Vec::new())
    }
}

impl<T> ParamMap<T> {
    /// Whether there are no entries.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

impl<T: Serialize> Serialize for ParamMap<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            m.serialize_entry(k, v)?;
        }
        m.end()
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for ParamMap<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = ParamMap<T>;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an object of parameter names")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut a: A) -> Result<Self::Value, A::Error> {
                let mut out: Vec<(String, T)> = Vec::new();
                while let Some(k) = a.next_key::<String>()? {
                    if out.iter().any(|(o, _)| *o == k) {
                        return Err(serde::de::Error::custom(format!(
                            "parameter `{k}` is given twice"
                        )));
                    }
                    let v = a.next_value::<T>()?;
                    out.push((k, v));
                }
                Ok(ParamMap(out))
            }
        }
        d.deserialize_map(V(std::marker::PhantomData))
    }
}

/// A random draw for one parameter, JSON `{"<kind>": ...}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Distribution {
    /// `[lo, hi]`: uniform on `[lo, hi)`; `lo`, `hi` numbers, or arrays of equal length drawn
    /// component by component (vectors, colours).
    Uniform([Value; 2]),
    /// `[lo, hi]`, `0 < lo ≤ hi`: `exp(uniform(ln lo, ln hi))`, for scale parameters
    /// (f-number, focus distance).
    LogUniform([f64; 2]),
    /// `[lo, hi]`: an integer uniform on `lo..=hi` (blades, spp).
    IntUniform([i64; 2]),
    /// `[v0, v1, ...]`: one of the values, each with probability `1/n` (any JSON: names, objects).
    Choice(Vec<Value>),
}

/// The random layered-scene generator: fronto-parallel layers at distinct depths, inside the
/// oracle's exact class when `shapes` is `["rectangle"]` and `rotation_deg` is `[0, 0]`.
///
/// Every range is `[lo, hi]` with `lo ≤ hi`, drawn uniformly unless stated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeneratorSpec {
    /// Number of layers, integers in `1..=64`, drawn uniformly inclusive.
    pub layers: [u32; 2],
    /// Layer depth as a multiple of the item's focus distance, `> 0`, drawn log-uniformly:
    /// `[0.5, 2]` puts half the layers in front of focus and half behind.
    pub depth_over_focus: [f64; 2],
    /// Full width and height of a layer as fractions of the field of view at its depth, each drawn
    /// independently, in `(0, 10]`.
    pub size_over_view: [f64; 2],
    /// Layer centre (x and y, each independently) as a fraction of the field of view at its depth,
    /// in `[-5, 5]`; default `[-0.5, 0.5]` (centres inside the frame).
    #[serde(default = "default_center")]
    pub center_over_view: [f64; 2],
    /// Emitted radiance of each channel (and of each checker colour), linear RGB, `≥ 0`.
    pub radiance: [f64; 2],
    /// Probability that a layer is a checkerboard rather than constant, `[0, 1]`; default 0.5.
    #[serde(default = "half")]
    pub checker_probability: f64,
    /// Checker cell edge as a fraction of the layer's shorter side, in `(0, 1]`; default
    /// `[0.05, 0.25]`.
    #[serde(default = "default_cells")]
    pub checker_cell_over_size: [f64; 2],
    /// Screen-space motion of a moving layer over the whole exposure, pixels, `≥ 0` (needs a
    /// shutter); default `[0, 0]` (static). Direction uniform in the sensor plane.
    #[serde(default)]
    pub motion_px: [f64; 2],
    /// Probability that a layer moves, `[0, 1]`; default 1.
    #[serde(default = "one")]
    pub moving_probability: f64,
    /// Whether checkerboard layers may move; default true. A moving checkerboard is by far the
    /// oracle's most expensive case (every cell edge crossing a pixel is a breakpoint in time).
    #[serde(default = "yes")]
    pub moving_checkers: bool,
    /// Shapes to draw from, each equally likely: `rectangle` (default, the only one in the
    /// oracle's exact class), `disk`, `sphere`.
    #[serde(default = "default_shapes")]
    pub shapes: Vec<GeneratedShape>,
    /// In-plane rotation of rectangles about the view axis, degrees, `[-180, 180]`; default
    /// `[0, 0]`. Anything else is outside the oracle's exact class.
    #[serde(default)]
    pub rotation_deg: [f64; 2],
}

fn default_center() -> [f64; 2] {
    [-0.5, 0.5]
}
fn half() -> f64 {
    0.5
}
fn one() -> f64 {
    1.0
}
fn default_cells() -> [f64; 2] {
    [0.05, 0.25]
}
fn default_shapes() -> Vec<GeneratedShape> {
    vec![GeneratedShape::Rectangle]
}

/// A shape the generator can draw.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GeneratedShape {
    /// A fronto-parallel rectangle, `size_over_view` wide and high.
    Rectangle,
    /// A fronto-parallel disk, diameter = the drawn width.
    Disk,
    /// A sphere, diameter = the drawn width.
    Sphere,
}

impl GeneratedShape {
    /// The name used in specs.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            GeneratedShape::Rectangle => "rectangle",
            GeneratedShape::Disk => "disk",
            GeneratedShape::Sphere => "sphere",
        }
    }
}

/// Which files each item gets. The item's scene (`scene.json`) is always written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputsSpec {
    /// `render.exr`: the Monte Carlo render with every AOV (R, G, B, their variances, Z,
    /// distance.T, forward.u/v, coc.px); default true.
    #[serde(default = "yes")]
    pub render: bool,
    /// `preview.png`: 8-bit sRGB preview of the render (written only with `render`); default true.
    #[serde(default = "yes")]
    pub preview: bool,
    /// `oracle.exr`: the exact expected image and its variance; requires every item inside the
    /// oracle's exact class; default false.
    #[serde(default)]
    pub oracle: bool,
    /// Relative tolerance of the oracle's integrals, `[1e-9, 1e-2]`; default 1e-5.
    #[serde(default = "default_tolerance")]
    pub oracle_tolerance: f64,
    /// `pinhole.exr`: the same scene through a pinhole (aperture 0), the sharp input for
    /// post-process training; default false.
    #[serde(default)]
    pub pinhole: bool,
    /// Whether the pinhole image also freezes motion (objects at their shutter-mid positions, no
    /// shutter); default true.
    #[serde(default = "yes")]
    pub pinhole_freeze_motion: bool,
    /// `defocus.exr`: disparity (1/Z) and a BokehMe-style signed defocus radius; default false.
    #[serde(default)]
    pub defocus: bool,
}

fn yes() -> bool {
    true
}
fn default_tolerance() -> f64 {
    1e-5
}

impl Default for OutputsSpec {
    fn default() -> Self {
        Self {
            render: true,
            preview: true,
            oracle: false,
            oracle_tolerance: default_tolerance(),
            pinhole: false,
            pinhole_freeze_motion: true,
            defocus: false,
        }
    }
}

/// Format a `serde_path_to_error` path the way spec errors name paths: `sweep["camera.f_number"][1]`.
fn format_path(p: &serde_path_to_error::Path) -> String {
    use serde_path_to_error::Segment;
    let mut s = String::new();
    for seg in p.iter() {
        match seg {
            Segment::Seq { index } => s.push_str(&format!("[{index}]")),
            Segment::Map { key } => {
                if key.contains(['.', '[', ']', '"', ' ']) {
                    s.push_str(&format!("[{key:?}]"));
                } else {
                    if !s.is_empty() {
                        s.push('.');
                    }
                    s.push_str(key);
                }
            }
            Segment::Enum { variant } => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(variant);
            }
            Segment::Unknown => s.push_str(".?"),
        }
    }
    s
}

/// `key` as a path segment: `.key`, or `["a.b"]` if it holds path characters.
#[must_use]
pub fn key_segment(key: &str) -> String {
    if key.contains(['.', '[', ']', '"', ' ']) {
        format!("[{key:?}]")
    } else {
        format!(".{key}")
    }
}

impl DatasetSpec {
    /// Parse spec text; `base_scene_file` is resolved against `spec_dir`. Checks every range and
    /// every parameter against the base scene (see [`super::plan::Planner::new`] for the item checks).
    pub fn from_json_str(text: &str, spec_dir: &Path) -> Result<Self, DatasetError> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let mut spec: DatasetSpec = serde_path_to_error::deserialize(de).map_err(|e| {
            let path = format_path(e.path());
            let inner = e.into_inner().to_string();
            // serde names a missing field at its parent; point at the field.
            let path = match inner
                .strip_prefix("missing field `")
                .and_then(|r| r.split_once('`'))
            {
                Some((field, _)) if path.is_empty() => field.to_owned(),
                Some((field, _)) => format!("{path}.{field}"),
                None => path,
            };
            DatasetError::spec(path, unknown_field_hint(&inner))
        })?;
        if spec.format_version != SPEC_FORMAT_VERSION {
            return Err(DatasetError::spec(
                "format_version",
                format!(
                    "this camsim reads dataset spec format {SPEC_FORMAT_VERSION}, got {}",
                    spec.format_version
                ),
            ));
        }
        spec.resolve_base_scene(spec_dir)?;
        Ok(spec)
    }

    /// Read and parse a spec file (see [`Self::from_json_str`]).
    pub fn load(path: &Path) -> Result<Self, DatasetError> {
        let text = std::fs::read_to_string(path).map_err(|e| DatasetError::io(path, e))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Self::from_json_str(&text, dir)
    }

    fn resolve_base_scene(&mut self, spec_dir: &Path) -> Result<(), DatasetError> {
        let (value, where_) = match (self.base_scene.take(), self.base_scene_file.take()) {
            (Some(v), None) => (v, "base_scene".to_owned()),
            (None, Some(f)) => {
                let p = spec_dir.join(&f);
                let text = std::fs::read_to_string(&p).map_err(|e| {
                    DatasetError::spec(
                        "base_scene_file",
                        format!("cannot read {}: {e}", p.display()),
                    )
                })?;
                let v: Value = serde_json::from_str(&text).map_err(|e| {
                    DatasetError::spec("base_scene_file", format!("{}: {e}", p.display()))
                })?;
                (v, format!("base_scene_file ({f})"))
            }
            (None, None) => {
                return Err(DatasetError::spec(
                    "base_scene",
                    "missing: give `base_scene` (inline) or `base_scene_file`",
                ));
            }
            (Some(_), Some(_)) => {
                return Err(DatasetError::spec(
                    "base_scene_file",
                    "give only one of `base_scene` and `base_scene_file`",
                ));
            }
        };
        let file = scene_file_from_value(&value).map_err(|e| scene_error(&where_, &e))?;
        // Canonical form: the typed scene serialised back (defaults filled, key order fixed).
        self.base_scene = Some(serde_json::to_value(&file).expect("scene files serialize"));
        Ok(())
    }

    /// The base scene file (inline after loading).
    pub fn base_scene_file(&self) -> Result<SceneFile, DatasetError> {
        let v = self
            .base_scene
            .as_ref()
            .ok_or_else(|| DatasetError::spec("base_scene", "missing"))?;
        scene_file_from_value(v).map_err(|e| scene_error("base_scene", &e))
    }

    /// Canonical compact JSON of the resolved spec (what [`Self::sha256`] hashes).
    #[must_use]
    pub fn canonical_json(&self) -> String {
        serde_json::to_string(self).expect("dataset specs serialize")
    }

    /// SHA-256 (hex) of [`Self::canonical_json`]: the identity of a dataset folder.
    #[must_use]
    pub fn sha256(&self) -> String {
        sha256_hex(self.canonical_json().as_bytes())
    }
}

/// Parse a scene file from a JSON value with the scene module's path-naming errors.
pub(crate) fn scene_file_from_value(v: &Value) -> Result<SceneFile, camsim::scene::SceneError> {
    SceneFile::from_json_str(&v.to_string())
}

/// A scene error as a spec error at `outer` + the scene's own JSON path.
pub(crate) fn scene_error(outer: &str, e: &camsim::scene::SceneError) -> DatasetError {
    match e {
        camsim::scene::SceneError::Invalid { path, message } => {
            DatasetError::spec(join(outer, path), message.clone())
        }
        other => DatasetError::spec(outer, other.to_string()),
    }
}

/// Join a spec path and a scene path: `base_scene` + `camera.f_number`.
pub(crate) fn join(outer: &str, inner: &str) -> String {
    match (outer.is_empty(), inner.is_empty()) {
        (true, _) => inner.to_owned(),
        (_, true) => outer.to_owned(),
        _ if inner.starts_with('[') => format!("{outer}{inner}"),
        _ => format!("{outer}.{inner}"),
    }
}

/// serde's unknown-field message, which already lists the expected names, as a spec error.
fn unknown_field_hint(msg: &str) -> String {
    if msg.starts_with("unknown field") {
        format!("{msg} (unknown parameter)")
    } else {
        msg.to_owned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCENE: &str = r#"{"camera": {"resolution_px": [8, 6], "sensor_width_mm": 6, "focal_length_mm": 50,
        "f_number": 2, "focus_distance_m": 1}}"#;

    fn spec(body: &str) -> Result<DatasetSpec, DatasetError> {
        let text = format!(r#"{{"format_version": 1, "base_scene": {SCENE}{body}}}"#);
        DatasetSpec::from_json_str(&text, Path::new("."))
    }

    #[test]
    fn sweep_keeps_document_order_and_round_trips() {
        let s = spec(r#", "sweep": {"render.spp": [4], "camera.f_number": [2, 4]}"#).unwrap();
        let keys: Vec<&str> = s.sweep.0.iter().map(|(k, _)| k.as_str()).collect();
        assert_eq!(keys, ["render.spp", "camera.f_number"]);
        let again = DatasetSpec::from_json_str(&s.canonical_json(), Path::new(".")).unwrap();
        assert_eq!(again, s);
        assert_eq!(again.sha256(), s.sha256());
    }

    #[test]
    fn errors_name_the_json_path() {
        let e = spec(r#", "outputs": {"orcale": true}"#).unwrap_err();
        assert_eq!(e.path(), "outputs.orcale");
        assert!(e.to_string().contains("unknown field `orcale`"), "{e}");
        let e = spec(r#", "random": {"camera.f_number": {"uniform": [1]}}"#).unwrap_err();
        assert_eq!(e.path(), r#"random["camera.f_number"].uniform"#, "{e}");
        let e = spec(r#", "generator": {"layers": [1, 2]}"#).unwrap_err();
        assert_eq!(e.path(), "generator.depth_over_focus", "{e}");
        let e = DatasetSpec::from_json_str(r#"{"format_version": 2}"#, Path::new(".")).unwrap_err();
        assert_eq!(e.path(), "format_version");
    }

    #[test]
    fn base_scene_errors_point_inside_the_scene() {
        let text = r#"{"format_version": 1, "base_scene": {"camera": {"resolution_px": [8, 6],
            "sensor_width_mm": 6, "focal_length_mm": 50, "f_number": 2, "focus_distance_m": 1,
            "aperture": {"shape": "polygon"}}}}"#;
        let e = DatasetSpec::from_json_str(text, Path::new(".")).unwrap_err();
        assert!(e.path().starts_with("base_scene.camera.aperture"), "{e}");
    }
}
