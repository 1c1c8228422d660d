#!/bin/bash
# Refreshes the cached detection runs that tests/track_scenario_test.cpp tracks:
#   scripts/track-fixtures.sh [EVAL_SUITE_DIR]   (default: build/eval-suite)
# runs `aerowatch eval-suite --config default` there (renders and detection are reused when
# present), then copies per scenario detect/<name>/{frames,detections}.csv and the ground truth
# (gt.csv, gt_objects.json, and gt_frames.csv without the homography columns) into
# tests/data/track_scenarios/<name>/. Rerun it after a change to detection defaults.
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
suite=${1:-$src/build/eval-suite}
"$src/build/release/aerowatch" eval-suite --out "$suite" --config default >/dev/null
for scen in "$src"/assets/scenarios/*.json; do
  name=$(basename "$scen" .json)
  dst=$src/tests/data/track_scenarios/$name
  mkdir -p "$dst"
  cp "$suite/detect/$name/frames.csv" "$suite/detect/$name/detections.csv" "$dst/"
  cp "$suite/scenes/$name/gt.csv" "$suite/scenes/$name/gt_objects.json" "$dst/"
  awk -F, 'NR==1{for(i=1;i<=NF;i++) if(i<=2||$i~/^(range_m|tca_s)_/) keep[i]=1}
           {s=""; for(i=1;i<=NF;i++) if(keep[i]) s=s (s==""?"":",") $i; print s}' \
    "$suite/scenes/$name/gt_frames.csv" >"$dst/gt_frames.csv"
done
echo "fixtures in $src/tests/data/track_scenarios"
