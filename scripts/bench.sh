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
  case "$b" in *ingest_stream) continue ;; esac  # a whole-process benchmark, below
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

# Streaming a 1 GB bag (LiDAR + IMU + JPEG images + GNSS): a 230 s campus walk, made once and
# kept in the build folder.
bag_dir="$build/bench-data/campus_230s"
if [ ! -f "$bag_dir/log.bag" ]; then
  echo "== making a ~1 GB bag: livgo simulate --scenario campus --duration 230"
  "$livgo" --log-level warn simulate --scenario campus --duration 230 --force -o "$bag_dir"
fi
echo "== ingest: stream and decode $(du -h "$bag_dir/log.bag" | cut -f1) bag"
/usr/bin/time -f '%M' -o "$out/ingest_stream.rss" "$build/bench/livgo_bench_ingest_stream" \
  "$bag_dir/log.bag" > "$out/ingest_stream.line"
/usr/bin/python3 - "$out" "$machine" <<'PY'
import json, sys
out, machine = sys.argv[1], sys.argv[2]
data = json.loads(open(f"{out}/ingest_stream.line").read())
data["peak_rss_mb"] = round(int(open(f"{out}/ingest_stream.rss").read().split()[-1]) / 1024, 1)
data["machine"] = machine
json.dump(data, open(f"{out}/ingest_stream.json", "w"))
print(json.dumps(data))
PY

# LIO per frame: `livgo map` on a 60 s campus walk whose Avia-like LiDAR returns about 24,000
# points per scan (34,000 rays, the rest see sky). The figure is FrameTimings::total_ms
# (preprocess + propagation + undistortion + iterated update + map update), from frames.csv.
lio_dir="$build/bench-data/campus_lio_60s"
if [ ! -f "$lio_dir/log.bag" ]; then
  echo "== making the LIO bench log: livgo simulate --scenario campus --duration 60 (34k rays/scan)"
  "$livgo" --log-level warn simulate --scenario campus --duration 60 \
    --set lidar.points_per_scan=34000 --force -o "$lio_dir"
fi
lio_frames() {  # name, map output folder: per-frame medians from frames.csv
  /usr/bin/python3 - "$1" "$2" "$out" "$machine" <<'PY'
import csv, json, statistics, sys
name, folder, out, machine = sys.argv[1:5]
rows = [r for r in csv.DictReader(open(f"{folder}/frames.csv")) if r["status"] == "ok"]
med = lambda k: round(statistics.median(float(r[k]) for r in rows), 3)
total = sorted(float(r["total_ms"]) for r in rows)
data = {"name": name, "frames": len(rows), "raw_points_median": med("points_raw"),
        "used_points_median": med("points_used"), "frame_median_ms": med("total_ms"),
        "frame_p95_ms": round(total[int(0.95 * (len(total) - 1))], 3),
        "preprocess_ms": med("preprocess_ms"), "propagate_ms": med("propagate_ms"),
        "undistort_ms": med("undistort_ms"), "update_ms": med("update_ms"),
        "map_ms": med("map_ms"), "machine": machine}
json.dump(data, open(f"{out}/{name}.json", "w"))
print(json.dumps(data))
PY
}
echo "== livgo map (LIO) on it"
time_process map_campus_60s "$livgo" --log-level warn map --config "$lio_dir/livgo.yaml" \
  --bag "$lio_dir/log.bag" --force -o "$out/map_campus_60s"
lio_frames lio_frame_campus_24k "$out/map_campus_60s"
rm -rf "$out/map_campus_60s"

# LIO + GNSS per frame and per GNSS epoch (the paper's Table II): the same log with the fusion
# on. GNSS epochs (10 Hz) come once per LiDAR frame; the GNSS figures are per epoch after the
# georeference, from gnss.csv (refine: the GNSS-only filter that refines E_T_G; update: the
# screening SPP, rows, gate and iterated update).
echo "== livgo map (LIO + GNSS) on it"
time_process map_gnss_campus_60s "$livgo" --log-level warn map --config "$lio_dir/livgo.yaml" \
  --set gnss.enable=true --bag "$lio_dir/log.bag" --force -o "$out/map_gnss_campus_60s"
/usr/bin/python3 - "$out/map_gnss_campus_60s" "$out" "$machine" <<'PY'
import csv, json, statistics, sys
folder, out, machine = sys.argv[1:4]
frames = [r for r in csv.DictReader(open(f"{folder}/frames.csv")) if r["status"] == "ok"]
epochs = list(csv.DictReader(open(f"{folder}/gnss.csv")))
med = lambda rows, k: round(statistics.median(float(r[k]) for r in rows), 3)
p95 = lambda v: round(sorted(v)[int(0.95 * (len(v) - 1))], 3)
gnss = [float(r["refine_ms"]) + float(r["update_ms"]) for r in epochs]
total = sorted(float(r["total_ms"]) for r in frames)
data = {"name": "lio_gnss_frame_campus_24k", "frames": len(frames), "gnss_epochs": len(epochs),
        "preprocess_ms": med(frames, "preprocess_ms"), "propagate_ms": med(frames, "propagate_ms"),
        "undistort_ms": med(frames, "undistort_ms"), "lidar_update_ms": med(frames, "update_ms"),
        "map_ms": med(frames, "map_ms"), "lidar_frame_median_ms": med(frames, "total_ms"),
        "gnss_refine_ms": med(epochs, "refine_ms"), "gnss_update_ms": med(epochs, "update_ms"),
        "gnss_epoch_median_ms": round(statistics.median(gnss), 3), "gnss_epoch_p95_ms": p95(gnss),
        "frame_plus_epoch_median_ms": round(statistics.median(total) + statistics.median(gnss), 3),
        "machine": machine}
json.dump(data, open(f"{out}/lio_gnss_frame_campus_24k.json", "w"))
print(json.dumps(data))
PY
rm -rf "$out/map_gnss_campus_60s"

# The fusion's wall time on a 300 s urban drive (asked: under 150 s on 2 cores).
urban_dir="$build/bench-data/urban_300s"
if [ ! -f "$urban_dir/log.bag" ]; then
  echo "== making the urban log: livgo simulate --scenario urban --duration 300"
  "$livgo" --log-level warn simulate --scenario urban --duration 300 --force -o "$urban_dir"
fi
echo "== livgo map (LIO + GNSS) on a 300 s urban drive"
time_process map_gnss_urban_300s "$livgo" --log-level warn map --config "$urban_dir/livgo.yaml" \
  --set gnss.enable=true --bag "$urban_dir/log.bag" --force -o "$out/map_gnss_urban_300s"
rm -rf "$out/map_gnss_urban_300s"

# Peak memory of a 10-minute LIO run (opt-in: the 600 s log takes ~10 min to simulate).
if [ "${LIVGO_BENCH_LONG:-0}" = 1 ]; then
  long_dir="$build/bench-data/campus_600s"
  if [ ! -f "$long_dir/log.bag" ]; then
    "$livgo" --log-level warn simulate --scenario campus --duration 600 --set camera.rate_hz=1 \
      --force -o "$long_dir"
  fi
  echo "== livgo map (LIO) on a 10-minute campus log"
  time_process map_campus_600s "$livgo" --log-level warn map --config "$long_dir/livgo.yaml" \
    --bag "$long_dir/log.bag" --force -o "$out/map_campus_600s"
  rm -rf "$out/map_campus_600s"
fi

# The service under load (loopback only, bounded): 50 pollers for 30 s while jobs map, 2 GiB
# uploads. Uses a 20 s campus log, made once.
server_log="$build/bench-data/campus_20s"
if [ ! -f "$server_log/log.bag" ]; then
  "$livgo" --log-level warn simulate --scenario campus --duration 20 --seed 3 --force -o "$server_log"
fi
echo "== livgo serve under load"
bash "$(dirname "$0")/../bench/server/load.sh" "$build" "$server_log" "$out/server_load.json"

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
