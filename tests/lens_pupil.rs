//! The real lens's sample weight and the stored exact relative-illumination curves.
//!
//! The judges of the renderer against the exact curves and of the exit-pupil bounds against the
//! whole rear element (with their 5 %-shrunk twins) are `camsim validate`'s `lens` group
//! (`crates/camsim-lab/src/validate/lens.rs`, run by its unit test on all four prescriptions).

use camsim::optics::lens_system::illumination::{Curves, PANELS};
use camsim::optics::lens_system::{BoundsResolution, ExitPupilBounds, LensSystem, film_sample};
use camsim::sampling::rng::keyed_rng;
use glam::DVec2;
use rand::RngExt;
use std::path::Path;

fn lens(name: &str) -> LensSystem {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data/lenses")
        .join(name);
    LensSystem::from_file(&p).unwrap()
}

#[test]
fn the_film_centre_weight_averages_to_one() {
    // The weight is normalised by the exact axial integral, so its mean at the centre is 1.
    let lens = lens("dgauss.50mm.dat");
    let film_z = lens.film_z_mm(f64::INFINITY).unwrap();
    let bounds = ExitPupilBounds::new(&lens, film_z, 21.7, BoundsResolution::default());
    let e0 = lens.axial_irradiance_sr(film_z);
    let mut rng = keyed_rng(3, &[]);
    let n = 40_000;
    let (mut s, mut s2) = (0.0, 0.0);
    for _ in 0..n {
        let u = DVec2::new(rng.random(), rng.random());
        let (_, w) = film_sample(&lens, &bounds, e0, DVec2::ZERO, u);
        s += w;
        s2 += w * w;
    }
    let m = s / n as f64;
    let se = ((s2 / n as f64 - m * m) / n as f64).sqrt();
    eprintln!("centre weight mean {m:.5} ± {se:.5}");
    assert!((m - 1.0).abs() < 5.0 * se, "{m} ± {se}");
}

#[test]
fn the_stored_relative_illumination_curves_are_reproduced() {
    // Value stability of validation/lenses/relative_illumination.json (examples/lens_illumination.rs):
    // every second stored value recomputed about its stored centre, with its quadrature bound
    // (all 44 cost 3.5 s); all are checked for monotone fall-off and their bound.
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/lenses/relative_illumination.json");
    let stored: Curves = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    assert_eq!(stored.curves.len(), 4);
    for c in &stored.curves {
        let lens = lens(&c.lens);
        assert!((lens.film_z_mm(f64::INFINITY).unwrap() - c.film_z_mm).abs() < 1e-9);
        assert_eq!((c.points.len(), c.panels), (11, PANELS));
        let mut previous = f64::INFINITY;
        for (k, p) in c.points.iter().enumerate() {
            let (ri, bound) = (p.relative_illumination, p.quadrature_difference);
            assert!(ri <= previous + 1e-12 && bound < 2.5e-5, "{} {p:?}", c.lens);
            previous = ri;
            if k % 2 == 1 {
                continue;
            }
            let centre = DVec2::from(p.passing_centre_mm.unwrap());
            let (ri, bound) =
                lens.relative_illumination_with_bound(c.film_z_mm, p.film_radius_mm, centre);
            assert!(
                (ri - p.relative_illumination).abs() < 1e-9
                    && (bound - p.quadrature_difference).abs() < 1e-9,
                "{} r = {}: {ri} ± {bound} vs stored {p:?}",
                c.lens,
                p.film_radius_mm
            );
        }
    }
}
