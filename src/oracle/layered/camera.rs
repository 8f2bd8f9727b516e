//! The layered scene's camera: film points, focal depths and the lens-plane aperture, in metres.

use super::TimeDensity;
use crate::camera::{CameraDesc, Sensor};
use crate::geometry::Rect;
use crate::optics::FocusSurface;
use crate::sampling::aperture::{Aperture, ApertureShape};
use crate::sampling::shutter::RollingShutter;
use glam::DVec2;

/// The camera of a layered scene, in camera space (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct LayeredCamera {
    /// Image width and height, pixels.
    pub resolution_px: [u32; 2],
    /// Sensor width `w`, metres; the height is `w·H/W` (square pixels).
    pub sensor_width_m: f64,
    /// Lens-to-sensor distance `d`, metres (`v` for physical framing, `f` for focal-length framing).
    pub sensor_distance_m: f64,
    /// Focus distance `S1`, metres.
    pub focus_distance_m: f64,
    /// Focus surface.
    pub focus_surface: FocusSurface,
    /// The aperture's shape: unit circumradius, squeeze applied, `+x` = camera right (the scene's
    /// validated aperture, any shape).
    pub aperture: Aperture,
    /// Aperture radius `A/2`, metres: the lens-plane aperture is `aperture` scaled by it.
    pub aperture_radius_m: f64,
    /// Shutter time density (of the first-exposed row); `None` = an instantaneous exposure at
    /// t = 0 s.
    pub time: Option<TimeDensity>,
    /// Rolling shutter: row `r` (0 = top) sees `time` shifted by its readout delay; `None` = a
    /// global shutter.
    pub rolling: Option<RollingShutter>,
}

impl LayeredCamera {
    /// The camera of `desc` with shutter density `time` (the caller's conversion of
    /// `desc.shutter`; `None` = an instantaneous exposure). Vignetting is not modelled here.
    #[must_use]
    pub(crate) fn from_desc(desc: &CameraDesc, time: Option<TimeDensity>) -> Self {
        let Sensor {
            resolution_px,
            sensor_width_m,
        } = desc.sensor();
        Self {
            resolution_px,
            sensor_width_m,
            sensor_distance_m: desc.framing.sensor_distance_m(&desc.lens),
            focus_distance_m: desc.lens.focus_distance_m(),
            focus_surface: desc.focus_surface,
            aperture: desc.aperture.clone(),
            aperture_radius_m: desc.lens.aperture_radius_m(),
            time,
            rolling: desc.rolling.clone(),
        }
    }
    /// The sensor's size and pixel grid.
    #[must_use]
    pub(crate) fn sensor(&self) -> Sensor {
        Sensor {
            resolution_px: self.resolution_px,
            sensor_width_m: self.sensor_width_m,
        }
    }
    /// Sensor height, metres (`Sensor::height_m`).
    #[must_use]
    pub fn sensor_height_m(&self) -> f64 {
        self.sensor().height_m()
    }
    /// Virtual-image-plane point of film position `(px, py)` in pixels: metres, `+y` up
    /// ([`Sensor::film_point_m`]).
    #[must_use]
    pub fn film_point_m(&self, px: f64, py: f64) -> DVec2 {
        self.sensor().film_point_m(px, py)
    }
    /// Coordinate `axis` (0 = x, 1 = y) of the film point at pixel coordinate `p` on that axis
    /// and 0 on the other: metres, `+y` up (the tests' separable references).
    #[cfg(test)]
    pub(crate) fn film_on_axis_m(&self, axis: usize, p: f64) -> f64 {
        let film = if axis == 0 {
            self.film_point_m(p, 0.0)
        } else {
            self.film_point_m(0.0, p)
        };
        film[axis]
    }
    /// Time density of image row `row` (0 = top): `time` shifted by the rolling shutter's delay
    /// of that row (rows past the last are clamped to it).
    #[must_use]
    pub(crate) fn row_time(&self, row: u32) -> Option<TimeDensity> {
        let t = self.time.as_ref()?;
        Some(match &self.rolling {
            None => t.clone(),
            Some(r) => t.shifted(r.clamped_row_offset_s(row)),
        })
    }
    /// Depth `S1'` at which the chief ray through film point `q` meets the focus surface.
    #[must_use]
    pub fn focal_depth_m(&self, q: DVec2) -> f64 {
        self.focus_surface
            .focal_depth_m(self.focus_distance_m, q.x, q.y, self.sensor_distance_m)
    }

    /// Area of the lens-plane aperture, metres².
    #[must_use]
    pub(crate) fn aperture_area_m2(&self) -> f64 {
        self.aperture.area() * self.aperture_radius_m * self.aperture_radius_m
    }

    /// Tight axis-aligned bounds of the lens-plane aperture, metres.
    #[must_use]
    pub(crate) fn aperture_bounds_m(&self) -> Rect {
        let b = self.aperture.bounds();
        Rect::new(
            b.min * self.aperture_radius_m,
            b.max * self.aperture_radius_m,
        )
    }

    /// Exact area of lens-plane aperture ∩ `r` (metres), metres²: the shape's closed form on `r`
    /// scaled to unit circumradius.
    #[must_use]
    pub(crate) fn aperture_area_in_rect_m2(&self, r: &Rect) -> f64 {
        if r.is_empty() {
            return 0.0;
        }
        let radius = self.aperture_radius_m;
        let unit = Rect::new(r.min / radius, r.max / radius);
        self.aperture.area_in_rect(&unit) * radius * radius
    }

    /// Whether the lens-plane point `p` (metres) lies in the closed aperture.
    #[must_use]
    #[cfg(test)]
    pub(crate) fn aperture_contains_m(&self, p: DVec2) -> bool {
        self.aperture.contains(p / self.aperture_radius_m)
    }

    /// Lens-plane `x` (metres) where the aperture outline meets the horizontal line `y = y_m`:
    /// the edge crossings of a polygon, `±√(r² − y²)` (squeezed) for the circle, none for rounded
    /// blades or a line that misses the aperture (`papers/layered-oracle.md` §4).
    #[must_use]
    pub(crate) fn aperture_crossings_at_y_m(&self, y_m: f64) -> Vec<f64> {
        let r = self.aperture_radius_m;
        let y = y_m / r;
        if let Some(v) = self.aperture.vertices() {
            let mut out = Vec::new();
            for (i, a) in v.iter().enumerate() {
                let b = v[(i + 1) % v.len()];
                if a.y != b.y && y >= a.y.min(b.y) && y <= a.y.max(b.y) {
                    out.push((a.x + (y - a.y) * (b.x - a.x) / (b.y - a.y)) * r);
                }
            }
            return out;
        }
        if self.aperture.rounded().is_some() || y.abs() >= 1.0 {
            return Vec::new();
        }
        let x = (1.0 - y * y).sqrt() / self.aperture.squeeze() * r;
        vec![-x, x]
    }

    /// Whether the lens-space outcome areas are piecewise quadratic in film `x` between the
    /// events `LayeredScene::film_x_events_px` lists: a polygonal aperture under a plane focus.
    #[must_use]
    pub(crate) fn areas_piecewise_quadratic(&self) -> bool {
        self.focus_surface == FocusSurface::Plane && self.aperture.vertices().is_some()
    }

    /// Lens-plane coordinates along `axis`, metres, where the aperture outline has a corner or an
    /// extreme ([`Aperture::outline_coords`]).
    #[must_use]
    pub(crate) fn aperture_coords_m(&self, axis: usize) -> Vec<f64> {
        let mut c = self.aperture.outline_coords(axis);
        for x in &mut c {
            *x *= self.aperture_radius_m;
        }
        c
    }
}

#[cfg(test)]
mod tests {
    use super::super::fixture::{H, S1, camera};
    use crate::geometry::Rect;
    use crate::optics::FocusSurface;
    use crate::sampling::aperture::{Aperture, ApertureSpec, ShapeSpec};
    use glam::DVec2;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * (1.0 + b.abs())
    }

    #[test]
    fn film_points_span_the_sensor_with_y_up() {
        let c = camera();
        assert_eq!(c.sensor_height_m(), 0.016);
        assert_eq!(c.film_point_m(0.0, 0.0), DVec2::new(-0.016, 0.008));
        assert_eq!(c.film_point_m(8.0, 4.0), DVec2::new(0.016, -0.008));
        assert_eq!(c.film_point_m(4.0, 2.0), DVec2::ZERO);
        assert_eq!(c.focal_depth_m(DVec2::new(0.01, 0.005)), S1);
    }

    #[test]
    fn square_aperture_bounds_area_and_crossings_are_exact() {
        let c = camera();
        let b = c.aperture_bounds_m();
        assert!(close(b.min.x, -H) && close(b.max.y, H));
        assert!(close(c.aperture_area_m2(), 4.0 * H * H));
        let quadrant = Rect::new(DVec2::ZERO, DVec2::splat(2.0 * H));
        assert!(close(c.aperture_area_in_rect_m2(&quadrant), H * H));
        assert_eq!(
            c.aperture_area_in_rect_m2(&Rect::new(DVec2::ONE, DVec2::ZERO)),
            0.0
        );
        assert!(c.aperture_contains_m(DVec2::splat(0.99 * H)));
        assert!(!c.aperture_contains_m(DVec2::new(1.01 * H, 0.0)));
        let mut x = c.aperture_crossings_at_y_m(0.5 * H);
        x.sort_by(f64::total_cmp);
        assert_eq!(x.len(), 2);
        assert!(close(x[0], -H) && close(x[1], H));
        assert!(c.aperture_coords_m(0).iter().all(|a| close(a.abs(), H)));
        assert!(c.areas_piecewise_quadratic());
    }

    #[test]
    fn circle_crossings_are_the_chord_ends_and_areas_are_not_piecewise_quadratic() {
        let mut c = camera();
        c.aperture = Aperture::new(&ApertureSpec {
            shape: ShapeSpec::Circle,
            squeeze: 1.0,
        })
        .unwrap();
        c.aperture_radius_m = 2.0 * H;
        let x = c.aperture_crossings_at_y_m(H);
        assert!(close(x[1], 3.0_f64.sqrt() * H) && close(x[0], -x[1]));
        assert!(c.aperture_crossings_at_y_m(2.0 * H).is_empty());
        assert!(!c.areas_piecewise_quadratic());
        c.focus_surface = FocusSurface::Sphere;
        assert!(c.focal_depth_m(DVec2::new(0.01, 0.0)) < S1);
    }
}
