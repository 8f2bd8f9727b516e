//! The renderer's real lens (`camera.lens_system`): a prescription focused by moving the film,
//! with its exit-pupil bounds and the normalisation of the radiometric weight.
//!
//! Placement: the camera's `position_m` is the lens's front principal point `H`, and
//! `focus_distance_m` is measured from `H` (the thick-lens analogue of the thin lens's lens
//! plane). Lens space (`z` from the front vertex towards the film) maps to camera space (`z`
//! forward) by the half-turn about `y`: `(x, y, z) → (−x, y, z_H − z)`. The virtual-sensor point
//! `q` of a pixel (camera conventions in `camera/mod.rs`) is the physical film point
//! `(q.x, −q.y, z_film)` in lens space: the real image is inverted, the picture upright.
//!
//! Dispersion (`camera.lens_dispersion`, `papers/real-lens-systems.md` §11): channel `c` is traced
//! through the system at its wavelength, with its own exit-pupil bounds; the film stays where the
//! design system (the rows' `eta`, the d line) focuses it, and every channel's weight is divided
//! by the design system's on-axis irradiance, so colour differences in the relative
//! illumination are the glass's, not a per-channel white balance.

use crate::optics::lens_system::{
    BoundsResolution, ExitPupilBounds, LensRay, LensSystem, film_sample,
};
use glam::{DVec2, DVec3};

/// A lens system ready to generate camera rays.
#[derive(Debug, Clone, PartialEq)]
pub struct RealLens {
    system: LensSystem,
    source: Option<std::path::PathBuf>,
    film_z_mm: f64,
    film_radius_max_mm: f64,
    front_principal_z_mm: f64,
    bounds: ExitPupilBounds,
    axial_irradiance_sr: f64,
    channels: Option<Box<[ChannelLens; 3]>>,
}

/// One channel's system under dispersion: the prescription at its wavelength.
#[derive(Debug, Clone, PartialEq)]
struct ChannelLens {
    wavelength_nm: f64,
    system: LensSystem,
    bounds: ExitPupilBounds,
}

impl RealLens {
    /// `system` (already stopped down) focused at `focus_distance_m` from `H`, for film points
    /// up to `film_radius_max_mm` from the axis; `source` is the lens file, if any.
    pub(crate) fn new(
        system: LensSystem,
        source: Option<std::path::PathBuf>,
        focus_distance_m: f64,
        film_radius_max_mm: f64,
    ) -> Result<Self, crate::optics::lens_system::FocusError> {
        let film_z_mm = system.film_z_mm(focus_distance_m * 1e3)?;
        let bounds = ExitPupilBounds::new(
            &system,
            film_z_mm,
            film_radius_max_mm,
            BoundsResolution::default(),
        );
        Ok(Self {
            axial_irradiance_sr: system.axial_irradiance_sr(film_z_mm),
            front_principal_z_mm: system.cardinal_points().front_principal_z_mm,
            system,
            source,
            film_z_mm,
            film_radius_max_mm,
            bounds,
            channels: None,
        })
    }

    /// The same lens with channel `c` (R, G, B) traced through `systems[c]`, the prescription at
    /// `wavelengths_nm[c]` (from [`LensSystem::at_wavelength_nm`]); film and weight normalisation
    /// stay the design system's (module docs).
    #[must_use]
    pub(crate) fn with_dispersion(
        self,
        systems: [LensSystem; 3],
        wavelengths_nm: [f64; 3],
    ) -> Self {
        let channel = |(system, wavelength_nm): (LensSystem, f64)| ChannelLens {
            bounds: ExitPupilBounds::new(
                &system,
                self.film_z_mm,
                self.film_radius_max_mm,
                BoundsResolution::default(),
            ),
            wavelength_nm,
            system,
        };
        let [r, g, b] = systems;
        let [lr, lg, lb] = wavelengths_nm;
        let channels = [(r, lr), (g, lg), (b, lb)].map(channel);
        Self {
            channels: Some(Box::new(channels)),
            ..self
        }
    }

    /// Whether each channel has its own wavelength (`camera.lens_dispersion`).
    #[must_use]
    pub(crate) fn is_dispersed(&self) -> bool {
        self.channels.is_some()
    }

    /// Channel `c`'s wavelength, nm, under dispersion.
    #[must_use]
    pub fn wavelength_nm(&self, c: usize) -> Option<f64> {
        self.channels.as_ref().map(|ch| ch[c].wavelength_nm)
    }

    /// Channel `c`'s prescription: its own under dispersion, else the design system.
    #[must_use]
    pub fn channel_system(&self, c: usize) -> &LensSystem {
        self.channels
            .as_ref()
            .map_or(&self.system, |ch| &ch[c].system)
    }

    /// The prescription (stopped down).
    #[must_use]
    pub fn system(&self) -> &LensSystem {
        &self.system
    }
    /// The lens file it came from, `None` for inline rows.
    #[must_use]
    pub fn source(&self) -> Option<&std::path::Path> {
        self.source.as_deref()
    }
    /// Film position, lens-space mm.
    #[must_use]
    pub fn film_z_mm(&self) -> f64 {
        self.film_z_mm
    }

    /// A camera-space ray (metres, origin on the front element) and its weight for the
    /// virtual-sensor point `q_m` (camera space, metres) and lens sample `u ∈ [0,1)²`; weight 0
    /// (and the chief direction) when the lens blocks it.
    #[must_use]
    pub fn camera_ray(&self, q_m: DVec2, u: DVec2) -> (DVec3, DVec3, f64) {
        self.channel_camera_ray(q_m, u, None)
    }

    /// [`RealLens::camera_ray`] through channel `channel`'s system under dispersion (`None`, or
    /// without dispersion: the design system).
    #[must_use]
    pub(crate) fn channel_camera_ray(
        &self,
        q_m: DVec2,
        u: DVec2,
        channel: Option<usize>,
    ) -> (DVec3, DVec3, f64) {
        let film = DVec2::new(q_m.x, -q_m.y) * 1e3;
        let (system, bounds) = match (&self.channels, channel) {
            (Some(ch), Some(c)) => (&ch[c].system, &ch[c].bounds),
            _ => (&self.system, &self.bounds),
        };
        match film_sample(system, bounds, self.axial_irradiance_sr, film, u) {
            (Some(ray), w) => {
                let (o, d) = self.camera_from_lens(&ray);
                (o, d, w)
            }
            _ => (DVec3::ZERO, DVec3::new(q_m.x, q_m.y, 1.0).normalize(), 0.0),
        }
    }

    fn camera_from_lens(&self, ray: &LensRay) -> (DVec3, DVec3) {
        let o = ray.origin_mm;
        let d = ray.direction;
        (
            DVec3::new(-o.x, o.y, self.front_principal_z_mm - o.z) * 1e-3,
            DVec3::new(-d.x, d.y, -d.z),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Camera;
    use crate::camera::remap::SampleRays;

    /// N-BK7 (Schott datasheet: n_d = 1.5168, V_d = 64.17), the singlet of R = ±100 mm, 2 mm
    /// thick, behind a front stop.
    const N_D: f64 = 1.5168;
    const V_D: f64 = 64.17;
    const R_MM: f64 = 100.0;
    const T_MM: f64 = 2.0;
    const FOCUS_MM: f64 = 1000.0;

    /// The glass's index at `l` nm, Cauchy's `a + b/λ²` through `n_d` and `V_d` at the
    /// Fraunhofer F (486.13), d (587.56) and C (656.27) lines, written out here.
    fn cauchy(l: f64) -> f64 {
        let b = (N_D - 1.0) / (V_D * (486.13f64.powi(-2) - 656.27f64.powi(-2)));
        N_D - b / 587.56f64.powi(2) + b / (l * l)
    }

    /// Thick lens in index `n` (Hecht §6.2): `(f, z_H, z_H')`, lens space (front vertex at 0).
    fn thick_lens_mm(n: f64) -> (f64, f64, f64) {
        let (r1, r2) = (R_MM, -R_MM);
        let f = 1.0 / ((n - 1.0) * (1.0 / r1 - 1.0 / r2 + (n - 1.0) * T_MM / (n * r1 * r2)));
        (
            f,
            -f * (n - 1.0) * T_MM / (n * r2),
            T_MM - f * (n - 1.0) * T_MM / (n * r1),
        )
    }

    /// Camera-space depth (from the design `H`) of the object plane that channel wavelength `l`
    /// images on the film the design (n_d) lens focuses at [`FOCUS_MM`]: Gauss's `1/s + 1/s' =
    /// 1/f` with each wavelength's own focal length and principal planes.
    fn paraxial_focus_mm(l: f64) -> f64 {
        let (f0, h0, h0p) = thick_lens_mm(N_D);
        let film_z = h0p + f0 * FOCUS_MM / (FOCUS_MM - f0);
        let (f, h, hp) = thick_lens_mm(cauchy(l));
        let s = 1.0 / (1.0 / f - 1.0 / (film_z - hp));
        s + h0 - h
    }

    fn dispersed_camera(wavelengths_nm: [f64; 3]) -> Camera {
        let f_mm = thick_lens_mm(N_D).0;
        let json = serde_json::json!({
            "version": 2,
            "camera": {
                "resolution_px": [64, 64], "sensor_width_mm": 36.0,
                "focal_length_mm": f_mm, "f_number": 16.0, "focus_distance_m": FOCUS_MM * 1e-3,
                "lens_system": [[0.0, 0.0, 0.0, 8.0], [R_MM, T_MM, N_D, 30.0], [-R_MM, 0.0, 1.0, 30.0]],
                "lens_dispersion": {"wavelengths_nm": wavelengths_nm, "abbe_v_d": [0.0, V_D, 0.0]}
            },
            "objects": [],
            "render": {"spp": 1}
        });
        let scene = crate::scene::Scene::from_json_str(&json.to_string()).unwrap();
        Camera::new(&scene.camera)
    }

    /// Where channel `c`'s ray from the film centre through lens sample `(0.5 + du, 0.5)`
    /// crosses the axis, camera-space mm (the ray is meridional: its closest approach).
    fn axis_crossing_mm(cam: &Camera, c: usize, du: f64) -> f64 {
        let real = cam.desc().lens_system.as_deref().unwrap();
        let r = cam.real_lens_channel_ray(
            real,
            DVec2::new(32.0, 32.0),
            DVec2::new(0.5 + du, 0.5),
            0.0,
            Some(c),
        );
        assert!(r.weight > 0.0, "channel {c}, du {du}: blocked");
        let (o, d) = (r.origin, r.direction);
        let t = -(o.x * d.x + o.y * d.y) / (d.x * d.x + d.y * d.y);
        (o.z + t * d.z) * 1e3
    }

    /// Each channel's paraxial focus from two zones, `S(h) = S₀ + a·h² + O(h⁴)` (spherical
    /// aberration) removed by Richardson's step `(4 S(h) − S(2h))/3`.
    fn traced_focus_mm(cam: &Camera, c: usize) -> f64 {
        (4.0 * axis_crossing_mm(cam, c, 0.01) - axis_crossing_mm(cam, c, 0.02)) / 3.0
    }

    #[test]
    fn each_channel_focuses_where_its_glass_index_puts_it() {
        // R, G, B at the C, d and F lines (the defaults; `papers/real-lens-systems.md` §11).
        let lines = [656.27, 587.56, 486.13];
        let cam = dispersed_camera(lines);
        let traced: Vec<f64> = (0..3).map(|c| traced_focus_mm(&cam, c)).collect();
        let want: Vec<f64> = lines.iter().map(|&l| paraxial_focus_mm(l)).collect();
        eprintln!("traced {traced:?}, paraxial {want:?}");
        let off = |got: &[f64], want: &[f64]| {
            (0..3)
                .map(|c| (got[c] / want[c] - 1.0).abs())
                .fold(0.0, f64::max)
        };
        // Measured 1.5e-10 (the h⁴ residual and rounding).
        assert!(off(&traced, &want) < 1e-8, "{}", off(&traced, &want));
        // Red focuses farther than green, blue nearer: undercorrected longitudinal colour.
        assert!(traced[0] > traced[1] && traced[1] > traced[2]);
        // Twin: red and blue swapped (the channel → wavelength map reversed) misses.
        let swapped = [want[2], want[1], want[0]];
        assert!(off(&traced, &swapped) > 0.05, "{}", off(&traced, &swapped));
        // Near twin: green's wavelength 0.01 nm off the d line already misses by ~8e-6.
        let near: Vec<f64> = [656.27, 587.57, 486.13].map(paraxial_focus_mm).to_vec();
        assert!(off(&traced, &near) > 1e-6, "{}", off(&traced, &near));
    }

    #[test]
    fn the_renderer_takes_one_ray_per_channel_under_dispersion() {
        let cam = dispersed_camera([656.27, 587.56, 486.13]);
        let rays = cam.remapped_sample_rays(
            glam::Vec2::new(20.5, 40.5),
            glam::Vec2::new(0.52, 0.47),
            0.0,
        );
        let SampleRays::PerChannel([r, g, b]) = rays else {
            panic!("{rays:?}")
        };
        assert!(r.direction != g.direction && g.direction != b.direction);
        assert!(r.weight > 0.0 && g.weight > 0.0 && b.weight > 0.0);
    }

    #[test]
    fn the_centre_pixel_looks_along_the_axis_and_images_stay_upright() {
        let p =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/lenses/dgauss.50mm.dat");
        let lens = RealLens::new(LensSystem::from_file(&p).unwrap(), Some(p), 5.0, 21.7).unwrap();
        // Average direction of the passing rays of a film point: up-right on the virtual sensor
        // looks up-right in camera space.
        let q = DVec2::new(0.004, 0.003);
        let (mut sum, mut n) = (DVec3::ZERO, 0);
        for i in 0..32 {
            for j in 0..32 {
                let u = DVec2::new((f64::from(i) + 0.5) / 32.0, (f64::from(j) + 0.5) / 32.0);
                let (_, d, w) = lens.camera_ray(q, u);
                if w > 0.0 {
                    sum += d;
                    n += 1;
                }
            }
        }
        assert!(n > 100, "{n}");
        let d = sum / f64::from(n);
        assert!(d.x > 0.0 && d.y > 0.0 && d.z > 0.0, "{d}");
        // Paraxially the chief ray's slope is q / (s' ≈ film distance from H').
        let c = lens.system().cardinal_points();
        let s_image = lens.film_z_mm() - c.rear_principal_z_mm;
        assert!(
            (d.x / d.z - 4.0 / s_image).abs() < 0.02 * 4.0 / s_image,
            "{}",
            d.x / d.z
        );
    }
}
