//! `camsim post`: the seed's real-time camera effects as post-processes and accumulations
//! (`camsim::shader::post`, `accumulate`, `taa`; `papers/post-process-dof.md`,
//! `papers/motion-blur-post.md`).
//!
//! - `post dof IN.exr --out OUT.exr`: gather depth of field on a sharp frame with `Z`;
//! - `post motion IN.exr --out OUT.exr --method seed|box|mcguire`: velocity-buffer motion blur on a
//!   sharp frame with `Z` and `forward.u/v`;
//! - `post accumulate --scene S.json --out OUT.exr --passes K`: accumulation DoF of a layered scene
//!   (the seed's multipass buffers), every pass an exact pinhole frame;
//! - `post taa --scene S.json --out OUT.exr --frames F`: the TAA-style hybrid of a layered scene,
//!   one exact sharp frame per jittered shutter time.
//!
//! The two post-processes drop the input's `R.var`, `G.var`, `B.var` (its noise, not the output's);
//! `dof` writes the `coc.px` it applied; every other channel is copied unchanged.

use super::{CliError, EXIT_OK, check_range};
use camsim::io::{ExrHeader, ExrImage, read_exr, write_exr_channels};
use camsim::optics::{Framing, ThinLens};
use camsim::oracle::{convert::layered_from_scene, layered::LayeredScene};
use camsim::sampling::aperture::Aperture;
use camsim::scene::Scene;
use camsim_lab::shader::accumulate::{LensSequence, accumulate};
use camsim_lab::shader::post::kernel::KernelKind;
use camsim_lab::shader::post::{
    DofMethod, DofSettings, Frame, MotionMethod, MotionSettings, coc_px_from_depth, depth_of_field,
    motion_blur,
};
use camsim_lab::shader::taa::{History, Jitter, temporal_accumulate};
use camsim_lab::shader::truth::raster;
use clap::{Args, Subcommand, ValueEnum};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Arguments of `camsim post`.
#[derive(Debug, Args)]
pub struct PostArgs {
    #[command(subcommand)]
    command: PostCommand,
}

#[derive(Debug, Subcommand)]
enum PostCommand {
    /// Gather depth of field on a sharp frame with `Z` (CoC from the thin lens of --scene or of
    /// the lens flags, else the input's `coc.px` channel).
    Dof(DofArgs),
    /// Velocity-buffer motion blur on a sharp mid-shutter frame with `Z` and `forward.u/v`.
    Motion(MotionArgs),
    /// Accumulation DoF of a layered scene: the mean of K exact pinhole frames through K lens
    /// points (the seed's multipass buffers).
    Accumulate(AccumulateArgs),
    /// TAA-style hybrid of a layered scene: F exact sharp frames, one jittered shutter time
    /// each, accumulated in a uniform or exponential history.
    Taa(TaaArgs),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum DofMethodArg {
    /// The centre's CoC for every tap, no depth test.
    Naive,
    /// Coverage- and depth-tested gather with foreground bleeding.
    DepthAware,
    /// Jimenez 2014 scatter-as-gather: background/foreground split by tile minimum depth.
    ScatterGather,
}

impl DofMethodArg {
    fn method(self) -> DofMethod {
        match self {
            DofMethodArg::Naive => DofMethod::Naive,
            DofMethodArg::DepthAware => DofMethod::DepthAware,
            DofMethodArg::ScatterGather => DofMethod::ScatterGather,
        }
    }
}

#[derive(Debug, Args)]
struct DofArgs {
    /// Input EXR with R, G, B and Z (axial depth, metres; +inf on a miss).
    input: PathBuf,
    /// Output EXR (written atomically; the input's other channels are copied).
    #[arg(long)]
    out: PathBuf,
    /// Gather kernel: seed16 (the seed's 16 points in [−1,1]²), disk16, poisson:N (Bridson, N
    /// points in the unit disk) or polygon:N (N points uniform over the aperture); N in
    /// [1, 4096]. Default disk16.
    #[arg(long, default_value = "disk16")]
    kernel: String,
    /// Gather method. Default depth-aware.
    #[arg(long, value_enum, default_value_t = DofMethodArg::DepthAware)]
    method: DofMethodArg,
    /// Scene whose camera gives the lens, framing, sensor and aperture shape (its resolution
    /// must match the input's).
    #[arg(long, conflicts_with_all = ["focal_length_mm", "f_number"])]
    scene: Option<PathBuf>,
    /// Without --scene: focal length, mm (> 0). Needs --f-number, --focus-distance-m and
    /// --sensor-width-mm.
    #[arg(long, requires_all = ["f_number", "focus_distance_m", "sensor_width_mm"])]
    focal_length_mm: Option<f64>,
    /// Without --scene: f-number (> 0).
    #[arg(long, requires = "focal_length_mm")]
    f_number: Option<f64>,
    /// Without --scene: focus distance, metres (> focal length).
    #[arg(long, requires = "focal_length_mm")]
    focus_distance_m: Option<f64>,
    /// Without --scene: sensor width, mm (> 0); framing is physical (sensor at the image
    /// distance); the aperture a circle.
    #[arg(long, requires = "focal_length_mm")]
    sensor_width_mm: Option<f64>,
    /// Tile side of the neighbourhood reductions (search radius, tile minimum depth), px,
    /// 1..=256. Default 16.
    #[arg(long, default_value_t = 16)]
    tile_px: u32,
    /// Scatter-gather: foreground opacity factor F in [0.1, 10] (the talk's 2; 1 is area-exact).
    /// Default 2.
    #[arg(long, default_value_t = 2.0)]
    foreground_scale: f32,
    /// Scatter-gather: depth range over which a tap fades from foreground to background,
    /// metres, in (0, 1e6]. Default 0.05.
    #[arg(long, default_value_t = 0.05)]
    background_range_m: f32,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum MotionMethodArg {
    /// The seed's taps along the pixel's own velocity, triangle-weighted.
    Seed,
    /// The same taps with equal weights (the box-shutter kernel).
    Box,
    /// McGuire et al. 2012: TileMax/NeighborMax, jittered taps, soft depth compare.
    Mcguire,
}

#[derive(Debug, Args)]
struct MotionArgs {
    /// Input EXR with R, G, B, Z (metres) and forward.u, forward.v (px over the open shutter).
    input: PathBuf,
    /// Output EXR (written atomically; the input's other channels are copied).
    #[arg(long)]
    out: PathBuf,
    /// Method.
    #[arg(long, value_enum)]
    method: MotionMethodArg,
    /// Taps per pixel S, 1..=255 (McGuire skips the centre tap of an odd S). Default 15.
    #[arg(long, default_value_t = 15)]
    taps: u32,
    /// McGuire: tile size k and the half-velocity clamp, px, 1..=256. Default 20.
    #[arg(long, default_value_t = 20)]
    tile: u32,
    /// McGuire: soft depth-comparison extent, metres, in (0, 1e6]. Default 0.01.
    #[arg(long, default_value_t = 0.01)]
    soft_z_m: f32,
}

#[derive(Debug, Args)]
struct AccumulateArgs {
    /// A layered scene (the oracle's class) with a plane of focus.
    #[arg(long)]
    scene: PathBuf,
    /// Output EXR (R, G, B).
    #[arg(long)]
    out: PathBuf,
    /// Passes K, 1..=65536.
    #[arg(long)]
    passes: usize,
    /// Go over 2³⁰ exact pixels (width × height × K, MAX_EXACT_FRAME_PIXELS) or 2²⁴ px a frame
    /// (default: refuse).
    #[arg(long)]
    allow_large: bool,
    /// Lens points: seed16, disk16 (cycled 16-point sets), r2 (low-discrepancy over the
    /// aperture) or random:SEED (independent uniform points). Default r2.
    #[arg(long, default_value = "r2")]
    sequence: String,
}

#[derive(Debug, Args)]
struct TaaArgs {
    /// A layered scene (the oracle's class) with a plane of focus and a shutter.
    #[arg(long)]
    scene: PathBuf,
    /// Output EXR (R, G, B).
    #[arg(long)]
    out: PathBuf,
    /// Frames F, 1..=65536.
    #[arg(long)]
    frames: usize,
    /// Go over 2³⁰ exact pixels (width × height × F, MAX_EXACT_FRAME_PIXELS) or 2²⁴ px a frame
    /// (default: refuse).
    #[arg(long)]
    allow_large: bool,
    /// History: uniform (running mean) or exponential:ALPHA (ALPHA in (0, 1]). Default uniform.
    #[arg(long, default_value = "uniform")]
    history: String,
    /// Time jitter: golden (R1 sequence) or random:SEED. Default golden.
    #[arg(long, default_value = "golden")]
    jitter: String,
}

/// Run `camsim post`.
pub fn run(args: &PostArgs) -> Result<i32, CliError> {
    match &args.command {
        PostCommand::Dof(a) => run_dof(a),
        PostCommand::Motion(a) => run_motion(a),
        PostCommand::Accumulate(a) => run_accumulate(a),
        PostCommand::Taa(a) => run_taa(a),
    }
}

fn check_exr_out(out: &Path) -> Result<(), CliError> {
    if out.extension().and_then(|e| e.to_str()) == Some("exr") {
        Ok(())
    } else {
        Err(CliError::BadInput(format!(
            "--out must name a .exr file, got {}",
            out.display()
        )))
    }
}

fn bad_in(e: impl std::fmt::Display) -> CliError {
    CliError::BadInput(format!("IN: {e}"))
}

/// The input's colour and depth as a frame. A NaN or ∞ colour, or a NaN or negative depth, is
/// refused naming the channel and pixel: a gather would spread it over its neighbours.
fn read_frame(img: &ExrImage) -> Result<Frame, CliError> {
    for c in ["R", "G", "B"] {
        img.channel_where(c, "finite", f32::is_finite)
            .map_err(bad_in)?;
    }
    let rgb = img.rgb(["R", "G", "B"]).map_err(bad_in)?;
    let z = img
        .channel_where("Z", "≥ 0 m (+inf on a miss)", |z| z >= 0.0)
        .map_err(bad_in)?;
    Ok(Frame {
        width: img.width as u32,
        height: img.height as u32,
        rgb: rgb.iter().map(|c| c.map(|v| v as f32)).collect(),
        depth_m: z.to_vec(),
    })
}

/// Channels of the input that describe its own pixels' noise, not the post-processed output's:
/// dropped rather than copied as if they held for the result.
const STALE_CHANNELS: [&str; 3] = ["R.var", "G.var", "B.var"];

/// Write `rgb` over the input's R, G, B and `replaced` over its channels of those names,
/// dropping [`STALE_CHANNELS`] and keeping every other channel.
fn write_over(
    input: &ExrImage,
    out: &Path,
    rgb: &[[f32; 3]],
    replaced: Vec<(&str, Vec<f32>)>,
    note: String,
) -> Result<(), CliError> {
    let names = ["R", "G", "B"];
    let written = |n: &str| {
        names.contains(&n) || STALE_CHANNELS.contains(&n) || replaced.iter().any(|(r, _)| *r == n)
    };
    let mut channels: Vec<(&str, Vec<f32>)> = input
        .channels
        .iter()
        .filter(|(n, _)| !written(n))
        .map(|(n, d)| (n.as_str(), d.clone()))
        .collect();
    for (c, name) in names.iter().enumerate() {
        channels.push((name, rgb.iter().map(|p| p[c]).collect()));
    }
    channels.extend(replaced);
    write_rgb_channels(out, input.width, input.height, channels, note)
}

fn write_rgb_channels(
    out: &Path,
    width: usize,
    height: usize,
    channels: Vec<(&str, Vec<f32>)>,
    note: String,
) -> Result<(), CliError> {
    let mut text = BTreeMap::new();
    text.insert("camsim/post".to_owned(), note);
    let header = ExrHeader {
        software: Some(format!("camsim {}", env!("CARGO_PKG_VERSION"))),
        text,
        ..ExrHeader::default()
    };
    write_exr_channels(out, width, height, channels, &header)
        .map_err(|e| CliError::Runtime(e.to_string()))?;
    println!("wrote {} ({width}x{height} px)", out.display());
    Ok(())
}

fn load_scene(path: &Path) -> Result<Scene, CliError> {
    Scene::load(path).map_err(|e| CliError::BadInput(format!("--scene: {e}")))
}

/// The signed CoC per pixel (px) and the aperture outline for `post dof`.
fn dof_lens(a: &DofArgs, img: &ExrImage, frame: &Frame) -> Result<(Vec<f32>, Aperture), CliError> {
    if let Some(path) = &a.scene {
        let scene = load_scene(path)?;
        let c = &scene.camera;
        if (c.width_px, c.height_px) != (frame.width, frame.height) {
            return Err(CliError::BadInput(format!(
                "--scene: camera.resolution_px is {}x{}, the input is {}x{}",
                c.width_px, c.height_px, frame.width, frame.height
            )));
        }
        let coc = coc_px_from_depth(
            &frame.depth_m,
            &c.lens,
            c.framing,
            c.sensor_width_m,
            c.width_px,
        );
        return Ok((coc, c.aperture.clone()));
    }
    if let (Some(f_mm), Some(n), Some(s1), Some(sw_mm)) = (
        a.focal_length_mm,
        a.f_number,
        a.focus_distance_m,
        a.sensor_width_mm,
    ) {
        let f_mm = check_range("--focal-length-mm", f_mm, 1e-3, 1e5)?;
        let n = check_range("--f-number", n, 1e-3, 1e4)?;
        let sw_mm = check_range("--sensor-width-mm", sw_mm, 1e-3, 1e5)?;
        let lens = ThinLens::from_f_number(f_mm * 1e-3, n, s1).map_err(|e| {
            CliError::BadInput(format!(
                "--focal-length-mm/--f-number/--focus-distance-m: {e}"
            ))
        })?;
        let coc = coc_px_from_depth(
            &frame.depth_m,
            &lens,
            Framing::Physical,
            sw_mm * 1e-3,
            frame.width,
        );
        return Ok((coc, Aperture::circle()));
    }
    if img.channel("coc.px").is_ok() {
        img.channel_where("coc.px", "finite", f32::is_finite)
            .map_err(bad_in)?;
    }
    let coc = img.channel("coc.px").map_err(|_| {
        CliError::BadInput(
            "IN has no coc.px channel: give --scene SCENE.json or the lens flags (--focal-length-mm, --f-number, --focus-distance-m, --sensor-width-mm)".into(),
        )
    })?;
    Ok((coc.to_vec(), Aperture::circle()))
}

fn run_dof(a: &DofArgs) -> Result<i32, CliError> {
    check_exr_out(&a.out)?;
    let mut inputs = vec![a.input.as_path()];
    inputs.extend(a.scene.as_deref());
    super::refuse_overwriting_inputs(&[("--out", &a.out)], &inputs)?;
    let kernel_kind =
        KernelKind::parse(&a.kernel).map_err(|e| CliError::BadInput(format!("--kernel: {e}")))?;
    if !(1..=256).contains(&a.tile_px) {
        return Err(CliError::BadInput(format!(
            "--tile-px must be an integer in [1, 256], got {}",
            a.tile_px
        )));
    }
    let fg = check_range(
        "--foreground-scale",
        f64::from(a.foreground_scale),
        0.1,
        10.0,
    )? as f32;
    let range = f64::from(a.background_range_m);
    if !(range > 0.0 && range <= 1e6) {
        return Err(CliError::BadInput(format!(
            "--background-range-m must be in (0, 1e6], got {range}"
        )));
    }
    let img = read_exr(&a.input).map_err(bad_in)?;
    let frame = read_frame(&img)?;
    let (coc, aperture) = dof_lens(a, &img, &frame)?;
    let points = kernel_kind
        .points(&aperture)
        .map_err(|e| CliError::BadInput(format!("--kernel: {e}")))?;
    let mut s = DofSettings::new(points, a.method.method(), aperture);
    s.tile_px = a.tile_px;
    s.foreground_scale = fg;
    s.background_range_m = a.background_range_m;
    let out = depth_of_field(&frame, &coc, &s);
    warn_if_no_blur(&coc, a);
    let note = format!(
        "dof: method {}, kernel {}, tile {} px, F {}, background range {} m",
        a.method.method().name(),
        kernel_kind.name(),
        a.tile_px,
        fg,
        a.background_range_m
    );
    write_over(&img, &a.out, &out, vec![("coc.px", coc)], note)?;
    Ok(EXIT_OK)
}

/// Largest |CoC| (px) below which the gather changes no pixel visibly.
const NO_BLUR_PX: f32 = 0.5;

/// Say so when `post dof` would do nothing: a pinhole render's own `coc.px` is 0 everywhere.
fn warn_if_no_blur(coc: &[f32], a: &DofArgs) {
    let largest = coc.iter().fold(0.0f32, |m, c| m.max(c.abs()));
    if largest < NO_BLUR_PX {
        let source = if a.scene.is_some() {
            "the lens of --scene"
        } else if a.focal_length_mm.is_some() {
            "the lens flags"
        } else {
            "the input's coc.px (0 for a pinhole render)"
        };
        eprintln!(
            "camsim: warning: the largest CoC from {source} is {largest:.3} px (< {NO_BLUR_PX} px): \
             the output is the input, unblurred; give --scene SCENE.json or the lens flags for \
             the lens to simulate"
        );
    }
}

fn run_motion(a: &MotionArgs) -> Result<i32, CliError> {
    check_exr_out(&a.out)?;
    super::refuse_overwriting_inputs(&[("--out", &a.out)], &[&a.input])?;
    if !(1..=255).contains(&a.taps) {
        return Err(CliError::BadInput(format!(
            "--taps must be an integer in [1, 255], got {}",
            a.taps
        )));
    }
    if !(1..=256).contains(&a.tile) {
        return Err(CliError::BadInput(format!(
            "--tile must be an integer in [1, 256], got {}",
            a.tile
        )));
    }
    let z = f64::from(a.soft_z_m);
    if !(z > 0.0 && z <= 1e6) {
        return Err(CliError::BadInput(format!(
            "--soft-z-m must be in (0, 1e6], got {z}"
        )));
    }
    let img = read_exr(&a.input).map_err(bad_in)?;
    let frame = read_frame(&img)?;
    let u = img
        .channel_where("forward.u", "finite", f32::is_finite)
        .map_err(bad_in)?;
    let v = img
        .channel_where("forward.v", "finite", f32::is_finite)
        .map_err(bad_in)?;
    let motion: Vec<[f32; 2]> = u.iter().zip(v).map(|(&u, &v)| [u, v]).collect();
    let method = match a.method {
        MotionMethodArg::Seed => MotionMethod::Seed,
        MotionMethodArg::Box => MotionMethod::Box,
        MotionMethodArg::Mcguire => MotionMethod::McGuire,
    };
    let mut s = MotionSettings::new(method);
    s.taps = a.taps;
    s.tile_px = a.tile;
    s.soft_z_m = a.soft_z_m;
    let out = motion_blur(&frame, &motion, &s);
    let note = format!(
        "motion: method {}, taps {}, tile {} px, soft-z {} m",
        method.name(),
        a.taps,
        a.tile,
        a.soft_z_m
    );
    write_over(&img, &a.out, &out, Vec::new(), note)?;
    Ok(EXIT_OK)
}

/// A layered scene with a plane of focus (what the exact pinhole raster needs).
fn layered_scene(path: &Path) -> Result<LayeredScene, CliError> {
    let scene = load_scene(path)?;
    let layered = layered_from_scene(&scene).map_err(|e| {
        CliError::BadInput(format!(
            "--scene: not a layered scene (the oracle's class): {e}"
        ))
    })?;
    if !raster::applies(&layered) {
        return Err(CliError::BadInput(
            "--scene: camera.focus_surface must be \"plane\" for exact pinhole frames".into(),
        ));
    }
    Ok(layered)
}

/// The work budget of `frames` exact frames of the scene (the count is at most 65 536).
fn check_frames_budget(
    layered: &LayeredScene,
    frames: usize,
    allow_large: bool,
) -> Result<(), CliError> {
    let [w, h] = layered.camera.resolution_px;
    let frames = u32::try_from(frames).unwrap_or(u32::MAX);
    Ok(camsim::ops::check_exact_frames_budget(
        w,
        h,
        frames,
        allow_large,
    )?)
}

fn count_flag(flag: &str, n: usize) -> Result<usize, CliError> {
    if (1..=65_536).contains(&n) {
        Ok(n)
    } else {
        Err(CliError::BadInput(format!(
            "{flag} must be an integer in [1, 65536], got {n}"
        )))
    }
}

/// `random:SEED` → the seed; names `flag` on error.
fn parse_seed(flag: &str, s: &str) -> Result<u32, CliError> {
    s.parse::<u32>()
        .map_err(|_| CliError::BadInput(format!("{flag}: random:SEED needs a u32 seed, got `{s}`")))
}

fn write_rgb_only(
    out: &Path,
    layered: &LayeredScene,
    rgb: &[[f64; 3]],
    note: String,
) -> Result<(), CliError> {
    let [w, h] = layered.camera.resolution_px;
    let channels: Vec<(&str, Vec<f32>)> = ["R", "G", "B"]
        .iter()
        .enumerate()
        .map(|(c, n)| (*n, rgb.iter().map(|p| p[c] as f32).collect()))
        .collect();
    write_rgb_channels(out, w as usize, h as usize, channels, note)
}

fn run_accumulate(a: &AccumulateArgs) -> Result<i32, CliError> {
    check_exr_out(&a.out)?;
    super::refuse_overwriting_inputs(&[("--out", &a.out)], &[&a.scene])?;
    let passes = count_flag("--passes", a.passes)?;
    let seq = match a.sequence.as_str() {
        "seed16" => LensSequence::Seed16,
        "disk16" => LensSequence::Disk16,
        "r2" => LensSequence::R2,
        s => match s.split_once(':') {
            Some(("random", seed)) => LensSequence::Random {
                seed: parse_seed("--sequence", seed)?,
            },
            _ => {
                return Err(CliError::BadInput(format!(
                    "--sequence must be seed16, disk16, r2 or random:SEED, got `{s}`"
                )));
            }
        },
    };
    let layered = layered_scene(&a.scene)?;
    check_frames_budget(&layered, passes, a.allow_large)?;
    let img = accumulate(&layered, seq, &[passes]).remove(0);
    let note = format!(
        "accumulation DoF: {} lens points, {passes} passes",
        seq.name()
    );
    write_rgb_only(&a.out, &layered, &img, note)?;
    Ok(EXIT_OK)
}

fn run_taa(a: &TaaArgs) -> Result<i32, CliError> {
    check_exr_out(&a.out)?;
    super::refuse_overwriting_inputs(&[("--out", &a.out)], &[&a.scene])?;
    let frames = count_flag("--frames", a.frames)?;
    let history = match a.history.split_once(':') {
        None if a.history == "uniform" => History::Uniform,
        Some(("exponential", alpha)) => {
            let alpha: f64 = alpha.parse().map_err(|_| {
                CliError::BadInput(format!(
                    "--history: exponential:ALPHA needs a number, got `{alpha}`"
                ))
            })?;
            // Spelled out: check_range would print f64::MIN_POSITIVE as 300 decimal digits.
            if !(alpha > 0.0 && alpha <= 1.0) {
                return Err(CliError::BadInput(format!(
                    "--history exponential:ALPHA must be a number in (0, 1], got {alpha}"
                )));
            }
            History::Exponential { alpha }
        }
        _ => {
            return Err(CliError::BadInput(format!(
                "--history must be uniform or exponential:ALPHA (ALPHA in (0, 1]), got `{}`",
                a.history
            )));
        }
    };
    let jitter = match a.jitter.split_once(':') {
        None if a.jitter == "golden" => Jitter::Golden,
        Some(("random", seed)) => Jitter::Random {
            seed: parse_seed("--jitter", seed)?,
        },
        _ => {
            return Err(CliError::BadInput(format!(
                "--jitter must be golden or random:SEED, got `{}`",
                a.jitter
            )));
        }
    };
    let layered = layered_scene(&a.scene)?;
    if layered.camera.time.is_none() {
        return Err(CliError::BadInput(
            "--scene: camera.shutter is absent (the TAA hybrid jitters time inside the shutter)"
                .into(),
        ));
    }
    check_frames_budget(&layered, frames, a.allow_large)?;
    let img = temporal_accumulate(&layered, jitter, history, &[frames]).remove(0);
    let note = format!("taa: {frames} frames, history {history:?}, jitter {jitter:?}");
    write_rgb_only(&a.out, &layered, &img, note)?;
    Ok(EXIT_OK)
}
