#!/bin/bash
# Refreshes the cached detection runs that tests/track_scenario_test.cpp tracks:
#   scripts/track-fixtures.sh [EVAL_SUITE_DIR]   (default: build/eval-suite)
# runs `aerowatch eval-suite --config default` there (renders and detection are reused when
# present), then copies per scenario detect/<name>/{run.json,frames,detections}.csv (run.json
# with the video path made relative to the suite folder; it gives the frame size) (and
# weak_detections.csv when it holds any) and the ground truth (gt.csv, gt_objects.json, and
# gt_frames.csv without the homography columns) into tests/data/track_scenarios/<name>/, and the
# same for the other-seed renders listed in `seeded` (clip NAME@SEED, as `eval-suite --seeds`
# renders it). Rerun it after a change to detection defaults.
#   scripts/track-fixtures.sh --preset NAME [EVAL_SUITE_DIR]   (default: build/eval-suite-NAME)
# does the same with assets/params/NAME.json over the defaults, for the scenarios that
# track_scenario_test.cpp checks the preset on, into tests/data/track_scenarios_NAME/.
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
preset=
if [ "${1:-}" = --preset ]; then
  preset=$2
  shift 2
fi
if [ -z "$preset" ]; then
  suite=${1:-$src/build/eval-suite}
  names=$(for s in "$src"/assets/scenarios/*.json; do basename "$s" .json; done)
  out=$src/tests/data/track_scenarios
  args=()
  seeded="crossing_only@202"
else
  suite=${1:-$src/build/eval-suite-$preset}
  case $preset in
    edge_aware) names="long_range_approach" ;;
    *) echo "track-fixtures: no scenario list for preset '$preset'" >&2; exit 2 ;;
  esac
  out=$src/tests/data/track_scenarios_$preset
  args=(--params "$src/assets/params/$preset.json" --scenario $names)
  seeded=
fi
"$src/build/release/aerowatch" eval-suite --out "$suite" --config default "${args[@]}" >/dev/null
for clip in $seeded; do
  "$src/build/release/aerowatch" eval-suite --out "$suite" --config default "${args[@]}" \
    --scenario "${clip%@*}" --seeds "${clip#*@}" >/dev/null
done
for name in $names $seeded; do
  dst=$out/$name
  mkdir -p "$dst"
  cp "$suite/detect/$name/frames.csv" "$suite/detect/$name/detections.csv" "$dst/"
  sed -E 's|"video": ".*/(scenes/[^/]+/[^/"]+)"|"video": "\1"|' "$suite/detect/$name/run.json" \
    >"$dst/run.json"
  # Weak candidates only where there are any (detect.weak_seed_ratio on).
  weak=$suite/detect/$name/weak_detections.csv
  if [ "$(wc -l <"$weak")" -gt 1 ]; then cp "$weak" "$dst/"; fi
  cp "$suite/scenes/$name/gt.csv" "$suite/scenes/$name/gt_objects.json" "$dst/"
  awk -F, 'NR==1{for(i=1;i<=NF;i++) if(i<=2||$i~/^(range_m|tca_s)_/) keep[i]=1}
           {s=""; for(i=1;i<=NF;i++) if(keep[i]) s=s (s==""?"":",") $i; print s}' \
    "$suite/scenes/$name/gt_frames.csv" >"$dst/gt_frames.csv"
done
echo "fixtures in $out"
