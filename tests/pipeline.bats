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

# box N: an interior N^3 region in an (N+4)^3 box, one pass, every other sheet (N/4 pairs): the
# net change is -N^3/2 + 3N^2 hexes, the region keeps N^3/2, the net coarsening is 1/2 - 3/N.
box_case() {
	local n="$1" m=$(($1 + 4)) j
	hexgen box $m $m $m > "$T/b.hexmesh"
	pipe "$T/b.hexmesh" "--box 2,2,2,$((n + 2)),$((n + 2)),$((n + 2))" 0.5 "$T/o.hexmesh"
	run -0 hexquality --check "$T/o.hexmesh"
	[ "$(interior_valences "$T/o.hexmesh")" = "3 4 5" ]
	j=$(hexquality --json "$T/o.hexmesh")
	[ "$(printf '%s' "$j" | jget '["hexes"]')" = $((m * m * m - n * n * n / 2 + 3 * n * n)) ]
	[ "$(printf '%s' "$j" | jget '["prediction_mismatches"]')" = 0 ]
	[ "$(printf '%s' "$j" | jget '["predicted_edges"]')" -gt 0 ]
	[ "$(printf '%s' "$j" | jget '["region_coarsening"]')" = 0.5 ]
	[ "$(printf '%s' "$j" | jget '["net_coarsening"]')" = "$(awk -v n="$n" 'BEGIN { print 0.5 - 3 / n }')" ]
	[ "$(printf '%s' "$j" | jget '["predicted"]')" = "$(printf '%s' "$j" | jget '["valence"]')" ]
	[ "$(grep -A1 '^@set region ' "$T/o.hexmesh" | head -1 | awk '{print $4}')" = $((n * n * n / 2)) ]
}

@test "box: valid, interior valences 3..5, predicted == actual, exact hex counts" {
	# N = 8: 2 pairs, -256 + 192 = -64 hexes (1664), net coarsening 1/8
	box_case 8
}

@test "box, N = 16: 4 pairs, -2048 + 768 = -1280 hexes, net coarsening 5/16" {
	long_test
	box_case 16
}

@test "the pipeline is deterministic, text and binary alike" {
	hexgen box 12 12 12 > "$T/b.hexmesh"
	pipe "$T/b.hexmesh" "--box 2,2,2,10,10,10" 0.5 "$T/1.hexmesh"
	pipe "$T/b.hexmesh" "--box 2,2,2,10,10,10" 0.5 "$T/2.hexmesh"
	cmp "$T/1.hexmesh" "$T/2.hexmesh"
	hexgen box 12 12 12 -b | hexpillow --box 2,2,2,10,10,10 | hexlayout | hexpredict | hexcollapse |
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
	[ "$status" -eq 0 ] && [ -z "$output" ]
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
