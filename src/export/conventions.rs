//! Camera and scene conventions of the peer renderers that the exporters rely on, as data:
//! Mitsuba 3 (3.9.1, [`MITSUBA_CONVENTIONS`]) and Blender/Cycles (5.0.1, [`CYCLES_CONVENTIONS`]).
//!
//! Each row says what holds in the peer, how the exporter encodes it, and which stored render
//! checks it (`src/export/mitsuba_conventions_tests.rs` reads `data/mitsuba/*.exr`;
//! `tests/cycles_references.rs` reads `data/cycles/*.exr`, each check with a power twin). A wrong
//! row makes that test fail by many pixels or by a factor, not by noise.

/// One convention.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Convention {
    /// Short key, used by the tests.
    pub key: &'static str,
    /// What holds in the peer renderer.
    pub peer: &'static str,
    /// How camsim's exporter encodes it.
    pub export: &'static str,
    /// Where it is checked.
    pub verified_by: &'static str,
}

/// The table. Keys are stable: tests look rows up by key.
pub const MITSUBA_CONVENTIONS: &[Convention] = &[
    Convention {
        key: "image_left",
        peer: "look_at(origin, +z, up +y): camera +X = up × dir = world +x, shown on the image LEFT",
        export: "sensor to_world columns (−right, image_up, forward, position), right = normalize(forward × up)",
        verified_by: "mitsuba_conventions.exr, red disk at world +x lands at CameraMapping::project_px (left half)",
    },
    Convention {
        key: "rows_top_down",
        peer: "hdrfilm row 0 is the top of the picture (world +y for up +y)",
        export: "none needed; camsim rows also run top to bottom",
        verified_by: "mitsuba_conventions.exr, green disk at world +y lands in the upper half at project_px",
    },
    Convention {
        key: "optical_axis_center",
        peer: "the optical axis meets the film at its centre (W/2, H/2) in continuous pixel coordinates",
        export: "no principal-point shift is written",
        verified_by: "mitsuba_conventions.exr, blue defocused disk on the axis: centroid at (W/2, H/2)",
    },
    Convention {
        key: "fov_axis_x",
        peer: "fov with fov_axis = \"x\" is the full horizontal angle; pixels are square",
        export: "fov = 2·atan(w / 2d), d = v (physical) or f (focal_length)",
        verified_by: "mitsuba_conventions.exr, red/green disk positions in px (a y-axis fov misplaces them by W/H)",
    },
    Convention {
        key: "aperture_radius",
        peer: "aperture_radius is the lens RADIUS in scene units (concentric-disk sampled)",
        export: "aperture_radius = A/2, A = f/N",
        verified_by: "mitsuba_conventions.exr, blue disk blur diameter = 2R·|1/S1 − 1/S2|·W/(2·tan(fov/2)) (a diameter would double it)",
    },
    Convention {
        key: "focus_plane",
        peer: "focus_distance is the distance of the focal PLANE along the camera z axis",
        export: "focus_distance = S1",
        verified_by: "mitsuba_conventions.exr: off-axis red/green disks at z = S1 are sharp; CoC table rows",
    },
    Convention {
        key: "one_sided_emitter",
        peer: "area emitters radiate only on the side of the transformed +z normal",
        export: "rectangle to_world [u | v | n̂ | c], disk [r·t₁ | r·t₂ | n̂ | c]",
        verified_by: "mitsuba_conventions.exr: a back-facing red disk stays black (red centroid unmoved)",
    },
    Convention {
        key: "checkerboard_cells",
        peer: "checkerboard shows color0 where (frac(u′) > ½) == (frac(v′) > ½); rectangle uv = ((x+1)/2, (y+1)/2)",
        export: "to_uv = scale(|u|/size, |v|/size) then translate(−|u|/2size, −|v|/2size)",
        verified_by: "mitsuba_checker.exr: every pixel inside one cell has that cell's colour",
    },
    Convention {
        key: "box_filter",
        peer: "rfilter box: each sample contributes to its own pixel only",
        export: "hdrfilm rfilter = box",
        verified_by: "mitsuba_checker.exr: pixels one cell-edge away are not mixed",
    },
    Convention {
        key: "forward_motion",
        peer: "Mitsuba 3 has no animated shape transforms: object motion is not expressible",
        export: "scenes with velocity_m_per_s ≠ 0 are refused (ExportError::Unsupported)",
        verified_by: "src/export/mitsuba_tests.rs refuses a moving object",
    },
];

/// The Blender 5.0.1 / Cycles table (`papers/cycles-conventions.md` gives the derivations and
/// the twins' numbers). `verified_by` names the stored reference (`data/cycles/NAME.exr`) or the
/// probe (`validation/cycles/probes.py`).
pub const CYCLES_CONVENTIONS: &[Convention] = &[
    Convention {
        key: "axes",
        peer: "Blender is right-handed, Z up; a camera looks down local −Z, +X image right, +Y image up; EXR row 0 is the top",
        export: "(x, y, z) ↦ (x, −z, y) (det +1); matrix_world columns (right, image_up, −forward, position)",
        verified_by: "every reference: cycles_pentagon_bokeh, cycles_hexagon_physical (lights and board where the oracle puts them)",
    },
    Convention {
        key: "framing",
        peer: "sensor_fit HORIZONTAL: tan(fov_x/2) = (sensor_width/2)/lens",
        export: "sensor_width = w, lens = d (v physical, f focal_length)",
        verified_by: "cycles_hexagon_physical and cycles_hexagon_focal pass; each judged as the other framing is rejected",
    },
    Convention {
        key: "aperture_radius",
        peer: "lens radius = lens·1e-3/(2·aperture_fstop) metres, from lens (not the focal length)",
        export: "aperture_fstop = d/A",
        verified_by: "cycles_pentagon_bokeh, cycles_hexagon_physical, cycles_anamorphic (check-image CoC-scale fit within 1 %)",
    },
    Convention {
        key: "focus_plane",
        peer: "focus_distance is the distance of the focal plane along the camera axis",
        export: "focus_distance = S1",
        verified_by: "cycles_hexagon_physical, cycles_hexagon_focal: the in-focus checkerboard is sharp",
    },
    Convention {
        key: "blade_rotation",
        peer: "polygon vertices at bladesrotation + π/n + 2πk/n (edge midpoint at bladesrotation), lens x = image right",
        export: "aperture_rotation = (rotation − π/n) mod 2π/n",
        verified_by: "cycles_pentagon_bokeh passes; the twin half a blade step off is rejected",
    },
    Convention {
        key: "bokeh_reflection",
        peer: "thin lens: behind focus the bokeh is the aperture's image, in front it is point-reflected",
        export: "nothing to map",
        verified_by: "cycles_pentagon_bokeh passes; the twin with the near light's bokeh unreflected is rejected",
    },
    Convention {
        key: "squeeze",
        peer: "bokeh.x *= 1/aperture_ratio after the unit shape is drawn (circles too)",
        export: "aperture_ratio = squeeze (blades 0 for a circle)",
        verified_by: "cycles_anamorphic passes; the twin with the squeeze on y is rejected",
    },
    Convention {
        key: "emission_scale",
        peer: "Emission colour C, strength S has radiance S·C; World Background colour × strength is the background",
        export: "colour = radiance, strength 1; background colour, strength 1",
        verified_by: "probe emission_scale (exact to f32); cycles_hexagon_focal passes, the 2 % brighter twin is rejected",
    },
    Convention {
        key: "one_sided_emitter",
        peer: "an Emission shader emits from both sides of a face",
        export: "Mix Shader by Geometry › Backfacing with black: front = normal side only",
        verified_by: "probe one_sided; cycles_mixed (tilted disk and rectangle)",
    },
    Convention {
        key: "box_filter",
        peer: "pixel_filter_type BOX, filter_width 1: samples uniform over [i, i+1) × [j, j+1)",
        export: "BOX, 1 px",
        verified_by: "probe pixel_centre (centroid within 0.003 px); every reference",
    },
    Convention {
        key: "film",
        peer: "EXR float32 holds scene-linear values; max_bounces 0 still shows emission to camera rays",
        export: "max_bounces 0, no denoising, no adaptive sampling, no clamping, Standard, exposure 0, EXR 32-bit",
        verified_by: "probe emission_scale; every reference",
    },
    Convention {
        key: "sphere",
        peer: "point-cloud points are ray-traced spheres, seen from outside",
        export: "one vertex → geometry nodes Mesh to Points (radius r); spheres enclosing the camera refused",
        verified_by: "cycles_mixed passes against camsim's render",
    },
    Convention {
        key: "disk",
        peer: "no analytic disk primitive",
        export: "area-preserving 1024-gon, boundary within 3.2e-6·r of the circle",
        verified_by: "cycles_mixed passes against camsim's render",
    },
    Convention {
        key: "checkerboard_cells",
        peer: "Checker Texture adds 1e-6 before floor; shader math is exact",
        export: "floor(dot(p_obj, s_axis)/size) + floor(dot(p_obj, t_axis)/size), floored modulo 2 → color0/color1",
        verified_by: "cycles_hexagon_physical, cycles_mixed (twin with the parity swapped is rejected)",
    },
    Convention {
        key: "shutter_frames",
        peer: "motion_blur_position is on scene.render (5.0); START: normalised time τ ∈ [0, 1] spans frames [f, f + shutter]",
        export: "START, 1 frame = T seconds, linear location keyframes at τ = 0 and 1",
        verified_by: "cycles_motion_box passes; the 10 % longer motion twin is rejected",
    },
    Convention {
        key: "shutter_curve",
        peer: "render.motion_blur_shutter_curve is the time density, sampled through a 256-entry inverse-CDF table (255 cells read at 256·k/254 − 1, cell 0 reading the ramp's last entry) that the kernel never reads below ½/256 or above 255.5/256 of its mass: drawn as is, the box ends 1/256 early and the triangle loses 3.0 % and 4.2 % of the shutter (variance −3.9 %)",
        export: "exporter version 2: 256 CurveMapping points fitted to the replayed cell weights, a flat shelf of ½/256 in 4 cells at each end, camsim's interval on cells 4…250 (frame widened by 256/247), the law narrowed to cancel the lookup's variance; the realised law is replayed in f32 and refused at camera.shutter.curve if its CDF is off by more than 1/255",
        verified_by: "probes table_ends, compensated_sweep; replicates motion_triangle: the compensated set passes, the uncompensated twin is rejected through the shutter-curve direction; cycles_motion_triangle (box-for-triangle twin rejected)",
    },
    Convention {
        key: "shutter_difference",
        peer: "the kernel's linear lookup between 256 entries makes the time law uniform on 255 pieces of mass 1/255",
        export: "not compensable: where the density vanishes at an end the first piece's chord is 1/(4·255) = 9.8e-4 above the CDF; mean and variance matched to 1e-4",
        verified_by: "the shutter-table unit tests of the exporter, replaying Blender and Cycles in f32 (box exact to 3e-7; triangles, trapezoid, tabulated within 9.8e-4)",
    },
    Convention {
        key: "rolling_shutter",
        peer: "rolling_shutter_type TOP, duration D: raster row r from the top exposed over τ ∈ [(1−D)(r+1)/H, (1−D)(r+1)/H + D]",
        export: "T = E·s + R·H/(H−1), D = E·s/T, τ = 0 at open + E·x₀ − R/(H−1) (s = 256/247, x₀ = −4/247: the shutter table's widening); bottom-to-top refused",
        verified_by: "probe rolling_rows; cycles_rolling passes; the reversed-direction twin and the naive-duration twin (D = E/(E+R), τ = 0 at open) are rejected",
    },
];

/// The Mitsuba row with `key`, if any.
#[must_use]
pub fn convention(key: &str) -> Option<&'static Convention> {
    MITSUBA_CONVENTIONS.iter().find(|c| c.key == key)
}
