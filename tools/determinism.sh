#!/bin/sh
# The same input gives the same bytes out: runs tools/run.sh twice and compares every file it wrote
# (fits/) byte for byte. Exits 1 and lists the files that differ otherwise. Also says whether the
# outputs equal the committed fits/ (information: the committed files were made on one machine).
# When fitbench gains threads, this runs once per thread count.
set -eu
cd "$(dirname "$0")/.."
first=$(mktemp -d)
trap 'rm -rf "$first"' EXIT
committed=no
if git diff --quiet -- fits 2>/dev/null; then committed=yes; fi
tools/run.sh >/dev/null
cp -a fits/. "$first/"
tools/run.sh >/dev/null
if diff -r -q "$first" fits >/dev/null; then
  echo "fitbench determinism: two runs of tools/run.sh wrote identical bytes ($(find fits -type f | wc -l) files in fits/)"
else
  echo "fitbench determinism: FAILED: two runs of tools/run.sh differ:" >&2
  diff -r -q "$first" fits >&2 || true
  exit 1
fi
if [ "$committed" = yes ]; then
  if git diff --quiet -- fits; then
    echo "fitbench determinism: the outputs equal the committed fits/"
  else
    echo "fitbench determinism: note: the outputs differ from the committed fits/ in $(git diff --name-only -- fits | wc -l) files (git diff fits)"
  fi
fi
