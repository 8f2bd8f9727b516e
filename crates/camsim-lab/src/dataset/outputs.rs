//! The files of one item, and the conventions of their channels.
//!
//! | file | kind | channels |
//! |---|---|---|
//! | `scene.json` | `scene` | the item's scene file (`docs/scene-format.md`) |
//! | `render.exr` | `render` | R, G, B, R.var, G.var, B.var, Z, distance.T, forward.u, forward.v, coc.px (`camsim::io`) |
//! | `pinhole.exr` | `pinhole` | the same channels, rendered through a pinhole |
//! | `defocus.exr` | `defocus` | `disparity` = 1/Z (m⁻¹), `defocus.px` = K·(disparity − 1/S1) |
//! | `oracle.exr` | `oracle` | exact R, G, B; R.var1spp (one-sample variance); R.var = R.var1spp / spp, only for the independent sampler |
//! | `preview.png` | `preview` | 8-bit sRGB of the render |
//!
//! The pinhole is the item's camera with an aperture of [`PINHOLE_APERTURE_MM`]: its lens radius
//! rounds to 0 in the renderer's f32 ray setup, so every sample starts at the lens centre
//! (exactly a pinhole), while framing and focus (hence Z) stay the item's; its `coc.px` is the
//! item's lens CoC at the pinhole's depths (the pinhole's own is 0), the CoC `post dof` then applies,
//! and a frozen frame keeps the render's motion vectors, which `post motion` applies
//! ([`sharp_frame`], also `camsim render --sharp`).

use super::DatasetError;
use super::plan::ItemPlan;
use super::spec::OutputsSpec;
use camsim::image::{Image, SamplerKind};
use camsim::io::{
    CHANNEL_CONVENTIONS, ExrHeader, write_bytes_atomic, write_exr, write_exr_channels,
    write_png_preview,
};
use camsim::oracle::{image::integrate_image, layered::LayeredScene};
use camsim::render::{RenderOptions, render};
use camsim::scene::{ObjectShapeSpec, ObjectSpec, SceneFile, SdfSpec};
use std::collections::BTreeMap;
use std::path::Path;

/// Aperture diameter of the pinhole image, millimetres (1e-300 m: below f32 resolution).
pub const PINHOLE_APERTURE_MM: f64 = 1e-297;

/// A file an item wrote: its name in the item folder, kind and channels.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Written {
    /// File name inside the item folder.
    pub name: &'static str,
    /// Output kind (a key of [`conventions`]).
    pub kind: &'static str,
    /// Channel names, in the file's order (EXR: sorted as stored).
    pub channels: Vec<String>,
}

/// Oracle EXR channels and their conventions.
pub const ORACLE_CONVENTIONS: [(&str, &str); 9] = [
    (
        "R",
        "exact expected pixel value (box filter, shutter density), linear Rec.709",
    ),
    (
        "G",
        "exact expected pixel value (box filter, shutter density), linear Rec.709",
    ),
    (
        "B",
        "exact expected pixel value (box filter, shutter density), linear Rec.709",
    ),
    (
        "R.var",
        "exact variance of the item's spp-sample pixel mean, R.var1spp / spp; written only when \
         the item's sampler is independent (a stratified or Sobol mean's variance is smaller)",
    ),
    (
        "G.var",
        "exact variance of the item's spp-sample pixel mean, G.var1spp / spp; written only when \
         the item's sampler is independent (a stratified or Sobol mean's variance is smaller)",
    ),
    (
        "B.var",
        "exact variance of the item's spp-sample pixel mean, B.var1spp / spp; written only when \
         the item's sampler is independent (a stratified or Sobol mean's variance is smaller)",
    ),
    (
        "R.var1spp",
        "exact variance of a one-sample estimate of the pixel (any sampler)",
    ),
    (
        "G.var1spp",
        "exact variance of a one-sample estimate of the pixel (any sampler)",
    ),
    (
        "B.var1spp",
        "exact variance of a one-sample estimate of the pixel (any sampler)",
    ),
];

/// Defocus EXR channels and their conventions.
pub const DEFOCUS_CONVENTIONS: [(&str, &str); 2] = [
    (
        "disparity",
        "inverse axial depth 1/Z of the chief ray's hit (m^-1; 0 on a miss)",
    ),
    (
        "defocus.px",
        "signed defocus radius, px: K*(disparity - 1/S1) with K = A*d/(2*pixel pitch) (header \
         camsim/defocus_K_px_m); + nearer than focus (BokehMe's sign); = -coc.px/2",
    ),
];

/// Every output kind → channel → convention (copied into the manifest).
#[must_use]
pub fn conventions() -> BTreeMap<String, BTreeMap<String, String>> {
    let table = |rows: &[(&str, &str)]| -> BTreeMap<String, String> {
        rows.iter()
            .map(|(c, t)| ((*c).to_owned(), (*t).to_owned()))
            .collect()
    };
    let mut pinhole = table(&CHANNEL_CONVENTIONS);
    pinhole.insert(
        "(image)".into(),
        format!(
            "the item's scene through a pinhole: aperture {PINHOLE_APERTURE_MM} mm, same framing \
             and focus; coc.px is the item's lens CoC at these depths; with \
             pinhole_freeze_motion, objects at their shutter-mid positions and no shutter"
        ),
    );
    BTreeMap::from([
        ("render".to_owned(), table(&CHANNEL_CONVENTIONS)),
        ("pinhole".to_owned(), pinhole),
        ("oracle".to_owned(), table(&ORACLE_CONVENTIONS)),
        ("defocus".to_owned(), table(&DEFOCUS_CONVENTIONS)),
        (
            "preview".to_owned(),
            table(&[(
                "RGB",
                "8-bit sRGB (IEC 61966-2-1) of the render's R, G, B, clipped to [0, 1]",
            )]),
        ),
        (
            "scene".to_owned(),
            table(&[("(file)", "the item's scene file, docs/scene-format.md")]),
        ),
    ])
}

/// Whether the variance of an `spp`-sample pixel mean is `var1spp / spp` for `sampler`: true for
/// independent samples only. Stratified and Sobol points are negatively correlated within a pixel,
/// so their mean's variance is smaller (on `data/datasets/dof_pairs.json`, Sobol at 64 spp, the
/// pooled squared error is 0.31 of `var1spp / spp`) and has no closed form here; `oracle.exr`
/// then leaves `R.var` out rather than write a number 3x too large.
#[must_use]
pub fn mean_variance_is_var1spp_over_spp(sampler: SamplerKind) -> bool {
    sampler == SamplerKind::Independent
}

fn sorted_names(rows: &[(&str, &str)]) -> Vec<String> {
    // EXR stores channels sorted by name.
    let mut v: Vec<String> = rows.iter().map(|(c, _)| (*c).to_owned()).collect();
    v.sort();
    v
}

/// Write every output of `plan` into `dir` (which exists), calling `after_file(n)` after the
/// n-th file (1-based) is in place. Returns the files in the order written.
pub fn write_item(
    plan: &ItemPlan,
    outputs: &OutputsSpec,
    dir: &Path,
    after_file: &mut dyn FnMut(usize) -> Result<(), DatasetError>,
) -> Result<Vec<Written>, DatasetError> {
    let io = |name: &str| {
        let p = dir.join(name);
        move |e: camsim::io::IoError| DatasetError::io(&p, e)
    };
    let mut written: Vec<Written> = Vec::new();
    let mut done = |w: Written, written: &mut Vec<Written>| {
        written.push(w);
        after_file(written.len())
    };

    write_scene_json(&dir.join("scene.json"), plan).map_err(io("scene.json"))?;
    done(
        Written {
            name: "scene.json",
            kind: "scene",
            channels: Vec::new(),
        },
        &mut written,
    )?;

    let options = RenderOptions::default();
    let image = if outputs.render {
        let image = render(&plan.scene, &options);
        write_exr(&dir.join("render.exr"), &image).map_err(io("render.exr"))?;
        done(
            Written {
                name: "render.exr",
                kind: "render",
                channels: sorted_names(&CHANNEL_CONVENTIONS),
            },
            &mut written,
        )?;
        Some(image)
    } else {
        None
    };

    if outputs.pinhole {
        let image = sharp_frame(&plan.scene_file, outputs.pinhole_freeze_motion, &options)
            .map_err(|e| DatasetError::Io {
                path: dir.join("pinhole.exr").display().to_string(),
                message: format!("pinhole scene: {e}"),
            })?;
        write_exr(&dir.join("pinhole.exr"), &image).map_err(io("pinhole.exr"))?;
        done(
            Written {
                name: "pinhole.exr",
                kind: "pinhole",
                channels: sorted_names(&CHANNEL_CONVENTIONS),
            },
            &mut written,
        )?;
    }

    if outputs.defocus
        && let Some(image) = &image
    {
        write_defocus(&dir.join("defocus.exr"), plan, image).map_err(io("defocus.exr"))?;
        done(
            Written {
                name: "defocus.exr",
                kind: "defocus",
                channels: sorted_names(&DEFOCUS_CONVENTIONS),
            },
            &mut written,
        )?;
    }

    if let Some(layered) = &plan.layered {
        let w = write_oracle(
            &dir.join("oracle.exr"),
            plan,
            layered,
            outputs.oracle_tolerance,
        )
        .map_err(io("oracle.exr"))?;
        done(w, &mut written)?;
    }

    if outputs.preview
        && let Some(image) = &image
    {
        write_png_preview(&dir.join("preview.png"), image).map_err(io("preview.png"))?;
        done(
            Written {
                name: "preview.png",
                kind: "preview",
                channels: vec!["R".into(), "G".into(), "B".into()],
            },
            &mut written,
        )?;
    }
    Ok(written)
}

fn write_scene_json(path: &Path, plan: &ItemPlan) -> Result<(), camsim::io::IoError> {
    let text = format!("{}\n", plan.scene_file.to_json_string());
    write_bytes_atomic(path, text.as_bytes())
}

/// The item's exact expected image: mean, the mean's variance where it is `var1spp / spp`
/// (see [`mean_variance_is_var1spp_over_spp`]), and the one-sample variance.
fn write_oracle(
    path: &Path,
    plan: &ItemPlan,
    layered: &LayeredScene,
    tolerance: f64,
) -> Result<Written, camsim::io::IoError> {
    let e = integrate_image(layered, tolerance);
    let spp = f64::from(plan.scene.render.spp);
    let plane =
        |f: &dyn Fn(usize) -> f64| -> Vec<f32> { (0..e.mean.len()).map(|i| f(i) as f32).collect() };
    let mut chans: Vec<(&str, Vec<f32>)> = Vec::new();
    for (c, name) in ["R", "G", "B"].into_iter().enumerate() {
        chans.push((name, plane(&|i| e.mean[i][c])));
    }
    let mean_variance_known = mean_variance_is_var1spp_over_spp(plan.scene.render.sampler);
    if mean_variance_known {
        for (c, name) in ["R.var", "G.var", "B.var"].into_iter().enumerate() {
            chans.push((name, plane(&|i| e.variance_1spp[i][c] / spp)));
        }
    }
    for (c, name) in ["R.var1spp", "G.var1spp", "B.var1spp"]
        .into_iter()
        .enumerate()
    {
        chans.push((name, plane(&|i| e.variance_1spp[i][c])));
    }
    let mut text = conventions_text(&ORACLE_CONVENTIONS);
    text.insert(
        "camsim/oracle_tolerance".into(),
        format!("{:e}", e.tolerance),
    );
    text.insert(
        "camsim/oracle_unconverged_px".into(),
        e.unconverged_pixels.to_string(),
    );
    text.insert("camsim/spp".into(), plan.scene.render.spp.to_string());
    let header = ExrHeader {
        software: Some(software()),
        text,
        ..ExrHeader::default()
    };
    write_exr_channels(path, e.width as usize, e.height as usize, chans, &header)?;
    Ok(Written {
        name: "oracle.exr",
        kind: "oracle",
        channels: sorted_names(&ORACLE_CONVENTIONS)
            .into_iter()
            .filter(|c| mean_variance_known || !c.ends_with(".var"))
            .collect(),
    })
}

fn software() -> String {
    format!("camsim {}", env!("CARGO_PKG_VERSION"))
}

fn conventions_text(rows: &[(&str, &str)]) -> BTreeMap<String, String> {
    rows.iter()
        .map(|(c, t)| (format!("camsim/{c}"), (*t).to_owned()))
        .collect()
}

/// The defocus parameter `K` (px·m) and focus disparity `1/S1` (m⁻¹) of an item's camera:
/// a point at depth `Z` has signed CoC radius `K·(1/Z − 1/S1)` px, + nearer than focus.
///
/// Thin lens: the CoC diameter on a sensor at distance `d` is `A·d·|1/Z − 1/S1|` (`d = v`
/// physical; the focal-length framing scales the image by `f/v`, i.e. `d = f`), so
/// `K = A·d / (2·pitch)`.
#[must_use]
pub fn defocus_k(scene: &camsim::scene::Scene) -> (f64, f64) {
    let c = &scene.camera;
    let d = c.framing.sensor_distance_m(&c.lens);
    let pitch = c.sensor_width_m / f64::from(c.width_px);
    (
        c.lens.aperture_diameter_m() * d / (2.0 * pitch),
        1.0 / c.lens.focus_distance_m(),
    )
}

fn write_defocus(path: &Path, plan: &ItemPlan, image: &Image) -> Result<(), camsim::io::IoError> {
    let (k, d_focus) = defocus_k(&plan.scene);
    let disparity: Vec<f64> = image
        .depth_z_m
        .iter()
        .map(|&z| {
            if z.is_finite() {
                1.0 / f64::from(z)
            } else {
                0.0
            }
        })
        .collect();
    let defocus: Vec<f32> = disparity
        .iter()
        .map(|&d| (k * (d - d_focus)) as f32)
        .collect();
    let mut text = conventions_text(&DEFOCUS_CONVENTIONS);
    text.insert("camsim/defocus_K_px_m".into(), k.to_string());
    text.insert("camsim/disparity_focus_per_m".into(), d_focus.to_string());
    let header = ExrHeader {
        focus_m: Some(plan.scene.camera.lens.focus_distance_m() as f32),
        f_number: Some(plan.scene.camera.lens.f_number() as f32),
        software: Some(software()),
        text,
        ..ExrHeader::default()
    };
    let (w, h) = (image.width as usize, image.height as usize);
    write_exr_channels(
        path,
        w,
        h,
        vec![
            ("disparity", disparity.iter().map(|&d| d as f32).collect()),
            ("defocus.px", defocus),
        ],
        &header,
    )
}

/// Why [`sharp_frame`] cannot make a frame.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SharpFrameError {
    /// The pinhole scene did not validate (the message names the field).
    #[error("{0}")]
    Scene(String),
    /// A rolling shutter has no single instant to freeze at.
    #[error(
        "camera.shutter.rolling: a rolling shutter exposes each row at its own time, so there \
         is no one shutter instant to freeze"
    )]
    Rolling,
}

/// The sharp frame of `file`'s scene: through a pinhole ([`pinhole_scene`]), with `freeze` at the
/// shutter-mid instant, and then with the motion vectors (`forward.u/v`, px over the open shutter)
/// the scene's own render has, from the same chief rays at that instant, so that `post motion`
/// can blur it; `coc.px` is the scene's lens CoC at the frame's depths, so that `post dof` can.
/// A rolling shutter with `freeze` is refused ([`SharpFrameError::Rolling`]).
pub fn sharp_frame(
    file: &SceneFile,
    freeze: bool,
    options: &RenderOptions,
) -> Result<Image, SharpFrameError> {
    let lens_scene = file
        .validate()
        .map_err(|e| SharpFrameError::Scene(e.to_string()))?;
    let c = &lens_scene.camera;
    if freeze && c.rolling.is_some() {
        return Err(SharpFrameError::Rolling);
    }
    let pinhole = pinhole_scene(file, freeze)
        .validate()
        .map_err(|e| SharpFrameError::Scene(e.to_string()))?;
    let mut image = render(&pinhole, options);
    if freeze && c.shutter.is_some() {
        // One sample a pixel is enough: the motion channels come from the chief rays (through
        // the lens centre) alone, at shutter mid, where the moving scene is the frozen one.
        let one = RenderOptions {
            spp: Some(1),
            progress: None,
            ..options.clone()
        };
        let moving = render(&lens_scene, &one);
        image.motion_u_px = moving.motion_u_px;
        image.motion_v_px = moving.motion_v_px;
        image.meta.exposure_s = moving.meta.exposure_s;
    }
    image.coc_px = crate::shader::post::coc_px_from_depth(
        &image.depth_z_m,
        &c.lens,
        c.framing,
        c.sensor_width_m,
        c.width_px,
    );
    Ok(image)
}

/// The item's scene through a pinhole; with `freeze`, every object moved to its shutter-mid
/// position and the shutter removed (a sharp, instantaneous frame).
#[must_use]
pub fn pinhole_scene(file: &SceneFile, freeze: bool) -> SceneFile {
    let mut f = file.clone();
    f.camera.f_number = None;
    f.camera.aperture_diameter_mm = Some(PINHOLE_APERTURE_MM);
    if freeze && let Some(sh) = f.camera.shutter.take() {
        let t_mid = 0.5 * (sh.open_s + sh.close_s);
        for o in &mut f.objects {
            freeze_object(o, t_mid);
        }
    }
    f
}

fn shift(p: &mut [f64; 3], v: [f64; 3], t: f64) {
    for k in 0..3 {
        p[k] += v[k] * t;
    }
}

fn shift_sdf(s: &mut SdfSpec, v: [f64; 3], t: f64) {
    match s {
        SdfSpec::Sphere { center_m, .. } | SdfSpec::Box { center_m, .. } => shift(center_m, v, t),
        SdfSpec::SmoothUnion { children, .. } => {
            for c in children {
                shift_sdf(c, v, t);
            }
        }
    }
}

fn freeze_object(o: &mut ObjectSpec, t: f64) {
    let v = o.velocity_m_per_s.take().unwrap_or([0.0; 3]);
    match &mut o.shape {
        ObjectShapeSpec::Sphere { center_m, .. }
        | ObjectShapeSpec::Rectangle { center_m, .. }
        | ObjectShapeSpec::Disk { center_m, .. }
        | ObjectShapeSpec::Box { center_m, .. } => shift(center_m, v, t),
        ObjectShapeSpec::Plane { point_m, .. } => shift(point_m, v, t),
        ObjectShapeSpec::Sdf { sdf } => shift_sdf(sdf, v, t),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use camsim::camera::Camera;
    use glam::Vec2;

    const SCENE: &str = r#"{"camera": {"resolution_px": [8, 6], "sensor_width_mm": 6,
        "focal_length_mm": 50, "f_number": 2, "focus_distance_m": 1,
        "shutter": {"open_s": 0.0, "close_s": 0.02}},
        "objects": [{"type": "rectangle", "center_m": [0, 0, 2], "u_m": [0.1, 0, 0], "v_m": [0, -0.1, 0],
          "emission": [1, 1, 1], "velocity_m_per_s": [1, 0, 0]}]}"#;

    #[test]
    fn pinhole_rays_start_at_the_lens_centre() {
        let file = SceneFile::from_json_str(SCENE).unwrap();
        let scene = pinhole_scene(&file, true).validate().unwrap();
        let cam = Camera::new(&scene.camera);
        for lens in [
            Vec2::new(0.0, 0.0),
            Vec2::new(0.99, 0.5),
            Vec2::new(0.01, 0.97),
        ] {
            let ray = cam.generate_ray(Vec2::new(3.5, 2.5), lens, 0.0);
            assert_eq!(ray.origin.to_array(), [0.0; 3], "lens sample {lens}");
        }
        // Frozen at shutter mid (t = 0.01 s): x = 0 + 1·0.01, no velocity, no shutter.
        let frozen = &pinhole_scene(&file, true).objects[0];
        let ObjectShapeSpec::Rectangle {
            center_m: center, ..
        } = &frozen.shape
        else {
            unreachable!()
        };
        assert_eq!(*center, [0.01, 0.0, 2.0]);
        assert_eq!(frozen.velocity_m_per_s, None);
        assert!(scene.camera.shutter.is_none());
        assert!(pinhole_scene(&file, false).camera.shutter.is_some());
    }

    #[test]
    fn the_sharp_frame_keeps_the_renders_motion_vectors_and_lens_coc() {
        let file = SceneFile::from_json_str(SCENE).unwrap();
        let options = RenderOptions {
            spp: Some(4),
            ..RenderOptions::default()
        };
        let moving = render(&file.validate().unwrap(), &options);
        let sharp = sharp_frame(&file, true, &options).unwrap();
        assert_eq!(sharp.motion_u_px, moving.motion_u_px);
        // 1 m/s for 20 ms at 2 m: 0.53 mm on the sensor, 0.70 px of 0.75 mm.
        assert!(
            sharp
                .motion_u_px
                .iter()
                .any(|u| (u.abs() - 0.70).abs() < 0.01)
        );
        // The lens CoC from the frame's f32 depths, the render's from its f64 hit: equal to f32.
        for (s, m) in sharp.coc_px.iter().zip(&moving.coc_px) {
            assert!((s - m).abs() <= 1e-6 * m.abs().max(1.0), "{s} vs {m}");
        }
        // Power twin: the frozen pinhole alone has no motion.
        let frozen = render(&pinhole_scene(&file, true).validate().unwrap(), &options);
        assert!(frozen.motion_u_px.iter().all(|u| *u == 0.0));
        // A rolling shutter has no one instant.
        let rolling = SCENE.replace(
            "\"close_s\": 0.02}",
            "\"close_s\": 0.02, \"rolling\": {\"readout_s\": 0.01}}",
        );
        let file = SceneFile::from_json_str(&rolling).unwrap();
        assert_eq!(
            sharp_frame(&file, true, &options).unwrap_err(),
            SharpFrameError::Rolling
        );
    }

    #[test]
    fn defocus_is_minus_half_the_signed_coc() {
        for framing in ["physical", "focal_length"] {
            let text = SCENE.replace(
                "\"f_number\": 2,",
                &format!("\"f_number\": 2, \"framing\": \"{framing}\","),
            );
            let scene = SceneFile::from_json_str(&text).unwrap().validate().unwrap();
            let (k, d_focus) = defocus_k(&scene);
            let c = &scene.camera;
            for z in [0.3, 0.9, 1.0, 2.0, 40.0] {
                let coc = c
                    .framing
                    .signed_coc_px(&c.lens, z, c.sensor_width_m, c.width_px);
                let defocus = k * (1.0 / z - d_focus);
                assert!(
                    (defocus + 0.5 * coc).abs() <= 1e-12 * coc.abs().max(1.0),
                    "{framing} z={z}: {defocus} vs {coc}"
                );
            }
        }
    }
}
