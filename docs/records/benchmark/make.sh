#!/usr/bin/env bash
# Regenerates the benchmark record of docs/validation/README.md: every thesis CFD case at the
# standard preset (two cases side by side), the RFT of every experiment, and the comparison with
# the thesis' tables. About 13 minutes and 3.5 GB on 2 cores. Resumable: rerun after an
# interruption and the cases with a matching result are kept.
# Usage: bash docs/records/benchmark/make.sh [WORKDIR]   (from the repository root)
set -euo pipefail
work=${1:-out/benchmark-record}
record=docs/records/benchmark
cargo build --release --quiet
/usr/bin/time -f "%e s wall, %M KB peak (largest process)" \
  ./target/release/helisim benchmark --preset standard --jobs 2 --out "$work"
rm -rf "$record/plots"
for f in report.md comparison.csv summary.csv results.jsonl rft.jsonl; do
  cp "$work/$f" "$record/$f"
done
# The PNG plots only (report.md links them; the SVGs and report.html stay in WORKDIR).
(cd "$work" && find plots -name '*.png') | while read -r p; do
  mkdir -p "$record/$(dirname "$p")"
  cp "$work/$p" "$record/$p"
done
python3 "$record/tables.py" "$record/comparison.csv" "$record/summary.csv" > "$record/tables.md"
