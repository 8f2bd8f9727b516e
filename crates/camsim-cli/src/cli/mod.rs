//! The `camsim` command line (clap). Every subcommand validates its flags, names the offending flag
//! and its allowed range on bad input, and exits 2; checks exit 0 on pass and 1 on fail.

mod bench;
pub mod check_image;
pub mod check_image_sequential;
mod check_samples;
mod coc;
pub mod compare;
pub mod dataset;
mod export;
#[cfg(test)]
mod fuzz_args;
mod grain;
mod hash;
mod html;
mod lens;
pub mod oracle;
mod poisson;
mod post;
mod progress;
mod project;
pub mod render;
mod render_bar;
mod sample;
pub mod scene;
mod shader_util;
mod shutter_cli;
mod suite_pages;
mod validate;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

/// Exit code for a passed check or a completed job.
pub const EXIT_OK: i32 = 0;
/// Exit code for a failed check.
pub const EXIT_FAIL: i32 = 1;
/// Exit code for bad input (flags, files, values out of range).
pub const EXIT_BAD_INPUT: i32 = 2;

/// An error that ends a command: printed to stderr, mapped to an exit code.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad input: names the flag or field, and the allowed range.
    #[error("{0}")]
    BadInput(String),
    /// I/O or another runtime failure.
    #[error("{0}")]
    Runtime(String),
}

/// A request's bad field, spelled as its flag (`--rotation-deg must be ...`).
impl From<camsim::ops::ParamError> for CliError {
    fn from(e: camsim::ops::ParamError) -> Self {
        CliError::BadInput(e.flag_message())
    }
}

impl CliError {
    /// Process exit code for this error.
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::BadInput(_) => EXIT_BAD_INPUT,
            CliError::Runtime(_) => EXIT_FAIL,
        }
    }
}

/// camsim: a physically-based camera simulation and ground-truth oracle.
#[derive(Debug, Parser)]
#[command(name = "camsim", version, about)]
pub struct Cli {
    /// Let outputs replace existing files camsim did not write (another renderer's EXR, a PNG,
    /// a text file of another kind). Without it such a write is refused and nothing is touched.
    /// Outputs never replace the command's own inputs, with or without it.
    #[arg(long, global = true)]
    force: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Circle of confusion, hyperfocal distance and depth-of-field limits of a thin lens.
    Coc(coc::CocArgs),
    /// Render a scene (or the built-in demo) to EXR, PNG preview and JSON sidecar.
    Render(render::RenderArgs),
    /// Time a render phase by phase (sample loop, set-up, aux rays, writes) over a few repeats.
    Bench(bench::BenchArgs),
    /// Print an example scene file or validate one.
    Scene(scene::SceneArgs),
    /// Poisson-disk sets: generate (Bridson), or report the seed's 16-point set / the disk kernel.
    Poisson(poisson::PoissonArgs),
    /// Draw seeded samples (CSV to stdout).
    Sample(sample::SampleArgs),
    /// Test samples another program made (exit 0 pass, 1 fail, 2 bad input).
    CheckSamples(check_samples::CheckSamplesArgs),
    /// Run the built-in statistical validation suite (every sampler, shutter curve, Poisson set,
    /// the CoC ray-trace check and the power twins).
    Validate(validate::ValidateArgs),
    /// Export a scene to Mitsuba 3, pbrt-v4 or Blender/Cycles.
    Export(export::ExportArgs),
    /// Exact expected image (and one-sample variance) of a layered scene.
    Oracle(oracle::OracleArgs),
    /// Chief-ray film position of world points, with the camera's distortion (or `outside`).
    Project(project::ProjectArgs),
    /// Judge a render of a layered scene against the exact oracle (exit 0 pass, 1 fail).
    CheckImage(check_image::CheckImageArgs),
    /// Judge two renders against each other using their variances (exit 0 pass, 1 fail).
    Compare(compare::CompareArgs),
    /// Reference datasets from a JSON spec: build (resumable, sharded), verify, merge, plan.
    Dataset(dataset::DatasetArgs),
    /// GPU hash functions: evaluate, quality table, byte stream for `dieharder`.
    Hash(hash::HashArgs),
    /// Add film grain to an EXR: the seed's hash grain or the Boolean model (Newson et al. 2017).
    Grain(grain::GrainArgs),
    /// Real lens systems (pbrt-v4 lens files): `lens info LENS.dat`.
    Lens(lens::LensArgs),
    /// Real-time camera effects: gather DoF and velocity-buffer motion blur on EXR buffers,
    /// accumulation DoF and the TAA hybrid on layered scenes.
    Post(post::PostArgs),
}

/// Entry point for the binary; returns the process exit code.
pub fn main() -> i32 {
    let cli = match parse_from(std::env::args_os()) {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() {
                EXIT_BAD_INPUT
            } else {
                EXIT_OK
            };
            let _ = e.print();
            return code;
        }
    };
    match dispatch(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("camsim: error: {e}");
            e.exit_code()
        }
    }
}

/// The clap definition, with a negative number accepted as any option's value: `--open-s -0.01`
/// is a value, not the short flags `-0`. Without it clap refuses `--depth-m -1` as "unexpected
/// argument '-1'", naming no flag (found by the argument fuzzer).
pub(crate) fn command() -> clap::Command {
    fn negative_values(cmd: clap::Command) -> clap::Command {
        cmd.mut_args(|a| {
            let takes_values = a.get_action().takes_values();
            a.allow_negative_numbers(takes_values)
        })
        .mut_subcommands(negative_values)
    }
    negative_values(Cli::command())
}

/// Parse a command line (program name first) as `main` does.
pub(crate) fn parse_from<I, T>(args: I) -> Result<Cli, clap::Error>
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    command()
        .try_get_matches_from(args)
        .and_then(|m| Cli::from_arg_matches(&m))
        .map_err(|e| e.format(&mut command()))
}

/// Run a parsed command line (what `main` does after clap): the replace policy, then the command.
fn dispatch(cli: Cli) -> Result<i32, CliError> {
    camsim::io::set_replace_policy(if cli.force {
        camsim::io::ReplacePolicy::Always
    } else {
        camsim::io::ReplacePolicy::OnlyCamsimFiles
    });
    camsim::render::simd_env_cap().map_err(|e| CliError::BadInput(e.to_string()))?;
    match cli.command {
        Command::Coc(args) => coc::run(&args),
        Command::Render(args) => render::run(&args),
        Command::Bench(args) => bench::run(&args),
        Command::Scene(args) => scene::run(&args),
        Command::Poisson(args) => poisson::run(&args),
        Command::Sample(args) => sample::run(&args),
        Command::CheckSamples(args) => check_samples::run(&args),
        Command::Validate(args) => validate::run(&args),
        Command::Export(args) => export::run(&args),
        Command::Oracle(args) => oracle::run(&args),
        Command::Project(args) => project::run(&args),
        Command::CheckImage(args) => check_image::run(&args),
        Command::Compare(args) => compare::run(&args),
        Command::Dataset(args) => dataset::run(&args),
        Command::Hash(args) => hash::run(&args),
        Command::Grain(args) => grain::run(&args),
        Command::Post(args) => post::run(&args),
        Command::Lens(args) => lens::run(&args),
    }
}

/// Check that a flag's value is finite and within `[min, max]`; `flag` names it in the error.
pub(crate) fn check_range(flag: &str, value: f64, min: f64, max: f64) -> Result<f64, CliError> {
    if value.is_finite() && value >= min && value <= max {
        Ok(value)
    } else {
        Err(CliError::BadInput(format!(
            "{flag} must be a finite number in [{min}, {max}], got {value}"
        )))
    }
}

/// Check that a flag's value is finite and strictly positive.
pub(crate) fn check_positive(flag: &str, value: f64) -> Result<f64, CliError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(CliError::BadInput(format!(
            "{flag} must be a finite number > 0, got {value}"
        )))
    }
}

/// Refuse (exit 2, naming the flag) when an output resolves to one of the command's inputs:
/// the atomic rename would replace the input with the output. `outputs` pairs each path with
/// the flag (and file) it comes from. Outputs over other existing files are replaced only when
/// camsim wrote them (or with `--force`), which the atomic writer checks.
pub(crate) fn refuse_overwriting_inputs(
    outputs: &[(&str, &std::path::Path)],
    inputs: &[&std::path::Path],
) -> Result<(), CliError> {
    for (flag, out) in outputs {
        if let Some(input) = camsim::io::overwritten_input(out, inputs) {
            return Err(CliError::BadInput(format!(
                "{flag}: {} would overwrite the input {} (camsim never writes over its inputs); choose another path",
                out.display(),
                input.display()
            )));
        }
    }
    Ok(())
}
