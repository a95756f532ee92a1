#!/usr/bin/env bats
# make check-full: hexlayout's man page examples from the repository root (the two-pass
# pipelines take a while; contracts.bats runs them from a scratch directory in make check).
bats_require_minimum_version 1.5.0
load ../test_helper
load ../layout_helper

@test "the man page EXAMPLES run" {
	run_example_blocks hexlayout 3
}

@test "rocker arm: the base-complex component a layout leaves whole is named in one line, and what it names is there" {
	rock="$DATA/real/cinolib_rockerarm.mesh"
	[ -r "$rock" ] || skip "real meshes not present"
	T="$BATS_TEST_TMPDIR"
	hexconvert -q -a -o "$T/in.hexmesh" "$rock" < /dev/null
	# the upper sphere of tests/full/unstructured.bats, pillowed as hexcoarsen does
	hexpillow --sphere 8.341,6.949,20.23,13.99 < "$T/in.hexmesh" > "$T/p.hexmesh"
	run --separate-stderr hexlayout --json "$T/p.hexmesh"
	if [ "$status" -eq 0 ]; then
		# 862 irregular interior edges in the mesh: the region spans several components
		[ "$(printf '%s' "$output" | jget '["components"]')" -ge 2 ]
		left=$(printf '%s' "$output" | jget '["components_left"]')
		note=$(printf '%s' "$output" | jget '["note"]')
		if [ "$left" -eq 0 ]; then
			[ -z "$note" ] && [ -z "$stderr" ] || false
			return
		fi
		[ "${#stderr_lines[@]}" -eq 1 ] && [ "$stderr" = "hexlayout: $T/p.hexmesh: $note" ] || false
	else
		# refused (the pillow's adjustment decides which): the one-line refusal carries the
		# same component line, naming the part no accepted layout reaches
		[ "$status" -eq 1 ] && [ -z "$output" ] && [ "${#stderr_lines[@]}" -eq 1 ] || false
		note=${stderr#*; }
		[[ "$note" == *" of the region's "*" base-complex components "*" left whole; the largest, "* ]] || { echo "$stderr"; return 1; }
	fi
	# the singular edge it names lies inside the region, with a valence other than 4
	set -- $(printf '%s' "$note" | sed -n 's/.*valence-\([0-9]*\) singular edge \([0-9]*\)-\([0-9]*\):.*/\1 \2 \3/p')
	[ $# -eq 3 ] && [ "$1" -ne 4 ] || false
	[ "$(edge_hexes "$T/p.hexmesh" "$2" "$3")" = "$1 $1" ]
	# the hex it starts from is a region hex
	h=$(printf '%s' "$note" | sed -n 's/.* hexes from hex \([0-9]*\),.*/\1/p')
	awk -v h="$h" '$1 == "@set" && $2 == "region" { on = 1; next } /^@/ { on = 0 } on && $1 == h { f = 1 } END { exit !f }' "$T/p.hexmesh"
}

@test "rocker arm centre ball: a repaired chord layout is accepted, carried out with predicted == actual and exact counts" {
	rock="$DATA/real/cinolib_rockerarm.mesh"
	[ -r "$rock" ] || skip "real meshes not present"
	T="$BATS_TEST_TMPDIR"
	hexconvert -q -a -o "$T/in.hexmesh" "$rock" < /dev/null
	# tests/full/sweep.sh's centre10 ball, unshaped (by ids; shaped, hexpillow's default, a
	# family of chords pairs without repair): every candidate the search made was rejected
	ball_ids "$T/in.hexmesh" -0.816787 -0.0615455 1.46719 9.8575 > "$T/ids"
	hexpillow --ids "$T/ids" < "$T/in.hexmesh" > "$T/p.hexmesh" 2> /dev/null
	run -0 --separate-stderr hexlayout --json "$T/p.hexmesh"
	[ "$(printf '%s' "$output" | jget '["chord_layout"]')" = true ]
	[ "$(printf '%s' "$output" | jget '["prediction"]["accepted"]')" = true ]
	now=$(printf '%s' "$output" | jget '["mesh_now"]')
	removed=$(printf '%s' "$output" | jget '["mesh_removed"]')
	rrem=$(printf '%s' "$output" | jget '["region_removed"]')
	rnow=$(printf '%s' "$output" | jget '["region_now"]')
	pillow=$(printf '%s' "$output" | jget '["pillow_now"]')
	[ "$removed" -gt "$pillow" ] # net coarsening positive
	hexlayout "$T/p.hexmesh" 2> /dev/null | hexpredict | hexcollapse --no-check | hexextract --no-check |
		hexsmooth --untangle > "$T/e.hexmesh"
	run -0 hexquality --check "$T/e.hexmesh"
	run -0 hexquality --json "$T/e.hexmesh"
	[ "$(printf '%s' "$output" | jget '["hexes"]')" = $((now - removed)) ]
	[ "$(printf '%s' "$output" | jget '["prediction_mismatches"]')" = 0 ]
	[ "$(hexquality --set region --json "$T/e.hexmesh" | jget '["hexes"]')" = $((rnow - rrem)) ]
}

# Moved from tests/hexlayout.bats (two passes on a 16^3 box and a look-ahead per family).
@test "a second pass in the first direction is predicted bad; --all takes another direction" {
	T="$BATS_TEST_TMPDIR"
	hexgen box 16 16 16 | hexpillow --box 2,2,2,14,14,14 | hexlayout --ratio 0.75 | hexcollapse |
		hexextract | hexpillow --set region > "$T/p2.hexmesh"
	f=$(hexlayout --ratio 0.75 --json "$T/p2.hexmesh" | jget '["family"]')
	for k in 1 2 3; do
		if hexlayout --family $k --no-predict --ratio 0.75 "$T/p2.hexmesh" | hexpredict > /dev/null 2>&1; then
			echo ok $k
		fi
	done > "$T/ok"
	# the first pass used family 1: reusing it is rejected, the chosen one is accepted
	! grep -q '^ok 1$' "$T/ok" || false
	grep -q "^ok $f$" "$T/ok"
	[ "$f" != 1 ]
	hexlayout --ratio 0.75 "$T/p2.hexmesh" | hexpredict | hexcollapse | hexextract > "$T/e.hexmesh"
	[ "$(hexquality --json "$T/e.hexmesh" | jget '["region_coarsening"]')" = 0.75 ]
}

# The N = 1 and 3 cases of tests/hexlayout.bats's --smooth-layers test (N = 2 runs there).
@test "--smooth-layers 1 and 3: the look-ahead's quality is what hexsmooth --layers N then reaches" {
	T="$BATS_TEST_TMPDIR"
	smooth_layers_reach 1 3
}
