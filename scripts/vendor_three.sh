#!/usr/bin/env bash
# Vendors three.js (the viewer's 3D library) from the npm registry into src/viewer/vendor/.
# Usage: scripts/vendor_three.sh [VERSION]   (default: the version pinned below)
# The files are embedded into the binary by src/api/viewer.rs; after an update, run the browser
# test (scripts/viewer_test.py, run by .ci/run) and look at docs/viewer.png.
set -euo pipefail
version="${1:-0.180.0}"
here="$(cd "$(dirname "$0")/.." && pwd)"
dest="$here/src/viewer/vendor"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
(cd "$work" && npm pack --silent "three@$version" > /dev/null && tar xzf "three-$version.tgz")
pkg="$work/package"
# The minified ES modules: three.module.min.js imports ./three.core.min.js; OrbitControls
# imports 'three', which the page's import map points at three.module.min.js.
cp "$pkg/build/three.core.min.js" "$pkg/build/three.module.min.js" "$dest/"
cp "$pkg/examples/jsm/controls/OrbitControls.js" "$dest/"
cp "$pkg/LICENSE" "$dest/LICENSE-three.txt"
echo "$version" > "$dest/VERSION"
echo "three.js $version vendored into $dest"
