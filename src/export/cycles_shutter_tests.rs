use super::*;
use crate::sampling::shutter::{ShutterCurve, Tabulated, Trapezoid, Triangle};

fn triangle(peak: f64) -> ShutterCurve {
    ShutterCurve::Triangle(Triangle::new(peak).unwrap())
}

/// The uncompensated export: the curve as drawn over the open interval (τ = unit time).
fn drawn(curve: &ShutterCurve) -> RealisedLaw {
    let pts = crate::export::cycles::curve_points(curve);
    realised_law(&pts, 0.0, 1.0, curve.unit())
}

#[test]
fn the_replica_reproduces_the_measured_uncompensated_triangle() {
    // papers/cycles-conventions.md, difference 5 (probe shutter_table_model: the replica matched
    // the swept time CDF to 3.5e-4): support [0.0298, 0.9576], variance −3.9 %, CDF off 6.3e-3.
    let law = drawn(&triangle(0.3));
    eprintln!("uncompensated triangle 0.3: {law:?}");
    assert!((law.support[0] - 0.0298).abs() < 5e-4, "{law:?}");
    assert!((law.support[1] - 0.9576).abs() < 5e-4, "{law:?}");
    assert!(
        (law.variance_relative_error + 0.039).abs() < 2e-3,
        "{law:?}"
    );
    assert!((law.max_cdf_error - 6.2e-3).abs() < 5e-4, "{law:?}");
    // The box: uniform over [1/512, 255/256 − 1/512] of the shutter, 1/512 early on average.
    let b = drawn(&ShutterCurve::Box);
    eprintln!("uncompensated box: {b:?}");
    assert!((b.mean_error + 1.0 / 512.0).abs() < 1e-4, "{b:?}");
}

/// Where the density vanishes at an end, the kernel's first lookup piece (mass 1/255) is uniform
/// instead of rising linearly: its chord is `1/(4·255)` above the CDF, a little more with f32.
const LOOKUP_CHORD: f64 = 1.0 / (4.0 * 255.0) + 1e-5;

#[test]
fn the_compensated_table_realises_camsims_law() {
    let cases = [
        (ShutterCurve::Box, 1e-5),
        (triangle(0.3), LOOKUP_CHORD),
        (triangle(0.5), LOOKUP_CHORD),
        (triangle(0.0), LOOKUP_CHORD),
        (triangle(1.0), LOOKUP_CHORD),
        (
            ShutterCurve::Trapezoid(Trapezoid::new(0.2, 0.2).unwrap()),
            LOOKUP_CHORD,
        ),
        (
            ShutterCurve::Tabulated(Tabulated::new(vec![0.0, 1.0, 0.2, 0.6, 0.0]).unwrap()),
            LOOKUP_CHORD,
        ),
    ];
    for (curve, cdf_bound) in cases {
        let t = compensated(curve.unit());
        let law = t.law;
        eprintln!("{}: {law:?}", curve.name());
        assert!(law.max_cdf_error < cdf_bound, "{curve:?}: {law:?}");
        assert!(
            law.variance_relative_error.abs() < 1e-4,
            "{curve:?}: {law:?}"
        );
        assert!(law.mean_error.abs() < 1e-4, "{curve:?}: {law:?}");
        assert!(
            law.support[0] > -1e-5 && law.support[1] < 1.0 + 1e-5,
            "{law:?}"
        );
        assert_eq!(t.curve_points.len(), TABLE);
        let top = t.curve_points.iter().map(|p| p[1]).fold(0.0, f64::max);
        assert_eq!(top, 1.0);
        assert!(t.curve_points.iter().all(|p| p[1] >= 0.0));
        // The widening: camsim's interval is cells 4…250 of 255 (unit time 0 at τ = 4/256).
        assert!((t.unit_time_at_tau0 + 4.0 / 247.0).abs() < 1e-15);
        assert!((t.unit_time_per_tau - 256.0 / 247.0).abs() < 1e-15);
    }
}

#[test]
fn the_compensation_is_far_below_the_uncompensated_error() {
    // The replicate judge rejects the uncompensated triangle (variance −3.9 %) at t = 17.2; the
    // compensated one is 1000× closer in variance and 6× in the CDF.
    let (before, after) = (drawn(&triangle(0.3)), compensated(triangle(0.3).unit()).law);
    assert!(after.variance_relative_error.abs() * 1000.0 < before.variance_relative_error.abs());
    assert!(after.max_cdf_error * 6.0 < before.max_cdf_error);
}

#[test]
fn a_curve_finer_than_the_table_is_beyond_the_bound() {
    // All the mass within 2/1000 of the shutter: narrower than one of the table's 247 cells.
    let mut values = vec![0.0; 1001];
    values[500] = 1.0;
    let spike = ShutterCurve::Tabulated(Tabulated::new(values).unwrap());
    let law = compensated(spike.unit()).law;
    assert!(law.max_cdf_error > MAX_CDF_ERROR, "{law:?}");
}
