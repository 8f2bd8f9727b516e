//! The thin-lens camera: sensor, lens, aperture, shutter and pose, and the rays it generates.
//!
//! # Conventions (tested as a table in `src/camera/camera_tests.rs`)
//! - World: right-handed, metres. `forward = normalize(look_at − position)`,
//!   `right = normalize(forward × up)`, `image_up = right × forward`.
//! - Camera space ("camera_from_world"): `x` = right, `y` = image up, `z` = forward (depth).
//! - Film coordinates are continuous pixel coordinates `(px, py)`: `px ∈ [0, width)` left to
//!   right, `py ∈ [0, height)` top to bottom; pixel `(i, j)` covers `[i, i+1) × [j, j+1)`.
//!   With the default pose (origin, look_at +z, up +y), `right = −x`: world +x is on the image's
//!   left half, as in Mitsuba 3.
//! - The sensor is modelled by its upright virtual image in front of the lens at distance `d`
//!   (`Framing::sensor_distance_m`): film point `(px, py)` sits at camera-space
//!   `((px/W − ½)·w, (½ − py/H)·h, d)` with `w × h` the sensor size. The chief ray through the
//!   lens centre passes through it (identical to a pinhole at the lens centre).
//! - Lens-plane points are `(x, y)` in camera space at `z = 0`, drawn by the aperture's exact
//!   bijective map (`Aperture::map_uniform`) and scaled by the aperture radius `A/2`.
//! - A ray from lens point `L` aims at the point `P` where the chief ray meets the focus surface:
//!   plane `z = S1` (default) or sphere `|P| = S1` (shader shortcut). Weight 1, or `cos⁴θ` with
//!   `θ` the chief ray's angle to the axis when vignetting is on.
//! - Time: the shutter's inverse CDF of the time sample; t = 0 without a shutter.
//!
//! Derivations: `papers/renderer-conventions.md`. Four rays at a time: `camera/rays4.rs`.

mod rays4;

pub(crate) use rays4::{Rays, V3};
#[cfg(test)]
pub(crate) use rays4::{Rays4, V3x4};

mod desc;
mod frame;
mod real_lens;
#[cfg(test)]
mod real_lens_dispersion_tests;
mod remap;
mod vignette;

pub use desc::{CameraDesc, Sensor};
pub use frame::{CameraFrame, CameraFrameError};
pub use real_lens::RealLens;
pub(crate) use remap::SampleRays;

use crate::optics::{FocusSurface, ThinLens};
use crate::sampling::aperture::{Aperture, ShapeSpec};
use crate::sampling::shutter::Shutter;
use glam::{DVec2, DVec3, Vec2, Vec3A};

/// A ray in f32 world space: `origin + s·direction` (unit direction), at `time_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    /// Origin on the lens, world metres.
    pub origin: Vec3A,
    /// Unit direction.
    pub direction: Vec3A,
    /// Time, seconds.
    pub(crate) time_s: f32,
    /// Radiance weight (1, or cos⁴θ with vignetting).
    pub weight: f32,
}

/// A ray in f64 world space (for tests and oracles).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayD {
    /// Origin on the lens, world metres.
    pub origin: DVec3,
    /// Unit direction.
    pub direction: DVec3,
    /// Time, seconds.
    pub(crate) time_s: f64,
    /// Radiance weight.
    pub weight: f64,
}

/// A thin-lens camera built from a validated [`CameraDesc`].
#[derive(Debug, Clone)]
pub struct Camera {
    desc: CameraDesc,
    sensor_distance_m: f64,
    /// Metres per pixel on the virtual sensor.
    pixel_pitch_m: f64,
    fast: FastCamera,
}

/// The f32 constants of the hot path (shared with the packet rays in `rays4.rs`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct FastCamera {
    pub(crate) origin: Vec3A,
    pub(crate) right: Vec3A,
    pub(crate) up: Vec3A,
    pub(crate) forward: Vec3A,
    pub(crate) half_w_px: f32,
    pub(crate) half_h_px: f32,
    /// Focus-plane metres per pixel: `pitch · S1 / d`.
    pub(crate) focus_pitch_m: f32,
    pub(crate) sensor_pitch_over_d: f32,
    pub(crate) focus_m: f32,
    pub(crate) lens_radius_m: f32,
    pub(crate) sphere: bool,
    pub(crate) vignetting: bool,
    /// Unsqueezed circle: use the f32 concentric map ([`concentric_disk_f32`]).
    pub(crate) round_aperture: bool,
}

/// `(cos, sin)` of `φ = (π/4)·t` for `t ∈ [−1, 1]`, by Taylor polynomials to degree 8/9
/// (truncation error < 4e-9 there, below f32 rounding).
#[inline]
fn cos_sin_quarter_pi(t: f32) -> (f32, f32) {
    let x = std::f32::consts::FRAC_PI_4 * t;
    let x2 = x * x;
    let cos = 1.0 + x2 * (-0.5 + x2 * (1.0 / 24.0 + x2 * (-1.0 / 720.0 + x2 * (1.0 / 40320.0))));
    let sin = x
        * (1.0
            + x2 * (-1.0 / 6.0
                + x2 * (1.0 / 120.0 + x2 * (-1.0 / 5040.0 + x2 * (1.0 / 362_880.0)))));
    (cos, sin)
}

/// The image row (0 = top) that contains film height `film_y_px`; negative heights give row 0.
#[must_use]
#[inline]
pub(crate) fn film_row(film_y_px: f64) -> u32 {
    // `as` saturates: NaN and negatives give 0, huge values u32::MAX (clamped by the caller).
    film_y_px.floor() as u32
}

/// Shirley–Chiu concentric map `[0,1)² → unit disk` in f32, the same map as
/// `sampling::aperture::ConcentricDisk` (tested equal to 1e-6), without trigonometric calls:
/// the map's angle is always `(π/4)·t` or `π/2 − (π/4)·t` with `|t| ≤ 1`.
#[inline]
#[must_use]
pub(crate) fn concentric_disk_f32(u: Vec2) -> Vec2 {
    let a = 2.0 * u - Vec2::ONE;
    if a.x == 0.0 && a.y == 0.0 {
        return Vec2::ZERO;
    }
    if a.x.abs() > a.y.abs() {
        let (c, s) = cos_sin_quarter_pi(a.y / a.x);
        Vec2::new(a.x * c, a.x * s)
    } else {
        // θ = π/2 − (π/4)(a.x/a.y): cos θ = sin φ, sin θ = cos φ.
        let (c, s) = cos_sin_quarter_pi(a.x / a.y);
        Vec2::new(a.y * s, a.y * c)
    }
}

impl Camera {
    /// Build the camera. Its parts (lens, aperture, shutter, frame) are validated types, so this
    /// cannot fail.
    #[must_use]
    pub fn new(desc: &CameraDesc) -> Self {
        let f = &desc.frame;
        let (right, up, forward) = (f.right(), f.image_up(), f.forward());
        let d = desc.framing.sensor_distance_m(&desc.lens);
        let pitch = desc.sensor().pixel_pitch_m();
        let s1 = desc.lens.focus_distance_m();
        let fast = FastCamera {
            origin: f.position_m().as_vec3().into(),
            right: right.as_vec3().into(),
            up: up.as_vec3().into(),
            forward: forward.as_vec3().into(),
            half_w_px: 0.5 * desc.width_px as f32,
            half_h_px: 0.5 * desc.height_px as f32,
            focus_pitch_m: (pitch * s1 / d) as f32,
            sensor_pitch_over_d: (pitch / d) as f32,
            focus_m: s1 as f32,
            lens_radius_m: desc.lens.aperture_radius_m() as f32,
            sphere: desc.focus_surface == FocusSurface::Sphere,
            vignetting: desc.vignetting,
            round_aperture: desc.aperture.spec().shape == ShapeSpec::Circle
                && desc.aperture.squeeze() == 1.0,
        };
        Self {
            desc: desc.clone(),
            sensor_distance_m: d,
            pixel_pitch_m: pitch,
            fast,
        }
    }

    pub(crate) fn fast_constants(&self) -> &FastCamera {
        &self.fast
    }

    /// The description.
    #[must_use]
    pub fn desc(&self) -> &CameraDesc {
        &self.desc
    }
    /// The lens.
    #[must_use]
    pub fn lens(&self) -> &ThinLens {
        &self.desc.lens
    }
    /// The aperture (unit circumradius).
    #[must_use]
    pub fn aperture(&self) -> &Aperture {
        &self.desc.aperture
    }
    /// Image width, px.
    #[must_use]
    pub fn width_px(&self) -> u32 {
        self.desc.width_px
    }
    /// Image height, px.
    #[must_use]
    pub fn height_px(&self) -> u32 {
        self.desc.height_px
    }
    /// World-space `(right, image_up, forward)` unit vectors.
    #[must_use]
    pub fn basis(&self) -> (DVec3, DVec3, DVec3) {
        let f = &self.desc.frame;
        (f.right(), f.image_up(), f.forward())
    }
    /// The pose and its frame.
    #[must_use]
    pub fn frame(&self) -> &CameraFrame {
        &self.desc.frame
    }
    /// Lens-to-(virtual) sensor distance `d`, metres (framing-dependent).
    #[must_use]
    pub fn sensor_distance_m(&self) -> f64 {
        self.sensor_distance_m
    }
    /// Sensor metres per pixel.
    #[must_use]
    pub fn pixel_pitch_m(&self) -> f64 {
        self.pixel_pitch_m
    }
    /// The shutter, if any.
    #[must_use]
    pub fn shutter(&self) -> Option<&Shutter> {
        self.desc.shutter.as_ref()
    }

    /// Camera-space point of `world`: `(right·p, up·p, forward·p)` with `p = world − position`.
    #[must_use]
    pub fn camera_from_world(&self, world: DVec3) -> DVec3 {
        self.desc.frame.camera_from_world(world)
    }

    /// World-space direction of a camera-space vector.
    #[must_use]
    pub(crate) fn world_from_camera_dir(&self, v: DVec3) -> DVec3 {
        self.desc.frame.world_from_camera_dir(v)
    }

    /// Camera-space point on the virtual sensor for film coordinates `(px, py)`.
    #[must_use]
    pub fn film_point_camera(&self, film_px: DVec2) -> DVec3 {
        let q = self.desc.sensor().film_point_m(film_px.x, film_px.y);
        DVec3::new(q.x, q.y, self.sensor_distance_m)
    }

    /// Film coordinates where the chief ray of camera-space point `p` lands (pinhole
    /// projection through the lens centre); `None` behind the lens.
    #[must_use]
    pub fn film_from_camera(&self, p: DVec3) -> Option<DVec2> {
        if p.z <= 0.0 {
            return None;
        }
        let s = self.sensor_distance_m / p.z / self.pixel_pitch_m;
        let ideal = DVec2::new(
            p.x * s + 0.5 * f64::from(self.desc.width_px),
            0.5 * f64::from(self.desc.height_px) - p.y * s,
        );
        match &self.desc.distortion {
            None => Some(ideal),
            Some(_) => self.distorted_film_px(ideal).ok(),
        }
    }

    /// Where the chief ray through film point `film_px` meets the focus surface (camera space).
    #[must_use]
    pub fn focus_point_camera(&self, film_px: DVec2) -> DVec3 {
        let q = self.film_point_camera(film_px);
        let s1 = self.desc.lens.focus_distance_m();
        match self.desc.focus_surface {
            FocusSurface::Plane => q * (s1 / q.z),
            FocusSurface::Sphere => q.normalize() * s1,
        }
    }

    /// Lens-plane point (camera space, metres) for a uniform lens sample in `[0,1)²`.
    #[must_use]
    pub fn lens_point_m(&self, lens_u: DVec2) -> DVec2 {
        self.desc.aperture.map_uniform(lens_u) * self.desc.lens.aperture_radius_m()
    }

    /// Time, seconds, for a uniform time sample (the first-exposed row's time; see
    /// `Camera::time_at_row_s`).
    #[must_use]
    pub(crate) fn time_s(&self, time_u: f64) -> f64 {
        self.desc
            .shutter
            .as_ref()
            .map_or(0.0, |s| s.inverse_cdf(time_u))
    }

    /// Time, seconds, for a uniform time sample of a ray from film height `film_y_px` (pixels from
    /// the top): the shutter's inverse CDF plus, under a rolling shutter, the delay of the image
    /// row `floor(film_y_px)` that contains the film point.
    #[must_use]
    #[inline]
    pub(crate) fn time_at_row_s(&self, time_u: f64, film_y_px: f64) -> f64 {
        let t = self.time_s(time_u);
        match &self.desc.rolling {
            None => t,
            Some(r) => t + r.clamped_row_offset_s(film_row(film_y_px)),
        }
    }

    /// cos⁴ of the chief ray's angle to the axis at film point `film_px`.
    #[must_use]
    pub(crate) fn cos4(&self, film_px: DVec2) -> f64 {
        let q = self.film_point_camera(film_px);
        (q.z / q.length()).powi(4)
    }

    /// The exact (f64) thin-lens ray: film point, lens sample and time sample all in `[0,1)`
    /// units except `film_px` (pixel coordinates).
    #[must_use]
    pub fn generate_ray_f64(&self, film_px: DVec2, lens_u: DVec2, time_u: f64) -> RayD {
        if let Some(real) = &self.desc.lens_system {
            return self.real_lens_ray(real, film_px, lens_u, time_u);
        }
        if self.has_film_remap() {
            return self.remapped_ray_f64(film_px, lens_u, time_u, None);
        }
        let l = self.lens_point_m(lens_u);
        let lens_cam = DVec3::new(l.x, l.y, 0.0);
        let p = self.focus_point_camera(film_px);
        let dir = self.world_from_camera_dir(p - lens_cam).normalize();
        let weight = if self.desc.vignetting {
            self.cos4(film_px)
        } else {
            1.0
        };
        let weight = self.vignetted_weight(weight, p, l);
        RayD {
            origin: self.desc.frame.position_m() + self.world_from_camera_dir(lens_cam),
            direction: dir,
            time_s: self.time_at_row_s(time_u, film_px.y),
            weight,
        }
    }

    /// A ray through the real lens (`camera.lens_system`): traced from the film, weighted
    /// radiometrically (`RealLens::camera_ray`); `cos⁴` vignetting is part of that weight.
    fn real_lens_ray(&self, real: &RealLens, film_px: DVec2, lens_u: DVec2, time_u: f64) -> RayD {
        self.real_lens_channel_ray(real, film_px, lens_u, time_u, None)
    }

    /// [`Camera::real_lens_ray`] through channel `channel`'s system under dispersion
    /// (`camera.lens_dispersion`; `None`: the design system).
    pub(crate) fn real_lens_channel_ray(
        &self,
        real: &RealLens,
        film_px: DVec2,
        lens_u: DVec2,
        time_u: f64,
        channel: Option<usize>,
    ) -> RayD {
        let q = self.desc.sensor().film_point_m(film_px.x, film_px.y);
        let (o, d, weight) = real.channel_camera_ray(q, lens_u, channel);
        RayD {
            origin: self.desc.frame.position_m() + self.world_from_camera_dir(o),
            direction: self.world_from_camera_dir(d).normalize(),
            time_s: self.time_at_row_s(time_u, film_px.y),
            weight,
        }
    }

    /// The chief ray (through the lens centre) of a film point: the pinhole ray (through the
    /// ideal film point with distortion; weight 0 where the film point has none).
    #[must_use]
    pub fn chief_ray_f64(&self, film_px: DVec2) -> RayD {
        let ideal = self.ideal_film_px(film_px);
        let q = self.film_point_camera(*ideal.as_ref().unwrap_or(&film_px));
        RayD {
            origin: self.desc.frame.position_m(),
            direction: self.world_from_camera_dir(q).normalize(),
            time_s: self.desc.shutter_mid_s() + self.desc.row_time_offset_s(film_row(film_px.y)),
            weight: if ideal.is_ok() { 1.0 } else { 0.0 },
        }
    }

    /// The hot-path f32 ray. `film_px` in pixel coordinates; `lens_u`, `time_u` uniform in
    /// `[0,1)`. Same geometry as [`Camera::generate_ray_f64`], rounded to f32 after the aperture
    /// map.
    #[must_use]
    #[inline]
    pub fn generate_ray(&self, film_px: Vec2, lens_u: Vec2, time_u: f32) -> Ray {
        if let Some(real) = &self.desc.lens_system {
            let r = self.real_lens_ray(
                real,
                film_px.as_dvec2(),
                lens_u.as_dvec2(),
                f64::from(time_u),
            );
            return Ray {
                origin: r.origin.as_vec3().into(),
                direction: r.direction.as_vec3().into(),
                time_s: r.time_s as f32,
                weight: r.weight as f32,
            };
        }
        if self.has_vignetting_model() {
            let r = self.generate_ray_f64(film_px.as_dvec2(), lens_u.as_dvec2(), f64::from(time_u));
            return Ray {
                origin: r.origin.as_vec3().into(),
                direction: r.direction.as_vec3().into(),
                time_s: r.time_s as f32,
                weight: r.weight as f32,
            };
        }
        let c = &self.fast;
        let unit = if c.round_aperture {
            concentric_disk_f32(lens_u)
        } else {
            self.desc.aperture.map_uniform(lens_u.as_dvec2()).as_vec2()
        };
        let l = unit * c.lens_radius_m;
        let x = film_px.x - c.half_w_px;
        let y = c.half_h_px - film_px.y;
        let mut p = Vec3A::new(x * c.focus_pitch_m, y * c.focus_pitch_m, c.focus_m);
        if c.sphere {
            p = p.normalize() * c.focus_m;
        }
        let d_cam = p - Vec3A::new(l.x, l.y, 0.0);
        let dir = (c.right * d_cam.x + c.up * d_cam.y + c.forward * d_cam.z).normalize();
        let weight = if c.vignetting {
            let t = Vec2::new(x, y) * c.sensor_pitch_over_d;
            let cos2 = 1.0 / (1.0 + t.length_squared());
            cos2 * cos2
        } else {
            1.0
        };
        let time_s = match &self.desc.shutter {
            None => 0.0,
            Some(_) => self.time_at_row_s(f64::from(time_u), f64::from(film_px.y)) as f32,
        };
        Ray {
            origin: c.origin + c.right * l.x + c.up * l.y,
            direction: dir,
            time_s,
            weight,
        }
    }
}

#[cfg(test)]
mod camera_tests;
