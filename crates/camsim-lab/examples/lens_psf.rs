//! The exact footprint of a small disk source on the film through the double-Gauss lens, on and
//! off the axis at three defocus depths (`camsim_lab::lens_study::psf`,
//! `papers/real-lens-systems.md` §12), written to `validation/lenses/psf_footprint.json`
//! (judged against the renderer by `camsim validate --group lens`).
//!
//! `RAYON_NUM_THREADS=1 nice -n 19 cargo run -p camsim-lab --example lens_psf` (the dev profile is
//! optimised)

use camsim::optics::lens_system::LensSystem;
use camsim_lab::lens_study::psf::{LENS, study};

/// camsim's atomic writer (a unique temp file, fsync, rename).
fn write_atomic(path: &std::path::Path, text: &str) {
    camsim::io::write_bytes_atomic(path, text.as_bytes()).unwrap();
}

fn main() {
    // The checkout's root, two levels above this crate.
    let root = &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let lens = LensSystem::from_file(&root.join("data/lenses").join(LENS)).unwrap();
    let start = std::time::Instant::now();
    let s = study(&lens, LENS, "cargo run -p camsim-lab --example lens_psf").unwrap();
    for c in &s.cases {
        let total: f64 = c.flux_mm2.iter().sum();
        let bound: f64 = c.bound_mm2.iter().sum();
        let support = c.flux_mm2.iter().filter(|&&f| f > 0.0).count();
        let worst = c
            .flux_mm2
            .iter()
            .zip(&c.bound_mm2)
            .filter(|(f, _)| **f > 0.0)
            .map(|(f, b)| b / f)
            .fold(0.0, f64::max);
        println!(
            "depth {:.0} mm, field {:.0}°: {}×{} cells, {support} lit, Φ = {total:.6e} mm² \
             (bound {bound:.2e}, worst cell bound/Φ {worst:.2e})",
            c.depth_mm, c.field_deg, c.cells[0], c.cells[1]
        );
    }
    println!("{:.1} s", start.elapsed().as_secs_f64());
    write_atomic(
        &root.join("validation/lenses/psf_footprint.json"),
        &(serde_json::to_string_pretty(&s).unwrap() + "\n"),
    );
}
