#!/usr/bin/env bash
# Load test of `livgo serve` on loopback only (bounded: 30 s of polling, one 2 GiB upload).
#  1. 50 concurrent clients (wrk, 50 connections) poll a running job's status and list its
#     assets for 30 s while the worker maps: requests/s, latency percentiles, errors.
#  2. A 2 GiB file uploaded with curl to a fresh server (so its memory is the upload's, not a
#     mapping run's), as multipart POST /api/v1/jobs and as a raw PUT of the resumable path:
#     MB/s, and that server's peak RSS (VmHWM). Dirty pages are synced first: the figure is the
#     server's, not the disk's backlog.
# Usage: bench/server/load.sh BUILD_DIR LOG_DIR(with log.bag, livgo.yaml) [OUT_JSON]
set -euo pipefail
build=$(cd "${1:?BUILD_DIR}" && pwd)
log=$(cd "${2:?LOG_DIR with log.bag and livgo.yaml}" && pwd)
out_json=${3:-$build/bench-results/server_load.json}
mkdir -p "$(dirname "$out_json")"
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
for tool in wrk curl; do command -v $tool >/dev/null || { echo "load.sh: $tool missing (scripts/setup.sh)"; exit 1; }; done

work=$(mktemp -d /tmp/livgo-load.XXXXXX)
server_pid=
stop_server() {
  if [ -n "$server_pid" ]; then
    kill "$server_pid" 2>/dev/null || true
    wait "$server_pid" 2>/dev/null || true
  fi
  server_pid=
}
cleanup() {
  stop_server
  rm -rf "$work"
}
trap cleanup EXIT

start_server() {  # data folder name
  rm -f "$work/port"
  "$build/livgo" --log-level warn serve --data "$work/$1" --port 0 --port-file "$work/port" \
    --max-upload-mb 4096 > "$work/$1.log" 2>&1 &
  server_pid=$!
  for _ in $(seq 100); do [ -s "$work/port" ] && break; sleep 0.1; done
  base=http://127.0.0.1:$(cat "$work/port")/api/v1
}
start_server polling

# Enough queued work to keep the worker mapping for the whole polling window.
submit() {
  curl -sf -F files=@"$log/log.bag" -F config=@"$log/livgo.yaml" -F name="load-$1" "$base/jobs" |
    /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])'
}
first=$(submit 0)
for i in 1 2 3 4 5 6 7 8 9; do submit $i > /dev/null; done
for _ in $(seq 200); do
  state=$(curl -sf "$base/jobs/$first" | /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["status"]["name"])')
  [ "$state" = running ] && break
  sleep 0.1
done

echo "== 50 clients polling job status + assets for 30 s while jobs run"
LIVGO_JOB=$first wrk -t2 -c50 -d30s --latency -s "$here/status.lua" "http://127.0.0.1:$(cat "$work/port")" \
  | tee "$work/wrk.txt"
running=$(curl -sf "$base/info" | /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["running"])')
completed=$(curl -sf "$base/jobs?status=completed" | /usr/bin/python3 -c 'import json,sys; print(len(json.load(sys.stdin)["jobs"]))')
echo "jobs completed during the window: $completed, running at its end: $running"

polling_hwm_kb=$(awk '/VmHWM/{print $2}' /proc/$server_pid/status)
echo "that server's peak RSS (mapping included): $((polling_hwm_kb / 1024)) MB"
stop_server
rm -rf "$work/polling"

echo "== 2 GiB upload"
start_server upload
big=$work/big.bin
truncate -s 2G "$big"  # sparse, and read once here: curl's first read of a sparse file has
cat "$big" > /dev/null  # the kernel zero-fill 2 GiB of page cache on these same 2 cores
sync
# Three uploads each way, all reported.
multipart=""
raw=""
for i in 1 2 3; do
  sync
  m=$(curl -s -o "$work/post.json" -w '%{speed_upload} %{http_code}' -F files=@"$big" -F name=big$i "$base/jobs")
  multipart="$multipart $m"
  post_id=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["id"])' "$work/post.json")
  curl -sf -X POST "$base/jobs/$post_id/cancel" > /dev/null || true
  curl -sf -X DELETE "$base/jobs/$post_id" > /dev/null
  sync
  init=$(curl -sf -F name=bigput$i "$base/jobs/init" | /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])')
  r=$(curl -s -o /dev/null -w '%{speed_upload} %{http_code}' -T "$big" "$base/jobs/$init/files/big.bin?offset=0")
  raw="$raw $r"
  curl -sf -X DELETE "$base/jobs/$init" > /dev/null
done
hwm_kb=$(awk '/VmHWM/{print $2}' /proc/$server_pid/status)
echo "multipart POST: $(echo "$multipart" | awk '{for (i = 1; i < NF; i += 2) printf "%.0f MB/s (HTTP %s)  ", $i/1e6, $(i+1)}')"
echo "raw PUT:        $(echo "$raw" | awk '{for (i = 1; i < NF; i += 2) printf "%.0f MB/s (HTTP %s)  ", $i/1e6, $(i+1)}')"
echo "upload server's peak RSS: $((hwm_kb / 1024)) MB"

/usr/bin/python3 - "$work/wrk.txt" "$out_json" "$multipart" "$raw" "$hwm_kb" "$completed" "$polling_hwm_kb" <<'PY'
import json, re, sys
wrk = open(sys.argv[1]).read()
def ms(tag):
    m = re.search(r"^\s*%s\s+([\d.]+)(us|ms|s)\b" % re.escape(tag), wrk, re.M)
    if not m: return None
    v, u = float(m.group(1)), m.group(2)
    return v / 1000 if u == "us" else v * 1000 if u == "s" else v
reqs = re.search(r"(\d+) requests in", wrk)
rps = re.search(r"Requests/sec:\s+([\d.]+)", wrk)
errors = re.search(r"Socket errors: connect (\d+), read (\d+), write (\d+), timeout (\d+)", wrk)
non2xx = re.search(r"Non-2xx or 3xx responses: (\d+)", wrk)
mp, raw = sys.argv[3].split(), sys.argv[4].split()
def speeds(v): return [round(float(x) / 1e6, 1) for x in v[0::2]]
def codes(v): return sorted(set(int(x) for x in v[1::2]))
result = {
    "polling": {"clients": 50, "seconds": 30, "requests": int(reqs.group(1)) if reqs else None,
                "requests_per_s": float(rps.group(1)) if rps else None,
                "p50_ms": ms("50%"), "p90_ms": ms("90%"), "p99_ms": ms("99%"),
                "socket_errors": sum(map(int, errors.groups())) if errors else 0,
                "non_2xx": int(non2xx.group(1)) if non2xx else 0,
                "jobs_completed_meanwhile": int(sys.argv[6]),
                "server_peak_rss_mb_with_mapping": int(sys.argv[7]) / 1024},
    "upload_2gib": {"multipart_mb_s": speeds(mp), "multipart_http": codes(mp),
                    "raw_put_mb_s": speeds(raw), "raw_put_http": codes(raw),
                    "server_peak_rss_mb": int(sys.argv[5]) / 1024},
}
json.dump(result, open(sys.argv[2], "w"), indent=2)
print(json.dumps(result, indent=2))
PY
