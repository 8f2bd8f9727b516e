//! Plots for a person: aperture sample heat maps and scatter plots, Poisson-disk point sets and
//! radially averaged power spectra. PNG (8-bit grey) plus CSV for the spectra.

use super::aperture::built_in_shapes;
use camsim::io::{IoError, PngColor, write_atomic, write_png8};
use camsim::sampling::aperture::ApertureShape;
use camsim::sampling::poisson::{Domain, SEED_POISSON_16, bridson, radial_power_spectrum};
use camsim::sampling::rng::{keyed_rng, u64_to_unit_f64};
use glam::DVec2;
use rand::Rng;
use std::io::Write;
use std::path::Path;

const HEAT_PX: usize = 128;
const SCATTER_PX: usize = 256;
const HEAT_SAMPLES: u64 = 200_000;
const SCATTER_SAMPLES: u64 = 4_000;

/// A grey image; 0 = black.
struct Grey {
    width: usize,
    height: usize,
    pixels: Vec<u8>,
}

impl Grey {
    fn new(width: usize, height: usize) -> Self {
        Self {
            width,
            height,
            pixels: vec![0; width * height],
        }
    }

    /// Plot `p` from the square `[-extent, extent]²` (y up) as a white pixel.
    fn dot(&mut self, p: DVec2, extent: f64) {
        if let Some(i) = self.index(p, extent) {
            self.pixels[i] = 255;
        }
    }

    fn index(&self, p: DVec2, extent: f64) -> Option<usize> {
        let x = ((p.x / extent + 1.0) * 0.5 * self.width as f64).floor();
        let y = ((1.0 - p.y / extent) * 0.5 * self.height as f64).floor();
        let inside =
            x >= 0.0 && y >= 0.0 && (x as usize) < self.width && (y as usize) < self.height;
        inside.then(|| y as usize * self.width + x as usize)
    }

    fn save(&self, path: &Path) -> Result<(), IoError> {
        let (w, h) = (self.width as u32, self.height as u32);
        write_png8(path, w, h, PngColor::Grey, &self.pixels)
    }
}

fn uniform_pair(seed: u64, i: u64) -> DVec2 {
    let mut rng = keyed_rng(seed, &[0x504C, i]);
    DVec2::new(
        u64_to_unit_f64(rng.next_u64()),
        u64_to_unit_f64(rng.next_u64()),
    )
}

/// Heat map (density, brighter = more; flat inside a uniform sampler's shape) and scatter plot of
/// each built-in aperture under its default exact map.
fn apertures(dir: &Path, seed: u64) -> Result<(), IoError> {
    for (name, aperture) in built_in_shapes() {
        let b = aperture.bounds();
        let extent = b.min.abs().max(b.max.abs()).max_element() * 1.05;
        let mut counts = vec![0u32; HEAT_PX * HEAT_PX];
        let heat = Grey::new(HEAT_PX, HEAT_PX);
        for i in 0..HEAT_SAMPLES {
            if let Some(k) = heat.index(aperture.map_uniform(uniform_pair(seed, i)), extent) {
                counts[k] += 1;
            }
        }
        let max = f64::from(*counts.iter().max().unwrap_or(&1).max(&1));
        let pixels = counts
            .iter()
            .map(|&c| (255.0 * f64::from(c) / max).round() as u8)
            .collect();
        Grey { pixels, ..heat }.save(&dir.join(format!("aperture-{name}-heat.png")))?;
        let mut scatter = Grey::new(SCATTER_PX, SCATTER_PX);
        for i in 0..SCATTER_SAMPLES {
            scatter.dot(aperture.map_uniform(uniform_pair(seed ^ 1, i)), extent);
        }
        scatter.save(&dir.join(format!("aperture-{name}-scatter.png")))?;
    }
    Ok(())
}

/// Point sets (seed constant, one Bridson set per domain) and the radially averaged spectrum of
/// eight Bridson realisations per domain (CSV `frequency,power`, and a bar plot).
fn poisson(dir: &Path, seed: u64) -> Result<(), IoError> {
    let mut seed_set = Grey::new(SCATTER_PX, SCATTER_PX);
    SEED_POISSON_16
        .iter()
        .for_each(|p| seed_set.dot(DVec2::new(p[0], p[1]), 1.3));
    seed_set.save(&dir.join("poisson-seed-set.png"))?;
    for domain in [Domain::Square, Domain::Disk] {
        let sets: Vec<Vec<DVec2>> = (0..8)
            .filter_map(|k| bridson(domain, 0.05, seed.wrapping_add(k)).ok())
            .map(|s| s.points)
            .collect();
        let mut scatter = Grey::new(SCATTER_PX, SCATTER_PX);
        sets[0].iter().for_each(|p| scatter.dot(*p, 1.05));
        scatter.save(&dir.join(format!("poisson-{}-points.png", domain.name())))?;
        let spectrum = radial_power_spectrum(&sets, domain, 48);
        write_atomic(
            &dir.join(format!("poisson-{}-spectrum.csv", domain.name())),
            |w| {
                let io = |e| IoError::Io {
                    path: "spectrum.csv".into(),
                    source: e,
                };
                writeln!(w, "frequency,power").map_err(io)?;
                spectrum
                    .iter()
                    .try_for_each(|b| writeln!(w, "{},{}", b.frequency, b.power).map_err(io))
            },
        )?;
        let mut plot = Grey::new(spectrum.len() * 4, 128);
        for (i, bin) in spectrum.iter().enumerate() {
            let h = ((bin.power / 2.0).clamp(0.0, 1.0) * 127.0) as usize;
            for y in (127 - h)..128 {
                for x in 4 * i..4 * i + 3 {
                    plot.pixels[y * plot.width + x] = 200;
                }
            }
            plot.pixels[64 * plot.width + 4 * i] = 255; // the white-noise level, power 1
        }
        plot.save(&dir.join(format!("poisson-{}-spectrum.png", domain.name())))?;
    }
    Ok(())
}

/// Write every plot into `dir`.
pub fn write_plots(dir: &Path, seed: u64) -> Result<(), IoError> {
    write_plots_for(dir, seed, &[])
}

/// [`write_plots`] for the groups that ran (`groups` as in `ValidateOptions::groups`, empty = all):
/// the aperture plots only with `aperture`, the Poisson plots only with `poisson`.
pub fn write_plots_for(dir: &Path, seed: u64, groups: &[String]) -> Result<(), IoError> {
    let wanted = |g: &str| groups.is_empty() || groups.iter().any(|w| w == g);
    if !(wanted("aperture") || wanted("poisson")) {
        return Ok(());
    }
    camsim::io::create_dir_all(dir)?;
    if wanted("aperture") {
        apertures(dir, seed)?;
    }
    if wanted("poisson") {
        poisson(dir, seed)?;
    }
    Ok(())
}
