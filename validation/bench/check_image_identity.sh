#!/usr/bin/env bash
# Compare `camsim check-image --json` of two camsim binaries byte for byte on stored references
# (data/mitsuba, data/cycles) and on camsim renders of two 96×64 scenes, with and without the CoC
# fit, and time both binaries side by side (issue 24 A: verdicts and p-values must stay bitwise).
#
#   validation/bench/check_image_identity.sh OLD_CAMSIM NEW_CAMSIM [WORKDIR]
#
# Exit 0 when every output is identical. Prints one line per case: identical/DIFFERENT, and the
# wall and user seconds of old and new (run alternately, so they share the machine's load).
set -euo pipefail
old=$1
new=$2
work=${3:-$(mktemp -d)}
root=$(cd "$(dirname "$0")/../.." && pwd)
mkdir -p "$work"

# Two 96×64 layered scenes (mitsuba_dof_layers with its field of view kept, oracle_occlusion at a
# finer pixel grid), rendered by camsim at 1024 spp.
python3 - "$root" "$work" <<'EOF'
import json, sys
root, work = sys.argv[1], sys.argv[2]
for name in ["mitsuba_dof_layers", "oracle_occlusion"]:
    s = json.load(open(f"{root}/data/scenes/{name}.json"))
    cam = s["camera"]
    if name == "mitsuba_dof_layers":  # keep the field of view: 27 mm of 36 at 96 of 128 px
        cam["sensor_width_mm"] = cam.get("sensor_width_mm", 36.0) * 96 / cam["resolution_px"][0]
    cam["resolution_px"] = [96, 64]
    json.dump(s, open(f"{work}/{name}_96.json", "w"), indent=1)
EOF
for name in mitsuba_dof_layers oracle_occlusion; do
  [ -f "$work/${name}_96.exr" ] || "$new" render "$work/${name}_96.json" --spp 1024 --seed 5 \
    --out "$work/${name}_96.exr" >/dev/null
done

# case: label | scene | image | extra flags
cases=(
  "dof_layers_96 fit|$work/mitsuba_dof_layers_96.json|$work/mitsuba_dof_layers_96.exr|--spp 1024"
  "dof_layers_96 no-fit|$work/mitsuba_dof_layers_96.json|$work/mitsuba_dof_layers_96.exr|--spp 1024 --no-fit"
  "occlusion_96 fit|$work/oracle_occlusion_96.json|$work/oracle_occlusion_96.exr|--spp 1024"
  "occlusion_96 wrong spp|$work/oracle_occlusion_96.json|$work/oracle_occlusion_96.exr|--spp 256 --no-fit"
  "dof_layers_96 f64 acc|$work/mitsuba_dof_layers_96.json|$work/mitsuba_dof_layers_96.exr|--spp 1024 --no-fit --accumulator f64 --pit-seed 3"
  "mitsuba_dof_layers|$root/data/scenes/mitsuba_dof_layers.json|$root/data/mitsuba/mitsuba_dof_layers.exr|--spp 4096 --no-fit"
  "mitsuba_dof_layers fit|$root/data/scenes/mitsuba_dof_layers.json|$root/data/mitsuba/mitsuba_dof_layers.exr|--spp 4096"
)
# The Cycles references in the exact class (cycles_mixed has a sphere; cycles_motion_triangle's
# oblique motion has had a closed form since issue 19, its oracle ~1.5 s).
for ref in anamorphic hexagon_focal hexagon_physical motion_box motion_triangle pentagon_bokeh rolling; do
  cases+=("cycles_$ref|$root/data/scenes/cycles_$ref.json|$root/data/cycles/cycles_$ref.exr|--spp 4096 --no-fit")
done
cases+=("cycles_rolling fit|$root/data/scenes/cycles_rolling.json|$root/data/cycles/cycles_rolling.exr|--spp 4096")

status=0
run() { # binary out flags...
  local bin=$1 out=$2
  shift 2
  local t0 t1
  t0=$(date +%s.%N)
  "$bin" check-image "$@" --json >"$out" 2>/dev/null || true
  t1=$(date +%s.%N)
  echo "$t1 - $t0" | bc
}
for c in "${cases[@]}"; do
  IFS='|' read -r label scene image flags <<<"$c"
  # shellcheck disable=SC2086
  t_old=$(run "$old" "$work/old.json" $flags "$scene" "$image")
  # shellcheck disable=SC2086
  t_new=$(run "$new" "$work/new.json" $flags "$scene" "$image")
  if cmp -s "$work/old.json" "$work/new.json" && [ -s "$work/old.json" ]; then
    verdict=identical
  else
    verdict=DIFFERENT
    status=1
  fi
  printf '%-28s %-10s old %6.2f s  new %6.2f s  (load %s)\n' "$label" "$verdict" "$t_old" "$t_new" \
    "$(cut -d' ' -f1 /proc/loadavg)"
done
exit $status
