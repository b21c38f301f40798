#!/usr/bin/env bash
# LIO ATE of one scenario over several simulator seeds: one seed is one draw of the IMU and
# LiDAR noise, and on the campus walk the ATE of the same estimator spreads over a factor of 30
# between draws, so a setting is judged here on the spread, not on seed 1.
#
#   scripts/lio_seeds.sh [-b BUILD] [-s SCENARIO] [-f FIRST] [-n SEEDS] [-o OUT] [-- livgo map --set ...]
#
# Seeds FIRST..FIRST+SEEDS-1 (default 1..9). Per seed k: `livgo simulate --scenario SCENARIO
# --seed k` (kept in OUT/logs/SCENARIO_seed_k and reused by later calls), `livgo map` with GNSS
# off and the extra `--set` options, then `livgo eval` (SE3 alignment) after adding the
# scenario's truth.gnss_time_offset_s to the estimate's times (the LIO runs on the recorder's
# clock). Prints one line per seed as it finishes and then the median, and writes
# OUT/<tag>/summary_seeds_FIRST-LAST.json. Each seed of campus takes about three minutes on two
# cores the first time, about 30 s once its log exists.
set -euo pipefail
build=build scenario=campus first=1 seeds=9 out=lio-seeds
while getopts "b:s:f:n:o:" opt; do
  case $opt in
    b) build=$OPTARG ;;
    s) scenario=$OPTARG ;;
    f) first=$OPTARG ;;
    n) seeds=$OPTARG ;;
    o) out=$OPTARG ;;
    *) echo "usage: $0 [-b BUILD] [-s SCENARIO] [-f FIRST] [-n SEEDS] [-o OUT] [-- --set KEY=VALUE ...]" >&2
       exit 2 ;;
  esac
done
shift $((OPTIND - 1))
[ "${1:-}" = "--" ] && shift
livgo="$build/livgo"
[ -x "$livgo" ] || { echo "$0: $livgo not found (make build first)" >&2; exit 1; }
for n in "$first" "$seeds"; do
  case "$n" in ''|*[!0-9]*|0) echo "$0: -f and -n want positive whole numbers, got '$n'" >&2
                             exit 2 ;; esac
done
last=$((first + seeds - 1))

# The run's name: the settings, so that runs with other settings sit beside it.
tag=defaults
[ $# -gt 0 ] && tag=$(printf '%s_' "$@" | tr -c 'A-Za-z0-9._=-' '_' | sed 's/--set_//g; s/_*$//')
run_dir="$out/$tag"
mkdir -p "$out/logs" "$run_dir"

for k in $(seq "$first" "$last"); do
  log="$out/logs/${scenario}_seed_$k"
  if [ ! -f "$log/groundtruth.tum" ]; then
    rm -rf "$log.partial"
    "$livgo" simulate --scenario "$scenario" --seed "$k" -o "$log.partial" > /dev/null
    mv "$log.partial" "$log"
  fi
  res="$run_dir/seed_$k"
  rm -rf "$res"
  "$livgo" map --config "$log/livgo.yaml" --bag "$log/log.bag" -o "$res" \
    --set gnss.enable=false "$@" > "$run_dir/seed_$k.log" 2>&1 ||
    { echo "$0: livgo map failed on seed $k, see $run_dir/seed_$k.log" >&2; exit 1; }
  offset=$(awk '/^truth:/ {t = 1} t && /gnss_time_offset_s:/ {print $2; exit}' "$log/scenario.yaml")
  awk -v dt="${offset:-0}" '/^#/ {print; next} {$1 = sprintf("%.6f", $1 + dt); print}' \
    "$res/trajectory_local.tum" > "$res/trajectory_gnss_time.tum"
  "$livgo" eval --gt "$log/groundtruth.tum" --est "$res/trajectory_gnss_time.tum" \
    --json "$res/eval.json" > /dev/null 2>> "$run_dir/seed_$k.log"
  # One line per seed as it finishes (a run of 18 seeds takes about ten minutes).
  /usr/bin/python3 -c 'import json, sys
ate = json.load(open(sys.argv[1]))["ate"]["translation_m"]["rmse"]
print(f"seed {sys.argv[2]}: ATE {ate:.3f} m", flush=True)' "$res/eval.json" "$k"
done

/usr/bin/python3 - "$run_dir" "$first" "$seeds" "$scenario" "$@" <<'EOF'
import json, statistics, sys
run_dir, first, seeds, scenario = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
settings = sys.argv[5:]
ate = [json.load(open(f"{run_dir}/seed_{k}/eval.json"))["ate"]["translation_m"]["rmse"]
       for k in range(first, first + seeds)]
summary = {"scenario": scenario, "settings": settings, "seeds": list(range(first, first + seeds)),
           "ate_rmse_m": ate,
           "median_m": statistics.median(ate), "min_m": min(ate), "max_m": max(ate)}
print(f"{scenario} {' '.join(settings) or 'defaults'}: median {summary['median_m']:.3f} m, "
      f"range {summary['min_m']:.3f}-{summary['max_m']:.3f} m over seeds {first}-{first + seeds - 1}")
json.dump(summary, open(f"{run_dir}/summary_seeds_{first}-{first + seeds - 1}.json", "w"), indent=1)
EOF
