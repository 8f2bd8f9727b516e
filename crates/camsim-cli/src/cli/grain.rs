//! `camsim grain IN.exr --out OUT.exr --model seed|boolean [...]`: add film grain to an EXR.
//!
//! `seed`: the seed's hash grain (`camsim::shader::grain::seed`), linear colour, monochrome.
//! `boolean`: the Boolean model of Newson et al. 2017 (`camsim::shader::grain::boolean`), each
//! channel independently, on display-referred values in [0, 1] (larger values are clamped).

use super::{CliError, EXIT_OK, check_range};
use camsim::io::{ExrHeader, read_exr, write_exr_channels};
use camsim_lab::shader::grain::{BooleanGrain, RadiusLaw, SeedGrain};
use clap::{Args, ValueEnum};
use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::PathBuf;

/// `--model` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum GrainModelArg {
    /// The seed's per-pixel hash grain, luminance-weighted, new every frame.
    Seed,
    /// The physically-based Boolean grain model (Newson, Delon & Galerne 2017).
    Boolean,
}

/// Arguments of `camsim grain`.
#[derive(Debug, Args)]
pub struct GrainArgs {
    /// Input EXR with channels R, G, B (any renderer's).
    pub input: PathBuf,
    /// Output EXR (written atomically; other channels of the input are copied when the size is
    /// unchanged).
    #[arg(long)]
    pub out: PathBuf,
    /// Grain model.
    #[arg(long, value_enum)]
    pub model: GrainModelArg,
    /// Seed model: intensity I in [0, 1] (0.02–0.05 subtle, ≥ 0.1 stylised). Default 0.05.
    #[arg(long, default_value_t = 0.05)]
    pub intensity: f32,
    /// Boolean model: mean grain radius, input pixels, in [0.01, 16]. Default 0.1.
    #[arg(long, default_value_t = 0.1)]
    pub radius_px: f64,
    /// Boolean model: standard deviation of the (log-normal) radius, input pixels, ≥ 0;
    /// 0 = constant radius. Default 0.
    #[arg(long, default_value_t = 0.0)]
    pub radius_std_px: f64,
    /// Boolean model: Gaussian filter σ, output pixels, in [0, 16]. Default 0.8.
    #[arg(long, default_value_t = 0.8)]
    pub sigma_px: f64,
    /// Boolean model: Monte Carlo samples per output pixel, 1..=100000. Default 800. The cost is
    /// proportional to samples × output pixels × channels: for the 480×320 RGB demo, measured,
    /// 125 CPU-s at the default (about 65 s on 2 idle cores) and 17 CPU-s at 100; a progress bar
    /// on stderr when it is a terminal.
    #[arg(long, default_value_t = 800)]
    pub samples: u32,
    /// Boolean model: output pixels per input pixel, in [0.125, 16]. Default 1.
    #[arg(long, default_value_t = 1.0)]
    pub zoom: f64,
    /// Frame number (seed model: in the hash). Default 0.
    #[arg(long, default_value_t = 0)]
    pub frame: u32,
    /// Seed (any u64). Default 0.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// The Boolean model's progress on stderr, drawn only when stderr is a terminal: output rows over
/// every channel.
struct RowBar(Option<indicatif::ProgressBar>);

impl RowBar {
    fn new(rows: u64) -> Self {
        if !std::io::stderr().is_terminal() {
            return Self(None);
        }
        let bar = indicatif::ProgressBar::with_draw_target(
            Some(rows),
            indicatif::ProgressDrawTarget::stderr(),
        );
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "grain {bar:40} {pos}/{len} rows (all channels) {elapsed} (eta {eta})",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Self(Some(bar))
    }

    fn row_done(&self) {
        if let Some(b) = &self.0 {
            b.inc(1);
        }
    }

    fn finish(&self) {
        if let Some(b) = &self.0 {
            b.finish_and_clear();
        }
    }
}

/// Run `camsim grain`.
pub fn run(args: &GrainArgs) -> Result<i32, CliError> {
    if args.out.extension().and_then(|e| e.to_str()) != Some("exr") {
        return Err(CliError::BadInput(format!(
            "--out must name a .exr file, got {}",
            args.out.display()
        )));
    }
    super::refuse_overwriting_inputs(&[("--out", &args.out)], &[&args.input])?;
    let img = read_exr(&args.input).map_err(|e| CliError::BadInput(format!("IN: {e}")))?;
    let planes: Vec<Vec<f32>> = ["R", "G", "B"]
        .iter()
        .map(|c| {
            img.channel_where(c, "finite", f32::is_finite)
                .map(<[f32]>::to_vec)
        })
        .collect::<Result<_, _>>()
        .map_err(|e| CliError::BadInput(format!("IN: {e}")))?;
    let (w, h) = (img.width as u32, img.height as u32);
    let grained = match args.model {
        GrainModelArg::Seed => seed_model(args, &planes, w, h)?,
        GrainModelArg::Boolean => boolean_model(args, &planes, w, h)?,
    };
    let (out_w, out_h, out_planes) = (grained.width, grained.height, grained.planes);
    let text = BTreeMap::from([("camsim/grain".to_owned(), grained.note)]);
    let mut channels: Vec<(&str, Vec<f32>)> = Vec::new();
    let names = ["R", "G", "B"];
    if (out_w, out_h) == (w, h) {
        for (name, data) in &img.channels {
            if !names.contains(&name.as_str()) {
                channels.push((name.as_str(), data.clone()));
            }
        }
    }
    for (name, data) in names.iter().zip(out_planes) {
        channels.push((name, data));
    }
    let header = ExrHeader {
        software: Some(format!("camsim {}", env!("CARGO_PKG_VERSION"))),
        text,
        ..ExrHeader::default()
    };
    write_exr_channels(&args.out, out_w as usize, out_h as usize, channels, &header)
        .map_err(|e| CliError::Runtime(e.to_string()))?;
    println!("wrote {} ({out_w}x{out_h} px)", args.out.display());
    Ok(EXIT_OK)
}

/// The grained R, G, B planes, their size (px) and the header's description of the model.
struct Grained {
    width: u32,
    height: u32,
    planes: Vec<Vec<f32>>,
    note: String,
}

fn seed_model(args: &GrainArgs, planes: &[Vec<f32>], w: u32, h: u32) -> Result<Grained, CliError> {
    let i = check_range("--intensity", f64::from(args.intensity), 0.0, 1.0)? as f32;
    let g = SeedGrain::new(i)
        .map_err(|e| CliError::BadInput(format!("--intensity: {e}")))?
        .with_seed(args.seed);
    let rgb: Vec<[f32; 3]> = (0..planes[0].len())
        .map(|k| [planes[0][k], planes[1][k], planes[2][k]])
        .collect();
    let out = g.apply_image(&rgb, w, h, args.frame);
    Ok(Grained {
        width: w,
        height: h,
        planes: (0..3).map(|c| out.iter().map(|p| p[c]).collect()).collect(),
        note: format!(
            "seed model, intensity {i}, frame {}, seed {}",
            args.frame, args.seed
        ),
    })
}

fn boolean_model(
    args: &GrainArgs,
    planes: &[Vec<f32>],
    w: u32,
    h: u32,
) -> Result<Grained, CliError> {
    let bad = |e| {
        CliError::BadInput(format!(
            "--radius-px/--radius-std-px/--sigma-px/--samples/--zoom: {e}"
        ))
    };
    let law = RadiusLaw::from_mean_std(args.radius_px, args.radius_std_px).map_err(bad)?;
    let g =
        BooleanGrain::new(law, args.sigma_px, args.samples, args.zoom, args.seed).map_err(bad)?;
    warn_clamped(planes, w, h);
    let (ow, oh) = g.output_size(w, h);
    eprintln!(
        "camsim: grain: Boolean model, {} channels of {ow}x{oh} px at {} samples a pixel",
        planes.len(),
        args.samples
    );
    let bar = RowBar::new(u64::from(oh) * planes.len() as u64);
    let out = planes
        .iter()
        .enumerate()
        .map(|(c, p)| {
            let grey: Vec<f32> = p
                .iter()
                .map(|v| if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) })
                .collect();
            g.render_channel_with(&grey, w, h, c as u32, &|| bar.row_done())
        })
        .collect();
    bar.finish();
    Ok(Grained {
        width: ow,
        height: oh,
        planes: out,
        note: format!(
            "Boolean model (Newson et al. 2017): radius {:?}, sigma {} output px, {} samples, zoom {}, seed {}",
            law, args.sigma_px, args.samples, args.zoom, args.seed
        ),
    })
}

/// The Boolean model takes grey levels in [0, 1]; say how many values it clamps.
fn warn_clamped(planes: &[Vec<f32>], w: u32, h: u32) {
    let clipped = planes
        .iter()
        .flatten()
        .filter(|v| !(**v >= 0.0 && **v <= 1.0))
        .count();
    if clipped > 0 {
        eprintln!(
            "camsim: warning: {clipped} input pixel values (of {} pixels × {} channels) were \
             outside [0, 1] and were clamped: the Boolean model takes grey levels in [0, 1]",
            w * h,
            planes.len()
        );
    }
}
