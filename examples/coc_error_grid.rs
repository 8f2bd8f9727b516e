//! Prints the seed CoC variant's relative error against the ray-confirmed formula over a grid of
//! focal lengths, f-numbers, focus distances (in focal lengths) and object depths.
//!
//! `cargo run --example coc_error_grid`

use camsim::optics::ThinLens;

fn main() {
    println!("| S1/f | S2/S1 | seed/true | rel. error |");
    println!("|---:|---:|---:|---:|");
    let mut worst: f64 = 0.0;
    for s1_over_f in [2.0, 3.0, 4.0, 10.0, 40.0, 400.0] {
        for s2_over_s1 in [0.6, 0.9, 1.1, 2.0, 10.0, 1000.0] {
            // The ratio depends only on S1/f and S2/S1 (f and N cancel); check with two lenses.
            let ratios: Vec<f64> = [(0.024, 1.4), (0.2, 16.0)]
                .iter()
                .map(|&(f, n)| {
                    let lens = ThinLens::from_f_number(f, n, s1_over_f * f).unwrap();
                    let depth = s2_over_s1 * s1_over_f * f;
                    lens.seed_variant_coc_m(depth) / lens.coc_diameter_m(depth)
                })
                .collect();
            assert!((ratios[0] - ratios[1]).abs() < 1e-12);
            let err = (ratios[0] - 1.0).abs();
            worst = worst.max(err);
            println!(
                "| {s1_over_f} | {s2_over_s1} | {:.4} | {:.2}% |",
                ratios[0],
                100.0 * err
            );
        }
    }
    println!("\nworst relative error: {:.2}%", 100.0 * worst);
}
