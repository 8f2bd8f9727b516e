//! `camsim.Scene`, `camsim.load_scene` and `camsim.export_mitsuba`.

use crate::convert::value_error;
use crate::entry;
use camsim::export::ExportScene;
use camsim::export::mitsuba::{Plugin, Value, scene_plugin};
use camsim::oracle::{channels::ExactScene, convert::layered_from_scene, layered::LayeredScene};
use camsim::scene::Scene as CoreScene;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};
use std::path::PathBuf;

/// A validated camsim scene (scene format 2, `docs/scene-format.md`).
#[pyclass(name = "Scene", module = "camsim", frozen)]
pub struct Scene {
    /// The JSON text it was read from.
    pub(crate) json: String,
    /// Where it came from, for messages (a path, `<json>` or `<dict>`).
    pub(crate) source: String,
    pub(crate) scene: CoreScene,
}

impl Scene {
    fn parse(json: String, source: String) -> PyResult<Self> {
        let scene =
            CoreScene::from_json_str(&json).map_err(|e| value_error(format!("{source}: {e}")))?;
        Ok(Self {
            json,
            source,
            scene,
        })
    }

    /// The scene in the oracle's exact class, or a `ValueError` naming the object and condition.
    pub(crate) fn layered(&self) -> PyResult<LayeredScene> {
        layered_from_scene(&self.scene).map_err(|e| {
            value_error(format!(
                "{}: outside the oracle's exact class (layered fronto-parallel scenes): {e}",
                self.source
            ))
        })
    }

    /// The scene in any of the oracle's exact classes (per channel with `camera.chromatic`).
    pub(crate) fn exact(&self) -> PyResult<ExactScene> {
        ExactScene::from_scene(&self.scene).map_err(|e| {
            value_error(format!(
                "{}: outside the oracle's exact class (layered fronto-parallel scenes): {e}",
                self.source
            ))
        })
    }

    /// `[width, height]`, pixels.
    pub(crate) fn resolution(&self) -> [u32; 2] {
        [self.scene.camera.width_px, self.scene.camera.height_px]
    }

    /// `scene_sha256` of the scene (the SHA-256 of its canonical JSON), as the CLI and the
    /// oracle EXR name it.
    pub(crate) fn sha256(&self) -> PyResult<String> {
        let file = camsim::scene::SceneFile::from_json_str(&self.json)
            .map_err(|e| value_error(format!("{}: {e}", self.source)))?;
        Ok(camsim::io::scene_sha256(&file))
    }
}

#[pymethods]
impl Scene {
    /// Parse and validate scene JSON text.
    #[staticmethod]
    fn from_json(text: &Bound<'_, PyAny>) -> PyResult<Self> {
        entry("Scene.from_json", || {
            let text = text
                .cast::<PyString>()
                .map_err(|_| PyTypeError::new_err("Scene.from_json() needs a str of JSON text"))?;
            Self::parse(text.to_cow()?.into_owned(), "<json>".to_owned())
        })
    }

    /// Validate a scene given as a dict (the JSON document's structure).
    #[staticmethod]
    fn from_dict(py: Python<'_>, d: &Bound<'_, PyAny>) -> PyResult<Self> {
        entry("Scene.from_dict", || {
            if !d.is_instance_of::<PyDict>() {
                return Err(PyTypeError::new_err(format!(
                    "Scene.from_dict() needs a dict, got {}",
                    d.get_type().name()?
                )));
            }
            let text: String = py
                .import("json")?
                .call_method1("dumps", (d,))
                .map_err(|e| value_error(format!("<dict>: not JSON-serialisable: {e}")))?
                .extract()?;
            Self::parse(text, "<dict>".to_owned())
        })
    }

    /// `(width, height)`, pixels.
    #[getter]
    fn resolution_px(&self) -> PyResult<(u32, u32)> {
        entry("Scene.resolution_px", || {
            let [w, h] = self.resolution();
            Ok((w, h))
        })
    }

    /// Whether the exact image oracle applies (`oracle`, `check_image`; per channel with
    /// `camera.chromatic`, which `check_replicates` and `SequentialJudge` refuse).
    #[getter]
    fn is_layered(&self) -> PyResult<bool> {
        entry("Scene.is_layered", || {
            Ok(ExactScene::from_scene(&self.scene).is_ok())
        })
    }

    /// The scene's JSON text, as given.
    fn to_json(&self) -> PyResult<String> {
        entry("Scene.to_json", || Ok(self.json.clone()))
    }

    /// The scene as a dict (`json.loads` of its text).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        entry("Scene.to_dict", || {
            py.import("json")?.call_method1("loads", (&self.json,))
        })
    }

    fn __repr__(&self) -> String {
        let [w, h] = self.resolution();
        let cam = &self.scene.camera;
        format!(
            "camsim.Scene({}: {w}x{h} px, f = {} mm, N = {}, focus {} m, {} object(s), {} spp)",
            self.source,
            cam.lens.focal_length_m() * 1e3,
            cam.lens.f_number(),
            cam.lens.focus_distance_m(),
            self.scene.objects.len(),
            self.scene.render.spp
        )
    }
}

/// Read and validate a scene file (JSON, scene format 2, `docs/scene-format.md`): every length
/// carries its unit in its name (`center_m`, `focal_length_mm`). Errors name the JSON path.
#[pyfunction]
fn load_scene(path: PathBuf) -> PyResult<Scene> {
    entry("load_scene", || {
        let source = path.display().to_string();
        let json = std::fs::read_to_string(&path)
            .map_err(|e| value_error(format!("cannot read scene {source}: {e}")))?;
        Scene::parse(json, source)
    })
}

/// A scene argument: a `Scene`, or (for convenience) a path to a scene file.
pub(crate) fn scene_arg(obj: &Bound<'_, PyAny>) -> PyResult<Py<Scene>> {
    if let Ok(s) = obj.cast::<Scene>() {
        return Ok(s.clone().unbind());
    }
    if let Ok(path) = obj.extract::<PathBuf>() {
        return Py::new(obj.py(), load_scene(path)?);
    }
    Err(PyTypeError::new_err(format!(
        "scene must be a camsim.Scene or a path, got {}",
        obj.get_type().name()?
    )))
}

fn py_value<'py>(
    py: Python<'py>,
    v: &Value,
    transform: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Float(x) => x.into_pyobject(py)?.into_any(),
        Value::Integer(n) => n.into_pyobject(py)?.into_any(),
        Value::Str(s) => s.into_pyobject(py)?.into_any(),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Rgb(c) => {
            let d = PyDict::new(py);
            d.set_item("type", "rgb")?;
            d.set_item("value", c.to_vec())?;
            d.into_any()
        }
        Value::Point(c) => PyList::new(py, c)?.into_any(),
        Value::Transform(m) => {
            let rows = PyList::new(py, m.iter().map(|r| r.to_vec()))?;
            match transform {
                Some(f) => f.call1((rows,))?,
                None => rows.into_any(),
            }
        }
        Value::Plugin(p) => py_plugin(py, p, transform)?.into_any(),
    })
}

fn py_plugin<'py>(
    py: Python<'py>,
    p: &Plugin,
    transform: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("type", p.plugin_type)?;
    for (name, v) in &p.props {
        d.set_item(name, py_value(py, v, transform)?)?;
    }
    Ok(d)
}

/// The scene as a Mitsuba 3 `load_dict` dict: the tree `camsim export mitsuba --format dict` writes
/// (thinlens sensor, hdrfilm float32 with a box filter, independent sampler, path max_depth 1).
///
/// `transform`: called on every 4×4 row-major matrix (a list of 4 lists); pass
/// `mitsuba.ScalarTransform4f` to get a dict `mitsuba.load_dict` accepts. None leaves the lists.
/// Lit scenes (point and rectangle lights on albedo surfaces) export with Mitsuba's `direct`
/// integrator. What Mitsuba cannot express (non-circular apertures, focal spheres, motion, an
/// emitting object or a background in a lit scene, directional lights) raises `ValueError`
/// naming the JSON path; camsim never approximates.
#[pyfunction]
#[pyo3(signature = (scene, *, transform=None))]
fn export_mitsuba<'py>(
    py: Python<'py>,
    scene: &Bound<'py, PyAny>,
    transform: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    entry("export_mitsuba", || {
        let scene = scene_arg(scene)?;
        let s = scene.get();
        let export = ExportScene::from_lit_scene(&s.scene)
            .map_err(|e| value_error(format!("{}: {e}", s.source)))?;
        let root = scene_plugin(&export).map_err(|e| value_error(format!("{}: {e}", s.source)))?;
        if let Some(f) = &transform
            && !f.is_callable()
        {
            return Err(PyTypeError::new_err(
                "transform must be callable (e.g. mitsuba.ScalarTransform4f) or None",
            ));
        }
        py_plugin(py, &root, transform.as_ref())
    })
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Scene>()?;
    m.add_function(wrap_pyfunction!(load_scene, m)?)?;
    m.add_function(wrap_pyfunction!(export_mitsuba, m)?)?;
    Ok(())
}
