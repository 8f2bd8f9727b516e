//! `camsim compare A.exr B.exr --spp-a N --spp-b M`: the check-image verdict for two renders, each
//! with its own variance, when no oracle exists ([`RenderPair`]: the f32 rounding floor keeps
//! noiseless pixels from failing on last-digit differences).

use super::check_image::{print_verdict, write_diagnostics};
use super::{CliError, EXIT_FAIL, EXIT_OK, check_range};
use crate::io::{ExrImage, IoError, read_exr};
use crate::oracle::pair::RenderPair;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `camsim compare`.
///
/// Variance of each image, first match wins:
/// 1. `--var-a`/`--var-b`: an EXR whose R, G, B are the one-sample variance (divided by the spp);
/// 2. channels `R.var, G.var, B.var`: variance of the pixel mean (camsim render), used as is;
/// 3. channels `R.var1spp, G.var1spp, B.var1spp`: one-sample variance (camsim oracle), divided by
///    the spp.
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
    /// Directory for zscore.exr, error.exr and zscore.png.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

fn variance_of_mean(
    img: &ExrImage,
    var_file: &Option<PathBuf>,
    spp: u32,
    flag: &str,
) -> Result<Vec<[f64; 3]>, CliError> {
    let bad = |m: String| CliError::BadInput(m);
    let n = f64::from(spp);
    if let Some(p) = var_file {
        let v = read_exr(p).map_err(|e| bad(format!("{flag}: {e}")))?;
        if (v.width, v.height) != (img.width, img.height) {
            return Err(bad(format!("{flag}: size differs from {}", img.path)));
        }
        let rgb = v.rgb(["R", "G", "B"]).map_err(|e| bad(e.to_string()))?;
        return Ok(rgb.into_iter().map(|p| p.map(|x| x / n)).collect());
    }
    if let Ok(v) = img.rgb(["R.var", "G.var", "B.var"]) {
        return Ok(v);
    }
    if let Ok(v) = img.rgb(["R.var1spp", "G.var1spp", "B.var1spp"]) {
        return Ok(v.into_iter().map(|p| p.map(|x| x / n)).collect());
    }
    Err(bad(format!(
        "{}: no variance (channels R.var/G.var/B.var or R.var1spp/G.var1spp/B.var1spp); pass {flag}",
        img.path
    )))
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
    let va = variance_of_mean(&a, &args.var_a, args.spp_a, "--var-a")?;
    let vb = variance_of_mean(&b, &args.var_b, args.spp_b, "--var-b")?;
    let pair = RenderPair::new(a.width as u32, &ra, &va, &rb, &vb)
        .map_err(|e| CliError::BadInput(e.to_string()))?;
    let v = pair.judge(alpha).verdict;
    print_verdict(&v);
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
