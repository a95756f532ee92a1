#!/usr/bin/env bats
# hexcollapse: exact counts, both diagonals, refusals, layout records, man page.
bats_require_minimum_version 1.5.0
load test_helper
load invalid_helper
load ops_helper

setup() { T="$BATS_TEST_TMPDIR"; }

@test "a column collapse removes exactly the column's hexes and one node per section" {
	# Box 5x5x5, column along z through the bottom quad (1,1)-(2,2): 5 hexes, 6 sections.
	hexgen box 5 5 5 > "$T/b.hexmesh"
	for merge in "" "--merge 8,15" "--merge 14,9"; do
		hexcollapse --quad 8,9,15,14 $merge "$T/b.hexmesh" > "$T/o.hexmesh"
		[ "$(count hexes < "$T/o.hexmesh")" -eq $((125 - 5)) ]
		[ "$(count nodes < "$T/o.hexmesh")" -eq $((216 - 6)) ]
	done
}

@test "the two diagonals give different meshes; the merged node sits at the midpoint" {
	hexgen box 4 4 4 > "$T/b.hexmesh"
	hexcollapse --quad 32,33,38,37 --merge 32,38 "$T/b.hexmesh" > "$T/a.hexmesh"
	hexcollapse --quad 32,33,38,37 --merge 33,37 "$T/b.hexmesh" > "$T/c.hexmesh"
	! cmp -s "$T/a.hexmesh" "$T/c.hexmesh" || false
	# Node 32 = (1,1,1) merged with 38 = (2,2,1): (1.5,1.5,1), at id 31 since node 13 (2,2,0)
	# merged into node 7 before it.
	[ "$(sed -n '/^@nodes/,/^@/p' "$T/a.hexmesh" | sed -n 32p)" = "1.5 1.5 1" ]
	# Node 8 = (2,1,0) is not touched by diagonal A: bit for bit.
	[ "$(sed -n '/^@nodes/,/^@/p' "$T/a.hexmesh" | sed -n 9p)" = "2 1 0" ]
}

@test "merging two corner vertices is refused cleanly" {
	run --separate-stderr sh -c 'hexgen box 1 1 1 | hexcollapse --quad 1,2,4,3'
	[ "$status" -eq 1 ]
	assert_clean_failure hexcollapse
	[[ "$stderr" == *"nodes 1 and 4 would merge two vertices"* ]]
}

@test "merging two different surfaces is refused cleanly" {
	# Corner column of a 2x2x2 box, the diagonal joining the x=0 and y=0 planes.
	run --separate-stderr sh -c 'hexgen box 2 2 2 | hexcollapse --quad 11,14,13,10 --merge 11,13'
	[ "$status" -eq 1 ]
	assert_clean_failure hexcollapse
	[[ "$stderr" == *"different"* ]]
}

@test "usage errors exit 2" {
	for args in "--quad 1,2,3" "--merge 1,3" "--quad 1,2,5,4 --merge 1,2" "--quad 1,2,4,5"; do
		run --separate-stderr sh -c "hexgen box 2 2 2 | hexcollapse $args"
		[ "$status" -eq 2 ] || { echo "$args: $status $stderr"; false; }
		assert_clean_failure hexcollapse
	done
}

@test "layout: collapse records run in order; extract records pass on remapped" {
	hexgen box 4 4 4 > "$T/b.hexmesh"
	# Two columns in different rows, then the sheet through (1,0,0)-(2,0,0).
	with_layout "$T/b.hexmesh" "collapse 4" "32 33 38 37" "34 35 40 39" "extract 2" "2 3" > "$T/l.hexmesh"
	# The two collapses flatten 4 hexes at the box's edges (their corners on curves cannot move):
	# the output gate refuses; --no-check writes them.
	run --separate-stderr hexcollapse "$T/l.hexmesh"
	[ "$status" -eq 1 ]
	assert_clean_failure hexcollapse
	[ "$stderr" = "hexcollapse: $T/l.hexmesh: refused: the result would be invalid (4 hexes inverted: 4 18 32 46); nothing written" ]
	hexcollapse --no-check "$T/l.hexmesh" > "$T/c.hexmesh"
	[ "$(count hexes < "$T/c.hexmesh")" -eq 56 ]
	! grep -q '^@collapse' "$T/c.hexmesh" || false
	grep -q '^@extract - nodeid 1 i32x2' "$T/c.hexmesh"
	grep -q '^hexcollapse ' "$T/c.hexmesh"
	hexextract --no-check "$T/c.hexmesh" > "$T/e.hexmesh"
	! grep -q '^@extract' "$T/e.hexmesh" || false
	[ "$(count hexes < "$T/e.hexmesh")" -lt 56 ]
}

@test "a stream without a layout passes through with a history record" {
	hexgen box 2 2 2 > "$T/b.hexmesh"
	hexcollapse "$T/b.hexmesh" > "$T/o.hexmesh"
	diff <(grep -v '^hexcollapse' "$T/o.hexmesh" | sed 's/^@history - global 2/@history - global 1/') "$T/b.hexmesh"
}

@test "--help equals the man page synopsis; --version" {
	run hexcollapse --help
	[ "$status" -eq 0 ]
	[ "$output" = "usage: $(synopsis_of hexcollapse)" ] || { echo "$output"; synopsis_of hexcollapse; false; }
	run hexcollapse --version
	[[ "$output" == "hexcollapse "* ]]
}

@test "the man page examples run" {
	run_examples hexcollapse
}

@test "a self-intersecting column is refused cleanly" {
	# A strip of 4 hexes (one layer in z) whose chord leaves hex 1 through its +x face and,
	# after hexes 2, 3, 4, comes back into hex 1 through its +y face.
	{
		printf 'hexmesh 1 text\n@nodes - node 16 f64x3\n'
		for z in 0 1; do
			printf '0 0 %s\n1 0 %s\n1 1 %s\n0 1 %s\n2 0 %s\n2 1 %s\n2 3 %s\n1.5 2 %s\n' $z $z $z $z $z $z $z $z
		done
		printf '@hexes - nodeid 4 i32x8\n1 2 3 4 9 10 11 12\n2 5 6 3 10 13 14 11\n5 7 8 6 13 15 16 14\n7 4 3 8 15 12 11 16\n@end\n'
	} > "$T/s.hexmesh"
	run --separate-stderr hexcollapse --no-check --quad 1,4,12,9 "$T/s.hexmesh"
	[ "$status" -eq 1 ]
	assert_clean_failure hexcollapse
	[[ "$stderr" == *"self-intersecting"* ]]
	# hexpredict sees it too.
	with_layout "$T/s.hexmesh" "collapse 4" "1 4 12 9" > "$T/l.hexmesh"
	run --separate-stderr hexpredict --no-check --json "$T/l.hexmesh"
	[ "$status" -eq 1 ]
	[[ "$stderr" == *"self-intersecting"* ]]
}

@test "validity gate: an inverted, flat, twisted or coinciding-node input is refused in one line" {
	refuses_invalid 1 hexcollapse 
}

@test "validity stamp: a stamped input edited after stamping gets the basic check again (both tools)" {
	hexgen box 4 4 4 | hexpillow --box 1,1,1,3,3,3 > "$T/p.hm"
	grep -qx '@checked - global 1 text' "$T/p.hm"
	# the stamp matches: passed on, and the result is the input's (no steps) with its stamp
	run -0 --separate-stderr hexcollapse "$T/p.hm"
	[ "$(printf '%s\n' "$output" | grep -c '^@checked ')" -eq 1 ]
	# hex 1's second corner made its first, node 5 made non-finite: the stamp left in place no
	# longer matches, and the basic check names the offender as for an unstamped input
	awk '/^@/ { sec = $1; k = 0; print; next } sec == "@hexes" && ++k == 1 { $2 = $1 } { print }' "$T/p.hm" > "$T/rep.hm"
	awk '/^@/ { sec = $1; k = 0; print; next } sec == "@nodes" && ++k == 5 { $0 = "nan 0 0" } { print }' "$T/p.hm" > "$T/nan.hm"
	for tool in hexcollapse hexextract; do
		grep -qx '@checked - global 1 text' "$T/rep.hm"
		run -1 --separate-stderr $tool "$T/rep.hm"
		[ -z "$output" ]
		[ "$stderr" = "$tool: $T/rep.hm: hex 1: node 1 appears twice" ]
		run -1 --separate-stderr $tool "$T/nan.hm"
		[ -z "$output" ]
		[ "$stderr" = "$tool: $T/nan.hm: node 5 has a non-finite coordinate" ]
	done
}
