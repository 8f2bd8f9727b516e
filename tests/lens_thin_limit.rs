//! The thin-lens limit: a thin singlet with its stop at the lens reproduces camsim's thin-lens
//! CoC for an on-axis point: the difference is its spherical aberration, `K/N²`, and the
//! paraxial limit (`N → ∞`) of the difference vanishes (`optics::lens_system::thin_limit`; the
//! same study is `camsim validate`'s `lens/thin-lens-limit`).

use camsim::optics::lens_system::thin_limit::ThinLimit;

#[test]
fn a_thin_singlet_reproduces_the_thin_lens_coc_within_its_spherical_aberration() {
    let study = ThinLimit::measure(ThinLimit::singlet_efl_mm()).unwrap();
    let k = study.k();
    eprintln!(
        "relative differences {:?}, K = e·N²: {k:.3?}",
        study.relative_difference
    );
    // Spherical aberration: the marginal ray's transverse error grows as y³ and the CoC as y, so
    // the relative difference is K/N² + c with c the paraxial residual. Measured K ≈ 16.
    assert!(
        k.iter().all(|&v| (v / k[2] - 1.0).abs() < 0.05),
        "not ∝ 1/N²: {k:?}"
    );
    assert!(study.paraxial_residual().abs() < 1e-3, "{study:?}");
    // Twin: the thin lens given the lensmaker's thin focal length R/(2(n − 1)) = 100 mm instead of
    // the singlet's EFL (its 2 mm thickness ignored) leaves a residual the check catches.
    let thin = ThinLimit::measure(100.0).unwrap();
    eprintln!(
        "thin-formula twin residual {:.2e}",
        thin.paraxial_residual()
    );
    assert!(thin.paraxial_residual().abs() > 1e-3, "{thin:?}");
}
