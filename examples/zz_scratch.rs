use camsim::oracle::{layered_from_scene, integrate_image};
use camsim::scene::Scene;
use std::path::Path;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let tol: f64 = a.get(2).map(|s| s.parse().unwrap()).unwrap_or(1e-5);
    let scene = Scene::load(Path::new(&a[1])).unwrap();
    let l = layered_from_scene(&scene).unwrap();
    let t = std::time::Instant::now();
    let e = integrate_image(&l, tol);
    let dt = t.elapsed().as_secs_f64();
    println!("{}: {:.3}s {:.0} px/s unconverged {}", a[1], dt, e.mean.len() as f64 / dt, e.unconverged_pixels);
    if let Some(other) = a.get(3) {
        let t2: f64 = other.parse().unwrap();
        let f = integrate_image(&l, t2);
        let mut worst = 0.0f64;
        for i in 0..e.mean.len() { for c in 0..3 {
            let d = (e.mean[i][c] - f.mean[i][c]).abs() / e.mean[i][c].abs().max(1e-3);
            worst = worst.max(d);
        }}
        println!("  vs tol {t2}: worst rel diff {worst:e}");
    }
}
