//! The full circle-of-confusion report for one lens and depth: what `camsim coc --json` prints and
//! what the Python package's `camsim.coc()` returns (field names are the JSON keys).

use super::{Framing, ThinLens};
use serde::Serialize;

/// The report `camsim coc` prints; field names are the JSON keys.
#[derive(Debug, Serialize)]
pub struct CocReport {
    /// CoC diameter on the sensor, millimetres (≥ 0).
    pub coc_diameter_mm: f64,
    /// CoC diameter in pixels under `framing`.
    pub coc_diameter_px: f64,
    /// Signed CoC, millimetres: `+` behind the focal plane, `−` in front.
    pub signed_coc_mm: f64,
    /// Signed CoC in pixels under `framing`.
    pub signed_coc_px: f64,
    /// `behind focus`, `in front of focus` or `in focus`.
    pub side: &'static str,
    /// The seed's refuted CoC variant, millimetres (papers/thin-lens-coc.md).
    pub seed_variant_coc_mm: f64,
    /// The shader form `apertureSize·|S2−S1|/S2`, millimetres (exact with the size below).
    pub shader_coc_mm: f64,
    /// The shader's `apertureSize = A·f/(S1−f)`, millimetres.
    pub shader_aperture_size_mm: f64,
    /// Image distance `v = f·S1/(S1−f)`, millimetres.
    pub image_distance_mm: f64,
    /// Magnification `v/S1` at the focus distance (dimensionless).
    pub magnification: f64,
    /// Hyperfocal distance for the CoC limit, metres.
    pub hyperfocal_m: f64,
    /// Near depth-of-field limit, metres.
    pub dof_near_m: f64,
    /// Far depth-of-field limit, metres; `None` (JSON null) when it is at infinity.
    pub dof_far_m: Option<f64>,
    /// Horizontal angle of view under `framing`, degrees.
    pub angle_of_view_deg: f64,
    /// The framing the pixel figures use.
    pub framing: Framing,
}

/// Compute the full report for one lens and depth.
pub fn coc_report(
    lens: &ThinLens,
    depth_m: f64,
    sensor_width_m: f64,
    width_px: u32,
    coc_limit_m: f64,
    framing: Framing,
) -> CocReport {
    let signed_m = lens.signed_coc_m(depth_m);
    let signed_px = framing.signed_coc_px(lens, depth_m, sensor_width_m, width_px);
    let size_m = lens.shader_aperture_size_m();
    let far = lens.dof_far_m(coc_limit_m);
    CocReport {
        coc_diameter_mm: signed_m.abs() * 1e3,
        coc_diameter_px: signed_px.abs(),
        signed_coc_mm: signed_m * 1e3,
        signed_coc_px: signed_px,
        side: match signed_m.partial_cmp(&0.0) {
            Some(std::cmp::Ordering::Greater) => "behind focus",
            Some(std::cmp::Ordering::Less) => "in front of focus",
            _ => "in focus",
        },
        seed_variant_coc_mm: lens.seed_variant_coc_m(depth_m) * 1e3,
        shader_coc_mm: ThinLens::shader_coc(size_m, depth_m, lens.focus_distance_m()) * 1e3,
        shader_aperture_size_mm: size_m * 1e3,
        image_distance_mm: lens.image_distance_m() * 1e3,
        magnification: lens.magnification(),
        hyperfocal_m: lens.hyperfocal_m(coc_limit_m),
        dof_near_m: lens.dof_near_m(coc_limit_m),
        dof_far_m: far.is_finite().then_some(far),
        angle_of_view_deg: framing.angle_of_view_rad(lens, sensor_width_m).to_degrees(),
        framing,
    }
}
