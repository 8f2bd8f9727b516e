#!/usr/bin/env python3
"""Optiland against camsim's lens systems: writes validation/lenses/optiland.json.

For each prescription in data/lenses/ this builds the same system in Optiland (ideal materials
with the file's indices, the file's clear apertures as physical apertures, the radius-0 row as
the stop, object at infinity, image plane at Optiland's own paraxial rear focus) and stores:

- Optiland's paraxial numbers: f2 (EFL), back focal distance, EPL/EPD, XPL/XPD, FNO;
- a fixed grid of real rays (field angle x entrance-pupil point, each ray given explicitly by
  origin and direction) traced by Optiland's real-ray tracer: pass flag and image-plane (x, y);
- per field angle, the transmitted count of the whole grid and the mean image height of the
  transmitted rays (vignetting and relative illumination, results.md).

- for `dgauss.100mm.dat`, the prescription with Abbe numbers, per Fraunhofer line (C, d, F):
  EFL, back focal distance, each glass index and the full-field chief ray's image height on the
  d-line focal plane, with Optiland's Buchdahl and polynomial glass models and with camsim's
  Cauchy indices given as ideal materials (`dispersion`), and two catalogue glasses' partial
  dispersion.

`cargo test --locked -p camsim --lib optics::optiland` replays all of it through camsim on the
stored numbers (`optiland_tests.rs`, `optiland_dispersion_tests.rs`).

Run from a fresh machine with `bash validation/lenses/run.sh` (venv + pinned optiland).
"""

import json
import math
import pathlib
import sys
import warnings

import numpy as np
from importlib.metadata import version
from optiland.materials import AbbeMaterial, IdealMaterial, Material
from optiland.optic import Optic
from optiland.rays import RealRays

# Optiland 0.6 deprecates add_surface/add_field (kept: they read like the prescription), and
# numba warns about its own IR; neither changes a number.
warnings.filterwarnings("ignore")

ROOT = pathlib.Path(__file__).resolve().parents[2]
OUT = ROOT / "validation" / "lenses" / "optiland.json"
WAVELENGTH_UM = 0.5876  # the d line; ideal materials make the index wavelength-independent
LAUNCH_Z_MM = -50.0  # ray origins lie on this plane, in front of every front surface
GRID = 48  # pupil points per axis of each field's grid (a square around the transmitted beam)
FIELDS = 11  # field angles 0, 0.1, ..., 1 of the maximum
STORE_EVERY = 6  # rays stored one by one: every 6th pupil point on each axis

# (file, maximum field angle in degrees)
LENSES = [
    ("dgauss.50mm.dat", 22.0),
    ("wide.22mm.dat", 38.0),
    ("telephoto.250mm.dat", 6.0),
    ("fisheye.10mm.dat", 70.0),  # past ~72 deg no ray of the 4001-point scan passes
    ("dgauss.100mm.dat", 12.95),  # the book's half field
]

# Glass dispersion per wavelength (results.md, "Dispersion"): the prescription with Abbe numbers,
# its full-field angle, and camsim's channel wavelengths (Fraunhofer C, d, F, nm).
DISPERSED_LENS = ("dgauss.100mm.dat", 12.95)
LINES_NM = [("C", 656.27), ("d", 587.56), ("F", 486.13)]
# Two of its glasses in Optiland's catalogue (refractiveindex.info, HIKARI's melts of the same
# names): their measured partial dispersion P_F,d = (n_F - n_d)/(n_F - n_C) beside the models'.
CATALOG_GLASSES = [("LAF2", "HIKARI"), ("SF8", "HIKARI")]


def read_rows(path):
    rows = []
    for line in path.read_text().splitlines():
        content = line.split("#")[0].split()
        if content:
            rows.append([float(v) for v in content])
    return rows


def ideal(row):
    return IdealMaterial(n=row[2])


def build(rows, image_gap_mm, material_of=ideal, wavelength_um=WAVELENGTH_UM):
    """The rows as an Optic; `material_of(row)` gives each glass row's medium (default: ideal, the
    row's eta at every wavelength); the fifth column (Abbe number), if any, is read only by it."""
    lens = Optic()
    lens.add_surface(index=0, radius=math.inf, thickness=math.inf)
    for i, row in enumerate(rows):
        radius, thickness, eta, diameter = row[:4]
        stop = radius == 0.0
        material = "air" if (stop or eta == 1.0) else material_of(row)
        last = i == len(rows) - 1
        lens.add_surface(
            index=i + 1,
            radius=math.inf if stop else radius,
            thickness=image_gap_mm if last else thickness,
            material=material,
            is_stop=stop,
            aperture=diameter,
        )
    lens.add_surface(index=len(rows) + 1)
    stop_diameter = next(r[3] for r in rows if r[0] == 0.0)
    lens.set_aperture(aperture_type="float_by_stop_size", value=stop_diameter)
    lens.set_field_type(field_type="angle")
    lens.add_field(y=0.0)
    lens.add_wavelength(value=wavelength_um, is_primary=True)
    return lens


def scalar(v):
    return float(np.asarray(v).reshape(-1)[0])


def focused(rows, **kw):
    """The system with its image plane at Optiland's paraxial rear focus (at the primary
    wavelength), and that back focal distance."""
    trial_gap = 10.0
    lens = build(rows, trial_gap, **kw)
    # F2 is measured from the image surface.
    bfd = trial_gap + scalar(lens.paraxial.F2())
    return build(rows, bfd, **kw), bfd


def direction(field_deg):
    theta = math.radians(field_deg)
    return np.array([0.0, math.sin(theta), math.cos(theta)])


def launch(points, d):
    """Rays through entrance-pupil-plane points with direction d, from the launch plane."""
    return [(p - (p[2] - LAUNCH_Z_MM) / d[2] * d, d) for p in points]


def beam_window(lens, epl_z, ep_radius, field_deg):
    """The transmitted beam's extent along y in the entrance-pupil plane at x = 0, from a line
    scan with Optiland's tracer: (centre, half-width) of the grid for this field angle."""
    ys = np.linspace(-40.0, 40.0, 4001) * ep_radius
    d = direction(field_deg)
    passed, _, _ = trace(lens, launch([np.array([0.0, y, epl_z]) for y in ys], d))
    if not passed.any():
        return 0.0, ep_radius
    lo, hi = ys[passed].min(), ys[passed].max()
    centre = 0.5 * (lo + hi)
    # The beam can be wider in x than in y (cat's eye): scan x through the centre too.
    across, _, _ = trace(lens, launch([np.array([y, centre, epl_z]) for y in ys], d))
    half_x = np.abs(ys[across]).max() if across.any() else 0.0
    step = ys[1] - ys[0]
    return centre, max(0.5 * (hi - lo), half_x) + 2.0 * step


def ray_grid(epl_z, centre_y, half_width, d):
    """GRID x GRID rays through cell centres of a square in the entrance-pupil plane."""
    ticks = ((np.arange(GRID) + 0.5) / GRID * 2.0 - 1.0) * half_width
    return [
        (i, j, *ray)
        for j, py in enumerate(ticks)
        for i, px in enumerate(ticks)
        for ray in launch([np.array([px, centre_y + py, epl_z])], d)
    ]


def trace(lens, rays, wavelength_um=WAVELENGTH_UM):
    o = np.array([r[0] for r in rays])
    d = np.array([r[1] for r in rays])
    n = len(rays)
    real = RealRays(o[:, 0], o[:, 1], o[:, 2], d[:, 0], d[:, 1], d[:, 2], np.ones(n), np.full(n, wavelength_um))
    lens.surfaces.trace(real, skip=1)
    x, y, inten = (np.asarray(a, dtype=float) for a in (real.x, real.y, real.i))
    passed = (inten > 0) & np.isfinite(x) & np.isfinite(y)
    return passed, x, y


def lens_record(name, max_field_deg):
    rows = read_rows(ROOT / "data" / "lenses" / name)
    lens, image_gap = focused(rows)
    p = lens.paraxial
    positions = np.asarray(lens.surfaces.positions, dtype=float).reshape(-1)
    front_z, image_z = positions[1], positions[-1]
    epl_z = front_z + scalar(p.EPL())
    epd = scalar(p.EPD())
    per_field, stored = [], []
    for k in range(FIELDS):
        field_deg = max_field_deg * k / (FIELDS - 1)
        centre_y, half = beam_window(lens, epl_z, 0.5 * epd, field_deg)
        rays = ray_grid(epl_z, centre_y, half, direction(field_deg))
        passed, x, y = trace(lens, [r[2:] for r in rays])
        per_field.append(
            {
                "field_deg": field_deg,
                "grid_centre_y_mm": float(centre_y),
                "grid_half_width_mm": float(half),
                "passed": int(passed.sum()),
                "mean_image_y_mm": float(np.mean(y[passed])) if passed.any() else None,
            }
        )
        stored += [
            {
                "field_deg": field_deg,
                "origin_mm": [float(v) for v in r[2]],
                "direction": [float(v) for v in r[3]],
                "passed": bool(passed[m]),
                "image_mm": [float(x[m]), float(y[m])] if passed[m] else None,
            }
            for m, r in enumerate(rays)
            if r[0] % STORE_EVERY == 0 and r[1] % STORE_EVERY == 0
        ]
    return {
        "file": name,
        "front_vertex_z_mm": float(front_z),
        "image_z_mm": float(image_z),
        "efl_mm": scalar(p.f2()),
        "bfd_mm": float(image_gap),
        "entrance_pupil_z_mm": float(epl_z - front_z),
        "entrance_pupil_diameter_mm": epd,
        "exit_pupil_z_mm": float(image_z + scalar(p.XPL()) - front_z),
        "exit_pupil_diameter_mm": abs(scalar(p.XPD())),
        "f_number": scalar(p.FNO()),
        "grid": {"per_axis": GRID, "fields": FIELDS, "max_field_deg": max_field_deg},
        "per_field": per_field,
        "rays": stored,
    }


def illumination_rows(lens):
    """Per field angle: transmitted count, vignetting V = A_perp(theta)/A_perp(0) and relative
    illumination RI = V * f^2 sin(theta) / (h dh/dtheta) (papers/real-lens-systems.md section 4)."""
    fields = lens["per_field"]
    theta = np.radians([f["field_deg"] for f in fields])
    h = np.array([f["mean_image_y_mm"] if f["mean_image_y_mm"] is not None else np.nan for f in fields])
    dh = np.gradient(h, theta)
    count0 = fields[0]["passed"]
    rows = []
    for k, f in enumerate(fields):
        cell_ratio = (f["grid_half_width_mm"] / fields[0]["grid_half_width_mm"]) ** 2
        v = f["passed"] * cell_ratio * math.cos(theta[k]) / count0
        ri = 1.0 if k == 0 else v * lens["efl_mm"] ** 2 * math.sin(theta[k]) / (h[k] * dh[k])
        rows.append((f["field_deg"], f["passed"], v, ri, math.cos(theta[k]) ** 4))
    return rows


def print_tables(record):
    for lens in record["lenses"]:
        print(f"\n{lens['file']}\n\n| field (deg) | rays passed | V | RI | cos^4 |\n|---|---|---|---|---|")
        for field_deg, passed, v, ri, cos4 in illumination_rows(lens):
            print(f"| {field_deg:.1f} | {passed} | {v:.4f} | {ri:.4f} | {cos4:.4f} |")


def cauchy_index(n_d, v_d, wavelength_nm):
    """camsim's two-term Cauchy law through n_d with the Abbe constraint (papers/real-lens-systems.md
    section 10), restated here only to hand Optiland camsim's indices as ideal materials."""
    lc, ld, lf = (nm for _, nm in LINES_NM)
    b = (n_d - 1.0) / (v_d * (lf**-2 - lc**-2))
    return n_d - b / ld**2 + b / wavelength_nm**2


def dispersion_model(rows, max_field_deg, name, material_at):
    """Per line: Optiland's paraxial EFL and BFD, each glass row's index, and the real image height,
    on the d-line focal plane, of the full-field ray through the d-line paraxial entrance-pupil
    centre. `material_at(row, wavelength_nm)` gives a glass row's medium."""
    per_line = {}
    for line, nm in LINES_NM:
        um = nm / 1000.0
        lens, bfd = focused(rows, material_of=lambda row, nm=nm: material_at(row, nm), wavelength_um=um)
        per_line[line] = (lens, bfd, um)
    d_lens, d_bfd, _ = per_line["d"]
    positions = np.asarray(d_lens.surfaces.positions, dtype=float).reshape(-1)
    front_z, image_z = positions[1], positions[-1]
    epl_z = front_z + scalar(d_lens.paraxial.EPL())
    ray = launch([np.array([0.0, 0.0, epl_z])], direction(max_field_deg))[0]
    glass_rows = [k for k, r in enumerate(rows) if r[0] != 0.0 and r[2] > 1.0]
    lines = []
    for line, nm in LINES_NM:
        lens, bfd, um = per_line[line]
        # The line's own materials, the d-line image plane: same geometry, gap = the d-line BFD.
        at_d_plane = build(rows, d_bfd, material_of=lambda row, nm=nm: material_at(row, nm), wavelength_um=um)
        passed, x, y = trace(at_d_plane, [ray], um)
        assert passed[0], f"{name} {line}: the chief ray is blocked"
        n_rows = at_d_plane.surfaces.n(um)
        lines.append(
            {
                "line": line,
                "wavelength_nm": nm,
                "efl_mm": scalar(lens.paraxial.f2()),
                "bfd_mm": float(bfd),
                "glass_index": {str(k): scalar(np.asarray(n_rows).reshape(-1)[k + 1]) for k in glass_rows},
                "chief_image_y_mm": float(y[0]),
            }
        )
    return {
        "model": name,
        "image_z_mm": float(image_z),
        "chief_ray": {"origin_mm": [float(v) for v in ray[0]], "direction": [float(v) for v in ray[1]]},
        "lines": lines,
    }


def catalog_glass(name, reference):
    m = Material(name, reference=reference)
    n_c, n_d, n_f = (scalar(m.n(nm / 1000.0)) for _, nm in LINES_NM)
    return {
        "glass": name,
        "reference": reference,
        "n_d": n_d,
        "v_d": (n_d - 1.0) / (n_f - n_c),
        "partial_dispersion_f_d": (n_f - n_d) / (n_f - n_c),
    }


def dispersion_record():
    name, max_field_deg = DISPERSED_LENS
    rows = read_rows(ROOT / "data" / "lenses" / name)
    models = [
        # Optiland's own glass model from n_d and V_d (Buchdahl, its recommended one).
        ("optiland_buchdahl", lambda row, nm: AbbeMaterial(n=row[2], abbe=row[4], model="buchdahl")),
        # Optiland's legacy polynomial fit (its 0.6 default).
        ("optiland_polynomial", lambda row, nm: AbbeMaterial(n=row[2], abbe=row[4], model="polynomial")),
        # camsim's Cauchy indices, handed to Optiland as ideal materials per line.
        ("camsim_cauchy_as_ideal", lambda row, nm: IdealMaterial(n=cauchy_index(row[2], row[4], nm))),
    ]
    return {
        "file": name,
        "field_deg": max_field_deg,
        "models": [dispersion_model(rows, max_field_deg, *m) for m in models],
        "catalog_glasses": [catalog_glass(*g) for g in CATALOG_GLASSES],
    }


def print_dispersion(record):
    disp = record["dispersion"]
    print(f"\n{disp['file']} per line (EFL, BFD, focus shift from d, chief-ray height at the d focus)")
    for m in disp["models"]:
        d = next(l for l in m["lines"] if l["line"] == "d")
        for l in m["lines"]:
            print(
                f"{m['model']:24s} {l['line']}: EFL {l['efl_mm']:.6f} BFD {l['bfd_mm']:.6f} "
                f"shift {l['bfd_mm'] - d['bfd_mm']:+.6f} y {l['chief_image_y_mm']:.6f} "
                f"n {[round(v, 6) for v in l['glass_index'].values()]}"
            )
    for g in disp["catalog_glasses"]:
        print(f"catalogue {g['glass']} ({g['reference']}): n_d {g['n_d']:.5f} V_d {g['v_d']:.2f} P_F,d {g['partial_dispersion_f_d']:.4f}")


def main():
    record = {
        "optiland_version": version("optiland"),
        "numpy_version": np.__version__,
        "launch_z_mm": LAUNCH_Z_MM,
        "lenses": [lens_record(*spec) for spec in LENSES],
        "dispersion": dispersion_record(),
    }
    tmp = OUT.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(record, separators=(",", ":")) + "\n")
    tmp.replace(OUT)
    for lens in record["lenses"]:
        print(lens["file"], {k: round(v, 6) for k, v in lens.items() if k.endswith("_mm") or k == "f_number"})
    print_tables(record)
    print_dispersion(record)
    return 0


def speed(n=200_000, repeats=3):
    """Optiland's real-ray trace speed through the double-Gauss (rays/s per wall and per CPU second,
    best of `repeats`);
    `python compare_optiland.py --speed`. The first trace compiles numba kernels and is not timed."""
    import time

    rows = read_rows(ROOT / "data" / "lenses" / "dgauss.50mm.dat")
    lens, _ = focused(rows)
    p = lens.paraxial
    epl_z = scalar(p.EPL())
    rng = np.random.default_rng(0)
    r = 0.5 * scalar(p.EPD())

    def batch():
        pts = np.column_stack([rng.uniform(-r, r, n), rng.uniform(-r, r, n), np.full(n, epl_z)])
        theta = np.radians(rng.uniform(0.0, 22.0, n))
        d = np.column_stack([np.zeros(n), np.sin(theta), np.cos(theta)])
        o = pts - ((pts[:, 2] - LAUNCH_Z_MM) / d[:, 2])[:, None] * d
        return RealRays(o[:, 0], o[:, 1], o[:, 2], d[:, 0], d[:, 1], d[:, 2], np.ones(n), np.full(n, WAVELENGTH_UM))

    lens.surfaces.trace(batch(), skip=1)
    best, best_cpu = math.inf, math.inf
    for _ in range(repeats):
        rays = batch()
        t0, c0 = time.perf_counter(), time.process_time()
        lens.surfaces.trace(rays, skip=1, record=False)
        best = min(best, time.perf_counter() - t0)
        best_cpu = min(best_cpu, time.process_time() - c0)
    print(
        f"optiland {version('optiland')}: {n / best:.3e} real rays/s wall, {n / best_cpu:.3e} per CPU "
        f"second through dgauss.50mm.dat (numpy backend, {n} rays a call, best of {repeats})"
    )


if __name__ == "__main__":
    if "--speed" in sys.argv:
        speed()
        sys.exit(0)
    sys.exit(main())
