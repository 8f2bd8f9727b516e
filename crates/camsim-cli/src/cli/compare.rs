//! `camsim compare A.exr B.exr --spp-a N --spp-b M`: the verdict for two renders of one scene when
//! no oracle exists ([`RenderPair`]). Default statistic: distribution-free bounds for samples in
//! `[0, M]` (`--sample-max` or `--scene`), calibrated at every spp; `--statistic normal` keeps
//! the approximate normal z.

use super::check_image::{print_verdict, write_diagnostics};
use super::{CliError, EXIT_FAIL, EXIT_OK, check_range};
use camsim::io::{ExrImage, IoError, SampleType, read_exr};
use camsim::oracle::pair::{BoundedOptions, PairRounding, PairStatistic, RenderPair};
use camsim::oracle::rounding::{ACCUMULATOR_ATTRIBUTE, Accumulator};
use clap::{Args, ValueEnum};
use std::path::PathBuf;

/// `--statistic` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum StatisticArg {
    /// Bernstein/Hoeffding bounds for samples in [0, M]: false-alarm rate ≤ α at every spp.
    Bounded,
    /// Normal z per entry and global χ²: approximate, false-alarms at low spp.
    Normal,
}

/// Arguments of `camsim compare`.
///
/// Variance of each image, first match wins:
/// 1. `--var-a`/`--var-b`: an EXR whose R, G, B are the one-sample variance (divided by the spp);
/// 2. channels `R.var, G.var, B.var`: variance of the pixel mean (camsim render), used as is;
/// 3. channels `R.var1spp, G.var1spp, B.var1spp`: one-sample variance (camsim oracle), divided by
///    the spp.
///
/// `--statistic bounded` works without variances too (Hoeffding's bound); `normal` needs them.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// First render (EXR, R, G, B, rows top to bottom).
    pub a: PathBuf,
    /// Second render.
    pub b: PathBuf,
    /// Samples per pixel of A, 1..=1048576.
    #[arg(long)]
    pub spp_a: u32,
    /// Samples per pixel of B, 1..=1048576.
    #[arg(long)]
    pub spp_b: u32,
    /// One-sample variance image for A (R, G, B channels).
    #[arg(long)]
    pub var_a: Option<PathBuf>,
    /// One-sample variance image for B (R, G, B channels).
    #[arg(long)]
    pub var_b: Option<PathBuf>,
    /// Family-wise significance level, in [1e-12, 0.5]; default 1e-4.
    #[arg(long, default_value_t = 1e-4)]
    pub alpha: f64,
    /// Statistic. Default bounded (calibrated; needs --sample-max or --scene).
    #[arg(long, value_enum, default_value_t = StatisticArg::Bounded)]
    pub statistic: StatisticArg,
    /// Upper bound on one camera sample's radiance, the same units as the images: one value, or
    /// R,G,B; each finite and > 0. Every sample of both renders must lie in [0, M].
    #[arg(long)]
    pub sample_max: Option<String>,
    /// Layered scene (JSON) both images render, in the oracle's exact class: the per-sample
    /// bound is its largest emission or background per channel. Used when --sample-max is absent.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// A's variance comes from this many batch means (each one sample of the bound), 2..=1048576.
    /// Default: the spp.
    #[arg(long)]
    pub batches_a: Option<u32>,
    /// B's variance comes from this many batch means, 2..=1048576. Default: the spp.
    #[arg(long)]
    pub batches_b: Option<u32>,
    /// Directory for zscore.exr, error.exr and zscore.png.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

fn variance_of_mean(
    img: &ExrImage,
    var_file: &Option<PathBuf>,
    spp: u32,
    flag: &str,
) -> Result<Option<Vec<[f64; 3]>>, CliError> {
    let bad = |m: String| CliError::BadInput(m);
    let n = f64::from(spp);
    if let Some(p) = var_file {
        let v = read_exr(p).map_err(|e| bad(format!("{flag}: {e}")))?;
        if (v.width, v.height) != (img.width, img.height) {
            return Err(bad(format!("{flag}: size differs from {}", img.path)));
        }
        let rgb = v.rgb(["R", "G", "B"]).map_err(|e| bad(e.to_string()))?;
        return Ok(Some(rgb.into_iter().map(|p| p.map(|x| x / n)).collect()));
    }
    if let Ok(v) = img.rgb(["R.var", "G.var", "B.var"]) {
        return Ok(Some(v));
    }
    if let Ok(v) = img.rgb(["R.var1spp", "G.var1spp", "B.var1spp"]) {
        return Ok(Some(v.into_iter().map(|p| p.map(|x| x / n)).collect()));
    }
    Ok(None)
}

fn no_variance(img: &ExrImage, flag: &str) -> CliError {
    CliError::BadInput(format!(
        "{}: no variance (channels R.var/G.var/B.var or R.var1spp/G.var1spp/B.var1spp); pass {flag} \
         (or use --statistic bounded, which works without)",
        img.path
    ))
}

/// Parse `--sample-max`: `M` or `R,G,B`, each finite and > 0.
pub(crate) fn parse_sample_max(text: &str) -> Result<[f64; 3], CliError> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| {
            CliError::BadInput(format!(
                "--sample-max must be one number or R,G,B, each finite and > 0, got {text:?}"
            ))
        })?;
    BoundedOptions::sample_max_from("--sample-max", &v)
        .map_err(|e| CliError::BadInput(format!("{e} (from {text:?})")))
}

fn sample_max(args: &CompareArgs) -> Result<[f64; 3], CliError> {
    if let Some(t) = &args.sample_max {
        return parse_sample_max(t);
    }
    if let Some(p) = &args.scene {
        let (layered, _) = super::oracle::load_layered(p)
            .map_err(|e| CliError::BadInput(format!("--scene: {e}; pass --sample-max instead")))?;
        return Ok(layered.max_radiance_rgb());
    }
    Err(CliError::BadInput(
        "--statistic bounded needs the per-sample radiance bound: pass --sample-max M (or R,G,B), \
         or --scene S.json for a scene in the oracle's exact class (or --statistic normal, \
         approximate)"
            .into(),
    ))
}

fn samples(flag: &str, batches: Option<u32>, spp: u32) -> Result<u32, CliError> {
    match batches {
        None => Ok(spp),
        Some(k) if (2..=1 << 20).contains(&k) => Ok(k),
        Some(k) => Err(CliError::BadInput(format!(
            "{flag} must be in 2..=1048576, got {k}"
        ))),
    }
}

fn sample_types(img: &ExrImage) -> [SampleType; 3] {
    ["R", "G", "B"].map(|c| img.sample_type(c).unwrap_or_default())
}

/// The accumulator an image records (`camsim/accumulator`), else unknown (recursive f32).
fn accumulator(img: &ExrImage) -> Accumulator {
    img.text_attributes
        .get(ACCUMULATOR_ATTRIBUTE)
        .and_then(|name| Accumulator::from_name(name))
        .unwrap_or_default()
}

/// Run `camsim compare`.
pub fn run(args: &CompareArgs) -> Result<i32, CliError> {
    for (flag, spp) in [("--spp-a", args.spp_a), ("--spp-b", args.spp_b)] {
        if spp == 0 || spp > 1 << 20 {
            return Err(CliError::BadInput(format!(
                "{flag} must be in 1..=1048576, got {spp}"
            )));
        }
    }
    let alpha = check_range("--alpha", args.alpha, 1e-12, 0.5)?;
    let mut inputs = vec![args.a.as_path(), args.b.as_path()];
    inputs.extend(
        [&args.var_a, &args.var_b, &args.scene]
            .into_iter()
            .flatten()
            .map(|p| p.as_path()),
    );
    super::check_image::refuse_diagnostics_over_inputs(args.out.as_deref(), &inputs)?;
    let bounded = match args.statistic {
        StatisticArg::Bounded => Some(BoundedOptions::new(
            [
                samples("--batches-a", args.batches_a, args.spp_a)?,
                samples("--batches-b", args.batches_b, args.spp_b)?,
            ],
            sample_max(args)?,
        )),
        StatisticArg::Normal => None,
    };
    let bad = |e: IoError| CliError::BadInput(e.to_string());
    let (pa, pb) = (args.a.display().to_string(), args.b.display().to_string());
    let a = read_exr(&args.a).map_err(bad)?;
    let b = read_exr(&args.b).map_err(bad)?;
    if (a.width, a.height) != (b.width, b.height) {
        return Err(CliError::BadInput(format!(
            "{pa} is {}x{} px but {pb} is {}x{}",
            a.width, a.height, b.width, b.height
        )));
    }
    let ra = a.rgb(["R", "G", "B"]).map_err(bad)?;
    let rb = b.rgb(["R", "G", "B"]).map_err(bad)?;
    let unknown = || vec![[f64::INFINITY; 3]; ra.len()];
    let va = variance_of_mean(&a, &args.var_a, args.spp_a, "--var-a")?;
    let vb = variance_of_mean(&b, &args.var_b, args.spp_b, "--var-b")?;
    let (va, vb) = match (bounded.is_some(), va, vb) {
        (true, va, vb) => (va.unwrap_or_else(unknown), vb.unwrap_or_else(unknown)),
        (false, Some(va), Some(vb)) => (va, vb),
        (false, None, _) => return Err(no_variance(&a, "--var-a")),
        (false, _, None) => return Err(no_variance(&b, "--var-b")),
    };
    let rounding = PairRounding {
        spp: [args.spp_a, args.spp_b],
        sample_types: [sample_types(&a), sample_types(&b)],
        accumulators: [accumulator(&a), accumulator(&b)],
    };
    let pair = RenderPair::new(a.width as u32, &ra, &va, &rb, &vb)
        .map_err(|e| CliError::BadInput(e.to_string()))?
        .with_rounding(rounding);
    let pv = match bounded {
        Some(o) => pair
            .judge_bounded(alpha, &o)
            .map_err(|e| CliError::BadInput(format!("{e} (check --sample-max / --scene)")))?,
        None => pair
            .judge_normal_checked(alpha)
            .map_err(|e| CliError::BadInput(format!("--statistic normal: {e}")))?,
    };
    let v = pv.verdict;
    print_verdict(&v, pv.statistic == PairStatistic::Bounded, ["A", "B"]);
    if let Some(dir) = &args.out {
        let error: Vec<[f64; 3]> = ra
            .iter()
            .zip(&rb)
            .map(|(x, y)| std::array::from_fn(|c| x[c] - y[c]))
            .collect();
        write_diagnostics(dir, &v, &error)?;
    }
    Ok(if v.passed { EXIT_OK } else { EXIT_FAIL })
}
