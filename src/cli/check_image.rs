//! `camsim check-image SCENE.json IMAGE.exr --spp N [--alpha A] [--out DIR]`: judge any renderer's
//! image of a layered scene against the exact oracle.

use super::oracle::{load_layered, write_oracle_exr};
use super::{CliError, EXIT_FAIL, EXIT_OK, check_range};
use crate::io::{ExrHeader, IoError, read_exr, write_exr_channels, write_heat_png};
use crate::oracle::integrate_image;
use crate::oracle::judge::{Verdict, check_image, fit_coc_scale};
use clap::Args;
use std::path::{Path, PathBuf};

/// Arguments of `camsim check-image`.
#[derive(Debug, Args)]
pub struct CheckImageArgs {
    /// Layered scene (JSON) the image is a render of.
    pub scene: PathBuf,
    /// The render: an EXR with R, G, B channels (f16/f32/u32; a `<layer>.R` prefix is accepted),
    /// row 0 at the top, as Mitsuba 3 `hdrfilm`, pbrt-v4, Blender and camsim write them.
    pub image: PathBuf,
    /// Samples per pixel of the render, 1..=1048576 (independent sampling assumed; stratified or
    /// QMC renders have smaller errors, so the test is conservative for them).
    #[arg(long)]
    pub spp: u32,
    /// Family-wise significance level, in [1e-12, 0.5]; default 1e-4.
    #[arg(long, default_value_t = 1e-4)]
    pub alpha: f64,
    /// Directory for zscore.exr, error.exr, expected.exr and zscore.png (created if absent).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Relative tolerance of the oracle, in [1e-9, 1e-2]; default 1e-5.
    #[arg(long, default_value_t = 1e-5)]
    pub tolerance: f64,
    /// Skip the CoC-scale fit (about 20 extra oracle evaluations at tolerance 1e-3).
    #[arg(long)]
    pub no_fit: bool,
}

fn bad(msg: String) -> CliError {
    CliError::BadInput(msg)
}

/// Print a verdict in the shared human-readable form.
pub(crate) fn print_verdict(v: &Verdict) {
    println!(
        "pixels passing: {:.4} % (need ≥ 99.75 %), per-entry |z| threshold {:.3} (Šidák, α = {:e})",
        100.0 * v.pass_fraction,
        v.z_threshold,
        v.alpha
    );
    for (c, name) in ["R", "G", "B"].iter().enumerate() {
        println!(
            "global χ² {name}: {:.1} over {} near-normal entries",
            v.chi2[c], v.dof[c]
        );
    }
    println!("global p-value: {:.3e}", v.p_value);
    println!("worst entries (x, y, channel, value, expected, z):");
    for w in v.worst.iter().take(10) {
        println!(
            "  ({:>4}, {:>4}) {} {:>12.6e} {:>12.6e} {:>9.2}",
            w.x,
            w.y,
            ["R", "G", "B"][w.channel],
            w.value,
            w.expected,
            w.z
        );
    }
    println!("verdict: {}", if v.passed { "PASS" } else { "FAIL" });
}

/// RGB triples as `R`, `G`, `B` f32 planes.
fn rgb_planes(img: &[[f64; 3]]) -> Vec<(&'static str, Vec<f32>)> {
    ["R", "G", "B"]
        .into_iter()
        .enumerate()
        .map(|(c, n)| (n, img.iter().map(|p| p[c] as f32).collect()))
        .collect()
}

/// Write z-score and error images, and a heat map of the channel-wise max |z|.
pub(crate) fn write_diagnostics(
    dir: &Path,
    v: &Verdict,
    error: &[[f64; 3]],
) -> Result<(), CliError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::Runtime(format!("--out {}: {e}", dir.display())))?;
    let rt = |e: IoError| CliError::Runtime(e.to_string());
    let write_rgb = |name: &str, img: &[[f64; 3]]| {
        let (w, h) = (v.width as usize, v.height as usize);
        write_exr_channels(
            &dir.join(name),
            w,
            h,
            rgb_planes(img),
            &ExrHeader::default(),
        )
    };
    write_rgb("zscore.exr", &v.z_image).map_err(rt)?;
    write_rgb("error.exr", error).map_err(rt)?;
    let worst: Vec<f64> = v
        .z_image
        .iter()
        .map(|z| {
            z.iter()
                .copied()
                .max_by(|a, b| a.abs().total_cmp(&b.abs()))
                .unwrap_or(0.0)
        })
        .collect();
    write_heat_png(
        &dir.join("zscore.png"),
        v.width,
        v.height,
        &worst,
        v.z_threshold,
    )
    .map_err(rt)
}

/// Run `camsim check-image`.
pub fn run(args: &CheckImageArgs) -> Result<i32, CliError> {
    if args.spp == 0 || args.spp > 1 << 20 {
        return Err(bad(format!(
            "--spp must be in 1..=1048576, got {}",
            args.spp
        )));
    }
    let alpha = check_range("--alpha", args.alpha, 1e-12, 0.5)?;
    let tol = check_range("--tolerance", args.tolerance, 1e-9, 1e-2)?;
    let layered = load_layered(&args.scene)?;
    let img = read_exr(&args.image).map_err(|e| bad(e.to_string()))?;
    let [w, h] = layered.camera.resolution_px;
    if (img.width, img.height) != (w as usize, h as usize) {
        return Err(bad(format!(
            "{}: image is {}x{} px but the scene's camera.resolution_px is [{w}, {h}]",
            args.image.display(),
            img.width,
            img.height
        )));
    }
    let rgb = img.rgb(["R", "G", "B"]).map_err(|e| bad(e.to_string()))?;
    let expected = integrate_image(&layered, tol);
    let v = check_image(&expected, &rgb, args.spp, alpha);
    print_verdict(&v);
    if !args.no_fit {
        let fit = fit_coc_scale(&layered, &rgb, args.spp, 1e-3);
        if fit.identifiable {
            let pct = 100.0 * (fit.scale - 1.0);
            println!(
                "fitted CoC scale: {:.4} (your CoC is {:.1} % too {}); Σz² {:.1} at the fit, {:.1} as specified",
                fit.scale,
                pct.abs(),
                if pct >= 0.0 { "large" } else { "small" },
                fit.chi2_at_fit,
                fit.chi2_at_one
            );
        } else {
            println!("fitted CoC scale: not identifiable from this image (too little defocus)");
        }
    }
    if let Some(dir) = &args.out {
        let error: Vec<[f64; 3]> = rgb
            .iter()
            .zip(&expected.mean)
            .map(|(a, b)| std::array::from_fn(|c| a[c] - b[c]))
            .collect();
        write_diagnostics(dir, &v, &error)?;
        write_oracle_exr(&dir.join("expected.exr"), &expected)?;
        println!("diagnostics in {}", dir.display());
    }
    Ok(if v.passed { EXIT_OK } else { EXIT_FAIL })
}
