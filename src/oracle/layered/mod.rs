//! The layered fronto-parallel scene and its exact lens-space radiance integral.
//!
//! Camera space: `x` = image right (`forward × up`), `y` = image up, `z` = forward depth, metres,
//! origin at the lens centre. A film point `(px, py)` (pixels from the top-left corner, rows down)
//! sits on the virtual image plane at `q = ((px/W − ½)·w, (½ − py/H)·h)` metres at sensor distance
//! `d` (the framing's). The chief ray through `q` meets the focus surface at depth `S1'` (`S1` for
//! the plane; `S1·d/|(q, d)|` for the sphere). The ray from lens point `L` to that focal point
//! crosses depth `z` at
//!
//! `X(z) = L·k(z) + q·z/d`, with `k(z) = 1 − z/S1'`,
//!
//! so it hits a layer rectangle `R` iff `L ∈ (R − q·z/d) / k`: an axis-aligned rectangle in lens space
//! (flipped when `k < 0`, behind focus). See `papers/layered-oracle.md` §1.
//!
//! By job: [`TimeDensity`] (`time`), [`LayeredCamera`] (`camera`), [`Layer`] (`layer`), the
//! integrands' breakpoints (`breakpoints`), pixel footprints (`footprint`) and the exact
//! lens-space outcome areas (`lens`).

mod breakpoints;
mod camera;
mod footprint;
mod layer;
mod lens;
mod time;

pub use camera::LayeredCamera;
use glam::DVec2;
pub(crate) use layer::layer_lines_crossing;
pub use layer::{Layer, LayerEmission};
pub(crate) use lens::Scratch;
pub use time::TimeDensity;

/// A layered scene: a camera, rectangles sorted near to far, and a constant background radiance.
#[derive(Debug, Clone, PartialEq)]
pub struct LayeredScene {
    /// The camera.
    pub camera: LayeredCamera,
    /// Layers, sorted by depth, near to far; layers at one depth have disjoint interiors at every
    /// instant of the exposure (`convert` refuses overlapping coplanar objects).
    pub layers: Vec<Layer>,
    /// Radiance of rays that hit nothing.
    pub background: [f64; 3],
}

/// Below this `|k|` a layer counts as exactly in focus (all lens points hit the same point).
pub(crate) const IN_FOCUS_K: f64 = 1e-13;

impl LayeredScene {
    /// Largest radiance anywhere in the scene (≥ a tiny floor, so it can normalise).
    #[must_use]
    pub(crate) fn max_radiance(&self) -> f64 {
        self.layers
            .iter()
            .map(|l| l.emission.max_radiance())
            .fold(
                self.background.iter().fold(0.0_f64, |a, b| a.max(b.abs())),
                f64::max,
            )
            .max(1e-300)
    }

    /// Largest radiance per channel over the background and every layer: in this class one
    /// camera sample returns one of these colours (ray weight 1), so it bounds every sample
    /// (`camsim compare --scene`).
    #[must_use]
    pub fn max_radiance_rgb(&self) -> [f64; 3] {
        let mut m = self.background.map(f64::abs);
        for l in &self.layers {
            let e = l.emission.max_radiance_rgb();
            m = std::array::from_fn(|c| m[c].max(e[c]));
        }
        m
    }

    /// Whether any layer moves (otherwise the time integral is trivial).
    #[must_use]
    pub fn has_motion(&self) -> bool {
        self.layers
            .iter()
            .any(|l| l.velocity_m_per_s != DVec2::ZERO)
    }

    /// The scene's distinct sample outcomes (see [`Outcomes`]).
    #[must_use]
    pub(crate) fn outcomes(&self) -> Outcomes {
        let mut colours: Vec<[f64; 3]> = Vec::new();
        let mut id = |c: [f64; 3]| match colours.iter().position(|x| *x == c) {
            Some(i) => i,
            None => {
                colours.push(c);
                colours.len() - 1
            }
        };
        let background = id(self.background);
        let layer_ids = self
            .layers
            .iter()
            .map(|l| match &l.emission {
                LayerEmission::Uniform(c) => {
                    let i = id(*c);
                    [i, i]
                }
                LayerEmission::Checkerboard { color0, color1, .. } => [id(*color0), id(*color1)],
            })
            .collect();
        Outcomes {
            colours,
            layer_ids,
            background,
        }
    }

    /// The shutter's support, seconds (`(0, 0)` for an instantaneous exposure).
    #[must_use]
    pub fn exposure_s(&self) -> (f64, f64) {
        self.camera
            .time
            .as_ref()
            .map_or((0.0, 0.0), TimeDensity::support_s)
    }

    /// Image row `row`'s exposure, seconds: the shutter's support delayed by a rolling shutter's
    /// readout offset of that row (`(0, 0)` for an instantaneous exposure).
    #[must_use]
    pub(crate) fn row_exposure_s(&self, row: u32) -> (f64, f64) {
        self.camera
            .row_time(row)
            .as_ref()
            .map_or((0.0, 0.0), TimeDensity::support_s)
    }
}

/// Event classes [`LayeredScene::film_x_events_px`] may drop: twins that show each class matters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Omit {
    /// Vertical lens lines meeting the outline where a horizontal lens line meets it.
    pub(crate) crossings: bool,
    /// Two layers' vertical lens lines meeting.
    pub(crate) pairs: bool,
}

/// Marks an outcome that a pixel's quadrature does not carry (see [`LayeredScene::lens_outcome_areas`]).
pub(crate) const ABSENT: u32 = u32::MAX;

/// The distinct radiances one camera sample of a layered scene can return: the background, each
/// uniform layer's colour, each checkerboard's two colours, equal colours merged. One sample's
/// value is one of these, so an N-spp pixel mean has a multinomial law (`oracle::law`).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Outcomes {
    /// Outcome colours, RGB radiance.
    pub(crate) colours: Vec<[f64; 3]>,
    /// Per layer (in [`LayeredScene::layers`] order): the outcome ids of `color0` and `color1`
    /// (both the layer's colour when uniform).
    pub(crate) layer_ids: Vec<[usize; 2]>,
    /// Outcome id of the background.
    pub(crate) background: usize,
}

/// Small scenes for the unit tests of this module's files.
#[cfg(test)]
pub(super) mod fixture {
    use super::{Layer, LayerEmission, LayeredCamera, LayeredScene};
    use crate::geometry::Rect;
    use crate::optics::FocusSurface;
    use crate::sampling::aperture::{Aperture, ApertureSpec, ShapeSpec};
    use glam::DVec2;

    /// Half-side of the square lens-plane aperture, metres.
    pub const H: f64 = 0.01;
    /// Lens-to-sensor distance, metres.
    pub const D: f64 = 0.05;
    /// Focus distance, metres.
    pub const S1: f64 = 2.0;

    /// An axis-aligned square aperture `[−H, H]²` (lens plane, metres), plane focus at `S1`, an
    /// 8 × 4 px sensor 32 mm wide (4 mm pixels), instantaneous exposure.
    pub fn camera() -> LayeredCamera {
        let aperture = Aperture::new(&ApertureSpec {
            shape: ShapeSpec::Convex {
                vertices: vec![[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]],
            },
            squeeze: 1.0,
        })
        .expect("a square is a valid aperture");
        LayeredCamera {
            resolution_px: [8, 4],
            sensor_width_m: 0.032,
            sensor_distance_m: D,
            focus_distance_m: S1,
            focus_surface: FocusSurface::Plane,
            aperture,
            aperture_radius_m: H * std::f64::consts::SQRT_2,
            time: None,
            rolling: None,
        }
    }

    /// A static layer of constant radiance `c` at depth `z`.
    pub fn uniform(z: f64, min: [f64; 2], max: [f64; 2], c: f64) -> Layer {
        Layer {
            depth_m: z,
            rect_m: Rect::new(DVec2::from(min), DVec2::from(max)),
            emission: LayerEmission::Uniform([c; 3]),
            velocity_m_per_s: DVec2::ZERO,
            object_index: 0,
        }
    }

    /// A static checkerboard layer (radiance 1 and 2, cells of side `size_m`, parity 0).
    pub fn checker(z: f64, min: [f64; 2], max: [f64; 2], size_m: f64) -> Layer {
        Layer {
            emission: LayerEmission::Checkerboard {
                color0: [1.0; 3],
                color1: [2.0; 3],
                size_m,
                parity: 0,
            },
            ..uniform(z, min, max, 0.0)
        }
    }

    /// The fixture camera over `layers` (near to far) and background radiance 0.25.
    pub fn scene(layers: Vec<Layer>) -> LayeredScene {
        LayeredScene {
            camera: camera(),
            layers,
            background: [0.25; 3],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::fixture::{checker, scene, uniform};

    #[test]
    fn outcomes_merge_equal_colours_and_list_the_background_first() {
        let s = scene(vec![
            uniform(1.0, [0.0, 0.0], [1.0, 1.0], 2.0),
            checker(3.0, [-1.0, -1.0], [1.0, 1.0], 0.1),
            uniform(4.0, [-1.0, -1.0], [0.0, 0.0], 0.25),
        ]);
        let o = s.outcomes();
        assert_eq!(o.colours, vec![[0.25; 3], [2.0; 3], [1.0; 3]]);
        assert_eq!(o.background, 0);
        assert_eq!(o.layer_ids, vec![[1, 1], [2, 1], [0, 0]]);
    }

    #[test]
    fn max_radiance_covers_the_background_and_every_layer() {
        let s = scene(vec![checker(3.0, [-1.0, -1.0], [1.0, 1.0], 0.1)]);
        assert_eq!(s.max_radiance_rgb(), [2.0; 3]);
        assert_eq!(s.max_radiance(), 2.0);
        assert_eq!(scene(vec![]).max_radiance(), 0.25);
    }

    #[test]
    fn an_instantaneous_exposure_has_no_motion_and_a_point_support() {
        let mut s = scene(vec![uniform(1.0, [0.0, 0.0], [1.0, 1.0], 2.0)]);
        assert!(!s.has_motion());
        assert_eq!(s.exposure_s(), (0.0, 0.0));
        assert_eq!(s.row_exposure_s(3), (0.0, 0.0));
        s.layers[0].velocity_m_per_s.y = 1.0;
        assert!(s.has_motion());
    }
}
