#!/bin/bash
# Economy fill accuracy: each robot with the default (refilled) and refill_above = 0.
# Run from anywhere after `cargo build --release`; results in /tmp/acc (accuracy.md is their table).
ROOT=$(cd "$(dirname "$0")/../../.." && pwd)
mkdir -p /tmp/acc && cd /tmp/acc
for spec in channel1-experiment/C6 channel1-experiment/D4 channel1-experiment/D6 channel2-experiment/D6star; do
  n=$(basename $spec)
  for mode in refill none; do
    f=$n-$mode.toml
    sed 's/^vtk = true/vtk = false/' $ROOT/cases/$spec.toml > $f
    if [ $mode = none ]; then sed -i 's/^\[mesh\]/[mesh]\nrefill_above = 0/' $f; fi
    /usr/bin/time -v $ROOT/target/release/helisim run $f -o out-$n-$mode --json > $n-$mode.json 2> $n-$mode.err
  done
done
echo done > finished
