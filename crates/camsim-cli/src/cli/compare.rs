//! `camsim compare A.exr B.exr --spp-a N --spp-b M`: the verdict for two renders of one scene when
//! no oracle exists ([`RenderPair`](camsim::oracle::pair::RenderPair)). Default statistic: distribution-free bounds for samples in
//! `[0, M]` (`--sample-max` or `--scene`), calibrated at every spp; `--statistic normal` keeps
//! the approximate normal z.

use super::check_image::{print_json, print_verdict, write_diagnostics};
use super::{CliError, EXIT_FAIL, EXIT_OK};
use camsim::io::ACCUMULATOR_ATTRIBUTE;
use camsim::io::{ExrImage, IoError, read_exr};
use camsim::ops::{Compare, CompareImage, ParamError, Variance};
use camsim::oracle::pair::PairStatistic;
use camsim::oracle::rounding::Accumulator;
use clap::Args;
use std::path::{Path, PathBuf};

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
    #[arg(long)]
    pub alpha: Option<f64>,
    /// Statistic: `bounded` (the default: Bernstein/Hoeffding bounds for samples in [0, M],
    /// false-alarm rate ≤ α at every spp; needs --sample-max or --scene) or `normal` (normal z per
    /// entry and global χ²: approximate, false-alarms at low spp).
    #[arg(long)]
    pub statistic: Option<String>,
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
    /// Directory for zscore.exr, error.exr, the figures verdict.png/svg (A | B | signed score)
    /// and pvalues.png/svg, and index.html.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the result as one JSON document (the verdict's fields flat, the statistic and the
    /// mean z² of the noisy entries) instead of text; the exit code is the same.
    #[arg(long)]
    pub json: bool,
}

/// A variance plane read from a file.
struct FileVariance {
    plane: Vec<[f64; 3]>,
    /// Of one sample (`--var-a`, `R.var1spp`), not of the pixel mean (`R.var`).
    one_sample: bool,
}

impl FileVariance {
    fn of_one_sample(plane: Vec<[f64; 3]>) -> Self {
        Self {
            plane,
            one_sample: true,
        }
    }
}

/// The variance the file gives, first match wins: `--var-a` (one-sample), `R.var` (of the mean),
/// `R.var1spp` (one-sample).
fn variance(
    img: &ExrImage,
    var_file: &Option<PathBuf>,
    flag: &str,
) -> Result<Option<FileVariance>, CliError> {
    let bad = |m: String| CliError::BadInput(m);
    if let Some(p) = var_file {
        let v = read_exr(p).map_err(|e| bad(format!("{flag}: {e}")))?;
        if (v.width, v.height) != (img.width, img.height) {
            return Err(bad(format!("{flag}: size differs from {}", img.path)));
        }
        let rgb = v.rgb(["R", "G", "B"]).map_err(|e| bad(e.to_string()))?;
        return Ok(Some(FileVariance::of_one_sample(rgb)));
    }
    if let Ok(plane) = img.rgb(["R.var", "G.var", "B.var"]) {
        return Ok(Some(FileVariance {
            plane,
            one_sample: false,
        }));
    }
    Ok(img
        .rgb(["R.var1spp", "G.var1spp", "B.var1spp"])
        .ok()
        .map(FileVariance::of_one_sample))
}

/// Parse `--sample-max`: `M` or `R,G,B` (the request checks each value).
fn parse_sample_max(text: &str) -> Result<Vec<f64>, CliError> {
    text.split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| {
            CliError::BadInput(format!(
                "--sample-max must be one number or R,G,B, each finite and > 0, got {text:?}"
            ))
        })
}

/// One render as the request takes it.
struct Loaded {
    img: ExrImage,
    rgb: Vec<[f64; 3]>,
    variance: Option<FileVariance>,
}

impl Loaded {
    fn read(path: &Path, var_file: &Option<PathBuf>, flag: &str) -> Result<Self, CliError> {
        let bad = |e: IoError| CliError::BadInput(e.to_string());
        let img = read_exr(path).map_err(bad)?;
        let rgb = img.rgb(["R", "G", "B"]).map_err(bad)?;
        let variance = variance(&img, var_file, flag)?;
        Ok(Self { img, rgb, variance })
    }

    fn image(&self) -> CompareImage<'_> {
        CompareImage {
            width: self.img.width as u32,
            height: self.img.height as u32,
            rgb: &self.rgb,
            variance: self.variance.as_ref().map(|v| {
                if v.one_sample {
                    Variance::OneSample(&v.plane)
                } else {
                    Variance::OfMean(&v.plane)
                }
            }),
            sample_types: ["R", "G", "B"].map(|c| self.img.sample_type(c).unwrap_or_default()),
            accumulator: self
                .img
                .text_attributes
                .get(ACCUMULATOR_ATTRIBUTE)
                .and_then(|name| name.parse::<Accumulator>().ok())
                .unwrap_or_default(),
        }
    }
}

/// Run `camsim compare`.
pub fn run(args: &CompareArgs) -> Result<i32, CliError> {
    let defaults = Compare::new(args.spp_a, args.spp_b);
    let request = Compare {
        alpha: args.alpha.unwrap_or(defaults.alpha),
        statistic: match &args.statistic {
            Some(s) => s.parse::<PairStatistic>()?,
            None => defaults.statistic,
        },
        sample_max: args
            .sample_max
            .as_deref()
            .map(parse_sample_max)
            .transpose()?,
        batches_a: args.batches_a,
        batches_b: args.batches_b,
        ..defaults
    };
    request.validate()?;
    let mut inputs = vec![args.a.as_path(), args.b.as_path()];
    inputs.extend(
        [&args.var_a, &args.var_b, &args.scene]
            .into_iter()
            .flatten()
            .map(|p| p.as_path()),
    );
    super::check_image::refuse_diagnostics_over_inputs(args.out.as_deref(), &inputs)?;
    let scene = match &args.scene {
        Some(p) if request.needs_scene() => Some(
            super::oracle::load_layered(p)
                .map_err(|e| {
                    CliError::BadInput(format!("--scene: {e}; pass --sample-max instead"))
                })?
                .0,
        ),
        _ => None,
    };
    let a = Loaded::read(&args.a, &args.var_a, "--var-a")?;
    let b = Loaded::read(&args.b, &args.var_b, "--var-b")?;
    let result = request
        .judge(&a.image(), &b.image(), scene.as_ref())
        .map_err(|e| compare_error(e, args))?;
    let v = &result.verdict;
    if args.json {
        print_json(&result);
    } else {
        print_verdict(v, result.statistic == "bounded", ["A", "B"]);
    }
    if let Some(dir) = &args.out {
        let figures = write_diagnostics(dir, v, [&a.rgb, &b.rgb], ["A", "B"])?;
        super::html::check_image_report(dir, "camsim compare verdict", v, &figures)?;
    }
    Ok(if v.passed { EXIT_OK } else { EXIT_FAIL })
}

/// A request error with the command line's spelling; A and B are positional arguments, and the
/// bound can come from `--scene` too.
fn compare_error(e: ParamError, args: &CompareArgs) -> CliError {
    let bad = CliError::BadInput;
    match e.field {
        "a" => bad(format!("A {}: {e}", args.a.display())),
        "b" => bad(format!("B {}: {e}", args.b.display())),
        "sample_max" => bad(format!("{} (or pass --scene S.json)", e.flag_message())),
        _ => e.into(),
    }
}
