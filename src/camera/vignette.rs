//! The thin-lens ray's vignetting factor under `camera.vignetting`'s object form: rims block
//! (weight 0, never a retry) and the exact natural weighting replaces cos⁴
//! (`papers/vignetting.md` §4).

use super::Camera;
use crate::optics::vignetting::NaturalVignetting;
use glam::{DVec2, DVec3};

impl Camera {
    /// Whether the camera's rays need the f64 path for vignetting (rims or exact natural).
    #[must_use]
    pub(crate) fn has_vignetting_model(&self) -> bool {
        self.desc.vignetting_model.is_some()
    }

    /// The weight of the ray from lens point `lens_m` aimed at focus point `p` (camera space),
    /// given its weight `weight` without a vignetting model: 0 when a rim blocks it; under
    /// exact natural vignetting, the ray's own `cos⁴θ·(1 + ρ²)`.
    pub(crate) fn vignetted_weight(&self, weight: f64, p: DVec3, lens_m: DVec2) -> f64 {
        let Some(v) = &self.desc.vignetting_model else {
            return weight;
        };
        if !v.transmits(p, lens_m) {
            return 0.0;
        }
        match v.natural() {
            NaturalVignetting::Exact => v.exact_natural_weight(p, lens_m),
            NaturalVignetting::None | NaturalVignetting::Cos4 => weight,
        }
    }
}
