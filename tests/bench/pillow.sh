#!/bin/sh
# Pillowing a 20x20x20 block in a 1,000,000-hex box (BENCH_N^3, default 100^3) and smoothing
# it: best of 3 wall times against bench-out/copy (libhex read + write of the same stream) and
# hexquality --json.  Prints "key value" lines.  Run from the repo root after make
# (tests/bench/run builds copy).
set -e
cd "$(dirname "$0")/../.."
. tests/bench/lib.sh
hexgen box "$n" "$n" "$n" -b > "$tmp/box.hm"
lo=$((n / 2 - 10)) hi=$((n / 2 + 10))
box="$lo,$lo,$lo,$hi,$hi,$hi"
hexpillow --box "$box" "$tmp/box.hm" > "$tmp/pillowed.hm"
echo "hexes $((n * n * n))"
echo "pillow_new_hexes $(( $(hexinfo "$tmp/pillowed.hm" | awk '$1 == "hexes" { print $2 }') - n * n * n ))"
c=$(best "$copy" "$tmp/box.hm")
p=$(best hexpillow --box "$box" "$tmp/box.hm")
s=$(best hexsmooth "$tmp/pillowed.hm")
q=$(best hexquality --json "$tmp/box.hm")
echo "read_write_s $c"
echo "hexpillow_s $p"
echo "hexsmooth_s $s"
echo "hexquality_json_s $q"
echo "ratio_pillow_over_read_write $(ratio "$p" "$c")"
echo "ratio_pillow_over_hexquality_json $(ratio "$p" "$q")"
