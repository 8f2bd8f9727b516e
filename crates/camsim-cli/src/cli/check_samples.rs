//! `camsim check-samples <target> FILE`: run the statistical harness on samples another program
//! made. Exit 0 pass, 1 fail, 2 bad input.
//!
//! Targets are subcommands of [`CheckTarget`]; add a variant (e.g. `Shutter`) and a match arm.

use super::sample::ApertureShapeArgs;
use super::{CliError, EXIT_FAIL, EXIT_OK, check_range};
use camsim::stats::chi2::{Chi2Config, Chi2Outcome, Chi2Verdict, chi2_uniform_2d};
use clap::{Args, Subcommand};
use glam::DVec2;
use std::io::{BufRead, BufReader, Read};
use std::path::PathBuf;

/// `camsim check-samples`.
#[derive(Debug, Args)]
pub struct CheckSamplesArgs {
    #[command(subcommand)]
    target: CheckTarget,
}

/// What the samples are supposed to be distributed over.
#[derive(Debug, Subcommand)]
pub enum CheckTarget {
    /// Points claimed uniform over an aperture (CSV `x,y`, unit circumradius): 2D χ² test.
    Aperture(CheckApertureArgs),
    /// Times claimed to follow a shutter curve (header `t`, one per line): KS test.
    Shutter(super::shutter_cli::CheckShutterArgs),
}

pub fn run(args: &CheckSamplesArgs) -> Result<i32, CliError> {
    match &args.target {
        CheckTarget::Aperture(a) => run_aperture(a),
        CheckTarget::Shutter(a) => super::shutter_cli::run_check_shutter(a),
    }
}

/// `camsim check-samples aperture`.
#[derive(Debug, Args)]
pub struct CheckApertureArgs {
    #[command(flatten)]
    aperture: ApertureShapeArgs,
    /// CSV file with one `x,y` point per line (optional `x,y` header, `#` comments); `-` = stdin.
    file: String,
    /// Histogram cells per axis: odd integer in [3, 1001]. Default 31.
    #[arg(long, default_value_t = 31)]
    resolution: usize,
    /// Family-wise significance level, in (0, 0.5]. Default 1e-4.
    #[arg(long, default_value_t = 1e-4)]
    alpha: f64,
    /// Number of tests in the family for the Šidák correction, integer ≥ 1. Default 1.
    #[arg(long, default_value_t = 1)]
    tests: usize,
    /// Directory to write observed/expected tables and a heat map into on failure. Default: none.
    #[arg(long)]
    dump_dir: Option<PathBuf>,
    /// Print the outcome as one JSON object.
    #[arg(long)]
    json: bool,
}

fn run_aperture(args: &CheckApertureArgs) -> Result<i32, CliError> {
    let aperture = args.aperture.build()?;
    if args.resolution.is_multiple_of(2) || !(3..=1001).contains(&args.resolution) {
        return Err(CliError::BadInput(format!(
            "--resolution must be an odd integer in [3, 1001], got {}",
            args.resolution
        )));
    }
    check_range("--alpha", args.alpha, f64::MIN_POSITIVE, 0.5)?;
    if args.tests == 0 {
        return Err(CliError::BadInput(
            "--tests must be an integer ≥ 1, got 0".into(),
        ));
    }
    let samples = read_points(&args.file)?;
    let config = Chi2Config {
        resolution: args.resolution,
        alpha: args.alpha,
        test_count: args.tests,
        min_expected: 5.0,
        dump_dir: args.dump_dir.clone(),
        label: "check-samples-aperture".into(),
    };
    let outcome = chi2_uniform_2d(&aperture, &samples, &config)
        .map_err(|e| CliError::BadInput(format!("{}: {e}", args.file)))?;
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&outcome).expect("outcome serialises")
        );
    } else {
        print_text(&outcome, args);
        if outcome.low_power {
            println!(
                "warning      {} of {} cells pooled: too few samples for --resolution {}, so \
                 the test has little power; give more samples or a smaller --resolution",
                outcome.pooled_cells,
                outcome.resolution * outcome.resolution,
                outcome.resolution
            );
        }
        let farthest = samples.iter().map(|p| p.length()).fold(0.0, f64::max);
        if matches!(outcome.verdict, Chi2Verdict::OutsideDomain { .. }) && farthest > 2.0 {
            // Points in mm or metres rather than at unit circumradius are the usual cause.
            println!(
                "hint         the farthest point is {farthest:.4} from the centre: points are \
                 lens-plane coordinates at unit circumradius; divide by the aperture's radius"
            );
        }
    }
    Ok(if outcome.passed { EXIT_OK } else { EXIT_FAIL })
}

fn print_text(o: &Chi2Outcome, args: &CheckApertureArgs) {
    println!("samples      {}", o.sample_count);
    println!(
        "statistic    {:.4}  (dof {}, {}×{} cells, {} pooled)",
        o.statistic, o.dof, o.resolution, o.resolution, o.pooled_cells
    );
    println!("p-value      {:e}", o.p_value);
    println!(
        "alpha        {:e}  (Šidák: family {:e} over {} test(s))",
        o.alpha_per_test, args.alpha, args.tests
    );
    let verdict = match &o.verdict {
        Chi2Verdict::Pass => "PASS: consistent with uniform over the aperture".to_string(),
        Chi2Verdict::Rejected => "FAIL: uniformity rejected (p < alpha)".to_string(),
        Chi2Verdict::OutsideDomain { count, first } => format!(
            "FAIL: {count} sample(s) outside the aperture, first ({}, {})",
            first[0], first[1]
        ),
        Chi2Verdict::SamplesInZeroPdfCells { count } => {
            format!("FAIL: {count} sample(s) in cells of zero expected count")
        }
        Chi2Verdict::TooFewDegreesOfFreedom => {
            "FAIL: too few samples for a χ² test at this resolution".to_string()
        }
    };
    println!("verdict      {verdict}");
    if let Some(d) = &o.dump {
        println!("tables       {}", d.display());
    }
}

/// Read `x,y` points from a file or stdin (`-`); bad lines name their line number.
fn read_points(file: &str) -> Result<Vec<DVec2>, CliError> {
    let reader: Box<dyn Read> = if file == "-" {
        Box::new(std::io::stdin())
    } else {
        Box::new(
            std::fs::File::open(file)
                .map_err(|e| CliError::BadInput(format!("cannot open `{file}`: {e}")))?,
        )
    };
    let mut points = Vec::new();
    for (index, line) in BufReader::new(reader).lines().enumerate() {
        let line_no = index + 1;
        let line = line.map_err(|e| CliError::BadInput(format!("{file}: line {line_no}: {e}")))?;
        let text = line.trim();
        if text.is_empty() || text.starts_with('#') {
            continue;
        }
        if points.is_empty() && text.replace(' ', "").eq_ignore_ascii_case("x,y") {
            continue;
        }
        points.push(parse_point(text).ok_or_else(|| {
            CliError::BadInput(format!(
                "{file}: line {line_no}: expected `x,y` with two finite numbers, got `{text}`"
            ))
        })?);
    }
    if points.is_empty() {
        return Err(CliError::BadInput(format!("{file}: no samples")));
    }
    Ok(points)
}

fn parse_point(text: &str) -> Option<DVec2> {
    let mut fields = text.split(',').map(str::trim);
    let x: f64 = fields.next()?.parse().ok()?;
    let y: f64 = fields.next()?.parse().ok()?;
    (fields.next().is_none() && x.is_finite() && y.is_finite()).then_some(DVec2::new(x, y))
}
