//! `camsim project SCENE --points-m 'x,y,z;…' [--json]`: where each world point's chief ray lands
//! on the film, the camera's distortion applied (or `outside`).

use super::{CliError, EXIT_OK};
use camsim::ops::{Project, Projected};
use camsim::scene::Scene;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `camsim project`.
#[derive(Debug, Args)]
pub struct ProjectArgs {
    /// Scene file (JSON); its camera (pose, lens, `camera.distortion`) is used.
    pub scene: PathBuf,
    /// World points, metres: `'x,y,z;x,y,z;…'`, 1 to 10⁶ points, finite coordinates.
    #[arg(long, allow_hyphen_values = true)]
    pub points_m: String,
    /// Print JSON (`{"points": [{"point_m": [x, y, z], "film_px": [u, v] | "outside"}, …]}`;
    /// with `camera.chromatic` also `"film_px_rgb"`, one position per channel R, G, B) instead
    /// of one line per point.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &ProjectArgs) -> Result<i32, CliError> {
    let scene = Scene::load(&args.scene).map_err(|e| CliError::BadInput(format!("SCENE: {e}")))?;
    let projections = Project::parse_points_m(&args.points_m)?.run(&scene)?;
    if args.json {
        let out = serde_json::json!({ "points": projections });
        println!("{out}");
        return Ok(EXIT_OK);
    }
    for p in &projections {
        let [x, y, z] = p.point_m;
        let channels = p.film_px_rgb.map_or(String::new(), |rgb| {
            let [r, g, b] = rgb.map(|q| text(q, ""));
            format!(" (R {r}, G {g}, B {b})")
        });
        println!("{x},{y},{z} m -> {}{channels}", text(p.film_px, " px"));
    }
    Ok(EXIT_OK)
}

fn text(p: Projected, unit: &str) -> String {
    match p {
        Projected::Inside([u, v]) => format!("{u:.9} {v:.9}{unit}"),
        Projected::Outside(_) => "outside".into(),
    }
}
