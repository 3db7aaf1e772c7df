# Shared by the load scripts (sourced, not run): wrk from Debian if missing, and a release server
# on 127.0.0.1:$PORT that is stopped when the calling script exits.

ensure_wrk() {
  if ! command -v wrk >/dev/null 2>&1; then
    echo "installing wrk (Debian package)" >&2
    (apt-get update -qq && apt-get install -y -qq wrk) >/dev/null
  fi
}

# start_release_server PORT: builds, starts and waits for /healthz; sets SERVER to its pid. With
# CSC3D_BINARY set, starts that binary instead and builds nothing: another build's, to compare it
# with this one on the same machine in alternating runs.
start_release_server() {
  local binary="${CSC3D_BINARY:-./target/release/csc3d}"
  [ -n "${CSC3D_BINARY:-}" ] || cargo build --release --quiet
  RUST_LOG=warn PORT="$1" HOST=127.0.0.1 "$binary" &
  SERVER=$!
  trap 'kill "$SERVER" 2>/dev/null || true' EXIT
  for _ in $(seq 1 100); do
    "$binary" healthcheck --port "$1" 2>/dev/null && break
    sleep 0.1
  done
}
