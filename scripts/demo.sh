#!/usr/bin/env bash
# `make demo`: what livgo can do so far, on a built-in sample. Grows with every module
# (simulate -> map -> eval); today: simulate a short campus walk, map it with the LiDAR-inertial
# odometry, and compare the trajectory with the simulator's ground truth.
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
step "livgo map --config $out/campus/livgo.yaml --bag $out/campus/log.bag -o $out/campus_map (LIO)"
"$livgo" map --config "$out/campus/livgo.yaml" --bag "$out/campus/log.bag" --force \
  -o "$out/campus_map"
ls -l "$out/campus_map"
# The LIO runs on the recorder's clock; the truth is GPS time. The fusion will estimate the
# offset (DTW); for this comparison take the simulator's true value from scenario.yaml.
offset=$(sed -n '/^truth:/,/^[a-z]/s/^  gnss_time_offset_s: //p' "$out/campus/scenario.yaml")
/usr/bin/python3 - "$out/campus_map/trajectory_local.tum" "$out/campus_map/trajectory_gps.tum" \
  "$offset" <<'PY'
import sys
src, dst, offset = sys.argv[1], sys.argv[2], float(sys.argv[3])
with open(src) as f, open(dst, "w") as g:
    for line in f:
        if line.startswith("#"):
            g.write(line)
            continue
        t, rest = line.split(" ", 1)
        g.write(f"{float(t) + offset:.9f} {rest}")
PY
step "livgo eval --gt $out/campus/groundtruth.tum --est $out/campus_map/trajectory_gps.tum (SE3 aligned)"
"$livgo" eval --gt "$out/campus/groundtruth.tum" --est "$out/campus_map/trajectory_gps.tum" 2>/dev/null
step "livgo time 2017-01-01T00:00:00Z (the last leap second)"
"$livgo" time 2017-01-01T00:00:00Z
