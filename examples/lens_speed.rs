//! Camera rays per second through the double-Gauss prescription beside the thin lens, one thread,
//! in one run (numbers: validation/lenses/results.md, "Speed").
//!
//! `bash validation/lenses/speed.sh` (with Optiland's speed in the same run)

use camsim::camera::Camera;
use camsim::optics::lens_system::{BoundsResolution, ExitPupilBounds, LensSystem, film_sample};
use camsim::scene::Scene;
use glam::{DVec2, Vec2};
use std::hint::black_box;
use std::time::Instant;

const RAYS: u32 = 2_000_000;

fn u(i: u32, k: u64) -> f64 {
    camsim::sampling::rng::u64_to_unit_f64(camsim::sampling::rng::mix64(u64::from(i) * 4 + k))
}

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let lens = LensSystem::from_file(&root.join("data/lenses/dgauss.50mm.dat")).unwrap();
    let film_z = lens.film_z_mm(f64::INFINITY).unwrap();
    let t0 = Instant::now();
    let bounds = ExitPupilBounds::new(&lens, film_z, 21.7, BoundsResolution::default());
    let setup_s = t0.elapsed().as_secs_f64();
    let e0 = lens.axial_irradiance_sr(film_z);
    let t0 = Instant::now();
    let mut passed = 0u32;
    for i in 0..RAYS {
        let film = DVec2::new(u(i, 0) * 36.0 - 18.0, u(i, 1) * 24.0 - 12.0);
        let (ray, w) = film_sample(&lens, &bounds, e0, film, DVec2::new(u(i, 2), u(i, 3)));
        passed += u32::from(ray.is_some());
        black_box(w);
    }
    let real_s = t0.elapsed().as_secs_f64();
    let scene = Scene::load(&root.join("data/scenes/example.json")).unwrap();
    let cam = Camera::new(&scene.camera);
    let t0 = Instant::now();
    for i in 0..RAYS {
        let film = Vec2::new((u(i, 0) * 320.0) as f32, (u(i, 1) * 240.0) as f32);
        black_box(cam.generate_ray(film, Vec2::new(u(i, 2) as f32, u(i, 3) as f32), 0.5));
    }
    let thin_s = t0.elapsed().as_secs_f64();
    println!("exit-pupil bounds set-up: {setup_s:.3} s");
    println!(
        "double-Gauss: {:.3e} camera rays/s ({:.1} % pass the lens), {:.3e} passing rays/s",
        f64::from(RAYS) / real_s,
        100.0 * f64::from(passed) / f64::from(RAYS),
        f64::from(passed) / real_s
    );
    println!(
        "thin lens (f32 hot path): {:.3e} camera rays/s",
        f64::from(RAYS) / thin_s
    );
}
