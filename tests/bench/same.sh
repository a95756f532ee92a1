#!/bin/sh
# Issue 12: a speed change must leave every output byte-identical.  Usage:
#   sh tests/bench/same.sh BEFORE_BIN [AFTER_BIN]
# runs, with both binary directories (AFTER_BIN defaults to bin/), and compares stdout,
# stderr and exit status of: hexquality (report, --json, --per-hex, --histogram, --check,
# --verdict --json; 1 and 2 threads) on the samples, jittered boxes (one with inverted and
# degenerate hexes, two at extreme scales), hexes meeting at edges only, a pillowed jittered
# box region, the README pipeline's streams of a 30^3 box and the real meshes present under
# $HEXKIT_DATA (default ../shared/data; converted by hexconvert -b); hexpillow (its gates) on
# two boxes; hexcollapse and hexextract on the pipeline's streams; hexsmooth on the pipeline's
# last stream, the pillowed jittered box, the inverted box and the cylinder; hexlayout on the
# pipeline's pillowed stream; hexpredict on the pipeline's layout and, with hexquality --json and
# hexinfo --topology, on a 57,600-hex box (the node lists on threads).
# Prints one line per difference and "N runs, M differ"; exits 1 when any differs.
set -e
cd "$(dirname "$0")/../.."
before=${1:?usage: same.sh BEFORE_BIN [AFTER_BIN]}
after=${2:-bin}
before=$(cd "$before" && pwd) after=$(cd "$after" && pwd)
data=${HEXKIT_DATA:-../shared/data}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
B=$before
"$B/hexgen" box 24 20 16 --jitter 0.3 --seed 5 -b > "$tmp/jbox"
# node (3,2,2) pushed through its neighbours (inverted hexes), node (1,1,1) onto (2,1,1) (degenerate)
"$B/hexgen" box 6 5 4 -a | awk 'NR == 104 { $0 = "5.2 2.1 2.3" } NR == 53 { $0 = "2 1 1" } 1' > "$tmp/inverted"
# hexes 1 3 5 7 9 of a 3x3x1 box: they meet at edges only (non-manifold edges)
"$B/hexgen" box 3 3 1 -a | awk '/^@hexes/ { sub(/ 9 /, " 5 "); print; inh = 1; i = 0; next }
	/^@/ { inh = 0 } inh { i++; if (i % 2 == 1) print; next } 1' > "$tmp/checker"
"$B/hexgen" box 6 5 4 --jitter 0.3 --size 1e-40,1e-40,1e-40 -b > "$tmp/tiny"
"$B/hexgen" box 6 5 4 --jitter 0.3 --size 1e-30,1,1e30 -b > "$tmp/stretched"
"$B/hexgen" box 30 30 30 -b > "$tmp/box"
"$B/hexpillow" --box 10,10,10,20,20,20 < "$tmp/box" > "$tmp/p"
"$B/hexlayout" --ratio 0.5 < "$tmp/p" > "$tmp/l"
"$B/hexpredict" < "$tmp/l" > "$tmp/q"
"$B/hexcollapse" < "$tmp/q" > "$tmp/c"
"$B/hexextract" < "$tmp/c" > "$tmp/e"
"$B/hexpillow" --box 6,6,4,16,14,12 < "$tmp/jbox" > "$tmp/jp"
# a box above the size where the node lists are sorted on threads (32,768 hexes), and its layout
"$B/hexgen" box 40 40 36 --jitter 0.2 --seed 9 -b > "$tmp/big"
"$B/hexpillow" --box 12,12,10,28,28,26 < "$tmp/big" > "$tmp/bigp"
"$B/hexlayout" --ratio 0.5 < "$tmp/bigp" > "$tmp/bigl"
inputs="samples/blocks.hexmesh samples/box8.hexmesh samples/cylinder.hexmesh samples/part.hexmesh
$tmp/jbox $tmp/checker $tmp/inverted $tmp/tiny $tmp/stretched $tmp/jp $tmp/box $tmp/q $tmp/e"
for f in real/cinolib_rockerarm.mesh real/sfepy_acoustics_mesh3d.mesh real/gmds_hexa.vtk \
	real/mfem_fichera.mesh unstructured/hexdom_bunny_hex_improve.vtk unstructured/hexdom_hepta_hex.vtk; do
	[ -f "$data/$f" ] || continue
	n=$(basename "$f")
	"$B/hexconvert" -b "$data/$f" > "$tmp/$n" 2> /dev/null || continue
	inputs="$inputs $tmp/$n"
done
runs=0 bad=0
# same NAME INPUT CMD...: run CMD (a tool and its options) from both directories on INPUT.
same() {
	name=$1 in=$2
	shift 2
	tool=$1
	shift
	for t in 1 2; do
		for side in before after; do
			eval d=\$$side
			set +e
			HEXKIT_THREADS=$t "$d/$tool" "$@" < "$in" > "$tmp/$side.out" 2> "$tmp/$side.err"
			echo $? > "$tmp/$side.rc"
			set -e
			sed "s|$d/||g" "$tmp/$side.err" > "$tmp/$side.e2"
		done
		runs=$((runs + 1))
		if ! cmp -s "$tmp/before.out" "$tmp/after.out" || ! cmp -s "$tmp/before.e2" "$tmp/after.e2" ||
			! cmp -s "$tmp/before.rc" "$tmp/after.rc"; then
			bad=$((bad + 1))
			echo "differs: HEXKIT_THREADS=$t $tool $* < $name"
		fi
	done
}
for f in $inputs; do
	n=$(basename "$f")
	same "$n" "$f" hexquality
	same "$n" "$f" hexquality --json
	same "$n" "$f" hexquality --per-hex
	same "$n" "$f" hexquality --histogram
	same "$n" "$f" hexquality --check
	same "$n" "$f" hexquality --verdict --json
done
same jp "$tmp/jp" hexquality --json --set pillow
same big "$tmp/big" hexquality --json
same bigp "$tmp/bigp" hexquality --json --set pillow
same big "$tmp/big" hexinfo --topology
same l "$tmp/l" hexpredict
same bigl "$tmp/bigl" hexpredict
same bigl "$tmp/bigl" hexpredict --json -v
same q "$tmp/q" hexquality --json --set region
same box "$tmp/box" hexpillow --box 10,10,10,20,20,20
same jbox "$tmp/jbox" hexpillow --box 6,6,4,16,14,12
same q "$tmp/q" hexcollapse
same c "$tmp/c" hexextract
same q "$tmp/q" hexcollapse -a
same c "$tmp/c" hexextract -a
# the smoother (hexsmooth, and hexlayout's look-ahead, which smooths each candidate)
same e "$tmp/e" hexsmooth
same jp "$tmp/jp" hexsmooth -v
same inverted "$tmp/inverted" hexsmooth --all --untangle -v
same cylinder samples/cylinder.hexmesh hexsmooth --all -v
same p "$tmp/p" hexlayout --ratio 0.5
echo "$runs runs, $bad differ"
[ "$bad" -eq 0 ]
