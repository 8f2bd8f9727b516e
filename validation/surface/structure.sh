#!/usr/bin/env bash
# Structure counts for issue 20 C: files over 500 lines, functions over 100 lines, and upward
# imports between the library's top-level modules. No build needed (python3 only).
#
# Method (unit-test modules in their own `*_tests.rs` files are skipped, as tests/ is):
# - Files: every `.rs` under the library and application sources (src/, crates/*/src,
#   python/src), whole file including its unit tests, over 500 lines.
# - Functions: a brace-depth scan of the same files with `#[cfg(test)]` items cut out (a test
#   module is not library code). A function starts at a line whose code begins with
#   `[pub[(..)]] [const] [async] [unsafe] [extern ".."] fn NAME` and ends where the brace depth
#   returns to its starting value; comments, string and char literals are blanked first so
#   their braces do not count. Length = lines from the `fn` line to the closing brace.
#   Trait method declarations without a body (`;` before any `{`) are skipped.
# - Upward imports: in the library (src/, test modules cut out), each distinct pair (file, module
#   M) where the file names `crate::M` (in a `use` or a path, `use crate::{M::..}` included) and M
#   sits on a higher floor than the file's own top-level module. Floors, bottom first:
FLOORS='param tagged lanes geometry image | io | optics | stats | sampling | camera | scene | render | oracle | export | ops'
# A module may import from its own floor or any floor below.
#
# Usage: validation/surface/structure.sh [--list]   (--list names every offender)
set -euo pipefail
cd "$(dirname "$0")/../.."
FLOORS="$FLOORS" python3 - "$@" <<'PY'
import os, re, sys
listing = "--list" in sys.argv
roots = ["src", "crates/camsim-lab/src", "crates/camsim-cli/src", "python/src"]
# `*_tests.rs` files are unit-test modules (`#[cfg(test)] mod x_tests;`), test code like tests/:
# not counted, as a `#[cfg(test)]` module inside a file is not.
files = sorted(os.path.join(d, f) for r in roots if os.path.isdir(r)
               for d, _, fs in os.walk(r) for f in fs
               if f.endswith(".rs") and not f.endswith("_tests.rs"))

def blank(text):
    """Comments, strings and chars replaced by spaces (newlines kept)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i); j = n if j < 0 else j
            out.append(" " * (j - i)); i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2); j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j])); i = j
        elif c == "r" and re.match(r'r#*"', text[i:i + 10]) and (i == 0 or not (text[i-1].isalnum() or text[i-1] == "_")):
            m = re.match(r'r(#*)"', text[i:]); end = '"' + m.group(1)
            j = text.find(end, i + len(m.group(0))); j = n if j < 0 else j + len(end)
            out.append(re.sub(r"[^\n]", " ", text[i:j])); i = j
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            out.append(re.sub(r"[^\n]", " ", text[i:j + 1])); i = j + 1
        elif c == "'":
            m = re.match(r"'(\\.[^']*|[^\\'])'", text[i:])
            if m:
                out.append(" " * len(m.group(0))); i += len(m.group(0))
            else:
                out.append(c); i += 1
        else:
            out.append(c); i += 1
    return "".join(out)

def cut_tests(lines):
    """Drop items annotated #[cfg(test)] (the attribute line through the item's end)."""
    keep, i = [], 0
    while i < len(lines):
        if lines[i].strip() == "#[cfg(test)]":
            depth, j, opened = 0, i + 1, False
            while j < len(lines):
                depth += lines[j].count("{") - lines[j].count("}")
                opened |= "{" in lines[j]
                if (opened and depth <= 0) or (not opened and lines[j].rstrip().endswith(";")):
                    break
                j += 1
            keep.extend([""] * (j - i + 1)); i = j + 1
        else:
            keep.append(lines[i]); i += 1
    return keep

FN = re.compile(r'^\s*(pub(\([^)]*\))?\s+)?(const\s+)?(async\s+)?(unsafe\s+)?(extern\s+\S+\s+)?fn\s+(\w+)')
long_files, long_fns, upward = [], [], []
floors = {m: k for k, group in enumerate(os.environ["FLOORS"].split("|")) for m in group.split()}
for path in files:
    raw = open(path, encoding="utf-8").read()
    n_lines = raw.count("\n")
    if n_lines > 500:
        long_files.append((n_lines, path))
    lines = cut_tests(blank(raw).split("\n"))
    for i, line in enumerate(lines):
        m = FN.match(line)
        if not m:
            continue
        depth, j, opened = 0, i, False
        while j < len(lines):
            seg = lines[j] if j > i else lines[j][m.end():]
            if not opened and ";" in seg and ("{" not in seg or seg.index(";") < seg.index("{")):
                break
            depth += seg.count("{") - seg.count("}")
            opened |= "{" in seg
            if opened and depth <= 0:
                break
            j += 1
        if opened and j - i + 1 > 100:
            long_fns.append((j - i + 1, f"{path}:{i + 1} {m.group(7)}"))
    if path.startswith("src/"):
        rel = path[len("src/"):]
        own = rel.split("/")[0].removesuffix(".rs")
        if own in floors:
            code = "\n".join(lines)
            names = set(re.findall(r"\bcrate::(\w+)", code))
            for group in re.findall(r"\bcrate::\{([^}]*)\}", code):
                names |= set(re.findall(r"(?:^|,)\s*(\w+)", group))
            for t in sorted(names):
                if t in floors and floors[t] > floors[own]:
                    upward.append(f"{path} -> {t}")

print(f"files over 500 lines: {len(long_files)}")
if listing:
    for n, p in sorted(long_files, reverse=True): print(f"  {n:5} {p}")
print(f"functions over 100 lines: {len(long_fns)}")
if listing:
    for n, p in sorted(long_fns, reverse=True): print(f"  {n:5} {p}")
print(f"upward imports: {len(upward)}")
if listing:
    for u in upward: print(f"  {u}")
PY
