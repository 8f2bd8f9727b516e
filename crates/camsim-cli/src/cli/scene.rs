//! `camsim scene`: print the example scene, validate a scene file, or upgrade a format 1 file.

use super::{CliError, EXIT_FAIL, EXIT_OK};
use camsim::scene::{EXAMPLE_SCENE_JSON, Scene, upgrade_from_format_1};
use clap::Args;
use std::path::PathBuf;

/// Print a complete example scene (`--example`), validate one (`--check FILE`), or rewrite a
/// scene format 1 file as format 2 (`--upgrade FILE`).
#[derive(Debug, Args)]
pub struct SceneArgs {
    /// Print a complete example scene file (JSON) to stdout.
    #[arg(long, conflicts_with_all = ["check", "upgrade"])]
    example: bool,
    /// Validate FILE: exit 0 and print a summary if valid; print the JSON path of the problem
    /// and exit 1 if not.
    #[arg(long, value_name = "FILE", conflicts_with = "upgrade")]
    check: Option<PathBuf>,
    /// Print FILE, a scene format 1 file, as format 2 (every renamed field under its new name,
    /// `"version": 2`) to stdout; exit 1 naming the JSON path if it cannot be read as format 1.
    #[arg(long, value_name = "FILE")]
    upgrade: Option<PathBuf>,
}

/// Run `camsim scene`.
pub fn run(args: &SceneArgs) -> Result<i32, CliError> {
    if args.example {
        print!("{EXAMPLE_SCENE_JSON}");
        return Ok(EXIT_OK);
    }
    if let Some(path) = &args.upgrade {
        let text = std::fs::read_to_string(path).map_err(|e| {
            CliError::BadInput(format!("--upgrade: cannot read {}: {e}", path.display()))
        })?;
        return match upgrade_from_format_1(&text) {
            Ok(v2) => {
                print!("{v2}");
                Ok(EXIT_OK)
            }
            Err(e) => {
                eprintln!("{}: cannot upgrade: {e}", path.display());
                Ok(EXIT_FAIL)
            }
        };
    }
    let Some(path) = &args.check else {
        return Err(CliError::BadInput(
            "give --example, --check FILE or --upgrade FILE".to_owned(),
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
            let count = |n: usize, word: &str| match n {
                1 => format!("1 {word}"),
                _ => format!("{n} {word}s"),
            };
            println!(
                "{}: ok ({}x{} px, {}, {}, {} spp, sampler {})",
                path.display(),
                s.camera.width_px,
                s.camera.height_px,
                count(s.objects.len(), "object"),
                count(s.lights.len(), "light"),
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
