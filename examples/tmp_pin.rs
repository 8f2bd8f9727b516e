use camsim::oracle::{layered_from_scene, integrate_image};
use camsim::scene::Scene;
use camsim::shader::truth::*;
use glam::DVec2;
fn maxdiff(a: &[[f64;3]], b: &[[f64;3]]) -> f64 { a.iter().zip(b).map(|(x,y)| (0..3).map(|c| (x[c]-y[c]).abs()).fold(0.0,f64::max)).fold(0.0,f64::max) }
fn main() {
    let scene = Scene::load(std::path::Path::new("data/scenes/shader_depth_edge.json")).unwrap();
    let l = layered_from_scene(&scene).unwrap();
    let lens = DVec2::new(0.005, -0.003);
    let t0 = std::time::Instant::now();
    let fast = raster::pinhole_rgb(&l, lens, 0.0);
    let tf = t0.elapsed().as_secs_f64();
    let slow = integrate_image(&pinhole_scene(&l, lens, 0.0), 1e-6).mean;
    println!("static: raster {tf:.3}s, oracle {:.1}s, max diff {:.3e}", t0.elapsed().as_secs_f64()-tf, maxdiff(&fast, &slow));
    for name in ["moving_edge", "moving_occluder"] {
        let scene = Scene::load(std::path::Path::new(&format!("data/scenes/shader_{name}.json"))).unwrap();
        let l = layered_from_scene(&scene).unwrap();
        let t0 = std::time::Instant::now();
        let fast = raster::motion_blurred_rgb(&l, DVec2::ZERO);
        let tf = t0.elapsed().as_secs_f64();
        let slow = integrate_image(&l, 1e-4).mean;
        println!("{name}: raster {tf:.3}s, oracle {:.1}s, max diff {:.3e}", t0.elapsed().as_secs_f64()-tf, maxdiff(&fast, &slow));
    }
}
