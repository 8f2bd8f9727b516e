#!/usr/bin/env bash
# The library's and the Python binding's duplicate pairs (issue 20 E): `duplicates` over a copy of
# src/ and python/src/ alone, so that pairs within and between the two are counted and nothing
# else. Prints every row; the non-boilerplate ones are the count that issue 20 bounds (≤ 6), each
# named with its reason in validation/surface/duplicates-allowed.md.
# Usage: validation/surface/duplicates.sh [--check]
#   --check: exit 1 if a non-boilerplate pair's two files are not a row of the allow-list, or if
#   there are more than MAX_PAIRS of them (the allow-list names the files, not the line numbers).
set -euo pipefail
cd "$(dirname "$0")/../.."
MAX_PAIRS=${MAX_PAIRS:-6}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/python"
cp -r src "$tmp/src"
cp -r python/src "$tmp/python/src"
# Unit-test modules in their own files (`#[cfg(test)] mod x_tests;`) are test code, as tests/ is.
find "$tmp" -name '*_tests.rs' -delete
out=$(duplicates --repo "$tmp" --most 200 --seconds 120 | sed "s#$tmp/##g")
echo "$out"
pairs=$(echo "$out" | grep -E '^D[0-9]+ ' | grep -v boilerplate || true)
count=$(echo -n "$pairs" | grep -c . || true)
echo "non-boilerplate pairs: $count"
if [[ "${1:-}" == "--check" ]]; then
    status=0
    while read -r _ a _ b _; do
        [[ -z "$a" ]] && continue
        row="${a%%:*} ~ ${b%%:*}"
        if ! grep -qF "\`$row\`" validation/surface/duplicates-allowed.md; then
            echo "not in duplicates-allowed.md: $row" >&2
            status=1
        fi
    done <<< "$pairs"
    if (( count > MAX_PAIRS )); then
        echo "$count non-boilerplate pairs, more than $MAX_PAIRS (issue 20 E)" >&2
        status=1
    fi
    exit $status
fi
