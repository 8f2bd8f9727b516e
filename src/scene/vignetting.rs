//! `camera.vignetting` → the camera's cos⁴ flag and its [`Vignetting`] model.

use super::SceneError;
use crate::optics::vignetting::{NaturalVignetting, VignettingSpec};
use crate::optics::{FocusSurface, ThinLens, Vignetting};
use crate::sampling::aperture::{Aperture, ShapeSpec};

const FIELD: &str = "camera.vignetting";

fn err<T>(path: String, message: impl Into<String>) -> Result<T, SceneError> {
    Err(SceneError::Invalid {
        path,
        message: message.into(),
    })
}

/// `(cos⁴ chief-ray weight on, exact natural vignetting or rims)`. Rims and the exact weighting
/// need a plane of focus and no real lens system; the exact weighting needs a round (unsqueezed
/// circular) stop, whose irradiance its closed form is.
pub(super) fn vignetting(
    spec: &VignettingSpec,
    lens: &ThinLens,
    focus_surface: FocusSurface,
    aperture: &Aperture,
    real_lens: bool,
) -> Result<(bool, Option<Vignetting>), SceneError> {
    let model = match spec {
        VignettingSpec::Cos4(on) => return Ok((*on, None)),
        VignettingSpec::Model(m) => m,
    };
    let cos4 = model.natural == NaturalVignetting::Cos4;
    if model.rims.is_empty() && model.natural != NaturalVignetting::Exact {
        return Ok((cos4, None));
    }
    if real_lens {
        return err(
            FIELD.into(),
            "rims and exact natural vignetting belong to the thin lens (a camera.lens_system \
             has its own element rims and radiometric weight; remove one of them)",
        );
    }
    if focus_surface == FocusSurface::Sphere {
        return err(
            FIELD.into(),
            "rims and exact natural vignetting need camera.focus_surface \"plane\"",
        );
    }
    let round = aperture.spec().shape == ShapeSpec::Circle && aperture.squeeze() == 1.0;
    if model.natural == NaturalVignetting::Exact && !round {
        return err(
            format!("{FIELD}.natural"),
            "\"exact\" is the irradiance of a round stop: it needs camera.aperture shape \
             \"circle\" with squeeze 1 (use \"cos4\" for other apertures)",
        );
    }
    let v = Vignetting::new(
        model,
        lens.aperture_radius_m(),
        lens.focus_distance_m(),
        lens.image_distance_m(),
    )
    .or_else(|e| err(format!("{FIELD}.{}", e.field), e.message))?;
    Ok((cos4, Some(v)))
}
