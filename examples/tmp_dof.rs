use camsim::oracle::layered_from_scene;
use camsim::scene::Scene;
use camsim::shader::post::*;
use camsim::shader::study::metrics::*;
use camsim::shader::truth::*;
use glam::DVec2;
fn main() {
    let name = std::env::args().nth(1).unwrap_or("depth_edge".into());
    let scene = Scene::load(std::path::Path::new(&format!("data/scenes/shader_{name}.json"))).unwrap();
    let l = layered_from_scene(&scene).unwrap();
    let t0 = std::time::Instant::now();
    let pin = pinhole_buffers(&l, DVec2::ZERO, 0.0, 1e-4);
    let t1 = t0.elapsed().as_secs_f64();
    let truth = expected(&l, 1e-4);
    eprintln!("pinhole {t1:.1}s truth {:.1}s", t0.elapsed().as_secs_f64() - t1);
    let frame = Frame::from_f64(pin.width, pin.height, &pin.rgb, &pin.depth_m);
    let c = &scene.camera;
    let coc = coc_px_from_depth(&frame.depth_m, &c.lens, c.framing, c.sensor_width_m, c.width_px);
    let rmax = coc.iter().fold(0.0f32, |m, v| m.max(v.abs())) as f64 / 2.0;
    let mask = edge_mask(&pin.layer, pin.width, pin.height, rmax);
    println!("max coc radius {rmax:.2}; edge px {}", mask.iter().filter(|m| **m).count());
    let sharp: Vec<[f32;3]> = frame.rgb.clone();
    let e = split_error(&sharp, &truth, &mask);
    println!("sharp input: all {:.4} edge {:.4}/{:.3} int {:.4}", e.all.rmse, e.edge.rmse, e.edge.max, e.interior.rmse);
    for k in ["seed16", "disk16", "poisson:64", "polygon:64"] {
        let pts = KernelKind::parse(k).unwrap().points(&c.aperture).unwrap();
        for m in DofMethod::ALL {
            let mut st = DofSettings::new(pts.clone(), m, c.aperture.clone()); st.foreground_scale = std::env::var("F").map(|v| v.parse().unwrap()).unwrap_or(2.0); let out = depth_of_field(&frame, &coc, &st);
            let e = split_error(&out, &truth, &mask);
            println!("{k:12} {:15} all {:.4} edge {:.4}/{:.3} int {:.4}/{:.3}", m.name(), e.all.rmse, e.edge.rmse, e.edge.max, e.interior.rmse, e.interior.max);
        }
    }
}
