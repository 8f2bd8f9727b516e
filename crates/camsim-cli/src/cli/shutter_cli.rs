//! `camsim sample shutter` and `camsim check-samples shutter`: draw shutter times, and test
//! another program's shutter times against a curve (KS, statrs).
//!
//! The lead wires [`SampleShutterArgs`]/[`run_sample_shutter`] into `sample`, and
//! [`CheckShutterArgs`]/[`run_check_shutter`] into `check-samples`.

use super::{CliError, EXIT_FAIL, EXIT_OK, check_range};
use camsim::io::write_bytes_atomic;
use camsim::ops::{ShutterCurveName, ShutterParams, ShutterSamples};
use camsim::sampling::shutter::{Shutter, check_shutter_times};
use clap::{Args, ValueEnum};
use std::io::{BufRead, Write};

/// `--curve` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CurveArg {
    /// Constant density over [open, close].
    Box,
    /// Linear rise to `--peak`, linear fall.
    Triangle,
    /// Linear rise over `--rise`, plateau, linear fall over `--fall`.
    Trapezoid,
    /// Piecewise-linear through `--values` at evenly spaced knots (pdf ∝ curve).
    Tabulated,
}

/// The shutter a command samples or tests against.
#[derive(Debug, Clone, Args)]
pub struct ShutterSpecArgs {
    /// Shutter curve. Default box.
    #[arg(long, value_enum, default_value_t = CurveArg::Box)]
    pub curve: CurveArg,
    /// Opening time, seconds (finite).
    #[arg(long, allow_negative_numbers = true)]
    pub open_s: f64,
    /// Closing time, seconds (finite, > --open-s).
    #[arg(long, allow_negative_numbers = true)]
    pub close_s: f64,
    /// Triangle peak, fraction of the open interval in [0, 1]. Default 0.5.
    #[arg(long, default_value_t = 0.5)]
    pub peak: f64,
    /// Trapezoid opening ramp, fraction of the open interval in [0, 1]. Default 0.
    #[arg(long, default_value_t = 0.0)]
    pub rise: f64,
    /// Trapezoid closing ramp, fraction in [0, 1], rise + fall ≤ 1. Default 0.
    #[arg(long, default_value_t = 0.0)]
    pub fall: f64,
    /// Tabulated curve values, comma-separated, ≥ 2 values ≥ 0, not all 0 (any scale).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub values: Vec<f64>,
    /// Rolling shutter: readout time, seconds (≥ 0), first row's start to last row's start.
    #[arg(long, requires_all = ["rows", "row"])]
    pub readout_s: Option<f64>,
    /// Rolling shutter: number of rows (≥ 1); row 0 is the top row.
    #[arg(long, requires = "readout_s")]
    pub rows: Option<u32>,
    /// Rolling shutter: the row whose times are sampled or tested (0 ≤ row < rows).
    #[arg(long, requires = "readout_s")]
    pub row: Option<u32>,
}

impl ShutterSpecArgs {
    /// The flags as the library's request ([`ShutterParams`] checks them).
    fn params(&self) -> ShutterParams {
        ShutterParams {
            curve: match self.curve {
                CurveArg::Box => ShutterCurveName::Box,
                CurveArg::Triangle => ShutterCurveName::Triangle,
                CurveArg::Trapezoid => ShutterCurveName::Trapezoid,
                CurveArg::Tabulated => ShutterCurveName::Tabulated,
            },
            open_s: self.open_s,
            close_s: self.close_s,
            peak: self.peak,
            rise: self.rise,
            fall: self.fall,
            values: self.values.clone(),
            readout_s: self.readout_s,
            rows: self.rows,
            row: self.row,
        }
    }

    /// Validate the flags into a shutter (the row's shutter for a rolling shutter).
    pub fn shutter(&self) -> Result<Shutter, CliError> {
        Ok(self.params().shutter()?)
    }
}

/// `camsim sample shutter`: one time per line after a `t` header.
#[derive(Debug, Clone, Args)]
pub struct SampleShutterArgs {
    #[command(flatten)]
    pub spec: ShutterSpecArgs,
    /// Number of samples, in [1, 100000000].
    #[arg(long)]
    pub n: u64,
    /// Seed (any u64). Sample i is `Shutter::stream_sample_s(seed, i)`. Default 0.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Write to this file (atomically: temp file, then rename) instead of stdout.
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
}

pub fn run_sample_shutter(args: &SampleShutterArgs) -> Result<i32, CliError> {
    let times = ShutterSamples {
        shutter: args.spec.params(),
        n: args.n,
        seed: args.seed,
    }
    .times_s()?;
    let mut text = String::with_capacity(args.n as usize * 24);
    text.push_str("t\n");
    for t in times {
        text.push_str(&format!("{t}\n"));
    }
    match &args.out {
        Some(path) => write_bytes_atomic(path, text.as_bytes())
            .map_err(|e| CliError::Runtime(format!("writing {e}")))?,
        None => write_stdout(&text)?,
    }
    Ok(EXIT_OK)
}

/// Write `text` to stdout; a closed pipe (`| head`) is not an error.
pub(crate) fn write_stdout(text: &str) -> Result<(), CliError> {
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(CliError::Runtime(format!("writing stdout: {e}")))
        }
        _ => Ok(()),
    }
}

/// `camsim check-samples shutter`: KS test of times in FILE against the curve.
#[derive(Debug, Clone, Args)]
pub struct CheckShutterArgs {
    #[command(flatten)]
    pub spec: ShutterSpecArgs,
    /// Significance level, in (0, 0.5]. Default 1e-4.
    #[arg(long, default_value_t = 1e-4)]
    pub alpha: f64,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// Samples: one time (seconds) per line, optional header line `t`; first CSV column used.
    /// `-` reads stdin.
    pub file: String,
}

fn read_times(file: &str) -> Result<Vec<f64>, CliError> {
    let reader: Box<dyn BufRead> = if file == "-" {
        Box::new(std::io::BufReader::new(std::io::stdin()))
    } else {
        let f = std::fs::File::open(file)
            .map_err(|e| CliError::BadInput(format!("FILE {file}: {e}")))?;
        Box::new(std::io::BufReader::new(f))
    };
    let mut times = Vec::new();
    for (k, line) in reader.lines().enumerate() {
        let line = line.map_err(|e| CliError::BadInput(format!("FILE {file}: {e}")))?;
        let field = line.split(',').next().unwrap_or("").trim();
        if field.is_empty() || (k == 0 && field.parse::<f64>().is_err()) {
            continue; // blank line or header
        }
        let t: f64 = field.parse().map_err(|_| {
            CliError::BadInput(format!(
                "FILE {file} line {}: not a number: {field:?}",
                k + 1
            ))
        })?;
        if !t.is_finite() {
            return Err(CliError::BadInput(format!(
                "FILE {file} line {}: time must be finite, got {t}",
                k + 1
            )));
        }
        times.push(t);
    }
    if times.len() < 2 {
        return Err(CliError::BadInput(format!(
            "FILE {file}: need at least 2 samples, got {}",
            times.len()
        )));
    }
    Ok(times)
}

pub fn run_check_shutter(args: &CheckShutterArgs) -> Result<i32, CliError> {
    let shutter = args.spec.shutter()?;
    let alpha = check_range("--alpha", args.alpha, f64::MIN_POSITIVE, 0.5)?;
    let times = read_times(&args.file)?;
    let report = check_shutter_times(&times, &shutter, alpha)
        .map_err(|e| CliError::BadInput(e.to_string()))?;
    let outside = report.outside_support;
    use std::fmt::Write as _;
    let mut out = String::new();
    if args.json {
        let _ = writeln!(
            out,
            "{}",
            serde_json::to_string_pretty(&report).expect("report serialises")
        );
    } else {
        let _ = writeln!(
            out,
            "test        KS (one-sample, two-sided, asymptotic; statrs)"
        );
        let _ = writeln!(
            out,
            "curve       {} on [{}, {}] s",
            report.curve,
            shutter.open_s(),
            shutter.close_s()
        );
        let _ = writeln!(
            out,
            "samples     {} ({} outside the open interval)",
            report.n, outside
        );
        let _ = writeln!(out, "statistic   D = {:.6}", report.statistic);
        let _ = writeln!(out, "p-value     {:.6e}", report.p_value);
        let _ = writeln!(
            out,
            "verdict     {} (alpha = {})",
            if report.passed { "PASS" } else { "FAIL" },
            alpha
        );
    }
    write_stdout(&out)?;
    Ok(if report.passed { EXIT_OK } else { EXIT_FAIL })
}
