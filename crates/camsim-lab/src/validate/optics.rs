//! Optics group: the ray-traced CoC against the crate's formula and against the seed's variant.
//! Deterministic (no sampling), so both are exact checks.

use super::{CheckKind, Outcome, Planned};
use camsim::optics::raytrace::measured_spread_m;
use camsim::optics::{Framing, ThinLens};
use glam::DVec2;

/// Plan the optics checks.
pub fn plan(plans: &mut Vec<Planned>) {
    plans.push(Planned::new(
        "optics",
        "coc/ray-traced-vs-crate-formula",
        CheckKind::Exact,
        |_| traced_errors().0,
    ));
    // Power twin of the above: the seed's formula must be refuted by the same tracing.
    plans.push(Planned::new(
        "optics",
        "coc/ray-traced-vs-seed-variant (power twin)",
        CheckKind::PowerTwin,
        |_| traced_errors().1,
    ));
}

/// CoC ray-trace check: the traced blur spread against `signed_coc_m` (must match) and against the
/// seed's variant (must not, near macro).
fn traced_errors() -> (Outcome, Outcome) {
    let rim: Vec<DVec2> = (0..64)
        .map(|k| {
            let phi = std::f64::consts::TAU * f64::from(k) / 64.0;
            DVec2::new(phi.cos(), phi.sin())
        })
        .collect();
    let mut worst_crate: f64 = 0.0;
    let mut worst_seed: f64 = 0.0;
    let mut count = 0;
    for f in [0.024, 0.05, 0.1, 0.2] {
        for n in [1.4, 4.0, 16.0] {
            for k in [2.0, 3.0, 10.0, 100.0] {
                let lens = ThinLens::from_f_number(f, n, k * f).expect("grid lens is valid");
                let points: Vec<DVec2> =
                    rim.iter().map(|p| *p * lens.aperture_radius_m()).collect();
                for d in [0.3, 0.9, 1.1, 3.0, 50.0] {
                    let depth = d * k * f;
                    if depth <= 1.05 * f {
                        continue; // inside the focal length the object has no real image
                    }
                    for framing in [Framing::Physical, Framing::FocalLength] {
                        let traced = measured_spread_m(
                            &lens,
                            framing,
                            DVec2::new(0.01, 0.005),
                            &points,
                            depth,
                        );
                        let scale =
                            framing.signed_coc_px(&lens, depth, 1.0, 1) / lens.signed_coc_m(depth);
                        let predicted = lens.coc_diameter_m(depth) * scale;
                        worst_crate = worst_crate.max((traced - predicted).abs() / traced);
                        if framing == Framing::Physical {
                            worst_seed = worst_seed
                                .max((traced - lens.seed_variant_coc_m(depth)).abs() / traced);
                        }
                        count += 1;
                    }
                }
            }
        }
    }
    (
        Outcome::Measured {
            error: worst_crate,
            tolerance: 1e-9,
            detail: format!(
                "worst relative error over {count} traced configurations (both framings)"
            ),
        },
        Outcome::Measured {
            error: worst_seed,
            tolerance: 0.4,
            detail: "worst relative error of the seed's formula; must EXCEED the threshold".into(),
        },
    )
}
