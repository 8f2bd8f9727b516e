//! The rendered image: planar f32 channels with their names, and the metadata of how it was
//! made. The bottom floor: `io` writes it, `render` fills it, `oracle` judges it; it imports
//! nothing of theirs.

use serde::{Deserialize, Serialize};

/// A rendered image: planar f32 channels, row-major, row 0 at the top.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    /// Width, px.
    pub width: u32,
    /// Height, px.
    pub height: u32,
    /// Mean radiance per pixel, linear RGB.
    pub rgb: Vec<[f32; 3]>,
    /// Variance of the pixel mean (the one-sample variance over spp), per channel; +∞ if spp = 1
    /// or unknown ([`Image::from_rgb`]).
    pub variance_of_mean: Vec<[f32; 3]>,
    /// Camera-space axial depth of the chief ray's hit (pixel centre, shutter mid), metres; +∞ on a miss.
    pub depth_z_m: Vec<f32>,
    /// Distance along that chief ray, metres; +∞ on a miss.
    pub distance_m: Vec<f32>,
    /// Screen motion of the hit point over the whole open shutter, px, +u right; 0 on a miss.
    pub motion_u_px: Vec<f32>,
    /// Same, +v down.
    pub motion_v_px: Vec<f32>,
    /// Signed CoC at `depth_z_m`, px (+ behind focus); the limit at infinity on a miss.
    pub coc_px: Vec<f32>,
    /// With `camera.chromatic`: the same per channel (R, G, B), each channel's own lens and
    /// lateral magnification (`coc.R.px`, `coc.G.px`, `coc.B.px`); `None` otherwise.
    pub coc_rgb_px: Option<Vec<[f32; 3]>>,
    /// What produced it.
    pub meta: ImageMeta,
}

/// Render metadata carried into file headers and sidecars.
#[derive(Debug, Clone, PartialEq)]
pub struct ImageMeta {
    /// Samples per pixel.
    pub spp: u32,
    /// Seed.
    pub seed: u64,
    /// Sampler.
    pub sampler: SamplerKind,
    /// Focus distance, metres.
    pub focus_distance_m: f64,
    /// f-number.
    pub f_number: f64,
    /// Exposure (shutter open) duration, seconds.
    pub exposure_s: f64,
    /// Focal length, metres.
    pub focal_length_m: f64,
    /// Wall-clock render time, seconds (not part of the image's identity).
    pub render_time_s: f64,
}

impl Image {
    /// The RGB plane widened to f64, as the judges take it.
    #[must_use]
    pub fn rgb_f64(&self) -> Vec<[f64; 3]> {
        self.rgb.iter().map(|p| p.map(f64::from)).collect()
    }

    /// An image with RGB only (`rgb.len() == width·height`, row-major from the top): variance +∞
    /// (unknown), depth and distance +∞ (no hit recorded), motion and CoC 0, and `meta` zero
    /// except spp = 1.
    #[must_use]
    pub fn from_rgb(width: u32, height: u32, rgb: Vec<[f32; 3]>) -> Self {
        let n = rgb.len();
        debug_assert_eq!(n, width as usize * height as usize);
        Self {
            width,
            height,
            rgb,
            variance_of_mean: vec![[f32::INFINITY; 3]; n],
            depth_z_m: vec![f32::INFINITY; n],
            distance_m: vec![f32::INFINITY; n],
            motion_u_px: vec![0.0; n],
            motion_v_px: vec![0.0; n],
            coc_px: vec![0.0; n],
            coc_rgb_px: None,
            meta: ImageMeta {
                spp: 1,
                seed: 0,
                sampler: SamplerKind::Independent,
                focus_distance_m: 0.0,
                f_number: 0.0,
                exposure_s: 0.0,
                focal_length_m: 0.0,
                render_time_s: 0.0,
            },
        }
    }
    /// The planes by their EXR channel names (`io::exr_io` module docs), in file order: `R G B`,
    /// `R.var G.var B.var` (variance of the mean), `Z`, `distance.T`, `forward.u`, `forward.v`,
    /// `coc.px`, and with chromatic aberration `coc.R.px`, `coc.G.px`, `coc.B.px`.
    #[must_use]
    pub fn planes(&self) -> Vec<(&'static str, Vec<f32>)> {
        let channel = |src: &[[f32; 3]], c: usize| src.iter().map(|p| p[c]).collect();
        let per_channel = self.coc_rgb_px.iter().flat_map(|coc| {
            ["coc.R.px", "coc.G.px", "coc.B.px"]
                .into_iter()
                .enumerate()
                .map(move |(c, name)| (name, channel(coc, c)))
        });
        let mut planes = vec![
            ("R", channel(&self.rgb, 0)),
            ("G", channel(&self.rgb, 1)),
            ("B", channel(&self.rgb, 2)),
            ("R.var", channel(&self.variance_of_mean, 0)),
            ("G.var", channel(&self.variance_of_mean, 1)),
            ("B.var", channel(&self.variance_of_mean, 2)),
            ("Z", self.depth_z_m.clone()),
            ("distance.T", self.distance_m.clone()),
            ("forward.u", self.motion_u_px.clone()),
            ("forward.v", self.motion_v_px.clone()),
            ("coc.px", self.coc_px.clone()),
        ];
        planes.extend(per_channel);
        planes
    }
    /// Index of pixel `(x, y)`.
    #[must_use]
    pub fn index(&self, x: u32, y: u32) -> usize {
        (y * self.width + x) as usize
    }
    /// Camera samples traced.
    #[must_use]
    pub fn samples(&self) -> u64 {
        u64::from(self.width) * u64::from(self.height) * u64::from(self.meta.spp)
    }
}

/// Which sample generator feeds the film, lens and time dimensions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SamplerKind {
    /// Independent uniform numbers from a counter-based hash of (seed, pixel, sample, dimension).
    #[default]
    Independent,
    /// Jittered strata: each 2-D pair (film, lens) is stratified on a √spp × √spp grid (rounded
    /// down, remainder independent), strata shuffled independently per pair.
    Stratified,
    /// Owen-scrambled Sobol (Burley 2020): film × lens as one 4-D point (stratified jointly),
    /// time a separately scrambled van der Corput sequence, each light pair its own seed.
    Sobol,
}

impl SamplerKind {
    /// The name used in files and the CLI.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            SamplerKind::Independent => "independent",
            SamplerKind::Stratified => "stratified",
            SamplerKind::Sobol => "sobol",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Image;

    #[test]
    fn an_rgb_only_image_has_unknown_variance_and_no_hits() {
        let img = Image::from_rgb(2, 1, vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]);
        assert_eq!(img.variance_of_mean, vec![[f32::INFINITY; 3]; 2]);
        assert_eq!(img.depth_z_m, vec![f32::INFINITY; 2]);
        assert_eq!(img.coc_px, vec![0.0; 2]);
        assert_eq!(img.meta.spp, 1);
        assert_eq!(img.samples(), 2);
    }

    #[test]
    fn planes_are_named_as_the_exr_channels_in_file_order() {
        let img = Image::from_rgb(2, 1, vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]);
        let planes = img.planes();
        let names: Vec<&str> = planes.iter().map(|p| p.0).collect();
        assert_eq!(
            names,
            [
                "R",
                "G",
                "B",
                "R.var",
                "G.var",
                "B.var",
                "Z",
                "distance.T",
                "forward.u",
                "forward.v",
                "coc.px"
            ]
        );
        assert_eq!(planes[1].1, vec![2.0, 5.0]);
        assert_eq!(planes[5].1, vec![f32::INFINITY; 2]);
    }
}
