#!/bin/bash
# The records of docs/methods/meshing.md, "What a Delaunay fill would save". Needs the pip
# packages gmsh (4.15.2 here), meshio, numpy, scipy. About 3 minutes per robot on 2 cores.
# Usage: docs/records/volume-fill/run.sh [OUTDIR [NAME=CASE.toml ...]]
# (default /tmp/volume-fill and the five robots below)
set -euo pipefail
cd "$(dirname "$0")/../../.."
out=${1:-/tmp/volume-fill}
shift || true
robots=("$@")
if [ ${#robots[@]} -eq 0 ]; then
    robots=(b3=cases/channel1-center/B3.toml b3star=cases/channel2-center/B3star.toml
        d3=cases/channel1-center/D3.toml c6=cases/channel1-experiment/C6.toml d6=cases/channel1-experiment/D6.toml)
fi
mkdir -p "$out"
cargo build --release --example volume_fill
fill=target/release/examples/volume_fill
for spec in "${robots[@]}"; do
    name=${spec%%=*}
    case_file=${spec#*=}
    {
        echo "# $name ($case_file, its standard mesh)"
        $fill carve "$case_file" "$out/$name.msh"
        echo "## gmsh's Delaunay (1) and HXT (10) fills at the bisection mesh's own edge lengths"
        python3 docs/records/volume-fill/delaunay_packing.py "$out/$name.msh" 1 1.0 "$out/$name-delaunay.msh"
        python3 docs/records/volume-fill/delaunay_packing.py "$out/$name.msh" 10 1.0 | tail -2
        echo "## the Delaunay fill with gmsh's Netgen optimiser (GMSH_OPTIONS=OptimizeNetgen=1)"
        GMSH_OPTIONS=OptimizeNetgen=1 python3 docs/records/volume-fill/delaunay_packing.py "$out/$name.msh" 1 1.0 "$out/$name-netgen.msh" | tail -2
        echo "## where the elements are"
        python3 docs/records/volume-fill/fill_bins.py "$out/$name.msh" "$out/$name-delaunay.msh" "$out/$name-netgen.msh"
        echo "## free swimming on each fill with the same shell"
        for f in "$name" "$name-delaunay" "$name-netgen"; do
            /usr/bin/time -f "%e s wall, %M KB peak" $fill swim "$case_file" "$out/$f.msh" 2>&1
        done
    } 2>&1 | tee "$out/$name.txt"
done
