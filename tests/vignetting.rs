//! `camera.vignetting`: the cat's-eye aperture of lens-barrel rims and the exact natural fall-off,
//! each against a brute-force ray trace (`papers/vignetting.md` §5).
//!
//! The brute force is independent of `optics::vignetting`: it takes a ray on the object side (the
//! renderer's own ray, or a grid lens point aimed at the focus point), refracts it through the
//! ideal thin lens (image-side slope = object-side slope + L/f) and intersects every rim's plane.
//!
//! Statistics: Hoeffding's inequality for means of bounded samples, `P(|Ȳ − μ| ≥ t) ≤
//! 2·exp(−2n t²/(b − a)²)`, so each test's false-alarm rate is at most its α by construction;
//! α = 1e-4 per test function, Šidák-split across its comparisons.

use camsim::camera::Camera;
use camsim::export::{ExportScene, cycles, mitsuba, pbrt};
use camsim::optics::vignetting::{
    Disk, RegionMoments, intersection_moments, relative_illumination_cos4,
    relative_illumination_exact,
};
use camsim::render::{RenderOptions, render};
use camsim::sampling::rng::keyed_rng;
use camsim::scene::{Scene, SceneFile};
use glam::{DVec2, DVec3};
use rand::RngExt;
use std::path::Path;

const ALPHA: f64 = 1e-4;
/// The scene's rims, `(radius_m, axial_m)`: front 20 mm at +30 mm, rear 15 mm at −20 mm.
const RIMS: [(f64, f64); 2] = [(0.020, 0.030), (0.015, -0.020)];

fn scene_json() -> serde_json::Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/scenes/vignetting_cats_eye.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn scene_with(
    edit: impl FnOnce(&mut serde_json::Value),
) -> Result<Scene, camsim::scene::SceneError> {
    let mut v = scene_json();
    edit(&mut v);
    SceneFile::from_json_str(&v.to_string())?.validate()
}

fn camera() -> Camera {
    Camera::new(&scene_with(|_| {}).unwrap().camera)
}

fn sidak(alpha: f64, m: usize) -> f64 {
    1.0 - (1.0 - alpha).powf(1.0 / m as f64)
}

/// Hoeffding's half-width for the mean of `n` samples in an interval of width `range`.
fn hoeffding(range: f64, n: usize, alpha: f64) -> f64 {
    range * ((2.0 / alpha).ln() / (2.0 * n as f64)).sqrt()
}

/// Brute force: does the ray from lens point `l` towards focus point `p` (camera space) pass every
/// rim? Object side: the straight segment; image side: the thin lens's refracted ray.
fn traced_through(cam: &Camera, p: DVec3, l: DVec2) -> bool {
    let f = cam.lens().focal_length_m();
    let slope_object = (p.truncate() - l) / p.z;
    let slope_image = slope_object + l / f;
    RIMS.iter().all(|&(r, z)| {
        let slope = if z >= 0.0 { slope_object } else { slope_image };
        (l + slope * z).length() <= r
    })
}

/// The film points the tests look at: centre, three along the horizontal, the corner, one off-axis
/// in both axes.
const FIELDS: [[f64; 2]; 6] = [
    [18.0, 12.0],
    [24.0, 12.0],
    [30.0, 12.0],
    [35.5, 12.0],
    [35.5, 23.5],
    [6.0, 3.0],
];

fn exact(cam: &Camera, film: DVec2) -> RegionMoments {
    let v = cam.desc().vignetting_model.as_ref().unwrap();
    intersection_moments(&v.effective_aperture(cam.focus_point_camera(film)))
}

/// The same formula with every projected rim point-mirrored (lentil #190's bug).
fn mirrored(cam: &Camera, film: DVec2) -> RegionMoments {
    let v = cam.desc().vignetting_model.as_ref().unwrap();
    let disks: Vec<Disk> = v
        .effective_aperture(cam.focus_point_camera(film))
        .into_iter()
        .map(|d| Disk {
            centre_m: -d.centre_m,
            ..d
        })
        .collect();
    intersection_moments(&disks)
}

/// Midpoint grid of `n × n` cells over the stop's bounding square: area and first moment of the
/// traced-through lens points.
fn grid_moments(cam: &Camera, film: DVec2, n: usize) -> (RegionMoments, f64) {
    let r = cam.lens().aperture_radius_m();
    let h = 2.0 * r / n as f64;
    let p = cam.focus_point_camera(film);
    let (mut area, mut m) = (0.0, DVec2::ZERO);
    for i in 0..n {
        for j in 0..n {
            let l = DVec2::new(-r + (i as f64 + 0.5) * h, -r + (j as f64 + 0.5) * h);
            if l.length() <= r && traced_through(cam, p, l) {
                area += h * h;
                m += l * (h * h);
            }
        }
    }
    let moments = RegionMoments {
        area_m2: area,
        first_moment_m3: m,
    };
    (moments, h)
}

#[test]
fn the_cats_eye_area_and_centroid_match_a_brute_force_grid_at_several_field_positions() {
    let cam = camera();
    let r = cam.lens().aperture_radius_m();
    let n = 1500;
    for film in FIELDS.map(DVec2::from) {
        let want = exact(&cam, film);
        let (got, h) = grid_moments(&cam, film, n);
        // A convex region's boundary (length ≤ 2πR) meets at most 4(L/h + 1) cells; every other
        // cell is exact under the midpoint rule (area and the linear first moment).
        let cells = 4.0 * (std::f64::consts::TAU * r / h + 1.0);
        let (da, dm) = (cells * h * h, cells * h * h * (r + h));
        let c = want.centroid_m().unwrap();
        let dc = (dm + c.length() * da) / (want.area_m2 - da);
        let gc = got.centroid_m().unwrap();
        eprintln!(
            "film {film}: area {:.4} mm² (grid {:.4}, bound {:.4}); centroid {:.4?} mm (grid {:.4?}, bound {:.4})",
            want.area_m2 * 1e6,
            got.area_m2 * 1e6,
            da * 1e6,
            c * 1e3,
            gc * 1e3,
            dc * 1e3
        );
        assert!((got.area_m2 - want.area_m2).abs() <= da, "{film}");
        assert!((gc - c).length() <= dc, "{film}");
        // Twins: the mirrored rims (same area) are caught by the centroid wherever the rims cut;
        // ignoring the rims is caught by the area.
        let twin = mirrored(&cam, film);
        assert!((twin.area_m2 - want.area_m2).abs() < 1e-15);
        if c.length() > 1e-4 {
            assert!((gc - twin.centroid_m().unwrap()).length() > dc, "{film}");
            assert!(
                (got.area_m2 - std::f64::consts::PI * r * r).abs() > da,
                "{film}"
            );
        }
    }
}

/// Monte Carlo through the renderer's ray generator at one film point: `n` uniform lens samples;
/// returns the means of `1[passes]` and of `x·1[passes]`, `y·1[passes]` (x, y in units of R), and
/// how many samples the renderer and the brute-force trace disagree on.
fn renderer_means(cam: &Camera, film: DVec2, n: usize, seed: u64) -> ([f64; 3], usize) {
    let r = cam.lens().aperture_radius_m();
    let p = cam.focus_point_camera(film);
    let mut rng = keyed_rng(seed, &[film.x.to_bits(), film.y.to_bits()]);
    let (mut sum, mut disagree) = ([0.0; 3], 0);
    for _ in 0..n {
        let u = DVec2::new(rng.random(), rng.random());
        let ray = cam.generate_ray_f64(film, u, 0.0);
        let l = cam.lens_point_m(u);
        let pass = ray.weight > 0.0;
        if pass != traced_through(cam, p, l) {
            disagree += 1;
        }
        if pass {
            sum[0] += 1.0;
            sum[1] += l.x / r;
            sum[2] += l.y / r;
        }
    }
    (sum.map(|s| s / n as f64), disagree)
}

fn expected_means(m: &RegionMoments, r: f64) -> [f64; 3] {
    let a = std::f64::consts::PI * r * r;
    [
        m.area_m2 / a,
        m.first_moment_m3.x / (a * r),
        m.first_moment_m3.y / (a * r),
    ]
}

/// Whether any of the three means falls outside its Hoeffding half-width (`t[0]` for the
/// indicator, width 1; `t[1]` for the moments, width 2).
fn rejects(got: [f64; 3], want: [f64; 3], t: [f64; 2]) -> bool {
    (got[0] - want[0]).abs() > t[0]
        || (got[1] - want[1]).abs() > t[1]
        || (got[2] - want[2]).abs() > t[1]
}

#[test]
fn the_renderers_lens_samples_pass_where_traced_rays_pass_with_the_exact_fraction_and_centroid() {
    let cam = camera();
    let r = cam.lens().aperture_radius_m();
    let n = 100_000;
    // Six fields × three means, plus the near-threshold twin's field × three: 21 comparisons.
    let a = sidak(ALPHA, 3 * (FIELDS.len() + 1));
    let t = [hoeffding(1.0, n, a), hoeffding(2.0, n, a)];
    for film in FIELDS.map(DVec2::from) {
        let (got, disagree) = renderer_means(&cam, film, n, 7);
        let want = expected_means(&exact(&cam, film), r);
        eprintln!("film {film}: renderer {got:.5?}, exact {want:.5?}, t {t:.5?}");
        assert_eq!(disagree, 0, "{film}: renderer and trace disagree");
        assert!(!rejects(got, want, t), "{film}");
    }
    // Near-threshold twin (lentil #190, mirrored rims): the film point on the middle row where the
    // mirrored centroid's x moves by 1.1 t; gross twin: no rims, at the corner.
    let near = (0..3600)
        .map(|k| DVec2::new(18.0 + 0.005 * f64::from(k), 12.0))
        .find(|&f| {
            let (w, m) = (
                expected_means(&exact(&cam, f), r),
                expected_means(&mirrored(&cam, f), r),
            );
            (w[1] - m[1]).abs() > 1.1 * t[1]
        })
        .unwrap();
    let twin = expected_means(&mirrored(&cam, near), r);
    let (mut caught, mut false_alarms, seeds) = (0usize, 0usize, 24u64);
    for seed in 0..seeds {
        let (got, _) = renderer_means(&cam, near, n, 1000 + seed);
        caught += usize::from(rejects(got, twin, t));
        false_alarms += usize::from(rejects(got, expected_means(&exact(&cam, near), r), t));
    }
    eprintln!(
        "near-threshold mirrored twin at {near}: caught {caught}/{seeds}, false alarms {false_alarms}/{seeds}"
    );
    let (got, _) = renderer_means(&cam, near, n, 7);
    assert!(rejects(got, twin, t), "mirrored twin at {near} passed");
    assert!(
        caught as u64 * 2 > seeds,
        "near-threshold power {caught}/{seeds}"
    );
    assert_eq!(false_alarms, 0);
    let corner = DVec2::new(35.5, 23.5);
    let (got, _) = renderer_means(&cam, corner, n, 7);
    assert!(rejects(got, [1.0, 0.0, 0.0], t), "rim-free twin passed");
}

/// Gauss–Legendre nodes and weights on `[0, 1]` (Golub–Welsch would be overkill: Newton on P_n).
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    (p0, p1) = (p1, p2);
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            let w = 2.0 / ((1.0 - x * x) * dp * dp);
            (0.5 * (1.0 + x), 0.5 * w)
        })
        .collect()
}

/// A pixel's mean transmitted fraction: the exact fraction at each film point, integrated over
/// the pixel by a composite `k × k`-panel, 8-point Gauss–Legendre rule.
fn pixel_fraction(cam: &Camera, x: u32, y: u32, k: usize) -> f64 {
    let r = cam.lens().aperture_radius_m();
    let gl = gauss_legendre(8);
    let mut sum = 0.0;
    for (i, j) in (0..k).flat_map(|i| (0..k).map(move |j| (i, j))) {
        for &(u, wu) in &gl {
            for &(v, wv) in &gl {
                let film = DVec2::new(
                    f64::from(x) + (i as f64 + u) / k as f64,
                    f64::from(y) + (j as f64 + v) / k as f64,
                );
                sum += wu * wv * expected_means(&exact(cam, film), r)[0];
            }
        }
    }
    sum / (k * k) as f64
}

#[test]
fn a_uniform_background_renders_the_transmitted_fraction_not_a_retried_one() {
    let scene = scene_with(|_| {}).unwrap();
    let cam = Camera::new(&scene.camera);
    let spp = 4096;
    let opts = RenderOptions {
        spp: Some(spp),
        ..Default::default()
    };
    let img = render(&scene, &opts);
    // A renderer that retried blocked samples with weight 1 sees only background: exactly the
    // image without rims.
    let retried = render(
        &scene_with(|v| v["camera"]["vignetting"] = serde_json::json!({"natural": "none"}))
            .unwrap(),
        &opts,
    );
    let pixels = [(18, 12), (27, 12), (35, 12), (35, 23), (0, 0), (6, 3)];
    let a = sidak(ALPHA, pixels.len());
    let t = hoeffding(1.0, spp as usize, a);
    let mut twin_caught = 0;
    for (x, y) in pixels {
        let want = pixel_fraction(&cam, x, y, 4);
        // Quadrature check: the rule at twice the panels (the fraction is C¹ but not C² where a rim
        // starts to cut, so the composite rule converges there at a lower order).
        let quad = (pixel_fraction(&cam, x, y, 8) - want).abs();
        let got = f64::from(img.rgb[img.index(x, y)][0]);
        let twin = f64::from(retried.rgb[retried.index(x, y)][0]);
        eprintln!(
            "pixel ({x}, {y}): render {got:.4}, exact {want:.4} (quadrature ±{quad:.1e}, t {t:.4}), retried {twin:.4}"
        );
        assert!((got - want).abs() <= t + 2.0 * quad, "({x}, {y})");
        assert_eq!(twin, 1.0);
        twin_caught += usize::from((twin - want).abs() > t + 2.0 * quad);
    }
    assert!(
        twin_caught >= 4,
        "retried twin caught at {twin_caught} pixels"
    );
}

/// The irradiance of the aperture at film height `h`, relative to the axis, by a tensor
/// Gauss–Legendre rule over the disk in polar coordinates (the integrand `v²/|L − F|⁴` is analytic).
fn brute_force_relative_illumination(tau: f64, rho: f64) -> f64 {
    let gl = gauss_legendre(48);
    let e = |tau: f64| {
        let mut s = 0.0;
        for &(a, wa) in &gl {
            for panel in 0..8 {
                for &(b, wb) in &gl {
                    let (rad, phi) = (
                        rho * a,
                        std::f64::consts::TAU * (f64::from(panel) + b) / 8.0,
                    );
                    let d2 = (tau - rad * phi.cos()).powi(2) + (rad * phi.sin()).powi(2) + 1.0;
                    s += wa * wb * rad / (d2 * d2);
                }
            }
        }
        s
    };
    e(tau) / e(0.0)
}

#[test]
fn the_exact_fall_off_matches_a_quadrature_of_the_aperture_and_differs_from_cos4_at_f1() {
    // f/1, f/2, f/8 focused at infinity: ρ = R/v = 1/(2N).
    for n in [1.0, 2.0, 8.0] {
        let rho = 0.5 / n;
        for deg in [0.0f64, 10.0, 20.0, 30.0, 40.0] {
            let tau = deg.to_radians().tan();
            let (exact, brute) = (
                relative_illumination_exact(tau, rho),
                brute_force_relative_illumination(tau, rho),
            );
            assert!(
                (exact - brute).abs() < 1e-10,
                "f/{n} {deg}°: {exact} vs {brute}"
            );
        }
    }
    // The paper's table (§2.3): at f/1 and 30° the exact fall-off is 17.87 % above cos⁴, at f/8
    // 0.32 %.
    let tau = 30f64.to_radians().tan();
    let ratio = |rho| relative_illumination_exact(tau, rho) / relative_illumination_cos4(tau);
    assert!((ratio(0.5) - 1.1787).abs() < 5e-5, "{}", ratio(0.5));
    assert!((ratio(0.0625) - 1.0032).abs() < 5e-5, "{}", ratio(0.0625));
}

#[test]
fn the_renderers_exact_weight_averages_to_the_closed_form_and_cos4_is_caught_at_f1() {
    let exact_scene = |natural: &str| {
        scene_with(|v| {
            v["camera"]["f_number"] = 1.0.into();
            v["camera"]["vignetting"] = serde_json::json!({ "natural": natural });
        })
        .unwrap()
    };
    let cam = Camera::new(&exact_scene("exact").camera);
    let cos4 = Camera::new(&exact_scene("cos4").camera);
    let (v, r) = (
        cam.lens().image_distance_m(),
        cam.lens().aperture_radius_m(),
    );
    let rho = r / v;
    let n = 100_000;
    let fields = [[18.0, 12.0], [30.0, 12.0], [35.5, 23.5]];
    let a = sidak(ALPHA, 2 * fields.len());
    // Weights lie in [0, 1 + ρ²].
    let t = hoeffding(1.0 + rho * rho, n, a);
    let mut twin_caught = 0;
    for film in fields.map(DVec2::from) {
        let q = cam.film_point_camera(film);
        let tau = q.truncate().length() / q.z;
        let want = relative_illumination_exact(tau, rho);
        let mut rng = keyed_rng(11, &[film.x.to_bits()]);
        let (mut s, mut s_cos4) = (0.0, 0.0);
        for _ in 0..n {
            let u = DVec2::new(rng.random(), rng.random());
            s += cam.generate_ray_f64(film, u, 0.0).weight;
            s_cos4 += cos4.generate_ray_f64(film, u, 0.0).weight;
        }
        let (got, got_cos4) = (s / n as f64, s_cos4 / n as f64);
        eprintln!(
            "film {film} (τ {tau:.3}): exact {want:.5}, renderer {got:.5}, cos⁴ {got_cos4:.5}, t {t:.5}"
        );
        assert!((got - want).abs() <= t, "{film}");
        twin_caught += usize::from((got_cos4 - want).abs() > t);
    }
    assert!(twin_caught >= 1, "the cos⁴ twin passed everywhere at f/1");
    // Rims and the exact weighting together: a passing ray keeps the rim-free exact weight, a
    // blocked one weighs 0.
    let both = Camera::new(
        &scene_with(|v| {
            v["camera"]["f_number"] = 1.0.into();
            v["camera"]["vignetting"]["natural"] = "exact".into();
        })
        .unwrap()
        .camera,
    );
    let film = DVec2::new(35.5, 23.5);
    let p = both.focus_point_camera(film);
    let mut rng = keyed_rng(13, &[]);
    let (mut blocked, mut passed) = (0, 0);
    for _ in 0..2000 {
        let u = DVec2::new(rng.random(), rng.random());
        let w = both.generate_ray_f64(film, u, 0.0).weight;
        if traced_through(&both, p, both.lens_point_m(u)) {
            assert_eq!(w, cam.generate_ray_f64(film, u, 0.0).weight);
            passed += 1;
        } else {
            assert_eq!(w, 0.0);
            blocked += 1;
        }
    }
    assert!(blocked > 100 && passed > 100, "{blocked} {passed}");
}

#[test]
fn bad_rims_and_unsupported_combinations_name_their_field() {
    let path = |edit: fn(&mut serde_json::Value)| scene_with(edit).unwrap_err().path().to_string();
    assert_eq!(
        path(|v| v["camera"]["vignetting"]["rims"][0]["radius_mm"] = (-1.0).into()),
        "camera.vignetting.rims[0].radius_mm"
    );
    assert_eq!(
        path(|v| v["camera"]["vignetting"]["rims"][1]["axial_mm"] = (-60.0).into()),
        "camera.vignetting.rims[1].axial_mm"
    );
    assert_eq!(
        path(|v| v["camera"]["vignetting"]["rims"][0]["axial_mm"] = 2500.0.into()),
        "camera.vignetting.rims[0].axial_mm"
    );
    assert_eq!(
        path(|v| v["camera"]["focus_surface"] = "sphere".into()),
        "camera.vignetting"
    );
    assert_eq!(
        path(|v| {
            v["camera"]["vignetting"]["natural"] = "exact".into();
            v["camera"]["aperture"] = serde_json::json!({"shape": "polygon", "blades": 6});
        }),
        "camera.vignetting.natural"
    );
    let e = scene_with(|v| v["camera"]["vignetting"]["rim"] = serde_json::json!([])).unwrap_err();
    assert_eq!(e.path(), "camera.vignetting.rim", "{e}");
    assert_eq!(
        path(|v| v["camera"]["vignetting"]["rims"][1] = serde_json::json!({"axial_mm": 1.0})),
        "camera.vignetting.rims[1].radius_mm"
    );
    assert_eq!(
        path(|v| v["camera"]["vignetting"]["natural"] = "cos3".into()),
        "camera.vignetting.natural"
    );
    let e = scene_with(|v| v["camera"]["vignetting"] = 1.into()).unwrap_err();
    assert!(e.to_string().contains("true, false or"), "{e}");
    // The boolean form and the cos⁴ object are the same camera as before.
    let old = scene_with(|v| v["camera"]["vignetting"] = true.into()).unwrap();
    let new =
        scene_with(|v| v["camera"]["vignetting"] = serde_json::json!({"natural": "cos4"})).unwrap();
    assert_eq!(old.camera, new.camera);
    assert!(old.camera.vignetting && old.camera.vignetting_model.is_none());
}

#[test]
fn exporters_and_the_oracle_refuse_naming_camera_vignetting() {
    let scene = scene_with(|_| {}).unwrap();
    let e = ExportScene::from_scene(&scene).unwrap_err();
    assert!(e.to_string().starts_with("camera.vignetting:"), "{e}");
    let e = cycles::export_json(&scene, "x").unwrap_err();
    assert!(e.to_string().starts_with("camera.vignetting:"), "{e}");
    let plain = scene_with(|v| v["camera"]["vignetting"] = false.into()).unwrap();
    let ex = ExportScene::from_scene(&plain).unwrap();
    assert!(mitsuba::export(&ex, mitsuba::Format::Xml, "x").is_ok());
    assert!(pbrt::export(&ex, "x").is_ok());
    let e = camsim::oracle::convert::layered_from_scene(&scene).unwrap_err();
    assert!(e.to_string().contains("vignetting"), "{e}");
}
