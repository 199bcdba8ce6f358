#!/usr/bin/env bash
# Regenerates the trajectory record of docs/methods/trajectory.md: B3* on the axis of channel 2
# without weight (1 revolution) and heavy (body density 1400, 2 revolutions), and B3 released 0.4
# off the axis of channel 1 as a pusher (the thesis' robot) and as a puller (its motor reversed, so
# that it swims tail first), 2 revolutions; coarse preset, 8 steps per revolution.
# About 20 minutes on 2 cores. Each trajectory restarts from its checkpoint if interrupted.
# Usage: bash docs/records/trajectory/make.sh [WORKDIR]   (from the repository root)
set -euo pipefail
work=${1:-out/trajectory-record}
record=docs/records/trajectory
cargo build --release --quiet
h=./target/release/helisim
mkdir -p "$work"
cp cases/channel2-center/B3star.toml "$work/B3star.toml"
sed 's/^\[output\]/[dynamics]\ngravity = 9.81\nbody_density = 1400.0\n\n[output]/' cases/channel2-center/B3star.toml \
  > "$work/B3star-heavy.toml"
grep -q '^body_density = 1400.0' "$work/B3star-heavy.toml"
sed 's/^offset = 0.0 /offset = 0.4 /' cases/channel1-center/B3.toml > "$work/B3-pusher.toml"
sed -e 's/^\[output\]/[dynamics]\nswimming = "puller"\n\n[output]/' -e 's/^name = "B3"/name = "B3 puller"/' \
  "$work/B3-pusher.toml" > "$work/B3-puller.toml"
grep -q '^offset = 0.4 ' "$work/B3-pusher.toml" && grep -q '^swimming = "puller"' "$work/B3-puller.toml"
run() { # NAME REVOLUTIONS
  $h trajectory "$work/$1.toml" --preset coarse --revolutions "$2" --steps-per-revolution 8 --restart --out "$work/$1"
}
run B3star 1
$h run "$work/B3star.toml" --preset coarse --out "$work/B3star-run" --json > "$work/B3star-run.json"
run B3star-heavy 2
run B3-pusher 2
run B3-puller 2
for n in B3star B3star-heavy B3-pusher B3-puller; do
  cp "$work/$n/trajectory.csv" "$record/$n.csv"
done
# The pictures of the docs page.
cp "$work/B3star-heavy/trajectory-side.png" "$record/B3star-heavy-side.png"
for n in B3-pusher B3-puller; do
  cp "$work/$n/trajectory-section.png" "$record/$n-section.png"
  cp "$work/$n/trajectory-side.png" "$record/$n-side.png"
done
cp "$work/B3star-run.json" "$record/"
python3 "$record/table.py" "$record" > "$record/table.md"
