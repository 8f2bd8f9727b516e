#!/usr/bin/env bash
# Counts the library's public items (issue 20 D) from rustdoc's JSON output, which lists exactly
# what a dependent crate can name: modules, types, functions, constants, fields, variants and
# inherent methods that are reachable from the crate root (rustdoc strips the rest). Impl blocks
# and trait-impl members (Display::fmt, ...) are not counted; re-exports (`pub use`) count once
# each, as a name a user can write. Needs the nightly toolchain (rustdoc JSON is unstable) and
# python3. Usage: validation/surface/count.sh [--by-module]
# The total counts an item defined in a private module and re-exported twice: once as the item
# (rustdoc lists it, under its definition's span) and once as the `pub use`. The last line also
# prints the count with each such item counted once (the names a user can write).
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo +nightly rustdoc --quiet --locked -p camsim --lib -- -Z unstable-options --output-format json
python3 - "$@" <<'PY'
import json, sys, collections
doc = json.load(open("target/doc/camsim.json"))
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
if "--by-module" in sys.argv:
    by = collections.Counter()
    for i in items:
        f = (i.get("span") or {}).get("filename", "?")
        parts = f.split("/")
        by[parts[1].removesuffix(".rs") if len(parts) > 2 else f] += 1
    for k, v in by.most_common():
        print(f"  {k}: {v}")
PY
