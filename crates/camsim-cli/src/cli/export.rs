//! `camsim export {mitsuba|pbrt|cycles} SCENE.json`: write the scene for another renderer.

use super::{CliError, EXIT_OK};
use camsim::export::{ExportError, ExportScene, cycles, mitsuba, pbrt};
use camsim::io::write_bytes_atomic;
use camsim::scene::{Scene, SceneFile};
use clap::{Args, ValueEnum};
use std::path::PathBuf;

/// Target renderer.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Target {
    /// Mitsuba 3 (`--format dict` Python module or `--format xml`).
    Mitsuba,
    /// pbrt-v4 scene text.
    Pbrt,
    /// Blender/Cycles: the complete scene (`--format json` description or `--format bpy` script).
    Cycles,
}

/// Output syntax.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum FormatArg {
    /// Mitsuba: Python module with `scene_dict()` for `mi.load_dict` (default for mitsuba).
    Dict,
    /// Mitsuba XML.
    Xml,
    /// Cycles: the scene in Blender's terms as JSON (default for cycles).
    Json,
    /// Cycles: a Python script that builds the scene in bpy.context.scene.
    Bpy,
}

#[derive(Debug, Args)]
pub struct ExportArgs {
    /// Target renderer.
    #[arg(value_enum)]
    target: Target,
    /// Scene file (camsim JSON).
    scene: PathBuf,
    /// Output file; stdout when absent. Written atomically (temp file, then rename).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Output syntax: dict|xml for mitsuba (default dict), json|bpy for cycles (default json).
    #[arg(long, value_enum)]
    format: Option<FormatArg>,
}

fn export_text(args: &ExportArgs, full: &Scene, source: &str) -> Result<String, CliError> {
    let bad_format = |allowed: &str| {
        CliError::BadInput(format!(
            "--format for {:?} must be one of {allowed}",
            args.target
        ))
    };
    let to_cli = |e: ExportError| CliError::BadInput(format!("{source}: {e}"));
    let common =
        || ExportScene::from_scene(full).map_err(|e| CliError::BadInput(format!("{source}: {e}")));
    // Mitsuba's exporter also writes lights and albedo surfaces.
    let lit = || {
        ExportScene::from_lit_scene(full).map_err(|e| CliError::BadInput(format!("{source}: {e}")))
    };
    match (args.target, args.format) {
        (Target::Mitsuba, None | Some(FormatArg::Dict)) => {
            mitsuba::export(&lit()?, mitsuba::Format::Dict, source).map_err(to_cli)
        }
        (Target::Mitsuba, Some(FormatArg::Xml)) => {
            mitsuba::export(&lit()?, mitsuba::Format::Xml, source).map_err(to_cli)
        }
        (Target::Mitsuba, _) => Err(bad_format("dict, xml")),
        (Target::Pbrt, None) => pbrt::export(&common()?, source).map_err(to_cli),
        (Target::Pbrt, _) => Err(bad_format("(none: pbrt has one syntax)")),
        (Target::Cycles, None | Some(FormatArg::Json)) => {
            cycles::export_json(full, source).map_err(to_cli)
        }
        (Target::Cycles, Some(FormatArg::Bpy)) => cycles::export_bpy(full, source).map_err(to_cli),
        (Target::Cycles, _) => Err(bad_format("json, bpy")),
    }
}

pub fn run(args: &ExportArgs) -> Result<i32, CliError> {
    if let Some(out) = &args.out {
        super::refuse_overwriting_inputs(&[("--out", out)], &[&args.scene])?;
    }
    let source = args.scene.display().to_string();
    let text = std::fs::read_to_string(&args.scene)
        .map_err(|e| CliError::BadInput(format!("cannot read scene {source}: {e}")))?;
    // A lens file named relative to the scene is found from the scene's folder.
    let full = SceneFile::from_json_str(&text)
        .and_then(|f| f.validate_in(args.scene.parent()))
        .map_err(|e| CliError::BadInput(format!("{source}: {e}")))?;
    let out = export_text(args, &full, &source)?;
    match &args.out {
        Some(path) => write_bytes_atomic(path, out.as_bytes())
            .map_err(|e| CliError::Runtime(format!("cannot write {e}")))?,
        None => print!("{out}"),
    }
    Ok(EXIT_OK)
}
