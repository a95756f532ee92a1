#!/bin/sh
# Conversion speed and peak memory: hexconvert against `meshio convert` and `gmsh -save` on a
# jittered box (default 100^3 = 1,000,000 hexes) written as VTK legacy ASCII and MSH 4.1 ASCII
# by hexconvert.  Each tool converts to its own binary output (hexconvert: the native binary
# variant; meshio: binary VTK / MSH; gmsh: binary MSH 4.1).  Times are the best of RUNS runs
# (default 2), peak memory (max RSS) from GNU time.  Usage: sh tests/bench/convert.sh [N [RUNS]]
cd "$(dirname "$0")/../.." || exit 2
n=${1:-100} runs=${2:-2}
PATH="$(pwd)/bin:$PATH"
tmp=$(mktemp -d) || exit 2
trap 'rm -rf "$tmp"' EXIT
TIME=/usr/bin/time
[ -x "$TIME" ] || { echo "GNU time (/usr/bin/time) is needed"; exit 2; }
hexgen box "$n" "$n" "$n" --jitter 0.3 -b -o "$tmp/box.hexmesh" || exit 1
hexconvert -q "$tmp/box.hexmesh" -o "$tmp/box.vtk" || exit 1
hexconvert -q "$tmp/box.hexmesh" -o "$tmp/box.msh" || exit 1
echo "# $((n * n * n)) hexes; input sizes: vtk $(du -m "$tmp/box.vtk" | cut -f1) MB, msh $(du -m "$tmp/box.msh" | cut -f1) MB; $(nproc) cores"

# measure LABEL COMMAND...: best wall time and the peak RSS of that run
measure() {
	label=$1; shift
	best=; mem=
	i=0
	while [ $i -lt "$runs" ]; do
		if ! $TIME -f "%e %M" -o "$tmp/t" "$@" > /dev/null 2> "$tmp/err"; then
			echo "$label: failed: $(tail -n 1 "$tmp/err")"; return
		fi
		read -r t m < "$tmp/t"
		if [ -z "$best" ] || [ "$(echo "$t < $best" | bc)" = 1 ]; then best=$t mem=$m; fi
		i=$((i + 1))
	done
	printf '%-34s %8.2f s %8d MiB\n' "$label" "$best" $((mem / 1024))
	echo "$label $best $mem" >> "$tmp/results"
}

for in in vtk msh; do
	measure "hexconvert $in -> hexmesh binary" hexconvert -q -b "$tmp/box.$in" -o "$tmp/out.hexmesh"
	if command -v meshio > /dev/null 2>&1; then
		measure "meshio convert $in -> $in binary" meshio convert "$tmp/box.$in" "$tmp/out.$in"
	fi
	if [ -x /usr/bin/gmsh ]; then
		measure "gmsh -save $in -> msh binary" /usr/bin/gmsh "$tmp/box.$in" -save -bin -o "$tmp/gout.msh"
	fi
done
# Ratios: the others' time over hexconvert's on the same input.
awk '{ split($0, a, " "); } /^hexconvert vtk/ {hv=$(NF-1); hvm=$NF} /^hexconvert msh/ {hm=$(NF-1); hmm=$NF}
     /^meshio convert vtk/ {mv=$(NF-1); mvm=$NF} /^meshio convert msh/ {mm=$(NF-1); mmm=$NF}
     /^gmsh -save vtk/ {gv=$(NF-1); gvm=$NF} /^gmsh -save msh/ {gm=$(NF-1); gmm=$NF}
     END {
	if (mv) printf "speed-up vs meshio: vtk %.1fx (memory %.2fx), msh %.1fx (memory %.2fx)\n", mv/hv, hvm/mvm, mm/hm, hmm/mmm;
	if (gv) printf "speed-up vs gmsh:   vtk %.1fx (memory %.2fx), msh %.1fx (memory %.2fx)\n", gv/hv, hvm/gvm, gm/hm, hmm/gmm;
     }' "$tmp/results"
