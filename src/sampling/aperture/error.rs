//! Typed errors for aperture construction and sampler selection.

/// Smallest accepted anamorphic squeeze (Cycles' `aperture_ratio`).
pub(crate) const MIN_SQUEEZE: f64 = 0.01;
/// Largest accepted anamorphic squeeze.
pub(crate) const MAX_SQUEEZE: f64 = 100.0;
/// Largest accepted |rotation|, degrees: beyond it the blade angles `rotation + 360°·k/n` lose
/// their spacing to rounding (at 1e308° every vertex is the same point).
pub(crate) const MAX_ROTATION_DEG: f64 = 1e6;
/// Largest accepted blade count (beyond this a polygon is a circle to f64 precision in practice).
pub(crate) const MAX_BLADES: u32 = 1024;

/// What is wrong with an aperture description.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ApertureError {
    /// A regular polygon needs at least 3 blades.
    #[error("blades must be an integer in [3, {MAX_BLADES}], got {0}")]
    BadBladeCount(u32),
    /// The rotation is NaN or infinite.
    #[error("rotation must be a finite angle, got {0}")]
    NonFiniteRotation(f64),
    /// The rotation is finite but larger in magnitude than `MAX_ROTATION_DEG`.
    #[error(
        "rotation must be an angle in [-{MAX_ROTATION_DEG:e}, {MAX_ROTATION_DEG:e}] degrees, got {0:e}"
    )]
    RotationOutOfRange(f64),
    /// The squeeze ratio is outside `[MIN_SQUEEZE, MAX_SQUEEZE]` or not finite.
    #[error("squeeze must be a finite number in [{MIN_SQUEEZE}, {MAX_SQUEEZE}], got {0}")]
    BadSqueeze(f64),
    /// Roundness must be 0 or in `[0.01, 1]`.
    #[error("roundness must be 0 or a number in [0.01, 1], got {0}")]
    BadRoundness(f64),
    /// A convex polygon needs at least 3 vertices.
    #[error("a convex polygon needs at least 3 vertices, got {0}")]
    TooFewVertices(usize),
    /// A vertex coordinate is NaN or infinite.
    #[error("vertex {0} is not finite")]
    NonFiniteVertex(usize),
    /// The vertices enclose (numerically) zero area.
    #[error("the polygon has zero area")]
    ZeroArea,
    /// The polygon turns the wrong way (or not at all) at a vertex.
    #[error("the polygon is not strictly convex at vertex {0}")]
    NotConvex(usize),
    /// Every turn is convex but the boundary winds more than once (a star polygon).
    #[error("the polygon winds around more than once (self-intersecting)")]
    SelfIntersecting,
    /// The requested sampling method does not apply to this shape.
    #[error("sampling method `{method}` does not apply to a {shape} aperture (allowed: {allowed})")]
    MethodNotApplicable {
        /// The method asked for.
        method: &'static str,
        /// The shape kind.
        shape: &'static str,
        /// Methods that do apply.
        allowed: &'static str,
    },
}

impl ApertureError {
    /// The [`ApertureSpec`](super::ApertureSpec) JSON field the error is about, relative to the
    /// aperture object: `squeeze`, `blades`, `rotation_deg`, `roundness`, `vertices` or
    /// `vertices[i]`; `shape` for a method that does not apply to the shape.
    #[must_use]
    pub fn field(&self) -> String {
        match self {
            Self::BadBladeCount(_) => "blades".into(),
            Self::NonFiniteRotation(_) | Self::RotationOutOfRange(_) => "rotation_deg".into(),
            Self::BadSqueeze(_) => "squeeze".into(),
            Self::BadRoundness(_) => "roundness".into(),
            Self::NonFiniteVertex(i) | Self::NotConvex(i) => format!("vertices[{i}]"),
            Self::TooFewVertices(_) | Self::ZeroArea | Self::SelfIntersecting => "vertices".into(),
            Self::MethodNotApplicable { .. } => "shape".into(),
        }
    }
}
