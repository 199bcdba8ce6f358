#!/usr/bin/env bash
# The ALE runs quoted in docs/methods/ale.md and docs/validation/README.md (resumable: a case with a
# result.json is skipped). Usage: bash docs/records/ale/sweep.sh OUT [case files...]
# Defaults: coarse preset, 16 steps per revolution, 1.5 revolutions (statistics over the last
# full revolution, after the start-up), the thesis' travelling-wave tail; on the axis the mesh
# turns with the tail (rigid-rotation), off the axis it deforms as in the thesis (wave).
set -u -o pipefail
out=${1:?output folder}
shift
mkdir -p "$out"
for case in "$@"; do
  set_name=$(basename "$(dirname "$case")")
  robot=$(basename "$case" .toml)
  dir="$out/$set_name/$robot"
  if [ -f "$dir/result.json" ]; then
    echo "== $set_name $robot: result exists, skipped"
    continue
  fi
  motion=rigid-rotation
  case "$set_name" in *offcenter*) motion=wave ;; esac
  echo "== $set_name $robot ($motion)"
  mkdir -p "$dir"
  ./target/release/helisim ale "$case" --preset coarse --motion "$motion" --tail-model travelling-wave \
    --steps-per-revolution 16 --revolutions 1.5 --quasi-steady --out "$dir" 2> "$dir/log.txt" | tee -a "$out/summary.txt" \
    || echo "   FAILED: $(tail -1 "$dir/log.txt")" | tee -a "$out/summary.txt"
done
cat "$out"/*/*/result.json > "$out/results.jsonl" 2>/dev/null
