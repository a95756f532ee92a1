#!/bin/sh
# hexsmooth's cost against the smoothed set: a pillowed k^3 block in a box of 40^3 hexes for
# growing k (the smoothed set grows as k^3), and a fixed 12^3 block in growing boxes (the set
# stays, the mesh grows).  Best of 3 user+sys CPU seconds of hexsmooth, and the same for a
# read + write copy of the stream, whose difference is the smoothing.  "key value" lines.
set -e
cd "$(dirname "$0")/../.."
. tests/bench/lib.sh
cpu() {
	for i in 1 2 3; do
		/usr/bin/time -f '%U %S' -a -o "$tmp/t" "$@" > /dev/null 2> /dev/null
	done
	awk '{ print $1 + $2 }' "$tmp/t" | sort -g | head -n 1
	rm -f "$tmp/t"
}
run() { # box size, block size
	b=$1 k=$2 lo=$(( ($1 - $2) / 2 )) hi=$(( ($1 + $2) / 2 ))
	hexgen box "$b" "$b" "$b" -b > "$tmp/box.hm"
	hexpillow --box "$lo,$lo,$lo,$hi,$hi,$hi" "$tmp/box.hm" > "$tmp/p.hm"
	set_hexes=$(hexsmooth -v "$tmp/p.hm" 2>&1 > /dev/null | awk '{ print $2 }')
	s=$(cpu hexsmooth "$tmp/p.hm")
	c=$(cpu "$copy" "$tmp/p.hm")
	echo "box${b}_block${k}_smoothed_hexes $set_hexes"
	echo "box${b}_block${k}_hexsmooth_cpu_s $s"
	echo "box${b}_block${k}_copy_cpu_s $c"
	echo "box${b}_block${k}_us_per_smoothed_hex $(echo "$s $c $set_hexes" | awk '{ printf "%.1f\n", ($1 - $2) * 1e6 / $3 }')"
}
for k in 6 12 18 24; do run 40 "$k"; done
for b in 24 48 72; do run "$b" 12; done
