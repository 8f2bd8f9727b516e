//! `camsim oracle SCENE.json --out expected.exr [--tolerance T]`: the exact expected image of a
//! layered scene, with the one-sample variance per pixel.

use super::{CliError, EXIT_OK};
use camsim::ops::{ORACLE_DEFAULT_TOLERANCE, Oracle, OracleSummary};
use camsim::oracle::file::write_expected_exr;
use camsim::oracle::{
    channels::ExactScene,
    convert::{NotLayered, layered_from_scene},
    image::ExpectedImage,
    layered::LayeredScene,
};
use camsim::scene::{Scene, SceneFile};
use clap::Args;
use std::path::{Path, PathBuf};

/// Arguments of `camsim oracle`.
#[derive(Debug, Args)]
pub struct OracleArgs {
    /// Layered scene (JSON, the `camsim render` format).
    pub scene: PathBuf,
    /// Output EXR: R, G, B (expected pixel value), R.var1spp, G.var1spp, B.var1spp (variance of a
    /// one-sample estimate), and the per-outcome probabilities `check-image --expected` reads
    /// (`docs/oracle.md`). Rows top to bottom. Written atomically.
    #[arg(long)]
    pub out: PathBuf,
    /// Relative tolerance of every outcome probability (absolute below 1e-3); default 1e-6, range
    /// [1e-9, 1e-2].
    #[arg(long, default_value_t = ORACLE_DEFAULT_TOLERANCE)]
    pub tolerance: f64,
    /// Print a JSON summary (width, height, layers, outcomes, tolerance, unconverged_pixels, and
    /// `seconds` with --stats) instead of the text lines.
    #[arg(long)]
    pub json: bool,
    /// No progress bar (drawn only on a terminal anyway).
    #[arg(long)]
    pub quiet: bool,
    /// Print the integration time and throughput (pixels per second) and the machine's load.
    #[arg(long)]
    pub stats: bool,
    /// Integrate every pixel and every piece in full, without the constant-footprint and
    /// single-outcome shortcuts (slow; the reference they are tested against). Every pixel then
    /// lists every outcome of the scene.
    #[arg(long)]
    pub no_shortcuts: bool,
    /// Allow an image over `MAX_ORACLE_PIXELS` (2²⁴ px, 4096 × 4096; the oracle needs about
    /// 300 bytes a pixel).
    #[arg(long)]
    pub allow_large: bool,
}

/// Load a scene and convert it to the layered class, mapping failures to bad input; also the
/// scene's sha256 (as render sidecars give it).
pub(crate) fn load_layered(path: &Path) -> Result<(LayeredScene, String), CliError> {
    load_with(path, layered_from_scene)
}

/// As [`load_layered`], for any exact class (per channel with chromatic aberration).
pub(crate) fn load_exact(path: &Path) -> Result<(ExactScene, String), CliError> {
    load_with(path, ExactScene::from_scene)
}

fn load_with<T>(
    path: &Path,
    convert: impl Fn(&Scene) -> Result<T, NotLayered>,
) -> Result<(T, String), CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::BadInput(format!("{}: {e}", path.display())))?;
    let file = SceneFile::from_json_str(&text)
        .map_err(|e| CliError::BadInput(format!("{}: {e}", path.display())))?;
    let sha = camsim::io::scene_sha256(&file);
    let scene = Scene::load(path).map_err(|e| CliError::BadInput(format!("{e}")))?;
    let layered = convert(&scene).map_err(|e| {
        CliError::BadInput(format!(
            "{}: outside the oracle's exact class (layered fronto-parallel scenes): {e}",
            path.display()
        ))
    })?;
    Ok((layered, sha))
}

/// Write an oracle image to `path` (see [`camsim::oracle::file`]).
pub(crate) fn write_oracle_exr(
    path: &Path,
    e: &ExpectedImage,
    scene_sha256: &str,
) -> Result<(), CliError> {
    write_expected_exr(path, e, scene_sha256).map_err(|e| CliError::Runtime(e.to_string()))
}

/// Run `camsim oracle`.
pub fn run(args: &OracleArgs) -> Result<i32, CliError> {
    let request = Oracle {
        tolerance: args.tolerance,
        shortcuts: !args.no_shortcuts,
        allow_large: args.allow_large,
    };
    // Checked before the scene is read, so a bad flag is named first.
    request.validate()?;
    super::refuse_overwriting_inputs(&[("--out", &args.out)], &[&args.scene])?;
    let (layered, sha) = load_exact(&args.scene)?;
    let start = std::time::Instant::now();
    let [w, h] = layered.resolution_px();
    let pixels = u64::from(w) * u64::from(h) * layered.scene_count() as u64;
    let bar = super::progress::Bar::new(pixels, "px", args.quiet);
    let e = request.integrate_exact_observed(&layered, &|_, _| bar.advance())?;
    drop(bar);
    let seconds = start.elapsed().as_secs_f64();
    write_oracle_exr(&args.out, &e, &sha)?;
    let summary = OracleSummary::of_exact(&layered, &e);
    if args.json {
        let mut summary =
            serde_json::to_value(&summary).map_err(|e| CliError::Runtime(e.to_string()))?;
        if args.stats {
            summary["seconds"] = seconds.into();
        }
        println!("{summary}");
        return Ok(EXIT_OK);
    }
    println!(
        "wrote {} ({}x{} px, {} layers, {} outcomes, tolerance {:e}; channels R, G, B, *.var1spp, p<k>.hi/lo/err, reach<j>, edge_sensitivity, error_kind)",
        args.out.display(),
        e.width,
        e.height,
        summary.layers,
        e.outcomes.len(),
        e.tolerance
    );
    if args.stats {
        let px = f64::from(e.width) * f64::from(e.height);
        let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
        println!(
            "oracle: {px} px in {seconds:.3} s = {:.0} px/s on {} threads; load average {}",
            px / seconds,
            rayon::current_num_threads(),
            load.split_whitespace()
                .take(3)
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    if e.unconverged_pixels > 0 {
        eprintln!(
            "camsim: warning: {} pixels hit the quadrature subdivision cap before the tolerance",
            e.unconverged_pixels
        );
    }
    Ok(EXIT_OK)
}
