//! Criterion benchmarks of the renderer (speed is measured here and by `camsim render --stats`,
//! never in tests):
//! - `bench_dof`: camera samples per second on `data/scenes/bench_dof.json` (256×256 px, emission
//!   only, circular thin lens, two checkerboard rectangles, two small spheres), 16 spp per
//!   iteration; the full 1024-spp figure comes from `camsim render … --stats --quiet`;
//! - `suite`: every scene of `data/scenes/bench/` at 4 spp, 2 threads (the side-by-side with
//!   Mitsuba is `validation/bench/bench_mitsuba.sh --suite`);
//! - `simd`: `layers` and `spheres_disks` at 16 spp, 2 threads, with the widest lanes
//!   (`Simd::Auto`: 16 on a CPU with AVX-512F and DQ), 8 AVX2 lanes (`Simd::Avx2`) and the 4-lane
//!   baseline (`Simd::Baseline`): the packet width's speed-up (the images are bitwise equal,
//!   `tests/render_simd.rs`);
//! - `bvh`: `many_spheres` (1280 spheres) with the tree and with the flat loop, 64×64 px crop of
//!   the work (1 spp), the tree's speed-up;
//! - `fixed_cost`: what a render costs besides sampling: the EXR, PNG preview and sidecar
//!   writes of a 256×256 image, and scene set-up (1 spp on 1×1 px).

use camsim::io::{write_exr, write_png_preview};
use camsim::render::{RenderOptions, Simd, render, render_flat};
use camsim::scene::Scene;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;

fn load(rel: &str) -> Scene {
    let path = format!("{}/{rel}", env!("CARGO_MANIFEST_DIR"));
    Scene::load(Path::new(&path)).expect("bench scene is valid")
}

fn samples(scene: &Scene, spp: u32) -> u64 {
    u64::from(scene.camera.width_px) * u64::from(scene.camera.height_px) * u64::from(spp)
}

fn bench_dof(c: &mut Criterion) {
    let scene = load("data/scenes/bench_dof.json");
    let spp = 16;
    let mut group = c.benchmark_group("bench_dof");
    group.throughput(Throughput::Elements(samples(&scene, spp)));
    group.sample_size(10);
    let options = RenderOptions {
        spp: Some(spp),
        ..Default::default()
    };
    group.bench_function("render_16spp_all_threads", |b| {
        b.iter(|| black_box(render(black_box(&scene), &options)))
    });
    group.finish();
}

fn bench_suite(c: &mut Criterion) {
    let mut group = c.benchmark_group("suite");
    group.sample_size(10);
    let spp = 4;
    let options = RenderOptions {
        spp: Some(spp),
        threads: Some(2),
        ..Default::default()
    };
    for name in [
        "layers",
        "spheres_disks",
        "sdf",
        "polygon_squeeze",
        "motion_curved",
        "lambert_lights",
        "many_spheres",
    ] {
        let scene = load(&format!("data/scenes/bench/{name}.json"));
        group.throughput(Throughput::Elements(samples(&scene, spp)));
        group.bench_function(name, |b| {
            b.iter(|| black_box(render(black_box(&scene), &options)))
        });
    }
    group.finish();
}

fn bench_simd(c: &mut Criterion) {
    let mut group = c.benchmark_group("simd");
    group.sample_size(10);
    let spp = 16;
    for name in ["layers", "spheres_disks"] {
        let scene = load(&format!("data/scenes/bench/{name}.json"));
        group.throughput(Throughput::Elements(samples(&scene, spp)));
        for (label, simd) in [
            ("auto", Simd::Auto),
            ("avx2", Simd::Avx2),
            ("baseline", Simd::Baseline),
        ] {
            let options = RenderOptions {
                spp: Some(spp),
                threads: Some(2),
                simd,
                ..Default::default()
            };
            group.bench_function(format!("{name}_{label}"), |b| {
                b.iter(|| black_box(render(black_box(&scene), &options)))
            });
        }
    }
    group.finish();
}

fn bench_bvh(c: &mut Criterion) {
    let mut scene = load("data/scenes/bench/many_spheres.json");
    // A 64×64 crop of the same view: the flat loop is ~1000× slower per sample.
    scene.camera.width_px = 64;
    scene.camera.height_px = 64;
    scene.camera.sensor_width_m *= 0.25;
    let options = RenderOptions {
        spp: Some(1),
        threads: Some(2),
        ..Default::default()
    };
    let mut group = c.benchmark_group("bvh");
    group.sample_size(10);
    group.throughput(Throughput::Elements(samples(&scene, 1)));
    group.bench_function("many_spheres_tree", |b| {
        b.iter(|| black_box(render(black_box(&scene), &options)))
    });
    group.bench_function("many_spheres_flat", |b| {
        b.iter(|| black_box(render_flat(black_box(&scene), &options)))
    });
    group.finish();
}

fn bench_fixed_cost(c: &mut Criterion) {
    let scene = load("data/scenes/bench/layers.json");
    let image = render(
        &scene,
        &RenderOptions {
            spp: Some(1),
            ..Default::default()
        },
    );
    let dir = std::env::temp_dir().join(format!("camsim-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let exr = dir.join("bench.exr");
    let mut group = c.benchmark_group("fixed_cost");
    group.sample_size(10);
    group.bench_function("write_exr_256x192", |b| {
        b.iter(|| write_exr(black_box(&exr), &image).expect("EXR write"))
    });
    group.bench_function("write_png_preview_256x192", |b| {
        b.iter(|| write_png_preview(black_box(&dir.join("bench.png")), &image).expect("PNG write"))
    });
    let mut tiny = scene.clone();
    tiny.camera.width_px = 1;
    tiny.camera.height_px = 1;
    let one = RenderOptions {
        spp: Some(1),
        threads: Some(2),
        ..Default::default()
    };
    group.bench_function("render_setup_1px", |b| {
        b.iter(|| black_box(render(black_box(&tiny), &one)))
    });
    group.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(
    benches,
    bench_dof,
    bench_suite,
    bench_simd,
    bench_bvh,
    bench_fixed_cost
);
criterion_main!(benches);
