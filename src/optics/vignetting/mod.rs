//! Vignetting of the thin-lens camera (`camera.vignetting`): natural (the irradiance fall-off of a
//! finite circular aperture, exact or cos⁴) and optical (a lens barrel's front and rear rims
//! cutting the aperture into a cat's eye). Derivations: `papers/vignetting.md`.
//!
//! Geometry (camera space, metres): the lens plane is `z = 0`, the object side `z > 0`. A ray from
//! lens point `L` aims at its focus point `P` (object side); on the image side it comes from the
//! real film point `F = (−P_xy·v/P_z, −v)` on the sensor at the image distance `v` (the conjugate
//! of `P`). A rim of radius `r` at axial position `z_k` passes the ray when the ray's point at
//! `z = z_k` lies within `r` of the axis: on the segment `L → P` for a front rim (`z_k ≥ 0`), on
//! `L → F` for a rear rim (`z_k < 0`). Seen from the lens plane, the rim is the disk it projects to
//! from `P` (front) or `F` (rear), so the transmitting lens points are the stop intersected with
//! shifted, scaled disks: a convex set ([`Vignetting::effective_aperture`]).

mod disks;
mod natural;

pub use disks::{Disk, RegionMoments, intersection_moments};
pub use natural::{relative_illumination_cos4, relative_illumination_exact};

use glam::{DVec2, DVec3};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// `camera.vignetting` as written: `true`/`false` (cos⁴ natural vignetting or none, as before
/// format 2's vignetting models) or a [`VignettingModelSpec`] object.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum VignettingSpec {
    /// `true`: weight each ray by cos⁴ of its chief ray's angle; `false`: weight 1.
    Cos4(bool),
    /// A natural-vignetting model and lens-barrel rims.
    Model(VignettingModelSpec),
}

impl Default for VignettingSpec {
    fn default() -> Self {
        Self::Cos4(false)
    }
}

/// By hand rather than `untagged`, so that an error inside the object keeps its JSON path.
impl<'de> Deserialize<'de> for VignettingSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Either;
        impl<'de> serde::de::Visitor<'de> for Either {
            type Value = VignettingSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("true, false or {\"natural\": ..., \"rims\": [...]}")
            }
            fn visit_bool<E: serde::de::Error>(self, on: bool) -> Result<Self::Value, E> {
                Ok(VignettingSpec::Cos4(on))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                map: A,
            ) -> Result<Self::Value, A::Error> {
                let d = serde::de::value::MapAccessDeserializer::new(map);
                VignettingModelSpec::deserialize(d).map(VignettingSpec::Model)
            }
        }
        d.deserialize_any(Either)
    }
}

/// The object form of `camera.vignetting`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VignettingModelSpec {
    /// The sensor weighting; default `"none"`.
    #[serde(default)]
    pub natural: NaturalVignetting,
    /// Lens-barrel rims (optical vignetting); default none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub rims: Vec<RimSpec>,
}

/// How a ray's radiance is weighted for the sensor's irradiance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NaturalVignetting {
    /// Weight 1.
    #[default]
    None,
    /// cos⁴ of the chief ray's angle to the axis (the same for every lens point).
    Cos4,
    /// `cos⁴` of each ray's own image-side angle, times `1 + ρ²` (`ρ = R/v`): the exact irradiance
    /// of the circular aperture relative to the axis ([`relative_illumination_exact`]).
    Exact,
}

/// One lens-barrel rim as written.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RimSpec {
    /// Rim (clear) radius, millimetres, > 0.
    pub radius_mm: f64,
    /// Axial position from the lens plane, millimetres: `> 0` in front (object side, below the
    /// focus distance), `< 0` behind (sensor side, above `−v`), `0` at the lens.
    pub axial_mm: f64,
}

/// A validated rim, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Rim {
    /// Clear radius, metres.
    pub(crate) radius_m: f64,
    /// Axial position, metres (`> 0` object side).
    pub(crate) axial_m: f64,
}

/// Why a vignetting model is invalid; `field` is the path inside `camera.vignetting`.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{field}: {message}")]
pub(crate) struct VignettingError {
    /// Path inside `camera.vignetting` (`rims[1].axial_mm`, `natural`).
    pub(crate) field: String,
    /// What is wrong, with the allowed range.
    pub(crate) message: String,
}

fn bad(field: impl Into<String>, message: impl Into<String>) -> VignettingError {
    VignettingError {
        field: field.into(),
        message: message.into(),
    }
}

/// A validated vignetting model for a thin lens with a circular stop.
#[derive(Debug, Clone, PartialEq)]
pub struct Vignetting {
    natural: NaturalVignetting,
    rims: Vec<Rim>,
    stop_radius_m: f64,
    image_distance_m: f64,
}

impl Vignetting {
    /// Validate `spec` for a lens of stop radius `stop_radius_m` (R), focus distance
    /// `focus_distance_m` (S1) and image distance `image_distance_m` (v): every rim radius finite
    /// and > 0, every axial position finite and in `(−v, S1)` (scene validation builds it).
    pub(crate) fn new(
        spec: &VignettingModelSpec,
        stop_radius_m: f64,
        focus_distance_m: f64,
        image_distance_m: f64,
    ) -> Result<Self, VignettingError> {
        let rims = spec
            .rims
            .iter()
            .enumerate()
            .map(|(i, r)| rim(i, r, focus_distance_m, image_distance_m))
            .collect::<Result<_, _>>()?;
        Ok(Self {
            natural: spec.natural,
            rims,
            stop_radius_m,
            image_distance_m,
        })
    }

    /// The sensor weighting.
    #[must_use]
    pub(crate) fn natural(&self) -> NaturalVignetting {
        self.natural
    }

    /// The real film point `F` (camera space) whose rays converge on focus point `p`.
    fn film_point(&self, p: DVec3) -> DVec3 {
        let v = self.image_distance_m;
        DVec3::new(-p.x * v / p.z, -p.y * v / p.z, -v)
    }

    /// Whether the ray from lens point `lens_m` aimed at focus point `p` (camera space) passes
    /// every rim. (The stop itself is the sampler's domain.)
    #[must_use]
    pub(crate) fn transmits(&self, p: DVec3, lens_m: DVec2) -> bool {
        let f = self.film_point(p);
        self.rims.iter().all(|rim| {
            let end = if rim.axial_m >= 0.0 { p } else { f };
            let at = lens_m + (end.truncate() - lens_m) * (rim.axial_m / end.z);
            at.length_squared() <= rim.radius_m * rim.radius_m
        })
    }

    /// The ray's sensor weight under `NaturalVignetting::Exact`: `cos⁴θ·(1 + ρ²)` with `θ` the
    /// angle of `L − F` to the axis and `ρ = R/v` (1 on the axis for a whole aperture's mean).
    #[must_use]
    pub(crate) fn exact_natural_weight(&self, p: DVec3, lens_m: DVec2) -> f64 {
        let f = self.film_point(p);
        let d = DVec3::new(lens_m.x, lens_m.y, 0.0) - f;
        let cos2 = d.z * d.z / d.length_squared();
        let rho = self.stop_radius_m / self.image_distance_m;
        cos2 * cos2 * (1.0 + rho * rho)
    }

    /// The lens points whose rays aimed at focus point `p` pass: the stop (first) and each rim's
    /// projection onto the lens plane from `P` (front) or `F` (rear); their intersection is the
    /// effective aperture (exact moments: [`intersection_moments`]).
    #[must_use]
    pub fn effective_aperture(&self, p: DVec3) -> Vec<Disk> {
        let stop = Disk {
            centre_m: DVec2::ZERO,
            radius_m: self.stop_radius_m,
        };
        let f = self.film_point(p);
        let rims = self.rims.iter().map(|rim| {
            let apex = if rim.axial_m >= 0.0 { p } else { f };
            // Central projection from the apex onto z = 0: scale t = z_a/(z_a − z_k).
            let t = apex.z / (apex.z - rim.axial_m);
            Disk {
                centre_m: apex.truncate() * (1.0 - t),
                radius_m: rim.radius_m * t.abs(),
            }
        });
        std::iter::once(stop).chain(rims).collect()
    }
}

fn rim(i: usize, r: &RimSpec, s1: f64, v: f64) -> Result<Rim, VignettingError> {
    let path = format!("rims[{i}]");
    if !(r.radius_mm.is_finite() && r.radius_mm > 0.0) {
        return Err(bad(
            format!("{path}.radius_mm"),
            format!("must be a finite number > 0, got {}", r.radius_mm),
        ));
    }
    let z = r.axial_mm * 1e-3;
    if !(r.axial_mm.is_finite() && z > -v && z < s1) {
        return Err(bad(
            format!("{path}.axial_mm"),
            format!(
                "must be in (−v, S1) = ({:.6}, {:.6}) mm (between the sensor and the plane in \
                 focus), got {}",
                -v * 1e3,
                s1 * 1e3,
                r.axial_mm
            ),
        ));
    }
    Ok(Rim {
        radius_m: r.radius_mm * 1e-3,
        axial_m: z,
    })
}
