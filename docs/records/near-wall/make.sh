#!/usr/bin/env bash
# Regenerates the near-wall record of docs/validation/near-wall.md: B3 (channel 1, down to a gap of
# 0.02 to the wall) and B3* (channel 2, down to 0.04) from the axis (coarse preset, 4 tail phases), and
# the three-preset mesh convergence of B3 0.11 from the wall (tail phase 0). About 75 minutes and
# 12 GB on 2 cores, most of it the fine level of the convergence study. Resumable: rerun after an
# interruption and the finished runs are kept.
# Usage: bash docs/records/near-wall/make.sh [WORKDIR]   (from the repository root)
set -euo pipefail
work=${1:-out/near-wall-record}
record=docs/records/near-wall
cargo build --release --quiet
h=./target/release/helisim
mkdir -p "$work"
# The case files with the swimmer free in six degrees of freedom too (its drift towards or away
# from the wall), as sweep templates.
for c in channel1-center/B3 channel2-center/B3star; do
  sed 's/^phases = 8 .*/&\nmotion = "free"/' "cases/$c.toml" > "$work/$(basename "$c")-free.toml"
  grep -q '^motion = "free"' "$work/$(basename "$c")-free.toml"
done
$h sweep "$work/B3-free.toml" --vary placement.offset=0,0.4,0.7,0.8,0.9,0.95,0.97,0.99 \
  --preset coarse --phases 4 --out "$work/B3"
$h sweep "$work/B3star-free.toml" --vary placement.offset=0,0.2,0.3,0.35,0.37 \
  --preset coarse --phases 4 --out "$work/B3star"
# B3 at offset 0.9 (0.11 from the wall), tail phase 0, at the three presets.
sed -e 's/^offset = 0.0 /offset = 0.9 /' -e 's/^phases = 8 /phases = 1 /' cases/channel1-center/B3.toml \
  > "$work/B3-gap0.11.toml"
grep -q '^offset = 0.9 ' "$work/B3-gap0.11.toml" && grep -q '^phases = 1 ' "$work/B3-gap0.11.toml"
python3 docs/records/convergence/preset_convergence.py "$work/convergence.jsonl" \
  --case "B3 0.11 from the wall=$(realpath "$work")/B3-gap0.11.toml" | tee "$work/convergence.txt"
cp "$work/B3/summary.csv" "$record/B3.csv"
cp "$work/B3star/summary.csv" "$record/B3star.csv"
cp "$work/B3/results.jsonl" "$record/B3.jsonl"
cp "$work/B3star/results.jsonl" "$record/B3star.jsonl"
cp "$work/convergence.jsonl" "$work/convergence.txt" "$record/"
python3 "$record/table.py" "$record" > "$record/table.md"
python3 "$record/plot.py" "$record"
