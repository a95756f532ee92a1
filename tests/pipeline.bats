#!/usr/bin/env bats
# The coarsening pipeline end to end: hexpillow | hexlayout | hexpredict | hexcollapse |
# hexextract | hexsmooth | hexquality, and its wrapper hexcoarsen.
bats_require_minimum_version 1.5.0
load test_helper
load layout_helper
load pipeline_helper

setup() {
	T="$BATS_TEST_TMPDIR"
}

@test "box: valid, interior valences 3..5, predicted == actual, exact hex counts" {
	# N = 8: 2 pairs, -256 + 192 = -64 hexes (1664), net coarsening 1/8
	box_case 8
}

@test "the pipeline is deterministic, text and binary alike" {
	# (a 10^3 box, its interior 6^3: 0.4 CPU s a pipeline, the 12^3 box's 8^3 0.8 s)
	hexgen box 10 10 10 > "$T/b.hexmesh"
	pipe "$T/b.hexmesh" "--box 2,2,2,8,8,8" 0.5 "$T/1.hexmesh"
	pipe "$T/b.hexmesh" "--box 2,2,2,8,8,8" 0.5 "$T/2.hexmesh"
	cmp "$T/1.hexmesh" "$T/2.hexmesh"
	hexgen box 10 10 10 -b | hexpillow --box 2,2,2,8,8,8 | hexlayout | hexpredict | hexcollapse |
		hexextract | hexsmooth -a > "$T/3.hexmesh"
	hexquality --json "$T/1.hexmesh" > "$T/q1"
	hexquality --json "$T/3.hexmesh" > "$T/q3"
	cmp "$T/q1" "$T/q3"
}

@test "samples: every pipeline run is valid, 3..5 inside, predicted == actual" {
	for s in cylinder part blocks; do
		pipe "$HEXKIT_ROOT/samples/$s.hexmesh" "--set region" 0.5 "$T/$s.hexmesh"
		run -0 hexquality --check "$T/$s.hexmesh"
		v=$(interior_valences "$T/$s.hexmesh")
		case "$v" in *[0-26-9]*) echo "$s: interior valences $v"; return 1 ;; esac
		[ "$(hexquality --json "$T/$s.hexmesh" | jget '["prediction_mismatches"]')" = 0 ]
		[ "$(hexquality --json "$T/$s.hexmesh" | jget '["net_coarsening"]' | cut -c1)" != - ]
	done
}

@test "hexcoarsen: --help equals the man page SYNOPSIS; bad usage fails cleanly" {
	same_synopsis hexcoarsen
	run groff -mandoc -ww -z "$HEXKIT_ROOT/man/hexcoarsen.1"
	[ "$status" -eq 0 ] && [ -z "$output" ] || false
	run --separate-stderr hexcoarsen --ratio 0.5 "$HEXKIT_ROOT/samples/box8.hexmesh"
	[ "$status" -eq 2 ]
	assert_clean_failure hexcoarsen
	run --separate-stderr hexcoarsen --box 0,0,0,1,1,1 --passes x "$HEXKIT_ROOT/samples/box8.hexmesh"
	[ "$status" -eq 2 ]
	assert_clean_failure hexcoarsen
	run --separate-stderr hexcoarsen --box 0,0,0,1,1,1 --layers -1 "$HEXKIT_ROOT/samples/box8.hexmesh"
	[ "$status" -eq 2 ]
	assert_clean_failure hexcoarsen
	# a region too small: hexlayout's message, told as hexcoarsen's, nothing on stdout
	run --separate-stderr hexcoarsen --box 2,2,2,6,6,6 "$HEXKIT_ROOT/samples/box8.hexmesh"
	[ "$status" -eq 1 ]
	assert_clean_failure hexcoarsen
	[[ "$stderr" == "hexcoarsen: $HEXKIT_ROOT/samples/box8.hexmesh: pass 1, hexlayout: "*"region too small"* ]]
}
