#!/usr/bin/env bash
# Endurance check (issue 8): `aerowatch track` over a 20-minute 1280x720 clip must run end to end
# with flat memory. Scales the bundled 10-second clip (assets/clips/default) to 1280x720 (libx264),
# loops it to 1 and to 20 minutes with ffmpeg (stream copy, no re-encoding; each loop seam is a
# scene cut), runs `track` on both under /usr/bin/time -v and prints both peak RSS values and
# their ratio. (Rendering 20 minutes with `aerowatch synth` would take hours on this machine.)
#
#   scripts/endurance.sh [AEROWATCH_BINARY] [WORK_DIR]
#
# Defaults: build/release/aerowatch, /tmp/aerowatch-endurance. Takes long (the 20-minute run is
# 36000 frames): run it by hand, not in CI (tests/endurance_memory_test.cpp is the CI check).
set -euo pipefail

root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$root/build/release/aerowatch}"
work="${2:-/tmp/aerowatch-endurance}"
minutes="${ENDURANCE_MINUTES:-20}"
mkdir -p "$work"

base="$work/base_720p.mp4"
if [[ ! -s "$base" ]]; then
  ffmpeg -v error -y -i "$root/assets/clips/default/clip.mp4" -vf scale=1280:720 -an \
    -c:v libx264 -preset veryfast -crf 23 -g 60 -pix_fmt yuv420p "$base"
fi
base_s=$(ffprobe -v error -show_entries format=duration -of csv=p=0 "$base")
loop() {  # loop MINUTES -> path of a clip of about that length
  local out="$work/clip_$1min.mp4"
  local n
  n=$(awk -v m="$1" -v d="$base_s" 'BEGIN { n = int(m * 60 / d + 0.5); print (n < 1 ? 1 : n) }')
  [[ -s "$out" ]] || ffmpeg -v error -y -stream_loop "$((n - 1))" -i "$base" -c copy "$out"
  echo "$out"
}
short=$(loop 1)
long=$(loop "$minutes")

# Runs `track` on CLIP under /usr/bin/time -v and samples the process every SAMPLE_S seconds:
# elapsed s, frames done (from the progress line), VmRSS and VmHWM (peak) in KiB -> NAME.rss.csv.
run() {  # run NAME CLIP
  local name="$1" clip="$2"
  /usr/bin/time -v "$bin" track "$clip" --out "$work/out_$name" >"$work/$name.stdout" \
    2>"$work/$name.time" &
  local timer=$!
  local pid=""
  for _ in $(seq 50); do
    pid=$(pgrep -P "$timer" || true)
    [[ -n "$pid" ]] && break
    sleep 0.1
  done
  echo "elapsed_s,frames,vm_rss_kib,vm_hwm_kib" >"$work/$name.rss.csv"
  local t0=$SECONDS
  while kill -0 "$pid" 2>/dev/null; do
    local rss hwm frames
    rss=$(awk '/^VmRSS/ {print $2}' "/proc/$pid/status" 2>/dev/null || true)
    hwm=$(awk '/^VmHWM/ {print $2}' "/proc/$pid/status" 2>/dev/null || true)
    frames=$(tr '\r' '\n' <"$work/$name.time" | sed -n 's/.*(\([0-9]*\)\/.*/\1/p' | tail -n 1)
    [[ -n "$rss" ]] && echo "$((SECONDS - t0)),${frames:-0},$rss,$hwm" >>"$work/$name.rss.csv"
    sleep "${SAMPLE_S:-20}"
  done
  wait "$timer" || echo "$name: track exited with $?" >&2
  local peak wall
  peak=$(awk -F: '/Maximum resident set size/ {gsub(/ /, "", $2); print $2}' "$work/$name.time")
  wall=$(awk '/Elapsed \(wall clock\)/ {print $NF}' "$work/$name.time")
  echo "$name: $(head -n 1 "$work/$name.stdout" | head -c 200)"
  echo "$name: peak RSS ${peak} KiB ($((peak / 1024)) MiB), wall ${wall}"
}

run 1min "$short"
run "${minutes}min" "$long"
echo "RSS samples: $work/1min.rss.csv $work/${minutes}min.rss.csv"
