#!/usr/bin/env bash
# Liveness under heavy compute: 4 clients keep requesting 100-pose tables (9900 plans each) while
# another measures GET /healthz. Prints both, and checks the acceptance: /healthz p99 < 50 ms and
# no non-2xx table response (a 503 "overloaded" would count, so the queue must not overflow with 4
# clients and the default --compute-queue).
#
#   scripts/table_load.sh [seconds]      (default 10; installs wrk from Debian if missing)
#   CSC3D_BINARY=path/to/csc3d scripts/table_load.sh 10    runs that binary (another build's) and
#                                              builds nothing, as scripts/loadtest.sh does
set -euo pipefail
cd "$(dirname "$0")/.."
DURATION="${1:-10}"
PORT="${TABLE_LOAD_PORT:-18182}"

# shellcheck source=scripts/lib.sh
. scripts/lib.sh
ensure_wrk
start_release_server "$PORT"

WORK=$(mktemp -d)
# A 10 x 10 grid of poses 500 m apart (every pair farther than 4 r_v = 458 m), fixed directions.
python3 - "$WORK/table.lua" <<'PY'
import json, math, sys
poses = []
for i in range(100):
    a = 2.399963 * i  # golden-angle headings, climbing a little
    poses.append({"position": [500.0 * (i % 10), 500.0 * (i // 10), 20.0 * (i % 7)],
                  "direction": [math.cos(a), math.sin(a), 0.1 * math.sin(3 * a)]})
body = json.dumps({"poses": poses, "vehicle": {"airspeed": 15.0, "max_load_factor": 1.2002, "gravity": 9.81}})
with open(sys.argv[1], "w") as f:
    f.write('wrk.method = "POST"\nwrk.headers["Content-Type"] = "application/json"\n')
    f.write("wrk.body = '%s'\n" % body)
    f.write('done = function(summary, latency, requests)\n  io.write(string.format("NON2XX %d\\n", summary.errors.status))\nend\n')
PY
cat > "$WORK/health.lua" <<'LUA'
done = function(summary, latency, requests)
  io.write(string.format("NON2XX %d\n", summary.errors.status))
end
LUA

p99_ms() {
  awk '$1 == "99%" { v = $2; if (v ~ /us$/) { sub(/us$/, "", v); v /= 1000 } else if (v ~ /ms$/) { sub(/ms$/, "", v) } else if (v ~ /s$/) { sub(/s$/, "", v); v *= 1000 } print v }' "$1"
}

# Tables on 4 connections for the whole run; healthz on 2 connections, starting a second later
# and ending a second earlier, so that every healthz request meets a busy pool.
wrk -t1 -c4 -d"$((DURATION + 2))s" --timeout 30s --latency -s "$WORK/table.lua" "http://127.0.0.1:$PORT/v1/table" > "$WORK/table.txt" &
TABLES=$!
sleep 1
wrk -t1 -c2 -d"${DURATION}s" --latency -s "$WORK/health.lua" "http://127.0.0.1:$PORT/healthz" > "$WORK/health.txt"
wait "$TABLES"
cat "$WORK/table.txt" "$WORK/health.txt" >&2

HP99=$(p99_ms "$WORK/health.txt")
TRPS=$(awk '/^Requests\/sec/ {print $2}' "$WORK/table.txt")
TP50=$(awk '$1 == "50%" {print $2}' "$WORK/table.txt")
TERR=$(awk '/^NON2XX/ {print $2}' "$WORK/table.txt")
HERR=$(awk '/^NON2XX/ {print $2}' "$WORK/health.txt")
echo "tables: ${TRPS} req/s (median ${TP50}, non-2xx ${TERR}); healthz p99 ${HP99} ms (non-2xx ${HERR}) while 4 clients request 100-pose tables"
awk -v p="$HP99" 'BEGIN { exit !(p < 50) }' || { echo "FAIL: healthz p99 ${HP99} ms >= 50 ms"; exit 1; }
[ "$TERR" = 0 ] && [ "$HERR" = 0 ] || { echo "FAIL: non-2xx responses"; exit 1; }
echo "acceptance met: healthz p99 < 50 ms under table load"
