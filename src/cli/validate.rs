//! `camsim validate`: run the built-in statistical validation suite.

use super::{CliError, EXIT_FAIL, EXIT_OK, check_range};
use crate::validate::{self, ValidateOptions};
use clap::Args;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// Output folder for report.json and plots. Default `validation/out/` (git-ignored).
    #[arg(long, default_value = "validation/out")]
    out: PathBuf,
    /// Family-wise significance level, Šidák-split across the tests; in (0, 0.05]. Default 1e-4.
    #[arg(long, default_value_t = 1e-4)]
    alpha: f64,
    /// Base seed (any u64). Default 0.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Seeds per sampler × shape, 1..=20. Default 3.
    #[arg(long, default_value_t = 3)]
    seeds: u32,
    /// Run only this group (repeatable): optics, aperture, shutter, poisson, oracle, mitsuba.
    /// Default: all. α is split over the checks of the groups that run.
    #[arg(long = "group")]
    groups: Vec<String>,
    /// Checkout of the camsim repository holding `data/` and `validation/coc_table.csv` (the
    /// stored Mitsuba references). Default: the source directory camsim was built from.
    #[arg(long)]
    data_root: Option<PathBuf>,
    /// Measure validate's own false-alarm rate instead of running once: run the suite for the
    /// K base seeds `--seed`, `--seed + 1`, ..., count the seeds on which a goodness-of-fit check
    /// failed, and write `false_alarm.json`. K in [1, 1000]. Exits 1 when the count is
    /// inconsistent with α (binomial tail < 1e-3).
    #[arg(long, value_name = "K")]
    false_alarm_seeds: Option<u64>,
}

pub fn run(args: &ValidateArgs) -> Result<i32, CliError> {
    let alpha = check_range("--alpha", args.alpha, f64::MIN_POSITIVE, 0.05)?;
    if !(1..=20).contains(&args.seeds) {
        return Err(CliError::BadInput(format!(
            "--seeds must be an integer in [1, 20], got {}",
            args.seeds
        )));
    }
    if let Some(bad) = args
        .groups
        .iter()
        .find(|g| !validate::GROUPS.contains(&g.as_str()))
    {
        return Err(CliError::BadInput(format!(
            "--group must be one of {}, got {bad:?}",
            validate::GROUPS.join(", ")
        )));
    }
    let options = ValidateOptions {
        alpha,
        seed: args.seed,
        seeds_per_check: args.seeds,
        groups: args.groups.clone(),
        data_root: args
            .data_root
            .clone()
            .unwrap_or_else(validate::default_data_root),
    };
    if let Some(k) = args.false_alarm_seeds {
        return false_alarm(&options, k, &args.out);
    }
    let report = validate::run(&options);
    print!("{}", report.table());
    validate::write_report(&report, &args.out).map_err(|e| {
        CliError::Runtime(format!("writing the report to {}: {e}", args.out.display()))
    })?;
    validate::write_plots(&args.out, args.seed)
        .map_err(|e| CliError::Runtime(format!("writing plots to {}: {e}", args.out.display())))?;
    println!(
        "report: {} (plots beside it)",
        args.out.join("report.json").display()
    );
    Ok(if report.passed { EXIT_OK } else { EXIT_FAIL })
}

/// Binomial tail below which `--false-alarm-seeds` reports the count as inconsistent with α.
const FALSE_ALARM_LEVEL: f64 = 1e-3;

fn false_alarm(options: &ValidateOptions, k: u64, out: &std::path::Path) -> Result<i32, CliError> {
    if !(1..=1000).contains(&k) {
        return Err(CliError::BadInput(format!(
            "--false-alarm-seeds must be an integer in [1, 1000], got {k}"
        )));
    }
    let seeds: Vec<u64> = (0..k).map(|i| options.seed.wrapping_add(i)).collect();
    let run = validate::false_alarm::measure(options, &seeds);
    print!("{}", run.table());
    let json = serde_json::to_vec_pretty(&run).map_err(|e| CliError::Runtime(e.to_string()))?;
    crate::io::create_dir_all(out).map_err(|e| CliError::Runtime(e.to_string()))?;
    let path = out.join("false_alarm.json");
    crate::io::write_bytes_atomic(&path, &json)
        .map_err(|e| CliError::Runtime(format!("writing {}: {e}", path.display())))?;
    println!("summary: {}", path.display());
    Ok(if run.binomial_p >= FALSE_ALARM_LEVEL {
        EXIT_OK
    } else {
        EXIT_FAIL
    })
}
