//! `camsim sample <target>`: draw seeded samples and write them as CSV to stdout.
//!
//! Targets are subcommands of [`SampleTarget`]; add a variant (e.g. `Shutter`) and a match arm.

use super::{CliError, EXIT_OK};
use camsim::ops::{ApertureOutline, ApertureParams, ApertureSamples};
use camsim::sampling::aperture::{Aperture, SamplerMethod};
use clap::{Args, Subcommand, ValueEnum};
use std::io::Write;

/// `camsim sample`.
#[derive(Debug, Args)]
pub struct SampleArgs {
    #[command(subcommand)]
    target: SampleTarget,
}

/// What to sample.
#[derive(Debug, Subcommand)]
pub enum SampleTarget {
    /// Points on an aperture of unit circumradius (CSV `x,y`).
    Aperture(SampleApertureArgs),
    /// Shutter times in seconds (header `t`, one per line).
    Shutter(super::shutter_cli::SampleShutterArgs),
}

pub fn run(args: &SampleArgs) -> Result<i32, CliError> {
    match &args.target {
        SampleTarget::Aperture(a) => run_aperture(a),
        SampleTarget::Shutter(a) => super::shutter_cli::run_sample_shutter(a),
    }
}

/// Aperture outline flag values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ShapeArg {
    /// The unit disk.
    Circle,
    /// A regular polygon (`--blades`, `--rotation-deg`).
    Polygon,
    /// A convex polygon (`--vertices`).
    Convex,
}

/// The aperture flags shared by `sample aperture` and `check-samples aperture`.
#[derive(Debug, Clone, Args)]
pub struct ApertureShapeArgs {
    /// Aperture outline.
    #[arg(long, value_enum)]
    shape: ShapeArg,
    /// Number of blades of `--shape polygon`, integer in [3, 1024]. Default 6.
    #[arg(long)]
    blades: Option<u32>,
    /// Rotation of polygon vertex 0 from +x, degrees, counter-clockwise, finite. Default 0.
    /// (Cycles' bladesrotation β is rotation = β + 180/n.)
    #[arg(long, allow_negative_numbers = true)]
    rotation_deg: Option<f64>,
    /// Anamorphic squeeze = Cycles' aperture_ratio: x is divided by it. In [0.01, 100]. Default 1.
    #[arg(long, default_value_t = 1.0)]
    squeeze: f64,
    /// Rounded blades for `--shape polygon`: 0 (sharp) or in [0.01, 1] (1 = circle). Default 0.
    #[arg(long)]
    roundness: Option<f64>,
    /// Vertices of `--shape convex`, as `x1,y1;x2,y2;x3,y3;...` (≥ 3, strictly convex; scaled so
    /// the farthest vertex is at distance 1 from the origin).
    #[arg(long, allow_hyphen_values = true)]
    vertices: Option<String>,
}

impl ApertureShapeArgs {
    /// The flags as the library's request (its rules are checked there, [`ApertureParams`]).
    fn params(&self) -> Result<ApertureParams, CliError> {
        Ok(ApertureParams {
            shape: match self.shape {
                ShapeArg::Circle => ApertureOutline::Circle,
                ShapeArg::Polygon => ApertureOutline::Polygon,
                ShapeArg::Convex => ApertureOutline::Convex,
            },
            blades: self.blades,
            rotation_deg: self.rotation_deg,
            roundness: self.roundness,
            squeeze: self.squeeze,
            vertices: self.vertices.as_deref().map(parse_vertices).transpose()?,
        })
    }

    /// Validate the flags and build the aperture; errors name the flag and its range.
    pub fn build(&self) -> Result<Aperture, CliError> {
        Ok(self.params()?.aperture()?)
    }
}

fn parse_vertices(text: &str) -> Result<Vec<[f64; 2]>, CliError> {
    text.split(';')
        .filter(|s| !s.trim().is_empty())
        .enumerate()
        .map(|(i, pair)| {
            let bad = || {
                CliError::BadInput(format!(
                    "--vertices: vertex {i} must be `x,y` with finite numbers, got `{pair}`"
                ))
            };
            let (x, y) = pair.split_once(',').ok_or_else(bad)?;
            let x: f64 = x.trim().parse().map_err(|_| bad())?;
            let y: f64 = y.trim().parse().map_err(|_| bad())?;
            if x.is_finite() && y.is_finite() {
                Ok([x, y])
            } else {
                Err(bad())
            }
        })
        .collect()
}

/// Sampling method flag values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// Disk: r = sqrt(u1), φ = 2π u2.
    Polar,
    /// Disk, DELIBERATELY WRONG: r = u1 (for power tests).
    PolarLinear,
    /// Disk: Shirley–Chiu concentric map.
    Concentric,
    /// Any shape: rejection from the unit disk.
    Rejection,
    /// Polygons: exact triangle fan (curved-sector fan with --roundness).
    Fan,
}

impl From<MethodArg> for SamplerMethod {
    fn from(m: MethodArg) -> Self {
        match m {
            MethodArg::Polar => SamplerMethod::Polar,
            MethodArg::PolarLinear => SamplerMethod::PolarLinear,
            MethodArg::Concentric => SamplerMethod::Concentric,
            MethodArg::Rejection => SamplerMethod::Rejection,
            MethodArg::Fan => SamplerMethod::Fan,
        }
    }
}

/// `camsim sample aperture`.
#[derive(Debug, Args)]
pub struct SampleApertureArgs {
    #[command(flatten)]
    aperture: ApertureShapeArgs,
    /// Sampling method. Default: the shape's exact sampler (circle: concentric, polygon: fan,
    /// convex: fan).
    #[arg(long, value_enum)]
    method: Option<MethodArg>,
    /// Number of points, integer in [1, 1e9].
    #[arg(long)]
    n: u64,
    /// Seed (any u64); sample i draws from its own stream keyed by (seed, i). Default 0, as for
    /// `sample shutter` and `poisson`.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

fn run_aperture(args: &SampleApertureArgs) -> Result<i32, CliError> {
    let draw = ApertureSamples {
        aperture: args.aperture.params()?,
        method: args.method.map(Into::into),
        n: args.n,
        seed: args.seed,
    }
    .draw()?;
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let mut tries = 0u64;
    let io = |e: std::io::Error| CliError::Runtime(format!("writing stdout: {e}"));
    let result = (|| {
        writeln!(out, "x,y")?;
        for (p, t) in draw.points() {
            tries += t;
            writeln!(out, "{},{}", p.x, p.y)?;
        }
        out.flush()
    })();
    match result {
        // A closed pipe (`| head`) is not an error of ours.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => return Ok(EXIT_OK),
        Err(e) => return Err(io(e)),
        Ok(()) => {}
    }
    if draw.method == SamplerMethod::Rejection {
        let analytic = draw.acceptance_rate();
        eprintln!(
            "rejection acceptance: measured {:.6} ({} points / {} tries), analytic A/π = {:.6}",
            args.n as f64 / tries as f64,
            args.n,
            tries,
            analytic
        );
    }
    Ok(EXIT_OK)
}
