#!/bin/sh
# hexquality benchmark: full default report on jittered boxes of 125,000 and 1,000,000 hexes
# (binary stream), best of 3 wall times and peak RSS; where python3-vtk9 is installed, VTK
# reading the same mesh as .vtu plus vtkMeshQuality scaled Jacobian, and the ratio.
# Prints "key value" lines.  Run from the repo root after make.
set -e
cd "$(dirname "$0")/../.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
best() { # best wall seconds of 3 runs of "$@" (stdout discarded)
	for i in 1 2 3; do
		/usr/bin/time -f %e -a -o "$tmp/t" "$@" > /dev/null
	done
	sort -g "$tmp/t" | head -n 1
	rm -f "$tmp/t"
}
rss_mib() { /usr/bin/time -f %M -o "$tmp/m" "$@" > /dev/null; awk '{ printf "%.1f\n", $1 / 1024 }' "$tmp/m"; }
cpu_s() { /usr/bin/time -f '%U %S' -o "$tmp/c" "$@" > /dev/null; awk '{ printf "%.3f\n", $1 + $2 }' "$tmp/c"; }
echo "threads $(nproc)"
for n in 50 100; do
	hexes=$((n * n * n))
	bin/hexgen box $n $n $n --jitter 0.3 -b > "$tmp/m.hexb"
	ours=$(best bin/hexquality "$tmp/m.hexb")
	echo "hexquality_report_s_$hexes $ours"
	echo "hexquality_report_cpu_s_$hexes $(cpu_s bin/hexquality "$tmp/m.hexb")"
	echo "hexquality_json_s_$hexes $(best bin/hexquality --json "$tmp/m.hexb")"
	echo "hexquality_verdict_s_$hexes $(best bin/hexquality --verdict "$tmp/m.hexb")"
	echo "hexquality_peak_rss_mib_$hexes $(rss_mib bin/hexquality "$tmp/m.hexb")"
	if /usr/bin/python3 -c 'import vtk, numpy' 2> /dev/null; then
		/usr/bin/python3 tests/bench/quality_vtk.py "$tmp/m.hexb" "$tmp/m.vtu" > "$tmp/vtk"
		sed "s/\$/_$hexes/; s/^\([^ ]*\) \(.*\)_$hexes\$/\1_$hexes \2/" "$tmp/vtk"
		for tag in zlib raw; do
			vtk=$(awk -v k="vtk_${tag}_total_s" '$1 == k { print $2 }' "$tmp/vtk")
			echo "ratio_hexquality_over_vtk_${tag}_$hexes $(echo "$ours $vtk" | awk '{ printf "%.3f\n", $1 / $2 }')"
		done
	fi
done
