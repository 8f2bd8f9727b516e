//! Camera and scene conventions of Mitsuba 3 (3.9.1) that the exporter relies on, as data.
//!
//! Each row says what camsim assumes, how the exporter encodes it, and which stored Mitsuba render
//! checks it (`tests/mitsuba_conventions.rs` reads `data/mitsuba/*.exr`). A wrong row makes that
//! test fail by many pixels or by a factor, not by noise.

/// One convention.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Convention {
    /// Short key, used by the tests.
    pub key: &'static str,
    /// What holds in Mitsuba 3.
    pub mitsuba: &'static str,
    /// How camsim's exporter encodes it.
    pub export: &'static str,
    /// Where it is checked.
    pub verified_by: &'static str,
}

/// The table. Keys are stable: tests look rows up by key.
pub const MITSUBA_CONVENTIONS: &[Convention] = &[
    Convention {
        key: "image_left",
        mitsuba: "look_at(origin, +z, up +y): camera +X = up × dir = world +x, shown on the image LEFT",
        export: "sensor to_world columns (−right, image_up, forward, position), right = normalize(forward × up)",
        verified_by: "mitsuba_conventions.exr, red disk at world +x lands at CameraMapping::project_px (left half)",
    },
    Convention {
        key: "rows_top_down",
        mitsuba: "hdrfilm row 0 is the top of the picture (world +y for up +y)",
        export: "none needed; camsim rows also run top to bottom",
        verified_by: "mitsuba_conventions.exr, green disk at world +y lands in the upper half at project_px",
    },
    Convention {
        key: "optical_axis_center",
        mitsuba: "the optical axis meets the film at its centre (W/2, H/2) in continuous pixel coordinates",
        export: "no principal-point shift is written",
        verified_by: "mitsuba_conventions.exr, blue defocused disk on the axis: centroid at (W/2, H/2)",
    },
    Convention {
        key: "fov_axis_x",
        mitsuba: "fov with fov_axis = \"x\" is the full horizontal angle; pixels are square",
        export: "fov = 2·atan(w / 2d), d = v (physical) or f (focal_length)",
        verified_by: "mitsuba_conventions.exr, red/green disk positions in px (a y-axis fov misplaces them by W/H)",
    },
    Convention {
        key: "aperture_radius",
        mitsuba: "aperture_radius is the lens RADIUS in scene units (concentric-disk sampled)",
        export: "aperture_radius = A/2, A = f/N",
        verified_by: "mitsuba_conventions.exr, blue disk blur diameter = 2R·|1/S1 − 1/S2|·W/(2·tan(fov/2)) (a diameter would double it)",
    },
    Convention {
        key: "focus_plane",
        mitsuba: "focus_distance is the distance of the focal PLANE along the camera z axis",
        export: "focus_distance = S1",
        verified_by: "mitsuba_conventions.exr: off-axis red/green disks at z = S1 are sharp; CoC table rows",
    },
    Convention {
        key: "one_sided_emitter",
        mitsuba: "area emitters radiate only on the side of the transformed +z normal",
        export: "rectangle to_world [u | v | n̂ | c], disk [r·t₁ | r·t₂ | n̂ | c]",
        verified_by: "mitsuba_conventions.exr: a back-facing red disk stays black (red centroid unmoved)",
    },
    Convention {
        key: "checkerboard_cells",
        mitsuba: "checkerboard shows color0 where (frac(u′) > ½) == (frac(v′) > ½); rectangle uv = ((x+1)/2, (y+1)/2)",
        export: "to_uv = scale(|u|/size, |v|/size) then translate(−|u|/2size, −|v|/2size)",
        verified_by: "mitsuba_checker.exr: every pixel inside one cell has that cell's colour",
    },
    Convention {
        key: "box_filter",
        mitsuba: "rfilter box: each sample contributes to its own pixel only",
        export: "hdrfilm rfilter = box",
        verified_by: "mitsuba_checker.exr: pixels one cell-edge away are not mixed",
    },
    Convention {
        key: "forward_motion",
        mitsuba: "Mitsuba 3 has no animated shape transforms: object motion is not expressible",
        export: "scenes with velocity_m_per_s ≠ 0 are refused (ExportError::Unsupported)",
        verified_by: "tests/export_mitsuba.rs refuses a moving object",
    },
];

/// The row with `key`, if any.
#[must_use]
pub fn convention(key: &str) -> Option<&'static Convention> {
    MITSUBA_CONVENTIONS.iter().find(|c| c.key == key)
}
