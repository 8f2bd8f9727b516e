#!/usr/bin/env bash
# Counts the library's public items (issue 20 D) from rustdoc's JSON output, which lists exactly
# what a dependent crate can name: modules, types, functions, constants, fields, variants and
# inherent methods that are reachable from the crate root (rustdoc strips the rest). Impl blocks
# and trait-impl members (Display::fmt, ...) are not counted; re-exports (`pub use`) count once
# each, as a name a user can write. Needs the nightly toolchain (rustdoc JSON is unstable) and
# python3. Usage: validation/surface/count.sh [--by-module]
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
if "--by-module" in sys.argv:
    by = collections.Counter()
    for i in items:
        f = (i.get("span") or {}).get("filename", "?")
        parts = f.split("/")
        by[parts[1].removesuffix(".rs") if len(parts) > 2 else f] += 1
    for k, v in by.most_common():
        print(f"  {k}: {v}")
PY
