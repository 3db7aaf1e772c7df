#!/usr/bin/env bash
# Load test: POST /v1/plan (the paper's example) against GET /healthz, on the same release server
# in the same run, at 32 connections. Prints both, the ratio, and the p99 of /v1/plan, and checks
# the acceptance: plan >= 50% of healthz's requests/s and plan p99 < 10 ms.
#
#   scripts/loadtest.sh [seconds-per-run]      (default 10; installs wrk from Debian if missing)
#   CSC3D_BINARY=path/to/csc3d scripts/loadtest.sh 10    runs that binary (another build's) and
#                                              builds nothing: alternate it with this tree's build
#                                              for a baseline measured under the same conditions
set -euo pipefail
cd "$(dirname "$0")/.."
DURATION="${1:-10}"
PORT="${LOADTEST_PORT:-18181}"
CONNECTIONS=32
THREADS="${LOADTEST_THREADS:-2}"

# shellcheck source=scripts/lib.sh
. scripts/lib.sh
ensure_wrk
start_release_server "$PORT"

WORK=$(mktemp -d)
cat > "$WORK/plan.lua" <<'LUA'
wrk.method = "POST"
wrk.headers["Content-Type"] = "application/json"
wrk.body = '{"start":{"position":[0,0,0],"direction":[0,1,0]},"goal":{"position":[300,400,500],"direction":[0.8270,-0.3678,0.4252]},"vehicle":{"airspeed":15.0,"max_load_factor":1.2002,"gravity":9.81}}'
LUA
# Fail the run if any response is not 2xx.
cat > "$WORK/done.lua" <<'LUA'
done = function(summary, latency, requests)
  io.write(string.format("NON2XX %d\n", summary.errors.status))
end
LUA
cat "$WORK/done.lua" >> "$WORK/plan.lua"
cp "$WORK/done.lua" "$WORK/health.lua"

run() { # name url script
  wrk -t"$THREADS" -c"$CONNECTIONS" -d"${DURATION}s" --latency -s "$3" "$2" > "$WORK/$1.txt"
  cat "$WORK/$1.txt" >&2
}
rps() { awk '/^Requests\/sec/ {print $2}' "$WORK/$1.txt"; }
p99_ms() { # wrk prints e.g. "99%    1.23ms" or "99%  812.00us"
  awk '$1 == "99%" { v = $2; if (v ~ /us$/) { sub(/us$/, "", v); v /= 1000 } else if (v ~ /ms$/) { sub(/ms$/, "", v) } else if (v ~ /s$/) { sub(/s$/, "", v); v *= 1000 } print v }' "$WORK/$1.txt"
}
errors() { awk '/^NON2XX/ {print $2}' "$WORK/$1.txt"; }

# Warm up, then healthz and plan back to back on the same server.
wrk -t1 -c4 -d2s -s "$WORK/plan.lua" "http://127.0.0.1:$PORT/v1/plan" >/dev/null
run healthz "http://127.0.0.1:$PORT/healthz" "$WORK/health.lua"
run plan "http://127.0.0.1:$PORT/v1/plan" "$WORK/plan.lua"

H=$(rps healthz); P=$(rps plan); P99=$(p99_ms plan); HP99=$(p99_ms healthz)
RATIO=$(awk -v p="$P" -v h="$H" 'BEGIN { printf "%.3f", p / h }')
echo "healthz: ${H} req/s (p99 ${HP99} ms); plan: ${P} req/s (p99 ${P99} ms); plan/healthz = ${RATIO}"
status=0
[ "$(errors healthz)" = "0" ] && [ "$(errors plan)" = "0" ] || { echo "FAIL: non-2xx responses"; status=1; }
awk -v r="$RATIO" 'BEGIN { exit !(r >= 0.5) }' || { echo "FAIL: plan/healthz ${RATIO} < 0.50"; status=1; }
awk -v p="$P99" 'BEGIN { exit !(p < 10) }' || { echo "FAIL: plan p99 ${P99} ms >= 10 ms"; status=1; }
[ "$status" = 0 ] && echo "PASS: ratio >= 0.50 and p99 < 10 ms at ${CONNECTIONS} connections"
exit "$status"
