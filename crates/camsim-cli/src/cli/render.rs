//! `camsim render`: render a scene file (or the built-in demo) to EXR + PNG + JSON sidecar
//! (`PATH.exr.json`, so that it can never be the scene `PATH.json`).

use super::CliError;
use camsim::image::SamplerKind;
use camsim::io::{RenderOutputs, Sidecar, sidecar_path, write_render_outputs};
use camsim::render::{RenderOptions, render};
use camsim::scene::{Scene, SceneFile};
use clap::{Args, ValueEnum};
use std::path::{Path, PathBuf};

/// The built-in demo: pentagonal bokeh in front of and behind focus (point-reflected), an
/// in-focus checkerboard, a disk moving during the shutter.
pub const DEMO_SCENE_JSON: &str = include_str!("../../../../data/scenes/demo.json");

/// Sampler names for `--sampler`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SamplerArg {
    /// Independent uniform samples.
    Independent,
    /// Jittered strata.
    Stratified,
    /// Owen-scrambled Sobol.
    Sobol,
}

impl From<SamplerArg> for SamplerKind {
    fn from(s: SamplerArg) -> Self {
        match s {
            SamplerArg::Independent => SamplerKind::Independent,
            SamplerArg::Stratified => SamplerKind::Stratified,
            SamplerArg::Sobol => SamplerKind::Sobol,
        }
    }
}

/// Render a scene to PATH (EXR), PATH with `.png` (sRGB preview) and PATH + `.json` (sidecar).
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// Scene file (JSON); without it, the built-in demo scene.
    scene: Option<PathBuf>,
    /// Output EXR path (required: no default, so that a render never lands in a checkout
    /// unasked); the PNG preview (`.png`) and JSON sidecar (`PATH.exr.json`) go beside it;
    /// refused if any of them is SCENE.
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    sampling: SamplingArgs,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Print camera samples per second to stdout.
    #[arg(long)]
    stats: bool,
    /// Render the sharp frame instead: through a pinhole, at the shutter-mid instant, with the
    /// scene's motion vectors (`forward.u/v`, px over the open shutter) and its lens's `coc.px`:
    /// the input `post motion` and `post dof` blur (`docs/datasets.md`). Refused with a rolling
    /// shutter. Default off.
    #[arg(long)]
    sharp: bool,
}

/// The sampling flags `render` and `bench` share.
#[derive(Debug, Args)]
pub(super) struct SamplingArgs {
    /// Samples per pixel, 1..=1048576; default: the scene's `render.spp`.
    #[arg(long)]
    spp: Option<u32>,
    /// Seed (any u64); default: the scene's `render.seed`.
    #[arg(long)]
    seed: Option<u64>,
    /// Worker threads, 1..=1024; default: all cores.
    #[arg(long)]
    threads: Option<usize>,
    /// Sampler; default: the scene's `render.sampler`.
    #[arg(long, value_enum)]
    sampler: Option<SamplerArg>,
    /// Allow more than `MAX_CAMERA_SAMPLES` (2³²) camera samples (width × height × spp) and more
    /// than `MAX_RENDER_PIXELS` (2²⁶ px, about 7 GB of memory).
    #[arg(long)]
    allow_large: bool,
}

impl SamplingArgs {
    fn request(&self) -> camsim::ops::Render {
        camsim::ops::Render {
            spp: self.spp,
            seed: self.seed,
            threads: self.threads,
            sampler: self.sampler.map(SamplerKind::from),
            allow_large: self.allow_large,
        }
    }

    /// Refuse, before rendering, a request over the budgets (`camsim::ops::MAX_CAMERA_SAMPLES`,
    /// `MAX_RENDER_PIXELS`) unless `--allow-large`.
    pub(super) fn check_budget(&self, scene: &Scene) -> Result<(), CliError> {
        Ok(self.request().check_budget(scene)?)
    }

    /// Check `--spp` and `--threads` (naming the flag and its range) and return the render
    /// options they set.
    pub(super) fn options(&self) -> Result<RenderOptions, CliError> {
        Ok(self.request().options()?)
    }
}

fn load_scene(path: Option<&Path>) -> Result<SceneFile, CliError> {
    let text = match path {
        None => DEMO_SCENE_JSON.to_owned(),
        Some(p) => std::fs::read_to_string(p)
            .map_err(|e| CliError::BadInput(format!("SCENE {}: {e}", p.display())))?,
    };
    let name = path.map_or("demo scene".to_owned(), |p| p.display().to_string());
    SceneFile::from_json_str(&text).map_err(|e| CliError::BadInput(format!("{name}: {e}")))
}

/// Load and validate a scene file (or the demo), naming the file on bad input.
pub(super) fn load_valid_scene(path: Option<&Path>) -> Result<(SceneFile, Scene), CliError> {
    let file = load_scene(path)?;
    // A lens file named relative to the scene is found from the scene's folder, whatever the
    // working directory.
    let scene = file.validate_in(path.and_then(Path::parent)).map_err(|e| {
        let name = path.map_or("demo scene".to_owned(), |p| p.display().to_string());
        CliError::BadInput(format!("{name}: {e}"))
    })?;
    Ok((file, scene))
}

/// Run `camsim render`.
pub fn run(args: &RenderArgs) -> Result<i32, CliError> {
    let options = RenderOptions {
        progress: super::render_bar::TileBar::option(!args.quiet),
        ..args.sampling.options()?
    };
    let ext = args.out.extension().and_then(|e| e.to_str());
    if ext != Some("exr") {
        return Err(CliError::BadInput(format!(
            "--out must name a .exr file, got {}",
            args.out.display()
        )));
    }
    let (png, sidecar) = (args.out.with_extension("png"), sidecar_path(&args.out));
    if let Some(scene) = &args.scene {
        super::refuse_overwriting_inputs(
            &[
                ("--out", &args.out),
                ("--out (its PNG preview)", &png),
                ("--out (its sidecar)", &sidecar),
            ],
            &[scene],
        )?;
    }
    let (file, scene) = load_valid_scene(args.scene.as_deref())?;
    args.sampling.check_budget(&scene)?;
    let image = if args.sharp {
        camsim_lab::dataset::outputs::sharp_frame(&file, true, &options)
            .map_err(|e| CliError::BadInput(format!("--sharp: {e}")))?
    } else {
        render(&scene, &options)
    };
    let to = RenderOutputs {
        exr: &args.out,
        png: &png,
        sidecar: &sidecar,
    };
    write_render_outputs(to, &image, &Sidecar::new(&file, &image))
        .map_err(|e| CliError::Runtime(e.to_string()))?;
    if args.stats {
        let t = image.meta.render_time_s;
        println!(
            "{} x {} px, {} spp, sampler {}, threads {}: {} camera samples in {:.3} s = {:.2} M samples/s",
            image.width,
            image.height,
            image.meta.spp,
            image.meta.sampler.name(),
            options.threads.unwrap_or_else(rayon::current_num_threads),
            image.samples(),
            t,
            image.samples() as f64 / t / 1e6
        );
    }
    Ok(super::EXIT_OK)
}
