#!/usr/bin/env bats
# The coarsening pipeline end to end: hexpillow | hexlayout | hexpredict | hexcollapse |
# hexextract | hexsmooth | hexquality, and its wrapper hexcoarsen.
bats_require_minimum_version 1.5.0
load test_helper
load layout_helper

setup() {
	T="$BATS_TEST_TMPDIR"
}

interior_valences() {
	hexquality --json "$1" | python3 -c 'import json,sys; print(" ".join(sorted(json.load(sys.stdin)["valence"]["interior"])))'
}

# pipe IN SELECT RATIO OUT [LAYERS]: the whole pipeline, smoothing LAYERS rings (default 1,
# hexsmooth's default; hexcoarsen's is 2) after it and in the layout's look-ahead
pipe() {
	hexpillow $2 < "$1" | hexlayout --ratio "$3" --smooth-layers "${5:-1}" | hexpredict | hexcollapse |
		hexextract | hexsmooth --layers "${5:-1}" > "$4"
}
# pass IN SELECT RATIO OUT [LAYERS]: one pass as hexcoarsen runs it (LAYERS smoothing rings,
# default 2; the collapse and the extraction without their gates, the smoothing untangling
# what they fold)
pass() {
	hexpillow $2 < "$1" | hexlayout --ratio "$3" --smooth-layers "${5:-2}" | hexpredict | hexcollapse --no-check |
		hexextract --no-check | hexsmooth --untangle --layers "${5:-2}" > "$4"
}

@test "box: valid, interior valences 3..5, predicted == actual, exact hex counts" {
	# n = 16 interior region in a 20^3 box, one pass, every other sheet (n/4 = 4 pairs):
	# net change -n^3/2 + 3n^2 = -2048 + 768 = -1280 hexes; the region keeps n^3/2.
	hexgen box 20 20 20 > "$T/b.hexmesh"
	pipe "$T/b.hexmesh" "--box 2,2,2,18,18,18" 0.5 "$T/o.hexmesh"
	run -0 hexquality --check "$T/o.hexmesh"
	[ "$(interior_valences "$T/o.hexmesh")" = "3 4 5" ]
	j=$(hexquality --json "$T/o.hexmesh")
	[ "$(printf '%s' "$j" | jget '["hexes"]')" = $((8000 - 1280)) ]
	[ "$(printf '%s' "$j" | jget '["prediction_mismatches"]')" = 0 ]
	[ "$(printf '%s' "$j" | jget '["predicted_edges"]')" -gt 0 ]
	[ "$(printf '%s' "$j" | jget '["region_coarsening"]')" = 0.5 ]
	[ "$(printf '%s' "$j" | jget '["net_coarsening"]')" = 0.3125 ] # 1/2 - 3/16
	[ "$(printf '%s' "$j" | jget '["predicted"]')" = "$(printf '%s' "$j" | jget '["valence"]')" ]
	[ "$(grep -A1 '^@set region ' "$T/o.hexmesh" | head -1 | awk '{print $4}')" = 2048 ]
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

@test "hexcoarsen: two passes reach 75% on a box, with the same result as the passes by hand" {
	hexgen box 16 16 16 > "$T/b.hexmesh"
	run -0 hexcoarsen --box 2,2,2,14,14,14 --ratio 0.75 --json "$T/j" -o "$T/c.hexmesh" "$T/b.hexmesh"
	[ -z "$output" ]
	[ "$(jget '["region_coarsening"]' < "$T/j")" = 0.75 ]
	pass "$T/b.hexmesh" "--box 2,2,2,14,14,14" 0.75 "$T/1.hexmesh"
	pass "$T/1.hexmesh" "--set region" 0.75 "$T/2.hexmesh"
	cmp <(hexquality --json "$T/2.hexmesh") "$T/j"
	[ "$(interior_valences "$T/c.hexmesh")" = "3 4 5" ]
	run -0 hexquality --check "$T/c.hexmesh"
	# --layers 1: every tool's default rings; the mesh goes to stdout
	hexcoarsen --layers 1 --box 2,2,2,14,14,14 --ratio 0.75 "$T/b.hexmesh" > "$T/c1.hexmesh"
	[ "$(hexquality --json "$T/c1.hexmesh" | jget '["region_coarsening"]')" = 0.75 ]
	pass "$T/b.hexmesh" "--box 2,2,2,14,14,14" 0.75 "$T/3.hexmesh" 1
	pass "$T/3.hexmesh" "--set region" 0.75 "$T/4.hexmesh" 1
	cmp <(hexquality --json "$T/4.hexmesh") <(hexquality --json "$T/c1.hexmesh")
}

@test "hexcoarsen: the mechanical part at 75% meets the study's goals (fallback candidates, two smoothing rings)" {
	run -0 hexcoarsen --set region --offset 0.9 --min-quality 0.45 --ratio 0.75 --json - -o "$T/p.hexmesh" \
		"$HEXKIT_ROOT/samples/part.hexmesh"
	j=$output
	# within 10 points of the target, above the 0.45 floor, every interior edge 3..5, as predicted
	awk -v a="$(printf '%s' "$j" | jget '["region_coarsening"]')" 'BEGIN { exit !(a >= 0.65) }'
	awk -v q="$(printf '%s' "$j" | jget '["scaled_jacobian"]["min"]')" 'BEGIN { exit !(q >= 0.45) }'
	[ "$(interior_valences "$T/p.hexmesh")" = "3 4 5" ]
	[ "$(printf '%s' "$j" | jget '["prediction_mismatches"]')" = 0 ]
	run -0 hexquality --check "$T/p.hexmesh"
}

@test "hexcoarsen: --help equals the man page SYNOPSIS; its EXAMPLES run; bad usage fails cleanly" {
	same_synopsis hexcoarsen
	run groff -mandoc -ww -z "$HEXKIT_ROOT/man/hexcoarsen.1"
	[ "$status" -eq 0 ] && [ -z "$output" ]
	run_example_blocks hexcoarsen 2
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
	[[ "$stderr" == "hexcoarsen: hexlayout: "*"region too small"* ]]
}
