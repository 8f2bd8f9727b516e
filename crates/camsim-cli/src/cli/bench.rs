//! `camsim bench SCENE`: where a render's time goes. The sample loop is timed apart from start-up,
//! scene set-up (BVH), the auxiliary chief rays and the EXR/PNG/sidecar writes, so that a
//! side-by-side benchmark can set the loop against another renderer's render call alone
//! (`validation/bench/bench_suite.py`).

use super::render::{SamplingArgs, load_valid_scene};
use super::{CliError, EXIT_OK};
use camsim::io::{
    RenderOutputs, Sidecar, sidecar_path, write_exr, write_png_preview, write_render_outputs,
    write_sidecar,
};
use camsim::render::{RenderOptions, RenderProfile, Simd, render_profiled};
use clap::{Args, ValueEnum};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Packet widths for `--simd`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SimdArg {
    /// The widest path this CPU runs (16 lanes with AVX-512F and DQ).
    Auto,
    /// At most 8 lanes (AVX2).
    Avx2,
    /// 4 lanes (the portable baseline).
    Baseline,
}

impl From<SimdArg> for Simd {
    fn from(s: SimdArg) -> Self {
        match s {
            SimdArg::Auto => Simd::Auto,
            SimdArg::Avx2 => Simd::Avx2,
            SimdArg::Baseline => Simd::Baseline,
        }
    }
}

/// Render a scene `--repeat` times (after one untimed warm-up) and print the time of each phase,
/// wall and process CPU, and the sample loop's samples per second. Writes nothing but a temporary
/// EXR, PNG and sidecar (timed, then deleted).
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Scene file (JSON).
    scene: PathBuf,
    #[command(flatten)]
    sampling: SamplingArgs,
    /// Timed renders, 1..=100; the figures are their medians. Default 3.
    #[arg(long, default_value_t = 3)]
    repeat: u32,
    /// Packet width. Default auto.
    #[arg(long, value_enum, default_value = "auto")]
    simd: SimdArg,
    /// Print one JSON object (every repeat's profile, the medians, the writes) instead of text.
    #[arg(long)]
    json: bool,
}

/// Median of `v` (not empty).
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The phase-by-phase median of several profiles (not empty).
fn median_profile(p: &[RenderProfile]) -> RenderProfile {
    let m = |f: fn(&RenderProfile) -> f64| median(p.iter().map(f).collect());
    RenderProfile {
        setup_wall_s: m(|p| p.setup_wall_s),
        setup_cpu_s: m(|p| p.setup_cpu_s),
        samples_wall_s: m(|p| p.samples_wall_s),
        samples_cpu_s: m(|p| p.samples_cpu_s),
        aux_wall_s: m(|p| p.aux_wall_s),
        aux_cpu_s: m(|p| p.aux_cpu_s),
        total_wall_s: m(|p| p.total_wall_s),
        total_cpu_s: m(|p| p.total_cpu_s),
    }
}

fn profile_json(p: &RenderProfile) -> serde_json::Value {
    serde_json::json!({
        "setup_wall_s": p.setup_wall_s, "setup_cpu_s": p.setup_cpu_s,
        "samples_wall_s": p.samples_wall_s, "samples_cpu_s": p.samples_cpu_s,
        "aux_wall_s": p.aux_wall_s, "aux_cpu_s": p.aux_cpu_s,
        "total_wall_s": p.total_wall_s, "total_cpu_s": p.total_cpu_s,
    })
}

fn load_average() -> String {
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    load.split_whitespace()
        .take(3)
        .collect::<Vec<_>>()
        .join(" ")
}

/// Seconds to run `f` (its error mapped to a runtime error).
fn timed(f: impl FnOnce() -> Result<(), camsim::io::IoError>) -> Result<f64, CliError> {
    let t = Instant::now();
    f().map_err(|e| CliError::Runtime(e.to_string()))?;
    Ok(t.elapsed().as_secs_f64())
}

/// Run `camsim bench`.
pub fn run(args: &BenchArgs) -> Result<i32, CliError> {
    let mut options = RenderOptions {
        simd: args.simd.into(),
        ..args.sampling.options()?
    };
    if !(1..=100).contains(&args.repeat) {
        return Err(CliError::BadInput(format!(
            "--repeat must be an integer in [1, 100], got {}",
            args.repeat
        )));
    }
    let t = Instant::now();
    let (file, scene) = load_valid_scene(Some(&args.scene))?;
    args.sampling.check_budget(&scene)?;
    let parse_s = t.elapsed().as_secs_f64();
    let spp = options.spp.unwrap_or(scene.render.spp);
    options.spp = Some((spp / 16).max(1));
    let _ = render_profiled(&scene, &options); // warm-up: page cache, allocator
    options.spp = Some(spp);
    let mut profiles = Vec::new();
    let mut image = None;
    for _ in 0..args.repeat {
        let (img, p) = render_profiled(&scene, &options);
        profiles.push(p);
        image = Some(img);
    }
    let image = image.expect("repeat ≥ 1");
    let dir = std::env::temp_dir().join(format!("camsim-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir)
        .map_err(|e| CliError::Runtime(format!("{}: {e}", dir.display())))?;
    let exr = dir.join("bench.exr");
    let (png, sidecar) = (exr.with_extension("png"), sidecar_path(&exr));
    let writes = (|| -> Result<[f64; 4], CliError> {
        Ok([
            timed(|| write_exr(&exr, &image))?,
            timed(|| write_png_preview(&png, &image))?,
            timed(|| write_sidecar(&sidecar, &Sidecar::new(&file, &image)))?,
            // As `camsim render` writes them: the two images encoded at once.
            timed(|| {
                let to = RenderOutputs {
                    exr: &exr,
                    png: &png,
                    sidecar: &sidecar,
                };
                write_render_outputs(to, &image, &Sidecar::new(&file, &image))
            })?,
        ])
    })();
    let _ = std::fs::remove_dir_all(&dir);
    let writes_s = writes?;
    let threads = options.threads.unwrap_or_else(rayon::current_num_threads);
    let report = Report {
        scene: &args.scene,
        image: &image,
        threads,
        lanes: options.simd.lanes(),
        parse_s,
        profiles: &profiles,
        med: median_profile(&profiles),
        writes_s,
        load: load_average(),
    };
    if args.json {
        println!("{}", report.json());
    } else {
        report.print();
    }
    Ok(EXIT_OK)
}

/// What `camsim bench` prints.
struct Report<'a> {
    scene: &'a Path,
    image: &'a camsim::image::Image,
    threads: usize,
    lanes: usize,
    parse_s: f64,
    profiles: &'a [RenderProfile],
    med: RenderProfile,
    /// EXR, PNG, sidecar one by one; the three as `camsim render` writes them.
    writes_s: [f64; 4],
    load: String,
}

impl Report<'_> {
    /// Samples per second of the sample loop: (wall, CPU-based = samples / CPU s × threads).
    fn rates(&self) -> (f64, f64) {
        let n = self.image.samples() as f64;
        let m = &self.med;
        (
            n / m.samples_wall_s,
            n / m.samples_cpu_s * self.threads as f64,
        )
    }

    fn json(&self) -> serde_json::Value {
        let (wall, cpu) = self.rates();
        serde_json::json!({
            "scene": self.scene.display().to_string(),
            "width_px": self.image.width, "height_px": self.image.height,
            "spp": self.image.meta.spp, "sampler": self.image.meta.sampler.name(),
            "threads": self.threads, "lanes": self.lanes, "samples": self.image.samples(),
            "parse_s": self.parse_s,
            "repeats": self.profiles.iter().map(profile_json).collect::<Vec<_>>(),
            "median": profile_json(&self.med),
            "samples_per_s": wall, "samples_per_cpu_s_x_threads": cpu,
            "exr_write_s": self.writes_s[0], "png_write_s": self.writes_s[1],
            "sidecar_write_s": self.writes_s[2], "outputs_write_s": self.writes_s[3],
            "load": self.load,
        })
    }

    fn print(&self) {
        let (wall, cpu) = self.rates();
        let m = &self.med;
        let img = self.image;
        println!(
            "{}: {} x {} px, {} spp, sampler {}, threads {}, {} lanes; median of {}; load {}",
            self.scene.display(),
            img.width,
            img.height,
            img.meta.spp,
            img.meta.sampler.name(),
            self.threads,
            self.lanes,
            self.profiles.len(),
            self.load
        );
        println!("  scene parse + validate {:>9.4} s", self.parse_s);
        let phase =
            |name: &str, w: f64, c: f64| println!("  {name:<22} {w:>9.4} s wall {c:>9.4} s CPU");
        phase("set-up (camera, BVH)", m.setup_wall_s, m.setup_cpu_s);
        phase("sample loop", m.samples_wall_s, m.samples_cpu_s);
        phase("aux chief rays", m.aux_wall_s, m.aux_cpu_s);
        phase("render call in all", m.total_wall_s, m.total_cpu_s);
        let [exr, png, side, all] = self.writes_s;
        println!(
            "  EXR write {exr:.4} s, PNG write {png:.4} s, sidecar {side:.4} s; the three as `render` writes them {all:.4} s (wall)"
        );
        println!(
            "  sample loop: {:.2} M samples/s wall, {:.2} M samples/s CPU-based (samples / CPU s × {} threads)",
            wall / 1e6,
            cpu / 1e6,
            self.threads
        );
    }
}
