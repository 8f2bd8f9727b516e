//! Camera rays per second through the double-Gauss prescription beside the thin lens, one thread,
//! in one run (numbers: validation/lenses/results.md, "Speed"). Each rate is given per wall second
//! and per second of the process's CPU time (`render::process_cpu_s`; one thread), which a loaded
//! machine disturbs much less.
//!
//! `bash validation/lenses/speed.sh` (with Optiland's speed in the same run)

use camsim::camera::Camera;
use camsim::optics::lens_system::{BoundsResolution, ExitPupilBounds, LensSystem, film_sample};
use camsim::render::process_cpu_s;
use camsim::scene::Scene;
use glam::{DVec2, Vec2};
use std::hint::black_box;
use std::time::Instant;

const RAYS: u32 = 2_000_000;

fn u(i: u32, k: u64) -> f64 {
    camsim::sampling::rng::u64_to_unit_f64(camsim::sampling::rng::mix64(u64::from(i) * 4 + k))
}

/// Wall and CPU seconds of `f`.
fn timed(f: impl FnOnce()) -> (f64, f64) {
    let (t0, c0) = (Instant::now(), process_cpu_s());
    f();
    (t0.elapsed().as_secs_f64(), process_cpu_s() - c0)
}

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let lens = LensSystem::from_file(&root.join("data/lenses/dgauss.50mm.dat")).unwrap();
    let film_z = lens.film_z_mm(f64::INFINITY).unwrap();
    let t0 = Instant::now();
    let bounds = ExitPupilBounds::new(&lens, film_z, 21.7, BoundsResolution::default());
    let setup_s = t0.elapsed().as_secs_f64();
    let e0 = lens.axial_irradiance_sr(film_z);
    let mut passed = 0u32;
    let real_s = timed(|| {
        for i in 0..RAYS {
            let film = DVec2::new(u(i, 0) * 36.0 - 18.0, u(i, 1) * 24.0 - 12.0);
            let (ray, w) = film_sample(&lens, &bounds, e0, film, DVec2::new(u(i, 2), u(i, 3)));
            passed += u32::from(ray.is_some());
            black_box(w);
        }
    });
    let scene = Scene::load(&root.join("data/scenes/example.json")).unwrap();
    let cam = Camera::new(&scene.camera);
    let thin_s = timed(|| {
        for i in 0..RAYS {
            let film = Vec2::new((u(i, 0) * 320.0) as f32, (u(i, 1) * 240.0) as f32);
            black_box(cam.generate_ray(film, Vec2::new(u(i, 2) as f32, u(i, 3) as f32), 0.5));
        }
    });
    println!("exit-pupil bounds set-up: {setup_s:.3} s");
    let n = f64::from(RAYS);
    println!(
        "double-Gauss: {:.3e} camera rays/s wall, {:.3e} per CPU second ({:.1} % pass the lens)",
        n / real_s.0,
        n / real_s.1,
        100.0 * f64::from(passed) / n
    );
    println!(
        "thin lens (f32 hot path): {:.3e} camera rays/s wall, {:.3e} per CPU second",
        n / thin_s.0,
        n / thin_s.1
    );
}
