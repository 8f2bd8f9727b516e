#!/usr/bin/env bash
# Coverage-guided fuzzing with AFL++ (issue 22 B): the targets of fuzz/afl/ (scene, exr,
# dataset-spec, lens), each run on one core until EXECS executions or SECONDS of wall time, whichever
# comes first (the issue's long campaign: 10^6 executions or an hour), seeded with the repository's own
# inputs and a JSON dictionary of the scene and dataset keys. Crashes and hangs land in
# validation/fuzz/afl-out/<target>/default/{crashes,hangs}; the fuzzer_stats line of each run is
# appended to validation/fuzz/afl.log.
#
#   validation/fuzz/afl.sh [EXECS] [SECONDS] [TARGET...]   (defaults 1000000, 3600, all four)
#
# Installs cargo-afl (crates.io) when missing; `cargo afl config --build` compiles AFL++'s runtime
# from the source bundled in cargo-afl. Needs make and a C compiler. Runs as any user; as root it
# lets AFL++ skip the CPU-governor and core-pattern checks it cannot fix in a container.
set -euo pipefail
repo="$(cd "$(dirname "$0")/../.." && pwd)"
execs="${1:-1000000}"; shift || true
secs="${1:-3600}"; shift || true
targets=("$@"); [ ${#targets[@]} -gt 0 ] || targets=(scene exr dataset_spec lens)
work="$repo/validation/fuzz/afl-out"
log="$repo/validation/fuzz/afl.log"

command -v cargo-afl >/dev/null || cargo install --locked cargo-afl
cargo afl config --build >/dev/null 2>&1 || true   # already built: it says so and exits non-zero
afl_bin="$(dirname "$(ls -d "${XDG_DATA_HOME:-$HOME/.local/share}"/afl.rs/*/afl.rs-*/afl/bin/afl-fuzz | tail -n 1)")"
cd "$repo/fuzz/afl"
cargo afl build --release --locked

seeds="$work/seeds"
rm -rf "$seeds"; mkdir -p "$seeds/scene" "$seeds/exr" "$seeds/dataset_spec" "$seeds/lens"
cp "$repo"/data/scenes/*.json "$repo"/data/scenes/bench/*.json "$seeds/scene/"
cp "$repo"/data/datasets/*.json "$seeds/dataset_spec/"
cp "$repo"/data/lenses/*.dat "$seeds/lens/"
target/release/seeds "$seeds/exr"
# A dictionary of every key and string value in the stored scenes and specs, so mutations
# reach past the JSON syntax into the validators.
dict="$work/json.dict"
python3 - "$repo" >"$dict" <<'PY'
import json, pathlib, sys
root = pathlib.Path(sys.argv[1]); words = set()
def walk(v):
    if isinstance(v, dict):
        for k, x in v.items(): words.add(k); walk(x)
    elif isinstance(v, list):
        for x in v: walk(x)
    elif isinstance(v, str) and len(v) < 40: words.add(v)
for p in [*root.glob("data/scenes/**/*.json"), *root.glob("data/datasets/*.json")]:
    walk(json.loads(p.read_text()))
for t in ['{', '}', '[', ']', ':', ',', 'null', 'true', 'false', '-1', '0', '1e308', '-0', '1e-320', 'NaN']:
    words.add(t)
for i, w in enumerate(sorted(words)):
    print(f'k{i}="' + w.replace('\\', '\\\\').replace('"', '\\"') + '"')
PY

# Lens files are numbers and comments: tokens that reach the row checks (stop, sign, glass).
lens_dict="$work/lens.dict"
printf '%s\n' 'k0="0"' 'k1="-0"' 'k2="1e308"' 'k3="1e-320"' 'k4="NaN"' 'k5="inf"' 'k6="#"' \
  'k7="1.0"' 'k8=" "' 'k9="\x0a"' 'k10="-1"' 'k11="1.5"' >"$lens_dict"

export AFL_NO_UI=1 AFL_SKIP_CPUFREQ=1 AFL_I_DONT_CARE_ABOUT_MISSING_CRASHES=1
for t in "${targets[@]}"; do
  out="$work/$t"; rm -rf "$out"
  extra=(); case "$t" in exr) ;; lens) extra=(-x "$lens_dict") ;; *) extra=(-x "$dict") ;; esac
  # -t 1000: an input that takes over a second is a hang (a scene parse takes microseconds).
  cargo afl fuzz -i "$seeds/$t" -o "$out" -E "$execs" -V "$secs" -t 1000 -m none "${extra[@]}" \
    -- "target/release/$t" >"$out.log" 2>&1 || { echo "afl-fuzz $t failed:"; tail -20 "$out.log"; exit 1; }
  s="$out/default/fuzzer_stats"
  line="$(date -u +%FT%TZ) $(git -C "$repo" rev-parse --short HEAD) target=$t secs=$secs"
  for k in execs_done execs_per_sec corpus_count bitmap_cvg saved_crashes saved_hangs edges_found total_edges; do
    line+=" $k=$(awk -v k="$k" '$1==k {print $3}' "$s")"
  done
  echo "$line" | tee -a "$log"
  # The committed corpus (replayed by `cargo test`): the queue minimised to the inputs that keep
  # its coverage, named by content hash (AFL's id:…,src:… names are not portable file names).
  min="$work/$t-min"; rm -rf "$min"
  # (the bash afl-cmin: cargo-afl's default Python one finds no tuples in persistent-mode targets)
  PATH="$afl_bin:$PATH" "$afl_bin/afl-cmin.bash" -i "$out/default/queue" -o "$min" -t 1000 -m none \
    -- "target/release/$t" >"$min.log" 2>&1
  # Only the hash-named files are AFL's; hand-made ones (tests/fuzz_corpus/lens/no-stop, ...) stay.
  corpus="$repo/tests/fuzz_corpus/$t"; mkdir -p "$corpus"
  for f in "$corpus"/*; do if [[ "$(basename "$f")" =~ ^[0-9a-f]{16}$ ]]; then rm -f "$f"; fi; done
  for f in "$min"/*; do cp "$f" "$corpus/$(sha256sum "$f" | cut -c1-16)"; done
  echo "  corpus: $(ls "$corpus" | wc -l) files, $(du -sh "$corpus" | cut -f1)" | tee -a "$log"
done
