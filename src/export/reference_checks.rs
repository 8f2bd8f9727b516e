//! Checks of the stored Mitsuba artefacts that need no Python: the reference manifest's hashes and
//! the CoC equivalence table (`validation/coc_table.csv`), re-derived from camsim's optics.
//!
//! CoC tolerance: each measured diameter has a standard error from the spread of `batches`
//! independent renders, so (measured − predicted)/SE is Student-t with `batches − 1` degrees of
//! freedom; the critical value is the t quantile at a Šidák-corrected family α over every
//! comparison in the table. Used by `tests/mitsuba_coc_table.rs`, `tests/mitsuba_manifest.rs` and
//! `camsim validate`.

use crate::optics::{Framing, ThinLens};
use sha2::{Digest, Sha256};
use statrs::distribution::{ContinuousCDF, StudentsT};
use std::path::Path;

/// One row of the CoC table: a configuration and the two measured blur diameters.
#[derive(Debug, Clone, PartialEq)]
pub struct CocRow {
    pub framing: Framing,
    pub focal_length_mm: f64,
    pub f_number: f64,
    pub focus_m: f64,
    pub depth_m: f64,
    pub near_macro: bool,
    pub width_px: u32,
    pub sensor_width_mm: f64,
    /// `[(point, SE), (edge, SE)]`, px.
    pub measured: [(f64, f64); 2],
    /// The formula columns as stored: `[camsim, seed, shader]`, px.
    pub stored: [f64; 3],
}

/// Parse the CSV written by `validation/mitsuba/coc_table.py`.
pub fn parse_coc_csv(text: &str) -> Result<Vec<CocRow>, String> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().ok_or("empty CSV")?.split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .ok_or(format!("no column {name}"))
    };
    let mut rows = Vec::new();
    for (i, line) in lines.enumerate() {
        let v: Vec<&str> = line.split(',').collect();
        let num = |name: &str| -> Result<f64, String> {
            let c = col(name)?;
            v.get(c)
                .and_then(|s| s.parse().ok())
                .ok_or(format!("row {i}: bad {name}"))
        };
        let framing = match v.get(col("framing")?) {
            Some(&"physical") => Framing::Physical,
            Some(&"focal_length") => Framing::FocalLength,
            other => return Err(format!("row {i}: framing {other:?}")),
        };
        rows.push(CocRow {
            framing,
            focal_length_mm: num("focal_length_mm")?,
            f_number: num("f_number")?,
            focus_m: num("focus_m")?,
            depth_m: num("depth_m")?,
            near_macro: v.get(col("near_macro")?) == Some(&"True"),
            width_px: num("width_px")? as u32,
            sensor_width_mm: num("sensor_width_mm")?,
            measured: [
                (num("point_px")?, num("point_se_px")?),
                (num("edge_px")?, num("edge_se_px")?),
            ],
            stored: [num("camsim_px")?, num("seed_px")?, num("shader_px")?],
        });
    }
    Ok(rows)
}

/// `[camsim, seed variant, shader form]`, unsigned, px, for the row's lens with its aperture
/// diameter scaled by `aperture_scale` (1 for the true lens; ≠ 1 for power twins).
#[must_use]
pub fn coc_formulas_px(r: &CocRow, aperture_scale: f64) -> Option<[f64; 3]> {
    let f = r.focal_length_mm * 1e-3;
    let lens = ThinLens::new(f, aperture_scale * f / r.f_number, r.focus_m).ok()?;
    let w = r.sensor_width_mm * 1e-3;
    let px = f64::from(r.width_px) / w;
    let camsim = r
        .framing
        .signed_coc_px(&lens, r.depth_m, w, r.width_px)
        .abs();
    let seed = lens.seed_variant_coc_m(r.depth_m) * px;
    let shader = ThinLens::shader_coc(lens.shader_aperture_size_m(), r.depth_m, r.focus_m) * px;
    Some([camsim, seed, shader])
}

/// Student-t critical value for `comparisons` tests at family level `family_alpha`.
#[must_use]
pub fn critical_t(comparisons: usize, family_alpha: f64, batches: u32) -> f64 {
    let per_test = crate::stats::sidak::sidak(family_alpha, comparisons);
    StudentsT::new(0.0, 1.0, f64::from(batches) - 1.0)
        .map(|t| t.inverse_cdf(1.0 - per_test / 2.0))
        .unwrap_or(f64::INFINITY)
}

/// The verdict on one formula over the table.
#[derive(Debug, Clone, PartialEq)]
pub struct FormulaVerdict {
    /// Worst |relative error| against the point measurement.
    pub worst_rel_error: f64,
    /// Worst |t| = |pred − measured| / SE over both measurements.
    pub worst_t: f64,
    /// Comparisons where the formula differs from camsim's by more than 2 tolerances.
    pub distinguishable: usize,
    /// Of those, how many the measurement rejects (|t| above the critical value).
    pub rejected_where_distinguishable: usize,
}

/// Evaluate formula `k` (0 camsim, 1 seed, 2 shader) on every row.
#[must_use]
pub fn judge_formula(
    rows: &[CocRow],
    k: usize,
    t_crit: f64,
    aperture_scale: f64,
) -> FormulaVerdict {
    let mut v = FormulaVerdict {
        worst_rel_error: 0.0,
        worst_t: 0.0,
        distinguishable: 0,
        rejected_where_distinguishable: 0,
    };
    for r in rows {
        let (Some(f), Some(truth)) = (coc_formulas_px(r, aperture_scale), coc_formulas_px(r, 1.0))
        else {
            v.worst_t = f64::INFINITY;
            continue;
        };
        v.worst_rel_error = v.worst_rel_error.max((f[k] / r.measured[0].0 - 1.0).abs());
        for (value, se) in r.measured {
            let t = (f[k] - value).abs() / se;
            v.worst_t = v.worst_t.max(t);
            if (f[k] - truth[0]).abs() > 2.0 * t_crit * se {
                v.distinguishable += 1;
                if t > t_crit {
                    v.rejected_where_distinguishable += 1;
                }
            }
        }
    }
    v
}

fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Verify every sha256 in `data/mitsuba/manifest.json` under `repo_root`; returns the number of
/// files checked, or the first mismatch.
pub fn check_manifest(repo_root: &Path) -> Result<usize, String> {
    let path = repo_root.join("data/mitsuba/manifest.json");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let m: serde_json::Value = serde_json::from_str(&text).map_err(|e| e.to_string())?;
    let refs = m["references"]
        .as_object()
        .ok_or("manifest has no references")?;
    let mut checked = 0;
    for (name, r) in refs {
        for (file, hash) in [("exr", "exr_sha256"), ("scene", "scene_sha256")] {
            let rel = r[file].as_str().ok_or(format!("{name}: no {file}"))?;
            let bytes = std::fs::read(repo_root.join(rel)).map_err(|e| format!("{rel}: {e}"))?;
            if Some(sha256_hex(&bytes).as_str()) != r[hash].as_str() {
                return Err(format!(
                    "{name}: {rel} does not match its sha256 in the manifest"
                ));
            }
            checked += 1;
        }
    }
    Ok(checked)
}

/// sha256 of `bytes`, lowercase hex.
#[must_use]
pub fn sha256_of(bytes: &[u8]) -> String {
    sha256_hex(bytes)
}

/// camsim's render of a scene against a stored Mitsuba reference of the same scene.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceComparison {
    /// Fraction of pixels whose three channels all satisfy |z| ≤ `z_threshold`.
    pub pass_fraction: f64,
    /// Mean z² over pixel-channels whose variance exceeds the rounding floor. ≈ 1 when both
    /// variances are right (≤ 31/29 for Mitsuba's 32-batch variance); far above 1 for scenes
    /// dominated by rare hits on tiny emitters, where z is not Gaussian.
    pub mean_z2_noisy: f64,
    /// Šidák-corrected two-sided threshold at family α over all pixel-channels.
    pub z_threshold: f64,
}

/// Mitsuba's pass rule for render tests: at least this fraction of pixels within the threshold.
pub const PIXEL_PASS_FRACTION: f64 = 0.9975;

/// Render `scene_json` with camsim (independent sampler, `spp`, `seed`) and compare it per pixel
/// with the reference EXR (channels R, G, B and R.var, G.var, B.var = variance of its mean):
/// `z = (a − b)/√(var_a + var_b + floor²)`, `floor = 4e-6·max(|a|, |b|) + 1e-9` for f32
/// accumulation (Mitsuba's constant pixels sit ~1e-6 relative off with zero spread).
#[allow(clippy::needless_range_loop)] // pixel i indexes six planes and two images alike
pub fn compare_with_reference(
    scene_json: &str,
    reference_exr: &Path,
    spp: u32,
    seed: u64,
    family_alpha: f64,
) -> Result<ReferenceComparison, String> {
    use crate::render::{RenderOptions, render};
    use crate::scene::{SamplerKind, Scene};
    use statrs::distribution::Normal;
    let scene = Scene::from_json_str(scene_json).map_err(|e| e.to_string())?;
    let options = RenderOptions {
        spp: Some(spp),
        seed: Some(seed),
        sampler: Some(SamplerKind::Independent),
        threads: None,
        progress: false,
    };
    let ours = render(&scene, &options);
    let theirs = crate::io::read_exr(reference_exr).map_err(|e| e.to_string())?;
    if (ours.width as usize, ours.height as usize) != (theirs.width, theirs.height) {
        return Err(format!(
            "size {}x{} vs reference {}x{}",
            ours.width, ours.height, theirs.width, theirs.height
        ));
    }
    let n = theirs.width * theirs.height;
    let per_test = crate::stats::sidak::sidak(family_alpha, 3 * n);
    let z_threshold = Normal::new(0.0, 1.0)
        .map_err(|e| e.to_string())?
        .inverse_cdf(1.0 - per_test / 2.0);
    let mut planes = Vec::new();
    for ch in ["R", "G", "B", "R.var", "G.var", "B.var"] {
        planes.push(theirs.channel(ch).map_err(|e| e.to_string())?);
    }
    let (mut passed, mut z2, mut noisy) = (0usize, 0.0, 0usize);
    for i in 0..n {
        let mut ok = true;
        for c in 0..3 {
            let (a, va) = (f64::from(ours.rgb[i][c]), f64::from(ours.variance[i][c]));
            let (b, vb) = (f64::from(planes[c][i]), f64::from(planes[c + 3][i]));
            let floor = 4e-6 * a.abs().max(b.abs()) + 1e-9;
            let z = (a - b) / (va + vb + floor * floor).sqrt();
            if va + vb > floor * floor {
                z2 += z * z;
                noisy += 1;
            }
            ok &= z.abs() <= z_threshold;
        }
        passed += usize::from(ok);
    }
    Ok(ReferenceComparison {
        pass_fraction: passed as f64 / n as f64,
        mean_z2_noisy: z2 / noisy.max(1) as f64,
        z_threshold,
    })
}

/// The stored reference scenes (stems of `data/scenes/NAME.json` and `data/mitsuba/NAME.exr`).
pub const REFERENCE_SCENES: [&str; 4] = [
    "mitsuba_conventions",
    "mitsuba_checker",
    "mitsuba_dof_layers",
    "mitsuba_dof_mixed",
];

/// camsim's spp and seed when compared with the stored references.
pub const COMPARE_SPP: u32 = 1024;
pub const COMPARE_SEED: u64 = 20261214;
