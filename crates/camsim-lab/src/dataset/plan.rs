//! Item index → the item's parameters and scene: a pure function of (spec, index).
//!
//! Item `i` takes sweep combination `i mod C` (`C` = product of the sweep lengths; the
//! first-listed sweep varies slowest), then one draw per random parameter from
//! `keyed_rng(seed, [PARAMS, i, hash_str(name)])`, then its render seed
//! `hash_keys(seed, [RENDER_SEED, i])`, then the generator's layers. Nothing depends on which
//! shard, thread or run builds it.

use super::DatasetError;
use super::generator;
use super::params::{self, Param};
use super::spec::{
    DatasetSpec, MAX_CHECKED_ITEMS, MAX_ITEMS, MAX_SHARD_CAMERA_SAMPLES, RenderSeed, join,
    key_segment, scene_file_from_value,
};
use camsim::oracle::{
    convert::{NotLayered, layered_from_scene},
    layered::LayeredScene,
};
use camsim::sampling::rng::{hash_keys, hash_str, keyed_rng};
use camsim::scene::{Scene, SceneError, SceneFile};
use rayon::prelude::*;
use serde_json::Value;
use std::collections::BTreeMap;

/// Stream domain of the per-parameter random draws.
pub const PARAMS_DOMAIN: u64 = 0x7061_7261_6d73_0001;
/// Stream domain of the per-item render seeds.
pub const RENDER_SEED_DOMAIN: u64 = 0x7365_6564_0000_0001;

/// One item, ready to build.
#[derive(Debug, Clone)]
pub struct ItemPlan {
    /// Item index, `0..item_count`.
    pub index: u64,
    /// Zero-padded index, the item's folder name under `items/`.
    pub id: String,
    /// Every parameter value the item got (sweeps, draws, `render.seed`), by name.
    pub parameters: BTreeMap<String, Value>,
    /// The render seed.
    pub seed: u64,
    /// The item's scene file (written as `scene.json`).
    pub scene_file: SceneFile,
    /// The validated scene.
    pub scene: Scene,
    /// The scene in the oracle's layered class (when the spec asks for oracle output).
    pub layered: Option<LayeredScene>,
}

/// A sweep or random parameter, parsed.
#[derive(Debug, Clone)]
struct Entry {
    name: String,
    param: Param,
    /// `sweep["name"]` or `random["name"]`.
    spec_path: String,
}

/// Plans items of one spec.
#[derive(Debug, Clone)]
pub struct Planner {
    spec: DatasetSpec,
    sha256: String,
    base: Value,
    base_objects: usize,
    sweep: Vec<(Entry, Vec<Value>)>,
    random: Vec<(Entry, super::spec::Distribution)>,
    combinations: u64,
    item_count: u64,
    id_width: usize,
}

fn entry(section: &str, name: &str) -> Result<Entry, DatasetError> {
    let spec_path = format!("{section}{}", key_segment(name));
    let param = Param::parse(name).map_err(|m| DatasetError::spec(&spec_path, m))?;
    Ok(Entry {
        name: name.to_owned(),
        param,
        spec_path,
    })
}

impl Planner {
    /// Check the spec's ranges, every sweep value and every random range's extremes against the
    /// base scene, and the generator against the oracle's exact class when oracle output is asked
    /// for. Errors name the JSON path in the spec.
    pub fn new(spec: DatasetSpec) -> Result<Self, DatasetError> {
        let base = spec
            .base_scene
            .clone()
            .ok_or_else(|| DatasetError::spec("base_scene", "missing"))?;
        let base_objects = base
            .get("objects")
            .and_then(Value::as_array)
            .map_or(0, Vec::len);
        if !(spec.frame_rate_fps.is_finite() && spec.frame_rate_fps > 0.0) {
            return Err(DatasetError::spec(
                "frame_rate_fps",
                format!("must be a finite number > 0, got {}", spec.frame_rate_fps),
            ));
        }
        check_outputs(&spec)?;
        let mut sweep = Vec::new();
        let mut combinations: u64 = 1;
        for (name, values) in &spec.sweep.0 {
            let e = entry("sweep", name)?;
            if values.is_empty() {
                return Err(DatasetError::spec(
                    &e.spec_path,
                    "an empty sweep has no values; give at least one",
                ));
            }
            combinations = combinations
                .checked_mul(values.len() as u64)
                .filter(|&c| c <= MAX_ITEMS)
                .ok_or_else(|| {
                    DatasetError::spec("sweep", format!("more than {MAX_ITEMS} combinations"))
                })?;
            sweep.push((e, values.clone()));
        }
        let mut random = Vec::new();
        for (name, d) in &spec.random.0 {
            let e = entry("random", name)?;
            if spec.sweep.0.iter().any(|(n, _)| n == name) {
                return Err(DatasetError::spec(
                    &e.spec_path,
                    "is also swept; a parameter is either swept or drawn",
                ));
            }
            params::check_distribution(d)
                .map_err(|(sub, m)| DatasetError::spec(format!("{}.{sub}", e.spec_path), m))?;
            random.push((e, d.clone()));
        }
        if let Some(g) = &spec.generator {
            generator::check(g)
                .map_err(|(f, m)| DatasetError::spec(format!("generator.{f}"), m))?;
        }
        let item_count = spec.items.unwrap_or(combinations);
        if !(1..=MAX_ITEMS).contains(&item_count) {
            return Err(DatasetError::spec(
                "items",
                format!("must be in [1, {MAX_ITEMS}], got {item_count}"),
            ));
        }
        let id_width = (item_count - 1).max(1).to_string().len().max(6);
        let planner = Planner {
            sha256: spec.sha256(),
            spec,
            base,
            base_objects,
            sweep,
            random,
            combinations,
            item_count,
            id_width,
        };
        planner.check_values()?;
        planner.check_generator_class()?;
        Ok(planner)
    }

    /// The spec.
    #[must_use]
    pub fn spec(&self) -> &DatasetSpec {
        &self.spec
    }
    /// SHA-256 of the resolved spec.
    #[must_use]
    pub fn spec_sha256(&self) -> &str {
        &self.sha256
    }
    /// Number of items.
    #[must_use]
    pub fn item_count(&self) -> u64 {
        self.item_count
    }
    /// Number of sweep combinations.
    #[must_use]
    pub fn combinations(&self) -> u64 {
        self.combinations
    }
    /// Folder name of item `index`: zero-padded to at least 6 digits.
    #[must_use]
    pub fn id(&self, index: u64) -> String {
        format!("{index:0width$}", width = self.id_width)
    }

    /// Each sweep value and random extreme, on the base scene (and, if that fails elsewhere, on
    /// item 0's other values), so that an error names the exact spec entry. Problems that only a
    /// combination causes are left to [`Self::check`], which blames the right entry.
    fn check_values(&self) -> Result<(), DatasetError> {
        let (scene0, _) = self.values_applied(0)?;
        let fps = self.spec.frame_rate_fps;
        let probe = |e: &Entry, v: &Value, path: String| -> Result<(), DatasetError> {
            let mut last = None;
            for on in [&self.base, &scene0] {
                let mut scene = on.clone();
                params::apply(&mut scene, &e.param, v, fps)
                    .map_err(|m| DatasetError::spec(&path, m))?;
                match self.validate(&scene) {
                    Ok(_) => return Ok(()),
                    Err((p, m)) if touches(&e.name, &p) => last = Some((p, m)),
                    Err(_) => {}
                }
            }
            match last {
                Some((p, m)) => Err(DatasetError::spec(
                    &path,
                    format!("value {v} gives an invalid scene: {p}: {m}"),
                )),
                None => Ok(()),
            }
        };
        for (e, values) in &self.sweep {
            for (i, v) in values.iter().enumerate() {
                probe(e, v, format!("{}[{i}]", e.spec_path))?;
            }
        }
        for (e, d) in &self.random {
            for (sub, v) in params::extreme_values(d) {
                probe(e, &v, format!("{}.{sub}", e.spec_path))?;
            }
        }
        Ok(())
    }

    /// Parse and validate a scene JSON value (and check the oracle class if asked for):
    /// `Err((scene path, message))`.
    fn validate(&self, v: &Value) -> Result<Scene, (String, String)> {
        let parts = |e: SceneError| match e {
            SceneError::Invalid { path, message } => (path, message),
            other => (String::new(), other.to_string()),
        };
        let file = scene_file_from_value(v).map_err(parts)?;
        let scene = file.validate().map_err(parts)?;
        if self.spec.outputs.oracle && self.spec.generator.is_none() {
            layered_from_scene(&scene).map_err(not_layered)?;
        }
        Ok(scene)
    }

    fn check_generator_class(&self) -> Result<(), DatasetError> {
        let (Some(g), true) = (&self.spec.generator, self.spec.outputs.oracle) else {
            return Ok(());
        };
        let (scene0, _) = self.values_applied(0)?;
        let file = scene_file_from_value(&scene0)
            .map_err(|e| DatasetError::spec("base_scene", e.to_string()))?;
        let scene = file
            .validate()
            .map_err(|e| super::spec::scene_error("base_scene", &e))?;
        for (field, object) in generator::probes(g, &scene) {
            let mut probe = file.clone();
            probe.objects = vec![object];
            let s = probe
                .validate()
                .map_err(|e| DatasetError::spec(format!("generator.{field}"), e.to_string()))?;
            if let Err(e) = layered_from_scene(&s) {
                // `e` itself, not `not_layered`'s reason, which would say the clause below twice.
                let reason = e.to_string();
                return Err(DatasetError::spec(
                    format!("generator.{field}"),
                    format!(
                        "draws scenes outside the oracle's exact class, but outputs.oracle is \
                         true: {reason}"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The base scene with item `index`'s sweep and random values applied.
    fn values_applied(&self, index: u64) -> Result<(Value, BTreeMap<String, Value>), DatasetError> {
        let mut scene = self.base.clone();
        let mut values = BTreeMap::new();
        let fps = self.spec.frame_rate_fps;
        let mut c = index % self.combinations;
        let mut picks = vec![0usize; self.sweep.len()];
        for (k, (_, vals)) in self.sweep.iter().enumerate().rev() {
            let n = vals.len() as u64;
            picks[k] = (c % n) as usize;
            c /= n;
        }
        for ((e, vals), &pick) in self.sweep.iter().zip(&picks) {
            let v = &vals[pick];
            params::apply(&mut scene, &e.param, v, fps)
                .map_err(|m| DatasetError::spec(format!("{}[{pick}]", e.spec_path), m))?;
            values.insert(e.name.clone(), v.clone());
        }
        for (e, d) in &self.random {
            let mut rng = keyed_rng(self.spec.seed, &[PARAMS_DOMAIN, index, hash_str(&e.name)]);
            let v = params::draw(d, &mut rng);
            params::apply(&mut scene, &e.param, &v, fps)
                .map_err(|m| DatasetError::spec(&e.spec_path, m))?;
            values.insert(e.name.clone(), v);
        }
        Ok((scene, values))
    }

    /// The spec path to blame for a problem at scene path `scene_path` of item `index`.
    fn blame(&self, scene_path: &str) -> String {
        let hit = |name: &str| touches(name, scene_path);
        let from_params = self
            .sweep
            .iter()
            .map(|(e, _)| e)
            .chain(self.random.iter().map(|(e, _)| e))
            .find(|e| hit(&e.name))
            .map(|e| e.spec_path.clone());
        if let Some(p) = from_params {
            return p;
        }
        if let Some(rest) = scene_path.strip_prefix("objects[")
            && let Some((n, _)) = rest.split_once(']')
            && n.parse::<usize>().is_ok_and(|n| n >= self.base_objects)
        {
            return "generator".to_owned();
        }
        join("base_scene", scene_path)
    }

    fn item_error(
        &self,
        index: u64,
        values: &BTreeMap<String, Value>,
        scene_path: &str,
        m: &str,
    ) -> DatasetError {
        let shown: Vec<String> = values
            .iter()
            .filter(|(k, _)| k.as_str() != "render.seed")
            .map(|(k, v)| format!("{k} = {v}"))
            .collect();
        let with = if shown.is_empty() {
            String::new()
        } else {
            format!(" ({})", shown.join(", "))
        };
        let at = if scene_path.is_empty() {
            String::new()
        } else {
            format!("{scene_path}: ")
        };
        DatasetError::spec(
            self.blame(scene_path),
            format!("item {index}{with}: {at}{m}"),
        )
    }

    /// Plan item `index` (`< item_count`).
    pub fn plan(&self, index: u64) -> Result<ItemPlan, DatasetError> {
        let (mut scene_v, mut values) = self.values_applied(index)?;
        let seed = match self.spec.render_seed {
            RenderSeed::PerItem if !values.contains_key("render.seed") => {
                let s = hash_keys(self.spec.seed, &[RENDER_SEED_DOMAIN, index]);
                params::apply(
                    &mut scene_v,
                    &Param::parse("render.seed").expect("a scene path"),
                    &Value::from(s),
                    self.spec.frame_rate_fps,
                )
                .map_err(|m| DatasetError::spec("render_seed", m))?;
                values.insert("render.seed".into(), Value::from(s));
                s
            }
            _ => scene_v
                .pointer("/render/seed")
                .and_then(Value::as_u64)
                .unwrap_or(0),
        };
        let parts = |e: SceneError| match e {
            SceneError::Invalid { path, message } => (path, message),
            other => (String::new(), other.to_string()),
        };
        let fail = |(p, m): (String, String)| self.item_error(index, &values, &p, &m);
        let mut scene_file = scene_file_from_value(&scene_v).map_err(|e| fail(parts(e)))?;
        let mut scene = scene_file.validate().map_err(|e| fail(parts(e)))?;
        if let Some(g) = &self.spec.generator {
            if generator::may_move(g) && scene.camera.shutter.is_none() {
                return Err(self.item_error(
                    index,
                    &values,
                    "",
                    "generator.motion_px asks for moving layers but the scene has no \
                     camera.shutter",
                ));
            }
            scene_file
                .objects
                .extend(generator::generate(g, self.spec.seed, index, &scene));
            scene = scene_file.validate().map_err(|e| fail(parts(e)))?;
        }
        let layered = if self.spec.outputs.oracle {
            Some(layered_from_scene(&scene).map_err(|e| fail(not_layered(e)))?)
        } else {
            None
        };
        Ok(ItemPlan {
            index,
            id: self.id(index),
            parameters: values,
            seed,
            scene_file,
            scene,
            layered,
        })
    }

    /// Plan every item once (in parallel) and refuse the spec before anything is rendered: the
    /// first item (by index) that cannot be planned, and, unless `allow_large`, a build over the
    /// stated budgets: more than [`MAX_CHECKED_ITEMS`] items (checked before any planning), an
    /// item `in_shard` selects over the render or oracle budget of `camsim::ops` (named by its
    /// id), or more than [`MAX_SHARD_CAMERA_SAMPLES`] camera samples in those items. A spec whose
    /// item 9 999 is impossible is refused before item 0 is built.
    ///
    /// # Errors
    /// The planning error of the first failing item, or [`DatasetError::Spec`] at `items` or at
    /// the item's id, naming the limit and `allow_large`.
    pub fn check(
        &self,
        in_shard: impl Fn(u64) -> bool + Sync,
        allow_large: bool,
    ) -> Result<(), DatasetError> {
        if !allow_large && self.item_count > MAX_CHECKED_ITEMS {
            return Err(DatasetError::spec(
                "items",
                format!(
                    "{} items exceed MAX_CHECKED_ITEMS = {MAX_CHECKED_ITEMS} (every item is planned \
                     and checked before the build starts); split the spec or pass allow_large \
                     (`--allow-large`)",
                    self.item_count
                ),
            ));
        }
        let samples = (0..self.item_count)
            .into_par_iter()
            .map(|i| {
                let plan = self.plan(i).map_err(|e| (i, e))?;
                if allow_large || !in_shard(i) {
                    return Ok(0);
                }
                self.item_samples(&plan).map_err(|e| (i, e))
            })
            .reduce(|| Ok(0), first_error_or_sum)
            .map_err(|(_, e)| e)?;
        if samples > MAX_SHARD_CAMERA_SAMPLES {
            return Err(DatasetError::spec(
                "items",
                format!(
                    "the shard renders {samples} camera samples, over MAX_SHARD_CAMERA_SAMPLES = \
                     {MAX_SHARD_CAMERA_SAMPLES} (hours of rendering); build it in more shards \
                     (`--shard K/N`) or pass allow_large (`--allow-large`)"
                ),
            ));
        }
        Ok(())
    }

    /// An item's camera samples, after its render (and oracle) passed the `camsim::ops` budgets.
    fn item_samples(&self, plan: &ItemPlan) -> Result<u64, DatasetError> {
        let (w, h) = (plan.scene.camera.width_px, plan.scene.camera.height_px);
        let spp = plan.scene.render.spp;
        let over = |e: camsim::ops::ParamError| {
            DatasetError::spec(
                format!("items[{}]", plan.id),
                format!("{w}×{h} px at {spp} spp: {e}; pass allow_large (`--allow-large`)"),
            )
        };
        camsim::ops::check_render_budget(w, h, spp, false).map_err(over)?;
        if self.spec.outputs.oracle {
            camsim::ops::check_oracle_budget(w, h, false).map_err(over)?;
        }
        Ok(u64::from(w) * u64::from(h) * u64::from(spp))
    }
}

/// Combine two partial results of [`Planner::check`]: the error of the lower item index wins
/// (whatever order the threads finish in), otherwise the sample counts add up.
fn first_error_or_sum(
    a: Result<u64, (u64, DatasetError)>,
    b: Result<u64, (u64, DatasetError)>,
) -> Result<u64, (u64, DatasetError)> {
    match (a, b) {
        (Err(x), Err(y)) => Err(if y.0 < x.0 { y } else { x }),
        (Err(x), Ok(_)) | (Ok(_), Err(x)) => Err(x),
        (Ok(x), Ok(y)) => Ok(x.saturating_add(y)),
    }
}

/// Whether a problem at scene path `at` concerns parameter `name`: one is inside the other.
fn touches(name: &str, at: &str) -> bool {
    let inside = |a: &str, b: &str| {
        a == b || a.starts_with(&format!("{b}.")) || a.starts_with(&format!("{b}["))
    };
    !at.is_empty() && (inside(at, name) || inside(name, at))
}

/// An oracle-class refusal as (scene path, message).
fn not_layered(e: NotLayered) -> (String, String) {
    let path = match &e {
        NotLayered::Object { index, .. } => format!("objects[{index}]"),
        NotLayered::Camera { field, .. } => format!("camera.{field}"),
        NotLayered::CoplanarOverlap { second, .. } => format!("objects[{second}]"),
    };
    (
        path,
        format!("outside the oracle's exact class, but outputs.oracle is true: {e}"),
    )
}

fn check_outputs(spec: &DatasetSpec) -> Result<(), DatasetError> {
    let o = &spec.outputs;
    let t = o.oracle_tolerance;
    if !(t.is_finite() && (1e-9..=1e-2).contains(&t)) {
        return Err(DatasetError::spec(
            "outputs.oracle_tolerance",
            format!("must be in [1e-9, 1e-2], got {t}"),
        ));
    }
    if !o.render && !o.oracle {
        return Err(DatasetError::spec(
            "outputs",
            "nothing to write: set outputs.render or outputs.oracle",
        ));
    }
    for (flag, on) in [("defocus", o.defocus), ("pinhole", o.pinhole)] {
        if on && !o.render {
            return Err(DatasetError::spec(
                format!("outputs.{flag}"),
                "needs outputs.render (it is derived from the render's camera and depth)",
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn planner(body: &str) -> Result<Planner, DatasetError> {
        let text = format!(
            r#"{{"format_version": 1, "seed": 5, "base_scene": {{"camera": {{"resolution_px": [8, 6],
            "sensor_width_mm": 6, "focal_length_mm": 50, "f_number": 2, "focus_distance_m": 1,
            "shutter": {{"open_s": 0, "close_s": 0.01}}}},
            "objects": [{{"type": "rectangle", "center_m": [0, 0, 2], "u_m": [0.1, 0, 0],
            "v_m": [0, -0.1, 0], "emission": [1, 1, 1]}}]}}{body}}}"#
        );
        Planner::new(DatasetSpec::from_json_str(&text, Path::new("."))?)
    }

    #[test]
    fn budgets_refuse_just_over_each_limit_and_allow_large_lifts_them() {
        let all = |_: u64| true;
        let e = planner(&format!(r#", "items": {}"#, MAX_CHECKED_ITEMS + 1)).unwrap();
        let err = e.check(all, false).unwrap_err();
        assert_eq!(err.path(), "items");
        assert!(err.to_string().contains("MAX_CHECKED_ITEMS"), "{err}");
        // 8 × 6 px at 2²⁰ spp is 48·2²⁰ camera samples an item: 21 846 items are just over
        // 2⁴⁰, 21 845 just under.
        let spp = r#", "sweep": {"render.spp": [1048576]}"#;
        let p = |n: u64| planner(&format!(r#", "items": {n}{spp}"#)).unwrap();
        p(21845).check(all, false).unwrap();
        let err = p(21846).check(all, false).unwrap_err();
        assert!(
            err.to_string().contains("MAX_SHARD_CAMERA_SAMPLES"),
            "{err}"
        );
        p(21846).check(|i| i % 2 == 0, false).unwrap();
        p(21846).check(all, true).unwrap();
        let err = planner(r#", "sweep": {"camera.resolution_px": [[8, 6], [16384, 4097]]}"#)
            .unwrap()
            .check(all, false)
            .unwrap_err();
        assert_eq!(err.path(), "items[000001]", "{err}");
        assert!(err.to_string().contains("MAX_RENDER_PIXELS"), "{err}");
    }

    /// `check` plans each item once and reports the lowest failing index, however the threads
    /// split the range: a budget refusal of item 1 wins over a planning error of item 6.
    #[test]
    fn the_single_planning_pass_blames_the_first_failing_item() {
        let p = planner(
            r#", "items": 8, "sweep": {"camera.focal_length_mm": [50, 85],
            "camera.focus_distance_m": [1, 0.06], "camera.resolution_px": [[8, 6], [16384, 4097]]}"#,
        )
        .unwrap();
        let err = p.check(|_| true, false).unwrap_err();
        assert_eq!(err.path(), "items[000001]", "{err}");
        let err = p.check(|_| true, true).unwrap_err();
        assert!(err.to_string().contains("item 6"), "{err}");
        let e = |i| Err((i, DatasetError::spec("items", "x")));
        assert_eq!(first_error_or_sum(e(3), e(1)).unwrap_err().0, 1);
        assert_eq!(first_error_or_sum(Ok(2), e(5)).unwrap_err().0, 5);
        assert_eq!(first_error_or_sum(Ok(2), Ok(u64::MAX)).unwrap(), u64::MAX);
    }

    #[test]
    fn sweeps_cycle_with_the_first_key_slowest() {
        let p = planner(
            r#", "items": 5, "sweep": {"camera.f_number": [2, 4], "render.spp": [1, 2, 3]}"#,
        )
        .unwrap();
        assert_eq!(p.combinations(), 6);
        let got: Vec<(f64, u64)> = (0..5)
            .map(|i| {
                let it = p.plan(i).unwrap();
                (
                    it.parameters["camera.f_number"].as_f64().unwrap(),
                    it.parameters["render.spp"].as_u64().unwrap(),
                )
            })
            .collect();
        assert_eq!(got, [(2.0, 1), (2.0, 2), (2.0, 3), (4.0, 1), (4.0, 2)]);
    }

    #[test]
    fn items_depend_on_spec_and_index_only() {
        let p = planner(
            r#", "items": 9, "random": {"camera.focus_distance_m": {"log_uniform": [0.5, 2]}},
            "generator": {"layers": [1, 3], "depth_over_focus": [0.5, 2], "size_over_view": [0.1, 0.5],
            "radiance": [0, 1], "motion_px": [0, 4]}"#,
        )
        .unwrap();
        let a = p.plan(7).unwrap();
        let again = p.clone().plan(7).unwrap();
        assert_eq!(a.scene_file, again.scene_file);
        assert_eq!(a.seed, again.seed);
        assert_ne!(p.plan(6).unwrap().scene_file, a.scene_file);
        assert_ne!(p.plan(6).unwrap().seed, a.seed);
        assert_eq!(p.id(7), "000007");
    }

    #[test]
    fn bad_values_name_their_spec_entry() {
        let e = planner(r#", "sweep": {"camera.focus_distance_m": [1, 0.03]}"#).unwrap_err();
        assert_eq!(e.path(), r#"sweep["camera.focus_distance_m"][1]"#, "{e}");
        assert!(e.to_string().contains("must exceed focal length"), "{e}");
        let e = planner(r#", "sweep": {"camera.f_number": []}"#).unwrap_err();
        assert_eq!(e.path(), r#"sweep["camera.f_number"]"#);
        assert!(e.to_string().contains("empty sweep"), "{e}");
        let e = planner(r#", "random": {"camera.fnumber": {"uniform": [1, 2]}}"#).unwrap_err();
        assert_eq!(e.path(), r#"random["camera.fnumber"].uniform[0]"#, "{e}");
        assert!(e.to_string().contains("unknown field `fnumber`"), "{e}");
        let e = planner(r#", "sweep": {"aperture_blades": [5]}"#).unwrap_err();
        assert!(e.to_string().contains("unknown parameter"), "{e}");
    }

    #[test]
    fn interactions_are_caught_before_building() {
        // f = 50 mm is fine with focus 0.06 m, f = 85 mm is not: only the pair fails.
        let e = planner(
            r#", "sweep": {"camera.focal_length_mm": [50, 85], "camera.focus_distance_m": [1, 0.06]}"#,
        )
        .unwrap()
        .check(|_| false, true)
        .unwrap_err();
        assert!(e.to_string().contains("item 3"), "{e}");
        assert_eq!(e.path(), r#"sweep["camera.focus_distance_m"]"#, "{e}");
    }

    #[test]
    fn generator_outside_the_exact_class_is_refused_with_oracle_output() {
        let g = r#""generator": {"layers": [1, 2], "depth_over_focus": [0.5, 2],
            "size_over_view": [0.1, 0.5], "radiance": [0, 1]"#;
        let e = planner(&format!(
            r#", {g}, "shapes": ["rectangle", "disk"]}}, "outputs": {{"oracle": true}}"#
        ))
        .unwrap_err();
        assert_eq!(e.path(), "generator.shapes[1]", "{e}");
        let e = planner(&format!(
            r#", {g}, "rotation_deg": [0, 30]}}, "outputs": {{"oracle": true}}"#
        ))
        .unwrap_err();
        assert_eq!(e.path(), "generator.rotation_deg", "{e}");
        // The same ranges are fine without oracle output.
        planner(&format!(
            r#", {g}, "shapes": ["disk", "sphere"], "rotation_deg": [0, 30]}}"#
        ))
        .unwrap()
        .check(|_| false, true)
        .unwrap();
        planner(&format!(r#", {g}}}, "outputs": {{"oracle": true}}"#))
            .unwrap()
            .check(|_| false, true)
            .unwrap();
    }
}
