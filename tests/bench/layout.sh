#!/bin/sh
# hexlayout's search against the region size on an unstructured mesh: hexgen pillowbox (a box
# with a pillowed and smoothed inner block: valence-3 and -5 singular curves on the block's
# edges), 297,096 hexes at the default BENCH_LAYOUT_CELLS=66, and balls of about 1k, 5k, 20k
# and 60k hexes across the block's singular edges, pillowed with hexpillow.  One run each of
# hexlayout --smooth-layers 2 (as hexcoarsen runs it): user+sys CPU seconds, peak memory, and
# how the search ended ("key value" lines; a refusal is a result of the search too).
# Then the structured case the search coarsens: a jittered BENCH_LAYOUT_BOX^3 box (67: 300,763
# hexes) with its inner block (box 14..53, scaled with B) pillowed, whose look-ahead smooths two tied
# family candidates: CPU and wall seconds (the look-ahead's smoothings and a bucket's
# predictions run on hexi_threads() threads), and the same with HEXKIT_THREADS=1.
set -e
cd "$(dirname "$0")/../.."
. tests/bench/lib.sh
c=${BENCH_LAYOUT_CELLS:-66}
hexgen pillowbox --cells "$c" --inner $((c - 26)) -b > "$tmp/m.hm"
echo "layout_mesh_hexes $(hexinfo "$tmp/m.hm" | awk '$1 == "hexes" { print $2 }')"
s=$(echo "$c" | awk '{ print $1 / 66 }') # the balls scale with the mesh
for r in "1k 18,18,33,6.2" "5k 18,18,33,10.6" "20k 18,18,33,16.8" "60k 26,26,33,24.3"; do
	set -- $r
	ball=$(echo "$2" | awk -F, -v s="$s" '{ printf "%g,%g,%g,%g", $1 * s, $2 * s, $3 * s, $4 * s }')
	hexpillow --sphere "$ball" -b "$tmp/m.hm" > "$tmp/p.hm" 2> /dev/null
	sets=$(hexinfo "$tmp/p.hm" | awk '$1 == "@set" { printf "%s ", $4 }')
	/usr/bin/time -f '%U %S %M' -o "$tmp/t" hexlayout --smooth-layers 2 "$tmp/p.hm" > /dev/null 2> "$tmp/e" &&
		how=layout || how=refused
	echo "layout_r$1_region_hexes $(echo "$sets" | cut -d' ' -f1)"
	echo "layout_r$1_pillow_hexes $(echo "$sets" | cut -d' ' -f2)"
	echo "layout_r$1_cpu_s $(awk '{ printf "%.2f\n", $1 + $2 }' "$tmp/t")"
	echo "layout_r$1_peak_mib $(awk '{ printf "%.1f\n", $3 / 1024 }' "$tmp/t")"
	echo "layout_r$1_result $how"
done
b=${BENCH_LAYOUT_BOX:-67}
lo=$((b * 14 / 67)) hi=$((b - b * 14 / 67))
hexgen box "$b" "$b" "$b" --jitter 0.2 -b | hexpillow --box $lo,$lo,$lo,$hi,$hi,$hi -b > "$tmp/p.hm" 2> /dev/null
echo "layout_box_pillowed_hexes $(hexinfo "$tmp/p.hm" | awk '$1 == "hexes" { print $2 }')"
echo "layout_box_region_hexes $(hexinfo "$tmp/p.hm" | awk '$1 == "@set" { print $4; exit }')"
/usr/bin/time -f '%U %S %M %e' -o "$tmp/t" hexlayout --smooth-layers 2 "$tmp/p.hm" > /dev/null 2> "$tmp/e" &&
	how=layout || how=refused
echo "layout_box_cpu_s $(awk '{ printf "%.2f\n", $1 + $2 }' "$tmp/t")"
echo "layout_box_wall_s $(awk '{ printf "%.2f\n", $4 }' "$tmp/t")"
echo "layout_box_peak_mib $(awk '{ printf "%.1f\n", $3 / 1024 }' "$tmp/t")"
echo "layout_box_result $how"
HEXKIT_THREADS=1 /usr/bin/time -f '%U %S %M %e' -o "$tmp/t" hexlayout --smooth-layers 2 "$tmp/p.hm" > /dev/null 2> "$tmp/e" || :
echo "layout_box_1thread_cpu_s $(awk '{ printf "%.2f\n", $1 + $2 }' "$tmp/t")"
echo "layout_box_1thread_wall_s $(awk '{ printf "%.2f\n", $4 }' "$tmp/t")"
