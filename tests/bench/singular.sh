#!/bin/sh
# Singularity structure (hexinfo --singularities: singular curves and the base complex) on the
# 1,000,000-hex box (BENCH_N^3) against hexinfo --topology (the valence count alone), and on
# unstructured meshes of two sizes (cube-sphere, pillowed box) to show the cost is linear.
# Best of 3 wall times, "key value" lines.  Run from the repo root after make.
set -e
cd "$(dirname "$0")/../.."
. tests/bench/lib.sh
hexgen box "$n" "$n" "$n" -b > "$tmp/box.hm"
echo "hexes $((n * n * n))"
echo "hexinfo_topology_s $(best hexinfo --topology "$tmp/box.hm")"
echo "hexinfo_singularities_s $(best hexinfo --singularities "$tmp/box.hm")"
echo "hexinfo_singularities_rss_mib $(rss_mib hexinfo --singularities "$tmp/box.hm")"
for c in "20 20" "40 40"; do
	set -- $c
	hexgen cubesphere --cells "$1" --radial "$2" -b > "$tmp/s.hm"
	h=$(hexinfo "$tmp/s.hm" | awk '$1 == "hexes" { print $2 }')
	echo "cubesphere_${1}_hexes $h"
	echo "cubesphere_${1}_singularities_s $(best hexinfo --singularities "$tmp/s.hm")"
done
