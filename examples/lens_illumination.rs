//! The exact relative illumination of the four shipped prescriptions against film radius
//! (infinity focus, full aperture), written to `validation/lenses/relative_illumination.csv`.
//!
//! `RAYON_NUM_THREADS=1 nice -n 19 cargo run --example lens_illumination`

use camsim::optics::lens_system::LensSystem;
use glam::{DVec2, DVec3};
use std::fmt::Write as _;

/// The centroid of a grid's passing points: a point inside the passing set.
fn passing_centre(lens: &LensSystem, film: DVec3, r: f64) -> Option<DVec2> {
    let (mut sum, mut n) = (DVec2::ZERO, 0.0);
    for j in 0..96 {
        for i in 0..96 {
            let x = DVec2::new(f64::from(i) + 0.5, f64::from(j) + 0.5) / 48.0 * r - DVec2::splat(r);
            if lens.ray_from_film(film, x).is_some() {
                sum += x;
                n += 1.0;
            }
        }
    }
    (n > 0.0).then(|| sum / n)
}

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    // Film half-diagonals: 36 × 24 mm, except the fisheye's 2/3" sensor.
    let lenses = [
        ("dgauss.50mm.dat", 21.63),
        ("wide.22mm.dat", 21.63),
        ("telephoto.250mm.dat", 21.63),
        ("fisheye.10mm.dat", 5.5),
    ];
    let mut csv = String::from("lens,film_radius_mm,relative_illumination,quadrature_difference\n");
    for (name, r_max) in lenses {
        let lens = LensSystem::from_file(&root.join("data/lenses").join(name)).unwrap();
        let film_z = lens.film_z_mm(f64::INFINITY).unwrap();
        let search = lens.rear_search_radius_mm(film_z, r_max);
        for k in 0..=10 {
            let r = r_max * f64::from(k) / 10.0;
            let p = DVec2::new(r, 0.0);
            let (ri, diff) = match passing_centre(&lens, DVec3::new(r, 0.0, film_z), search) {
                None => (0.0, 0.0),
                Some(c) => {
                    let a = lens.relative_illumination(film_z, p, c, 32);
                    let b = lens.relative_illumination(film_z, p, c, 64);
                    (b, (a - b).abs())
                }
            };
            let _ = writeln!(csv, "{name},{r:.4},{ri:.6},{diff:.1e}");
            println!("{name} r = {r:.2} mm: RI = {ri:.6} (32 vs 64 panels: {diff:.1e})");
        }
    }
    let out = root.join("validation/lenses/relative_illumination.csv");
    let tmp = out.with_extension("csv.tmp");
    std::fs::write(&tmp, csv).unwrap();
    std::fs::rename(&tmp, &out).unwrap();
}
