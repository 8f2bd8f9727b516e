#!/usr/bin/env bash
# The library's and the Python binding's duplicate pairs (issue 20 E): `duplicates` over a copy of
# src/ and python/src/ alone, so that pairs within and between the two are counted and nothing
# else. Prints every row; the non-boilerplate ones are the count that issue 20 bounds (≤ 6), each
# named with its reason in validation/surface/duplicates-allowed.md.
set -euo pipefail
cd "$(dirname "$0")/../.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/python"
cp -r src "$tmp/src"
cp -r python/src "$tmp/python/src"
out=$(duplicates --repo "$tmp" --most 200 --seconds 120)
echo "$out" | sed "s#$tmp/##g"
echo "non-boilerplate pairs: $(echo "$out" | grep -E '^D[0-9]+ ' | grep -vc boilerplate || true)"
