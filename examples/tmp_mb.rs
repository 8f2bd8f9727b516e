use camsim::oracle::layered_from_scene;
use camsim::scene::Scene;
use camsim::shader::post::*;
use camsim::shader::study::metrics::*;
use camsim::shader::truth::*;
use camsim::shader::taa::*;
use glam::DVec2;
fn main() {
    for name in ["moving_edge", "moving_occluder"] {
        let scene = Scene::load(std::path::Path::new(&format!("data/scenes/shader_{name}.json"))).unwrap();
        let l = layered_from_scene(&scene).unwrap();
        let truth = raster::motion_blurred_rgb(&l, DVec2::ZERO);
        let pin = pinhole_buffers(&l, DVec2::ZERO, 0.01, 1e-4);
        let frame = Frame::from_f64(pin.width, pin.height, &pin.rgb, &pin.depth_m);
        let motion: Vec<[f32;2]> = pin.motion_px.iter().map(|m| [m[0] as f32, m[1] as f32]).collect();
        let dmax = motion.iter().fold(0.0f32, |a, m| a.max(m[0].hypot(m[1])));
        let mask = edge_mask(&pin.layer, pin.width, pin.height, dmax as f64 / 2.0);
        let e = split_error(&frame.rgb, &truth, &mask);
        println!("{name}: max |D| {dmax:.2}; sharp: edge {:.4} int {:.4}", e.edge.rmse, e.interior.rmse);
        for m in MotionMethod::ALL { for taps in [5, 15, 31] {
            let mut st = MotionSettings::new(m); st.taps = taps;
            let out = motion_blur(&frame, &motion, &st);
            let e = split_error(&out, &truth, &mask);
            println!("  {:8} S={taps:2} all {:.4} edge {:.4}/{:.3} int {:.4}/{:.3}", m.name(), e.all.rmse, e.edge.rmse, e.edge.max, e.interior.rmse, e.interior.max);
        }}
        let mut st = MotionSettings::new(MotionMethod::McGuire); st.swap_depth_roles = true;
        let e = split_error(&motion_blur(&frame, &motion, &st), &truth, &mask);
        println!("  mcguire swapped: edge {:.4}", e.edge.rmse);
        let counts = [1usize, 2, 4, 8, 16, 32, 64, 128, 256];
        for (jn, j) in [("random", Jitter::Random{seed:1}), ("golden", Jitter::Golden)] {
            for (hn, h) in [("uniform", History::Uniform), ("exp0.1", History::Exponential{alpha:0.1})] {
                let imgs = temporal_accumulate(&l, j, h, &counts);
                let r: Vec<String> = imgs.iter().map(|im| { let f: Vec<[f32;3]> = im.iter().map(|c| c.map(|v| v as f32)).collect(); format!("{:.4}", split_error(&f, &truth, &mask).all.rmse) }).collect();
                println!("  taa {jn} {hn}: {}", r.join(" "));
            }
        }
    }
}
