//! The part of a camsim scene file (issue 3's JSON format) that the exporters read, validated.
//!
//! The exporters read the scene JSON themselves, field for field as documented in the scene
//! reference, so that they depend on the file format and not on the renderer's internal types.
//! Anything another renderer cannot express is an [`ExportError`] naming the JSON path; nothing is
//! approximated silently.

use super::ExportError;
use glam::DVec3;
use serde_json::Value;

/// Emission of a surface: constant RGB radiance, or a checkerboard of two radiances.
#[derive(Debug, Clone, PartialEq)]
pub enum Emission {
    /// Constant radiance, W·sr⁻¹·m⁻² per channel.
    Rgb([f64; 3]),
    /// Cell (i, j) = (floor(s/size_m), floor(t/size_m)) from the centre; `color0` when i + j is even.
    Checkerboard {
        color0: [f64; 3],
        color1: [f64; 3],
        /// Cell edge, metres (> 0).
        size_m: f64,
    },
}

/// One emitting object.
#[derive(Debug, Clone, PartialEq)]
pub enum Object {
    /// Sphere emitting outward.
    Sphere {
        center: DVec3,
        radius_m: f64,
        emission: Emission,
    },
    /// Parallelogram with corners `center ± u ± v` (half-extent vectors), normal `normalize(u × v)`.
    Rectangle {
        center: DVec3,
        u: DVec3,
        v: DVec3,
        emission: Emission,
    },
    /// Disk of `radius_m` facing `normal` (normalised here).
    Disk {
        center: DVec3,
        normal: DVec3,
        radius_m: f64,
        emission: Emission,
    },
}

/// Aperture shape.
#[derive(Debug, Clone, PartialEq)]
pub enum Aperture {
    Circle,
    /// Regular polygon with `blades` sides rotated by `rotation_deg`, stretched by `squeeze`.
    Polygon {
        blades: u32,
        rotation_deg: f64,
        squeeze: f64,
    },
}

/// Where the sensor sits: see [`crate::optics::Framing`].
pub use crate::optics::Framing;

/// The camera, in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct Camera {
    /// `[width, height]`, pixels (≥ 1).
    pub resolution: [u32; 2],
    /// Sensor width, metres (> 0).
    pub sensor_width_m: f64,
    /// Focal length f, metres (> 0).
    pub focal_length_m: f64,
    /// Aperture (entrance pupil) diameter A, metres (> 0): `f/N` or `aperture_diameter_mm`.
    pub aperture_diameter_m: f64,
    /// Focus distance S1 along the optical axis, metres (> f).
    pub focus_distance_m: f64,
    pub framing: Framing,
    /// `true` for the focal plane (the thin lens), `false` for the shader's focal sphere.
    pub focus_plane: bool,
    pub aperture: Aperture,
    /// Shutter open and close times, seconds.
    pub shutter_open_s: f64,
    pub shutter_close_s: f64,
    /// Shutter curve name (`box`, `trapezoid`, ...); only `box` maps to a constant Mitsuba shutter.
    pub shutter_curve: String,
    /// Camera pose, metres: `position`, `look_at`, `up`.
    pub position: DVec3,
    pub look_at: DVec3,
    pub up: DVec3,
}

/// What the exporters need from a scene file.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportScene {
    pub camera: Camera,
    /// Radiance of rays that hit nothing, RGB.
    pub background: [f64; 3],
    pub objects: Vec<Object>,
    /// `render.spp` (default 16, as in the scene format) and `render.seed` (default 0).
    pub spp: u32,
    pub seed: u64,
    /// Indices (into `objects`) and JSON paths of objects with a non-zero `velocity_m_per_s`.
    pub moving: Vec<String>,
}

fn bad(path: &str, msg: impl Into<String>) -> ExportError {
    ExportError::Field {
        path: path.to_string(),
        message: msg.into(),
    }
}

fn get<'a>(v: &'a Value, path: &str, key: &str) -> Option<(&'a Value, String)> {
    v.get(key).map(|x| (x, format!("{path}.{key}")))
}

fn number(v: &Value, path: &str) -> Result<f64, ExportError> {
    let x = v
        .as_f64()
        .ok_or_else(|| bad(path, format!("expected a number, got {v}")))?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(bad(path, "must be finite"))
    }
}

fn positive(v: &Value, path: &str) -> Result<f64, ExportError> {
    let x = number(v, path)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(bad(path, format!("must be > 0, got {x}")))
    }
}

fn required<'a>(v: &'a Value, path: &str, key: &str) -> Result<(&'a Value, String), ExportError> {
    get(v, path, key).ok_or_else(|| bad(&format!("{path}.{key}"), "missing field"))
}

fn vec3(v: &Value, path: &str) -> Result<DVec3, ExportError> {
    let a = v
        .as_array()
        .filter(|a| a.len() == 3)
        .ok_or_else(|| bad(path, format!("expected an array of 3 numbers, got {v}")))?;
    Ok(DVec3::new(
        number(&a[0], &format!("{path}[0]"))?,
        number(&a[1], &format!("{path}[1]"))?,
        number(&a[2], &format!("{path}[2]"))?,
    ))
}

fn rgb(v: &Value, path: &str) -> Result<[f64; 3], ExportError> {
    let c = vec3(v, path)?;
    if c.min_element() < 0.0 {
        return Err(bad(path, "radiance must be ≥ 0"));
    }
    Ok(c.to_array())
}

fn emission(v: &Value, path: &str) -> Result<Emission, ExportError> {
    if v.is_array() {
        return Ok(Emission::Rgb(rgb(v, path)?));
    }
    let (cb, p) = required(v, path, "checkerboard")?;
    let (c0, p0) = required(cb, &p, "color0")?;
    let (c1, p1) = required(cb, &p, "color1")?;
    let (sz, ps) = required(cb, &p, "size_m")?;
    Ok(Emission::Checkerboard {
        color0: rgb(c0, &p0)?,
        color1: rgb(c1, &p1)?,
        size_m: positive(sz, &ps)?,
    })
}

fn object(v: &Value, path: &str) -> Result<Object, ExportError> {
    let (ty, pt) = required(v, path, "type")?;
    let ty = ty.as_str().ok_or_else(|| bad(&pt, "expected a string"))?;
    if !matches!(ty, "sphere" | "rectangle" | "disk") {
        return Err(ExportError::Unsupported {
            path: pt,
            what: format!("object type \"{ty}\" (exportable: sphere, rectangle, disk)"),
        });
    }
    if let Some((_, pa)) = get(v, path, "albedo") {
        return Err(ExportError::Unsupported {
            path: pa,
            what: "a lit albedo surface (the exporters write emission-only scenes)".into(),
        });
    }
    // Emission is optional and black by default (the object still occludes).
    let emission = match get(v, path, "emission") {
        Some((e, pe)) => emission(e, &pe)?,
        None => Emission::Rgb([0.0; 3]),
    };
    let (c, pc) = required(v, path, "center")?;
    let center = vec3(c, &pc)?;
    match ty {
        "sphere" => {
            let (r, pr) = required(v, path, "radius")?;
            Ok(Object::Sphere {
                center,
                radius_m: positive(r, &pr)?,
                emission,
            })
        }
        "rectangle" => {
            let (u, pu) = required(v, path, "u")?;
            let (w, pw) = required(v, path, "v")?;
            let (u, w) = (vec3(u, &pu)?, vec3(w, &pw)?);
            if u.cross(w).length() <= 1e-12 * u.length() * w.length() || u.length() == 0.0 {
                return Err(bad(path, "u and v must be non-zero and not parallel"));
            }
            Ok(Object::Rectangle {
                center,
                u,
                v: w,
                emission,
            })
        }
        _ => {
            // "disk" (the only type left after the check above).
            let (n, pn) = required(v, path, "normal")?;
            let (r, pr) = required(v, path, "radius")?;
            let normal = vec3(n, &pn)?;
            if normal.length() == 0.0 {
                return Err(bad(&pn, "must be non-zero"));
            }
            Ok(Object::Disk {
                center,
                normal: normal.normalize(),
                radius_m: positive(r, &pr)?,
                emission,
            })
        }
    }
}

fn aperture(v: Option<(&Value, String)>) -> Result<Aperture, ExportError> {
    let Some((a, p)) = v else {
        return Ok(Aperture::Circle);
    };
    let (shape, ps) = required(a, &p, "shape")?;
    match shape.as_str() {
        Some("circle") => Ok(Aperture::Circle),
        Some("polygon") => {
            let (b, pb) = required(a, &p, "blades")?;
            let blades = b
                .as_u64()
                .filter(|&n| (3..=64).contains(&n))
                .ok_or_else(|| bad(&pb, "must be an integer in [3, 64]"))?;
            let rotation_deg = match get(a, &p, "rotation_deg") {
                Some((r, pr)) => number(r, &pr)?,
                None => 0.0,
            };
            let squeeze = match get(a, &p, "squeeze") {
                Some((s, psq)) => positive(s, &psq)?,
                None => 1.0,
            };
            Ok(Aperture::Polygon {
                blades: blades as u32,
                rotation_deg,
                squeeze,
            })
        }
        _ => Err(bad(
            &ps,
            format!("expected \"circle\" or \"polygon\", got {shape}"),
        )),
    }
}

fn camera(c: &Value) -> Result<Camera, ExportError> {
    let p = "camera";
    let (res, pres) = required(c, p, "resolution")?;
    let res = res
        .as_array()
        .filter(|a| a.len() == 2)
        .and_then(|a| Some([a[0].as_u64()?, a[1].as_u64()?]))
        .filter(|r| r.iter().all(|&n| (1..=65536).contains(&n)))
        .ok_or_else(|| bad(&pres, "expected [width, height], integers in [1, 65536]"))?;
    let (sw, psw) = required(c, p, "sensor_width_mm")?;
    let (fl, pfl) = required(c, p, "focal_length_mm")?;
    let f_m = positive(fl, &pfl)? * 1e-3;
    let aperture_diameter_m = match (get(c, p, "f_number"), get(c, p, "aperture_diameter_mm")) {
        (Some((n, pn)), None) => f_m / positive(n, &pn)?,
        (None, Some((d, pd))) => positive(d, &pd)? * 1e-3,
        (Some(_), Some(_)) => {
            return Err(bad(p, "give f_number or aperture_diameter_mm, not both"));
        }
        (None, None) => return Err(bad("camera.f_number", "missing field")),
    };
    let (fd, pfd) = required(c, p, "focus_distance_m")?;
    let focus_distance_m = positive(fd, &pfd)?;
    if focus_distance_m <= f_m {
        return Err(bad(&pfd, format!("must exceed the focal length ({f_m} m)")));
    }
    let framing = match get(c, p, "framing") {
        None => Framing::Physical,
        Some((v, pv)) => serde_json::from_value(v.clone())
            .map_err(|_| bad(&pv, "expected \"physical\" or \"focal_length\""))?,
    };
    let focus_plane = match get(c, p, "focus_surface").map(|(v, pv)| (v.as_str(), pv)) {
        None | Some((Some("plane"), _)) => true,
        Some((Some("sphere"), _)) => false,
        Some((_, pv)) => return Err(bad(&pv, "expected \"plane\" or \"sphere\"")),
    };
    let (open_s, close_s, curve) = match get(c, p, "shutter") {
        None => (0.0, 0.0, "box".to_string()),
        Some((s, ps)) => {
            let o = get(s, &ps, "open_s")
                .map(|(v, pv)| number(v, &pv))
                .transpose()?;
            let cl = get(s, &ps, "close_s")
                .map(|(v, pv)| number(v, &pv))
                .transpose()?;
            let curve = s
                .get("curve")
                .and_then(|c| c.get("type"))
                .and_then(Value::as_str)
                .unwrap_or("box")
                .to_string();
            (o.unwrap_or(0.0), cl.unwrap_or(0.0), curve)
        }
    };
    if let Some((v, pv)) = get(c, p, "vignetting")
        && v.as_bool() == Some(true)
    {
        return Err(ExportError::Unsupported {
            path: pv,
            what: "cos⁴ vignetting (the exported thin-lens cameras weight every ray by 1)".into(),
        });
    }
    let vec_or = |key: &str, default: DVec3| -> Result<DVec3, ExportError> {
        get(c, p, key).map_or(Ok(default), |(v, pv)| vec3(v, &pv))
    };
    Ok(Camera {
        resolution: [res[0] as u32, res[1] as u32],
        sensor_width_m: positive(sw, &psw)? * 1e-3,
        focal_length_m: f_m,
        aperture_diameter_m,
        focus_distance_m,
        framing,
        focus_plane,
        aperture: aperture(get(c, p, "aperture"))?,
        shutter_open_s: open_s,
        shutter_close_s: close_s,
        shutter_curve: curve,
        position: vec_or("position", DVec3::ZERO)?,
        look_at: vec_or("look_at", DVec3::Z)?,
        up: vec_or("up", DVec3::Y)?,
    })
}

impl ExportScene {
    /// Parse and validate a scene file's JSON text.
    pub fn from_json_str(text: &str) -> Result<Self, ExportError> {
        let root: Value =
            serde_json::from_str(text).map_err(|e| bad("$", format!("invalid JSON: {e}")))?;
        let (c, _) = required(&root, "$", "camera")?;
        let camera = camera(c)?;
        if let Some((l, pl)) = get(&root, "$", "lights")
            && l.as_array().is_some_and(|a| !a.is_empty())
        {
            return Err(ExportError::Unsupported {
                path: pl,
                what: "lights (the exporters write emission-only scenes)".into(),
            });
        }
        let background = match get(&root, "$", "background") {
            Some((b, pb)) => rgb(b, &pb)?,
            None => [0.0; 3],
        };
        let mut objects = Vec::new();
        let mut moving = Vec::new();
        if let Some((objs, po)) = get(&root, "$", "objects") {
            let arr = objs
                .as_array()
                .ok_or_else(|| bad(&po, "expected an array"))?;
            for (i, o) in arr.iter().enumerate() {
                let path = format!("objects[{i}]");
                objects.push(object(o, &path)?);
                if let Some((vel, pv)) = get(o, &path, "velocity_m_per_s")
                    && vec3(vel, &pv)? != DVec3::ZERO
                {
                    moving.push(pv);
                }
            }
        }
        let render = root.get("render");
        let spp = match render.and_then(|r| r.get("spp")) {
            None => 16,
            Some(v) => v
                .as_u64()
                .filter(|&n| (1..=1 << 24).contains(&n))
                .ok_or_else(|| bad("render.spp", "must be an integer in [1, 16777216]"))?
                as u32,
        };
        let seed = match render.and_then(|r| r.get("seed")) {
            None => 0,
            Some(v) => v
                .as_u64()
                .ok_or_else(|| bad("render.seed", "must be a non-negative integer"))?,
        };
        Ok(Self {
            camera,
            background,
            objects,
            spp,
            seed,
            moving,
        })
    }
}
