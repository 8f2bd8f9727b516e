//! For every oracle scene and every distortion of the calibration power study: the samples per
//! pixel at which a z-test that knows the distorted scene's mean image reaches 90 % power at
//! α = 0.01 (`known_shift_detection_spp`), next to which the judge's "detected at" column in
//! `validation/calibration/after.md` can be read. "never" means the distortion leaves every
//! pixel's mean unchanged (e.g. a layer exactly in focus under an aperture change).
//!
//! `cargo run --release --example power_reference`

use camsim::oracle::{integrate_image, layered_from_scene};
use camsim::scene::Scene;
use camsim_lab::validate::calibration::{
    DISTORTIONS, POWER_ALPHA, POWER_TARGET, known_shift_detection_spp, oracle_scene_names,
};
use std::path::Path;

const TOLERANCE: f64 = 1e-5;

fn main() -> Result<(), String> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/scenes");
    println!("| scene | distortion | known-shift test reaches 90 % at |");
    println!("|---|---|---|");
    for name in oracle_scene_names(&dir) {
        let path = dir.join(format!("{name}.json"));
        let scene = Scene::load(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let null = integrate_image(
            &layered_from_scene(&scene).map_err(|e| e.to_string())?,
            TOLERANCE,
        );
        for d in DISTORTIONS {
            let broken = d.apply(&scene)?;
            let alt = integrate_image(
                &layered_from_scene(&broken).map_err(|e| e.to_string())?,
                TOLERANCE,
            );
            let at = known_shift_detection_spp(&null, &alt, POWER_ALPHA, POWER_TARGET)
                .map_or_else(|| "never".to_string(), |n| format!("{:.0} spp", n.ceil()));
            println!("| `{name}` | {} | {at} |", d.label());
        }
    }
    Ok(())
}
