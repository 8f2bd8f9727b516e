//! The conventions table (`crate::export::conventions`) against stored Mitsuba 3.9.1 renders of
//! scenes exported by camsim (`data/mitsuba/mitsuba_conventions.exr`, `mitsuba_checker.exr`).
//! Each check is geometric (pixel positions, a blur diameter, a flux, cell colours) and measured
//! on the stored image; each has a twin, the prediction under the wrong convention, which the
//! same measurement must refute (off by many pixels or a factor, far beyond the renders' noise).

use crate::export::camera::CameraMapping;
use crate::export::conventions::{MITSUBA_CONVENTIONS, convention};
use crate::export::input::{Emission, Object};
use crate::optics::Framing;
use glam::DVec3;

/// Path relative to the repository root (the root package's directory).
fn repo_path(rel: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// A stored EXR read by camsim's own reader; missing channels panic with the channels the file
/// has.
struct Image(crate::io::ExrImage);

impl std::ops::Deref for Image {
    type Target = crate::io::ExrImage;
    fn deref(&self) -> &crate::io::ExrImage {
        &self.0
    }
}

impl Image {
    fn at(&self, name: &str, col: usize, row: usize) -> f64 {
        let channel = self.0.channel(name).unwrap_or_else(|e| panic!("{e}"));
        f64::from(channel[row * self.width + col])
    }
}

/// Every channel of a stored EXR (as Mitsuba's hdrfilm / Bitmap writes it).
fn read_exr(path: &std::path::Path) -> Image {
    Image(
        crate::io::read_exr(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display())),
    )
}

fn load_scene(rel: &str) -> crate::export::ExportScene {
    let text = std::fs::read_to_string(repo_path(rel)).unwrap();
    crate::export::ExportScene::from_json_str(&text).unwrap()
}

/// Centroid `[col, row]`, flux (sum, px units) and radial second moment about `c` of a channel.
fn blob(img: &Image, ch: &str, c: Option<[f64; 2]>) -> ([f64; 2], f64, f64) {
    let (mut s, mut sx, mut sy) = (0.0, 0.0, 0.0);
    for row in 0..img.height {
        for col in 0..img.width {
            let v = img.at(ch, col, row);
            s += v;
            sx += v * (col as f64 + 0.5);
            sy += v * (row as f64 + 0.5);
        }
    }
    let cen = c.unwrap_or([sx / s, sy / s]);
    let mut m2 = 0.0;
    for row in 0..img.height {
        for col in 0..img.width {
            let (dx, dy) = (col as f64 + 0.5 - cen[0], row as f64 + 0.5 - cen[1]);
            m2 += img.at(ch, col, row) * (dx * dx + dy * dy);
        }
    }
    ([sx / s, sy / s], s, m2 / s)
}

#[test]
fn table_covers_every_convention_the_issue_lists() {
    for key in [
        "image_left",
        "rows_top_down",
        "optical_axis_center",
        "fov_axis_x",
        "aperture_radius",
        "focus_plane",
        "one_sided_emitter",
        "checkerboard_cells",
        "box_filter",
        "forward_motion",
    ] {
        let row = convention(key).unwrap_or_else(|| panic!("no row {key}"));
        assert!(!row.peer.is_empty() && !row.export.is_empty() && !row.verified_by.is_empty());
    }
    assert_eq!(MITSUBA_CONVENTIONS.len(), 10);
}

#[test]
fn stored_render_matches_orientation_axis_fov_and_one_sidedness() {
    let scene = load_scene("data/scenes/mitsuba_conventions.json");
    let img = read_exr(&repo_path("data/mitsuba/mitsuba_conventions.exr"));
    let cam = CameraMapping::new(&scene.camera);
    assert_eq!([img.width, img.height], [96, 72]);
    let (red_at, green_at) = (DVec3::new(0.3, 0.0, 3.0), DVec3::new(0.0, 0.25, 3.0));
    // image_left + fov_axis_x: the red disk at world +x is left of centre, where project_px says.
    let want = cam.project_px(red_at).unwrap();
    let (got, red_flux, _) = blob(&img, "R", None);
    assert!(
        want[0] < 48.0,
        "camsim's own mapping must put world +x on the left"
    );
    // A sub-pixel disk's box-filtered centroid is quantised towards its pixel's centre: ≤ ½ px.
    assert!(
        (got[0] - want[0]).abs() < 0.5 && (got[1] - want[1]).abs() < 0.5,
        "red disk at {got:?}, conventions predict {want:?}"
    );
    // Twin against the data: a y-axis fov scales the offset from the centre by H/W (13.5 px →
    // 10.1 px here), and the stored render refutes it by several times the ½ px tolerance.
    let y_axis_col = 48.0 + (want[0] - 48.0) * 72.0 / 96.0;
    assert!(
        (got[0] - y_axis_col).abs() > 2.0,
        "the render cannot tell fov axes apart: red at {got:?}, y-axis fov predicts {y_axis_col}"
    );
    // Twin: a mirrored image (world +x on the right) is refuted by the same centroid.
    assert!((got[0] - (96.0 - want[0])).abs() > 4.0);
    // rows_top_down: the green disk at world +y is in the upper half.
    let want = cam.project_px(green_at).unwrap();
    let (got, _, _) = blob(&img, "G", None);
    assert!(want[1] < 36.0);
    assert!(
        (got[0] - want[0]).abs() < 0.5 && (got[1] - want[1]).abs() < 0.5,
        "green {got:?} vs {want:?}"
    );
    // one_sided_emitter: flux of the front-facing red disk only, L·(image area in px²). The
    // back-facing disk (4× the area) would make it 5×.
    let Object::Disk { radius_m, .. } = scene.objects[0] else {
        panic!()
    };
    let image_radius_px = radius_m * cam.px_per_tan() / 3.0;
    let expected = 50.0 * std::f64::consts::PI * image_radius_px * image_radius_px;
    assert!(
        (red_flux / expected - 1.0).abs() < 0.02,
        "red flux {red_flux} vs {expected}"
    );
    // Twin against the data: a two-sided emitter would add the back-facing red disk (radius
    // 0.02, also at 3 m: 4× the image area), and the stored flux refutes that.
    let Object::Disk { radius_m: back, .. } = scene.objects[1] else {
        panic!()
    };
    let back_px = back * cam.px_per_tan() / 3.0;
    let two_sided = expected + 50.0 * std::f64::consts::PI * back_px * back_px;
    assert!(
        (red_flux / two_sided - 1.0).abs() > 0.5,
        "red flux {red_flux} does not refute a two-sided emitter ({two_sided})"
    );
}

#[test]
fn stored_render_matches_aperture_radius_and_optical_axis() {
    let scene = load_scene("data/scenes/mitsuba_conventions.json");
    let img = read_exr(&repo_path("data/mitsuba/mitsuba_conventions.exr"));
    let cam = CameraMapping::new(&scene.camera);
    let (axis, flux, m2) = blob(&img, "B", Some([48.0, 36.0]));
    // Standard error of the centroid from the stored per-pixel variance of the mean.
    let mut var = [0.0, 0.0];
    for row in 0..img.height {
        for col in 0..img.width {
            let v = img.at("B.var", col, row);
            var[0] += v * (col as f64 + 0.5 - axis[0]).powi(2);
            var[1] += v * (row as f64 + 0.5 - axis[1]).powi(2);
        }
    }
    let se = var.map(|v| v.sqrt() / flux);
    assert!(se[0] > 0.0 && se[0] < 0.2, "centroid SE {se:?}");
    assert!(
        (axis[0] - 48.0).abs() < 5.0 * se[0] && (axis[1] - 36.0).abs() < 5.0 * se[1],
        "axis at {axis:?} ± {se:?}"
    );
    // Radial second moment of a uniform disk ⊛ emitter disk ⊛ pixel box: c²/8 + d²/8 + 1/6.
    let Object::Disk {
        radius_m, center, ..
    } = scene.objects[3]
    else {
        panic!()
    };
    let d_e = 2.0 * radius_m * cam.px_per_tan() / center.z;
    let measured = (8.0 * (m2 - 1.0 / 6.0) - d_e * d_e).sqrt();
    // Both camsim's CoC (the optics, under the scene's framing) and the exporter's blur model are
    // judged by the measured blur of the stored render.
    let c = &scene.camera;
    let camsim = Framing::Physical
        .signed_coc_px(&c.lens, center.z, c.sensor_width_m, 96)
        .abs();
    let exporter = cam.signed_blur_px(center.z).abs();
    for (what, predicted) in [("camsim CoC", camsim), ("exporter blur", exporter)] {
        assert!(
            (measured / predicted - 1.0).abs() < 0.01,
            "{what}: measured blur {measured} px vs predicted {predicted} px"
        );
    }
    // Twin against the data: reading aperture_radius as the diameter halves the blur; reading
    // the diameter as the radius doubles it. The measurement refutes both by far.
    for wrong in [0.5 * camsim, 2.0 * camsim] {
        assert!(
            (measured / wrong - 1.0).abs() > 0.3,
            "measured blur {measured} px does not refute {wrong} px"
        );
    }
}

/// Cell colour of the rectangle at a film point (pinhole ray), or None off the rectangle.
fn cell_colour(
    cam: &CameraMapping,
    obj: &Object,
    col: f64,
    row: f64,
) -> Option<(i64, i64, [f64; 3])> {
    let Object::Rectangle {
        center,
        u,
        v,
        emission:
            Emission::Checkerboard {
                color0,
                color1,
                size_m,
            },
    } = obj
    else {
        panic!("expected a checkerboard rectangle")
    };
    let [w, h] = cam.resolution_px.map(f64::from);
    let k = cam.px_per_tan();
    let dir =
        cam.forward + cam.right * ((col - 0.5 * w) / k) - cam.image_up * ((row - 0.5 * h) / k);
    let n = u.cross(*v).normalize();
    let t = (*center - cam.position).dot(n) / dir.dot(n);
    let p = cam.position + dir * t - *center;
    let (s, tt) = (p.dot(u.normalize()), p.dot(v.normalize()));
    if s.abs() > u.length() || tt.abs() > v.length() {
        return None;
    }
    let (i, j) = ((s / size_m).floor() as i64, (tt / size_m).floor() as i64);
    Some((
        i,
        j,
        if (i + j).rem_euclid(2) == 0 {
            *color0
        } else {
            *color1
        },
    ))
}

#[test]
fn stored_checkerboard_render_has_camsims_cell_layout_and_a_box_filter() {
    let scene = load_scene("data/scenes/mitsuba_checker.json");
    let img = read_exr(&repo_path("data/mitsuba/mitsuba_checker.exr"));
    let cam = CameraMapping::new(&scene.camera);
    let obj = &scene.objects[0];
    let (mut inside, mut wrong) = (0, 0);
    for row in 0..img.height {
        for col in 0..img.width {
            let corners = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0), (0.5, 0.5)]
                .map(|(a, b)| cell_colour(&cam, obj, col as f64 + a, row as f64 + b));
            let Some(first) = corners[0] else { continue };
            if corners
                .iter()
                .any(|c| c.map(|c| (c.0, c.1)) != Some((first.0, first.1)))
            {
                continue; // the pixel straddles a cell edge or the rectangle's border
            }
            inside += 1;
            let got = [
                img.at("R", col, row),
                img.at("G", col, row),
                img.at("B", col, row),
            ];
            if (0..3).any(|c| (got[c] - first.2[c]).abs() > 1e-4) {
                wrong += 1;
            }
        }
    }
    assert!(
        inside > 2000,
        "only {inside} pixels lie inside single cells"
    );
    assert_eq!(
        wrong, 0,
        "{wrong} of {inside} single-cell pixels have the wrong colour"
    );
}
