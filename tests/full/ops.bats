#!/usr/bin/env bats
# make check-full: column collapses and sheet extractions on the shared real meshes, each
# checked valid and equal to its prediction edge by edge.
bats_require_minimum_version 1.5.0
load ../test_helper
load ../ops_helper

setup() { T="$BATS_TEST_TMPDIR"; }

@test "real meshes: a column collapse stays valid and matches its prediction" {
	command -v hexconvert > /dev/null || skip "hexconvert is not built (foreign formats not merged)"
	command -v hexquality > /dev/null || skip "hexquality is not built"
	[ -d "$DATA/gmsh" ] || skip "no shared data at $DATA"
	done=0
	for f in "$DATA"/gmsh/*.vtk; do
		hexconvert "$f" > "$T/m.hexmesh" 2>/dev/null || continue
		nh=$(count hexes < "$T/m.hexmesh")
		# Quads: bottom and front faces of hexes 1 and 100, both diagonals.
		for k in 1 100; do
			h=$(sed -n "/^@hexes/,/^@/p" "$T/m.hexmesh" | sed -n "$((k + 1))p")
			set -- $h
			for quad in "$1 $2 $3 $4" "$2 $3 $4 $1" "$1 $2 $6 $5" "$2 $6 $5 $1"; do
				with_layout "$T/m.hexmesh" "collapse 4" "$quad" > "$T/l.hexmesh"
				hexpredict --boundary-band 0,360 --interior 0,99 "$T/l.hexmesh" > "$T/p.hexmesh" 2>/dev/null || continue
				hexcollapse "$T/p.hexmesh" > "$T/o.hexmesh"
				[ "$(count hexes < "$T/o.hexmesh")" -lt "$nh" ]
				run hexquality --check "$T/o.hexmesh"
				[ "$status" -eq 0 ] || { echo "$f $quad: $output"; false; }
				run sh -c "hexquality --json '$T/o.hexmesh' | python3 -c 'import json,sys; print(json.load(sys.stdin)[\"prediction_mismatches\"])'"
				[ "$output" = 0 ] || { echo "$f $quad: mismatches $output"; false; }
				done=$((done + 1))
			done
		done
	done
	[ "$done" -ge 3 ]
}

@test "real meshes: an extraction stays valid and matches its prediction" {
	command -v hexconvert > /dev/null || skip "hexconvert is not built (foreign formats not merged)"
	command -v hexquality > /dev/null || skip "hexquality is not built"
	[ -d "$DATA/gmsh" ] || skip "no shared data at $DATA"
	done=0
	# (gmds_hexa.vtk is left out: its 666 unmerged coincident nodes make crack surfaces, and
	# without a geometry section the midpoints of merged crack nodes invert hexes there.)
	for f in "$DATA"/gmsh/*.vtk "$DATA"/gmsh/*_v41.msh; do
		[ -e "$f" ] || continue
		hexconvert "$f" > "$T/m.hexmesh" 2>/dev/null || continue
		# Seeds: the three edge directions of the first hex.
		h=$(sed -n '/^@hexes/{n;p;q}' "$T/m.hexmesh")
		set -- $h
		for seed in "$1 $2" "$2 $3" "$1 $5"; do
			with_layout "$T/m.hexmesh" "extract 2" "$seed" > "$T/l.hexmesh"
			hexpredict --boundary-band 0,360 --interior 0,99 "$T/l.hexmesh" > "$T/p.hexmesh" 2>/dev/null || continue
			hexextract "$T/p.hexmesh" > "$T/o.hexmesh" || continue
			run hexquality --check "$T/o.hexmesh"
			[ "$status" -eq 0 ] || { echo "$f $seed: $output"; false; }
			run sh -c "hexquality --json '$T/o.hexmesh' | python3 -c 'import json,sys; print(json.load(sys.stdin)[\"prediction_mismatches\"])'"
			[ "$output" = 0 ] || { echo "$f $seed: mismatches $output"; false; }
			done=$((done + 1))
		done
	done
	[ "$done" -ge 6 ]
}
