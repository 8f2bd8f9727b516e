#!/usr/bin/env bash
# Build the Python wheel and sdist (maturin), install the wheel in a fresh virtual environment, then
# type-check (mypy --strict) and run its pytest suite (python/tests/), the Mitsuba 3 client example
# included. `.ci/run` calls this after `cargo test --locked`, so the CLI-agreement tests find
# target/debug/camsim.
#
#   python/run_tests.sh [--no-mitsuba] [pytest args...]
#
# VENV=DIR reuses (or creates) that venv instead of a temporary one; CAMSIM=PATH names the CLI.
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
mitsuba=1
if [ "${1:-}" = "--no-mitsuba" ]; then mitsuba=0; shift; fi

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
venv="${VENV:-$tmp/venv}"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
py="$venv/bin/python"
"$py" -m pip --version

start=$(date +%s)
# What users get is what is tested: maturin builds the abi3 wheel (and the sdist, which must
# build too), and the venv installs that wheel file, not the source tree.
# CAMSIM_WHEEL_PROFILE=dev (set by .ci/run) builds the extension in cargo's dev profile (the
# camsim crate at opt-level 3, see Cargo.toml), whose dependencies `cargo test` has already
# compiled in the shared target/debug: a clean CI run then does not compile every dependency a
# second time for the release-like `wheel` profile that users get. (The test profile cannot
# build a cdylib: `cargo rustc --profile test` makes a test harness.)
"$py" -m pip install --quiet "maturin>=1.16,<2"
dist="$tmp/dist"
profile=()
if [ -n "${CAMSIM_WHEEL_PROFILE:-}" ]; then profile=(--profile "$CAMSIM_WHEEL_PROFILE"); fi
(cd "$repo/python" && "$venv/bin/maturin" build --locked --quiet "${profile[@]}" --out "$dist" \
  && "$venv/bin/maturin" sdist --out "$dist")
wheel="$(ls "$dist"/camsim-*-abi3-*.whl)"
ls -l "$dist"
# --force-reinstall: a reused venv (VENV=) holds an older build of the same version.
"$py" -m pip install --quiet --force-reinstall --no-deps "$wheel"
"$py" -m pip install --quiet "$wheel[test]"
echo "camsim Python package installed in $(( $(date +%s) - start )) s"
if [ "$mitsuba" = 1 ]; then
  start=$(date +%s)
  "$py" -m pip install --quiet "mitsuba==3.9.1"
  echo "mitsuba 3.9.1 installed in $(( $(date +%s) - start )) s"
fi

if [ -z "${CAMSIM:-}" ]; then
  [ -x "$repo/target/debug/camsim" ] || (cd "$repo" && cargo build --locked --quiet)
  export CAMSIM="$repo/target/debug/camsim"
fi
cd "$repo/python"
# The stubs the wheel ships are the ones checked, and mypy --strict passes on them, the tests and
# examples/python ([tool.mypy] in pyproject.toml), before any test runs.
site="$("$py" -I -c 'import camsim, os; print(os.path.dirname(camsim.__file__))')"
for f in py.typed __init__.pyi _native.pyi; do cmp "camsim/$f" "$site/$f"; done
start=$(date +%s)
"$py" -m pip install --quiet "mypy>=2.5,<3"
"$venv/bin/mypy" --cache-dir "$repo/target/mypy-cache/stubs"
# The wrappers' implementation against the compiled module's stubs (a run of its own: beside
# __init__.pyi, mypy reads the stub for `camsim`).
"$venv/bin/mypy" --cache-dir "$repo/target/mypy-cache/impl" camsim/__init__.py
# stubtest: the installed package's signatures (parameter names, kinds, defaults; the wrappers'
# and the compiled module's) are the stubs' (run outside python/, which holds the source package).
(cd "$tmp" && "$py" -m mypy.stubtest camsim)
echo "mypy --strict and stubtest in $(( $(date +%s) - start )) s (install included)"
# The pytest script, not `python -m pytest`: the latter puts the cwd (python/, holding the source
# package camsim/ without its built extension) first on sys.path.
"$venv/bin/pytest" tests -ra "$@"
