//! The stored footprint study (`validation/lenses/psf_footprint.json`, written by this crate's
//! `examples/lens_psf.rs`; `papers/real-lens-systems.md` §12): the exact footprint
//! ([`Footprint`]) of a small disk source through the double-Gauss lens, on and off the axis at
//! three defocus depths, per film cell with its stated bound.

use camsim::optics::lens_system::LensSystem;
use camsim::optics::lens_system::psf::{CellFlux, Footprint, SourceDisk};
use glam::{DVec2, DVec3};
use serde::{Deserialize, Serialize};

/// The prescription (in `data/lenses/`), at full aperture.
pub const LENS: &str = "dgauss.50mm.dat";
/// Focus distance from the front principal plane, mm.
const FOCUS_MM: f64 = 3000.0;
/// Source depths from the front principal plane, mm: in front of and behind the focus.
const DEPTHS_MM: [f64; 3] = [1500.0, 2000.0, 6000.0];
/// Field angles of the source centre, degrees: on the axis and off it.
const FIELDS_DEG: [f64; 2] = [0.0, 12.0];
/// Source radius per mm of depth (its image is then ~0.06 mm wide at every depth).
const RADIUS_PER_DEPTH: f64 = 1.2e-3;
/// Film cell side, mm.
const CELL_MM: f64 = 0.06;

/// One source's footprint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Depth of the source from the front principal plane, mm.
    pub depth_mm: f64,
    /// Field angle of its centre, degrees (towards lens-space `+y`).
    pub field_deg: f64,
    /// Its centre, lens-space mm.
    pub centre_mm: [f64; 3],
    /// Its radius, mm.
    pub radius_mm: f64,
    /// The cell grid's lower corner on the film, lens-space mm.
    pub origin_mm: [f64; 2],
    /// Cells along x and y.
    pub cells: [usize; 2],
    /// `Φ` per cell, row-major (`y` outer), mm².
    pub flux_mm2: Vec<f64>,
    /// Stated bound per cell, mm².
    pub bound_mm2: Vec<f64>,
}

impl Case {
    /// The source disk.
    #[must_use]
    pub fn source(&self) -> SourceDisk {
        SourceDisk::new(DVec3::from_array(self.centre_mm), self.radius_mm)
    }

    /// Cell `(i, j)`'s lower corner, film mm.
    #[must_use]
    pub fn cell_min_mm(&self, i: usize, j: usize, cell_mm: f64) -> DVec2 {
        DVec2::from_array(self.origin_mm) + DVec2::new(i as f64, j as f64) * cell_mm
    }
}

/// The stored file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Study {
    /// How to regenerate it.
    pub regenerate: String,
    /// The lens file's name in `data/lenses/`.
    pub lens: String,
    /// Film position, lens-space mm.
    pub film_z_mm: f64,
    /// Film cell side, mm.
    pub cell_mm: f64,
    /// The sources.
    pub cases: Vec<Case>,
}

/// One case: the cell grid covers the landing box grown by one cell, on a lattice of
/// [`CELL_MM`].
fn case(lens: &LensSystem, film_z_mm: f64, depth_mm: f64, field_deg: f64) -> Option<Case> {
    let z_h = lens.cardinal_points().front_principal_z_mm;
    let centre = DVec3::new(0.0, depth_mm * field_deg.to_radians().tan(), z_h - depth_mm);
    let radius_mm = RADIUS_PER_DEPTH * depth_mm;
    let footprint = Footprint::new(lens, film_z_mm, SourceDisk::new(centre, radius_mm))?;
    let [lo, hi] = footprint.landing_box_mm()?;
    let origin = ((lo / CELL_MM).floor() - 1.0) * CELL_MM;
    let top = ((hi / CELL_MM).ceil() + 1.0) * CELL_MM;
    let cells = ((top - origin) / CELL_MM).round().as_uvec2();
    let (nx, ny) = (cells.x as usize, cells.y as usize);
    let values: Vec<CellFlux> = {
        use rayon::prelude::*;
        (0..nx * ny)
            .into_par_iter()
            .map(|k| {
                let min = origin + DVec2::new((k % nx) as f64, (k / nx) as f64) * CELL_MM;
                footprint.cell_flux(min, CELL_MM)
            })
            .collect()
    };
    Some(Case {
        depth_mm,
        field_deg,
        centre_mm: centre.to_array(),
        radius_mm,
        origin_mm: origin.to_array(),
        cells: [nx, ny],
        flux_mm2: values.iter().map(|v| v.flux_mm2).collect(),
        bound_mm2: values.iter().map(|v| v.bound_mm2).collect(),
    })
}

/// The whole study for `lens` (named `name`): every depth × field.
#[must_use]
pub fn study(lens: &LensSystem, name: &str, regenerate: &str) -> Option<Study> {
    let film_z_mm = lens.film_z_mm(FOCUS_MM).ok()?;
    let mut cases = Vec::new();
    for &field in &FIELDS_DEG {
        for &depth in &DEPTHS_MM {
            cases.push(case(lens, film_z_mm, depth, field)?);
        }
    }
    Some(Study {
        regenerate: regenerate.into(),
        lens: name.into(),
        film_z_mm,
        cell_mm: CELL_MM,
        cases,
    })
}
