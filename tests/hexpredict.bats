#!/usr/bin/env bats
# hexpredict: acceptance, exit codes, sections written, JSON shape, predicted == actual.
bats_require_minimum_version 1.5.0
load test_helper
load invalid_helper
load ops_helper

setup() {
	T="$BATS_TEST_TMPDIR"
	hexgen box 4 4 4 > "$T/b.hexmesh"
}

json() { python3 -c "import json,sys; d=json.load(sys.stdin); print($1)"; }

@test "an interior sheet extraction is accepted; its JSON histogram is the smaller box's" {
	with_layout "$T/b.hexmesh" "extract 2" "2 3" > "$T/l.hexmesh"
	run hexpredict --json "$T/l.hexmesh"
	[ "$status" -eq 0 ]
	[ "$(printf '%s' "$output" | json 'd["accepted"]')" = True ]
	# A 4x4x3 box: interior edges, all of valence 4: 4*3*2 + 3*4*2 + 3*3*3 = 75; boundary
	# edges: 44 on the 12 box edges (valence 2), 116 on the faces (valence 3).
	[ "$(printf '%s' "$output" | json 'd["valence"]')" = "{'interior': {'4': 75}, 'boundary': {'2': 44, '3': 116}}" ]
	[ "$(printf '%s' "$output" | json 'd["disagreements"], d["doublets"], d["pinches"], d["groups"]')" = "0 0 0 0" ]
}

@test "the predicted histogram has exactly hexquality's --json shape" {
	command -v hexquality > /dev/null || skip "hexquality is not built"
	with_layout "$T/b.hexmesh" "extract 2" "2 3" > "$T/l.hexmesh"
	p=$(hexpredict --json "$T/l.hexmesh" | json 'd["valence"]')
	q=$(hexpredict "$T/l.hexmesh" | hexextract | hexquality --json | json 'd["valence"]')
	[ "$p" = "$q" ]
}

@test "a lone interior column collapse is rejected (valence 6), naming the edge" {
	with_layout "$T/b.hexmesh" "collapse 4" "32 33 38 37" > "$T/l.hexmesh"
	run --separate-stderr hexpredict "$T/l.hexmesh"
	[ "$status" -eq 1 ]
	assert_clean_failure hexpredict
	[[ "$stderr" == *"interior edge "*"predicted valence 6"* ]]
	run --separate-stderr hexpredict --json "$T/l.hexmesh"
	[ "$status" -eq 1 ]
	[ "$(printf '%s' "$output" | json 'd["accepted"], d["rejected"]')" = "False 4" ]
	# Widening the interior range accepts it.
	run hexpredict --interior 3,6 --json "$T/l.hexmesh"
	[ "$status" -eq 0 ]
}

@test "boundary edges follow the dihedral-angle band" {
	# A column ending on the boundary: its cross-section edges there get 2 hexes on a flat
	# surface (90 degrees each) and pass; a tight band around 180 rejects them.
	with_layout "$T/b.hexmesh" "collapse 4" "7 8 13 12" > "$T/l.hexmesh"
	run hexpredict --interior 3,6 --json "$T/l.hexmesh"
	[ "$status" -eq 0 ]
	run hexpredict --interior 3,6 --boundary-band 170,190 --json "$T/l.hexmesh"
	[ "$status" -eq 1 ]
}

@test "a predicted pinch is rejected and counted" {
	hexgen box 3 3 1 > "$T/s.hexmesh"
	with_layout "$T/s.hexmesh" "extract 2" "6 22" > "$T/l.hexmesh"
	run --separate-stderr hexpredict --json "$T/l.hexmesh"
	[ "$status" -eq 1 ]
	[ "$(printf '%s' "$output" | json 'd["pinches"] > 0')" = True ]
}

@test "the stream carries the predictions, which hexquality finds true after the pipeline" {
	with_layout "$T/b.hexmesh" "collapse 4" "32 33 38 37" "extract 2" "33 38" > "$T/l.hexmesh"
	run sh -c "hexpredict --interior 3,6 '$T/l.hexmesh' > '$T/p.hexmesh'"
	[ "$status" -eq 0 ]
	grep -q '^@prediction - edge [0-9]* i32x5' "$T/p.hexmesh"
	grep -q '^@predicted_valence - global [0-9]* i32x3' "$T/p.hexmesh"
	grep -q '^hexpredict ' "$T/p.hexmesh"
	hexcollapse "$T/p.hexmesh" | hexextract > "$T/o.hexmesh"
	command -v hexquality > /dev/null || skip "hexquality is not built"
	[ "$(hexquality --json "$T/o.hexmesh" | json 'd["prediction_mismatches"]')" = 0 ]
}

@test "-v prints the tables on stderr and keeps stdout a stream" {
	with_layout "$T/b.hexmesh" "extract 2" "2 3" > "$T/l.hexmesh"
	run --separate-stderr hexpredict -v "$T/l.hexmesh"
	[ "$status" -eq 0 ]
	[[ "$stderr" == *"Volume edge valence"*"initial  thesis  exact"* ]]
	[[ "$stderr" == *"layout accepted"* ]]
	[[ "${lines[0]}" == "hexmesh 1 text" ]]
}

@test "errors exit 2: no layout, bad options, --json with -b" {
	run --separate-stderr hexpredict "$T/b.hexmesh"
	[ "$status" -eq 2 ]
	assert_clean_failure hexpredict
	for args in "--boundary-band 100,50" "--interior 3" "--json -b"; do
		run --separate-stderr hexpredict $args "$T/b.hexmesh"
		[ "$status" -eq 2 ] || { echo "$args: $status"; false; }
		assert_clean_failure hexpredict
	done
}

@test "deterministic output" {
	with_layout "$T/b.hexmesh" "collapse 4" "32 33 38 37" "extract 2" "33 38" > "$T/l.hexmesh"
	hexpredict --interior 3,6 "$T/l.hexmesh" > "$T/a"
	hexpredict --interior 3,6 "$T/l.hexmesh" > "$T/c"
	cmp "$T/a" "$T/c"
}

@test "--help equals the man page synopsis; --version" {
	run hexpredict --help
	[ "$status" -eq 0 ]
	[ "$output" = "usage: $(synopsis_of hexpredict)" ] || { echo "$output"; synopsis_of hexpredict; false; }
	run hexpredict --version
	[[ "$output" == "hexpredict "* ]]
}

@test "the man page examples run" {
	run_examples hexpredict
}

@test "validity gate: an inverted, flat, twisted or coinciding-node input is refused in one line" {
	refuses_invalid 2 hexpredict 
}
