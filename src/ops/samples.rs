//! Aperture and shutter requests: `camsim sample aperture|shutter`, `check-samples`, and Python's
//! `sample_aperture`, `check_samples`, `acceptance_rate`, `sample_shutter`,
//! `check_shutter_samples`.

use super::{MAX_APERTURE_SAMPLES, MAX_SHUTTER_SAMPLES, ParamError, check_count};
use crate::sampling::aperture::ApertureShape;
use crate::sampling::aperture::{
    Aperture, ApertureError, ApertureSampler, ApertureSpec, MAX_BLADES, MAX_ROTATION_DEG,
    MAX_SQUEEZE, MIN_ROUNDNESS, MIN_SQUEEZE, SamplerMethod, ShapeSpec,
};
use crate::sampling::seeded::aperture_sample;
use crate::sampling::shutter::{
    RollingShutter, Shutter, ShutterCurve, Tabulated, Trapezoid, Triangle,
};
use glam::DVec2;
use std::str::FromStr;

/// Blade count of `shape: polygon` when `blades` is not given.
pub const DEFAULT_BLADES: u32 = 6;

/// The aperture outlines a request names (`shape`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ApertureOutline {
    /// The unit disk.
    Circle,
    /// A regular polygon (`blades`, `rotation_deg`, `roundness`).
    Polygon,
    /// A convex polygon (`vertices`).
    Convex,
}

impl ApertureOutline {
    /// Every outline, in the order the docs list them.
    pub const ALL: [Self; 3] = [Self::Circle, Self::Polygon, Self::Convex];

    /// The name a request spells: `circle`, `polygon`, `convex`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Circle => "circle",
            Self::Polygon => "polygon",
            Self::Convex => "convex",
        }
    }
}

/// The outline named `name`.
impl FromStr for ApertureOutline {
    type Err = ParamError;

    fn from_str(name: &str) -> Result<Self, ParamError> {
        Self::ALL
            .into_iter()
            .find(|o| o.name() == name)
            .ok_or_else(|| {
                ParamError::new(
                    "shape",
                    "\"circle\", \"polygon\" or \"convex\"",
                    format!("{name:?}"),
                )
            })
    }
}

/// The sampling method named `name` (`polar`, `polar-linear`, ...; `_` for `-` accepted).
impl FromStr for SamplerMethod {
    type Err = ParamError;

    fn from_str(name: &str) -> Result<Self, ParamError> {
        SamplerMethod::ALL
            .into_iter()
            .find(|m| m.name() == name || m.name().replace('-', "_") == name)
            .ok_or_else(|| {
                let names: Vec<&str> = SamplerMethod::ALL.iter().map(|m| m.name()).collect();
                ParamError::new(
                    "method",
                    format!("one of {}", names.join(", ")),
                    format!("{name:?}"),
                )
            })
    }
}

/// An aperture of unit circumradius, as the flags and keywords describe it.
#[derive(Debug, Clone, PartialEq)]
pub struct ApertureParams {
    /// The outline.
    pub shape: ApertureOutline,
    /// Blades of a polygon, an integer in [3, 1024]; default 6. Polygon only.
    pub blades: Option<u32>,
    /// Rotation of polygon vertex 0 from +x, degrees counter-clockwise, finite; default 0.
    /// Polygon only. (Cycles' `bladesrotation` β is β + 180/n.)
    pub rotation_deg: Option<f64>,
    /// Rounded blades: 0 (sharp) or in [0.01, 1] (1 = circle); default sharp. Polygon only.
    pub roundness: Option<f64>,
    /// Anamorphic squeeze (Cycles' `aperture_ratio`: x is divided by it), in [0.01, 100];
    /// default 1.
    pub squeeze: f64,
    /// Vertices of a convex outline, ≥ 3, strictly convex (scaled so the farthest is at distance
    /// 1). Convex only, and required there.
    pub vertices: Option<Vec<[f64; 2]>>,
}

impl ApertureParams {
    /// Circle, polygon or convex with every optional field unset and squeeze 1.
    #[must_use]
    pub fn new(shape: ApertureOutline) -> Self {
        Self {
            shape,
            blades: None,
            rotation_deg: None,
            roundness: None,
            squeeze: 1.0,
            vertices: None,
        }
    }

    /// Validate into an aperture.
    pub fn aperture(&self) -> Result<Aperture, ParamError> {
        let shape = self.shape_spec()?;
        Aperture::new(&ApertureSpec {
            shape,
            squeeze: self.squeeze,
        })
        .map_err(|e| self.aperture_error(e))
    }

    fn shape_spec(&self) -> Result<ShapeSpec, ParamError> {
        let polygon_only = [
            ("blades", self.blades.map(|b| b.to_string())),
            ("rotation_deg", self.rotation_deg.map(|r| r.to_string())),
            ("roundness", self.roundness.map(|r| r.to_string())),
        ];
        let convex_only = [("vertices", self.vertices.as_ref().map(|v| format!("{v:?}")))];
        let unused = |(field, got): &(&'static str, Option<String>)| match got {
            Some(got) => Err(ParamError::new(
                field,
                format!(
                    "unset with shape {} ({field} does not apply to it)",
                    self.shape.name()
                ),
                got,
            )),
            None => Ok(()),
        };
        match self.shape {
            ApertureOutline::Circle => {
                polygon_only
                    .iter()
                    .chain(&convex_only)
                    .try_for_each(unused)?;
                Ok(ShapeSpec::Circle)
            }
            ApertureOutline::Polygon => {
                convex_only.iter().try_for_each(unused)?;
                let blades = self.blades.unwrap_or(DEFAULT_BLADES);
                let rotation_deg = self.rotation_deg.unwrap_or(0.0);
                Ok(match self.roundness {
                    None => ShapeSpec::Polygon {
                        blades,
                        rotation_deg,
                    },
                    Some(roundness) => ShapeSpec::Rounded {
                        blades,
                        rotation_deg,
                        roundness,
                    },
                })
            }
            ApertureOutline::Convex => {
                polygon_only.iter().try_for_each(unused)?;
                let vertices = self.vertices.clone().ok_or_else(|| {
                    ParamError::new(
                        "vertices",
                        "given with shape convex: [(x1, y1), (x2, y2), ...]",
                        "none",
                    )
                })?;
                Ok(ShapeSpec::Convex { vertices })
            }
        }
    }

    fn aperture_error(&self, e: ApertureError) -> ParamError {
        match e {
            ApertureError::BadBladeCount(n) => {
                ParamError::new("blades", format!("an integer in [3, {MAX_BLADES}]"), n)
            }
            ApertureError::NonFiniteRotation(r) => {
                ParamError::new("rotation_deg", "a finite angle in degrees", r)
            }
            ApertureError::RotationOutOfRange(r) => ParamError::new(
                "rotation_deg",
                format!("an angle in [-{MAX_ROTATION_DEG:e}, {MAX_ROTATION_DEG:e}] degrees"),
                format!("{r:e}"),
            ),
            ApertureError::BadSqueeze(s) => ParamError::new(
                "squeeze",
                format!("a finite number in [{MIN_SQUEEZE}, {MAX_SQUEEZE}]"),
                s,
            ),
            ApertureError::BadRoundness(r) => ParamError::new(
                "roundness",
                format!("0 or a number in [{MIN_ROUNDNESS}, 1]"),
                r,
            ),
            e => ParamError::new(
                "vertices",
                "≥ 3 finite vertices of a strictly convex polygon",
                format!("{:?} ({e})", self.vertices.as_deref().unwrap_or_default()),
            ),
        }
    }
}

/// Seeded points on an aperture (`camsim sample aperture`, Python `sample_aperture`).
#[derive(Debug, Clone, PartialEq)]
pub struct ApertureSamples {
    /// The aperture.
    pub aperture: ApertureParams,
    /// Sampling method; default: the outline's exact sampler (`Aperture::default_method`).
    pub method: Option<SamplerMethod>,
    /// Number of points, an integer in [1, 10⁹].
    pub n: u64,
    /// Seed (any u64): point i draws from its own stream keyed by (seed, i).
    pub seed: u64,
}

impl ApertureSamples {
    /// Validate into a draw.
    pub fn draw(&self) -> Result<ApertureDraw, ParamError> {
        let aperture = self.aperture.aperture()?;
        let n = check_count("n", self.n, 1, MAX_APERTURE_SAMPLES)?;
        let method = self.method.unwrap_or_else(|| aperture.default_method());
        let sampler = aperture.sampler(method).map_err(|e| match e {
            ApertureError::MethodNotApplicable {
                method,
                shape,
                allowed,
            } => ParamError::new(
                "method",
                format!("one of {allowed} (`{method}` does not apply to a {shape} aperture)"),
                method,
            ),
            e => ParamError::new("method", "a method for this aperture", e),
        })?;
        Ok(ApertureDraw {
            aperture,
            method,
            sampler,
            n,
            seed: self.seed,
        })
    }
}

/// A validated [`ApertureSamples`].
pub struct ApertureDraw {
    /// The aperture.
    pub aperture: Aperture,
    /// The method (the default resolved).
    pub method: SamplerMethod,
    sampler: Box<dyn ApertureSampler>,
    n: u64,
    seed: u64,
}

impl ApertureDraw {
    /// The points in order, each with the uniform pairs it consumed (rejection's cost).
    pub fn points(&self) -> impl Iterator<Item = (DVec2, u64)> + '_ {
        (0..self.n).map(|i| aperture_sample(self.sampler.as_ref(), self.seed, i))
    }

    /// Rejection sampling's acceptance rate on this aperture: its unsqueezed area over π.
    #[must_use]
    pub fn acceptance_rate(&self) -> f64 {
        acceptance_rate(&self.aperture)
    }
}

/// Rejection sampling's acceptance rate on an aperture (rejection happens before the squeeze).
#[must_use]
pub fn acceptance_rate(aperture: &Aperture) -> f64 {
    aperture.area() * aperture.squeeze() / std::f64::consts::PI
}

/// The shutter curves a request names (`curve`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ShutterCurveName {
    /// Constant density over [open, close] (the default).
    #[default]
    Box,
    /// Linear rise to `peak`, linear fall.
    Triangle,
    /// Linear rise over `rise`, plateau, linear fall over `fall`.
    Trapezoid,
    /// Piecewise-linear through `values` at evenly spaced knots.
    Tabulated,
}

impl ShutterCurveName {
    /// Every curve.
    pub const ALL: [Self; 4] = [Self::Box, Self::Triangle, Self::Trapezoid, Self::Tabulated];

    /// The name a request spells.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Box => "box",
            Self::Triangle => "triangle",
            Self::Trapezoid => "trapezoid",
            Self::Tabulated => "tabulated",
        }
    }
}

/// The curve named `name`.
impl FromStr for ShutterCurveName {
    type Err = ParamError;

    fn from_str(name: &str) -> Result<Self, ParamError> {
        Self::ALL
            .into_iter()
            .find(|c| c.name() == name)
            .ok_or_else(|| {
                ParamError::new(
                    "curve",
                    "\"box\", \"triangle\", \"trapezoid\" or \"tabulated\"",
                    format!("{name:?}"),
                )
            })
    }
}

/// A shutter, or one row of a rolling shutter, as the flags and keywords describe it.
#[derive(Debug, Clone, PartialEq)]
pub struct ShutterParams {
    /// Curve; default box.
    pub curve: ShutterCurveName,
    /// Opening time, seconds, finite.
    pub open_s: f64,
    /// Closing time, seconds, finite, > `open_s`.
    pub close_s: f64,
    /// Triangle peak, fraction of the open interval in [0, 1]; default 0.5.
    pub peak: f64,
    /// Trapezoid opening ramp, fraction in [0, 1]; default 0.
    pub rise: f64,
    /// Trapezoid closing ramp, fraction in [0, 1], `rise + fall ≤ 1`; default 0.
    pub fall: f64,
    /// Tabulated curve values on evenly spaced knots: ≥ 2 finite values ≥ 0, not all 0.
    pub values: Vec<f64>,
    /// Rolling shutter: readout time, seconds ≥ 0 (with `rows` and `row`).
    pub readout_s: Option<f64>,
    /// Rolling shutter: number of rows ≥ 1; row 0 is the top row.
    pub rows: Option<u32>,
    /// Rolling shutter: the row, in [0, rows).
    pub row: Option<u32>,
}

impl ShutterParams {
    /// A box shutter over `[open_s, close_s]` with every other field at its default.
    #[must_use]
    pub fn new(open_s: f64, close_s: f64) -> Self {
        Self {
            curve: ShutterCurveName::Box,
            open_s,
            close_s,
            peak: 0.5,
            rise: 0.0,
            fall: 0.0,
            values: Vec::new(),
            readout_s: None,
            rows: None,
            row: None,
        }
    }

    /// Validate into a shutter (the row's shutter for a rolling shutter).
    pub fn shutter(&self) -> Result<Shutter, ParamError> {
        let curve = match self.curve {
            ShutterCurveName::Box => ShutterCurve::Box,
            ShutterCurveName::Triangle => ShutterCurve::Triangle(
                Triangle::new(self.peak)
                    .map_err(|e| ParamError::new("peak", "a fraction in [0, 1]", e))?,
            ),
            ShutterCurveName::Trapezoid => {
                ShutterCurve::Trapezoid(Trapezoid::new(self.rise, self.fall).map_err(|e| {
                    ParamError::new("rise/fall", "fractions in [0, 1] with rise + fall ≤ 1", e)
                })?)
            }
            ShutterCurveName::Tabulated => {
                ShutterCurve::Tabulated(Tabulated::new(self.values.clone()).map_err(|e| {
                    ParamError::new("values", "≥ 2 finite values ≥ 0, not all 0", e)
                })?)
            }
        };
        let base = Shutter::new(self.open_s, self.close_s, curve).map_err(|e| {
            ParamError::new("open_s/close_s", "finite seconds with open_s < close_s", e)
        })?;
        match (self.readout_s, self.rows, self.row) {
            (Some(readout_s), Some(rows), Some(row)) => {
                let rs = RollingShutter::new(base, readout_s, rows).map_err(|e| {
                    ParamError::new("readout_s/rows", "readout_s ≥ 0 seconds and rows ≥ 1", e)
                })?;
                rs.row_shutter(row)
                    .map_err(|e| ParamError::new("row", format!("in [0, {rows})"), e))
            }
            (None, None, None) => Ok(base),
            (readout_s, rows, row) => Err(ParamError::new(
                "readout_s/rows/row",
                "all three or none (they go together: a rolling-shutter row)",
                format!("readout_s={readout_s:?}, rows={rows:?}, row={row:?}"),
            )),
        }
    }
}

/// Seeded times on a shutter (`camsim sample shutter`, Python `sample_shutter`).
#[derive(Debug, Clone, PartialEq)]
pub struct ShutterSamples {
    /// The shutter.
    pub shutter: ShutterParams,
    /// Number of times, an integer in [1, 10⁸].
    pub n: u64,
    /// Seed (any u64; default 0): time i is `Shutter::stream_sample_s(seed, i)`.
    pub seed: u64,
}

impl ShutterSamples {
    /// Validate and draw the times, seconds, in order.
    pub fn times_s(&self) -> Result<impl Iterator<Item = f64> + use<>, ParamError> {
        let shutter = self.shutter.shutter()?;
        let n = check_count("n", self.n, 1, MAX_SHUTTER_SAMPLES)?;
        let seed = self.seed;
        Ok((0..n).map(move |i| shutter.stream_sample_s(seed, i)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn polygon() -> ApertureParams {
        ApertureParams::new(ApertureOutline::Polygon)
    }

    #[test]
    fn every_bad_aperture_field_is_named() {
        let cases = [
            (
                ApertureParams {
                    blades: Some(2),
                    ..polygon()
                },
                "blades",
            ),
            (
                ApertureParams {
                    rotation_deg: Some(f64::NAN),
                    ..polygon()
                },
                "rotation_deg",
            ),
            (
                // Found by the CLI fuzzer: every blade angle rounds to one point.
                ApertureParams {
                    rotation_deg: Some(1e308),
                    ..polygon()
                },
                "rotation_deg",
            ),
            (
                ApertureParams {
                    roundness: Some(2.0),
                    ..polygon()
                },
                "roundness",
            ),
            (
                ApertureParams {
                    squeeze: 0.0,
                    ..polygon()
                },
                "squeeze",
            ),
            (
                ApertureParams {
                    vertices: Some(vec![[1.0, 0.0]; 3]),
                    ..polygon()
                },
                "vertices",
            ),
            (
                ApertureParams {
                    blades: Some(6),
                    ..ApertureParams::new(ApertureOutline::Circle)
                },
                "blades",
            ),
            (ApertureParams::new(ApertureOutline::Convex), "vertices"),
            (
                ApertureParams {
                    vertices: Some(vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]),
                    ..ApertureParams::new(ApertureOutline::Convex)
                },
                "vertices",
            ),
        ];
        for (p, field) in cases {
            assert_eq!(p.aperture().unwrap_err().field, field, "{p:?}");
        }
        assert!(polygon().aperture().is_ok());
        let e = ApertureParams {
            blades: Some(6),
            ..ApertureParams::new(ApertureOutline::Circle)
        };
        assert!(
            e.aperture()
                .unwrap_err()
                .to_string()
                .contains("blades does not apply")
        );
    }

    #[test]
    fn the_default_method_is_the_outline_exact_sampler_and_a_wrong_one_is_named() {
        let mut r = ApertureSamples {
            aperture: polygon(),
            method: None,
            n: 3,
            seed: 1,
        };
        assert_eq!(r.draw().unwrap().method, SamplerMethod::Fan);
        r.method = Some(SamplerMethod::Polar);
        let e = r.draw().err().unwrap();
        assert_eq!(e.field, "method");
        assert!(e.to_string().contains("does not apply to a"), "{e}");
        r.n = 0;
        // The count is checked before the method.
        assert_eq!(r.draw().err().unwrap().field, "n");
        assert_eq!(
            "polar_linear".parse::<SamplerMethod>(),
            Ok(SamplerMethod::PolarLinear)
        );
        assert_eq!("fast".parse::<SamplerMethod>().unwrap_err().field, "method");
        assert_eq!(
            "square".parse::<ApertureOutline>().unwrap_err().field,
            "shape"
        );
    }

    #[test]
    fn every_bad_shutter_field_is_named() {
        let base = ShutterParams::new(0.0, 1.0);
        let cases = [
            (
                ShutterParams {
                    close_s: 0.0,
                    ..base.clone()
                },
                "open_s/close_s",
            ),
            (
                ShutterParams {
                    curve: ShutterCurveName::Triangle,
                    peak: 2.0,
                    ..base.clone()
                },
                "peak",
            ),
            (
                ShutterParams {
                    curve: ShutterCurveName::Trapezoid,
                    rise: 0.7,
                    fall: 0.7,
                    ..base.clone()
                },
                "rise/fall",
            ),
            (
                ShutterParams {
                    curve: ShutterCurveName::Tabulated,
                    ..base.clone()
                },
                "values",
            ),
            (
                ShutterParams {
                    rows: Some(4),
                    ..base.clone()
                },
                "readout_s/rows/row",
            ),
            (
                ShutterParams {
                    readout_s: Some(-1.0),
                    rows: Some(4),
                    row: Some(0),
                    ..base.clone()
                },
                "readout_s/rows",
            ),
            (
                ShutterParams {
                    readout_s: Some(0.1),
                    rows: Some(4),
                    row: Some(4),
                    ..base.clone()
                },
                "row",
            ),
        ];
        for (p, field) in cases {
            assert_eq!(p.shutter().unwrap_err().field, field, "{p:?}");
        }
        let r = ShutterSamples {
            shutter: base,
            n: 0,
            seed: 0,
        };
        assert_eq!(r.times_s().err().unwrap().field, "n");
    }
}
