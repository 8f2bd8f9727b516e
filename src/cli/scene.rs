//! `camsim scene`: print the example scene or validate a scene file.

use super::{CliError, EXIT_FAIL, EXIT_OK};
use crate::scene::{EXAMPLE_SCENE_JSON, Scene};
use clap::Args;
use std::path::PathBuf;

/// Print a complete example scene (`--example`) or validate one (`--check FILE`).
#[derive(Debug, Args)]
pub struct SceneArgs {
    /// Print a complete example scene file (JSON) to stdout.
    #[arg(long, conflicts_with = "check")]
    example: bool,
    /// Validate FILE: exit 0 and print a summary if valid; print the JSON path of the problem
    /// and exit 1 if not.
    #[arg(long, value_name = "FILE")]
    check: Option<PathBuf>,
}

/// Run `camsim scene`.
pub fn run(args: &SceneArgs) -> Result<i32, CliError> {
    if args.example {
        print!("{EXAMPLE_SCENE_JSON}");
        return Ok(EXIT_OK);
    }
    let Some(path) = &args.check else {
        return Err(CliError::BadInput(
            "give --example or --check FILE".to_owned(),
        ));
    };
    if !path.is_file() {
        return Err(CliError::BadInput(format!(
            "--check: {} is not a readable file",
            path.display()
        )));
    }
    match Scene::load(path) {
        Ok(s) => {
            println!(
                "{}: ok ({}x{} px, {} objects, {} lights, {} spp, sampler {})",
                path.display(),
                s.camera.width_px,
                s.camera.height_px,
                s.objects.len(),
                s.lights.len(),
                s.render.spp,
                s.render.sampler.name()
            );
            Ok(EXIT_OK)
        }
        Err(e) => {
            println!("{}: invalid: {e}", path.display());
            Ok(EXIT_FAIL)
        }
    }
}
