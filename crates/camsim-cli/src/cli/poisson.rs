//! `camsim poisson`: generate a Poisson-disk set (Bridson 2007) or report the seed's 16-point
//! constant / the optimised disk kernel, with their metrics.

use super::shutter_cli::write_stdout;
use super::{CliError, EXIT_OK};
use camsim_lab::poisson::{
    DISK_KERNEL_16, Domain, PoissonMetrics, PoissonSet, SEED_POISSON_16, bridson,
    bridson_with_count,
};
use clap::{ArgGroup, Args, ValueEnum};
use glam::DVec2;
use serde::Serialize;

/// `--domain` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DomainArg {
    /// The square [−1, 1]² (the seed set's domain).
    Square,
    /// The unit disk.
    Disk,
}

impl From<DomainArg> for Domain {
    fn from(d: DomainArg) -> Self {
        match d {
            DomainArg::Square => Domain::Square,
            DomainArg::Disk => Domain::Disk,
        }
    }
}

#[derive(Debug, Clone, Args)]
#[command(group(ArgGroup::new("what").required(true).args(["n", "radius", "seed_set", "kernel"])))]
pub struct PoissonArgs {
    /// Exactly this many points, in [1, 1000000] (the radius is found by bisection).
    #[arg(long)]
    pub n: Option<usize>,
    /// Bridson radius r: minimum spacing, in [0.001, 4] (domain units).
    #[arg(long)]
    pub radius: Option<f64>,
    /// Report the seed reference's 16-point constant and its metrics.
    #[arg(long)]
    pub seed_set: bool,
    /// Report camsim's optimised 16-point unit-disk kernel and its metrics.
    #[arg(long)]
    pub kernel: bool,
    /// Domain. Default square.
    #[arg(long, value_enum, default_value_t = DomainArg::Square)]
    pub domain: DomainArg,
    /// Seed (any u64). Default 0.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print one JSON object (`points` as [[x, y], …] plus `metrics`).
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Clone, Serialize)]
struct PoissonReport {
    source: &'static str,
    domain: Domain,
    radius: Option<f64>,
    seed: Option<u64>,
    filled: Option<usize>,
    points: Vec<[f64; 2]>,
    metrics: PoissonMetrics,
}

fn to_points(table: &[[f64; 2]]) -> Vec<DVec2> {
    table.iter().map(|&[x, y]| DVec2::new(x, y)).collect()
}

pub fn run(args: &PoissonArgs) -> Result<i32, CliError> {
    let report = if args.seed_set {
        constant_report(
            "seed reference 16-point set",
            Domain::Square,
            &SEED_POISSON_16,
        )
    } else if args.kernel {
        constant_report("camsim DISK_KERNEL_16", Domain::Disk, &DISK_KERNEL_16)
    } else {
        generated_report(args)?
    };
    if args.json {
        let json = serde_json::to_string_pretty(&report).expect("report serialises");
        write_stdout(&(json + "\n"))?;
    } else {
        print_text(&report)?;
    }
    Ok(EXIT_OK)
}

fn constant_report(source: &'static str, domain: Domain, table: &[[f64; 2]]) -> PoissonReport {
    let pts = to_points(table);
    PoissonReport {
        source,
        domain,
        radius: None,
        seed: None,
        filled: None,
        metrics: PoissonMetrics::measure(&pts, domain),
        points: table.to_vec(),
    }
}

fn generated_report(args: &PoissonArgs) -> Result<PoissonReport, CliError> {
    let domain: Domain = args.domain.into();
    let set: PoissonSet = match (args.n, args.radius) {
        (Some(n), _) => bridson_with_count(domain, n, args.seed)
            .map_err(|e| CliError::BadInput(format!("--n: {e}")))?,
        (None, Some(r)) => bridson(domain, r, args.seed)
            .map_err(|e| CliError::BadInput(format!("--radius: {e}")))?,
        (None, None) => unreachable!("clap requires one of --n, --radius, --seed-set, --kernel"),
    };
    Ok(PoissonReport {
        source: "bridson",
        domain,
        radius: Some(set.radius),
        seed: Some(args.seed),
        filled: Some(set.filled),
        metrics: PoissonMetrics::measure(&set.points, domain),
        points: set.points.iter().map(|p| [p.x, p.y]).collect(),
    })
}

fn print_text(r: &PoissonReport) -> Result<(), CliError> {
    use std::fmt::Write as _;
    let mut out = String::new();
    let m = &r.metrics;
    let _ = writeln!(out, "# source           {}", r.source);
    let _ = writeln!(
        out,
        "# domain           {} (area {:.6})",
        r.domain.name(),
        r.domain.area()
    );
    if let (Some(radius), Some(seed)) = (r.radius, r.seed) {
        let _ = writeln!(
            out,
            "# radius r         {radius:.9} (seed {seed}, {} gap-fill points)",
            r.filled.unwrap_or(0)
        );
    }
    let _ = writeln!(out, "# points           {}", m.n);
    let _ = writeln!(out, "# min distance     {:.9}", m.min_distance);
    let _ = writeln!(
        out,
        "# hex spacing      {:.9}  (√(2A/(√3·N)))",
        m.hexagonal_spacing
    );
    let _ = writeln!(out, "# relative radius  ρ = {:.6}", m.relative_radius);
    let _ = writeln!(
        out,
        "# coverage radius  {:.6} … {:.6}  (largest empty circle centred in the domain)",
        m.coverage_radius, m.coverage_radius_upper
    );
    let _ = writeln!(
        out,
        "# outside disk     {} (max |p| = {:.6}); outside [−1,1]²: {}",
        m.outside_unit_disk, m.max_radius, m.outside_square
    );
    let _ = writeln!(out, "x,y");
    for [x, y] in &r.points {
        let _ = writeln!(out, "{x},{y}");
    }
    write_stdout(&out)
}
