//! The renderer's per-channel focus through the Abbe-numbered double-Gauss
//! (`data/lenses/dgauss.100mm.dat`, `camera.lens_dispersion` with the file's fifth column):
//! each channel's rays from the film centre cross the axis where that wavelength's paraxial
//! system images the design film (`papers/real-lens-systems.md` §11).

use crate::camera::Camera;
use crate::optics::lens_system::LensSystem;
use glam::DVec2;

const FOCUS_M: f64 = 5.0;
const LINES_NM: [f64; 3] = [656.27, 587.56, 486.13];

fn lens_and_abbe() -> (LensSystem, Vec<f64>) {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/lenses/dgauss.100mm.dat");
    LensSystem::parse_with_abbe(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The scene's camera: the file's rows inline, its Abbe numbers, `wavelengths_nm` per channel.
fn dispersed_camera(wavelengths_nm: [f64; 3]) -> Camera {
    let (lens, abbe) = lens_and_abbe();
    let rows: Vec<[f64; 4]> = lens
        .interfaces()
        .iter()
        .map(|i| [i.radius_mm, i.thickness_mm, i.eta, i.aperture_diameter_mm])
        .collect();
    let json = serde_json::json!({
        "version": 2,
        "camera": {
            "resolution_px": [64, 64], "sensor_width_mm": 36.0,
            "focal_length_mm": lens.cardinal_points().efl_mm, "f_number": 4.0,
            "focus_distance_m": FOCUS_M, "lens_system": rows,
            "lens_dispersion": {"wavelengths_nm": wavelengths_nm, "abbe_v_d": abbe}
        },
        "objects": [],
        "render": {"spp": 1}
    });
    Camera::new(
        &crate::scene::Scene::from_json_str(&json.to_string())
            .unwrap()
            .camera,
    )
}

/// Camera-space depth (mm, from the design front principal point `H`) of the object plane that
/// wavelength `l` images on the design film: Gauss's `1/s + 1/s' = 1/f` with the line's own
/// focal length and principal planes (`LensSystem::at_wavelength_nm`, pinned against Optiland in
/// `optics::optiland_dispersion_tests`).
fn paraxial_focus_mm(abbe: &[f64], film_z_mm: f64, l: f64) -> f64 {
    let (lens, _) = lens_and_abbe();
    let design = lens.cardinal_points();
    let c = lens.at_wavelength_nm(abbe, l).unwrap().cardinal_points();
    let s = 1.0 / (1.0 / c.efl_mm - 1.0 / (film_z_mm - c.rear_principal_z_mm));
    s + design.front_principal_z_mm - c.front_principal_z_mm
}

/// Where channel `c`'s ray from the film centre through lens sample `(0.5 + du, 0.5)` crosses
/// the axis, and its height where it crosses the plane of `H` (camera-space z = 0), both mm. A ray
/// from an on-axis film point is meridional, so it meets the axis.
fn axis_crossing_mm(cam: &Camera, c: usize, du: f64) -> (f64, f64) {
    let real = cam.desc().lens_system.as_deref().unwrap();
    let centre = DVec2::new(32.0, 32.0);
    let r = cam.real_lens_channel_ray(real, centre, DVec2::new(0.5 + du, 0.5), 0.0, Some(c));
    assert!(r.weight > 0.0, "channel {c}, du {du}: blocked");
    let (o, d) = (r.origin, r.direction);
    let t = -(o.x * d.x + o.y * d.y) / (d.x * d.x + d.y * d.y);
    let at_h = o - o.z / d.z * d;
    ((o.z + t * d.z) * 1e3, at_h.truncate().length() * 1e3)
}

/// The paraxial limit of two zones' crossings: `S(h) = S₀ + a·h² + O(h⁴)` (spherical aberration)
/// solved for `S₀` from the two rays' own heights (the pupil bounds need not be centred).
fn traced_focus_mm(cam: &Camera, c: usize) -> f64 {
    let (s1, h1) = axis_crossing_mm(cam, c, 0.005);
    let (s2, h2) = axis_crossing_mm(cam, c, 0.01);
    (h2 * h2 * s1 - h1 * h1 * s2) / (h2 * h2 - h1 * h1)
}

fn worst_relative(got: &[f64], want: &[f64]) -> f64 {
    got.iter()
        .zip(want)
        .map(|(g, w)| (g / w - 1.0).abs())
        .fold(0.0, f64::max)
}

#[test]
fn each_channel_of_the_abbe_numbered_double_gauss_focuses_at_its_paraxial_focus() {
    let cam = dispersed_camera(LINES_NM);
    let film_z = cam.desc().lens_system.as_deref().unwrap().film_z_mm();
    let traced: Vec<f64> = (0..3).map(|c| traced_focus_mm(&cam, c)).collect();
    let (_, abbe) = lens_and_abbe();
    let want: Vec<f64> = LINES_NM
        .map(|l| paraxial_focus_mm(&abbe, film_z, l))
        .to_vec();
    let off = worst_relative(&traced, &want);
    eprintln!("traced {traced:?} mm, paraxial {want:?} mm, worst {off:.1e}");
    assert!(off < 1e-6, "{off}");
    // Green is the design line: it focuses at the focus distance (from H).
    assert!(
        (want[1] / (FOCUS_M * 1e3) - 1.0).abs() < 1e-9,
        "{}",
        want[1]
    );
    // Twins: red and blue swapped, and every V_d 5 % high, miss.
    let swapped = [want[2], want[1], want[0]];
    assert!(worst_relative(&traced, &swapped) > 1e-3);
    let high: Vec<f64> = abbe.iter().map(|v| v * 1.05).collect();
    let high_focus = LINES_NM.map(|l| paraxial_focus_mm(&high, film_z, l));
    let off_high = worst_relative(&traced, &high_focus);
    eprintln!("twin V_d x 1.05 off by {off_high:.1e}");
    assert!(off_high > 100.0 * 1e-6, "{off_high}");
}
