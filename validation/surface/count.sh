#!/usr/bin/env bash
# Counts the library's public items (issue 20 D) from rustdoc's JSON output, which lists exactly
# what a dependent crate can name: modules, types, functions, constants, fields, variants and
# inherent methods that are reachable from the crate root (rustdoc strips the rest). Impl blocks
# and trait-impl members (Display::fmt, ...) are not counted; re-exports (`pub use`) count once
# each, as a name a user can write. Needs the nightly toolchain (rustdoc JSON is unstable) and
# python3. Usage: validation/surface/count.sh [--at REV] [--by-module]
# The total counts an item defined in a private module and re-exported twice: once as the item
# (rustdoc lists it, under its definition's span) and once as the `pub use`. The last two lines
# print the count with each such item counted once (the names a user can write) and the count
# without struct fields and re-exports (the measure of issue 20, which said "roughly 1,190").
set -euo pipefail
cd "$(dirname "$0")/../.."
json=target/doc/camsim.json
if [ "${1:-}" = "--at" ]; then
    # An older revision, as a renderer depending on it with `default-features = false` got it
    # (before the workspace split the CLI was a default feature of the library).
    rev="$2"; shift 2
    tree="$(mktemp -d)"
    trap 'git worktree remove --force "$tree"' EXIT
    git worktree add --quiet --detach "$tree" "$rev"
    repo="$PWD"
    (cd "$tree" && CARGO_TARGET_DIR="$repo/target/surface-at" cargo +nightly rustdoc --quiet --locked \
        -p camsim --lib --no-default-features -- -Z unstable-options --output-format json)
    json=target/surface-at/doc/camsim.json
else
    cargo +nightly rustdoc --quiet --locked -p camsim --lib -- -Z unstable-options --output-format json
fi
python3 - "$json" "$@" <<'PY'
import json, sys, collections
doc = json.load(open(sys.argv[1]))
counted = {"module", "struct", "enum", "union", "function", "trait", "trait_alias", "constant",
           "static", "type_alias", "struct_field", "variant", "assoc_const", "assoc_type",
           "macro", "use"}
items = [i for i in doc["index"].values()
         if i["crate_id"] == 0 and i["visibility"] == "public"
         and next(iter(i["inner"])) in counted and i["id"] != doc["root"]]
print(f"public items: {len(items)}")
# Items reachable through `pub mod` chains alone; a re-export whose target is not among them
# names an item that has no other path.
idx = doc["index"]
by_def = set()
def walk(mid):
    for c in idx[str(mid)]["inner"]["module"]["items"]:
        it = idx.get(str(c))
        if it and it["visibility"] == "public" and "use" not in it["inner"]:
            by_def.add(c)
            if "module" in it["inner"]:
                walk(c)
walk(doc["root"])
hidden = {i["inner"]["use"]["id"] for i in items if "use" in i["inner"]
          and i["inner"]["use"]["id"] is not None and str(i["inner"]["use"]["id"]) in idx
          and idx[str(i["inner"]["use"]["id"])]["crate_id"] == 0
          and i["inner"]["use"]["id"] not in by_def}
print(f"public items, each re-exported item of a private module once: {len(items) - len(hidden)}")
# The issue's own count ("roughly 1,190" at b1d50f3; this line gives 1,159 there): the items a
# user writes by name (types, functions, methods, constants, modules), without the fields of
# public structs and without the re-export names.
named = [i for i in items if next(iter(i["inner"])) not in ("struct_field", "use")]
print(f"public items without struct fields and re-exports: {len(named)}")
if "--by-module" in sys.argv:
    by = collections.Counter()
    for i in items:
        f = (i.get("span") or {}).get("filename", "?")
        parts = f.split("/")
        by[parts[1].removesuffix(".rs") if len(parts) > 2 else f] += 1
    for k, v in by.most_common():
        print(f"  {k}: {v}")
PY
