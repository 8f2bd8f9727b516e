#!/usr/bin/env bash
# Renders every scene under data/scenes/ and data/scenes/bench/ (at its own resolution, 4 spp,
# its own seed; the bench scenes also at 31 spp = 16 + 8 + 4 + 3, every packet width and the
# scalar tail) and computes
# the oracle image of every scene the oracle accepts, once with BEFORE and once with AFTER (two
# `camsim` binaries, e.g. built from two revisions), and compares the images channel by channel,
# bit for bit (examples/exr_diff.rs). Prints one block per image and a summary; exit 0 only when
# every channel is identical.
#
#   validation/identity/check.sh BEFORE_CAMSIM AFTER_CAMSIM [OUT_DIR]
set -euo pipefail
repo="$(cd "$(dirname "$0")/../.." && pwd)"
before="$1"; after="$2"
out="${3:-$(mktemp -d)}"
mkdir -p "$out/before" "$out/after"
# The dev profile is optimised (Cargo.toml) and shares target/debug with the tests.
(cd "$repo" && cargo build --locked --quiet --example exr_diff)
diff_bin="$repo/target/debug/examples/exr_diff"
status=0
for scene in "$repo"/data/scenes/*.json "$repo"/data/scenes/bench/*.json; do
  name="$(basename "$scene" .json)"
  kinds="render oracle"
  case "$scene" in */bench/*) name="bench_$name"; kinds="render render31" ;; esac
  for side in before after; do
    bin="${!side}"
    # A scene neither binary can render (e.g. a lens file it cannot find) is reported, not fatal.
    "$bin" render "$scene" --out "$out/$side/$name.render.exr" --spp 4 --quiet --threads 2 >/dev/null \
      || echo "$name: $side cannot render it"
    case "$name" in
      bench_*) "$bin" render "$scene" --out "$out/$side/$name.render31.exr" --spp 31 --quiet --threads 2 >/dev/null ;;
      *) "$bin" oracle "$scene" --out "$out/$side/$name.oracle.exr" >/dev/null 2>&1 || true ;;
    esac
  done
  for kind in $kinds; do
    a="$out/before/$name.$kind.exr"; b="$out/after/$name.$kind.exr"
    [ -f "$a" ] || continue
    if [ ! -f "$b" ]; then echo "$name.$kind: missing after"; status=1; continue; fi
    if report="$("$diff_bin" "$a" "$b")"; then
      echo "$name.$kind: identical"
    else
      status=1
      echo "$name.$kind: DIFFERS"
      echo "$report" | grep -v ': same$' | sed 's/^/    /'
    fi
  done
done
exit $status
