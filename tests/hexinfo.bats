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
	[ "${lines[3]}" = "sections 3" ]
	[ "${lines[4]}" = "  @geometry - node 24 i32x2" ]
	[ "${lines[5]}" = "  @history - global 1 text" ]
	[ "${lines[6]}" = "  @checked - global 1 text" ]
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
	[ "$n" -eq 5 ]
}

@test "--singularities: a structured box has none, 1 component, 3 sheets, 3 chords" {
	run -0 sh -c 'hexgen box 4 3 5 --jitter 0.3 | hexinfo --singularities'
	[ "${lines[7]}" = "singular edges 0 (interior 0, boundary 0, non-manifold left out 0)" ]
	[ "${lines[8]}" = "singular curves 0 (interior 0, boundary 0, closed 0)" ]
	[ "${lines[9]}" = "singular nodes 0" ]
	[ "${lines[10]}" = "base complex   components 1, sheets 3, chords 3 (separatrix faces 0)" ]
	[ "${#lines[@]}" -eq 11 ]
}

@test "--singularities: the swept O-grid cylinder, 4 valence-3 curves end to end, 5 blocks" {
	# the core square's corners have 3 quads: 4 curves of NZ edges from end to end; separatrices:
	# the core's 4 sides (NA x NZ faces each) and the 4 radial block sides (NR x NZ)
	run -0 sh -c 'hexgen cylinder --angular 5 --radial 3 --axial 7 | hexinfo --singularities'
	[[ "$output" == *"
singular edges 28 (interior 28, boundary 0, non-manifold left out 0)
singular curves 4 (interior 4, boundary 0, closed 0)
singular nodes 0
base complex   components 5, sheets 4, chords 8 (separatrix faces $((4 * 5 * 7 + 4 * 3 * 7)))
  interior valence 3 (3 hexes): 4 curves, length 7:4" ]] || { echo "$output"; false; }
	run -0 sh -c 'hexgen cylinder --angular 5 --radial 3 --axial 7 | hexinfo --json --singularities --topology'
	[[ "$output" == *'"singularities": {"singular_edges": 28, "interior_singular_edges": 28, "boundary_singular_edges": 0, "curves": 4, "interior_curves": 4, "boundary_curves": 0, "closed_curves": 0, "singular_nodes": 0, "components": 5, "sheets": 4, "chords": 8, '* ]] || { echo "$output"; false; }
	[[ "$output" == *'{"boundary": false, "valence": 3, "hexes": 3, "length": 7, "ends": ["boundary", "boundary"], "nodes": ['* ]]
	# the --topology keys are unchanged, singularities come after them
	[[ "$output" == *'"valence": {"interior": '*'}, "singularities": {'* ]]
	echo "$output" | python3 -c 'import json,sys; json.load(sys.stdin)'
}

@test "--singularities on a mesh failing the basic checks: one line, exit 1" {
	run --separate-stderr hexinfo --singularities "$FIXTURES/bad/repeated-node.hexmesh"
	assert_clean_failure hexinfo
}

# The MANIFESTs state the interior irregular edges (valence != 4) of the real meshes; the
# singular interior edges must be exactly those.
@test "real meshes: interior singular edges equal the MANIFEST's irregular interior edges" {
	[ -d "$DATA/real" ] || skip "no shared data at $DATA"
	n=0
	while IFS=$'\t' read -r file want; do
		f=$(ls "$DATA"/*/"$file" 2>/dev/null | head -n 1)
		[ -n "$f" ] || continue
		if ! hexconvert -o "$BATS_TEST_TMPDIR/m.hexmesh" "$f" 2>"$BATS_TEST_TMPDIR/err"; then
			echo "# $file: not read by hexconvert ($(cat "$BATS_TEST_TMPDIR/err")), not compared" >&3
			continue
		fi
		got=$(hexinfo --json --singularities "$BATS_TEST_TMPDIR/m.hexmesh" |
			sed -n 's/.*"interior_singular_edges": \([0-9]*\).*/\1/p')
		[ "$got" = "$want" ] || { echo "$file: $got interior singular edges, MANIFEST says $want"; return 1; }
		n=$((n + 1))
	done < <(cat "$DATA"/*/MANIFEST.tsv | awk -F'\t' '
		match($0, /[0-9]+ (interior irregular|irregular interior) edges/) {
			split(substr($0, RSTART, RLENGTH), w, " "); print $1 "\t" w[1]; next }
		/irregular edges on the boundary only/ { print $1 "\t0" }')
	[ "$n" -ge 5 ] || { echo "only $n meshes compared"; return 1; }
}
