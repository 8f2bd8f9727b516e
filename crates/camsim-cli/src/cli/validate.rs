//! `camsim validate`: run the built-in statistical validation suite.

use super::progress::Bar;
use super::{CliError, EXIT_FAIL, EXIT_OK, check_range, html};
use camsim_lab::html::Row;
use camsim_lab::shader::study::report::{STUDY_STEPS, StudySize, run_all_with_progress};
use camsim_lab::shader::study::scenes::default_data_dir;
use camsim_lab::validate::{self, ValidateOptions};
use clap::{Args, ValueEnum};
use std::path::PathBuf;

/// `--suite` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SuiteArg {
    /// The statistical validation suite (samplers, shutters, Poisson sets, CoC, oracle,
    /// Mitsuba, twins; under a minute).
    #[value(alias = "stats")]
    Default,
    /// check-image's false-alarm rate and power over many seeds (~40 min of one core at the
    /// defaults; writes calibration.md and calibration.json to `--out`; sizes: `--spp`,
    /// `--trials`, `--min-trials`, `--power-spp`, `--power-trials`; `--alpha` and `--seeds` do
    /// not apply).
    Calibration,
    /// Two-level test of check-image's pseudo-randomised PIT: KS of the global p-values of
    /// ≥ 2000 correct renders per row against U(0, 1) at α = 1e-4, with power twins (seconds
    /// to minutes; writes pit.md and pit.json to `--out`; sizes: `--spp`, `--trials`).
    Pit,
    /// `camsim compare`'s false-alarm rate (bounded and normal statistics) on correct render
    /// pairs and its power against wrong lenses (minutes; writes compare.md and compare.json to
    /// `--out`; `--quick`: 1 and 4 spp on one scene; `--study` applies).
    Compare,
    /// The shader studies (issue 12): hash table, grain checks, gather and accumulation DoF,
    /// velocity-buffer and TAA motion blur against exact answers; tables and figures.
    Shader,
}

/// `--study` values of the calibration suite.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum StudyArg {
    /// False alarms and power.
    Both,
    /// Only the false-alarm study (correct renders).
    FalseAlarm,
    /// Only the power study (distorted renders).
    Power,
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
    /// Which suite. Default `default`.
    #[arg(long, value_enum, default_value_t = SuiteArg::Default)]
    suite: SuiteArg,
    /// Print the report as JSON (what `report.json`, `calibration.json` or `compare.json` hold)
    /// instead of the table; the files are written as without it. Not with `--suite shader`.
    #[arg(long)]
    json: bool,
    /// Output folder. Default `validation/out/` under `--data-root` (git-ignored) for `default`,
    /// `calibration` and `compare`, `validation/out/shader/` for `shader`: no default overwrites
    /// the committed results (regenerate `validation/shader/` with `--out validation/shader`).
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
    /// Run only this group (repeatable): optics, aperture, shutter, poisson, oracle, mitsuba, lens.
    /// Default: all. α is split over the checks of the groups that run.
    #[arg(long = "group")]
    groups: Vec<String>,
    /// Checkout of the camsim repository holding `data/` and `validation/coc_table.csv` (the
    /// stored Mitsuba references). Default: the source directory camsim was built from.
    #[arg(long)]
    data_root: Option<PathBuf>,
    /// Calibration suite only: the reduced version CI runs (two scenes, spp 1 and 16, 40 seeds,
    /// one power cell).
    #[arg(long)]
    quick: bool,
    /// Calibration suite only: run only this scene (repeatable; a name under `data/scenes/`
    /// without `.json`, e.g. `oracle_occlusion`). Render seeds are hashed from the scene, so a
    /// filtered run reproduces the full run's rows exactly. Default: every scene of the suite.
    #[arg(long = "scene", value_name = "NAME")]
    scenes: Vec<String>,
    /// Calibration suite only: which study runs. Default both.
    #[arg(long, value_enum, default_value_t = StudyArg::Both)]
    study: StudyArg,
    /// Calibration and PIT suites: spp of the false-alarm rows, comma-separated, each in
    /// [1, 2^20]. Default 1,4,16,64,256,1024,4096,16384,65536 (calibration), 1,16 (pit).
    #[arg(long, value_delimiter = ',', value_name = "N,...")]
    spp: Vec<u32>,
    /// Calibration suite: renders per false-alarm row at spp up to 256 (above, trials·256/spp,
    /// never below `--min-trials`); PIT suite: renders per row. In [1, 100000]. Default 100
    /// (calibration), 2000 (pit).
    #[arg(long, value_name = "K")]
    trials: Option<u32>,
    /// Calibration suite: the fewest renders of a false-alarm row, in [1, --trials]. Default 16.
    #[arg(long, value_name = "K")]
    min_trials: Option<u32>,
    /// Calibration suite: the power study's spp ladder, comma-separated, each in [1, 2^20]
    /// (it stops at the first spp reaching 90 % power). Default 16,64,256,1024,4096,16384.
    #[arg(long, value_delimiter = ',', value_name = "N,...")]
    power_spp: Vec<u32>,
    /// Calibration suite: renders per power cell, in [1, 100000]. Default 20.
    #[arg(long, value_name = "K")]
    power_trials: Option<u32>,
    /// Calibration suite: reuse the rows of `calibration.json` in `--out` (written after every
    /// row, so a run cut off leaves a partial report) and run only the missing ones. Refused
    /// unless that report comes from the same build, seed and tolerance.
    #[arg(long)]
    resume: bool,
    /// Calibration and compare suites: run nothing; redraw `figures/` and `index.html` in
    /// `--out` from a stored report (`calibration.json`, `compare.json`), leaving the report's
    /// `.json` and `.md` as they are. Exit code: the stored report's verdict.
    #[arg(long, value_name = "JSON", conflicts_with = "resume")]
    figures_from: Option<PathBuf>,
    /// Measure validate's own false-alarm rate instead of running once: run the suite for the
    /// K base seeds `--seed`, `--seed + 1`, ..., count the seeds on which a goodness-of-fit check
    /// failed, and write `false_alarm.json`. K in [1, 1000]. Exits 1 when the count is
    /// inconsistent with α (binomial tail < 1e-3).
    #[arg(long, value_name = "K")]
    false_alarm_seeds: Option<u64>,
    /// No progress bar (it is drawn only on a terminal anyway).
    #[arg(long)]
    quiet: bool,
}

/// `validation/out/` of the data root (git-ignored in a checkout), not of the working directory:
/// the data comes from the source tree, so its results go there too, and never over a committed
/// file.
fn default_out(args: &ValidateArgs) -> PathBuf {
    data_root(args).join("validation/out")
}

fn data_root(args: &ValidateArgs) -> PathBuf {
    args.data_root
        .clone()
        .unwrap_or_else(validate::default_data_root)
}

/// The command line as run, with the program named `camsim`, for the reports' provenance.
fn command_line() -> String {
    std::iter::once("camsim".to_string())
        .chain(std::env::args().skip(1))
        .collect::<Vec<_>>()
        .join(" ")
}

const MAX_TRIALS: u32 = 100_000;
const MAX_STUDY_SPP: u32 = 1 << 20;

fn check_spp_list(flag: &str, spp: &[u32]) -> Result<(), CliError> {
    match spp.iter().find(|&&n| !(1..=MAX_STUDY_SPP).contains(&n)) {
        Some(bad) => Err(CliError::BadInput(format!(
            "{flag} must be integers in [1, {MAX_STUDY_SPP}], got {bad}"
        ))),
        None => Ok(()),
    }
}

fn check_trials(flag: &str, k: Option<u32>, max: u32) -> Result<Option<u32>, CliError> {
    match k {
        Some(k) if !(1..=max).contains(&k) => Err(CliError::BadInput(format!(
            "{flag} must be an integer in [1, {max}], got {k}"
        ))),
        _ => Ok(k),
    }
}

/// Apply the size flags to the calibration options.
fn size_calibration(
    options: &mut camsim_lab::validate::calibration::CalibrationOptions,
    args: &ValidateArgs,
) -> Result<(), CliError> {
    check_spp_list("--spp", &args.spp)?;
    check_spp_list("--power-spp", &args.power_spp)?;
    if !args.spp.is_empty() {
        options.spp.clone_from(&args.spp);
    }
    if !args.power_spp.is_empty() {
        options.power_spp.clone_from(&args.power_spp);
    }
    if let Some(k) = check_trials("--trials", args.trials, MAX_TRIALS)? {
        options.trials.full = k;
        options.trials.min = options.trials.min.min(k);
    }
    if let Some(k) = check_trials("--min-trials", args.min_trials, options.trials.full)? {
        options.trials.min = k;
    }
    if let Some(k) = check_trials("--power-trials", args.power_trials, MAX_TRIALS)? {
        options.power_trials = k;
    }
    Ok(())
}

fn run_calibration(args: &ValidateArgs) -> Result<i32, CliError> {
    if let Some(json) = &args.figures_from {
        let out = args.out.clone().unwrap_or_else(|| default_out(args));
        return super::suite_pages::calibration_from(json, &out);
    }
    use camsim_lab::validate::calibration::{self, CalibrationOptions, Provenance};
    let root = data_root(args);
    let mut options = if args.quick {
        calibration::quick_options()
    } else {
        CalibrationOptions::for_data_root(&root)
    };
    options.seed = args.seed;
    options.scene_dir = root.join("data/scenes");
    size_calibration(&mut options, args)?;
    select_calibration(&mut options, &args.scenes, args.study)?;
    let provenance = Provenance {
        command: command_line(),
    };
    let out = args.out.clone().unwrap_or_else(|| default_out(args));
    if args.resume {
        options.resume = Some(resumable_report(&out, &options, &provenance)?);
    }
    let mut checkpoint_error = None;
    let rows = options.scenes.len() * options.samplers.len() * options.spp.len()
        + options.power_scenes.len() * options.distortions.len() * options.power_spp.len();
    let bar = Bar::new(rows as u64, "rows", args.quiet);
    let report = calibration::run(
        &options,
        &provenance,
        calibration::JUDGE_LABEL,
        &calibration::rejects,
        &mut |line, so_far| {
            bar.println(line);
            bar.step("");
            if let Err(e) = write_report(&out, "calibration", &so_far.markdown(), so_far) {
                checkpoint_error.get_or_insert(e);
            }
        },
    );
    if let Some(e) = checkpoint_error {
        return Err(e);
    }
    drop(bar);
    let md = report.markdown();
    let out = publish(args, "calibration", &md, &report)?;
    super::suite_pages::calibration_pages(&out, &report, &md)?;
    Ok(if report.calibrated() {
        EXIT_OK
    } else {
        EXIT_FAIL
    })
}

fn run_pit(args: &ValidateArgs) -> Result<i32, CliError> {
    use camsim_lab::validate::pit_study::{self, PitOptions};
    let root = data_root(args);
    let mut options = PitOptions::for_data_root(&root);
    options.seed = args.seed;
    check_spp_list("--spp", &args.spp)?;
    if !args.spp.is_empty() {
        options.spp.clone_from(&args.spp);
    }
    if let Some(k) = check_trials("--trials", args.trials, MAX_TRIALS)? {
        options.trials = k;
    }
    if !args.scenes.is_empty() {
        let all = camsim_lab::validate::calibration::oracle_scene_names(&options.scene_dir);
        if let Some(bad) = args.scenes.iter().find(|s| !all.contains(s)) {
            return Err(CliError::BadInput(format!(
                "--scene must be one of {}, got {bad:?}",
                all.join(", ")
            )));
        }
        options.scenes.clone_from(&args.scenes);
    }
    // One step per row: each scene at each spp, the fixed-seed row, then the twins.
    let rows = options.scenes.len() * options.spp.len()
        + usize::from(!options.scenes.is_empty() && !options.spp.is_empty())
        + options.twins.len();
    let bar = Bar::new(rows as u64, "rows", args.quiet);
    let report = pit_study::run(&options, &command_line(), &mut |line| {
        bar.println(line);
        bar.step("");
    });
    drop(bar);
    publish(args, "pit", &report.markdown(), &report)?;
    Ok(if report.passed() { EXIT_OK } else { EXIT_FAIL })
}

/// The report in `out/calibration.json` that `--resume` continues, if this run may reuse it.
fn resumable_report(
    out: &std::path::Path,
    options: &camsim_lab::validate::calibration::CalibrationOptions,
    provenance: &camsim_lab::validate::calibration::Provenance,
) -> Result<camsim_lab::validate::calibration::CalibrationReport, CliError> {
    use camsim_lab::validate::calibration::{self, CalibrationReport};
    let path = out.join("calibration.json");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| CliError::BadInput(format!("--resume: {}: {e}", path.display())))?;
    let old: CalibrationReport = serde_json::from_str(&text)
        .map_err(|e| CliError::BadInput(format!("--resume: {}: {e}", path.display())))?;
    let fresh = CalibrationReport::new(options, provenance, calibration::JUDGE_LABEL);
    match old.resumable_by(&fresh) {
        Some(why) => Err(CliError::BadInput(format!(
            "--resume: {} cannot be continued: {why}",
            path.display()
        ))),
        None => Ok(old),
    }
}

/// Write `STEM.md` and `STEM.json` (the report) to `out`, atomically.
fn write_report(
    out: &std::path::Path,
    stem: &str,
    md: &str,
    report: &impl serde::Serialize,
) -> Result<(), CliError> {
    let json = serde_json::to_string_pretty(report)
        .map_err(|e| CliError::Runtime(format!("serialising the report: {e}")))?;
    camsim::io::create_dir_all(out)
        .map_err(|e| CliError::Runtime(format!("--out {}: {e}", out.display())))?;
    for (ext, bytes) in [("md", md.as_bytes()), ("json", json.as_bytes())] {
        camsim::io::write_bytes_atomic(&out.join(format!("{stem}.{ext}")), bytes)
            .map_err(|e| CliError::Runtime(e.to_string()))?;
    }
    Ok(())
}

/// Print `md` and write `STEM.md` and `STEM.json` (the report) to `--out` (default
/// [`default_out`]), atomically; returns the folder.
fn publish(
    args: &ValidateArgs,
    stem: &str,
    md: &str,
    report: &impl serde::Serialize,
) -> Result<PathBuf, CliError> {
    if args.json {
        let json = serde_json::to_string_pretty(report)
            .map_err(|e| CliError::Runtime(format!("serialising the report: {e}")))?;
        println!("{json}");
    } else {
        print!("{md}");
    }
    let out = args.out.clone().unwrap_or_else(|| default_out(args));
    write_report(&out, stem, md, report)?;
    Ok(out)
}

fn run_compare(args: &ValidateArgs) -> Result<i32, CliError> {
    if let Some(json) = &args.figures_from {
        let out = args.out.clone().unwrap_or_else(|| default_out(args));
        return super::suite_pages::compare_from(json, &out);
    }
    use camsim_lab::validate::compare_study::{self, CompareStudyOptions};
    let root = data_root(args);
    let mut options = if args.quick {
        CompareStudyOptions::quick(&root)
    } else {
        CompareStudyOptions::for_data_root(&root)
    };
    options.seed = args.seed;
    match args.study {
        StudyArg::Both => {}
        StudyArg::FalseAlarm => options.power_scenes.clear(),
        StudyArg::Power => options.scenes.clear(),
    }
    let cells = options.scenes.len() * options.spp_pairs.len()
        + options.power_scenes.len() * options.distortions.len() * options.power_spp.len();
    let bar = Bar::new(cells as u64, "rows", args.quiet);
    let report = compare_study::run(&options, &command_line(), &mut |line| {
        bar.println(line);
        bar.step("");
    });
    drop(bar);
    let md = report.markdown();
    let out = publish(args, "compare", &md, &report)?;
    super::suite_pages::compare_pages(&out, &report, &md)?;
    Ok(if report.bounded_calibrated() {
        EXIT_OK
    } else {
        EXIT_FAIL
    })
}

/// Apply `--scene` and `--study` to the calibration options.
fn select_calibration(
    options: &mut camsim_lab::validate::calibration::CalibrationOptions,
    scenes: &[String],
    study: StudyArg,
) -> Result<(), CliError> {
    let all = camsim_lab::validate::calibration::oracle_scene_names(&options.scene_dir);
    if let Some(bad) = scenes.iter().find(|s| !all.contains(s)) {
        return Err(CliError::BadInput(format!(
            "--scene must be one of {}, got {bad:?}",
            all.join(", ")
        )));
    }
    if !scenes.is_empty() {
        options.scenes.retain(|s| scenes.contains(s));
        options.power_scenes.retain(|s| scenes.contains(s));
    }
    match study {
        StudyArg::Both => {}
        StudyArg::FalseAlarm => options.power_scenes.clear(),
        StudyArg::Power => options.scenes.clear(),
    }
    Ok(())
}

pub fn run(args: &ValidateArgs) -> Result<i32, CliError> {
    if args.suite == SuiteArg::Calibration {
        return run_calibration(args);
    }
    if args.suite == SuiteArg::Pit {
        return run_pit(args);
    }
    if args.suite == SuiteArg::Shader {
        return run_shader(args);
    }
    if args.suite == SuiteArg::Compare {
        return run_compare(args);
    }
    let out = args.out.clone().unwrap_or_else(|| default_out(args));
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
    validate::check_data_root(&options)
        .map_err(|e| CliError::BadInput(format!("--data-root: {e}")))?;
    if let Some(k) = args.false_alarm_seeds {
        return false_alarm(&options, k, &out);
    }
    let progress = GroupBar {
        bar: std::sync::OnceLock::new(),
        quiet: args.quiet,
    };
    let report = validate::run_with_progress(&options, &progress);
    drop(progress);
    if args.json {
        let json = serde_json::to_string_pretty(&report)
            .map_err(|e| CliError::Runtime(format!("serialising the report: {e}")))?;
        println!("{json}");
    } else {
        print!("{}", report.table());
    }
    validate::write_report(&report, &out)
        .map_err(|e| CliError::Runtime(format!("writing the report to {}: {e}", out.display())))?;
    validate::write_plots_for(&out, args.seed, &options.groups)
        .map_err(|e| CliError::Runtime(format!("writing plots to {}: {e}", out.display())))?;
    let html = super::html::validate_report(&out, &report)?;
    if !args.json {
        println!(
            "report: {} and {} (figures beside them)",
            out.join("report.json").display(),
            html.display()
        );
    }
    Ok(if report.passed { EXIT_OK } else { EXIT_FAIL })
}

fn run_shader(args: &ValidateArgs) -> Result<i32, CliError> {
    if args.json {
        return Err(CliError::BadInput(
            "--json does not apply to --suite shader (its results are tables and figures)".into(),
        ));
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_out(args).join("shader"));
    let data = args.data.clone().unwrap_or_else(default_data_dir);
    let size = match args.size {
        SizeArg::Full => StudySize::Full,
        SizeArg::Reduced => StudySize::Reduced,
    };
    let bar = Bar::new(STUDY_STEPS, "study steps", args.quiet);
    let summary = run_all_with_progress(&out, &data, size, &|step| bar.step(step))
        .map_err(CliError::Runtime)?;
    drop(bar);
    print!("{}", summary.markdown);
    let checks = summary
        .checks
        .iter()
        .map(|(name, passed)| Row {
            group: "shader".into(),
            name: name.clone(),
            passed: *passed,
            ..Row::default()
        })
        .collect();
    html::suite_report(
        &out,
        "camsim validate --suite shader",
        checks,
        &out.join("figures"),
        &summary.markdown,
    )?;
    println!("tables and figures: {}", out.display());
    Ok(if summary.passed() { EXIT_OK } else { EXIT_FAIL })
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
    camsim::io::create_dir_all(out).map_err(|e| CliError::Runtime(e.to_string()))?;
    let path = out.join("false_alarm.json");
    camsim::io::write_bytes_atomic(&path, &json)
        .map_err(|e| CliError::Runtime(format!("writing {}: {e}", path.display())))?;
    println!("summary: {}", path.display());
    Ok(if run.binomial_p >= FALSE_ALARM_LEVEL {
        EXIT_OK
    } else {
        EXIT_FAIL
    })
}

/// validate's bar over its groups of checks, created when the suite says how many there are.
struct GroupBar {
    bar: std::sync::OnceLock<Bar>,
    quiet: bool,
}

impl validate::ValidateProgress for GroupBar {
    fn start(&self, plans: usize) {
        let _ = self
            .bar
            .set(Bar::new(plans as u64, "check groups", self.quiet));
    }
    fn plan_done(&self, group: &str) {
        if let Some(bar) = self.bar.get() {
            bar.step(group);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use camsim_lab::validate::calibration::CalibrationOptions;

    #[test]
    fn scene_and_study_select_the_calibration_rows() {
        let full = CalibrationOptions::default;
        let mut o = full();
        assert!(o.scenes.len() > 3);
        select_calibration(&mut o, &["oracle_occlusion".into()], StudyArg::Power).unwrap();
        assert!(o.scenes.is_empty());
        assert_eq!(o.power_scenes, ["oracle_occlusion"]);
        let mut o = full();
        select_calibration(&mut o, &["oracle_wide".into()], StudyArg::Both).unwrap();
        assert_eq!(o.scenes, ["oracle_wide"]);
        assert_eq!(
            o.power_scenes,
            ["oracle_wide"],
            "every scene has a power study"
        );
        let mut o = full();
        select_calibration(&mut o, &[], StudyArg::FalseAlarm).unwrap();
        assert!(o.power_scenes.is_empty() && o.scenes == full().scenes);
        assert!(select_calibration(&mut full(), &["nope".into()], StudyArg::Both).is_err());
    }
}
