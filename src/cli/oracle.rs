//! `camsim oracle SCENE.json --out expected.exr [--tolerance T]`: the exact expected image of a
//! layered scene, with the one-sample variance per pixel.

use super::{CliError, EXIT_OK, check_range};
use crate::io::{ExrHeader, write_exr_channels};
use crate::oracle::{ExpectedImage, LayeredScene, integrate_image, layered_from_scene};
use crate::scene::Scene;
use clap::Args;
use std::path::{Path, PathBuf};

/// Names of the oracle EXR's channels: mean radiance, then the variance of a one-sample estimate.
pub const ORACLE_CHANNELS: [&str; 6] = ["R", "G", "B", "R.var1spp", "G.var1spp", "B.var1spp"];

/// Arguments of `camsim oracle`.
#[derive(Debug, Args)]
pub struct OracleArgs {
    /// Layered scene (JSON, the `camsim render` format).
    pub scene: PathBuf,
    /// Output EXR: channels R, G, B (expected pixel value) and R.var1spp, G.var1spp, B.var1spp
    /// (variance of a one-sample estimate; divide by N for an N-spp pixel mean). Rows top to bottom.
    #[arg(long)]
    pub out: PathBuf,
    /// Relative tolerance of every pixel integral (absolute below 1 % of the brightest radiance);
    /// default 1e-6, range [1e-9, 1e-2].
    #[arg(long, default_value_t = 1e-6)]
    pub tolerance: f64,
}

/// Load a scene and convert it to the layered class, mapping failures to bad input.
pub(crate) fn load_layered(path: &Path) -> Result<LayeredScene, CliError> {
    let scene = Scene::load(path).map_err(|e| CliError::BadInput(format!("{e}")))?;
    layered_from_scene(&scene).map_err(|e| {
        CliError::BadInput(format!(
            "{}: outside the oracle's exact class (layered fronto-parallel scenes): {e}",
            path.display()
        ))
    })
}

/// Write an oracle image to `path` with [`ORACLE_CHANNELS`].
pub(crate) fn write_oracle_exr(path: &Path, e: &ExpectedImage) -> Result<(), CliError> {
    let mut chans: Vec<(&str, Vec<f32>)> = Vec::with_capacity(6);
    for c in 0..3 {
        chans.push((
            ORACLE_CHANNELS[c],
            e.mean.iter().map(|m| m[c] as f32).collect(),
        ));
    }
    for c in 0..3 {
        chans.push((
            ORACLE_CHANNELS[3 + c],
            e.variance.iter().map(|v| v[c] as f32).collect(),
        ));
    }
    let (w, h) = (e.width as usize, e.height as usize);
    write_exr_channels(path, w, h, chans, &ExrHeader::default())
        .map_err(|e| CliError::Runtime(e.to_string()))
}

/// Run `camsim oracle`.
pub fn run(args: &OracleArgs) -> Result<i32, CliError> {
    let tol = check_range("--tolerance", args.tolerance, 1e-9, 1e-2)?;
    let layered = load_layered(&args.scene)?;
    let e = integrate_image(&layered, tol);
    write_oracle_exr(&args.out, &e)?;
    println!(
        "wrote {} ({}x{} px, {} layers, tolerance {tol:e}; channels {})",
        args.out.display(),
        e.width,
        e.height,
        layered.layers.len(),
        ORACLE_CHANNELS.join(", ")
    );
    if e.unconverged_pixels > 0 {
        eprintln!(
            "camsim: warning: {} pixels hit the quadrature subdivision cap before the tolerance",
            e.unconverged_pixels
        );
    }
    Ok(EXIT_OK)
}
