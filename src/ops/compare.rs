//! The compare request: `camsim compare` and Python `compare`, two renders of one scene judged
//! against each other when no oracle exists ([`RenderPair`]).

use super::judge::named_in;
use super::{ALPHA_RANGE, DEFAULT_ALPHA, MAX_SPP, ParamError, check_range};
use crate::io::SampleType;
use crate::oracle::pair::{BoundedOptions, PairError, PairRounding, PairStatistic, RenderPair};
use crate::oracle::rounding::Accumulator;
use crate::oracle::{LayeredScene, Verdict};
use std::str::FromStr;

/// Compare two renders of one scene, each with the variance of its pixel mean.
#[derive(Debug, Clone, PartialEq)]
pub struct Compare {
    /// Samples per pixel of A, in [1, 2^20].
    pub spp_a: u32,
    /// Samples per pixel of B, in [1, 2^20].
    pub spp_b: u32,
    /// Family-wise significance level, in [1e-12, 0.5]; default 1e-4.
    pub alpha: f64,
    /// The statistic; default bounded (calibrated at every spp; needs the per-sample bound).
    pub statistic: PairStatistic,
    /// Upper bound on one camera sample's radiance, the images' units: one value (every channel)
    /// or R, G, B, each finite and > 0. Default: the scene's largest emission per channel.
    pub sample_max: Option<Vec<f64>>,
    /// A's variance comes from this many batch means, in [2, 2^20]; default: `spp_a`.
    pub batches_a: Option<u32>,
    /// B's variance comes from this many batch means, in [2, 2^20]; default: `spp_b`.
    pub batches_b: Option<u32>,
}

/// A render to compare.
#[derive(Debug, Clone, Copy)]
pub struct CompareImage<'a> {
    /// Width, px.
    pub width: u32,
    /// Height, px.
    pub height: u32,
    /// Row-major RGB, row 0 at the top.
    pub rgb: &'a [[f64; 3]],
    /// Its variance, if known (the bounded statistic works without).
    pub variance: Option<Variance<'a>>,
    /// Sample type of R, G, B.
    pub sample_types: [SampleType; 3],
    /// How the renderer summed each pixel's samples (the EXR's `camsim/accumulator`; default
    /// [`Accumulator::Unknown`], recursive f32): with the spp, the rounding slack of
    /// check-image's model ([`PairRounding`]).
    pub accumulator: Accumulator,
}

/// A render's per-pixel variance (row-major RGB, each ≥ 0, +∞ allowed).
#[derive(Debug, Clone, Copy)]
pub enum Variance<'a> {
    /// Of the pixel mean (a camsim render's `R.var`).
    OfMean(&'a [[f64; 3]]),
    /// Of one sample (`--var-a`, a camsim oracle's `R.var1spp`): divided by the spp.
    OneSample(&'a [[f64; 3]]),
}

/// The result of [`Compare`].
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Comparison {
    /// The verdict on A against B (serialised flat, without its z image). With the bounded
    /// statistic `channels[c]` holds the image-wide test: `statistic` = mean of A − B over the
    /// pixels, `dof` = pixels.
    #[serde(flatten)]
    pub verdict: Verdict,
    /// `bounded` or `normal`.
    pub statistic: &'static str,
    /// Mean z² over the entries with sampling noise: ≈ 1 when both variances are right.
    pub mean_z2_noisy: f64,
}

/// The statistic named `name` (`bounded`, `normal`).
impl FromStr for PairStatistic {
    type Err = ParamError;

    fn from_str(name: &str) -> Result<Self, ParamError> {
        named_in(
            "statistic",
            name,
            [Self::Bounded, Self::Normal],
            statistic_name,
        )
    }
}

fn statistic_name(s: PairStatistic) -> &'static str {
    match s {
        PairStatistic::Bounded => "bounded",
        PairStatistic::Normal => "normal",
    }
}

impl Compare {
    /// The request for renders of `spp_a` and `spp_b` samples per pixel, every other field at its
    /// default.
    #[must_use]
    pub fn new(spp_a: u32, spp_b: u32) -> Self {
        Self {
            spp_a,
            spp_b,
            alpha: DEFAULT_ALPHA,
            statistic: PairStatistic::Bounded,
            sample_max: None,
            batches_a: None,
            batches_b: None,
        }
    }

    /// Whether the judge needs the scene: only for the bounded statistic without `sample_max`
    /// (front-ends load a scene only then).
    #[must_use]
    pub fn needs_scene(&self) -> bool {
        self.statistic == PairStatistic::Bounded && self.sample_max.is_none()
    }

    /// Check the fields that need no image (spp, alpha, batches, the bound's values), so a
    /// front-end can refuse bad flags before reading files. [`Compare::judge`] checks them again.
    pub fn validate(&self) -> Result<(), ParamError> {
        let spp = [spp("spp_a", self.spp_a)?, spp("spp_b", self.spp_b)?];
        check_range("alpha", self.alpha, ALPHA_RANGE)?;
        if self.statistic == PairStatistic::Bounded {
            self.samples(spp)?;
            self.sample_max.as_deref().map(sample_max).transpose()?;
        }
        Ok(())
    }

    /// Validate and judge `a` against `b`; `scene` supplies the per-sample bound when
    /// [`Compare::needs_scene`].
    pub fn judge(
        &self,
        a: &CompareImage<'_>,
        b: &CompareImage<'_>,
        scene: Option<&LayeredScene>,
    ) -> Result<Comparison, ParamError> {
        let spp = [spp("spp_a", self.spp_a)?, spp("spp_b", self.spp_b)?];
        let alpha = check_range("alpha", self.alpha, ALPHA_RANGE)?;
        let bounded = match self.statistic {
            PairStatistic::Bounded => Some(self.bounded_options(spp, scene)?),
            PairStatistic::Normal => None,
        };
        if [b.width, b.height] != [a.width, a.height] {
            return Err(ParamError::new(
                "b",
                format!("{}x{} px (the size of a)", a.width, a.height),
                format!("{}x{} px", b.width, b.height),
            ));
        }
        let va = self.variance_of_mean("var_a", a, spp[0])?;
        let vb = self.variance_of_mean("var_b", b, spp[1])?;
        let rounding = PairRounding {
            spp,
            sample_types: [a.sample_types, b.sample_types],
            accumulators: [a.accumulator, b.accumulator],
        };
        let pair = RenderPair::new(a.width, a.rgb, &va, b.rgb, &vb)
            .map_err(|e| ParamError::new("a", "an image of width x height RGB pixels", e))?
            .with_rounding(rounding);
        let pv = match bounded {
            Some(o) => pair.judge_bounded(alpha, &o).map_err(|e| {
                ParamError::new("sample_max", "≥ every pixel mean of both images", e)
            })?,
            None => pair.judge_normal_checked(alpha).map_err(|e| {
                ParamError::new("statistic", "bounded for images with infinite variances", e)
            })?,
        };
        Ok(Comparison {
            verdict: pv.verdict,
            statistic: statistic_name(pv.statistic),
            mean_z2_noisy: pv.mean_z2_noisy,
        })
    }

    fn bounded_options(
        &self,
        spp: [u32; 2],
        scene: Option<&LayeredScene>,
    ) -> Result<BoundedOptions, ParamError> {
        let samples = self.samples(spp)?;
        let sample_max = match (&self.sample_max, scene) {
            (Some(v), _) => sample_max(v)?,
            (None, Some(scene)) => scene.max_radiance_rgb(),
            (None, None) => {
                return Err(ParamError::new(
                    "sample_max",
                    "given (one number or R,G,B), or a layered scene given, with the bounded \
                     statistic (or statistic normal, approximate)",
                    "neither",
                ));
            }
        };
        Ok(BoundedOptions::new(samples, sample_max))
    }

    fn samples(&self, spp: [u32; 2]) -> Result<[u32; 2], ParamError> {
        Ok([
            batches("batches_a", self.batches_a, spp[0])?,
            batches("batches_b", self.batches_b, spp[1])?,
        ])
    }

    /// The variance of each pixel mean; +∞ (unknown) for the bounded statistic when not given.
    fn variance_of_mean(
        &self,
        field: &'static str,
        image: &CompareImage<'_>,
        spp: u32,
    ) -> Result<Vec<[f64; 3]>, ParamError> {
        let (plane, divisor) = match image.variance {
            Some(Variance::OfMean(v)) => (v, 1.0),
            Some(Variance::OneSample(v)) => (v, f64::from(spp)),
            None if self.statistic == PairStatistic::Bounded => {
                return Ok(vec![[f64::INFINITY; 3]; image.rgb.len()]);
            }
            None => {
                return Err(ParamError::new(
                    field,
                    "given with statistic normal (or the image's R.var or R.var1spp channels)",
                    "none",
                ));
            }
        };
        if plane.len() != image.rgb.len() {
            return Err(ParamError::new(
                field,
                format!(
                    "{}x{} px (the size of its image)",
                    image.width, image.height
                ),
                format!("{} pixels", plane.len()),
            ));
        }
        if let Some(bad) = plane.iter().flatten().find(|x| x.is_nan() || **x < 0.0) {
            return Err(ParamError::new(field, "≥ 0 everywhere (a variance)", bad));
        }
        // Dividing by 1 keeps a mean's variance bit for bit.
        Ok(plane.iter().map(|p| p.map(|x| x / divisor)).collect())
    }
}

fn sample_max(values: &[f64]) -> Result<[f64; 3], ParamError> {
    BoundedOptions::sample_max_from("sample_max", values).map_err(|e| {
        let allowed = match e {
            PairError::BadOptions(_) => "one number or R,G,B, each finite and > 0".into(),
            other => other.to_string(),
        };
        ParamError::new("sample_max", allowed, format!("{values:?}"))
    })
}

fn spp(field: &'static str, spp: u32) -> Result<u32, ParamError> {
    if (1..=MAX_SPP).contains(&spp) {
        Ok(spp)
    } else {
        Err(ParamError::new(field, format!("in 1..={MAX_SPP}"), spp))
    }
}

fn batches(field: &'static str, batches: Option<u32>, spp: u32) -> Result<u32, ParamError> {
    match batches {
        None => Ok(spp),
        Some(k) if (2..=MAX_SPP).contains(&k) => Ok(k),
        Some(k) => Err(ParamError::new(field, format!("in 2..={MAX_SPP}"), k)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image<'a>(rgb: &'a [[f64; 3]], variance: Option<Variance<'a>>) -> CompareImage<'a> {
        CompareImage {
            width: 2,
            height: 1,
            rgb,
            variance,
            sample_types: [SampleType::F32; 3],
            accumulator: Accumulator::Unknown,
        }
    }

    #[test]
    fn every_bad_field_is_named() {
        let rgb = [[0.5; 3]; 2];
        let neg = [[-1.0; 3]; 2];
        let (a, b) = (image(&rgb, None), image(&rgb, None));
        let ok = Compare {
            sample_max: Some(vec![1.0]),
            ..Compare::new(16, 16)
        };
        assert!(ok.judge(&a, &b, None).unwrap().verdict.passed);
        let cases = [
            (
                Compare {
                    spp_a: 0,
                    ..ok.clone()
                },
                "spp_a",
            ),
            (
                Compare {
                    spp_b: MAX_SPP + 1,
                    ..ok.clone()
                },
                "spp_b",
            ),
            (
                Compare {
                    alpha: 0.9,
                    ..ok.clone()
                },
                "alpha",
            ),
            (
                Compare {
                    batches_a: Some(1),
                    ..ok.clone()
                },
                "batches_a",
            ),
            (
                Compare {
                    batches_b: Some(MAX_SPP + 1),
                    ..ok.clone()
                },
                "batches_b",
            ),
            (
                Compare {
                    sample_max: Some(vec![1.0, 2.0]),
                    ..ok.clone()
                },
                "sample_max",
            ),
            (
                Compare {
                    sample_max: Some(vec![0.0]),
                    ..ok.clone()
                },
                "sample_max",
            ),
            (
                Compare {
                    sample_max: Some(vec![0.1]),
                    ..ok.clone()
                },
                "sample_max",
            ),
            (
                Compare {
                    sample_max: None,
                    ..ok.clone()
                },
                "sample_max",
            ),
            (
                Compare {
                    statistic: PairStatistic::Normal,
                    ..ok.clone()
                },
                "var_a",
            ),
        ];
        for (req, field) in cases {
            assert_eq!(req.judge(&a, &b, None).unwrap_err().field, field, "{req:?}");
        }
        let bad_var = image(&rgb, Some(Variance::OneSample(&neg)));
        assert_eq!(ok.judge(&bad_var, &b, None).unwrap_err().field, "var_a");
        let narrow = CompareImage {
            width: 1,
            height: 2,
            ..b
        };
        assert_eq!(ok.judge(&a, &narrow, None).unwrap_err().field, "b");
        assert_eq!("t".parse::<PairStatistic>().unwrap_err().field, "statistic");
        assert!(!ok.needs_scene() && Compare::new(1, 1).needs_scene());
    }
}
