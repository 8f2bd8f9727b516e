//! The distorted and per-channel film mapping (`camera.distortion`, `camera.chromatic`): a film
//! point goes through the distortion's inverse to its ideal point, then (per channel) through the
//! lateral magnification, and the thin-lens ray of that ideal point is aimed at the channel's
//! focus distance. See `papers/lens-distortion.md` §5–6.

use super::{Camera, Ray, RayD};
use crate::optics::{DistortionError, FocusSurface};
use glam::{DVec2, DVec3, Vec2};

/// The rays of one camera sample under a remapped film mapping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum SampleRays {
    /// The film point has no ideal point (beyond the distortion's fold): no light.
    Dark,
    /// One ray for every channel.
    One(Ray),
    /// One ray per channel (R, G, B), from chromatic aberration.
    PerChannel([Ray; 3]),
}

impl Camera {
    /// Whether distortion or chromatic aberration remaps the film (the renderer then takes the
    /// f64 scalar path).
    #[must_use]
    pub(crate) fn has_film_remap(&self) -> bool {
        self.desc.distortion.is_some() || self.desc.chromatic.is_some() || self.is_dispersed()
    }

    /// Whether a real lens traces each channel at its own wavelength (`camera.lens_dispersion`).
    fn is_dispersed(&self) -> bool {
        self.desc
            .lens_system
            .as_ref()
            .is_some_and(|r| r.is_dispersed())
    }

    /// Focal length in pixels, `f_px = d / pitch`: OpenCV's `fx = fy`.
    #[must_use]
    pub(crate) fn focal_length_px(&self) -> f64 {
        self.sensor_distance_m / self.pixel_pitch_m
    }

    /// Normalised image coordinates (OpenCV's: `x` right, `y` **down**, dimensionless) of film
    /// point `film_px`: `((u − W/2)/f_px, (v − H/2)/f_px)`.
    #[must_use]
    pub(crate) fn normalised_from_film_px(&self, film_px: DVec2) -> DVec2 {
        (film_px - self.image_centre_px()) / self.focal_length_px()
    }

    /// Film point (pixels) of normalised image coordinates `n`: `f_px·n + (W/2, H/2)`.
    #[must_use]
    pub(crate) fn film_px_from_normalised(&self, n: DVec2) -> DVec2 {
        n * self.focal_length_px() + self.image_centre_px()
    }

    fn image_centre_px(&self) -> DVec2 {
        0.5 * DVec2::new(
            f64::from(self.desc.width_px),
            f64::from(self.desc.height_px),
        )
    }

    /// The ideal (undistorted) film point whose chief ray the lens images at `film_px`: the
    /// distortion's inverse (`film_px` itself without distortion).
    pub fn ideal_film_px(&self, film_px: DVec2) -> Result<DVec2, DistortionError> {
        match &self.desc.distortion {
            None => Ok(film_px),
            Some(d) => {
                let n = d.undistort(self.normalised_from_film_px(film_px))?;
                Ok(self.film_px_from_normalised(n))
            }
        }
    }

    /// Where the lens images the ideal film point `ideal_px` (the distortion's forward map;
    /// `ideal_px` itself without distortion).
    pub(crate) fn distorted_film_px(&self, ideal_px: DVec2) -> Result<DVec2, DistortionError> {
        match &self.desc.distortion {
            None => Ok(ideal_px),
            Some(d) => {
                let n = d.distort(self.normalised_from_film_px(ideal_px))?;
                Ok(self.film_px_from_normalised(n))
            }
        }
    }

    /// Where channel `c`'s chief ray images camera point `p` (`None`: behind the lens or beyond
    /// the fold): the ideal point scaled by `m_c` about the image centre, then distorted
    /// (`papers/lens-distortion.md` §6). Without chromatic aberration, [`Camera::film_from_camera`].
    #[must_use]
    pub(crate) fn channel_film_from_camera(&self, p: DVec3, channel: usize) -> Option<DVec2> {
        let (_, m) = self.channel_focus_m(Some(channel));
        self.film_from_camera(DVec3::new(m * p.x, m * p.y, p.z))
    }

    /// Per-channel `(focus distance S1_c, lateral magnification m_c)`; the design lens's
    /// `(S1, 1)` for `channel = None` or without chromatic aberration.
    #[must_use]
    pub(crate) fn channel_focus_m(&self, channel: Option<usize>) -> (f64, f64) {
        match (&self.desc.chromatic, channel) {
            (Some(ch), Some(c)) => (ch.focus_distance_m()[c], ch.magnification()[c]),
            _ => (self.desc.lens.focus_distance_m(), 1.0),
        }
    }

    /// The f64 ray of film point `film_px` under distortion and, for `Some(channel)`, that
    /// channel's focus and magnification. Weight 0 where the film point has no ideal point.
    #[must_use]
    pub(crate) fn remapped_ray_f64(
        &self,
        film_px: DVec2,
        lens_u: DVec2,
        time_u: f64,
        channel: Option<usize>,
    ) -> RayD {
        let time_s = self.time_at_row_s(time_u, film_px.y);
        let Ok(ideal) = self.ideal_film_px(film_px) else {
            return RayD {
                origin: self.desc.frame.position_m(),
                direction: self.desc.frame.forward(),
                time_s,
                weight: 0.0,
            };
        };
        let (s1, m) = self.channel_focus_m(channel);
        let centre = self.image_centre_px();
        let film = centre + (ideal - centre) / m;
        let q = self.film_point_camera(film);
        let p = match self.desc.focus_surface {
            FocusSurface::Plane => q * (s1 / q.z),
            FocusSurface::Sphere => q.normalize() * s1,
        };
        let l = self.lens_point_m(lens_u);
        let lens_cam = DVec3::new(l.x, l.y, 0.0);
        let weight = if self.desc.vignetting {
            (q.z / q.length()).powi(4)
        } else {
            1.0
        };
        let weight = self.vignetted_weight(weight, p, l);
        RayD {
            origin: self.desc.frame.position_m() + self.world_from_camera_dir(lens_cam),
            direction: self.world_from_camera_dir(p - lens_cam).normalize(),
            time_s,
            weight,
        }
    }

    /// The renderer's rays of one sample under a remapped film mapping (f64 geometry rounded to
    /// f32 at the end).
    #[must_use]
    pub(crate) fn remapped_sample_rays(
        &self,
        film_px: Vec2,
        lens_u: Vec2,
        time_u: f32,
    ) -> SampleRays {
        let (film, lens, t) = (film_px.as_dvec2(), lens_u.as_dvec2(), f64::from(time_u));
        if let Some(real) = self.desc.lens_system.as_deref() {
            let ray = |c| to_f32(self.real_lens_channel_ray(real, film, lens, t, Some(c)));
            return per_channel([ray(0), ray(1), ray(2)]);
        }
        let ray = |channel| to_f32(self.remapped_ray_f64(film, lens, t, channel));
        if self.desc.chromatic.is_some() {
            per_channel([ray(Some(0)), ray(Some(1)), ray(Some(2))])
        } else {
            let r = ray(None);
            if r.weight == 0.0 {
                SampleRays::Dark
            } else {
                SampleRays::One(r)
            }
        }
    }
}

/// Three channels' rays, or [`SampleRays::Dark`] when every one is blocked.
fn per_channel(rays: [Ray; 3]) -> SampleRays {
    if rays.iter().all(|r| r.weight == 0.0) {
        SampleRays::Dark
    } else {
        SampleRays::PerChannel(rays)
    }
}

fn to_f32(r: RayD) -> Ray {
    Ray {
        origin: r.origin.as_vec3().into(),
        direction: r.direction.as_vec3().into(),
        time_s: r.time_s as f32,
        weight: r.weight as f32,
    }
}
