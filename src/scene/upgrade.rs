//! Scene format 1 → 2: the renames of [`RENAMED_IN_FORMAT_2`], applied where format 1 had them.

use super::spec::{RENAMED_IN_FORMAT_2, SCENE_FORMAT_VERSION};
use super::{SceneError, SceneFile};
use serde_json::{Map, Value};

fn invalid(path: impl Into<String>, message: impl Into<String>) -> SceneError {
    SceneError::Invalid {
        path: path.into(),
        message: message.into(),
    }
}

/// Rename format 1 keys of one JSON object (camera, object, SDF node or light) in place.
fn rename_keys(obj: &mut Map<String, Value>) {
    for (old, new) in RENAMED_IN_FORMAT_2 {
        if let Some(v) = obj.remove(old) {
            obj.insert(new.to_owned(), v);
        }
    }
}

fn upgrade_sdf(node: &mut Value) {
    let Some(obj) = node.as_object_mut() else {
        return;
    };
    rename_keys(obj);
    if let Some(Value::Array(children)) = obj.get_mut("children") {
        children.iter_mut().for_each(upgrade_sdf);
    }
}

fn each_object(doc: &mut Map<String, Value>, key: &str, f: impl Fn(&mut Map<String, Value>)) {
    if let Some(Value::Array(items)) = doc.get_mut(key) {
        items
            .iter_mut()
            .filter_map(Value::as_object_mut)
            .for_each(f);
    }
}

/// A format 1 scene file's JSON text rewritten as format 2 (pretty JSON, `"version": 2`), or the
/// first problem with its JSON path. The result is parsed as a [`SceneFile`] (not range-checked:
/// `camsim scene --check` does that).
///
/// ```
/// let v1 = r#"{"camera": {"resolution": [4, 3], "sensor_width_mm": 36, "focal_length_mm": 50,
///   "f_number": 2, "focus_distance_m": 2, "position": [0, 0, 0]},
///   "objects": [{"type": "sphere", "center": [0, 0, 3], "radius": 0.5}]}"#;
/// let v2 = camsim::scene::upgrade_from_format_1(v1).unwrap();
/// assert!(v2.contains("\"radius_m\": 0.5") && v2.contains("\"version\": 2"));
/// camsim::scene::Scene::from_json_str(&v2).unwrap();
/// ```
pub fn upgrade_from_format_1(text: &str) -> Result<String, SceneError> {
    let mut value: Value =
        serde_json::from_str(text).map_err(|e| invalid("", format!("not JSON: {e}")))?;
    let Some(doc) = value.as_object_mut() else {
        return Err(invalid("", "a scene file is a JSON object"));
    };
    match doc.get("version").map(Value::as_u64) {
        None | Some(Some(1)) => {}
        Some(v) => {
            return Err(invalid(
                "version",
                format!(
                    "only format 1 files are upgraded, got {}",
                    v.map_or("a non-integer".to_owned(), |v| v.to_string())
                ),
            ));
        }
    }
    doc.insert("version".into(), SCENE_FORMAT_VERSION.into());
    if let Some(Value::Object(camera)) = doc.get_mut("camera") {
        rename_keys(camera);
    }
    each_object(doc, "objects", |o| {
        rename_keys(o);
        if let Some(sdf) = o.get_mut("sdf") {
            upgrade_sdf(sdf);
        }
    });
    each_object(doc, "lights", rename_keys);
    let file = SceneFile::from_json_str(&value.to_string())?;
    Ok(file.to_json_string() + "\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_renamed_field_is_upgraded_where_format_1_had_it() {
        let v1 = r#"{
          "camera": {"resolution": [8, 6], "sensor_width_mm": 36, "focal_length_mm": 50,
            "f_number": 2, "focus_distance_m": 2, "position": [0, 0, -1], "look_at": [0, 0, 1]},
          "objects": [
            {"type": "rectangle", "center": [0, 0, 3], "u": [1, 0, 0], "v": [0, 1, 0]},
            {"type": "plane", "point": [0, -1, 0], "normal": [0, 1, 0]},
            {"type": "sdf", "sdf": {"type": "smooth_union", "blend_m": 0.1, "children": [
              {"type": "box", "center": [0, 0, 4], "half_extents": [1, 1, 1]},
              {"type": "sphere", "center": [1, 0, 4], "radius": 0.5}]}}],
          "lights": [{"type": "point", "position": [0, 2, 0], "intensity": [1, 1, 1]},
            {"type": "rectangle", "center": [0, 3, 3], "u": [1, 0, 0], "v": [0, 0, 1],
             "radiance": [1, 1, 1]}]
        }"#;
        let v2 = upgrade_from_format_1(v1).unwrap();
        let s = crate::scene::Scene::from_json_str(&v2).unwrap();
        assert_eq!(
            s.camera.frame.position_m(),
            glam::DVec3::new(0.0, 0.0, -1.0)
        );
        assert_eq!(s.objects.len(), 3);
        for (old, _) in RENAMED_IN_FORMAT_2 {
            assert!(!v2.contains(&format!("\"{old}\":")), "{old} left in {v2}");
        }
        // The v1 text itself is refused, naming the new names.
        let e = crate::scene::Scene::from_json_str(v1).unwrap_err();
        assert_eq!(e.path(), "camera.resolution", "{e}");
        assert!(e.to_string().contains("renamed it `resolution_px`"), "{e}");
        // A format 2 file is not "upgraded" again.
        assert_eq!(upgrade_from_format_1(&v2).unwrap_err().path(), "version");
    }
}
