#!/bin/sh
# The coarsening pipeline on a 1,000,000-hex box (100^3, binary stream) with a 20x20x20
# interior region: wall seconds of every stage run alone, of the whole pipeline as one shell
# pipe (best of 3), and of hexlayout --all by itself; then, where python3-vtk9 is installed,
# VTK reading the input as .vtu and computing the scaled Jacobian (tests/bench/quality_vtk.py),
# and the ratio.  Prints "key value" lines.  Run from the repo root after make.
set -e
cd "$(dirname "$0")/../.."
PATH=$PWD/bin:$PATH
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
wall() { /usr/bin/time -f %e -o "$tmp/t" "$@"; cat "$tmp/t"; }
n=${BENCH_N:-100}
lo=$((n / 2 - 10)) hi=$((n / 2 + 10))
hexgen box $n $n $n -b > "$tmp/in.hexb"
echo "hexes $((n * n * n))"
echo "threads $(nproc)"
s() { echo "stage_${1}_s $(wall sh -c "$2 < $tmp/$3 > $tmp/$4")"; }
s hexpillow "hexpillow --box $lo,$lo,$lo,$hi,$hi,$hi" in.hexb p
s hexlayout_all "hexlayout --all" p l
s hexlayout_woodbury "hexlayout --woodbury" p lw
s hexpredict hexpredict l q
s hexcollapse hexcollapse q c
s hexextract hexextract c e
s hexsmooth hexsmooth e f
s hexquality hexquality f r
hexquality --json "$tmp/f" | sed -n 's/.*"region_coarsening": *\([0-9.]*\).*"net_coarsening": *\([0-9.]*\).*/region_coarsening \1\nnet_coarsening \2/p'
pipe="hexpillow --box $lo,$lo,$lo,$hi,$hi,$hi < $tmp/in.hexb | hexlayout --ratio 0.5 | hexpredict | hexcollapse | hexextract | hexsmooth | hexquality > /dev/null"
best=
for i in 1 2 3; do
	t=$(wall sh -c "$pipe")
	best=$(echo "$t ${best:-$t}" | awk '{ print ($1 < $2) ? $1 : $2 }')
done
echo "pipeline_s $best"
if /usr/bin/python3 -c 'import vtk, numpy' 2> /dev/null; then
	/usr/bin/python3 tests/bench/quality_vtk.py "$tmp/in.hexb" "$tmp/in.vtu" > "$tmp/vtk"
	cat "$tmp/vtk"
	for tag in zlib raw; do
		v=$(awk -v k="vtk_${tag}_total_s" '$1 == k { print $2 }' "$tmp/vtk")
		[ -n "$v" ] && echo "ratio_pipeline_over_vtk_${tag} $(echo "$best $v" | awk '{ printf "%.3f\n", $1 / $2 }')"
	done
fi
