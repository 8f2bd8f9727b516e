//! The oracle of a scene with chromatic aberration (`camera.chromatic`): one exact layered scene
//! per channel (`layered_channels_from_scene`), their images merged into one [`ExpectedImage`]
//! that carries each channel's exact law (`papers/lens-distortion.md` §7).
//!
//! The channels see different lenses, so the joint law of one sample's RGB depends on how a
//! renderer correlates its per-channel rays; the judge never uses it (its per-entry p-values and
//! per-channel χ² read one channel's marginal law, and it combines channels by Bonferroni). The
//! merged pixel law is therefore one coupling of the three exact marginals, the comonotone one
//! (quantile coupling): every channel's marginal is exact, and the pixel has at most
//! `n_R + n_G + n_B − 2` outcomes.

use super::convert::{NotLayered, layered_channels_from_scene, layered_from_scene};
use super::distorted::DistortedScene;
use super::image::{ErrorKind, ExpectedImage, PixelResult, Shortcuts, integrate_image_observed};
use super::judge::{ResolutionError, resolve_tolerance};
use super::layered::LayeredScene;
use crate::scene::Scene;
use std::collections::HashMap;

/// A scene in one of the oracle's exact classes: one layered scene, one per channel, or one seen
/// through Brown–Conrady distortion.
#[derive(Debug, Clone)]
pub enum ExactScene {
    /// Every channel sees one thin lens.
    Layered(Box<LayeredScene>),
    /// Chromatic aberration: channel `c` (R, G, B) sees scene `c`; only channel `c` of its image
    /// is meaningful.
    Channels(Box<[LayeredScene; 3]>),
    /// A static scene seen through Brown–Conrady distortion (`papers/lens-distortion.md` §8).
    Distorted(Box<DistortedScene>),
}

impl ExactScene {
    /// The exact class of `scene`, or why it is outside every one.
    pub fn from_scene(scene: &Scene) -> Result<Self, NotLayered> {
        if scene.camera.distortion.is_some() && scene.camera.chromatic.is_none() {
            Ok(Self::Distorted(Box::new(DistortedScene::from_scene(
                scene,
            )?)))
        } else if scene.camera.chromatic.is_some() {
            Ok(Self::Channels(Box::new(layered_channels_from_scene(
                scene,
            )?)))
        } else {
            layered_from_scene(scene).map(|s| Self::Layered(Box::new(s)))
        }
    }

    /// The single layered scene, when the channels share one undistorted lens.
    #[must_use]
    pub fn layered(&self) -> Option<&LayeredScene> {
        match self {
            Self::Layered(s) => Some(s),
            Self::Channels(_) | Self::Distorted(_) => None,
        }
    }

    /// The scene field that keeps it from being one thin lens (`camera.chromatic` or
    /// `camera.distortion`), for refusals; `None` for [`Self::Layered`].
    #[must_use]
    pub fn not_one_lens_field(&self) -> Option<&'static str> {
        match self {
            Self::Layered(_) => None,
            Self::Channels(_) => Some("camera.chromatic"),
            Self::Distorted(_) => Some("camera.distortion"),
        }
    }

    /// `[width, height]`, px.
    #[must_use]
    pub fn resolution_px(&self) -> [u32; 2] {
        self.scenes()[0].camera.resolution_px
    }

    /// Layers of the scene (one channel's; all channels have the same).
    #[must_use]
    pub(crate) fn layer_count(&self) -> usize {
        self.scenes()[0].layers.len()
    }

    fn scenes(&self) -> &[LayeredScene] {
        match self {
            Self::Layered(s) => std::slice::from_ref(s.as_ref()),
            Self::Channels(c) => c.as_slice(),
            Self::Distorted(d) => std::slice::from_ref(&d.scene),
        }
    }

    /// Layered scenes integrated: 1, or 3 (one per channel).
    #[must_use]
    pub fn scene_count(&self) -> usize {
        self.scenes().len()
    }

    /// The expected image at relative `tolerance`.
    #[must_use]
    pub(crate) fn integrate(&self, tolerance: f64, shortcuts: Shortcuts) -> ExpectedImage {
        self.integrate_observed(tolerance, shortcuts, &|_, _| {})
    }

    /// [`ExactScene::integrate`], calling `progress(done, total)` after each pixel of each
    /// channel's scene (`integrate_image_observed`).
    #[must_use]
    pub(crate) fn integrate_observed(
        &self,
        tolerance: f64,
        shortcuts: Shortcuts,
        progress: &(dyn Fn(u64, u64) + Sync),
    ) -> ExpectedImage {
        let one = |s: &LayeredScene| integrate_image_observed(s, tolerance, shortcuts, progress);
        match self {
            Self::Layered(s) => one(s),
            Self::Channels(c) => merge_channels(&c.each_ref().map(one)),
            Self::Distorted(d) => d.integrate_observed(tolerance, progress),
        }
    }

    /// The expected image for judging an `spp`-spp image
    /// ([`super::judge::integrate_resolved`]: tightened from `start_tolerance` until the
    /// oracle's error is negligible at `spp`).
    pub(crate) fn integrate_resolved(
        &self,
        start_tolerance: f64,
        spp: u32,
    ) -> Result<ExpectedImage, ResolutionError> {
        resolve_tolerance(start_tolerance, spp, |t| self.integrate(t, Shortcuts::On))
    }
}

/// Merge three expected images of one size: channel `c` of the result has exactly the law of
/// channel `c` of image `c`, coupled comonotonically per pixel (module docs). Per pixel the
/// law's error (total variation) is the largest of the three, put on the outcome that is the
/// smallest in every channel and on the one that is the largest, so that each channel's mean
/// error is still bounded by error × spread; the edge sensitivity is the largest, the error kind
/// the weakest, and `unconverged_pixels` the three images' sum (at most the pixel count).
#[must_use]
pub(crate) fn merge_channels(images: &[ExpectedImage; 3]) -> ExpectedImage {
    let [r, ..] = images;
    let mut colours: HashMap<[u64; 3], u32> = HashMap::new();
    let mut outcomes: Vec<[f64; 3]> = Vec::new();
    let laws = (0..r.mean.len())
        .map(|i| {
            let atoms = comonotone_atoms(&std::array::from_fn(|c| channel_law(&images[c], i, c)));
            let tv = images
                .iter()
                .map(|e| e.tv_error_estimate(i))
                .fold(0.0, f64::max);
            let last = atoms.len() - 1;
            // (id, probability, error), sorted by id as pixel laws are.
            let mut entries: Vec<(u32, f64, f64)> = atoms
                .iter()
                .enumerate()
                .map(|(j, (colour, p))| {
                    let id = *colours.entry(colour.map(f64::to_bits)).or_insert_with(|| {
                        outcomes.push(*colour);
                        (outcomes.len() - 1) as u32
                    });
                    let extremes = usize::from(j == 0) + usize::from(j == last);
                    (id, *p, tv * extremes as f64)
                })
                .collect();
            entries.sort_by_key(|e| e.0);
            PixelResult {
                ids: entries.iter().map(|e| e.0).collect(),
                probabilities: entries.iter().map(|e| e.1).collect(),
                errors: entries.iter().map(|e| e.2).collect(),
                edge_sensitivity_per_rad: images
                    .iter()
                    .map(|e| e.edge_sensitivity_per_rad[i])
                    .fold(0.0, f64::max),
                converged: true,
                error_kind: images
                    .iter()
                    .map(|e| e.error_kinds[i])
                    .fold(ErrorKind::Bound, weakest),
            }
        })
        .collect();
    let mut merged = ExpectedImage::from_pixel_laws(
        r.width,
        r.height,
        outcomes,
        laws,
        images.iter().map(|e| e.tolerance).fold(0.0, f64::max),
    );
    // A bound: a pixel unconverged in two channels counts twice.
    let unconverged: usize = images.iter().map(|e| e.unconverged_pixels).sum();
    merged.unconverged_pixels = unconverged.min(merged.mean.len());
    merged
}

/// Pixel `i`'s law of channel `c` of `e`: its distinct values ascending, with their
/// probabilities (values of probability 0 kept: a renderer can reach them).
fn channel_law(e: &ExpectedImage, i: usize, c: usize) -> Vec<(f64, f64)> {
    let law = e.pixel_law(i);
    let mut v: Vec<(f64, f64)> = law
        .ids
        .iter()
        .zip(law.probabilities)
        .map(|(&id, &p)| (e.outcomes[id as usize][c], p))
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v.dedup_by(|later, kept| {
        let same = later.0 == kept.0;
        if same {
            kept.1 += later.1;
        }
        same
    });
    v
}

/// The comonotone coupling of three laws (each ascending, non-empty): the atoms between the
/// union of their cumulative breakpoints, each with every channel's value at that quantile.
/// Zero-probability values get atoms of probability 0.
fn comonotone_atoms(laws: &[Vec<(f64, f64)>; 3]) -> Vec<([f64; 3], f64)> {
    let upper: [Vec<f64>; 3] = laws.each_ref().map(|l| {
        let mut acc = 0.0;
        let mut u: Vec<f64> = l
            .iter()
            .map(|&(_, p)| {
                acc += p;
                acc
            })
            .collect();
        *u.last_mut().expect("a law has a value") = 1.0;
        u
    });
    let mut j = [0usize; 3];
    let mut t = 0.0_f64;
    let mut atoms = Vec::new();
    loop {
        let next = (0..3).map(|c| upper[c][j[c]]).fold(f64::INFINITY, f64::min);
        atoms.push((
            std::array::from_fn(|c| laws[c][j[c]].0),
            (next - t).max(0.0),
        ));
        t = next;
        let mut moved = false;
        for c in 0..3 {
            if j[c] + 1 < laws[c].len() && upper[c][j[c]] <= next {
                j[c] += 1;
                moved = true;
            }
        }
        if !moved {
            return atoms;
        }
    }
}

/// The weaker of two error kinds: an estimate anywhere makes the pixel an estimate, and a loose
/// bound anywhere a loose bound (the judge widens by it instead of tightening for it).
fn weakest(a: ErrorKind, b: ErrorKind) -> ErrorKind {
    let strength = |k: ErrorKind| match k {
        ErrorKind::Estimate => 0,
        ErrorKind::LooseBound => 1,
        ErrorKind::MotionBound | ErrorKind::SphereBound => 2,
        ErrorKind::Bound => 3,
    };
    if strength(b) < strength(a) { b } else { a }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law(pairs: &[(f64, f64)]) -> Vec<(f64, f64)> {
        pairs.to_vec()
    }

    #[test]
    fn comonotone_atoms_keep_every_marginal_and_zero_values() {
        let laws = [
            law(&[(0.0, 0.25), (1.0, 0.75)]),
            law(&[(0.0, 0.5), (0.5, 0.0), (1.0, 0.5)]),
            law(&[(2.0, 1.0)]),
        ];
        let atoms = comonotone_atoms(&laws);
        for (c, l) in laws.iter().enumerate() {
            for &(v, p) in l {
                let got: f64 = atoms.iter().filter(|a| a.0[c] == v).map(|a| a.1).sum();
                assert!(
                    (got - p).abs() < 1e-15,
                    "channel {c} value {v}: {got} vs {p}"
                );
                assert!(atoms.iter().any(|a| a.0[c] == v), "value {v} kept");
            }
        }
        let total: f64 = atoms.iter().map(|a| a.1).sum();
        assert_eq!(total, 1.0);
        assert!(atoms.len() <= 2 + 3 + 1 - 2 + 1, "{atoms:?}");
        // Ascending in every channel at once: first is the minimum, last the maximum.
        assert_eq!(atoms[0].0, [0.0, 0.0, 2.0]);
        assert_eq!(atoms.last().unwrap().0, [1.0, 1.0, 2.0]);
    }

    #[test]
    fn weakest_kind_is_the_estimate_or_the_motion_bound() {
        use ErrorKind::{Bound, Estimate, LooseBound, MotionBound, SphereBound};
        assert_eq!(weakest(Bound, MotionBound), MotionBound);
        assert_eq!(weakest(MotionBound, Bound), MotionBound);
        assert_eq!(weakest(MotionBound, Estimate), Estimate);
        assert_eq!(weakest(Bound, Bound), Bound);
        // A loose bound is weaker than any tight one, whichever channel it is in.
        assert_eq!(weakest(SphereBound, LooseBound), LooseBound);
        assert_eq!(weakest(LooseBound, SphereBound), LooseBound);
        assert_eq!(weakest(LooseBound, Estimate), Estimate);
    }
}
