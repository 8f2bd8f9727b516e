//! How much defocus and motion a built dataset holds: per item the largest |`coc.px`| and the
//! largest motion-vector length of `render.exr` (px), then their median and maximum over the
//! items and how many items move at all; and, where items have `oracle.exr`, the pooled ratio
//! `Σ(render − oracle)² / Σ(R.var1spp / spp)` (1 for independent sampling; docs/datasets.md
//! quotes these for `dof_pairs`).
//!
//!     cargo run --release -p camsim-lab --example dataset_effects -- DIR

use camsim::io::read_exr;

fn median(v: &mut [f32]) -> f32 {
    v.sort_by(f32::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .ok_or("usage: dataset_effects DIR")?;
    let mut items: Vec<_> = std::fs::read_dir(std::path::Path::new(&dir).join("items"))?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .collect();
    items.sort();
    let (mut coc, mut motion) = (Vec::new(), Vec::new());
    let (mut err2, mut var) = (0.0f64, 0.0f64);
    for item in &items {
        let img = read_exr(&item.join("render.exr"))?;
        if let Ok(oracle) = read_exr(&item.join("oracle.exr")) {
            let entry: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(item.join("item.json"))?)?;
            let spp = entry["spp"].as_f64().ok_or("item.json: no spp")?;
            for c in ["R", "G", "B"] {
                let (got, mean) = (img.channel(c)?, oracle.channel(c)?);
                let var1 = oracle.channel(&format!("{c}.var1spp"))?;
                for ((g, m), v) in got.iter().zip(mean).zip(var1) {
                    err2 += f64::from(g - m).powi(2);
                    var += f64::from(*v) / spp;
                }
            }
        }
        let c = img
            .channel("coc.px")?
            .iter()
            .fold(0.0f32, |m, v| m.max(v.abs()));
        let (u, v) = (img.channel("forward.u")?, img.channel("forward.v")?);
        let m = u.iter().zip(v).fold(0.0f32, |m, (a, b)| m.max(a.hypot(*b)));
        coc.push(c);
        motion.push(m);
    }
    let moving = motion.iter().filter(|m| **m >= 1.0).count();
    let max = |v: &[f32]| v.iter().fold(0.0f32, |m, x| m.max(*x));
    println!("{} items", items.len());
    println!(
        "max |coc.px| per item: median {:.2} px, largest {:.2} px",
        median(&mut coc.clone()),
        max(&coc)
    );
    println!(
        "max motion per item: median {:.2} px, largest {:.2} px; {moving} items move ≥ 1 px",
        median(&mut motion.clone()),
        max(&motion)
    );
    if var > 0.0 {
        println!(
            "pooled Σ(render − oracle)² / Σ(var1spp/spp) = {:.3}",
            err2 / var
        );
    }
    Ok(())
}
