//! The steps a lens file goes through before `camsim lens info` prints or a render traces through
//! it, shared by the stable mutation target (`tests/fuzz_parsers.rs`) and the AFL++ target
//! (`fuzz/afl`, which includes this file by path).

use camsim::optics::lens_system::LensSystem;
use glam::{DVec2, DVec3};

/// Parse, then what `lens info` and a render's set-up compute: cardinal points, the film position
/// and working f-number at infinity and at ten focal lengths, the axial irradiance, a fan of rays
/// from the film through the rear element, and the reversed system. An `Err` is a clean refusal.
pub fn read_lens_as_a_command_does(text: &str) -> Result<(), String> {
    let lens = LensSystem::parse(text).map_err(|e| e.to_string())?;
    let card = lens.cardinal_points();
    for focus_mm in [f64::INFINITY, 10.0 * card.efl_mm] {
        let Ok(film_z_mm) = lens.film_z_mm(focus_mm) else {
            continue;
        };
        let _ = lens.working_f_number(focus_mm);
        let _ = lens.axial_irradiance_sr(film_z_mm);
        let rear_mm = lens.rear_search_radius_mm(film_z_mm, 0.5 * card.efl_mm);
        for k in 0..5 {
            let t = f64::from(k) / 4.0;
            let film = DVec3::new(t * 0.5 * card.efl_mm, 0.0, film_z_mm);
            let _ = lens.ray_from_film(film, DVec2::new((1.0 - 2.0 * t) * rear_mm, 0.0));
        }
    }
    let _ = lens.reversed().cardinal_points();
    Ok(())
}
