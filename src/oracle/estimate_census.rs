//! Why the oracle's pixels that still carry a quadrature estimate do (`papers/layered-oracle.md`
//! §4): per scene of `data/scenes/`, the estimated pixels of `integrate_image` by the reason its
//! closed forms do not take them. A measurement, run by hand:
//! `cargo test --release -p camsim --lib estimate_census -- --ignored --nocapture`.

#[cfg(test)]
mod tests {
    use crate::optics::FocusSurface;
    use crate::oracle::layered::LayeredScene;
    use crate::oracle::{ErrorKind, Shortcuts, integrate_image_with, layered_from_scene};
    use crate::scene::Scene;
    use glam::DVec2;
    use std::collections::BTreeMap;

    /// The reason pixel `(x, y)` is not in a closed form's class (a pixel that is, but whose
    /// bound exceeded the tolerance or whose event budget ran out, is "budget/bound").
    fn reason(scene: &LayeredScene, x: u32, y: u32) -> &'static str {
        let cam = &scene.camera;
        if cam.focus_surface != FocusSurface::Plane {
            return "sphere focus";
        }
        if cam.aperture.vertices().is_none() && cam.aperture.rounded().is_some() {
            return "rounded blades";
        }
        let reach = scene.reachable_layers(x, y);
        let v: Vec<DVec2> = if cam.time.is_some() {
            reach
                .iter()
                .map(|&l| scene.layers[l].velocity_m_per_s)
                .collect()
        } else {
            vec![DVec2::ZERO; reach.len()]
        };
        let moving = v.iter().filter(|v| **v != DVec2::ZERO).count();
        match (reach.len(), moving) {
            (_, 0) => "static, > 400 events",
            (1, 1) if v[0].x == 0.0 => "one layer moving along y",
            (1, 1) if v[0].y != 0.0 => "one layer moving obliquely",
            (1, 1) => "one layer along x: bound > tol or budget",
            (n, m) if m == n && v.iter().all(|w| *w == v[0]) => "several layers, one velocity",
            (_, 1) => "one moving + static layers",
            _ => "several velocities",
        }
    }

    #[test]
    #[ignore = "a measurement: minutes"]
    fn estimate_census() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/scenes");
        let mut paths: Vec<_> = std::fs::read_dir(&root)
            .unwrap()
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "json"))
            .collect();
        paths.sort();
        let only = std::env::var("CAMSIM_SCENES").ok();
        for path in paths {
            let name = path.file_stem().unwrap().to_string_lossy().into_owned();
            if only
                .as_ref()
                .is_some_and(|o| !o.split(',').any(|n| n == name))
            {
                continue;
            }
            let Ok(scene) = Scene::load(&path) else {
                continue;
            };
            let Ok(layered) = layered_from_scene(&scene) else {
                println!("| {name} | not layered |");
                continue;
            };
            // `CAMSIM_BEFORE=1`: the integration before the swept closed form.
            let shortcuts = if std::env::var_os("CAMSIM_BEFORE").is_some() {
                Shortcuts::FoldedClosedFormOnly
            } else {
                Shortcuts::On
            };
            let t = std::time::Instant::now();
            let e = integrate_image_with(&layered, 1e-5, shortcuts);
            let secs = t.elapsed().as_secs_f64();
            let mut why: BTreeMap<&str, usize> = BTreeMap::new();
            let w = layered.camera.resolution_px[0];
            for (i, k) in e.error_kinds.iter().enumerate() {
                if *k == ErrorKind::Estimate {
                    let (x, y) = (i as u32 % w, i as u32 / w);
                    *why.entry(reason(&layered, x, y)).or_default() += 1;
                }
            }
            let [w, h] = layered.camera.resolution_px;
            println!(
                "| {name} | {w}×{h} | {} | {why:?} | {secs:.2} s |",
                e.estimated_error_pixels
            );
        }
    }
}
