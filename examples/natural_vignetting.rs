//! The exact natural fall-off of a thin lens's circular aperture beside cos⁴: the table in
//! `papers/vignetting.md` §2.3. Run: `cargo run --example natural_vignetting`.

use camsim::optics::vignetting::{relative_illumination_cos4, relative_illumination_exact};

fn main() {
    let angles = [5.0f64, 10.0, 20.0, 30.0, 40.0, 50.0];
    print!("| working f-number | ρ = R/v |");
    for a in angles {
        print!(" {a}°: exact / cos⁴ |");
    }
    println!();
    println!("|---|---|{}", "---|".repeat(angles.len()));
    for n in [1.0f64, 1.4, 2.0, 4.0, 8.0] {
        let rho = 0.5 / n;
        print!("| f/{n} | {rho:.4} |");
        for a in angles {
            let tau = a.to_radians().tan();
            let (e, c) = (
                relative_illumination_exact(tau, rho),
                relative_illumination_cos4(tau),
            );
            print!(" {e:.4} / {c:.4} ({:+.2} %) |", 100.0 * (e / c - 1.0));
        }
        println!();
    }
}
