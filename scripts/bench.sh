#!/usr/bin/env bash
# `make bench`: every benchmark binary, results as text and JSON under BUILD/bench-results.
set -euo pipefail
build=${1:-build}
out="$build/bench-results"
mkdir -p "$out"
for b in "$build"/bench/livgo_bench_*; do
  [ -x "$b" ] || continue
  name=$(basename "$b")
  echo "== $name"
  "$b" --benchmark_out="$out/$name.json" --benchmark_out_format=json
done
echo "results in $out"
