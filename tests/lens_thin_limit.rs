//! The thin-lens limit: a thin singlet with its stop at the lens reproduces camsim's thin-lens
//! CoC for an on-axis point: the difference is its spherical aberration, `K/N²`, and the
//! paraxial limit (`N → ∞`) of the difference vanishes.

use camsim::optics::ThinLens;
use camsim::optics::lens_system::{Interface, LensRay, LensSystem, at_plane};
use glam::DVec3;

/// A 2 mm biconvex singlet, n = 1.5, R = ±100 mm (f ≈ 100 mm), stop `stop_mm` wide at its front.
fn singlet(stop_mm: f64) -> LensSystem {
    LensSystem::new(vec![
        Interface {
            radius_mm: 0.0,
            thickness_mm: 0.0,
            eta: 0.0,
            aperture_diameter_mm: stop_mm,
        },
        Interface {
            radius_mm: 100.0,
            thickness_mm: 2.0,
            eta: 1.5,
            aperture_diameter_mm: 30.0,
        },
        Interface {
            radius_mm: -100.0,
            thickness_mm: 0.0,
            eta: 1.0,
            aperture_diameter_mm: 30.0,
        },
    ])
    .unwrap()
}

/// CoC diameter, mm, of the real rays from the on-axis point `depth_m` from `H` through the
/// stop's rim, with the film focused at `focus_m`.
fn real_coc_mm(lens: &LensSystem, focus_m: f64, depth_m: f64) -> f64 {
    let c = lens.cardinal_points();
    let film_z = lens.film_z_mm(focus_m * 1e3).unwrap();
    let object = DVec3::new(0.0, 0.0, c.front_principal_z_mm - depth_m * 1e3);
    // The stop is the first surface: the entrance pupil is the stop itself (no pupil aberration).
    let rim = DVec3::new(0.5 * c.entrance_pupil_diameter_mm * (1.0 - 1e-9), 0.0, 0.0);
    let out = lens
        .trace_to_image(LensRay {
            origin_mm: object,
            direction: (rim - object).normalize(),
        })
        .unwrap();
    2.0 * at_plane(&out, film_z).unwrap().x.abs()
}

#[test]
fn a_thin_singlet_reproduces_the_thin_lens_coc_within_its_spherical_aberration() {
    let (focus_m, depth_m) = (2.0, 4.0);
    let mut errors = Vec::new();
    for n in [8.0, 16.0, 32.0] {
        let open = singlet(10.0);
        let f_mm = open.cardinal_points().efl_mm;
        let lens = singlet(f_mm / n);
        let thin = ThinLens::from_f_number(f_mm * 1e-3, n, focus_m).unwrap();
        let expected = thin.coc_diameter_m(depth_m) * 1e3;
        let got = real_coc_mm(&lens, focus_m, depth_m);
        let rel = (got - expected).abs() / expected;
        eprintln!(
            "f/{n}: real {got:.6} mm, thin lens {expected:.6} mm, relative difference {rel:.2e}"
        );
        errors.push(rel);
    }
    // Spherical aberration: the marginal ray's transverse error grows as y³ and the CoC as y, so
    // the relative difference is K/N² + c with c the paraxial residual (pupils vs principal
    // planes). Measured K ≈ 16 for this singlet; c from Richardson's step must vanish.
    let k: Vec<f64> = errors
        .iter()
        .zip([8.0, 16.0, 32.0])
        .map(|(e, n)| e * n * n)
        .collect();
    eprintln!("K = e·N²: {k:.3?}");
    assert!(
        k.iter().all(|&v| (v / k[2] - 1.0).abs() < 0.05),
        "not ∝ 1/N²: {k:?}"
    );
    let residual = (4.0 * errors[2] - errors[1]) / 3.0;
    assert!(residual.abs() < 1e-3, "paraxial residual {residual}");
}
