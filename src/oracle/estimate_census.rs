//! Why the oracle's pixels that still carry a quadrature estimate do (`papers/layered-oracle.md`
//! §4): per scene of `data/scenes/`, the estimated pixels of `integrate_image` by the reason its
//! closed forms do not take them. A measurement, run by hand:
//! `nice -n 19 cargo test --locked -p camsim --lib estimate_census -- --ignored --nocapture`
//! (`CAMSIM_BEFORE=1`: without the swept closed form; `CAMSIM_BEFORE=swept`: without the oblique
//! one; `CAMSIM_SCENES=a,b`: only those scenes).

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
            // `CAMSIM_BEFORE=swept`: before the oblique closed form; any other value: before
            // the swept one.
            let shortcuts = match std::env::var("CAMSIM_BEFORE").as_deref() {
                Ok("swept") => Shortcuts::SweptClosedFormOnly,
                Ok(_) => Shortcuts::FoldedClosedFormOnly,
                Err(_) => Shortcuts::On,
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

/// The swept closed form on the scenes it takes, against a much finer quadrature of the same
/// pixels (a measurement, run by hand like the census).
#[cfg(test)]
mod swept_agreement {
    use crate::oracle::{ErrorKind, Shortcuts, integrate_image_with, layered_from_scene};
    use crate::scene::Scene;

    #[test]
    #[ignore = "a measurement: minutes"]
    fn swept_closed_form_agrees_with_a_fine_quadrature() {
        let tol: f64 = std::env::var("CAMSIM_TOL")
            .ok()
            .and_then(|t| t.parse().ok())
            .unwrap_or(1e-9);
        for name in ["shader_moving_edge", "shader_moving_occluder"] {
            let path = format!("{}/data/scenes/{name}.json", env!("CARGO_MANIFEST_DIR"));
            let text = std::fs::read_to_string(path).unwrap();
            let mut j: serde_json::Value = serde_json::from_str(&text).unwrap();
            j["camera"]["resolution_px"] = serde_json::json!([24, 16]);
            let scene = layered_from_scene(&Scene::from_json_str(&j.to_string()).unwrap()).unwrap();
            let closed = integrate_image_with(&scene, 1e-5, Shortcuts::On);
            let t = std::time::Instant::now();
            let fine = integrate_image_with(&scene, tol, Shortcuts::FoldedClosedFormOnly);
            let secs = t.elapsed().as_secs_f64();
            let (mut pixels, mut outside, mut worst, mut largest, mut unconv) =
                (0, 0, 0.0_f64, 0.0_f64, 0);
            for i in 0..closed.mean.len() {
                if closed.error_kinds[i] != ErrorKind::MotionBound
                    || fine.error_kinds[i] != ErrorKind::Estimate
                {
                    continue;
                }
                pixels += 1;
                let (c, r) = (closed.pixel_law(i), fine.pixel_law(i));
                for (k, id) in c.ids.iter().enumerate() {
                    let j = r.ids.iter().position(|x| x == id).unwrap();
                    let d = (c.probabilities[k] - r.probabilities[j]).abs();
                    let allowed = c.errors[k] + r.errors[j];
                    outside += usize::from(d > allowed);
                    worst = worst.max(d / allowed);
                    largest = largest.max(c.errors[k]);
                }
            }
            unconv += fine.unconverged_pixels;
            println!(
                "{name} 24×16: {pixels} swept pixels, largest bound {largest:.1e}, worst |Δp|/(bound + estimate) {worst:.2e}, {outside} entries outside; reference τ = {tol:e} in {secs:.1} s, {unconv} unconverged"
            );
        }
    }
}
