//! Value-stability pins: a change here is a value-breaking change for every stored reference
//! (renders, datasets, sample files) and must be called so in the changelog.

use camsim::sampling::aperture::{Aperture, ApertureSpec, ShapeSpec};
use glam::DVec2;

fn pinned(spec: ApertureSpec) -> Vec<DVec2> {
    let a = Aperture::new(&spec).unwrap();
    [
        DVec2::new(0.3, 0.7),
        DVec2::new(0.91, 0.05),
        DVec2::new(0.5, 0.5),
    ]
    .iter()
    .map(|&u| a.map_uniform(u))
    .collect()
}

#[test]
fn map_uniform_values_are_pinned() {
    let circle = pinned(ApertureSpec::default());
    let hexagon = pinned(ApertureSpec {
        shape: ShapeSpec::Polygon {
            blades: 6,
            rotation_deg: 0.0,
        },
        squeeze: 1.0,
    });
    let rounded = pinned(ApertureSpec {
        shape: ShapeSpec::Rounded {
            blades: 7,
            rotation_deg: 0.0,
            roundness: 0.5,
        },
        squeeze: 1.5,
    });
    let expect = [
        (
            "circle",
            circle,
            [
                (-0.28284271247461906, 0.28284271247461895),
                (0.5904531260914565, -0.6792386222004949),
                (0.0, 0.0),
            ],
        ),
        (
            "hexagon",
            hexagon,
            [
                (-0.17888543819998287, 0.7745966692414834),
                (0.3560723241140767, -0.5579986559123598),
                // The centre is a fan vertex; the triangle map leaves its rounding, not 0.
                (-1.850371707708594e-17, 7.401486830834377e-17),
            ],
        ),
        // (0.5, 0.5) is the apex of arc 3 (direction π) at half radius: −(a + s)/√2/1.5, with
        // y the rounding of cos/sin at π (3.7e-15, not 0).
        (
            "rounded",
            rounded,
            [
                (-0.16713305706239712, 0.7830379049289554),
                (0.11978372698465888, -0.11498200077601735),
                (-0.448062659106105, 3.710065812041063e-15),
            ],
        ),
    ];
    for (name, got, want) in expect {
        for (g, (x, y)) in got.iter().zip(want) {
            assert_eq!((g.x, g.y), (x, y), "{name}");
        }
    }
}
