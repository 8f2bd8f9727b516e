//! The oracle of a static scene seen through Brown–Conrady distortion (`camera.distortion`), with
//! a proven error bound per pixel (`papers/lens-distortion.md` §8).
//!
//! The renderer draws its film point `x` uniformly in the (distorted) pixel and traces the ideal
//! point `U(x)`, `U` the distortion's inverse. Each pixel is split into film cells `C` (a quadtree refined
//! where the bound is largest); on each, an interval Newton (Krawczyk) test proves that `U(C)` lies in a box `Q` about the centre's
//! ideal point `q_C` and bounds, per axis, how far `U` is from its axis-aligned affine model
//! `A(x) = q_C + diag(B)·(x − x_C)` (`B` the inverse Jacobian at `q_C`). `A` maps the uniform
//! film measure of `C` onto the uniform measure of an axis-aligned rectangle of the ideal film,
//! on which the plane closed form (`LensCells::over_film_rect`) is exact. At a fixed lens point
//! the two film points `U(x)` and `A(x)` return different outcomes only if some layer line
//! separates their hit points; the share of such `(x, L)` is bounded per line in film space and
//! in lens space (`shift_bound`), as the sphere form does (`super::sphere_cells`). The bound
//! falls as the cell side; cells are split until the bound meets the tolerance, up to
//! `MAX_CELLS` cells of side at least `MIN_CELL_SIDE_PX`.
//!
//! Class: plane focus, a convex-polygon or elliptical aperture, nothing moving, no chromatic
//! aberration, Brown–Conrady (the rational `k4–k6` included); every other distorted scene is refused
//! naming its JSON path.

use super::convert::{NotLayered, layered_from_scene};
use super::image::{ErrorKind, ExpectedImage, PROBABILITY_FLOOR, PixelResult, REACH_DILATION_RAD};
use super::layered::{ABSENT, Layer, LayeredScene, Outcomes, layer_lines_crossing};
use super::lens_cells::LensCells;
use crate::geometry::Rect;
use crate::optics::{Distortion, DistortionSpec, FocusSurface};
use crate::scene::Scene;
use glam::{DMat2, DVec2};
use rayon::prelude::*;

/// The most film cells (closed forms) per distorted pixel.
pub(crate) const MAX_CELLS: usize = 576;

/// The smallest film cell side the refinement goes to, pixels.
pub(crate) const MIN_CELL_SIDE_PX: f64 = 1.0 / 64.0;

/// Krawczyk box growth attempts before a cell is declared not provably invertible.
const BOX_ATTEMPTS: u32 = 12;

/// A static layered scene and the distortion its film is seen through.
#[derive(Debug, Clone)]
pub struct DistortedScene {
    /// The undistorted scene (its film coordinates are the ideal ones).
    pub scene: LayeredScene,
    film: FilmDistortion,
    /// The first cells of each pixel (row-major), proven once by `from_scene`.
    whole_px: Vec<PixelMaps>,
}

/// The distortion in film pixels: `D_px(q) = c + f·D((q − c)/f)`, `f = d/pitch`, `c` the image
/// centre (`papers/lens-distortion.md` §1).
#[derive(Debug, Clone, Copy)]
struct FilmDistortion {
    model: Distortion,
    coefficients: Coefficients,
    /// The radius (normalised) of the disk of ideal points where the model is a diffeomorphism:
    /// the fold's (Brown–Conrady), `tan θ_max` (fisheye, θ_max ≤ 90°).
    max_ideal_radius: f64,
    focal_px: f64,
    centre_px: DVec2,
}

/// The model's coefficients in the order its enclosures read them.
#[derive(Debug, Clone, Copy)]
enum Coefficients {
    /// `k1, k2, k3, p1, p2, k4, k5, k6`.
    BrownConrady([f64; 8]),
    /// `k1, k2, k3, k4` of `θ_d = θ·(1 + k1θ² + k2θ⁴ + k3θ⁶ + k4θ⁸)`.
    Fisheye([f64; 4]),
}

/// A pixel's first cells and their maps: the whole pixel where the Krawczyk test proves it, else
/// its quarters, recursively (fisheye pixels at wide field angles), down to
/// [`MIN_FIRST_CELL_SIDE_PX`].
#[derive(Debug, Clone)]
struct PixelMaps(Vec<(DVec2, f64, CellMap)>);

/// The smallest first cell of a pixel, pixels: a pixel needing smaller ones is not provable.
const MIN_FIRST_CELL_SIDE_PX: f64 = 1.0 / 32.0;

/// What the Krawczyk test proves about one film cell.
#[derive(Debug, Clone, Copy)]
struct CellMap {
    /// The renderer's ideal point of the cell centre, pixels.
    ideal_px: DVec2,
    /// `J⁻¹` at it (ideal pixels per film pixel).
    inverse: DMat2,
    /// `U(cell)` lies in `ideal_px ± half_box_px` (both axes).
    half_box_px: f64,
    /// Per axis, `|U(x) − ideal_px − B·(x − x_C)|` over the cell, pixels.
    remainder_px: [f64; 2],
    /// `‖I − B·J(Q)‖_∞` over the box.
    kappa: f64,
}

impl DistortedScene {
    /// The exact class of a distorted scene, or why `scene` is outside it (naming the JSON path).
    pub(crate) fn from_scene(scene: &Scene) -> Result<Self, NotLayered> {
        let refuse = |field: &'static str, reason: &str| NotLayered::Camera {
            field,
            reason: reason.into(),
        };
        let Some(model) = scene.camera.distortion else {
            return Err(refuse("distortion", "absent: use the layered oracle"));
        };
        let mut plain = scene.clone();
        plain.camera.distortion = None;
        let layered = layered_from_scene(&plain)?;
        let cam = &layered.camera;
        if cam.focus_surface != FocusSurface::Plane {
            return Err(refuse(
                "focus_surface",
                "a sphere focus under camera.distortion is outside the oracle's class (plane only)",
            ));
        }
        if cam.aperture.rounded().is_some() {
            return Err(refuse(
                "aperture",
                "rounded blades under camera.distortion are outside the oracle's class",
            ));
        }
        if let Some(l) = layered
            .layers
            .iter()
            .find(|l| l.velocity_m_per_s != DVec2::ZERO)
        {
            return Err(NotLayered::Object {
                index: l.object_index,
                kind: scene.objects[l.object_index].shape.name(),
                reason: "velocity_m_per_s: a moving layer under camera.distortion is outside the \
                         oracle's class (static scenes only)"
                    .into(),
            });
        }
        let [w, h] = cam.resolution_px;
        let focal_px = cam.sensor_distance_m * f64::from(w) / cam.sensor_width_m;
        let film = FilmDistortion::new(model, focal_px, [w, h]);
        let whole_px = film.whole_pixel_maps([w, h]).map_err(|[x, y]| {
            let beyond = match film.coefficients {
                Coefficients::BrownConrady(_) => "beyond the fold",
                Coefficients::Fisheye(_) => "beyond the fold or at a field angle of 90° or more",
            };
            refuse(
                "distortion",
                &format!(
                    "pixel ({x}, {y}) is not provably inside the image of the model's invertible \
                     domain ({beyond} the renderer leaves the film dark, which the oracle does \
                     not model), or the Krawczyk test fails on its cells of 1/{} px",
                    1.0 / MIN_FIRST_CELL_SIDE_PX
                ),
            )
        })?;
        Ok(Self {
            scene: layered,
            film,
            whole_px,
        })
    }

    /// The expected image at relative `tolerance`, calling `progress(done, total)` per pixel.
    #[must_use]
    pub(crate) fn integrate_observed(
        &self,
        tolerance: f64,
        progress: &(dyn Fn(u64, u64) + Sync),
    ) -> ExpectedImage {
        let [w, h] = self.scene.camera.resolution_px;
        let outcomes = self.scene.outcomes();
        let pixels: Vec<[u32; 2]> = (0..h).flat_map(|y| (0..w).map(move |x| [x, y])).collect();
        let (done, total) = (std::sync::atomic::AtomicU64::new(0), pixels.len() as u64);
        let laws: Vec<PixelResult> = pixels
            .par_iter()
            .map(|&at| {
                let law = self.pixel(at, &outcomes, tolerance);
                let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                progress(n, total);
                law
            })
            .collect();
        ExpectedImage::from_pixel_laws(w, h, outcomes.colours, laws, tolerance)
    }

    /// The ideal film point (pixels) the renderer traces for film point `film_px`.
    #[cfg(test)]
    #[must_use]
    pub(crate) fn ideal_film_px(&self, film_px: DVec2) -> Option<DVec2> {
        self.film.ideal_px(film_px)
    }

    /// A copy whose oracle integrates as if the distortion were `spec` and the focal length in
    /// pixels `focal_scale` times the scene's (twins in tests).
    #[cfg(test)]
    fn with_model(&self, spec: crate::optics::DistortionSpec, focal_scale: f64) -> Self {
        let model = Distortion::new(spec).expect("finite");
        let mut out = self.clone();
        let resolution = self.scene.camera.resolution_px;
        out.film = FilmDistortion::new(model, self.film.focal_px * focal_scale, resolution);
        out.whole_px = out.film.whole_pixel_maps(resolution).expect("provable");
        out
    }

    /// One pixel's law (`papers/lens-distortion.md` §8).
    fn pixel(&self, [x, y]: [u32; 2], o: &Outcomes, tolerance: f64) -> PixelResult {
        let ideal = |rect: Rect| ([rect.min.x, rect.max.x], [rect.min.y, rect.max.y]);
        let refused = |ids: Vec<u32>| PixelResult {
            errors: vec![1.0; ids.len()],
            probabilities: vec![1.0 / ids.len() as f64; ids.len()],
            ids,
            edge_sensitivity_per_rad: f64::INFINITY,
            converged: false,
            error_kind: ErrorKind::LooseBound,
        };
        let all: Vec<u32> = (0..o.colours.len() as u32).collect();
        let whole = &self.whole_px[(y * self.scene.camera.resolution_px[0] + x) as usize];
        // U(pixel) ⊂ the Krawczyk box: one outcome there is the answer, exactly.
        let (px, py) = ideal(whole.ideal_box());
        let tight = self
            .scene
            .box_footprint(px, py, [0.0; 2], o, REACH_DILATION_RAD);
        let sensitivity = tight.edge_sensitivity_per_rad * whole.density_factor(&self.film);
        if let [only] = tight.reach[..] {
            let ids: Vec<u32> = tight.reach_dilated.iter().map(|&i| i as u32).collect();
            let probabilities = ids.iter().map(|&i| f64::from(u8::from(i as usize == only)));
            return PixelResult {
                probabilities: probabilities.collect(),
                errors: vec![0.0; ids.len()],
                ids,
                edge_sensitivity_per_rad: sensitivity,
                converged: true,
                error_kind: ErrorKind::Bound,
            };
        }
        let target = tolerance * PROBABILITY_FLOOR;
        let around = whole.ideal_box_grown(2.0);
        let (ax, ay) = ideal(around);
        let coarse: Vec<Layer> = self
            .scene
            .reachable_layers_in(ax, ay, [0.0; 2])
            .iter()
            .map(|&li| self.scene.layers[li].clone())
            .collect();
        let Some(cells) = self.refine([x, y], whole, &coarse, target) else {
            return refused(all);
        };
        let union = cells.iter().fold(whole.ideal_box(), |r, c| {
            let reach = c.map.reach_rect(DVec2::splat(0.5 * c.side_px));
            Rect::new(r.min.min(reach.min), r.max.max(reach.max))
        });
        let (ux, uy) = ideal(union);
        let fp = self
            .scene
            .box_footprint(ux, uy, [0.0; 2], o, REACH_DILATION_RAD);
        let reachable = self.scene.reachable_layers_in(ux, uy, [0.0; 2]);
        let layers: Vec<Layer> = reachable
            .iter()
            .map(|&li| self.scene.layers[li].clone())
            .collect();
        let ids: Vec<[usize; 2]> = reachable.iter().map(|&li| o.layer_ids[li]).collect();
        let mut local = vec![ABSENT; o.colours.len()];
        for (j, &id) in fp.reach.iter().enumerate() {
            local[id] = j as u32;
        }
        let dim = fp.reach.len();
        let (mut p, mut bound, mut missed) = (vec![0.0; dim], 0.0, 0.0);
        for c in &cells {
            let (share, cell_px) = (c.side_px * c.side_px, DVec2::splat(c.side_px));
            let m = &c.map;
            let rect = m.model_rect(0.5 * cell_px);
            let Some(lc) = LensCells::over_film_rect(&self.scene, &layers, &ids, rect) else {
                return refused(all);
            };
            let e = lc.integrate(o, &local, dim);
            let area = rect.area();
            for (pk, v) in p.iter_mut().zip(&e.probabilities) {
                *pk += share * v / area;
            }
            let size = rect.size();
            let scale = 1.0 + rect.min.abs().max(rect.max.abs()).max_element();
            let rounding = e.bound * scale * (1.0 / size.x + 1.0 / size.y);
            bound += share * (rounding + shift_bound(&self.scene, &layers, m, cell_px));
            missed += share * e.missed / area;
        }
        let result_ids: Vec<u32> = fp.reach_dilated.iter().map(|&i| i as u32).collect();
        let mut probabilities = vec![0.0; result_ids.len()];
        for (j, &id) in fp.reach.iter().enumerate() {
            if let Some(k) = result_ids.iter().position(|&i| i as usize == id) {
                probabilities[k] = p[j];
            }
        }
        let kind = if bound > target {
            ErrorKind::LooseBound
        } else {
            ErrorKind::SphereBound
        };
        PixelResult {
            errors: vec![bound; result_ids.len()],
            probabilities,
            ids: result_ids,
            edge_sensitivity_per_rad: fp.edge_sensitivity_per_rad
                * whole.density_factor(&self.film),
            converged: bound.is_finite() && missed <= 1e-12,
            error_kind: kind,
        }
    }
}

/// A film cell of a pixel: its centre and side (film pixels), its map, and its share-weighted
/// shift bound (the refinement's priority).
struct Cell {
    centre_px: DVec2,
    side_px: f64,
    map: CellMap,
    weighted_bound: f64,
}

impl DistortedScene {
    /// The pixel's cells: from the whole pixel, the cell with the largest share-weighted shift
    /// bound (over `layers`) is split into four until the sum meets `target`, the cells number
    /// [`MAX_CELLS`], or every cell with a bound is [`MIN_CELL_SIDE_PX`] wide. `None` if some
    /// cell is not provable.
    fn refine(
        &self,
        [x, y]: [u32; 2],
        whole: &PixelMaps,
        layers: &[Layer],
        target: f64,
    ) -> Option<Vec<Cell>> {
        let cell = |centre_px: DVec2, side_px: f64, map: CellMap| {
            let shift = shift_bound(&self.scene, layers, &map, DVec2::splat(side_px));
            Cell {
                centre_px,
                side_px,
                map,
                weighted_bound: side_px * side_px * shift,
            }
        };
        let make = |centre_px: DVec2, side_px: f64| {
            let map = self.film.cell_map(centre_px, DVec2::splat(0.5 * side_px))?;
            Some(cell(centre_px, side_px, map))
        };
        debug_assert!(whole.0[0].0.floor() == DVec2::new(f64::from(x), f64::from(y)));
        let mut cells: Vec<Cell> = whole
            .0
            .iter()
            .map(|&(c, side, m)| cell(c, side, m))
            .collect();
        while cells.len() + 3 <= MAX_CELLS {
            let total: f64 = cells.iter().map(|c| c.weighted_bound).sum();
            let worst = (0..cells.len())
                .filter(|&i| cells[i].side_px > MIN_CELL_SIDE_PX && cells[i].weighted_bound > 0.0)
                .max_by(|&a, &b| cells[a].weighted_bound.total_cmp(&cells[b].weighted_bound));
            let Some(i) = worst.filter(|_| total > target) else {
                break;
            };
            let c = cells.swap_remove(i);
            let q = 0.25 * c.side_px;
            for (dx, dy) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
                cells.push(make(c.centre_px + DVec2::new(dx, dy) * q, 0.5 * c.side_px)?);
            }
        }
        Some(cells)
    }
}

impl PixelMaps {
    /// The proven box of `U(pixel)`: the hull of its first cells' boxes, ideal pixels.
    fn ideal_box(&self) -> Rect {
        self.ideal_box_grown(1.0)
    }

    fn ideal_box_grown(&self, factor: f64) -> Rect {
        let boxes = self.0.iter().map(|(_, _, m)| m.ideal_box_grown(factor));
        boxes
            .reduce(|a, b| Rect::new(a.min.min(b.min), a.max.max(b.max)))
            .expect("a pixel has a first cell")
    }

    /// The largest of its first cells' [`CellMap::density_factor`], each taken over its
    /// quarters where it is unbounded (wide fisheye angles), so that the pixel's factor is finite.
    fn density_factor(&self, film: &FilmDistortion) -> f64 {
        let factors = self
            .0
            .iter()
            .map(|&(c, side, m)| film.density_factor(c, side, m));
        factors.fold(0.0, f64::max)
    }
}

impl CellMap {
    /// The proven box of `U(cell)` grown by `factor`, ideal pixels.
    fn ideal_box_grown(&self, factor: f64) -> Rect {
        let t = DVec2::splat(self.half_box_px * factor);
        Rect::new(self.ideal_px - t, self.ideal_px + t)
    }

    /// The axis-aligned model's image of a cell of half-size `half` (film pixels): an ideal
    /// rectangle of half-widths `|B_aa|·half_a`.
    fn model_rect(&self, half: DVec2) -> Rect {
        let h = DVec2::new(
            self.inverse.x_axis.x.abs() * half.x,
            self.inverse.y_axis.y.abs() * half.y,
        );
        Rect::new(self.ideal_px - h, self.ideal_px + h)
    }

    /// Per axis, the largest `|U(x) − A(x)|` over a cell of half-size `half`: the shear the
    /// axis-aligned model drops plus the Krawczyk remainder, ideal pixels.
    fn model_error_px(&self, half: DVec2) -> DVec2 {
        let b = self.inverse;
        DVec2::new(
            b.y_axis.x.abs() * half.y + self.remainder_px[0],
            b.x_axis.y.abs() * half.x + self.remainder_px[1],
        )
    }

    /// The model's rectangle grown by its error: every ideal point `U(x)` or `A(x)` of the cell.
    fn reach_rect(&self, half: DVec2) -> Rect {
        let r = self.model_rect(half);
        let e = self.model_error_px(half);
        Rect::new(r.min - e, r.max + e)
    }

    /// Bound on `1/min_a ∂U_a/∂x_a` over the box (the density of an ideal coordinate per film
    /// pixel): `J(q)⁻¹ = (I − E)⁻¹·B` with `‖E‖ ≤ κ`.
    fn density_factor(&self) -> f64 {
        let b = self.inverse;
        let norm = (b.x_axis.x.abs() + b.y_axis.x.abs()).max(b.x_axis.y.abs() + b.y_axis.y.abs());
        let drift = self.kappa / (1.0 - self.kappa) * norm;
        let m = (b.x_axis.x.abs().min(b.y_axis.y.abs()) - drift).max(0.0);
        if m > 0.0 {
            (1.0 / m).max(1.0)
        } else {
            f64::INFINITY
        }
    }
}

/// Bound on `|f(U(x)) − f(A(x))|` averaged over a film cell of size `cell_px` with map `m`, for
/// every outcome's aperture share `f` (`papers/lens-distortion.md` §8). Per layer and axis: the
/// lines its hit points can reach from the cell, times the smaller of the film-space share
/// `2e_a/(|B_aa|·h_a)` and the lens-space share `e_a·pitch·z/(d·|k|)·extent/A`.
fn shift_bound(scene: &LayeredScene, layers: &[Layer], m: &CellMap, cell_px: DVec2) -> f64 {
    let cam = &scene.camera;
    let d = cam.sensor_distance_m;
    let pitch = cam.sensor_width_m / f64::from(cam.resolution_px[0]);
    let half = 0.5 * cell_px;
    let e = m.model_error_px(half);
    let reach = m.reach_rect(half);
    let q = Rect::from_corners(
        cam.film_point_m(reach.min.x, reach.min.y),
        cam.film_point_m(reach.max.x, reach.max.y),
    );
    let bounds = cam.aperture_bounds_m();
    let area = cam.aperture_area_m2();
    let extent = bounds.max - bounds.min;
    let diag = [m.inverse.x_axis.x.abs(), m.inverse.y_axis.y.abs()];
    let mut total = 0.0;
    for layer in layers {
        let z = layer.depth_m;
        let k = 1.0 - z / cam.focus_distance_m;
        let kl = |axis: usize| {
            let (a, b) = (k * bounds.min[axis], k * bounds.max[axis]);
            [a.min(b), a.max(b)]
        };
        let (kx, ky) = (kl(0), kl(1));
        let hair = 1e-12 * (z + q.min.abs().max_element() + q.max.abs().max_element());
        let hits = Rect::new(
            DVec2::new(q.min.x * z / d + kx[0], q.min.y * z / d + ky[0]) - hair,
            DVec2::new(q.max.x * z / d + kx[1], q.max.y * z / d + ky[1]) + hair,
        );
        for axis in 0..2 {
            let lines = layer_lines_crossing(layer, &hits, axis);
            if lines == 0 {
                continue;
            }
            let film = 2.0 * e[axis] / (diag[axis] * cell_px[axis]);
            let lens = if k.abs() > 0.0 {
                e[axis] * pitch * z / (d * k.abs()) * extent[1 - axis] / area
            } else {
                f64::INFINITY
            };
            total += lines as f64 * film.min(lens).min(1.0);
        }
    }
    total
}

impl FilmDistortion {
    /// `model` on a film of `resolution` pixels with focal length `focal_px` (pixels).
    fn new(model: Distortion, focal_px: f64, [w, h]: [u32; 2]) -> Self {
        let (coefficients, max_ideal_radius) = match *model.spec() {
            DistortionSpec::BrownConrady { .. } => {
                let ([k1, k2, k3, k4, k5, k6], [p1, p2]) =
                    model.spec().brown_conrady().expect("Brown–Conrady");
                let c = [k1, k2, k3, p1, p2, k4, k5, k6];
                (Coefficients::BrownConrady(c), model.max_radius())
            }
            DistortionSpec::Fisheye { k1, k2, k3, k4 } => {
                // θ_max ≤ π/2 is the fold or the lens plane; a box must stay below its tangent.
                let theta_max = model.max_radius().next_down();
                (Coefficients::Fisheye([k1, k2, k3, k4]), theta_max.tan())
            }
        };
        Self {
            model,
            coefficients,
            max_ideal_radius,
            focal_px,
            centre_px: 0.5 * DVec2::new(f64::from(w), f64::from(h)),
        }
    }

    /// `m.density_factor()` of the cell `centre ± side/2`, or where that is unbounded the largest
    /// over its quarters (recursively, down to [`MIN_CELL_SIDE_PX`]).
    fn density_factor(&self, centre: DVec2, side: f64, m: CellMap) -> f64 {
        let f = m.density_factor();
        if f.is_finite() || 0.5 * side < MIN_CELL_SIDE_PX {
            return f;
        }
        let mut worst = 0.0_f64;
        for (dx, dy) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
            let c = centre + DVec2::new(dx, dy) * (0.25 * side);
            let Some(q) = self.cell_map(c, DVec2::splat(0.25 * side)) else {
                return f;
            };
            worst = worst.max(self.density_factor(c, 0.5 * side, q));
        }
        worst
    }

    /// The first cells of every pixel, row-major, or the first pixel not provable.
    fn whole_pixel_maps(&self, [w, h]: [u32; 2]) -> Result<Vec<PixelMaps>, [u32; 2]> {
        let mut maps = Vec::with_capacity((w * h) as usize);
        for y in 0..h {
            for x in 0..w {
                let centre = DVec2::new(f64::from(x), f64::from(y)) + 0.5;
                let mut cells = Vec::new();
                self.first_cells(centre, 1.0, &mut cells).ok_or([x, y])?;
                maps.push(PixelMaps(cells));
            }
        }
        Ok(maps)
    }

    /// The cell `centre ± side/2` if provable, else its quarters' first cells, into `out`.
    fn first_cells(
        &self,
        centre: DVec2,
        side: f64,
        out: &mut Vec<(DVec2, f64, CellMap)>,
    ) -> Option<()> {
        if let Some(m) = self.cell_map(centre, DVec2::splat(0.5 * side)) {
            out.push((centre, side, m));
            return Some(());
        }
        if 0.5 * side < MIN_FIRST_CELL_SIDE_PX {
            return None;
        }
        for (dx, dy) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
            self.first_cells(centre + DVec2::new(dx, dy) * (0.25 * side), 0.5 * side, out)?;
        }
        Some(())
    }

    fn normalised(&self, px: DVec2) -> DVec2 {
        (px - self.centre_px) / self.focal_px
    }

    /// The renderer's ideal point of film point `film_px` (`Camera::ideal_film_px`).
    fn ideal_px(&self, film_px: DVec2) -> Option<DVec2> {
        let n = self.model.undistort(self.normalised(film_px)).ok()?;
        Some(n * self.focal_px + self.centre_px)
    }

    /// The Krawczyk test on the film cell `centre ± half` (pixels): `None` if no box up to
    /// [`BOX_ATTEMPTS`] doublings proves a unique ideal point for every film point of the cell
    /// inside the model's invertible domain (`papers/lens-distortion.md` §8).
    fn cell_map(&self, centre: DVec2, half: DVec2) -> Option<CellMap> {
        let ideal_px = self.ideal_px(centre)?;
        let q = self.normalised(ideal_px);
        let inverse = self.model.jacobian(q).inverse();
        if !inverse.is_finite() {
            return None;
        }
        // ρ = x_C − D_px(q_C), enclosed (the forward map in interval arithmetic), pixels.
        let forward = self.forward(Iv::point(q.x), Iv::point(q.y))?;
        let rho = [0, 1].map(|a| {
            let c = Iv::point(self.normalised(centre)[a]);
            c.sub(forward[a]).mag() * self.focal_px * (1.0 + 4.0 * f64::EPSILON)
        });
        let row = |a: usize| [inverse.col(0)[a], inverse.col(1)[a]];
        let reach = [0, 1].map(|a| {
            let [b0, b1] = row(a);
            b0.abs() * (half.x + rho[0]) + b1.abs() * (half.y + rho[1])
        });
        let mut t = 1.25 * reach[0].max(reach[1]) + 1e-12 * (1.0 + ideal_px.abs().max_element());
        for _ in 0..BOX_ATTEMPTS {
            let (lo, hi) = (self.normalised(ideal_px - t), self.normalised(ideal_px + t));
            if DVec2::new(lo.x.abs().max(hi.x.abs()), lo.y.abs().max(hi.y.abs())).length()
                * (1.0 + 1e-12)
                >= self.max_ideal_radius
            {
                return None;
            }
            let j = self.jacobian(Iv::new(lo.x, hi.x), Iv::new(lo.y, hi.y))?;
            // Row a of I − B·J(Q), in magnitude.
            let kappa_row = |a: usize| {
                let [b0, b1] = row(a);
                (0..2)
                    .map(|c| {
                        let bj = Iv::point(b0).mul(j[0][c]).add(Iv::point(b1).mul(j[1][c]));
                        Iv::point(if a == c { 1.0 } else { 0.0 }).sub(bj).mag()
                    })
                    .sum::<f64>()
            };
            let kappa = [kappa_row(0), kappa_row(1)];
            if (0..2).all(|a| reach[a] + kappa[a] * t < t) && kappa[0].max(kappa[1]) < 1.0 {
                let remainder_px = [0, 1].map(|a| {
                    let [b0, b1] = row(a);
                    (b0.abs() * rho[0] + b1.abs() * rho[1] + kappa[a] * t) * (1.0 + 1e-12)
                });
                return Some(CellMap {
                    ideal_px,
                    inverse,
                    half_box_px: t,
                    remainder_px,
                    kappa: kappa[0].max(kappa[1]),
                });
            }
            t *= 2.0;
        }
        None
    }

    /// The forward map `D` at the normalised box `x × y`, enclosed.
    fn forward(&self, x: Iv, y: Iv) -> Option<[Iv; 2]> {
        match self.coefficients {
            Coefficients::BrownConrady(c) => brown_conrady_forward(c, x, y),
            Coefficients::Fisheye(k) => Some(fisheye::forward(k, x, y)),
        }
    }

    /// The Jacobian `J[a][b] = ∂D_a/∂x_b` over the normalised box `x × y`, enclosed; `None` if
    /// not finite.
    fn jacobian(&self, x: Iv, y: Iv) -> Option<[[Iv; 2]; 2]> {
        let out = match self.coefficients {
            Coefficients::BrownConrady(c) => brown_conrady_jacobian(c, x, y)?,
            Coefficients::Fisheye(k) => fisheye::jacobian(k, x, y),
        };
        out.iter()
            .flatten()
            .all(|v| v.lo.is_finite() && v.hi.is_finite())
            .then_some(out)
    }
}

/// `N(s)`, `N'(s)`, `D(s)`, `D'(s)` (`papers/lens-distortion.md` §2) of Brown–Conrady
/// coefficients `c`, enclosed; `None` unless `D > 0` on `s`.
fn brown_conrady_radial(c: [f64; 8], s: Iv) -> Option<[Iv; 4]> {
    let [k1, k2, k3, _, _, k4, k5, k6] = c.map(Iv::point);
    let (one, two, three) = (Iv::point(1.0), Iv::point(2.0), Iv::point(3.0));
    let cubic = |a: Iv, b: Iv, c: Iv| one.add(s.mul(a.add(s.mul(b.add(s.mul(c))))));
    let slope = |a: Iv, b: Iv, c: Iv| a.add(s.mul(two.mul(b).add(s.mul(three.mul(c)))));
    let d = cubic(k4, k5, k6);
    (d.lo > 0.0).then(|| [cubic(k1, k2, k3), slope(k1, k2, k3), d, slope(k4, k5, k6)])
}

/// Brown–Conrady's forward map `D` at the normalised box `x × y`, enclosed.
fn brown_conrady_forward(c: [f64; 8], x: Iv, y: Iv) -> Option<[Iv; 2]> {
    let [_, _, _, p1, p2, ..] = c.map(Iv::point);
    let (xx, yy, xy) = (x.sqr(), y.sqr(), x.mul(y));
    let s = xx.add(yy);
    let [n, _, d, _] = brown_conrady_radial(c, s)?;
    let radial = n.div(d);
    let two = Iv::point(2.0);
    Some([
        x.mul(radial)
            .add(two.mul(p1).mul(xy))
            .add(p2.mul(s.add(two.mul(xx)))),
        y.mul(radial)
            .add(p1.mul(s.add(two.mul(yy))))
            .add(two.mul(p2).mul(xy)),
    ])
}

/// Brown–Conrady's Jacobian `J[a][b] = ∂D_a/∂x_b` over the normalised box `x × y`, enclosed
/// (`papers/lens-distortion.md` §2).
fn brown_conrady_jacobian(c: [f64; 8], x: Iv, y: Iv) -> Option<[[Iv; 2]; 2]> {
    let [_, _, _, p1, p2, ..] = c.map(Iv::point);
    let (xx, yy, xy) = (x.sqr(), y.sqr(), x.mul(y));
    let s = xx.add(yy);
    let [n, dn, d, dd] = brown_conrady_radial(c, s)?;
    let l = n.div(d);
    let dl = dn.mul(d).sub(n.mul(dd)).div(d.sqr());
    let (two, six) = (Iv::point(2.0), Iv::point(6.0));
    let jxx = l
        .add(two.mul(xx).mul(dl))
        .add(two.mul(p1).mul(y))
        .add(six.mul(p2).mul(x));
    let jxy = two
        .mul(xy)
        .mul(dl)
        .add(two.mul(p1).mul(x))
        .add(two.mul(p2).mul(y));
    let jyy = l
        .add(two.mul(yy).mul(dl))
        .add(six.mul(p1).mul(y))
        .add(two.mul(p2).mul(x));
    Some([[jxx, jxy], [jxy, jyy]])
}

/// A closed interval with outward rounding (each operation's endpoints moved one ulp out, which
/// covers round-to-nearest's half ulp).
#[derive(Debug, Clone, Copy)]
struct Iv {
    lo: f64,
    hi: f64,
}

impl Iv {
    fn point(v: f64) -> Self {
        Self { lo: v, hi: v }
    }

    fn new(lo: f64, hi: f64) -> Self {
        Self { lo, hi }
    }

    fn out(lo: f64, hi: f64) -> Self {
        Self {
            lo: lo.next_down(),
            hi: hi.next_up(),
        }
    }

    fn add(self, o: Self) -> Self {
        Self::out(self.lo + o.lo, self.hi + o.hi)
    }

    fn sub(self, o: Self) -> Self {
        Self::out(self.lo - o.hi, self.hi - o.lo)
    }

    fn mul(self, o: Self) -> Self {
        let p = [
            self.lo * o.lo,
            self.lo * o.hi,
            self.hi * o.lo,
            self.hi * o.hi,
        ];
        Self::out(
            p.iter().copied().fold(f64::INFINITY, f64::min),
            p.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        )
    }

    /// `self / o` for `o > 0` (the caller checks).
    fn div(self, o: Self) -> Self {
        let p = [
            self.lo / o.lo,
            self.lo / o.hi,
            self.hi / o.lo,
            self.hi / o.hi,
        ];
        Self::out(
            p.iter().copied().fold(f64::INFINITY, f64::min),
            p.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        )
    }

    fn sqr(self) -> Self {
        let (a, b) = (self.lo * self.lo, self.hi * self.hi);
        let lo = if self.lo <= 0.0 && self.hi >= 0.0 {
            0.0
        } else {
            a.min(b)
        };
        Self {
            lo: lo.next_down().max(0.0),
            hi: a.max(b).next_up(),
        }
    }

    /// The smallest interval holding both.
    fn join(self, o: Self) -> Self {
        Self::new(self.lo.min(o.lo), self.hi.max(o.hi))
    }

    fn mag(self) -> f64 {
        self.lo.abs().max(self.hi.abs())
    }
}

mod fisheye;
#[cfg(test)]
mod tests;
