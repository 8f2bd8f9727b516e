//! Figures for a person (PNG + SVG, [`crate::figure`]): each built-in aperture's sample density
//! relative to the uniform density with the shape's outline, and a scatter of its samples;
//! Poisson-disk point sets and their radially averaged power spectra against the white-noise
//! level (CSV too); each shutter case's empirical CDF against its target CDF.

use super::aperture::built_in_shapes;
use super::shutter_cases::{ShutterCase, validation_cases};
use crate::figure::{
    Axis, ColourScale, HeatFigure, HeatPanel, Legend, LineChart, Marker, Raster, Reference, Series,
    write_figure,
};
use crate::poisson::{Domain, SEED_POISSON_16, bridson, radial_power_spectrum};
use camsim::io::{IoError, write_atomic};
use camsim::sampling::aperture::{Aperture, ApertureShape};
use camsim::sampling::rng::{keyed_rng, u64_to_unit_f64};
use glam::DVec2;
use rand::Rng;
use std::io::Write;
use std::path::Path;

/// Density cells per side: ~140 expected samples a cell inside a shape (±9 % noise).
const HEAT_CELLS: usize = 64;
const HEAT_SAMPLES: u64 = 400_000;
const SCATTER_SAMPLES: u64 = 2_000;
/// Points of an empirical shutter CDF drawn (of `shutter::SAMPLES`).
const CDF_POINTS: usize = 200;
const LINE_SIZE: (u32, u32) = (640, 420);
const SQUARE_SIZE: (u32, u32) = (520, 520);

fn uniform_pair(seed: u64, i: u64) -> DVec2 {
    let mut rng = keyed_rng(seed, &[0x504C, i]);
    DVec2::new(
        u64_to_unit_f64(rng.next_u64()),
        u64_to_unit_f64(rng.next_u64()),
    )
}

/// The boundary of a shape star-shaped about the origin (every built-in aperture): per angle,
/// the radius where `contains` flips, by bisection.
fn outline(shape: &impl ApertureShape, extent: f64) -> Vec<(f64, f64)> {
    (0..=360)
        .map(|k| {
            let dir = DVec2::from_angle(f64::from(k).to_radians());
            let (mut inside, mut outside) = (0.0, extent * 2.0);
            for _ in 0..40 {
                let mid = 0.5 * (inside + outside);
                if shape.contains(dir * mid) {
                    inside = mid;
                } else {
                    outside = mid;
                }
            }
            let p = dir * inside;
            (p.x, p.y)
        })
        .collect()
}

/// Sample density per cell over `[-extent, extent]²` relative to the uniform density on the
/// shape (`count · area / (N · cell area)`): 1 inside for an exact sampler, 0 outside.
fn relative_density(aperture: &Aperture, seed: u64, extent: f64) -> Vec<f64> {
    let n = HEAT_CELLS;
    let mut counts = vec![0u32; n * n];
    let cell = 2.0 * extent / n as f64;
    for i in 0..HEAT_SAMPLES {
        let p = aperture.map_uniform(uniform_pair(seed, i));
        let (x, y) = (
            ((p.x + extent) / cell).floor(),
            ((extent - p.y) / cell).floor(),
        );
        if x >= 0.0 && y >= 0.0 && (x as usize) < n && (y as usize) < n {
            counts[y as usize * n + x as usize] += 1;
        }
    }
    let per_uniform = aperture.area() / (HEAT_SAMPLES as f64 * cell * cell);
    counts.iter().map(|&c| f64::from(c) * per_uniform).collect()
}

fn scatter(title: &str, name: &str, points: Vec<(f64, f64)>, extent: f64, unit: &str) -> LineChart {
    LineChart {
        title: title.to_owned(),
        x: Axis::linear(&format!("x ({unit})")).over(-extent, extent),
        y: Axis::linear(&format!("y ({unit})")).over(-extent, extent),
        series: vec![Series::new(name, points, Marker::Points)],
        references: Vec::new(),
        size: SQUARE_SIZE,
        legend: Legend::UpperRight,
    }
}

/// Relative-density heat map (with the outline) and scatter plot of each built-in aperture
/// under its default exact map.
fn apertures(dir: &Path, seed: u64) -> Result<(), IoError> {
    for (name, aperture) in built_in_shapes() {
        let b = aperture.bounds();
        let extent = b.min.abs().max(b.max.abs()).max_element() * 1.05;
        let span = |label: &str| (-extent, extent, format!("{label} (aperture radii)"));
        let heat = HeatFigure {
            title: format!("Aperture {name}: sample density"),
            panels: vec![HeatPanel {
                caption: format!("{HEAT_SAMPLES} samples, {HEAT_CELLS}² cells; line = outline"),
                grid: (HEAT_CELLS, HEAT_CELLS),
                raster: Raster::Scalar {
                    values: relative_density(&aperture, seed, extent),
                    scale: ColourScale::Sequential { lo: 0.0, hi: 1.5 },
                    bar_label: "density / uniform density (1)".into(),
                },
                x: span("x"),
                y: span("y"),
                y_down: false,
                outline: vec![outline(&aperture, extent)],
            }],
            plot_px: 360,
        };
        write_figure(&dir.join(format!("aperture-{name}-heat")), &heat)?;
        let points = (0..SCATTER_SAMPLES)
            .map(|i| aperture.map_uniform(uniform_pair(seed ^ 1, i)))
            .map(|p| (p.x, p.y))
            .collect();
        let title = format!("Aperture {name}: {SCATTER_SAMPLES} samples");
        let chart = scatter(&title, "samples", points, extent, "aperture radii");
        write_figure(&dir.join(format!("aperture-{name}-scatter")), &chart)?;
    }
    Ok(())
}

fn spectrum_csv(path: &Path, spectrum: &[crate::poisson::SpectrumBin]) -> Result<(), IoError> {
    write_atomic(path, |w| {
        let io = |e| IoError::Io {
            path: path.display().to_string(),
            source: e,
        };
        writeln!(w, "frequency,power").map_err(io)?;
        spectrum
            .iter()
            .try_for_each(|b| writeln!(w, "{},{}", b.frequency, b.power).map_err(io))
    })
}

/// Point sets (the seed constant; one Bridson set per domain) and the radially averaged
/// spectrum of eight Bridson realisations per domain (CSV `frequency,power` and a figure).
fn poisson(dir: &Path, seed: u64) -> Result<(), IoError> {
    let seed_points = SEED_POISSON_16.iter().map(|p| (p[0], p[1])).collect();
    let chart = scatter(
        "Poisson seed set (16 points)",
        "points",
        seed_points,
        1.3,
        "unit",
    );
    write_figure(&dir.join("poisson-seed-set"), &chart)?;
    for domain in [Domain::Square, Domain::Disk] {
        let d = domain.name();
        let sets: Vec<Vec<DVec2>> = (0..8)
            .filter_map(|k| bridson(domain, 0.05, seed.wrapping_add(k)).ok())
            .map(|s| s.points)
            .collect();
        let points = sets[0].iter().map(|p| (p.x, p.y)).collect();
        let title = format!("Bridson Poisson-disk set on the {d} (r = 0.05)");
        write_figure(
            &dir.join(format!("poisson-{d}-points")),
            &scatter(&title, "points", points, 1.05, "unit"),
        )?;
        let spectrum = radial_power_spectrum(&sets, domain, 48);
        spectrum_csv(&dir.join(format!("poisson-{d}-spectrum.csv")), &spectrum)?;
        let power = spectrum.iter().map(|b| (b.frequency, b.power)).collect();
        let chart = LineChart {
            title: format!("Radially averaged power spectrum, {d}, {} sets", sets.len()),
            x: Axis::linear("radial frequency |f| (cycles per unit length)"),
            y: Axis::linear("power P(|f|) (white noise = 1)"),
            series: vec![Series::new("Bridson, r = 0.05", power, Marker::LinePoints)],
            references: vec![Reference {
                name: "white-noise level (blue noise tends to it)".into(),
                y: 1.0,
            }],
            size: LINE_SIZE,
            legend: Legend::LowerRight,
        };
        write_figure(&dir.join(format!("poisson-{d}-spectrum")), &chart)?;
    }
    Ok(())
}

/// File-name form of a case name (`trapezoid(0.1,0.5)` → `trapezoid_0.1_0.5_`).
fn file_stem(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// One case's empirical CDF (every `SAMPLES / CDF_POINTS`-th order statistic) against its target.
fn shutter_cdf(case: &ShutterCase, seed: u64) -> LineChart {
    let mut t = case.samples(seed, super::shutter::SAMPLES);
    t.sort_by(f64::total_cmp);
    let n = t.len() as f64;
    let step = (t.len() / CDF_POINTS).max(1);
    let empirical: Vec<(f64, f64)> = t
        .iter()
        .enumerate()
        .step_by(step)
        .map(|(i, &x)| (x, (i + 1) as f64 / n))
        .collect();
    let target = empirical
        .iter()
        .map(|&(x, _)| (x, case.target.cdf(x)))
        .collect();
    let kind = if case.expect_reject {
        "power twin"
    } else {
        "sampler"
    };
    LineChart {
        title: format!("Shutter {} ({kind}): CDF", case.name),
        x: Axis::linear("time t (s)"),
        y: Axis::linear("cumulative probability F(t) (1)").over(0.0, 1.0),
        series: vec![
            Series::new(
                &format!("empirical, {} samples", t.len()),
                empirical,
                Marker::Line,
            ),
            Series::new(
                &format!("target: {}", case.target.name()),
                target,
                Marker::Dashed,
            ),
        ],
        references: Vec::new(),
        size: LINE_SIZE,
        legend: Legend::LowerRight,
    }
}

fn shutters(dir: &Path, seed: u64) -> Result<(), IoError> {
    for case in validation_cases() {
        let stem = dir.join(format!("shutter-{}-cdf", file_stem(&case.name)));
        write_figure(&stem, &shutter_cdf(&case, seed))?;
    }
    Ok(())
}

/// Write every plot into `dir`.
pub fn write_plots(dir: &Path, seed: u64) -> Result<(), IoError> {
    write_plots_for(dir, seed, &[])
}

/// [`write_plots`] for the groups that ran (`groups` as in `ValidateOptions::groups`, empty = all):
/// the aperture plots only with `aperture`, the Poisson plots only with `poisson`, the shutter
/// CDFs only with `shutter`.
pub fn write_plots_for(dir: &Path, seed: u64, groups: &[String]) -> Result<(), IoError> {
    let wanted = |g: &str| groups.is_empty() || groups.iter().any(|w| w == g);
    if !(wanted("aperture") || wanted("poisson") || wanted("shutter")) {
        return Ok(());
    }
    camsim::io::create_dir_all(dir)?;
    if wanted("aperture") {
        apertures(dir, seed)?;
    }
    if wanted("poisson") {
        poisson(dir, seed)?;
    }
    if wanted("shutter") {
        shutters(dir, seed)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_circle_outline_has_radius_one_and_its_density_is_one_inside() {
        let circle = Aperture::circle();
        let ring = outline(&circle, 1.05);
        assert!(ring.iter().all(|p| (p.0.hypot(p.1) - 1.0).abs() < 1e-9));
        let d = relative_density(&circle, 7, 1.05);
        let centre = d[(HEAT_CELLS / 2) * HEAT_CELLS + HEAT_CELLS / 2];
        assert!((centre - 1.0).abs() < 0.4, "{centre}");
        assert_eq!(d[0], 0.0, "a corner cell is outside the disk");
        let total: f64 = d.iter().sum::<f64>() * (2.1 / HEAT_CELLS as f64).powi(2);
        assert!((total - std::f64::consts::PI).abs() < 1e-9, "{total}");
    }
}
