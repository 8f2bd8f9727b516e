//! The serde description of an aperture ([`ApertureSpec`]) and the built, validated
//! [`Aperture`] a renderer or oracle uses.

use super::error::{ApertureError, MAX_SQUEEZE, MIN_SQUEEZE};
use super::polygon::{ConvexPolygon, RegularPolygon};
use super::rounded::{RoundedFanSampler, RoundedPolygon};
use super::samplers::{
    ApertureSampler, ConcentricDisk, FanSampler, PolarDisk, PolarLinearDisk, RejectionSampler,
    SqueezedSampler,
};
use super::shape::{Aabb2, ApertureShape, Circle};
use crate::geometry::Rect;
use crate::tagged::{self, internally_tagged};
use glam::DVec2;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The outline of an aperture before squeeze (unit circumradius).
///
/// JSON: an object tagged by `"shape"`, e.g. `{"shape": "circle"}`,
/// `{"shape": "polygon", "blades": 6, "rotation_deg": 15}`,
/// `{"shape": "rounded", "blades": 7, "roundness": 0.5}`,
/// `{"shape": "convex", "vertices": [[1, 0], [0, 1], [-1, -1]]}`. Errors name the JSON path of the
/// offending field (`blades`, `vertices[2]`, ...).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", rename_all = "snake_case", deny_unknown_fields)]
pub enum ShapeSpec {
    /// The unit disk.
    Circle,
    /// A regular iris: `blades` ∈ [3, 1024]; vertex 0 at `rotation_deg` (default 0) from `+x`,
    /// counter-clockwise. Cycles' `bladesrotation` β corresponds to `rotation_deg = β + 180/n`.
    Polygon {
        /// Number of blades n, 3..=1024.
        blades: u32,
        /// Rotation of vertex 0 from `+x`, degrees, finite. Default 0.
        #[serde(default)]
        rotation_deg: f64,
    },
    /// A regular iris with rounded blades (arcs through the vertices; `RoundedPolygon`):
    /// `roundness` 0 = sharp polygon … 1 = circle; 0 or in [0.01, 1].
    Rounded {
        /// Number of blades n, 3..=1024.
        blades: u32,
        /// Rotation of vertex 0 from `+x`, degrees, finite. Default 0.
        #[serde(default)]
        rotation_deg: f64,
        /// Blend towards the circumcircle, 0 or in [0.01, 1].
        roundness: f64,
    },
    /// Any strictly convex polygon, vertices `[x, y]` in either orientation; scaled about the
    /// origin so the farthest vertex is at distance 1.
    Convex {
        /// At least 3 finite vertices.
        vertices: Vec<[f64; 2]>,
    },
}

internally_tagged!(ShapeSpec, "shape");

impl ShapeSpec {
    /// The JSON `"shape"` name: `circle`, `polygon`, `rounded` or `convex`.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            ShapeSpec::Circle => "circle",
            ShapeSpec::Polygon { .. } => "polygon",
            ShapeSpec::Rounded { .. } => "rounded",
            ShapeSpec::Convex { .. } => "convex",
        }
    }
}

/// An aperture description: outline and squeeze. The scene file's `camera.aperture`.
///
/// JSON: the outline's object ([`ShapeSpec`]) with an optional `squeeze` beside its fields, e.g.
/// `{"shape": "polygon", "blades": 6, "rotation_deg": 0, "squeeze": 1.0}`.
#[derive(Debug, Clone, PartialEq)]
pub struct ApertureSpec {
    /// The outline.
    pub shape: ShapeSpec,
    /// Anamorphic squeeze = Cycles' `aperture_ratio`: lens-plane `x` is divided by it, `y` kept.
    /// Range [0.01, 100], default 1 (no squeeze). > 1 gives bokeh taller than wide.
    pub squeeze: f64,
}

/// JSON key of [`ApertureSpec::squeeze`], beside the outline's fields.
const SQUEEZE_KEY: &str = "squeeze";

impl Serialize for ApertureSpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut value = serde_json::to_value(&self.shape).map_err(serde::ser::Error::custom)?;
        if let Some(obj) = value.as_object_mut() {
            obj.insert(SQUEEZE_KEY.to_owned(), self.squeeze.into());
        }
        value.serialize(s)
    }
}

impl<'de> Deserialize<'de> for ApertureSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let value = serde_json::Value::deserialize(d)?;
        let mut obj = tagged::into_object(value, "an aperture object with a \"shape\" field")?;
        let squeeze = tagged::take_field(&mut obj, SQUEEZE_KEY)?.unwrap_or(1.0);
        let shape = tagged::from_value(serde_json::Value::Object(obj))?;
        Ok(Self { shape, squeeze })
    }
}

impl Default for ApertureSpec {
    fn default() -> Self {
        Self {
            shape: ShapeSpec::Circle,
            squeeze: 1.0,
        }
    }
}

/// How points are drawn on an aperture.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SamplerMethod {
    /// Disk: `r = sqrt(u1)`, `φ = 2πu2` (circle only).
    Polar,
    /// Disk, deliberately wrong: `r = u1` (circle only; power twins).
    PolarLinear,
    /// Disk: Shirley–Chiu concentric map (circle only).
    Concentric,
    /// Rejection from the unit disk (any shape).
    Rejection,
    /// Exact triangle fan (polygons; curved-sector fan for rounded irises).
    Fan,
}

impl SamplerMethod {
    /// Every method, in a fixed order.
    pub const ALL: [SamplerMethod; 5] = [
        Self::Polar,
        Self::PolarLinear,
        Self::Concentric,
        Self::Rejection,
        Self::Fan,
    ];

    /// The CLI / report name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Polar => "polar",
            Self::PolarLinear => "polar-linear",
            Self::Concentric => "concentric",
            Self::Rejection => "rejection",
            Self::Fan => "fan",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Outline {
    Circle,
    Polygon(FanSampler),
    Rounded(RoundedFanSampler),
}

/// A validated aperture: outline + squeeze. Implements [`ApertureShape`] for the squeezed shape
/// (`area = A₀/squeeze`, bounds `[−b/squeeze, b/squeeze]` in x) and offers the exact bijective
/// default sampler [`Aperture::map_uniform`].
#[derive(Debug, Clone, PartialEq)]
pub struct Aperture {
    spec: ApertureSpec,
    outline: Outline,
}

impl Aperture {
    /// Validate a description.
    pub fn new(spec: &ApertureSpec) -> Result<Self, ApertureError> {
        let s = spec.squeeze;
        if !(s.is_finite() && (MIN_SQUEEZE..=MAX_SQUEEZE).contains(&s)) {
            return Err(ApertureError::BadSqueeze(s));
        }
        let outline = match &spec.shape {
            ShapeSpec::Circle => Outline::Circle,
            ShapeSpec::Polygon {
                blades,
                rotation_deg,
            } => {
                check_rotation(*rotation_deg)?;
                let p = RegularPolygon::new(*blades, rotation_deg.to_radians())?;
                Outline::Polygon(FanSampler::new(p.polygon().clone()))
            }
            ShapeSpec::Rounded {
                blades,
                rotation_deg,
                roundness,
            } => {
                check_rotation(*rotation_deg)?;
                let r = RoundedPolygon::new(*blades, rotation_deg.to_radians(), *roundness)?;
                match RoundedFanSampler::new(r.clone()) {
                    Some(fan) => Outline::Rounded(fan),
                    None => Outline::Polygon(FanSampler::new(r.polygon().polygon().clone())),
                }
            }
            ShapeSpec::Convex { vertices } => {
                let v: Vec<DVec2> = vertices.iter().map(|&[x, y]| DVec2::new(x, y)).collect();
                Outline::Polygon(FanSampler::new(ConvexPolygon::new(&v)?))
            }
        };
        Ok(Self {
            spec: spec.clone(),
            outline,
        })
    }

    /// The unit disk without squeeze.
    #[must_use]
    pub fn circle() -> Self {
        Self {
            spec: ApertureSpec::default(),
            outline: Outline::Circle,
        }
    }

    /// A regular iris with rotation in degrees and a squeeze.
    pub fn regular_polygon(
        blades: u32,
        rotation_deg: f64,
        squeeze: f64,
    ) -> Result<Self, ApertureError> {
        Self::new(&ApertureSpec {
            shape: ShapeSpec::Polygon {
                blades,
                rotation_deg,
            },
            squeeze,
        })
    }

    /// The description this was built from.
    #[must_use]
    pub fn spec(&self) -> &ApertureSpec {
        &self.spec
    }

    /// The squeeze (Cycles' `aperture_ratio`).
    #[must_use]
    pub fn squeeze(&self) -> f64 {
        self.spec.squeeze
    }

    /// The unsqueezed polygon, if the outline is one (not for rounded blades).
    #[must_use]
    pub fn polygon(&self) -> Option<&ConvexPolygon> {
        match &self.outline {
            Outline::Polygon(fan) => Some(fan.polygon()),
            _ => None,
        }
    }

    /// The unsqueezed rounded iris, if the outline is one.
    #[must_use]
    pub fn rounded(&self) -> Option<&RoundedPolygon> {
        match &self.outline {
            Outline::Rounded(fan) => Some(fan.shape()),
            _ => None,
        }
    }

    /// Lens-plane vertices after squeeze (CCW), if the outline is a polygon. The oracle can clip
    /// against these exactly.
    #[must_use]
    pub fn vertices(&self) -> Option<Vec<DVec2>> {
        self.polygon().map(|p| {
            p.vertices()
                .iter()
                .map(|&v| self.squeeze_point(v))
                .collect()
        })
    }

    /// Lens-plane coordinates along `axis` (0 = x, 1 = y; unit circumradius, squeeze applied) where
    /// the outline has a corner or an extreme: the vertices for polygons, the two bounds for the
    /// circle, and both for rounded blades (a convex outline has axis-parallel tangents only at its
    /// extremes). An area-in-a-moving-rectangle integrand can only kink there, so quadratures split
    /// at these points.
    #[must_use]
    pub(crate) fn outline_coords(&self, axis: usize) -> Vec<f64> {
        let corners: &[DVec2] = match &self.outline {
            Outline::Circle => &[],
            Outline::Polygon(fan) => fan.polygon().vertices(),
            Outline::Rounded(fan) => fan.shape().polygon().polygon().vertices(),
        };
        let mut out: Vec<f64> = corners
            .iter()
            .map(|&v| self.squeeze_point(v)[axis])
            .collect();
        if !matches!(self.outline, Outline::Polygon(_)) {
            out.extend(self.bounds().edges(axis));
        }
        out
    }

    /// The method [`Aperture::map_uniform`] uses: concentric for the circle, fan for polygons
    /// (curved-sector fan for rounded blades).
    #[must_use]
    pub(crate) fn default_method(&self) -> SamplerMethod {
        match self.outline {
            Outline::Circle => SamplerMethod::Concentric,
            _ => SamplerMethod::Fan,
        }
    }

    /// The exact bijective default map `[0,1)² → aperture` (squeeze applied). Works with any
    /// uniform source (PCG, Sobol, ...), one pair per point.
    #[must_use]
    pub fn map_uniform(&self, u: DVec2) -> DVec2 {
        let p = match &self.outline {
            Outline::Circle => ConcentricDisk.map(u),
            Outline::Polygon(fan) => fan.map(u),
            Outline::Rounded(fan) => fan.map(u),
        };
        self.squeeze_point(p.unwrap_or(DVec2::ZERO))
    }

    /// Inverse of [`Aperture::map_uniform`]; `None` outside the aperture.
    #[must_use]
    pub fn invert_uniform(&self, p: DVec2) -> Option<DVec2> {
        if !self.contains(p) {
            return None;
        }
        let q = DVec2::new(p.x * self.squeeze(), p.y);
        match &self.outline {
            Outline::Circle => ConcentricDisk.invert(q),
            Outline::Polygon(fan) => fan.invert(q),
            Outline::Rounded(fan) => fan.invert(q),
        }
    }

    /// A boxed sampler for `method` (squeeze applied), or a typed error if the method does not
    /// apply to this outline.
    pub fn sampler(
        &self,
        method: SamplerMethod,
    ) -> Result<Box<dyn ApertureSampler>, ApertureError> {
        let inner: Box<dyn ApertureSampler> = match (&self.outline, method) {
            (Outline::Circle, SamplerMethod::Polar) => Box::new(PolarDisk),
            (Outline::Circle, SamplerMethod::PolarLinear) => Box::new(PolarLinearDisk),
            (Outline::Circle, SamplerMethod::Concentric) => Box::new(ConcentricDisk),
            (Outline::Circle, SamplerMethod::Rejection) => Box::new(RejectionSampler::new(Circle)),
            (Outline::Polygon(fan), SamplerMethod::Rejection) => {
                Box::new(RejectionSampler::new(fan.polygon().clone()))
            }
            (Outline::Polygon(fan), SamplerMethod::Fan) => Box::new(fan.clone()),
            (Outline::Rounded(fan), SamplerMethod::Rejection) => {
                Box::new(RejectionSampler::new(fan.shape().clone()))
            }
            (Outline::Rounded(fan), SamplerMethod::Fan) => Box::new(fan.clone()),
            (Outline::Circle, SamplerMethod::Fan) => {
                return Err(ApertureError::MethodNotApplicable {
                    method: method.name(),
                    shape: "circle",
                    allowed: "polar, polar-linear, concentric, rejection",
                });
            }
            (Outline::Polygon(_) | Outline::Rounded(_), _) => {
                return Err(ApertureError::MethodNotApplicable {
                    method: method.name(),
                    shape: ApertureShape::name(self),
                    allowed: "rejection, fan",
                });
            }
        };
        Ok(Box::new(SqueezedSampler::new(inner, self.squeeze())))
    }

    fn squeeze_point(&self, p: DVec2) -> DVec2 {
        DVec2::new(p.x / self.squeeze(), p.y)
    }

    fn outline_shape(&self) -> &dyn ApertureShape {
        match &self.outline {
            Outline::Circle => &Circle,
            Outline::Polygon(fan) => fan.polygon(),
            Outline::Rounded(fan) => fan.shape(),
        }
    }
}

impl ApertureShape for Aperture {
    fn area(&self) -> f64 {
        self.outline_shape().area() / self.squeeze()
    }
    fn contains(&self, p: DVec2) -> bool {
        self.outline_shape()
            .contains(DVec2::new(p.x * self.squeeze(), p.y))
    }
    fn bounds(&self) -> Aabb2 {
        let b = self.outline_shape().bounds();
        Aabb2::new(self.squeeze_point(b.min), self.squeeze_point(b.max))
    }
    fn area_in_rect(&self, rect: &Rect) -> f64 {
        let s = self.squeeze();
        let unsqueezed = Rect::new(
            DVec2::new(rect.min.x * s, rect.min.y),
            DVec2::new(rect.max.x * s, rect.max.y),
        );
        self.outline_shape().area_in_rect(&unsqueezed) / s
    }
    fn name(&self) -> &'static str {
        match self.outline {
            Outline::Circle => "circle",
            Outline::Polygon(_) => "polygon",
            Outline::Rounded(_) => "rounded polygon",
        }
    }
}

/// A polygon's rotation must be finite; reported in the spec's degrees (the range is
/// [`RegularPolygon::new`]'s to check).
fn check_rotation(rotation_deg: f64) -> Result<(), ApertureError> {
    if !rotation_deg.is_finite() {
        return Err(ApertureError::NonFiniteRotation(rotation_deg));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spec_round_trips_through_json() {
        let json = r#"{"shape": "polygon", "blades": 6, "rotation_deg": 15, "squeeze": 1.5}"#;
        let spec: ApertureSpec = serde_json::from_str(json).unwrap();
        assert_eq!(
            spec.shape,
            ShapeSpec::Polygon {
                blades: 6,
                rotation_deg: 15.0
            }
        );
        assert_eq!(spec.squeeze, 1.5);
        let back: ApertureSpec =
            serde_json::from_str(&serde_json::to_string(&spec).unwrap()).unwrap();
        assert_eq!(back, spec);
        let circle: ApertureSpec = serde_json::from_str(r#"{"shape": "circle"}"#).unwrap();
        assert_eq!(circle, ApertureSpec::default());
        assert_eq!(
            serde_json::to_string(&circle).unwrap(),
            r#"{"shape":"circle","squeeze":1.0}"#
        );
        for spec in [
            r#"{"shape": "rounded", "blades": 7, "roundness": 0.5, "squeeze": 1.2}"#,
            r#"{"shape": "convex", "vertices": [[1, 0], [0, 1], [-1, -1]]}"#,
        ] {
            let a: ApertureSpec = serde_json::from_str(spec).unwrap();
            let v: serde_json::Value = serde_json::from_str(spec).unwrap();
            assert_eq!(v["shape"], a.shape.name());
            let again: ApertureSpec =
                serde_json::from_str(&serde_json::to_string(&a).unwrap()).unwrap();
            assert_eq!(a, again);
        }
    }

    #[test]
    fn json_errors_name_the_field() {
        let err = |json: &str| {
            let de = &mut serde_json::Deserializer::from_str(json);
            let e = serde_path_to_error::deserialize::<_, ApertureSpec>(de).unwrap_err();
            tagged::flatten_error(e)
        };
        let (path, msg) = err(r#"{"shape": "polygon", "blades": "six"}"#);
        assert_eq!(path, "blades", "{msg}");
        let (path, msg) = err(r#"{"shape": "convex", "vertices": [[1, 0], [0, 1], [-1]]}"#);
        assert_eq!(path, "vertices[2]", "{msg}");
        let (path, msg) = err(r#"{"shape": "polygon"}"#);
        assert_eq!(
            (path.as_str(), msg.as_str()),
            ("blades", "missing field `blades`")
        );
        let (path, msg) = err(r#"{"shape": "hexagon"}"#);
        assert_eq!(path, "shape");
        assert!(
            msg.starts_with("unknown shape \"hexagon\", expected one of: circle, polygon"),
            "{msg}"
        );
        let (path, msg) = err(r#"{"shape": "circle", "blades": 6}"#);
        assert_eq!(path, "blades", "{msg}");
        let (path, msg) = err(r#"{"shape": "polygon", "blades": 6, "sides": 6}"#);
        assert_eq!(path, "sides", "{msg}");
        let (path, _) = err(r#"{"shape": "circle", "squeeze": "wide"}"#);
        assert_eq!(path, "squeeze");
        let (path, _) = err(r#"{"blades": 6}"#);
        assert_eq!(path, "shape");
    }

    #[test]
    fn squeeze_divides_x_like_cycles() {
        let a = Aperture::regular_polygon(6, 0.0, 2.0).unwrap();
        // Vertex 0 at (1, 0) becomes (1/2, 0); area halves.
        assert!((a.vertices().unwrap()[0] - DVec2::new(0.5, 0.0)).length() < 1e-15);
        assert!((a.area() - RegularPolygon::analytic_area(6) / 2.0).abs() < 1e-14);
        let b = a.bounds();
        assert!(
            (b.max.x - 0.5).abs() < 1e-15
                && (b.max.y - (std::f64::consts::PI / 3.0).sin()).abs() < 1e-15
        );
        let big = Rect::centered_square(3.0);
        assert!((a.area_in_rect(&big) - a.area()).abs() < 1e-14);
    }

    #[test]
    fn bad_specs_are_typed_errors() {
        let bad = |shape, squeeze| Aperture::new(&ApertureSpec { shape, squeeze });
        assert_eq!(
            bad(ShapeSpec::Circle, 0.0),
            Err(ApertureError::BadSqueeze(0.0))
        );
        assert!(matches!(
            bad(ShapeSpec::Circle, f64::NAN),
            Err(ApertureError::BadSqueeze(_))
        ));
        assert_eq!(
            bad(
                ShapeSpec::Polygon {
                    blades: 2,
                    rotation_deg: 0.0
                },
                1.0
            ),
            Err(ApertureError::BadBladeCount(2))
        );
        assert!(matches!(
            Aperture::circle().sampler(SamplerMethod::Fan),
            Err(ApertureError::MethodNotApplicable { .. })
        ));
        let hex = Aperture::regular_polygon(6, 0.0, 1.0).unwrap();
        assert!(hex.sampler(SamplerMethod::Concentric).is_err());
    }

    #[test]
    fn squeezed_circle_area_in_rect_matches_a_fine_polygon() {
        // A 20 000-gon under the same squeeze: its exact clipped area is the ellipse's to ~1e-7.
        let n = 20_000;
        let fine = Aperture::new(&ApertureSpec {
            shape: ShapeSpec::Convex {
                vertices: (0..n)
                    .map(|k| DVec2::from_angle(std::f64::consts::TAU * f64::from(k) / f64::from(n)))
                    .map(|v| v.to_array())
                    .collect(),
            },
            squeeze: 2.0,
        })
        .unwrap();
        let circle = Aperture::new(&ApertureSpec {
            shape: ShapeSpec::Circle,
            squeeze: 2.0,
        })
        .unwrap();
        let scale = fine.area() / circle.area();
        for r in [
            Rect::new(DVec2::new(-0.15, 0.2), DVec2::new(0.45, 0.7)),
            Rect::new(DVec2::new(-0.6, -0.95), DVec2::new(-0.05, 0.4)),
            Rect::new(DVec2::new(0.3, -0.7), DVec2::new(0.4, 0.7)),
        ] {
            let (e, p) = (circle.area_in_rect(&r), fine.area_in_rect(&r));
            assert!((e * scale - p).abs() < 1e-7, "{r:?}: {e} vs {p}");
        }
    }

    #[test]
    fn outline_coords_are_the_corners_and_extremes() {
        let hex = Aperture::regular_polygon(6, 0.0, 2.0).unwrap();
        let xs = hex.outline_coords(0);
        assert_eq!(xs.len(), 6);
        assert!((xs[0] - 0.5).abs() < 1e-15 && (xs[3] + 0.5).abs() < 1e-15);
        assert_eq!(Aperture::circle().outline_coords(1), vec![-1.0, 1.0]);
        let rounded = Aperture::new(&ApertureSpec {
            shape: ShapeSpec::Rounded {
                blades: 5,
                rotation_deg: 0.0,
                roundness: 0.5,
            },
            squeeze: 1.0,
        })
        .unwrap();
        let ys = rounded.outline_coords(1);
        assert_eq!(ys.len(), 7);
        assert_eq!(ys[5..], rounded.bounds().edges(1));
    }

    #[test]
    fn map_uniform_inverts() {
        let a = Aperture::regular_polygon(7, 10.0, 1.3).unwrap();
        for &u in &[
            DVec2::new(0.1, 0.2),
            DVec2::new(0.93, 0.51),
            DVec2::new(0.5, 0.999),
        ] {
            let p = a.map_uniform(u);
            assert!(a.contains(p));
            assert!((a.invert_uniform(p).unwrap() - u).length() < 1e-9);
        }
    }
}
