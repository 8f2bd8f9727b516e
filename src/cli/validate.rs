//! `camsim validate`: run the built-in statistical validation suite.

use super::{CliError, EXIT_FAIL, EXIT_OK, check_range};
use crate::shader::study::report::{StudySize, run_all};
use crate::shader::study::scenes::default_data_dir;
use crate::validate::{self, ValidateOptions};
use clap::{Args, ValueEnum};
use std::path::PathBuf;

/// `--suite` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SuiteArg {
    /// The statistical validation suite (samplers, shutters, Poisson sets, CoC, twins).
    Stats,
    /// The shader studies (issue 12): hash table, grain checks, gather and accumulation DoF,
    /// velocity-buffer and TAA motion blur against exact answers; tables and figures.
    Shader,
}

/// `--size` values of the shader suite.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SizeArg {
    /// The scenes as authored (96 × 64), the full hash battery, up to 256 frames and passes.
    Full,
    /// Half resolution, the reduced battery, up to 64 frames and passes.
    Reduced,
}

#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// Which suite. Default stats.
    #[arg(long, value_enum, default_value_t = SuiteArg::Stats)]
    suite: SuiteArg,
    /// Output folder. Default `validation/out/` (git-ignored) for stats, `validation/shader/`
    /// for shader.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Shader suite: study size. Default full.
    #[arg(long, value_enum, default_value_t = SizeArg::Full)]
    size: SizeArg,
    /// Shader suite: the repository's data/ folder (the study scenes). Default: the source
    /// tree's.
    #[arg(long)]
    data: Option<PathBuf>,
    /// Family-wise significance level, Šidák-split across the tests; in (0, 0.05]. Default 1e-4.
    #[arg(long, default_value_t = 1e-4)]
    alpha: f64,
    /// Base seed (any u64). Default 0.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Seeds per sampler × shape, 1..=20. Default 3.
    #[arg(long, default_value_t = 3)]
    seeds: u32,
    /// Checkout of the camsim repository holding `data/` and `validation/coc_table.csv` (the
    /// stored Mitsuba references). Default: the source directory camsim was built from.
    #[arg(long)]
    data_root: Option<PathBuf>,
}

pub fn run(args: &ValidateArgs) -> Result<i32, CliError> {
    if args.suite == SuiteArg::Shader {
        return run_shader(args);
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("validation/out"));
    let alpha = check_range("--alpha", args.alpha, f64::MIN_POSITIVE, 0.05)?;
    if !(1..=20).contains(&args.seeds) {
        return Err(CliError::BadInput(format!(
            "--seeds must be an integer in [1, 20], got {}",
            args.seeds
        )));
    }
    let options = ValidateOptions {
        alpha,
        seed: args.seed,
        seeds_per_check: args.seeds,
        data_root: args
            .data_root
            .clone()
            .unwrap_or_else(validate::default_data_root),
    };
    let report = validate::run(&options);
    print!("{}", report.table());
    validate::write_report(&report, &out)
        .map_err(|e| CliError::Runtime(format!("writing the report to {}: {e}", out.display())))?;
    validate::write_plots(&out, args.seed)
        .map_err(|e| CliError::Runtime(format!("writing plots to {}: {e}", out.display())))?;
    println!(
        "report: {} (plots beside it)",
        out.join("report.json").display()
    );
    Ok(if report.passed { EXIT_OK } else { EXIT_FAIL })
}

fn run_shader(args: &ValidateArgs) -> Result<i32, CliError> {
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("validation/shader"));
    let data = args.data.clone().unwrap_or_else(default_data_dir);
    let size = match args.size {
        SizeArg::Full => StudySize::Full,
        SizeArg::Reduced => StudySize::Reduced,
    };
    let summary = run_all(&out, &data, size).map_err(CliError::Runtime)?;
    print!("{}", summary.markdown);
    println!("tables and figures: {}", out.display());
    Ok(if summary.passed() { EXIT_OK } else { EXIT_FAIL })
}
