//! `oracle.exr`'s `R.var` (the variance of the item's spp-sample mean) is written only where it is
//! true: for the independent sampler, where it is `R.var1spp / spp`. A Sobol mean is far less
//! noisy than that (issue 26: the example dataset's pooled ratio was 0.18), so a Sobol item's
//! oracle has `R.var1spp` only.
//!
//! The statistic is the pooled ratio `Σ(render − oracle)² / Σ(R.var1spp / spp)` over every entry
//! with a variance: 1 in expectation for independent samples.

use camsim::io::read_exr;
use camsim_lab::dataset::{BuildOptions, BuildProgress, DatasetSpec, build};
use std::path::{Path, PathBuf};

struct Quiet;
impl BuildProgress for Quiet {}

/// 12 items of `dof_pairs`' kind (generator layers, checkers, motion) at 24×16 px and 16 spp.
fn spec(sampler: &str) -> String {
    format!(
        r#"{{
  "format_version": 1, "name": "variance-{sampler}", "seed": 31, "items": 12,
  "base_scene": {{
    "camera": {{"resolution_px": [24, 16], "sensor_width_mm": 24, "focal_length_mm": 50,
      "f_number": 2, "focus_distance_m": 2,
      "aperture": {{"shape": "polygon", "blades": 6, "rotation_deg": 0}},
      "shutter": {{"open_s": 0, "close_s": 0.02}}}},
    "background": [0.02, 0.02, 0.03],
    "render": {{"spp": 16, "sampler": "{sampler}"}}}},
  "random": {{"camera.f_number": {{"log_uniform": [1.4, 2.8]}}}},
  "generator": {{"layers": [1, 3], "depth_over_focus": [0.6, 1.7], "size_over_view": [0.2, 0.6],
    "radiance": [0.05, 1], "checker_probability": 0.5, "checker_cell_over_size": [0.15, 0.4]}},
  "outputs": {{"oracle": true, "oracle_tolerance": 1e-3, "pinhole": false, "defocus": false}}
}}"#
    )
}

/// Pooled ratio and its standard error under independent sampling (`√(2Σv²)/Σv`, the normal
/// approximation of each squared error's variance), and whether any oracle had `R.var`.
fn pooled_ratio(dir: &Path) -> (f64, f64, bool) {
    let (mut err2, mut var, mut var2, mut has_var) = (0.0, 0.0, 0.0, false);
    for e in std::fs::read_dir(dir.join("items")).unwrap() {
        let item = e.unwrap().path();
        let render = read_exr(&item.join("render.exr")).unwrap();
        let oracle = read_exr(&item.join("oracle.exr")).unwrap();
        has_var |= oracle.channel("R.var").is_ok();
        let spp = 16.0;
        let got = render.rgb(["R", "G", "B"]).unwrap();
        let mean = oracle.rgb(["R", "G", "B"]).unwrap();
        let var1 = oracle.rgb(["R.var1spp", "G.var1spp", "B.var1spp"]).unwrap();
        for i in 0..got.len() {
            for c in 0..3 {
                let v = var1[i][c] / spp;
                if v > 0.0 {
                    err2 += (got[i][c] - mean[i][c]).powi(2);
                    var += v;
                    var2 += v * v;
                }
            }
        }
    }
    (err2 / var, (2.0 * var2).sqrt() / var, has_var)
}

fn build_with(sampler: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "camsim_oracle_variance_{}_{sampler}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    let spec = DatasetSpec::from_json_str(&spec(sampler), Path::new(".")).unwrap();
    let report = build(spec, &dir, &BuildOptions::default(), &Quiet).unwrap();
    assert!(report.shard_complete(), "{report:?}");
    dir
}

#[test]
fn oracle_mean_variance_is_written_only_for_the_independent_sampler() {
    let dir = build_with("independent");
    let (ratio, se, has_var) = pooled_ratio(&dir);
    assert!(has_var, "an independent item's oracle has R.var");
    // Fixed seeds; the band is 5 standard errors.
    assert!(
        (ratio - 1.0).abs() < 5.0 * se,
        "independent: pooled ratio {ratio:.3} ± {se:.3}, expected 1"
    );
    std::fs::remove_dir_all(&dir).unwrap();

    // Power twin: Sobol's squared errors are far below var1spp/spp, so writing it as R.var
    // would overstate the noise; the oracle leaves it out.
    let dir = build_with("sobol");
    let (ratio, se, has_var) = pooled_ratio(&dir);
    assert!(!has_var, "a Sobol item's oracle must not claim R.var");
    assert!(
        ratio < 1.0 - 5.0 * se,
        "sobol: pooled ratio {ratio:.3} ± {se:.3} is not below 1"
    );
    println!("sobol pooled ratio {ratio:.3} ± {se:.3}");
    std::fs::remove_dir_all(&dir).unwrap();
}
