//! The layered scene's camera: film points, focal depths and the lens-plane aperture, in metres.

use super::TimeDensity;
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
    /// Sensor height, metres.
    #[must_use]
    pub fn sensor_height_m(&self) -> f64 {
        self.sensor_width_m * f64::from(self.resolution_px[1]) / f64::from(self.resolution_px[0])
    }
    /// Virtual-image-plane point of film position `(px, py)` in pixels: metres, `+y` up.
    #[must_use]
    pub fn film_point_m(&self, px: f64, py: f64) -> DVec2 {
        let [w, h] = self.resolution_px;
        DVec2::new(
            (px / f64::from(w) - 0.5) * self.sensor_width_m,
            (0.5 - py / f64::from(h)) * self.sensor_height_m(),
        )
    }
    /// Time density of image row `row` (0 = top): `time` shifted by the rolling shutter's delay
    /// of that row (rows past the last are clamped to it).
    #[must_use]
    pub fn row_time(&self, row: u32) -> Option<TimeDensity> {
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
    pub fn aperture_area_m2(&self) -> f64 {
        self.aperture.area() * self.aperture_radius_m * self.aperture_radius_m
    }

    /// Tight axis-aligned bounds of the lens-plane aperture, metres.
    #[must_use]
    pub fn aperture_bounds_m(&self) -> Rect {
        let b = self.aperture.bounds();
        Rect::new(
            b.min * self.aperture_radius_m,
            b.max * self.aperture_radius_m,
        )
    }

    /// Exact area of lens-plane aperture ∩ `r` (metres), metres²: the shape's closed form on `r`
    /// scaled to unit circumradius.
    #[must_use]
    pub fn aperture_area_in_rect_m2(&self, r: &Rect) -> f64 {
        if r.is_empty() {
            return 0.0;
        }
        let radius = self.aperture_radius_m;
        let unit = Rect::new(r.min / radius, r.max / radius);
        self.aperture.area_in_rect(&unit) * radius * radius
    }

    /// Whether the lens-plane point `p` (metres) lies in the closed aperture.
    #[must_use]
    pub fn aperture_contains_m(&self, p: DVec2) -> bool {
        self.aperture.contains(p / self.aperture_radius_m)
    }

    /// Lens-plane `x` (metres) where the aperture outline meets the horizontal line `y = y_m`:
    /// the edge crossings of a polygon, `±√(r² − y²)` (squeezed) for the circle, none for rounded
    /// blades or a line that misses the aperture (`papers/layered-oracle.md` §4).
    #[must_use]
    pub fn aperture_crossings_at_y_m(&self, y_m: f64) -> Vec<f64> {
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
    pub fn areas_piecewise_quadratic(&self) -> bool {
        self.focus_surface == FocusSurface::Plane && self.aperture.vertices().is_some()
    }

    /// Lens-plane coordinates along `axis`, metres, where the aperture outline has a corner or an
    /// extreme ([`Aperture::outline_coords`]).
    #[must_use]
    pub fn aperture_coords_m(&self, axis: usize) -> Vec<f64> {
        let mut c = self.aperture.outline_coords(axis);
        for x in &mut c {
            *x *= self.aperture_radius_m;
        }
        c
    }
}
