#!/bin/sh
# The coarsening pipeline on a 1,000,000-hex box (BENCH_N^3, default 100^3, binary stream, checked
# and stamped as hexgen writes it, so its head stage checks only where it acts) with
# a 20x20x20 interior region: wall and CPU seconds and peak memory of every stage run alone
# from a file (hexlayout in its default --all mode, and --woodbury), the whole pipeline as one shell pipe
# (best of BENCH_PIPE_RUNS, default 3), and its floor: the same 7-process pipe where the 6
# transforming stages are bench-out/copy (libhex read + write, nothing else) and the last is
# hexquality.  Then, where python3-vtk9 is installed, VTK reading the input as .vtu and
# computing the scaled Jacobian (tests/bench/quality_vtk.py), and the ratios.
# Prints "key value" lines.  Run from the repo root after make (tests/bench/run builds copy).
set -e
cd "$(dirname "$0")/../.."
. tests/bench/lib.sh
runs=${BENCH_PIPE_RUNS:-3}
lo=$((n / 2 - 10)) hi=$((n / 2 + 10))
hexgen box $n $n $n -b > "$tmp/in.hexb"
echo "hexes $((n * n * n))"
echo "threads $(nproc)"
# stage NAME "COMMAND" IN OUT: wall s, user+sys s, peak MiB of one run.
stage() {
	/usr/bin/time -f '%e %U %S %M' -o "$tmp/t" sh -c "$2 < $tmp/$3 > $tmp/$4"
	read -r w u s m < "$tmp/t"
	echo "stage_${1}_s $w"
	echo "stage_${1}_cpu_s $(echo "$u $s" | awk '{ printf "%.2f", $1 + $2 }')"
	echo "stage_${1}_peak_mib $(echo "$m" | awk '{ printf "%.1f", $1 / 1024 }')"
}
stage copy "$copy" in.hexb copy
stage hexpillow "hexpillow --box $lo,$lo,$lo,$hi,$hi,$hi" in.hexb p
stage hexlayout_all "hexlayout --ratio 0.5" p l   # --all is the default mode
stage hexlayout_woodbury "hexlayout --woodbury --ratio 0.5" p lw
stage hexpredict hexpredict l q
stage hexcollapse hexcollapse q c
stage hexextract hexextract c e
stage hexsmooth hexsmooth e f
stage hexquality hexquality f r
hexquality --json "$tmp/f" | sed -n 's/.*"region_coarsening": *\([0-9.]*\).*"net_coarsening": *\([0-9.]*\).*/region_coarsening \1\nnet_coarsening \2/p'
# best NAME "PIPE": best wall seconds of $runs runs of a shell pipe.
best_pipe() {
	b=
	i=0
	while [ $i -lt "$runs" ]; do
		/usr/bin/time -f %e -o "$tmp/t" sh -c "$2" || exit 1
		t=$(cat "$tmp/t")
		b=$(echo "$t ${b:-$t}" | awk '{ print ($1 < $2) ? $1 : $2 }')
		i=$((i + 1))
	done
	echo "${1}_s $b"
}
best_pipe pipeline "hexpillow --box $lo,$lo,$lo,$hi,$hi,$hi < $tmp/in.hexb | hexlayout --ratio 0.5 | hexpredict | hexcollapse | hexextract | hexsmooth | hexquality > /dev/null"
best_pipe pipeline_floor "$copy < $tmp/in.hexb | $copy | $copy | $copy | $copy | $copy | hexquality > /dev/null"
if /usr/bin/python3 -c 'import vtk, numpy' 2> /dev/null; then
	/usr/bin/python3 tests/bench/quality_vtk.py "$tmp/in.hexb" "$tmp/in.vtu" > "$tmp/vtk"
	cat "$tmp/vtk"
fi
