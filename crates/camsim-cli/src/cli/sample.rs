//! `camsim sample <target>`: draw seeded samples and write them as CSV to stdout.
//!
//! Targets are subcommands of [`SampleTarget`]; add a variant (e.g. `Shutter`) and a match arm.

use super::{CliError, EXIT_OK, check_range};
use camsim::sampling::aperture::{
    Aperture, ApertureShape, ApertureSpec, MAX_BLADES, MAX_SQUEEZE, MIN_ROUNDNESS, MIN_SQUEEZE,
    SamplerMethod, ShapeSpec,
};
use camsim::sampling::seeded::aperture_sample;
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

impl ShapeArg {
    fn name(self) -> &'static str {
        match self {
            ShapeArg::Circle => "circle",
            ShapeArg::Polygon => "polygon",
            ShapeArg::Convex => "convex",
        }
    }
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
    /// Validate the flags and build the aperture; errors name the flag and its range.
    pub fn build(&self) -> Result<Aperture, CliError> {
        check_range("--squeeze", self.squeeze, MIN_SQUEEZE, MAX_SQUEEZE)?;
        let rotation_deg = self.rotation_deg.unwrap_or(0.0);
        if !rotation_deg.is_finite() {
            return Err(CliError::BadInput(format!(
                "--rotation-deg must be a finite angle in degrees, got {rotation_deg}"
            )));
        }
        let flag_unused = |flag: &str, used: bool| {
            if used {
                Err(CliError::BadInput(format!(
                    "{flag} does not apply to --shape {}",
                    self.shape.name()
                )))
            } else {
                Ok(())
            }
        };
        let shape = match self.shape {
            ShapeArg::Circle => {
                flag_unused("--blades", self.blades.is_some())?;
                flag_unused("--rotation-deg", self.rotation_deg.is_some())?;
                flag_unused("--roundness", self.roundness.is_some())?;
                flag_unused("--vertices", self.vertices.is_some())?;
                ShapeSpec::Circle
            }
            ShapeArg::Polygon => {
                flag_unused("--vertices", self.vertices.is_some())?;
                let blades = self.blades.unwrap_or(6);
                if !(3..=MAX_BLADES).contains(&blades) {
                    return Err(CliError::BadInput(format!(
                        "--blades must be an integer in [3, {MAX_BLADES}], got {blades}"
                    )));
                }
                match self.roundness {
                    None => ShapeSpec::Polygon {
                        blades,
                        rotation_deg,
                    },
                    Some(roundness) => {
                        if !(roundness == 0.0 || (MIN_ROUNDNESS..=1.0).contains(&roundness)) {
                            return Err(CliError::BadInput(format!(
                                "--roundness must be 0 or a number in [{MIN_ROUNDNESS}, 1], got {roundness}"
                            )));
                        }
                        ShapeSpec::Rounded {
                            blades,
                            rotation_deg,
                            roundness,
                        }
                    }
                }
            }
            ShapeArg::Convex => {
                flag_unused("--blades", self.blades.is_some())?;
                flag_unused("--rotation-deg", self.rotation_deg.is_some())?;
                flag_unused("--roundness", self.roundness.is_some())?;
                let text = self.vertices.as_deref().ok_or_else(|| {
                    CliError::BadInput("--shape convex needs --vertices 'x1,y1;x2,y2;...'".into())
                })?;
                ShapeSpec::Convex {
                    vertices: parse_vertices(text)?,
                }
            }
        };
        Aperture::new(&ApertureSpec {
            shape,
            squeeze: self.squeeze,
        })
        .map_err(|e| CliError::BadInput(format!("--shape {}: {e}", self.shape.name())))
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

/// Largest `--n`.
const MAX_COUNT: u64 = 1_000_000_000;

/// `camsim sample aperture`.
#[derive(Debug, Args)]
pub struct SampleApertureArgs {
    #[command(flatten)]
    aperture: ApertureShapeArgs,
    /// Sampling method.
    #[arg(long, value_enum)]
    method: MethodArg,
    /// Number of points, integer in [1, 1e9].
    #[arg(long)]
    n: u64,
    /// Seed (any u64); sample i draws from its own stream keyed by (seed, i). Default 0, as for
    /// `sample shutter` and `poisson`.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

fn run_aperture(args: &SampleApertureArgs) -> Result<i32, CliError> {
    let aperture = args.aperture.build()?;
    if !(1..=MAX_COUNT).contains(&args.n) {
        return Err(CliError::BadInput(format!(
            "--n must be an integer in [1, {MAX_COUNT}], got {}",
            args.n
        )));
    }
    let method: SamplerMethod = args.method.into();
    let sampler = aperture
        .sampler(method)
        .map_err(|e| CliError::BadInput(format!("--method: {e}")))?;
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let mut tries = 0u64;
    let io = |e: std::io::Error| CliError::Runtime(format!("writing stdout: {e}"));
    let result = (|| {
        writeln!(out, "x,y")?;
        for i in 0..args.n {
            let (p, t) = aperture_sample(sampler.as_ref(), args.seed, i);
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
    if method == SamplerMethod::Rejection {
        // Rejection happens before the squeeze, so the rate is the unsqueezed area over π.
        let analytic = aperture.area() * aperture.squeeze() / std::f64::consts::PI;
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
