//! [`Project`]: the chief-ray film position of world points, with the camera's distortion applied
//! (`camsim project`, Python `camsim.project`).

use super::ParamError;
use crate::camera::Camera;
use crate::scene::Scene;
use glam::DVec3;
use serde::Serialize;

/// Most points one request projects.
pub const MAX_PROJECT_POINTS: usize = 1_000_000;

/// Project world points through a scene's camera.
#[derive(Debug, Clone, PartialEq)]
pub struct Project {
    /// World points, metres; 1 to [`MAX_PROJECT_POINTS`], each coordinate finite.
    pub points_m: Vec<[f64; 3]>,
}

/// Where one point lands.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Projected {
    /// Continuous film coordinates `[u, v]`, pixels from the image's top-left corner (rows down;
    /// pixel `(i, j)` covers `[i, i+1) × [j, j+1)`).
    Inside([f64; 2]),
    /// Behind the lens plane, beyond the distortion's fold, or off the image: the string
    /// `"outside"`.
    Outside(Outside),
}

/// Serialises as `"outside"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outside {
    /// The point is not imaged inside the film.
    Outside,
}

/// One point and where it lands.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Projection {
    /// The world point, metres.
    pub point_m: [f64; 3],
    /// Its chief ray's film position, or `"outside"`.
    pub film_px: Projected,
    /// With `camera.chromatic`: each channel's (R, G, B) chief-ray film position, lateral
    /// magnification applied (absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub film_px_rgb: Option<[Projected; 3]>,
}

impl Project {
    /// Parse the CLI's `'x,y,z;x,y,z;…'` (metres) into a request; errors name `points_m`.
    pub fn parse_points_m(text: &str) -> Result<Self, ParamError> {
        let allowed = "'x,y,z;…' with finite coordinates in metres";
        let mut points_m = Vec::new();
        for item in text.split(';').map(str::trim).filter(|s| !s.is_empty()) {
            let coords: Vec<f64> = item
                .split(',')
                .map(|c| c.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| ParamError::new("points_m", allowed, format!("'{item}'")))?;
            let [x, y, z] = coords[..] else {
                return Err(ParamError::new("points_m", allowed, format!("'{item}'")));
            };
            points_m.push([x, y, z]);
        }
        Ok(Self { points_m })
    }

    /// Check the points: 1 to [`MAX_PROJECT_POINTS`], every coordinate finite.
    pub fn validate(&self) -> Result<(), ParamError> {
        let n = self.points_m.len();
        if n == 0 || n > MAX_PROJECT_POINTS {
            return Err(ParamError::new(
                "points_m",
                format!("1 to {MAX_PROJECT_POINTS} points"),
                format!("{n} points"),
            ));
        }
        if let Some(p) = self
            .points_m
            .iter()
            .find(|p| !p.iter().all(|c| c.is_finite()))
        {
            return Err(ParamError::new(
                "points_m",
                "points with finite coordinates (metres)",
                format!("{p:?}"),
            ));
        }
        Ok(())
    }

    /// Validate, then project every point through `scene`'s camera.
    pub fn run(&self, scene: &Scene) -> Result<Vec<Projection>, ParamError> {
        self.validate()?;
        let cam = Camera::new(&scene.camera);
        Ok(self
            .points_m
            .iter()
            .map(|&p| {
                let p_m = DVec3::from_array(p);
                Projection {
                    point_m: p,
                    film_px: project_point(&cam, p_m),
                    film_px_rgb: scene.camera.chromatic.as_ref().map(|_| {
                        let q = cam.camera_from_world(p_m);
                        std::array::from_fn(|c| inside(&cam, cam.channel_film_from_camera(q, c)))
                    }),
                }
            })
            .collect())
    }
}

/// The chief-ray film position of world point `p` (distortion applied), or outside.
#[must_use]
pub fn project_point(cam: &Camera, p: DVec3) -> Projected {
    inside(cam, cam.film_from_camera(cam.camera_from_world(p)))
}

/// `film_px` if it is on the image, else outside.
fn inside(cam: &Camera, film_px: Option<glam::DVec2>) -> Projected {
    let (w, h) = (f64::from(cam.width_px()), f64::from(cam.height_px()));
    match film_px {
        Some(q) if (0.0..w).contains(&q.x) && (0.0..h).contains(&q.y) => {
            Projected::Inside(q.to_array())
        }
        _ => Projected::Outside(Outside::Outside),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_parse_and_bad_ones_name_the_field() {
        let p = Project::parse_points_m("0,0,2; 0.1,-0.2,3;").unwrap();
        assert_eq!(p.points_m, vec![[0.0, 0.0, 2.0], [0.1, -0.2, 3.0]]);
        for bad in ["1,2", "1,2,x", "1,2,3,4"] {
            let e = Project::parse_points_m(bad).unwrap_err();
            assert_eq!(e.field, "points_m");
            assert_eq!(e.flag(), "--points-m");
        }
        assert!(Project::parse_points_m("").unwrap().validate().is_err());
        let nan = Project {
            points_m: vec![[0.0, f64::NAN, 1.0]],
        };
        assert_eq!(nan.validate().unwrap_err().field, "points_m");
    }

    #[test]
    fn outside_serialises_as_the_string() {
        let j = serde_json::to_string(&Projected::Outside(Outside::Outside)).unwrap();
        assert_eq!(j, "\"outside\"");
        let j = serde_json::to_string(&Projected::Inside([1.5, 2.0])).unwrap();
        assert_eq!(j, "[1.5,2.0]");
    }
}
