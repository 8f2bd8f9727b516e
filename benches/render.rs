//! Camera samples per second on the standard depth-of-field scene (`data/scenes/bench_dof.json`:
//! 256×256 px, emission only, thin lens with a circular aperture, two checkerboard rectangles
//! and two small spheres). Criterion measures a 16-spp render per iteration; the full 1024-spp
//! figure comes from `camsim render data/scenes/bench_dof.json --stats --quiet`.

use camsim::render::{RenderOptions, render};
use camsim::scene::Scene;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

fn bench_dof(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/scenes/bench_dof.json");
    let scene = Scene::load(std::path::Path::new(path)).expect("bench scene is valid");
    let spp = 16;
    let samples = u64::from(scene.camera.width_px) * u64::from(scene.camera.height_px) * spp;
    let mut group = c.benchmark_group("bench_dof");
    group.throughput(Throughput::Elements(samples));
    group.sample_size(10);
    let options = RenderOptions {
        spp: Some(spp as u32),
        ..Default::default()
    };
    group.bench_function("render_16spp_all_threads", |b| {
        b.iter(|| black_box(render(black_box(&scene), &options)))
    });
    group.finish();
}

criterion_group!(benches, bench_dof);
criterion_main!(benches);
