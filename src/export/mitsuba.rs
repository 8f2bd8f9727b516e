//! Mitsuba 3 export: a `load_dict` Python module or a Mitsuba XML file, built from one plugin tree.
//!
//! The mapping (derived and tested in `papers/mitsuba-conventions.md`):
//! - `thinlens` sensor, `fov_axis = "x"`, `fov = 2·atan(w/2d)` with `d = v` under physical framing
//!   and `d = f` under focal-length framing; `aperture_radius = A/2`; `focus_distance = S1`;
//!   `to_world` columns `(−right, image_up, forward, position)` (Mitsuba's camera +X is image left).
//! - `hdrfilm` rgb float32 with a `box` rfilter; `independent` sampler with the scene's spp and seed.
//! - Rectangle: Mitsuba's `rectangle` spans [−1,1]² in z = 0 with normal +z, so
//!   `to_world = [u | v | n̂ | center]`, `n̂ = normalize(u × v)`. Disk: `[r·t₁ | r·t₂ | n̂ | center]`.
//!   Area emitters are one-sided along the transformed +z, which is the camsim normal.
//! - Checkerboard: Mitsuba shows `color0` where `frac(u′) > ½` equals `frac(v′) > ½`; with rectangle
//!   uv = ((x+1)/2, (y+1)/2), the transform `u′ = u·|u|/size − |u|/(2·size)` (same for v) gives
//!   `floor(2u′) = floor(s/size)`, camsim's cell index.
//! - Background: `constant` emitter; integrator `path` with `max_depth = 1`.
//! - Lit scenes (`ExportScene::from_lit_scene`): albedo surfaces as `diffuse` BSDFs (no emitter),
//!   point lights as `point` emitters, rectangle lights as black one-sided rectangles with an
//!   `area` emitter; integrator `direct`, one emitter sample, no BSDF samples. Refused
//!   there: emitting objects, a background and directional lights (in Mitsuba every emitter
//!   lights the surfaces; in camsim only `lights` do).

use super::camera::CameraMapping;
use super::input::{Emission, ExportScene, Object, TargetCamera};
use super::{EXPORTER_VERSION, ExportError};
use glam::DVec3;
use std::fmt::Write;

/// A Mitsuba property value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// `<float>` / a Python float.
    Float(f64),
    /// `<integer>` / a Python int.
    Integer(i64),
    /// `<string>` / a Python str.
    Str(String),
    /// `<boolean>` / a Python bool.
    Bool(bool),
    /// `<rgb>` / `{'type': 'rgb', 'value': [...]}`: linear RGB.
    Rgb([f64; 3]),
    /// A 3D point, metres.
    Point([f64; 3]),
    /// Row-major 4×4 matrix.
    Transform([[f64; 4]; 4]),
    /// A nested plugin.
    Plugin(Plugin),
}

/// A Mitsuba plugin: its category (the XML tag), type and named properties, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct Plugin {
    /// Category, the XML tag (`sensor`, `shape`, `emitter`, ...).
    pub(crate) category: &'static str,
    /// Plugin type (`thinlens`, `rectangle`, ...).
    pub plugin_type: &'static str,
    /// Named properties, in output order.
    pub props: Vec<(String, Value)>,
}

impl Plugin {
    fn new(category: &'static str, plugin_type: &'static str) -> Self {
        Self {
            category,
            plugin_type,
            props: Vec::new(),
        }
    }
    fn with(mut self, name: &str, value: Value) -> Self {
        self.props.push((name.to_string(), value));
        self
    }
    /// The property `name`, if set.
    #[must_use]
    pub fn get(&self, name: &str) -> Option<&Value> {
        self.props.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }
}

/// Output syntax.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// A Python module defining `scene_dict()` for `mi.load_dict`.
    Dict,
    /// Mitsuba 3 XML (`mi.load_file`).
    Xml,
}

/// Columns `(a, b, c, t)` as a row-major affine matrix.
fn columns(a: DVec3, b: DVec3, c: DVec3, t: DVec3) -> [[f64; 4]; 4] {
    [
        [a.x, b.x, c.x, t.x],
        [a.y, b.y, c.y, t.y],
        [a.z, b.z, c.z, t.z],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// The sensor's `to_world`: Mitsuba's camera looks down +z, +y up, +x image-left.
#[must_use]
pub(crate) fn sensor_to_world(cam: &CameraMapping) -> [[f64; 4]; 4] {
    columns(-cam.right, cam.image_up, cam.forward, cam.position)
}

/// `to_world` of Mitsuba's `rectangle` for a camsim rectangle.
#[must_use]
pub(crate) fn rectangle_to_world(center: DVec3, u: DVec3, v: DVec3) -> [[f64; 4]; 4] {
    columns(u, v, u.cross(v).normalize(), center)
}

/// `to_world` of Mitsuba's `disk` for a camsim disk.
#[must_use]
pub(crate) fn disk_to_world(center: DVec3, normal: DVec3, radius_m: f64) -> [[f64; 4]; 4] {
    let n = normal.normalize();
    let (t1, t2) = n.any_orthonormal_pair();
    // any_orthonormal_pair gives t1 × t2 = n, so the frame is right-handed and +z maps to n.
    columns(t1 * radius_m, t2 * radius_m, n, center)
}

/// The checkerboard `to_uv` for a rectangle with half-extents `u`, `v` and cell `size_m`.
#[must_use]
pub(crate) fn checkerboard_to_uv(u: DVec3, v: DVec3, size_m: f64) -> [[f64; 4]; 4] {
    let (a, b) = (u.length() / size_m, v.length() / size_m);
    [
        [a, 0.0, 0.0, -0.5 * a],
        [0.0, b, 0.0, -0.5 * b],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// A texture (`field` of the object at `path`: its emission or albedo) as a Mitsuba value.
fn texture(
    e: &Emission,
    rect: Option<(DVec3, DVec3)>,
    path: &str,
    field: &str,
) -> Result<Value, ExportError> {
    match (e, rect) {
        (Emission::Rgb(c), _) => Ok(Value::Rgb(*c)),
        (
            Emission::Checkerboard {
                color0,
                color1,
                size_m,
            },
            Some((u, v)),
        ) => Ok(Value::Plugin(
            Plugin::new("texture", "checkerboard")
                .with("color0", Value::Rgb(*color0))
                .with("color1", Value::Rgb(*color1))
                .with("to_uv", Value::Transform(checkerboard_to_uv(u, v, *size_m))),
        )),
        (Emission::Checkerboard { .. }, None) => Err(ExportError::Unsupported {
            path: format!("{path}.{field}"),
            what: "a checkerboard on a sphere or disk (camsim defines its cells on rectangles)"
                .into(),
        }),
    }
}

/// An object's shape plugin with its material: a black `diffuse` BSDF and an `area` emitter
/// for an emitting object; a `diffuse` BSDF of its reflectance, and no emitter, for an albedo
/// surface (`albedo`).
fn shape(obj: &Object, albedo: Option<&Emission>, path: &str) -> Result<Plugin, ExportError> {
    let (shape, e, rect) = match obj {
        Object::Sphere {
            center,
            radius_m,
            emission,
        } => (
            Plugin::new("shape", "sphere")
                .with("center", Value::Point(center.to_array()))
                .with("radius", Value::Float(*radius_m)),
            emission,
            None,
        ),
        Object::Rectangle {
            center,
            u,
            v,
            emission,
        } => (
            Plugin::new("shape", "rectangle").with(
                "to_world",
                Value::Transform(rectangle_to_world(*center, *u, *v)),
            ),
            emission,
            Some((*u, *v)),
        ),
        Object::Disk {
            center,
            normal,
            radius_m,
            emission,
        } => (
            Plugin::new("shape", "disk").with(
                "to_world",
                Value::Transform(disk_to_world(*center, *normal, *radius_m)),
            ),
            emission,
            None,
        ),
    };
    if let Some(a) = albedo {
        let bsdf =
            Plugin::new("bsdf", "diffuse").with("reflectance", texture(a, rect, path, "albedo")?);
        return Ok(shape.with("bsdf", Value::Plugin(bsdf)));
    }
    Ok(emitting(shape, texture(e, rect, path, "emission")?))
}

/// `shape` as a pure emitter: a black `diffuse` BSDF and an `area` emitter of `radiance`.
fn emitting(shape: Plugin, radiance: Value) -> Plugin {
    let black = Plugin::new("bsdf", "diffuse").with("reflectance", Value::Rgb([0.0; 3]));
    let emitter = Plugin::new("emitter", "area").with("radiance", radiance);
    shape
        .with("bsdf", Value::Plugin(black))
        .with("emitter", Value::Plugin(emitter))
}

/// Refuse what a lit scene would mean differently in Mitsuba: there every emitter lights the
/// diffuse surfaces (camsim's `lights` alone do), so emitting objects and a background are
/// refused, and directional lights are not written.
fn check_lit(scene: &ExportScene) -> Result<(), ExportError> {
    if !scene.is_lit() {
        return Ok(());
    }
    if scene.background != [0.0; 3] {
        return Err(ExportError::Unsupported {
            path: "background".into(),
            what: "a background in a lit scene (Mitsuba's constant emitter would light the \
                   surfaces; camsim's background does not)"
                .into(),
        });
    }
    for (i, obj) in scene.objects.iter().enumerate() {
        let e = match obj {
            Object::Sphere { emission, .. }
            | Object::Rectangle { emission, .. }
            | Object::Disk { emission, .. } => emission,
        };
        if *e != Emission::Rgb([0.0; 3]) {
            return Err(ExportError::Unsupported {
                path: format!("objects[{i}].emission"),
                what: "an emitting object in a lit scene (Mitsuba's area emitters light the \
                       diffuse surfaces; camsim's emission does not)"
                    .into(),
            });
        }
    }
    if let Some(i) =
        (scene.lights.iter()).position(|l| matches!(l, crate::scene::Light::Directional { .. }))
    {
        return Err(ExportError::Unsupported {
            path: format!("lights[{i}]"),
            what: "a directional light (not written by camsim's Mitsuba exporter)".into(),
        });
    }
    Ok(())
}

/// A light as Mitsuba plugins: a `point` emitter, or a `rectangle` shape (black, one-sided)
/// with an `area` emitter; camsim's rectangle lights are seen by camera rays as well.
fn light(l: &crate::scene::Light) -> Plugin {
    match *l {
        crate::scene::Light::Point {
            position,
            intensity,
        } => Plugin::new("emitter", "point")
            .with("position", Value::Point(position.to_array()))
            .with("intensity", Value::Rgb(intensity.to_array())),
        crate::scene::Light::Rectangle {
            center,
            u,
            v,
            radiance,
        } => emitting(
            Plugin::new("shape", "rectangle").with(
                "to_world",
                Value::Transform(rectangle_to_world(center, u, v)),
            ),
            Value::Rgb(radiance.to_array()),
        ),
        crate::scene::Light::Directional { .. } => unreachable!("refused by check_lit"),
    }
}

/// The integrator: emission only (`path`, depth 1), or for a lit scene `direct` with one
/// emitter sample (one light picked at random) and no BSDF samples per camera sample: direct
/// lighting, like camsim's. (Mitsuba 3.9.1 with `emitter_samples = 2`, `bsdf_samples = 0`
/// counted the point light of `lambert_spheres` twice: image mean 0.0899 against 0.0544, which
/// `emitter_samples = 1`, the default `direct` and `path` at depth 2 all give.)
fn integrator(scene: &ExportScene) -> Plugin {
    if !scene.is_lit() {
        return Plugin::new("integrator", "path").with("max_depth", Value::Integer(1));
    }
    Plugin::new("integrator", "direct")
        .with("emitter_samples", Value::Integer(1))
        .with("bsdf_samples", Value::Integer(0))
}

/// What Mitsuba 3's `thinlens` sensor expresses: a circular aperture focused on a plane.
pub(crate) const MITSUBA_CAMERA: TargetCamera = TargetCamera {
    renderer: "Mitsuba 3",
    polygon_blades: false,
    squeeze: false,
    focal_sphere: false,
    lens_file: false,
};

/// Refuse what Mitsuba 3's thinlens and static shapes cannot express.
fn check_expressible(scene: &ExportScene) -> Result<(), ExportError> {
    scene.refuse(&MITSUBA_CAMERA)?;
    check_lit(scene)?;
    if let Some(path) = scene.moving.first() {
        return Err(ExportError::Unsupported {
            path: path.clone(),
            what: "object motion (Mitsuba 3 shapes have no animated transforms)".into(),
        });
    }
    let fov_x_deg = CameraMapping::new(&scene.camera).fov_x_deg;
    if !(0.0 < fov_x_deg && fov_x_deg < 180.0) {
        return Err(ExportError::Field {
            path: "camera.sensor_width_mm".into(),
            message: "the angle of view must be in (0°, 180°)".into(),
        });
    }
    Ok(())
}

/// Near clip plane, metres: far below any sensible object distance, above f32 noise.
pub(crate) const NEAR_CLIP_M: f64 = 1e-4;

/// Build the Mitsuba scene tree (a `scene` plugin) for a camsim scene.
pub fn scene_plugin(scene: &ExportScene) -> Result<Plugin, ExportError> {
    check_expressible(scene)?;
    let cam = CameraMapping::new(&scene.camera);
    let (open_s, close_s) = scene.camera.shutter_interval_s();
    let [w, h] = cam.resolution_px;
    let film = Plugin::new("film", "hdrfilm")
        .with("width", Value::Integer(i64::from(w)))
        .with("height", Value::Integer(i64::from(h)))
        .with("pixel_format", Value::Str("rgb".into()))
        .with("component_format", Value::Str("float32".into()))
        .with("rfilter", Value::Plugin(Plugin::new("rfilter", "box")));
    let sampler = Plugin::new("sampler", "independent")
        .with("sample_count", Value::Integer(i64::from(scene.spp)))
        .with("seed", Value::Integer(scene.seed as i64));
    let sensor = Plugin::new("sensor", "thinlens")
        .with("fov", Value::Float(cam.fov_x_deg))
        .with("fov_axis", Value::Str("x".into()))
        .with("aperture_radius", Value::Float(cam.lens_radius_m))
        .with("focus_distance", Value::Float(cam.focus_distance_m))
        .with("near_clip", Value::Float(NEAR_CLIP_M))
        .with("far_clip", Value::Float(1e7))
        .with("shutter_open", Value::Float(open_s))
        .with("shutter_close", Value::Float(close_s.max(open_s)))
        .with("to_world", Value::Transform(sensor_to_world(&cam)))
        .with("film", Value::Plugin(film))
        .with("sampler", Value::Plugin(sampler));
    let mut root = Plugin::new("scene", "scene")
        .with("integrator", Value::Plugin(integrator(scene)))
        .with("sensor", Value::Plugin(sensor));
    if scene.background != [0.0; 3] {
        let bg = Plugin::new("emitter", "constant").with("radiance", Value::Rgb(scene.background));
        root = root.with("background", Value::Plugin(bg));
    }
    for (i, obj) in scene.objects.iter().enumerate() {
        root = root.with(
            &format!("object_{i}"),
            Value::Plugin(shape(
                obj,
                scene.albedo.get(i).and_then(Option::as_ref),
                &format!("objects[{i}]"),
            )?),
        );
    }
    for (i, l) in scene.lights.iter().enumerate() {
        root = root.with(&format!("light_{i}"), Value::Plugin(light(l)));
    }
    Ok(root)
}

/// Export a scene as text in `format`. `source` names the scene file in the header comment.
pub fn export(scene: &ExportScene, format: Format, source: &str) -> Result<String, ExportError> {
    let root = scene_plugin(scene)?;
    Ok(match format {
        Format::Dict => to_python(&root, scene, source),
        Format::Xml => to_xml(&root, source),
    })
}

/// Shortest round-trip decimal; both Python and Mitsuba's XML parser read it exactly.
fn num(x: f64) -> String {
    format!("{x:?}")
}

fn py_value(v: &Value, indent: usize, out: &mut String) {
    match v {
        Value::Float(x) => out.push_str(&num(*x)),
        Value::Integer(n) => out.push_str(&n.to_string()),
        Value::Str(s) => out.push_str(&format!("{s:?}")),
        Value::Bool(b) => out.push_str(if *b { "True" } else { "False" }),
        Value::Rgb(c) => {
            let _ = write!(
                out,
                "{{'type': 'rgb', 'value': [{}, {}, {}]}}",
                num(c[0]),
                num(c[1]),
                num(c[2])
            );
        }
        Value::Point(c) => {
            let _ = write!(out, "[{}, {}, {}]", num(c[0]), num(c[1]), num(c[2]));
        }
        Value::Transform(m) => {
            let rows: Vec<String> = m
                .iter()
                .map(|r| format!("[{}]", r.map(num).join(", ")))
                .collect();
            let _ = write!(out, "T([{}])", rows.join(", "));
        }
        Value::Plugin(p) => py_plugin(p, indent, out),
    }
}

fn py_plugin(p: &Plugin, indent: usize, out: &mut String) {
    let pad = " ".repeat(indent + 4);
    let _ = writeln!(out, "{{");
    let _ = writeln!(out, "{pad}'type': '{}',", p.plugin_type);
    for (name, v) in &p.props {
        let _ = write!(out, "{pad}'{name}': ");
        py_value(v, indent + 4, out);
        let _ = writeln!(out, ",");
    }
    let _ = write!(out, "{}}}", " ".repeat(indent));
}

fn to_python(root: &Plugin, scene: &ExportScene, source: &str) -> String {
    let mut body = String::new();
    py_plugin(root, 4, &mut body);
    format!(
        "# Mitsuba 3 scene generated by `camsim export mitsuba` (exporter version {EXPORTER_VERSION})\n\
         # from {source}. Call mi.set_variant(...) first, then mi.load_dict(scene_dict()).\n\
         import mitsuba as mi\n\n\
         EXPORTER_VERSION = \"{EXPORTER_VERSION}\"\nSPP = {}\nSEED = {}\n\n\n\
         def scene_dict():\n    T = mi.ScalarTransform4f\n    return {body}\n",
        scene.spp, scene.seed
    )
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn xml_value(name: &str, v: &Value, indent: usize, out: &mut String) {
    let pad = " ".repeat(indent);
    match v {
        Value::Float(x) => {
            let _ = writeln!(out, "{pad}<float name=\"{name}\" value=\"{}\"/>", num(*x));
        }
        Value::Integer(n) => {
            let _ = writeln!(out, "{pad}<integer name=\"{name}\" value=\"{n}\"/>");
        }
        Value::Str(s) => {
            let _ = writeln!(
                out,
                "{pad}<string name=\"{name}\" value=\"{}\"/>",
                xml_escape(s)
            );
        }
        Value::Bool(b) => {
            let _ = writeln!(out, "{pad}<boolean name=\"{name}\" value=\"{b}\"/>");
        }
        Value::Point(c) => {
            let _ = writeln!(
                out,
                "{pad}<point name=\"{name}\" x=\"{}\" y=\"{}\" z=\"{}\"/>",
                num(c[0]),
                num(c[1]),
                num(c[2])
            );
        }
        Value::Rgb(c) => {
            let _ = writeln!(
                out,
                "{pad}<rgb name=\"{name}\" value=\"{}, {}, {}\"/>",
                num(c[0]),
                num(c[1]),
                num(c[2])
            );
        }
        Value::Transform(m) => {
            let flat: Vec<String> = m.iter().flatten().map(|x| num(*x)).collect();
            let _ = writeln!(out, "{pad}<transform name=\"{name}\">");
            let _ = writeln!(out, "{pad}    <matrix value=\"{}\"/>", flat.join(" "));
            let _ = writeln!(out, "{pad}</transform>");
        }
        Value::Plugin(p) => xml_plugin(p, Some(name), indent, out),
    }
}

fn xml_plugin(p: &Plugin, name: Option<&str>, indent: usize, out: &mut String) {
    let pad = " ".repeat(indent);
    // Child plugins in XML are named only where the name is a parameter (e.g. a texture).
    let name_attr = match (p.category, name) {
        ("texture", Some(n)) => format!(" name=\"{n}\""),
        _ => String::new(),
    };
    let _ = writeln!(
        out,
        "{pad}<{} type=\"{}\"{name_attr}>",
        p.category, p.plugin_type
    );
    for (n, v) in &p.props {
        xml_value(n, v, indent + 4, out);
    }
    let _ = writeln!(out, "{pad}</{}>", p.category);
}

fn to_xml(root: &Plugin, source: &str) -> String {
    let mut out = format!(
        "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<!-- Mitsuba 3 scene generated by `camsim export \
         mitsuba` (exporter version {EXPORTER_VERSION}) from {} -->\n<scene version=\"3.0.0\">\n",
        xml_escape(source).replace("--", "- -")
    );
    for (n, v) in &root.props {
        xml_value(n, v, 4, &mut out);
    }
    out.push_str("</scene>\n");
    out
}
