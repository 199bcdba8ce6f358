#!/usr/bin/env bash
# Regenerates the tables and plots of docs/records/rft.md (about 2 s).
# Usage: bash docs/records/rft/make.sh   (from the repository root, after `cargo build --release`)
set -euo pipefail
bin=./target/release/helisim
out=docs/records/rft
for ch in 1 2; do
  rm -f "$out/channel$ch.jsonl"
  for v in thesis corrected; do
    for c in lighthill lauga; do
      $bin rft --json --variant $v --coefficients $c cases/channel$ch-experiment >> "$out/channel$ch.jsonl"
    done
  done
  $bin compare "$out/channel$ch.jsonl" -r experiments_channel$ch -r rft_channel$ch \
    -o "$out/channel$ch" --title "RFT, channel $ch" > /dev/null
done
