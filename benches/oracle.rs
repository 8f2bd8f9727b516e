//! Criterion benchmarks of the exact oracle (issue 13 §4; speed is measured here and by
//! `camsim oracle --stats`, never in tests): pixels per second of `integrate_image` at the default
//! tolerance (1e-6) on 128×96 copies of
//! - `oracle_occlusion` (static: a red card before a defocused checkerboard, pentagonal iris),
//! - `oracle_motion_box` (moving: a square moving 1.5 m/s during a 20 ms box shutter),
//!
//! with the shortcuts on (the default) and off ([`Shortcuts::Off`]: every piece integrated), on
//! all threads. Before-and-after figures: `validation/bench/results.md`.

use camsim::oracle::{
    convert::layered_from_scene,
    image::{Shortcuts, integrate_image_with},
    layered::LayeredScene,
};
use camsim::scene::Scene;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;

const TOLERANCE: f64 = 1e-6;

fn load(name: &str, resolution_px: [u32; 2]) -> LayeredScene {
    let path = format!("{}/data/scenes/{name}.json", env!("CARGO_MANIFEST_DIR"));
    let scene = Scene::load(Path::new(&path)).expect("bench scene is valid");
    let mut s = layered_from_scene(&scene).expect("bench scene is layered");
    // Neither scene has a rolling shutter, whose rows would follow the resolution.
    s.camera.resolution_px = resolution_px;
    s
}

fn bench_oracle(c: &mut Criterion) {
    let mut group = c.benchmark_group("oracle");
    group.sample_size(10);
    let res = [128, 96];
    group.throughput(Throughput::Elements(u64::from(res[0] * res[1])));
    for name in ["oracle_occlusion", "oracle_motion_box"] {
        let s = load(name, res);
        group.bench_function(format!("{name}_128x96"), |b| {
            b.iter(|| {
                black_box(integrate_image_with(
                    black_box(&s),
                    TOLERANCE,
                    Shortcuts::On,
                ))
            })
        });
    }
    // The shortcuts' own share: the static scene in full (the moving one takes minutes).
    let s = load("oracle_occlusion", res);
    group.bench_function("oracle_occlusion_128x96_no_shortcuts", |b| {
        b.iter(|| {
            black_box(integrate_image_with(
                black_box(&s),
                TOLERANCE,
                Shortcuts::Off,
            ))
        })
    });
    group.finish();
}

criterion_group!(benches, bench_oracle);
criterion_main!(benches);
