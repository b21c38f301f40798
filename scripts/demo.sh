#!/usr/bin/env bash
# `make demo`: what livgo can do so far, on a built-in sample. Grows with every module
# (simulate -> map -> eval); today: simulate a short campus walk, map and georeference it with
# the LiDAR-inertial odometry and the GNSS fusion, and compare with the simulator's ground truth.
set -euo pipefail
build=${1:-build}
livgo="$build/livgo"
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out="$build/demo"

step() { printf '\n== %s\n' "$*"; }

step "livgo --version"
"$livgo" --version
step "livgo simulate --scenario campus --duration 20 -o $out/campus"
"$livgo" simulate --scenario campus --duration 20 --force -o "$out/campus"
ls -l "$out/campus"
step "livgo config check --config $out/campus/livgo.yaml (the rig description the simulator wrote)"
"$livgo" config check --config "$out/campus/livgo.yaml"
step "livgo gnss summary $out/campus/gnss.obs"
"$livgo" gnss summary "$out/campus/gnss.obs" --nav "$out/campus/gnss.nav"
step "timeline of $out/campus/scenario.yaml"
sed -n '/^timeline:/,$p' "$out/campus/scenario.yaml"
if /usr/bin/python3 -c 'import rosbag' 2>/dev/null; then
  step "the bag, read by Debian's python rosbag"
  /usr/bin/python3 - "$out/campus/log.bag" <<'PY'
import rosbag, sys
info = rosbag.Bag(sys.argv[1]).get_type_and_topic_info().topics
for topic in sorted(info):
    print(f"  {topic:40s} {info[topic].msg_type:36s} {info[topic].message_count:6d}")
PY
fi
step "livgo map --config $out/campus/livgo.yaml --set gnss.enable=true --bag $out/campus/log.bag -o $out/campus_map (LIO + GNSS)"
"$livgo" map --config "$out/campus/livgo.yaml" --set gnss.enable=true \
  --bag "$out/campus/log.bag" --force -o "$out/campus_map"
ls -l "$out/campus_map"
step "georef.json: GNSS time offset (DTW; the simulator's truth is 0.12 s), E_T_G, lever arm"
sed -n '1,200p' "$out/campus_map/georef.json" | grep -E '"time_offset_s"|"yaw_deg"|"alignment_rms_m"' || true
step "livgo eval --gt $out/campus/groundtruth.tum --est $out/campus_map/trajectory_enu.tum --align none (absolute, ENU)"
"$livgo" eval --gt "$out/campus/groundtruth.tum" --est "$out/campus_map/trajectory_enu.tum" \
  --align none 2>/dev/null
step "the same, SE3 aligned"
"$livgo" eval --gt "$out/campus/groundtruth.tum" --est "$out/campus_map/trajectory_enu.tum" 2>/dev/null
echo
echo "outputs: $out/campus_map (trajectory_enu.tum, trajectory.kml, trajectory.geojson, map.ply in ENU, georef.json, gnss.csv, stats.json)"
step "livgo serve: the same log as a job of the mapping service (loopback, a free port)"
serve_dir=$(mktemp -d)
"$livgo" --log-level warn serve --data "$serve_dir/data" --port 0 --port-file "$serve_dir/port" &
serve_pid=$!
for _ in $(seq 100); do [ -s "$serve_dir/port" ] && break; sleep 0.1; done
api="http://127.0.0.1:$(cat "$serve_dir/port")/api/v1"
job=$(curl -sf -F files=@"$out/campus/log.bag" -F config=@"$out/campus/livgo.yaml" \
  -F set=gnss.enable=true -F name=demo "$api/jobs" | sed 's/.*"id":"\([0-9a-f]*\)".*/\1/')
echo "POST $api/jobs -> job $job"
for _ in $(seq 600); do
  state=$(curl -sf "$api/jobs/$job" | sed 's/.*"status":{"code":[0-9]*,"name":"\([a-z]*\)"}.*/\1/')
  case "$state" in completed|failed|canceled) break ;; esac
  sleep 0.5
done
echo "job $job: $state"
curl -sf "$api/jobs/$job/assets"; echo
kill "$serve_pid"; wait "$serve_pid" 2>/dev/null || true
rm -rf "$serve_dir"
echo "(livgo serve --data DIR serves the web UI at http://127.0.0.1:8780/; see the README)"

step "livgo time 2017-01-01T00:00:00Z (the last leap second)"
"$livgo" time 2017-01-01T00:00:00Z
