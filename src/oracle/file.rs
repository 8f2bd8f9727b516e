//! The oracle's EXR (`camsim oracle --out`, `check-image --expected`): everything the judge needs,
//! so that an image can be judged without integrating the scene again.
//!
//! Channels (float32, rows top to bottom, `docs/oracle.md` lists them):
//! - `R`, `G`, `B`: expected pixel value; `R.var1spp`, `G.var1spp`, `B.var1spp`: one-sample
//!   variance (for people and `camsim compare`);
//! - per outcome `k` (0-based, colours in the header): `p<k>.hi`, `p<k>.lo` with
//!   `p_k = hi + lo` (f64 probability split into two f32, 48 significant bits), `p<k>.err` its
//!   error estimate;
//! - `reach<j>`: bit `b` set when outcome `24·j + b` is reachable from the pixel (f32 holds 24-bit
//!   integers exactly), including reachable outcomes of probability 0;
//! - `edge_sensitivity`: the pixel's bound on samples near an edge per radian of ray error;
//! - `error_kind`: what the pixel's `p<k>.err` are ([`ErrorKind`] by its code: 0 estimate,
//!   1 bound, 2 motion bound, 3 sphere bound, 4 loose bound). Absent in older files: then every
//!   pixel reads as a bound when `camsim.oracle.estimated_error_pixels` is 0, else as an estimate.
//!
//! Header text attributes: `camsim.oracle.format` (`1`), `camsim.oracle.tolerance`,
//! `camsim.oracle.scene_sha256` (the SHA-256 of the scene's canonical JSON, as in render sidecars;
//! not the file's bytes), `camsim.oracle.outcomes`
//! (JSON array of `[r, g, b]`, full f64 precision), `camsim.oracle.unconverged_pixels`.

use super::image::{ErrorKind, ExpectedImage};
use crate::io::{ExrHeader, IoError, read_exr, write_exr_channels};
use std::collections::BTreeMap;
use std::path::Path;

/// Format version written to `camsim.oracle.format`.
pub(crate) const FORMAT_VERSION: &str = "1";

/// Header keys.
pub(crate) const KEY_FORMAT: &str = "camsim.oracle.format";
/// The oracle tolerance.
pub(crate) const KEY_TOLERANCE: &str = "camsim.oracle.tolerance";
/// The SHA-256 of the scene's canonical JSON ([`crate::io::scene_sha256`]).
pub(crate) const KEY_SCENE_SHA256: &str = "camsim.oracle.scene_sha256";
/// The outcome colours.
pub(crate) const KEY_OUTCOMES: &str = "camsim.oracle.outcomes";
/// The number of unconverged pixels.
pub(crate) const KEY_UNCONVERGED: &str = "camsim.oracle.unconverged_pixels";
/// Attribute: pixels whose stored errors are quadrature estimates, not proven bounds (absent in
/// older files: then every pixel counts).
pub(crate) const KEY_ESTIMATED: &str = "camsim.oracle.estimated_error_pixels";

/// The smallest f32 at least `x` (non-negative, finite).
fn f32_at_least(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) < x { f.next_up() } else { f }
}

const BITS: usize = 24;

/// The channel holding each pixel's [`ErrorKind`].
pub(crate) const ERROR_KIND_CHANNEL: &str = "error_kind";

/// The kinds in the order of their codes in [`ERROR_KIND_CHANNEL`].
const KINDS: [ErrorKind; 5] = [
    ErrorKind::Estimate,
    ErrorKind::Bound,
    ErrorKind::MotionBound,
    ErrorKind::SphereBound,
    ErrorKind::LooseBound,
];

/// The code of `kind` in [`ERROR_KIND_CHANNEL`] (its index in `KINDS`, exact in f32).
#[must_use]
pub(crate) fn kind_code(kind: ErrorKind) -> f32 {
    KINDS.iter().position(|&k| k == kind).unwrap_or(0) as f32
}

/// The kind of a stored code, if it is one.
fn kind_of_code(code: f32) -> Option<ErrorKind> {
    KINDS
        .iter()
        .enumerate()
        .find(|(i, _)| *i as f32 == code)
        .map(|(_, &k)| k)
}

/// What an oracle EXR says about its provenance.
#[derive(Debug, Clone, PartialEq)]
pub struct ExpectedMeta {
    /// SHA-256 (hex) of the scene it was computed for.
    pub scene_sha256: String,
    /// The tolerance it was integrated to.
    pub tolerance: f64,
}

/// Write `e` (computed for the scene with hash `scene_sha256`) to `path`, atomically.
pub fn write_expected_exr(
    path: &Path,
    e: &ExpectedImage,
    scene_sha256: &str,
) -> Result<(), IoError> {
    let n = e.mean.len();
    let k = e.outcomes.len();
    let mut names: Vec<String> = Vec::new();
    let mut planes: Vec<Vec<f32>> = Vec::new();
    for (c, name) in ["R", "G", "B"].iter().enumerate() {
        names.push((*name).to_string());
        planes.push(e.mean.iter().map(|m| m[c] as f32).collect());
    }
    for (c, name) in ["R", "G", "B"].iter().enumerate() {
        names.push(format!("{name}.var1spp"));
        planes.push(e.variance_1spp.iter().map(|v| v[c] as f32).collect());
    }
    let mut hi = vec![vec![0.0_f32; n]; k];
    let mut lo = vec![vec![0.0_f32; n]; k];
    let mut err = vec![vec![0.0_f32; n]; k];
    let words = k.div_ceil(BITS);
    let mut reach = vec![vec![0u32; n]; words];
    for i in 0..n {
        let law = e.pixel_law(i);
        for ((&id, &p), &pe) in law.ids.iter().zip(law.probabilities).zip(law.errors) {
            let id = id as usize;
            let h = p as f32;
            hi[id][i] = h;
            let l = (p - f64::from(h)) as f32;
            lo[id][i] = l;
            // A bound stays a bound: the 48-bit split's residue added, rounded up to f32.
            let stored = pe + (p - f64::from(h) - f64::from(l)).abs();
            err[id][i] = f32_at_least(stored);
            reach[id / BITS][i] |= 1 << (id % BITS);
        }
    }
    for id in 0..k {
        names.push(format!("p{id}.hi"));
        planes.push(std::mem::take(&mut hi[id]));
        names.push(format!("p{id}.lo"));
        planes.push(std::mem::take(&mut lo[id]));
        names.push(format!("p{id}.err"));
        planes.push(std::mem::take(&mut err[id]));
    }
    for (j, w) in reach.into_iter().enumerate() {
        names.push(format!("reach{j}"));
        planes.push(w.into_iter().map(|b| b as f32).collect());
    }
    names.push("edge_sensitivity".into());
    planes.push(
        e.edge_sensitivity_per_rad
            .iter()
            .map(|&g| g as f32)
            .collect(),
    );
    names.push(ERROR_KIND_CHANNEL.into());
    planes.push(e.error_kinds.iter().map(|&k| kind_code(k)).collect());
    let outcomes = serde_json::to_string(&e.outcomes).expect("finite colours serialise");
    let text: BTreeMap<String, String> = [
        (KEY_FORMAT, FORMAT_VERSION.to_string()),
        (KEY_TOLERANCE, format!("{:e}", e.tolerance)),
        (KEY_SCENE_SHA256, scene_sha256.to_string()),
        (KEY_OUTCOMES, outcomes),
        (KEY_UNCONVERGED, e.unconverged_pixels.to_string()),
        (KEY_ESTIMATED, e.estimated_error_pixels.to_string()),
    ]
    .into_iter()
    .map(|(a, b)| (a.to_string(), b))
    .collect();
    let header = ExrHeader {
        software: Some(format!("camsim {}", env!("CARGO_PKG_VERSION"))),
        text,
        ..ExrHeader::default()
    };
    let channels: Vec<(&str, Vec<f32>)> = names.iter().map(String::as_str).zip(planes).collect();
    write_exr_channels(path, e.width as usize, e.height as usize, channels, &header)
}

/// Read an oracle EXR written by [`write_expected_exr`].
pub fn read_expected_exr(path: &Path) -> Result<(ExpectedImage, ExpectedMeta), IoError> {
    let img = read_exr(path)?;
    let fmt = |message: String| IoError::Format {
        path: path.display().to_string(),
        message,
    };
    let attr = |key: &str| {
        img.text_attributes.get(key).ok_or_else(|| {
            fmt(format!(
                "no `{key}` attribute: not an oracle EXR of this camsim (write one with `camsim oracle --out`)"
            ))
        })
    };
    if attr(KEY_FORMAT)? != FORMAT_VERSION {
        return Err(fmt(format!(
            "oracle EXR format {} is not the supported {FORMAT_VERSION}",
            attr(KEY_FORMAT)?
        )));
    }
    let tolerance: f64 = attr(KEY_TOLERANCE)?
        .parse()
        .map_err(|e| fmt(format!("{KEY_TOLERANCE}: {e}")))?;
    let outcomes: Vec<[f64; 3]> = serde_json::from_str(attr(KEY_OUTCOMES)?)
        .map_err(|e| fmt(format!("{KEY_OUTCOMES}: {e}")))?;
    let unconverged: usize = attr(KEY_UNCONVERGED)?
        .parse()
        .map_err(|e| fmt(format!("{KEY_UNCONVERGED}: {e}")))?;
    let n = img.width * img.height;
    let k = outcomes.len();
    let plane = |name: &str| img.channel(name);
    let mut hi = Vec::with_capacity(k);
    let mut lo = Vec::with_capacity(k);
    let mut err = Vec::with_capacity(k);
    for id in 0..k {
        hi.push(plane(&format!("p{id}.hi"))?);
        lo.push(plane(&format!("p{id}.lo"))?);
        err.push(plane(&format!("p{id}.err"))?);
    }
    let reach: Vec<&[f32]> = (0..k.div_ceil(BITS))
        .map(|j| plane(&format!("reach{j}")))
        .collect::<Result<_, _>>()?;
    let edge = plane("edge_sensitivity")?;
    let kinds = stored_kinds(&img, n)?;
    let laws = (0..n)
        .map(|i| {
            let mut r = super::image::PixelResult {
                ids: Vec::new(),
                probabilities: Vec::new(),
                errors: Vec::new(),
                edge_sensitivity_per_rad: f64::from(edge[i]),
                converged: true,
                error_kind: kinds[i],
            };
            for id in 0..k {
                let word = reach[id / BITS][i] as u32;
                if word >> (id % BITS) & 1 == 1 {
                    r.ids.push(id as u32);
                    r.probabilities
                        .push(f64::from(hi[id][i]) + f64::from(lo[id][i]));
                    r.errors.push(f64::from(err[id][i]));
                }
            }
            r
        })
        .collect();
    let mut e = ExpectedImage::from_pixel_laws(
        img.width as u32,
        img.height as u32,
        outcomes,
        laws,
        tolerance,
    );
    e.unconverged_pixels = unconverged;
    Ok((
        e,
        ExpectedMeta {
            scene_sha256: attr(KEY_SCENE_SHA256)?.clone(),
            tolerance,
        },
    ))
}

/// Each pixel's [`ErrorKind`]: the `error_kind` channel, or for files written before it (which
/// record only how many pixels are estimates) a bound everywhere when none is, else an estimate
/// everywhere (the conservative reading: `--unproven-pixels skip` then skips every pixel).
fn stored_kinds(img: &crate::io::ExrImage, n: usize) -> Result<Vec<ErrorKind>, IoError> {
    let fmt = |message: String| IoError::Format {
        path: img.path.clone(),
        message,
    };
    if img.channels.contains_key(ERROR_KIND_CHANNEL) {
        return img
            .channel(ERROR_KIND_CHANNEL)?
            .iter()
            .map(|&c| {
                kind_of_code(c).ok_or_else(|| {
                    fmt(format!(
                        "channel `{ERROR_KIND_CHANNEL}` holds {c}, not a kind code 0..{}",
                        KINDS.len() - 1
                    ))
                })
            })
            .collect();
    }
    let estimated: usize = match img.text_attributes.get(KEY_ESTIMATED) {
        Some(v) => v
            .parse()
            .map_err(|err| fmt(format!("{KEY_ESTIMATED}: {err}")))?,
        None => n,
    };
    let legacy = if estimated == 0 {
        ErrorKind::Bound
    } else {
        ErrorKind::Estimate
    };
    Ok(vec![legacy; n])
}
