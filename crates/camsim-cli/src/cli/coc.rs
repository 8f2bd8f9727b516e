//! `camsim coc`: the circle of confusion and depth of field of a thin lens.

use super::{CliError, EXIT_OK, check_positive};
use camsim::optics::{CocReport, Framing, ThinLens, coc_report};
use clap::{Args, ValueEnum};

/// Framing flag values.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum FramingArg {
    /// Sensor at the image distance v (focus breathing).
    Physical,
    /// Sensor at the focal length f (Mitsuba 3, pbrt-v4, Cycles).
    FocalLength,
}

impl From<FramingArg> for Framing {
    fn from(f: FramingArg) -> Self {
        match f {
            FramingArg::Physical => Framing::Physical,
            FramingArg::FocalLength => Framing::FocalLength,
        }
    }
}

#[derive(Debug, Args)]
// `--focus-distance-m` is required, but through `required_unless_present` (so that the old
// `--focus-m` gets its rename message), which clap leaves off the generated usage line.
#[command(
    override_usage = "camsim coc --focal-length-mm <FOCAL_LENGTH_MM> --f-number <F_NUMBER> \
                      --focus-distance-m <FOCUS_DISTANCE_M> --depth-m <DEPTH_M> [OPTIONS]"
)]
pub struct CocArgs {
    /// Focal length f, millimetres (> 0).
    #[arg(long)]
    focal_length_mm: f64,
    /// f-number N = f/A (> 0).
    #[arg(long)]
    f_number: f64,
    /// Focus distance S1 from the lens plane, metres (> f).
    #[arg(long, required_unless_present = "renamed_focus_m")]
    focus_distance_m: Option<f64>,
    /// The old name of `--focus-distance-m` (before scene format 2): refused with a message
    /// naming the new flag, so scripts fail loudly rather than silently mean something else.
    #[arg(long = "focus-m", hide = true)]
    renamed_focus_m: Option<f64>,
    /// Object depth S2 from the lens plane, metres (> 0).
    #[arg(long)]
    depth_m: f64,
    /// Sensor width, millimetres (> 0). Default 36 (full frame).
    #[arg(long, default_value_t = 36.0)]
    sensor_width_mm: f64,
    /// Horizontal resolution, pixels (≥ 1). Default 1920.
    #[arg(long, default_value_t = 1920)]
    width_px: u32,
    /// Acceptable-sharpness CoC limit for hyperfocal and DOF limits, millimetres (> 0). Default 0.03.
    #[arg(long, default_value_t = 0.03)]
    coc_limit_mm: f64,
    /// Framing used for the CoC in pixels.
    #[arg(long, value_enum, default_value_t = FramingArg::Physical)]
    framing: FramingArg,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &CocArgs) -> Result<i32, CliError> {
    let f_mm = check_positive("--focal-length-mm", args.focal_length_mm)?;
    let n = check_positive("--f-number", args.f_number)?;
    if args.renamed_focus_m.is_some() {
        return Err(CliError::BadInput(
            "--focus-m was renamed --focus-distance-m (metres, > focal length)".into(),
        ));
    }
    let s1 = check_positive(
        "--focus-distance-m",
        args.focus_distance_m.unwrap_or(f64::NAN),
    )?;
    let s2 = check_positive("--depth-m", args.depth_m)?;
    let w_mm = check_positive("--sensor-width-mm", args.sensor_width_mm)?;
    let c_lim_mm = check_positive("--coc-limit-mm", args.coc_limit_mm)?;
    if args.width_px == 0 {
        return Err(CliError::BadInput(
            "--width-px must be an integer ≥ 1, got 0".into(),
        ));
    }
    if s1 <= f_mm * 1e-3 {
        return Err(CliError::BadInput(format!(
            "--focus-distance-m must exceed the focal length ({} m), got {s1}",
            f_mm * 1e-3
        )));
    }
    // The lens's own check names its field (`aperture_diameter_m`); name the flags that set it.
    let lens = ThinLens::from_f_number(f_mm * 1e-3, n, s1).map_err(|e| {
        CliError::BadInput(format!(
            "--focal-length-mm {f_mm:?} / --f-number {n:?}: {e}"
        ))
    })?;
    let report = coc_report(
        &lens,
        s2,
        w_mm * 1e-3,
        args.width_px,
        c_lim_mm * 1e-3,
        args.framing.into(),
    );
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).expect("report serialises")
        );
    } else {
        print_text(&report);
    }
    Ok(EXIT_OK)
}

fn print_text(r: &CocReport) {
    println!(
        "CoC diameter        {:.6} mm  ({:.3} px, {:?} framing)",
        r.coc_diameter_mm, r.coc_diameter_px, r.framing
    );
    println!(
        "signed CoC          {:+.6} mm  ({:+.3} px, {})",
        r.signed_coc_mm, r.signed_coc_px, r.side
    );
    println!(
        "shader form         {:.6} mm  (apertureSize = A·f/(S1−f) = {:.6} mm: exact)",
        r.shader_coc_mm, r.shader_aperture_size_mm
    );
    println!(
        "seed variant        {:.6} mm  (refuted; see papers/thin-lens-coc.md)",
        r.seed_variant_coc_mm
    );
    println!(
        "image distance v    {:.6} mm  (magnification {:.6})",
        r.image_distance_mm, r.magnification
    );
    println!("angle of view       {:.4}°", r.angle_of_view_deg);
    println!("hyperfocal          {:.4} m", r.hyperfocal_m);
    match r.dof_far_m {
        Some(far) => println!("depth of field      {:.4} m to {:.4} m", r.dof_near_m, far),
        None => println!("depth of field      {:.4} m to infinity", r.dof_near_m),
    }
}
