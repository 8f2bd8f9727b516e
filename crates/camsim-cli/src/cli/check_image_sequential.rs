//! `camsim check-image SCENE --sequential PASS1.exr PASS2.exr … [--spp-list 16,16,…]`: the passes
//! of a progressive render judged one after another by the anytime-valid sequential judge
//! ([`camsim::ops::SequentialJudge`], `papers/sequential-judge.md`).

use super::check_image::{CheckImageArgs, LoadedImage, judge_error, print_json};
use super::oracle::load_layered;
use super::{CliError, EXIT_FAIL, EXIT_OK};
use camsim::ops::{ParamError, Precomputed, SequentialCheck, SequentialJudge, UnprovenPixels};
use camsim::oracle::file::read_expected_exr;
use camsim::oracle::judge::RayPrecision;
use camsim::oracle::rounding::Accumulator;
use camsim::oracle::sequential::{PassMean, SequentialVerdict, Status};

/// Exit code when no pass failed but the stated power was not reached: render more passes.
pub const EXIT_UNDECIDED: i32 = 3;

/// The request the flags describe.
fn request(args: &CheckImageArgs) -> Result<SequentialCheck, CliError> {
    let d = SequentialCheck::default();
    Ok(SequentialCheck {
        alpha: args.alpha.unwrap_or(d.alpha),
        tolerance: args.tolerance,
        accumulator: args
            .accumulator
            .as_deref()
            .map(str::parse::<Accumulator>)
            .transpose()?,
        rays: args
            .rays
            .as_deref()
            .map(str::parse::<RayPrecision>)
            .transpose()?
            .unwrap_or(d.rays),
        pass_mean: args
            .pass_mean
            .as_deref()
            .map(str::parse::<PassMean>)
            .transpose()?
            .unwrap_or(d.pass_mean),
        max_spp: args.max_spp.unwrap_or(d.max_spp),
        detect_steps: args.detect_steps.unwrap_or(d.detect_steps),
        unproven_pixels: args
            .unproven_pixels
            .as_deref()
            .map(str::parse::<UnprovenPixels>)
            .transpose()?
            .unwrap_or(d.unproven_pixels),
    })
}

/// Each pass's spp: `--spp-list`, else each file's `camsim/spp` attribute.
fn pass_spps(args: &CheckImageArgs, files: &[LoadedImage]) -> Result<Vec<u32>, CliError> {
    if let Some(list) = &args.spp_list {
        if list.len() != files.len() {
            return Err(CliError::BadInput(format!(
                "--spp-list must have one entry per pass ({}), got {}",
                files.len(),
                list.len()
            )));
        }
        return Ok(list.clone());
    }
    args.image
        .iter()
        .zip(files)
        .map(|(path, f)| {
            f.spp
                .as_deref()
                .and_then(|s| s.parse().ok())
                .ok_or_else(|| {
                    CliError::BadInput(format!(
                        "IMAGE {}: no camsim/spp attribute in its header; give --spp-list",
                        path.display()
                    ))
                })
        })
        .collect()
}

/// Own-mean passes must be independent: two files with the same recorded seed are refused.
fn distinct_seeds(args: &CheckImageArgs, files: &[LoadedImage]) -> Result<(), CliError> {
    for (i, a) in files.iter().enumerate() {
        let Some(seed) = &a.seed else { continue };
        if let Some(j) = files[..i]
            .iter()
            .position(|b| b.seed.as_ref() == Some(seed))
        {
            return Err(CliError::BadInput(format!(
                "IMAGE {} and {}: both record camsim/seed {seed}; the passes of --pass-mean own must be independent renders (different seeds)",
                args.image[j].display(),
                args.image[i].display()
            )));
        }
    }
    Ok(())
}

/// Run `camsim check-image --sequential`.
pub fn run(args: &CheckImageArgs) -> Result<i32, CliError> {
    if args.diagnose || args.replicates {
        return Err(CliError::BadInput(
            "--sequential cannot be combined with --diagnose or --replicates (diagnose the last \
             pass with --spp N --diagnose)"
                .into(),
        ));
    }
    let request = request(args)?;
    request.validate(args.expected.is_some())?;
    let (layered, sha) = load_layered(&args.scene)?;
    let files = args
        .image
        .iter()
        .map(|p| LoadedImage::read(p))
        .collect::<Result<Vec<_>, _>>()?;
    let spps = pass_spps(args, &files)?;
    if request.pass_mean == PassMean::Own {
        distinct_seeds(args, &files)?;
    }
    let stored = match &args.expected {
        Some(path) => Some(
            read_expected_exr(path).map_err(|e| CliError::BadInput(format!("--expected: {e}")))?,
        ),
        None => None,
    };
    let precomputed = stored.as_ref().map(|(e, meta)| Precomputed {
        expected: e,
        computed_for_sha256: &meta.scene_sha256,
        scene_sha256: &sha,
    });
    let mut judge =
        SequentialJudge::new(&layered, &request, precomputed).map_err(|e| judge_error(e, args))?;
    let mut trail: Vec<SequentialVerdict> = Vec::new();
    for ((path, file), spp) in args.image.iter().zip(&files).zip(&spps) {
        let v = judge
            .update(&file.judged(), *spp)
            .map_err(|e| pass_error(e, path))?;
        if !args.json {
            print_pass(path, &v);
        }
        let failed = v.status == Status::Fail;
        trail.push(v);
        if failed {
            break;
        }
    }
    let last = trail.last().expect("at least one pass").clone();
    if args.json {
        print_json(&serde_json::json!({
            "status": last.status,
            "final": last,
            "passes": trail,
            "pass_mean": request.pass_mean.name(),
            "passes_given": files.len(),
        }));
    } else {
        print_final(&last, files.len());
    }
    Ok(match last.status {
        Status::Fail => EXIT_FAIL,
        Status::Pass => EXIT_OK,
        Status::Continue => EXIT_UNDECIDED,
    })
}

fn pass_error(e: ParamError, path: &std::path::Path) -> CliError {
    match e.field {
        "spp" => CliError::BadInput(format!(
            "IMAGE {} (--spp-list or camsim/spp): spp must be {}, got {}",
            path.display(),
            e.allowed,
            e.got
        )),
        "image" => CliError::BadInput(format!("IMAGE {}: {e}", path.display())),
        _ => e.into(),
    }
}

fn print_pass(path: &std::path::Path, v: &SequentialVerdict) {
    let dirs: Vec<String> = v
        .directions
        .iter()
        .map(|d| {
            let mut found = d
                .detectable_steps
                .map_or("unseen".to_string(), |s| format!("90 % at {s:.2} steps"));
            if !d.gates_pass {
                found.push_str(", not gating pass");
            }
            format!("{} {:+.2} ({found})", d.name, d.log10_e)
        })
        .collect();
    println!(
        "pass {} {}: {} spp, log10 e = {:+.2} of {:.2} (directions {:+.2}, pixels {:+.2}); {}; {}",
        v.passes,
        path.display(),
        v.spp,
        v.log10_e,
        v.log10_threshold,
        v.directions_log10_e,
        v.pixels_log10_e,
        dirs.join(", "),
        status_word(v.status)
    );
}

fn status_word(s: Status) -> &'static str {
    match s {
        Status::Fail => "fail",
        Status::Pass => "pass",
        Status::Continue => "continue",
    }
}

fn print_final(v: &SequentialVerdict, given: usize) {
    if let Some((x, y, l)) = v.worst_pixel {
        println!("worst pixel ({x}, {y}): log10 e = {l:+.2}");
    }
    if v.skipped_pixels > 0 {
        println!(
            "unproven pixels: {} px skipped (oracle error an estimate); every oracle error in the verdict is a proven bound",
            v.skipped_pixels
        );
    }
    match v.status {
        Status::Fail => println!(
            "verdict: FAIL at {} spp (pass {} of {given}; e-value ≥ 1/α = {:e}, valid at any stopping time)",
            v.failed_at_spp.unwrap_or(v.spp),
            v.passes,
            1.0 / v.alpha
        ),
        Status::Pass => println!(
            "verdict: PASS at {} spp (not rejected; every direction's {}-step change found with 90 % probability by now)",
            v.spp, v.detect_steps
        ),
        Status::Continue => println!(
            "verdict: UNDECIDED at {} spp (not rejected; the stated power needs more samples: render more passes) — exit {EXIT_UNDECIDED}",
            v.spp
        ),
    }
}
