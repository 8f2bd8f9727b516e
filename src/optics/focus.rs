//! The focus surface: which surface a thin lens brings into focus.

use serde::{Deserialize, Serialize};

/// Which surface is in focus: every ray from a lens point is aimed at the point where the chief
/// ray (through the lens centre) meets this surface.
///
/// Scene JSON: `"focus_surface": "plane"` (default) or `"sphere"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FocusSurface {
    /// The plane at axial depth `S1 = focus_distance_m`: a thin lens, as in Mitsuba 3, pbrt-v4
    /// and Cycles.
    #[default]
    Plane,
    /// The sphere of radius `S1` about the lens centre: the shader shortcut
    /// `focalPoint = ro + rd·focalDistance`. Wrong off-axis; here to measure how wrong.
    Sphere,
}

impl FocusSurface {
    /// Axial depth, metres, at which the chief ray through the virtual-sensor point
    /// `(film_x_m, film_y_m, sensor_distance_m)` (camera space) meets the surface: `S1` for the
    /// plane, `S1·d/√(x² + y² + d²)` for the sphere.
    #[must_use]
    pub fn focal_depth_m(
        self,
        focus_distance_m: f64,
        film_x_m: f64,
        film_y_m: f64,
        sensor_distance_m: f64,
    ) -> f64 {
        match self {
            FocusSurface::Plane => focus_distance_m,
            FocusSurface::Sphere => {
                let d = sensor_distance_m;
                focus_distance_m * d / (film_x_m * film_x_m + film_y_m * film_y_m + d * d).sqrt()
            }
        }
    }

    /// The name used in scene files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            FocusSurface::Plane => "plane",
            FocusSurface::Sphere => "sphere",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_depth_shrinks_off_axis_and_plane_depth_does_not() {
        assert_eq!(FocusSurface::Plane.focal_depth_m(2.0, 0.3, 0.4, 1.0), 2.0);
        // |(0.3, 0.4, 1.2)| = 1.3: depth = 2 · 1.2 / 1.3.
        let z = FocusSurface::Sphere.focal_depth_m(2.0, 0.3, 0.4, 1.2);
        assert!((z - 2.0 * 1.2 / 1.3).abs() < 1e-15);
        assert_eq!(FocusSurface::Sphere.focal_depth_m(2.0, 0.0, 0.0, 1.2), 2.0);
        let json = serde_json::to_string(&FocusSurface::Sphere).unwrap();
        assert_eq!(json, format!("\"{}\"", FocusSurface::Sphere.name()));
    }
}
