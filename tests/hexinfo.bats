#!/usr/bin/env bats
# hexinfo: listing and JSON contracts, topology counts in closed form, man page examples.
bats_require_minimum_version 1.5.0
load test_helper

@test "--help equals the man page synopsis; --version" {
	run hexinfo --help
	[ "$status" -eq 0 ]
	syn=$(MANWIDTH=200 man -l "$HEXKIT_ROOT/man/hexinfo.1" 2>/dev/null | sed -n '/^SYNOPSIS/{n;p;}' | sed 's/^ *//')
	[ "$output" = "usage: $syn" ]
	run hexinfo --version
	[ "$status" -eq 0 ]
	[[ "$output" == "hexinfo "[0-9]* ]]
}

@test "usage errors exit 2" {
	run --separate-stderr hexinfo --nope
	[ "$status" -eq 2 ]
	[ -z "$output" ]
	run --separate-stderr hexinfo a b
	[ "$status" -eq 2 ]
}

@test "listing of a generated box" {
	run sh -c 'hexgen box 3 2 1 | hexinfo'
	[ "$status" -eq 0 ]
	[ "${lines[0]}" = "variant  text" ]
	[ "${lines[1]}" = "nodes    24" ]
	[ "${lines[2]}" = "hexes    6" ]
	[ "${lines[3]}" = "sections 2" ]
	[ "${lines[4]}" = "  @geometry - node 24 i32x2" ]
	[ "${lines[5]}" = "  @history - global 1 text" ]
}

@test "--topology: N^3 box has 3N(N+1)^2 edges, 3N(N-1)^2 interior ones of valence 4" {
	for n in 1 2 5; do
		run sh -c "hexgen box $n $n $n --jitter 0.2 -b | hexinfo --json --topology"
		[ "$status" -eq 0 ]
		e=$((3 * n * (n + 1) * (n + 1))); i=$((3 * n * (n - 1) * (n - 1)))
		# boundary: 12n curve edges with 2 faces, the rest of the boundary with 3
		c=$((12 * n)); s=$((e - i - c))
		want="\"edges\": $e, \"interior_edges\": $i, \"boundary_edges\": $((e - i)), \"nonmanifold_edges\": 0"
		[[ "$output" == *"$want"* ]] || { echo "$output"; return 1; }
		if [ "$i" -gt 0 ]; then ib="{\"4\": $i}"; else ib="{}"; fi
		if [ "$s" -gt 0 ]; then bb="{\"2\": $c, \"3\": $s}"; else bb="{\"2\": $c}"; fi
		[[ "$output" == *"\"valence\": {\"interior\": $ib, \"boundary\": $bb}}" ]] || { echo "$output"; return 1; }
	done
}

@test "JSON escapes quotes and backslashes in names" {
	f="$BATS_TEST_TMPDIR/q.hexmesh"
	hexgen box 1 1 1 | sed 's/^@end$/@notes a"b\\c global 0 text\n@end/' > "$f"
	run hexinfo --json "$f"
	[ "$status" -eq 0 ]
	[[ "$output" == *'{"keyword": "notes", "name": "a\"b\\c", "attach": "global", "count": 0, "layout": "text"}'* ]]
}

@test "a mesh failing the basic checks: one line, exit 1, nothing on stdout" {
	run --separate-stderr hexinfo --topology "$FIXTURES/bad/repeated-node.hexmesh"
	assert_clean_failure hexinfo
	[ "$stderr" = "hexinfo: $FIXTURES/bad/repeated-node.hexmesh: hex 1: node 1 appears twice" ]
}

@test "man page examples run" {
	cd "$BATS_TEST_TMPDIR"
	ln -s "$HEXKIT_ROOT/samples" samples
	n=0
	while IFS= read -r cmd; do
		run sh -c "$cmd"
		[ "$status" -eq 0 ] || { echo "example failed: $cmd: $output"; return 1; }
		n=$((n + 1))
	done < <(awk '/^\.Bd -literal/{on=1;next} /^\.Ed/{on=0} on' "$HEXKIT_ROOT/man/hexinfo.1" | sed 's/\\e/\\/g')
	[ "$n" -eq 3 ]
}
