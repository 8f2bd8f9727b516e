//! `camsim check-image SCENE.json IMAGE.exr --spp N [--alpha A] [--expected E.exr] [--out DIR]`:
//! judge any renderer's image of a layered scene against the oracle's exact per-pixel laws.
//! With `--replicates`, `IMAGE` is K ≥ 2 independent renders (any unbiased sampler, QMC included)
//! judged by [`camsim::oracle::replicates`].

use super::oracle::{load_exact, write_oracle_exr};
use super::{CliError, EXIT_FAIL, EXIT_OK};
use camsim::io::ACCUMULATOR_ATTRIBUTE;
use camsim::io::{ExrHeader, IoError, SampleType, read_exr, write_exr_channels};
use camsim::ops::{
    CheckImage, Diagnose, ImageCheck, JudgeModel, Judged, JudgedImage, ParamError, Precomputed,
    UnprovenPixels,
};
use camsim::oracle::diagnose::Diagnosis;
use camsim::oracle::file::read_expected_exr;
use camsim::oracle::judge::RayPrecision;
use camsim::oracle::judge::Verdict;
use camsim::oracle::replicates::ReplicateVerdict;
use camsim::oracle::rounding::Accumulator;
use camsim::scene::Scene;
use clap::Args;
use std::path::{Path, PathBuf};

/// Arguments of `camsim check-image`.
#[derive(Debug, Args)]
#[command(group = clap::ArgGroup::new("spp_source").required(true).args(["spp", "sequential"]))]
pub struct CheckImageArgs {
    /// Layered scene (JSON) the image is a render of.
    pub scene: PathBuf,
    /// The render: an EXR with R, G, B channels (f16/f32/u32; a `<layer>.R` prefix is accepted),
    /// row 0 at the top, as Mitsuba 3 `hdrfilm`, pbrt-v4, Blender and camsim write them. With
    /// --replicates: K ≥ 2 such files, independent renders (different seeds) at the same spp.
    #[arg(required = true, num_args = 1..)]
    pub image: Vec<PathBuf>,
    /// Judge the images as K ≥ 2 independent replicates with any unbiased sampler (QMC, Sobol,
    /// stratified): valid whatever the sampler does within a render (papers/replicate-judge.md).
    #[arg(long)]
    pub replicates: bool,
    /// Samples per pixel of the render (of each replicate with --replicates), 1..=1048576.
    /// Without --replicates independent sampling is assumed (stratified and QMC renders are
    /// judged conservatively, docs/oracle.md); with it any unbiased sampler.
    /// Not with --sequential (each pass's spp comes from its header or --spp-list).
    #[arg(long)]
    pub spp: Option<u32>,
    /// Family-wise significance level, in [1e-12, 0.5]; default 1e-4.
    #[arg(long)]
    pub alpha: Option<f64>,
    /// Directory for zscore.exr, error.exr, expected.exr, the figures verdict.png/svg (observed |
    /// expected | signed score) and pvalues.png/svg, and index.html (created if absent).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Loosest relative tolerance of the oracle, in [1e-9, 1e-2]; default 1e-5. The judge starts
    /// there and tightens the integration by itself until the oracle's error is below 1e-3 of every
    /// entry's standard error at --spp (exit 2 if 1e-11 is not enough), so the verdict does not
    /// depend on it, only the run time does (docs/oracle.md). Not with --expected.
    #[arg(long)]
    pub tolerance: Option<f64>,
    /// A precomputed oracle EXR of SCENE (`camsim oracle --out`): judge against it instead of
    /// integrating the scene; refused (exit 2) unless it was computed for this scene's sha256.
    #[arg(long)]
    pub expected: Option<PathBuf>,
    /// How the renderer sums a pixel's samples: `f32` (recursive f32: Mitsuba 3, Cycles), `f64`
    /// (camsim, pbrt-v4), `pairwise`, `kahan` or `unknown` (the loosest, recursive f32). Default:
    /// the image's `camsim/accumulator` attribute (camsim writes `f64`), else `unknown`. Sets the
    /// accumulation slack (docs/oracle.md).
    #[arg(long)]
    pub accumulator: Option<String>,
    /// Precision of the renderer's rays: `f32` (default) or `f64`. Sets the share of samples near
    /// an edge that may land on its other side.
    #[arg(long)]
    pub rays: Option<String>,
    /// Seed of the randomised-PIT uniforms of the global test (any u64). Default: a hash of the
    /// image's values, so the global p-values of many renders are independent and uniform.
    #[arg(long)]
    pub pit_seed: Option<u64>,
    /// Skip the CoC-scale fit (about 20 extra oracle evaluations at tolerance 1e-3).
    #[arg(long)]
    pub no_fit: bool,
    /// Pixels whose oracle error is the quadrature's estimate, not a proven bound (a layer moving
    /// under a sphere focus, or a pixel past a closed form's budget): `judge` (default; the
    /// verdict then rests on the estimate), `skip` (leave them out of every statistic: every
    /// oracle error in the verdict is proven, at some cost in power) or `refuse` (exit 2 when
    /// there are any). The JSON's `oracle_proven` says which held; with --sequential, the
    /// verdict's `skipped_pixels` counts the pixels left out.
    #[arg(long)]
    pub unproven_pixels: Option<String>,
    /// Also diagnose the image (papers/diagnosis.md): fit aperture scale, focus distance, blade
    /// rotation, squeeze, shutter offset and the discrete alternatives (focus surface, squeeze
    /// axis, shutter curve, framing) one at a time under the oracle; print each estimate,
    /// interval and likelihood-ratio p-value at the family-wise --alpha, and name the parameter
    /// that differs. Not with --replicates or --expected. The exit code stays the verdict's.
    #[arg(long)]
    pub diagnose: bool,
    /// With --diagnose: only these parameters, comma-separated (aperture_scale,
    /// focus_distance_m, blade_rotation_deg, squeeze, shutter_offset_s, focus_surface,
    /// squeeze_axis, shutter_curve, framing). Default: every one that applies to the scene.
    #[arg(long, value_delimiter = ',', requires = "diagnose")]
    pub diagnose_only: Vec<String>,
    /// Print the result as one JSON document (the verdict's fields flat, the renderer model, the
    /// CoC fit, and `diagnosis` with --diagnose) instead of text; the exit code is the same.
    #[arg(long)]
    pub json: bool,
    /// No spinner on stderr (it is drawn only on a terminal anyway).
    #[arg(long)]
    pub quiet: bool,
    /// Judge the images as the passes of one progressive render, in order, by the anytime-valid
    /// sequential judge (papers/sequential-judge.md): the verdict after each pass may fail with
    /// the false-alarm rate at most --alpha whenever you stop, or pass once every camera
    /// direction's one-step change (--detect-steps) is found with 90 % probability. Independent
    /// sampling within and across passes is assumed.
    #[arg(long, conflicts_with_all = ["replicates", "spp", "out", "pit_seed", "no_fit"])]
    pub sequential: bool,
    /// With --sequential: each pass's spp, comma-separated (`16,16,32`); default: each file's
    /// `camsim/spp` header attribute. With --pass-mean running the totals so far, increasing.
    #[arg(long, value_delimiter = ',', requires = "sequential")]
    pub spp_list: Option<Vec<u32>>,
    /// With --sequential: `own` (default; each pass is the mean of its own samples, a separate
    /// render with a fresh seed) or `running` (each pass is the running mean of every sample so
    /// far, as a progressive renderer writes it).
    #[arg(long, requires = "sequential")]
    pub pass_mean: Option<String>,
    /// With --sequential: the change, in direction steps (aperture radius 2 %, focus distance 2 %,
    /// blade rotation 2°, the other shutter curve), that must be found with 90 % probability before
    /// the verdict says pass; in [0.01, 100], default 1.
    #[arg(long, requires = "sequential")]
    pub detect_steps: Option<f64>,
    /// With --sequential: the largest total spp the oracle is resolved for, 1..=1048576; default
    /// 65536 (more stays valid, with less power).
    #[arg(long, requires = "sequential")]
    pub max_spp: Option<u32>,
}

fn bad(msg: String) -> CliError {
    CliError::BadInput(msg)
}

/// Print a verdict in the shared human-readable form; `mean_difference` labels the global lines
/// as image-wide mean differences (compare's bounded statistic) instead of χ² sums, and
/// `columns` names the two images of the worst-entries table (`["value", "expected"]` against an
/// oracle, `["A", "B"]` for two renders).
pub(crate) fn print_verdict(v: &Verdict, mean_difference: bool, columns: [&str; 2]) {
    let skipped = match v.skipped_pixels {
        0 => String::new(),
        n => format!(" judged ({n} skipped)"),
    };
    println!(
        "every pixel: worst pixel p = {:.3e}, {} of {} pixels{skipped} below the per-pixel level {:.3e} (Šidák at α/2 = {:e})",
        v.min_pixel_p,
        v.failing_pixels,
        v.z_image.len() - v.skipped_pixels,
        v.pixel_level,
        0.5 * v.alpha
    );
    for (c, name) in ["R", "G", "B"].iter().enumerate() {
        let t = &v.channels[c];
        if mean_difference {
            println!(
                "global {name}: mean difference {:.4e} over {} pixels, Bernstein p = {:.3e}",
                t.statistic, t.dof, t.p_value
            );
        } else {
            println!(
                "global {name}: Σz² = {:.1} over {} entries, χ² p = {:.3e}",
                t.statistic, t.dof, t.p_value
            );
        }
    }
    println!(
        "global p-value (3 channels, Bonferroni): {:.3e} (level α/2 = {:e})",
        v.p_value,
        0.5 * v.alpha
    );
    println!(
        "worst entries (x, y, channel, {}, {}, p, score, p from):",
        columns[0], columns[1]
    );
    for w in v.worst.iter().take(10) {
        println!(
            "  ({:>4}, {:>4}) {} {:>12.6e} {:>12.6e} {:>10.3e} {:>7.2} {}",
            w.x,
            w.y,
            ["R", "G", "B"][w.channel],
            w.value,
            w.expected,
            w.p_value,
            w.score,
            w.method.map_or_else(|| "-".to_string(), |m| m.to_string())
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

/// The files `--out DIR` receives (`write_diagnostics`, plus `expected.exr` for check-image).
pub(crate) const DIAGNOSTIC_FILES: [&str; 8] = [
    "zscore.exr",
    "error.exr",
    "expected.exr",
    "verdict.png",
    "verdict.svg",
    "pvalues.png",
    "pvalues.svg",
    "index.html",
];

/// Refuse a `--out DIR` whose diagnostics would land on one of `inputs`.
pub(crate) fn refuse_diagnostics_over_inputs(
    dir: Option<&Path>,
    inputs: &[&Path],
) -> Result<(), CliError> {
    let Some(dir) = dir else { return Ok(()) };
    let files: Vec<_> = DIAGNOSTIC_FILES.iter().map(|n| dir.join(n)).collect();
    let outputs: Vec<(&str, &Path)> = files.iter().map(|f| ("--out", f.as_path())).collect();
    super::refuse_overwriting_inputs(&outputs, inputs)
}

/// Write z-score and error images and the verdict's figures (`images` named `names`, the
/// signed score, the p-value histogram); returns the figures' paths.
pub(crate) fn write_diagnostics(
    dir: &Path,
    v: &Verdict,
    images: [&[[f64; 3]]; 2],
    names: [&str; 2],
) -> Result<Vec<PathBuf>, CliError> {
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
    let error: Vec<[f64; 3]> = images[0]
        .iter()
        .zip(images[1])
        .map(|(a, b)| std::array::from_fn(|c| a[c] - b[c]))
        .collect();
    write_rgb("zscore.exr", &v.z_image).map_err(rt)?;
    write_rgb("error.exr", &error).map_err(rt)?;
    camsim_lab::figure::write_verdict_figures(dir, v, images, names).map_err(rt)
}

/// The request of the flags, after the checks that only the command line needs.
fn request(args: &CheckImageArgs, spp: u32) -> Result<CheckImage, CliError> {
    if args.replicates != (args.image.len() > 1) {
        return Err(bad(format!(
            "{} image(s) given: one image without --replicates, 2 or more with it",
            args.image.len()
        )));
    }
    if args.diagnose && (args.replicates || args.expected.is_some()) {
        return Err(bad(
            "--diagnose does not apply with --replicates or --expected (it integrates the oracle of every trial camera)"
                .into(),
        ));
    }
    if args.replicates && (args.out.is_some() || args.pit_seed.is_some()) {
        return Err(bad(
            "--out and --pit-seed do not apply with --replicates (no z-score images, no PIT)"
                .into(),
        ));
    }
    let accumulator = args
        .accumulator
        .as_deref()
        .map(str::parse::<Accumulator>)
        .transpose()?;
    let defaults = CheckImage::new(spp);
    let request = CheckImage {
        alpha: args.alpha.unwrap_or(defaults.alpha),
        tolerance: args.tolerance,
        accumulator,
        rays: match &args.rays {
            Some(r) => r.parse::<RayPrecision>()?,
            None => defaults.rays,
        },
        pit_seed: args.pit_seed,
        fit: !args.no_fit,
        unproven_pixels: args
            .unproven_pixels
            .as_deref()
            .map_or(Ok(defaults.unproven_pixels), str::parse::<UnprovenPixels>)?,
        ..defaults
    };
    request.validate(args.expected.is_some())?;
    Ok(request)
}

/// Run `camsim check-image`.
pub fn run(args: &CheckImageArgs) -> Result<i32, CliError> {
    let Some(spp) = args.spp else {
        return super::check_image_sequential::run(args);
    };
    let request = request(args, spp)?;
    let diagnosis_request = Diagnose {
        alpha: request.alpha,
        only: args.diagnose_only.clone(),
        ..Diagnose::new(spp)
    };
    if args.diagnose {
        diagnosis_request.validate().map_err(|e| match e.field {
            "only" => bad(format!(
                "--diagnose-only must be {}, got {}",
                e.allowed, e.got
            )),
            _ => e.into(),
        })?;
    }
    let mut inputs = vec![args.scene.as_path()];
    inputs.extend(args.image.iter().map(PathBuf::as_path));
    inputs.extend(args.expected.as_deref());
    refuse_diagnostics_over_inputs(args.out.as_deref(), &inputs)?;
    let (exact, sha) = load_exact(&args.scene)?;
    let files = args
        .image
        .iter()
        .map(|p| LoadedImage::read(p))
        .collect::<Result<Vec<_>, _>>()?;
    let images: Vec<JudgedImage<'_>> = files.iter().map(LoadedImage::judged).collect();
    let stored = match &args.expected {
        Some(path) => Some(read_expected_exr(path).map_err(|e| bad(format!("--expected: {e}")))?),
        None => None,
    };
    let precomputed = stored.as_ref().map(|(e, meta)| Precomputed {
        expected: e,
        computed_for_sha256: &meta.scene_sha256,
        scene_sha256: &sha,
    });
    let judge_error = |e: ParamError| judge_error(e, args);
    let what = match (precomputed.is_some(), args.replicates || args.no_fit) {
        (true, true) => "judging against the stored expected image",
        (true, false) => "judging against the stored expected image, then the CoC fit",
        (false, true) => "integrating the oracle and judging",
        (false, false) => "integrating the oracle, judging, then the CoC fit",
    };
    let spinner = super::progress::Spinner::new(what, args.quiet);
    if args.replicates {
        let layered = exact.layered().ok_or_else(|| {
            bad(format!(
                "{}: {}: --replicates needs one undistorted lens for every channel (the camera \
                 directions it tests along are one thin lens's); judge one render without \
                 --replicates",
                args.scene.display(),
                exact.not_one_lens_field().unwrap_or("camera")
            ))
        })?;
        let judged = request
            .replicates()
            .check(layered, &images, precomputed)
            .map_err(judge_error)?;
        drop(spinner);
        let r = &judged.result;
        show(args.json, r, &r.model, |r| print_replicates(&r.verdict));
        return Ok(if r.verdict.passed { EXIT_OK } else { EXIT_FAIL });
    }
    let judged = request
        .check_exact(&exact, &images[0], precomputed)
        .map_err(judge_error)?;
    let r = &judged.result;
    let diagnosis = if args.diagnose {
        spinner.stage("diagnosing (an oracle per trial camera)");
        let scene = Scene::load(&args.scene).map_err(|e| bad(e.to_string()))?;
        Some(
            diagnosis_request
                .run(&scene, &images[0], Some(&judged.expected))
                .map_err(judge_error)?,
        )
    } else {
        None
    };
    drop(spinner);
    match &diagnosis {
        Some(d) if args.json => print_json(&WithDiagnosis {
            check: r,
            diagnosis: d,
        }),
        _ => show(args.json, r, &r.model, |r| {
            print_verdict(&r.verdict, false, ["value", "expected"]);
            print_fit(r);
        }),
    }
    if let (Some(d), false) = (&diagnosis, args.json) {
        print_diagnosis(d);
    }
    if let Some(dir) = &args.out {
        write_out(dir, &files[0], &judged, &sha, args.json)?;
    }
    Ok(if r.verdict.passed { EXIT_OK } else { EXIT_FAIL })
}

/// What `--out DIR` gets: the diagnostic figures, the expected image and the HTML report.
fn write_out(
    dir: &Path,
    observed: &LoadedImage,
    judged: &Judged<'_, ImageCheck>,
    sha: &str,
    json: bool,
) -> Result<(), CliError> {
    let verdict = &judged.result.verdict;
    let images = [observed.rgb.as_slice(), judged.expected.mean.as_slice()];
    let figures = write_diagnostics(dir, verdict, images, ["observed", "expected"])?;
    write_oracle_exr(&dir.join("expected.exr"), &judged.expected, sha)?;
    super::html::check_image_report(dir, "camsim image verdict", verdict, &figures)?;
    if !json {
        println!("diagnostics in {}", dir.display());
    }
    Ok(())
}

/// A request error with the command line's spelling; the images are positional arguments.
pub(crate) fn judge_error(e: ParamError, args: &CheckImageArgs) -> CliError {
    match e.field {
        "image" | "replicates" => {
            let names: Vec<String> = args.image.iter().map(|p| p.display().to_string()).collect();
            bad(format!("IMAGE {}: {e}", names.join(" ")))
        }
        _ => e.into(),
    }
}

/// check-image's JSON with the diagnosis beside the verdict's fields.
#[derive(serde::Serialize)]
struct WithDiagnosis<'a> {
    #[serde(flatten)]
    check: &'a ImageCheck,
    diagnosis: &'a Diagnosis,
}

/// The diagnosis's lines: one per parameter, then the sentence.
fn print_diagnosis(d: &Diagnosis) {
    println!(
        "diagnosis: {} tests, per-test level {:.3e} (Šidák at α = {:e}); intervals at 1 − that level; {} oracle evaluations",
        d.tests, d.per_test_level, d.alpha, d.evaluations
    );
    for r in &d.parameters {
        let what = match (r.estimate, r.interval, &r.alternative) {
            (Some(e), Some([lo, hi]), _) => format!(
                "{e:.6} in [{lo:.6}, {hi:.6}] (scene {})",
                r.scene_value.unwrap_or(f64::NAN)
            ),
            (_, _, Some(alt)) => format!(
                "{alt} instead of {}",
                r.scene_choice.as_deref().unwrap_or("?")
            ),
            _ => String::new(),
        };
        println!(
            "  {:<19} {what}: Λ = {:.2}, p = {:.3e}{}",
            r.parameter,
            r.statistic,
            r.p_value,
            if r.named { " (named)" } else { "" }
        );
    }
    for n in &d.not_applicable {
        println!("  not tried: {n}");
    }
    println!("diagnosis: {}", d.sentence);
}

/// One JSON document on stdout.
pub(crate) fn print_json<T: serde::Serialize>(value: &T) {
    println!(
        "{}",
        serde_json::to_string_pretty(value).expect("results serialise")
    );
}

/// One image file as the judge reads it.
pub(crate) struct LoadedImage {
    width: u32,
    height: u32,
    rgb: Vec<[f64; 3]>,
    sample_types: [SampleType; 3],
    /// Its `camsim/accumulator` attribute, if any.
    accumulator: Option<String>,
    /// Its `camsim/spp` and `camsim/seed` attributes, if any.
    pub(crate) spp: Option<String>,
    pub(crate) seed: Option<String>,
}

impl LoadedImage {
    pub(crate) fn read(path: &Path) -> Result<Self, CliError> {
        let img = read_exr(path).map_err(|e| bad(e.to_string()))?;
        let rgb = img.rgb(["R", "G", "B"]).map_err(|e| bad(e.to_string()))?;
        Ok(Self {
            width: img.width as u32,
            height: img.height as u32,
            rgb,
            sample_types: ["R", "G", "B"].map(|c| img.sample_type(c).unwrap_or(SampleType::F32)),
            accumulator: img.text_attributes.get(ACCUMULATOR_ATTRIBUTE).cloned(),
            spp: img.text_attributes.get("camsim/spp").cloned(),
            seed: img.text_attributes.get("camsim/seed").cloned(),
        })
    }

    pub(crate) fn judged(&self) -> JudgedImage<'_> {
        JudgedImage {
            width: self.width,
            height: self.height,
            rgb: &self.rgb,
            sample_types: self.sample_types,
            accumulator: self.accumulator.as_deref(),
        }
    }
}

/// `result` as JSON, or the model's line and then `text`.
fn show<R: serde::Serialize>(json: bool, result: &R, model: &JudgeModel, text: impl FnOnce(&R)) {
    if json {
        print_json(result);
    } else {
        print_model(model);
        text(result);
    }
}

/// The renderer model and oracle line, and a note when a precomputed oracle is too coarse.
pub(crate) fn print_model(m: &JudgeModel) {
    let mut error_kind = match m.oracle_estimated_pixels {
        0 => "a proven bound on every pixel".to_string(),
        n => format!("a quadrature estimate on {n} px, a proven bound on the rest"),
    };
    if m.oracle_loose_bound_pixels > 0 {
        error_kind += &format!(
            "; {} px judged conservatively (bound above the target)",
            m.oracle_loose_bound_pixels
        );
    }
    println!(
        "image: {} px, samples {}/{}/{}; renderer model: {} accumulation, {} rays; oracle tolerance {:e} (error {:.2e} of its target; {error_kind})",
        m.pixels,
        m.sample_types[0],
        m.sample_types[1],
        m.sample_types[2],
        m.accumulator,
        m.rays,
        m.oracle_tolerance,
        m.oracle_resolution
    );
    match (m.oracle_estimated_pixels, m.oracle_proven) {
        (0, _) => {}
        (n, true) => println!(
            "unproven pixels: {n} px skipped (oracle error an estimate); every oracle error in the verdict is a proven bound"
        ),
        (n, false) => println!(
            "note: {n} px are judged with the quadrature's estimate of the oracle's error, not a proven bound; --unproven-pixels {} leaves them out (less power), {} exits 2",
            UnprovenPixels::Skip.name(),
            UnprovenPixels::Refuse.name()
        ),
    }
    if m.oracle_resolution > 1.0 {
        println!(
            "note: the --expected oracle is coarser than the judge's target at {} spp; its error may cost power (recompute it with `camsim oracle --tolerance` smaller)",
            m.spp
        );
    }
}

/// The CoC fit's lines, when it ran.
fn print_fit(r: &ImageCheck) {
    let Some(fit) = r.coc_fit else { return };
    let spp = r.model.spp;
    if let Some(noise) = r.noise_mismatch {
        println!("{}", noise.message(spp));
    } else if fit.identifiable {
        let verdict = coc_scale_verdict(fit.scale);
        println!(
            "fitted CoC scale: {:.4} ({verdict}); Σz² {:.1} at the fit, {:.1} as specified",
            fit.scale, fit.chi2_at_fit, fit.chi2_at_one
        );
    } else {
        println!("fitted CoC scale: not identifiable from this image (too little defocus)");
    }
}

/// The `--replicates` verdict's lines.
fn print_replicates(v: &ReplicateVerdict) {
    if v.spp < camsim::oracle::replicates::MIN_DIRECTION_SPP {
        println!(
            "note: below {} spp only the proven entry test decides (the direction tests over-reject there, validation/replicates/calibration.md); render N ≥ {0} for their power",
            camsim::oracle::replicates::MIN_DIRECTION_SPP
        );
    }
    println!(
        "replicates: {} at {} spp; every entry (Hoeffding/Bernstein, Bonferroni, level proven): {} entries below {:.3e}",
        v.replicates, v.spp, v.failing_entries, v.entry_level
    );
    for e in v.worst.iter().take(3).filter(|e| e.p_value < 1.0) {
        println!(
            "  worst entry ({:>4}, {:>4}) {}: mean {:.6e}, expected {:.6e}, p = {:.3e}",
            e.x,
            e.y,
            ["R", "G", "B"][e.channel],
            e.mean,
            e.expected,
            e.p_value
        );
    }
    for d in &v.directions {
        println!(
            "direction {}: mean {:.4e}, sd {:.4e}, t = {:.2} ({} dof), p = {:.3e}",
            d.name, d.mean, d.sd, d.t, d.dof, d.p_value
        );
    }
    println!(
        "directions (Student t, Bonferroni, calibration measured): p = {:.3e} (level {:e})",
        v.direction_p, v.direction_level
    );
    println!("verdict: {}", if v.passed { "PASS" } else { "FAIL" });
}

/// The fitted CoC scale in words; below the printed precision "0.0 % too small" would read as a
/// contradiction, so it says the CoC matches.
fn coc_scale_verdict(scale: f64) -> String {
    let pct = 100.0 * (scale - 1.0);
    if pct.abs() < 0.05 {
        "your CoC matches to within 0.05 %".to_string()
    } else {
        let side = if pct > 0.0 { "large" } else { "small" };
        format!("your CoC is {:.1} % too {side}", pct.abs())
    }
}

#[cfg(test)]
mod coc_verdict_tests {
    use super::coc_scale_verdict;

    #[test]
    fn a_scale_within_the_printed_precision_matches_rather_than_being_0_0_percent_off() {
        assert_eq!(
            coc_scale_verdict(0.9996),
            "your CoC matches to within 0.05 %"
        );
        assert_eq!(
            coc_scale_verdict(1.0004),
            "your CoC matches to within 0.05 %"
        );
        assert_eq!(coc_scale_verdict(1.052), "your CoC is 5.2 % too large");
        assert_eq!(coc_scale_verdict(0.99), "your CoC is 1.0 % too small");
    }
}
