//! camsim's glass dispersion in a real lens system (`LensSystem::at_wavelength_nm`, Cauchy through
//! `n_d` and `V_d`) against Optiland 0.6.3 on stored numbers: the Abbe-numbered double-Gauss
//! `data/lenses/dgauss.100mm.dat` at the C, d and F lines (`validation/lenses/optiland.json`'s
//! `dispersion`, written by `compare_optiland.py`; table and reading:
//! `validation/lenses/results.md`, "Dispersion"; `papers/real-lens-systems.md` §10).

use crate::optics::lens_system::{LensRay, LensSystem, at_plane};
use glam::DVec3;
use serde_json::Value;
use std::path::Path;

fn dispersion() -> Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/lenses/optiland.json");
    let all: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    all["dispersion"].clone()
}

fn model<'a>(record: &'a Value, name: &str) -> &'a Value {
    record["models"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["model"] == name)
        .unwrap()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

fn v3(v: &Value) -> DVec3 {
    DVec3::new(f(&v[0]), f(&v[1]), f(&v[2]))
}

/// The prescription and its Abbe numbers (the file's fifth column), each scaled by `abbe_scale`.
fn lens_and_abbe(record: &Value, abbe_scale: f64) -> (LensSystem, Vec<f64>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data/lenses")
        .join(record["file"].as_str().unwrap());
    let (lens, abbe) =
        LensSystem::parse_with_abbe(&std::fs::read_to_string(path).unwrap()).unwrap();
    (lens, abbe.iter().map(|v| v * abbe_scale).collect())
}

/// camsim's numbers at one line: EFL, BFD (mm), and the stored chief ray's image height (mm) on
/// the stored d-line image plane.
#[derive(Debug, Clone, Copy)]
struct Line {
    efl_mm: f64,
    bfd_mm: f64,
    chief_image_y_mm: f64,
}

fn camsim_lines(record: &Value, stored: &Value, abbe_scale: f64) -> Vec<(LensSystem, Line)> {
    let (lens, abbe) = lens_and_abbe(record, abbe_scale);
    let ray = LensRay {
        origin_mm: v3(&stored["chief_ray"]["origin_mm"]),
        direction: v3(&stored["chief_ray"]["direction"]),
    };
    let image_z = f(&stored["image_z_mm"]);
    stored["lines"]
        .as_array()
        .unwrap()
        .iter()
        .map(|line| {
            let at = lens
                .at_wavelength_nm(&abbe, f(&line["wavelength_nm"]))
                .unwrap();
            let c = at.cardinal_points();
            let out = at.trace_to_image(ray).unwrap();
            let y = at_plane(&out, image_z).unwrap().y;
            let numbers = Line {
                efl_mm: c.efl_mm,
                bfd_mm: c.bfd_mm,
                chief_image_y_mm: y,
            };
            (at, numbers)
        })
        .collect()
}

fn theirs(stored: &Value) -> Vec<Line> {
    stored["lines"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| Line {
            efl_mm: f(&l["efl_mm"]),
            bfd_mm: f(&l["bfd_mm"]),
            chief_image_y_mm: f(&l["chief_image_y_mm"]),
        })
        .collect()
}

/// Longitudinal colour `BFD_F − BFD_C` and lateral colour `y_F − y_C`, mm (lines stored C, d, F).
fn colour(lines: &[Line]) -> (f64, f64) {
    (
        lines[2].bfd_mm - lines[0].bfd_mm,
        lines[2].chief_image_y_mm - lines[0].chief_image_y_mm,
    )
}

#[test]
fn the_stored_lines_are_c_d_f() {
    let record = dispersion();
    for m in record["models"].as_array().unwrap() {
        let names: Vec<_> = m["lines"]
            .as_array()
            .unwrap()
            .iter()
            .map(|l| l["line"].as_str().unwrap())
            .collect();
        assert_eq!(names, ["C", "d", "F"]);
    }
}

#[test]
fn optiland_given_camsims_cauchy_indices_agrees_to_rounding() {
    // Exact check: the same indices in both tools, so only the tracers can differ.
    let record = dispersion();
    let stored = model(&record, "camsim_cauchy_as_ideal");
    let ours = camsim_lines(&record, stored, 1.0);
    for ((at, o), (t, line)) in ours.iter().zip(
        theirs(stored)
            .iter()
            .zip(stored["lines"].as_array().unwrap()),
    ) {
        for (row, n) in line["glass_index"].as_object().unwrap() {
            let eta = at.interfaces()[row.parse::<usize>().unwrap()].eta;
            assert!((eta - f(n)).abs() < 1e-12, "row {row}: {eta} vs {n}");
        }
        eprintln!("{}: camsim {o:?} optiland {t:?}", line["line"]);
        assert!((o.efl_mm / t.efl_mm - 1.0).abs() < 1e-9, "{o:?} {t:?}");
        assert!((o.bfd_mm / t.bfd_mm - 1.0).abs() < 1e-9, "{o:?} {t:?}");
        assert!(
            (o.chief_image_y_mm - t.chief_image_y_mm).abs() < 1e-8,
            "{o:?} {t:?}"
        );
    }
}

/// Optiland's own glass model (Buchdahl from `n_d`, `V_d`) and camsim's Cauchy law share `n_d`
/// and (to 0.1 %) `n_F − n_C`, so the primary colour, which `V_d` fixes, agrees; they split
/// `n_F − n_C` differently about `n_d` (partial dispersion), which moves each line's focus
/// (secondary spectrum) by up to 0.05 mm. Tolerances: results.md, "Dispersion".
const LONGITUDINAL_TOLERANCE: f64 = 0.025;
const LATERAL_TOLERANCE: f64 = 0.02;
const PER_LINE_TOLERANCE_MM: f64 = 0.06;

fn relative(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

#[test]
fn camsims_dispersion_agrees_with_optilands_glass_model_where_v_d_decides() {
    let record = dispersion();
    let stored = model(&record, "optiland_buchdahl");
    let them = theirs(stored);
    let ours: Vec<Line> = camsim_lines(&record, stored, 1.0)
        .into_iter()
        .map(|(_, l)| l)
        .collect();
    let ((lon, lat), (lon_t, lat_t)) = (colour(&ours), colour(&them));
    eprintln!(
        "F - C: BFD camsim {lon:.6} optiland {lon_t:.6}; y camsim {lat:.6} optiland {lat_t:.6} mm"
    );
    assert!(
        relative(lon, lon_t) < LONGITUDINAL_TOLERANCE,
        "{lon} vs {lon_t}"
    );
    assert!(relative(lat, lat_t) < LATERAL_TOLERANCE, "{lat} vs {lat_t}");
    for (o, t) in ours.iter().zip(&them) {
        assert!(
            (o.efl_mm - t.efl_mm).abs() < PER_LINE_TOLERANCE_MM,
            "{o:?} {t:?}"
        );
        assert!(
            (o.bfd_mm - t.bfd_mm).abs() < PER_LINE_TOLERANCE_MM,
            "{o:?} {t:?}"
        );
    }
    // Power twins: every V_d 5 % high, or the C and F lines swapped, fail the colour checks.
    let high: Vec<Line> = camsim_lines(&record, stored, 1.05)
        .into_iter()
        .map(|(_, l)| l)
        .collect();
    let (lon_h, lat_h) = colour(&high);
    eprintln!(
        "twin V_d x 1.05: longitudinal off {:.3}, lateral off {:.3}",
        relative(lon_h, lon_t),
        relative(lat_h, lat_t)
    );
    assert!(relative(lon_h, lon_t) > LONGITUDINAL_TOLERANCE);
    assert!(relative(lat_h, lat_t) > LATERAL_TOLERANCE);
    assert!(relative(-lon, lon_t) > LONGITUDINAL_TOLERANCE);
}
