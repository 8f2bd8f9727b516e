//! `camsim lens info LENS.dat`: a lens file's cardinal points, pupils and f-numbers.

use super::{CliError, EXIT_OK};
use camsim::ops::{LensInfo, LensInfoError};
use clap::{Args, Subcommand};
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct LensArgs {
    #[command(subcommand)]
    command: LensCommand,
}

#[derive(Debug, Subcommand)]
enum LensCommand {
    /// Effective focal length, back focal distance, principal planes, entrance and exit pupil
    /// positions and diameters, f-numbers and the film position (mm; positions from the front
    /// vertex towards the film) of a pbrt-v4 lens file.
    Info(InfoArgs),
}

#[derive(Debug, Args)]
struct InfoArgs {
    /// The lens file (pbrt-v4 format: `radius thickness eta aperture-diameter` per line, mm).
    lens: PathBuf,
    /// Focus distance from the front principal plane, metres (> the effective focal length).
    /// Default: infinity.
    #[arg(long)]
    focus_distance_m: Option<f64>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &LensArgs) -> Result<i32, CliError> {
    let LensCommand::Info(info) = &args.command;
    let request = LensInfo {
        path: info.lens.clone(),
        focus_distance_m: info.focus_distance_m,
    };
    let report = request.run().map_err(|e| match e {
        LensInfoError::Param(p) => p.into(),
        LensInfoError::File(f) => CliError::BadInput(format!("{}: {f}", info.lens.display())),
    })?;
    if info.json {
        let text =
            serde_json::to_string_pretty(&report).map_err(|e| CliError::Runtime(e.to_string()))?;
        println!("{text}");
    } else {
        print!("{}", report.text());
    }
    Ok(EXIT_OK)
}
