//! The exact relative illumination of the four shipped prescriptions against film radius
//! (infinity focus, full aperture), written to `validation/lenses/relative_illumination.json`
//! and `.md` (pinned by `camsim_lab::lens_study::illumination`'s unit test, judged against the
//! renderer by `camsim validate --group lens`).
//!
//! `RAYON_NUM_THREADS=1 nice -n 19 cargo run -p camsim-lab --example lens_illumination` (the dev
//! profile is optimised)

use camsim::optics::lens_system::LensSystem;
use camsim_lab::lens_study::illumination::{Curves, curve};

/// Film half-diagonals, mm: 36 × 24 mm, except the fisheye's 2/3" sensor.
const LENSES: [(&str, f64); 4] = [
    ("dgauss.50mm.dat", 21.63),
    ("wide.22mm.dat", 21.63),
    ("telephoto.250mm.dat", 21.63),
    ("fisheye.10mm.dat", 5.5),
];

/// camsim's atomic writer (a unique temp file, fsync, rename).
fn write_atomic(path: &std::path::Path, text: &str) {
    camsim::io::write_bytes_atomic(path, text.as_bytes()).unwrap();
}

fn main() {
    // The checkout's root, two levels above this crate.
    let root = &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let curves = LENSES
        .iter()
        .map(|&(name, r_max)| {
            let lens = LensSystem::from_file(&root.join("data/lenses").join(name)).unwrap();
            let c = curve(&lens, name, r_max, 10).unwrap();
            for p in &c.points {
                println!(
                    "{name} r = {:.2} mm: RI = {:.6} (bound {:.1e})",
                    p.film_radius_mm, p.relative_illumination, p.quadrature_difference
                );
            }
            c
        })
        .collect();
    let curves = Curves {
        regenerate: "cargo run -p camsim-lab --example lens_illumination".into(),
        curves,
    };
    let out = root.join("validation/lenses/relative_illumination");
    write_atomic(
        &out.with_extension("json"),
        &(serde_json::to_string_pretty(&curves).unwrap() + "\n"),
    );
    write_atomic(&out.with_extension("md"), &curves.markdown());
}
