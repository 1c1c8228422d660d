#!/bin/sh
# Instructions per frame of the frame-local pipeline (features, flow, homography, detection
# stage) under callgrind: a figure that does not depend on machine load, for regressions.
# Usage: scripts/callgrind-detect.sh [VIDEO] [FRAMES]   (default: the bundled clip, 31 frames)
# AW_CALLGRIND_PARAMS=file.json runs with those parameters instead of the defaults.
# AW_CALLGRIND_BIN=path runs another build of aw_callgrind_detect (e.g. main's, for a before/after).
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
bin="$root/build/release"
video=${1:-$root/assets/clips/default/clip.mp4}
frames=${2:-31}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin/aerowatch" dump-gray "$video" --out "$tmp/frames.gray" --frames "$frames" >/dev/null
if readelf -d "${AW_CALLGRIND_BIN:-$bin/tests/bench/aw_callgrind_detect}" | grep -q videoio; then
  echo "aw_callgrind_detect links libopencv_videoio (valgrind 3.19 dies on it)" >&2
  exit 1
fi
valgrind --tool=callgrind --collect-atstart=no --callgrind-out-file="$tmp/cg.out" \
  "${AW_CALLGRIND_BIN:-$bin/tests/bench/aw_callgrind_detect}" "$tmp/frames.gray" ${AW_CALLGRIND_PARAMS:+"$AW_CALLGRIND_PARAMS"} >"$tmp/stdout" 2>"$tmp/stderr"
cat "$tmp/stdout"
ir=$(sed -n 's/.*Collected : \([0-9]*\).*/\1/p' "$tmp/stderr")
measured=$((frames - 1))
echo "instructions (Ir): $ir over $measured frames = $((ir / measured)) per frame"
