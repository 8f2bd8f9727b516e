//! The camera changes a diagnosis tries: each is one way a renderer's effective camera can differ
//! from the scene's (`papers/diagnosis.md` §1), applied to the validated camera so that the oracle
//! of the changed scene is integrated exactly as the scene's own.

use crate::camera::CameraDesc;
use crate::optics::{FocusSurface, Framing, ThinLens};
use crate::sampling::aperture::{Aperture, ShapeSpec};
use crate::sampling::shutter::{RollingShutter, Shutter, ShutterCurve, Trapezoid, Triangle};

/// One change of the camera, with its value.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Change {
    /// Aperture diameter multiplied by this factor (> 0); 2 reads "diameter used as the radius".
    ApertureScale(f64),
    /// Focus distance set to this many metres (> the focal length).
    FocusDistanceM(f64),
    /// Blade rotation (vertex 0 from `+x`) set to this many degrees.
    BladeRotationDeg(f64),
    /// Squeeze (lens-plane `x` divided by it) set to this value, in [0.01, 100].
    Squeeze(f64),
    /// Shutter interval shifted by this many seconds.
    ShutterOffsetS(f64),
    /// The other focus surface (sphere for plane and vice versa).
    OtherFocusSurface,
    /// The scene's squeeze applied along `y` instead of `x`: lens-plane `(x, y/σ)` instead of
    /// `(x/σ, y)`, which is squeeze `1/σ` on a lens `1/σ` as wide.
    SqueezeOnY,
    /// This shutter curve over the scene's interval.
    ShutterCurve(ShutterCurve),
    /// The other framing (sensor at `f` instead of `v`, or the reverse).
    OtherFraming,
}

/// The shutter curves a diagnosis tries in place of the scene's: box, symmetric triangle and the
/// quarter-ramp trapezoid.
#[must_use]
pub(crate) fn trial_curves() -> Vec<ShutterCurve> {
    let triangle = Triangle::new(0.5).expect("0.5 is a valid peak");
    let trapezoid = Trapezoid::new(0.25, 0.25).expect("quarter ramps are valid");
    vec![
        ShutterCurve::Box,
        ShutterCurve::Triangle(triangle),
        ShutterCurve::Trapezoid(trapezoid),
    ]
}

/// The blade count and rotation (degrees) of an iris, `None` for a circle or a convex outline.
#[must_use]
pub(crate) fn blades(aperture: &Aperture) -> Option<(u32, f64)> {
    match aperture.spec().shape {
        ShapeSpec::Polygon {
            blades,
            rotation_deg,
        }
        | ShapeSpec::Rounded {
            blades,
            rotation_deg,
            ..
        } => Some((blades, rotation_deg)),
        _ => None,
    }
}

/// `desc` with `change` applied, or why it cannot be (a value out of the camera's domain).
pub(crate) fn changed_camera(desc: &CameraDesc, change: &Change) -> Result<CameraDesc, String> {
    let mut d = desc.clone();
    let lens = desc.lens;
    let text = |e: &dyn std::fmt::Display| e.to_string();
    match change {
        Change::ApertureScale(s) => d.lens = scaled_lens(&lens, *s)?,
        Change::FocusDistanceM(m) => d.lens = lens.with_focus_distance(*m).map_err(|e| text(&e))?,
        Change::BladeRotationDeg(r) => d.aperture = rotated(&desc.aperture, *r)?,
        Change::Squeeze(s) => d.aperture = squeezed(&desc.aperture, *s)?,
        Change::ShutterOffsetS(t) => {
            d.shutter = desc
                .shutter
                .as_ref()
                .map(|s| s.shifted(*t))
                .transpose()
                .map_err(|e| text(&e))?;
            d.rolling = rebased(desc, d.shutter.as_ref())?;
        }
        Change::OtherFocusSurface => {
            d.focus_surface = match desc.focus_surface {
                FocusSurface::Plane => FocusSurface::Sphere,
                FocusSurface::Sphere => FocusSurface::Plane,
            }
        }
        Change::SqueezeOnY => {
            let s = desc.aperture.squeeze();
            d.aperture = squeezed(&desc.aperture, 1.0 / s)?;
            d.lens = scaled_lens(&lens, 1.0 / s)?;
        }
        Change::ShutterCurve(c) => {
            d.shutter = desc
                .shutter
                .as_ref()
                .map(|s| Shutter::new(s.open_s(), s.close_s(), c.clone()))
                .transpose()
                .map_err(|e| text(&e))?;
            d.rolling = rebased(desc, d.shutter.as_ref())?;
        }
        Change::OtherFraming => {
            d.framing = match desc.framing {
                Framing::Physical => Framing::FocalLength,
                Framing::FocalLength => Framing::Physical,
            }
        }
    }
    Ok(d)
}

fn scaled_lens(lens: &ThinLens, s: f64) -> Result<ThinLens, String> {
    ThinLens::new(
        lens.focal_length_m(),
        lens.aperture_diameter_m() * s,
        lens.focus_distance_m(),
    )
    .map_err(|e| e.to_string())
}

fn rotated(aperture: &Aperture, rotation: f64) -> Result<Aperture, String> {
    let mut spec = aperture.spec().clone();
    match &mut spec.shape {
        ShapeSpec::Polygon { rotation_deg, .. } | ShapeSpec::Rounded { rotation_deg, .. } => {
            *rotation_deg = rotation;
        }
        _ => return Err("the aperture has no blades to rotate".into()),
    }
    Aperture::new(&spec).map_err(|e| e.to_string())
}

fn squeezed(aperture: &Aperture, squeeze: f64) -> Result<Aperture, String> {
    let mut spec = aperture.spec().clone();
    spec.squeeze = squeeze;
    Aperture::new(&spec).map_err(|e| e.to_string())
}

/// The rolling shutter of `desc` over the new base shutter.
fn rebased(desc: &CameraDesc, base: Option<&Shutter>) -> Result<Option<RollingShutter>, String> {
    match (&desc.rolling, base) {
        (Some(r), Some(b)) => RollingShutter::new(b.clone(), r.readout_s(), r.rows())
            .map(|n| Some(n.with_direction(r.direction())))
            .map_err(|e| e.to_string()),
        _ => Ok(None),
    }
}
