#!/usr/bin/env bats
# hexlayout: the layout search, its element accounting, its rules, refusals and determinism.
bats_require_minimum_version 1.5.0
load test_helper
load invalid_helper
load layout_helper

setup() {
	T="$BATS_TEST_TMPDIR"
	S="$BATS_FILE_TMPDIR"
}

# Made once for the file (the default search takes a second of CPU a run): the pillowed 8^3
# region, its default layout as a mesh and as JSON, and the pillowed cube-sphere ball.
setup_file() {
	PATH="$BATS_TEST_DIRNAME/../bin:$PATH"
	local S="$BATS_FILE_TMPDIR"
	pillowed 8 > "$S/p8.hexmesh"
	hexlayout "$S/p8.hexmesh" > "$S/l8.hexmesh"
	hexlayout --json "$S/p8.hexmesh" > "$S/l8.json"
	# the ball as selected, unshaped (hexpillow shapes a --sphere along the mesh's layers):
	# a staircase region across the 7 blocks, whose chords the chord search must pair
	hexgen cubesphere --cells 6 --radial 6 -a > "$S/cs0.hexmesh"
	ball_ids "$S/cs0.hexmesh" 0 0 0 0.66 > "$S/cs.ids"
	hexpillow --ids "$S/cs.ids" "$S/cs0.hexmesh" > "$S/cs.hexmesh" 2> /dev/null
	# its chord layout's report (two tests read it)
	hexlayout --chords --json "$S/cs.hexmesh" > "$S/cs.chords.json" 2> "$S/cs.chords.err"
}


# An interior n^3 region in an (n+4)^3 box, pillowed: pillowed N
pillowed() {
	local n=$1 m=$(($1 + 4))
	hexgen box $m $m $m | hexpillow --box 2,2,2,$((n + 2)),$((n + 2)),$((n + 2))
}

@test "--help equals the man page SYNOPSIS and the man page is clean" {
	same_synopsis hexlayout
	run groff -mandoc -ww -z "$HEXKIT_ROOT/man/hexlayout.1"
	[ "$status" -eq 0 ] && [ -z "$output" ] || false
}

@test "one pass on an interior 8^3 region: every other sheet, counts from first principles" {
	output=$(cat "$S/l8.json")
	# n = 8: n/2 sheets in n/4 pairs; each pair removes 2 ring columns of 4n hexes and an
	# extraction sheet of 2n^2 + 4n: 2 * (2*32 + 128 + 32) = 448; the region loses n^3/2.
	[ "$(printf '%s' "$output" | jget '["pairs"]')" = 2 ]
	[ "$(printf '%s' "$output" | jget '["collapses"]')" = 4 ]
	[ "$(printf '%s' "$output" | jget '["extractions"]')" = 2 ]
	[ "$(printf '%s' "$output" | jget '["region_removed"]')" = 256 ]
	[ "$(printf '%s' "$output" | jget '["mesh_removed"]')" = 448 ]
	# net change -n^3/2 + 3n^2 = -64 over 512 region hexes
	[ "$(printf '%s' "$output" | jget '["net_coarsening"]')" = 0.125 ]
	[ "$(printf '%s' "$output" | jget '["region_coarsening"]')" = 0.5 ]
	[ "$(printf '%s' "$output" | jget '["prediction"]["accepted"]')" = true ]
}

@test "the layout sections: 1-based quads of the pillow and seed edges inside the region" {
	run -0 awk '$1 == "@collapse" || $1 == "@extract" { print $4, $3, $5 }' "$S/l8.hexmesh"
	[ "${lines[0]}" = "4 nodeid i32x4" ]
	[ "${lines[1]}" = "2 nodeid i32x2" ]
}

@test "a region too small for a net gain is refused: n = 4 (net change +16 with every other sheet)" {
	pillowed 4 > "$T/p.hexmesh"
	run --separate-stderr hexlayout "$T/p.hexmesh"
	[ "$status" -eq 1 ]
	assert_clean_failure hexlayout
	[[ "$stderr" == *"region too small"* ]]
	# the chords of a 4^3 box: 4 rings in each of 3 directions; the first and last of each
	# direction run beside the box's edges on their cap side (one collapse direction), the
	# middle two beside none
	[[ "$stderr" == *"; of the pillow's 12 usable chords, 0 run beside steps of the region's boundary on both sides (no collapse direction), 6 on one side (one direction)"* ]]
}

@test "the greedy baseline and the scored search agree on a regular box, and both are exact" {
	a=$(hexlayout --woodbury --json "$S/p8.hexmesh" | jget '["mesh_removed"]')
	b=$(hexlayout --all --json "$S/p8.hexmesh" | jget '["mesh_removed"]')
	[ "$a" = 448 ] && [ "$b" = 448 ] || false
	[ "$(hexlayout --woodbury --json "$S/p8.hexmesh" | jget '["prediction"]')" = None ]
}

@test "an odd sheet count uses a cap group with a band, and the result is valid with valences 3..5" {
	cp "$S/p8.hexmesh" "$T/p.hexmesh"
	run -0 hexlayout --ratio 0.3 --json "$T/p.hexmesh"
	[ "$(printf '%s' "$output" | jget '["caps"]')" -ge 1 ]
	hexlayout --ratio 0.3 "$T/p.hexmesh" | hexpredict | hexcollapse | hexextract > "$T/e.hexmesh"
	run -0 hexquality --check "$T/e.hexmesh"
	run -0 sh -c "hexquality --json '$T/e.hexmesh' | python3 -c 'import json,sys; print(sorted(json.load(sys.stdin)[\"valence\"][\"interior\"]))'"
	[ "$output" = "['3', '4', '5']" ]
}

@test "a column running along the boundary is not used (it would leave inverted hexes)" {
	hexgen box 12 12 12 | hexpillow --box 2,2,0,10,10,6 > "$T/p.hexmesh"
	hexlayout --no-predict "$T/p.hexmesh" | hexcollapse | hexextract > "$T/e.hexmesh"
	run -0 hexquality --check "$T/e.hexmesh"
}

@test "the output is deterministic and the input's data survives" {
	# a second run against setup_file's
	cp "$S/l8.hexmesh" "$T/a.hexmesh"
	hexlayout "$S/p8.hexmesh" > "$T/b.hexmesh"
	cmp "$T/a.hexmesh" "$T/b.hexmesh"
	for s in geometry 'set region' 'set pillow' coarsening; do
		grep -q "^@$s " "$T/a.hexmesh"
	done
	[ "$(grep -c '^@history' "$T/a.hexmesh")" -eq 1 ]
	tail -n +2 "$T/a.hexmesh" | grep -q '^hexlayout '
}

@test "bad input and bad usage fail cleanly" {
	hexgen box 4 4 4 > "$T/b.hexmesh"
	run --separate-stderr hexlayout "$T/b.hexmesh"
	[ "$status" -eq 1 ]
	assert_clean_failure hexlayout
	[[ "$stderr" == *"coarsening"* ]]
	run --separate-stderr hexlayout --ratio 1.5 "$T/b.hexmesh"
	[ "$status" -eq 2 ]
	assert_clean_failure hexlayout
	run --separate-stderr hexlayout --all --woodbury "$T/b.hexmesh"
	[ "$status" -eq 2 ]
	assert_clean_failure hexlayout
	pillowed 8 > "$T/p.hexmesh"
	run --separate-stderr hexlayout --set nosuch "$T/p.hexmesh"
	[ "$status" -ne 0 ]
	assert_clean_failure hexlayout
	run --separate-stderr hexlayout --family 9 "$T/p.hexmesh"
	[ "$status" -ne 0 ]
	assert_clean_failure hexlayout
	run --separate-stderr sh -c "head -c 300 '$T/p.hexmesh' | hexlayout"
	[ "$status" -eq 1 ]
	assert_clean_failure hexlayout
}

@test "the target already reached gives an empty layout" {
	hexcollapse "$S/l8.hexmesh" | hexextract | hexpillow --set region > "$T/p2.hexmesh"
	run -0 hexlayout --ratio 0.4 --json "$T/p2.hexmesh"
	[ "$(printf '%s' "$output" | jget '["collapses"]')" = 0 ]
}

# (N = 2, more than one layer; N = 1 and 3 in tests/full/hexlayout.bats: 1.2 CPU s a layout)
@test "--smooth-layers N: the look-ahead's quality is what hexsmooth --layers N then reaches" {
	smooth_layers_reach 2
	run --separate-stderr hexlayout --smooth-layers -1 "$T/p.hm"
	assert_clean_failure hexlayout
	[ "$status" -eq 2 ]
}

@test "validity gate: an inverted, flat, twisted or coinciding-node input is refused in one line" {
	refuses_invalid 1 hexlayout 
}

@test "--chords on an interior 8^3 region: exact counts, predicted == actual on every edge" {
	cp "$S/p8.hexmesh" "$T/p.hexmesh"
	run -0 hexlayout --chords --json "$T/p.hexmesh"
	# Q is a cube of 6*64 quads: 24 ring chords of 32, one piece (a layer of 64) each
	[ "$(printf '%s' "$output" | jget '["chords"]')" = 24 ]
	[ "$(printf '%s' "$output" | jget '["pieces_ok"]')" = 24 ]
	[ "$(printf '%s' "$output" | jget '["chord_layout"]')" = true ]
	[ "$(printf '%s' "$output" | jget '["prediction"]["accepted"]')" = true ]
	k=$(printf '%s' "$output" | jget '["pieces_chosen"]')
	[ "$(printf '%s' "$output" | jget '["region_removed"]')" = $((64 * k)) ]
	removed=$(printf '%s' "$output" | jget '["mesh_removed"]')
	hexlayout --chords "$T/p.hexmesh" | hexpredict | hexcollapse | hexextract > "$T/e.hexmesh"
	# the box had 12^3 hexes, the pillow added 384
	[ "$(hexquality --json "$T/e.hexmesh" | jget '["hexes"]')" = $((1728 + 384 - removed)) ]
	run -0 hexquality "$T/e.hexmesh"
	[[ "$output" == *"Prediction mismatches            0 of "* ]]
	run -0 hexquality --check "$T/e.hexmesh"
	run --separate-stderr hexlayout --chords --woodbury "$T/p.hexmesh"
	[ "$status" -eq 2 ]
	assert_clean_failure hexlayout
}

@test "a cube-sphere ball over all 7 blocks spans 7 base-complex components; one direction leaves its 2 end blocks whole, said in one line" {
	# hexgen cubesphere: an inner cube of half-size 0.4 and 6 blocks to the sphere; a ball of
	# radius 0.66 holds the inner cube's centre and part of every block, not its corners
	cp "$S/cs.hexmesh" "$T/p.hexmesh"
	[ "$(jget '["components"]' < "$S/cs.chords.json")" = 7 ]
	# a box region has no singular edge inside: one component
	[ "$(jget '["components"]' < "$S/l8.json")" = 1 ]
	# a family of one direction crosses the inner cube and the 4 blocks around that direction,
	# never the 2 blocks it runs into (there its edges are radial): those are left whole
	run --separate-stderr hexlayout --ratio 0.15 --json "$T/p.hexmesh"
	[ "$status" -eq 0 ]
	[ "$(printf '%s' "$output" | jget '["family"]')" -ge 1 ]
	[ "$(printf '%s' "$output" | jget '["components_left"]')" = 2 ]
	note=$(printf '%s' "$output" | jget '["note"]')
	[[ "$note" == "2 of the region's 7 base-complex components are left whole; the largest, "* ]]
	[ "${#stderr_lines[@]}" -eq 1 ] && [ "$stderr" = "hexlayout: $T/p.hexmesh: $note" ] || false
	# the singular edge it names: 3 hexes (an inner cube edge), all in the region
	edge=$(printf '%s' "$note" | sed -n 's/.*valence-3 singular edge \([0-9]*\)-\([0-9]*\):.*/\1 \2/p')
	[ -n "$edge" ]
	[ "$(edge_hexes "$T/p.hexmesh" $edge)" = "3 3" ]
}

@test "a chord layout over the 7 blocks of a cube-sphere: every component coarsened, predicted == actual, exact counts" {
	cp "$S/cs.hexmesh" "$T/p.hexmesh"
	output=$(cat "$S/cs.chords.json")
	[ "$(printf '%s' "$output" | jget '["chord_layout"]')" = true ]
	[ "$(printf '%s' "$output" | jget '["components_left"]')" = 0 ]
	[ "$(printf '%s' "$output" | jget '["prediction"]["accepted"]')" = true ]
	now=$(printf '%s' "$output" | jget '["mesh_now"]')
	removed=$(printf '%s' "$output" | jget '["mesh_removed"]')
	rrem=$(printf '%s' "$output" | jget '["region_removed"]')
	rnow=$(printf '%s' "$output" | jget '["region_now"]')
	# one direction (--family 1, predicted) reaches 5 of the 7 blocks, never its 2 end blocks
	[ "$(hexlayout --json --family 1 "$T/p.hexmesh" 2> /dev/null | jget '["components_left"]')" = 2 ]
	hexlayout --chords "$T/p.hexmesh" | hexpredict | hexcollapse --no-check | hexextract --no-check |
		hexsmooth --untangle > "$T/e.hexmesh"
	run -0 hexquality --check "$T/e.hexmesh"
	run -0 hexquality --json "$T/e.hexmesh"
	[ "$(printf '%s' "$output" | jget '["hexes"]')" = $((now - removed)) ]
	[ "$(printf '%s' "$output" | jget '["prediction_mismatches"]')" = 0 ]
	[ "$(hexquality --set region --json "$T/e.hexmesh" | jget '["hexes"]')" = $((rnow - rrem)) ]
}

@test "an unpillowed mesh: the library says what is missing, the tool names the command that makes it" {
	hexgen box 4 4 4 > "$T/box.hexmesh"
	run --separate-stderr -1 hexlayout "$T/box.hexmesh"
	[ -z "$output" ]
	[ "$stderr" = "hexlayout: $T/box.hexmesh: no coarsening section (i32x2): the region is not pillowed; pillow the region first (hexpillow)" ]
}

# hexes around edge U-V of a text hexmesh (1-based ids): hexes_around FILE U V
hexes_around() {
	awk -v u="$2" -v v="$3" '$1 == "@hexes" { on = 1; next } /^@/ { on = 0 } on {
		split("1 2 2 3 3 4 4 1 5 6 6 7 7 8 8 5 1 5 2 6 3 7 4 8", e, " ")
		for (i = 1; i <= 24; i += 2) { a = $(e[i]); b = $(e[i + 1])
			if ((a == u && b == v) || (a == v && b == u)) { n++; break } } }
	END { print n + 0 }' "$1"
}

@test "every candidate rejected by the prediction: the refusal names the failing edges and what they were, in one line" {
	# the ball unshaped (shaped, hexpillow's default, this region is coarsened)
	hexgen ljunction --cells 6 -a > "$T/lj.hexmesh"
	ball_ids "$T/lj.hexmesh" 0.588586 1.06046 0.435035 0.528196 > "$T/lj.ids"
	hexpillow --ids "$T/lj.ids" "$T/lj.hexmesh" > "$T/p.hexmesh" 2> /dev/null
	# the second family's layouts merge edges on the region's singular curves (the whole
	# search finds accepted layouts here since a merged boundary edge keeping its sources'
	# hex count is judged as unchanged; tests/full/unstructured.bats names boundary edges)
	run --separate-stderr -1 hexlayout --family 2 "$T/p.hexmesh"
	[ -z "$output" ] && [ "${#lines[@]}" -eq 0 ] || false
	[ "$(printf '%s\n' "$stderr" | wc -l)" -eq 1 ]
	[[ "$stderr" == "hexlayout: $T/p.hexmesh: every one of "*" candidate layouts is rejected by the valence prediction (best: "*" edges fail: "* ]]
	# an interior edge named on a singular curve of valence K has K hexes around it in the input
	re='interior edge ([0-9]+)-([0-9]+): valence [0-9]+ \(on a singular curve of valence ([0-9])\)'
	[[ "$stderr" =~ $re ]]
	[ "$(hexes_around "$T/p.hexmesh" "${BASH_REMATCH[1]}" "${BASH_REMATCH[2]}")" = "${BASH_REMATCH[3]}" ]
	[[ "$BASH_REMATCH" != *"valence 3 (on"* && "$BASH_REMATCH" != *"valence 4 (on"* && "$BASH_REMATCH" != *"valence 5 (on"* ]]
}

@test "any thread count gives the same layout and report: a bucket predicted and 4 look-ahead candidates smoothed at once" {
	for t in 1 3; do
		HEXKIT_THREADS=$t hexlayout --min-quality 0.8 --lookahead 4 "$S/p8.hexmesh" > "$T/l$t.hexmesh"
		HEXKIT_THREADS=$t hexlayout --min-quality 0.8 --lookahead 4 --json "$S/p8.hexmesh" > "$T/l$t.json"
	done
	cmp "$T/l1.hexmesh" "$T/l3.hexmesh"
	cmp "$T/l1.json" "$T/l3.json"
	# the parallel paths ran: several candidates predicted and four smoothed
	grep -q '"simulated":4,' "$T/l3.json"
	[ "$(grep -o '"predicted":[0-9]*' "$T/l3.json" | cut -d: -f2)" -gt 3 ]
}
