//! Pixels whose reachable layers move along film `y` only (or rest), by the swept closed form of
//! the transposed scene (`papers/layered-oracle.md` §4, "Motion along y").
//!
//! Swapping camera `x` and `y` (a reflection: areas, hence probabilities, are kept) turns motion
//! along `y` into motion along `x`. With `q = ((px − W/2)·p, (H/2 − py)·p)` (pitch `p`), the
//! transposed camera (`H × W` pixels, the same pitch) has `q' = (q_y, q_x)` at
//! `px' = H − py`, `py' = W − px`: pixel `(x, y)` is the transposed pixel `(H − 1 − y, W − 1 − x)`.
//! The lens plane, the aperture and every layer rectangle and velocity are transposed alike; the
//! row's shutter density is passed as it is (a rolling shutter delays rows, which become columns).

use super::layered::LayeredScene;
use super::lens_cells::{Exact, MovingPixel, swept_pixel};
use crate::geometry::Rect;
use crate::sampling::aperture::{Aperture, ApertureSpec, ShapeSpec};
use glam::DVec2;

/// The swept closed form of pixel `(x, y)` of `scene` through its transpose, for `reachable`
/// layers that move along `y` only or rest, or `None` outside that class (an elliptical aperture
/// with a squeeze, rounded blades, motion along `x`).
pub(crate) fn swept_along_y(pixel: MovingPixel<'_>) -> Option<Exact> {
    let MovingPixel {
        scene,
        reachable,
        at: [x, y],
        ..
    } = pixel;
    let along_x = reachable
        .iter()
        .any(|&li| scene.layers[li].velocity_m_per_s.x != 0.0);
    if along_x {
        return None;
    }
    let t = transposed(scene)?;
    let [w, h] = scene.camera.resolution_px;
    swept_pixel(MovingPixel {
        scene: &t,
        at: [h - 1 - y, w - 1 - x],
        ..pixel
    })
}

/// `scene` with camera `x` and `y` swapped (see the module docs), or `None` if its aperture has no
/// transposed counterpart here (a squeezed ellipse, rounded blades).
pub(crate) fn transposed(scene: &LayeredScene) -> Option<LayeredScene> {
    let swap = |v: DVec2| DVec2::new(v.y, v.x);
    let mut t = scene.clone();
    let cam = &mut t.camera;
    let [w, h] = cam.resolution_px;
    cam.resolution_px = [h, w];
    cam.sensor_width_m *= f64::from(h) / f64::from(w);
    cam.rolling = None;
    let (aperture, scale) = transposed_aperture(&scene.camera.aperture)?;
    cam.aperture = aperture;
    cam.aperture_radius_m *= scale;
    for layer in &mut t.layers {
        layer.rect_m = Rect::new(swap(layer.rect_m.min), swap(layer.rect_m.max));
        // A checker's cell (a, b) becomes (b, a): same parity, same centre (the rectangle's).
        layer.velocity_m_per_s = swap(layer.velocity_m_per_s);
    }
    Some(t)
}

/// The aperture with its (squeezed) outline's coordinates swapped, at unit circumradius, and the
/// factor its radius must be multiplied by (the constructor rescales a polygon to unit
/// circumradius).
fn transposed_aperture(a: &Aperture) -> Option<(Aperture, f64)> {
    if let Some(v) = a.vertices() {
        let scale = v.iter().map(|p| p.length()).fold(0.0, f64::max);
        let vertices = v.iter().map(|p| [p.y, p.x]).collect();
        let spec = ApertureSpec {
            shape: ShapeSpec::Convex { vertices },
            squeeze: 1.0,
        };
        return Some((Aperture::new(&spec).ok()?, scale));
    }
    (a.rounded().is_none() && a.squeeze() == 1.0).then(|| (Aperture::circle(), 1.0))
}

#[cfg(test)]
mod tests {
    //! Motion along `y` against the adaptive quadrature of the same pixels, and a twin moving
    //! 10⁻³ faster.

    use super::*;
    use crate::oracle::image::{ErrorKind, Shortcuts, integrate_image, integrate_image_with};
    use crate::oracle::{ExpectedImage, layered_from_scene};
    use crate::scene::Scene;
    use serde_json::{Value, json};

    /// `oracle_motion_box` at 12 × 4 px (motion along `x`), and its transpose (motion along `y`)
    /// with the velocity scaled by `speed`.
    fn pair(speed: f64) -> (LayeredScene, LayeredScene) {
        let path = format!(
            "{}/data/scenes/oracle_motion_box.json",
            env!("CARGO_MANIFEST_DIR")
        );
        let mut j: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        j["camera"]["resolution_px"] = json!([12, 4]);
        let original = layered_from_scene(&Scene::from_json_str(&j.to_string()).unwrap()).unwrap();
        let mut t = transposed(&original).unwrap();
        for l in &mut t.layers {
            l.velocity_m_per_s *= speed;
        }
        (original, t)
    }

    /// Worst `|Δp|/(bound + estimate)` of the closed form of `closed` against the quadrature of
    /// `reference` over the pixels the closed form takes along `y`, and their number.
    fn against_quadrature(closed: &LayeredScene, reference: &ExpectedImage) -> (f64, usize) {
        let c = integrate_image(closed, 1e-5);
        let (mut worst, mut n) = (0.0_f64, 0);
        for i in 0..c.mean.len() {
            if c.error_kinds[i] != ErrorKind::MotionBound {
                continue;
            }
            n += 1;
            let (p, q) = (c.pixel_law(i), reference.pixel_law(i));
            assert_eq!(p.ids, q.ids);
            for k in 0..p.ids.len() {
                let d = (p.probabilities[k] - q.probabilities[k]).abs();
                worst = worst.max(d / (p.errors[k] + q.errors[k]));
            }
        }
        (worst, n)
    }

    /// Each pixel along `y` against its pixel along `x` (the map of the module docs): the same
    /// closed form, so equal to rounding; a twin 10⁻³ faster is outside both bounds.
    #[test]
    fn motion_along_y_is_motion_along_x_at_the_transposed_pixel() {
        let (original, t) = pair(1.0);
        let a = integrate_image(&original, 1e-5);
        let [w, h] = original.camera.resolution_px;
        let worst = |b: &ExpectedImage| {
            let mut worst = 0.0_f64;
            for (y, x) in (0..h).flat_map(|y| (0..w).map(move |x| (y, x))) {
                let (p, q) = (
                    a.pixel_law(a.index(x, y)),
                    b.pixel_law(b.index(h - 1 - y, w - 1 - x)),
                );
                assert_eq!(p.ids, q.ids);
                for k in 0..p.ids.len() {
                    let d = (p.probabilities[k] - q.probabilities[k]).abs();
                    worst = worst.max(d / (p.errors[k] + q.errors[k]).max(f64::MIN_POSITIVE));
                }
            }
            worst
        };
        let b = integrate_image(&t, 1e-5);
        assert_eq!(b.estimated_error_pixels, 0);
        let (r, twin) = (
            worst(&b),
            worst(&integrate_image(&pair(1.0 + 1e-3).1, 1e-5)),
        );
        eprintln!("along y vs along x: {r:.3e} of the bounds; 1e-3 faster: {twin:.3e}");
        assert!(r <= 1.0 && twin > 1.0, "{r} {twin}");
    }

    /// Measured (2026-12-24, 27 s, run by hand): 28 pixels along `y`, worst `|Δp|` 0.065 of the
    /// bound plus the quadrature's estimate at τ = 1e-7 (1.3·10⁻³ at τ = 1e-9); 10⁻³ faster:
    /// 8·10⁴ (10⁻⁴ faster against τ = 1e-9: 3.2·10⁴).
    #[test]
    #[ignore = "27 s: the quadrature reference of moving pixels"]
    fn motion_along_y_agrees_with_the_quadrature_and_a_faster_twin_does_not() {
        let (original, t) = pair(1.0);
        let reference = integrate_image_with(&t, 1e-7, Shortcuts::FoldedClosedFormOnly);
        assert_eq!(reference.unconverged_pixels, 0);
        let along_x = integrate_image(&original, 1e-5);
        let (worst, n) = against_quadrature(&t, &reference);
        eprintln!("along y: {n} closed-form pixels, worst |Δp|/(bound + estimate) {worst:.3e}");
        assert!(n > 0 && worst <= 1.0, "{n} {worst}");
        assert_eq!(
            n,
            along_x
                .error_kinds
                .iter()
                .filter(|&&k| k == ErrorKind::MotionBound)
                .count()
        );
        let (_, faster) = pair(1.0 + 1e-3);
        let (worst, _) = against_quadrature(&faster, &reference);
        eprintln!("1e-3 faster: worst |Δp|/(bound + estimate) {worst:.3e}");
        assert!(worst > 1.0, "{worst}");
    }
}
