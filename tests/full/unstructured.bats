#!/usr/bin/env bats
# Issue 8's done-when as a regression guard, on a fixed subset of the regions tests/full/sweep.sh
# runs (make sweep runs them all: an hour and more, so not in check-full, which CI runs).  Each
# region is judged by sweep.sh itself (sweep.sh --one: hexcoarsen --sphere BALL --ratio 0.5; the
# region loses >= 25% of its hexes, the mesh gets smaller, no new interior edge outside 3..5,
# min scaled Jacobian >= min(0.3, the input's), hexquality --check passes, predicted == actual).
# The balls are tests/full/regions.sh's on these meshes (centre10 etc.: 10-30% of the hexes).
# The floor is what the branch meets at 2026-12-25 (cover9: all 7; 3 on main at 2026-12-17, the
# deal.II ball's centre and two butterfly regions); the goal is three in four.  Raise FLOOR when
# main does better.  Every
# refusal is one line naming what blocks it.  About 30 s of CPU (HexDom mount's centre30, the one
# region coarsened short of the goal, is left to make sweep: it alone costs minutes).
bats_require_minimum_version 1.5.0
load ../test_helper
load ../layout_helper
ROOT="$(cd "$BATS_TEST_DIRNAME/../.." && pwd)"
PATH="$ROOT/bin:$PATH"
DATA="${HEXKIT_DATA:-$ROOT/../shared/data}"
FLOOR=7

setup() {
	T="$BATS_TEST_TMPDIR"
}

# The regions: mesh (under $DATA, or a hexgen family), label, ball.
regions() {
	cat <<'EOF'
real/dealii_step97_sphere_r7.msh centre10 0.0166667,-0.0166667,0.0166667,0.203386
gen:butterfly:--cells:4:--axial:10 centre30 -0.0650473,-0.073928,1.88213,0.809447
gen:butterfly:--cells:4:--axial:10 low20 -0.0684167,-0.0685961,1.13621,0.604586
real/cinolib_rockerarm.mesh centre20 -0.816787,-0.0615455,1.46719,13.2296
unstructured/hexdom_fertility_hex_improve.vtk centre20 0.381152,0.291043,0.161948,0.167515
gen:ljunction:--cells:6 centre30 1.04687,0.955734,0.563481,0.674425
gen:pillowbox:--cells:10:--inner:6 low20 2.86727,4.61972,4.57114,3.33667
EOF
}

@test "unstructured meshes: the done-when on a fixed subset of regions (floor 7 of 7, goal 3 in 4)" {
	for f in real/dealii_step97_sphere_r7.msh real/cinolib_rockerarm.mesh \
		unstructured/hexdom_fertility_hex_improve.vtk; do
		[ -r "$DATA/$f" ] || skip "real meshes not present"
	done
	local n=0 met=0 m b label ball
	: > "$T/rows"
	while read -r m label ball; do
		b=$(basename "$m" | tr ':' '_' | tr -d -)
		if [ ! -e "$T/$b.in.hexmesh" ]; then
			case $m in
			gen:*) hexgen $(echo "${m#gen:}" | tr ':' ' ') -a -o "$T/$b.in.hexmesh" ;;
			*) hexconvert -q -a -o "$T/$b.in.hexmesh" "$DATA/$m" < /dev/null ;;
			esac
		fi
		work="$T" SWEEP_BIN="$ROOT/bin" sh "$ROOT/tests/full/sweep.sh" --one "$T/$b" "$label" "$ball" >> "$T/rows"
		n=$((n + 1))
	done < <(regions)
	sed 's/^/# /' "$T/rows" >&3
	[ "$(wc -l < "$T/rows")" -eq "$n" ]
	met=$(awk -F '\t' '$4 == "met"' "$T/rows" | wc -l)
	echo "# $met of $n regions met (floor $FLOOR)" >&3
	# a refusal is one line (besides the notes on what was classified or left alone), naming
	# what blocks it
	while IFS='	' read -r b label ball status rest; do
		[ "$status" = refused ] || continue
		grep -v '^hexcoarsen: pass \|: no geometry section: \|: left to the operation ' "$T/$b.$label.err" > "$T/why"
		[ "$(wc -l < "$T/why")" -eq 1 ] || { echo "$b $label: not one line:"; cat "$T/why"; false; }
		grep -q '^hexcoarsen: ' "$T/why"
	done < "$T/rows"
	[ "$met" -ge "$FLOOR" ]
}

@test "a shaped ball the pillow's adjustment cannot pillow is shaped smaller (HexDom bunny, low20)" {
	f="$DATA/unstructured/hexdom_bunny_hex_improve.vtk"
	[ -r "$f" ] || skip "unstructured meshes not present"
	T="$BATS_TEST_TMPDIR"
	hexconvert -q -a -o "$T/in.hexmesh" "$f" < /dev/null
	ball=9765.64,47722.6,23703.3,9366.89
	# the ball shaped at its own size reaches a boundary vertex no change within one ring takes
	# off the interface; the pillow goes on with the closure of fewer of the nearest hexes
	run --separate-stderr -0 hexpillow --sphere "$ball" -o "$T/p.hexmesh" "$T/in.hexmesh"
	re=": shaped the region along the mesh's layers \(no concave edge\): ([0-9]+) -> ([0-9]+) hexes"
	[[ "$stderr" =~ $re ]]
	n0=${BASH_REMATCH[1]} n1=${BASH_REMATCH[2]}
	[ $((10 * n1)) -le $((9 * n0)) ] # smaller than the ball by a tenth or more
	run -0 hexquality --check --since "$T/in.hexmesh" "$T/p.hexmesh"
	# and the whole coarsening meets the done-when there
	run -0 hexcoarsen --sphere "$ball" --ratio 0.5 -o "$T/c.hexmesh" "$T/in.hexmesh"
	run -0 hexquality --json "$T/c.hexmesh"
	awk -v r="$(printf '%s' "$output" | jget '["region_coarsening"]')" 'BEGIN { exit !(r >= 0.25) }'
	awk -v r="$(printf '%s' "$output" | jget '["net_coarsening"]')" 'BEGIN { exit !(r > 0) }'
}

@test "a first pass whose shaped set the layout cannot coarsen is tried at other sizes (HexDom bunny, centre30)" {
	f="$DATA/unstructured/hexdom_bunny_hex_improve.vtk"
	[ -r "$f" ] || skip "unstructured meshes not present"
	hexconvert -q -a -o "$T/in.hexmesh" "$f" < /dev/null
	ball=17408.4,46147.8,22653.3,11990.1
	# at the ball's own size the best layout removes fewer hexes than the pillow adds
	hexpillow --sphere "$ball" "$T/in.hexmesh" 2> /dev/null > "$T/p.hexmesh"
	run --separate-stderr -1 hexlayout --ratio 0.5 --no-check "$T/p.hexmesh"
	[[ "$stderr" == *"region too small"* ]]
	# hexcoarsen goes on with another size, says which and why in one line, and coarsens
	run --separate-stderr -0 hexcoarsen --sphere "$ball" --ratio 0.5 -o "$T/c.hexmesh" "$T/in.hexmesh"
	re="hexcoarsen: $T/in.hexmesh: pass 1: the region shaped at ([0-9.]+)x the selection's size, ([0-9]+) hexes, ([0-9.]+)x the selection's ([0-9]+) \(at 1x: hexlayout: region too small: [^;]*\)"
	[[ "$stderr" =~ $re ]]
	[ "${BASH_REMATCH[1]}" != 1 ]
	# the set it kept is within 0.6-1.5 times the ball's hexes
	awk -v r="${BASH_REMATCH[3]}" 'BEGIN { exit !(r >= 0.6 && r <= 1.5) }'
	run -0 hexquality --check --since "$T/in.hexmesh" "$T/c.hexmesh"
	run -0 hexquality --json "$T/c.hexmesh"
	awk -v r="$(printf '%s' "$output" | jget '["region_coarsening"]')" 'BEGIN { exit !(r >= 0.25) }'
	awk -v r="$(printf '%s' "$output" | jget '["net_coarsening"]')" 'BEGIN { exit !(r > 0) }'
}

@test "a ball cut by the mesh boundary: its collapses merge boundary edges keeping their hex count, and it is coarsened (HexDom bunny, high20)" {
	f="$DATA/unstructured/hexdom_bunny_hex_improve.vtk"
	[ -r "$f" ] || skip "unstructured meshes not present"
	hexconvert -q -a -o "$T/bunny.in.hexmesh" "$f" < /dev/null
	# refused on main: every layout with a positive net merged the pillow's rim edges on the
	# mesh boundary, each merged edge judged strictly by its angle per hex although it kept
	# the hex count of the edges it came from (the rule for an unmerged edge)
	work="$T" SWEEP_BIN="$ROOT/bin" sh "$ROOT/tests/full/sweep.sh" --one "$T/bunny" high20 \
		27869.3,48237.8,23198.2,14683.9 > "$T/row"
	sed 's/^/# /' "$T/row" >&3
	[ "$(cut -f4 "$T/row")" = met ]
}

@test "a refusal by the prediction names a boundary edge by its hexes and angle (MFEM unstructured cube, low20)" {
	f="$DATA/real/mfemdata_unstructured_hex.v22.msh"
	[ -r "$f" ] || skip "real meshes not present"
	hexconvert -q -a -o "$T/in.hexmesh" "$f" < /dev/null
	hexpillow --sphere 0.524966,0.450925,0.225792,0.402224 "$T/in.hexmesh" > "$T/p.hexmesh" 2> /dev/null
	run --separate-stderr -1 hexlayout "$T/p.hexmesh"
	[ -z "$output" ]
	[ "$(printf '%s\n' "$stderr" | wc -l)" -eq 1 ]
	[[ "$stderr" == *"every one of "*" candidate layouts is rejected by the valence prediction (best: "* ]]
	# a boundary edge named is judged by its angle per hex: outside 72..120 with its hexes
	re='boundary edge ([0-9]+)-([0-9]+): ([0-9]+) hexes over ([0-9]+) degrees'
	[[ "$stderr" =~ $re ]]
	awk -v n="${BASH_REMATCH[3]}" -v a="${BASH_REMATCH[4]}" 'BEGIN { exit !(a / n < 72 || a / n > 120) }'
}

@test "a mesh without geometry whose default classification blocks every layout is classified at 45 degrees, and coarsened (HexDom fertility, centre10)" {
	f="$DATA/unstructured/hexdom_fertility_hex_improve.vtk"
	[ -r "$f" ] || skip "unstructured meshes not present"
	hexconvert -q -a -o "$T/fertility.in.hexmesh" "$f" < /dev/null
	ball=0.381152,0.291043,0.161948,0.12578
	# classified at hexclassify's default 30 degrees the coarse free-form surface has creases
	# between neighbouring quads, more than at 45 (they are what a collapse may not merge)
	run -0 hexclassify --no-check -o "$T/c30.hexmesh" "$T/fertility.in.hexmesh"
	run -0 hexclassify --no-check --angle 45 -o "$T/c45.hexmesh" "$T/fertility.in.hexmesh"
	curves() { hexconvert -a -o - "$1" | awk '/^@geometry/ { g = 1; next } /^@/ { g = 0 } g && $1 == 1 { c[$2] = 1 } END { print length(c) }'; }
	[ "$(curves "$T/c45.hexmesh")" -lt "$(curves "$T/c30.hexmesh")" ]
	# with them no size of the shaped ball gives a layout removing more than its pillow adds
	run --separate-stderr -1 hexcoarsen --sphere "$ball" --ratio 0.5 -o "$T/x.hexmesh" "$T/c30.hexmesh"
	[[ "$stderr" == *"region too small"* ]]
	[ ! -e "$T/x.hexmesh" ]
	# from the mesh without geometry hexcoarsen tries 45 degrees after 30, says so in one line
	# naming the refusal at 30, and the region meets the done-when
	work="$T" SWEEP_BIN="$ROOT/bin" sh "$ROOT/tests/full/sweep.sh" --one "$T/fertility" centre10 "$ball" > "$T/row"
	sed 's/^/# /' "$T/row" >&3
	[ "$(cut -f4 "$T/row")" = met ]
	grep -q "^hexcoarsen: $T/fertility.in.hexmesh: no geometry section: classified the boundary with a feature angle of 45 degrees (hexclassify --angle 45; at its default 30: hexlayout: region too small: " "$T/fertility.centre10.err"
	[ "$(grep -c 'feature angle of 45' "$T/fertility.centre10.err")" -eq 1 ]
}

@test "the 45-degree classification and the touching edge's doublet kept where it is: HexDom fertility centre20 and centre30 are coarsened" {
	f="$DATA/unstructured/hexdom_fertility_hex_improve.vtk"
	[ -r "$f" ] || skip "unstructured meshes not present"
	hexconvert -q -a -o "$T/fertility.in.hexmesh" "$f" < /dev/null
	# refused on main: "region too small" at the default 30 degrees; at 45 every pass whose
	# smoothing slid a common node of the input's edge doublets along its curve was rolled
	# back ("new since the input: 4 hexes in an edge doublet")
	for r in "centre20 0.381152,0.291043,0.161948,0.167515" "centre30 0.381152,0.291043,0.161948,0.220921"; do
		set -- $r
		work="$T" SWEEP_BIN="$ROOT/bin" sh "$ROOT/tests/full/sweep.sh" --one "$T/fertility" "$1" "$2" > "$T/row"
		sed 's/^/# /' "$T/row" >&3
		[ "$(cut -f4 "$T/row")" = met ]
		grep -q ': no geometry section: classified the boundary with a feature angle of 45 degrees' "$T/fertility.$1.err"
	done
}
