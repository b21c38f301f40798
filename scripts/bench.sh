#!/usr/bin/env bash
# `make bench`: micro-benchmarks (Google Benchmark) and whole-process timings, with the
# machine's description. Results as JSON under BUILD/bench-results/. Timings live here only,
# never in pass/fail tests: these machines are shared and noisy.
set -euo pipefail
build=${1:-build}
out="$build/bench-results"
mkdir -p "$out"
livgo="$build/livgo"

machine="$(nproc) cores, $(free -g | awk '/Mem:/{print $2}') GiB, $(sed -n 's/^model name[^:]*: //p' /proc/cpuinfo | head -n 1)"
echo "machine: $machine"

for b in "$build"/bench/livgo_bench_*; do
  [ -x "$b" ] || continue
  name=$(basename "$b")
  echo "== $name"
  "$b" --benchmark_out="$out/$name.json" --benchmark_out_format=json
done

# Whole process: wall and CPU seconds, peak RSS (GNU time's getrusage figures).
time_process() {  # name, command...
  local name=$1; shift
  local report="$out/$name.time"
  /usr/bin/time -f '%e %U %S %M' -o "$report" "$@" > /dev/null
  read -r wall user sys rss_kb < "$report"
  printf '{"name": "%s", "wall_s": %s, "cpu_s": %.2f, "peak_rss_mb": %.1f, "machine": "%s"}\n' \
    "$name" "$wall" "$(echo "$user + $sys" | bc -l)" "$(echo "$rss_kb / 1024" | bc -l)" \
    "$machine" > "$out/$name.json"
  cat "$out/$name.json"
}

echo "== livgo simulate --scenario campus --duration 60 (all sensors)"
time_process simulate_campus_60s "$livgo" --log-level warn simulate --scenario campus \
  --duration 60 --force -o "$out/simulate_campus_60s"
rm -rf "$out/simulate_campus_60s"

# One file with everything, kept in the repository's bench/ folder for the README's table.
/usr/bin/python3 - "$out" "$(dirname "$0")/../bench/results.json" "$machine" <<'PY'
import json, os, sys, datetime
out, target, machine = sys.argv[1], sys.argv[2], sys.argv[3]
results = {"machine": machine, "date": datetime.datetime.utcnow().strftime("%Y-%m-%dT%H:%M:%SZ"),
           "micro": [], "process": []}
for name in sorted(os.listdir(out)):
    if not name.endswith(".json"):
        continue
    with open(os.path.join(out, name)) as f:
        data = json.load(f)
    if "benchmarks" in data:
        for b in data["benchmarks"]:
            results["micro"].append({"name": b["name"], "real_time": b["real_time"],
                                     "cpu_time": b["cpu_time"], "unit": b["time_unit"]})
    else:
        results["process"].append(data)
with open(target, "w") as f:
    json.dump(results, f, indent=2)
    f.write("\n")
print("wrote", os.path.normpath(target))
PY
echo "results in $out"
